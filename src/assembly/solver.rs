//! Jacobi-preconditioned conjugate gradients for symmetric positive definite systems (tests only;
//! production solves go through PETSc KSP).
//!
//! Hestenes–Stiefel CG with `M = diag(A)`: `r_0 = b − A x_0`, `z = M⁻¹ r`, `p = z`; per iteration
//! `α = (r·z)/(p·Ap)`, `x += α p`, `r −= α Ap`, `β = (r_new·z_new)/(r·z)`, `p = z + β p`; stops when
//! `‖r‖ ≤ rtol · ‖b‖`.

use super::csr::CsrMatrix;
use std::fmt;

/// Convergence information.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgInfo {
    /// Iterations performed.
    pub iterations: usize,
    /// Final residual norm `‖b − A x‖`.
    pub residual_norm: f64,
    /// `‖b‖`.
    pub rhs_norm: f64,
}

/// Failure of the solve, carrying the numbers.
#[derive(Debug, Clone, PartialEq)]
pub enum SolveError {
    /// Sizes of matrix and vectors do not match.
    Size(String),
    /// A non-positive diagonal entry or curvature: the matrix is not SPD.
    NotPositiveDefinite { iteration: usize, value: f64 },
    /// Tolerance not reached within the iteration limit.
    NotConverged(CgInfo),
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::Size(s) => write!(f, "CG: {s}"),
            SolveError::NotPositiveDefinite { iteration, value } => {
                write!(
                    f,
                    "CG: matrix not positive definite (value {value:e} at iteration {iteration})"
                )
            }
            SolveError::NotConverged(i) => write!(
                f,
                "CG: not converged after {} iterations (‖r‖ = {:e}, ‖b‖ = {:e})",
                i.iterations, i.residual_norm, i.rhs_norm
            ),
        }
    }
}
impl std::error::Error for SolveError {}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Solves `A x = b` to `‖r‖ ≤ rtol ‖b‖`, starting from the given `x`.
pub fn conjugate_gradient(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    rtol: f64,
    max_iterations: usize,
) -> Result<CgInfo, SolveError> {
    let n = a.n_rows();
    if a.n_columns() != n || b.len() != n || x.len() != n {
        return Err(SolveError::Size(format!(
            "matrix {}×{}, rhs {}, solution {}",
            n,
            a.n_columns(),
            b.len(),
            x.len()
        )));
    }
    let diag = a.diagonal();
    if let Some(&d) = diag.iter().find(|d| !(**d > 0.0)) {
        return Err(SolveError::NotPositiveDefinite {
            iteration: 0,
            value: d,
        });
    }
    let inv: Vec<f64> = diag.iter().map(|d| 1.0 / d).collect();
    let mut r = vec![0.0; n];
    a.matvec(x, &mut r);
    for i in 0..n {
        r[i] = b[i] - r[i];
    }
    let bnorm = dot(b, b).sqrt();
    let mut z: Vec<f64> = r.iter().zip(&inv).map(|(r, m)| r * m).collect();
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut ap = vec![0.0; n];
    let mut rnorm = dot(&r, &r).sqrt();
    for it in 0..max_iterations {
        if rnorm <= rtol * bnorm {
            return Ok(CgInfo {
                iterations: it,
                residual_norm: rnorm,
                rhs_norm: bnorm,
            });
        }
        a.matvec(&p, &mut ap);
        let pap = dot(&p, &ap);
        if !(pap > 0.0) {
            return Err(SolveError::NotPositiveDefinite {
                iteration: it,
                value: pap,
            });
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
            z[i] = r[i] * inv[i];
        }
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
        rnorm = dot(&r, &r).sqrt();
    }
    if rnorm <= rtol * bnorm {
        return Ok(CgInfo {
            iterations: max_iterations,
            residual_norm: rnorm,
            rhs_norm: bnorm,
        });
    }
    Err(SolveError::NotConverged(CgInfo {
        iterations: max_iterations,
        residual_norm: rnorm,
        rhs_norm: bnorm,
    }))
}
