//! Mixed displacement–pressure kernel of one volume element (plane strain and 3D): the
//! locking-free treatment of near-incompressibility ([`Locking::Mixed`], docs/theory.md §
//! "Mixed displacement–pressure formulation").
//!
//! **Fields.** Displacements `u = Σ_a R_a u_a` (the NURBS space of the patch, degree `p`,
//! `C^{p−1}`) and a pressure `p = s Σ_m N_m p̂_m` in a spline space whose functions are
//! polynomials on every displacement element (the RVE: degree `p`, `C^{p−1}`, on every other knot,
//! the sub-grid pair of [`crate::iga::PressureSpace::sub_grid`]); `s` is a fixed scale of the
//! pressure unknowns `p̂_m` (the RVE takes `s = G∞/λ`, so that the pressure rows carry the units
//! of the force rows and the Jacobian stays symmetric).
//!
//! **Functional.** The law's energy `ψ(F) = ψ_iso(F) + U(J)` (Neo-Hookean or the incremental
//! potential of Simo's viscoelastic step; `U(J) = K/4 (J² − 1 − 2 ln J)` elastic,
//! [`crate::material::volumetric_energy`]) is replaced by the perturbed-Lagrangian form
//!
//! ```text
//! Π(u, p) = ∫ [ ψ(F) − U(J) + p (J − θ(p)) + U(θ(p)) ] dV,     U'(θ(p)) = p,
//! θ(p) = p/K + √(1 + (p/K)²),      θ'(p) = 1/U''(θ) = 2 / (K (1 + θ⁻²)).
//! ```
//!
//! `∂Π/∂p = J − θ(p)`: the pressure equation enforces `p = U'(J)` weakly, in the pressure space.
//! As `K → ∞`, `θ → 1` and it becomes the incompressibility constraint `∫ q (J − 1) dV = 0`.
//!
//! **Element residual** (`g_a = F⁻ᵀ ∇R_a`, `P` the law's stress at `F`, `φ = U'(J)`):
//!
//! ```text
//! R_{ak} = ∫ [ P_kJ ∂_J R_a + (p − φ) J g_a[k] ] dV,          R_m = s ∫ N_m (J − θ(p)) dV.
//! ```
//!
//! `P − φ J F⁻ᵀ` is the isochoric (and viscous) part of the law, so the law is used unchanged.
//!
//! **Exact tangent** (symmetric whenever the law's `A` is), with `A` the law's tangent:
//!
//! ```text
//! K_{ak,bl} = ∫ [ ∂_J R_a A_kJlL ∂_L R_b
//!               + J ((p − φ − φ' J) g_a[k] g_b[l] − (p − φ) g_a[l] g_b[k]) ] dV,
//! K_{ak,m}  = K_{m,ak} = s ∫ J g_a[k] N_m dV,          K_{mn} = −s² ∫ θ'(p) N_m N_n dV,
//! ```
//!
//! from `∂(J F⁻ᵀ)/∂F : δF_b : δF_a = J (g_a[k] g_b[l] − g_a[l] g_b[k])` and
//! `∂J/∂u_{bl} = J g_b[l]`. The displacement–displacement law term comes from the standard
//! [`SolidKernel`] ([`Locking::None`]); this kernel adds the rest point by point.
//!
//! **Local layout.** The element's unknowns are its `n_u = n_basis·d` displacements (`a·d + k`)
//! followed by its `n_p` pressures; residual `n_u + n_p`, tangent row-major `(n_u + n_p)²`.
//!
//! **Patch test.** A homogeneous deformation with a uniform pressure `p = U'(J)` gives `R_m = 0`
//! (constants are in the pressure space) and the stress of the standard formulation, which passes
//! the patch test.

use nalgebra::Matrix3;

use super::solid::{KernelError, Locking, SolidKernel};
use crate::iga::ElementValues;
use crate::material::{volumetric_energy, Material, MaterialLaw, NeoHookean, Viscoelastic};

