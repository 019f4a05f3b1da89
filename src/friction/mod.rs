//! Friction homogenization: the RVE load path and the homogenized friction coefficient.
//!
//! | file | job |
//! |---|---|
//! | [`schedule`] | the load path as data: pressure ramp, then sliding in whole periods ([`Phase`]) |
//! | [`stepper`] | one output step: SNES solve, adaptive cutback, Uzawa updates, history commit |
//! | [`steady`] | steady sliding solved directly: continuation to the state in the surface frame |
//! | [`checkpoint`] | the state carried between steps, written atomically and read back to resume |
//! | [`interrupt`] | SIGINT, SIGTERM, SIGUSR1: stop after the current step with a checkpoint |
//! | [`observe`] | observers of the converged steps: terminal progress, VTK snapshots |
//! | [`profile`] | the contact pressure and gap along the face in the surface frame (`contact_profile.csv`) |
//! | [`error_budget`] | the terms of μ's error a single run can estimate (time integration, transient, contact) |
//! | [`strain_spectrum`] | the isochoric stress of the last period per harmonic: the time-integration term |
//! | [`contact_sensitivity`] | the Uzawa iterates of each step: the contact-tolerance term |
//! | [`homogenize`] | `μ = ⟨F_T⟩/⟨F_N⟩` per period, steady-state detection and estimate |
//! | [`results`] | `result.json`, `timeseries.csv`, `contact_profile.csv`, `mu.svg` |
//! | [`sweep`] | a scene over a grid of pressures and velocities |
//! | [`vtk`] | VTK snapshots for ParaView |
//!
//! [`simulate`] wires the pipeline: scene → [`RveSpec`] → [`Rve`] → [`RveProblem`] (on this rank's
//! [`Partition`]) → a [`NewtonSolver`] ([`SnesNewton`] under MPI; [`DenseNewton`] in
//! [`simulate_in_process`]) → [`Stepper`] over the [`schedule`], with observers; the sliding stage
//! stops early once the period average of μ is steady ([`homogenize`]). The solver sees the
//! system scaled by a power of two near the inverse force scale ([`crate::assembly::scaled`]),
//! which keeps its absolute thresholds meaningful in any units without changing a result.

pub mod checkpoint;
pub mod contact_sensitivity;
pub mod error_budget;
pub mod error_estimate;
pub mod homogenize;
pub mod interrupt;
pub mod observe;
pub mod profile;
pub mod results;
pub mod schedule;
pub mod steady;
pub mod stepper;
pub mod strain_spectrum;
pub mod sweep;
pub mod target;
pub mod vtk;

use std::io::IsTerminal;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::assembly::newton::DenseNewton;
use crate::assembly::scaled::{power_of_two_near_inverse, Scaled, ScaledNewton};
use crate::assembly::NewtonSolver;
use crate::petsc::{Petsc, SnesNewton};
use crate::rve::{ContactSummary, Partition, Rve, RveProblem, RveSpec};
use crate::scene::Scene;

use checkpoint::RunState;
use homogenize::{is_steady, period_stats, PeriodStats, Sample};
use observe::{Observer, Progress, VtkSnapshots};
pub use schedule::Phase;
use schedule::{schedule, Stage};
pub use stepper::StepRecord;
use stepper::Stepper;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunStatus {
    /// The sliding reached the steady state (or the load path has no sliding).
    Complete,
    /// All `loading.sliding_periods` ran without the period average of μ becoming steady.
    NotSteady,
    /// Stopped by SIGINT, SIGTERM or SIGUSR1 after a step; a checkpoint resumes it.
    Interrupted,
}

impl RunStatus {
    /// The name in `result.json`.
    pub fn name(self) -> &'static str {
        match self {
            RunStatus::Complete => "complete",
            RunStatus::NotSteady => "not_steady",
            RunStatus::Interrupted => "interrupted",
        }
    }
}

/// Checkpoints and interruption of a run.
#[derive(Clone, Debug, Default)]
pub struct RunControl {
    /// Write a checkpoint into `out/checkpoint` every this many steps (0: never).
    pub checkpoint_every: usize,
    /// The output folder the checkpoints go into (none: no checkpoints).
    pub out: Option<PathBuf>,
    /// Resume from the newest checkpoint in this output folder.
    pub resume: Option<PathBuf>,
    /// Stop after the step during which SIGINT, SIGTERM or SIGUSR1 arrived ([`interrupt`]).
    pub interruptible: bool,
    /// With `resume`: go on sliding even when the checkpoint's run had reached its steady state
    /// (to the scene's `loading.sliding_periods`; `--error-estimate`'s contact continuation).
    pub continue_sliding: bool,
}

