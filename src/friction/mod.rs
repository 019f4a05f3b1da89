//! The load path of an RVE and the homogenized friction coefficient.
//!
//! | file | job |
//! |---|---|
//! | [`schedule`] | the load path as data: pressure ramp, then sliding in whole periods ([`Phase`]) |
//! | [`stepper`] | one output step: SNES solve, adaptive cutback, Uzawa updates, history commit; the state carried between steps ([`RunState`]) |
//! | [`steady`] | steady sliding solved directly: continuation to the state in the surface frame |
//! | [`interrupt`] | SIGINT, SIGTERM, SIGUSR1: stop after the current step with a checkpoint |
//! | [`observe`] | observers of the converged steps: the [`Observer`] seam, terminal progress |
//! | [`strain_spectrum`] | the isochoric stress of the last period per harmonic, recorded for the time-integration term |
//! | [`homogenize`] | `μ = ⟨F_T⟩/⟨F_N⟩` per period, steady-state detection and estimate |
//!
//! [`simulate`] wires the pipeline: resolved scene ([`RveSpec`]) → [`Rve`] → [`RveProblem`] (on
//! this rank's [`Partition`]) → a [`NewtonSolver`] ([`SnesNewton`] under MPI; [`DenseNewton`] in
//! [`simulate_in_process`]) → [`Stepper`] over the [`schedule`], with observers; the sliding
//! stage stops early once the period average of μ is steady ([`homogenize`]). The solver sees
//! the system scaled by a power of two near the inverse force scale
//! ([`crate::assembly::scaled`]), which keeps its absolute thresholds meaningful in any units
//! without changing a result. What a run writes (results, VTK, checkpoint files) belongs to the
//! report layer, which reaches the load path through [`Observer`] and [`CheckpointStore`].

pub mod adapt;
pub mod homogenize;
pub mod interrupt;
pub mod observe;
pub mod schedule;
pub mod steady;
pub mod stepper;
pub mod strain_spectrum;

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::assembly::newton::DenseNewton;
use crate::assembly::scaled::{power_of_two_near_inverse, Scaled, ScaledNewton};
use crate::assembly::NewtonSolver;
use crate::petsc::{Petsc, SnesNewton};
use crate::rve::{ContactSummary, Partition, Rve, RveProblem, RveSpec};

use homogenize::{is_steady, period_stats, PeriodStats, Sample};
use observe::{Observer, Progress};
pub use schedule::Phase;
use schedule::{schedule, Stage};
use stepper::Stepper;
pub use stepper::{NewtonBudget, RunState, StepRecord, UzawaIterate};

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

/// Where the checkpoints of a run go and come from: the report layer's checkpoint files.
pub trait CheckpointStore {
    /// This rank's state from the newest checkpoint, written by a run of `ranks` ranks with
    /// `unknowns` unknowns.
    fn read(&self, rank: usize, ranks: usize, unknowns: usize) -> Result<RunState, String>;
    /// Writes this rank's share of the checkpoint after `steps` steps; returns its folder.
    fn write_share(
        &self,
        rank: usize,
        ranks: usize,
        unknowns: usize,
        steps: usize,
        state: &RunState,
    ) -> Result<PathBuf, String>;
    /// Makes the checkpoint in `dir`, written by every rank, the newest (first rank only).
    fn publish(&self, dir: &Path) -> Result<(), String>;
}

/// What a run measured for its error budget.
#[derive(Clone, Debug)]
pub struct Measured {
    /// The spectral energies `E_m`, `m = 0 … N/2`, of the isochoric stress over the last period
    /// ([`strain_spectrum`]), or why there are none.
    pub spectrum: Result<Vec<f64>, String>,
    /// Augmented Lagrangian: the final Uzawa iterate of every sliding step.
    pub contact_trace: Vec<UzawaIterate>,
}

impl Measured {
    /// Nothing recorded, for the reason `why`.
    pub fn none(why: &str) -> Measured {
        Measured {
            spectrum: Err(why.to_string()),
            contact_trace: Vec::new(),
        }
    }
}

/// Checkpoints and interruption of a run.
#[derive(Clone, Copy, Default)]
pub struct RunControl<'c> {
    /// Write a checkpoint every this many steps (0: never).
    pub checkpoint_every: usize,
    /// Where the checkpoints go (none: no checkpoints).
    pub checkpoints: Option<&'c dyn CheckpointStore>,
    /// Resume from the newest checkpoint of this store.
    pub resume: Option<&'c dyn CheckpointStore>,
    /// Stop after the step during which SIGINT, SIGTERM or SIGUSR1 arrived ([`interrupt`]).
    pub interruptible: bool,
    /// With `resume`: go on sliding even when the checkpoint's run had reached its steady state
    /// (to the scene's `loading.sliding_periods`; `--error-estimate`'s contact continuation).
    pub continue_sliding: bool,
    /// The most Newton iterations the stepped load path may take ([`NewtonBudget`]; none:
    /// unbounded).
    pub budget: Option<NewtonBudget<'c>>,
}

