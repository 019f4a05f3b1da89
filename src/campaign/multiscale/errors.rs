//! The error bar of the macroscopic μ(v): every scale's RVE error budget and every table's
//! interpolation error, propagated linearly through the recursion (docs/theory.md §19, "Error
//! propagation").
//!
//! A relative change `r(p, v)` of the finer table `μ_{k−1}` changes the friction traction of
//! scale `k` by `r` wherever its contact sees the local pressure `p`; to first order, with the
//! contact state held (the normal problem is nearly decoupled from the tangential one at small
//! slopes, docs/friction-contact.md), scale `k`'s μ changes by
//!
//! ```text
//!   δμ_k(p0, v) = ι_k · ⟨r⟩,   ⟨r⟩ = Σ_j w_j r(p̂_j, v) / Σ_j w_j,   w_j = ΔF_j μ_{k−1}(p̂_j, v) p̂_j,
//! ```
//!
//! `ι_k` the interface part of its μ (`mu.interface`), `p̂_j` the local pressures at the midpoints
//! of the quantile bands of its contact (`contact.pressure.quantiles`, band `ΔF_j` of the
//! face): the friction-stress weighted mean of `r` over the contact. A uniform `r` passes on
//! exactly as `ι_k r`. The relative change of scale `k`'s table, `δμ_k/μ_k` at each of its
//! points (linear in `ln p` between them), is carried the same way to scale `k + 1`, up to the
//! macroscopic μ. Each source (a term of one scale's error budget, or one table's
//! interpolation error) is carried with its sign, fully correlated over the points of its scale;
//! the sources are independent and add in quadrature: `mu_error = (Σ_s δμ_s²)^{1/2}`, one
//! standard bar when each term is read as one standard deviation. `share_s = δμ_s²/mu_error²`.

use serde::Serialize;

use crate::contact::table::{FrictionTable, Quantity};
use crate::contact::PRESSURE_QUANTILE_LEVELS;

use super::points::{PointState, BUDGET_TERMS};
use super::refine::{along_log, AdaptiveAxis};

/// One scale as the propagation sees it (finest first).
pub struct ScaleErrors<'a> {
    /// Its grid, `points[ip][iv]` (the coarsest scale: one pressure).
    pub points: &'a [Vec<PointState>],
    /// Its table's pressure axis with the interpolation error (none for the coarsest scale).
    pub axis: Option<&'a AdaptiveAxis>,
}

/// One source's part of the bar.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SourceError {
    /// 1 is the finest scale.
    pub scale: usize,
    /// `spatial`, `time_integration`, `transient`, `contact` (the RVE's budget) or
    /// `interpolation` (the scale's table, felt by the next coarser scale).
    pub source: String,
    /// Its signed change of the macroscopic μ per velocity.
    pub mu_error: Vec<f64>,
    /// Its share of `mu_error²` per velocity.
    pub share: Vec<f64>,
}

/// The propagated error of μ(v).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Propagation {
    /// One standard bar of μ per velocity (absolute).
    pub mu_error: Vec<f64>,
    pub sources: Vec<SourceError>,
    /// Per table (finest first, all scales but the coarsest): `∂μ/∂ln μ_k`, the change of the
    /// macroscopic μ per unit relative change of the whole table, per velocity.
    pub sensitivity: Vec<Vec<f64>>,
    /// The terms no run gave a size for (left out of the bar).
    pub not_estimated: Vec<String>,
}

/// The friction-stress weighted mean of `f` over the local contact pressures of `point`
/// (module docs), `mu_below` the finer table.
pub fn over_contact(point: &PointState, mu_below: &FrictionTable, f: &dyn Fn(f64) -> f64) -> f64 {
    let q = &point.contact_pressure_quantiles;
    let levels = &PRESSURE_QUANTILE_LEVELS;
    let (mut num, mut den) = (0.0, 0.0);
    for j in 0..levels.len() - 1 {
        let p = 0.5 * (q[j] + q[j + 1]);
        if p <= 0.0 {
            continue;
        }
        let w = (levels[j + 1] - levels[j])
            * mu_below.interpolate(Quantity::Steady, p, point.velocity)
            * p;
        num += w * f(p);
        den += w;
    }
    if den > 0.0 {
        num / den
    } else {
        f(point.contact_pressure_mean)
    }
}

/// A relative field on scale `k`'s grid, `[ip][iv]`.
type Field = Vec<Vec<f64>>;

