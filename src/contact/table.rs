//! Friction tables: the homogenized coefficient μ(p, v) of a sweep as an interface law.
//!
//! A [`FrictionTable`] holds three numbers per grid point of nominal pressures `p` × sliding
//! velocities `v` ([`Quantity`]):
//!
//! - `mean`: the last whole period's `⟨F_T⟩/⟨F_N⟩`;
//! - `steady`: the geometric (Aitken) extrapolation of the period averages to the periodic state,
//!   the period mean where the averages do not shrink geometrically (fewer than three periods,
//!   or a ratio outside 0–0.95);
//! - `uncertainty`: how far the period mean may be from the periodic state, the larger of half
//!   the change between the last two periods and the extrapolation's move (NaN, an empty cell
//!   in the CSV, after a single period or for a steady solve).
//!
//! The layout read here is the **CSV** (`friction_table.csv`): a header
//! `pressure,velocity,mu_mean,mu_steady,mu_uncertainty`, then one row per grid point,
//! pressure-major, both axes ascending. [`FrictionTable::read`] reads it: the interface law a
//! multiscale driver loads. The tables are made from a sweep, and written in the MOOSE and Abaqus
//! layouts as well, by the campaign layer (`crate::campaign::table`).
//!
//! [`FrictionTable::mu`] interpolates the steady estimate bilinearly in `(p, ln v)` (in `v` when
//! a velocity is zero), constant beyond the grid's edges, like Abaqus.

use std::path::Path;

/// One of the numbers a table holds per grid point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Mean,
    Steady,
    Uncertainty,
}

impl Quantity {
    pub const ALL: [Quantity; 3] = [Quantity::Mean, Quantity::Steady, Quantity::Uncertainty];

    /// The word in file names (`moose_mu_mean.csv`).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Mean => "mean",
            Quantity::Steady => "steady",
            Quantity::Uncertainty => "uncertainty",
        }
    }

    /// The column of the CSV layout.
    pub fn column(self) -> &'static str {
        match self {
            Quantity::Mean => "mu_mean",
            Quantity::Steady => "mu_steady",
            Quantity::Uncertainty => "mu_uncertainty",
        }
    }
}

/// μ on a grid of pressures × velocities.
#[derive(Clone, Debug, PartialEq)]
pub struct FrictionTable {
    /// Nominal pressures, strictly ascending.
    pub pressures: Vec<f64>,
    /// Sliding velocities, strictly ascending, non-negative.
    pub velocities: Vec<f64>,
    /// Per grid point, pressure-major (`ip·velocities.len() + iv`).
    pub mean: Vec<f64>,
    pub steady: Vec<f64>,
    pub uncertainty: Vec<f64>,
}

/// The file name of the CSV layout in a table folder.
pub const CSV_FILE: &str = "friction_table.csv";

/// The largest friction coefficient a table may hold: hysteresis friction of rubber on rough
/// surfaces stays below about 3; a larger value is a unit or column mistake, and would make the
/// interface law diverge.
pub const MU_MAX: f64 = 10.0;

/// Above this coefficient a table is read with a warning (plausible only for very rough, sticky
/// contacts).
pub const MU_WARN: f64 = 2.0;

/// A number in a message: plain in [1e-4, 1e6), else in exponent form (`1e300`).
pub(crate) fn shown(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Why `mu` cannot be a table's coefficient (finite, `0 ≤ μ ≤ MU_MAX`), or `None`.
fn out_of_range(mu: f64) -> Option<String> {
    if !mu.is_finite() {
        Some("is not a finite number".into())
    } else if !(0.0..=MU_MAX).contains(&mu) {
        Some(format!(
            "is outside 0 ≤ μ ≤ {MU_MAX} (a friction coefficient is not negative, and one above \
             {MU_MAX} is a unit or column mistake)"
        ))
    } else {
        None
    }
}

/// A number as written into every layout: the shortest text that reads back to the same `f64`.
pub(crate) fn num(x: f64) -> String {
    format!("{x:e}")
}

/// [`num`], or an empty cell for an unknown (NaN) uncertainty.
fn unknown_empty(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        num(x)
    }
}

fn strictly_ascending(values: &[f64]) -> bool {
    values.windows(2).all(|w| w[0] < w[1])
}

