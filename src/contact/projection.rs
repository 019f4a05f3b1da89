//! Closest-point projection of a spatial point onto a rigid graph surface, the normal gap and its
//! first and second derivatives (consistent linearization).
//!
//! The surface is parameterized by its horizontal coordinates `ξ` (2D: `ξ = ξ₁`, 3D: `ξ = (ξ₁, ξ₂)`):
//! `x_p(ξ) = (ξ₁, s(ξ), ξ₂)`, tangents `τ₁ = (1, s_x, 0)`, `τ₂ = (0, s_z, 1)`, metric
//! `m_αβ = τ_α·τ_β = δ_αβ + s_α s_β`, unit normal into the rubber `n = (−s_x, 1, −s_z)/W`,
//! `W = √(1 + |∇s|²)`, curvature (second fundamental form) `b_αβ = n·τ_α,β = s_αβ / W`.
//!
//! The foot point minimizes `f(ξ) = ½|x − x_p(ξ)|²`:
//!
//! ```text
//!   ∂f/∂ξ_α  = −(x − x_p)·τ_α,
//!   A_αβ = ∂²f/∂ξ_α∂ξ_β = m_αβ − (x − x_p)·τ_α,β = m_αβ − (y − s) s_αβ.
//! ```
//!
//! At the solution `x − x_p = g n` and `A = m − g b`. The gap and its derivatives are
//! (Wriggers 2006, §4.3; Konyukhov & Schweizerhof 2013, ch. 4):
//!
//! ```text
//!   g = (x − x_p)·n,      ∂g/∂x = n,
//!   ∂²g/∂x² = ∂n/∂x = −Σ_αβ (m⁻¹ b A⁻¹)_αβ τ_α ⊗ τ_β        (symmetric).
//! ```
//!
//! The projection is locally unique and differentiable only where `A` is positive definite, i.e.
//! where the point lies on the near side of the local centres of curvature; otherwise the
//! projection is reported as ill-posed ([`ProjectionError::IllPosed`]) rather than answered.
//! Since `m ≥ I`, `A` is positive definite whenever `|y − s| · ‖∇²s‖ < 1`
//! (see [`super::RigidSurface::hessian_bound`]).
//!
//! **Algorithm.** Safeguarded Newton on `f` from the vertical foot point `ξ⁰ = (x, z)`: the Newton
//! direction `−A⁻¹∇f` when `A` is positive definite, else the Gauss–Newton direction `−m⁻¹∇f`
//! (always a descent direction); Armijo backtracking on `f`. Because `f` never increases,
//! `|x − x_p(ξ)| ≤ d₀ = |y − s(ξ⁰)|` along the iteration, so every iterate stays in the bracket
//! `|ξ − ξ⁰| ≤ d₀`, which contains the closest point. Converged when the tangential residual
//! `max_α |(x − x_p)·τ_α| / |τ_α| ≤ tol (d₀ + ‖x‖_∞)`. Near the solution `f` is at round-off
//! level, so a trial step is also accepted when it reduces the tangential residual.
//! The point is declared ill-posed if `A` is not positive definite (smallest eigenvalue
//! `≤ definiteness_margin`) at the vertical foot point or at the solution.
//!
//! [`vertical_gap`] is the alternative gap `g_v = y − s(x, z)` (exact derivatives
//! `∂g_v/∂x = (−s_x, 1, −s_z)`, `∂²g_v/∂x² = −∇²s` in the (x, z) block), used for points far above
//! the surface where only the sign of the gap matters.

use super::{require_positive, ParameterError, RigidSurface};
use nalgebra::{Matrix3, Vector3};
use std::fmt;

/// Controls of the closest-point Newton iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectionParams {
    /// Relative tolerance on the tangential residual (see module docs). Default `1e-12`.
    pub tolerance: f64,
    /// Maximum Newton iterations. Default 50.
    pub max_iterations: usize,
    /// `A` counts as positive definite when its smallest eigenvalue exceeds this. Default `1e-8`.
    pub definiteness_margin: f64,
}

impl Default for ProjectionParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 50,
            definiteness_margin: 1e-8,
        }
    }
}

impl ProjectionParams {
    pub fn validate(&self) -> Result<(), ParameterError> {
        require_positive("projection.tolerance", self.tolerance)?;
        require_positive("projection.definiteness_margin", self.definiteness_margin)?;
        if self.max_iterations == 0 {
            return Err(ParameterError {
                name: "projection.max_iterations",
                value: 0.0,
                requirement: ">= 1",
            });
        }
        Ok(())
    }
}

/// How a [`NormalGap`] was measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GapMethod {
    /// Closest-point projection: `g = (x − x_p)·n`.
    ClosestPoint,
    /// Vertical distance `g = y − s(x, z)`.
    Vertical,
}

