//! The time stepper: one output step of the load path from the previous converged state, with
//! adaptive cutback and, for the augmented Lagrangian, the Uzawa updates.
//!
//! A step is one SNES solve from the previous converged state. A failed solve is retried with the
//! step halved (sub-steps interpolate load and shift), up to `max_cutbacks` successive halvings;
//! after each success the sub-step doubles again, and the next output step starts from the size
//! proposed after the last success (twice the last successful sub-step, at most a whole step).
//! History is committed only after a converged (sub-)step. With the augmented Lagrangian each
//! (sub-)step starts from the multipliers carried with the surface by its shift, and Uzawa updates
//! follow each converged solve until penetration and complementarity hold within the tolerance
//! (docs/theory.md §10.4). With Lagrange multipliers (§10.5) the contact conditions are part of
//! the Newton system and no Uzawa loop runs; the multiplier unknowns are carried with the surface
//! in the same way. A semismooth Newton solve that fails is retried once with the
//! Fischer–Burmeister complementarity rows before the step is cut: where the contact is narrower
//! than an element the active set can cycle between neighbouring nodes, and the line search on the
//! piecewise-linear rows stalls at the kinks, while the Fischer–Burmeister merit is smooth.
//!
//! **Predictor.** With `[solver] predictor = "secant"`, a sliding (sub-)step starts from the
//! linear extrapolation `u_n + (Δc/Δc_n)(u_n − u_{n−1})` of the displacements of the last two
//! converged states in the shift `c` (multiplier unknowns carried with the surface). On the
//! default scene it lowers the first residual of a step about 15-fold but costs iterations
//! (docs/theory.md §10.5), so the default is `"none"`.

use crate::assembly::{NewtonSolver, SolveReport};
use crate::contact::Ncp;
use crate::rve::{ContactSummary, RveProblem, RveSpec, StepState};

use super::homogenize::PeriodStats;
use super::schedule::{Phase, Step};

/// One converged output step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    pub time: f64,
    pub phase: Phase,
    pub mu: f64,
    pub normal_force: f64,
    pub tangential_force: f64,
    /// The part of `tangential_force` from the interface friction traction (0 without friction).
    pub interface_force: f64,
    pub contact_fraction: f64,
    pub newton_iterations: usize,
    pub cutbacks: usize,
}

/// Counters of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Totals {
    pub newton: usize,
    pub cutbacks: usize,
    pub uzawa: usize,
    /// Lagrange multipliers: failed solves retried with the Fischer–Burmeister rows.
    pub complementarity_retries: usize,
    /// Friction tables: the face points beyond the grid, summed over the converged states.
    pub clamped: crate::contact::Excursion,
}

/// A bound on the Newton iterations of a whole run (a resumed run counts those before its
/// checkpoint): the stepper stops with an error naming it once the iterations exceed it, so that
/// a run whose steps converge only through cutback after cutback ends instead of going on for
/// many times its predicted work.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonBudget<'b> {
    /// The most Newton iterations the run may take.
    pub iterations: usize,
    /// How the bound was set (for the error message).
    pub basis: &'b str,
    /// What to change, and how to lift the bound (for the error message).
    pub advice: &'b str,
}

/// A Newton solver (which owns the solution) and the RVE problem, advanced step by step.
pub struct Stepper<'a, 's> {
    spec: &'a RveSpec,
    pub solver: &'s mut dyn NewtonSolver,
    pub problem: RveProblem<'a>,
    pub totals: Totals,
    /// The sub-step size (fraction of an output step) carried from step to step.
    fraction: f64,
    /// The state of the last converged step.
    pub converged: StepState,
    /// The owned solution increment of the last converged sliding (sub-)step and its shift
    /// increment, for the secant predictor.
    last_increment: Option<(Vec<f64>, f64)>,
    /// Augmented Lagrangian: the last Uzawa iterate of the current solve.
    iterate: Option<UzawaIterate>,
    /// Augmented Lagrangian: the final Uzawa iterate of every sliding step of this run
    /// (`estimate::contact_sensitivity`).
    pub contact_trace: Vec<UzawaIterate>,
    /// The run's Newton budget (none: unbounded).
    pub budget: Option<NewtonBudget<'a>>,
}

fn text(e: impl std::fmt::Display) -> String {
    e.to_string()
}

impl<'a, 's> Stepper<'a, 's> {
    pub fn new(
        spec: &'a RveSpec,
        solver: &'s mut dyn NewtonSolver,
        problem: RveProblem<'a>,
    ) -> Self {
        Stepper {
            spec,
            solver,
            problem,
            totals: Totals::default(),
            fraction: 1.0,
            converged: StepState {
                pressure: 0.0,
                shift: 0.0,
                dt: 0.0,
            },
            last_increment: None,
            iterate: None,
            contact_trace: Vec::new(),
            budget: None,
        }
    }

