//! Steady sliding: the generalized-Maxwell history along a material line in the surface frame
//! (docs/theory.md §16).
//!
//! In steady sliding at velocity `v` every field is a function of `ξ = X − v t` (and Y, Z). A
//! material point at `X` has, at `t = 0`, passed through the states found now at `X + v s`,
//! `s > 0`, so each branch stress of [`crate::material::viscoelastic`] is the periodic
//! exponential convolution
//!
//! ```text
//! Q_i(X) = −β_i ∫_X^∞ e^{−(ξ − X)/(v τ_i)} ∂S_iso/∂ξ (ξ) dξ        (S_iso periodic with L).
//! ```
//!
//! On a line of points `x_0 < x_1 < … < x_{n−1}` (period `L`, `x_n = x_0 + L`) with `S_iso`
//! interpolated between neighbours by cubic Hermite polynomials (three-point slopes), the
//! integral over one gap `Δ_k = x_{k+1} − x_k` is exact:
//!
//! ```text
//! Q_k = a_k Q_{k+1} − β ∫_0^{Δ_k} e^{−s/(vτ)} ∂S_iso/∂ξ(x_k + s) ds,     a_k = e^{−Δ_k/(vτ)},
//! ```
//!
//! with the moments `∫_0^1 e^{−r t} t^m dt` (`r = Δ_k/(vτ)`, `m ≤ 2`). For linear
//! interpolation it is `Q_k = a_k Q_{k+1} + β φ_k (S_k − S_{k+1})`, `φ_k = (1 − a_k)/r`: the time
//! integrator a point would see with `Δt = Δ_k/v`, without its bias for branches with
//! `vτ ≪ Δ_k` (the midpoint rule has `e^{−Δt/2τ}` where this has `φ_k`).
//! The periodic closure: one sweep from `Q_n = 0` gives `Q_0 = B`, and `Q_0 = B/(1 − Π_k a_k)`
//! with `Π_k a_k = e^{−L/(vτ)}`; a second sweep from that `Q_0` gives every point.
//!
//! Each point's branch sum splits into the part that depends on its own `S_iso` and the rest,
//! `Σ_i Q_i = H + δ·S_iso` with `δ = Σ_i β_i φ_i`: [`SteadyViscoelastic`] evaluates the stress for
//! given `(H, δ)` with the tangent at fixed `H`, the local part of the steady tangent.

use nalgebra::Matrix3;

use super::viscoelastic::Viscoelastic;
use super::{
    check_step, sym_from_slice, sym_to_slice, Kinematics, Material, MaterialError,
    MaterialResponse, SYM6_ORDER,
};

/// Values per point of the steady inputs `[H (6, symmetric) | δ]`.
pub const STEADY_INPUTS: usize = 7;

/// `g_m(r) = ∫_0^1 e^{−r t} t^m dt` for `m = 0, 1, 2` (`g_0 = (1 − e^{−r})/r`), accurate for
/// every `r ≥ 0`.
fn moments(r: f64) -> [f64; 3] {
    if r < 1.0 {
        // Σ_j (−r)^j / (j! (m + 1 + j)): terms fall like r^j/j!.
        let mut g = [0.0; 3];
        let mut term = 1.0; // (−r)^j / j!
        for j in 0..30 {
            for (m, gm) in g.iter_mut().enumerate() {
                *gm += term / (m + 1 + j) as f64;
            }
            term *= -r / (j + 1) as f64;
        }
        g
    } else {
        let e = (-r).exp();
        [
            (1.0 - e) / r,
            (1.0 - e * (1.0 + r)) / (r * r),
            (2.0 - e * (r * r + 2.0 * r + 2.0)) / (r * r * r),
        ]
    }
}

