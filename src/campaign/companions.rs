//! Companion runs of a scene: `--target-error` (the steps per period, and with `--refine-mesh`
//! the mesh, chosen for a target error of μ) and `--error-estimate` (the spatial error from the
//! scene on coarser meshes, the contact term from the last state continued at a tighter
//! tolerance). Each companion is the scene changed in one parameter, resolved and run like the
//! run itself; the estimates are those of [`crate::estimate`].

use std::path::Path;

use serde_json::{json, Value};

use crate::estimate::error_estimate::{
    estimate, list, Level, SpatialEstimate, MIN_ELEMENTS_PER_WAVELENGTH,
};
use crate::estimate::target::{
    mesh_for_target, steps_for_target, SPATIAL_SHARE, TIME_INTEGRATION_SHARE,
};
use crate::petsc::Petsc;
use crate::report::checkpoint::Checkpoints;
use crate::rve::RveSpec;
use crate::scene::Scene;

/// `scene` resolved, for a companion run.
fn resolve(scene: &Scene) -> Result<RveSpec, String> {
    RveSpec::from_scene(scene).map_err(|e| e.to_string())
}

/// `scene` with the steps per period that keep the predicted time-integration bias within
/// [`TIME_INTEGRATION_SHARE`] of the total `target` ([`steps_for_target`]), and a line saying
/// what was chosen.
pub fn apply_target(scene: &Scene, target: f64) -> Result<(Scene, String), String> {
    let choice = steps_for_target(&resolve(scene)?, TIME_INTEGRATION_SHARE * target)?;
    let mut s = scene.clone();
    s.loading.steps_per_period = choice.steps_per_period;
    let line = format!(
        "--target-error {:.3} %: loading.steps_per_period = {} (was {}; a time-integration bias within \
         {:.3} %, half the target, needs {}{}), predicted time-integration bias {:+.3} % (linear \
         full-contact regime, docs/theory.md §8)",
        100.0 * target,
        choice.steps_per_period,
        scene.loading.steps_per_period,
        100.0 * TIME_INTEGRATION_SHARE * target,
        choice.needed_for_target,
        if choice.steps_per_period > choice.needed_for_target {
            ", raised to 2 × elements_per_wavelength and to steps that do not alias the element \
             passing ripple"
        } else {
            ""
        },
        100.0 * choice.predicted_bias
    );
    Ok((s, line))
}
/// `scene` on `n` elements per wavelength, the height (and the width in 3D) refined by the same
/// factor (rounded up, at least the degree + 1 across the width).
pub fn with_mesh(scene: &Scene, n: u32) -> Scene {
    let d = &scene.discretization;
    let f = n as f64 / d.elements_per_wavelength as f64;
    let mut s = scene.clone();
    s.discretization.elements_per_wavelength = n;
    s.discretization.elements_height = ((d.elements_height as f64 * f).ceil() as u32).max(1);
    if let Some(w) = d.elements_width {
        s.discretization.elements_width = Some(((w as f64 * f).ceil() as u32).max(d.degree + 1));
    }
    s
}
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
    let world = crate::petsc::communicator();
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
fn limit_of(periods: &[crate::friction::homogenize::PeriodStats]) -> Option<f64> {
    crate::friction::homogenize::steady_estimate(periods)
        .map(|e| e.mu)
        .or_else(|| periods.last().map(|p| p.mean))
}