/// A gap and its derivatives with respect to the spatial point `x` (z entries are 0 in 2D).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalGap {
    pub gap: f64,
    /// `∂g/∂x` (equal to `normal` for [`GapMethod::ClosestPoint`]).
    pub gap_gradient: Vector3<f64>,
    /// `∂²g/∂x²` (symmetric).
    pub gap_hessian: Matrix3<f64>,
    /// Unit normal of the surface at the foot point, pointing into the rubber.
    pub normal: Vector3<f64>,
    /// Foot point on the surface.
    pub foot: Vector3<f64>,
    /// Surface parameters `(ξ₁, ξ₂)` of the foot point (`ξ₂ = 0` in 2D).
    pub surface_parameters: [f64; 2],
    /// Newton iterations used (0 for the vertical gap or a point on the surface).
    pub iterations: usize,
    pub method: GapMethod,
}

/// Where the positive definiteness of `A` was found violated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IllPosedAt {
    VerticalFootPoint,
    Solution,
}

/// Why a projection was not answered.
#[derive(Clone, Debug, PartialEq)]
pub enum ProjectionError {
    InvalidDimension {
        dim: usize,
    },
    NonFinitePoint {
        point: [f64; 3],
    },
    /// The Hessian `A` of the distance function has smallest eigenvalue `min_eigenvalue ≤ margin`:
    /// the point lies beyond a local centre of curvature and its projection is not locally unique.
    IllPosed {
        point: [f64; 3],
        surface_parameters: [f64; 2],
        vertical_distance: f64,
        min_eigenvalue: f64,
        at: IllPosedAt,
    },
    NotConverged {
        point: [f64; 3],
        iterations: usize,
        residual: f64,
        surface_parameters: [f64; 2],
    },
}

impl fmt::Display for ProjectionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidDimension { dim } => write!(f, "contact projection: dimension {dim} is not 2 or 3"),
            Self::NonFinitePoint { point } => write!(f, "contact projection: non-finite point {point:?}"),
            Self::IllPosed { point, surface_parameters, vertical_distance, min_eigenvalue, at } => write!(
                f,
                "closest-point projection of ({:.9e}, {:.9e}, {:.9e}) is ill-posed: distance Hessian has \
                 eigenvalue {:.3e} <= 0 at {} (xi = {:?}, vertical distance {:.3e}); the point lies beyond \
                 the local centre of curvature of the surface",
                point[0],
                point[1],
                point[2],
                min_eigenvalue,
                match at {
                    IllPosedAt::VerticalFootPoint => "the vertical foot point",
                    IllPosedAt::Solution => "the solution",
                },
                surface_parameters,
                vertical_distance
            ),
            Self::NotConverged { point, iterations, residual, surface_parameters } => write!(
                f,
                "closest-point projection of ({:.9e}, {:.9e}, {:.9e}) did not converge in {iterations} \
                 iterations (tangential residual {residual:.3e}, xi = {surface_parameters:?})",
                point[0], point[1], point[2]
            ),
        }
    }
}

impl std::error::Error for ProjectionError {}

/// The squared-distance function and its derivatives at surface parameters `xi`.
struct DistanceJet {
    /// `f = ½|x − x_p|²`.
    f: f64,
    /// `∂f/∂ξ`.
    grad: [f64; 2],
    /// `A = ∂²f/∂ξ²`.
    hess: [[f64; 2]; 2],
    /// Metric `m`.
    metric: [[f64; 2]; 2],
    /// `x − x_p`.
    diff: [f64; 3],
    /// `s(ξ)`.
    height: f64,
    s_grad: [f64; 2],
    s_hess: [[f64; 2]; 2],
    /// Number of surface parameters (dim − 1).
    np: usize,
}

impl DistanceJet {
    fn eval<S: RigidSurface + ?Sized>(surface: &S, np: usize, x: &[f64; 3], xi: [f64; 2]) -> Self {
        let z = if np == 2 { xi[1] } else { 0.0 };
        let j = surface.jet(xi[0], z);
        let (mut sg, mut sh) = (j.gradient, j.hessian);
        let diff = if np == 2 {
            [x[0] - xi[0], x[1] - j.height, x[2] - xi[1]]
        } else {
            sg[1] = 0.0;
            sh[0][1] = 0.0;
            sh[1][0] = 0.0;
            sh[1][1] = 0.0;
            [x[0] - xi[0], x[1] - j.height, 0.0]
        };
        // τ₁ = (1, s_x, 0), τ₂ = (0, s_z, 1)
        let grad = [-(diff[0] + diff[1] * sg[0]), -(diff[1] * sg[1] + diff[2])];
        let mut metric = [[0.0; 2]; 2];
        let mut hess = [[0.0; 2]; 2];
        for a in 0..2 {
            for b in 0..2 {
                let delta = if a == b && a < np { 1.0 } else { 0.0 };
                metric[a][b] = delta + sg[a] * sg[b];
                hess[a][b] = metric[a][b] - diff[1] * sh[a][b];
            }
        }
        let f = 0.5 * (diff[0] * diff[0] + diff[1] * diff[1] + diff[2] * diff[2]);
        Self {
            f,
            grad: if np == 2 { grad } else { [grad[0], 0.0] },
            hess,
            metric,
            diff,
            height: j.height,
            s_grad: sg,
            s_hess: sh,
            np,
        }
    }