impl RunControl<'_> {
    /// The default checkpoint interval of a run: one sliding period (or the pressure ramp when
    /// there is no sliding).
    pub fn default_interval(spec: &RveSpec) -> usize {
        if spec.load.velocity > 0.0 {
            spec.load.steps_per_period
        } else {
            spec.load.pressure_steps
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
    /// surface position of a steady run ([`crate::rve::profile`]).
    pub contact_profiles: Vec<crate::rve::profile::ContactProfile>,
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

/// Runs the load path of a resolved scene under PETSc (SNES on the MPI world of `petsc`), with
/// no checkpoints and no observers but progress; `progress` receives human-readable progress
/// lines.
pub fn simulate(
    petsc: &Petsc,
    spec: &RveSpec,
    progress: &mut dyn FnMut(&str),
) -> Result<RunSummary, String> {
    simulate_with(
        petsc,
        spec,
        &mut observe::Unobserved,
        &RunControl::default(),
        progress,
    )
    .map(|(s, _)| s)
}

/// [`simulate`] with the caller's `snapshots` observer (the VTK snapshots of the report layer)
/// and checkpoints, resumption and interruption as `control` asks; also returns what the run
/// measured for its error budget ([`Measured`]).
pub fn simulate_with(
    petsc: &Petsc,
    spec: &RveSpec,
    snapshots: &mut dyn Observer,
    control: &RunControl,
    progress: &mut dyn FnMut(&str),
) -> Result<(RunSummary, Measured), String> {
    if spec.contact_adaptation.is_some() && spec.load.method == crate::rve::LoadMethod::Steady {
        return adapt::adapted(petsc, spec, snapshots, control, progress);
    }
    simulate_on_mesh(petsc, spec, snapshots, control, progress)
}

/// [`simulate_with`] on the mesh the spec describes (no contact adaptation).
fn simulate_on_mesh(
    petsc: &Petsc,
    spec: &RveSpec,
    snapshots: &mut dyn Observer,
    control: &RunControl,
    progress: &mut dyn FnMut(&str),
) -> Result<(RunSummary, Measured), String> {
    let start = Instant::now();
    let text = |e: &dyn std::fmt::Display| e.to_string();
    let (rank, size) = (petsc.rank(), petsc.size());
    let (rve, partition) = this_rank(spec, rank, size)?;
    let mut problem = RveProblem::new(&rve, spec, &partition).map_err(|e| text(&e))?;
    let steady_method = spec.load.method == crate::rve::LoadMethod::Steady;
    if steady_method && control.resume.is_some() {
        return Err(
            "--resume: a steady run (loading.method = \"steady\") is one solve and writes no checkpoints"
                .into(),
        );
    }
    // The solver defaults chosen for this run end with it (declared before the solver, so that
    // they outlive it).
    let _defaults = crate::petsc::DefaultsScope::open();
    steady_defaults(petsc, spec, &mut problem)?;
    let pattern = problem.jacobian_pattern().map_err(|e| text(&e))?;
    let factor = power_of_two_near_inverse(spec.force_scale);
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
        let (mut summary, report) = steady::load_path(
            spec,
            &rve,
            problem,
            &mut solver,
            snapshots,
            (rank, size),
            control.interruptible,
            start,
            progress,
        )?;
        summary.steady_report = Some(report);
        return Ok((summary, Measured::none("steady sliding")));
    }
    let tty = observe::step_lines(rank);
    let observers = Observers {
        progress: Progress::new(tty, progress),
        snapshots,
        spectrum: spectrum_of(spec),
    };
    let run = Run {
        spec,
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
    crate::petsc::policy::steady_defaults(
        petsc,
        spec.steady_tangent == crate::scene::SteadyTangent::Line,
        spec.steady_tangent == crate::scene::SteadyTangent::Band,
        problem.n_unknowns(),
        saddle_point,
    )
}

/// Sets up the solver of a resolved scene's RVE as a run would, and runs nothing: with PETSc's
/// `-help` among the options, PETSc prints the options of every object the run uses (SNES, KSP,
/// PC, …).
pub fn solver_help(petsc: &Petsc, spec: &RveSpec) -> Result<(), String> {
    let text = |e: &dyn std::fmt::Display| e.to_string();
    let (rank, size) = (petsc.rank(), petsc.size());
    let (rve, partition) = this_rank(spec, rank, size)?;
    let mut problem = RveProblem::new(&rve, spec, &partition).map_err(|e| text(&e))?;
    steady_defaults(petsc, spec, &mut problem)?;
    let pattern = problem.jacobian_pattern().map_err(|e| text(&e))?;
    let factor = power_of_two_near_inverse(spec.force_scale);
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

/// Runs the load path of a resolved scene in this process, without PETSc or MPI, with the dense
/// Newton solver of [`crate::assembly::newton`]: for small RVEs (a few thousand DOFs) in tests.
pub fn simulate_in_process(
    spec: &RveSpec,
    progress: &mut dyn FnMut(&str),
) -> Result<RunSummary, String> {
    let start = Instant::now();
    let text = |e: &dyn std::fmt::Display| e.to_string();
    if spec.load.method == crate::rve::LoadMethod::Steady {
        return Err(
            "loading.method = \"steady\" runs under PETSc (Jacobian-free Newton–Krylov); the in-process \
             dense solver runs time stepping only"
                .into(),
        );
    }
    let rve = Rve::new(spec).map_err(|e| text(&e))?;
    let problem = RveProblem::new(&rve, spec, &Partition::serial(&rve)).map_err(|e| text(&e))?;
    let factor = power_of_two_near_inverse(spec.force_scale);
    let mut dense = DenseNewton::new(
        crate::assembly::NonlinearSystem::n_unknowns(&problem),
        spec.newton.absolute * factor,
        spec.newton.relative,
        spec.newton.max_iterations,
    );
    let mut solver = ScaledNewton::new(&mut dense, factor);
    let mut unobserved = observe::Unobserved;
    let observers = Observers {
        progress: Progress::new(false, progress),
        snapshots: &mut unobserved,
        spectrum: spectrum_of(spec),
    };
    let control = RunControl::default();
    let run = Run {
        spec,
        rve: &rve,
        owned: 0..crate::assembly::NonlinearSystem::n_unknowns(&problem),
        rank: 0,
        ranks: 1,
        control: &control,
    };
    run.load_path(problem, &mut solver, observers, start)
        .map(|(s, _)| s)
}

/// The record of the isochoric stress over the last sliding period of a run.
fn spectrum_of(spec: &RveSpec) -> strain_spectrum::StrainSpectrum {
    let branches = spec.linear.prony_moduli.len();
    let steps = if spec.load.velocity > 0.0 {
        spec.load.steps_per_period
    } else {
        0
    };
    strain_spectrum::StrainSpectrum::new(steps, branches)
}

/// The observers of a run.
struct Observers<'p, 'd> {
    progress: Progress<'p>,
    snapshots: &'d mut dyn Observer,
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
    spec: &'r RveSpec,
    rve: &'r Rve,
    /// This rank's owned unknowns.
    owned: Range<usize>,
    rank: usize,
    ranks: usize,
    control: &'r RunControl<'r>,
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
    ) -> Result<(RunSummary, Measured), String> {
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
        let resumed = match self.control.resume {
            Some(store) => {
                let state = store.read(self.rank, self.ranks, unknowns);
                Some(agreed(&*solver, state, "reading the checkpoint")?)
            }
            None => None,
        };
        let mut stepper = Stepper::new(spec, solver, problem);
        stepper.budget = self.control.budget;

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
                            &mut *observers.snapshots,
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
                    if let (Some(store), true) = (
                        self.control.checkpoints,
                        due || interrupted || (steady && every > 0),
                    ) {
                        let wall_s = wall_before + start.elapsed().as_secs_f64();
                        let so_far = SoFar {
                            steps: &steps,
                            periods: &periods,
                            steady,
                            wall_s,
                            stress_window: observers.spectrum.window_values(),
                        };
                        self.checkpoint(store, &mut stepper, so_far)?;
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
        let final_profile =
            crate::rve::profile::capture(&mut *stepper.solver, &mut stepper.problem, 0)?;
        // The plate's reaction on the rubber: minus the internal forces on the fixed DOFs.
        let top_reaction = stepper
            .solver
            .sum_over_ranks(stepper.problem.fixed_force().map(|f| -f));
        let measured = Measured {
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
    fn checkpoint(
        &self,
        store: &dyn CheckpointStore,
        stepper: &mut Stepper,
        so_far: SoFar,
    ) -> Result<(), String> {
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
        let written = store.write_share(self.rank, self.ranks, unknowns, steps.len(), &state);
        let dir = agreed(&*stepper.solver, written, "writing the checkpoint")?;
        fault("kill-before-publish", steps.len(), self.rank);
        let published = if root { store.publish(&dir) } else { Ok(()) };
        agreed(&*stepper.solver, published, "writing the checkpoint")
    }
}
