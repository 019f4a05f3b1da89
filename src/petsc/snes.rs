//! PETSc SNES driven by Rust callbacks.
//!
//! A [`NonlinearProblem`] supplies the residual `F(x)` and its Jacobian `J(x)`. The callbacks run
//! inside `catch_unwind`; their outcome (success, non-physical state, failure, panic) is agreed on
//! by all ranks with one `MPI_Allreduce` before any rank returns to PETSc, so one rank's domain
//! error never leaves the others waiting in a collective. A non-physical state
//! ([`CallbackError::Domain`], e.g. `det F ≤ 0`) is reported with `SNESSetFunctionDomainError`
//! (the line search then shortens the step, or SNES stops with `DIVERGED_FUNCTION_DOMAIN`);
//! a failure or panic becomes a PETSc error whose message is the Rust one.
//!
//! Implementations must still take part in every collective operation (scatters, assembly) on
//! the way to reporting an error, so the error is best detected in the local, per-element phase.

use std::os::raw::{c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::error::{check, record, Result};
use super::mat::Matrix;
use super::vector::Vector;
use super::{cstring, has_option, sys, Comm, Int};

/// Why a callback could not produce its result.
#[derive(Clone, Debug, PartialEq)]
pub enum CallbackError {
    /// The state is outside the problem's domain (e.g. inverted elements); SNES may backtrack.
    Domain(String),
    /// Anything else; the solve stops with this message.
    Failure(String),
}

/// A nonlinear system `F(x) = 0` with Jacobian `J = ∂F/∂x`, in PETSc's global numbering.
pub trait NonlinearProblem {
    /// Writes `F(x)` into `f` (assembled on return).
    fn residual(&mut self, x: &Vector, f: &mut Vector) -> std::result::Result<(), CallbackError>;
    /// Writes `J(x)` into `jac` (assembled on return; the non-zero pattern is the preallocated one).
    fn jacobian(&mut self, x: &Vector, jac: &mut Matrix) -> std::result::Result<(), CallbackError>;
}

/// Outcome of one [`Snes::solve`].
#[derive(Clone, Debug)]
pub struct SolveInfo {
    /// PETSc's `SNESConvergedReason` (positive: converged).
    pub reason: i32,
    /// Newton iterations.
    pub iterations: usize,
    /// Linear (KSP) iterations over all Newton steps.
    pub linear_iterations: usize,
    /// `‖F‖₂` at the start and after each Newton iteration.
    pub residual_norms: Vec<f64>,
    /// The last domain-error message of a callback, if any.
    pub domain_error: Option<String>,
    /// Whether the solve was ended by the stall rule ([`Snes::set_stall_rule`]).
    pub stalled: bool,
}

impl SolveInfo {
    pub fn converged(&self) -> bool {
        self.reason > 0
    }

    /// The name of PETSc's converged reason.
    pub fn reason_name(&self) -> &'static str {
        if self.stalled {
            return "DIVERGED_STALLED";
        }
        match self.reason {
            2 => "CONVERGED_FNORM_ABS",
            3 => "CONVERGED_FNORM_RELATIVE",
            4 => "CONVERGED_SNORM_RELATIVE",
            5 => "CONVERGED_ITS",
            -1 => "DIVERGED_FUNCTION_DOMAIN",
            -2 => "DIVERGED_FUNCTION_COUNT",
            -3 => "DIVERGED_LINEAR_SOLVE",
            -4 => "DIVERGED_FNORM_NAN",
            -5 => "DIVERGED_MAX_IT",
            -6 => "DIVERGED_LINE_SEARCH",
            -7 => "DIVERGED_INNER",
            -8 => "DIVERGED_LOCAL_MIN",
            -9 => "DIVERGED_DTOL",
            -10 => "DIVERGED_JACOBIAN_DOMAIN",
            -11 => "DIVERGED_TR_DELTA",
            _ => "UNKNOWN",
        }
    }

    /// The last residual norm.
    pub fn final_residual(&self) -> f64 {
        self.residual_norms.last().copied().unwrap_or(f64::NAN)
    }
}

const HISTORY_LEN: usize = 1000;

