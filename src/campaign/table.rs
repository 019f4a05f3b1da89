//! Friction tables of a sweep in the layouts macro codes read.
//!
//! A sweep (`rubberfric sweep`, [`crate::campaign::sweep`]) runs the RVE on a grid of nominal
//! pressures `p` and sliding velocities `v`; [`FrictionTable::from_sweep`] makes its table
//! ([`crate::contact::FrictionTable`], whose three quantities per point are the mean, the
//! steady estimate ([`crate::friction::homogenize::steady_estimate`]) and the uncertainty
//! ([`crate::friction::homogenize::transient_uncertainty`])).
//!
//! Three layouts, each written and read here:
//!
//! - **CSV** (`friction_table.csv`, [`FrictionTable::to_csv`], [`FrictionTable::read`]).
//! - **MOOSE `PiecewiseBilinear` `data_file`** (`moose_mu_<quantity>.csv`): the first line holds
//!   the x axis (the velocities), each following line a y value (a pressure) and then μ at every
//!   velocity; no header, no comments (MOOSE reads every line as numbers).
//! - **Abaqus `*FRICTION`** with slip-rate and contact-pressure dependence
//!   (`abaqus_friction_<quantity>.inp`): `*SURFACE INTERACTION` and `*FRICTION` keyword lines,
//!   then one data line per grid point, `μ, slip rate, contact pressure` (the order of the
//!   keyword's data lines); the slip rate, the first independent variable, ascends within a block
//!   of one pressure, and the pressure blocks ascend. Abaqus holds tabular data constant outside
//!   their range; `**` lines are comments.

use std::path::{Path, PathBuf};

use super::sweep::{self, same_value, SweepPoint};
use crate::contact::table::num;
pub use crate::contact::table::{FrictionTable, Quantity, CSV_FILE};
use crate::output::write_atomic;

pub fn moose_file(q: Quantity) -> String {
    format!("moose_mu_{}.csv", q.name())
}

pub fn abaqus_file(q: Quantity) -> String {
    format!("abaqus_friction_{}.inp", q.name())
}

