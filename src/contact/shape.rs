//! [`SurfaceShape`]: every rigid surface of a scene as one value, analytic ([`super::surface`])
//! or rough ([`super::rough_surface`]).

use super::rough_surface::{FourierSurface, PeriodicSpline, SurfaceStatistics};
use super::surface::{EggBox, Flat, Ridges, RigidSurface, Sinusoid, SinusoidSum, SurfaceJet};

/// One of the rigid surfaces, as a value (cloneable, no allocation per evaluation).
#[derive(Clone, Debug, PartialEq)]
pub enum SurfaceShape {
    Flat(Flat),
    Sinusoid(Sinusoid),
    Sum(SinusoidSum),
    Ridges(Ridges),
    EggBox(EggBox),
    /// A Fourier sum (a spectrum's realization, [`super::rough_surface`]).
    Fourier(FourierSurface),
    /// A periodic spline through data ([`super::rough_surface`]).
    Spline(PeriodicSpline),
}

impl SurfaceShape {
    fn surface(&self) -> &dyn RigidSurface {
        match self {
            SurfaceShape::Flat(s) => s,
            SurfaceShape::Sinusoid(s) => s,
            SurfaceShape::Sum(s) => s,
            SurfaceShape::Ridges(s) => s,
            SurfaceShape::EggBox(s) => s,
            SurfaceShape::Fourier(s) => s,
            SurfaceShape::Spline(s) => s,
        }
    }
}

impl SurfaceShape {
    /// The statistics of a rough surface (`None` for the analytic ones).
    pub fn rough_statistics(&self) -> Option<SurfaceStatistics> {
        match self {
            SurfaceShape::Fourier(s) => Some(s.statistics()),
            SurfaceShape::Spline(s) => Some(s.statistics()),
            _ => None,
        }
    }
}

impl RigidSurface for SurfaceShape {
    fn jet(&self, x: f64, z: f64) -> SurfaceJet {
        self.surface().jet(x, z)
    }
    fn hessian_bound(&self) -> f64 {
        self.surface().hessian_bound()
    }
}
