//! Block preconditioning by fields: the named fields of a [`crate::assembly::NonlinearSystem`]
//! as PETSc index sets for `PCFIELDSPLIT`.
//!
//! Each field becomes an `IS` of its owned global indices (with its block size, so that the
//! extracted diagonal block keeps the node structure algebraic multigrid aggregates), handed to
//! the preconditioner with `PCFieldSplitSetIS` under the field's name; PETSc then reads the
//! options `-fieldsplit_<name>_ksp_type`, `-fieldsplit_<name>_pc_type`, ... for that block. A
//! field that carries the near-null space gets the system's modes restricted to its indices,
//! composed on its `IS` as `"nearnullspace"`, which `PCFIELDSPLIT` attaches to the extracted block.
//! The calls are ignored by PETSc when the preconditioner is not a field split.

use super::error::{check, Result};
use super::mat::NullSpace;
use super::{cstring, sys, Comm, Int, PetscError, Vector};
use crate::assembly::Field;

/// An owned PETSc index set.
pub(crate) struct IndexSet {
    raw: sys::IS,
}

impl IndexSet {
    /// The global `indices` owned by this rank, in runs of `block_size` consecutive indices.
    pub(crate) fn general(comm: Comm, indices: &[Int], block_size: usize) -> Result<IndexSet> {
        let mut raw: sys::IS = std::ptr::null_mut();
        unsafe {
            check(sys::ISCreateGeneral(
                comm.raw(),
                indices.len() as Int,
                indices.as_ptr(),
                sys::PetscCopyMode_PETSC_COPY_VALUES,
                &mut raw,
            ))?;
        }
        let is = IndexSet { raw };
        if block_size > 1 {
            unsafe { check(sys::ISSetBlockSize(is.raw, block_size as Int))? };
        }
        Ok(is)
    }
}

impl IndexSet {
    pub(crate) fn raw(&self) -> sys::IS {
        self.raw
    }
}

impl Drop for IndexSet {
    fn drop(&mut self) {
        unsafe {
            sys::ISDestroy(&mut self.raw);
        }
    }
}

/// Checks that `fields` are disjoint, ascending, owned (in `owned`) and cover `owned`, with
/// lengths divisible by their block sizes; the error names the first violation.
pub fn check_fields(
    fields: &[Field],
    owned: std::ops::Range<usize>,
) -> std::result::Result<(), String> {
    let mut seen = vec![false; owned.len()];
    for f in fields {
        if f.block_size == 0 || f.indices.len() % f.block_size != 0 {
            return Err(format!(
                "field {:?}: {} indices are not a multiple of its block size {}",
                f.name,
                f.indices.len(),
                f.block_size
            ));
        }
        for (k, &g) in f.indices.iter().enumerate() {
            if !owned.contains(&g) {
                return Err(format!(
                    "field {:?}: index {g} is not owned ({owned:?})",
                    f.name
                ));
            }
            if k > 0 && f.indices[k - 1] >= g {
                return Err(format!("field {:?}: indices not ascending at {g}", f.name));
            }
            if std::mem::replace(&mut seen[g - owned.start], true) {
                return Err(format!(
                    "field {:?}: index {g} belongs to two fields",
                    f.name
                ));
            }
        }
    }
    match seen.iter().position(|s| !s) {
        Some(i) if !fields.is_empty() => Err(format!(
            "owned index {} belongs to no field",
            owned.start + i
        )),
        _ => Ok(()),
    }
}

/// The name of the second split of the saddle-point field split ([`saddle_point_fields`]): the
/// unknowns whose Schur complement is preconditioned (`-fieldsplit_constraint_...`).
pub const CONSTRAINT_FIELD: &str = "constraint";

/// The two splits of a Schur-complement field split for a system with contact multipliers:
/// the field that carries the near-null space (the displacement, for algebraic multigrid with
/// its node blocks), and every other field merged into one, named [`CONSTRAINT_FIELD`] (the
/// multipliers and the plate DOF: the plate would break the displacement's node blocks, and with
/// Lagrange multipliers it is held by contact alone, so that the primal block with it would be
/// singular but for the regularizing spring). `None` unless exactly one field carries the
/// near-null space and another one exists.
pub fn saddle_point_fields(fields: &[Field]) -> Option<Vec<Field>> {
    let mut primal = fields.iter().filter(|f| f.near_null_space);
    let (Some(primal), None, true) = (primal.next(), primal.next(), fields.len() > 1) else {
        return None;
    };
    let mut indices: Vec<usize> = fields
        .iter()
        .filter(|f| !f.near_null_space)
        .flat_map(|f| f.indices.iter().copied())
        .collect();
    indices.sort_unstable();
    Some(vec![
        primal.clone(),
        Field {
            name: CONSTRAINT_FIELD,
            indices,
            block_size: 1,
            near_null_space: false,
        },
    ])
}