    /// Tangential residual `max_α |(x − x_p)·τ_α| / |τ_α|`.
    fn residual(&self) -> f64 {
        let mut r: f64 = 0.0;
        for a in 0..self.np {
            r = r.max(self.grad[a].abs() / self.metric[a][a].sqrt());
        }
        r
    }
}

/// `λ > margin` (false for NaN).
fn is_definite(lam: f64, margin: f64) -> bool {
    lam > margin
}

/// Smallest eigenvalue of the leading `np × np` block of a symmetric 2×2 matrix.
fn min_eigenvalue(m: &[[f64; 2]; 2], np: usize) -> f64 {
    if np == 1 {
        m[0][0]
    } else {
        let mean = 0.5 * (m[0][0] + m[1][1]);
        let half = 0.5 * (m[0][0] - m[1][1]);
        mean - (half * half + m[0][1] * m[0][1]).sqrt()
    }
}

/// Inverse of the leading `np × np` block (the rest zero). The caller guarantees invertibility.
fn inverse(m: &[[f64; 2]; 2], np: usize) -> [[f64; 2]; 2] {
    if np == 1 {
        [[1.0 / m[0][0], 0.0], [0.0, 0.0]]
    } else {
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        [
            [m[1][1] / det, -m[0][1] / det],
            [-m[1][0] / det, m[0][0] / det],
        ]
    }
}

fn mat_vec(m: &[[f64; 2]; 2], v: &[f64; 2]) -> [f64; 2] {
    [
        m[0][0] * v[0] + m[0][1] * v[1],
        m[1][0] * v[0] + m[1][1] * v[1],
    ]
}

