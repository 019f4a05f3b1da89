//! `--error-estimate`: the spatial error of a run's μ from companion runs on coarser meshes
//! (docs/theory.md §14), written into `result.json` as `error_budget.spatial`.
//!
//! The companions are the same scene with the element counts (along x, over the height, and
//! along z in 3D) halved once and twice (a level below 8 elements per wavelength is left out),
//! everything else equal, in particular the time step, so
//! that the time-integration and transient errors are common to all levels and cancel in the
//! differences. With the values `μ₀` (the run), `μ₁`, `μ₂` on `n₀ > n₁ > n₂` elements per
//! wavelength and `μ_i = μ∞ + C n_i^{−q}`:
//!
//! - **observed order** (Richardson): `q` solves `(μ₁ − μ₀)/(μ₂ − μ₁) = (n₁^{−q} − n₀^{−q})/(n₂^{−q} − n₁^{−q})`
//!   when the differences have one sign and shrink; the order used is `min(q, p + 1)` (`p` the
//!   degree), because coarse levels outside the asymptotic range overstate it (docs/h-convergence.md
//!   observes 6–7 from n = 8, 16, 32), and an overstated order understates the error;
//! - otherwise (non-monotone, or no second coarse level) a **two-level estimate with the assumed
//!   order 2**.
//!
//! Then `μ∞ = μ₀ − (μ₁ − μ₀)·n₀^{−q}/(n₁^{−q} − n₀^{−q})`, and the term is the relative error of the
//! run, `μ₀/μ∞ − 1` (the sign convention of the time-integration term: computed against exact).

use std::path::Path;

use serde_json::{json, Value};

use crate::petsc::Petsc;
use crate::scene::Scene;

/// The order assumed when the levels do not show one.
pub const ASSUMED_ORDER: f64 = 2.0;

/// μ on one mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level {
    pub elements_per_wavelength: u32,
    pub mu: f64,
}

/// The spatial term: the relative error of μ on the finest level, with how it was obtained.
#[derive(Clone, Debug, PartialEq)]
pub struct SpatialEstimate {
    pub relative: f64,
    pub extrapolated_mu: f64,
    pub observed_order: Option<f64>,
    pub order_used: f64,
    pub levels: Vec<Level>,
    pub how: String,
}

impl SpatialEstimate {
    pub fn to_json(&self) -> Value {
        json!({
            "relative": self.relative,
            "how": self.how,
            "extrapolated_mu": self.extrapolated_mu,
            "observed_order": self.observed_order,
            "order_used": self.order_used,
            "levels": self.levels.iter().map(|l| json!({
                "elements_per_wavelength": l.elements_per_wavelength, "mu": l.mu
            })).collect::<Vec<_>>(),
        })
    }
}

/// Fewest elements per wavelength of a companion level: coarser meshes are far from the
/// asymptotic range (at 4 elements per λ the finite-strain benchmark's three levels gave an
/// observed order of 0.8 and a spatial estimate of −20 % against a measured −1.2 %,
/// docs/error-budget.md).
pub const MIN_ELEMENTS_PER_WAVELENGTH: u32 = 8;

/// The scene on a mesh coarser by `2^level` in every direction, or why there is none: every
/// direction along the surface keeps at least [`MIN_ELEMENTS_PER_WAVELENGTH`] (and `degree + 1`)
/// elements, the height at least 1.
pub fn coarser(scene: &Scene, level: u32) -> Result<Scene, String> {
    let d = &scene.discretization;
    let f = 1u32 << level;
    let min_along = (d.degree + 1).max(MIN_ELEMENTS_PER_WAVELENGTH);
    let along = d.elements_per_wavelength / f;
    if along < min_along || d.elements_per_wavelength % f != 0 {
        return Err(format!(
            "--error-estimate: discretization.elements_per_wavelength = {} cannot be halved {level} \
             time(s) to a mesh of at least {min_along} elements (the companion levels keep \
             {MIN_ELEMENTS_PER_WAVELENGTH} and degree + 1)",
            d.elements_per_wavelength
        ));
    }
    let mut s = scene.clone();
    s.discretization.elements_per_wavelength = along;
    s.discretization.elements_height = (d.elements_height / f).max(1);
    if let Some(w) = d.elements_width {
        s.discretization.elements_width = Some((w / f).max(d.degree + 1));
    }
    s.output.vtk_every = 0;
    Ok(s)
}

