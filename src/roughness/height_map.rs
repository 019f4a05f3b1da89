//! Height maps: a grid of surface heights over one period, for a 3D RVE.
//!
//! **File.** Text, one row of the grid per line, values separated by commas; blank lines and lines
//! starting with `#` are skipped. Row `j` holds the heights at `z_j = j W/n_z`, its column `i` the
//! one at `x_i = i L/n_x`: the grid samples one period, the first row and column are not repeated
//! at the end. Every row has the same number of values, every value is a finite number, and each
//! direction has at least [`MIN_SAMPLES`] samples.

use std::path::Path;

/// Fewest samples per direction (a periodic bicubic spline needs four).
pub const MIN_SAMPLES: usize = 4;

/// A grid of heights, row-major in z: `heights[j n_x + i]`.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightMap {
    /// `[n_x, n_z]`.
    pub samples: [usize; 2],
    pub heights: Vec<f64>,
}

impl HeightMap {
    /// Reads and checks the grid file `path`.
    pub fn from_file(path: &Path) -> Result<HeightMap, String> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{name}: cannot read the height map: {e}"))?;
        HeightMap::from_text(&text, &name)
    }

    /// Parses and checks grid text; errors start with `name` and give the line and column.
    pub fn from_text(text: &str, name: &str) -> Result<HeightMap, String> {
        let bad = |reason: String| format!("{name}: {reason}");
        let mut heights = Vec::new();
        let (mut nx, mut nz) = (0usize, 0usize);
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let mut count = 0;
            for (c, cell) in line.split(',').map(str::trim).enumerate() {
                let v: f64 = cell.parse().map_err(|_| {
                    bad(format!(
                        "line {}, column {}: expected a height, found {cell:?}",
                        i + 1,
                        c + 1
                    ))
                })?;
                if !v.is_finite() {
                    return Err(bad(format!(
                        "line {}, column {}: the height {cell} is not finite",
                        i + 1,
                        c + 1
                    )));
                }
                heights.push(v);
                count += 1;
            }
            if nz == 0 {
                nx = count;
            } else if count != nx {
                return Err(bad(format!(
                    "line {}: {count} heights, but the first row has {nx}: every row of the grid \
                     needs the same number",
                    i + 1
                )));
            }
            nz += 1;
        }
        if nx < MIN_SAMPLES || nz < MIN_SAMPLES {
            return Err(bad(format!(
                "a grid of {nx} × {nz} heights: a periodic bicubic spline needs at least \
                 {MIN_SAMPLES} × {MIN_SAMPLES} (columns along x, rows along z)"
            )));
        }
        Ok(HeightMap {
            samples: [nx, nz],
            heights,
        })
    }
}
