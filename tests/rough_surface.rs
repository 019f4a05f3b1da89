//! Rough surfaces in one RVE: the seeded realization of a spectrum (its rms height and slope, the
//! seed's reproducibility), the periodic splines of a profile and of a height map, periodicity of
//! the surfaces and their derivatives, the exact jets and the closest-point projection on them,
//! bad inputs refused by name, and the direct run of a multi-harmonic profile against the linear
//! full-contact sum `μ = Σ (k_i h_i)² Im E*(k_i v)/(4 p0)` (docs/theory.md §5 and "Rough surfaces
//! in one RVE").

mod support;

use std::f64::consts::PI;

use rubberfric::contact::{
    closest_point, FourierSurface, PeriodicSpline, ProjectionParams, RigidSurface,
};
use rubberfric::material::prony::linear_full_contact_mu;
use rubberfric::roughness::SelfAffine;
use rubberfric::rve::RveSpec;
use rubberfric::scene::Scene;
use support::*;

/// H = 0.8, plateau from `2π/L` to `q0`, power law to `q1`.
fn spectrum(lowest: f64, roll_off: f64, cut_off: f64) -> SelfAffine {
    SelfAffine::with_rms(0.8, lowest, roll_off, cut_off, 0.01)
}

/// `√⟨s²⟩` and `√⟨|∇s|²⟩` sampled on an `n × n` grid of the period (`n` points along x only for a
/// profile): an independent measure of the realization's statistics (exact on a grid finer than
/// the Nyquist rate of every mode, by discrete orthogonality).
fn sampled_rms<S: RigidSurface>(s: &S, period: [f64; 2], n: usize) -> (f64, f64) {
    let nz = if period[1].is_finite() { n } else { 1 };
    let (mut h2, mut g2, mut mean) = (0.0, 0.0, 0.0);
    for j in 0..nz {
        for i in 0..n {
            let x = i as f64 * period[0] / n as f64;
            let z = if nz > 1 {
                j as f64 * period[1] / n as f64
            } else {
                0.0
            };
            let jet = s.jet(x, z);
            mean += jet.height;
            h2 += jet.height * jet.height;
            g2 += jet.gradient[0].powi(2) + jet.gradient[1].powi(2);
        }
    }
    let m = (n * nz) as f64;
    ((h2 / m - (mean / m).powi(2)).sqrt(), (g2 / m).sqrt())
}

/// The realized profile carries the spectrum's variance exactly (every seed) and its slope to
/// the cell-centred quadrature of `2 ∫ q² C1D dq`; the grid-sampled rms agrees with the mode sum.
#[test]
fn a_profile_realization_reproduces_the_target_rms_height_and_slope() {
    let (l, q_l) = (1.0, 2.0 * PI);
    let s = spectrum(q_l, 4.0 * q_l, 128.0 * q_l);
    let target_h = s.variance().sqrt();
    let target_g = s.band_slope_variance(s.lowest, s.cut_off).sqrt();
    let mut slopes = Vec::new();
    for seed in 1..=5 {
        let f = FourierSurface::profile(&s, l, seed).unwrap();
        assert_eq!(f.modes().len(), 128, "one mode per line 1 … 128");
        assert!(
            (f.rms_height() / target_h - 1.0).abs() < 1e-12,
            "seed {seed}: rms height {} vs the spectrum's {target_h}",
            f.rms_height()
        );
        let (h, g) = sampled_rms(&f, f.period(), 1024);
        assert!(
            (h / f.rms_height() - 1.0).abs() < 1e-9,
            "sampled {h} vs {}",
            f.rms_height()
        );
        assert!(
            (g / f.rms_slope() - 1.0).abs() < 1e-9,
            "sampled {g} vs {}",
            f.rms_slope()
        );
        slopes.push(f.rms_slope());
    }
    // Amplitudes are deterministic: the slope is the same for every seed, and differs from the
    // spectrum's only by the quadrature of its cells (half cells at both band ends).
    assert!(slopes.iter().all(|g| (g / slopes[0] - 1.0).abs() < 1e-12));
    let e = slopes[0] / target_g - 1.0;
    println!(
        "profile: rms slope {:.6e} vs the spectrum's {target_g:.6e} ({:+.3} %)",
        slopes[0],
        100.0 * e
    );
    assert!(e.abs() < 0.01, "rms slope off by {:+.3} %", 100.0 * e);
}