/// The field `r` of scale `k − 1` (on its table's pressures) felt by scale `k`: its relative
/// change `ι ⟨r⟩ / μ` at each of its points.
fn felt(
    scales: &[ScaleErrors],
    tables: &[FrictionTable],
    k: usize,
    r: &dyn Fn(f64, usize) -> f64,
) -> Field {
    scales[k]
        .points
        .iter()
        .map(|row| {
            row.iter()
                .enumerate()
                .map(|(iv, pt)| {
                    if pt.mu == 0.0 {
                        return 0.0;
                    }
                    pt.mu_interface * over_contact(pt, &tables[k - 1], &|p| r(p, iv)) / pt.mu
                })
                .collect()
        })
        .collect()
}

/// Carries the relative field `field` of scale `from` up to the macroscopic μ: its change per
/// velocity.
fn carry(scales: &[ScaleErrors], tables: &[FrictionTable], from: usize, field: Field) -> Vec<f64> {
    let n = scales.len();
    let mut field = field;
    for k in from + 1..n {
        let pressures: Vec<f64> = scales[k - 1]
            .points
            .iter()
            .map(|row| row[0].pressure)
            .collect();
        let below = field;
        field = felt(scales, tables, k, &|p, iv| {
            let column: Vec<f64> = below.iter().map(|row| row[iv]).collect();
            along_log(&pressures, &column, p)
        });
    }
    scales[n - 1].points[0]
        .iter()
        .zip(&field[0])
        .map(|(pt, r)| pt.mu * r)
        .collect()
}

