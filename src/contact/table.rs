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
//! `pressure,velocity,mu_mean,mu_steady,mu_uncertainty` (the axes with their units as written,
//! `pressure [MPa],velocity [mm/s]`; a header name is matched without its ` [unit]`), then one
//! row per grid point,
//! pressure-major, both axes ascending. [`FrictionTable::read`] reads it: the interface law a
//! multiscale driver loads. The tables are made from a sweep, and written in the MOOSE and Abaqus
//! layouts as well, by the campaign layer (`crate::campaign::table`).
//!
//! [`FrictionTable::mu`] interpolates the steady estimate by the table's [`Interpolation`]:
//! bilinearly in `(p, ln v)` (in `v` when a velocity is zero), like Abaqus, or by monotone cubics
//! of the friction stress `μ·p` in `(ln p, ln v)` (docs/theory.md §19); constant beyond the
//! grid's edges either way.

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

/// How a table interpolates between its grid points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interpolation {
    /// Bilinear in `(p, ln v)` (in `v` when the grid has a zero velocity).
    #[default]
    Linear,
    /// The friction stress `τ = μ·p` by monotone piecewise-cubic Hermite interpolation
    /// (Fritsch–Carlson slopes, [`pchip`]) in `ln v` along each pressure row, then in `ln p`
    /// across the rows; `μ = τ/p`. A law `μ ∝ 1/p` (linear full contact) is reproduced exactly,
    /// and no overshoot is made between the grid points. Needs positive pressures and
    /// velocities.
    MonotoneCubic,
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
    /// The rule between the grid points ([`Interpolation::Linear`] unless set).
    pub interpolation: Interpolation,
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
            interpolation: Interpolation::Linear,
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
    /// The table with another interpolation rule; the monotone cubic needs positive pressures
    /// and velocities.
    pub fn with_interpolation(mut self, rule: Interpolation) -> Result<FrictionTable, String> {
        if rule == Interpolation::MonotoneCubic
            && (self.pressures[0] <= 0.0 || self.velocities[0] <= 0.0)
        {
            return Err(format!(
                "the monotone cubic interpolation is in ln p and ln v: it needs positive \
                 pressures and velocities, found p from {} and v from {}",
                self.pressures[0], self.velocities[0]
            ));
        }
        self.interpolation = rule;
        Ok(self)
    }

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
        if self.interpolation == Interpolation::MonotoneCubic {
            return self.cubic_with_slopes(q, pressure, velocity);
        }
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

    /// [`Interpolation::MonotoneCubic`]: `τ = q·p` along `ln v` per pressure row, then along
    /// `ln p` with the rows' slopes in `ln v` carried as tangents (forward differentiation of
    /// the Fritsch–Carlson slopes), so that both slopes are those of the interpolant; zero
    /// across an edge the point lies beyond.
    fn cubic_with_slopes(&self, q: Quantity, pressure: f64, velocity: f64) -> (f64, f64, f64) {
        let (np, nv) = (self.pressures.len(), self.velocities.len());
        let ([p0, p1], [v0, v1]) = self.range();
        let (p, v) = (pressure.clamp(p0, p1), velocity.clamp(v0, v1));
        let lv: Vec<f64> = self.velocities.iter().map(|v| v.ln()).collect();
        let lp: Vec<f64> = self.pressures.iter().map(|p| p.ln()).collect();
        // Per row: τ_i(v) and ∂τ_i/∂ln v, as value and tangent.
        let rows: Vec<Dual> = (0..np)
            .map(|i| {
                let values: Vec<Dual> = (0..nv)
                    .map(|j| Dual::constant(self.at(q, i, j) * self.pressures[i]))
                    .collect();
                let (t, dt) = pchip(&lv, &values, v.ln());
                Dual {
                    value: t.value,
                    tangent: dt.value,
                }
            })
            .collect();
        let (tau, dtau_dlnp) = pchip(&lp, &rows, p.ln());
        let mu = tau.value / p;
        let inside_p = np > 1 && pressure >= p0 && pressure < p1;
        let inside_v = nv > 1 && velocity >= v0 && velocity < v1;
        let dmu_dp = if inside_p {
            (dtau_dlnp.value - tau.value) / (p * p)
        } else {
            0.0
        };
        let dmu_dv = if inside_v { tau.tangent / (p * v) } else { 0.0 };
        (mu, dmu_dp, dmu_dv)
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

    /// The CSV layout, its axes without units ([`FrictionTable::to_csv_with`]).
    pub fn to_csv(&self) -> String {
        self.to_csv_with(None)
    }

    /// The CSV layout; with `units = Some((stress, velocity))` the header names the axes' units,
    /// `pressure [MPa],velocity [mm/s]`.
    pub fn to_csv_with(&self, units: Option<(&str, &str)>) -> String {
        let (p_unit, v_unit) = units.map_or((String::new(), String::new()), |(p, v)| {
            (format!(" [{p}]"), format!(" [{v}]"))
        });
        let mut s = format!(
            "pressure{p_unit},velocity{v_unit},{},{},{}\n",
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
                    .position(|h| h.split(" [").next().map(str::trim) == Some(*n))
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

/// A number with one directional derivative (forward differentiation of [`pchip`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual {
    pub value: f64,
    pub tangent: f64,
}

impl Dual {
    pub fn constant(value: f64) -> Dual {
        Dual {
            value,
            tangent: 0.0,
        }
    }
    fn add(self, o: Dual) -> Dual {
        Dual {
            value: self.value + o.value,
            tangent: self.tangent + o.tangent,
        }
    }
    fn sub(self, o: Dual) -> Dual {
        Dual {
            value: self.value - o.value,
            tangent: self.tangent - o.tangent,
        }
    }
    fn scale(self, a: f64) -> Dual {
        Dual {
            value: a * self.value,
            tangent: a * self.tangent,
        }
    }
    fn mul(self, o: Dual) -> Dual {
        Dual {
            value: self.value * o.value,
            tangent: self.tangent * o.value + self.value * o.tangent,
        }
    }
    fn div(self, o: Dual) -> Dual {
        Dual {
            value: self.value / o.value,
            tangent: (self.tangent * o.value - self.value * o.tangent) / (o.value * o.value),
        }
    }
}

/// The Fritsch–Carlson slope at an interior node between the secants `d0` (over `h0`) and `d1`
/// (over `h1`): the weighted harmonic mean, zero where the secants differ in sign (a local
/// extremum stays at the node).
fn interior_slope(h0: f64, h1: f64, d0: Dual, d1: Dual) -> Dual {
    if d0.value * d1.value <= 0.0 {
        return Dual::constant(0.0);
    }
    let (w1, w2) = (2.0 * h1 + h0, h1 + 2.0 * h0);
    // (w1 + w2) / (w1/d0 + w2/d1) = (w1 + w2) d0 d1 / (w1 d1 + w2 d0)
    d0.mul(d1)
        .scale(w1 + w2)
        .div(d1.scale(w1).add(d0.scale(w2)))
}

/// The end slope: the three-point one-sided difference, zero if it has the sign opposite to the
/// first secant, and at most three times that secant where the first two secants differ in sign.
fn end_slope(h0: f64, h1: f64, d0: Dual, d1: Dual) -> Dual {
    let d = d0
        .scale(2.0 * h0 + h1)
        .sub(d1.scale(h0))
        .scale(1.0 / (h0 + h1));
    if d.value * d0.value <= 0.0 {
        Dual::constant(0.0)
    } else if d0.value * d1.value <= 0.0 && d.value.abs() > 3.0 * d0.value.abs() {
        d0.scale(3.0)
    } else {
        d
    }
}

/// Monotone piecewise-cubic Hermite interpolation (Fritsch and Carlson 1980; the slopes of
/// Fritsch and Butland, as in SciPy's `PchipInterpolator`) of the values `y` at the ascending
/// nodes `x`, at `t` (clamped to the nodes' range): `(y(t), dy/dt(t))`, each a [`Dual`] whose
/// tangent is the derivative with respect to the tangents given with `y`. Two nodes give the
/// straight line, one node the constant. Between nodes the interpolant lies within the range of
/// the two node values.
pub fn pchip(x: &[f64], y: &[Dual], t: f64) -> (Dual, Dual) {
    let n = x.len();
    if n == 1 {
        return (y[0], Dual::constant(0.0));
    }
    let t = t.clamp(x[0], x[n - 1]);
    let i = (x.partition_point(|&a| a <= t).max(1) - 1).min(n - 2);
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let secant = |k: usize| y[k + 1].sub(y[k]).scale(1.0 / h[k]);
    let slope = |k: usize| -> Dual {
        if n == 2 {
            secant(0)
        } else if k == 0 {
            end_slope(h[0], h[1], secant(0), secant(1))
        } else if k == n - 1 {
            end_slope(h[n - 2], h[n - 3], secant(n - 2), secant(n - 3))
        } else {
            interior_slope(h[k - 1], h[k], secant(k - 1), secant(k))
        }
    };
    let (m0, m1) = (slope(i), slope(i + 1));
    let hk = h[i];
    let s = (t - x[i]) / hk;
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    );
    let value = y[i]
        .scale(h00)
        .add(m0.scale(h10 * hk))
        .add(y[i + 1].scale(h01))
        .add(m1.scale(h11 * hk));
    let (d00, d10, d01, d11) = (
        (6.0 * s2 - 6.0 * s) / hk,
        3.0 * s2 - 4.0 * s + 1.0,
        (-6.0 * s2 + 6.0 * s) / hk,
        3.0 * s2 - 2.0 * s,
    );
    let slope_t = y[i]
        .scale(d00)
        .add(m0.scale(d10))
        .add(y[i + 1].scale(d01))
        .add(m1.scale(d11));
    (value, slope_t)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn table(
        law: &dyn Fn(f64, f64) -> f64,
        pressures: &[f64],
        velocities: &[f64],
    ) -> FrictionTable {
        let mu: Vec<f64> = pressures
            .iter()
            .flat_map(|&p| velocities.iter().map(move |&v| law(p, v)))
            .collect();
        let n = mu.len();
        FrictionTable::new(
            pressures.to_vec(),
            velocities.to_vec(),
            mu.clone(),
            mu,
            vec![0.0; n],
        )
        .unwrap()
        .with_interpolation(Interpolation::MonotoneCubic)
        .unwrap()
    }

    #[test]
    fn the_cubic_of_the_friction_stress_is_exact_for_mu_inverse_in_p() {
        // Linear full contact: μ = C(v)/p; C of any shape along ln v that the cubic holds
        // (linear in ln v here), so μ·p is reproduced between the rows.
        let law = |p: f64, v: f64| (0.01 + 0.002 * v.ln()) / p;
        let t = table(&law, &[0.1, 0.4, 3.0, 10.0], &[1.0, 10.0, 100.0]);
        for &(p, v) in &[(0.2, 3.0), (1.7, 50.0), (9.0, 1.5)] {
            let got = t.mu(p, v);
            assert!(
                (got / law(p, v) - 1.0).abs() < 1e-12,
                "p = {p}, v = {v}: {got}"
            );
        }
    }

    #[test]
    fn the_cubic_neither_overshoots_nor_leaves_the_grid_values() {
        // A step: monotone data stay monotone between the rows, no value beyond the data.
        let law = |p: f64, _v: f64| if p < 1.0 { 0.1 } else { 0.3 };
        let t = table(&law, &[0.1, 0.5, 2.0, 8.0], &[1.0, 2.0]);
        let rows = [0.1, 0.5, 2.0, 8.0];
        let mut last = 0.0;
        for k in 0..200 {
            let p = 0.1 * 80f64.powf(k as f64 / 199.0);
            let tau = t.mu(p, 1.5) * p;
            assert!(tau >= last - 1e-15, "τ not monotone at p = {p}");
            last = tau;
            // Within the values of μ·p at the two rows around p.
            let i = rows.partition_point(|&r| r <= p).clamp(1, 3) - 1;
            let (a, b) = (
                law(rows[i], 1.0) * rows[i],
                law(rows[i + 1], 1.0) * rows[i + 1],
            );
            assert!(
                tau >= a - 1e-15 && tau <= b + 1e-15,
                "p = {p}: τ = {tau} outside [{a}, {b}]"
            );
        }
        // Held at the edge values beyond the grid, with zero slopes.
        let (mu, dp, dv) = t.mu_with_slopes(100.0, 1.5);
        assert!(
            (mu - 0.3).abs() < 1e-15 && dp == 0.0 && dv == 0.0,
            "{mu} {dp} {dv}"
        );
        let (mu, dp, dv) = t.mu_with_slopes(0.01, 5.0);
        assert!(
            (mu - 0.1).abs() < 1e-15 && dp == 0.0 && dv == 0.0,
            "{mu} {dp} {dv}"
        );
    }

    #[test]
    fn the_cubic_slopes_are_the_derivatives_of_its_values() {
        let law = |p: f64, v: f64| 0.05 + 0.02 * (p.ln()).tanh() + 0.01 * (v.ln() - 1.0).sin();
        let t = table(&law, &[0.05, 0.2, 0.9, 4.0, 20.0], &[0.1, 1.0, 5.0, 30.0]);
        for &(p, v) in &[(0.1, 0.5), (0.7, 2.0), (3.0, 20.0), (15.0, 0.2)] {
            let (_, dp, dv) = t.mu_with_slopes(p, v);
            let h = 1e-6;
            let fd_p = (t.mu(p * (1.0 + h), v) - t.mu(p * (1.0 - h), v)) / (2.0 * h * p);
            let fd_v = (t.mu(p, v * (1.0 + h)) - t.mu(p, v * (1.0 - h))) / (2.0 * h * v);
            assert!(
                (dp - fd_p).abs() <= 1e-6 * fd_p.abs().max(1e-3),
                "∂μ/∂p at {p}, {v}: {dp} vs {fd_p}"
            );
            assert!(
                (dv - fd_v).abs() <= 1e-6 * fd_v.abs().max(1e-3),
                "∂μ/∂v at {p}, {v}: {dv} vs {fd_v}"
            );
        }
    }

    #[test]
    fn the_cubic_needs_positive_axes_and_the_linear_rule_stays_the_default() {
        let t = FrictionTable::new(
            vec![0.0, 1.0],
            vec![1.0],
            vec![0.1, 0.2],
            vec![0.1, 0.2],
            vec![0.0; 2],
        )
        .unwrap();
        assert_eq!(t.interpolation, Interpolation::Linear);
        assert!((t.mu(0.5, 1.0) - 0.15).abs() < 1e-15);
        let e = t
            .with_interpolation(Interpolation::MonotoneCubic)
            .unwrap_err();
        assert!(e.contains("positive"), "{e}");
    }

    #[test]
    fn pchip_matches_the_fritsch_carlson_slopes_of_a_small_case() {
        // x = 0, 1, 2, 3; y = 0, 1, 1, 2: interior slopes 0 (a flat secant beside each), the
        // end slope the three-point ((2h₀ + h₁)δ₀ − h₀δ₁)/(h₀ + h₁) = 1.5, below 3δ₀.
        let x = [0.0, 1.0, 2.0, 3.0];
        let y: Vec<Dual> = [0.0, 1.0, 1.0, 2.0]
            .iter()
            .map(|&v| Dual::constant(v))
            .collect();
        let (_, d0) = pchip(&x, &y, 0.0);
        assert!((d0.value - 1.5).abs() < 1e-15, "{d0:?}");
        let (v, d1) = pchip(&x, &y, 1.0);
        assert!((v.value - 1.0).abs() < 1e-15 && d1.value.abs() < 1e-15);
        let (mid, _) = pchip(&x, &y, 1.5);
        assert!(
            (mid.value - 1.0).abs() < 1e-15,
            "flat between equal values: {mid:?}"
        );
    }
}
