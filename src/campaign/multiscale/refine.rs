//! The adaptive pressure axis of a scale's table (docs/theory.md §19, "Adaptive tables").
//!
//! A table starts on `multiscale.table_pressures` pressures log-spaced over its range. Each
//! interval between neighbouring pressures is tested at its midpoint in `ln p`: the RVE is run
//! there at every velocity, and the table's interpolant without that point
//! ([`Interpolation::MonotoneCubic`] of `μ·p`) is compared with the run. The difference,
//! relative to `μ·p` of the run, is the interval's interpolation error; where its largest value
//! over the velocities exceeds `multiscale.table_tolerance` both halves are tested in turn. The
//! midpoint joins the table either way (it has been run), so the error kept for an accepted
//! interval is that of the coarser interpolant: an upper estimate for the final one. The
//! refinement stops at `multiscale.max_table_pressures`.
//!
//! [`AdaptiveAxis`] keeps the pressures, the μ rows and the state of every interval; the driver
//! runs the points it asks for (one list per round, independent of each other) and hands the
//! rows back.

use crate::contact::table::{FrictionTable, Interpolation, Quantity};

/// What is known about one interval of the axis.
#[derive(Clone, Debug, PartialEq)]
pub enum Interval {
    /// Not tested; with the largest error of the interval it was split from, if any.
    Pending(Option<f64>),
    /// Tested (or split from a tested interval within tolerance): the signed relative error of
    /// the interpolant at the midpoint, per velocity (interpolant against run).
    Estimated(Vec<f64>),
}

/// A table's pressure axis under refinement, with μ at every pressure × velocity.
#[derive(Clone, Debug)]
pub struct AdaptiveAxis {
    pub velocities: Vec<f64>,
    /// Ascending pressures and, per pressure, μ at every velocity.
    pub rows: Vec<(f64, Vec<f64>)>,
    /// `intervals[i]` lies between `rows[i]` and `rows[i + 1]`.
    pub intervals: Vec<Interval>,
    pub tolerance: f64,
    pub max_pressures: usize,
}

/// The midpoint of `[a, b]` in `ln p`.
pub fn log_midpoint(a: f64, b: f64) -> f64 {
    (a * b).sqrt()
}

impl AdaptiveAxis {
    /// The axis of the rows `rows` (ascending pressures), every interval untested.
    pub fn new(
        velocities: Vec<f64>,
        rows: Vec<(f64, Vec<f64>)>,
        tolerance: f64,
        max_pressures: usize,
    ) -> AdaptiveAxis {
        let n = rows.len().saturating_sub(1);
        AdaptiveAxis {
            velocities,
            rows,
            intervals: vec![Interval::Pending(None); n],
            tolerance,
            max_pressures,
        }
    }

    pub fn pressures(&self) -> Vec<f64> {
        self.rows.iter().map(|r| r.0).collect()
    }

    /// The table of the rows, interpolated by the monotone cubic.
    pub fn table(&self) -> Result<FrictionTable, String> {
        let mu: Vec<f64> = self.rows.iter().flat_map(|r| r.1.iter().copied()).collect();
        FrictionTable::new(
            self.pressures(),
            self.velocities.clone(),
            mu.clone(),
            mu,
            vec![f64::NAN; self.rows.len() * self.velocities.len()],
        )?
        .with_interpolation(Interpolation::MonotoneCubic)
    }

    /// The midpoints to run next: those of the untested intervals, the ones split from the
    /// largest errors first, as many as `max_pressures` leaves room for.
    pub fn next_midpoints(&self) -> Vec<f64> {
        let room = self.max_pressures.saturating_sub(self.rows.len());
        let mut pending: Vec<(usize, f64)> = self
            .intervals
            .iter()
            .enumerate()
            .filter_map(|(i, s)| match s {
                Interval::Pending(parent) => Some((i, parent.unwrap_or(f64::INFINITY))),
                Interval::Estimated(_) => None,
            })
            .collect();
        pending.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        pending.truncate(room);
        let mut mids: Vec<f64> = pending
            .iter()
            .map(|&(i, _)| log_midpoint(self.rows[i].0, self.rows[i + 1].0))
            .collect();
        mids.sort_by(f64::total_cmp);
        mids
    }