/// The branch stresses along one periodic line of points for steady sliding at `velocity`.
///
/// `x` are the points' positions along the sliding direction, strictly increasing within one
/// period `length`; `s_iso` their isochoric stresses (6 symmetric components each), interpolated
/// between neighbouring points by periodic cubic Hermite polynomials with three-point slopes.
/// For every point `k` it writes `inputs[k] = [H (6) | δ]` with `Σ_i Q_i = H + δ·S_iso,k`, all
/// scaled by `coupling` (1: the steady state; 0: the relaxed, elastic response); `δ` is the
/// point's own weight for linear interpolation, `Σ_i β_i φ_i`.
pub fn line_history(
    law: &Viscoelastic,
    velocity: f64,
    length: f64,
    coupling: f64,
    x: &[f64],
    s_iso: &[[f64; 6]],
    inputs: &mut [[f64; STEADY_INPUTS]],
) {
    let n = x.len();
    assert!(s_iso.len() == n && inputs.len() == n, "line lengths differ");
    for v in inputs.iter_mut() {
        *v = [0.0; STEADY_INPUTS];
    }
    if n == 0 {
        return;
    }
    let gap = |k: usize| {
        if k + 1 < n {
            x[k + 1] - x[k]
        } else {
            x[0] + length - x[k]
        }
    };
    // Three-point slopes (per unit length) of every component at every point.
    let mut slope = vec![[0.0f64; 6]; n];
    if n >= 3 {
        for k in 0..n {
            let (prev, next) = ((k + n - 1) % n, (k + 1) % n);
            let (db, df) = (gap(prev), gap(k));
            for c in 0..6 {
                let back = (s_iso[k][c] - s_iso[prev][c]) / db;
                let fwd = (s_iso[next][c] - s_iso[k][c]) / df;
                slope[k][c] = (db * fwd + df * back) / (db + df);
            }
        }
    } else {
        // Too few points for slopes: linear interpolation (secant slopes).
        for k in 0..n {
            let next = (k + 1) % n;
            for c in 0..6 {
                slope[k][c] = (s_iso[next][c] - s_iso[k][c]) / gap(k);
            }
        }
    }
    let mut q = vec![[0.0f64; 6]; n];
    let taus = &law.params().relaxation_times;
    for (&beta, &tau) in law.stiffness_ratios().iter().zip(taus) {
        if beta == 0.0 {
            continue;
        }
        let vt = velocity * tau;
        // Q_k = e^{−r} Q_{k+1} − β ∫_0^Δ e^{−s/(vτ)} S'(x_k + s) ds, the integral exact for the
        // cubic: with d = S_{k+1} − S_k and end slopes μ = m·Δ,
        // ∫ = μ_k g0 + 2 g1 (3d − 2μ_k − μ_{k+1}) + 3 g2 (μ_k + μ_{k+1} − 2d).
        let step = |k: usize, next: &[f64; 6]| {
            let dk = gap(k);
            let r = dk / vt;
            let [g0, g1, g2] = moments(r);
            let a = (-r).exp();
            let k1 = (k + 1) % n;
            let mut out = [0.0; 6];
            for c in 0..6 {
                let d = s_iso[k1][c] - s_iso[k][c];
                let (m0, m1) = (slope[k][c] * dk, slope[k1][c] * dk);
                let integral =
                    m0 * g0 + 2.0 * g1 * (3.0 * d - 2.0 * m0 - m1) + 3.0 * g2 * (m0 + m1 - 2.0 * d);
                out[c] = a * next[c] - beta * integral;
            }
            (out, beta * g0)
        };
        // First sweep from Q_n = 0: Q_0 = B; then Q_0 = B/(1 − e^{−L/(vτ)}).
        let mut carry = [0.0; 6];
        for k in (0..n).rev() {
            carry = step(k, &carry).0;
        }
        let closure = -(-length / vt).exp_m1();
        let q0 = carry.map(|b| b / closure);
        // Second sweep from Q_n = Q_0.
        let mut next = q0;
        for k in (0..n).rev() {
            let (qk, local) = step(k, &next);
            q[k] = if k == 0 { q0 } else { qk };
            next = q[k];
            for c in 0..6 {
                inputs[k][c] += coupling * (q[k][c] - local * s_iso[k][c]);
            }
            inputs[k][6] += coupling * local;
        }
    }
}