/// A law whose volumetric part is `U(J) = K/4 (J² − 1 − 2 ln J)` with an elastic bulk modulus.
pub trait VolumetricSplit {
    /// The bulk modulus `K = U''(1)`.
    fn bulk_modulus(&self) -> f64;
    /// The shear modulus of the law's tangent at the undeformed state over a time step `dt`: the
    /// modulus of the isochoric stiffness that the displacement block of the mixed tangent
    /// carries (the Schur-complement approximation of [`schur_coefficient`] is scaled by it).
    fn step_shear_modulus(&self, dt: f64) -> f64;
}

impl VolumetricSplit for NeoHookean {
    fn bulk_modulus(&self) -> f64 {
        self.params().bulk_modulus
    }
    fn step_shear_modulus(&self, _dt: f64) -> f64 {
        self.params().shear_modulus
    }
}

impl VolumetricSplit for Viscoelastic {
    fn bulk_modulus(&self) -> f64 {
        self.params().bulk_modulus
    }
    /// Simo's step: `G∞ (1 + Σ_i β_i e^{−Δt/(2τ_i)})`, between `G₀ = G∞ (1 + Σ β_i)` (`Δt → 0`)
    /// and `G∞` (`Δt ≫ τ_i`).
    fn step_shear_modulus(&self, dt: f64) -> f64 {
        let p = self.params();
        let delta: f64 = self
            .stiffness_ratios()
            .iter()
            .zip(&p.relaxation_times)
            .map(|(beta, tau)| beta * (-0.5 * dt / tau).exp())
            .sum();
        p.long_term_shear_modulus * (1.0 + delta)
    }
}

impl VolumetricSplit for MaterialLaw {
    fn bulk_modulus(&self) -> f64 {
        match self {
            MaterialLaw::NeoHookean(m) => m.bulk_modulus(),
            MaterialLaw::Viscoelastic(m) => m.bulk_modulus(),
        }
    }
    fn step_shear_modulus(&self, dt: f64) -> f64 {
        match self {
            MaterialLaw::NeoHookean(m) => m.step_shear_modulus(dt),
            MaterialLaw::Viscoelastic(m) => m.step_shear_modulus(dt),
        }
    }
}

/// The coefficient `c = 1/K + 3/(4 G_Δt)` of the Schur-complement approximation
/// `Ŝ = −s² c M` of the mixed saddle point (`M` the pressure mass matrix, `s` the pressure
/// scale; docs/theory.md § "Mixed displacement–pressure formulation", the block
/// preconditioner): `1/K` from the pressure block `−s² ∫ θ'(p) N_m N_n dV` at `p ≪ K`, `3/(4G)` from
/// the divergence of the isochoric stiffness `2G dev ε` on gradient fields. `G_Δt` is the law's
/// [`VolumetricSplit::step_shear_modulus`].
pub fn schur_coefficient<M: VolumetricSplit + ?Sized>(material: &M, dt: f64) -> f64 {
    1.0 / material.bulk_modulus() + 0.75 / material.step_shear_modulus(dt)
}

/// The element block of the Schur-complement approximation `Ŝ_mn = −s² c ∫ N_m N_n dV` of one
/// displacement element (reference volume; `n_p × n_p` row-major, overwritten), with
/// `pressure_basis` as in [`MixedKernel::residual`], `scale = s` and `coefficient = c`
/// ([`schur_coefficient`]).
pub fn schur_mass_block(
    ev: &ElementValues,
    pressure_basis: &[f64],
    n_p: usize,
    scale: f64,
    coefficient: f64,
    out: &mut [f64],
) -> Result<(), KernelError> {
    if pressure_basis.len() != ev.n_points() * n_p {
        return Err(KernelError::Size {
            argument: "pressure_basis (points × pressure functions)",
            expected: ev.n_points() * n_p,
            got: pressure_basis.len(),
        });
    }
    if out.len() != n_p * n_p {
        return Err(KernelError::Size {
            argument: "out (pressure functions squared)",
            expected: n_p * n_p,
            got: out.len(),
        });
    }
    out.fill(0.0);
    let factor = -scale * scale * coefficient;
    for q in 0..ev.n_points() {
        let w = factor * ev.point(q).weight;
        let nq = &pressure_basis[q * n_p..(q + 1) * n_p];
        for (m, nm) in nq.iter().enumerate() {
            let row = &mut out[m * n_p..(m + 1) * n_p];
            for (o, nn) in row.iter_mut().zip(nq) {
                *o += w * nm * nn;
            }
        }
    }
    Ok(())
}

