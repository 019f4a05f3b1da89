//! Tests of the analytic theories: limits, closed forms, quadrature convergence.

use std::f64::consts::PI;

use super::klueppel_heinrich::{
    filling_pressure, height_difference_variance, penetration, uniaxial_modulus,
};
use super::persson::{contact_fraction, Angular};
use super::special::{erf, normal_partial_moment};
use super::*;
use crate::material::prony::{plane_strain_modulus_real, westergaard_full_contact_pressure};
use crate::material::ViscoelasticParams;
use crate::roughness::{SelfAffine, Spectrum};

/// A tread-like compound: 8 branches one decade apart, G0/G∞ ≈ 300, K/G∞ = 500.
fn tread() -> ViscoelasticParams {
    ViscoelasticParams {
        long_term_shear_modulus: 1.0,
        bulk_modulus: 500.0,
        prony_moduli: vec![100.0, 80.0, 50.0, 30.0, 20.0, 12.0, 6.0, 3.0],
        relaxation_times: (0..8).map(|i| 1e-9 * 10f64.powi(i)).collect(),
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn velocities() -> Vec<f64> {
    (0..13)
        .map(|i| 1e-6 * 10f64.powf(0.75 * i as f64))
        .collect()
}

#[test]
fn full_contact_1d_persson_is_the_linear_sum_over_harmonics() {
    let rubber = tread();
    let harmonics = [
        (2.0 * PI / 1e-2, 2e-4),
        (2.0 * PI / 3e-3, 5e-5),
        (2.0 * PI / 1e-3, 1.5e-5),
        (2.0 * PI / 3e-4, 4e-6),
    ];
    let spectrum = Spectrum::harmonics(&harmonics, 0.8);
    let scales = spectrum.scales(10f64.sqrt()).unwrap();
    let nodes = spectrum.nodes(10f64.sqrt()).unwrap();
    let p0 = 0.3;
    let v = velocities();
    let curve = persson_1d(
        &rubber,
        &spectrum,
        &nodes,
        &scales,
        p0,
        &v,
        ContactArea::Full,
    );
    for (i, &vi) in v.iter().enumerate() {
        // Σ (k h)² Im E*(k v)/(4 p0), written out from the plane-strain modulus.
        let sum: f64 = harmonics
            .iter()
            .map(|&(k, h)| (k * h).powi(2) * rubber.plane_strain_modulus(k * vi).im / (4.0 * p0))
            .sum();
        assert!(
            rel(curve.mu[i], sum) < 1e-6,
            "v = {vi:e}: {} vs {sum}",
            curve.mu[i]
        );
        let parts: f64 = harmonic_sum(&rubber, &harmonics, p0, vi).iter().sum();
        assert!(rel(parts, sum) < 1e-12);
        assert_eq!(curve.contact_area[i], 1.0);
    }
}

#[test]
fn one_elastic_sinusoid_has_the_contact_area_erf_of_p0_over_p_star() {
    let rubber = ViscoelasticParams {
        long_term_shear_modulus: 1.0,
        bulk_modulus: 100.0,
        prony_moduli: vec![],
        relaxation_times: vec![],
    };
    let (lambda, h) = (1.0, 0.02);
    let spectrum = Spectrum::harmonics(&[(2.0 * PI / lambda, h)], 0.8);
    let nodes = spectrum.nodes(2.0).unwrap();
    let p_star =
        westergaard_full_contact_pressure(plane_strain_modulus_real(1.0, 100.0), h, lambda);
    for p0 in [0.01, 0.05, 0.2] {
        let scales = spectrum.scales(2.0).unwrap();
        let c = persson_1d(
            &rubber,
            &spectrum,
            &nodes,
            &scales,
            p0,
            &[1.0],
            ContactArea::Persson,
        );
        assert!(rel(c.contact_area[0], erf(p0 / p_star)) < 1e-12);
        assert_eq!(c.mu[0], 0.0, "no hysteresis without branches");
    }
}

#[test]
fn azimuthal_integrals_match_the_single_maxwell_closed_form() {
    // Incompressible limit, one branch: Im E* = 4 G1 ωτ/(1 + ω²τ²), so
    // A = 16 G1 ∫_0^{π/2} a cos²φ/(1 + a² cos²φ) dφ = 8π G1 (1 − 1/√(1 + a²))/a, a = ωτ.
    let rubber = ViscoelasticParams {
        long_term_shear_modulus: 1.0,
        bulk_modulus: 1e12,
        prony_moduli: vec![5.0],
        relaxation_times: vec![0.01],
    };
    let angular = Angular::new();
    for a in [1e-3, 0.1, 1.0, 30.0, 1e4] {
        let (got, _) = angular.integrals(|w| rubber.plane_strain_modulus(w), a / 0.01);
        let expected = 8.0 * PI * 5.0 * (1.0 - 1.0 / (1.0 + a * a).sqrt()) / a;
        assert!(rel(got, expected) < 1e-9, "a = {a}: {got} vs {expected}");
    }
    // Constant modulus: B = 2π |E|².
    let (_, b) = angular.integrals(|_| nalgebra::Complex::new(3.0, 0.5), 1.0);
    assert!(rel(b, 2.0 * PI * 9.25) < 1e-13);
}

#[test]
fn panel_quadrature_of_the_self_affine_spectrum_has_converged() {
    // 1D full contact against a trapezoid rule in ln q with 20000 points per segment.
    let rubber = tread();
    let s = SelfAffine::with_rms(0.8, 1e2, 1e3, 1e5, 1e-5);
    let spectrum = Spectrum::SelfAffine(s);
    let nodes = spectrum.nodes(10f64.sqrt()).unwrap();
    let scales = spectrum.scales(10f64.sqrt()).unwrap();
    let p0 = 0.5;
    for v in [1e-4, 1e-1, 1e2] {
        let mu = persson_1d(
            &rubber,
            &spectrum,
            &nodes,
            &scales,
            p0,
            &[v],
            ContactArea::Full,
        )
        .mu[0];
        let mut trapezoid = 0.0;
        for (a, b) in [(1e2f64, 1e3f64), (1e3, 1e5)] {
            let n = 20000;
            let h = (b / a).ln() / n as f64;
            for j in 0..=n {
                // (min: a rounded-up last point would fall beyond the cut-off, where C1D = 0.)
                let q = (a * (j as f64 * h).exp()).min(b);
                let w = if j == 0 || j == n { 0.5 } else { 1.0 };
                // C1D is continuous at q0, its slope is not: q0 ends one segment, starts the next.
                let c = s.c1d(q);
                trapezoid += w * h * q * q * q * c * rubber.plane_strain_modulus(q * v).im / p0;
            }
        }
        assert!(rel(mu, trapezoid) < 1e-8, "v = {v}: {mu} vs {trapezoid}");
    }
}

#[test]
fn persson_tends_to_full_contact_at_high_pressure_and_loses_area_at_low() {
    let rubber = tread();
    let spectrum = Spectrum::SelfAffine(SelfAffine::with_rms(0.8, 1e3, 1e3, 1e5, 2e-5));
    let nodes = spectrum.nodes(10f64.sqrt()).unwrap();
    let scales = spectrum.scales(10f64.sqrt()).unwrap();
    let v = [1e-2];
    for (dim, persson) in [
        (1, persson_1d as fn(_, _, _, _, _, _, _) -> FrictionCurve),
        (2, persson_2d),
    ] {
        let full = persson(
            &rubber,
            &spectrum,
            &nodes,
            &scales,
            1e4,
            &v,
            ContactArea::Full,
        );
        let high = persson(
            &rubber,
            &spectrum,
            &nodes,
            &scales,
            1e4,
            &v,
            ContactArea::Persson,
        );
        assert!(
            high.mu[0] / full.mu[0] > 0.999,
            "{dim}D: {}",
            high.mu[0] / full.mu[0]
        );
        let low = persson(
            &rubber,
            &spectrum,
            &nodes,
            &scales,
            1e-2,
            &v,
            ContactArea::Persson,
        );
        let low_full = persson(
            &rubber,
            &spectrum,
            &nodes,
            &scales,
            1e-2,
            &v,
            ContactArea::Full,
        );
        assert!(
            low.contact_area[0] < 0.5 && low.mu[0] < low_full.mu[0],
            "{dim}D"
        );
        // Per-scale contributions add up to μ, every scale contributes.
        let sum: f64 = low.per_scale[0].iter().sum();
        assert!(rel(sum, low.mu[0]) < 1e-14);
        assert!(low.per_scale[0].iter().all(|&m| m > 0.0));
    }
    assert_eq!(contact_fraction(0.0), 1.0);
}

#[test]
fn klueppel_heinrich_solves_its_load_balance_and_reduces_to_the_one_sinusoid_formula() {
    let rubber = tread();
    let (sigma, lowest, modulus) = (1e-4, 2.0 * PI / 1e-2, 10.0);
    let eta = (lowest / (2.0 * PI)).powi(2);
    let radius = 1.0 / (2f64.sqrt() * sigma * lowest * lowest);
    let mut last_depth = 0.0;
    for p0 in [0.01, 0.1, 1.0, 10.0] {
        let pen = penetration(p0, modulus, sigma, lowest);
        let load = 4.0 / 3.0
            * eta
            * modulus
            * radius.sqrt()
            * sigma.powf(1.5)
            * normal_partial_moment(1.5, pen.separation);
        assert!(rel(load, p0) < 1e-10, "p0 = {p0}: load {load}");
        assert!(
            pen.depth > last_depth,
            "the rubber sinks deeper under more pressure"
        );
        last_depth = pen.depth;
    }
    // One sinusoid: μ = k h² E''(kv)/(4 σ0 ⟨z_p⟩).
    let (k, h, p0, v) = (2.0 * PI / 1e-2, 1e-4 * 2f64.sqrt(), 0.2, 0.3);
    let spectrum = Spectrum::harmonics(&[(k, h)], 0.8);
    let nodes = spectrum.nodes(2.0).unwrap();
    let scales = spectrum.scales(2.0).unwrap();
    let kh = klueppel_heinrich(&rubber, &spectrum, &nodes, &scales, p0, &[v]);
    let (curve, depth) = (kh.curve, kh.depth);
    let expected = k * h * h * uniaxial_modulus(&rubber, k * v).im / (4.0 * p0 * depth[0]);
    assert!(rel(curve.mu[0], expected) < 1e-12);
    // Incompressible limit of the uniaxial modulus: 3G.
    let hard = ViscoelasticParams {
        bulk_modulus: 1e12,
        ..tread()
    };
    let g = hard.prony().complex_modulus(1e5);
    assert!((uniaxial_modulus(&hard, 1e5) - g * 3.0).norm() < 1e-9 * g.norm());
}

/// The tread case of docs/multiscale/theories.md: scenes/multiscale/tread.toml.
fn tread_scene() -> super::scene::TheoryScene {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/multiscale/tread.toml");
    super::scene::TheoryScene::from_file(&path).expect("tread.toml")
}

/// Brute-force Persson integral `(μ, P at q1)` of the densities `density(q) = (m, g)` (per `dq`:
/// `μ = ∫ m P(G) dq`, `G(q) = ∫_{qL}^q g dq'`) on `[lowest, highest]` (a kink of the spectrum
/// only at `lowest`): composite Gauss–Legendre of `n` points, on `[qL(1 + 1e-13), 1.1 qL]` in
/// `u = ln(q − qL)` with panels of `1/refine` in `u`, above in `ln q` with `25·refine` panels
/// per decade; `G` at every point is the sum of the panels below plus an `n`-point rule of its
/// own on `[panel start, point]` (no midpoint rule, no interpolation).
fn persson_reference(
    lowest: f64,
    highest: f64,
    n: usize,
    refine: usize,
    density: impl Fn(f64) -> (f64, f64),
) -> (f64, f64) {
    let gauss = crate::iga::quadrature::GaussLegendre::new(n).unwrap();
    // Panels (t_a, t_b, shifted): q = qL + e^t if shifted, q = e^t otherwise; dq = e^t dt.
    let mut panels = Vec::new();
    let (u0, u1) = ((1e-13 * lowest).ln(), (0.1 * lowest).ln());
    let k = ((u1 - u0) * refine as f64).ceil() as usize;
    for i in 0..k {
        let h = (u1 - u0) / k as f64;
        panels.push((u0 + i as f64 * h, u0 + (i + 1) as f64 * h, true));
    }
    let (l0, l1) = ((1.1 * lowest).ln(), highest.ln());
    let k = ((l1 - l0) / std::f64::consts::LN_10 * 25.0 * refine as f64).ceil() as usize;
    for i in 0..k {
        let h = (l1 - l0) / k as f64;
        panels.push((l0 + i as f64 * h, l0 + (i + 1) as f64 * h, false));
    }
    let q_of = |t: f64, shifted: bool| if shifted { lowest + t.exp() } else { t.exp() };
    let (mut mu, mut g_below) = (0.0, 0.0);
    for &(a, b, shifted) in &panels {
        let rule = |lo: f64, hi: f64| {
            gauss.points.iter().zip(&gauss.weights).map(move |(x, w)| {
                let t = lo + 0.5 * (hi - lo) * (1.0 + x);
                (t, 0.5 * (hi - lo) * w * t.exp())
            })
        };
        for (t, w) in rule(a, b) {
            let g_at: f64 = rule(a, t)
                .map(|(s, ws)| ws * density(q_of(s, shifted)).1)
                .sum();
            mu += w * density(q_of(t, shifted)).0 * contact_fraction(g_below + g_at);
        }
        g_below += rule(a, b)
            .map(|(t, w)| w * density(q_of(t, shifted)).1)
            .sum::<f64>();
    }
    (mu, contact_fraction(g_below))
}

/// The tread case's spectrum (no plateau: its one kink is at `q_L`), rubber, pressure, scales.
fn tread_case() -> (
    super::scene::TheoryScene,
    SelfAffine,
    f64,
    Vec<crate::roughness::SpectralNode>,
    Vec<crate::roughness::Scale>,
) {
    let scene = tread_scene();
    let Spectrum::SelfAffine(s) = scene.spectrum else {
        panic!("self-affine")
    };
    assert!(s.roll_off <= s.lowest * (1.0 + 1e-12), "no plateau");
    let p0 = scene.multiscale.pressure.unwrap();
    let ratio = scene.multiscale.wavelength_ratio.unwrap();
    let nodes = scene.spectrum.nodes(ratio).unwrap();
    let scales = scene.spectrum.scales(ratio).unwrap();
    (scene, s, p0, nodes, scales)
}

/// The decades of speed 1e-4 … 1e4 (mm/s).
fn decades() -> Vec<f64> {
    (0..=8).map(|i| 1e-4 * 10f64.powi(i)).collect()
}

#[test]
fn persson_1d_with_contact_area_matches_a_converged_reference_integral_on_the_tread_case() {
    let (scene, s, p0, nodes, scales) = tread_case();
    let rubber = &scene.rubber;
    let density = |v: f64| {
        move |q: f64| {
            let e = rubber.plane_strain_modulus(q * v);
            let q2c = q * q * s.c1d(q);
            (q2c * e.im / p0, q2c * e.norm_sqr() / (4.0 * p0 * p0))
        }
    };
    let v = decades();
    let curve = persson_1d(
        rubber,
        &scene.spectrum,
        &nodes,
        &scales,
        p0,
        &v,
        ContactArea::Persson,
    );
    for (i, &vi) in v.iter().enumerate() {
        let (reference, area) = persson_reference(s.lowest, s.cut_off, 12, 4, density(vi));
        // The reference has converged: half its panels give the same to 1e-8.
        let (coarse, _) = persson_reference(s.lowest, s.cut_off, 12, 2, density(vi));
        assert!(
            rel(coarse, reference) < 1e-8,
            "v = {vi:e}: {coarse} vs {reference}"
        );
        eprintln!(
            "v = {vi:e}: μ = {:.10e}, reference {reference:.10e}, relative error {:.1e}",
            curve.mu[i],
            rel(curve.mu[i], reference)
        );
        assert!(
            rel(curve.mu[i], reference) < 1e-6,
            "v = {vi:e}: μ = {} vs reference {reference}",
            curve.mu[i]
        );
        assert!(rel(curve.contact_area[i], area) < 1e-9);
    }
}

#[test]
fn persson_2d_with_contact_area_matches_a_converged_reference_integral_on_the_tread_case() {
    let (scene, s, p0, nodes, scales) = tread_case();
    let rubber = &scene.rubber;
    let angular = Angular::new();
    let density = |v: f64| {
        let angular = &angular;
        move |q: f64| {
            let (a, b) = angular.integrals(|w| rubber.plane_strain_modulus(w), q * v);
            let q3c = q * q * q * s.c2d(q);
            (0.5 * q3c * a / p0, q3c * b / (8.0 * p0 * p0))
        }
    };
    let v = decades();
    let curve = persson_2d(
        rubber,
        &scene.spectrum,
        &nodes,
        &scales,
        p0,
        &v,
        ContactArea::Persson,
    );
    for (i, &vi) in v.iter().enumerate() {
        let (reference, area) = persson_reference(s.lowest, s.cut_off, 10, 2, density(vi));
        if i == v.len() - 1 {
            // Converged where P(q) is steepest: twice the panels give the same to 1e-8.
            let (fine, _) = persson_reference(s.lowest, s.cut_off, 10, 4, density(vi));
            assert!(rel(fine, reference) < 1e-8, "{fine} vs {reference}");
        }
        eprintln!(
            "v = {vi:e}: μ = {:.10e}, reference {reference:.10e}, relative error {:.1e}",
            curve.mu[i],
            rel(curve.mu[i], reference)
        );
        assert!(
            rel(curve.mu[i], reference) < 1e-6,
            "v = {vi:e}: μ = {} vs reference {reference}",
            curve.mu[i]
        );
        assert!(rel(curve.contact_area[i], area) < 1e-9);
    }
}

#[test]
fn height_difference_variance_of_a_harmonic_and_of_a_self_affine_spectrum() {
    // h cos kx: C_z(λ) = h² (1 − cos kλ).
    let (k, h) = (3.0, 0.2);
    let one = Spectrum::harmonics(&[(k, h)], 0.8);
    for lambda in [0.1, 1.0, PI / k, 5.0] {
        let c = height_difference_variance(&one, lambda);
        assert!((c - h * h * (1.0 - (k * lambda).cos())).abs() < 1e-14);
    }
    // Self-affine: C_z → λ² ⟨z'²⟩ for λ q1 ≪ 1 (⟨z'²⟩ = 2 ∫ q² C1D dq in closed form).
    let s = SelfAffine::with_rms(0.8, 1.0, 2.0, 100.0, 0.1);
    let spectrum = Spectrum::SelfAffine(s);
    let slope2 = s.band_slope_variance(1.0, 100.0);
    let lambda = 1e-4;
    let c = height_difference_variance(&spectrum, lambda);
    assert!(
        rel(c, lambda * lambda * slope2) < 1e-5,
        "{c} vs {}",
        lambda * lambda * slope2
    );
    // Against a trapezoid rule in q with 2·10⁶ intervals at λ = 0.7.
    let lambda = 0.7;
    let n = 2_000_000;
    let dq = 99.0 / n as f64;
    let trapezoid: f64 = (0..=n)
        .map(|j| {
            let q = (1.0 + j as f64 * dq).min(100.0);
            let w = if j == 0 || j == n { 0.5 } else { 1.0 };
            w * dq * 4.0 * (1.0 - (q * lambda).cos()) * s.c1d(q)
        })
        .sum();
    let c = height_difference_variance(&spectrum, lambda);
    assert!(rel(c, trapezoid) < 1e-7, "{c} vs {trapezoid}");
}

#[test]
fn klueppel_heinrich_cut_off_is_where_the_contact_pressure_fills_the_roughness() {
    let (scene, _, p0, nodes, scales) = tread_case();
    let (rubber, spectrum) = (&scene.rubber, &scene.spectrum);
    let v = decades();
    let kh = klueppel_heinrich(rubber, spectrum, &nodes, &scales, p0, &v);
    let (lowest, highest) = (spectrum.lowest(), spectrum.highest());
    for (i, &vi) in v.iter().enumerate() {
        let q_max = kh.cut_off[i];
        let mean_pressure = p0 / kh.curve.contact_area[i];
        assert!(
            q_max > lowest && q_max < highest,
            "v = {vi:e}: active, inside the spectrum"
        );
        let p_star = filling_pressure(rubber, spectrum, q_max, vi);
        assert!(
            rel(p_star, mean_pressure) < 1e-9,
            "v = {vi:e}: {p_star} vs {mean_pressure}"
        );
        // Below q_max the contact pressure fills the roughness, above it does not.
        assert!(filling_pressure(rubber, spectrum, 0.99 * q_max, vi) < mean_pressure);
        assert!(filling_pressure(rubber, spectrum, 1.01 * q_max, vi) > mean_pressure);
        // With the cut-off the tread case stays below 1 at every speed.
        assert!(
            kh.curve.mu[i] > 0.0 && kh.curve.mu[i] < 1.0,
            "v = {vi:e}: μ = {}",
            kh.curve.mu[i]
        );
    }
}

#[test]
fn klueppel_heinrich_without_an_active_cut_off_is_the_integral_over_the_whole_spectrum() {
    // At 10 MPa and low speed the contact pressure fills the whole spectrum: q_max = q1, and μ is
    // the node sum Σ q E''(qv) C1D dq/(σ0⟨z_p⟩) over all nodes.
    let (scene, _, _, nodes, scales) = tread_case();
    let (rubber, spectrum) = (&scene.rubber, &scene.spectrum);
    let p0 = 10.0;
    let v = [1e-4, 1e-3];
    let kh = klueppel_heinrich(rubber, spectrum, &nodes, &scales, p0, &v);
    for (i, &vi) in v.iter().enumerate() {
        assert_eq!(kh.cut_off[i], spectrum.highest(), "v = {vi:e}: not active");
        let sum: f64 = nodes
            .iter()
            .map(|n| n.q * uniaxial_modulus(rubber, n.q * vi).im * n.c1d_dq / (p0 * kh.depth[i]))
            .sum();
        assert!(
            rel(kh.curve.mu[i], sum) < 1e-8,
            "v = {vi:e}: {} vs {sum}",
            kh.curve.mu[i]
        );
    }
}

/// The rubber of the direct-vs-recursion study (docs/multiscale/direct-vs-recursion.md): G∞ = 1,
/// one branch G1 = 9, τ = 0.01, K = 1000.
fn study_rubber() -> ViscoelasticParams {
    ViscoelasticParams {
        long_term_shear_modulus: 1.0,
        bulk_modulus: 1000.0,
        prony_moduli: vec![9.0],
        relaxation_times: vec![0.01],
    }
}

/// `Σ (k h)² Im E*(k v)/(4 p0)` of grid harmonics `(m, h, φ)` over `L = 1`, from the modulus.
fn exact_sum(parts: &[(usize, f64, f64)], v: f64, p0: f64) -> f64 {
    let rubber = study_rubber();
    parts
        .iter()
        .map(|&(m, h, _)| {
            let k = 2.0 * PI * m as f64;
            (k * h).powi(2) * rubber.plane_strain_modulus(k * v).im / (4.0 * p0)
        })
        .sum()
}

/// A CSV of `N` samples `x_j = j/N` (one period `L = 1`) of `Σ h cos(2πmx + φ)`.
fn periodic_record(n: usize, parts: &[(usize, f64, f64)]) -> String {
    let mut s = String::from("x,z\n");
    for j in 0..n {
        let x = j as f64 / n as f64;
        let z: f64 = parts
            .iter()
            .map(|&(m, h, phi)| h * (2.0 * PI * m as f64 * x + phi).cos())
            .sum();
        s.push_str(&format!("{x:.17e},{z:.17e}\n"));
    }
    s
}

/// Persson 1D with `P = 1` of a profile's line spectrum at `p0`, per velocity.
fn full_contact_1d_of_record(
    text: &str,
    detrend: crate::roughness::profile::Detrend,
    p0: f64,
    v: &[f64],
) -> Vec<f64> {
    use crate::roughness::profile::{Profile, Window};
    let lines = Profile::from_csv(text, "record.csv")
        .unwrap()
        .spectrum(Some(0.8), Window::None, detrend, "record.csv")
        .unwrap();
    let spectrum = Spectrum::Lines(lines);
    let scales = spectrum.scales(2.0).unwrap();
    let nodes = spectrum.nodes(2.0).unwrap();
    persson_1d(
        &study_rubber(),
        &spectrum,
        &nodes,
        &scales,
        p0,
        v,
        ContactArea::Full,
    )
    .mu
}

#[test]
fn full_contact_1d_persson_of_a_periodic_record_is_the_exact_sum_of_its_harmonics() {
    // Two and three grid harmonics (the study's amplitudes h_i = 0.01 r_i^−0.8, with phases),
    // read from a CSV of one period, the mean subtracted, no window: the periodogram has exactly
    // the record's lines, and Persson 1D with P = 1 is Σ (k h)² Im E*(k v)/(4 p0) to round-off.
    use crate::roughness::profile::Detrend;
    let v = [0.16, 1.6, 16.0, 160.0, 1600.0];
    let p0 = 1.0;
    let h = |r: f64| 0.01 * r.powf(-0.8);
    for parts in [
        vec![(1, h(1.0), 0.0), (2, h(2.0), 0.0)],
        vec![(1, h(1.0), 0.3), (3, h(3.0), 1.1), (9, h(9.0), 2.0)],
    ] {
        let mu = full_contact_1d_of_record(&periodic_record(256, &parts), Detrend::Mean, p0, &v);
        for (i, &vi) in v.iter().enumerate() {
            let exact = exact_sum(&parts, vi, p0);
            assert!(
                rel(mu[i], exact) < 1e-10,
                "{} harmonics, v = {vi}: {} vs {exact}",
                parts.len(),
                mu[i]
            );
        }
    }
}

#[test]
fn least_squares_detrending_of_a_periodic_record_adds_the_predicted_sawtooth() {
    // The same two-harmonic record with the default least-squares detrending: the fitted slope
    // of a periodic record is not zero (Σ_j j ω^j = N/(ω − 1), ω = e^{2πi m/N}), and the
    // subtracted line b Δx (j − j̄) has the DFT b Δx N/(ω̄_n − 1) at every line n ≥ 1. Persson 1D
    // with P = 1 is the exact sum over the lines of (record − line), and 27 % above the sum of
    // the two harmonics at v = 0.16.
    use crate::roughness::profile::Detrend;
    use nalgebra::Complex;
    let rubber = study_rubber();
    let (n, p0) = (256usize, 1.0);
    let parts = [(1usize, 0.01, 0.0), (2, 0.01 * 2f64.powf(-0.8), 0.0)];
    let v = [0.16, 1.6, 16.0];
    let mu = full_contact_1d_of_record(&periodic_record(n, &parts), Detrend::Line, p0, &v);
    let nf = n as f64;
    let dx = 1.0 / nf;
    let omega = |m: f64| Complex::from_polar(1.0, 2.0 * PI * m / nf);
    // b = Σ_j (x_j − x̄) z_j / Σ_j (x_j − x̄)², Σ_j (x_j − x̄)² = Δx² N (N² − 1)/12.
    let sxz: f64 = parts
        .iter()
        .map(|&(m, h, phi)| {
            dx * h * (Complex::from_polar(1.0, phi) * nf / (omega(m as f64) - 1.0)).re
        })
        .sum();
    let b = sxz / (dx * dx * nf * (nf * nf - 1.0) / 12.0);
    for (i, &vi) in v.iter().enumerate() {
        let mut predicted = 0.0;
        for line in 1..n / 2 {
            let mut z = -b * dx * nf / (omega(line as f64).conj() - 1.0);
            for &(m, h, phi) in &parts {
                if m == line {
                    z += 0.5 * nf * h * Complex::from_polar(1.0, phi);
                }
            }
            let w = 2.0 * z.norm_sqr() / (nf * nf);
            let q = 2.0 * PI * line as f64;
            predicted += q * q * (w / 2.0) * rubber.plane_strain_modulus(q * vi).im / p0;
        }
        // The Nyquist line (one-sided variance |Z|²/N²).
        let z = -b * dx * nf / (omega(nf / 2.0).conj() - 1.0);
        let q = PI * nf;
        predicted +=
            q * q * (z.norm_sqr() / (nf * nf) / 2.0) * rubber.plane_strain_modulus(q * vi).im / p0;
        assert!(
            rel(mu[i], predicted) < 1e-9,
            "v = {vi}: {} vs {predicted}",
            mu[i]
        );
        if i == 0 {
            let exact = exact_sum(&parts, vi, p0);
            let excess = mu[i] / exact - 1.0;
            assert!((0.26..0.28).contains(&excess), "excess {excess}");
        }
    }
}
