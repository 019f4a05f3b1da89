//! Friction homogenization: the RVE load path and the homogenized friction coefficient.
//!
//! | file | job |
//! |---|---|
//! | [`schedule`] | the load path as data: pressure ramp, then sliding in whole periods ([`Phase`]) |
//! | [`stepper`] | one output step: SNES solve, adaptive cutback, Uzawa updates, history commit |
//! | [`observe`] | observers of the converged steps: terminal progress, VTK snapshots |
//! | [`homogenize`] | `μ = ⟨F_T⟩/⟨F_N⟩` per period, steady-state detection and estimate |
//! | [`results`] | `result.json`, `timeseries.csv`, `mu.svg` |
//! | [`sweep`] | a scene over a grid of pressures and velocities |
//! | [`vtk`] | VTK snapshots for ParaView |
//!
//! [`simulate`] wires the pipeline: scene → [`RveSpec`] → [`Rve`] → [`RveProblem`] (on this rank's
//! [`Partition`]) → a [`NewtonSolver`] ([`SnesNewton`] under MPI; [`DenseNewton`] in
//! [`simulate_in_process`]) → [`Stepper`] over the [`schedule`], with observers; the sliding stage
//! stops early once the period average of μ is steady ([`homogenize`]).

pub mod homogenize;
pub mod observe;
pub mod results;
pub mod schedule;
pub mod stepper;
pub mod sweep;
pub mod vtk;

use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

use crate::assembly::newton::DenseNewton;
use crate::assembly::NewtonSolver;
use crate::petsc::{Petsc, SnesNewton};
use crate::rve::{ContactSummary, Partition, Rve, RveProblem, RveSpec};
use crate::scene::Scene;

use homogenize::{is_steady, period_stats, PeriodStats, Sample};
use observe::{Observer, Progress, VtkSnapshots};
pub use schedule::Phase;
use schedule::{schedule, Stage};
pub use stepper::StepRecord;
use stepper::Stepper;

/// Everything a run produced.
#[derive(Clone, Debug)]
pub struct RunSummary {
    pub steps: Vec<StepRecord>,
    pub periods: Vec<PeriodStats>,
    pub steady: bool,
    pub dofs: usize,
    pub ranks: usize,
    pub newton_iterations: usize,
    pub cutbacks: usize,
    pub uzawa_updates: usize,
    pub wall_s: f64,
    pub history_values: usize,
    pub final_contact: ContactSummary,
    /// Reaction on the rubber at the fixed top DOFs at the final state (balances the contact force).
    pub top_reaction: [f64; 3],
}

/// Runs a scene and writes its results into `out`.
pub fn run_scene(petsc: &Petsc, scene: &Scene, out: &Path) -> Result<(), String> {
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
    let summary = simulate(petsc, scene, vtk_dir.as_deref(), &mut |line| {
        if verbose {
            println!("{line}");
        }
    })?;
    if petsc.rank() == 0 {
        let written = results::write_all(scene, &summary, out)
            .map_err(|e| format!("writing results into {}: {e}", out.display()))?;
        let last = summary.periods.last();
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
        if !summary.steady {
            if let Some(e) = homogenize::steady_estimate(&summary.periods) {
                println!(
                    "  the period averages still approach the periodic state geometrically (ratio {:.3} per \
                     period): extrapolated μ∞ ≈ {:.6} (result.json mu.steady_estimate); more \
                     loading.sliding_periods reach it",
                    e.ratio, e.mu
                );
            }
        }
        println!("results: {}", written.join(", "));
    }
    Ok(())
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
    let start = Instant::now();
    let text = |e: &dyn std::fmt::Display| e.to_string();
    let (rank, size) = (petsc.rank(), petsc.size());
    let spec = RveSpec::from_scene(scene).map_err(|e| text(&e))?;
    let rve = Rve::partitioned(&spec, size).map_err(|e| text(&e))?;
    let ranges = rve.ownership_ranges(size).map_err(|e| text(&e))?;
    let partition = Partition {
        rank,
        ranks: size,
        owned: ranges[rank].clone(),
    };
    let mut problem = RveProblem::new(&rve, &spec, &partition).map_err(|e| text(&e))?;
    let pattern = problem.jacobian_pattern().map_err(|e| text(&e))?;
    let mut solver = SnesNewton::new(
        petsc.world(),
        &mut problem,
        partition.owned.start,
        &pattern,
        (
            spec.newton.absolute,
            spec.newton.relative,
            spec.newton.max_iterations,
        ),
    )
    .map_err(|e| text(&e))?;
    let tty = std::io::stdout().is_terminal() && rank == 0;
    let observers = Observers {
        progress: Progress::new(tty, progress),
        snapshots: VtkSnapshots::new(vtk_dir, scene.output.vtk_every as usize),
    };
    run_load_path(&spec, &rve, problem, &mut solver, observers, size, start)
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
    let rve = Rve::new(&spec).map_err(|e| text(&e))?;
    let problem = RveProblem::new(&rve, &spec, &Partition::serial(&rve)).map_err(|e| text(&e))?;
    let mut solver = DenseNewton::new(
        rve.n_dofs(),
        spec.newton.absolute,
        spec.newton.relative,
        spec.newton.max_iterations,
    );
    let observers = Observers {
        progress: Progress::new(false, progress),
        snapshots: VtkSnapshots::new(None, 0),
    };
    run_load_path(&spec, &rve, problem, &mut solver, observers, 1, start)
}