/// The isotropic realization over `[0, L)²` reproduces `⟨h²⟩ = 2π ∫ q C dq` to the midpoint rule
/// of its cells and the slope to 3 %; sampled and exact statistics agree.
#[test]
fn an_isotropic_realization_reproduces_the_target_rms_height_and_slope() {
    let (l, q_l) = (1.0, 2.0 * PI);
    let s = spectrum(q_l, 2.0 * q_l, 12.0 * q_l);
    let target_h = s.variance_2d().sqrt();
    for seed in [3, 4] {
        let f = FourierSurface::isotropic(&s, l, l, seed).unwrap();
        let e = f.rms_height() / target_h - 1.0;
        println!(
            "3D seed {seed}: {} modes, rms height {:+.3} % off the spectrum's",
            f.modes().len(),
            100.0 * e
        );
        assert!(e.abs() < 0.01, "rms height {:+.3} %", 100.0 * e);
        let (h, g) = sampled_rms(&f, f.period(), 64);
        assert!((h / f.rms_height() - 1.0).abs() < 1e-9);
        assert!((g / f.rms_slope() - 1.0).abs() < 1e-9);
    }
    // The slope against 2π ∫ q³ C dq (rve::rough::target_rms).
    let (_, target_g) = rubberfric::rve::rough::target_rms(&s, 3);
    let f = FourierSurface::isotropic(&s, l, l, 3).unwrap();
    let e = f.rms_slope() / target_g - 1.0;
    println!("3D: rms slope {:+.3} % off the spectrum's", 100.0 * e);
    assert!(e.abs() < 0.03, "rms slope {:+.3} %", 100.0 * e);
}

#[test]
fn a_seed_gives_one_realization_and_another_seed_another() {
    let s = spectrum(2.0 * PI, 2.0 * PI, 32.0 * PI);
    let a = FourierSurface::profile(&s, 1.0, 42).unwrap();
    let b = FourierSurface::profile(&s, 1.0, 42).unwrap();
    let c = FourierSurface::profile(&s, 1.0, 43).unwrap();
    assert_eq!(a, b);
    assert!(a
        .modes()
        .iter()
        .zip(c.modes())
        .all(|(x, y)| x.amplitude == y.amplitude));
    assert!(a
        .modes()
        .iter()
        .zip(c.modes())
        .all(|(x, y)| x.phase != y.phase));
    let differ = (0..64).any(|i| {
        let x = i as f64 / 64.0;
        (a.height(x, 0.0) - c.height(x, 0.0)).abs() > 1e-3 * a.rms_height()
    });
    assert!(differ);
    let a3 = FourierSurface::isotropic(&s, 1.0, 2.0, 42).unwrap();
    let b3 = FourierSurface::isotropic(&s, 1.0, 2.0, 42).unwrap();
    assert_eq!(a3, b3);
}

/// A profile spline (10 samples of a few sines plus noise) and a 6 × 7 height map.
fn splines() -> (PeriodicSpline, PeriodicSpline) {
    let mut rng = rubberfric::random::SeededRng::new(5);
    let n = 10;
    let profile: Vec<f64> = (0..n)
        .map(|i| {
            let x = i as f64 / n as f64;
            0.01 * (2.0 * PI * x).cos() + 0.004 * (6.0 * PI * x + 1.0).sin() + rng.symmetric(0.002)
        })
        .collect();
    let p = PeriodicSpline::new(&profile, [n, 1], [1.0, f64::INFINITY]).unwrap();
    let (nx, nz) = (6, 7);
    let grid: Vec<f64> = (0..nx * nz).map(|_| rng.symmetric(0.01)).collect();
    let m = PeriodicSpline::new(&grid, [nx, nz], [1.0, 1.5]).unwrap();
    (p, m)
}

