//! Small-strain analytic functions of the generalized-Maxwell rubber and the analytic contact and
//! friction predictions built on them (docs/theory.md §2–§5).
//!
//! Prony series (Tschoegl, *The Phenomenological Theory of Linear Viscoelastic Behavior*, 1989;
//! the small-strain limit of [`crate::material::viscoelastic`]):
//!
//! ```text
//! G(t)   = G∞ + Σ_i G_i e^{−t/τ_i},            G0 = G(0) = G∞ + Σ_i G_i,
//! G*(ω)  = G∞ + Σ_i G_i iωτ_i/(1 + iωτ_i) = G'(ω) + i G''(ω),
//! G'(ω)  = G∞ + Σ_i G_i ω²τ_i²/(1 + ω²τ_i²),    G''(ω) = Σ_i G_i ωτ_i/(1 + ω²τ_i²).
//! ```
//!
//! Plane-strain half-plane (contact) modulus with deviatoric-only viscosity and elastic bulk
//! modulus `K` (correspondence principle applied to `E/(1 − ν²)`; `→ 4G` as `K/G → ∞`):
//!
//! ```text
//! E*(ω) = 4 G*(ω) (3K + G*(ω)) / (3K + 4 G*(ω)).
//! ```
//!
//! Westergaard (elastic half-plane pressed on `h cos kx`, `k = 2π/λ`; Johnson, *Contact
//! Mechanics*, 1985, §13.2): full contact from `p* = π E* h/λ` on; below it the contact half-width
//! `a` per period obeys `p0 = p* sin²(πa/λ)`.
//!
//! Linear viscoelastic steady sliding at velocity `v` in full contact (`p0 ≥ k h |E*(kv)|/2`,
//! rubber thickness `H ≫ λ`; the rubber sees `ω = k v`):
//!
//! ```text
//! μ = (k h)² Im E*(k v) / (4 p0)          (incompressible: (k h)² G''(k v) / p0).
//! ```

use nalgebra::Complex;

use super::{require_non_negative, require_positive, ParameterError, ViscoelasticParams};

/// A shear relaxation function `G(t) = G∞ + Σ G_i e^{−t/τ_i}` (moduli in a stress unit, times in
/// s). Borrowed view; [`ViscoelasticParams::prony`] builds one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PronySeries<'a> {
    /// Long-term modulus `G∞` (> 0).
    pub long_term_modulus: f64,
    /// Prony moduli `G_i` (≥ 0).
    pub moduli: &'a [f64],
    /// Relaxation times `τ_i` (s, > 0), same length as `moduli`.
    pub relaxation_times: &'a [f64],
}

impl<'a> PronySeries<'a> {
    /// Checks `G∞ > 0`, `G_i ≥ 0`, `τ_i > 0`, all finite, equal lengths; names the offending
    /// parameter as `long_term_shear_modulus`, `prony_moduli[i]`, `relaxation_times[i]`.
    pub fn validate(&self) -> Result<(), ParameterError> {
        require_positive("long_term_shear_modulus", self.long_term_modulus)?;
        if self.moduli.len() != self.relaxation_times.len() {
            return Err(ParameterError::LengthMismatch {
                prony_moduli: self.moduli.len(),
                relaxation_times: self.relaxation_times.len(),
            });
        }
        for (i, &g) in self.moduli.iter().enumerate() {
            require_non_negative(&format!("prony_moduli[{i}]"), g)?;
        }
        for (i, &tau) in self.relaxation_times.iter().enumerate() {
            require_positive(&format!("relaxation_times[{i}]"), tau)?;
        }
        Ok(())
    }

    fn branches(&self) -> impl Iterator<Item = (f64, f64)> + 'a {
        self.moduli
            .iter()
            .copied()
            .zip(self.relaxation_times.iter().copied())
    }

    /// Relaxation modulus `G(t) = G∞ + Σ G_i e^{−t/τ_i}` (`t ≥ 0`, s).
    pub fn relaxation_modulus(&self, t: f64) -> f64 {
        self.long_term_modulus
            + self
                .branches()
                .map(|(g, tau)| g * (-t / tau).exp())
                .sum::<f64>()
    }

    /// Instantaneous (glassy) modulus `G0 = G∞ + Σ G_i`.
    pub fn instantaneous_modulus(&self) -> f64 {
        self.long_term_modulus + self.moduli.iter().sum::<f64>()
    }

    /// Storage modulus `G'(ω) = G∞ + Σ G_i ω²τ_i²/(1 + ω²τ_i²)` (`ω` in rad/s).
    pub fn storage_modulus(&self, omega: f64) -> f64 {
        self.complex_modulus(omega).re
    }

    /// Loss modulus `G''(ω) = Σ G_i ωτ_i/(1 + ω²τ_i²)` (`ω` in rad/s).
    pub fn loss_modulus(&self, omega: f64) -> f64 {
        self.complex_modulus(omega).im
    }

    /// Complex modulus `G*(ω) = G'(ω) + i G''(ω)`.
    pub fn complex_modulus(&self, omega: f64) -> Complex<f64> {
        let mut g = Complex::new(self.long_term_modulus, 0.0);
        for (gi, tau) in self.branches() {
            let wt = omega * tau;
            let d = 1.0 + wt * wt;
            g += Complex::new(gi * wt * wt / d, gi * wt / d);
        }
        g
    }
}