struct Slot {
    problem: Option<*mut (dyn NonlinearProblem + 'static)>,
    comm: Comm,
    domain_error: Option<String>,
    /// The stall rule: a solve ends once `.1` consecutive line-search steps were below `.0`.
    stall: Option<(f64, usize)>,
    /// Consecutive line-search steps below the rule's step so far in this solve.
    short_steps: usize,
    /// Set when the stall rule ended the solve.
    stalled: bool,
}

/// An owned SNES with its residual vector and Jacobian matrix.
pub struct Snes {
    raw: sys::SNES,
    slot: Box<Slot>,
    residual: Vector,
    jacobian: Matrix,
    history: Box<[f64]>,
    history_its: Box<[Int]>,
}

impl Snes {
    /// A SNES on `comm` with a residual laid out like `template` and the preallocated `jacobian`;
    /// configured from the options database (under `prefix` if given).
    pub fn new(
        comm: Comm,
        template: &Vector,
        jacobian: Matrix,
        prefix: Option<&str>,
    ) -> Result<Snes> {
        let mut raw: sys::SNES = std::ptr::null_mut();
        unsafe { check(sys::SNESCreate(comm.raw(), &mut raw))? };
        let mut snes = Snes {
            raw,
            slot: Box::new(Slot {
                problem: None,
                comm,
                domain_error: None,
                stall: None,
                short_steps: 0,
                stalled: false,
            }),
            residual: template.duplicate()?,
            jacobian,
            history: vec![0.0; HISTORY_LEN].into_boxed_slice(),
            history_its: vec![0; HISTORY_LEN].into_boxed_slice(),
        };
        let ctx = (&mut *snes.slot) as *mut Slot as *mut c_void;
        unsafe {
            if let Some(p) = prefix {
                let p = cstring(p)?;
                check(sys::SNESSetOptionsPrefix(snes.raw, p.as_ptr()))?;
            }
            check(sys::SNESSetFunction(
                snes.raw,
                snes.residual.raw(),
                Some(residual_callback),
                ctx,
            ))?;
            check(sys::SNESSetJacobian(
                snes.raw,
                snes.jacobian.raw(),
                snes.jacobian.raw(),
                Some(jacobian_callback),
                ctx,
            ))?;
            check(sys::SNESSetConvergenceHistory(
                snes.raw,
                snes.history.as_mut_ptr(),
                snes.history_its.as_mut_ptr(),
                HISTORY_LEN as Int,
                sys::PetscBool_PETSC_TRUE,
            ))?;
            check(sys::SNESSetConvergenceTest(
                snes.raw,
                Some(convergence_callback),
                ctx,
                None,
            ))?;
            check(sys::SNESSetFromOptions(snes.raw))?;
        }
        Ok(snes)
    }

    /// Sets tolerances (absolute and relative residual, maximum iterations) programmatically;
    /// options given on the command line are applied afterwards and win.
    pub fn set_tolerances(&mut self, atol: f64, rtol: f64, max_it: usize) -> Result<()> {
        unsafe {
            check(sys::SNESSetTolerances(
                self.raw,
                atol,
                rtol,
                -2.0,
                max_it as Int,
                -2,
            ))?;
            check(sys::SNESSetFromOptions(self.raw))
        }
    }

    /// Ends a solve as diverged (`DIVERGED_STALLED`) once `iterations` consecutive Newton
    /// iterations took line-search steps shorter than `step` (of the full Newton step); `None`
    /// turns the rule off (the default: PETSc's own tests only). A semismooth Newton iteration
    /// caught at an active-set kink backtracks to ever shorter steps without reducing the
    /// residual, and would otherwise run on to the iteration limit.
    pub fn set_stall_rule(&mut self, rule: Option<(f64, usize)>) {
        self.slot.stall = rule;
    }

    /// Sets the type of the line search (`"bt"`, `"l2"`, `"basic"`, …).
    pub fn set_line_search_type(&mut self, name: &str) -> Result<()> {
        let name = cstring(name)?;
        let mut ls: sys::SNESLineSearch = std::ptr::null_mut();
        unsafe {
            check(sys::SNESGetLineSearch(self.raw, &mut ls))?;
            check(sys::SNESLineSearchSetType(ls, name.as_ptr()))
        }
    }

