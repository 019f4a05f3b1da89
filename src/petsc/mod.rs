//! Thin, safe binding of PETSc (Debian's PETSc 3.18, real, 32-bit `PetscInt`) over OpenMPI.
//!
//! * [`Petsc`] initialises PETSc on top of an rsmpi [`mpi::environment::Universe`] (MPI first,
//!   `PETSC_COMM_WORLD` set from the rsmpi world communicator, or from a group of ranks split
//!   off it, [`Petsc::init_on`]) and finalises it when dropped; its lifetime is tied to the
//!   universe, so PETSc always finalises before MPI. [`communicator`] is PETSc's communicator as
//!   rsmpi sees it: every collective outside PETSc's objects goes through it, so that a group
//!   of ranks solves on its own.
//! * [`Vector`], [`Matrix`], [`Ksp`], [`Snes`], [`GhostScatter`] are RAII owners of the PETSc
//!   objects of the same names; `Drop` destroys them.
//! * Every PETSc call is checked: a non-zero error code becomes a [`PetscError`] carrying PETSc's
//!   code, the routine and its message (captured by an error handler installed at initialisation
//!   instead of PETSc's stderr traceback).
//! * SNES callbacks are a Rust trait object ([`NonlinearProblem`]); panics are caught at the FFI
//!   boundary, and a non-physical state is reported through `SNESSetFunctionDomainError`.
//! * The options database is fed from the command line verbatim (the arguments after the scene
//!   are handed to `PetscInitialize`) and from the scene (only where the command line is silent).

pub mod blas;
pub mod sys;

mod augment;
mod error;
mod mat;
mod nest;
pub mod policy;
mod schur;
mod snes;
mod split;
mod system;
mod vector;

pub use error::{PetscError, Result};
pub use mat::{Ksp, Matrix};
pub use policy::{
    scalable_mixed_options, scalable_saddle_point_options, scalable_solver_options, wants_scalable,
    ITERATIVE_ABOVE, MULTIPLIERS_ITERATIVE_ABOVE,
};
pub use snes::{CallbackError, NonlinearProblem, Snes, SolveInfo};
pub use split::check_fields;
pub use system::{CooPattern, CooValues, SnesNewton};
pub use vector::{GhostScatter, Vector};

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int};
use std::sync::atomic::{AtomicBool, Ordering};

use mpi::traits::{AsRaw, Communicator};

use error::check;

/// Index type of the PETSc build (32-bit).
pub type Int = sys::PetscInt;

/// An MPI communicator as PETSc sees it (a raw OpenMPI handle, not owned).
#[derive(Clone, Copy, Debug)]
pub struct Comm {
    raw: sys::MPI_Comm,
}

impl Comm {
    /// `MPI_COMM_SELF`.
    pub fn self_comm() -> Comm {
        let raw = mpi::topology::SimpleCommunicator::self_comm().as_raw();
        Comm {
            raw: raw.0 as sys::MPI_Comm,
        }
    }

    pub(crate) fn raw(&self) -> sys::MPI_Comm {
        self.raw
    }
}

static INITIALISED: AtomicBool = AtomicBool::new(false);

/// The raw handle of the communicator PETSc was initialised on when it is not the MPI world
/// (null: the world).
static GROUP: std::sync::atomic::AtomicPtr<std::ffi::c_void> =
    std::sync::atomic::AtomicPtr::new(std::ptr::null_mut());

/// PETSc's communicator (`PETSC_COMM_WORLD`) as an rsmpi communicator: the MPI world, or the
/// group of ranks PETSc was initialised on ([`Petsc::init_on`]). Not owned: dropping it frees
/// nothing.
pub struct PetscComm(std::mem::ManuallyDrop<mpi::topology::SimpleCommunicator>);

