//! Steady sliding solved directly (`loading.method = "steady"`, docs/theory.md §16): one
//! nonlinear solve for the state in the surface frame, reached by continuation.
//!
//! **Path.** The rubber is pressed onto the surface at the sliding velocity with the full
//! steady history (`loading.pressure_steps` increments of the pressure, each a steady solve).
//! When that fails after the scene's cutbacks, the run starts again from the first iterate:
//! pressed with the relaxed modulus (history coupling 0, an elastic problem), then the history
//! coupling is raised to 1 in continuation steps, each halved on failure as the time stepper does
//! for load. μ = F_T/F_N is that of the final state: the state is stationary, so it is already
//! the period mean.
//!
//! **Solver.** The history of a point depends on the whole material line through it, so the
//! exact Jacobian couples every point of a line with every other. With `solver.steady_tangent =
//! "line"` (the default in 2D) the problem assembles that Jacobian
//! ([`crate::rve::line_tangent`]) and SNES runs plain Newton on it, factored by MUMPS. With
//! `"local"` (the default in 3D) SNES runs Jacobian-free Newton–Krylov (`-snes_mf_operator`):
//! GMRES on finite-difference products of the exact residual, preconditioned by the factored
//! local tangent (the steady inputs held fixed), which contains the volume's elastic and
//! instantaneous viscous stiffness and the whole contact tangent. The PETSc options override
//! any of it ([`solver_defaults`]); `-snes_mf_operator` with the line tangent makes it the
//! preconditioner of the Jacobian-free solve.

use std::time::Instant;

use crate::assembly::{LineSearch, NewtonSolver, SolveReport, StallRule};
use crate::contact::Ncp;
use crate::material::MaterialLaw;
use crate::rve::{RveProblem, RveSpec, StepState};
use crate::scene::SteadyTangent;

use super::homogenize::PeriodStats;
use super::observe::Observer;
use super::schedule::{Phase, Step};
use super::stepper::{StepRecord, Totals};
use super::{RunStatus, RunSummary};

/// What the continuation changes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Parameter {
    /// The nominal pressure, `s·p0`.
    Pressure,
    /// The history coupling `s` (0: relaxed, 1: steady).
    Coupling,
    /// The position of the surface against the mesh, `from + s·(to − from)`.
    Shift { from: f64, to: f64 },
}

impl Parameter {
    /// The line search of its solves. Pressing and raising the coupling bring many nodes into
    /// contact per step, and the backtracking line search creeps along the kinks of the
    /// semismooth rows there; the secant one does not (over a seven-velocity sweep of a
    /// six-branch compound, 981 against 628 Newton iterations with the same μ to 1e-8). Moving
    /// the surface by a fraction of an element changes the contact state little, and there the
    /// backtracking one takes full steps where the secant one overshoots (52 against 123).
    fn line_search(self) -> LineSearch {
        match self {
            Parameter::Pressure | Parameter::Coupling => LineSearch::Secant,
            Parameter::Shift { .. } => LineSearch::Backtracking,
        }
    }

    /// Where `s` of this parameter lies on its path: the fraction of the pressure or of the
    /// coupling, or the surface position itself (so successive positions form one path).
    fn position(self, s: f64) -> f64 {
        match self {
            Parameter::Pressure | Parameter::Coupling => s,
            Parameter::Shift { from, to } => from + s * (to - from),
        }
    }

    /// Whether a step of this parameter starts from the secant predictor
    /// ([`Continuation::predict`]). The surface positions do: there the state travels with the
    /// surface, and the predicted state solves in 3–12 Newton iterations without a cutback where
    /// the last converged one needed up to 48 and cutbacks (the slowest point of the tread case:
    /// 1 032 against 1 452 Newton iterations for the whole run, 14 against 22 cutbacks).
    /// Pressing and raising the coupling do not: the contact zone grows unevenly there, the
    /// extrapolated contact state is wrong more often than right, and the same point took 27
    /// pressure steps with it against 12 without.
    fn predicted(self) -> bool {
        matches!(self, Parameter::Shift { .. })
    }