impl RunControl {
    /// The default checkpoint interval of a scene: one sliding period (or the pressure ramp
    /// when there is no sliding).
    pub fn default_interval(scene: &Scene) -> usize {
        if scene.loading.velocity > 0.0 {
            scene.loading.steps_per_period as usize
        } else {
            scene.loading.pressure_steps as usize
        }
    }
}

/// Everything a run produced.
#[derive(Clone, Debug)]
pub struct RunSummary {
    pub status: RunStatus,
    /// The number of steps read from the checkpoint this run resumed from (0: a fresh run).
    pub resumed_steps: usize,
    pub steps: Vec<StepRecord>,
    pub periods: Vec<PeriodStats>,
    pub steady: bool,
    pub dofs: usize,
    /// Contact multiplier unknowns (0 unless contact uses Lagrange multipliers).
    pub multipliers: usize,
    pub ranks: usize,
    pub newton_iterations: usize,
    pub cutbacks: usize,
    pub uzawa_updates: usize,
    /// Lagrange multipliers: failed solves retried with the Fischer–Burmeister rows.
    pub complementarity_retries: usize,
    /// Friction tables: face points beyond the grid, summed over the converged states.
    pub friction_clamped: crate::contact::Excursion,
    /// The interface friction of the run (`None`: frictionless).
    pub friction: Option<crate::contact::Friction>,
    pub wall_s: f64,
    pub history_values: usize,
    pub final_contact: ContactSummary,
    /// Reaction on the rubber at the fixed top DOFs at the final state (balances the contact force).
    pub top_reaction: [f64; 3],
    /// Steady sliding solved directly: how the state was reached (`None`: time stepping).
    pub steady_report: Option<steady::SteadyReport>,
    /// The contact profiles in the surface frame: the final state of time stepping, every solved
    /// surface position of a steady run ([`profile`]).
    pub contact_profiles: Vec<profile::ContactProfile>,
}

