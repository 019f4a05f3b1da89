//! Small-strain isotropic linear elasticity and L2 projection as quadrature-point kernels.
//!
//! These are the verification vehicles of the discretization. With `ε(u) = sym ∇u`,
//! `σ = λ tr(ε) I + 2μ ε` (plane strain in 2D: the same formula on the in-plane components), the
//! element stiffness and load at a point of weight `w` are
//!
//! ```text
//! K_{(a,i),(b,j)} += w · ( λ ∂_i R_a ∂_j R_b + μ ∂_j R_a ∂_i R_b + μ δ_ij ∇R_a·∇R_b ),
//! f_{(a,i)}       += w · R_a f_i(x),
//! ```
//!
//! and the L2 projection of `g` solves `M u = b` with `M_{(a,i),(b,j)} += w R_a R_b δ_ij`,
//! `b_{(a,i)} += w R_a g_i(x)`. Local DOFs are ordered `a · components + i`, matching
//! [`crate::iga::Space::element_dofs`]. Lamé parameters from Young's modulus and Poisson's ratio:
//! `λ = Eν/((1+ν)(1−2ν))`, `μ = E/(2(1+ν))`.

use super::element::{ElementValues, QuadPoint};
use std::fmt;

/// Invalid material parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialError(pub String);
impl fmt::Display for MaterialError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "linear elasticity: {}", self.0)
    }
}
impl std::error::Error for MaterialError {}

/// Isotropic linear elasticity in `dim` dimensions (2 = plane strain).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearElasticity {
    /// First Lamé parameter λ.
    pub lambda: f64,
    /// Shear modulus μ.
    pub mu: f64,
    /// Spatial dimension, 2 or 3.
    pub dim: usize,
}

impl LinearElasticity {
    /// From Lamé parameters (μ > 0, λ + 2μ/d > 0).
    pub fn new(lambda: f64, mu: f64, dim: usize) -> Result<Self, MaterialError> {
        if dim != 2 && dim != 3 {
            return Err(MaterialError(format!("dimension {dim} (2 or 3)")));
        }
        if !(mu.is_finite()
            && mu > 0.0
            && lambda.is_finite()
            && lambda + 2.0 * mu / dim as f64 > 0.0)
        {
            return Err(MaterialError(format!(
                "λ = {lambda}, μ = {mu} do not give a positive definite law"
            )));
        }
        Ok(LinearElasticity { lambda, mu, dim })
    }

    /// From Young's modulus `E > 0` and Poisson's ratio `−1 < ν < 1/2`.
    pub fn from_young_poisson(young: f64, poisson: f64, dim: usize) -> Result<Self, MaterialError> {
        if !(young.is_finite() && young > 0.0 && poisson > -1.0 && poisson < 0.5) {
            return Err(MaterialError(format!(
                "E = {young}, ν = {poisson} out of range"
            )));
        }
        let lambda = young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
        let mu = young / (2.0 * (1.0 + poisson));
        Self::new(lambda, mu, dim)
    }

    /// Stress `σ = λ tr ε I + 2μ ε` from the displacement gradient `H_{ij} = ∂u_i/∂x_j`.
    pub fn stress(&self, grad_u: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let d = self.dim;
        let tr: f64 = (0..d).map(|i| grad_u[i][i]).sum();
        let mut s = [[0.0; 3]; 3];
        for i in 0..d {
            for j in 0..d {
                s[i][j] = self.mu * (grad_u[i][j] + grad_u[j][i]);
            }
            s[i][i] += self.lambda * tr;
        }
        s
    }

    /// Adds the stiffness contribution of `qp` to the row-major `ke` (size `(n·dim)²`).
    #[inline]
    pub fn add_stiffness(&self, qp: &QuadPoint<'_>, ke: &mut [f64]) {
        let d = self.dim;
        let nb = qp.basis.len();
        let n = nb * d;
        let (lw, mw) = (self.lambda * qp.weight, self.mu * qp.weight);
        let g = qp.gradients;
        for a in 0..nb {
            let ga = g[a];
            for b in 0..nb {
                let gb = g[b];
                let dot = mw * (ga[0] * gb[0] + ga[1] * gb[1] + ga[2] * gb[2]);
                let base = (a * d) * n + b * d;
                for i in 0..d {
                    let row = base + i * n;
                    let (li, mi) = (lw * ga[i], mw * gb[i]);
                    for j in 0..d {
                        ke[row + j] += li * gb[j] + mi * ga[j];
                    }
                    ke[row + i] += dot;
                }
            }
        }
    }

