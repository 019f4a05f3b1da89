//! Contact between the rubber's bottom face and a rigid analytic surface: frictionless, or with
//! friction in full sliding with a local law `μ(p, v)` ([`friction`]).
//!
//! The rigid surface is a graph `y = s(x)` (2D) or `y = s(x, z)` (3D) lying below the rubber, which
//! occupies `y > s`. The normal gap of a spatial point `x` is measured along the unit normal `n` of
//! its closest point `x_p` on the surface, `g = (x − x_p)·n`, with `n` pointing into the rubber
//! (`+y` side): `g > 0` open, `g < 0` penetration. The constraint `g ≥ 0` is enforced in the weak,
//! mortar sense on the slave side (the rubber face discretized by control points `A` with basis
//! functions `N_A`): one weighted gap per slave control point,
//!
//! ```text
//!   g̃_A = ∫_Γ0 N_A g dΓ0 ≈ Σ_qp N_A g(x_qp) w_qp,      m_A = Σ_qp N_A w_qp,
//! ```
//!
//! with a penalty or augmented-Lagrangian pressure `p_A` per control point.
//!
//! | file | job |
//! |---|---|
//! | [`surface`] | rigid analytic surfaces: value, gradient and Hessian of `s`; translation (sliding) |
//! | [`shape`] | [`SurfaceShape`]: any of the surfaces as one value |
//! | [`rough_surface`] | rough periodic surfaces: a spectrum's seeded Fourier realization, periodic (bi)cubic splines of data |
//! | [`projection`] | closest-point projection, gap `g`, `∂g/∂x = n` and `∂²g/∂x²` (curvature terms) |
//! | [`mortar`] | weighted gaps, nodal areas, enforcement, residual, tangent, sparsity, forces |
//! | [`face`] | the contact-face integrator feeding the mortar kernels |
//! | [`friction`] | full-sliding friction with a local law `μ(p, v)`: traction, tangent, laws |
//! | [`table`] | the friction law μ(p, v) of a sweep as a table: the CSV layout, interpolation in (p, ln v) |
//! | [`area`] | the contact area measured on the deformed face at sub-element resolution |
//!
//! Kernels take plain data (positions, basis values, weights, node indices): the face loop that
//! produces it belongs to the caller. Sources: Wriggers, *Computational Contact Mechanics*, 2nd ed.
//! (2006), ch. 4 (closest-point projection and its linearization) and ch. 6 (penalty / augmented
//! Lagrangian); Popp, Gee & Wall, IJNME 79 (2009) and Popp & Wall, GAMM-Mitt. 37 (2014) (mortar
//! weighted gaps); De Lorenzis, Wriggers & Zavarise, Comput. Mech. 49 (2012) (NURBS mortar contact
//! with augmented Lagrangian, gaps per control point) and De Lorenzis, Wriggers & Hughes,
//! GAMM-Mitt. 37 (2014) (isogeometric contact review).

use std::fmt;

pub mod area;
pub mod face;
pub mod friction;
pub mod mortar;
pub mod projection;
pub mod rough_surface;
pub mod shape;
pub mod surface;
pub mod table;

pub use area::{ContactArea, FaceSamples, PressureDistribution, PRESSURE_QUANTILE_LEVELS};
pub use face::ContactFace;
pub use friction::{Excursion, Friction, FrictionLaw, Outside, SlipRate};
pub use mortar::{
    contact_coupling_pattern, ConstraintCheck, ContactParams, ContactResultants, Enforcement,
    FacePoint, MortarContact, MortarError, Ncp, NodeCoupling,
};
pub use projection::{
    closest_point, vertical_gap, GapMethod, IllPosedAt, NormalGap, ProjectionError,
    ProjectionParams,
};
pub use rough_surface::{FourierSurface, PeriodicSpline, RoughSurfaceError, SurfaceStatistics};
pub use shape::SurfaceShape;
pub use surface::{
    EggBox, Flat, Ridges, RigidSurface, Sinusoid, SinusoidSum, SurfaceJet, Translated,
};
pub use table::FrictionTable;

/// A physical or numerical parameter outside its admissible range.
///
/// `name` is the parameter's path as a user would write it (`"sinusoid.wavelength"`,
/// `"contact.penalty"`), `value` the offending number, `requirement` what it must satisfy.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterError {
    pub name: &'static str,
    pub value: f64,
    pub requirement: &'static str,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid parameter `{}` = {:e}: must be {}",
            self.name, self.value, self.requirement
        )
    }
}

impl std::error::Error for ParameterError {}

/// `Ok` if `value` is finite and strictly positive.
pub(crate) fn require_positive(name: &'static str, value: f64) -> Result<(), ParameterError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParameterError {
            name,
            value,
            requirement: "finite and > 0",
        })
    }
}

/// `Ok` if `value` is finite and non-negative.
pub(crate) fn require_non_negative(name: &'static str, value: f64) -> Result<(), ParameterError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ParameterError {
            name,
            value,
            requirement: "finite and >= 0",
        })
    }
}

/// `Ok` if `value` is finite.
pub(crate) fn require_finite(name: &'static str, value: f64) -> Result<(), ParameterError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ParameterError {
            name,
            value,
            requirement: "finite",
        })
    }
}

#[cfg(test)]
mod test_face;
#[cfg(test)]
mod tests;