impl std::ops::Deref for PetscComm {
    type Target = mpi::topology::SimpleCommunicator;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

/// PETSc's communicator: the ranks that solve one problem together (the MPI world unless
/// PETSc was initialised on a group of ranks).
pub fn communicator() -> PetscComm {
    let raw = GROUP.load(Ordering::SeqCst);
    if raw.is_null() {
        return PetscComm(std::mem::ManuallyDrop::new(
            mpi::topology::SimpleCommunicator::world(),
        ));
    }
    use mpi::raw::FromRaw;
    // SAFETY: the handle is the live communicator of `Petsc::init_on`, which outlives PETSc;
    // ManuallyDrop keeps rsmpi from freeing it.
    PetscComm(std::mem::ManuallyDrop::new(unsafe {
        mpi::topology::SimpleCommunicator::from_raw(mpi::ffi::MPI_Comm(raw as *mut _))
    }))
}

/// The PETSc library, initialised; finalised on drop (before the MPI universe it borrows).
pub struct Petsc<'u> {
    world: Comm,
    rank: usize,
    size: usize,
    _universe: std::marker::PhantomData<&'u mpi::environment::Universe>,
}

impl<'u> Petsc<'u> {
    /// Initialises PETSc on the universe's world communicator.
    ///
    /// `options` are PETSc command-line options (`-snes_monitor`, `-ksp_type gmres`, ...), handed
    /// to `PetscInitialize` untouched. Only one PETSc may exist per process.
    pub fn init(universe: &'u mpi::environment::Universe, options: &[String]) -> Result<Petsc<'u>> {
        Self::init_comm(&universe.world(), false, options)
    }

    /// Initialises PETSc on `group`, a communicator split off the universe's world (a group of
    /// ranks that solve their problems apart from the other groups): `PETSC_COMM_WORLD` is the
    /// group, and so are [`Petsc::rank`], [`Petsc::size`], [`Petsc::barrier`] and
    /// [`communicator`]. The group must outlive PETSc.
    pub fn init_on(
        _universe: &'u mpi::environment::Universe,
        group: &'u mpi::topology::SimpleCommunicator,
        options: &[String],
    ) -> Result<Petsc<'u>> {
        Self::init_comm(group, true, options)
    }

    fn init_comm(
        world: &mpi::topology::SimpleCommunicator,
        is_group: bool,
        options: &[String],
    ) -> Result<Petsc<'u>> {
        if INITIALISED.swap(true, Ordering::SeqCst) {
            return Err(PetscError::new(
                -1,
                "PETSc is already initialised in this process",
            ));
        }
        let rank = world.rank() as usize;
        let size = world.size() as usize;
        let world_raw = world.as_raw().0 as sys::MPI_Comm;
        if is_group {
            GROUP.store(world.as_raw().0 as *mut std::ffi::c_void, Ordering::SeqCst);
        }

        // PetscInitialize keeps pointers into argv for the life of the process.
        let mut args: Vec<*mut c_char> = std::iter::once("rubberfric".to_string())
            .chain(options.iter().cloned())
            .map(|s| {
                CString::new(s)
                    .unwrap_or_else(|_| CString::new("-").expect("literal has no NUL"))
                    .into_raw()
            })
            .collect();
        args.push(std::ptr::null_mut());
        let argv: &'static mut Vec<*mut c_char> = Box::leak(Box::new(args));
        let argc: &'static mut c_int = Box::leak(Box::new((argv.len() - 1) as c_int));
        let argv_ptr: &'static mut *mut *mut c_char = Box::leak(Box::new(argv.as_mut_ptr()));

