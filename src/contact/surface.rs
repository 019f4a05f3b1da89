//! Rigid analytic surfaces `y = s(x, z)` (in 2D `z = 0`), with their first and second derivatives.
//!
//! | surface | `s(x, z)` | bound on `‖∇²s‖₂` |
//! |---|---|---|
//! | [`Flat`] | `y0` | 0 |
//! | [`Sinusoid`] | `h cos(k x + φ)`, `k = 2π/λ` | `h k²` |
//! | [`SinusoidSum`] | `Σ_i h_i cos(k_i x + φ_i)` | `Σ_i h_i k_i²` |
//! | [`Ridges`] | `h cos(k (x cos θ + z sin θ))` (3D ridges, crests along `(−sin θ, cos θ)`) | `h k²` |
//! | [`EggBox`] | `h cos(k_x x) cos(k_z z)` | `h max(k_x, k_z)²` |
//!
//! For the egg-box, `∇²s = −h D M D` with `D = diag(k_x, k_z)` and
//! `M = [[cc, −ss], [−ss, cc]]` (`cc = cos k_x x cos k_z z`, `ss = sin k_x x sin k_z z`), whose
//! eigenvalues `cc ± ss = cos(k_x x ∓ k_z z)` are bounded by 1 in modulus.
//!
//! [`Translated`] slides a surface under the RVE: `s_c(x, z) = s(x − c_x, z − c_z) + c_y` for a
//! prescribed shift `c = (c_x, c_y, c_z)` set by the caller at each time step. Translation leaves
//! gradient and Hessian unchanged apart from their argument.
//!
//! The Hessian bound `B ≥ sup ‖∇²s‖₂` gives an a-priori well-posedness radius of the closest-point
//! projection: the Hessian of the squared distance, `A = I + ∇s∇sᵀ − (y − s) ∇²s`, is positive
//! definite wherever `|y − s| B < 1` (see [`crate::contact::projection`]).

use super::{require_finite, require_non_negative, require_positive, ParameterError};
use std::f64::consts::PI;
use std::fmt;

/// Value, gradient `(∂s/∂x, ∂s/∂z)` and Hessian `[[s_xx, s_xz], [s_xz, s_zz]]` of `s` at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceJet {
    pub height: f64,
    pub gradient: [f64; 2],
    pub hessian: [[f64; 2]; 2],
}

/// A rigid surface given as a graph `y = s(x, z)` below the rubber.
///
/// 2D callers evaluate at `z = 0`; every surface is defined on the whole `(x, z)` plane.
pub trait RigidSurface: fmt::Debug + Send + Sync {
    /// `s`, `∇s` and `∇²s` at `(x, z)`.
    fn jet(&self, x: f64, z: f64) -> SurfaceJet;

    /// An upper bound `B` of the spectral norm of `∇²s` over the whole plane (0 for a plane).
    fn hessian_bound(&self) -> f64;

    /// `s(x, z)`.
    fn height(&self, x: f64, z: f64) -> f64 {
        self.jet(x, z).height
    }

    /// `(∂s/∂x, ∂s/∂z)`.
    fn gradient(&self, x: f64, z: f64) -> [f64; 2] {
        self.jet(x, z).gradient
    }

    /// `[[s_xx, s_xz], [s_xz, s_zz]]`.
    fn hessian(&self, x: f64, z: f64) -> [[f64; 2]; 2] {
        self.jet(x, z).hessian
    }
}

impl<S: RigidSurface + ?Sized> RigidSurface for Box<S> {
    fn jet(&self, x: f64, z: f64) -> SurfaceJet {
        (**self).jet(x, z)
    }
    fn hessian_bound(&self) -> f64 {
        (**self).hessian_bound()
    }
}

impl<S: RigidSurface + ?Sized> RigidSurface for &S {
    fn jet(&self, x: f64, z: f64) -> SurfaceJet {
        (**self).jet(x, z)
    }
    fn hessian_bound(&self) -> f64 {
        (**self).hessian_bound()
    }
}

/// The plane `y = y0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flat {
    y0: f64,
}

impl Flat {
    pub fn new(y0: f64) -> Result<Self, ParameterError> {
        require_finite("flat.y0", y0)?;
        Ok(Self { y0 })
    }
    pub fn y0(&self) -> f64 {
        self.y0
    }
}