fn mat_mul(a: &[[f64; 2]; 2], b: &[[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut c = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    c
}

fn check_input(dim: usize, x: &[f64; 3]) -> Result<usize, ProjectionError> {
    if dim != 2 && dim != 3 {
        return Err(ProjectionError::InvalidDimension { dim });
    }
    let n = dim;
    if x[..n].iter().any(|v| !v.is_finite()) {
        return Err(ProjectionError::NonFinitePoint { point: *x });
    }
    Ok(dim - 1)
}

/// Closest point of `x` on `surface` and the normal gap with its first and second derivatives.
///
/// `dim` is 2 (the z component of `x` is ignored, z entries of the result are 0) or 3.
pub fn closest_point<S: RigidSurface + ?Sized>(
    surface: &S,
    dim: usize,
    x: [f64; 3],
    params: &ProjectionParams,
) -> Result<NormalGap, ProjectionError> {
    let np = check_input(dim, &x)?;
    let xi0 = [x[0], if np == 2 { x[2] } else { 0.0 }];
    let mut xi = xi0;
    let mut jet = DistanceJet::eval(surface, np, &x, xi);
    let d0 = jet.diff[1].abs();
    let ill_posed = |xi: [f64; 2], lam: f64, at| ProjectionError::IllPosed {
        point: x,
        surface_parameters: xi,
        vertical_distance: d0,
        min_eigenvalue: lam,
        at,
    };
    let lam0 = min_eigenvalue(&jet.hess, np);
    if !is_definite(lam0, params.definiteness_margin) {
        return Err(ill_posed(xi, lam0, IllPosedAt::VerticalFootPoint));
    }
    let scale = params.tolerance * (d0 + x[..dim].iter().fold(0.0f64, |m, v| m.max(v.abs())));
    let mut iterations = 0;
    while jet.residual() > scale {
        if iterations == params.max_iterations {
            return Err(ProjectionError::NotConverged {
                point: x,
                iterations,
                residual: jet.residual(),
                surface_parameters: xi,
            });
        }
        iterations += 1;
        let neg_grad = [-jet.grad[0], -jet.grad[1]];
        let mut dir = if is_definite(min_eigenvalue(&jet.hess, np), params.definiteness_margin) {
            mat_vec(&inverse(&jet.hess, np), &neg_grad)
        } else {
            mat_vec(&inverse(&jet.metric, np), &neg_grad)
        };
        let mut slope = dir[0] * jet.grad[0] + dir[1] * jet.grad[1];
        if slope.is_nan() || slope >= 0.0 {
            dir = mat_vec(&inverse(&jet.metric, np), &neg_grad);
            slope = dir[0] * jet.grad[0] + dir[1] * jet.grad[1];
        }
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..60 {
            let trial = [xi[0] + t * dir[0], xi[1] + t * dir[1]];
            let tj = DistanceJet::eval(surface, np, &x, trial);
            // Armijo condition on f; near the solution f is dominated by round-off, and a step
            // that reduces the tangential residual is accepted instead.
            if tj.f <= jet.f + 1e-4 * t * slope
                || tj.residual() <= (1.0 - 1e-4 * t) * jet.residual()
            {
                accepted = Some((trial, tj));
                break;
            }
            t *= 0.5;
        }
        match accepted {
            Some((trial, tj)) => {
                xi = trial;
                jet = tj;
            }
            None => {
                return Err(ProjectionError::NotConverged {
                    point: x,
                    iterations,
                    residual: jet.residual(),
                    surface_parameters: xi,
                })
            }
        }
    }
    let lam = min_eigenvalue(&jet.hess, np);
    if !is_definite(lam, params.definiteness_margin) {
        return Err(ill_posed(xi, lam, IllPosedAt::Solution));
    }
    Ok(assemble_gap(&jet, xi, iterations))
}

/// Gap, normal and derivatives at a converged foot point.
fn assemble_gap(jet: &DistanceJet, xi: [f64; 2], iterations: usize) -> NormalGap {
    let sg = jet.s_grad;
    let w = (1.0 + sg[0] * sg[0] + sg[1] * sg[1]).sqrt();
    let normal = Vector3::new(-sg[0] / w, 1.0 / w, -sg[1] / w);
    let diff = Vector3::new(jet.diff[0], jet.diff[1], jet.diff[2]);
    let gap = diff.dot(&normal);
    let np = jet.np;
    // entries outside the leading np × np block are zero (see `DistanceJet::eval`)
    let b = jet.s_hess.map(|row| row.map(|v| v / w));
    // A = m − g b at the solution (equal to the iterate's Hessian up to the tangential residual).
    let mut a_mat = jet.metric;
    for (ar, br) in a_mat.iter_mut().zip(&b) {
        for (av, bv) in ar.iter_mut().zip(br) {
            *av -= gap * bv;
        }
    }
    let c_mat = mat_mul(
        &mat_mul(&inverse(&jet.metric, np), &b),
        &inverse(&a_mat, np),
    );
    let tau = [Vector3::new(1.0, sg[0], 0.0), Vector3::new(0.0, sg[1], 1.0)];
    let mut hessian = Matrix3::zeros();
    for a in 0..np {
        for c in 0..np {
            hessian -= c_mat[a][c] * tau[a] * tau[c].transpose();
        }
    }
    let hessian = 0.5 * (hessian + hessian.transpose());
    NormalGap {
        gap,
        gap_gradient: normal,
        gap_hessian: hessian,
        normal,
        foot: Vector3::new(xi[0], jet.height, if np == 2 { xi[1] } else { 0.0 }),
        surface_parameters: xi,
        iterations,
        method: GapMethod::ClosestPoint,
    }
}

/// Vertical gap `g_v = y − s(x, z)` with its exact derivatives (see module docs).
///
/// `foot` is returned relative to the point: `(x, s, z)`. Never fails on finite input.
pub fn vertical_gap<S: RigidSurface + ?Sized>(
    surface: &S,
    dim: usize,
    x: [f64; 3],
) -> Result<NormalGap, ProjectionError> {
    let np = check_input(dim, &x)?;
    let z = if np == 2 { x[2] } else { 0.0 };
    let j = surface.jet(x[0], z);
    let (sx, sz) = (j.gradient[0], if np == 2 { j.gradient[1] } else { 0.0 });
    let w = (1.0 + sx * sx + sz * sz).sqrt();
    let mut hessian = Matrix3::zeros();
    hessian[(0, 0)] = -j.hessian[0][0];
    if np == 2 {
        hessian[(0, 2)] = -j.hessian[0][1];
        hessian[(2, 0)] = -j.hessian[1][0];
        hessian[(2, 2)] = -j.hessian[1][1];
    }
    Ok(NormalGap {
        gap: x[1] - j.height,
        gap_gradient: Vector3::new(-sx, 1.0, -sz),
        gap_hessian: hessian,
        normal: Vector3::new(-sx / w, 1.0 / w, -sz / w),
        foot: Vector3::new(x[0], j.height, z),
        surface_parameters: [x[0], z],
        iterations: 0,
        method: GapMethod::Vertical,
    })
}