        unsafe {
            sys::PETSC_COMM_WORLD = world_raw;
            check(sys::PetscInitialize(
                argc,
                argv_ptr,
                std::ptr::null(),
                std::ptr::null(),
            ))?;
            check(sys::PetscPushErrorHandler(
                Some(error::capture_error),
                std::ptr::null_mut(),
            ))?;
        }
        Ok(Petsc {
            world: Comm { raw: world_raw },
            rank,
            size,
            _universe: std::marker::PhantomData,
        })
    }

    /// `PETSC_COMM_WORLD`.
    pub fn world(&self) -> Comm {
        self.world
    }

    /// This process's rank in the world communicator.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Number of ranks in the world communicator.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Waits until every rank of the world communicator reaches this call (files one rank
    /// wrote are then complete for the others to read).
    pub fn barrier(&self) {
        // SAFETY: the world communicator is valid while PETSc (and so MPI) is initialised.
        unsafe {
            mpi::ffi::MPI_Barrier(mpi::ffi::MPI_Comm(self.world.raw() as *mut _));
        }
    }

    /// Whether the options database holds `name` (e.g. `"-snes_fd_color"`).
    pub fn has_option(&self, name: &str) -> Result<bool> {
        has_option(name)
    }

    /// Sets `name value` in the options database unless the command line already set `name`.
    pub fn set_default_option(&self, name: &str, value: Option<&str>) -> Result<()> {
        set_default_option(name, value)
    }

    /// Inserts an option string such as `"-snes_rtol 1e-10 -ksp_type preonly"`; each option is
    /// set only where the command line is silent about it.
    pub fn set_default_options(&self, options: &str) -> Result<()> {
        for (name, value) in parse_options(options) {
            self.set_default_option(&name, value.as_deref())?;
        }
        Ok(())
    }

    /// The options of the database that no PETSc object has read so far (`PetscOptionsLeftGet`),
    /// with their leading dash.
    pub fn unused_options(&self) -> Result<Vec<String>> {
        let mut n: Int = 0;
        let mut names: *mut *mut std::os::raw::c_char = std::ptr::null_mut();
        let mut values: *mut *mut std::os::raw::c_char = std::ptr::null_mut();
        unsafe {
            check(sys::PetscOptionsLeftGet(
                std::ptr::null_mut(),
                &mut n,
                &mut names,
                &mut values,
            ))?;
        }
        let mut out = Vec::with_capacity(n.max(0) as usize);
        for i in 0..n.max(0) as usize {
            // SAFETY: PETSc returned `n` valid C strings in `names`.
            let name = unsafe { CStr::from_ptr(*names.add(i)) }
                .to_string_lossy()
                .into_owned();
            out.push(format!("-{}", name.trim_start_matches('-')));
        }
        unsafe {
            check(sys::PetscOptionsLeftRestore(
                std::ptr::null_mut(),
                &mut n,
                &mut names,
                &mut values,
            ))?;
        }
        Ok(out)
    }
}

impl Drop for Petsc<'_> {
    fn drop(&mut self) {
        unsafe {
            sys::PetscFinalize();
        }
        GROUP.store(std::ptr::null_mut(), Ordering::SeqCst);
        INITIALISED.store(false, Ordering::SeqCst);
    }
}

fn set_default_option(name: &str, value: Option<&str>) -> Result<()> {
    if has_option(name)? {
        return Ok(());
    }
    let n = cstring(name)?;
    let v = value.map(cstring).transpose()?;
    unsafe {
        check(sys::PetscOptionsSetValue(
            std::ptr::null_mut(),
            n.as_ptr(),
            v.as_ref().map_or(std::ptr::null(), |v| v.as_ptr()),
        ))?
    };
    if let Some(scope) = scopes().last_mut() {
        scope.push(n);
    }
    Ok(())
}

/// The options each open [`DefaultsScope`] inserted, innermost last.
fn scopes() -> std::sync::MutexGuard<'static, Vec<Vec<CString>>> {
    static SCOPES: std::sync::Mutex<Vec<Vec<CString>>> = std::sync::Mutex::new(Vec::new());
    SCOPES
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// While it lives, the defaults that the program inserts into the options database (the solver
/// choices a run makes for its own size and kind) are recorded; dropping it removes them again,
/// so that the next run in the same process (a sweep's next point, a companion run on a coarser
/// mesh) chooses its own. Options from the command line and the scene, set before, stay.
pub struct DefaultsScope(());

impl DefaultsScope {
    pub fn open() -> DefaultsScope {
        scopes().push(Vec::new());
        DefaultsScope(())
    }
}

impl Drop for DefaultsScope {
    fn drop(&mut self) {
        let inserted = scopes().pop().unwrap_or_default();
        for name in inserted.iter().rev() {
            // Nothing to report from a destructor: a name PETSc no longer holds is already gone.
            unsafe {
                sys::PetscOptionsClearValue(std::ptr::null_mut(), name.as_ptr());
            }
        }
    }
}

