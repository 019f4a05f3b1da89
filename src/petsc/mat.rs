//! RAII PETSc AIJ matrices (always preallocated) and KSP linear solvers.

use std::ops::Range;

use super::error::{check, Result};
use super::vector::Vector;
use super::{cstring, sys, Comm, Int};

/// An owned PETSc `Mat` of type AIJ (MPIAIJ on several ranks, SeqAIJ on one), or a borrowed one
/// inside a SNES callback.
pub struct Matrix {
    raw: sys::Mat,
    owned: bool,
}

impl Matrix {
    /// A square AIJ matrix with `local_rows` rows on this rank and exact preallocation: `diag[i]`
    /// non-zeros of local row `i` in the diagonal block (columns owned by this rank), `offdiag[i]`
    /// in the off-diagonal block. Inserting outside the preallocated pattern is an error.
    pub fn aij(comm: Comm, local_rows: usize, diag: &[Int], offdiag: &[Int]) -> Result<Matrix> {
        if diag.len() != local_rows || offdiag.len() != local_rows {
            return Err(super::PetscError::new(
                -1,
                &format!(
                    "preallocation arrays have {} and {} rows, the matrix has {local_rows} local rows",
                    diag.len(),
                    offdiag.len()
                ),
            ));
        }
        let mut raw: sys::Mat = std::ptr::null_mut();
        let n = local_rows as Int;
        unsafe {
            check(sys::MatCreateAIJ(
                comm.raw(),
                n,
                n,
                -1,
                -1,
                0,
                diag.as_ptr(),
                0,
                offdiag.as_ptr(),
                &mut raw,
            ))?;
            check(sys::MatSetOption(
                raw,
                sys::MatOption_MAT_NEW_NONZERO_ALLOCATION_ERR,
                sys::PetscBool_PETSC_TRUE,
            ))?;
        }
        Ok(Matrix { raw, owned: true })
    }

    /// A square AIJ matrix whose non-zero pattern is exactly `pattern`: `pattern[i]` lists the
    /// global columns of local row `i` (rows `first_row..first_row + pattern.len()` of this rank).
    /// The pattern is inserted as explicit zeros and assembled, so later assemblies that touch only
    /// part of it (e.g. contact terms of inactive nodes) never change it, and coloring
    /// (`-snes_fd_color`) sees all of it.
    pub fn aij_with_pattern(comm: Comm, first_row: usize, pattern: &[Vec<Int>]) -> Result<Matrix> {
        let range = first_row as Int..(first_row + pattern.len()) as Int;
        let diag: Vec<Int> = pattern
            .iter()
            .map(|r| r.iter().filter(|c| range.contains(c)).count() as Int)
            .collect();
        let offdiag: Vec<Int> = pattern
            .iter()
            .zip(&diag)
            .map(|(r, d)| r.len() as Int - d)
            .collect();
        let mut m = Matrix::aij(comm, pattern.len(), &diag, &offdiag)?;
        for (i, cols) in pattern.iter().enumerate() {
            let zeros = vec![0.0; cols.len()];
            m.add_values(&[(first_row + i) as Int], cols, &zeros)?;
        }
        m.assemble()?;
        Ok(m)
    }

    /// A rectangular AIJ block of `local` (rows, columns) on this rank and `global` sizes, with
    /// node block sizes `block` (rows, columns) and exact preallocation per local row (`diag`:
    /// columns in this rank's column range, `offdiag`: the others). Inserting outside the
    /// preallocated pattern is an error.
    pub fn aij_block(
        comm: Comm,
        local: (usize, usize),
        global: (Int, Int),
        block: (usize, usize),
        diag: &[Int],
        offdiag: &[Int],
    ) -> Result<Matrix> {
        let mut raw: sys::Mat = std::ptr::null_mut();
        unsafe { check(sys::MatCreate(comm.raw(), &mut raw))? };
        let m = Matrix { raw, owned: true };
        let aij = cstring("aij")?;
        unsafe {
            check(sys::MatSetSizes(
                m.raw,
                local.0 as Int,
                local.1 as Int,
                global.0,
                global.1,
            ))?;
            check(sys::MatSetBlockSizes(m.raw, block.0 as Int, block.1 as Int))?;
            check(sys::MatSetType(m.raw, aij.as_ptr()))?;
            // Each call is ignored by the other matrix type.
            check(sys::MatSeqAIJSetPreallocation(m.raw, 0, diag.as_ptr()))?;
            check(sys::MatMPIAIJSetPreallocation(
                m.raw,
                0,
                diag.as_ptr(),
                0,
                offdiag.as_ptr(),
            ))?;
            check(sys::MatSetOption(
                m.raw,
                sys::MatOption_MAT_NEW_NONZERO_ALLOCATION_ERR,
                sys::PetscBool_PETSC_TRUE,
            ))?;
        }
        Ok(m)
    }

