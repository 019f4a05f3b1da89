//! Homogenization of the contact forces into a friction coefficient.
//!
//! `μ(t) = F_T(t)/F_N(t)` at every step, with `F_T` the force the surface exerts on the rubber in
//! the sliding direction and `F_N` the normal one. The homogenized coefficient of one period is
//! `μ̄ = ⟨F_T⟩/⟨F_N⟩`, the ratio of period averages (steps are uniform in time, so averages are
//! plain means over the period's steps, exact for the trapezoidal rule of a periodic signal).
//! Sliding is steady once two consecutive period averages differ by less than the tolerance
//! relative to the latest one.

/// One recorded sliding step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub normal_force: f64,
    pub tangential_force: f64,
}

/// Statistics of one whole period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodStats {
    /// `⟨F_T⟩/⟨F_N⟩`.
    pub mean: f64,
    /// Smallest and largest `μ(t)` of the period.
    pub min: f64,
    pub max: f64,
    /// Mean tangential force `⟨F_T⟩` (times the sliding distance λ: the energy dissipated).
    pub mean_tangential_force: f64,
    pub mean_normal_force: f64,
}

/// Statistics of a period's samples; `None` for an empty period.
pub fn period_stats(samples: &[Sample]) -> Option<PeriodStats> {
    if samples.is_empty() {
        return None;
    }
    let n = samples.len() as f64;
    let ft = samples.iter().map(|s| s.tangential_force).sum::<f64>() / n;
    let fn_ = samples.iter().map(|s| s.normal_force).sum::<f64>() / n;
    let mus = samples.iter().map(|s| s.tangential_force / s.normal_force);
    let (min, max) = mus.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| {
        (a.min(m), b.max(m))
    });
    Some(PeriodStats {
        mean: ft / fn_,
        min,
        max,
        mean_tangential_force: ft,
        mean_normal_force: fn_,
    })
}

/// Whether the latest period average agrees with the previous one within `tolerance` (relative,
/// with an absolute floor of `tolerance·scale` for coefficients near zero, `scale` the range of μ
/// over the latest period).
pub fn is_steady(previous: &PeriodStats, latest: &PeriodStats, tolerance: f64) -> bool {
    let scale = latest
        .mean
        .abs()
        .max(1e-3 * (latest.max - latest.min).abs())
        .max(1e-12);
    (latest.mean - previous.mean).abs() <= tolerance * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(mu0: f64, amp: f64, n: usize) -> Vec<Sample> {
        (0..n)
            .map(|i| {
                let phase = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                Sample {
                    normal_force: 2.0,
                    tangential_force: 2.0 * (mu0 + amp * phase.sin()),
                }
            })
            .collect()
    }

    #[test]
    fn period_mean_removes_the_oscillation() {
        let s = period_stats(&samples(0.1, 0.05, 24)).unwrap();
        assert!((s.mean - 0.1).abs() < 1e-14);
        assert!((s.max - 0.15).abs() < 1e-12 && (s.min - 0.05).abs() < 1e-12);
        assert!((s.mean_tangential_force - 0.2).abs() < 1e-14);
    }

    #[test]
    fn steady_state_detection() {
        let a = period_stats(&samples(0.100, 0.05, 24)).unwrap();
        let b = period_stats(&samples(0.1005, 0.05, 24)).unwrap();
        let c = period_stats(&samples(0.120, 0.05, 24)).unwrap();
        assert!(is_steady(&a, &b, 0.01));
        assert!(!is_steady(&a, &c, 0.01));
        assert!(period_stats(&[]).is_none());
    }

    #[test]
    fn elastic_zero_mean_counts_as_steady() {
        let a = period_stats(&samples(1e-13, 0.05, 24)).unwrap();
        let b = period_stats(&samples(-1e-13, 0.05, 24)).unwrap();
        assert!(is_steady(&a, &b, 0.01));
    }
}