impl PronySeries<'_> {
    /// The complex modulus that Simo's recursive update with time step `dt` realizes for a
    /// harmonic strain at `ω` (docs/theory.md §8), `z = e^{iωΔt}`:
    /// `G*_Δt(ω) = G∞ + Σ_i G_i e^{−Δt/(2τ_i)} (1 − z⁻¹)/(1 − e^{−Δt/τ_i} z⁻¹)`;
    /// [`PronySeries::complex_modulus`] as `Δt → 0`.
    pub fn discrete_complex_modulus(&self, omega: f64, dt: f64) -> Complex<f64> {
        // 1 − z⁻¹ = 2 sin²(θ/2) + i sin θ and 1 − d z⁻¹ = (1 − d) + 2d sin²(θ/2) + i d sin θ with
        // θ = ωΔt, d = e^{−Δt/τ}: no cancellation as Δt → 0.
        let theta = omega * dt;
        let half = (0.5 * theta).sin();
        let numerator = Complex::new(2.0 * half * half, theta.sin());
        let mut g = Complex::new(self.long_term_modulus, 0.0);
        for (gi, tau) in self.branches() {
            let d = (-dt / tau).exp();
            let denominator = Complex::new(
                -(-dt / tau).exp_m1() + 2.0 * d * half * half,
                d * theta.sin(),
            );
            g += numerator * (gi * (-0.5 * dt / tau).exp()) / denominator;
        }
        g
    }
}

/// Plane-strain half-plane modulus `E* = 4G(3K + G)/(3K + 4G)` for a complex shear modulus `G`
/// and an elastic bulk modulus `K`.
pub fn plane_strain_modulus(shear: Complex<f64>, bulk_modulus: f64) -> Complex<f64> {
    let k3 = Complex::new(3.0 * bulk_modulus, 0.0);
    shear * 4.0 * (k3 + shear) / (k3 + shear * 4.0)
}

/// Real (elastic) `E* = 4G(3K + G)/(3K + 4G) = E/(1 − ν²)`.
pub fn plane_strain_modulus_real(shear_modulus: f64, bulk_modulus: f64) -> f64 {
    let k3 = 3.0 * bulk_modulus;
    4.0 * shear_modulus * (k3 + shear_modulus) / (k3 + 4.0 * shear_modulus)
}

impl ViscoelasticParams {
    /// Complex plane-strain contact modulus `E*(ω)` of the small-strain limit (`ω` in rad/s).
    pub fn plane_strain_modulus(&self, omega: f64) -> Complex<f64> {
        plane_strain_modulus(self.prony().complex_modulus(omega), self.bulk_modulus)
    }

    /// Relaxed (`ω = 0`, modulus `G∞`) plane-strain contact modulus, real.
    pub fn relaxed_plane_strain_modulus(&self) -> f64 {
        plane_strain_modulus_real(self.long_term_shear_modulus, self.bulk_modulus)
    }
}

/// Westergaard full-contact pressure `p* = π E* h/λ` of an elastic half-plane on `h cos(2πx/λ)`
/// (`e_star` the real plane-strain modulus, e.g. [`ViscoelasticParams::relaxed_plane_strain_modulus`]).
pub fn westergaard_full_contact_pressure(e_star: f64, h: f64, wavelength: f64) -> f64 {
    std::f64::consts::PI * e_star * h / wavelength
}

/// Westergaard contact half-width per period, `a = λ/π · asin(√(p0/p*))` for `0 ≤ p0 < p*`,
/// `λ/2` (full contact) for `p0 ≥ p*`; `0` for `p0 ≤ 0`.
pub fn westergaard_contact_half_width(p0: f64, p_star: f64, wavelength: f64) -> f64 {
    if p0 <= 0.0 {
        0.0
    } else if p0 >= p_star {
        0.5 * wavelength
    } else {
        wavelength / std::f64::consts::PI * (p0 / p_star).sqrt().asin()
    }
}

/// Nominal pressure above which linear viscoelastic steady sliding at `v` stays in full contact,
/// `k h |E*(k v)| / 2` (`k = 2π/λ` in 1/length, `h` amplitude, `v` velocity).
pub fn linear_full_contact_pressure(params: &ViscoelasticParams, k: f64, h: f64, v: f64) -> f64 {
    0.5 * k * h * params.plane_strain_modulus(k * v).norm()
}

/// Linear viscoelastic full-contact friction coefficient `μ = (k h)² Im E*(k v) / (4 p0)`
/// (valid for `p0 ≥` [`linear_full_contact_pressure`]; `k = 2π/λ`, `h` amplitude, `p0` nominal
/// pressure, `v` sliding velocity).
pub fn linear_full_contact_mu(params: &ViscoelasticParams, k: f64, h: f64, p0: f64, v: f64) -> f64 {
    let kh = k * h;
    kh * kh * params.plane_strain_modulus(k * v).im / (4.0 * p0)
}