    /// Takes ownership of a matrix created by PETSc.
    pub(crate) fn from_raw(raw: sys::Mat) -> Matrix {
        Matrix { raw, owned: true }
    }

    pub(crate) fn borrowed(raw: sys::Mat) -> Matrix {
        Matrix { raw, owned: false }
    }

    pub(crate) fn raw(&self) -> sys::Mat {
        self.raw
    }

    /// Adds a dense block `values` (row-major, `rows.len() × cols.len()`) at global indices.
    /// Negative indices are ignored (PETSc convention), which is how fixed DOFs are skipped.
    pub fn add_values(&mut self, rows: &[Int], cols: &[Int], values: &[f64]) -> Result<()> {
        assert_eq!(rows.len() * cols.len(), values.len(), "block size mismatch");
        unsafe {
            check(sys::MatSetValues(
                self.raw,
                rows.len() as Int,
                rows.as_ptr(),
                cols.len() as Int,
                cols.as_ptr(),
                values.as_ptr(),
                sys::InsertMode_ADD_VALUES,
            ))
        }
    }

    /// Attaches the near-null space spanned by `modes` (see [`NullSpace::orthonormal`]) for
    /// algebraic multigrid (`MatSetNearNullSpace`; GAMG builds its coarse spaces from it). Returns
    /// the number of modes kept.
    pub fn set_near_null_space(&mut self, comm: Comm, modes: Vec<Vector>) -> Result<usize> {
        let nsp = NullSpace::orthonormal(comm, modes)?;
        // The matrix holds its own reference.
        unsafe { check(sys::MatSetNearNullSpace(self.raw, nsp.raw))? };
        Ok(nsp.len)
    }

    /// Declares the coordinate (COO) insertion sequence `(rows[k], cols[k])` (negative indices are
    /// ignored; repeated positions are summed): the matrix's pattern becomes these positions, and
    /// [`Matrix::set_values_coo`] then fills values in the same sequence.
    pub fn set_preallocation_coo(&mut self, rows: &[Int], cols: &[Int]) -> Result<()> {
        assert_eq!(
            rows.len(),
            cols.len(),
            "COO rows and columns differ in length"
        );
        // MatSetPreallocationCOO takes non-const index arrays (it may reorder them).
        let (mut r, mut c) = (rows.to_vec(), cols.to_vec());
        unsafe {
            check(sys::MatSetPreallocationCOO(
                self.raw,
                r.len() as sys::PetscCount,
                r.as_mut_ptr(),
                c.as_mut_ptr(),
            ))
        }
    }

    /// Sets the matrix to the sums of `values` in the declared COO sequence (assembled on return).
    pub fn set_values_coo(&mut self, values: &[f64]) -> Result<()> {
        unsafe {
            check(sys::MatSetValuesCOO(
                self.raw,
                values.as_ptr(),
                sys::InsertMode_INSERT_VALUES,
            ))
        }
    }

    /// Zeroes all entries, keeping the non-zero pattern.
    pub fn zero_entries(&mut self) -> Result<()> {
        unsafe { check(sys::MatZeroEntries(self.raw)) }
    }

    /// Final assembly (communicates off-rank entries).
    pub fn assemble(&mut self) -> Result<()> {
        unsafe {
            check(sys::MatAssemblyBegin(
                self.raw,
                sys::MatAssemblyType_MAT_FINAL_ASSEMBLY,
            ))?;
            check(sys::MatAssemblyEnd(
                self.raw,
                sys::MatAssemblyType_MAT_FINAL_ASSEMBLY,
            ))
        }
    }

    /// `y = A x`.
    pub fn mult(&self, x: &Vector, y: &mut Vector) -> Result<()> {
        unsafe { check(sys::MatMult(self.raw, x.raw(), y.raw())) }
    }

    /// Global row range owned by this rank.
    pub fn ownership_range(&self) -> Result<Range<usize>> {
        let (mut lo, mut hi): (Int, Int) = (0, 0);
        unsafe { check(sys::MatGetOwnershipRange(self.raw, &mut lo, &mut hi))? };
        Ok(lo as usize..hi as usize)
    }

    /// Number of stored non-zeros over all ranks.
    pub fn nonzeros(&self) -> Result<usize> {
        let mut info = std::mem::MaybeUninit::<sys::MatInfo>::zeroed();
        unsafe {
            check(sys::MatGetInfo(
                self.raw,
                sys::MatInfoType_MAT_GLOBAL_SUM,
                info.as_mut_ptr(),
            ))?;
            Ok(info.assume_init().nz_used as usize)
        }
    }