fn surfaces() -> Vec<(&'static str, Box<dyn RigidSurface>, [f64; 2])> {
    let s = spectrum(2.0 * PI, 4.0 * PI, 16.0 * PI);
    let (p, m) = splines();
    vec![
        (
            "fourier profile",
            Box::new(FourierSurface::profile(&s, 1.0, 9).unwrap()),
            [1.0, f64::INFINITY],
        ),
        (
            "fourier surface",
            Box::new(FourierSurface::isotropic(&s, 1.0, 1.5, 9).unwrap()),
            [1.0, 1.5],
        ),
        ("spline profile", Box::new(p), [1.0, f64::INFINITY]),
        ("height map", Box::new(m), [1.0, 1.5]),
    ]
}

/// Height, gradient and Hessian repeat over the period in x (and z).
#[test]
fn surfaces_and_their_derivatives_are_periodic() {
    for (name, s, [l, w]) in surfaces() {
        let scale = s.hessian_bound().max(1.0);
        for k in 0..23 {
            let (x, z) = (0.37 * k as f64 - 2.0, 0.29 * k as f64 - 3.0);
            let a = s.jet(x, z);
            let mut shifted = vec![s.jet(x + l, z), s.jet(x - 3.0 * l, z)];
            if w.is_finite() {
                shifted.push(s.jet(x, z + w));
                shifted.push(s.jet(x + 2.0 * l, z - 2.0 * w));
            } else {
                shifted.push(s.jet(x, z + 0.731));
            }
            for b in shifted {
                let d = (a.height - b.height).abs()
                    + (a.gradient[0] - b.gradient[0]).abs()
                    + (a.gradient[1] - b.gradient[1]).abs()
                    + a.hessian
                        .iter()
                        .flatten()
                        .zip(b.hessian.iter().flatten())
                        .map(|(p, q)| (p - q).abs())
                        .sum::<f64>();
                assert!(
                    d < 1e-9 * scale,
                    "{name}: jet at ({x}, {z}) not periodic: {a:?} vs {b:?}"
                );
            }
        }
    }
}

/// The jets are exact: gradient and Hessian against central differences, the Hessian bound above
/// every sampled `‖∇²s‖₂`; the splines interpolate their samples.
#[test]
fn jets_match_finite_differences_and_the_hessian_bound_holds() {
    for (name, s, [_, w]) in surfaces() {
        let h = 1e-6;
        for k in 0..40 {
            let (x, z) = (
                0.0731 * k as f64,
                if w.is_finite() {
                    0.0517 * k as f64
                } else {
                    0.0
                },
            );
            let j = s.jet(x, z);
            let fd = [
                (s.height(x + h, z) - s.height(x - h, z)) / (2.0 * h),
                (s.height(x, z + h) - s.height(x, z - h)) / (2.0 * h),
            ];
            let gx = [s.gradient(x + h, z), s.gradient(x - h, z)];
            let gz = [s.gradient(x, z + h), s.gradient(x, z - h)];
            let hfd = [
                [
                    (gx[0][0] - gx[1][0]) / (2.0 * h),
                    (gz[0][0] - gz[1][0]) / (2.0 * h),
                ],
                [
                    (gx[0][1] - gx[1][1]) / (2.0 * h),
                    (gz[0][1] - gz[1][1]) / (2.0 * h),
                ],
            ];
            let b = s.hessian_bound();
            for a in 0..2 {
                assert!(
                    (fd[a] - j.gradient[a]).abs() < 1e-6 * (1.0 + b),
                    "{name}: ∂s/∂x_{a} {} vs FD {}",
                    j.gradient[a],
                    fd[a]
                );
                for c in 0..2 {
                    // Splines: the second derivative is continuous, its derivative jumps at knots.
                    assert!(
                        (hfd[a][c] - j.hessian[a][c]).abs() < 1e-4 * (1.0 + b),
                        "{name}: s_{a}{c} {} vs FD {}",
                        j.hessian[a][c],
                        hfd[a][c]
                    );
                }
            }
            let m = j.hessian;
            let mean = 0.5 * (m[0][0] + m[1][1]);
            let half = 0.5 * (m[0][0] - m[1][1]);
            let norm = mean.abs() + (half * half + m[0][1] * m[0][1]).sqrt();
            assert!(
                norm <= b * (1.0 + 1e-12),
                "{name}: ‖∇²s‖ = {norm} above the bound {b}"
            );
        }
    }
    let mut rng = rubberfric::random::SeededRng::new(11);
    let samples: Vec<f64> = (0..8 * 5).map(|_| rng.symmetric(1.0)).collect();
    let m = PeriodicSpline::new(&samples, [8, 5], [2.0, 1.0]).unwrap();
    for j in 0..5 {
        for i in 0..8 {
            let v = m.height(i as f64 * 0.25, j as f64 * 0.2);
            assert!(
                (v - samples[j * 8 + i]).abs() < 1e-12,
                "({i}, {j}): {v} vs {}",
                samples[j * 8 + i]
            );
        }
    }
}

