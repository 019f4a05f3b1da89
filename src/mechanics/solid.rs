//! Total-Lagrangian finite-strain solid kernel of one volume element, plane strain and 3D, with an
//! optional F-bar treatment of near-incompressibility.
//!
//! **Kinematics.** With local basis functions `R_a`, reference gradients `∇R_a` and control-point
//! displacements `u_a` (component `k < d`), the deformation gradient at a quadrature point is
//!
//! ```text
//! F = I + Σ_a u_a ⊗ ∇R_a,      δF_{ak} = ∂F/∂u_{ak} = e_k ⊗ ∇R_a,      J = det F.
//! ```
//!
//! In plane strain (`d = 2`) `F` is the in-plane 2×2 block and the material sees `F33 = 1`,
//! `F13 = F23 = F31 = F32 = 0` ([`crate::material::embed_plane_strain`]).
//!
//! **Standard displacement formulation** ([`Locking::None`]):
//!
//! ```text
//! R_{ak} = ∫ P_kJ ∂_J R_a dV,      K_{ak,bl} = ∫ ∂_J R_a A_kJlL ∂_L R_b dV,     E = ∫ ψ(F) dV,
//! ```
//!
//! with `P` the first Piola–Kirchhoff stress and `A = ∂P/∂F` the algorithmic tangent of the law
//! (`A[(3i+J, 3k+L)] = ∂P_iJ/∂F_kL`, [`crate::material::Tangent9`]).
//!
//! **F-bar** ([`Locking::FBar`]; de Souza Neto, Perić, Dutko & Owen, *Int. J. Solids Struct.* 33,
//! 1996; de Souza Neto, Perić & Owen, *Computational Methods for Plasticity*, 2008, §15.3) with the
//! element-average Jacobian in the reference configuration:
//!
//! ```text
//! J̄ = ∫ J dV / V,     θ = (J̄/J)^{1/d},     F̄ = θ F     (plane strain: in-plane block, F̄33 = 1).
//! ```
//!
//! The element energy `E = ∫ ψ(F̄) dV` has the gradient `R_a = ∫ P(F̄) : G_a dV` with
//!
//! ```text
//! G_a  = ∂F̄/∂u_a = θ (δF_a + c_a F),          c_a = (j̄_a − j_a)/d,
//! j_a  = ∂ln J/∂u_a  = tr(F⁻¹ δF_a)   → j_{ak} = g_a[k],   g_a = F⁻ᵀ ∇R_a,
//! j̄_a  = ∂ln J̄/∂u_a = ∫ J j_a dV / (J̄ V),
//! ∂j_a/∂u_b  = −tr(F⁻¹δF_b F⁻¹δF_a)       → −g_a[l] g_b[k]   (row ak, column bl),
//! ∂j̄_a/∂u_b  = −j̄_a j̄_b + ∫ J (j_a j_b + ∂j_a/∂u_b) dV / (J̄ V),
//! ∂θ/∂u_b    = θ c_b,
//! ```
//!
//! and the exact tangent `K_ab = ∫ [G_a : A(F̄) : G_b + P(F̄) : ∂G_a/∂u_b] dV`, where
//!
//! ```text
//! P : ∂G_a/∂u_b = θ [ c_b p_a + c_a p_b + (c_a c_b + (∂j̄_a/∂u_b − ∂j_a/∂u_b)/d) (P:F) ],
//! G_a : A : G_b = θ² [ δF_a:A:δF_b + c_b (δF_a:A:F) + c_a (F:A:δF_b) + c_a c_b (F:A:F) ],
//! ```
//!
//! `p_a = P : δF_a`, and `P:F` the contraction with the unbarred (in-plane) `F`. The term with
//! `∂j̄_a/∂u_b` integrates to `Λ ∂j̄_a/∂u_b` with `Λ = ∫ θ (P:F)/d dV`, which the kernel adds after
//! the point loop. `K` couples all points of the element (through `J̄`); being the Hessian of
//! `∫ ψ(F̄) dV` (or of the incremental potential), it is symmetric whenever `A` is. (The original
//! weak form of de Souza Neto et al., `∫ σ(F̄) : ∇ₓη dv`, tests with `δF` instead of `δF̄` and has a
//! non-symmetric tangent; both coincide for homogeneous states.) A homogeneous deformation has `J = J̄`, `F̄ = F`, and `∫_e (j̄_a − j_a) dV = 0`,
//! so F-bar passes the patch test element by element.
//!
//! **History.** Point `q` of the element reads `history_old[q·h..(q+1)·h]` and writes
//! `history_new[q·h..(q+1)·h]` (`h = material.history_len()`); the law is evaluated at `F̄`
//! (F-bar) or `F` (standard). The old history is never modified.
//!
//! **Domain errors.** A non-finite `F`, `det F ≤ 0` at any point, a non-finite or non-positive
//! `J̄`, or a non-physical state reported by the law gives [`KernelError::NonPhysical`]; the outputs
//! are then zeroed, never NaN.
//!
//! **Scratch.** All per-element work arrays live in a [`SolidScratch`]; the `*_with_scratch`
//! methods take one explicitly (one per thread), the plain methods use a thread-local one, so the
//! hot path allocates nothing after the first element.