impl FrictionTable {
    /// The table of the sweep in folder `dir` (its `sweep.csv`, with `grid.toml` naming the grid
    /// and `failures.txt` the reasons of failed points). Every grid point must have a μ: an
    /// incomplete grid is an error that names the missing points.
    pub fn from_sweep(dir: &Path) -> Result<FrictionTable, String> {
        let csv = dir.join(sweep::SWEEP_CSV);
        if !csv.exists() {
            return Err(format!(
                "{}: no such file (is {} a folder written by `rubberfric sweep`?)",
                csv.display(),
                dir.display()
            ));
        }
        let points = sweep::read_points(dir)?;
        // The line of each point in sweep.csv (its non-empty lines after the header).
        let lines: Vec<usize> = std::fs::read_to_string(&csv)
            .map(|t| {
                t.lines()
                    .enumerate()
                    .skip(1)
                    .filter(|(_, l)| !l.trim().is_empty())
                    .map(|(k, _)| k + 1)
                    .collect()
            })
            .unwrap_or_default();
        let line = |j: usize| lines.get(j).copied().unwrap_or(j + 2);
        for (j, r) in points.iter().enumerate() {
            if let Some(i) = points[..j].iter().position(|q| {
                same_value(q.pressure, r.pressure)
                    && same_value(q.velocity, r.velocity)
                    && match (q.temperature, r.temperature) {
                        (Some(a), Some(b)) => same_value(a, b),
                        (a, b) => a.is_none() && b.is_none(),
                    }
            }) {
                return Err(format!(
                    "{} line {}: duplicate row: p = {:e}, v = {:e} is also on line {} (a sweep \
                     lists each point once; remove one of the rows or rerun the point with \
                     `rubberfric sweep --resume`)",
                    csv.display(),
                    line(j),
                    r.pressure,
                    r.velocity,
                    line(i)
                ));
            }
        }
        let grid = sweep::read_grid(dir)?;
        let temperatures = grid.as_ref().map_or(0, |g| g.temperatures.len());
        if temperatures > 0 || points.iter().any(|r| r.temperature.is_some()) {
            return Err(format!(
                "{}: the sweep has a temperature axis ({} temperatures); a friction table is μ(p, v) at one                  temperature: run `rubberfric sweep` once per temperature (the scene's [material] temperature)                  and tabulate each",
                csv.display(),
                temperatures
            ));
        }
        let (mut pressures, mut velocities) = match grid {
            Some(g) => (g.pressures, g.velocities),
            None => {
                let distinct = |f: fn(&SweepPoint) -> f64| {
                    let mut v: Vec<f64> = Vec::new();
                    for x in points.iter().map(f) {
                        if !v.iter().any(|&y| same_value(x, y)) {
                            v.push(x);
                        }
                    }
                    v
                };
                (distinct(|r| r.pressure), distinct(|r| r.velocity))
            }
        };
        pressures.sort_by(f64::total_cmp);
        velocities.sort_by(f64::total_cmp);
        pressures.dedup_by(|a, b| same_value(*a, *b));
        velocities.dedup_by(|a, b| same_value(*a, *b));
        let failures = read_failures(dir);
        let (mut mean, mut steady, mut uncertainty) = (Vec::new(), Vec::new(), Vec::new());
        let mut missing = Vec::new();
        for &p in &pressures {
            for &v in &velocities {
                let index = points
                    .iter()
                    .rposition(|r| same_value(r.pressure, p) && same_value(r.velocity, v));
                let row = index.map(|j| &points[j]);
                match row.and_then(|r| r.mu.map(|m| (r, m))) {
                    Some((r, m)) => {
                        let j = index.expect("a row");
                        for (name, mu) in [
                            ("mu_mean", Some(m)),
                            ("mu_steady_estimate", r.mu_steady_estimate),
                        ] {
                            let Some(mu) = mu else { continue };
                            if !(mu.is_finite()
                                && (0.0..=crate::contact::table::MU_MAX).contains(&mu))
                            {
                                return Err(format!(
                                    "{} line {}: `{name}` = {} at p = {p:e}, v = {v:e} is \
                                     outside 0 ≤ μ ≤ {} (a friction coefficient is finite, not \
                                     negative, and one above {} is a unit or column mistake)",
                                    csv.display(),
                                    line(j),
                                    crate::contact::table::shown(mu),
                                    crate::contact::table::MU_MAX,
                                    crate::contact::table::MU_MAX
                                ));
                            }
                        }
                        mean.push(m);
                        steady.push(r.mu_steady_estimate.unwrap_or(m));
                        uncertainty.push(r.mu_uncertainty.unwrap_or(f64::NAN));
                    }
                    None => {
                        let why = match (
                            row,
                            failures
                                .iter()
                                .find(|f| same_value(f.0, p) && same_value(f.1, v)),
                        ) {
                            (Some(_), _) => "no whole period of sliding, so no mu".to_string(),
                            (None, Some(f)) => format!("failed: {}", crate::scene::echo(&f.2)),
                            (None, None) => "not run".to_string(),
                        };
                        missing.push(format!("p = {p:e}, v = {v:e} ({why})"));
                    }
                }
            }
        }
        if !missing.is_empty() {
            let shown: Vec<&str> = missing.iter().take(20).map(String::as_str).collect();
            return Err(format!(
                "{}: the grid of {} pressures × {} velocities lacks {} point{}:\n  {}{}\n\
                 finish the sweep with `rubberfric sweep --resume --out {}`",
                csv.display(),
                pressures.len(),
                velocities.len(),
                missing.len(),
                if missing.len() == 1 { "" } else { "s" },
                shown.join("\n  "),
                if missing.len() > shown.len() {
                    "\n  …"
                } else {
                    ""
                },
                dir.display()
            ));
        }
        FrictionTable::new(pressures, velocities, mean, steady, uncertainty)
            .map_err(|e| format!("{}: {e}", csv.display()))
    }

    /// The MOOSE `PiecewiseBilinear` data file of `q`: x = velocity, y = pressure.
    pub fn to_moose(&self, q: Quantity) -> String {
        let mut s: String = self
            .velocities
            .iter()
            .map(|&v| num(v))
            .collect::<Vec<_>>()
            .join(",");
        s.push('\n');
        for (ip, &p) in self.pressures.iter().enumerate() {
            let row: Vec<String> = (0..self.velocities.len())
                .map(|iv| num(self.at(q, ip, iv)))
                .collect();
            s.push_str(&format!("{},{}\n", num(p), row.join(",")));
        }
        s
    }