    /// Adds the stiffness of a whole element, summing over quadrature points first:
    /// `M_ab = Σ_q w_q ∇R_a ⊗ ∇R_b`, `K_{(a,i),(b,j)} = λ M_ab[i][j] + μ M_ab[j][i] + μ δ_ij tr M_ab`,
    /// only for `b ≥ a` (`K` is symmetric). Same result as [`Self::add_stiffness`] at every point,
    /// several times faster (contiguous, vectorizable sums). `scratch` is reused between calls.
    pub fn add_element_stiffness(
        &self,
        values: &ElementValues,
        ke: &mut [f64],
        scratch: &mut Vec<f64>,
    ) {
        let d = self.dim;
        let (nb, nq) = (values.n_basis(), values.n_points());
        let n = nb * d;
        scratch.clear();
        scratch.resize(2 * nb * 3 * nq, 0.0);
        let (g, gw) = scratch.split_at_mut(nb * 3 * nq);
        for q in 0..nq {
            let qp = values.point(q);
            for a in 0..nb {
                for k in 0..d {
                    let v = qp.gradients[a][k];
                    g[(a * 3 + k) * nq + q] = v;
                    gw[(a * 3 + k) * nq + q] = v * qp.weight;
                }
            }
        }
        let mut m = [[0.0; 3]; 3];
        for a in 0..nb {
            for b in a..nb {
                for k in 0..d {
                    let x = &gw[(a * 3 + k) * nq..(a * 3 + k + 1) * nq];
                    for l in 0..d {
                        let y = &g[(b * 3 + l) * nq..(b * 3 + l + 1) * nq];
                        m[k][l] = dot(x, y);
                    }
                }
                let tr: f64 = (0..d).map(|k| m[k][k]).sum();
                for i in 0..d {
                    for j in 0..d {
                        let mut v = self.lambda * m[i][j] + self.mu * m[j][i];
                        if i == j {
                            v += self.mu * tr;
                        }
                        ke[(a * d + i) * n + b * d + j] += v;
                        if b != a {
                            ke[(b * d + j) * n + a * d + i] += v;
                        }
                    }
                }
            }
        }
    }

    /// Adds the body-force load `∫ R_a f_i` of `qp` to `fe`.
    #[inline]
    pub fn add_body_force(&self, qp: &QuadPoint<'_>, force: [f64; 3], fe: &mut [f64]) {
        add_load(qp, self.dim, force, fe);
    }
}

/// Dot product with four independent accumulators (lets the compiler vectorize the reduction).
#[inline]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        for k in 0..4 {
            acc[k] += a[k] * b[k];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (a, b) in xr.iter().zip(yr) {
        s += a * b;
    }
    s
}

/// Adds `w R_a R_b δ_ij` (mass matrix of a `components`-valued field) to `me`.
#[inline]
pub fn add_mass(qp: &QuadPoint<'_>, components: usize, me: &mut [f64]) {
    let nb = qp.basis.len();
    let n = nb * components;
    for a in 0..nb {
        let ra = qp.weight * qp.basis[a];
        for b in 0..nb {
            let m = ra * qp.basis[b];
            for i in 0..components {
                me[(a * components + i) * n + b * components + i] += m;
            }
        }
    }
}

/// Adds `w R_a g_i` (load of a `components`-valued field `g`) to `fe`.
#[inline]
pub fn add_load(qp: &QuadPoint<'_>, components: usize, g: [f64; 3], fe: &mut [f64]) {
    for (a, r) in qp.basis.iter().enumerate() {
        for i in 0..components {
            fe[a * components + i] += qp.weight * r * g[i];
        }
    }
}
