//! `rubberfric run`: one scene through its load path, with checkpoints, signals, the target
//! error and the companion runs of the error estimate, and its results written.

use std::path::{Path, PathBuf};

use crate::estimate::error_budget;
use crate::friction::homogenize::steady_estimate;
use crate::friction::{simulate_with, CheckpointStore, RunControl, RunStatus};
use crate::petsc::Petsc;
use crate::report::checkpoint::Checkpoints;
use crate::report::results;
use crate::report::snapshots::VtkSnapshots;
use crate::rve::{LoadMethod, RveSpec};
use crate::scene::Scene;

use super::session::{self, EXIT_INTERRUPTED};
use super::{companions, resume};

/// What `rubberfric run` is asked to do: the options of the command line (their documentation
/// is the command's help text).
#[derive(Clone, Debug, Default, clap::Args)]
pub struct RunRequest {
    /// Scene file (TOML; `-` reads it from standard input); the embedded default scene when
    /// omitted.
    pub scene: Option<PathBuf>,
    /// Sets a key of the scene, `--set section.key=value` (repeatable; typed by the scene's
    /// schema; `material.branches[0].relaxation_time=0.02` for an entry of a list).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub set: Vec<String>,
    /// Output directory (default: `out`, or the folder given to --resume).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run even when the estimated memory exceeds what the machine has available.
    #[arg(long)]
    pub allow_large: bool,
    /// Run even when the predicted work exceeds the bound of the work check (8 hours of
    /// solving on one core), and let the run take more Newton iterations than its budget (20
    /// times the work check's per load step).
    #[arg(long)]
    pub allow_long: bool,
    /// Write a checkpoint into OUT/checkpoint every N steps and at the end (default: every
    /// sliding period for runs predicted to take longer than five minutes or with
    /// --error-estimate; for shorter ones, as with 0, only when a signal stops the run).
    #[arg(long, value_name = "N")]
    pub checkpoint_every: Option<usize>,
    /// Continue the run whose checkpoint is in the output folder DIR (without SCENE: with the
    /// scene stored in the checkpoint).
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Choose loading.steps_per_period so that the predicted time-integration bias of μ is
    /// below E (a fraction, 0.005, or a percentage, 0.5%).
    #[arg(long, value_name = "E")]
    pub target_error: Option<String>,
    /// Estimate the spatial error of μ from companion runs on meshes halved once and twice
    /// (error_budget.spatial in result.json).
    #[arg(long)]
    pub error_estimate: bool,
    /// With --target-error: also choose discretization.elements_per_wavelength (and the
    /// height's elements) from pilot runs on the scene's mesh and coarser ones (40 % of E for
    /// the spatial error), then the steps per period for that mesh.
    #[arg(long)]
    pub refine_mesh: bool,
    /// Print only the scene's warnings, the result lines and errors (no progress lines).
    #[arg(long)]
    pub quiet: bool,
    /// The PETSc options of the command line (not a rubberfric option).
    #[arg(skip)]
    pub petsc_options: Vec<String>,
}

