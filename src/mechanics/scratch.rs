//! The work arrays of one solid element evaluation ([`SolidScratch`]), reused between elements
//! (one per thread; a thread-local one for the plain methods of [`super::SolidKernel`]).

use std::cell::RefCell;

use nalgebra::DMatrix;

/// Work arrays of one element evaluation (reused between elements; grows to the largest element).
#[derive(Debug, Clone, Default)]
pub struct SolidScratch {
    /// `F` per point (3×3 row-major, in-plane block used in 2D).
    pub(super) deformation_gradients: Vec<[f64; 9]>,
    /// `J = det F` per point.
    pub(super) jacobians: Vec<f64>,
    /// `g_a = F⁻ᵀ ∇R_a` per point and basis function (`[q][a][k]`, stride 3).
    pub(super) spatial_gradients: Vec<[f64; 3]>,
    /// `j̄_{ak}`.
    pub(super) mean_log_jacobian_derivative: Vec<f64>,
    /// `c_{ak}` at the current point.
    pub(super) c: Vec<f64>,
    /// `u_{ak} + ψ/2 c_{ak}` at the current point.
    pub(super) left: Vec<f64>,
    /// `v_{bl} + ψ/2 c_{bl}` at the current point.
    pub(super) right: Vec<f64>,
    /// `θ (P:F)/d` per point.
    pub(super) rho: Vec<f64>,
    /// `∂_J R_a A_kJlL` at the current point (`[a][k][l][L]`, stride 27).
    pub(super) contracted_tangent: Vec<[f64; 27]>,
    /// New history discarded by [`SolidKernel::energy`].
    pub(super) history_sink: Vec<f64>,
    /// Blocked tangent: for each `l`, `X_l[(a,k), (q,L)] = w θ² ∂_J R_a A_kJlL` over all points.
    pub(super) contracted_blocks: Vec<DMatrix<f64>>,
    /// `G[(q,L), b] = ∂_L R_b` over all points.
    pub(super) stacked_gradients: DMatrix<f64>,
    /// F-bar point terms per point (columns): `left`, `c`, `right` as above.
    pub(super) left_columns: DMatrix<f64>,
    pub(super) c_columns: DMatrix<f64>,
    pub(super) right_columns: DMatrix<f64>,
    /// `g_q[a][k]` per point (columns), and its columns scaled by a per-point factor.
    pub(super) spatial_columns: DMatrix<f64>,
    pub(super) scaled_columns: DMatrix<f64>,
    /// Products of the blocked assembly.
    pub(super) product: DMatrix<f64>,
    pub(super) swapped_product: DMatrix<f64>,
    pub(super) block_product: DMatrix<f64>,
}

/// `m` with the shape `rows × cols` (reallocated only when the shape changes; every point of an
/// element overwrites its columns, and the products overwrite their targets).
fn reshape(m: &mut DMatrix<f64>, rows: usize, cols: usize) {
    if m.shape() != (rows, cols) {
        *m = DMatrix::zeros(rows, cols);
    }
}

impl SolidScratch {
    /// Empty scratch; it grows on first use.
    pub fn new() -> Self {
        Self::default()
    }

    pub(super) fn prepare(&mut self, n_points: usize, n_basis: usize, n_dof: usize, hist: usize) {
        self.deformation_gradients.resize(n_points, [0.0; 9]);
        self.jacobians.resize(n_points, 0.0);
        self.spatial_gradients.resize(n_points * n_basis, [0.0; 3]);
        self.mean_log_jacobian_derivative.resize(n_dof, 0.0);
        self.c.resize(n_dof, 0.0);
        self.left.resize(n_dof, 0.0);
        self.right.resize(n_dof, 0.0);
        self.rho.resize(n_points, 0.0);
        self.contracted_tangent.resize(n_basis, [0.0; 27]);
        self.history_sink.resize(hist, 0.0);
    }

    /// Shapes the blocked-tangent arrays for `D` components.
    pub(super) fn prepare_tangent(
        &mut self,
        d: usize,
        n_points: usize,
        n_basis: usize,
        n_dof: usize,
    ) {
        self.contracted_blocks.resize(d, DMatrix::zeros(0, 0));
        for x in &mut self.contracted_blocks {
            reshape(x, n_dof, n_points * d);
        }
        reshape(&mut self.stacked_gradients, n_points * d, n_basis);
        for m in [
            &mut self.left_columns,
            &mut self.c_columns,
            &mut self.right_columns,
            &mut self.spatial_columns,
            &mut self.scaled_columns,
        ] {
            reshape(m, n_dof, n_points);
        }
        reshape(&mut self.product, n_dof, n_dof);
        reshape(&mut self.swapped_product, n_dof, n_dof);
        reshape(&mut self.block_product, n_dof, n_basis);
    }
}

thread_local! {
    static SCRATCH: RefCell<SolidScratch> = RefCell::new(SolidScratch::new());
}

/// Runs `f` with the thread-local scratch (a fresh one if it is already borrowed).
pub(super) fn with_thread_scratch<R>(f: impl FnOnce(&mut SolidScratch) -> R) -> R {
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut s) => f(&mut s),
        Err(_) => f(&mut SolidScratch::new()),
    })
}
