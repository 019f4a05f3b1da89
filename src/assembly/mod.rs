//! The insertion seam between element loops and global matrices and vectors.
//!
//! An element loop produces, per element, a local matrix `K_e` and vector `f_e` on local DOFs
//! ([`crate::iga::Space::element_dofs`]); the global objects only need two insertion calls
//! ([`MatrixInsert::add_matrix_block`], [`VectorInsert::add_vector`]) taking the local DOF list
//! (`Dof::Fixed` entries skipped), so the same loop fills a PETSc `Mat`/`Vec` (a thin adapter passes
//! `Free(g)` as `g` and `Fixed` as `−1`, which `MatSetValues` ignores) or the pure-Rust
//! [`csr::CsrMatrix`] used in tests.
//!
//! **Dirichlet conditions by lifting.** With `u = u_f + u_d` (`u_d` the known values on fixed DOFs),
//! the assembled system is only over free DOFs, `K_ff u_f = f_f − K_fd u_d`. [`add_element_system`]
//! applies the lifting element by element: `f_e,i −= Σ_{j fixed} K_e,ij u_d,j` for free `i`. The
//! matrix keeps its symmetry and definiteness and contains no identity rows; this works unchanged in
//! parallel, since each element's lifting only needs its own Dirichlet values. The full coefficient
//! vector is recovered with [`crate::iga::Space::expand`].

pub mod csr;
pub mod solver;

use crate::iga::{Dof, ElementEvaluator, ElementValues, QuadPoint, Space};
use std::fmt;
use std::ops::Range;

/// An insertion that could not be performed (e.g. an entry outside a fixed sparsity pattern).
#[derive(Debug, Clone, PartialEq)]
pub struct InsertError {
    /// Global row.
    pub row: usize,
    /// Global column (equal to `row` for vectors).
    pub column: usize,
    /// Why.
    pub reason: String,
}

impl fmt::Display for InsertError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cannot insert at ({}, {}): {}",
            self.row, self.column, self.reason
        )
    }
}
impl std::error::Error for InsertError {}

/// Adds dense blocks into a global matrix.
pub trait MatrixInsert {
    /// Adds the row-major `rows.len() × cols.len()` block `values`; `Fixed` rows/columns are skipped.
    fn add_matrix_block(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        values: &[f64],
    ) -> Result<(), InsertError>;
}

/// Adds local vectors into a global vector.
pub trait VectorInsert {
    /// Adds `values[i]` at `rows[i]`; `Fixed` rows are skipped.
    fn add_vector(&mut self, rows: &[Dof], values: &[f64]) -> Result<(), InsertError>;
}

impl VectorInsert for [f64] {
    fn add_vector(&mut self, rows: &[Dof], values: &[f64]) -> Result<(), InsertError> {
        for (r, v) in rows.iter().zip(values) {
            if let Dof::Free(g) = r {
                let n = self.len();
                let slot = self.get_mut(*g).ok_or_else(|| InsertError {
                    row: *g,
                    column: *g,
                    reason: format!("vector of length {n}"),
                })?;
                *slot += v;
            }
        }
        Ok(())
    }
}

impl VectorInsert for Vec<f64> {
    fn add_vector(&mut self, rows: &[Dof], values: &[f64]) -> Result<(), InsertError> {
        self.as_mut_slice().add_vector(rows, values)
    }
}

/// An insertion target that discards everything (for vector-only or matrix-only assembly).
#[derive(Debug, Clone, Copy, Default)]
pub struct Discard;

impl MatrixInsert for Discard {
    fn add_matrix_block(&mut self, _: &[Dof], _: &[Dof], _: &[f64]) -> Result<(), InsertError> {
        Ok(())
    }
}
impl VectorInsert for Discard {
    fn add_vector(&mut self, _: &[Dof], _: &[f64]) -> Result<(), InsertError> {
        Ok(())
    }
}

/// Adds one element system with Dirichlet lifting (see the module documentation).
/// `dirichlet_local[i]` is the prescribed value of local DOF `i` (read only where `dofs[i]` is fixed);
/// `fe` is modified in place by the lifting.
pub fn add_element_system<M: MatrixInsert + ?Sized, V: VectorInsert + ?Sized>(
    matrix: &mut M,
    rhs: &mut V,
    dofs: &[Dof],
    dirichlet_local: Option<&[f64]>,
    ke: &[f64],
    fe: &mut [f64],
) -> Result<(), InsertError> {
    let n = dofs.len();
    if let Some(ud) = dirichlet_local {
        for (j, d) in dofs.iter().enumerate() {
            if *d == Dof::Fixed && ud[j] != 0.0 {
                for i in 0..n {
                    fe[i] -= ke[i * n + j] * ud[j];
                }
            }
        }
    }
    matrix.add_matrix_block(dofs, dofs, ke)?;
    rhs.add_vector(dofs, fe)
}

/// Runs the element loop over `items` of `evaluator`, calling `kernel(qp, ke, fe)` at every quadrature
/// point (local matrices zeroed per element, ordered `a · components + c`), and inserts each element
/// system with Dirichlet lifting from `dirichlet` (indexed `cp · components + c`, as
/// [`Space::expand`]; `None` = homogeneous). Pass [`Discard`] for an unwanted target.
pub fn assemble<M, V, K>(
    evaluator: &mut ElementEvaluator<'_>,
    space: &Space,
    items: Range<usize>,
    dirichlet: Option<&[f64]>,
    matrix: &mut M,
    rhs: &mut V,
    mut kernel: K,
) -> Result<(), InsertError>
where
    M: MatrixInsert + ?Sized,
    V: VectorInsert + ?Sized,
    K: FnMut(&QuadPoint<'_>, &mut [f64], &mut [f64]),
{
    assemble_elements(
        evaluator,
        space,
        items,
        dirichlet,
        matrix,
        rhs,
        |values, ke, fe| {
            for qp in values.points() {
                kernel(&qp, ke, fe);
            }
        },
    )
}

/// As [`assemble`], with a kernel called once per element on all its quadrature data
/// (for kernels that reorder the quadrature sum, e.g.
/// [`crate::iga::LinearElasticity::add_element_stiffness`]).
pub fn assemble_elements<M, V, K>(
    evaluator: &mut ElementEvaluator<'_>,
    space: &Space,
    items: Range<usize>,
    dirichlet: Option<&[f64]>,
    matrix: &mut M,
    rhs: &mut V,
    mut kernel: K,
) -> Result<(), InsertError>
where
    M: MatrixInsert + ?Sized,
    V: VectorInsert + ?Sized,
    K: FnMut(&ElementValues, &mut [f64], &mut [f64]),
{
    let nc = space.components();
    let n = evaluator.n_basis_per_item() * nc;
    let mut ke = vec![0.0; n * n];
    let mut fe = vec![0.0; n];
    let mut dofs = Vec::with_capacity(n);
    let mut ud = vec![0.0; n];
    for item in items {
        ke.iter_mut().for_each(|v| *v = 0.0);
        fe.iter_mut().for_each(|v| *v = 0.0);
        let values = evaluator.evaluate(item);
        kernel(values, &mut ke, &mut fe);
        space.element_dofs(&values.control_points, &mut dofs);
        let local = dirichlet.map(|g| {
            for (a, &cp) in values.control_points.iter().enumerate() {
                for c in 0..nc {
                    ud[a * nc + c] = g[cp * nc + c];
                }
            }
            &ud[..]
        });
        add_element_system(matrix, rhs, &dofs, local, &ke, &mut fe)?;
    }
    Ok(())
}