use nalgebra::{DMatrix, Matrix3};

use super::deformation::{deformation_gradient, det_and_inverse_transpose};
pub use super::kernel_error::{KernelError, Locking};
use super::scratch::with_thread_scratch;
pub use super::scratch::SolidScratch;
use crate::iga::ElementValues;
use crate::material::{Material, MaterialError};

/// What one element pass computes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Output {
    Residual,
    ResidualAndTangent,
    Energy,
}

/// The finite-strain solid kernel of one volume element (see the module documentation).
#[derive(Debug, Clone, Copy)]
pub struct SolidKernel<'m, M: Material + ?Sized> {
    material: &'m M,
    dim: usize,
    locking: Locking,
}

impl<'m, M: Material + ?Sized> SolidKernel<'m, M> {
    /// A kernel for `dim = 2` (plane strain) or `dim = 3`; any other `dim` makes every evaluation
    /// return [`KernelError::Dimension`].
    pub fn new(material: &'m M, dim: usize, locking: Locking) -> Self {
        SolidKernel {
            material,
            dim,
            locking,
        }
    }

    /// The constitutive law.
    pub fn material(&self) -> &'m M {
        self.material
    }
    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }
    /// The locking treatment.
    pub fn locking(&self) -> Locking {
        self.locking
    }
    /// History values per element: `n_points × material.history_len()`.
    pub fn history_len(&self, ev: &ElementValues) -> usize {
        ev.n_points() * self.material.history_len()
    }

    /// At every quadrature point (in the order of `ev`, whose weights give element means), `J = det F`, the Cauchy stress `σ = P(F̄) F̄ᵀ / det F̄`
    /// (3 × 3; plane strain has `F₃₃ = 1` and a `σ₃₃`) and the dissipation rate
    /// ([`Material::dissipation_rate`]) of the state that `history` holds: the law is evaluated
    /// with `Δt = 0`, which returns the stress of a committed step at its own `F` without
    /// advancing the viscous history.
    pub fn cauchy_stresses(
        &self,
        ev: &ElementValues,
        u_local: &[f64],
        history: &[f64],
    ) -> Result<Vec<(f64, Matrix3<f64>, f64)>, KernelError> {
        let dim = self.dim;
        let (nb, nq) = (ev.n_basis(), ev.n_points());
        let hlen = self.material.history_len();
        if u_local.len() != nb * dim || history.len() < nq * hlen {
            return Err(KernelError::Size {
                argument: "u_local or history",
                expected: nb * dim,
                got: u_local.len(),
            });
        }
        let element = ev.element;
        let points = super::deformation::point_deformations(ev, u_local, dim, self.locking)?;
        let mut sink = vec![0.0; hlen];
        let mut out = Vec::with_capacity(nq);
        for (q, point) in points.into_iter().enumerate() {
            let (fb, det) = (point.deformation_gradient, point.jacobian);
            let h = &history[q * hlen..(q + 1) * hlen];
            let p = self
                .material
                .pk1_stress(&fb, 0.0, h, &mut sink)
                .map_err(|source| KernelError::Material {
                    element,
                    point: q,
                    source,
                })?;
            out.push((
                det,
                p * fb.transpose() / fb.determinant(),
                self.material.dissipation_rate(h),
            ));
        }
        Ok(out)
    }

    /// Internal force vector `R_{ak}` (layout `a·dim + k`, overwritten) and the new history.
    pub fn residual(
        &self,
        ev: &ElementValues,
        u_local: &[f64],
        dt: f64,
        history_old: &[f64],
        history_new: &mut [f64],
        residual: &mut [f64],
    ) -> Result<(), KernelError> {
        with_thread_scratch(|s| {
            self.residual_with_scratch(s, ev, u_local, dt, history_old, history_new, residual)
        })
    }

    /// As [`SolidKernel::residual`], plus the tangent `∂R/∂u` (row-major `n_dof × n_dof`,
    /// overwritten).
    #[allow(clippy::too_many_arguments)]
    pub fn residual_and_tangent(
        &self,
        ev: &ElementValues,
        u_local: &[f64],
        dt: f64,
        history_old: &[f64],
        history_new: &mut [f64],
        residual: &mut [f64],
        tangent: &mut [f64],
    ) -> Result<(), KernelError> {
        with_thread_scratch(|s| {
            self.residual_and_tangent_with_scratch(
                s,
                ev,
                u_local,
                dt,
                history_old,
                history_new,
                residual,
                tangent,
            )
        })
    }

    /// Element energy `∫ ψ(F) dV` (standard) or `∫ ψ(F̄) dV` (F-bar); for viscoelastic laws the
    /// incremental potential of the step at fixed old history. Its gradient is the residual.
    pub fn energy(
        &self,
        ev: &ElementValues,
        u_local: &[f64],
        dt: f64,
        history_old: &[f64],
    ) -> Result<f64, KernelError> {
        with_thread_scratch(|s| self.energy_with_scratch(s, ev, u_local, dt, history_old))
    }

    /// [`SolidKernel::residual`] with caller-owned scratch.
    #[allow(clippy::too_many_arguments)]
    pub fn residual_with_scratch(
        &self,
        scratch: &mut SolidScratch,
        ev: &ElementValues,
        u_local: &[f64],
        dt: f64,
        history_old: &[f64],
        history_new: &mut [f64],
        residual: &mut [f64],
    ) -> Result<(), KernelError> {
        self.dispatch(
            scratch,
            ev,
            u_local,
            dt,
            history_old,
            Some(history_new),
            Some(residual),
            None,
            Output::Residual,
        )
        .map(|_| ())
    }

    /// [`SolidKernel::residual_and_tangent`] with caller-owned scratch.
    #[allow(clippy::too_many_arguments)]
    pub fn residual_and_tangent_with_scratch(
        &self,
        scratch: &mut SolidScratch,
        ev: &ElementValues,
        u_local: &[f64],
        dt: f64,
        history_old: &[f64],
        history_new: &mut [f64],
        residual: &mut [f64],
        tangent: &mut [f64],
    ) -> Result<(), KernelError> {
        self.dispatch(
            scratch,
            ev,
            u_local,
            dt,
            history_old,
            Some(history_new),
            Some(residual),
            Some(tangent),
            Output::ResidualAndTangent,
        )
        .map(|_| ())
    }

    /// [`SolidKernel::energy`] with caller-owned scratch.
    pub fn energy_with_scratch(
        &self,
        scratch: &mut SolidScratch,
        ev: &ElementValues,
        u_local: &[f64],
        dt: f64,
        history_old: &[f64],
    ) -> Result<f64, KernelError> {
        self.dispatch(
            scratch,
            ev,
            u_local,
            dt,
            history_old,
            None,
            None,
            None,
            Output::Energy,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn dispatch(
        &self,
        scratch: &mut SolidScratch,
        ev: &ElementValues,
        u_local: &[f64],
        dt: f64,
        history_old: &[f64],
        history_new: Option<&mut [f64]>,
        residual: Option<&mut [f64]>,
        tangent: Option<&mut [f64]>,
        output: Output,
    ) -> Result<f64, KernelError> {
        let dim = self.dim;
        if dim != 2 && dim != 3 {
            return Err(KernelError::Dimension(dim));
        }
        let n_dof = ev.n_basis() * dim;
        let hist = self.history_len(ev);
        let check = |argument: &'static str, got: usize, expected: usize, exact: bool| {
            if (exact && got != expected) || got < expected {
                Err(KernelError::Size {
                    argument,
                    expected,
                    got,
                })
            } else {
                Ok(())
            }
        };
        check("u_local", u_local.len(), n_dof, true)?;
        check("history_old", history_old.len(), hist, false)?;
        if let Some(h) = history_new.as_deref() {
            check("history_new", h.len(), hist, false)?;
        }
        if let Some(r) = residual.as_deref() {
            check("residual", r.len(), n_dof, true)?;
        }
        if let Some(t) = tangent.as_deref() {
            check("tangent", t.len(), n_dof * n_dof, true)?;
        }
        let mut residual = residual;
        let mut tangent = tangent;
        let result = if dim == 2 {
            self.element::<2>(
                scratch,
                ev,
                u_local,
                dt,
                history_old,
                history_new,
                residual.as_deref_mut(),
                tangent.as_deref_mut(),
                output,
            )
        } else {
            self.element::<3>(
                scratch,
                ev,
                u_local,
                dt,
                history_old,
                history_new,
                residual.as_deref_mut(),
                tangent.as_deref_mut(),
                output,
            )
        };
        if result.is_err() {
            if let Some(r) = residual {
                r.fill(0.0);
            }
            if let Some(t) = tangent {
                t.fill(0.0);
            }
        }
        result
    }

    /// The element pass for dimension `D` (see the module documentation for the formulas).
    #[allow(clippy::too_many_arguments)]
    fn element<const D: usize>(
        &self,
        s: &mut SolidScratch,
        ev: &ElementValues,
        u_local: &[f64],
        dt: f64,
        history_old: &[f64],
        history_new: Option<&mut [f64]>,
        mut residual: Option<&mut [f64]>,
        mut tangent: Option<&mut [f64]>,
        output: Output,
    ) -> Result<f64, KernelError> {
        let element = ev.element;
        let nb = ev.n_basis();
        let nq = ev.n_points();
        let n_dof = nb * D;
        let hlen = self.material.history_len();
        s.prepare(nq, nb, n_dof, hlen);
        let fbar = self.locking == Locking::FBar;
        let want_tangent = output == Output::ResidualAndTangent;
        // Large elements (3D, p ≥ 2) assemble the tangent as matrix products over all points,
        // small ones point by point (faster below about 50 DOFs per element).
        let blocked =
            want_tangent && tangent.is_some() && residual.is_some() && n_dof >= BLOCKED_MIN_DOFS;
        if blocked {
            s.prepare_tangent(D, nq, nb, n_dof);
        }
        if let Some(r) = residual.as_deref_mut() {
            r.fill(0.0);
        }
        if let Some(t) = tangent.as_deref_mut() {
            t.fill(0.0);
        }
        let d_f = D as f64;

        // Pass 1: F, J (and for F-bar g_a, J̄, j̄) at every point.
        let mut volume = 0.0;
        let mut deformed_volume = 0.0;
        if fbar {
            s.mean_log_jacobian_derivative.fill(0.0);
        }
        for q in 0..nq {
            let qp = ev.point(q);
            let f = deformation_gradient::<D>(qp.gradients, u_local);
            if !f.iter().all(|x| x.is_finite()) {
                return Err(KernelError::NonPhysical {
                    element,
                    point: q,
                    det_f: f64::NAN,
                });
            }
            let (det, inv_t) = det_and_inverse_transpose::<D>(&f);
            if !(det.is_finite() && det > 0.0) {
                return Err(KernelError::NonPhysical {
                    element,
                    point: q,
                    det_f: det,
                });
            }
            s.deformation_gradients[q] = f;
            s.jacobians[q] = det;
            if fbar {
                volume += qp.weight;
                deformed_volume += qp.weight * det;
                let wj = qp.weight * det;
                for a in 0..nb {
                    let grad = &qp.gradients[a];
                    let mut g = [0.0; 3];
                    for k in 0..D {
                        let mut v = 0.0;
                        for jj in 0..D {
                            v += inv_t[3 * k + jj] * grad[jj];
                        }
                        g[k] = v;
                        s.mean_log_jacobian_derivative[a * D + k] += wj * v;
                    }
                    s.spatial_gradients[q * nb + a] = g;
                }
            }
        }
        let mut mean_jacobian = 1.0;
        if fbar {
            mean_jacobian = deformed_volume / volume;
            if !(mean_jacobian.is_finite() && mean_jacobian > 0.0 && volume > 0.0) {
                return Err(KernelError::NonPhysical {
                    element,
                    point: nq,
                    det_f: mean_jacobian,
                });
            }
            let inv = 1.0 / deformed_volume;
            s.mean_log_jacobian_derivative
                .iter_mut()
                .for_each(|v| *v *= inv);
        }

        // Pass 2: the law at F̄ (or F), residual, tangent terms local to the point.
        let mut energy = 0.0;
        let mut lambda = 0.0;
        let mut history_new = history_new;
        for q in 0..nq {
            let qp = ev.point(q);
            let w = qp.weight;
            let f = s.deformation_gradients[q];
            let theta = if fbar {
                (mean_jacobian / s.jacobians[q]).powf(1.0 / d_f)
            } else {
                1.0
            };
            let mut fb = Matrix3::identity();
            for i in 0..D {
                for jj in 0..D {
                    fb[(i, jj)] = theta * f[3 * i + jj];
                }
            }
            let h_old = &history_old[q * hlen..(q + 1) * hlen];
            let map_err = |e: MaterialError| match e {
                MaterialError::NonPhysical { det_f } => KernelError::NonPhysical {
                    element,
                    point: q,
                    det_f,
                },
                source => KernelError::Material {
                    element,
                    point: q,
                    source,
                },
            };
            // Law evaluation: stress always, tangent and energy when asked.
            let (p, a9, psi) = {
                let h_new: &mut [f64] = match history_new.as_deref_mut() {
                    Some(h) => &mut h[q * hlen..(q + 1) * hlen],
                    None => &mut s.history_sink[..hlen],
                };
                match output {
                    Output::Residual => {
                        let p = self
                            .material
                            .pk1_stress(&fb, dt, h_old, h_new)
                            .map_err(map_err)?;
                        (p, None, 0.0)
                    }
                    Output::ResidualAndTangent => {
                        let r = self
                            .material
                            .evaluate(&fb, dt, h_old, h_new)
                            .map_err(map_err)?;
                        (r.pk1_stress, Some(r.algorithmic_tangent), 0.0)
                    }
                    Output::Energy => {
                        let r = self
                            .material
                            .evaluate(&fb, dt, h_old, h_new)
                            .map_err(map_err)?;
                        (r.pk1_stress, None, r.energy)
                    }
                }
            };
            if !p.iter().all(|x| x.is_finite()) {
                return Err(KernelError::NonPhysical {
                    element,
                    point: q,
                    det_f: s.jacobians[q],
                });
            }
            if output == Output::Energy {
                energy += w * psi;
                continue;
            }
            let residual = match residual.as_deref_mut() {
                Some(r) => r,
                None => continue,
            };

            // P:F with the unbarred in-plane F.
            let mut p_f = 0.0;
            for i in 0..D {
                for jj in 0..D {
                    p_f += p[(i, jj)] * f[3 * i + jj];
                }
            }
            // Residual: w θ (p_a + c_a P:F), p_{ak} = P_kJ ∂_J R_a.
            for a in 0..nb {
                let grad = &qp.gradients[a];
                for k in 0..D {
                    let mut pa = 0.0;
                    for jj in 0..D {
                        pa += p[(k, jj)] * grad[jj];
                    }
                    let idx = a * D + k;
                    if fbar {
                        let c = (s.mean_log_jacobian_derivative[idx]
                            - s.spatial_gradients[q * nb + a][k])
                            / d_f;
                        s.c[idx] = c;
                        residual[idx] += w * theta * (pa + c * p_f);
                        // p_a kept for the tangent in `left`/`right` below.
                        s.left[idx] = pa;
                    } else {
                        residual[idx] += w * pa;
                    }
                }
            }
            let (Some(a9), Some(tan)) = (a9, tangent.as_deref_mut()) else {
                continue;
            };
            debug_assert!(want_tangent);
            // In-plane (or full) tangent block as a plain array, A[(3k+J)][(3l+L)].
            let mut at = [[0.0; 9]; 9];
            for r in 0..9 {
                for c in 0..9 {
                    at[r][c] = a9[(r, c)];
                }
            }
            let scale = w * theta * theta;
            if blocked {
                // D term ∂_J R_a A_kJlL ∂_L R_b: the point's columns of the blocked product
                // K[(a,k),(b,l)] += Σ_(q,L) X_l[(a,k),(q,L)] G[(q,L),b], formed after the last point.
                for a in 0..nb {
                    let grad = &qp.gradients[a];
                    for k in 0..D {
                        for l in 0..D {
                            let x = &mut s.contracted_blocks[l];
                            for ll in 0..D {
                                let mut v = 0.0;
                                for jj in 0..D {
                                    v += grad[jj] * at[3 * k + jj][3 * l + ll];
                                }
                                x[(a * D + k, q * D + ll)] = scale * v;
                            }
                        }
                    }
                }
                for b in 0..nb {
                    let gb = &qp.gradients[b];
                    for ll in 0..D {
                        s.stacked_gradients[(q * D + ll, b)] = gb[ll];
                    }
                }
            } else {
                // D term ∂_J R_a A_kJlL ∂_L R_b, accumulated at the point.
                for a in 0..nb {
                    let grad = &qp.gradients[a];
                    let ct = &mut s.contracted_tangent[a];
                    for k in 0..D {
                        for l in 0..D {
                            for ll in 0..D {
                                let mut v = 0.0;
                                for jj in 0..D {
                                    v += grad[jj] * at[3 * k + jj][3 * l + ll];
                                }
                                ct[9 * k + 3 * l + ll] = scale * v;
                            }
                        }
                    }
                }
                for a in 0..nb {
                    let ct = &s.contracted_tangent[a];
                    for k in 0..D {
                        let row = &mut tan[(a * D + k) * n_dof..(a * D + k + 1) * n_dof];
                        for b in 0..nb {
                            let gb = &qp.gradients[b];
                            for l in 0..D {
                                let mut v = 0.0;
                                for ll in 0..D {
                                    v += ct[9 * k + 3 * l + ll] * gb[ll];
                                }
                                row[b * D + l] += v;
                            }
                        }
                    }
                }
            }
            if !fbar {
                continue;
            }
            // F-bar point terms: (u + ψ/2 c) ⊗ c + c ⊗ (v + ψ/2 c), with
            // u_a = θ² δF_a:A:F + θ p_a, v_b = θ² F:A:δF_b + θ p_b, ψ = θ² F:A:F + θ P:F.
            let mut af = [0.0; 9];
            let mut fa = [0.0; 9];
            for r in 0..9 {
                let (i, jj) = (r / 3, r % 3);
                if i >= D || jj >= D {
                    continue;
                }
                for c in 0..9 {
                    let (m, n) = (c / 3, c % 3);
                    if m >= D || n >= D {
                        continue;
                    }
                    af[r] += at[r][c] * f[c];
                    fa[c] += f[r] * at[r][c];
                }
            }
            let mut faf = 0.0;
            for r in 0..9 {
                faf += f[r] * af[r];
            }
            let t2 = theta * theta;
            let psi_c = t2 * faf + theta * p_f;
            for a in 0..nb {
                let grad = &qp.gradients[a];
                for k in 0..D {
                    let mut sa = 0.0;
                    let mut ta = 0.0;
                    for jj in 0..D {
                        sa += af[3 * k + jj] * grad[jj];
                        ta += fa[3 * k + jj] * grad[jj];
                    }
                    let idx = a * D + k;
                    let pa = s.left[idx];
                    let half = 0.5 * psi_c * s.c[idx];
                    s.left[idx] = w * (t2 * sa + theta * pa + half);
                    s.right[idx] = w * (t2 * ta + theta * pa + half);
                }
            }
            if blocked {
                // Rank-two point terms left ⊗ c + c ⊗ right, summed after the last point.
                for i in 0..n_dof {
                    s.left_columns[(i, q)] = s.left[i];
                    s.c_columns[(i, q)] = s.c[i];
                    s.right_columns[(i, q)] = s.right[i];
                }
            } else {
                for i in 0..n_dof {
                    let (li, ci) = (s.left[i], s.c[i]);
                    let row = &mut tan[i * n_dof..(i + 1) * n_dof];
                    for (j, r) in row.iter_mut().enumerate() {
                        *r += li * s.c[j] + ci * s.right[j];
                    }
                }
            }
            s.rho[q] = w * theta * p_f / d_f;
            lambda += s.rho[q];
        }
        if output == Output::Energy {
            return Ok(energy);
        }
        let (true, Some(tan)) = (want_tangent, tangent) else {
            return Ok(0.0);
        };
        if !blocked {
            if fbar {
                swapped_terms_per_point::<D>(s, ev, tan, lambda, deformed_volume);
            }
            return Ok(0.0);
        }
        // The blocked D term: for each l, Z = X_l G (n_dof × nb) into the columns (b, l).
        for l in 0..D {
            s.contracted_blocks[l].mul_to(&s.stacked_gradients, &mut s.block_product);
            let z = &s.block_product;
            for i in 0..n_dof {
                let row = &mut tan[i * n_dof..(i + 1) * n_dof];
                for b in 0..nb {
                    row[b * D + l] += z[(i, b)];
                }
            }
        }
        if !fbar {
            return Ok(0.0);
        }
        // F-bar rank-two point terms: L Cᵀ + C Rᵀ.
        s.left_columns
            .mul_to(&s.c_columns.transpose(), &mut s.product);
        s.product
            .gemm(1.0, &s.c_columns, &s.right_columns.transpose(), 1.0);
        add_row_major(tan, &s.product, n_dof);

        // Pass 3: swapped products g_a[l] g_b[k] (point terms and ∂j̄/∂u) and Λ (−j̄ ⊗ j̄ + …).
        subtract_mean_term(tan, &s.mean_log_jacobian_derivative, lambda, n_dof);
        // Σ_q ω_q g_q ⊗ g_q (plain) and Σ_q (ρ_q − ω_q) g_q ⊗ g_q with the components swapped,
        // K[(a,k),(b,l)] += U[(a,k),(b,l)] + V[(a,l),(b,k)], as two products M diag(·) Mᵀ.
        for q in 0..nq {
            for a in 0..nb {
                let g = s.spatial_gradients[q * nb + a];
                for k in 0..D {
                    s.spatial_columns[(a * D + k, q)] = g[k];
                }
            }
        }
        let omegas: Vec<f64> = (0..nq)
            .map(|q| lambda * ev.point(q).weight * s.jacobians[q] / deformed_volume)
            .collect();
        s.scaled_columns.copy_from(&s.spatial_columns);
        for (q, w) in omegas.iter().enumerate() {
            s.scaled_columns.column_mut(q).scale_mut(*w);
        }
        s.scaled_columns
            .mul_to(&s.spatial_columns.transpose(), &mut s.product);
        s.scaled_columns.copy_from(&s.spatial_columns);
        for (q, w) in omegas.iter().enumerate() {
            s.scaled_columns.column_mut(q).scale_mut(s.rho[q] - w);
        }
        s.scaled_columns
            .mul_to(&s.spatial_columns.transpose(), &mut s.swapped_product);
        let (u, v) = (&s.product, &s.swapped_product);
        for a in 0..nb {
            for k in 0..D {
                let i = a * D + k;
                let row = &mut tan[i * n_dof..(i + 1) * n_dof];
                for b in 0..nb {
                    for l in 0..D {
                        row[b * D + l] += u[(i, b * D + l)] + v[(a * D + l, b * D + k)];
                    }
                }
            }
        }
        Ok(0.0)
    }
}

