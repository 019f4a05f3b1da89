//! Graceful interruption: SIGINT, SIGTERM and SIGUSR1 ask the run to stop after the current
//! step. (`mpirun` forwards SIGUSR1 to every rank and leaves them running; on SIGINT or SIGTERM it
//! sends SIGTERM to the ranks and SIGKILL after `odls_base_sigkill_timeout` seconds, one by
//! default, which cuts a long step short: the last periodic checkpoint then stands.)
//!
//! [`install`] sets handlers that only store into an atomic flag (async-signal-safe); the load
//! path reads it once per step ([`requested`]) and, under MPI, agrees on it with the other ranks
//! before it writes a checkpoint and the partial results. A second signal of the same kind ends
//! the process at once (the default action).

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(signal: libc::c_int) {
    if REQUESTED.swap(true, Ordering::SeqCst) {
        // The second signal: the default action (termination).
        unsafe {
            libc::signal(signal, libc::SIG_DFL);
            libc::raise(signal);
        }
    }
}

/// Installs the handlers of SIGINT, SIGTERM and SIGUSR1.
pub fn install() -> Result<(), String> {
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGUSR1] {
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            action.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut action.sa_mask);
            if libc::sigaction(signal, &action, std::ptr::null_mut()) != 0 {
                return Err(format!(
                    "cannot install the handler of signal {signal}: {}",
                    std::io::Error::last_os_error()
                ));
            }
        }
    }
    Ok(())
}

/// Whether this process received SIGINT, SIGTERM or SIGUSR1 since [`install`].
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// Whether any rank of PETSc's communicator (the MPI world, or the group of ranks that solves
/// with this one) received SIGINT, SIGTERM or SIGUSR1 since [`install`] (collective: every rank
/// calls it at the same point; without MPI, this process's flag).
pub fn requested_on_any_rank() -> bool {
    use mpi::collective::SystemOperation;
    use mpi::traits::CommunicatorCollectives;
    if !mpi::environment::is_initialized() || mpi::environment::is_finalized() {
        return requested();
    }
    let mut any = 0i32;
    crate::petsc::communicator().all_reduce_into(
        &(requested() as i32),
        &mut any,
        SystemOperation::max(),
    );
    any != 0
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_signal_sets_the_flag() {
        super::install().unwrap();
        assert!(!super::requested());
        unsafe { libc::raise(libc::SIGTERM) };
        assert!(super::requested());
        super::REQUESTED.store(false, std::sync::atomic::Ordering::SeqCst);
    }
}
