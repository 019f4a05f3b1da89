//! The augmented-Lagrangian transformation of a contact saddle point, for its Schur field split.
//!
//! With Lagrange multipliers the Newton system is, by the two splits of
//! [`super::split::saddle_point_fields`] (the displacement `u`; the plate DOF and the multipliers
//! `λ`),
//!
//! ```text
//!   [ A₀₀  A₀₁ ] [Δu]   [b_u]        A₀₀ = K (no contact stiffness),  A₀₁ = −Gᵀ,
//!   [ A₁₀  A₁₁ ] [Δλ] = [b_λ],       A₁₀ = c G on active nodes, 0 on inactive ones,
//!                                    A₁₁ = m_A on inactive nodes, 0 on active ones.
//! ```
//!
//! Without contact stiffness the free bottom face leaves `A₀₀` much softer there than the
//! constrained operator, and one multigrid V-cycle of `A₀₀` is a poor solve exactly in the modes
//! the Schur complement `S = A₁₁ − A₁₀ A₀₀⁻¹ A₀₁` weights (docs/scaling.md: 36 → 144 Krylov
//! iterations per Newton iteration as the active set grows, against 2–16 with `A₀₀` factored).
//! The system is therefore multiplied from the left by the block-triangular
//!
//! ```text
//!   T = [ I  A₀₁ W ]      T A = [ A₀₀ + A₀₁ W A₁₀   A₀₁ + A₀₁ W A₁₁ ]
//!       [ 0    I   ],           [ A₁₀                A₁₁           ],
//! ```
//!
//! which changes no solution (`T` is invertible) and, for a diagonal `W` that vanishes where
//! `A₁₁` has a non-zero column (inactive nodes, the plate), leaves `A₀₁` as it is and adds to
//! `A₀₀` the term `Σ_A w_A A₀₁[:, A] A₁₀[A, :] = −c Σ_A w_A G_Aᵀ G_A`: a penalty stiffness on the
//! active nodes, which restores the bottom support that multigrid needs (the augmented Lagrangian
//! of Fortin & Glowinski 1983; Benzi & Olshanskii 2006 for block preconditioners). The weights
//! scale it to the stiffness of the rows it touches:
//!
//! ```text
//!   w_A = γ / M_AA,    M = A₁₀ diag(A₀₀)⁻¹ A₀₁   (M_AA = −c Σ_B G_AB² / K_BB),
//! ```
//!
//! so that the added diagonal at a DOF `B` is `γ G_AB² / Σ_B' (G_AB'² / K_B'B')`, of the order
//! of `γ K_BB`, positive whatever the sign conventions of `A₀₁` and `A₁₀`. The right-hand side
//! becomes `T b`: `b_u + A₀₁ (w ∘ b_λ)`, applied before every Krylov solve (`KSPSetPreSolve`).
//! `γ` is the option `-contact_augmentation` (default [`DEFAULT_GAMMA`]; 0 switches the
//! transformation off, and so does a matrix-free operator, `-snes_mf_operator`, which is not the
//! transformed matrix). The line search's slope is computed with the transformed matrix, so a
//! large `γ` can change the Newton path (never the converged state).

use std::os::raw::c_void;
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::error::{check, Result};
use super::mat::Matrix;
use super::split::IndexSet;
use super::{sys, Comm, Int, PetscError, Vector};

/// The default weight `γ` of the added penalty stiffness (docs/scaling.md measures 0.3–100).
pub const DEFAULT_GAMMA: f64 = 1.0;

/// The transformation `T` of one blocked (2 × 2 nest) Jacobian: its weights `w` (in the layout of
/// the constraint split) as last computed, and the index sets of the two splits.
pub(crate) struct Augmentation {
    gamma: f64,
    comm: Comm,
    nest: sys::Mat,
    weights: Vector,
    sets: Vec<IndexSet>,
}

/// Block `(i, j)` of a nest (borrowed), `None` if empty.
fn block(nest: sys::Mat, i: usize, j: usize) -> Result<Option<Matrix>> {
    let mut raw: sys::Mat = std::ptr::null_mut();
    unsafe { check(sys::MatNestGetSubMat(nest, i as Int, j as Int, &mut raw))? };
    Ok((!raw.is_null()).then(|| Matrix::borrowed(raw)))
}

/// The left (row-layout) vector of `m`.
fn row_vector(m: &Matrix) -> Result<Vector> {
    let mut left: sys::Vec = std::ptr::null_mut();
    unsafe { check(sys::MatCreateVecs(m.raw(), std::ptr::null_mut(), &mut left))? };
    Ok(Vector::from_raw(left))
}