/// Solves `(μ₁ − μ₀)/(μ₂ − μ₁) = (n₁^{−q} − n₀^{−q})/(n₂^{−q} − n₁^{−q})` for `q ∈ [0.05, 20]`,
/// or `None` unless the differences have one sign and shrink towards the fine level.
pub fn observed_order(levels: &[Level]) -> Option<f64> {
    let [l0, l1, l2] = levels else { return None };
    let (d0, d1) = (l1.mu - l0.mu, l2.mu - l1.mu);
    if d0 == 0.0 || d1 == 0.0 || (d0 > 0.0) != (d1 > 0.0) || d0.abs() >= d1.abs() {
        return None;
    }
    let n = [l0, l1, l2].map(|l| l.elements_per_wavelength as f64);
    let target = d0 / d1;
    let g = |q: f64| (n[1].powf(-q) - n[0].powf(-q)) / (n[2].powf(-q) - n[1].powf(-q)) - target;
    let (mut lo, mut hi) = (0.05, 20.0);
    if g(lo) * g(hi) > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(lo) * g(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The estimate from the levels (finest first: the run, then one or two coarser), for degree
/// `degree`.
pub fn estimate(levels: &[Level], degree: u32) -> Result<SpatialEstimate, String> {
    if levels.len() < 2 {
        return Err("--error-estimate: needs the run and at least one coarser level".into());
    }
    let observed = observed_order(levels);
    let cap = degree as f64 + 1.0;
    let (order_used, how) = match observed {
        Some(q) => (
            q.min(cap),
            format!(
                "Richardson from {} levels (n = {}): observed order {q:.2}{}",
                levels.len(),
                list(levels),
                if q > cap {
                    format!(", used capped at degree + 1 = {cap}")
                } else {
                    String::new()
                }
            ),
        ),
        None => (
            ASSUMED_ORDER,
            format!(
                "two-level estimate from n = {} with the assumed order {ASSUMED_ORDER}{}",
                list(&levels[..2]),
                if levels.len() > 2 {
                    format!(
                        " (the levels n = {} do not converge monotonically: {})",
                        list(levels),
                        levels
                            .iter()
                            .map(|l| format!("{:.6e}", l.mu))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                } else {
                    String::new()
                }
            ),
        ),
    };
    let (n0, n1) = (
        levels[0].elements_per_wavelength as f64,
        levels[1].elements_per_wavelength as f64,
    );
    let (m0, m1) = (levels[0].mu, levels[1].mu);
    let c = (m1 - m0) / (n1.powf(-order_used) - n0.powf(-order_used));
    let extrapolated = m0 - c * n0.powf(-order_used);
    if !(extrapolated.is_finite() && extrapolated != 0.0) {
        return Err(format!(
            "--error-estimate: no estimate from μ = {m0:e} (n = {n0}) and {m1:e} (n = {n1})"
        ));
    }
    Ok(SpatialEstimate {
        relative: m0 / extrapolated - 1.0,
        extrapolated_mu: extrapolated,
        observed_order: observed,
        order_used,
        levels: levels.to_vec(),
        how,
    })
}

fn list(levels: &[Level]) -> String {
    levels
        .iter()
        .map(|l| l.elements_per_wavelength.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Reads `out/result.json`.
fn read_result(out: &Path) -> Result<Value, String> {
    let path = out.join("result.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("--error-estimate: reading {}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("--error-estimate: {}: {e}", path.display()))
}

/// [`read_result`] on rank 0, its text (or its error) broadcast to every rank, so that all ranks
/// take the same decisions from the same document (rank 0 writes the file; another rank reading
/// it itself could see it before it is written and leave the collective runs that follow).
fn read_result_everywhere(out: &Path) -> Result<Value, String> {
    use mpi::traits::{Communicator, Root};
    let world = mpi::topology::SimpleCommunicator::world();
    let root = world.process_at_rank(0);
    let mut message = if world.rank() == 0 {
        match read_result(out) {
            Ok(doc) => format!("+{doc}").into_bytes(),
            Err(e) => format!("-{e}").into_bytes(),
        }
    } else {
        Vec::new()
    };
    let mut len = message.len() as u64;
    root.broadcast_into(&mut len);
    message.resize(len as usize, 0);
    root.broadcast_into(&mut message[..]);
    let text = String::from_utf8_lossy(&message);
    match text.split_at(text.len().min(1)) {
        ("+", doc) => {
            serde_json::from_str(doc).map_err(|e| format!("--error-estimate: result.json: {e}"))
        }
        ("-", why) => Err(why.to_string()),
        _ => Err("--error-estimate: result.json did not reach every rank".into()),
    }
}

/// The period mean of μ a run approaches: the Aitken extrapolation of its last three period
/// means where they approach it geometrically, else the last period mean.
fn limit_of(periods: &[super::homogenize::PeriodStats]) -> Option<f64> {
    super::homogenize::steady_estimate(periods)
        .map(|e| e.mu)
        .or_else(|| periods.last().map(|p| p.mean))
}

/// Augmented Lagrangian (penalty): the contact-tolerance term measured by continuing the run's
/// last state (its checkpoint in `out`) for [`CONTINUATION_PERIODS`] periods at a tenth of the
/// tolerance (ten times the penalty; [`super::contact_sensitivity`]), as the JSON of `error_budget.contact`. Every rank runs it.
pub fn contact_continuation(petsc: &Petsc, scene: &Scene, out: &Path) -> Result<Value, String> {
    use super::contact_sensitivity::{
        extrapolate, mean_penetration, CONTINUATION_PERIODS, TIGHTENING,
    };
    let doc = read_result_everywhere(out)?;
    let done = doc["mu"]["periods"].as_array().map_or(0, |p| p.len()) as u32;
    let p_loose = doc["error_budget"]["contact"]["mean_weighted_penetration"].as_f64();
    let mu_of = |v: &Value| v.as_f64();
    let loose: Vec<super::homogenize::PeriodStats> = doc["mu"]["periods"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(mu_of)
        .map(|mean| super::homogenize::PeriodStats {
            mean,
            min: mean,
            max: mean,
            mean_tangential_force: mean,
            mean_normal_force: 1.0,
            mean_interface_force: 0.0,
        })
        .collect();
    let (Some(p_loose), Some(mu_loose)) = (p_loose, limit_of(&loose)) else {
        return Err("--error-estimate: the run has no sliding period with Uzawa iterates".into());
    };
    let penalty = scene.contact.enforcement == crate::scene::Enforcement::Penalty;
    let mut tight = scene.clone();
    if penalty {
        tight.contact.penalty *= TIGHTENING;
    } else {
        tight.contact.tolerance /= TIGHTENING;
    }
    let tightened = if penalty {
        format!("contact.penalty = {:e}", tight.contact.penalty)
    } else {
        format!("contact.tolerance = {:e}", tight.contact.tolerance)
    };
    tight.contact.max_uzawa = (2 * tight.contact.max_uzawa).max(40);
    tight.loading.sliding_periods = done + CONTINUATION_PERIODS;
    tight.loading.steady_tolerance = 1e-14;
    tight.loading.steady_tolerance_absolute = None;
    tight.output.vtk_every = 0;
    if petsc.rank() == 0 {
        println!(
            "error estimate: the last state continued for {CONTINUATION_PERIODS} periods at \
             {tightened}"
        );
    }
    let control = super::RunControl {
        resume: Some(out.to_path_buf()),
        continue_sliding: true,
        ..Default::default()
    };
    let (summary, measured) = super::simulate_measured(petsc, &tight, None, &control, &mut |_| {})
        .map_err(|e| format!("--error-estimate: contact continuation: {e}"))?;
    let new = &summary.periods[(done as usize).min(summary.periods.len())..];
    let period = scene.loading.steps_per_period as usize;
    let (Some(mu_tight), Some(p_tight)) = (
        limit_of(new),
        mean_penetration(&measured.contact_trace, period),
    ) else {
        return Err("--error-estimate: the contact continuation ran no sliding period".into());
    };
    let relative = extrapolate(mu_loose, p_loose, mu_tight, p_tight);
    Ok(json!({
        "relative": relative,
        "how": format!(
            "measured: the last state continued for {CONTINUATION_PERIODS} periods at {tightened}: \
             μ = {mu_tight:.6e} with mean weighted penetration {p_tight:.3e}, against μ = \
             {mu_loose:.6e} and {p_loose:.3e} of the run (each the Aitken limit of its period means \
             where it exists), extrapolated linearly in the penetration{}",
            if relative.is_none() { ": the penetration did not fall, no estimate" } else { "" }
        ),
        "mean_weighted_penetration": p_loose,
        "tight": {
            "tolerance": tight.contact.tolerance,
            "penalty": tight.contact.penalty,
            "mu": mu_tight,
            "mean_weighted_penetration": p_tight,
            "periods": new.iter().map(|p| p.mean).collect::<Vec<_>>(),
            "newton_iterations": summary.newton_iterations,
        },
    }))
}

/// Writes `doc` into `out/result.json` atomically, with `error_budget.dominant` recomputed over
/// all the terms that have a size.
fn write_budget(out: &Path, mut doc: Value) -> Result<(), String> {
    let path = out.join("result.json");
    let budget = &mut doc["error_budget"];
    let mut best: Option<(String, f64)> = None;
    for name in ["time_integration", "transient", "contact", "spatial"] {
        if let Some(r) = budget[name]["relative"].as_f64() {
            if best.as_ref().map_or(true, |(_, b)| r.abs() > b.abs()) {
                best = Some((name.to_string(), r));
            }
        }
    }
    budget["dominant"] = json!(best.map(|(n, _)| n));
    let text = serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?;
    crate::output::write_atomic(&path, (text + "\n").as_bytes())
        .map_err(|e| format!("--error-estimate: writing {}: {e}", path.display()))
}

/// Runs the coarser companions of `scene` (one and, where the mesh allows, two levels), reads the
/// run's μ from `out/result.json`, writes the estimate into its `error_budget` and returns it;
/// with the augmented Lagrangian it first measures the contact term
/// ([`contact_continuation`]). Every rank runs the companions; rank 0 writes.
pub fn run_companions(petsc: &Petsc, scene: &Scene, out: &Path) -> Result<SpatialEstimate, String> {
    if scene.contact.enforcement != crate::scene::Enforcement::LagrangeMultiplier
        && scene.loading.method != crate::scene::LoadMethod::Steady
    {
        let term = contact_continuation(petsc, scene, out);
        if petsc.rank() == 0 {
            let mut doc = read_result(out)?;
            let term = term.unwrap_or_else(|why| json!({ "relative": null, "how": why }));
            println!(
                "  contact error: {} ({})",
                term["relative"]
                    .as_f64()
                    .map_or("–".into(), |r| format!("{:+.3} %", 100.0 * r)),
                term["how"].as_str().unwrap_or("")
            );
            doc["error_budget"]["contact"] = term;
            write_budget(out, doc)?;
        }
    }
    let mu0 = read_result_everywhere(out)?["mu"]["mean"]
        .as_f64()
        .ok_or_else(|| {
            "--error-estimate: the run has no period mean of μ (no sliding phase, or interrupted)"
                .to_string()
        })?;
    let mut levels = vec![Level {
        elements_per_wavelength: scene.discretization.elements_per_wavelength,
        mu: mu0,
    }];
    for level in 1..=2 {
        let coarse = match coarser(scene, level) {
            Ok(s) => s,
            Err(e) if level == 1 => return Err(e),
            Err(_) => break,
        };
        if petsc.rank() == 0 {
            println!(
                "error estimate: companion run at {} elements per wavelength",
                coarse.discretization.elements_per_wavelength
            );
        }
        let summary = super::simulate(petsc, &coarse, None, &mut |_| {}).map_err(|e| {
            format!(
                "--error-estimate: companion run at {} elements per wavelength: {e}",
                coarse.discretization.elements_per_wavelength
            )
        })?;
        let Some(last) = summary.periods.last() else {
            return Err("--error-estimate: a companion run has no period mean of μ".into());
        };
        levels.push(Level {
            elements_per_wavelength: coarse.discretization.elements_per_wavelength,
            mu: last.mean,
        });
    }
    let e = estimate(&levels, scene.discretization.degree)?;
    if petsc.rank() == 0 {
        let mut doc = read_result(out)?;
        doc["error_budget"]["spatial"] = e.to_json();
        write_budget(out, doc)?;
        println!(
            "  spatial error: {:+.3} % ({}); extrapolated μ = {:.6e}",
            100.0 * e.relative,
            e.how,
            e.extrapolated_mu
        );
    }
    Ok(e)
}

/// `--target-error E --refine-mesh`: pilot runs of `scene` on its own mesh and on the meshes
/// halved once and twice (as far as [`coarser`] allows) at the steps per period chosen for its
/// mesh, the h-convergence estimate from their μ ([`estimate`]), and the scene with the mesh
/// ([`super::target::mesh_for_target`]) and then the steps per period chosen for `target`. Returns
/// the scene and the lines that say what was chosen. Every rank runs the pilots.
pub fn refine_for_target(
    petsc: &Petsc,
    scene: &Scene,
    target: f64,
) -> Result<(Scene, Vec<String>), String> {
    use super::target::{apply_target, mesh_for_target, with_mesh, SPATIAL_SHARE};
    let (timed, _) = apply_target(scene, target)?;
    let mut levels = Vec::new();
    for level in 0..=2u32 {
        let pilot = if level == 0 {
            let mut s = timed.clone();
            s.output.vtk_every = 0;
            s
        } else {
            match coarser(&timed, level) {
                Ok(s) => s,
                Err(e) if level == 1 => return Err(e.replace("--error-estimate", "--refine-mesh")),
                Err(_) => break,
            }
        };
        let n = pilot.discretization.elements_per_wavelength;
        if petsc.rank() == 0 {
            println!(
                "rubberfric: --refine-mesh: pilot run at {n} elements per wavelength, {} steps per period",
                pilot.loading.steps_per_period
            );
        }
        let summary = super::simulate(petsc, &pilot, None, &mut |_| {})
            .map_err(|e| format!("--refine-mesh: pilot run at {n} elements per wavelength: {e}"))?;
        let last = summary
            .periods
            .last()
            .ok_or("--refine-mesh: a pilot run has no period mean of μ")?;
        levels.push(Level {
            elements_per_wavelength: n,
            mu: last.mean,
        });
    }
    let e = estimate(&levels, scene.discretization.degree)?;
    let choice = mesh_for_target(&e, SPATIAL_SHARE * target)?;
    let refined = with_mesh(scene, choice.elements_per_wavelength);
    let (chosen, steps_line) = apply_target(&refined, target)?;
    let lines = vec![
        format!(
            "--refine-mesh: pilot μ = {} at n = {}: spatial error {:+.3} % at n = {} ({}); \
             discretization.elements_per_wavelength = {} and elements_height = {} (were {} and {}) \
             for a spatial error within {:.3} % ({:.0} % of the target): predicted {:.3} %",
            levels
                .iter()
                .map(|l| format!("{:.6e}", l.mu))
                .collect::<Vec<_>>()
                .join(", "),
            list(&levels),
            100.0 * e.relative,
            levels[0].elements_per_wavelength,
            e.how,
            chosen.discretization.elements_per_wavelength,
            chosen.discretization.elements_height,
            scene.discretization.elements_per_wavelength,
            scene.discretization.elements_height,
            100.0 * SPATIAL_SHARE * target,
            100.0 * SPATIAL_SHARE,
            100.0 * choice.predicted_spatial
        ),
        steps_line,
    ];
    Ok((chosen, lines))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn levels(mu: impl Fn(f64) -> f64, ns: &[u32]) -> Vec<Level> {
        ns.iter()
            .map(|&n| Level {
                elements_per_wavelength: n,
                mu: mu(n as f64),
            })
            .collect()
    }

    #[test]
    fn richardson_recovers_the_order_and_the_limit_of_a_power_law() {
        for q in [1.0, 2.0, 3.0] {
            let l = levels(|n| 0.05 + 0.3 * n.powf(-q), &[32, 16, 8]);
            let e = estimate(&l, 2).unwrap();
            assert!((e.observed_order.unwrap() - q).abs() < 1e-9, "{e:?}");
            assert!((e.extrapolated_mu - 0.05).abs() < 1e-12, "{e:?}");
            let exact = (0.05 + 0.3 * 32f64.powf(-q)) / 0.05 - 1.0;
            assert!((e.relative - exact).abs() < 1e-9 * exact.abs(), "{e:?}");
        }
        // Unequal ratios (24, 12, 6 and 20, 10, 5 halve, 30, 16, 8 do not).
        let l = levels(|n| 1.0 - 2.0 * n.powf(-1.5), &[30, 16, 8]);
        assert!((observed_order(&l).unwrap() - 1.5).abs() < 1e-9);
    }

    #[test]
    fn an_overstated_order_is_capped_at_degree_plus_one() {
        let l = levels(|n| 0.05 + 1e3 * n.powf(-6.0), &[32, 16, 8]);
        let e = estimate(&l, 2).unwrap();
        assert!((e.observed_order.unwrap() - 6.0).abs() < 1e-9);
        assert_eq!(e.order_used, 3.0);
        assert!(e.how.contains("capped"), "{}", e.how);
        // The capped order gives the larger (safer) error.
        let uncapped = (0.05 + 1e3 * 32f64.powf(-6.0)) / 0.05 - 1.0;
        assert!(e.relative.abs() > uncapped.abs());
    }

    #[test]
    fn non_monotone_levels_fall_back_to_the_assumed_order() {
        let l = vec![
            Level {
                elements_per_wavelength: 32,
                mu: 0.0640,
            },
            Level {
                elements_per_wavelength: 16,
                mu: 0.0630,
            },
            Level {
                elements_per_wavelength: 8,
                mu: 0.0660,
            },
        ];
        assert_eq!(observed_order(&l), None);
        let e = estimate(&l, 2).unwrap();
        assert_eq!(e.order_used, ASSUMED_ORDER);
        assert!(e.how.contains("assumed order"), "{}", e.how);
        // μ∞ = μ₀ + (μ₀ − μ₁)/(2² − 1).
        let expected = 0.0640 + (0.0640 - 0.0630) / 3.0;
        assert!((e.extrapolated_mu - expected).abs() < 1e-15);
        assert!(estimate(&l[..1], 2).is_err());
    }

    #[test]
    fn coarser_meshes_halve_every_direction_and_refuse_too_coarse_ones() {
        let text = "version = 1\n[geometry]\ndim = 2\nwavelength = 1.0\nheight = 1.0\n\
                    [surface]\ntype = \"sinusoid\"\namplitude = 0.01\n\
                    [discretization]\ndegree = 2\nelements_per_wavelength = 32\nelements_height = 6\n\
                    [material]\ntype = \"neo_hookean\"\nshear_modulus = 1.0\nbulk_modulus = 10.0\n\
                    [contact]\npenalty = 1000.0\n[loading]\npressure = 0.1\nvelocity = 1.0\n";
        let s = Scene::from_str(text, "coarser").unwrap();
        let c = coarser(&s, 1).unwrap();
        assert_eq!(c.discretization.elements_per_wavelength, 16);
        assert_eq!(c.discretization.elements_height, 3);
        assert_eq!(c.loading, s.loading);
        assert_eq!(
            coarser(&s, 2)
                .unwrap()
                .discretization
                .elements_per_wavelength,
            8
        );
        let e = coarser(&s, 3).unwrap_err();
        assert!(e.contains("discretization.elements_per_wavelength"), "{e}");
    }
}