    /// Solves `F(x) = 0` starting from `x`; a non-converged solve is not an error (see
    /// [`SolveInfo::converged`]), a failing callback or PETSc call is.
    pub fn solve(
        &mut self,
        problem: &mut dyn NonlinearProblem,
        x: &mut Vector,
    ) -> Result<SolveInfo> {
        // The slot holds the problem only for the duration of this call.
        let erased: *mut (dyn NonlinearProblem + '_) = problem;
        let erased: *mut (dyn NonlinearProblem + 'static) = unsafe { std::mem::transmute(erased) };
        self.slot.problem = Some(erased);
        self.slot.domain_error = None;
        self.slot.short_steps = 0;
        self.slot.stalled = false;
        let result = self.solve_inner(problem_ptr(erased), x);
        self.slot.problem = None;
        result
    }

    fn solve_inner(
        &mut self,
        problem: &mut dyn NonlinearProblem,
        x: &mut Vector,
    ) -> Result<SolveInfo> {
        if has_option("-snes_fd_color")? {
            // Coloring needs the non-zero pattern assembled before the first Jacobian evaluation.
            problem.jacobian(x, &mut self.jacobian).map_err(|e| {
                super::PetscError::new(-1, &format!("initial Jacobian for coloring: {e:?}"))
            })?;
        }
        let mut reason: sys::SNESConvergedReason = 0;
        let mut its: Int = 0;
        let mut lits: Int = 0;
        let mut count: Int = 0;
        let mut a: *mut f64 = std::ptr::null_mut();
        let mut ia: *mut Int = std::ptr::null_mut();
        unsafe {
            check(sys::SNESSolve(self.raw, std::ptr::null_mut(), x.raw()))?;
            check(sys::SNESGetConvergedReason(self.raw, &mut reason))?;
            check(sys::SNESGetIterationNumber(self.raw, &mut its))?;
            check(sys::SNESGetLinearSolveIterations(self.raw, &mut lits))?;
            check(sys::SNESGetConvergenceHistory(
                self.raw, &mut a, &mut ia, &mut count,
            ))?;
        }
        let n = (count.max(0) as usize).min(HISTORY_LEN);
        Ok(SolveInfo {
            reason,
            iterations: its as usize,
            linear_iterations: lits as usize,
            residual_norms: self.history[..n].to_vec(),
            domain_error: self.slot.domain_error.take(),
            stalled: self.slot.stalled,
        })
    }

    /// The Jacobian matrix (as last assembled).
    pub fn jacobian(&self) -> &Matrix {
        &self.jacobian
    }

    /// The SNES's linear solver.
    pub(crate) fn ksp(&self) -> Result<sys::KSP> {
        let mut ksp: sys::KSP = std::ptr::null_mut();
        unsafe { check(sys::SNESGetKSP(self.raw, &mut ksp))? };
        Ok(ksp)
    }

    /// The preconditioner of the SNES's linear solver.
    pub(crate) fn pc(&self) -> Result<sys::PC> {
        let mut ksp: sys::KSP = std::ptr::null_mut();
        let mut pc: sys::PC = std::ptr::null_mut();
        unsafe {
            check(sys::SNESGetKSP(self.raw, &mut ksp))?;
            check(sys::KSPGetPC(ksp, &mut pc))?;
        }
        Ok(pc)
    }

    /// The Jacobian matrix, to attach information for the preconditioner.
    pub fn jacobian_mut(&mut self) -> &mut Matrix {
        &mut self.jacobian
    }
}

fn problem_ptr<'a>(p: *mut (dyn NonlinearProblem + 'static)) -> &'a mut dyn NonlinearProblem {
    unsafe { &mut *p }
}

impl Drop for Snes {
    fn drop(&mut self) {
        unsafe {
            sys::SNESDestroy(&mut self.raw);
        }
    }
}

const OK: c_int = 0;
const DOMAIN: c_int = 1;
const FAILURE: c_int = 2;