    fn name(self) -> &'static str {
        match self {
            Parameter::Pressure => "pressure",
            Parameter::Coupling => "history coupling",
            Parameter::Shift { .. } => "surface position",
        }
    }
}

/// The continuation driver: the solver (which owns the solution) and the problem.
struct Continuation<'a, 's, 'o> {
    spec: &'a RveSpec,
    solver: &'s mut dyn NewtonSolver,
    problem: RveProblem<'a>,
    totals: Totals,
    records: Vec<StepRecord>,
    progress: &'o mut dyn FnMut(&str),
    /// The line search of the current parameter ([`Parameter::line_search`]).
    line_search: LineSearch,
    /// Linear-solver iterations over all solves.
    linear: usize,
    /// Whether SIGINT, SIGTERM or SIGUSR1 stop the continuation (between solves).
    interruptible: bool,
    /// This rank (for the fault injection of the tests, [`super::fault`]).
    rank: usize,
    /// Set once a signal stopped the continuation: every later [`Continuation::run`] returns at
    /// once.
    interrupted: bool,
    /// The last two converged states (the parameter, its path position, the owned unknowns),
    /// oldest first: the secant predictor of the next step ([`Continuation::predict`]).
    path: Vec<(Parameter, f64, Vec<f64>)>,
}

impl Continuation<'_, '_, '_> {
    /// Whether a signal asks the run to stop, agreed by every rank (collective: every rank
    /// calls it at the same point of the continuation).
    fn stop_requested(&mut self) -> bool {
        if self.interruptible && !self.interrupted {
            self.interrupted = super::any_rank(&*self.solver, super::interrupt::requested());
        }
        self.interrupted
    }

    fn set(&mut self, parameter: Parameter, s: f64) {
        match parameter {
            Parameter::Pressure => {
                self.problem.state = StepState {
                    pressure: s * self.spec.load.pressure,
                    shift: self.problem.state.shift,
                    dt: 0.0,
                }
            }
            Parameter::Coupling => self.problem.set_steady_coupling(s),
            Parameter::Shift { from, to } => self.problem.state.shift = from + s * (to - from),
        }
    }

    /// The first iterate of a step to `s`: the line through the last two converged states of the
    /// same parameter, extended to `s` (`None` before two such states exist). The unknowns
    /// change smoothly along the path between active-set changes, so the extrapolated state
    /// starts the solve closer than the last converged one.
    fn predict(&self, parameter: Parameter, s: f64) -> Option<Vec<f64>> {
        let [(p0, x0, u0), (p1, x1, u1)] = self.path.as_slice() else {
            return None;
        };
        let x = parameter.position(s);
        let same = |p: &Parameter| std::mem::discriminant(p) == std::mem::discriminant(&parameter);
        if !(parameter.predicted() && same(p0) && same(p1) && x0 < x1 && x1 < &x) {
            return None;
        }
        Some(secant((*x0, u0), (*x1, u1), x))
    }

    /// Remembers the converged state at `s` of `parameter` for [`Continuation::predict`].
    fn remember(&mut self, parameter: Parameter, s: f64) -> Result<(), String> {
        let u = self.solver.owned_values()?;
        if self.path.len() == 2 {
            self.path.remove(0);
        }
        self.path.push((parameter, parameter.position(s), u));
        Ok(())
    }

    /// Presses the rubber from the current iterate to the full pressure at the current surface
    /// position, by the path `start` of [`SteadyReport::start`]: at the sliding velocity
    /// (`"direct"`), or relaxed with the history coupling raised after (`"coupling"`).
    fn press(&mut self, start: &str, steps: usize) -> Result<(), String> {
        let relaxed = start == "coupling";
        let first = first_pressure_step(self.spec, relaxed);
        if relaxed {
            self.problem.set_steady_coupling(0.0);
            self.run_from(Parameter::Pressure, steps, first)?;
            self.run(Parameter::Coupling, 4)
        } else {
            self.run_from(Parameter::Pressure, steps, first)
        }
    }

    /// One solve from the current iterate; a failed semismooth solve is retried once with the
    /// Fischer–Burmeister rows (as in the time stepper).
    fn solve(&mut self, newton: &mut usize) -> Result<SolveReport, String> {
        let before = self.solver.owned_values()?;
        let mut outcome = self.solver.solve(&mut self.problem)?;
        *newton += outcome.iterations;
        self.linear += outcome.linear_iterations;
        if !outcome.converged && self.problem.n_multipliers() > 0 {
            self.solver.set_owned(&before)?;
            self.problem.set_ncp(Ncp::FischerBurmeister);
            outcome = self.solver.solve(&mut self.problem)?;
            self.problem.set_ncp(Ncp::Max);
            *newton += outcome.iterations;
            self.linear += outcome.linear_iterations;
            self.totals.complementarity_retries += 1;
        }
        if !outcome.converged {
            // The other line search before the step is cut: where the backtracking one stalls
            // at a kink the secant one may pass it, and the other way round.
            let other = match self.line_search {
                LineSearch::Backtracking => LineSearch::Secant,
                LineSearch::Secant => LineSearch::Backtracking,
            };
            self.solver.set_owned(&before)?;
            self.solver.set_line_search(other)?;
            let retry = self.solver.solve(&mut self.problem);
            self.solver.set_line_search(self.line_search)?;
            outcome = retry?;
            *newton += outcome.iterations;
            self.linear += outcome.linear_iterations;
        }
        if outcome.converged && self.spec.is_augmented_lagrangian() {
            for _ in 0..self.spec.contact.max_uzawa_iterations {
                let u = self.solver.read_values(&self.problem)?;
                if self
                    .problem
                    .uzawa_step(&u)
                    .map_err(|e| format!("Uzawa update: {e}"))?
                {
                    break;
                }
                self.totals.uzawa += 1;
                outcome = self.solver.solve(&mut self.problem)?;
                *newton += outcome.iterations;
                self.linear += outcome.linear_iterations;
                if !outcome.converged {
                    break;
                }
            }
        }
        Ok(outcome)
    }

    /// Raises `parameter` from 0 to 1 in `steps` increments (the first from the current state),
    /// halving an increment whose solve fails and doubling it again after a success; gives up
    /// when the increment would fall below `1/2^max_cutbacks` of the nominal one
    /// (`loading.max_cutbacks`), so that a continuation stuck at a kink of the path fails fast
    /// instead of creeping on with ever smaller steps.
    fn run(&mut self, parameter: Parameter, steps: usize) -> Result<(), String> {
        self.run_from(parameter, steps, 1.0)
    }

    /// [`Continuation::run`] with the first increment halved from the nominal one until it is at
    /// most `first` of the way: the increment a run of failed first attempts would have reached.
    fn run_from(&mut self, parameter: Parameter, steps: usize, first: f64) -> Result<(), String> {
        let max_cutbacks = self.spec.load.max_cutbacks;
        let step = 1.0 / steps.max(1) as f64;
        let (mut done, mut frac) = (0.0f64, step);
        let smallest = step * 0.5f64.powi(max_cutbacks as i32);
        while frac > first && 0.5 * frac >= smallest * (1.0 - 1e-12) {
            frac *= 0.5;
        }
        self.line_search = parameter.line_search();
        self.solver.set_line_search(self.line_search)?;
        while done < 1.0 - 1e-12 {
            if self.stop_requested() {
                return Ok(());
            }
            let s = (done + frac).min(1.0);
            self.set(parameter, s);
            self.solver.save()?;
            if let Some(first) = self.predict(parameter, s) {
                self.solver.set_owned(&first)?;
            }
            let mut newton = 0;
            let linear_before = self.linear;
            let outcome = self.solve(&mut newton)?;
            self.totals.newton += newton;
            if outcome.converged {
                self.remember(parameter, s)?;
                done = s;
                frac = (2.0 * frac).min(step);
                let record = self.record(parameter, s, newton)?;
                // A surface position is named by where it is (each is a continuation to 100 %).
                let at = match parameter {
                    Parameter::Shift { .. } if s >= 1.0 - 1e-12 => {
                        format!("at shift {:.4e}", self.problem.state.shift)
                    }
                    _ => format!("{:>5.1} %", 100.0 * s),
                };
                (self.progress)(&format!(
                    "  steady: {} {at}  Newton {:>2}  linear {:>4}  F_N = {:.4e}  mu = {:+.6}  contact {:.3}",
                    parameter.name(),
                    newton,
                    self.linear - linear_before,
                    record.normal_force,
                    record.mu,
                    record.contact_fraction
                ));
                self.records.push(record);
                super::fault("interrupt-after-step", self.records.len(), self.rank);
            } else {
                self.solver.restore()?;
                self.totals.cutbacks += 1;
                if 0.5 * frac < smallest * (1.0 - 1e-12) {
                    return Err(format!(
                        "no steady state found: the continuation in the {} stopped at {:.4e} of the way \
                         (increment {:.3e}, the smallest loading.max_cutbacks = {max_cutbacks} halvings \
                         allow): {}",
                        parameter.name(),
                        done,
                        frac,
                        outcome.describe()
                    ));
                }
                frac *= 0.5;
            }
        }
        Ok(())
    }

    fn record(
        &mut self,
        parameter: Parameter,
        s: f64,
        newton: usize,
    ) -> Result<StepRecord, String> {
        let u = self.solver.read_values(&self.problem)?;
        let c = self
            .problem
            .contact_summary(&u)
            .map_err(|e| format!("steady state: contact forces: {e}"))?;
        let first_clamp = self.totals.clamped.points == 0 && c.friction_excursion.points > 0;
        self.totals.clamped.merge(&c.friction_excursion);
        if first_clamp {
            if let Some(f) = self.spec.friction.as_ref() {
                (self.progress)(&format!(
                    "  warning: {} (held at the edge values; counted in result.json friction.clamped_evaluations)",
                    crate::rve::outside_message(f, &c.friction_excursion)
                ));
            }
        }
        let (fx, fy) = (c.force[0], c.force[1]);
        if !(fx.is_finite() && fy.is_finite()) {
            return Err(format!(
                "steady state: the contact force is not finite (F_N = {fy:e}, F_T = {fx:e})"
            ));
        }
        Ok(StepRecord {
            time: match parameter {
                Parameter::Shift { .. } => self.problem.state.shift,
                _ => s,
            },
            phase: match parameter {
                Parameter::Pressure => Phase::Pressure,
                Parameter::Coupling | Parameter::Shift { .. } => Phase::Sliding,
            },
            mu: if fy != 0.0 { fx / fy } else { f64::NAN },
            normal_force: fy,
            tangential_force: fx,
            interface_force: c.friction_force[0],
            contact_fraction: c.area_fraction,
            newton_iterations: newton,
            cutbacks: 0,
        })
    }
}