impl FrictionTable {
    /// A table from its axes and values (pressure-major); checks the shapes, that the axes
    /// ascend, that velocities are non-negative and that mean and steady μ are finite.
    pub fn new(
        pressures: Vec<f64>,
        velocities: Vec<f64>,
        mean: Vec<f64>,
        steady: Vec<f64>,
        uncertainty: Vec<f64>,
    ) -> Result<FrictionTable, String> {
        let n = pressures.len() * velocities.len();
        if n == 0 {
            return Err("a friction table needs at least one pressure and one velocity".into());
        }
        for (name, v) in [
            ("mean", &mean),
            ("steady", &steady),
            ("uncertainty", &uncertainty),
        ] {
            if v.len() != n {
                return Err(format!(
                    "{} values of mu {name} for {} pressures × {} velocities",
                    v.len(),
                    pressures.len(),
                    velocities.len()
                ));
            }
        }
        if !strictly_ascending(&pressures) || pressures.iter().any(|p| !p.is_finite()) {
            return Err(format!(
                "the pressures {pressures:?} do not strictly ascend"
            ));
        }
        if !strictly_ascending(&velocities)
            || velocities.iter().any(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(format!(
                "the velocities {velocities:?} do not strictly ascend from a value ≥ 0"
            ));
        }
        let table = FrictionTable {
            pressures,
            velocities,
            mean,
            steady,
            uncertainty,
        };
        for q in [Quantity::Mean, Quantity::Steady] {
            for (k, &m) in table.values(q).iter().enumerate() {
                if let Some(why) = out_of_range(m) {
                    let (p, v) = table.point(k);
                    return Err(format!(
                        "mu {} = {} at p = {p}, v = {v} {why}",
                        q.name(),
                        shown(m)
                    ));
                }
            }
        }
        if let Some(k) = table
            .uncertainty
            .iter()
            .position(|u| !(u.is_nan() || (u.is_finite() && *u >= 0.0)))
        {
            let (p, v) = table.point(k);
            return Err(format!(
                "mu uncertainty = {} at p = {p}, v = {v} is neither a non-negative number nor NaN \
                 (unknown)",
                table.uncertainty[k]
            ));
        }
        Ok(table)
    }

    /// The table of the sweep in folder `dir` (its `sweep.csv`, with `grid.toml` naming the grid
    /// The values of one quantity, pressure-major.
    pub fn values(&self, q: Quantity) -> &[f64] {
        match q {
            Quantity::Mean => &self.mean,
            Quantity::Steady => &self.steady,
            Quantity::Uncertainty => &self.uncertainty,
        }
    }

    /// `(p, v)` of grid point `k` (pressure-major).
    pub fn point(&self, k: usize) -> (f64, f64) {
        let nv = self.velocities.len();
        (self.pressures[k / nv], self.velocities[k % nv])
    }

    /// The value of `q` at grid point (`ip`, `iv`).
    pub fn at(&self, q: Quantity, ip: usize, iv: usize) -> f64 {
        self.values(q)[ip * self.velocities.len() + iv]
    }

    /// The friction law: the steady estimate of μ at `(p, v)`, interpolated.
    pub fn mu(&self, pressure: f64, velocity: f64) -> f64 {
        self.interpolate(Quantity::Steady, pressure, velocity)
    }

    /// The friction law with its slopes: `(μ, ∂μ/∂p, ∂μ/∂v)` of [`Self::mu`] at `(p, v)`, the
    /// slopes of the bilinear interpolant in `(p, ln v)` inside a cell (`∂μ/∂v = (∂μ/∂ln v)/v`;
    /// in `v` directly when the grid has a zero velocity), zero across an edge the point lies
    /// beyond (the value is held constant there). On a cell boundary the slope is that of the
    /// cell above.
    pub fn mu_with_slopes(&self, pressure: f64, velocity: f64) -> (f64, f64, f64) {
        self.interpolate_with_slopes(Quantity::Steady, pressure, velocity)
    }

