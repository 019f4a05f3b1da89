//! A Schur-complement preconditioner assembled by the system: `PCFieldSplitSetSchurPre` with
//! `PC_FIELDSPLIT_SCHUR_PRE_USER`.
//!
//! In a two-split Schur factorization of a blocked (nest) Jacobian, the Schur complement
//! `S = A₁₁ − A₁₀ A₀₀⁻¹ A₀₁` of the second split is preconditioned by a matrix `Ŝ` of the
//! second split's layout, re-assembled at every Jacobian evaluation from
//! [`NonlinearSystem::schur_approximation`] (for the mixed u/p formulation: the pressure mass
//! matrix scaled by `−s² (1/K + 3/(4G))`). Rows the system leaves empty (the plate DOF, which the
//! split merges with the pressures) take the diagonal of the Jacobian's `A₁₁`. `Ŝ` has the
//! non-zero pattern of `A₁₁`, inside which the system's entries must lie. The diagnostic option
//! `-schur_approximation_scale c` multiplies the system's entries by `c` (default 1), to measure
//! how the iterations depend on the scaling of `Ŝ` (docs/scaling.md).

use super::error::{check, Result};
use super::mat::Matrix;
use super::nest::{locate_dof, sub_matrix, FieldLayout};
use super::{sys, Int, PetscError, Vector};
use crate::assembly::{EvalError, InsertError, MatrixInsert, NonlinearSystem};
use crate::iga::Dof;

/// Hands `matrix` to the field split `pc` as the matrix from which the Schur complement's
/// preconditioner is built (`PCFieldSplitSetSchurPre(pc, PC_FIELDSPLIT_SCHUR_PRE_USER, matrix)`;
/// the preconditioner keeps its own reference; ignored by PETSc unless `pc` is a field split).
pub(crate) fn set_schur_preconditioner_matrix(pc: sys::PC, matrix: &Matrix) -> Result<()> {
    unsafe {
        check(sys::PCFieldSplitSetSchurPre(
            pc,
            sys::PCFieldSplitSchurPreType_PC_FIELDSPLIT_SCHUR_PRE_USER,
            matrix.raw(),
        ))
    }
}

/// The assembled `Ŝ` of a 2 × 2 nest Jacobian (see the module documentation).
pub(crate) struct SchurApproximation {
    matrix: Matrix,
    /// The factor of `-schur_approximation_scale`.
    scale: f64,
}

impl SchurApproximation {
    /// `Ŝ` for the nest `jacobian` (zero, with the pattern of its block `A₁₁`), handed to `pc`.
    pub(crate) fn new(jacobian: &Matrix, pc: sys::PC) -> Result<SchurApproximation> {
        let a11 = sub_matrix(jacobian, 1, 1)?.ok_or_else(|| {
            PetscError::new(
                -1,
                "the Schur split's second field has no diagonal block to precondition",
            )
        })?;
        let mut raw: sys::Mat = std::ptr::null_mut();
        unsafe {
            check(sys::MatDuplicate(
                a11.raw(),
                sys::MatDuplicateOption_MAT_DO_NOT_COPY_VALUES,
                &mut raw,
            ))?
        };
        let matrix = Matrix::from_raw(raw);
        let scale = super::real_option("-schur_approximation_scale")?.unwrap_or(1.0);
        if !(scale.is_finite() && scale > 0.0) {
            return Err(PetscError::new(
                -1,
                &format!("-schur_approximation_scale {scale}: expected a positive factor"),
            ));
        }
        set_schur_preconditioner_matrix(pc, &matrix)?;
        Ok(SchurApproximation { matrix, scale })
    }

    /// Re-assembles `Ŝ` from `system` (the fields laid out by `layout`) and the diagonal of the
    /// nest `jacobian`'s `A₁₁`. Collective: runs on every rank, also after a local error, which
    /// it returns.
    pub(crate) fn update(
        &mut self,
        system: &mut dyn NonlinearSystem,
        layout: &FieldLayout,
        jacobian: &Matrix,
    ) -> Result<std::result::Result<(), EvalError>> {
        self.matrix.zero_entries()?;
        let local = system.schur_approximation(&mut SchurInsert {
            matrix: &mut self.matrix,
            layout,
        });
        self.matrix.assemble()?;
        if self.scale != 1.0 {
            unsafe { check(sys::MatScale(self.matrix.raw(), self.scale))? };
        }
        let a11 = sub_matrix(jacobian, 1, 1)?
            .ok_or_else(|| PetscError::new(-1, "the nest lost its block A₁₁"))?;
        let mut own = row_vector(&self.matrix)?;
        let fill = row_vector(&self.matrix)?;
        unsafe {
            check(sys::MatGetDiagonal(self.matrix.raw(), own.raw()))?;
            check(sys::MatGetDiagonal(a11.raw(), fill.raw()))?;
        }
        {
            let fill = fill.read()?;
            let mut own = own.write()?;
            for (o, &f) in own.iter_mut().zip(fill.iter()) {
                if *o == 0.0 {
                    *o = f;
                }
            }
        }
        unsafe {
            check(sys::MatDiagonalSet(
                self.matrix.raw(),
                own.raw(),
                sys::InsertMode_INSERT_VALUES,
            ))?
        };
        Ok(local)
    }
}

/// The row-layout vector of `m`.
fn row_vector(m: &Matrix) -> Result<Vector> {
    let mut left: sys::Vec = std::ptr::null_mut();
    unsafe { check(sys::MatCreateVecs(m.raw(), std::ptr::null_mut(), &mut left))? };
    Ok(Vector::from_raw(left))
}

/// The system's blocks into `Ŝ`: global indices to the second field's numbering.
struct SchurInsert<'a> {
    matrix: &'a mut Matrix,
    layout: &'a FieldLayout,
}

impl SchurInsert<'_> {
    fn locate(&self, d: &Dof) -> std::result::Result<Int, InsertError> {
        match locate_dof(self.layout, d) {
            (1, i) => Ok(i),
            (usize::MAX, _) => Ok(-1),
            (f, _) => Err(InsertError {
                row: d.free().unwrap_or(0),
                column: d.free().unwrap_or(0),
                reason: format!(
                    "the Schur-complement approximation touches field {f}, not the second split"
                ),
            }),
        }
    }
}

impl MatrixInsert for SchurInsert<'_> {
    fn add_matrix_block(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        values: &[f64],
    ) -> std::result::Result<(), InsertError> {
        let r = rows
            .iter()
            .map(|d| self.locate(d))
            .collect::<std::result::Result<Vec<Int>, _>>()?;
        let c = cols
            .iter()
            .map(|d| self.locate(d))
            .collect::<std::result::Result<Vec<Int>, _>>()?;
        self.matrix
            .add_values(&r, &c, values)
            .map_err(|e| InsertError {
                row: rows.iter().find_map(|d| d.free()).unwrap_or(0),
                column: cols.iter().find_map(|d| d.free()).unwrap_or(0),
                reason: e.to_string(),
            })
    }
}
