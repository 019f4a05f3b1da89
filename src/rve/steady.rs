//! Steady sliding on the RVE: the material lines of quadrature points along x and the history
//! they carry (docs/theory.md §16).
//!
//! The RVE's patch maps x and (y, z) separately, so the quadrature points of one row of elements
//! along x that share their (y, z) form a line of constant (Y, Z): a material line of the steady
//! state. [`SteadyLines`] finds these lines once (and refuses a mesh whose points do not line up)
//! and turns the isochoric stresses at all points into the steady inputs `[H | δ]` of
//! [`crate::material::steady`], line by line.

use crate::iga::ElementEvaluator;
use crate::material::steady::{line_history, STEADY_INPUTS};
use crate::material::Viscoelastic;

/// The lines of quadrature points along the sliding direction.
#[derive(Clone, Debug)]
pub struct SteadyLines {
    /// Per line, the global quadrature-point indices ([`crate::iga::QuadPoint::index`]) in
    /// increasing x.
    lines: Vec<Vec<usize>>,
    /// The x coordinate of every quadrature point.
    x: Vec<f64>,
    /// The period along x.
    length: f64,
}

impl SteadyLines {
    /// Groups every quadrature point of the volume into lines of constant (y, z) within one row
    /// of elements along x. Errors when the points do not form such lines (a mesh whose
    /// geometry couples x with y or z).
    pub fn new(volume: &mut ElementEvaluator<'_>, length: f64) -> Result<SteadyLines, String> {
        let n_items = volume.n_items();
        let nq = volume.n_points_per_item();
        let dim = volume.patch().dim();
        // Points are numbered with x slowest: q = q_x·(points per x-slice) + q_yz.
        let per_direction = (1..=nq)
            .find(|k| k.pow(dim as u32) == nq)
            .ok_or_else(|| format!("{nq} quadrature points per element are not a tensor rule"))?;
        let per_slice = nq / per_direction;
        let mut x = vec![0.0; n_items * nq];
        // Line key: the row of elements in y and z and the point's (y, z) index in the element.
        let mut key = vec![(0usize, 0usize, 0usize); n_items * nq];
        let mut yz = vec![[0.0f64; 2]; n_items * nq];
        let mut scale: f64 = 0.0;
        for item in 0..n_items {
            let ev = volume.evaluate(item);
            let [_, ey, ez] = ev.element_multi_index;
            for (q, qp) in ev.points().enumerate() {
                x[qp.index] = qp.position[0];
                yz[qp.index] = [qp.position[1], qp.position[2]];
                key[qp.index] = (ey, ez, q % per_slice);
                scale = scale.max(qp.position[1].abs()).max(qp.position[2].abs());
            }
        }
        let tol = 1e-9 * scale.max(length);
        let mut order: Vec<usize> = (0..n_items * nq).collect();
        order.sort_by(|&a, &b| key[a].cmp(&key[b]).then(x[a].total_cmp(&x[b])));
        let mut lines: Vec<Vec<usize>> = Vec::new();
        for &q in &order {
            match lines.last_mut() {
                Some(line) if key[line[0]] == key[q] => line.push(q),
                _ => lines.push(vec![q]),
            }
        }
        for line in &lines {
            let [y0, z0] = yz[line[0]];
            if line
                .iter()
                .any(|&q| (yz[q][0] - y0).abs() > tol || (yz[q][1] - z0).abs() > tol)
            {
                return Err(format!(
                    "steady sliding needs the quadrature points of a row of elements along x to \
                     share their (y, z); near (y, z) = ({y0:e}, {z0:e}) they do not (a mesh whose \
                     geometry couples x with y or z)"
                ));
            }
        }
        let n = lines.first().map_or(0, Vec::len);
        for line in &lines {
            if line.len() != n {
                return Err(format!(
                    "steady sliding needs the quadrature points to form lines of constant (y, z) \
                     along x; this mesh has lines of {} and {} points",
                    n,
                    line.len()
                ));
            }
            let span = x[line[line.len() - 1]] - x[line[0]];
            let distinct = line.windows(2).all(|w| x[w[1]] - x[w[0]] > tol);
            if !distinct || span >= length {
                return Err(format!(
                    "steady sliding needs distinct quadrature points within one period along x \
                     (a line spans {span:e} of the period {length:e})"
                ));
            }
        }
        Ok(SteadyLines { lines, x, length })
    }

    /// Number of quadrature points covered.
    pub fn n_points(&self) -> usize {
        self.x.len()
    }