    /// The Abaqus `*FRICTION` table of `q` (mean or steady) under `*SURFACE INTERACTION,
    /// NAME=name`; `comments` go first as `**` lines, then the uncertainty of every point.
    pub fn to_abaqus(&self, q: Quantity, name: &str, comments: &[String]) -> String {
        let mut s = String::new();
        for c in comments {
            s.push_str(&format!("** {c}\n"));
        }
        s.push_str("** data lines: friction coefficient, slip rate, contact pressure;\n");
        s.push_str("** slip rate ascending within each contact pressure, pressures ascending\n");
        s.push_str(&format!("*SURFACE INTERACTION, NAME={name}\n*FRICTION\n"));
        for (ip, &p) in self.pressures.iter().enumerate() {
            for (iv, &v) in self.velocities.iter().enumerate() {
                s.push_str(&format!(
                    "{}, {}, {}\n",
                    num(self.at(q, ip, iv)),
                    num(v),
                    num(p)
                ));
            }
        }
        s.push_str(
            "** uncertainty of the friction coefficient (slip rate, contact pressure: value):\n",
        );
        for k in 0..self.uncertainty.len() {
            let (p, v) = self.point(k);
            let u = self.uncertainty[k];
            s.push_str(&format!(
                "**   {}, {}: {}\n",
                num(v),
                num(p),
                if u.is_finite() {
                    num(u)
                } else {
                    "unknown (a steady solve or a single sliding period has no transient \
                     uncertainty)"
                        .to_string()
                }
            ));
        }
        s
    }

    /// Writes every layout into `dir`: the CSV (its axes with the `units`' labels, when given),
    /// a MOOSE file per quantity (the uncertainty only where every point has one), an Abaqus file
    /// for the mean and the steady estimate. Returns the files written.
    pub fn write_all(
        &self,
        dir: &Path,
        comments: &[String],
        units: Option<&crate::scene::Units>,
    ) -> Result<Vec<PathBuf>, String> {
        let mut written = Vec::new();
        let mut put = |name: String, text: String| -> Result<(), String> {
            let path = dir.join(name);
            write_atomic(&path, text.as_bytes())
                .map_err(|e| format!("writing {}: {e}", path.display()))?;
            written.push(path);
            Ok(())
        };
        let velocity = units.map(|u| format!("{}/{}", u.length, u.time));
        let labels = units
            .zip(velocity.as_deref())
            .map(|(u, v)| (u.stress.as_str(), v));
        put(CSV_FILE.to_string(), self.to_csv_with(labels))?;
        for q in Quantity::ALL {
            if self.values(q).iter().all(|x| x.is_finite()) {
                put(moose_file(q), self.to_moose(q))?;
            }
        }
        for q in [Quantity::Mean, Quantity::Steady] {
            let mut c = comments.to_vec();
            c.push(format!("mu: {}", match q {
                Quantity::Mean => "the last whole period's mean <F_T>/<F_N>",
                _ => "the steady estimate (extrapolated period averages; the period mean where none)",
            }));
            put(
                abaqus_file(q),
                self.to_abaqus(q, &format!("RUBBERFRIC_{}", q.name().to_uppercase()), &c),
            )?;
        }
        Ok(written)
    }
}

/// `n` values from the first to the last of `axis`, log-uniform (uniform where the axis starts at
/// zero or below); the one value of a single-valued axis.
fn resampled_axis(axis: &[f64], n: usize) -> Vec<f64> {
    let (first, last) = (axis[0], axis[axis.len() - 1]);
    if axis.len() == 1 {
        return vec![first];
    }
    let mut out: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            if first > 0.0 {
                (first.ln() + t * (last.ln() - first.ln())).exp()
            } else {
                first + t * (last - first)
            }
        })
        .collect();
    // The grid's ends exactly.
    out[0] = first;
    out[n - 1] = last;
    out
}

impl FrictionTable {
    /// The table on `n` pressures × `n` velocities, log-uniform from the first to the last of
    /// each axis (uniform where it starts at zero), by the interpolation the library uses
    /// ([`FrictionTable::interpolate`], bilinear in `(p, ln v)`): a finer grid for macro codes
    /// that interpolate linearly in `v`.
    pub fn resampled(&self, n: usize) -> Result<FrictionTable, String> {
        if n < 2 {
            return Err(format!(
                "--resample {n}: expected at least 2 points per axis"
            ));
        }
        let pressures = resampled_axis(&self.pressures, n);
        let velocities = resampled_axis(&self.velocities, n);
        let mut values = [Vec::new(), Vec::new(), Vec::new()];
        for &p in &pressures {
            for &v in &velocities {
                for (k, q) in [Quantity::Mean, Quantity::Steady, Quantity::Uncertainty]
                    .into_iter()
                    .enumerate()
                {
                    values[k].push(self.interpolate(q, p, v));
                }
            }
        }
        let [mean, steady, uncertainty] = values;
        FrictionTable::new(pressures, velocities, mean, steady, uncertainty)
    }
}