    /// Inserts the runs at midpoints of this round (`(p, μ per velocity)`, each the midpoint of
    /// an interval of the current axis): each is compared with the interpolant of the axis as it
    /// was before the round, then joins it.
    pub fn insert_midpoints(&mut self, runs: Vec<(f64, Vec<f64>)>) -> Result<(), String> {
        let table = self.table()?;
        let mut tested = Vec::new();
        for (p, mu) in runs {
            let i = self
                .rows
                .windows(2)
                .position(|w| w[0].0 < p && p < w[1].0)
                .ok_or_else(|| format!("the pressure {p:e} is not inside an interval"))?;
            let errors: Vec<f64> = self
                .velocities
                .iter()
                .zip(&mu)
                .map(|(&v, &m)| {
                    let i = table.interpolate(Quantity::Steady, p, v);
                    (i - m) / m.abs().max(f64::MIN_POSITIVE)
                })
                .collect();
            tested.push((self.rows[i].0, p, mu, errors));
        }
        for (left, p, mu, errors) in tested {
            let i = self
                .rows
                .iter()
                .position(|r| r.0 == left)
                .expect("the interval's left end");
            let worst = errors.iter().fold(0.0f64, |a, e| a.max(e.abs()));
            let half = if worst <= self.tolerance {
                Interval::Estimated(errors)
            } else {
                Interval::Pending(Some(worst))
            };
            self.rows.insert(i + 1, (p, mu));
            self.intervals[i] = half.clone();
            self.intervals.insert(i + 1, half);
        }
        Ok(())
    }

    /// Adds a row beyond an end of the axis (its interval untested).
    pub fn extend(&mut self, p: f64, mu: Vec<f64>) {
        if p < self.rows[0].0 {
            self.rows.insert(0, (p, mu));
            self.intervals.insert(0, Interval::Pending(None));
        } else if p > self.rows[self.rows.len() - 1].0 {
            self.rows.push((p, mu));
            self.intervals.push(Interval::Pending(None));
        }
    }

    /// The interpolation error at `(p, v)`: that of the interval holding `p` (of the end
    /// interval beyond the axis), linear in `ln v` between the velocities; `None` where the
    /// interval has no estimate.
    pub fn error_at(&self, p: f64, v: f64) -> Option<f64> {
        if self.intervals.is_empty() {
            return Some(0.0);
        }
        let i = self
            .rows
            .windows(2)
            .position(|w| p < w[1].0)
            .unwrap_or(self.intervals.len() - 1);
        match &self.intervals[i] {
            Interval::Estimated(e) => Some(along_log(&self.velocities, e, v)),
            Interval::Pending(Some(worst)) => Some(*worst),
            Interval::Pending(None) => None,
        }
    }

    /// The largest interpolation error estimated over the axis, and whether every interval
    /// met the tolerance.
    pub fn worst(&self) -> (f64, bool) {
        let mut worst = 0.0f64;
        let mut met = true;
        for s in &self.intervals {
            match s {
                Interval::Estimated(e) => {
                    worst = e.iter().fold(worst, |a, x| a.max(x.abs()));
                }
                Interval::Pending(parent) => {
                    met = false;
                    if let Some(w) = parent {
                        worst = worst.max(*w);
                    }
                }
            }
        }
        (worst, met)
    }
}