/// `rubberfric run`: the exit code (0, or 130 when interrupted).
pub fn run(request: RunRequest) -> Result<u8, String> {
    let RunRequest {
        scene,
        set,
        quiet,
        out,
        allow_large,
        allow_long,
        checkpoint_every,
        resume,
        target_error,
        error_estimate,
        refine_mesh,
        petsc_options,
    } = request;
    session::record_invocation(
        &scene,
        &petsc_options,
        if resume.is_some() {
            "(the scene stored in the checkpoint)"
        } else {
            "(default scene)"
        },
    );
    let sets = crate::scene::Override::parse_all(&set)?;
    let scene = match (&scene, &resume) {
        (Some(p), _) => Scene::from_file_with(p, &sets).map_err(|e| e.to_string())?,
        (None, Some(dir)) => Scene::with_overrides(
            resume::stored_scene(dir)?,
            "(the scene stored in the checkpoint)",
            &sets,
        )
        .map_err(|e| e.to_string())?,
        (None, None) => Scene::with_overrides(Scene::default_scene(), "(default scene)", &sets)
            .map_err(|e| e.to_string())?,
    };
    if session::wants_petsc_help(&petsc_options) {
        return session::print_petsc_help(&scene, &petsc_options);
    }
    let target = target_error
        .as_deref()
        .map(|text| crate::estimate::target::parse_relative(text, "--target-error"))
        .transpose()?;
    if refine_mesh && (target.is_none() || resume.is_some()) {
        return Err(
            "--refine-mesh chooses the mesh for --target-error E: give --target-error, and \
             no --resume (a resumed run keeps its mesh)"
                .into(),
        );
    }
    let (scene, target_line) = match target {
        Some(e) => {
            let (s, line) = companions::apply_target(&scene, e)?;
            (s, Some(line))
        }
        None => (scene, None),
    };
    if let Some(dir) = &resume {
        resume::check_scene(dir, &scene)?;
    }
    let out = out
        .or_else(|| resume.clone())
        .unwrap_or_else(|| PathBuf::from("out"));
    if !allow_large {
        session::check_memory(&scene)?;
    }
    if !allow_long {
        session::check_work(&scene, 1)?;
    }
    if error_estimate {
        // Before the run: its companion one level coarser must exist.
        companions::coarser(&scene, 1)?;
    }
    let defaults = scene.solver.petsc_options.clone();
    session::with_petsc(&petsc_options, Some(&defaults), Some(&out), |petsc| {
        // After PETSc's initialization, which installs its own SIGTERM handler; before the
        // pilot runs of --refine-mesh.
        crate::friction::interrupt::install()?;
        let (scene, target_lines) = match (refine_mesh, target) {
            (true, Some(e)) => {
                let (s, lines) = match companions::refine_for_target(petsc, &scene, e) {
                    Ok(chosen) => chosen,
                    Err(e) if e.starts_with(companions::STOPPED_BY_SIGNAL) => {
                        if petsc.rank() == 0 {
                            eprintln!(
                                "rubberfric: interrupted during the pilot runs of \
                                     --refine-mesh ({e}); nothing was written"
                            );
                        }
                        return Ok(EXIT_INTERRUPTED);
                    }
                    Err(e) => return Err(e),
                };
                if !allow_large {
                    session::check_memory(&s)?;
                }
                (s, lines)
            }
            _ => (scene, target_line.into_iter().collect()),
        };
        if petsc.rank() == 0 {
            for line in &target_lines {
                println!("rubberfric: {line}");
            }
        }
        if petsc.rank() == 0 && resume.is_none() {
            // A new run: nothing of an earlier run in this folder mixes with its outputs.
            crate::report::checkpoint::clear(&out);
            crate::report::snapshots::remove_frames(&out.join("vtk"), |_| true);
        }
        let spec = RveSpec::from_scene(&scene).map_err(|e| e.to_string())?;
        let record = resume::scene_record(&scene);
        let writes = Checkpoints {
            out: out.clone(),
            scene: record.clone(),
        };
        let reads = resume.as_ref().map(|dir| Checkpoints {
            out: dir.clone(),
            scene: record,
        });
        // Checkpoints by default only where a restart would save minutes.
        let predicted = session::predicted_work(&scene, 1).0;
        let checkpoint_every = checkpoint_every.unwrap_or_else(|| {
            // The contact term of --error-estimate continues the run's last checkpoint.
            if predicted > DEFAULT_CHECKPOINT_AFTER_S || error_estimate {
                RunControl::default_interval(&spec)
            } else {
                0
            }
        });
        // A run whose steps converge only through cutback after cutback stops with an error
        // once it has taken many times the Newton iterations of the work check's model.
        let (iterations, basis, advice) = session::newton_budget(&scene);
        let control = RunControl {
            checkpoint_every,
            checkpoints: Some(&writes),
            resume: reads.as_ref().map(|r| r as &dyn CheckpointStore),
            interruptible: true,
            continue_sliding: false,
            budget: (!allow_long).then_some(crate::friction::NewtonBudget {
                iterations,
                basis: &basis,
                advice: &advice,
            }),
        };
        crate::friction::observe::set_step_lines(!quiet);
        let status = run_scene(petsc, &spec, &out, &control, quiet)?;
        if error_estimate && status != RunStatus::Interrupted {
            if let Err(e) = companions::run_companions(petsc, &scene, &out) {
                if !e.starts_with(companions::STOPPED_BY_SIGNAL) {
                    return Err(e);
                }
                if petsc.rank() == 0 {
                    eprintln!(
                        "rubberfric: interrupted during the companion runs of --error-estimate \
                             ({e}); the run's results in {} are complete, its error budget lacks \
                             the spatial term; run again with --error-estimate for it",
                        out.display()
                    );
                }
                return Ok(EXIT_INTERRUPTED);
            }
        }
        session::warn_unused_options(petsc, &petsc_options, &scene.solver.petsc_options);
        if status == RunStatus::Interrupted {
            if petsc.rank() == 0 {
                if spec.load.method == LoadMethod::Steady {
                    eprintln!(
                        "rubberfric: interrupted (partial results in {}; a steady run is one \
                             solve and has no checkpoint: run it again to solve it)",
                        out.display()
                    );
                } else {
                    eprintln!(
                        "rubberfric: interrupted (partial results and a checkpoint in {})",
                        out.display()
                    );
                }
            }
            return Ok(EXIT_INTERRUPTED);
        }
        Ok(0)
    })
}

