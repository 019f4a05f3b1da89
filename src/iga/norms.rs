//! Error norms of discrete fields against exact solutions.
//!
//! For `u_h = Σ_A R_A u_A` and an exact `u` with gradient `∇u`:
//! `‖u − u_h‖_{L2}² = ∫ |u − u_h|²`, `|u − u_h|_{H1}² = ∫ |∇u − ∇u_h|²` (Frobenius), integrated with
//! a Gauss rule (default `p + 3` points per direction so that quadrature error stays below the
//! discretization error in convergence studies).

use super::element::{Domain, ElementEvaluator};
use super::patch::{Patch, PatchError};

/// Errors and the exact solution's norms (for relative errors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorNorms {
    /// `‖u − u_h‖_{L2}`.
    pub l2: f64,
    /// `|u − u_h|_{H1}` (seminorm).
    pub h1_seminorm: f64,
    /// `‖u‖_{L2}`.
    pub l2_exact: f64,
    /// `|u|_{H1}`.
    pub h1_exact: f64,
}

/// Field value and gradient `∂u_i/∂x_j` at a point.
pub type FieldAndGradient = ([f64; 3], [[f64; 3]; 3]);

/// Values and gradients of the discrete field with coefficients `coefficients[cp * components + c]`.
pub fn error_norms<F>(
    patch: &Patch,
    components: usize,
    coefficients: &[f64],
    exact: F,
    points_per_direction: Option<usize>,
) -> Result<ErrorNorms, PatchError>
where
    F: Fn([f64; 3]) -> FieldAndGradient,
{
    if coefficients.len() != patch.n_control_points() * components {
        return Err(PatchError::SizeMismatch {
            expected: patch.n_control_points() * components,
            got: coefficients.len(),
        });
    }
    let p_max = patch.degrees().iter().copied().max().unwrap_or(1);
    let nq = points_per_direction.unwrap_or(p_max + 3);
    let mut ev = ElementEvaluator::new(patch, Domain::Volume, Some(nq))?;
    let dim = patch.dim();
    let (mut l2, mut h1, mut l2e, mut h1e) = (0.0, 0.0, 0.0, 0.0);
    for e in 0..ev.n_items() {
        let vals = ev.evaluate(e);
        for qp in vals.points() {
            let mut uh = [0.0; 3];
            let mut gh = [[0.0; 3]; 3];
            for (a, &cp) in vals.control_points.iter().enumerate() {
                for c in 0..components {
                    let u = coefficients[cp * components + c];
                    uh[c] += qp.basis[a] * u;
                    for j in 0..dim {
                        gh[c][j] += qp.gradients[a][j] * u;
                    }
                }
            }
            let (u, g) = exact(qp.position);
            for c in 0..components {
                l2 += qp.weight * (u[c] - uh[c]).powi(2);
                l2e += qp.weight * u[c] * u[c];
                for j in 0..dim {
                    h1 += qp.weight * (g[c][j] - gh[c][j]).powi(2);
                    h1e += qp.weight * g[c][j] * g[c][j];
                }
            }
        }
    }
    Ok(ErrorNorms {
        l2: l2.sqrt(),
        h1_seminorm: h1.sqrt(),
        l2_exact: l2e.sqrt(),
        h1_exact: h1e.sqrt(),
    })
}