impl RigidSurface for Flat {
    fn jet(&self, _x: f64, _z: f64) -> SurfaceJet {
        SurfaceJet {
            height: self.y0,
            gradient: [0.0; 2],
            hessian: [[0.0; 2]; 2],
        }
    }
    fn hessian_bound(&self) -> f64 {
        0.0
    }
}

/// The profile `y = h cos(2π x/λ + φ)`, independent of `z`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sinusoid {
    amplitude: f64,
    wavelength: f64,
    phase: f64,
    wavenumber: f64,
}

impl Sinusoid {
    /// `amplitude` h ≥ 0, `wavelength` λ > 0, `phase` φ (radians), all finite.
    pub fn new(amplitude: f64, wavelength: f64, phase: f64) -> Result<Self, ParameterError> {
        require_non_negative("sinusoid.amplitude", amplitude)?;
        require_positive("sinusoid.wavelength", wavelength)?;
        require_finite("sinusoid.phase", phase)?;
        Ok(Self {
            amplitude,
            wavelength,
            phase,
            wavenumber: 2.0 * PI / wavelength,
        })
    }
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }
    pub fn wavelength(&self) -> f64 {
        self.wavelength
    }
    pub fn phase(&self) -> f64 {
        self.phase
    }
    /// `k = 2π/λ`.
    pub fn wavenumber(&self) -> f64 {
        self.wavenumber
    }
    /// `(s, s', s'')` at `x`.
    fn profile(&self, x: f64) -> [f64; 3] {
        let (h, k) = (self.amplitude, self.wavenumber);
        let (sin, cos) = (k * x + self.phase).sin_cos();
        [h * cos, -h * k * sin, -h * k * k * cos]
    }
}

impl RigidSurface for Sinusoid {
    fn jet(&self, x: f64, _z: f64) -> SurfaceJet {
        let [s, ds, dds] = self.profile(x);
        SurfaceJet {
            height: s,
            gradient: [ds, 0.0],
            hessian: [[dds, 0.0], [0.0, 0.0]],
        }
    }
    fn hessian_bound(&self) -> f64 {
        self.amplitude * self.wavenumber * self.wavenumber
    }
}

/// A finite sum of sinusoids `y = Σ_i h_i cos(2π x/λ_i + φ_i)`, independent of `z`.
#[derive(Clone, Debug, PartialEq)]
pub struct SinusoidSum {
    terms: Vec<Sinusoid>,
}

impl SinusoidSum {
    /// At least one term.
    pub fn new(terms: Vec<Sinusoid>) -> Result<Self, ParameterError> {
        if terms.is_empty() {
            return Err(ParameterError {
                name: "sinusoid_sum.terms",
                value: 0.0,
                requirement: "a list of at least one sinusoid",
            });
        }
        Ok(Self { terms })
    }
    pub fn terms(&self) -> &[Sinusoid] {
        &self.terms
    }
}

impl RigidSurface for SinusoidSum {
    fn jet(&self, x: f64, _z: f64) -> SurfaceJet {
        let mut acc = [0.0; 3];
        for t in &self.terms {
            let p = t.profile(x);
            acc[0] += p[0];
            acc[1] += p[1];
            acc[2] += p[2];
        }
        SurfaceJet {
            height: acc[0],
            gradient: [acc[1], 0.0],
            hessian: [[acc[2], 0.0], [0.0, 0.0]],
        }
    }
    fn hessian_bound(&self) -> f64 {
        self.terms.iter().map(|t| t.hessian_bound()).sum()
    }
}

/// 3D ridges `y = h cos(k (x cos θ + z sin θ))`: a sinusoid along the direction at angle θ from
/// the x axis in the (x, z) plane (θ = 0: `h cos kx`, crests parallel to z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ridges {
    amplitude: f64,
    wavelength: f64,
    angle: f64,
    wavenumber: f64,
    direction: [f64; 2],
}

impl Ridges {
    /// `amplitude` h ≥ 0, `wavelength` λ > 0, `angle` θ (radians), all finite.
    pub fn new(amplitude: f64, wavelength: f64, angle: f64) -> Result<Self, ParameterError> {
        require_non_negative("ridges.amplitude", amplitude)?;
        require_positive("ridges.wavelength", wavelength)?;
        require_finite("ridges.angle", angle)?;
        let (s, c) = angle.sin_cos();
        Ok(Self {
            amplitude,
            wavelength,
            angle,
            wavenumber: 2.0 * PI / wavelength,
            direction: [c, s],
        })
    }
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }
    pub fn wavelength(&self) -> f64 {
        self.wavelength
    }
    pub fn angle(&self) -> f64 {
        self.angle
    }
}