/// `C = A B` (a new matrix).
fn product(a: &Matrix, b: &Matrix) -> Result<Matrix> {
    let mut c: sys::Mat = std::ptr::null_mut();
    unsafe {
        check(sys::MatMatMult(
            a.raw(),
            b.raw(),
            sys::MatReuse_MAT_INITIAL_MATRIX,
            sys::PETSC_DEFAULT as f64,
            &mut c,
        ))?
    };
    Ok(Matrix::from_raw(c))
}

/// A copy of `m` with its rows scaled by `v`.
fn rows_scaled(m: &Matrix, v: &Vector) -> Result<Matrix> {
    let mut c: sys::Mat = std::ptr::null_mut();
    unsafe {
        check(sys::MatDuplicate(
            m.raw(),
            sys::MatDuplicateOption_MAT_COPY_VALUES,
            &mut c,
        ))?;
        check(sys::MatDiagonalScale(c, v.raw(), std::ptr::null_mut()))?;
    }
    Ok(Matrix::from_raw(c))
}

fn diagonal(m: &Matrix) -> Result<Vector> {
    let d = row_vector(m)?;
    unsafe { check(sys::MatGetDiagonal(m.raw(), d.raw()))? };
    Ok(d)
}

/// The rows `rows` and columns `cols` of `m` (owned indices on each rank), a new matrix.
fn sub_matrix(m: &Matrix, rows: &IndexSet, cols: &IndexSet) -> Result<Matrix> {
    let mut c: sys::Mat = std::ptr::null_mut();
    unsafe {
        check(sys::MatCreateSubMatrix(
            m.raw(),
            rows.raw(),
            cols.raw(),
            sys::MatReuse_MAT_INITIAL_MATRIX,
            &mut c,
        ))?
    };
    Ok(Matrix::from_raw(c))
}

/// The weights `w_A = γ / M_AA` where the diagonal entry `A₁₁[A, A]` is zero and `M_AA ≠ 0`,
/// else 0.
pub fn weights(gamma: f64, m_diagonal: &[f64], a11_diagonal: &[f64]) -> Vec<f64> {
    m_diagonal
        .iter()
        .zip(a11_diagonal)
        .map(|(&m, &a)| {
            if a == 0.0 && m != 0.0 && m.is_finite() {
                gamma / m
            } else {
                0.0
            }
        })
        .collect()
}

impl Augmentation {
    /// The transformation of the 2 × 2 nest `nest` whose splits are `sets` (which the nest and
    /// the field split hold); `None` if `-contact_augmentation 0`. Registers the right-hand side
    /// transformation on `ksp`: the returned box must outlive the KSP's solves.
    pub(crate) fn new(
        comm: Comm,
        nest: &Matrix,
        sets: Vec<IndexSet>,
        ksp: sys::KSP,
    ) -> Result<Option<Box<Augmentation>>> {
        let gamma = super::real_option("-contact_augmentation")?.unwrap_or(DEFAULT_GAMMA);
        // A matrix-free operator is not the transformed matrix: no transformation then.
        let matrix_free = super::has_option("-snes_mf_operator")? || super::has_option("-snes_mf")?;
        if gamma == 0.0 || matrix_free {
            return Ok(None);
        }
        if !(gamma > 0.0 && gamma.is_finite()) || sets.len() != 2 {
            return Err(PetscError::new(
                -1,
                &format!("-contact_augmentation {gamma}: expected a positive weight (0: off)"),
            ));
        }
        let Some(a10) = block(nest.raw(), 1, 0)? else {
            return Ok(None);
        };
        let mut weights = row_vector(&a10)?;
        weights.set_all(0.0)?;
        let mut aug = Box::new(Augmentation {
            gamma,
            comm,
            nest: nest.raw(),
            weights,
            sets,
        });
        let ctx = (&mut *aug) as *mut Augmentation as *mut c_void;
        unsafe { check(sys::KSPSetPreSolve(ksp, Some(transform_rhs), ctx))? };
        Ok(Some(aug))
    }