/// The predicted solving time (the work check's estimate) above which a run writes checkpoints
/// without `--checkpoint-every`.
pub const DEFAULT_CHECKPOINT_AFTER_S: f64 = 300.0;

/// Runs a resolved scene and writes its results into `out`; returns how the run ended. Rank 0
/// prints; `quiet` leaves out the progress lines (the scene's warnings and the results stay).
pub fn run_scene(
    petsc: &Petsc,
    spec: &RveSpec,
    out: &Path,
    control: &RunControl,
    quiet: bool,
) -> Result<RunStatus, String> {
    let verbose = petsc.rank() == 0 && !quiet;
    if petsc.rank() == 0 && quiet {
        for w in &spec.warnings {
            println!("warning: {w}");
        }
    }
    if verbose {
        println!(
            "rubberfric: {}",
            if spec.title.is_empty() {
                "scene"
            } else {
                &spec.title
            }
        );
        let groups: Vec<String> = spec
            .groups
            .iter()
            .map(|(k, v)| format!("{k} = {v:.4}"))
            .collect();
        println!("  {}", groups.join(", "));
        if let Some(blas) = crate::petsc::blas::loaded() {
            println!("  BLAS: {blas}");
        }
        for w in &spec.warnings {
            println!("  warning: {w}");
        }
    }
    let every = spec.output.vtk_every as usize;
    let vtk_dir = (every > 0).then(|| out.join("vtk"));
    let mut snapshots =
        VtkSnapshots::of_run(vtk_dir.as_deref(), every, spec, petsc.rank(), petsc.size());
    let simulated = simulate_with(petsc, spec, &mut snapshots, control, &mut |line| {
        // Warnings of the run stay with --quiet.
        if verbose || (petsc.rank() == 0 && line.trim_start().starts_with("warning")) {
            println!("{line}");
        }
    });
    let (summary, measured) = match simulated {
        Ok(done) => done,
        Err(reason) => {
            if petsc.rank() != 0 {
                return Err(reason);
            }
            // A failed run says so in result.json too: status "failed", where, why.
            let failure = results::Failure::of(spec, &reason);
            return Err(match results::write_failed(spec, &failure, out) {
                Ok(path) => format!(
                    "{reason}\n  likely cause: {}\n  ({} has status \"failed\"{})",
                    failure.likely_cause,
                    path.display(),
                    if path.ends_with(results::FAILED_FILE) {
                        "; the result.json of the earlier run in this folder is kept"
                    } else {
                        ""
                    }
                ),
                Err(e) => format!(
                    "{reason}\n  (cannot write {}: {e})",
                    out.join("result.json").display()
                ),
            });
        }
    };
    if petsc.rank() == 0 {
        let written = results::write_all_with(spec, &summary, &measured, out).map_err(|e| {
            format!(
                "writing results into {}: {e}; result.json, written last, is not there or is \
                 the one of an earlier run: free space and run again",
                out.display()
            )
        })?;
        let last = summary.periods.last();
        if summary.status == RunStatus::Interrupted && spec.load.method == LoadMethod::Steady {
            println!(
                "interrupted after {} steps of the steady continuation: partial results (status \
                 \"interrupted\", no steady state, mu null); a steady run has no checkpoint",
                summary.steps.len()
            );
        } else if summary.status == RunStatus::Interrupted {
            println!(
                "interrupted after step {} ({} periods): partial results (status \"interrupted\"); \
                 continue with `rubberfric run --resume {}`",
                summary.steps.len(),
                summary.periods.len(),
                out.display()
            );
        } else {
            match last {
                Some(p) => println!(
                    "mu = {:.6} (min {:.6}, max {:.6}, {}) after {} steps, {} Newton iterations, {} cutbacks, {:.1} s",
                    p.mean,
                    p.min,
                    p.max,
                    if summary.steady { "steady" } else { "not yet steady" },
                    summary.steps.len(),
                    summary.newton_iterations,
                    summary.cutbacks,
                    summary.wall_s
                ),
                None => println!("no sliding phase (velocity 0): contact established, {:.1} s", summary.wall_s),
            }
        }
        if let (Some(f), Some(p)) = (&summary.friction, last) {
            let interface = p.mean_interface_force / p.mean_normal_force;
            println!(
                "  interface friction ({}): mu.interface = {interface:.6}, normal traction (geometric, hysteretic) mu - mu.interface = {:.6}",
                f.law.describe(),
                p.mean - interface
            );
            if summary.friction_clamped.points > 0 {
                println!(
                    "  warning: {} evaluations of the friction law beyond its grid were held at the edge values",
                    summary.friction_clamped.points
                );
            }
        }
        if !summary.steady && summary.status != RunStatus::Interrupted {
            if let Some(e) = steady_estimate(&summary.periods) {
                println!(
                    "  the period averages still approach the periodic state geometrically (ratio {:.3} per \
                     period): extrapolated μ∞ ≈ {:.6} (result.json mu.steady_estimate); more \
                     loading.sliding_periods reach it",
                    e.ratio, e.mu
                );
            }
        }
        if !summary.periods.is_empty() {
            let budget = error_budget::error_budget_with(spec, &summary, &measured);
            let show = |t: &error_budget::Term| {
                t.relative
                    .map_or("–".to_string(), |r| format!("{:+.2} %", 100.0 * r))
            };
            let steady = spec.load.method == LoadMethod::Steady;
            println!(
                "  error budget: time integration {} ({}), transient {}, contact {}{}",
                show(&budget.time_integration),
                if steady {
                    "steady solve: exact kernel"
                } else if measured.spectrum.is_ok() {
                    "from the run's stress spectrum"
                } else {
                    "linear prediction"
                },
                show(&budget.transient),
                show(&budget.contact),
                budget
                    .dominant()
                    .map(|(name, _)| format!("; dominant: {}", name.replace('_', " ")))
                    .unwrap_or_default()
            );
            if let Some(r) = budget.resolution.filter(|r| r.under_resolved()) {
                println!(
                    "  warning: the contact zone is under-resolved: its narrowest patch spans {:.1} \
                     elements (fewer than {}); μ may be off by several per cent. Refine the mesh \
                     (discretization.elements_per_wavelength){} or estimate the spatial error \
                     with --error-estimate (result.json error_budget.spatial.elements_across_contact)",
                    r.elements_across,
                    r.threshold,
                    if spec.load.method == LoadMethod::Steady && spec.dim == 2 && spec.contact_adaptation.is_none() {
                        ", place knots on the contact edges (discretization.adapt = \"contact\")"
                    } else {
                        ""
                    }
                );
            }
        }
        let mut listed = written;
        for sub in ["vtk", "checkpoint"] {
            let files = results::files_below(out, sub);
            if !files.is_empty() {
                listed.push(format!(
                    "{} ({} files)",
                    out.join(sub).display(),
                    files.len()
                ));
            }
        }
        println!("results: {}", listed.join(", "));
    }
    Ok(summary.status)
}