/// Runs a callback body, catching panics, and agrees on the outcome across ranks.
unsafe fn run_callback(
    slot: *mut c_void,
    what: &str,
    body: impl FnOnce(&mut dyn NonlinearProblem) -> std::result::Result<(), CallbackError>,
) -> (c_int, *mut Slot) {
    let slot = slot as *mut Slot;
    let (local, message) = match (*slot).problem {
        None => (
            FAILURE,
            Some(format!("{what} callback called outside Snes::solve")),
        ),
        Some(p) => match catch_unwind(AssertUnwindSafe(|| body(&mut *p))) {
            Ok(Ok(())) => (OK, None),
            Ok(Err(CallbackError::Domain(m))) => {
                (*slot).domain_error = Some(m);
                (DOMAIN, None)
            }
            Ok(Err(CallbackError::Failure(m))) => (FAILURE, Some(format!("{what}: {m}"))),
            Err(panic) => {
                let m = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "unknown panic".to_string());
                (FAILURE, Some(format!("panic in the {what} callback: {m}")))
            }
        },
    };
    let mut global: c_int = local;
    let comm = mpi::ffi::MPI_Comm((*slot).comm.raw() as *mut _);
    mpi::ffi::MPI_Allreduce(
        &local as *const c_int as *const c_void,
        &mut global as *mut c_int as *mut c_void,
        1,
        mpi::ffi::RSMPI_INT32_T,
        mpi::ffi::RSMPI_MAX,
        comm,
    );
    if global == FAILURE {
        record(message.unwrap_or_else(|| format!("{what} callback failed on another rank")));
    }
    (global, slot)
}

unsafe extern "C" fn residual_callback(
    snes: sys::SNES,
    x: sys::Vec,
    f: sys::Vec,
    ctx: *mut c_void,
) -> sys::PetscErrorCode {
    let xv = Vector::borrowed(x);
    let mut fv = Vector::borrowed(f);
    let (outcome, _) = run_callback(ctx, "residual", |p| p.residual(&xv, &mut fv));
    match outcome {
        OK => 0,
        DOMAIN => {
            sys::SNESSetFunctionDomainError(snes);
            0
        }
        _ => sys::PETSC_ERR_USER as sys::PetscErrorCode,
    }
}

/// PETSc's default convergence test, then the stall rule of the slot ([`Snes::set_stall_rule`]).
/// Every rank sees the same line-search step, so every rank reaches the same verdict.
unsafe extern "C" fn convergence_callback(
    snes: sys::SNES,
    it: Int,
    xnorm: f64,
    snorm: f64,
    fnorm: f64,
    reason: *mut sys::SNESConvergedReason,
    ctx: *mut c_void,
) -> sys::PetscErrorCode {
    let code =
        sys::SNESConvergedDefault(snes, it, xnorm, snorm, fnorm, reason, std::ptr::null_mut());
    if code != 0 || *reason != sys::SNESConvergedReason_SNES_CONVERGED_ITERATING {
        return code;
    }
    let slot = &mut *(ctx as *mut Slot);
    let Some((step, iterations)) = slot.stall else {
        return 0;
    };
    if it == 0 {
        slot.short_steps = 0;
        return 0;
    }
    let mut ls: sys::SNESLineSearch = std::ptr::null_mut();
    let mut lambda = 1.0;
    if sys::SNESGetLineSearch(snes, &mut ls) != 0
        || sys::SNESLineSearchGetLambda(ls, &mut lambda) != 0
    {
        return 0;
    }
    if lambda < step {
        slot.short_steps += 1;
    } else {
        slot.short_steps = 0;
    }
    if slot.short_steps >= iterations {
        slot.stalled = true;
        *reason = sys::SNESConvergedReason_SNES_DIVERGED_LINE_SEARCH;
    }
    0
}

unsafe extern "C" fn jacobian_callback(
    snes: sys::SNES,
    x: sys::Vec,
    a: sys::Mat,
    p: sys::Mat,
    ctx: *mut c_void,
) -> sys::PetscErrorCode {
    let xv = Vector::borrowed(x);
    let mut pm = Matrix::borrowed(p);
    let (outcome, _) = run_callback(ctx, "Jacobian", |prob| prob.jacobian(&xv, &mut pm));
    if outcome == OK && a != p {
        // A matrix-free operator (e.g. -snes_mf_operator) still needs its assembly call.
        sys::MatAssemblyBegin(a, sys::MatAssemblyType_MAT_FINAL_ASSEMBLY);
        sys::MatAssemblyEnd(a, sys::MatAssemblyType_MAT_FINAL_ASSEMBLY);
    }
    match outcome {
        OK => 0,
        DOMAIN => {
            sys::SNESSetJacobianDomainError(snes);
            0
        }
        _ => sys::PETSC_ERR_USER as sys::PetscErrorCode,
    }
}