    /// Moves the solution to the first iterate of a (sub-)step with shift increment `ds` and
    /// pressure increment `dp`: the multiplier unknowns carried with the surface, or the secant
    /// extrapolation (docs at the top). `before` is the owned solution at the last converged state.
    fn predict(&mut self, before: &[f64], ds: f64, dp: f64) -> Result<(), String> {
        let secant = self.spec.predictor == crate::scene::Predictor::Secant && dp == 0.0;
        let mut owned = before.to_vec();
        match &self.last_increment {
            Some((du, ds_prev)) if secant && ds != 0.0 && *ds_prev != 0.0 => {
                let r = ds / ds_prev;
                for (u, d) in owned.iter_mut().zip(du) {
                    *u += r * d;
                }
                if self.problem.n_multipliers() > 0 {
                    let mut carried = before.to_vec();
                    self.problem
                        .convect_multiplier_unknowns(&mut carried, ds)
                        .map_err(text)?;
                    let first = self.problem.rve().n_dofs();
                    let multipliers = first..first + self.problem.n_multipliers();
                    let owned_range = self.problem.owned();
                    for g in owned_range.clone().filter(|g| multipliers.contains(g)) {
                        owned[g - owned_range.start] = carried[g - owned_range.start];
                    }
                }
            }
            _ if self.problem.n_multipliers() > 0 => self
                .problem
                .convect_multiplier_unknowns(&mut owned, ds)
                .map_err(text)?,
            _ => return Ok(()),
        }
        self.solver.set_owned(&owned)
    }

    /// The sub-step fraction carried to the next output step (for checkpoints).
    pub fn carried_fraction(&self) -> f64 {
        self.fraction
    }

    /// The secant predictor's last solution increment and its shift increment (for checkpoints).
    pub fn carried_increment(&self) -> Option<(Vec<f64>, f64)> {
        self.last_increment.clone()
    }

    /// Restores what a checkpoint recorded of the stepper: the carried sub-step fraction, the
    /// last converged state, the totals and the predictor's last increment.
    pub fn restore_carried(
        &mut self,
        fraction: f64,
        converged: StepState,
        totals: Totals,
        increment: Option<(Vec<f64>, f64)>,
    ) {
        self.fraction = fraction;
        self.converged = converged;
        self.totals = totals;
        self.last_increment = increment;
    }

    /// The values the problem reads, at the current solution.
    fn values(&mut self) -> Result<Vec<f64>, String> {
        self.solver.read_values(&self.problem)
    }

    /// Contact forces and measures at the current solution.
    pub fn contact_summary(&mut self) -> Result<ContactSummary, String> {
        let u = self.values()?;
        self.problem.contact_summary(&u).map_err(text)
    }

    fn solve(&mut self, where_: &str) -> Result<SolveReport, String> {
        self.solver
            .solve(&mut self.problem)
            .map_err(|e| format!("{where_}: {e}"))
    }

