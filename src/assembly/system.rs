//! A nonlinear algebraic system `R(u) = 0` with Jacobian `J = ∂R/∂u`, defined against the insertion
//! traits and plain slices, so that any Newton solver (PETSc SNES through [`crate::petsc`], or a
//! dense Newton in a test) can drive it.
//!
//! Unknowns are global free DOFs. A system evaluated on one rank of a distributed run reads the
//! values of the global indices [`NonlinearSystem::read_indices`] (its own and its ghosts), passed
//! as a slice in that order, and inserts rows by global index; the caller owns the distributed
//! vectors and their communication.

use std::fmt;

use super::{InsertError, MatrixInsert, VectorInsert};

/// Why an evaluation could not produce its result.
#[derive(Clone, Debug, PartialEq)]
pub enum EvalError {
    /// The state is outside the problem's domain (e.g. `det F ≤ 0`); a line search may backtrack.
    Domain(String),
    /// Anything else; the solve stops with this message.
    Failure(String),
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::Domain(m) => write!(f, "outside the domain: {m}"),
            EvalError::Failure(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for EvalError {}

impl From<InsertError> for EvalError {
    fn from(e: InsertError) -> Self {
        EvalError::Failure(e.to_string())
    }
}

/// `R(u) = 0` on global free DOFs.
pub trait NonlinearSystem {
    /// Number of global unknowns.
    fn n_unknowns(&self) -> usize;
    /// The global indices this rank reads, in the order of the `u` slices passed in.
    fn read_indices(&self) -> &[usize];
    /// Adds this rank's part of `R(u)` into `r` (rows by global index).
    fn residual(&mut self, u: &[f64], r: &mut dyn VectorInsert) -> Result<(), EvalError>;
    /// Adds this rank's part of `J(u)` into `jacobian`.
    fn jacobian(&mut self, u: &[f64], jacobian: &mut dyn MatrixInsert) -> Result<(), EvalError>;
    /// The owned entries of vectors that span the near-null space of the operator without its
    /// constraints (for a solid: the rigid-body modes), for algebraic multigrid. None by default.
    fn near_null_space(&self) -> Vec<Vec<f64>> {
        Vec::new()
    }
    /// The named fields of the unknowns for block preconditioners (e.g. PETSc's `PCFIELDSPLIT`):
    /// each lists the global indices of its unknowns owned by this rank. The fields are disjoint
    /// and together cover the owned unknowns; none by default (one undivided system).
    fn fields(&self) -> Vec<Field> {
        Vec::new()
    }
    /// Whether [`Self::schur_approximation`] assembles anything (false by default).
    fn has_schur_approximation(&self) -> bool {
        false
    }
    /// Adds this rank's part of an assembled approximation `Ŝ` of the Schur complement
    /// `S = A₁₁ − A₁₀ A₀₀⁻¹ A₀₁` of the Jacobian at the last state it was evaluated at, where `0`
    /// is the field with the near-null space and `1` every other unknown, for a
    /// Schur-complement preconditioner (rows and columns by global index, inside the Jacobian's
    /// pattern). Rows it leaves empty are not approximated (the solver chooses what to use
    /// there). Nothing by default.
    fn schur_approximation(&mut self, _matrix: &mut dyn MatrixInsert) -> Result<(), EvalError> {
        Ok(())
    }
}

/// A named group of unknowns (a displacement field, a plate, contact multipliers, ...) as a block
/// preconditioner sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// The name (PETSc's field-split options read `-fieldsplit_<name>_...`).
    pub name: &'static str,
    /// The owned global indices, ascending.
    pub indices: Vec<usize>,
    /// Unknowns per node, stored consecutively (3 for a 3D displacement): runs of this many
    /// consecutive indices, which algebraic multigrid treats as one node.
    pub block_size: usize,
    /// Whether the system's near-null space (restricted to this field) describes the field's
    /// operator (for a displacement field: its rigid-body modes).
    pub near_null_space: bool,
}

/// Outcome of one Newton solve.
#[derive(Clone, Debug, PartialEq)]
pub struct SolveReport {
    pub converged: bool,
    /// Newton iterations.
    pub iterations: usize,
    /// Linear-solver iterations over all Newton iterations (Krylov iterations; one per solve for
    /// a direct solver).
    pub linear_iterations: usize,
    /// Why it stopped (PETSc's converged-reason name for SNES).
    pub reason: String,
    /// `‖R‖₂` after the last iteration.
    pub final_residual: f64,
    /// The last domain-error message of an evaluation, if any.
    pub domain_error: Option<String>,
}

impl SolveReport {
    /// `"REASON after N iterations, last residual norm R"`, with the domain error in parentheses
    /// (for divergence messages).
    pub fn describe(&self) -> String {
        format!(
            "{} after {} iterations, last residual norm {:.3e}{}",
            self.reason,
            self.iterations,
            self.final_residual,
            self.domain_error
                .as_deref()
                .map(|d| format!(" ({d})"))
                .unwrap_or_default()
        )
    }
}

/// A Newton solver that owns the solution of a [`NonlinearSystem`] (PETSc SNES under MPI, or the
/// dense [`super::newton::DenseNewton`] in one process), as the load stepper sees it.
/// Line searches of a Newton solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineSearch {
    /// Backtracking on the residual norm (PETSc `bt`).
    Backtracking,
    /// Secant minimization of the residual norm along the step (PETSc `l2`).
    Secant,
}

/// When a Newton solve is given up before its iteration limit: after `iterations` consecutive
/// iterations whose line search took less than `step` of the Newton step. Such a solve is
/// caught at a kink of its residual (an active-set change of the semismooth contact rows) and
/// does not recover within the limit; ending it early hands it sooner to the caller's
/// retries and cutbacks, which start again from the state before the solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StallRule {
    pub step: f64,
    pub iterations: usize,
}

pub trait NewtonSolver {
    /// Solves `R(u) = 0` from the current solution, which it updates.
    fn solve(&mut self, system: &mut dyn NonlinearSystem) -> Result<SolveReport, String>;
    /// Ends the next solves early by `rule` (`None`: only the iteration limit and the solver's
    /// own tests); a solver without that choice ignores it.
    fn set_stall_rule(&mut self, _rule: Option<StallRule>) -> Result<(), String> {
        Ok(())
    }
    /// The line search the next solves use, as a hint: a solver without that choice ignores
    /// it, and a line search the user chose (`-snes_linesearch_type`) wins.
    fn set_line_search(&mut self, _kind: LineSearch) -> Result<(), String> {
        Ok(())
    }
    /// The values of `system.read_indices()` at the current solution.
    fn read_values(&mut self, system: &dyn NonlinearSystem) -> Result<Vec<f64>, String>;
    /// Sets the owned part of the solution (this rank's contiguous range of unknowns).
    fn set_owned(&mut self, values: &[f64]) -> Result<(), String>;
    /// The owned part of the solution.
    fn owned_values(&mut self) -> Result<Vec<f64>, String>;
    /// Remembers the current solution.
    fn save(&mut self) -> Result<(), String>;
    /// Returns to the remembered solution.
    fn restore(&mut self) -> Result<(), String>;
    /// The sum of `local` over all ranks.
    fn sum_over_ranks(&self, local: [f64; 3]) -> [f64; 3];
    /// The whole solution on the first rank (`None` on the others).
    fn gather_on_root(&mut self) -> Result<Option<Vec<f64>>, String>;
}
