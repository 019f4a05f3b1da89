//! Surface roughness: the `[roughness]` scene section, power spectra of self-affine surfaces and
//! of measured profiles, and their decomposition into one harmonic per scale (docs/theory.md §18).
//!
//! **Convention (one-dimensional line-scan spectrum).** The RVE is a plane-strain section sliding
//! over a profile `z(x)` (ridges perpendicular to the sliding direction), so the spectrum that
//! every function of this module works with is the line-scan spectrum of the profile,
//!
//! ```text
//! C1D(q) = (1/2π) ∫_{−∞}^{∞} ⟨z(x) z(0)⟩ e^{−iqx} dx   (even in q),
//! ⟨z²⟩   = ∫_{−∞}^{∞} C1D(q) dq = 2 ∫_0^∞ C1D(q) dq.
//! ```
//!
//! A harmonic `h cos(kx + φ)` has `⟨z²⟩ = h²/2` and `C1D = (h²/4)(δ(q − k) + δ(q + k))`.
//!
//! **Self-affine spectrum** (Hurst exponent `0 < H ≤ 1`, `q_L ≤ q0 ≤ q1`):
//!
//! ```text
//! C1D(q) = C1D(q0)                      q_L ≤ q < q0   (roll-off plateau)
//!        = C1D(q0) (q/q0)^{−(1+2H)}     q0 ≤ q ≤ q1
//!        = 0                            otherwise.
//! ```
//!
//! **Isotropic 2D spectrum** of Persson, `C(q) = (2π)^{−2} ∫ ⟨h(x)h(0)⟩ e^{−iq·x} d²x`,
//! `⟨h²⟩ = 2π ∫ q C(q) dq`. A line scan of an isotropic surface has
//! `C1D(q) = ∫ C(√(q² + q_y²)) dq_y`, which for a power law `C ∝ q^{−2(1+H)}` is the standard
//! relation `C1D(q) = c_H q C(q)`, `c_H = √π Γ(H + ½)/Γ(H + 1)` ([`spectrum::line_scan_factor`]).
//! The 2D surface of a self-affine scene is the one with the same `H`, `q_L`, `q0`, `q1` and the
//! same power law, `C(q0) = C1D(q0)/(c_H q0)`, with its own plateau below `q0`.
//!
//! Submodules, one concern each: [`spec`] (the scene section and its validation), [`spectrum`]
//! (self-affine and line spectra), [`fft`] (radix-2 and Bluestein DFT), [`profile`] (CSV profiles
//! and their periodogram), [`height_map`] (height grids of a 3D surface), [`scales`] (the decomposition into harmonics), [`nodes`] (quadrature
//! nodes of the spectral measure, for the analytic theories), [`error`].

pub mod error;
pub mod fft;
pub mod height_map;
pub mod nodes;
pub mod profile;
pub mod scales;
pub mod spec;
pub mod spectrum;

#[cfg(test)]
mod tests;

pub use error::RoughnessError;
pub use nodes::SpectralNode;
pub use scales::Scale;
pub use spec::RoughnessSpec;
pub use spectrum::{LineSpectrum, SelfAffine, Spectrum};
