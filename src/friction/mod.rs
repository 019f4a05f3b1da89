//! Friction homogenization: the RVE load path and the homogenized friction coefficient.
//!
//! Load path (one scene):
//! 1. **Pressure phase**: the plate load rises to `p0·A_top` in `pressure_steps` equal steps over
//!    `hold_time` (0: instantaneous, the rubber answers with its instantaneous modulus).
//! 2. **Sliding phase**: the surface moves by `v·Δt` per step, `steps_per_period` steps per
//!    wavelength, for at most `sliding_periods` wavelengths; it stops early once the period average
//!    of μ is steady ([`homogenize`]).
//!
//! Each step is one SNES solve from the previous converged state; a failed solve is retried with
//! the step halved (sub-steps interpolate load and shift), up to `max_cutbacks` successive halvings,
//! and the sub-step grows back by doubling after each success. History is committed only after a
//! converged (sub-)step. With the augmented Lagrangian, each sliding (sub-)step starts from the
//! multipliers carried with the surface by its shift, and Uzawa updates follow each converged solve
//! until penetration and complementarity hold within the tolerance.

pub mod homogenize;
pub mod model;
pub mod results;
pub mod sweep;
pub mod vtk;

use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

use crate::petsc::{Matrix, Petsc, Snes, Vector};
use crate::scene::Scene;

use homogenize::{is_steady, period_stats, PeriodStats, Sample};
use model::{ContactSummary, Rve, RveProblem, StepState};

