//! Insertion of the Jacobian straight into PETSc's AIJ arrays through precomputed positions.
//!
//! The non-zero structure of the Jacobian (one AIJ matrix, or the AIJ blocks of a nest) is fixed
//! at creation, so the position of every entry an evaluation inserts is known in advance. The
//! first evaluation (at the zero state) records an [`InsertionPlan`]: per inserted block, one
//! 4-byte slot per node sub-block (`bs × bs` entries, `bs` the node block size of the fields),
//! found by binary search in PETSc's own column arrays (`MatSeqAIJGetCSRAndMemType`, the
//! diagonal and off-diagonal parts of `MatMPIAIJGetSeqAIJ`). Every evaluation then adds its
//! element matrices into the value arrays (`MatSeqAIJGetArray`) at those positions, with no
//! search, no copy of the values and no coordinate map; rows owned by another rank go through
//! `MatSetValues` (PETSc's stash) and arrive at the final assembly. A block that does not match
//! its recorded place in the sequence is placed by binary search, so the plan decides the
//! speed, never the matrix: the entries are summed in insertion order, as `MatSetValues` sums
//! them.

use super::error::Result;
use super::mat::{AijParts, Matrix};
use super::nest::{locate_dof, sub_matrix, FieldLayout, NestInsert};
use crate::assembly::csr::{InsertionPlan, PlanRecorder, PlannedInsert, SplitValues, Targets};
use crate::assembly::{EvalError, MatrixInsert, NonlinearSystem};
use crate::iga::Dof;

/// The AIJ matrices behind `jac`: itself, or the blocks of a nest laid out by `nest`.
fn blocks(jac: &Matrix, nest: Option<&FieldLayout>) -> Result<Vec<Option<Matrix>>> {
    match nest {
        None => Ok(vec![Some(Matrix::borrowed(jac.raw()))]),
        Some(layout) => {
            let nf = layout.fields();
            (0..nf * nf)
                .map(|b| sub_matrix(jac, b / nf, b % nf))
                .collect()
        }
    }
}

fn single(d: &Dof) -> Option<(usize, usize)> {
    d.free().map(|g| (0, g))
}

/// Runs `f` with the insertion targets of `jac` and their AIJ parts.
fn with_targets<R>(
    jac: &Matrix,
    nest: Option<&FieldLayout>,
    f: impl FnOnce(&Targets<'_>, &[Option<AijParts<'_>>]) -> Result<R>,
) -> Result<R> {
    let blocks = blocks(jac, nest)?;
    let parts = blocks
        .iter()
        .map(|b| b.as_ref().map(AijParts::of).transpose())
        .collect::<Result<Vec<_>>>()?;
    let in_nest = |d: &Dof| match nest.map(|l| locate_dof(l, d)) {
        Some((f, i)) if i >= 0 => Some((f, i as usize)),
        _ => None,
    };
    let targets = Targets {
        fields: nest.map_or(1, |l| l.fields()),
        rows: parts
            .iter()
            .map(|p| p.as_ref().map(|p| p.split_rows()))
            .collect(),
        locate: if nest.is_some() { &in_nest } else { &single },
    };
    f(&targets, &parts)
}

/// Records the plan of `system`'s Jacobian at the zero state, grouping `block` consecutive
/// unknowns (a node). An evaluation that fails there leaves the plan empty (every block is then
/// placed by search). Local: no collective call.
pub fn record_plan(
    jac: &Matrix,
    nest: Option<&FieldLayout>,
    system: &mut dyn NonlinearSystem,
    block: usize,
) -> Result<InsertionPlan> {
    let zero = vec![0.0; system.read_indices().len()];
    with_targets(jac, nest, |targets, _| {
        let mut recorder = PlanRecorder::new(targets, block);
        Ok(match system.jacobian(&zero, &mut recorder) {
            Ok(()) => recorder.finish(),
            Err(_) => InsertionPlan::default(),
        })
    })
}