/// The first pressure step strains the rubber by at most about this share: its pressure is at
/// most this fraction of the shear modulus the sliding excites. Pressing the tread case's
/// scales 1 and 2 far above the modulus at low speed (G∞ = 1 MPa, the rubber nearly relaxed),
/// the first increment that converged, after two to five failed halvings of `p0/4` (up to 50
/// Newton iterations each), was 0.9–2.3 times `0.1 |G*|`, and the largest that failed 1.8–4.5
/// times. The nominal increment halved until it is below `0.15 |G*|` lands on the converged one
/// of three such points and one halving below it on two; at 14.4 MPa and 100 mm/s (`|G*|` =
/// 28 MPa) it keeps the nominal 25 %, which converged.
pub const FIRST_PRESSURE_STRAIN: f64 = 0.15;

/// The largest fraction of the pressure the first pressure step may take
/// ([`FIRST_PRESSURE_STRAIN`]; `1` where the modulus allows the whole pressure at once). The modulus is `|G*(2πv/λ)|` of the rubber at
/// the sliding frequency, `G∞` for a `relaxed` press (history coupling 0), `G` for an elastic
/// rubber.
fn first_pressure_step(spec: &RveSpec, relaxed: bool) -> f64 {
    let modulus = match &spec.material {
        MaterialLaw::NeoHookean(m) => m.params().shear_modulus,
        MaterialLaw::Viscoelastic(m) if relaxed => m.params().long_term_shear_modulus,
        MaterialLaw::Viscoelastic(m) => {
            let omega = 2.0 * std::f64::consts::PI * spec.load.velocity.abs() / spec.wavelength;
            m.params().prony().complex_modulus(omega).norm()
        }
    };
    let p = spec.load.pressure.abs();
    if p > 0.0 && modulus > 0.0 {
        (FIRST_PRESSURE_STRAIN * modulus / p).min(1.0)
    } else {
        1.0
    }
}