/// One converged output step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    pub time: f64,
    /// 0: pressure phase, 1: sliding.
    pub phase: u8,
    pub mu: f64,
    pub normal_force: f64,
    pub tangential_force: f64,
    pub contact_fraction: f64,
    pub newton_iterations: usize,
    pub cutbacks: usize,
}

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
        if let Some(w) = curvature_warning(scene) {
            println!("  warning: {w}");
        }
        let elements = scene.discretization.elements_per_wavelength;
        if scene.loading.velocity > 0.0 && scene.loading.steps_per_period < 2 * elements {
            println!(
                "  warning: loading.steps_per_period = {} < 2 × elements_per_wavelength = {}: the contact force \
                 ripples with the element passing period, and fewer than two samples per ripple bias the period mean",
                scene.loading.steps_per_period,
                2 * elements
            );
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

/// A warning when the contact-face elements are too coarse for the surface's curvature
/// ([`Scene::curvature_resolution`] above 0.5).
pub fn curvature_warning(scene: &Scene) -> Option<String> {
    let r = scene.curvature_resolution();
    (r > 0.5).then(|| {
        format!(
            "the contact-face elements (λ/{} = {:.3e}) are {r:.2} of the smallest radius of curvature of the surface \
             ({:.3e}): the rubber face cannot follow the valleys and Newton may stall; use \
             discretization.elements_per_wavelength ≥ {}",
            scene.discretization.elements_per_wavelength,
            scene.geometry.wavelength / scene.discretization.elements_per_wavelength as f64,
            1.0 / scene.surface.max_curvature(scene.geometry.wavelength),
            scene.elements_for_curvature()
        )
    })
}

/// Runs the load path of a scene; `progress` receives human-readable progress lines. With
/// `vtk_dir`, a VTK snapshot is written there every `output.vtk_every` steps (and a `.pvd`).
pub fn simulate(
    petsc: &Petsc,
    scene: &Scene,
    vtk_dir: Option<&Path>,
    progress: &mut dyn FnMut(&str),
) -> Result<RunSummary, String> {
    let start = Instant::now();
    let world = petsc.world();
    let (rank, size) = (petsc.rank(), petsc.size());
    let rve = Rve::new(scene).map_err(|e| e.to_string())?;
    let ranges = rve
        .space
        .ownership_ranges(size)
        .map_err(|e| e.to_string())?;
    let mut x = Vector::mpi(world, Some(ranges[rank].len()), Some(rve.n_dofs()))
        .map_err(|e| e.to_string())?;
    let mut problem = RveProblem::new(&rve, scene, &x, rank, size).map_err(|e| e.to_string())?;
    let pattern = problem.jacobian_pattern().map_err(|e| e.to_string())?;
    let jac =
        Matrix::aij_with_pattern(world, ranges[rank].start, &pattern).map_err(|e| e.to_string())?;
    let mut snes = Snes::new(world, &x, jac, None).map_err(|e| e.to_string())?;
    let g_inf = scene.material.shear_modulus();
    let lambda = scene.geometry.wavelength;
    let force_scale = g_inf * lambda.powi(scene.geometry.dim as i32 - 1);
    snes.set_tolerances(
        scene.solver.atol * force_scale,
        scene.solver.rtol,
        scene.solver.max_newton as usize,
    )
    .map_err(|e| e.to_string())?;

    let load = &scene.loading;
    let p0 = load.pressure;
    let eps = scene.contact.penalty * g_inf / lambda;
    let first = p0 / load.pressure_steps as f64;
    // First iterate: translate the RVE down until the nodes nearest the crests are in contact by
    // twice the penalty penetration of the first load, so the first Jacobian is regular.
    let margin = 2.0 * first / eps + 1e-3 * scene.surface.max_height();
    let depth = problem
        .contact_translation(margin)
        .map_err(|e| format!("initial contact: {e:?}"))?;
    problem
        .initial_guess(&mut x, depth)
        .map_err(|e| e.to_string())?;

    let tty = std::io::stdout().is_terminal() && rank == 0;
    let mut snapshots = Snapshots::new(&x, vtk_dir, scene.output.vtk_every as usize, rank)
        .map_err(|e| e.to_string())?;
    let mut steps: Vec<StepRecord> = Vec::new();
    let mut periods: Vec<PeriodStats> = Vec::new();
    let mut totals = Totals {
        newton: 0,
        cutbacks: 0,
        uzawa: 0,
        fraction: 1.0,
    };
    let mut prev = StepState {
        pressure: 0.0,
        shift: 0.0,
        dt: 0.0,
    };
    let mut time = 0.0;

    // Pressure phase.
    let n_ramp = load.pressure_steps as usize;
    for k in 1..=n_ramp {
        let share = k as f64 / n_ramp as f64;
        let target = StepState {
            pressure: p0 * share,
            shift: 0.0,
            dt: load.hold_time / n_ramp as f64,
        };
        let phase = format!("pressure phase, load {:.0} % of p0", 100.0 * share);
        time += target.dt;
        let rec = advance(
            &mut problem,
            &mut snes,
            &mut x,
            prev,
            target,
            scene,
            steps.len() + 1,
            time,
            &mut totals,
            &phase,
        )?;
        let rec = StepRecord { phase: 0, ..rec };
        if tty {
            println!(
                "  press {k:>3}/{}  t = {time:.4e}  Newton {:>2}  F_N = {:.4e}  contact {:.3}",
                n_ramp, rec.newton_iterations, rec.normal_force, rec.contact_fraction
            );
        }
        steps.push(rec);
        snapshots.step(steps.len(), time, &x, &rve)?;
        prev = target;
    }
    progress(&format!(
        "  pressure phase: p0 = {p0}, contact fraction {:.4}, {} Newton iterations",
        steps.last().map_or(0.0, |s| s.contact_fraction),
        totals.newton
    ));

    // Sliding phase.
    let mut steady = false;
    if load.velocity > 0.0 {
        let n = load.steps_per_period as usize;
        let dt = lambda / (load.velocity * n as f64);
        let t0 = time;
        let mut period_samples: Vec<Sample> = Vec::with_capacity(n);
        'periods: for period in 0..load.sliding_periods as usize {
            period_samples.clear();
            for j in 1..=n {
                let step_in_run = period * n + j;
                let target = StepState {
                    pressure: p0,
                    shift: load.velocity * dt * step_in_run as f64,
                    dt,
                };
                time = t0 + dt * step_in_run as f64;
                let phase = format!("sliding period {}, step {j}/{n}", period + 1);
                let rec = advance(
                    &mut problem,
                    &mut snes,
                    &mut x,
                    prev,
                    target,
                    scene,
                    steps.len() + 1,
                    time,
                    &mut totals,
                    &phase,
                )?;
                let rec = StepRecord { phase: 1, ..rec };
                if tty {
                    println!("  slide {:>3}/{} period {}  t = {time:.4e}  Newton {:>2}  mu = {:+.6}  contact {:.3}", j, n, period + 1, rec.newton_iterations, rec.mu, rec.contact_fraction);
                }
                period_samples.push(Sample {
                    normal_force: rec.normal_force,
                    tangential_force: rec.tangential_force,
                });
                steps.push(rec);
                snapshots.step(steps.len(), time, &x, &rve)?;
                prev = target;
            }
            let stats = period_stats(&period_samples).expect("a period has steps");
            progress(&format!(
                "  period {:>2}: mu = {:.6} (min {:.6}, max {:.6}), {} Newton iterations so far",
                period + 1,
                stats.mean,
                stats.min,
                stats.max,
                totals.newton
            ));
            if let Some(last) = periods.last() {
                if is_steady(last, &stats, load.steady_tolerance) {
                    steady = true;
                    periods.push(stats);
                    break 'periods;
                }
            }
            periods.push(stats);
        }
    }
    let final_contact = problem
        .contact_summary(&x)
        .map_err(|e| format!("contact at the final state: {e:?}"))?;
    let top_reaction = problem.top_reaction();
    Ok(RunSummary {
        steps,
        periods,
        steady,
        dofs: rve.n_dofs(),
        ranks: size,
        newton_iterations: totals.newton,
        cutbacks: totals.cutbacks,
        uzawa_updates: totals.uzawa,
        wall_s: start.elapsed().as_secs_f64(),
        history_values: problem.history_values(),
        final_contact,
        top_reaction,
    })
}