    /// Number of lines.
    pub fn n_lines(&self) -> usize {
        self.lines.len()
    }

    /// Per line, the global quadrature-point indices in increasing x.
    pub fn lines(&self) -> &[Vec<usize>] {
        &self.lines
    }

    /// The x positions of the points of line `line`, in its order.
    pub fn positions(&self, line: usize) -> Vec<f64> {
        self.lines[line].iter().map(|&q| self.x[q]).collect()
    }

    /// The period along x.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The lines that run through the elements `own` (of `n_elements`, `points_per_element`
    /// quadrature points each), when no line runs through both `own` and other elements; `None`
    /// when some line does.
    pub fn local_to(
        &self,
        own: &[usize],
        n_elements: usize,
        points_per_element: usize,
    ) -> Option<Vec<usize>> {
        let mut is_own = vec![false; n_elements];
        for &e in own {
            is_own[e] = true;
        }
        let mut lines = Vec::new();
        for (l, line) in self.lines.iter().enumerate() {
            let first = is_own[line[0] / points_per_element];
            if line
                .iter()
                .any(|&q| is_own[q / points_per_element] != first)
            {
                return None;
            }
            if first {
                lines.push(l);
            }
        }
        Some(lines)
    }

    /// The steady inputs `[H (6) | δ]` of the points of `subset` (line indices; `None`: every
    /// line), `STEADY_INPUTS` values per point by global point index, from the isochoric
    /// stresses `s_iso` (`STEADY_INPUTS` values per point, the first 6 read), for sliding at
    /// `velocity` with the history scaled by `coupling`.
    pub fn inputs(
        &self,
        subset: Option<&[usize]>,
        law: &Viscoelastic,
        velocity: f64,
        coupling: f64,
        s_iso: &[f64],
        inputs: &mut [f64],
    ) {
        let m = STEADY_INPUTS;
        let mut xs = Vec::new();
        let mut ss: Vec<[f64; 6]> = Vec::new();
        let mut out: Vec<[f64; STEADY_INPUTS]> = Vec::new();
        let every: Vec<usize>;
        let subset = match subset {
            Some(s) => s,
            None => {
                every = (0..self.lines.len()).collect();
                &every
            }
        };
        for line in subset.iter().map(|&l| &self.lines[l]) {
            xs.clear();
            ss.clear();
            for &q in line {
                xs.push(self.x[q]);
                let mut s = [0.0; 6];
                s.copy_from_slice(&s_iso[q * m..q * m + 6]);
                ss.push(s);
            }
            out.resize(line.len(), [0.0; STEADY_INPUTS]);
            line_history(law, velocity, self.length, coupling, &xs, &ss, &mut out);
            for (&q, v) in line.iter().zip(&out) {
                inputs[q * m..(q + 1) * m].copy_from_slice(v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iga::{Domain, Grading, Patch};

    fn lines_of(patch: &Patch, length: f64) -> SteadyLines {
        let mut ev = ElementEvaluator::new(patch, Domain::Volume, None).unwrap();
        SteadyLines::new(&mut ev, length).unwrap()
    }

    /// Every point is on exactly one line; a line runs through one row of elements along x with
    /// increasing x and constant (y, z).
    fn check(patch: &Patch, lines: &SteadyLines, per_line: usize, count: usize) {
        assert_eq!(lines.n_lines(), count);
        let mut seen = vec![false; lines.n_points()];
        for line in &lines.lines {
            assert_eq!(line.len(), per_line);
            assert!(line.windows(2).all(|w| lines.x[w[1]] > lines.x[w[0]]));
            for &q in line {
                assert!(!seen[q], "point {q} on two lines");
                seen[q] = true;
            }
        }
        assert!(seen.iter().all(|&s| s));
        let _ = patch;
    }

    #[test]
    fn lines_of_a_graded_rectangle_and_cuboid() {
        let grading = Grading::Geometric { ratio: 3.0 };
        let rect = Patch::rectangle(2.0, 1.0, 2, [5, 4], &grading, true).unwrap();
        // 5 elements × 3 points along x; 4 rows × 3 points in y.
        check(&rect, &lines_of(&rect, 2.0), 15, 12);
        let cube = Patch::cuboid([1.0, 1.0, 0.5], 2, [4, 3, 3], &grading, true).unwrap();
        // 4 × 3 points along x; (3 × 3) × (3 × 3) lines.
        check(&cube, &lines_of(&cube, 1.0), 12, 81);
    }
}