    /// [`Self::interpolate`] and its slopes `(∂/∂p, ∂/∂v)` (see [`Self::mu_with_slopes`]).
    pub fn interpolate_with_slopes(
        &self,
        q: Quantity,
        pressure: f64,
        velocity: f64,
    ) -> (f64, f64, f64) {
        let log = self.velocities[0] > 0.0;
        let map = |v: f64| {
            if log {
                v.max(f64::MIN_POSITIVE).ln()
            } else {
                v
            }
        };
        let vs: Vec<f64> = self.velocities.iter().map(|&v| map(v)).collect();
        let (ip, tp) = cell(&self.pressures, pressure);
        let (iv, tv) = cell(&vs, map(velocity));
        let at = |i: usize, j: usize| self.at(q, i, j);
        let (ip1, iv1) = (
            (ip + 1).min(self.pressures.len() - 1),
            (iv + 1).min(vs.len() - 1),
        );
        let lo = at(ip, iv) * (1.0 - tv) + at(ip, iv1) * tv;
        let hi = at(ip1, iv) * (1.0 - tv) + at(ip1, iv1) * tv;
        let value = if tp == 0.0 {
            lo
        } else {
            lo * (1.0 - tp) + hi * tp
        };
        let inside_p = ip1 > ip && pressure >= self.pressures[0] && pressure < self.pressures[ip1];
        let inside_v = iv1 > iv && map(velocity) >= vs[0] && map(velocity) < vs[iv1];
        let dmu_dp = if inside_p {
            (hi - lo) / (self.pressures[ip1] - self.pressures[ip])
        } else {
            0.0
        };
        let dmu_dv = if inside_v {
            let d_lo = at(ip, iv1) - at(ip, iv);
            let d_hi = at(ip1, iv1) - at(ip1, iv);
            let d = (d_lo * (1.0 - tp) + d_hi * tp) / (vs[iv1] - vs[iv]);
            if log {
                d / velocity
            } else {
                d
            }
        } else {
            0.0
        };
        (value, dmu_dp, dmu_dv)
    }

    /// The grid's range `([p_min, p_max], [v_min, v_max])`.
    pub fn range(&self) -> ([f64; 2], [f64; 2]) {
        let (np, nv) = (self.pressures.len(), self.velocities.len());
        (
            [self.pressures[0], self.pressures[np - 1]],
            [self.velocities[0], self.velocities[nv - 1]],
        )
    }

    /// `q` at `(p, v)`: bilinear in `(p, ln v)` (in `v` when the grid has a zero velocity),
    /// constant beyond the grid's edges; exact at the grid points.
    pub fn interpolate(&self, q: Quantity, pressure: f64, velocity: f64) -> f64 {
        self.interpolate_with_slopes(q, pressure, velocity).0
    }

    /// The CSV layout.
    pub fn to_csv(&self) -> String {
        let mut s = format!(
            "pressure,velocity,{},{},{}\n",
            Quantity::Mean.column(),
            Quantity::Steady.column(),
            Quantity::Uncertainty.column()
        );
        for k in 0..self.mean.len() {
            let (p, v) = self.point(k);
            s.push_str(&format!(
                "{},{},{},{},{}\n",
                num(p),
                num(v),
                num(self.mean[k]),
                num(self.steady[k]),
                unknown_empty(self.uncertainty[k])
            ));
        }
        s
    }

