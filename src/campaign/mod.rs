//! Campaigns: what the commands of `rubberfric` do with scenes, from one run to sweeps, friction
//! tables and the multiscale recursion.
//!
//! | file | job |
//! |---|---|
//! | [`run`] | `rubberfric run`: one scene with checkpoints, signals, target error and error estimate |
//! | [`companions`] | the companion runs of `--target-error`, `--refine-mesh` and `--error-estimate` |
//! | [`resume`] | the scene a checkpoint stores, and the check that a resume continues it |
//! | [`sweep`] | a scene over a grid of pressures, velocities and temperatures |
//! | [`shards`] | `sweep --merge`: the shards of a sweep joined into one sweep folder |
//! | [`table`] | a sweep's friction table μ(p, v) in the CSV, MOOSE and Abaqus layouts |
//! | [`multiscale`] | the recursion over a rough surface's scales: each scale's table is the next one's interface law |
//! | [`commands`] | the other commands (`validate`, `scene`, `theory`, `table`, `prony-fit`, `bratu`) |
//! | [`groups`] | groups of MPI ranks, PETSc on each, and a work queue of independent problems over them |
//! | [`schedule`] | `rubberfric schedule`: a campaign's wall time on N groups predicted from its measured per-point times |
//! | [`session`] | MPI and PETSc initialised once, the output folder locked, the memory check, provenance |
//!
//! This is the only layer that reads scenes as a whole: everything below takes the resolved
//! description ([`crate::rve::RveSpec`]).

pub mod commands;
pub mod companions;
pub mod groups;
pub mod multiscale;
pub mod resume;
pub mod run;
pub mod schedule;
pub mod session;
pub mod shards;
pub mod sweep;
pub mod table;
