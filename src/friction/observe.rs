//! Observers of a run: what happens with each converged step besides the record.
//!
//! - [`Progress`]: on a terminal one line per step (time, Newton iterations, μ, contact); otherwise
//!   one line per phase and per period through the caller's line sink;
//! - the caller's observers, such as the VTK snapshots of the report layer.

use crate::assembly::NewtonSolver;
use crate::rve::RveProblem;

use super::homogenize::PeriodStats;
use super::schedule::{Phase, Step};
use super::stepper::StepRecord;

/// Something that looks at every converged output step.
pub trait Observer {
    /// Step `number` (1-based in the run) converged with `record`; `solver` holds the solution,
    /// `problem` the committed state of this rank's share.
    fn step(
        &mut self,
        step: &Step,
        record: &StepRecord,
        number: usize,
        solver: &mut dyn NewtonSolver,
        problem: &mut RveProblem,
    ) -> Result<(), String>;

    /// The run resumes from a checkpoint after `steps`; `root`: on the first rank.
    fn resume(&mut self, _steps: &[StepRecord], _root: bool) {}

    /// The run starts again on another mesh (the contact adaptation of steady sliding): what was
    /// observed so far belongs to a state that is not the run's; `root`: on the first rank.
    fn restart(&mut self, _root: bool) {}

    /// The final state of a run as step `number` (steady sliding solves no steps): an observer
    /// that samples the steps at an interval takes this one whatever the interval.
    fn final_state(
        &mut self,
        step: &Step,
        record: &StepRecord,
        number: usize,
        solver: &mut dyn NewtonSolver,
        problem: &mut RveProblem,
    ) -> Result<(), String> {
        self.step(step, record, number, solver, problem)
    }
}

/// An observer that looks at nothing (a run without snapshots).
pub struct Unobserved;

impl Observer for Unobserved {
    fn step(
        &mut self,
        _: &Step,
        _: &StepRecord,
        _: usize,
        _: &mut dyn NewtonSolver,
        _: &mut RveProblem,
    ) -> Result<(), String> {
        Ok(())
    }
}

/// Progress lines.
/// Whether a run prints a line per step on a terminal (off with `run --quiet`).
static STEP_LINES: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Turns the per-step progress lines on or off for the runs of this process.
pub fn set_step_lines(on: bool) {
    STEP_LINES.store(on, std::sync::atomic::Ordering::Relaxed);
}

/// Whether the per-step lines go to standard output: rank 0, on a terminal, not started by an MPI
/// launcher (mpirun hands every rank a pseudo-terminal even when its output goes to a file, so
/// a launched run prints the lines of a piped serial run), and not turned off.
pub fn step_lines(rank: usize) -> bool {
    use std::io::IsTerminal;
    let launched = [
        "OMPI_COMM_WORLD_SIZE",
        "PMI_RANK",
        "PMIX_RANK",
        "MPI_LOCALRANKID",
    ]
    .iter()
    .any(|v| std::env::var_os(v).is_some());
    rank == 0
        && !launched
        && std::io::stdout().is_terminal()
        && STEP_LINES.load(std::sync::atomic::Ordering::Relaxed)
}

pub struct Progress<'p> {
    tty: bool,
    lines: &'p mut dyn FnMut(&str),
}

impl<'p> Progress<'p> {
    pub fn new(tty: bool, lines: &'p mut dyn FnMut(&str)) -> Self {
        Progress { tty, lines }
    }

    /// The pressure ramp reached `pressure`.
    pub fn ramp_done(&mut self, pressure: f64, contact_fraction: f64, newton: usize) {
        (self.lines)(&format!(
            "  pressure phase: p0 = {pressure}, contact fraction {contact_fraction:.4}, {newton} Newton iterations"
        ));
    }

    /// The run continues from a checkpoint after `steps` steps and `periods` periods.
    pub fn resumed(&mut self, steps: usize, periods: usize) {
        (self.lines)(&format!(
            "  resumed from the checkpoint after step {steps} ({periods} sliding periods)"
        ));
    }

    /// A line of its own (a warning).
    pub fn note(&mut self, line: &str) {
        (self.lines)(line);
    }

    /// A sliding period ended with `stats`.
    pub fn period(&mut self, period: usize, stats: &PeriodStats, newton: usize) {
        (self.lines)(&format!(
            "  period {:>2}: mu = {:.6} (min {:.6}, max {:.6}), {} Newton iterations so far",
            period, stats.mean, stats.min, stats.max, newton
        ));
    }
}

impl Observer for Progress<'_> {
    fn step(
        &mut self,
        step: &Step,
        rec: &StepRecord,
        _: usize,
        _: &mut dyn NewtonSolver,
        _: &mut RveProblem,
    ) -> Result<(), String> {
        if !self.tty {
            return Ok(());
        }
        match step.phase {
            Phase::Pressure => println!(
                "  press {:>3}/{}  t = {:.4e}  Newton {:>2}  F_N = {:.4e}  contact {:.3}",
                step.number,
                step.of,
                step.time,
                rec.newton_iterations,
                rec.normal_force,
                rec.contact_fraction
            ),
            Phase::Sliding => println!(
                "  slide {:>3}/{} period {}  t = {:.4e}  Newton {:>2}  mu = {:+.6}  contact {:.3}",
                step.number,
                step.of,
                step.period.unwrap_or(0),
                step.time,
                rec.newton_iterations,
                rec.mu,
                rec.contact_fraction
            ),
        }
        Ok(())
    }
}
