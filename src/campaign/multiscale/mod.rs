//! Multiscale recursion over the harmonics of a rough surface (docs/theory.md, "Multiscale
//! recursion").
//!
//! The rough profile is a set of harmonics `h_i cos(2πx/λ_i)`, one per scale, finest first. At
//! the finest scale the rubber slides frictionlessly over its harmonic; the homogenized
//! `μ_1(p, v)` of its RVE, tabulated over the local pressures the next scale hands down, is the
//! interface law of scale 2, whose table is the interface law of scale 3, and so on; the coarsest
//! scale at the macroscopic pressure gives `μ(v)` (Wriggers and Reinelt 2009).
//!
//! - [`scene`]: the multiscale scene (a plain scene as template, `[multiscale]`, the scales);
//! - [`driver`]: the pressure pass, the table pass, the macroscopic result and its outputs, the
//!   scale-separation checks;
//! - [`points`]: one grid point (its RVE run, stored and reused), the unit every pass is a list of;
//! - [`refine`]: the adaptive pressure axis of a table;
//! - [`errors`]: the error bar of μ(v), propagated from every scale;
//! - [`interface`]: the finer table as the contact law of a scale.

pub mod driver;
pub mod errors;
pub mod interface;
pub mod points;
pub mod refine;
pub mod scene;

pub use driver::{run_multiscale, MultiscaleReport, ScaleReport};
pub use scene::{scale_scene, MultiscaleScene, MultiscaleSection, ScaleGeometry};