/// `values` (one per ascending positive `axis` value) at `x`, linear in `ln x`, held beyond
/// the ends.
pub fn along_log(axis: &[f64], values: &[f64], x: f64) -> f64 {
    let n = axis.len();
    if n == 1 || x <= axis[0] {
        return values[0];
    }
    if x >= axis[n - 1] {
        return values[n - 1];
    }
    let k = axis.partition_point(|&a| a <= x) - 1;
    let t = (x / axis[k]).ln() / (axis[k + 1] / axis[k]).ln();
    values[k] * (1.0 - t) + values[k + 1] * t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Refines `axis` against `law` until nothing is pending; returns the rounds.
    fn refine(axis: &mut AdaptiveAxis, law: &dyn Fn(f64, f64) -> f64) -> usize {
        let mut rounds = 0;
        loop {
            let mids = axis.next_midpoints();
            if mids.is_empty() {
                return rounds;
            }
            rounds += 1;
            let runs = mids
                .iter()
                .map(|&p| (p, axis.velocities.iter().map(|&v| law(p, v)).collect()))
                .collect();
            axis.insert_midpoints(runs).unwrap();
        }
    }

    fn start(law: &dyn Fn(f64, f64) -> f64, lo: f64, hi: f64, n: usize, tol: f64) -> AdaptiveAxis {
        let v = vec![0.1, 1.0];
        let rows = super::super::driver::log_spaced(lo, hi, n)
            .into_iter()
            .map(|p| (p, v.iter().map(|&v| law(p, v)).collect()))
            .collect();
        AdaptiveAxis::new(v, rows, tol, 64)
    }

    #[test]
    fn a_law_of_constant_friction_stress_needs_no_refinement() {
        // μ·p constant (linear full contact): the cubic of μ·p is exact, every midpoint passes.
        let law = |p: f64, v: f64| 0.02 * v.sqrt() / p;
        let mut axis = start(&law, 0.01, 10.0, 3, 1e-3);
        assert_eq!(refine(&mut axis, &law), 1);
        assert_eq!(axis.rows.len(), 5);
        let (worst, met) = axis.worst();
        assert!(met && worst < 1e-12, "{worst:e}");
    }

    #[test]
    fn refinement_goes_where_the_law_bends() {
        // μ·p steps up around p = 1 (a tanh in ln p over 0.2 … 5), flat far below and above.
        let law = |p: f64, _v: f64| (1e-3 + 0.05 * (1.0 + (2.0 * p.ln()).tanh())) / p;
        let mut axis = start(&law, 1e-3, 1e3, 3, 0.01);
        refine(&mut axis, &law);
        let (worst, met) = axis.worst();
        assert!(
            met && worst <= 0.01,
            "worst {worst:e}, {:?}",
            axis.pressures()
        );
        // Every added pressure but the first round's lies within the bend (0.1 … 10).
        let p = axis.pressures();
        let near = p.iter().filter(|&&x| (0.1..=10.0).contains(&x)).count();
        let far = p.iter().filter(|&&x| !(0.03..=30.0).contains(&x)).count();
        assert!(near > 2 * far, "pressures {p:?}");
        // The interpolant meets the tolerance between the final pressures too.
        let table = axis.table().unwrap();
        for k in 0..400 {
            let x = 1e-3 * 1e6f64.powf(k as f64 / 399.0);
            let e = table.interpolate(Quantity::Steady, x, 1.0) / law(x, 1.0) - 1.0;
            assert!(e.abs() < 0.01, "p = {x:e}: {e:e}");
        }
    }

    #[test]
    fn refinement_stops_at_the_largest_table() {
        let law = |p: f64, _v: f64| 0.1 * (1.0 + (5.0 * p.ln()).tanh());
        let mut axis = start(&law, 1e-3, 1e3, 3, 1e-6);
        axis.max_pressures = 6;
        refine(&mut axis, &law);
        assert_eq!(axis.rows.len(), 6);
        let (worst, met) = axis.worst();
        assert!(!met && worst > 1e-6);
        assert!(axis.error_at(1.0, 1.0).is_some());
    }

    #[test]
    fn errors_are_read_per_interval_and_velocity() {
        let mut axis = AdaptiveAxis::new(
            vec![1.0, 100.0],
            vec![(1.0, vec![1.0, 1.0]), (4.0, vec![1.0, 1.0])],
            0.1,
            10,
        );
        axis.intervals[0] = Interval::Estimated(vec![0.02, 0.04]);
        assert!((axis.error_at(2.0, 10.0).unwrap() - 0.03).abs() < 1e-15);
        assert_eq!(axis.error_at(9.0, 1.0), Some(0.02));
        assert!((along_log(&[1.0, 100.0], &[0.0, 2.0], 10.0) - 1.0).abs() < 1e-15);
    }
}