/// Fills `jac` with `system`'s Jacobian at `u` through `plan` and assembles it (collective, also
/// after a local error). Returns the local evaluation's result.
pub fn fill_jacobian(
    jac: &mut Matrix,
    nest: Option<&FieldLayout>,
    plan: &InsertionPlan,
    system: &mut dyn NonlinearSystem,
    u: &[f64],
) -> Result<std::result::Result<(), EvalError>> {
    jac.zero_entries()?;
    let local = with_targets(jac, nest, |targets, parts| {
        let mut guards = parts
            .iter()
            .map(|p| p.as_ref().map(|p| p.values()).transpose())
            .collect::<Result<Vec<_>>>()?;
        let values: Vec<SplitValues<'_>> = guards
            .iter_mut()
            .map(|g| match g {
                Some(g) => g.split(),
                None => SplitValues {
                    diag: &mut [],
                    off: &mut [],
                },
            })
            .collect();
        // Rows of other ranks: to PETSc's stash (they never touch this rank's arrays).
        let mut whole = Matrix::borrowed(jac.raw());
        let mut routed;
        let remote: &mut dyn MatrixInsert = match nest {
            None => &mut whole,
            Some(layout) => {
                routed = NestInsert::new(jac, layout)?;
                &mut routed
            }
        };
        let mut insert = PlannedInsert::new(plan, targets, values, remote);
        Ok(system.jacobian(u, &mut insert))
    });
    // Collective: every rank assembles, also after a local error.
    jac.assemble()?;
    local
}

/// A check of the direct insertion (`-jacobian_insertion_check`): every evaluation is repeated
/// into a copy of the Jacobian's structure by `MatSetValues`, and the two are compared entry by
/// entry, bit for bit; the first rank prints the count of differing entries and the largest
/// difference relative to the largest entry.
pub struct InsertionCheck {
    shadow: Matrix,
}

impl InsertionCheck {
    /// A check for `jac`.
    pub fn new(jac: &Matrix) -> Result<InsertionCheck> {
        Ok(InsertionCheck {
            shadow: jac.duplicate_structure()?,
        })
    }

    /// Fills the copy by `MatSetValues` at `u` and compares it with `jac` (collective).
    pub fn compare(
        &mut self,
        jac: &Matrix,
        nest: Option<&FieldLayout>,
        system: &mut dyn NonlinearSystem,
        u: &[f64],
    ) -> Result<()> {
        use mpi::collective::SystemOperation;
        use mpi::traits::{Communicator, CommunicatorCollectives};
        self.shadow.zero_entries()?;
        let _ = match nest {
            None => system.jacobian(u, &mut self.shadow),
            Some(layout) => {
                let mut blocks = NestInsert::new(&self.shadow, layout)?;
                system.jacobian(u, &mut blocks)
            }
        };
        self.shadow.assemble()?;
        let (a, b) = (blocks(jac, nest)?, blocks(&self.shadow, nest)?);
        // [entries, differing entries], [largest |entry|, largest difference]
        let (mut counts, mut sizes) = ([0u64; 2], [0f64; 2]);
        for (x, y) in a.iter().zip(&b) {
            let (Some(x), Some(y)) = (x, y) else { continue };
            let (px, py) = (AijParts::of(x)?, AijParts::of(y)?);
            let (mut vx, mut vy) = (px.values()?, py.values()?);
            let (sx, sy) = (vx.split(), vy.split());
            for (p, q) in sx
                .diag
                .iter()
                .chain(sx.off.iter())
                .zip(sy.diag.iter().chain(sy.off.iter()))
            {
                counts[0] += 1;
                counts[1] += (p.to_bits() != q.to_bits()) as u64;
                sizes[0] = sizes[0].max(q.abs());
                sizes[1] = sizes[1].max((p - q).abs());
            }
        }
        let world = crate::petsc::communicator();
        let (mut all_counts, mut all_sizes) = ([0u64; 2], [0f64; 2]);
        world.all_reduce_into(&counts[..], &mut all_counts[..], SystemOperation::sum());
        world.all_reduce_into(&sizes[..], &mut all_sizes[..], SystemOperation::max());
        if world.rank() == 0 {
            println!(
                "Jacobian insertion check: {} of {} entries differ from MatSetValues, largest difference {:.3e} of the largest entry",
                all_counts[1],
                all_counts[0],
                all_sizes[1] / all_sizes[0].max(f64::MIN_POSITIVE)
            );
        }
        Ok(())
    }
}