    /// Replaces the assembled Jacobian `A` (the nest) by `T A`: new weights from its blocks, and
    /// `A₀₀ += A₀₁ W A₁₀`. Collective.
    pub(crate) fn transform_matrix(&mut self) -> Result<()> {
        let (Some(a00), Some(a01), Some(a10)) = (
            block(self.nest, 0, 0)?,
            block(self.nest, 0, 1)?,
            block(self.nest, 1, 0)?,
        ) else {
            return Ok(());
        };
        // M = A₁₀ diag(A₀₀)⁻¹ A₀₁ and its diagonal.
        let inverse = diagonal(&a00)?;
        unsafe { check(sys::VecReciprocal(inverse.raw()))? };
        let m = product(&a10, &rows_scaled(&a01, &inverse)?)?;
        let m_diagonal = diagonal(&m)?;
        drop(m);
        // W vanishes where A₁₁ has a diagonal entry; A₁₁ W = 0 is then checked exactly (a
        // constraint block with off-diagonal couplings gets no transformation).
        let a11 = block(self.nest, 1, 1)?;
        let a11_diagonal = match &a11 {
            Some(a11) => diagonal(a11)?,
            None => {
                let mut zero = row_vector(&a10)?;
                zero.set_all(0.0)?;
                zero
            }
        };
        let w = weights(self.gamma, &m_diagonal.read()?, &a11_diagonal.read()?);
        self.weights.write()?.copy_from_slice(&w);
        if let Some(a11) = &a11 {
            let image = self.weights.duplicate()?;
            let mut norm = 0.0;
            unsafe {
                check(sys::MatMult(a11.raw(), self.weights.raw(), image.raw()))?;
                check(sys::VecNorm(
                    image.raw(),
                    sys::NormType_NORM_INFINITY,
                    &mut norm,
                ))?;
            }
            if norm != 0.0 {
                self.weights.set_all(0.0)?;
                return Ok(());
            }
        }
        // A₀₀ += A₀₁ W A₁₀ over the weighted rows only (the others, the plate's among them,
        // would add explicit zeros outside A₀₀'s pattern); inside A₀₀'s pattern, which holds the
        // contact coupling pattern.
        let first = self.weights.ownership_range()?.start;
        let weighted: Vec<Int> = (0..w.len())
            .filter(|&k| w[k] != 0.0)
            .map(|k| (first + k) as Int)
            .collect();
        let rows = IndexSet::general(self.comm, &weighted, 1)?;
        let u = a00.ownership_range()?;
        let all: Vec<Int> = (u.start as Int..u.end as Int).collect();
        let displacement = IndexSet::general(self.comm, &all, 1)?;
        let a10_w = sub_matrix(&a10, &rows, &displacement)?;
        let a01_w = sub_matrix(&a01, &displacement, &rows)?;
        let mut w_rows = row_vector(&a10_w)?;
        {
            let mut values = w_rows.write()?;
            for (v, &k) in values.iter_mut().zip(w.iter().filter(|&&k| k != 0.0)) {
                *v = k;
            }
        }
        let added = product(&a01_w, &rows_scaled(&a10_w, &w_rows)?)?;
        unsafe {
            check(sys::MatAXPY(
                a00.raw(),
                1.0,
                added.raw(),
                sys::MatStructure_SUBSET_NONZERO_PATTERN,
            ))?
        };
        Ok(())
    }

    /// `b ← T b`: `b_u += A₀₁ (w ∘ b_λ)`. Collective.
    fn transform(&self, b: sys::Vec) -> Result<()> {
        let Some(a01) = block(self.nest, 0, 1)? else {
            return Ok(());
        };
        let scaled = self.weights.duplicate()?;
        let added = row_vector(&a01)?;
        unsafe {
            let mut b_c: sys::Vec = std::ptr::null_mut();
            check(sys::VecGetSubVector(b, self.sets[1].raw(), &mut b_c))?;
            let product = sys::VecPointwiseMult(scaled.raw(), self.weights.raw(), b_c);
            check(sys::VecRestoreSubVector(b, self.sets[1].raw(), &mut b_c))?;
            check(product)?;
            check(sys::MatMult(a01.raw(), scaled.raw(), added.raw()))?;
            let mut b_u: sys::Vec = std::ptr::null_mut();
            check(sys::VecGetSubVector(b, self.sets[0].raw(), &mut b_u))?;
            let sum = sys::VecAXPY(b_u, 1.0, added.raw());
            check(sys::VecRestoreSubVector(b, self.sets[0].raw(), &mut b_u))?;
            check(sum)?;
        }
        Ok(())
    }
}

/// `KSPSetPreSolve` callback: the right-hand side `T b` of the transformed system.
unsafe extern "C" fn transform_rhs(
    _ksp: sys::KSP,
    rhs: sys::Vec,
    _x: sys::Vec,
    ctx: *mut c_void,
) -> sys::PetscErrorCode {
    let aug = &*(ctx as *const Augmentation);
    match catch_unwind(AssertUnwindSafe(|| aug.transform(rhs))) {
        Ok(Ok(())) => 0,
        Ok(Err(e)) => {
            eprintln!("rubberfric: the augmented right-hand side failed: {e}");
            1
        }
        Err(_) => 1,
    }
}

#[cfg(test)]
mod tests {
    use super::weights;

    #[test]
    fn weights_vanish_where_the_constraint_block_has_a_diagonal_entry() {
        // Active node (A₁₁ column zero), inactive node, plate (A₁₁ ≠ 0), node without coupling.
        let w = weights(2.0, &[-4.0, 0.0, 3.0, 0.0], &[0.0, 1.0, 5.0, 0.0]);
        assert_eq!(w, vec![-0.5, 0.0, 0.0, 0.0]);
    }
}