/// Elements with at least this many DOFs assemble their tangent as matrix products.
const BLOCKED_MIN_DOFS: usize = 50;

/// `tan −= λ j̄ ⊗ j̄` (row-major `n × n`).
fn subtract_mean_term(tan: &mut [f64], jbar: &[f64], lambda: f64, n: usize) {
    for i in 0..n {
        let row = &mut tan[i * n..(i + 1) * n];
        let li = lambda * jbar[i];
        for (j, r) in row.iter_mut().enumerate() {
            *r -= li * jbar[j];
        }
    }
}

/// The F-bar pass-3 terms point by point: `−λ j̄ ⊗ j̄`, then at every point
/// `ω_q g_a[k] g_b[l] + (ρ_q − ω_q) g_a[l] g_b[k]`.
fn swapped_terms_per_point<const D: usize>(
    s: &SolidScratch,
    ev: &ElementValues,
    tan: &mut [f64],
    lambda: f64,
    deformed_volume: f64,
) {
    let (nb, nq) = (ev.n_basis(), ev.n_points());
    let n_dof = nb * D;
    subtract_mean_term(tan, &s.mean_log_jacobian_derivative, lambda, n_dof);
    for q in 0..nq {
        let qp = ev.point(q);
        let omega = lambda * qp.weight * s.jacobians[q] / deformed_volume;
        let swapped = s.rho[q] - omega;
        let gq = &s.spatial_gradients[q * nb..(q + 1) * nb];
        for a in 0..nb {
            let ga = gq[a];
            for k in 0..D {
                let row = &mut tan[(a * D + k) * n_dof..(a * D + k + 1) * n_dof];
                let plain = omega * ga[k];
                for (b, gb) in gq.iter().enumerate() {
                    for l in 0..D {
                        row[b * D + l] += plain * gb[l] + swapped * ga[l] * gb[k];
                    }
                }
            }
        }
    }
}

/// `tan += m` for a row-major `n × n` array and a (column-major) matrix.
fn add_row_major(tan: &mut [f64], m: &DMatrix<f64>, n: usize) {
    for j in 0..n {
        let col = m.column(j);
        for i in 0..n {
            tan[i * n + j] += col[i];
        }
    }
}