/// Reads a MOOSE `PiecewiseBilinear` data file: `(x axis, y axis, z row-major by y)`.
pub fn read_moose(path: &Path) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines().enumerate();
    let parse = |i: usize, l: &str| -> Result<Vec<f64>, String> {
        l.split(',')
            .map(|c| {
                c.trim().parse::<f64>().map_err(|_| {
                    format!(
                        "{} line {}: `{}` is not a number",
                        path.display(),
                        i + 1,
                        crate::scene::echo(c)
                    )
                })
            })
            .collect()
    };
    let (i, first) = lines
        .next()
        .ok_or_else(|| format!("{}: empty", path.display()))?;
    let x = parse(i, first)?;
    let (mut y, mut z) = (Vec::new(), Vec::new());
    for (i, l) in lines {
        let row = parse(i, l)?;
        if row.len() != x.len() + 1 {
            return Err(format!(
                "{} line {}: {} values, expected a y value and {} z values",
                path.display(),
                i + 1,
                row.len(),
                x.len()
            ));
        }
        y.push(row[0]);
        z.extend_from_slice(&row[1..]);
    }
    Ok((x, y, z))
}

/// Reads the data lines of the first `*FRICTION` keyword of an Abaqus input file:
/// `[μ, slip rate, contact pressure]` per line (comments `**` skipped, the table ends at the next
/// keyword).
pub fn read_abaqus(path: &Path) -> Result<Vec<[f64; 3]>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    let mut inside = false;
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with("**") || l.is_empty() {
            continue;
        }
        if l.starts_with('*') {
            if inside {
                break;
            }
            inside = l.to_uppercase().starts_with("*FRICTION");
            continue;
        }
        if inside {
            let cells: Vec<f64> = l
                .split(',')
                .map(|c| c.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    format!(
                        "{} line {}: not a data line of numbers",
                        path.display(),
                        i + 1
                    )
                })?;
            let [mu, rate, p] = cells[..] else {
                return Err(format!(
                    "{} line {}: {} values, expected friction coefficient, slip rate, contact pressure",
                    path.display(),
                    i + 1,
                    cells.len()
                ));
            };
            rows.push([mu, rate, p]);
        }
    }
    if rows.is_empty() {
        return Err(format!("{}: no *FRICTION data lines", path.display()));
    }
    Ok(rows)
}