/// The observers of a run.
struct Observers<'p, 'd> {
    progress: Progress<'p>,
    snapshots: VtkSnapshots<'d>,
}

/// The load path of a resolved RVE with any Newton solver: first iterate, the schedule's stages
/// with the stepper, steady-state detection, and the summary.
fn run_load_path(
    spec: &RveSpec,
    rve: &Rve,
    mut problem: RveProblem,
    solver: &mut dyn NewtonSolver,
    mut observers: Observers,
    ranks: usize,
    start: Instant,
) -> Result<RunSummary, String> {
    // First iterate: translate the RVE down until the nodes nearest the crests are in contact by
    // the first-contact margin, so the first Jacobian is regular.
    let depth = problem
        .contact_translation(spec.first_contact_margin)
        .map_err(|e| format!("initial contact: {e:?}"))?;
    solver.set_owned(&problem.initial_guess(depth))?;
    let history_values = problem.history_values();
    let mut stepper = Stepper::new(spec, solver, problem);

    let mut steps: Vec<StepRecord> = Vec::new();
    let mut periods: Vec<PeriodStats> = Vec::new();
    let mut steady = false;
    let mut time = 0.0;
    'stages: for stage in schedule(&spec.load) {
        for period in stage.periods(time) {
            let mut samples: Vec<Sample> = Vec::with_capacity(period.len());
            for step in &period {
                let rec = stepper.advance(step, steps.len() + 1)?;
                time = step.time;
                samples.push(Sample {
                    normal_force: rec.normal_force,
                    tangential_force: rec.tangential_force,
                });
                steps.push(rec);
                let list: [&mut dyn Observer; 2] =
                    [&mut observers.progress, &mut observers.snapshots];
                for o in list {
                    o.step(step, &rec, steps.len(), &mut *stepper.solver, rve)?;
                }
            }
            if let Stage::Slide { .. } = stage {
                let stats = period_stats(&samples).expect("a period has steps");
                observers.progress.period(
                    period[0].period.unwrap_or(0),
                    &stats,
                    stepper.totals.newton,
                );
                let done = periods
                    .last()
                    .is_some_and(|last| is_steady(last, &stats, spec.load.steady_tolerance));
                periods.push(stats);
                if done {
                    steady = true;
                    break 'stages;
                }
            }
        }
        if let Stage::Ramp { pressure, .. } = stage {
            observers.progress.ramp_done(
                pressure,
                steps.last().map_or(0.0, |s| s.contact_fraction),
                stepper.totals.newton,
            );
        }
    }
    let final_contact = stepper
        .contact_summary()
        .map_err(|e| format!("contact at the final state: {e}"))?;
    // The plate's reaction on the rubber: minus the internal forces on the fixed DOFs.
    let top_reaction = stepper
        .solver
        .sum_over_ranks(stepper.problem.fixed_force().map(|f| -f));
    Ok(RunSummary {
        steps,
        periods,
        steady,
        dofs: rve.n_dofs(),
        ranks,
        newton_iterations: stepper.totals.newton,
        cutbacks: stepper.totals.cutbacks,
        uzawa_updates: stepper.totals.uzawa,
        wall_s: start.elapsed().as_secs_f64(),
        history_values,
        final_contact,
        top_reaction,
    })
}