/// `θ(p)` with `U'(θ) = p`, and `θ'(p) = 1/U''(θ)`, for `U = K/4 (J² − 1 − 2 ln J)`.
#[inline]
pub fn dilatation_of_pressure(p: f64, bulk_modulus: f64) -> (f64, f64) {
    let r = p / bulk_modulus;
    // θ = r + √(1 + r²), written as 1/(√(1 + r²) − r) for r < 0 (no cancellation).
    let root = (1.0 + r * r).sqrt();
    let theta = if r >= 0.0 { r + root } else { 1.0 / (root - r) };
    let (_, _, d2u) = volumetric_energy(theta, bulk_modulus);
    (theta, 1.0 / d2u)
}

/// The mixed kernel of one element (see the module documentation).
#[derive(Debug, Clone, Copy)]
pub struct MixedKernel<'m, M: Material + VolumetricSplit + ?Sized> {
    solid: SolidKernel<'m, M>,
    bulk_modulus: f64,
    scale: f64,
}

/// Kinematics of one point: `F` (in-plane block in 2D), `J` and `g_a = F⁻ᵀ ∇R_a`.
struct PointKinematics {
    j: f64,
    g: Vec<[f64; 3]>,
}

impl<'m, M: Material + VolumetricSplit + ?Sized> MixedKernel<'m, M> {
    /// A kernel for `dim = 2` (plane strain) or 3 with pressure scale `s = scale > 0`.
    pub fn new(material: &'m M, dim: usize, scale: f64) -> Self {
        MixedKernel {
            solid: SolidKernel::new(material, dim, Locking::None),
            bulk_modulus: material.bulk_modulus(),
            scale,
        }
    }