    /// Locally owned row `row` as `(column, value)` pairs.
    pub fn row(&self, row: usize) -> Result<Vec<(usize, f64)>> {
        let mut ncols: Int = 0;
        let mut cols: *const Int = std::ptr::null();
        let mut vals: *const f64 = std::ptr::null();
        unsafe {
            check(sys::MatGetRow(
                self.raw, row as Int, &mut ncols, &mut cols, &mut vals,
            ))?;
            let out = (0..ncols as usize)
                .map(|k| (*cols.add(k) as usize, *vals.add(k)))
                .collect();
            check(sys::MatRestoreRow(
                self.raw, row as Int, &mut ncols, &mut cols, &mut vals,
            ))?;
            Ok(out)
        }
    }
}

impl Drop for Matrix {
    fn drop(&mut self) {
        if self.owned && !self.raw.is_null() {
            unsafe {
                sys::MatDestroy(&mut self.raw);
            }
        }
    }
}

/// An owned `MatNullSpace` (a set of orthonormal vectors, not containing the constant).
pub struct NullSpace {
    pub(crate) raw: sys::MatNullSpace,
    /// Number of vectors.
    pub len: usize,
}

impl NullSpace {
    /// The space spanned by `modes`, orthonormalized by modified Gram–Schmidt; linearly dependent
    /// modes (norm below 1e-10 after the projection) are dropped.
    pub fn orthonormal(comm: Comm, mut modes: Vec<Vector>) -> Result<NullSpace> {
        let mut kept: Vec<Vector> = Vec::new();
        for mut v in modes.drain(..) {
            for q in &kept {
                let d = v.dot(q)?;
                v.axpy(-d, q)?;
            }
            let n = v.norm2()?;
            if n > 1e-10 {
                v.scale(1.0 / n)?;
                kept.push(v);
            }
        }
        let raws: Vec<sys::Vec> = kept.iter().map(|v| v.raw()).collect();
        let mut raw: sys::MatNullSpace = std::ptr::null_mut();
        unsafe {
            check(sys::MatNullSpaceCreate(
                comm.raw(),
                sys::PetscBool_PETSC_FALSE,
                raws.len() as Int,
                raws.as_ptr(),
                &mut raw,
            ))?;
        }
        Ok(NullSpace {
            raw,
            len: kept.len(),
        })
    }
}

impl Drop for NullSpace {
    fn drop(&mut self) {
        unsafe {
            sys::MatNullSpaceDestroy(&mut self.raw);
        }
    }
}

/// An owned PETSc linear solver; type and preconditioner come from the options database.
pub struct Ksp {
    raw: sys::KSP,
}

impl Ksp {
    /// A KSP on `comm`, configured by options (optionally under `prefix`, e.g. `"elastic_"`).
    pub fn new(comm: Comm, prefix: Option<&str>) -> Result<Ksp> {
        let mut raw: sys::KSP = std::ptr::null_mut();
        unsafe {
            check(sys::KSPCreate(comm.raw(), &mut raw))?;
        }
        let ksp = Ksp { raw };
        if let Some(p) = prefix {
            let p = cstring(p)?;
            unsafe { check(sys::KSPSetOptionsPrefix(ksp.raw, p.as_ptr()))? };
        }
        Ok(ksp)
    }

    /// Sets the operator (also used to build the preconditioner) and reads the options.
    pub fn set_operator(&mut self, a: &Matrix) -> Result<()> {
        unsafe {
            check(sys::KSPSetOperators(self.raw, a.raw(), a.raw()))?;
            check(sys::KSPSetFromOptions(self.raw))
        }
    }

    /// Solves `A x = b`; returns the number of iterations, or an error if KSP diverged.
    pub fn solve(&mut self, b: &Vector, x: &mut Vector) -> Result<usize> {
        let mut its: Int = 0;
        let mut reason: sys::KSPConvergedReason = 0;
        unsafe {
            check(sys::KSPSolve(self.raw, b.raw(), x.raw()))?;
            check(sys::KSPGetIterationNumber(self.raw, &mut its))?;
            check(sys::KSPGetConvergedReason(self.raw, &mut reason))?;
        }
        if reason < 0 {
            return Err(super::PetscError::new(
                -1,
                &format!("KSP diverged (KSPConvergedReason {reason}) after {its} iterations"),
            ));
        }
        Ok(its as usize)
    }
}

impl Drop for Ksp {
    fn drop(&mut self) {
        unsafe {
            sys::KSPDestroy(&mut self.raw);
        }
    }
}