    /// Solves from the last converged state to `step.target`; `number` is the step's number in
    /// the run (for messages).
    pub fn advance(&mut self, step: &Step, number: usize) -> Result<StepRecord, String> {
        let prev = self.converged;
        let target = step.target;
        let max_cutbacks = self.spec.load.max_cutbacks;
        let where_ = format!("step {number} ({}, t = {:.6e})", step.label, step.time);
        let (mut done, mut frac) = (0.0f64, self.fraction);
        let (mut consecutive, mut cutbacks, mut newton) = (0usize, 0usize, 0usize);
        let mut summary = None;
        while done < 1.0 - 1e-12 {
            let f = frac.min(1.0 - done);
            let s = done + f;
            self.problem.state = StepState {
                pressure: prev.pressure + s * (target.pressure - prev.pressure),
                shift: prev.shift + s * (target.shift - prev.shift),
                dt: f * target.dt,
            };
            self.solver.save()?;
            let multipliers = self.problem.multipliers();
            // The contact pressure travels with the surface: start from the carried multipliers.
            let ds = f * (target.shift - prev.shift);
            let dp = f * (target.pressure - prev.pressure);
            self.problem
                .convect_multipliers(ds)
                .map_err(|e| format!("{where_}: {e}"))?;
            let before = self.solver.owned_values()?;
            self.predict(&before, ds, dp)
                .map_err(|e| format!("{where_}: predictor: {e}"))?;
            let (mut converged, mut outcome) = self.solve_with_uzawa(&where_, &mut newton)?;
            if !converged && self.problem.n_multipliers() > 0 {
                // The active set may cycle between neighbouring nodes, where the line search
                // on the piecewise-linear rows stalls: retry with the Fischer–Burmeister rows
                // before cutting the step (the converged state is the same).
                self.solver.restore()?;
                self.predict(&before, ds, dp)
                    .map_err(|e| format!("{where_}: predictor: {e}"))?;
                self.problem.set_ncp(Ncp::FischerBurmeister);
                (converged, outcome) = self.solve_with_uzawa(&where_, &mut newton)?;
                self.problem.set_ncp(Ncp::Max);
                self.totals.complementarity_retries += 1;
            }
            if let Some(b) = self.budget {
                let spent = self.totals.newton + newton;
                if spent > b.iterations {
                    return Err(format!(
                        "the Newton budget of the run is spent at {where_}: {spent} iterations \
                         and {} cutbacks in {number} load steps, more than the {} allowed ({}); \
                         Newton converges only through cutback after cutback (sub-step {f:.3e} \
                         of this step, last solve {}). Try {}",
                        self.totals.cutbacks + cutbacks,
                        b.iterations,
                        b.basis,
                        outcome.describe(),
                        b.advice
                    ));
                }
            }
            if converged {
                self.last_increment = if ds != 0.0 && dp == 0.0 {
                    let mut du = self.solver.owned_values()?;
                    for (d, b) in du.iter_mut().zip(&before) {
                        *d -= b;
                    }
                    Some((du, ds))
                } else {
                    None
                };
                self.problem.commit_history();
                done = s;
                if done >= 1.0 - 1e-12 && step.phase == Phase::Sliding {
                    if let Some(last) = self.iterate {
                        self.contact_trace.push(last);
                    }
                }
                if done >= 1.0 - 1e-12 {
                    // The step's forces at the state the slip rate of this sub-step describes
                    // (before the friction's previous state moves on to it).
                    summary = Some(
                        self.contact_summary()
                            .map_err(|e| format!("step {number}: contact forces: {e}"))?,
                    );
                }
                if self.problem.has_friction() {
                    let u = self.values()?;
                    self.problem
                        .commit_slip_state(&u)
                        .map_err(|e| format!("{where_}: friction: {e}"))?;
                }
                consecutive = 0;
                frac = (2.0 * frac).min(1.0);
            } else {
                self.solver.restore()?;
                self.problem
                    .restore_multipliers(&multipliers)
                    .map_err(text)?;
                consecutive += 1;
                cutbacks += 1;
                if consecutive > max_cutbacks {
                    return Err(self.divergence_message(&where_, step, f, &outcome));
                }
                frac *= 0.5;
            }
        }
        // The next step starts from the size proposed after the last success (a sub-step cut
        // short by the end of the step does not hold the size down).
        self.fraction = frac;
        self.converged = target;
        self.totals.newton += newton;
        self.totals.cutbacks += cutbacks;
        let c = match summary {
            Some(c) => c,
            None => self
                .contact_summary()
                .map_err(|e| format!("step {number}: contact forces: {e}"))?,
        };
        self.totals.clamped.merge(&c.friction_excursion);
        let (fx, fy) = (c.force[0], c.force[1]);
        if !(fx.is_finite() && fy.is_finite()) {
            return Err(format!(
                "{where_}: the contact force is not finite (F_N = {fy:e}, F_T = {fx:e})"
            ));
        }
        if step.phase == Phase::Sliding && !(fy > 0.0) {
            return Err(format!(
                "{where_}: the normal contact force is {fy:e} while sliding: the rubber has lost \
                 contact with the surface, and μ = F_T/F_N is undefined"
            ));
        }
        Ok(StepRecord {
            time: step.time,
            phase: step.phase,
            mu: if fy != 0.0 { fx / fy } else { f64::NAN },
            normal_force: fy,
            tangential_force: fx,
            interface_force: c.friction_force[0],
            contact_fraction: c.area_fraction,
            newton_iterations: newton,
            cutbacks,
        })
    }