/// Hands `fields` to the preconditioner `pc` (see the module documentation), as the index sets
/// `sets` if given (those of a blocked Jacobian, which finds its blocks by them), else as new
/// ones. `modes` are the owned entries of the system's near-null space (rows `owned_start..`).
pub(crate) fn define_fields(
    pc: sys::PC,
    comm: Comm,
    fields: &[Field],
    sets: Option<&[IndexSet]>,
    modes: &[Vec<f64>],
    owned_start: usize,
) -> Result<()> {
    for (k, field) in fields.iter().enumerate() {
        let indices: Vec<Int> = field.indices.iter().map(|&g| g as Int).collect();
        let made;
        let is = match sets {
            Some(sets) => &sets[k],
            None => {
                made = IndexSet::general(comm, &indices, field.block_size)?;
                &made
            }
        };
        if field.near_null_space && !modes.is_empty() {
            let vectors = modes
                .iter()
                .map(|m| {
                    let mut v = Vector::mpi(comm, Some(indices.len()), None)?;
                    {
                        let mut w = v.write()?;
                        for (k, &g) in field.indices.iter().enumerate() {
                            w[k] = m[g - owned_start];
                        }
                    }
                    Ok(v)
                })
                .collect::<Result<Vec<Vector>>>()?;
            let nsp = NullSpace::orthonormal(comm, vectors)?;
            let key = cstring("nearnullspace")?;
            // The index set holds its own reference.
            unsafe {
                check(sys::PetscObjectCompose(
                    is.raw as sys::PetscObject,
                    key.as_ptr(),
                    nsp.raw as sys::PetscObject,
                ))?
            };
        }
        let name = cstring(field.name)
            .map_err(|_| PetscError::new(-1, "a field name contains a NUL byte"))?;
        unsafe { check(sys::PCFieldSplitSetIS(pc, name.as_ptr(), is.raw))? };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{check_fields, saddle_point_fields, CONSTRAINT_FIELD};
    use crate::assembly::Field;

    fn field(name: &'static str, indices: Vec<usize>, block_size: usize) -> Field {
        Field {
            name,
            indices,
            block_size,
            near_null_space: false,
        }
    }

    #[test]
    fn fields_must_partition_the_owned_rows() {
        let ok = [
            field("u", vec![10, 11, 12, 14, 15, 16], 3),
            field("p", vec![13], 1),
        ];
        assert_eq!(check_fields(&ok, 10..17), Ok(()));
        assert_eq!(check_fields(&[], 10..17), Ok(()));
        let gap = [field("u", vec![10, 11, 12], 3), field("p", vec![13], 1)];
        assert!(check_fields(&gap, 10..17)
            .unwrap_err()
            .contains("14 belongs to no field"));
        let twice = [field("u", vec![10, 11, 12], 3), field("p", vec![12], 1)];
        assert!(check_fields(&twice, 10..13)
            .unwrap_err()
            .contains("two fields"));
        let foreign = [field("p", vec![9], 1)];
        assert!(check_fields(&foreign, 10..13)
            .unwrap_err()
            .contains("not owned"));
        let ragged = [field("u", vec![10, 11], 3)];
        assert!(check_fields(&ragged, 10..12)
            .unwrap_err()
            .contains("block size"));
    }

    #[test]
    fn saddle_point_splits_keep_the_primal_field_and_merge_the_rest() {
        let mut u = field("displacement", vec![0, 1, 2, 4, 5, 6], 3);
        u.near_null_space = true;
        let fields = [
            u.clone(),
            field("plate", vec![3], 1),
            field("multiplier", vec![7, 8], 1),
        ];
        let split = saddle_point_fields(&fields).expect("two splits");
        assert_eq!(split.len(), 2);
        assert_eq!(split[0], u);
        assert_eq!(split[1].name, CONSTRAINT_FIELD);
        assert_eq!(split[1].indices, vec![3, 7, 8]);
        assert_eq!(split[1].block_size, 1);
        assert!(!split[1].near_null_space);
        assert_eq!(check_fields(&split, 0..9), Ok(()));
        // Without a field for multigrid, or with nothing beside it: no split.
        assert_eq!(saddle_point_fields(&fields[1..]), None);
        assert_eq!(saddle_point_fields(&fields[..1]), None);
    }
}