/// VTK snapshots: gathers the solution on rank 0 every `every` steps.
struct Snapshots<'d> {
    dir: Option<&'d Path>,
    every: usize,
    rank: usize,
    gather: Option<crate::petsc::GhostScatter>,
    written: Vec<(f64, String)>,
}

impl<'d> Snapshots<'d> {
    fn new(
        x: &Vector,
        dir: Option<&'d Path>,
        every: usize,
        rank: usize,
    ) -> crate::petsc::Result<Self> {
        let gather = match dir {
            Some(_) if every > 0 => {
                let n = x.len()?;
                let all: Vec<crate::petsc::Int> = if rank == 0 {
                    (0..n as crate::petsc::Int).collect()
                } else {
                    Vec::new()
                };
                Some(crate::petsc::GhostScatter::new(x, &all)?)
            }
            _ => None,
        };
        Ok(Snapshots {
            dir,
            every,
            rank,
            gather,
            written: Vec::new(),
        })
    }

    fn step(&mut self, step: usize, time: f64, x: &Vector, rve: &Rve) -> Result<(), String> {
        let (Some(dir), Some(gather)) = (self.dir, self.gather.as_mut()) else {
            return Ok(());
        };
        if step % self.every != 0 {
            return Ok(());
        }
        let u = gather.gather(x).map_err(|e| e.to_string())?.to_vec();
        if self.rank == 0 {
            let name = format!("step_{step:05}.vts");
            vtk::write_snapshot(&dir.join(&name), &rve.patch, &rve.space, &u)
                .map_err(|e| format!("writing {}: {e}", dir.join(&name).display()))?;
            self.written.push((time, name));
            vtk::write_collection(&dir.join("rve.pvd"), &self.written)
                .map_err(|e| format!("writing {}: {e}", dir.join("rve.pvd").display()))?;
        }
        Ok(())
    }
}

/// Counters of a run, and the sub-step size (fraction of an output step) carried from step to step.
struct Totals {
    newton: usize,
    cutbacks: usize,
    uzawa: usize,
    fraction: f64,
}