/// A PETSc getter of one typed option (`PetscOptionsGetInt`, `PetscOptionsGetReal`).
type OptionGetter<T> = unsafe extern "C" fn(
    sys::PetscOptions,
    *const c_char,
    *const c_char,
    *mut T,
    *mut sys::PetscBool,
) -> sys::PetscErrorCode;

/// The value of option `name` read by `get`, if set.
fn typed_option<T: Default>(name: &str, get: OptionGetter<T>) -> Result<Option<T>> {
    let n = cstring(name)?;
    let mut value = T::default();
    let mut set: sys::PetscBool = sys::PetscBool_PETSC_FALSE;
    unsafe {
        check(get(
            std::ptr::null_mut(),
            std::ptr::null(),
            n.as_ptr(),
            &mut value,
            &mut set,
        ))?;
    }
    Ok((set == sys::PetscBool_PETSC_TRUE).then_some(value))
}

/// The integer value of option `name`, if set.
fn int_option(name: &str) -> Result<Option<i64>> {
    Ok(typed_option::<Int>(name, sys::PetscOptionsGetInt)?.map(|v| v as i64))
}

/// The real value of option `name`, if set.
fn real_option(name: &str) -> Result<Option<f64>> {
    typed_option::<f64>(name, sys::PetscOptionsGetReal)
}

fn string_option(name: &str) -> Result<Option<String>> {
    let n = cstring(name)?;
    let mut value = [0 as std::os::raw::c_char; 256];
    let mut set: sys::PetscBool = sys::PetscBool_PETSC_FALSE;
    unsafe {
        check(sys::PetscOptionsGetString(
            std::ptr::null_mut(),
            std::ptr::null(),
            n.as_ptr(),
            value.as_mut_ptr(),
            value.len(),
            &mut set,
        ))?;
    }
    Ok((set == sys::PetscBool_PETSC_TRUE).then(|| c_str_lossy(value.as_ptr())))
}

fn has_option(name: &str) -> Result<bool> {
    let n = cstring(name)?;
    let mut set: sys::PetscBool = sys::PetscBool_PETSC_FALSE;
    unsafe {
        check(sys::PetscOptionsHasName(
            std::ptr::null_mut(),
            std::ptr::null(),
            n.as_ptr(),
            &mut set,
        ))?;
    }
    Ok(set == sys::PetscBool_PETSC_TRUE)
}

pub(crate) fn cstring(s: &str) -> Result<CString> {
    CString::new(s).map_err(|_| PetscError::new(-1, &format!("string contains a NUL byte: {s:?}")))
}

pub(crate) fn c_str_lossy(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// Splits a PETSc option string into `(name, value)` pairs the way PETSc's own parser does: a
/// token starting with `-` that is not a number names an option, the next token is its value
/// unless it names an option itself.
pub fn parse_options(options: &str) -> Vec<(String, Option<String>)> {
    let is_name = |t: &str| t.starts_with('-') && t.len() > 1 && t.parse::<f64>().is_err();
    let tokens: Vec<&str> = options.split_whitespace().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        if is_name(tokens[i]) {
            let value = tokens
                .get(i + 1)
                .filter(|t| !is_name(t))
                .map(|t| t.to_string());
            i += if value.is_some() { 2 } else { 1 };
            out.push((
                tokens[i - if value.is_some() { 2 } else { 1 }].to_string(),
                value,
            ));
        } else {
            i += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::parse_options;

    #[test]
    fn option_strings_split_like_petsc() {
        let parsed = parse_options(
            "-snes_monitor -ksp_type gmres -snes_rtol 1e-10 -pc_factor_shift_amount -1e-3",
        );
        assert_eq!(
            parsed,
            vec![
                ("-snes_monitor".to_string(), None),
                ("-ksp_type".to_string(), Some("gmres".to_string())),
                ("-snes_rtol".to_string(), Some("1e-10".to_string())),
                (
                    "-pc_factor_shift_amount".to_string(),
                    Some("-1e-3".to_string())
                ),
            ]
        );
    }
}