/// The line through `(x0, u0)` and `(x1, u1)` at `x` (`x0 ≠ x1`).
fn secant((x0, u0): (f64, &[f64]), (x1, u1): (f64, &[f64]), x: f64) -> Vec<f64> {
    let w = (x - x1) / (x1 - x0);
    u1.iter().zip(u0).map(|(b, a)| b + w * (b - a)).collect()
}

/// How the steady state was reached.
#[derive(Clone, Debug, PartialEq)]
pub struct SteadyReport {
    /// `"direct"`: pressed at the sliding velocity; `"coupling"`: pressed relaxed, then the
    /// history coupling raised.
    pub start: &'static str,
    /// Why the direct start failed (with `start = "coupling"`).
    pub direct_failure: Option<String>,
    /// The surface positions solved (fewer than `loading.steady_shifts` in full contact, where
    /// the position does not change μ; see [`FULL_CONTACT_RIPPLE`]).
    pub surface_positions: usize,
    /// The positions (1 … `steady_shifts − 1`) the continuation from the previous one could not
    /// reach, pressed afresh instead.
    pub pressed_afresh: Vec<usize>,
    /// The Jacobian of the Newton solves (`solver.steady_tangent`).
    pub tangent: SteadyTangent,
    /// Linear-solver iterations over all solves (GMRES iterations of the Jacobian-free solve;
    /// one per Newton iteration with the factored line tangent).
    pub linear_iterations: usize,
    /// How the knots were placed on the contact edges (`discretization.adapt = "contact"`).
    pub adaptation: Option<super::adapt::Adaptation>,
}