/// The closest-point projection on a multi-harmonic surface: `∂g/∂x = n` and `∂²g/∂x²` against
/// central differences of the gap, in 2D (profile) and 3D (isotropic surface).
#[test]
fn projection_on_a_rough_surface_has_the_tangent_of_its_gap() {
    let s = SelfAffine::with_rms(0.8, 2.0 * PI, 4.0 * PI, 12.0 * PI, 0.004);
    let cases: Vec<(usize, FourierSurface)> = vec![
        (2, FourierSurface::profile(&s, 1.0, 17).unwrap()),
        (3, FourierSurface::isotropic(&s, 1.0, 1.0, 17).unwrap()),
    ];
    let params = ProjectionParams::default();
    for (dim, f) in cases {
        assert!(f.modes().len() >= 3, "{} modes", f.modes().len());
        let mut worst = (0.0f64, 0.0f64);
        for k in 0..25 {
            let x0 = 0.041 * k as f64;
            let z0 = if dim == 3 { 0.033 * k as f64 } else { 0.0 };
            // Points above and below the surface, within its well-posedness radius.
            let y0 = f.height(x0, z0) + (if k % 2 == 0 { 0.3 } else { -0.2 }) / f.hessian_bound();
            let x = [x0, y0, z0];
            let g = closest_point(&f, dim, x, &params).unwrap();
            let h = 1e-5;
            for a in 0..dim {
                let (mut xp, mut xm) = (x, x);
                xp[a] += h;
                xm[a] -= h;
                let gp = closest_point(&f, dim, xp, &params).unwrap();
                let gm = closest_point(&f, dim, xm, &params).unwrap();
                let fd = (gp.gap - gm.gap) / (2.0 * h);
                worst.0 = worst.0.max((fd - g.gap_gradient[a]).abs());
                for c in 0..dim {
                    let fd2 = (gp.gap_gradient[c] - gm.gap_gradient[c]) / (2.0 * h);
                    worst.1 = worst
                        .1
                        .max((fd2 - g.gap_hessian[(c, a)]).abs() / f.hessian_bound());
                }
            }
        }
        println!(
            "{dim}D projection: |∂g/∂x − FD| ≤ {:.2e}, |∂²g/∂x² − FD|/B ≤ {:.2e}",
            worst.0, worst.1
        );
        assert!(worst.0 < 1e-6 && worst.1 < 1e-4, "{dim}D: {worst:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// Scenes
// ---------------------------------------------------------------------------------------------

const BASE: &str = "steady_linear_limit.toml";

/// The base scene with its `[surface]` replaced by `surface` (TOML lines) and `extra` appended.
fn rough_scene(surface: &str, extra: &str, sets: &[(&str, Set)]) -> String {
    let text = scene(BASE, sets);
    let mut doc: toml::Table = toml::from_str(&text).unwrap();
    doc.insert(
        "surface".into(),
        toml::Value::Table(toml::from_str(surface).unwrap()),
    );
    format!("{}\n{extra}", toml::to_string(&doc).unwrap())
}

const ROUGHNESS: &str = "[roughness]\ntype = \"self_affine\"\nhurst = 0.8\n\
    roll_off_wavenumber = 6.283185307179586\nlowest_wavenumber = 6.283185307179586\n\
    cut_off_wavenumber = 25.132741228718345\nrms_height = 0.003\n";

fn resolve(text: &str) -> Result<RveSpec, String> {
    let scene = Scene::from_str(text, "rough.toml").map_err(|e| e.to_string())?;
    RveSpec::from_scene(&scene).map_err(|e| e.to_string())
}

/// A spectrum surface resolves with its realization's statistics in the resolved scene, and
/// `validate`'s warnings name the shortest wavelength when the mesh does not resolve it.
#[test]
fn a_spectrum_scene_reports_its_realization_and_its_resolution() {
    let fine = [
        ("discretization.elements_per_wavelength", Set::I(48)),
        ("discretization.elements_height", Set::I(40)),
        ("discretization.grading", Set::F(16.0)),
        ("loading.pressure", Set::F(3.0)),
    ];
    let spec = resolve(&rough_scene(
        "type = \"spectrum\"\nseed = 3",
        ROUGHNESS,
        &fine,
    ))
    .unwrap();
    let json = spec.resolved_json("rough.toml");
    let r = &json["derived"]["rough_surface"];
    assert_eq!(r["kind"], "spectrum");
    assert_eq!(r["modes"], 4, "lines 1 … 4 of 2π/L");
    let (h, t) = (num(r, "rms_height"), num(r, "target_rms_height"));
    assert!((h / t - 1.0).abs() < 1e-12, "rms {h} vs target {t}");
    assert!((num(r, "shortest_wavelength") - 0.25).abs() < 1e-12);
    assert!(
        spec.warnings.iter().all(|w| !w.contains("λ_min")),
        "{:?}",
        spec.warnings
    );
    // Its drop is the realization's largest height: the crests touch the undeformed face.
    assert!((spec.surface_drop - num(r, "max_height")).abs() < 1e-15);
    assert!(
        spec.analytic.mu_linear.is_some(),
        "a full-contact profile has a linear sum"
    );

    let coarse = resolve(&rough_scene(
        "type = \"spectrum\"\nseed = 3",
        ROUGHNESS,
        &[("discretization.elements_per_wavelength", Set::I(16))],
    ))
    .unwrap();
    let w = coarse.warnings.join("\n");
    assert!(
        w.contains("λ_min = 2.5000e-1") && w.contains("spans 4.00 elements along x"),
        "{w}"
    );
    assert!(w.contains("elements_per_wavelength ≥ 32"), "{w}");
    let shallow = resolve(&rough_scene(
        "type = \"spectrum\"\nseed = 3",
        ROUGHNESS,
        &[
            ("discretization.elements_height", Set::I(8)),
            ("discretization.grading", Set::F(1.0)),
        ],
    ))
    .unwrap();
    assert!(
        shallow.warnings.join("\n").contains("decay depth"),
        "{:?}",
        shallow.warnings
    );
    // The steepest slope: reported, at least the rms slope, and a warning beyond π/2 only.
    let (m, rms) = (num(r, "max_slope"), num(r, "rms_slope"));
    assert!(
        m >= rms && m < std::f64::consts::FRAC_PI_2,
        "{m} vs rms {rms}"
    );
    assert!(
        spec.warnings.iter().all(|w| !w.contains("steepest slope")),
        "{:?}",
        spec.warnings
    );
    let steep = resolve(&rough_scene(
        "type = \"spectrum\"\nseed = 3",
        &ROUGHNESS.replace("rms_height = 0.003", "rms_height = 0.08"),
        &fine,
    ))
    .unwrap();
    let json = steep.resolved_json("rough.toml");
    let slope = num(&json["derived"]["rough_surface"], "max_slope");
    let w = steep.warnings.join("\n");
    assert!(slope > std::f64::consts::FRAC_PI_2, "max slope {slope}");
    assert!(
        w.contains("steepest slope of the spectrum surface is") && w.contains("above π/2"),
        "{w}"
    );
}

/// Bad rough surfaces are refused, naming the field and what was expected.
#[test]
fn bad_rough_surfaces_are_refused_by_name() {
    let dir = scratch("rough-bad-inputs");
    // A spectrum without [roughness].
    let e = Scene::from_str(
        &rough_scene("type = \"spectrum\"\nseed = 1", "", &[]),
        "s.toml",
    )
    .unwrap_err();
    assert_eq!(e.field, "surface.type", "{e}");
    assert!(e.to_string().contains("[roughness]"), "{e}");
    // A measured-profile spectrum cannot be realized.
    let e = resolve(&rough_scene(
        "type = \"spectrum\"\nseed = 1",
        "[roughness]\ntype = \"profile\"\nfile = \"x.csv\"\n",
        &[],
    ))
    .unwrap_err();
    assert!(e.contains("roughness") && e.contains("self_affine"), "{e}");
    // A profile whose ends differ, without a rule.
    let mut csv = String::from("x,z\n");
    for i in 0..=32 {
        let x = i as f64 / 32.0;
        csv += &format!("{x},{}\n", 0.01 * (2.0 * PI * x).sin() + 0.002 * x);
    }
    let file = dir.join("tilted.csv");
    std::fs::write(&file, &csv).unwrap();
    let surface = format!(
        "type = \"profile\"\nfile = {:?}",
        file.display().to_string()
    );
    let e = resolve(&rough_scene(&surface, "", &[])).unwrap_err();
    assert!(
        e.starts_with("surface.file")
            && e.contains("not periodic")
            && e.contains("surface.periodic = \"end_line\""),
        "{e}"
    );
    // With the rule it resolves (period 1 = the RVE), and the tilt is gone.
    let spec = resolve(&rough_scene(
        &format!("{surface}\nperiodic = \"end_line\""),
        "",
        &[],
    ))
    .unwrap();
    let r = spec.resolved_json("p")["derived"]["rough_surface"].clone();
    assert_eq!(r["samples"], serde_json::json!([32, 1]));
    let rms = num(&r, "rms_height");
    assert!((rms / (0.01 / 2f64.sqrt()) - 1.0).abs() < 0.01, "rms {rms}");
    // A record whose last sample repeats the first needs no rule.
    let mut periodic = String::from("x,z\n");
    for i in 0..=32 {
        let x = i as f64 / 32.0;
        periodic += &format!("{x},{}\n", 0.01 * (2.0 * PI * x).cos());
    }
    let file = dir.join("periodic.csv");
    std::fs::write(&file, &periodic).unwrap();
    let spec = resolve(&rough_scene(
        &format!(
            "type = \"profile\"\nfile = {:?}",
            file.display().to_string()
        ),
        "",
        &[],
    ))
    .unwrap();
    let r = &spec.resolved_json("p")["derived"]["rough_surface"];
    assert!((num(r, "max_height") - 0.01).abs() < 1e-4, "{r}");
    // A period other than the RVE's names geometry.wavelength.
    let e = resolve(&rough_scene(
        &format!("{surface}\nperiodic = \"end_line\""),
        "",
        &[
            ("geometry.wavelength", Set::F(2.0)),
            ("geometry.height", Set::F(4.0)),
        ],
    ))
    .unwrap_err();
    assert!(
        e.starts_with("geometry.wavelength") && e.contains("period 1"),
        "{e}"
    );
    // NaN heights in a profile.
    let nan: String = csv
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 3 {
                "0.0625,NaN\n".to_string()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let file = dir.join("nan.csv");
    std::fs::write(&file, nan).unwrap();
    let e = resolve(&rough_scene(
        &format!(
            "type = \"profile\"\nfile = {:?}",
            file.display().to_string()
        ),
        "",
        &[],
    ))
    .unwrap_err();
    assert!(e.starts_with("surface.file") && e.contains("NaN"), "{e}");
    // Height maps: 3D only, NaN heights, a grid of 1 point, ragged rows.
    let map = |name: &str, text: &str| {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        format!(
            "type = \"height_map\"\nfile = {:?}",
            file.display().to_string()
        )
    };
    let good = map(
        "good.csv",
        &(0..5)
            .map(|j| {
                (0..6)
                    .map(|i| format!("{}", 0.001 * ((i * j) % 3) as f64))
                    .collect::<Vec<_>>()
                    .join(",")
            })
            .collect::<Vec<_>>()
            .join("\n"),
    );
    let e = Scene::from_str(&rough_scene(&good, "", &[]), "m.toml").unwrap_err();
    assert_eq!(e.field, "surface.type", "{e}");
    let sets_3d = [
        ("geometry.dim", Set::I(3)),
        ("discretization.elements_per_wavelength", Set::I(8)),
        ("discretization.elements_height", Set::I(4)),
    ];
    let spec = resolve(&rough_scene(&good, "", &sets_3d)).unwrap();
    assert_eq!(
        spec.resolved_json("m")["derived"]["rough_surface"]["samples"],
        serde_json::json!([6, 5])
    );
    let e = resolve(&rough_scene(
        &map("nan.csv", "0,0,0,0\n0,nan,0,0\n0,0,0,0\n0,0,0,0"),
        "",
        &sets_3d,
    ))
    .unwrap_err();
    assert!(
        e.starts_with("surface.file") && e.contains("line 2, column 2") && e.contains("not finite"),
        "{e}"
    );
    let e = resolve(&rough_scene(&map("one.csv", "0.001\n"), "", &sets_3d)).unwrap_err();
    assert!(
        e.starts_with("surface.file") && e.contains("1 × 1") && e.contains("at least 4"),
        "{e}"
    );
    let e = resolve(&rough_scene(
        &map("ragged.csv", "0,0,0,0\n0,0,0\n0,0,0,0\n0,0,0,0"),
        "",
        &sets_3d,
    ))
    .unwrap_err();
    assert!(e.contains("line 2: 3 heights"), "{e}");
    // The spline itself refuses one sample and NaN.
    assert!(PeriodicSpline::new(&[0.0], [1, 1], [1.0, 1.0])
        .unwrap_err()
        .0
        .contains("at least 4"));
    let e = PeriodicSpline::new(&[0.0, 1.0, f64::NAN, 0.0], [4, 1], [1.0, 1.0]).unwrap_err();
    assert!(
        e.0.contains("sample 2") && e.0.contains("not finite"),
        "{e}"
    );
}

/// Full contact, linear regime, two and three harmonics in one RVE of the longest wavelength:
/// the direct steady run's μ equals the linear full-contact sum Σ (k_i h_i)² Im E*(k_i v)/(4 p0)
/// within 0.3 %. Every harmonic has the slope k h = 0.0314; the mesh has 16 elements per
/// shortest wavelength and a bottom row of about a third of its decay depth λ_min/2π.
#[test]
fn multi_harmonic_full_contact_matches_the_linear_sum() {
    let cases = [
        ("two", "[{ amplitude = 0.005, harmonic = 1 }, { amplitude = 0.0016666666666666668, harmonic = 3 }]", 48, 32, 8.0),
        ("three", "[{ amplitude = 0.005, harmonic = 1 }, { amplitude = 0.0025, harmonic = 2 }, { amplitude = 0.00125, harmonic = 4 }]", 64, 32, 8.0),
    ];
    let mut report = Vec::new();
    for (name, components, nx, ny, grading) in cases {
        let text = rough_scene(
            &format!("type = \"sum\"\ncomponents = {components}"),
            "",
            &[
                ("discretization.elements_per_wavelength", Set::I(nx)),
                ("discretization.elements_height", Set::I(ny)),
                ("discretization.grading", Set::F(grading)),
            ],
        );
        let r = run_scene(&format!("rough-linear-{name}"), &text, 1);
        // The linear sum from the scene's rubber and harmonics (analytic.mu_linear is null here:
        // p0 is below the sufficient full-contact bound Σ k h |E*|/2, and the run shows full
        // contact, checked below).
        let scene = Scene::from_str(&text, name).unwrap();
        let params = rubberfric::rve::linear_params(&scene);
        let (p0, v) = (scene.loading.pressure, scene.loading.velocity);
        let ml: f64 = rubberfric::rve::surface_harmonics(&scene)
            .unwrap()
            .iter()
            .map(|&(k, h)| linear_full_contact_mu(&params, k, h, p0, v))
            .sum();
        if let Some(reported) = r["analytic"]["mu_linear"].as_f64() {
            assert!((reported / ml - 1.0).abs() < 1e-12, "{reported} vs {ml}");
        }
        let m = mu(&r);
        let fraction = num(&r, "contact.fraction");
        report.push(format!(
            "{name} harmonics: μ = {m:.6e}, Σ linear = {ml:.6e}, {:+.3} %, contact {fraction}",
            100.0 * (m / ml - 1.0)
        ));
        assert!(fraction > 0.999, "{}", report.join("\n"));
        assert!((m / ml - 1.0).abs() < 3e-3, "{}", report.join("\n"));
    }
    println!("{}", report.join("\n"));
}
