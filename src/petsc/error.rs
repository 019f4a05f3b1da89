//! PETSc error codes as Rust errors.
//!
//! An error handler pushed at initialisation records the first ("initial") message of a failing
//! PETSc call chain with its routine, file and line; [`check`] turns the returned code into a
//! [`PetscError`] carrying that record.

use std::cell::RefCell;
use std::fmt;
use std::os::raw::{c_char, c_int, c_void};

use super::sys;

/// A failed PETSc call: PETSc's error code and message (routine and location included).
#[derive(Clone, Debug, PartialEq)]
pub struct PetscError {
    pub code: i32,
    pub message: String,
}

impl PetscError {
    pub fn new(code: i32, message: &str) -> PetscError {
        PetscError {
            code,
            message: message.to_string(),
        }
    }
}

impl fmt::Display for PetscError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "PETSc error {}: {}", self.code, self.message)
    }
}

impl std::error::Error for PetscError {}

pub type Result<T> = std::result::Result<T, PetscError>;

thread_local! {
    static LAST_ERROR: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Records a message to be attached to the next failing return code (used by the SNES callbacks
/// to carry the Rust-side reason of a failure through PETSc).
pub(crate) fn record(message: String) {
    LAST_ERROR.with(|e| *e.borrow_mut() = Some(message));
}

/// Error handler installed with `PetscPushErrorHandler`: keeps the initial message, prints nothing.
pub(crate) unsafe extern "C" fn capture_error(
    _comm: sys::MPI_Comm,
    line: c_int,
    func: *const c_char,
    file: *const c_char,
    code: sys::PetscErrorCode,
    kind: sys::PetscErrorType,
    message: *const c_char,
    _ctx: *mut c_void,
) -> sys::PetscErrorCode {
    if kind == sys::PetscErrorType_PETSC_ERROR_INITIAL {
        let func = super::c_str_lossy(func);
        let file = super::c_str_lossy(file);
        let mut text = super::c_str_lossy(message);
        if text.is_empty() {
            let mut generic: *const c_char = std::ptr::null();
            sys::PetscErrorMessage(code, &mut generic, std::ptr::null_mut());
            text = super::c_str_lossy(generic);
        }
        let entry = format!("{text} (in {func}, {file}:{line})");
        LAST_ERROR.with(|e| {
            let mut e = e.borrow_mut();
            // A message recorded by a Rust callback is the more precise one: keep it in front.
            *e = Some(match e.take() {
                Some(prev) => format!("{prev}; {entry}"),
                None => entry,
            });
        });
    }
    code
}

/// Converts a PETSc return code into a `Result`.
pub(crate) fn check(code: sys::PetscErrorCode) -> Result<()> {
    if code == 0 {
        return Ok(());
    }
    let message = LAST_ERROR
        .with(|e| e.borrow_mut().take())
        .unwrap_or_else(|| "PETSc call failed".to_string());
    Err(PetscError { code, message })
}