/// In full contact the element-passing ripple vanishes: over six full-contact steady states of a
/// tread compound (three scales, p0/G∞ from 0.37 to 8.7, v over six decades) μ varied with the
/// surface position by 1e-11 to 1.4e-7 of its value, while the solves at the shifted positions
/// cost up to 33 Newton iterations each. Once the first two positions are both in full contact
/// and their μ agree to this relative tolerance, the others are not solved.
pub const FULL_CONTACT_RIPPLE: f64 = 1e-6;

/// The steady solves end once two consecutive line searches took less than 1 % of the Newton
/// step. On the slowest point of the tread case (finest scale at 14.4 MPa, 100 mm/s) 86 of its
/// 112 solves failed, 44 of them by running to the iteration limit; the rule ends 52 of the
/// failed solves sooner and no solve that went on to converge: 1 452 Newton iterations instead
/// of 1 917, with the same states.
pub const STEADY_STALL: StallRule = StallRule {
    step: 1e-2,
    iterations: 2,
};

/// The steady load path: first iterate, continuation, the final state as the summary (one
/// "period" whose mean is the steady μ).
#[allow(clippy::too_many_arguments)]
pub(super) fn load_path(
    spec: &RveSpec,
    rve: &crate::rve::Rve,
    mut problem: RveProblem,
    solver: &mut dyn NewtonSolver,
    snapshots: &mut dyn Observer,
    (rank, ranks): (usize, usize),
    interruptible: bool,
    start: Instant,
    progress: &mut dyn FnMut(&str),
) -> Result<(RunSummary, SteadyReport), String> {
    let depth = problem
        .contact_translation(spec.first_contact_margin)
        .map_err(|e| format!("initial contact: {e:?}"))?;
    let first = problem.initial_guess(depth);
    solver.set_owned(&first)?;
    solver.set_stall_rule(Some(STEADY_STALL))?;
    let history_values = problem.history_values();
    let multipliers = problem.n_multipliers();
    let steps = spec.load.pressure_steps;
    let mut c = Continuation {
        spec,
        solver,
        problem,
        totals: Totals::default(),
        records: Vec::new(),
        progress,
        line_search: LineSearch::Secant,
        linear: 0,
        interruptible,
        rank,
        interrupted: false,
        path: Vec::new(),
    };
    let report = match c.press("direct", steps) {
        Ok(()) => SteadyReport {
            start: "direct",
            direct_failure: None,
            surface_positions: 1,
            pressed_afresh: Vec::new(),
            tangent: spec.steady_tangent,
            linear_iterations: 0,
            adaptation: None,
        },
        Err(e) if c.problem.is_steady() && !c.interrupted => {
            (c.progress)(&format!(
                "  pressing at the sliding velocity failed ({e}); pressing relaxed, then raising the history coupling"
            ));
            c.solver.set_owned(&first)?;
            c.path.clear();
            c.press("coupling", steps)?;
            SteadyReport {
                start: "coupling",
                direct_failure: Some(e),
                surface_positions: 1,
                pressed_afresh: Vec::new(),
                tangent: spec.steady_tangent,
                linear_iterations: 0,
                adaptation: None,
            }
        }
        Err(e) => return Err(e),
    };
    if c.interrupted {
        return interrupted(c, rve, report, multipliers, history_values, ranks, start);
    }
    // The discrete state depends on where the surface sits against the elements (the
    // element-passing ripple of time stepping): average over positions across one element.
    let shifts = spec.load.steady_shifts.max(1);
    let element = spec.length / spec.elements[0] as f64;
    let mut states = vec![*c
        .records
        .last()
        .ok_or("the steady continuation made no step")?];
    let mut profiles = vec![crate::rve::profile::capture(
        &mut *c.solver,
        &mut c.problem,
        0,
    )?];
    let mut pressed_afresh = Vec::new();
    for j in 1..shifts {
        let (from, to) = (
            (j - 1) as f64 * element / shifts as f64,
            j as f64 * element / shifts as f64,
        );
        match c.run(Parameter::Shift { from, to }, 1) {
            Ok(()) => {}
            // Where the state jumps between neighbouring positions (a contact zone a few
            // elements wide, whose edge snaps from one element to the next), the continuation
            // cannot follow it: press afresh with the surface at the new position.
            Err(e) if !c.interrupted => {
                (c.progress)(&format!(
                    "  the state did not follow the surface to position {j} by continuation ({e}); pressing afresh there"
                ));
                c.solver.set_owned(&first)?;
                c.path.clear();
                c.problem.state.shift = to;
                c.press(report.start, steps)?;
                pressed_afresh.push(j);
            }
            Err(e) => return Err(e),
        }
        if c.interrupted {
            return interrupted(c, rve, report, multipliers, history_values, ranks, start);
        }
        states.push(*c.records.last().expect("a converged shift"));
        profiles.push(crate::rve::profile::capture(
            &mut *c.solver,
            &mut c.problem,
            j,
        )?);
        let (a, b) = (states[0], states[1]);
        if j == 1
            && shifts > 2
            && a.contact_fraction >= 1.0
            && b.contact_fraction >= 1.0
            && (b.mu - a.mu).abs() <= FULL_CONTACT_RIPPLE * a.mu.abs()
        {
            (c.progress)(&format!(
                "  steady: full contact, μ the same at two surface positions to {:.1e}: the other {} positions are not solved",
                ((b.mu - a.mu) / a.mu).abs(),
                shifts - 2
            ));
            break;
        }
    }
    let mut report = report;
    report.surface_positions = states.len();
    report.pressed_afresh = pressed_afresh;
    report.linear_iterations = c.linear;
    let last = *states.last().expect("a state");
    let n = states.len() as f64;
    let mean_t = states.iter().map(|r| r.tangential_force).sum::<f64>() / n;
    let mean_n = states.iter().map(|r| r.normal_force).sum::<f64>() / n;
    let mean_i = states.iter().map(|r| r.interface_force).sum::<f64>() / n;
    let mus = states.iter().map(|r| r.mu);
    let step = Step {
        phase: Phase::Sliding,
        target: c.problem.state,
        time: 0.0,
        number: 1,
        of: 1,
        period: None,
        label: "steady state".into(),
    };
    snapshots.final_state(
        &step,
        &last,
        c.records.len(),
        &mut *c.solver,
        &mut c.problem,
    )?;
    let u = c.solver.read_values(&c.problem)?;
    let final_contact = c
        .problem
        .contact_summary(&u)
        .map_err(|e| format!("contact at the steady state: {e}"))?;
    let top_reaction = c.solver.sum_over_ranks(c.problem.fixed_force().map(|f| -f));
    let period = PeriodStats {
        mean: mean_t / mean_n,
        min: mus.clone().fold(f64::INFINITY, f64::min),
        max: mus.fold(f64::NEG_INFINITY, f64::max),
        mean_tangential_force: mean_t,
        mean_normal_force: mean_n,
        mean_interface_force: mean_i,
    };
    let summary = RunSummary {
        status: RunStatus::Complete,
        resumed_steps: 0,
        steps: c.records.clone(),
        periods: vec![period],
        steady: true,
        dofs: rve.n_dofs(),
        multipliers,
        ranks,
        newton_iterations: c.totals.newton,
        cutbacks: c.totals.cutbacks,
        uzawa_updates: c.totals.uzawa,
        complementarity_retries: c.totals.complementarity_retries,
        friction_clamped: c.totals.clamped,
        friction: spec.friction.clone(),
        wall_s: start.elapsed().as_secs_f64(),
        history_values,
        final_contact,
        top_reaction,
        steady_report: None,
        contact_profiles: profiles,
    };
    Ok((summary, report))
}

