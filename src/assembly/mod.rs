//! Global assembly: the one element loop, and the insertion seam between it and global matrices
//! and vectors.
//!
//! [`assemble_with`] is the element loop of the program: the RVE's volume integrator, the dense
//! verification Newton ([`crate::mechanics::DenseProblem`]), the IGA verification problems and the
//! benches all run through it. The contact face has its own integrator
//! ([`crate::contact::ContactFace`]), which inserts through the same traits. Its element
//! iteration, [`for_each_element`], also serves the loops over elements that assemble nothing
//! (element means of a state, sparsity patterns).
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
pub mod dense;
pub mod newton;
pub mod scaled;
pub mod sinks;
pub mod solver;
pub mod system;

pub use sinks::{OwnedRows, ReactionSink, VectorEntries};
pub use system::{
    EvalError, Field, LineSearch, NewtonSolver, NonlinearSystem, SolveReport, StallRule,
};

use crate::iga::{Dof, ElementEvaluator, ElementValues, QuadPoint, Space};
use std::fmt;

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

/// The element loop. For each element of `items` (with its position `k` in the range) it zeroes
/// the local vector `f_e` (and the local matrix `K_e` when `matrix` is given), calls
/// `kernel(k, values, K_e, f_e)` (local DOFs ordered `a · components + c`), and inserts the element
/// system with Dirichlet lifting from `dirichlet` (indexed `cp · components + c`, as
/// [`Space::expand`]; `None` = homogeneous). Without `matrix` the kernel gets no `K_e` (residual
/// only); without `rhs` the vector is discarded.
#[allow(clippy::too_many_arguments)]
pub fn assemble_with<E, K>(
    evaluator: &mut ElementEvaluator<'_>,
    space: &Space,
    items: impl IntoIterator<Item = usize>,
    dirichlet: Option<&[f64]>,
    matrix: Option<&mut dyn MatrixInsert>,
    rhs: Option<&mut dyn VectorInsert>,
    kernel: K,
) -> Result<(), E>
where
    E: From<InsertError>,
    K: FnMut(usize, &ElementValues, Option<&mut [f64]>, &mut [f64]) -> Result<(), E>,
{
    assemble_with_extra(
        evaluator,
        space,
        items,
        dirichlet,
        matrix,
        rhs,
        0,
        |_, _| {},
        kernel,
    )
}

/// [`assemble_with`] for elements with `n_extra` unknowns beyond the space's (a mixed pressure):
/// `extra_dofs(values, dofs)` appends their global DOFs (free) after the space's local DOFs, and
/// the local system has `n_basis · components + n_extra` rows, the extra ones last.
#[allow(clippy::too_many_arguments)]
pub fn assemble_with_extra<E, K, X>(
    evaluator: &mut ElementEvaluator<'_>,
    space: &Space,
    items: impl IntoIterator<Item = usize>,
    dirichlet: Option<&[f64]>,
    mut matrix: Option<&mut dyn MatrixInsert>,
    mut rhs: Option<&mut dyn VectorInsert>,
    n_extra: usize,
    mut extra_dofs: X,
    mut kernel: K,
) -> Result<(), E>
where
    E: From<InsertError>,
    K: FnMut(usize, &ElementValues, Option<&mut [f64]>, &mut [f64]) -> Result<(), E>,
    X: FnMut(&ElementValues, &mut Vec<Dof>),
{
    let nc = space.components();
    let n = evaluator.n_basis_per_item() * nc + n_extra;
    let mut ke = vec![0.0; if matrix.is_some() { n * n } else { 0 }];
    let mut fe = vec![0.0; n];
    let mut dofs = Vec::with_capacity(n);
    let mut ud = vec![0.0; n];
    for_each_element(evaluator, items, |k, values| {
        ke.iter_mut().for_each(|v| *v = 0.0);
        fe.iter_mut().for_each(|v| *v = 0.0);
        kernel(k, values, matrix.is_some().then_some(&mut ke[..]), &mut fe)?;
        space.element_dofs(&values.control_points, &mut dofs);
        extra_dofs(values, &mut dofs);
        let local = dirichlet.map(|g| {
            for (a, &cp) in values.control_points.iter().enumerate() {
                for c in 0..nc {
                    ud[a * nc + c] = g[cp * nc + c];
                }
            }
            &ud[..]
        });
        match (matrix.as_deref_mut(), rhs.as_deref_mut()) {
            (Some(m), Some(r)) => add_element_system(m, r, &dofs, local, &ke, &mut fe)?,
            (Some(m), None) => add_element_system(m, &mut Discard, &dofs, local, &ke, &mut fe)?,
            (None, Some(r)) => r.add_vector(&dofs, &fe)?,
            (None, None) => {}
        }
        Ok(())
    })
}

/// The element iteration under every element loop: for each element of `items` (with its
/// position `k` in the range) its values, the basis and geometry at its quadrature points
/// ([`ElementEvaluator::evaluate`]), handed to `visit(k, values)`; stops at the first error.
/// [`assemble_with`] assembles through it; post-processing (element means, patterns, the DOFs an
/// element reads) iterates through it without assembling.
pub fn for_each_element<E, F>(
    evaluator: &mut ElementEvaluator<'_>,
    items: impl IntoIterator<Item = usize>,
    mut visit: F,
) -> Result<(), E>
where
    F: FnMut(usize, &ElementValues) -> Result<(), E>,
{
    for (k, item) in items.into_iter().enumerate() {
        visit(k, evaluator.evaluate(item))?;
    }
    Ok(())
}

/// [`assemble_with`] with a kernel called at every quadrature point, `kernel(qp, K_e, f_e)`.
/// Pass [`Discard`] for an unwanted target.
pub fn assemble<M, V, K>(
    evaluator: &mut ElementEvaluator<'_>,
    space: &Space,
    items: impl IntoIterator<Item = usize>,
    dirichlet: Option<&[f64]>,
    matrix: &mut M,
    rhs: &mut V,
    mut kernel: K,
) -> Result<(), InsertError>
where
    M: MatrixInsert,
    V: VectorInsert,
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

/// [`assemble_with`] with a kernel called once per element on all its quadrature data,
/// `kernel(values, K_e, f_e)` (for kernels that reorder the quadrature sum, e.g.
/// [`crate::iga::LinearElasticity::add_element_stiffness`]). Pass [`Discard`] for an unwanted
/// target.
pub fn assemble_elements<M, V, K>(
    evaluator: &mut ElementEvaluator<'_>,
    space: &Space,
    items: impl IntoIterator<Item = usize>,
    dirichlet: Option<&[f64]>,
    matrix: &mut M,
    rhs: &mut V,
    mut kernel: K,
) -> Result<(), InsertError>
where
    M: MatrixInsert,
    V: VectorInsert,
    K: FnMut(&ElementValues, &mut [f64], &mut [f64]),
{
    assemble_with(
        evaluator,
        space,
        items,
        dirichlet,
        Some(matrix),
        Some(rhs),
        |_, values, ke, fe| {
            kernel(values, ke.expect("matrix requested"), fe);
            Ok::<(), InsertError>(())
        },
    )
}