impl RigidSurface for Ridges {
    fn jet(&self, x: f64, z: f64) -> SurfaceJet {
        let (h, k, d) = (self.amplitude, self.wavenumber, self.direction);
        let (sin, cos) = (k * (d[0] * x + d[1] * z)).sin_cos();
        let g = -h * k * sin;
        let c2 = -h * k * k * cos;
        SurfaceJet {
            height: h * cos,
            gradient: [g * d[0], g * d[1]],
            hessian: [
                [c2 * d[0] * d[0], c2 * d[0] * d[1]],
                [c2 * d[0] * d[1], c2 * d[1] * d[1]],
            ],
        }
    }
    fn hessian_bound(&self) -> f64 {
        self.amplitude * self.wavenumber * self.wavenumber
    }
}

/// The egg-box `y = h cos(2π x/λ_x) cos(2π z/λ_z)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EggBox {
    amplitude: f64,
    wavelength_x: f64,
    wavelength_z: f64,
    k: [f64; 2],
}

impl EggBox {
    /// `amplitude` h ≥ 0, wavelengths λ_x, λ_z > 0, all finite.
    pub fn new(
        amplitude: f64,
        wavelength_x: f64,
        wavelength_z: f64,
    ) -> Result<Self, ParameterError> {
        require_non_negative("egg_box.amplitude", amplitude)?;
        require_positive("egg_box.wavelength_x", wavelength_x)?;
        require_positive("egg_box.wavelength_z", wavelength_z)?;
        Ok(Self {
            amplitude,
            wavelength_x,
            wavelength_z,
            k: [2.0 * PI / wavelength_x, 2.0 * PI / wavelength_z],
        })
    }
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }
    pub fn wavelengths(&self) -> [f64; 2] {
        [self.wavelength_x, self.wavelength_z]
    }
}

impl RigidSurface for EggBox {
    fn jet(&self, x: f64, z: f64) -> SurfaceJet {
        let (h, [kx, kz]) = (self.amplitude, self.k);
        let (sx, cx) = (kx * x).sin_cos();
        let (sz, cz) = (kz * z).sin_cos();
        SurfaceJet {
            height: h * cx * cz,
            gradient: [-h * kx * sx * cz, -h * kz * cx * sz],
            hessian: [
                [-h * kx * kx * cx * cz, h * kx * kz * sx * sz],
                [h * kx * kz * sx * sz, -h * kz * kz * cx * cz],
            ],
        }
    }
    fn hessian_bound(&self) -> f64 {
        let k = self.k[0].max(self.k[1]);
        self.amplitude * k * k
    }
}

/// A surface translated by a prescribed shift `c = (c_x, c_y, c_z)`:
/// `s_c(x, z) = s(x − c_x, z − c_z) + c_y`. Sliding moves `c_x` (and `c_z`) with time.
#[derive(Clone, Debug, PartialEq)]
pub struct Translated<S> {
    surface: S,
    shift: [f64; 3],
}

impl<S: RigidSurface> Translated<S> {
    pub fn new(surface: S, shift: [f64; 3]) -> Result<Self, ParameterError> {
        let mut t = Self {
            surface,
            shift: [0.0; 3],
        };
        t.set_shift(shift)?;
        Ok(t)
    }
    /// Sets the shift (each component finite); the caller does this once per time step.
    pub fn set_shift(&mut self, shift: [f64; 3]) -> Result<(), ParameterError> {
        require_finite("surface.shift.x", shift[0])?;
        require_finite("surface.shift.y", shift[1])?;
        require_finite("surface.shift.z", shift[2])?;
        self.shift = shift;
        Ok(())
    }
    pub fn shift(&self) -> [f64; 3] {
        self.shift
    }
    pub fn inner(&self) -> &S {
        &self.surface
    }
}

impl<S: RigidSurface> RigidSurface for Translated<S> {
    fn jet(&self, x: f64, z: f64) -> SurfaceJet {
        let mut j = self.surface.jet(x - self.shift[0], z - self.shift[2]);
        j.height += self.shift[1];
        j
    }
    fn hessian_bound(&self) -> f64 {
        self.surface.hessian_bound()
    }
}