/// The matrix of the linear map `S_iso ↦ Σ_i Q_i` of [`line_history`] on one line at coupling 1,
/// row-major `n × n`: `Σ_i Q_i,k = Σ_j W_kj S_iso,j`, the same for each of the six components
/// (docs/theory.md §16, the line-coupled tangent). `W` depends on the positions, the period, the
/// law and the velocity only, not on the state; its columns are [`line_history`] applied to unit
/// stresses, six at a time (one per component), so that `W` is the map the residual evaluates.
pub fn line_weights(law: &Viscoelastic, velocity: f64, length: f64, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut w = vec![0.0; n * n];
    let mut s_iso = vec![[0.0f64; 6]; n];
    let mut inputs = vec![[0.0f64; STEADY_INPUTS]; n];
    for first in (0..n).step_by(6) {
        let columns = (n - first).min(6);
        for s in s_iso.iter_mut() {
            *s = [0.0; 6];
        }
        for c in 0..columns {
            s_iso[first + c][c] = 1.0;
        }
        line_history(law, velocity, length, 1.0, x, &s_iso, &mut inputs);
        for (k, v) in inputs.iter().enumerate() {
            for c in 0..columns {
                let j = first + c;
                // Σ_i Q_i = H + δ S_iso, and S_iso,k = [k = j] in component c.
                w[k * n + j] = v[c] + if k == j { v[6] } else { 0.0 };
            }
        }
    }
    w
}

/// The viscoelastic law of a steady-sliding point: the history is the steady input
/// `[H (6) | δ]` of [`line_history`] (read as the "old history"), and the "new history" receives
/// `S_iso(F)` (6 values, then 0). The tangent is taken at fixed `H` and `δ`.
#[derive(Clone, Copy, Debug)]
pub struct SteadyViscoelastic<'a> {
    pub law: &'a Viscoelastic,
}

impl SteadyViscoelastic<'_> {
    fn respond(
        &self,
        f: &Matrix3<f64>,
        inputs: &[f64],
        out: &mut [f64],
        with_tangent: bool,
    ) -> Result<MaterialResponse, MaterialError> {
        check_step(STEADY_INPUTS, 0.0, inputs, out)?;
        let h = sym_from_slice(&inputs[..6]);
        let (response, s_iso) =
            self.law
                .response_with_branch_stress(f, inputs[6], &h, with_tangent)?;
        sym_to_slice(&s_iso, &mut out[..6]);
        out[6] = 0.0;
        Ok(response)
    }
}

impl SteadyViscoelastic<'_> {
    /// `∂S_iso/∂F` of the isochoric equilibrium stress `S_iso = G∞ J^{−2/3} (I − I₁/3 C⁻¹)` at
    /// `f`: `out[c][3k + L] = ∂S_AB/∂F_kL` with `(A, B)` the `c`-th pair of
    /// [`crate::material::SYM6_ORDER`]. With `a = J^{−2/3}`, `g = F⁻ᵀ`:
    ///
    /// ```text
    /// ∂S_AB/∂F_kL = G∞ a [ −⅔ g_kL (δ_AB − I₁/3 C⁻¹_AB) − ⅔ F_kL C⁻¹_AB
    ///                      + I₁/3 (g_kA C⁻¹_LB + g_kB C⁻¹_LA) ],
    /// ```
    ///
    /// from `∂a = −⅔ a g:∂F`, `∂I₁ = 2F:∂F` and `∂C⁻¹ = −(gᵀ ∂F C⁻¹ + (gᵀ ∂F C⁻¹)ᵀ)`.
    pub fn isochoric_stress_tangent(
        &self,
        f: &Matrix3<f64>,
    ) -> Result<[[f64; 9]; 6], MaterialError> {
        let kin = Kinematics::new(f)?;
        let g = &kin.f_inv_t;
        let ci = &kin.c_inv;
        let i1 = kin.c.trace();
        let a = 1.0 / (kin.j.cbrt() * kin.j.cbrt());
        let scale = self.law.params().long_term_shear_modulus * a;
        let mut out = [[0.0; 9]; 6];
        for (c, &(ia, ib)) in SYM6_ORDER.iter().enumerate() {
            let unit = if ia == ib { 1.0 } else { 0.0 };
            let iso = unit - i1 / 3.0 * ci[(ia, ib)];
            for k in 0..3 {
                for l in 0..3 {
                    out[c][3 * k + l] = scale
                        * (-2.0 / 3.0 * g[(k, l)] * iso - 2.0 / 3.0 * f[(k, l)] * ci[(ia, ib)]
                            + i1 / 3.0 * (g[(k, ia)] * ci[(l, ib)] + g[(k, ib)] * ci[(l, ia)]));
                }
            }
        }
        Ok(out)
    }
}