/// Runs a scene and writes its results into `out`; returns how the run ended.
pub fn run_scene(
    petsc: &Petsc,
    scene: &Scene,
    out: &Path,
    control: &RunControl,
) -> Result<RunStatus, String> {
    let verbose = petsc.rank() == 0;
    let spec = RveSpec::from_scene(scene).map_err(|e| e.to_string())?;
    if verbose {
        println!(
            "rubberfric: {}",
            if scene.title.is_empty() {
                "scene"
            } else {
                &scene.title
            }
        );
        let groups: Vec<String> = scene
            .dimensionless_groups()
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
    let vtk_dir = (scene.output.vtk_every > 0).then(|| out.join("vtk"));
    let (summary, measured) =
        simulate_measured(petsc, scene, vtk_dir.as_deref(), control, &mut |line| {
            if verbose {
                println!("{line}");
            }
        })?;
    if petsc.rank() == 0 {
        let written = results::write_all_with(scene, &summary, &measured, out)
            .map_err(|e| format!("writing results into {}: {e}", out.display()))?;
        let last = summary.periods.last();
        if summary.status == RunStatus::Interrupted {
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
            if let Some(e) = homogenize::steady_estimate(&summary.periods) {
                println!(
                    "  the period averages still approach the periodic state geometrically (ratio {:.3} per \
                     period): extrapolated μ∞ ≈ {:.6} (result.json mu.steady_estimate); more \
                     loading.sliding_periods reach it",
                    e.ratio, e.mu
                );
            }
        }
        if !summary.periods.is_empty() {
            let budget = error_budget::error_budget_with(scene, &summary, &measured);
            let show = |t: &error_budget::Term| {
                t.relative
                    .map_or("–".to_string(), |r| format!("{:+.2} %", 100.0 * r))
            };
            let steady = scene.loading.method == crate::scene::LoadMethod::Steady;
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

/// The RVE built for `size` ranks and the share of rank `rank`.
fn this_rank(spec: &RveSpec, rank: usize, size: usize) -> Result<(Rve, Partition), String> {
    let rve = Rve::partitioned(spec, size).map_err(|e| e.to_string())?;
    let ranges = rve.ownership_ranges(size).map_err(|e| e.to_string())?;
    let partition = Partition {
        rank,
        ranks: size,
        owned: ranges[rank].clone(),
    };
    Ok((rve, partition))
}

/// Runs the load path of a scene under PETSc (SNES on the MPI world of `petsc`); `progress`
/// receives human-readable progress lines. With `vtk_dir`, a VTK snapshot is written there every
/// `output.vtk_every` steps (and a `.pvd`).
pub fn simulate(
    petsc: &Petsc,
    scene: &Scene,
    vtk_dir: Option<&Path>,
    progress: &mut dyn FnMut(&str),
) -> Result<RunSummary, String> {
    simulate_with(petsc, scene, vtk_dir, &RunControl::default(), progress)
}

/// [`simulate`] with checkpoints, resumption and interruption as `control` asks.
pub fn simulate_with(
    petsc: &Petsc,
    scene: &Scene,
    vtk_dir: Option<&Path>,
    control: &RunControl,
    progress: &mut dyn FnMut(&str),
) -> Result<RunSummary, String> {
    simulate_measured(petsc, scene, vtk_dir, control, progress).map(|(s, _)| s)
}

/// [`simulate_with`], also returning what the run measured for its error budget
/// ([`error_budget::Measured`]).
pub fn simulate_measured(
    petsc: &Petsc,
    scene: &Scene,
    vtk_dir: Option<&Path>,
    control: &RunControl,
    progress: &mut dyn FnMut(&str),
) -> Result<(RunSummary, error_budget::Measured), String> {
    let start = Instant::now();
    let text = |e: &dyn std::fmt::Display| e.to_string();
    let (rank, size) = (petsc.rank(), petsc.size());
    let spec = RveSpec::from_scene(scene).map_err(|e| text(&e))?;
    let (rve, partition) = this_rank(&spec, rank, size)?;
    let mut problem = RveProblem::new(&rve, &spec, &partition).map_err(|e| text(&e))?;
    let steady_method = spec.load.method == crate::scene::LoadMethod::Steady;
    if steady_method && control.resume.is_some() {
        return Err(
            "--resume: a steady run (loading.method = \"steady\") is one solve and writes no checkpoints"
                .into(),
        );
    }
    // The solver defaults chosen for this run end with it (declared before the solver, so that
    // they outlive it).
    let _defaults = crate::petsc::DefaultsScope::open();
    steady_defaults(petsc, &spec, &mut problem)?;
    let pattern = problem.jacobian_pattern().map_err(|e| text(&e))?;
    let factor = power_of_two_near_inverse(scene.force_scale());
    let owned_start = problem.owned().start;
    let mut snes = SnesNewton::new(
        petsc.world(),
        &mut Scaled::new(&mut problem, factor),
        owned_start,
        &pattern,
        (
            spec.newton.absolute * factor,
            spec.newton.relative,
            spec.newton.max_iterations,
        ),
    )
    .map_err(|e| text(&e))?;
    // The pattern is in PETSc's matrix now (at 3D p = 2 it is 2.9 kB per unknown).
    let owned_rows = owned_start..owned_start + pattern.len();
    drop(pattern);
    let mut solver = ScaledNewton::new(&mut snes, factor);
    if steady_method {
        let mut snapshots = VtkSnapshots::new(vtk_dir, scene.output.vtk_every as usize);
        let (mut summary, report) = steady::load_path(
            &spec,
            &rve,
            problem,
            &mut solver,
            &mut snapshots,
            size,
            start,
            progress,
        )?;
        summary.steady_report = Some(report);
        return Ok((summary, error_budget::Measured::none("steady sliding")));
    }
    let tty = std::io::stdout().is_terminal() && rank == 0;
    let observers = Observers {
        progress: Progress::new(tty, progress),
        snapshots: VtkSnapshots::new(vtk_dir, scene.output.vtk_every as usize)
            .on_rank(rank, size)
            .with_surface(vtk::SurfaceFrame {
                shape: spec.surface.clone(),
                drop: spec.surface_drop,
                length: spec.length,
                width: spec.width,
                // Eight points per element edge along the face.
                samples: [
                    8 * spec.elements[0] + 1,
                    8 * spec.elements.get(2).copied().unwrap_or(1) + 1,
                ],
            }),
        spectrum: spectrum_of(scene),
    };
    let run = Run {
        scene,
        spec: &spec,
        rve: &rve,
        // The unknowns the solver owns on this rank: its rows of the Jacobian.
        owned: owned_rows,
        rank,
        ranks: size,
        control,
    };
    run.load_path(problem, &mut solver, observers, start)
}

/// The steady solver's PETSc defaults for `problem` (nothing for time stepping): its tangent, its
/// size, and whether it is a saddle point (contact multipliers or a pressure field).
fn steady_defaults(petsc: &Petsc, spec: &RveSpec, problem: &mut RveProblem) -> Result<(), String> {
    use crate::assembly::NonlinearSystem;
    if !problem.is_steady() {
        return Ok(());
    }
    let saddle_point = problem
        .fields()
        .iter()
        .any(|f| f.name == "multiplier" || f.name == "pressure");
    steady::solver_defaults(
        petsc,
        spec.steady_tangent,
        problem.n_unknowns(),
        saddle_point,
    )
}

/// Sets up the solver of a scene's RVE as a run would, and runs nothing: with PETSc's `-help`
/// among the options, PETSc prints the options of every object the run uses (SNES, KSP, PC, …).
pub fn solver_help(petsc: &Petsc, scene: &Scene) -> Result<(), String> {
    let text = |e: &dyn std::fmt::Display| e.to_string();
    let (rank, size) = (petsc.rank(), petsc.size());
    let spec = RveSpec::from_scene(scene).map_err(|e| text(&e))?;
    let (rve, partition) = this_rank(&spec, rank, size)?;
    let mut problem = RveProblem::new(&rve, &spec, &partition).map_err(|e| text(&e))?;
    steady_defaults(petsc, &spec, &mut problem)?;
    let pattern = problem.jacobian_pattern().map_err(|e| text(&e))?;
    let factor = power_of_two_near_inverse(scene.force_scale());
    let owned_start = problem.owned().start;
    SnesNewton::new(
        petsc.world(),
        &mut Scaled::new(&mut problem, factor),
        owned_start,
        &pattern,
        (
            spec.newton.absolute * factor,
            spec.newton.relative,
            spec.newton.max_iterations,
        ),
    )
    .map_err(|e| text(&e))?;
    Ok(())
}

/// Runs the load path of a scene in this process, without PETSc or MPI, with the dense Newton
/// solver of [`crate::assembly::newton`]: for small RVEs (a few thousand DOFs) in tests.
pub fn simulate_in_process(
    scene: &Scene,
    progress: &mut dyn FnMut(&str),
) -> Result<RunSummary, String> {
    let start = Instant::now();
    let text = |e: &dyn std::fmt::Display| e.to_string();
    let spec = RveSpec::from_scene(scene).map_err(|e| text(&e))?;
    if spec.load.method == crate::scene::LoadMethod::Steady {
        return Err(
            "loading.method = \"steady\" runs under PETSc (Jacobian-free Newton–Krylov); the in-process \
             dense solver runs time stepping only"
                .into(),
        );
    }
    let rve = Rve::new(&spec).map_err(|e| text(&e))?;
    let problem = RveProblem::new(&rve, &spec, &Partition::serial(&rve)).map_err(|e| text(&e))?;
    let factor = power_of_two_near_inverse(scene.force_scale());
    let mut dense = DenseNewton::new(
        crate::assembly::NonlinearSystem::n_unknowns(&problem),
        spec.newton.absolute * factor,
        spec.newton.relative,
        spec.newton.max_iterations,
    );
    let mut solver = ScaledNewton::new(&mut dense, factor);
    let observers = Observers {
        progress: Progress::new(false, progress),
        snapshots: VtkSnapshots::new(None, 0),
        spectrum: spectrum_of(scene),
    };
    let control = RunControl::default();
    let run = Run {
        scene,
        spec: &spec,
        rve: &rve,
        owned: 0..crate::assembly::NonlinearSystem::n_unknowns(&problem),
        rank: 0,
        ranks: 1,
        control: &control,
    };
    run.load_path(problem, &mut solver, observers, start)
        .map(|(s, _)| s)
}

/// The record of the isochoric stress over the last sliding period of a scene's run.
fn spectrum_of(scene: &Scene) -> strain_spectrum::StrainSpectrum {
    let branches = match &scene.material {
        crate::scene::Material::Viscoelastic { branches, .. } => branches.len(),
        _ => 0,
    };
    let steps = if scene.loading.velocity > 0.0 {
        scene.loading.steps_per_period as usize
    } else {
        0
    };
    strain_spectrum::StrainSpectrum::new(steps, branches)
}

/// The observers of a run.
struct Observers<'p, 'd> {
    progress: Progress<'p>,
    snapshots: VtkSnapshots<'d>,
    spectrum: strain_spectrum::StrainSpectrum,
}

/// What a run has recorded up to a checkpoint.
struct SoFar<'s> {
    steps: &'s [StepRecord],
    periods: &'s [PeriodStats],
    steady: bool,
    wall_s: f64,
    /// This rank's stress record of the spectrum term.
    stress_window: Vec<f64>,
}

/// What a run is about: the scene resolved, this rank's share, and the control of checkpoints
/// and interruption.
struct Run<'r> {
    scene: &'r Scene,
    spec: &'r RveSpec,
    rve: &'r Rve,
    /// This rank's owned unknowns.
    owned: Range<usize>,
    rank: usize,
    ranks: usize,
    control: &'r RunControl,
}

/// Fault injection for the checkpoint tests: with `RUBBERFRIC_FAULT=POINT:N` (or `POINT:N@R`, on
/// rank `R` only) in the environment the process acts at `POINT` of step `N`: `kill-after-step`
/// kills itself with SIGKILL after the step's observers (before its checkpoint);
/// `kill-before-publish` after the step's checkpoint files are written, before
/// `checkpoint/latest` names them; `interrupt-after-step` sends itself SIGINT after the step's
/// observers.
fn fault(point: &str, step: usize, rank: usize) {
    let Ok(spec) = std::env::var("RUBBERFRIC_FAULT") else {
        return;
    };
    let (at, only) = match spec.split_once('@') {
        Some((at, r)) => (at, r.parse::<usize>().ok()),
        None => (spec.as_str(), None),
    };
    if only.is_some_and(|r| r != rank) {
        return;
    }
    let signal = match point {
        "interrupt-after-step" => libc::SIGINT,
        _ => libc::SIGKILL,
    };
    if at.split_once(':') == Some((point, &step.to_string())) {
        unsafe {
            libc::raise(signal);
        }
    }
}

/// Whether any rank reports `local` (an all-reduce through the solver's communicator).
fn any_rank(solver: &dyn NewtonSolver, local: bool) -> bool {
    solver.sum_over_ranks([local as u8 as f64, 0.0, 0.0])[0] > 0.0
}

/// `result` on this rank, or an error on every rank when it failed on any.
fn agreed<T>(
    solver: &dyn NewtonSolver,
    result: Result<T, String>,
    what: &str,
) -> Result<T, String> {
    let failed = any_rank(solver, result.is_err());
    match result {
        Err(e) => Err(e),
        Ok(_) if failed => Err(format!("{what} failed on another rank")),
        Ok(v) => Ok(v),
    }
}

impl Run<'_> {
    /// The load path with any Newton solver: first iterate (or the state of the checkpoint
    /// resumed), the schedule's stages with the stepper, steady-state detection, checkpoints,
    /// interruption, and the summary.
    fn load_path(
        &self,
        mut problem: RveProblem,
        solver: &mut dyn NewtonSolver,
        mut observers: Observers,
        start: Instant,
    ) -> Result<(RunSummary, error_budget::Measured), String> {
        let (spec, rve) = (self.spec, self.rve);
        // First iterate: translate the RVE down until the nodes nearest the crests are in
        // contact by the first-contact margin, so the first Jacobian is regular.
        let depth = problem
            .contact_translation(spec.first_contact_margin)
            .map_err(|e| format!("initial contact: {e:?}"))?;
        solver.set_owned(&problem.initial_guess(depth))?;
        let history_values = problem.history_values();
        let multipliers = problem.n_multipliers();
        let unknowns = crate::assembly::NonlinearSystem::n_unknowns(&problem);
        let resumed = match &self.control.resume {
            Some(dir) => {
                let state = checkpoint::read(dir, self.rank, self.ranks, unknowns);
                Some(agreed(&*solver, state, "reading the checkpoint")?)
            }
            None => None,
        };
        let mut stepper = Stepper::new(spec, solver, problem);

        let done_before = resumed.as_ref().map_or(0, |s| s.steps.len());
        let mut wall_before = 0.0;
        let (mut steps, mut periods, mut steady) = (Vec::new(), Vec::new(), false);
        if let Some(state) = resumed {
            let restored = self.restore(&mut stepper, &state).and_then(|()| {
                observers
                    .spectrum
                    .restore_window(&state.stress_window, &stepper.problem)
                    .map_err(|e| format!("--resume: {e}"))
            });
            agreed(&*stepper.solver, restored, "restoring the checkpoint")?;
            // The contact state at the converged solution, as the step that wrote the checkpoint
            // left it (collective).
            stepper
                .contact_summary()
                .map_err(|e| format!("--resume: contact at the checkpoint's state: {e}"))?;
            observers.snapshots.resume(&state.steps, self.rank == 0);
            (steps, periods, steady, wall_before) =
                (state.steps, state.periods, state.steady, state.wall_s);
            steady &= !self.control.continue_sliding;
            observers.progress.resumed(steps.len(), periods.len());
        }

        let mut interrupted = false;
        let mut time = 0.0;
        let mut index = 0usize;
        'stages: for stage in schedule(&spec.load) {
            if steady {
                break;
            }
            for period in stage.periods(time) {
                let mut samples: Vec<Sample> = Vec::with_capacity(period.len());
                for (j, step) in period.iter().enumerate() {
                    index += 1;
                    time = step.time;
                    let fresh = index > done_before;
                    let rec = if fresh {
                        let clamped_before = stepper.totals.clamped;
                        let rec = stepper.advance(step, index)?;
                        if clamped_before.points == 0 && stepper.totals.clamped.points > 0 {
                            if let Some(f) = spec.friction.as_ref() {
                                observers.progress.note(&format!(
                                    "  warning: step {index}: {} (held at the edge values; counted in \
                                     result.json friction.clamped_evaluations)",
                                    crate::rve::outside_message(f, &stepper.totals.clamped)
                                ));
                            }
                        }
                        steps.push(rec);
                        let list: [&mut dyn Observer; 3] = [
                            &mut observers.progress,
                            &mut observers.snapshots,
                            &mut observers.spectrum,
                        ];
                        for o in list {
                            o.step(
                                step,
                                &rec,
                                index,
                                &mut *stepper.solver,
                                &mut stepper.problem,
                            )?;
                        }
                        rec
                    } else {
                        steps[index - 1]
                    };
                    samples.push(Sample {
                        normal_force: rec.normal_force,
                        tangential_force: rec.tangential_force,
                        interface_force: rec.interface_force,
                    });
                    if !fresh {
                        continue;
                    }
                    if let (Stage::Slide { .. }, true) = (stage, j + 1 == period.len()) {
                        let stats = period_stats(&samples).expect("a period has steps");
                        observers.progress.period(
                            period[0].period.unwrap_or(0),
                            &stats,
                            stepper.totals.newton,
                        );
                        steady = periods.last().is_some_and(|last| {
                            is_steady(
                                last,
                                &stats,
                                spec.load.steady_tolerance,
                                spec.load.steady_tolerance_absolute,
                            )
                        });
                        periods.push(stats);
                    }
                    fault("kill-after-step", index, self.rank);
                    fault("interrupt-after-step", index, self.rank);
                    interrupted = self.control.interruptible
                        && any_rank(&*stepper.solver, interrupt::requested());
                    let every = self.control.checkpoint_every;
                    let due = every > 0 && index % every == 0;
                    if let (Some(out), true) = (&self.control.out, due || interrupted || steady) {
                        let wall_s = wall_before + start.elapsed().as_secs_f64();
                        let so_far = SoFar {
                            steps: &steps,
                            periods: &periods,
                            steady,
                            wall_s,
                            stress_window: observers.spectrum.window_values(),
                        };
                        self.checkpoint(out, &mut stepper, so_far)?;
                    }
                    if interrupted || steady {
                        break 'stages;
                    }
                }
            }
            if let Stage::Ramp { pressure, .. } = stage {
                if index > done_before {
                    observers.progress.ramp_done(
                        pressure,
                        steps.last().map_or(0.0, |s| s.contact_fraction),
                        stepper.totals.newton,
                    );
                }
            }
        }
        let final_contact = stepper
            .contact_summary()
            .map_err(|e| format!("contact at the final state: {e}"))?;
        let final_profile = profile::capture(&mut *stepper.solver, &mut stepper.problem, 0)?;
        // The plate's reaction on the rubber: minus the internal forces on the fixed DOFs.
        let top_reaction = stepper
            .solver
            .sum_over_ranks(stepper.problem.fixed_force().map(|f| -f));
        let measured = error_budget::Measured {
            spectrum: observers.spectrum.energies(&*stepper.solver),
            contact_trace: std::mem::take(&mut stepper.contact_trace),
        };
        let status = if interrupted {
            RunStatus::Interrupted
        } else if steady || spec.load.sliding_time_step.is_none() {
            RunStatus::Complete
        } else {
            RunStatus::NotSteady
        };
        let summary = RunSummary {
            status,
            resumed_steps: done_before,
            steps,
            periods,
            steady,
            dofs: rve.n_dofs(),
            multipliers,
            ranks: self.ranks,
            newton_iterations: stepper.totals.newton,
            cutbacks: stepper.totals.cutbacks,
            uzawa_updates: stepper.totals.uzawa,
            complementarity_retries: stepper.totals.complementarity_retries,
            friction_clamped: stepper.totals.clamped,
            friction: spec.friction.clone(),
            wall_s: wall_before + start.elapsed().as_secs_f64(),
            history_values,
            final_contact,
            top_reaction,
            steady_report: None,
            contact_profiles: vec![final_profile],
        };
        Ok((summary, measured))
    }

    /// Puts the stepper into the state of a checkpoint: solution, history, multipliers, plate
    /// reaction, carried sub-step and totals (local to this rank, no communication).
    fn restore(&self, stepper: &mut Stepper, state: &RunState) -> Result<(), String> {
        let owned = state
            .solution
            .get(self.owned.clone())
            .ok_or("the checkpoint's solution is shorter than this rank's unknowns")?;
        stepper.solver.set_owned(owned)?;
        stepper
            .problem
            .restore_committed(&state.history, state.fixed_force)
            .map_err(|e| format!("--resume: {e}"))?;
        stepper
            .problem
            .restore_multipliers(&state.multipliers)
            .map_err(|e| format!("--resume: contact multipliers: {e}"))?;
        stepper.problem.state = state.problem_state;
        if stepper.problem.has_friction() {
            // The slip rate of the next step starts from the restored state.
            let u = stepper.solver.read_values(&stepper.problem)?;
            stepper
                .problem
                .commit_slip_state(&u)
                .map_err(|e| format!("--resume: friction: {e}"))?;
        }
        stepper.restore_carried(
            state.fraction,
            state.converged,
            state.totals,
            state.increment.clone(),
        );
        Ok(())
    }

    /// Writes a checkpoint after the last of `so_far.steps` (collective: every rank its share).
    fn checkpoint(&self, out: &Path, stepper: &mut Stepper, so_far: SoFar) -> Result<(), String> {
        let SoFar {
            steps,
            periods,
            steady,
            wall_s,
            stress_window,
        } = so_far;
        let solution = stepper.solver.gather_on_root()?.unwrap_or_default();
        let problem = &stepper.problem;
        let root = self.rank == 0;
        let state = RunState {
            steps: if root { steps.to_vec() } else { Vec::new() },
            periods: if root { periods.to_vec() } else { Vec::new() },
            steady,
            solution,
            history: problem.history().to_vec(),
            multipliers: problem.multipliers(),
            fixed_force: problem.fixed_force(),
            fraction: stepper.carried_fraction(),
            converged: stepper.converged,
            problem_state: problem.state,
            totals: stepper.totals,
            increment: stepper.carried_increment(),
            wall_s,
            stress_window,
        };
        let unknowns = crate::assembly::NonlinearSystem::n_unknowns(problem);
        let written = checkpoint::write_share(
            out,
            self.rank,
            self.ranks,
            self.scene,
            unknowns,
            steps.len(),
            &state,
        );
        let dir = agreed(&*stepper.solver, written, "writing the checkpoint")?;
        fault("kill-before-publish", steps.len(), self.rank);
        let published = if root {
            checkpoint::publish(out, &dir)
        } else {
            Ok(())
        };
        agreed(&*stepper.solver, published, "writing the checkpoint")
    }
}