/// The propagation over the scales (finest first; every scale but the coarsest with its axis).
pub fn propagate(scales: &[ScaleErrors]) -> Result<Propagation, String> {
    let n = scales.len();
    let nv = scales[n - 1].points[0].len();
    let tables: Vec<FrictionTable> = scales[..n - 1]
        .iter()
        .map(|s| s.axis.expect("a finer scale has its axis").table())
        .collect::<Result<_, _>>()?;
    let mut sources = Vec::new();
    let mut not_estimated = Vec::new();
    for (k, scale) in scales.iter().enumerate() {
        for (t, name) in BUDGET_TERMS.iter().enumerate() {
            let missing = scale
                .points
                .iter()
                .flatten()
                .filter(|p| p.budget[t].is_none())
                .count();
            if missing > 0 {
                not_estimated.push(format!(
                    "scale {}: {name} ({missing} of {} points without a size)",
                    k + 1,
                    scale.points.iter().flatten().count()
                ));
            }
            let field: Field = scale
                .points
                .iter()
                .map(|row| row.iter().map(|p| p.budget[t].unwrap_or(0.0)).collect())
                .collect();
            if field.iter().flatten().all(|r| *r == 0.0) {
                continue;
            }
            sources.push((k + 1, name.to_string(), carry(scales, &tables, k, field)));
        }
        if k + 1 < n {
            let axis = scale.axis.expect("a finer scale has its axis");
            let field = felt(scales, &tables, k + 1, &|p, iv| {
                let v = scales[k + 1].points[0][iv].velocity;
                axis.error_at(p, v).unwrap_or(0.0)
            });
            if axis
                .intervals
                .iter()
                .any(|i| matches!(i, super::refine::Interval::Pending(None)))
            {
                not_estimated.push(format!(
                    "scale {}: interpolation (intervals of its table not tested at their midpoints)",
                    k + 1
                ));
            }
            sources.push((
                k + 1,
                "interpolation".into(),
                carry(scales, &tables, k + 1, field),
            ));
        }
    }
    let sensitivity: Vec<Vec<f64>> = (0..n - 1)
        .map(|k| {
            let field = felt(scales, &tables, k + 1, &|_, _| 1.0);
            carry(scales, &tables, k + 1, field)
        })
        .collect();
    let mu_error: Vec<f64> = (0..nv)
        .map(|iv| {
            sources
                .iter()
                .map(|s| s.2[iv] * s.2[iv])
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let sources = sources
        .into_iter()
        .map(|(scale, source, d)| SourceError {
            scale,
            source,
            share: d
                .iter()
                .zip(&mu_error)
                .map(|(x, e)| if *e > 0.0 { x * x / (e * e) } else { 0.0 })
                .collect(),
            mu_error: d,
        })
        .collect();
    Ok(Propagation {
        mu_error,
        sources,
        sensitivity,
        not_estimated,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::multiscale::refine::Interval;

    fn point(p: f64, mu: f64, iota: f64, quantiles: [f64; 9], spatial: f64) -> PointState {
        PointState {
            pressure: p,
            velocity: 1.0,
            mu,
            mu_interface: iota,
            contact_pressure_mean: quantiles[4],
            contact_pressure_quantiles: quantiles.to_vec(),
            contact_fraction: 1.0,
            budget: [Some(spatial), Some(0.0), Some(0.0), Some(0.0)],
            newton_iterations: 0,
            wall_s: 0.0,
        }
    }

    #[test]
    fn uniform_errors_of_a_finer_table_pass_on_as_its_interface_share() {
        // Fine table: μ·p = 0.1 p at p = 0.5, 1, 2 (one velocity); its points carry a spatial
        // error of +2 %, its first interval an interpolation error of −5 %, its second none.
        let fine: Vec<Vec<PointState>> = [0.5, 1.0, 2.0]
            .iter()
            .map(|&p| vec![point(p, 0.1, 0.0, [p; 9], 0.02)])
            .collect();
        let mut axis = AdaptiveAxis::new(
            vec![1.0],
            fine.iter().map(|r| (r[0].pressure, vec![0.1])).collect(),
            0.1,
            3,
        );
        axis.intervals = vec![
            Interval::Estimated(vec![-0.05]),
            Interval::Estimated(vec![0.0]),
        ];
        // Coarse point: μ = 0.3 of which ι = 0.1 from the fine table, local pressures inside
        // the first interval, its own spatial error +1 %.
        let q = [0.6, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95];
        let coarse = vec![vec![point(0.7, 0.3, 0.1, q, 0.01)]];
        let p = propagate(&[
            ScaleErrors {
                points: &fine,
                axis: Some(&axis),
            },
            ScaleErrors {
                points: &coarse,
                axis: None,
            },
        ])
        .unwrap();
        let by = |scale: usize, source: &str| {
            p.sources
                .iter()
                .find(|s| s.scale == scale && s.source == source)
                .map(|s| s.mu_error[0])
                .unwrap()
        };
        assert!((by(1, "spatial") - 0.1 * 0.02).abs() < 1e-15);
        assert!((by(1, "interpolation") + 0.1 * 0.05).abs() < 1e-15);
        assert!((by(2, "spatial") - 0.3 * 0.01).abs() < 1e-15);
        let total = (0.002f64.powi(2) + 0.005f64.powi(2) + 0.003f64.powi(2)).sqrt();
        assert!((p.mu_error[0] - total).abs() < 1e-15);
        let shares: f64 = p.sources.iter().map(|s| s.share[0]).sum();
        assert!((shares - 1.0).abs() < 1e-12);
        // ∂μ/∂ln μ_1 is the interface part.
        assert!((p.sensitivity[0][0] - 0.1).abs() < 1e-15);
        assert!(p.not_estimated.is_empty(), "{:?}", p.not_estimated);
    }

    #[test]
    fn the_mean_over_the_contact_is_weighted_by_the_friction_stress() {
        // Two rows, μ·p = 0.1 at p = 0.5 and 0.4 at p = 4: the cubic between two rows is the
        // straight line in ln p, τ(p) = 0.1 + 0.3 ln(p/0.5)/ln 8. Half the face at p̂ = 1, a
        // quarter at p̂ = 2 (the band from 1 to 3 around the median), a quarter at p̂ = 3:
        // ⟨r⟩ = Σ ΔF_j τ(p̂_j) r(p̂_j) / Σ ΔF_j τ(p̂_j).
        let fine = FrictionTable::new(
            vec![0.5, 4.0],
            vec![1.0],
            vec![0.2, 0.1],
            vec![0.2, 0.1],
            vec![0.0; 2],
        )
        .unwrap()
        .with_interpolation(crate::contact::table::Interpolation::MonotoneCubic)
        .unwrap();
        let tau = |p: f64| 0.1 + 0.3 * (p / 0.5).ln() / 8f64.ln();
        let q = [1.0, 1.0, 1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 3.0];
        let pt = point(1.0, 0.2, 0.1, q, 0.0);
        let r = |p: f64| if p < 2.0 { 1.0 } else { 0.0 };
        let (w1, w2, w3) = (0.5 * tau(1.0), 0.25 * tau(2.0), 0.25 * tau(3.0));
        let expected = w1 / (w1 + w2 + w3);
        let got = over_contact(&pt, &fine, &r);
        assert!((got - expected).abs() < 1e-12, "{got} vs {expected}");
        // A uniform field passes unchanged.
        assert!((over_contact(&pt, &fine, &|_| 0.3) - 0.3).abs() < 1e-15);
    }
}