impl Material for SteadyViscoelastic<'_> {
    fn history_len(&self) -> usize {
        STEADY_INPUTS
    }

    fn evaluate(
        &self,
        deformation_gradient: &Matrix3<f64>,
        _dt: f64,
        history_old: &[f64],
        history_new: &mut [f64],
    ) -> Result<MaterialResponse, MaterialError> {
        self.respond(deformation_gradient, history_old, history_new, true)
    }

    fn pk1_stress(
        &self,
        deformation_gradient: &Matrix3<f64>,
        _dt: f64,
        history_old: &[f64],
        history_new: &mut [f64],
    ) -> Result<Matrix3<f64>, MaterialError> {
        self.respond(deformation_gradient, history_old, history_new, false)
            .map(|r| r.pk1_stress)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::ViscoelasticParams;
    use nalgebra::Complex;
    use std::f64::consts::PI;

    fn law(moduli: &[f64], taus: &[f64]) -> Viscoelastic {
        Viscoelastic::new(ViscoelasticParams {
            long_term_shear_modulus: 1.0,
            bulk_modulus: 100.0,
            prony_moduli: moduli.to_vec(),
            relaxation_times: taus.to_vec(),
        })
        .unwrap()
    }

    /// Branch sum on a line sampling `S_11 = cos(kx)` at `n` points (unevenly spaced), against
    /// the exact steady response
    /// `Σ_i β_i Re[(−iωτ_i)/(1 − iωτ_i) e^{ikx}]`, `ω = k v`.
    fn line_error(l: &Viscoelastic, v: f64, n: usize) -> f64 {
        let length = 1.0;
        let k = 2.0 * PI / length;
        let x: Vec<f64> = (0..n)
            .map(|i| (i as f64 + 0.3 + 0.2 * (i % 2) as f64) * length / n as f64)
            .collect();
        let s: Vec<[f64; 6]> = x
            .iter()
            .map(|&x| [(k * x).cos(), 0.0, 0.0, 0.0, 0.0, 0.0])
            .collect();
        let mut inputs = vec![[0.0; STEADY_INPUTS]; n];
        line_history(l, v, length, 1.0, &x, &s, &mut inputs);
        let mut err: f64 = 0.0;
        for (j, &xj) in x.iter().enumerate() {
            let q = inputs[j][0] + inputs[j][6] * s[j][0];
            let mut exact = 0.0;
            for (b, t) in l
                .stiffness_ratios()
                .iter()
                .zip(&l.params().relaxation_times)
            {
                let w = Complex::new(0.0, -k * v * t);
                exact += b * (w / (1.0 + w) * Complex::new(0.0, k * xj).exp()).re;
            }
            err = err.max((q - exact).abs());
        }
        err
    }

    #[test]
    fn line_history_converges_to_the_steady_convolution_at_third_order_or_better() {
        // Branches with vτ from far below to far above the spacing and the period. The cubic
        // with three-point slopes is third-order accurate on an uneven line.
        let l = law(&[2.0, 5.0, 1.0], &[1e-3, 0.05, 30.0]);
        for v in [0.3, 3.0] {
            let (e1, e2) = (line_error(&l, v, 32), line_error(&l, v, 64));
            let order = (e1 / e2).log2();
            println!("v = {v}: errors {e1:.3e} (32 points), {e2:.3e} (64), order {order:.2}");
            assert!(e2 < 2e-4, "v = {v}: error {e2:e}");
            assert!(order > 2.8, "v = {v}: errors {e1:e}, {e2:e}, order {order}");
        }
    }

    #[test]
    fn moments_are_accurate_across_the_series_switch() {
        for r in [1e-12, 1e-3, 0.5, 0.999_999, 1.0, 1.000_001, 3.0, 50.0] {
            let g = moments(r);
            // Midpoint quadrature of ∫_0^1 e^{−rt} t^m dt on 20 000 intervals.
            let n = 20_000;
            for (m, gm) in g.iter().enumerate() {
                let q: f64 = (0..n)
                    .map(|i| {
                        let t = (i as f64 + 0.5) / n as f64;
                        (-r * t).exp() * t.powi(m as i32) / n as f64
                    })
                    .sum();
                assert!(
                    (gm - q).abs() < 1e-6 * q.abs().max(1e-3),
                    "r = {r}, m = {m}: {gm} vs {q}"
                );
            }
        }
    }

    #[test]
    fn line_history_limits_are_relaxed_and_glassy() {
        // vτ ≪ Δ: the branch relaxes completely (Q → 0); vτ ≫ L: it carries β(S − mean S).
        let n = 50;
        let x: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
        let s: Vec<[f64; 6]> = x
            .iter()
            .map(|&x| [0.0, 1.0 + (2.0 * PI * x).sin(), 0.0, 0.0, 0.0, 0.0])
            .collect();
        let mean = s.iter().map(|v| v[1]).sum::<f64>() / n as f64;
        let mut inputs = vec![[0.0; STEADY_INPUTS]; n];
        line_history(&law(&[3.0], &[1e-9]), 1.0, 1.0, 1.0, &x, &s, &mut inputs);
        for (i, s) in inputs.iter().zip(&s) {
            assert!((i[1] + i[6] * s[1]).abs() < 1e-6, "relaxed: {i:?}");
        }
        line_history(&law(&[3.0], &[1e6]), 1.0, 1.0, 1.0, &x, &s, &mut inputs);
        for (i, s) in inputs.iter().zip(&s) {
            let q = i[1] + i[6] * s[1];
            assert!(
                (q - 3.0 * (s[1] - mean)).abs() < 1e-5,
                "glassy: {q} vs {}",
                3.0 * (s[1] - mean)
            );
        }
        // Coupling 0: no branch stress at all.
        line_history(&law(&[3.0], &[0.1]), 1.0, 1.0, 0.0, &x, &s, &mut inputs);
        assert!(inputs.iter().all(|i| i.iter().all(|&v| v == 0.0)));
    }

    #[test]
    fn line_weights_are_the_matrix_of_the_line_history() {
        // An uneven line, three branches from below the spacing to above the period, a random
        // stress in all six components: W·S reproduces Σ_i Q_i = H + δ S of line_history.
        let l = law(&[2.0, 5.0, 1.0], &[1e-3, 0.05, 30.0]);
        let (n, length, v) = (23, 1.3, 0.7);
        let x: Vec<f64> = (0..n)
            .map(|i| (i as f64 + 0.25 * (i % 3) as f64) * length / n as f64)
            .collect();
        let s: Vec<[f64; 6]> = (0..n)
            .map(|k| {
                core::array::from_fn(|c| ((k * 7 + c * 3) as f64 * 0.37).sin() + 0.1 * c as f64)
            })
            .collect();
        let mut inputs = vec![[0.0; STEADY_INPUTS]; n];
        line_history(&l, v, length, 1.0, &x, &s, &mut inputs);
        let w = line_weights(&l, v, length, &x);
        let (mut worst, mut scale) = (0.0f64, 0.0f64);
        for k in 0..n {
            for c in 0..6 {
                let direct = inputs[k][c] + inputs[k][6] * s[k][c];
                let product: f64 = (0..n).map(|j| w[k * n + j] * s[j][c]).sum();
                worst = worst.max((direct - product).abs());
                scale = scale.max(direct.abs());
            }
        }
        assert!(
            worst < 1e-13 * scale,
            "W·S differs from the line history by {worst:e} (values up to {scale:e})"
        );
        // The weights are not those of a point-local law: every point depends on the others.
        assert!((0..n).all(|k| (0..n).filter(|&j| w[k * n + j] != 0.0).count() > n / 2));
    }

    #[test]
    fn isochoric_stress_tangent_matches_finite_differences() {
        let l = law(&[2.0], &[0.1]);
        let m = SteadyViscoelastic { law: &l };
        let f = Matrix3::new(1.1, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.02);
        let s_iso = |f: &Matrix3<f64>| {
            l.response_with_branch_stress(f, 0.0, &Matrix3::zeros(), false)
                .unwrap()
                .1
        };
        let d = m.isochoric_stress_tangent(&f).unwrap();
        let h = 1e-6;
        for kl in 0..9 {
            let (mut fp, mut fm) = (f, f);
            fp[(kl / 3, kl % 3)] += h;
            fm[(kl / 3, kl % 3)] -= h;
            let fd = (s_iso(&fp) - s_iso(&fm)) / (2.0 * h);
            for (c, &(a, b)) in SYM6_ORDER.iter().enumerate() {
                assert!(
                    (fd[(a, b)] - d[c][kl]).abs() < 1e-8,
                    "component {c}, F entry {kl}: {} vs {}",
                    d[c][kl],
                    fd[(a, b)]
                );
            }
        }
    }

    #[test]
    fn steady_point_tangent_matches_finite_differences_at_fixed_inputs() {
        let l = law(&[2.0, 0.5], &[0.1, 1.0]);
        let m = SteadyViscoelastic { law: &l };
        let inputs = [0.1, -0.05, 0.02, 0.01, -0.03, 0.04, 1.7];
        let f = Matrix3::new(1.1, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.02);
        let mut out = [0.0; STEADY_INPUTS];
        let r = m.evaluate(&f, 0.0, &inputs, &mut out).unwrap();
        let h = 1e-6;
        for kl in 0..9 {
            let (k, ll) = (kl / 3, kl % 3);
            let mut fp = f;
            fp[(k, ll)] += h;
            let mut fm = f;
            fm[(k, ll)] -= h;
            let pp = m.pk1_stress(&fp, 0.0, &inputs, &mut out).unwrap();
            let pm = m.pk1_stress(&fm, 0.0, &inputs, &mut out).unwrap();
            for ij in 0..9 {
                let (i, j) = (ij / 3, ij % 3);
                let fd = (pp[(i, j)] - pm[(i, j)]) / (2.0 * h);
                let an = r.algorithmic_tangent[(3 * i + j, 3 * k + ll)];
                assert!(
                    (fd - an).abs() < 1e-6 * (1.0 + an.abs()),
                    "{ij},{kl}: {fd} vs {an}"
                );
            }
        }
        // The stress is S_vol + (1 + δ) S_iso + H, and S_iso is returned.
        let (resp, s_iso) = l
            .response_with_branch_stress(&f, 0.0, &Matrix3::zeros(), false)
            .unwrap();
        let mut out0 = [0.0; STEADY_INPUTS];
        m.evaluate(&f, 0.0, &[0.0; 7], &mut out0).unwrap();
        assert_eq!(sym_from_slice(&out0[..6]), s_iso);
        let p_full = r.pk1_stress;
        let expected = resp.pk1_stress + f * (1.7 * s_iso + sym_from_slice(&inputs[..6]));
        assert!((p_full - expected).norm() < 1e-12 * expected.norm());
    }
}