    /// One SNES solve, then (augmented Lagrangian) Uzawa updates and re-solves until the
    /// constraint conditions hold; returns whether the (sub-)step converged and the last outcome.
    fn solve_with_uzawa(
        &mut self,
        where_: &str,
        newton: &mut usize,
    ) -> Result<(bool, SolveReport), String> {
        let max_uzawa = self.spec.contact.max_uzawa_iterations;
        self.iterate = None;
        let mut outcome = self.solve(where_)?;
        *newton += outcome.iterations;
        if !(outcome.converged && self.spec.is_augmented_lagrangian()) {
            if outcome.converged
                && matches!(
                    self.spec.contact.enforcement,
                    crate::contact::Enforcement::Penalty { .. }
                )
            {
                // The penalty's penetration, for the contact term of the error budget.
                self.record_iterate(where_)?;
            }
            return Ok((outcome.converged, outcome));
        }
        let mut satisfied = false;
        for _ in 0..max_uzawa {
            self.record_iterate(where_)?;
            let u = self.values()?;
            match self.problem.uzawa_step(&u) {
                Ok(true) => {
                    satisfied = true;
                    break;
                }
                Ok(false) => {
                    self.totals.uzawa += 1;
                    outcome = self.solve(where_)?;
                    *newton += outcome.iterations;
                    if !outcome.converged {
                        break;
                    }
                }
                Err(e) => return Err(format!("{where_}: Uzawa update: {e}")),
            }
        }
        if outcome.converged && !satisfied {
            // The last update's solve converged but its constraint state is unchecked.
            let c = self
                .contact_summary()
                .map_err(|e| format!("{where_}: Uzawa check: {e}"))?;
            self.push_iterate(&c);
            if !c.constraint_satisfied {
                let tol = self.spec.contact.gap_tolerance;
                let eps = self.spec.penalty_stiffness();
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
        Ok((outcome.converged, outcome))
    }

    /// Records the Uzawa iterate at the current (converged) state.
    fn record_iterate(&mut self, where_: &str) -> Result<(), String> {
        let c = self
            .contact_summary()
            .map_err(|e| format!("{where_}: contact forces of an Uzawa iterate: {e}"))?;
        self.push_iterate(&c);
        Ok(())
    }

    /// Keeps the iterate of the contact pass `c`.
    fn push_iterate(&mut self, c: &ContactSummary) {
        self.iterate = Some(UzawaIterate {
            force: [c.force[0], c.force[1]],
            penetration: self.problem.weighted_penetration(),
        });
    }

    fn divergence_message(
        &self,
        where_: &str,
        step: &Step,
        f: f64,
        outcome: &SolveReport,
    ) -> String {
        let max_cutbacks = self.spec.load.max_cutbacks;
        let relaxation_hint = match self.spec.load.shortest_relaxation_time {
            Some(tau_min) if step.target.dt > tau_min && step.phase == Phase::Sliding => format!(
                " The step Δt = {:.3e} exceeds the shortest relaxation time {tau_min:.3e}: the rubber relaxes \
                 from its instantaneous to its long-term modulus within one step; let it relax first \
                 with loading.hold_time ≥ 10·τ.",
                step.target.dt
            ),
            _ => String::new(),
        };
        format!(
            "Newton diverged at {where_}, sub-step {f:.3e} of the step, after {max_cutbacks} cutbacks: \
             {}. {}Try more steps (loading.pressure_steps / \
             loading.steps_per_period), more cutbacks (loading.max_cutbacks), a smaller contact.penalty, or \
             -snes_linesearch_type l2.{relaxation_hint}",
            outcome.describe(),
            self.spec
                .curvature_warning
                .as_deref()
                .map(|w| format!("Likely cause: {w}. "))
                .unwrap_or_default()
        )
    }
}

/// The state of the final Uzawa iterate of a step (after its converged Newton solve).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UzawaIterate {
    /// Tangential (x) and normal (y) contact force.
    pub force: [f64; 2],
    /// The weighted penetration `Σ_A ⟨−g̃_A⟩` over the active nodes.
    pub penetration: f64,
}

/// The state of a run after `steps.len()` converged steps, as one rank holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct RunState {
    pub steps: Vec<StepRecord>,
    pub periods: Vec<PeriodStats>,
    pub steady: bool,
    /// All unknowns (read from rank 0's file on every rank; empty when written off rank 0).
    pub solution: Vec<f64>,
    /// This rank's committed history.
    pub history: Vec<f64>,
    pub multipliers: Vec<f64>,
    /// This rank's internal force on the fixed DOFs at the last residual evaluation.
    pub fixed_force: [f64; 3],
    /// The stepper's sub-step fraction carried to the next step.
    pub fraction: f64,
    pub converged: StepState,
    /// The load state of the last solve.
    pub problem_state: StepState,
    pub totals: Totals,
    /// The secant predictor's last owned solution increment and its shift increment.
    pub increment: Option<(Vec<f64>, f64)>,
    /// Wall time of the run so far.
    pub wall_s: f64,
    /// This rank's record of `S_iso` over the last sliding steps (`friction::strain_spectrum`;
    /// empty in checkpoints written before it was kept).
    pub stress_window: Vec<f64>,
}