/// Augmented Lagrangian (penalty): the contact-tolerance term measured by continuing the run's
/// last state (its checkpoint in `out`) for [`CONTINUATION_PERIODS`] periods at a tenth of the
/// tolerance (ten times the penalty; [`crate::estimate::contact_sensitivity`]), as the JSON of `error_budget.contact`. Every rank runs it.
pub fn contact_continuation(petsc: &Petsc, scene: &Scene, out: &Path) -> Result<Value, String> {
    use crate::estimate::contact_sensitivity::{
        extrapolate, mean_penetration, CONTINUATION_PERIODS, TIGHTENING,
    };
    let doc = read_result_everywhere(out)?;
    let done = doc["mu"]["periods"].as_array().map_or(0, |p| p.len()) as u32;
    let p_loose = doc["error_budget"]["contact"]["mean_weighted_penetration"].as_f64();
    let mu_of = |v: &Value| v.as_f64();
    let loose: Vec<crate::friction::homogenize::PeriodStats> = doc["mu"]["periods"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(mu_of)
        .map(|mean| crate::friction::homogenize::PeriodStats {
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
    let checkpoints = Checkpoints {
        out: out.to_path_buf(),
        scene: super::resume::scene_record(&tight),
    };
    let control = crate::friction::RunControl {
        resume: Some(&checkpoints),
        continue_sliding: true,
        ..Default::default()
    };
    let (summary, measured) = crate::friction::simulate_with(
        petsc,
        &resolve(&tight)?,
        &mut crate::friction::observe::Unobserved,
        &control,
        &mut |_| {},
    )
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
        stop_if_interrupted("the contact-tolerance continuation")?;
        let term = contact_continuation(petsc, scene, out);
        stop_if_interrupted("the spatial companions")?;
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
        stop_if_interrupted(&format!(
            "the companion run at {} elements per wavelength",
            coarse.discretization.elements_per_wavelength
        ))?;
        if petsc.rank() == 0 {
            println!(
                "error estimate: companion run at {} elements per wavelength",
                coarse.discretization.elements_per_wavelength
            );
        }
        let summary =
            crate::friction::simulate(petsc, &resolve(&coarse)?, &mut |_| {}).map_err(|e| {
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

/// How the error of [`stop_if_interrupted`] begins (every rank returns it alike).
pub const STOPPED_BY_SIGNAL: &str = "stopped by a signal before ";

/// An error on every rank when any rank received SIGINT, SIGTERM or SIGUSR1 (collective): the
/// companion in progress ends, `what` is not started.
fn stop_if_interrupted(what: &str) -> Result<(), String> {
    if crate::friction::interrupt::requested_on_any_rank() {
        return Err(format!("{STOPPED_BY_SIGNAL}{what}"));
    }
    Ok(())
}

/// `--target-error E --refine-mesh`: pilot runs of `scene` on its own mesh and on the meshes
/// halved once and twice (as far as [`coarser`] allows) at the steps per period chosen for its
/// mesh, the h-convergence estimate from their μ ([`estimate`]), and the scene with the mesh
/// ([`mesh_for_target`]) and then the steps per period chosen for `target`. Returns
/// the scene and the lines that say what was chosen. Every rank runs the pilots.
pub fn refine_for_target(
    petsc: &Petsc,
    scene: &Scene,
    target: f64,
) -> Result<(Scene, Vec<String>), String> {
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
        stop_if_interrupted(&format!(
            "the --refine-mesh pilot run at {n} elements per wavelength"
        ))?;
        if petsc.rank() == 0 {
            println!(
                "rubberfric: --refine-mesh: pilot run at {n} elements per wavelength, {} steps per period",
                pilot.loading.steps_per_period
            );
        }
        let summary = crate::friction::simulate(petsc, &resolve(&pilot)?, &mut |_| {})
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
    use crate::estimate::target::tests::scene;

    /// The predicted time-integration bias of `scene` at its own steps per period.
    fn bias(scene: &Scene) -> f64 {
        let spec = resolve(scene).unwrap();
        spec.time_integration_bias(spec.load.sliding_time_step.unwrap())
            .unwrap()
    }

    #[test]
    fn the_target_keeps_the_element_passing_rule() {
        // A slow branch: a few steps already meet 5 %, but 2 × 8 elements are kept, and 16
        // steps on 8 elements alias the ripple's second harmonic: 17 do not.
        let s = scene("{ modulus = 1.0, relaxation_time = 100.0 }", 1.0);
        let (t, line) = apply_target(&s, 0.1).unwrap();
        assert_eq!(t.loading.steps_per_period, 17);
        assert!(
            line.contains("raised to 2 × elements_per_wavelength"),
            "{line}"
        );
    }

    #[test]
    fn the_target_leaves_half_for_the_other_terms() {
        let s = scene(
            "{ modulus = 4.0, relaxation_time = 1.0 }, { modulus = 5.0, relaxation_time = 0.002 }",
            1.0,
        );
        let (t, _) = apply_target(&s, 0.005).unwrap();
        let b = bias(&t);
        assert!(b.abs() <= 0.0025, "{b}");
        assert!(
            b.abs() > 0.002,
            "more steps than the half-target needs: {b}"
        );
    }

    #[test]
    fn a_refined_mesh_keeps_the_aspect() {
        let s = scene("{ modulus = 1.0, relaxation_time = 1.0 }", 1.0);
        let r = with_mesh(&s, 20);
        assert_eq!(r.discretization.elements_per_wavelength, 20);
        assert_eq!(r.discretization.elements_height, 10);
        assert_eq!(r.discretization.grading, s.discretization.grading);
        assert_eq!(r.loading, s.loading);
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