/// Solves one output step from `prev` to `target` with adaptive cutback: a failed (sub-)step is
/// halved; after each success the sub-step doubles again, and the next output step starts from
/// the last successful sub-step size.
#[allow(clippy::too_many_arguments)]
fn advance(
    problem: &mut RveProblem,
    snes: &mut Snes,
    x: &mut Vector,
    prev: StepState,
    target: StepState,
    scene: &Scene,
    step: usize,
    time: f64,
    totals: &mut Totals,
    phase: &str,
) -> Result<StepRecord, String> {
    let max_cutbacks = scene.loading.max_cutbacks as usize;
    let max_uzawa = scene.contact.max_uzawa as usize;
    let mut saved = x.duplicate().map_err(|e| e.to_string())?;
    let (mut done, mut frac) = (0.0f64, totals.fraction);
    let where_ = format!("step {step} ({phase}, t = {time:.6e})");
    let (mut consecutive, mut cutbacks, mut newton) = (0usize, 0usize, 0usize);
    while done < 1.0 - 1e-12 {
        let f = frac.min(1.0 - done);
        let s = done + f;
        problem.state = StepState {
            pressure: prev.pressure + s * (target.pressure - prev.pressure),
            shift: prev.shift + s * (target.shift - prev.shift),
            dt: f * target.dt,
        };
        x.copy_to(&mut saved).map_err(|e| e.to_string())?;
        let multipliers = problem.multipliers();
        // The contact pressure travels with the surface: start from the carried multipliers.
        problem
            .convect_multipliers(f * (target.shift - prev.shift))
            .map_err(|e| format!("{where_}: {e}"))?;
        let mut outcome = snes
            .solve(problem, x)
            .map_err(|e| format!("{where_}: {e}"))?;
        newton += outcome.iterations;
        if outcome.converged() && problem.is_augmented_lagrangian() {
            let mut satisfied = false;
            for _ in 0..max_uzawa {
                match problem.uzawa_step(x) {
                    Ok(true) => {
                        satisfied = true;
                        break;
                    }
                    Ok(false) => {
                        totals.uzawa += 1;
                        outcome = snes
                            .solve(problem, x)
                            .map_err(|e| format!("{where_}: {e}"))?;
                        newton += outcome.iterations;
                        if !outcome.converged() {
                            break;
                        }
                    }
                    Err(e) => return Err(format!("{where_}: Uzawa update: {e:?}")),
                }
            }
            if outcome.converged() && !satisfied {
                // The last update's solve converged but its constraint state is unchecked.
                let c = problem
                    .contact_summary(x)
                    .map_err(|e| format!("step {step}: Uzawa check: {e:?}"))?;
                if !c.constraint_satisfied {
                    let tol = problem.contact_params.gap_tolerance;
                    let eps = problem.contact_params.enforcement.penalty();
                    return Err(format!(
                        "{where_}: the augmented Lagrangian did not reach its tolerance after contact.max_uzawa = \
                         {max_uzawa} updates (penetration {:.3e}, tolerance {tol:.3e}; largest multiplier change \
                         {:.3e}, tolerance ε·{tol:.3e} = {:.3e}); raise contact.penalty (faster Uzawa \
                         convergence) or contact.max_uzawa",
                        c.max_penetration,
                        c.max_multiplier_change,
                        eps * tol
                    ));
                }
            }
        }
        if outcome.converged() {
            problem.commit_history();
            done = s;
            consecutive = 0;
            totals.fraction = f;
            frac = (2.0 * frac).min(1.0);
        } else {
            saved.copy_to(x).map_err(|e| e.to_string())?;
            problem
                .restore_multipliers(&multipliers)
                .map_err(|e| e.to_string())?;
            consecutive += 1;
            cutbacks += 1;
            if consecutive > max_cutbacks {
                let tau_min = scene
                    .material
                    .branches()
                    .iter()
                    .map(|b| b.relaxation_time)
                    .fold(f64::INFINITY, f64::min);
                let relaxation_hint = if target.dt > tau_min && phase.starts_with("sliding") {
                    format!(
                        " The step Δt = {:.3e} exceeds the shortest relaxation time {tau_min:.3e}: the rubber relaxes \
                         from its instantaneous to its long-term modulus within one step; let it relax first \
                         with loading.hold_time ≥ 10·τ.",
                        target.dt
                    )
                } else {
                    String::new()
                };
                return Err(format!(
                    "Newton diverged at {where_}, sub-step {f:.3e} of the step, after {max_cutbacks} cutbacks: \
                     {} after {} iterations, last residual norm {:.3e}{}. {}Try more steps (loading.pressure_steps / \
                     loading.steps_per_period), more cutbacks (loading.max_cutbacks), a smaller contact.penalty, or \
                     -snes_linesearch_type l2.{relaxation_hint}",
                    outcome.reason_name(),
                    outcome.iterations,
                    outcome.final_residual(),
                    outcome.domain_error.as_deref().map(|d| format!(" ({d})")).unwrap_or_default(),
                    curvature_warning(scene)
                        .map(|w| format!("Likely cause: {w}. "))
                        .unwrap_or_default()
                ));
            }
            frac *= 0.5;
        }
    }
    totals.newton += newton;
    totals.cutbacks += cutbacks;
    let c = problem
        .contact_summary(x)
        .map_err(|e| format!("step {step}: contact forces: {e:?}"))?;
    let (fx, fy) = (c.force[0], c.force[1]);
    Ok(StepRecord {
        time,
        phase: 0,
        mu: if fy != 0.0 { fx / fy } else { f64::NAN },
        normal_force: fy,
        tangential_force: fx,
        contact_fraction: c.fraction_interpolated,
        newton_iterations: newton,
        cutbacks,
    })
}