    /// The pressure scale `s`.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.solid.dim()
    }

    /// History values per element (as the standard kernel).
    pub fn history_len(&self, ev: &ElementValues) -> usize {
        self.solid.history_len(ev)
    }

    fn check(
        &self,
        ev: &ElementValues,
        pressure_basis: &[f64],
        u_local: &[f64],
        p_local: &[f64],
    ) -> Result<(), KernelError> {
        let d = self.dim();
        if d != 2 && d != 3 {
            return Err(KernelError::Dimension(d));
        }
        if pressure_basis.len() != ev.n_points() * p_local.len() {
            return Err(KernelError::Size {
                argument: "pressure_basis (points × pressure functions)",
                expected: ev.n_points() * p_local.len(),
                got: pressure_basis.len(),
            });
        }
        if u_local.len() != ev.n_basis() * d {
            return Err(KernelError::Size {
                argument: "u_local",
                expected: ev.n_basis() * d,
                got: u_local.len(),
            });
        }
        Ok(())
    }

    /// `J` and `g_a` at point `q`; a non-finite `F` or `J ≤ 0` is [`KernelError::NonPhysical`].
    fn kinematics(
        &self,
        ev: &ElementValues,
        u_local: &[f64],
        q: usize,
    ) -> Result<PointKinematics, KernelError> {
        let d = self.dim();
        let qp = ev.point(q);
        let mut f = Matrix3::<f64>::identity();
        for (a, grad) in qp.gradients.iter().enumerate() {
            for i in 0..d {
                for jj in 0..d {
                    f[(i, jj)] += u_local[a * d + i] * grad[jj];
                }
            }
        }
        let j = f.determinant();
        let inv = f.try_inverse();
        let (true, Some(inv)) = (j.is_finite() && j > 0.0, inv) else {
            return Err(KernelError::NonPhysical {
                element: ev.element,
                point: q,
                det_f: j,
            });
        };
        let g = qp
            .gradients
            .iter()
            .map(|grad| {
                let mut out = [0.0; 3];
                for (k, o) in out.iter_mut().enumerate().take(d) {
                    // (F⁻ᵀ ∇R)_k = Σ_J F⁻¹_Jk ∂_J R
                    *o = (0..d).map(|jj| inv[(jj, k)] * grad[jj]).sum();
                }
                out
            })
            .collect();
        Ok(PointKinematics { j, g })
    }

    /// The pressure `p = s Σ_m N_m p̂_m` at point `q`.
    fn pressure(&self, pressure_basis: &[f64], p_local: &[f64], q: usize) -> f64 {
        let np = p_local.len();
        let n = &pressure_basis[q * np..(q + 1) * np];
        self.scale * n.iter().zip(p_local).map(|(a, b)| a * b).sum::<f64>()
    }

    /// The element residual (`n_u + n_p`, overwritten) and the new history. `pressure_basis`
    /// holds the values of the element's `n_p = p_local.len()` pressure functions at the
    /// quadrature points of `ev` (`[q · n_p + m]`, [`crate::iga::PressureSpace::element`]).
    #[allow(clippy::too_many_arguments)]
    pub fn residual(
        &self,
        ev: &ElementValues,
        pressure_basis: &[f64],
        u_local: &[f64],
        p_local: &[f64],
        dt: f64,
        history_old: &[f64],
        history_new: &mut [f64],
        residual: &mut [f64],
    ) -> Result<(), KernelError> {
        self.evaluate(
            ev,
            pressure_basis,
            u_local,
            p_local,
            dt,
            history_old,
            history_new,
            residual,
            None,
        )
    }

    /// [`Self::residual`] and the tangent (row-major `(n_u + n_p)²`, overwritten).
    #[allow(clippy::too_many_arguments)]
    pub fn residual_and_tangent(
        &self,
        ev: &ElementValues,
        pressure_basis: &[f64],
        u_local: &[f64],
        p_local: &[f64],
        dt: f64,
        history_old: &[f64],
        history_new: &mut [f64],
        residual: &mut [f64],
        tangent: &mut [f64],
    ) -> Result<(), KernelError> {
        self.evaluate(
            ev,
            pressure_basis,
            u_local,
            p_local,
            dt,
            history_old,
            history_new,
            residual,
            Some(tangent),
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        ev: &ElementValues,
        pressure_basis: &[f64],
        u_local: &[f64],
        p_local: &[f64],
        dt: f64,
        history_old: &[f64],
        history_new: &mut [f64],
        residual: &mut [f64],
        tangent: Option<&mut [f64]>,
    ) -> Result<(), KernelError> {
        self.check(ev, pressure_basis, u_local, p_local)?;
        let d = self.dim();
        let (nu, np) = (ev.n_basis() * d, p_local.len());
        let n = nu + np;
        if residual.len() != n {
            return Err(KernelError::Size {
                argument: "residual",
                expected: n,
                got: residual.len(),
            });
        }
        let mut ru = vec![0.0; nu];
        let mut kuu = Vec::new();
        match &tangent {
            Some(t) => {
                if t.len() != n * n {
                    return Err(KernelError::Size {
                        argument: "tangent",
                        expected: n * n,
                        got: t.len(),
                    });
                }
                kuu = vec![0.0; nu * nu];
                self.solid.residual_and_tangent(
                    ev,
                    u_local,
                    dt,
                    history_old,
                    history_new,
                    &mut ru,
                    &mut kuu,
                )?
            }
            None => self
                .solid
                .residual(ev, u_local, dt, history_old, history_new, &mut ru)?,
        }
        residual.fill(0.0);
        residual[..nu].copy_from_slice(&ru);
        let mut tangent = tangent;
        if let Some(t) = tangent.as_deref_mut() {
            t.fill(0.0);
            for r in 0..nu {
                t[r * n..r * n + nu].copy_from_slice(&kuu[r * nu..(r + 1) * nu]);
            }
        }
        let (k, s) = (self.bulk_modulus, self.scale);
        let nb = ev.n_basis();
        for q in 0..ev.n_points() {
            let w = ev.point(q).weight;
            let pk = self.kinematics(ev, u_local, q)?;
            let j = pk.j;
            let p = self.pressure(pressure_basis, p_local, q);
            let (_, phi, dphi) = volumetric_energy(j, k);
            let (theta, dtheta) = dilatation_of_pressure(p, k);
            let nq = &pressure_basis[q * np..(q + 1) * np];
            for a in 0..nb {
                for c in 0..d {
                    residual[a * d + c] += w * (p - phi) * j * pk.g[a][c];
                }
            }
            for (m, nm) in nq.iter().enumerate() {
                residual[nu + m] += w * s * nm * (j - theta);
            }
            let Some(t) = tangent.as_deref_mut() else {
                continue;
            };
            let plain = w * j * (p - phi - dphi * j);
            let swapped = w * j * (p - phi);
            for a in 0..nb {
                let ga = pk.g[a];
                for c in 0..d {
                    let row = &mut t[(a * d + c) * n..(a * d + c + 1) * n];
                    for (b, gb) in pk.g.iter().enumerate() {
                        for l in 0..d {
                            row[b * d + l] += plain * ga[c] * gb[l] - swapped * ga[l] * gb[c];
                        }
                    }
                    for (m, nm) in nq.iter().enumerate() {
                        row[nu + m] += w * s * j * ga[c] * nm;
                    }
                }
            }
            for (m, nm) in nq.iter().enumerate() {
                let row = &mut t[(nu + m) * n..(nu + m + 1) * n];
                for (b, gb) in pk.g.iter().enumerate() {
                    for l in 0..d {
                        row[b * d + l] += w * s * j * nm * gb[l];
                    }
                }
                for (mm, nn) in nq.iter().enumerate() {
                    row[nu + mm] -= w * s * s * dtheta * nm * nn;
                }
            }
        }
        Ok(())
    }

    /// The element value of `Π` (its gradient is the residual): the law's energy (or incremental
    /// potential) with `U(J)` replaced by `p (J − θ) + U(θ)`.
    pub fn energy(
        &self,
        ev: &ElementValues,
        pressure_basis: &[f64],
        u_local: &[f64],
        p_local: &[f64],
        dt: f64,
        history_old: &[f64],
    ) -> Result<f64, KernelError> {
        self.check(ev, pressure_basis, u_local, p_local)?;
        let mut e = self.solid.energy(ev, u_local, dt, history_old)?;
        let k = self.bulk_modulus;
        for q in 0..ev.n_points() {
            let w = ev.point(q).weight;
            let j = self.kinematics(ev, u_local, q)?.j;
            let p = self.pressure(pressure_basis, p_local, q);
            let (theta, _) = dilatation_of_pressure(p, k);
            let (u_j, _, _) = volumetric_energy(j, k);
            let (u_theta, _, _) = volumetric_energy(theta, k);
            e += w * (-u_j + p * (j - theta) + u_theta);
        }
        Ok(e)
    }

    /// At every quadrature point `(J, σ, D)` as [`SolidKernel::cauchy_stresses`], with the
    /// volumetric stress of the law replaced by the independent pressure:
    /// `σ = σ_law + (p − U'(J)) I`.
    pub fn cauchy_stresses(
        &self,
        ev: &ElementValues,
        pressure_basis: &[f64],
        u_local: &[f64],
        p_local: &[f64],
        history: &[f64],
    ) -> Result<Vec<(f64, Matrix3<f64>, f64)>, KernelError> {
        self.check(ev, pressure_basis, u_local, p_local)?;
        let mut out = self.solid.cauchy_stresses(ev, u_local, history)?;
        let d = self.dim();
        for (q, (j, sigma, _)) in out.iter_mut().enumerate() {
            let p = self.pressure(pressure_basis, p_local, q);
            let (_, phi, _) = volumetric_energy(*j, self.bulk_modulus);
            for i in 0..d {
                sigma[(i, i)] += p - phi;
            }
            if d == 2 {
                // Plane strain: σ33 carries the same volumetric part.
                sigma[(2, 2)] += p - phi;
            }
        }
        Ok(out)
    }
}