/// The summary of a steady run stopped by a signal: the continuation steps solved so far, no
/// steady state (μ null), status [`RunStatus::Interrupted`]. A steady run has no checkpoint: run
/// again to solve it.
fn interrupted(
    mut c: Continuation,
    rve: &crate::rve::Rve,
    mut report: SteadyReport,
    multipliers: usize,
    history_values: usize,
    ranks: usize,
    start: Instant,
) -> Result<(RunSummary, SteadyReport), String> {
    report.surface_positions = 0;
    report.linear_iterations = c.linear;
    let u = c.solver.read_values(&c.problem)?;
    let final_contact = c
        .problem
        .contact_summary(&u)
        .map_err(|e| format!("contact at the interrupted steady continuation: {e}"))?;
    let top_reaction = c.solver.sum_over_ranks(c.problem.fixed_force().map(|f| -f));
    let summary = RunSummary {
        status: RunStatus::Interrupted,
        resumed_steps: 0,
        steps: c.records.clone(),
        periods: Vec::new(),
        steady: false,
        dofs: rve.n_dofs(),
        multipliers,
        ranks,
        newton_iterations: c.totals.newton,
        cutbacks: c.totals.cutbacks,
        uzawa_updates: c.totals.uzawa,
        complementarity_retries: c.totals.complementarity_retries,
        friction_clamped: c.totals.clamped,
        friction: c.spec.friction.clone(),
        wall_s: start.elapsed().as_secs_f64(),
        history_values,
        final_contact,
        top_reaction,
        steady_report: None,
        contact_profiles: Vec::new(),
    };
    Ok((summary, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_secant_predictor_is_exact_on_a_straight_path() {
        let path = |x: f64| vec![1.0 + 2.0 * x, -0.5 * x, 3.0];
        let (x0, x1, x) = (0.125, 0.25, 0.4);
        let u = secant((x0, &path(x0)), (x1, &path(x1)), x);
        for (a, b) in u.iter().zip(path(x)) {
            assert!((a - b).abs() <= 1e-15, "{a} against {b}");
        }
        assert_eq!(secant((x0, &path(x0)), (x1, &path(x1)), x1), path(x1));
    }

    #[test]
    fn only_the_surface_positions_are_predicted() {
        assert!(Parameter::Shift { from: 0.0, to: 1.0 }.predicted());
        assert!(!Parameter::Pressure.predicted());
        assert!(!Parameter::Coupling.predicted());
        let shift = Parameter::Shift { from: 0.5, to: 1.0 };
        assert_eq!(shift.position(0.5), 0.75);
        assert_eq!(Parameter::Pressure.position(0.5), 0.5);
    }
}