    /// Reads the CSV layout (`friction_table.csv`): the header names the columns, the rows must
    /// form the full grid, pressure-major with ascending axes, each point once; every μ finite
    /// with `0 ≤ μ ≤ MU_MAX` (a warning on standard error above [`MU_WARN`]). A refusal names
    /// the file, the line and the value.
    pub fn read(path: &Path) -> Result<FrictionTable, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let fail = |line: usize, what: String| format!("{} line {line}: {what}", path.display());
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let header: Vec<&str> = lines
            .next()
            .map(|(_, l)| l.split(',').map(str::trim).collect())
            .unwrap_or_default();
        let names = [
            "pressure",
            "velocity",
            "mu_mean",
            "mu_steady",
            "mu_uncertainty",
        ];
        let index = names
            .iter()
            .map(|n| {
                header
                    .iter()
                    .position(|h| h == n)
                    .ok_or_else(|| fail(1, format!("no column `{n}` in the header")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut rows: Vec<[f64; 5]> = Vec::new();
        // The line number (1-based) of each row.
        let mut at: Vec<usize> = Vec::new();
        let mut seen: std::collections::HashMap<(u64, u64), usize> = Default::default();
        let mut high: Vec<String> = Vec::new();
        for (i, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            let mut row = [0.0; 5];
            for (j, &c) in index.iter().enumerate() {
                let cell = cells
                    .get(c)
                    .ok_or_else(|| fail(i + 1, format!("no `{}` cell", names[j])))?;
                // An empty uncertainty: unknown (NaN in older tables).
                if j == 4 && cell.is_empty() {
                    row[j] = f64::NAN;
                    continue;
                }
                row[j] = cell.parse().map_err(|_| {
                    fail(
                        i + 1,
                        format!(
                            "`{}` = `{}` is not a number",
                            names[j],
                            crate::scene::echo(cell)
                        ),
                    )
                })?;
            }
            let line = i + 1;
            for j in [2, 3] {
                if let Some(why) = out_of_range(row[j]) {
                    return Err(fail(
                        line,
                        format!("`{}` = {} {why}", names[j], shown(row[j])),
                    ));
                }
                if row[j] > MU_WARN {
                    high.push(format!("line {line}: `{}` = {}", names[j], shown(row[j])));
                }
            }
            let u = row[4];
            if !(u.is_nan() || (u.is_finite() && u >= 0.0)) {
                return Err(fail(
                    line,
                    format!(
                        "`mu_uncertainty` = {u} is neither a non-negative number nor NaN (unknown)"
                    ),
                ));
            }
            if !(row[0].is_finite() && row[1].is_finite() && row[1] >= 0.0) {
                return Err(fail(
                    line,
                    format!(
                        "p = {}, v = {}: a grid point needs a finite pressure and a finite \
                         velocity ≥ 0",
                        row[0], row[1]
                    ),
                ));
            }
            // +0.0 for -0.0, so that both are the same point.
            let key = ((row[0] + 0.0).to_bits(), (row[1] + 0.0).to_bits());
            if let Some(first) = seen.insert(key, line) {
                return Err(fail(
                    line,
                    format!(
                        "duplicate row: p = {}, v = {} is also on line {first} (each grid point \
                         once)",
                        row[0], row[1]
                    ),
                ));
            }
            rows.push(row);
            at.push(line);
        }
        if !high.is_empty() {
            eprintln!(
                "rubberfric: warning: {}: {} value{} of μ above {MU_WARN} (plausible only for very \
                 rough, sticky contacts): {}",
                path.display(),
                high.len(),
                if high.len() == 1 { "" } else { "s" },
                high.iter().take(5).cloned().collect::<Vec<_>>().join(", ")
            );
        }
        let mut pressures: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        pressures.dedup();
        let nv = rows.iter().take_while(|r| r[0] == rows[0][0]).count();
        let velocities: Vec<f64> = rows.iter().take(nv).map(|r| r[1]).collect();
        for (k, r) in rows.iter().enumerate() {
            let (ip, iv) = (k / nv.max(1), k % nv.max(1));
            if pressures.get(ip) != Some(&r[0]) || velocities.get(iv) != Some(&r[1]) {
                return Err(fail(
                    at[k],
                    format!(
                        "p = {}, v = {} is off the grid (it breaks the grid: rows must list the same ascending velocities for each pressure, pressures ascending, pressure-major)",
                        r[0], r[1]
                    ),
                ));
            }
        }
        if rows.len() != pressures.len() * velocities.len() {
            return Err(format!(
                "{}: {} rows for {} pressures × {} velocities",
                path.display(),
                rows.len(),
                pressures.len(),
                velocities.len()
            ));
        }
        let column = |j: usize| rows.iter().map(|r| r[j]).collect::<Vec<f64>>();
        FrictionTable::new(pressures, velocities, column(2), column(3), column(4))
            .map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// The cell of ascending `axis` that holds `x` and the position in it, `(i, t)` with
/// `x = axis[i] + t·(axis[i+1] − axis[i])`, `t ∈ [0, 1]`; clamped at the ends.
fn cell(axis: &[f64], x: f64) -> (usize, f64) {
    let n = axis.len();
    if n == 1 || x <= axis[0] {
        return (0, 0.0);
    }
    if x >= axis[n - 1] {
        return (n - 1, 0.0);
    }
    let i = axis.partition_point(|&a| a <= x) - 1;
    (i, (x - axis[i]) / (axis[i + 1] - axis[i]))
}