/// The failed points of a sweep folder (`failures.txt`: `p = P, v = V: reason`); none when the
/// file is absent or a line does not read.
fn read_failures(dir: &Path) -> Vec<(f64, f64, String)> {
    let Ok(text) = std::fs::read_to_string(dir.join(sweep::FAILURES_FILE)) else {
        return Vec::new();
    };
    text.lines()
        .filter_map(|l| {
            let rest = l.strip_prefix("p = ")?;
            let (p, rest) = rest.split_once(", v = ")?;
            let (v, reason) = rest.split_once(": ")?;
            Some((p.parse().ok()?, v.parse().ok()?, reason.to_string()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resampled_table_is_log_uniform_and_keeps_a_law_linear_in_p_and_log_v() {
        let t = linear_table();
        let r = t.resampled(5).unwrap();
        assert_eq!(r.pressures.len(), 5);
        assert_eq!((r.velocities[0], r.velocities[4]), (0.1, 100.0));
        let ratios: Vec<f64> = r.velocities.windows(2).map(|w| w[1] / w[0]).collect();
        assert!(
            ratios.iter().all(|q| (q / ratios[0] - 1.0).abs() < 1e-12),
            "{ratios:?}"
        );
        let f = |p: f64, v: f64| 0.1 + 0.02 * p - 0.01 * f64::ln(v);
        for (ip, &p) in r.pressures.iter().enumerate() {
            for (iv, &v) in r.velocities.iter().enumerate() {
                // Linear in p between grid pressures only where the table is: within 1e-12 at
                // the original pressures' span (0.5 … 2, itself linear in p).
                assert!((r.at(Quantity::Mean, ip, iv) - f(p, v)).abs() < 1e-12);
            }
        }
        assert!(t.resampled(1).is_err());
    }

    /// μ = 0.1 + 0.02 p − 0.01 ln v: linear in (p, ln v), so the interpolation reproduces it.
    fn linear_table() -> FrictionTable {
        let pressures = vec![0.5, 1.0, 2.0];
        let velocities = vec![0.1, 1.0, 10.0, 100.0];
        let f = |p: f64, v: f64| 0.1 + 0.02 * p - 0.01 * f64::ln(v);
        let mut mean = Vec::new();
        for &p in &pressures {
            for &v in &velocities {
                mean.push(f(p, v));
            }
        }
        let steady: Vec<f64> = mean.iter().map(|m| m + 0.001).collect();
        let unc = vec![1e-4; mean.len()];
        FrictionTable::new(pressures, velocities, mean, steady, unc).unwrap()
    }

    #[test]
    fn interpolation_is_exact_at_the_grid_and_for_a_law_linear_in_p_and_log_v() {
        let t = linear_table();
        for (ip, &p) in t.pressures.iter().enumerate() {
            for (iv, &v) in t.velocities.iter().enumerate() {
                assert_eq!(
                    t.interpolate(Quantity::Mean, p, v),
                    t.at(Quantity::Mean, ip, iv)
                );
            }
        }
        let f = |p: f64, v: f64| 0.1 + 0.02 * p - 0.01 * f64::ln(v);
        for (p, v) in [(0.7, 0.3), (1.5, 31.6), (1.99, 99.0), (0.51, 0.11)] {
            let got = t.interpolate(Quantity::Mean, p, v);
            assert!(
                (got - f(p, v)).abs() < 1e-14,
                "p = {p}, v = {v}: {got} against {}",
                f(p, v)
            );
            assert!((t.mu(p, v) - f(p, v) - 0.001).abs() < 1e-14);
        }
        // Constant beyond the edges.
        assert_eq!(
            t.interpolate(Quantity::Mean, 0.1, 0.01),
            t.at(Quantity::Mean, 0, 0)
        );
        assert_eq!(
            t.interpolate(Quantity::Mean, 5.0, 1e6),
            t.at(Quantity::Mean, 2, 3)
        );
        assert_eq!(
            t.interpolate(Quantity::Mean, 1.0, 1e6),
            t.at(Quantity::Mean, 1, 3)
        );
    }

    #[test]
    fn every_layout_reads_back_to_the_same_numbers() {
        let t = linear_table();
        let dir = std::env::temp_dir().join(format!("rubberfric-table-{}", std::process::id()));
        let written = t.write_all(&dir, &["test".into()], None).unwrap();
        assert_eq!(written.len(), 6, "{written:?}");
        assert_eq!(FrictionTable::read(&dir.join(CSV_FILE)).unwrap(), t);
        // With units the axes name them, and the table reads back the same.
        let units = crate::scene::Units {
            length: "mm".into(),
            stress: "MPa".into(),
            time: "s".into(),
        };
        let with_units = dir.join("with-units");
        t.write_all(&with_units, &[], Some(&units)).unwrap();
        let text = std::fs::read_to_string(with_units.join(CSV_FILE)).unwrap();
        assert!(
            text.starts_with("pressure [MPa],velocity [mm/s],mu_mean,mu_steady,mu_uncertainty\n"),
            "{text}"
        );
        assert_eq!(FrictionTable::read(&with_units.join(CSV_FILE)).unwrap(), t);
        for q in Quantity::ALL {
            let (x, y, z) = read_moose(&dir.join(moose_file(q))).unwrap();
            assert_eq!(
                (x.as_slice(), y.as_slice(), z.as_slice()),
                (&t.velocities[..], &t.pressures[..], t.values(q))
            );
        }
        for q in [Quantity::Mean, Quantity::Steady] {
            let rows = read_abaqus(&dir.join(abaqus_file(q))).unwrap();
            let expected: Vec<[f64; 3]> = (0..t.mean.len())
                .map(|k| {
                    let (p, v) = t.point(k);
                    [t.values(q)[k], v, p]
                })
                .collect();
            assert_eq!(rows, expected);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_broken_grid_is_refused() {
        let t = linear_table();
        let dir = std::env::temp_dir().join(format!("rubberfric-table-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut text: Vec<String> = t.to_csv().lines().map(String::from).collect();
        text.remove(3);
        std::fs::write(dir.join(CSV_FILE), text.join("\n")).unwrap();
        let e = FrictionTable::read(&dir.join(CSV_FILE)).unwrap_err();
        assert!(e.contains("breaks the grid"), "{e}");
        assert!(FrictionTable::new(
            vec![1.0, 0.5],
            vec![1.0],
            vec![0.1; 2],
            vec![0.1; 2],
            vec![0.0; 2]
        )
        .unwrap_err()
        .contains("do not strictly ascend"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn slopes_match_finite_differences_inside_and_vanish_beyond_the_edges() {
        let t = linear_table();
        for (p, v) in [(0.7, 0.3), (1.5, 31.6), (0.6, 2.0), (1.2, 0.5)] {
            let (mu, dp, dv) = t.mu_with_slopes(p, v);
            assert_eq!(mu, t.mu(p, v));
            let hp = 1e-6;
            let fd_p = (t.mu(p + hp, v) - t.mu(p - hp, v)) / (2.0 * hp);
            let hv = 1e-6 * v;
            let fd_v = (t.mu(p, v + hv) - t.mu(p, v - hv)) / (2.0 * hv);
            assert!(
                (dp - fd_p).abs() < 1e-8,
                "p = {p}, v = {v}: {dp} against {fd_p}"
            );
            assert!(
                (dv - fd_v).abs() < 1e-8 * (1.0 + fd_v.abs()),
                "{dv} against {fd_v}"
            );
            // The law is linear in (p, ln v): the slopes are the exact ones.
            assert!((dp - 0.02).abs() < 1e-12 && (dv + 0.01 / v).abs() < 1e-12);
        }
        assert_eq!(t.mu_with_slopes(0.1, 0.3).1, 0.0);
        assert_eq!(t.mu_with_slopes(0.7, 1e6).2, 0.0);
        assert_eq!(t.range(), ([0.5, 2.0], [0.1, 100.0]));
    }

    /// A grid point missing from the CSV, or an axis that does not ascend, stops the read with
    /// an error naming the file.
    #[test]
    fn tables_with_holes_or_non_monotone_axes_are_refused_by_name() {
        let t = linear_table();
        let dir =
            std::env::temp_dir().join(format!("rubberfric-table-holes-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let lines: Vec<String> = t.to_csv().lines().map(String::from).collect();
        // A hole at the last grid point.
        let file = dir.join("hole.csv");
        std::fs::write(&file, lines[..lines.len() - 1].join("\n")).unwrap();
        let e = FrictionTable::read(&file).unwrap_err();
        assert!(
            e.contains("hole.csv") && e.contains("rows for 3 pressures"),
            "{e}"
        );
        // An empty cell.
        let file = dir.join("empty.csv");
        let mut holed = lines.clone();
        let cells: Vec<&str> = lines[2].split(',').collect();
        holed[2] = format!("{},{},{},,{}", cells[0], cells[1], cells[2], cells[4]);
        std::fs::write(&file, holed.join("\n")).unwrap();
        let e = FrictionTable::read(&file).unwrap_err();
        assert!(e.contains("empty.csv") && e.contains("mu_steady"), "{e}");
        // A NaN value.
        let file = dir.join("nan.csv");
        let mut nan = lines.clone();
        nan[2] = format!("{},{},{},NaN,{}", cells[0], cells[1], cells[2], cells[4]);
        std::fs::write(&file, nan.join("\n")).unwrap();
        let e = FrictionTable::read(&file).unwrap_err();
        assert!(
            e.contains("nan.csv") && e.contains("not a finite number"),
            "{e}"
        );
        // Velocities descending within each pressure.
        let file = dir.join("descending.csv");
        let mut rows = vec![lines[0].clone()];
        for block in lines[1..].chunks(4) {
            rows.extend(block.iter().rev().cloned());
        }
        std::fs::write(&file, rows.join("\n")).unwrap();
        let e = FrictionTable::read(&file).unwrap_err();
        assert!(
            e.contains("descending.csv") && e.contains("do not strictly ascend"),
            "{e}"
        );
        // Pressures not ascending.
        let file = dir.join("pressures.csv");
        let mut rows = vec![lines[0].clone()];
        for block in lines[1..].chunks(4).rev() {
            rows.extend(block.iter().cloned());
        }
        std::fs::write(&file, rows.join("\n")).unwrap();
        let e = FrictionTable::read(&file).unwrap_err();
        assert!(
            e.contains("pressures.csv") && e.contains("do not strictly ascend"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
