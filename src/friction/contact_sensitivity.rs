//! The contact-tolerance term of μ's error budget for the augmented Lagrangian, measured from the
//! run's own Uzawa iterates (docs/theory.md §10.4, docs/error-budget.md).
//!
//! A converged augmented-Lagrangian step leaves the weighted penetration
//! `P = Σ_A ⟨−g̃_A⟩` (active nodes; an area in 2D, a volume in 3D) below its tolerance, not zero.
//! Each Uzawa update of a step moves the state towards the exact constraint along (asymptotically)
//! one mode, so the forces change in proportion to the penetration: between the last two Uzawa
//! iterates of a step `ΔF = s ΔP`. The slopes `s_T`, `s_N` of the tangential and normal force are
//! fitted through the origin over the pairs of the last period, `s = Σ ΔF ΔP / Σ ΔP²` (over all
//! sliding steps when no step of the last period made an update), and every step of the last
//! period is extrapolated to zero penetration, `F* = F − s P`. The term is the relative error of
//! the period mean, `μ/μ* − 1` with `μ* = Σ F_T* / Σ F_N*` — the sign convention of the other
//! terms (computed against exact).
//!
//! The slope is that of the step's own Newton problem, at its committed history: it holds the
//! viscous branches at their algorithmic (nearly glassy) stiffness for the change of one step,
//! while the exact-constraint solution differs along the whole history. How far apart the two are
//! is measured, not assumed (docs/error-budget.md: the term against μ at the exact constraint).

/// The state of one Uzawa iterate of a step (after its converged Newton solve).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UzawaIterate {
    /// Tangential (x) and normal (y) contact force.
    pub force: [f64; 2],
    /// The weighted penetration `Σ_A ⟨−g̃_A⟩` over the active nodes.
    pub penetration: f64,
}

/// The final Uzawa iterate of an output step and the one before it (none when the first solve
/// already met the tolerance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepTrace {
    pub last: UzawaIterate,
    pub previous: Option<UzawaIterate>,
}

/// The measured contact term.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactEstimate {
    /// `μ/μ* − 1` over the steps used.
    pub relative: f64,
    /// The slopes `dF_T/dP`, `dF_N/dP`.
    pub slopes: [f64; 2],
    /// Pairs of iterates the slopes were fitted to, and whether they came from the last period.
    pub pairs: usize,
    pub from_last_period: bool,
    /// The mean weighted penetration over the steps, and the steps.
    pub mean_penetration: f64,
    pub steps: usize,
}

/// Slopes through the origin `Σ ΔF ΔP / Σ ΔP²` of the pairs of `traces`, with their count
/// (`None` without a pair of distinct penetrations).
fn slopes<'t>(traces: impl Iterator<Item = &'t StepTrace>) -> Option<([f64; 2], usize)> {
    let (mut ft, mut fn_, mut pp, mut n) = (0.0, 0.0, 0.0, 0usize);
    for t in traces {
        if let Some(prev) = t.previous {
            let dp = t.last.penetration - prev.penetration;
            ft += (t.last.force[0] - prev.force[0]) * dp;
            fn_ += (t.last.force[1] - prev.force[1]) * dp;
            pp += dp * dp;
            n += 1;
        }
    }
    (pp > 0.0).then(|| ([ft / pp, fn_ / pp], n))
}

/// The contact term from the traces of the sliding steps (`sliding`, in order) and the number of
/// steps of the last period (`period`); `None` when no Uzawa update in the sliding phase changed
/// the penetration (then nothing is measured).
pub fn estimate(sliding: &[StepTrace], period: usize) -> Option<ContactEstimate> {
    if sliding.is_empty() || period == 0 {
        return None;
    }
    let last = &sliding[sliding.len().saturating_sub(period)..];
    let (slopes, pairs, from_last_period) = match slopes(last.iter()) {
        Some((s, n)) => (s, n, true),
        None => {
            let (s, n) = slopes(sliding.iter())?;
            (s, n, false)
        }
    };
    let (mut t, mut n, mut t_star, mut n_star, mut p) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for s in last {
        t += s.last.force[0];
        n += s.last.force[1];
        t_star += s.last.force[0] - slopes[0] * s.last.penetration;
        n_star += s.last.force[1] - slopes[1] * s.last.penetration;
        p += s.last.penetration;
    }
    let relative = (t / n) / (t_star / n_star) - 1.0;
    relative.is_finite().then(|| ContactEstimate {
        relative,
        slopes,
        pairs,
        from_last_period,
        mean_penetration: p / last.len() as f64,
        steps: last.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iterate(t: f64, n: f64, p: f64) -> UzawaIterate {
        UzawaIterate {
            force: [t, n],
            penetration: p,
        }
    }

    /// Forces linear in the penetration, `F = F* + s P`, with Uzawa iterates at a geometric
    /// sequence of penetrations: the estimate recovers the slopes and the exact μ*.
    #[test]
    fn forces_linear_in_the_penetration_are_extrapolated_exactly() {
        let (st, sn) = (-3.0, 0.5);
        let traces: Vec<StepTrace> = (0..12)
            .map(|k| {
                let (t0, n0) = (0.06 + 0.01 * (k as f64).sin(), 1.0);
                let p = 1e-4 * (1.0 + 0.3 * k as f64);
                let at = |p: f64| iterate(t0 + st * p, n0 + sn * p, p);
                StepTrace {
                    last: at(p),
                    previous: (k % 3 != 0).then(|| at(4.0 * p)),
                }
            })
            .collect();
        let e = estimate(&traces, 6).unwrap();
        assert!((e.slopes[0] - st).abs() < 1e-9 && (e.slopes[1] - sn).abs() < 1e-9);
        assert!(e.from_last_period);
        let last = &traces[6..];
        let mu: f64 = last.iter().map(|s| s.last.force[0]).sum::<f64>()
            / last.iter().map(|s| s.last.force[1]).sum::<f64>();
        let exact: f64 = last
            .iter()
            .map(|s| s.last.force[0] - st * s.last.penetration)
            .sum::<f64>()
            / last
                .iter()
                .map(|s| s.last.force[1] - sn * s.last.penetration)
                .sum::<f64>();
        assert!((e.relative - (mu / exact - 1.0)).abs() < 1e-12, "{e:?}");
        assert!(e.relative < 0.0, "a negative slope lowers μ: {e:?}");
    }

    #[test]
    fn slopes_come_from_earlier_periods_when_the_last_made_no_update() {
        let mut traces: Vec<StepTrace> = (0..4)
            .map(|_| StepTrace {
                last: iterate(0.0998, 1.0, 1e-4),
                previous: Some(iterate(0.1004, 1.0, 4e-4)),
            })
            .collect();
        traces.extend((0..4).map(|_| StepTrace {
            last: iterate(0.0998, 1.0, 1e-4),
            previous: None,
        }));
        let e = estimate(&traces, 4).unwrap();
        assert!(!e.from_last_period);
        assert!((e.slopes[0] - 2.0).abs() < 1e-9, "{e:?}");
        // F_T* = 0.0998 − 2·1e-4 = 0.0996; μ = 0.0998.
        assert!((e.relative - (0.0998 / 0.0996 - 1.0)).abs() < 1e-12);
        // Without any update nothing is measured.
        let none: Vec<StepTrace> = traces[4..].to_vec();
        assert_eq!(estimate(&none, 4), None);
        assert_eq!(estimate(&[], 4), None);
    }
}
