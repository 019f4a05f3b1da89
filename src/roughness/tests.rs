//! Tests of the roughness module: conventions, rms identities, decomposition, periodogram, bad
//! inputs.

use std::f64::consts::PI;

use super::profile::{Detrend, Profile, Window, MIN_POINTS};
use super::spectrum::{line_scan_factor, ln_gamma};
use super::*;

fn self_affine(h: f64) -> SelfAffine {
    SelfAffine::with_rms(h, 1.0e2, 1.0e3, 1.0e5, 1.0e-5)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn ln_gamma_matches_known_values() {
    assert!((ln_gamma(1.0)).abs() < 1e-14);
    assert!((ln_gamma(0.5) - PI.sqrt().ln()).abs() < 1e-14);
    assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-13);
    assert!((ln_gamma(1.3) - 0.897_470_696_306_277_2f64.ln()).abs() < 1e-13);
}

#[test]
fn line_scan_factor_is_the_line_integral_of_the_isotropic_power_law() {
    // ∫_{−∞}^{∞} (q² + q_y²)^{−(1+H)} dq_y = c_H q^{−(1+2H)}; q_y = q t, t = s/(1 − s).
    let gauss = crate::iga::quadrature::GaussLegendre::new(64).unwrap();
    assert!((line_scan_factor(0.5) - 2.0).abs() < 1e-13);
    assert!((line_scan_factor(1.0) - PI / 2.0).abs() < 1e-13);
    for h in [0.2, 0.5, 0.8, 1.0] {
        let q = 3.7;
        let mut sum = 0.0;
        // Pieces of s in [0, 1) graded towards 1, where t → ∞.
        let cuts: Vec<f64> = (0..=40).map(|i| 1.0 - 0.5f64.powi(i)).collect();
        for c in cuts.windows(2) {
            for (x, w) in gauss.points.iter().zip(&gauss.weights) {
                let s = c[0] + 0.5 * (c[1] - c[0]) * (1.0 + x);
                let t = s / (1.0 - s);
                let dt = 1.0 / ((1.0 - s) * (1.0 - s));
                let qy = q * t;
                sum += 2.0 * 0.5 * (c[1] - c[0]) * w * dt * q * (q * q + qy * qy).powf(-(1.0 + h));
            }
        }
        let expected = line_scan_factor(h) * q.powf(-(1.0 + 2.0 * h));
        assert!(rel(sum, expected) < 1e-9, "H = {h}: {sum} vs {expected}");
    }
}

#[test]
fn rms_height_identity_holds_numerically_in_1d_and_2d() {
    for h in [0.3, 0.8, 1.0] {
        let s = self_affine(h);
        assert!(rel(s.variance(), 1.0e-10) < 1e-13);
        let spectrum = Spectrum::SelfAffine(s);
        let nodes = spectrum.nodes(10f64.sqrt()).unwrap();
        // ⟨z²⟩ = 2 ∫_0^∞ C1D dq.
        let v1: f64 = nodes.iter().map(|n| 2.0 * n.c1d_dq).sum();
        assert!(rel(v1, 1.0e-10) < 1e-10, "H = {h}: 2∫C1D = {v1:e}");
        // ⟨h²⟩ = 2π ∫ q C(q) dq of the 2D companion, against its closed form.
        let v2: f64 = nodes.iter().map(|n| 2.0 * PI * n.q * n.c2d_dq).sum();
        assert!(
            rel(v2, s.variance_2d()) < 1e-10,
            "H = {h}: {v2:e} vs {:e}",
            s.variance_2d()
        );
        // Pointwise: the power law of the companion is the standard relation.
        let q = 3.0e4;
        assert!(rel(s.c1d(q), line_scan_factor(h) * q * s.c2d(q)) < 1e-13);
    }
}

#[test]
fn c_q0_and_rms_height_describe_the_same_spectrum() {
    let s = self_affine(0.8);
    let spec = RoughnessSpec::SelfAffine {
        hurst: 0.8,
        roll_off_wavenumber: 1.0e3,
        cut_off_wavenumber: 1.0e5,
        lowest_wavenumber: Some(1.0e2),
        rms_height: None,
        c_q0: Some(s.c_q0),
    };
    let Spectrum::SelfAffine(t) = spec.spectrum(std::path::Path::new(".")).unwrap() else {
        panic!("a self-affine spec gives a self-affine spectrum")
    };
    assert!(rel(t.variance().sqrt(), 1.0e-5) < 1e-12);
}

#[test]
fn scales_partition_the_variance_finest_first() {
    let s = Spectrum::SelfAffine(SelfAffine::with_rms(0.8, 1.0e3, 1.0e3, 1.0e5, 1.0e-5));
    let r = 10f64.sqrt();
    let scales = s.scales(r).unwrap();
    assert_eq!(scales.len(), 4, "2 decades at ratio √10");
    let total: f64 = scales
        .iter()
        .map(|sc| sc.amplitude * sc.amplitude / 2.0)
        .sum();
    assert!(rel(total, s.variance()) < 1e-13);
    for w in scales.windows(2) {
        assert!(w[0].q_lo == w[1].q_hi, "contiguous bands");
        assert!(rel(w[1].wavelength / w[0].wavelength, r) < 1e-12);
    }
    assert!(scales[0].q_hi == 1.0e5 && scales[3].q_lo == 1.0e3);
    // Each harmonic has its band's rms wavenumber: the slope variance ⟨z'²⟩ = 2∫q²C1D dq is
    // kept, and a full power-law band [a, ra) has k² = a² (2H/(2 − 2H))(r^{2−2H} − 1)/(1 − r^{−2H}).
    let slopes: f64 = scales
        .iter()
        .map(|sc| (sc.wavenumber() * sc.amplitude).powi(2) / 2.0)
        .sum();
    let nodes = s.nodes(r).unwrap();
    let slope_variance: f64 = nodes.iter().map(|n| 2.0 * n.q * n.q * n.c1d_dq).sum();
    assert!(rel(slopes, slope_variance) < 1e-10);
    for sc in &scales {
        let k2 = sc.q_lo * sc.q_lo * (1.6 / 0.4) * (r.powf(0.4) - 1.0) / (1.0 - r.powf(-1.6));
        assert!(rel(sc.wavenumber(), k2.sqrt()) < 1e-12);
        assert!(sc.wavenumber() > sc.q_lo && sc.wavenumber() < sc.q_hi);
    }
    // Finest first; a self-affine power law has less amplitude at finer scales.
    assert!(scales[0].wavelength < scales[3].wavelength);
    assert!(scales[0].amplitude < scales[1].amplitude);
    // A non-integer number of bands: the last (finest) one is partial, the sum still exact.
    let partial = s.scales(3.0).unwrap();
    assert_eq!(partial.len(), 5);
    assert!(partial[0].q_hi == 1.0e5 && partial[0].q_lo == 8.1e4);
    let total: f64 = partial.iter().map(|sc| sc.variance()).sum();
    assert!(rel(total, s.variance()) < 1e-13);
    // Node scale indices agree with the scales' bands.
    for n in s.nodes(r).unwrap() {
        let sc = scales[n.scale];
        assert!(n.q >= sc.q_lo && n.q <= sc.q_hi);
    }
    assert!(matches!(
        s.scales(1.0),
        Err(RoughnessError::BadRatio { .. })
    ));
    assert!(matches!(
        s.scales(f64::NAN),
        Err(RoughnessError::BadRatio { .. })
    ));
}

/// `N` samples over `L = 1` of `z(x)`, as CSV.
fn csv_of(n: usize, z: impl Fn(f64) -> f64) -> String {
    let mut s = String::from("# synthetic\nx,z\n");
    for j in 0..n {
        let x = j as f64 / n as f64;
        s.push_str(&format!("{x:.17e},{:.17e}\n", z(x)));
    }
    s
}

#[test]
fn periodogram_puts_each_sinusoids_power_at_its_wavenumber() {
    use super::profile::periodogram;
    let parts = [
        (5usize, 0.01, 0.3),
        (40, 0.003, 1.1),
        (200, 0.001, 2.0),
        (512, 0.0005, 0.4),
    ];
    let total: f64 = parts.iter().map(|p| p.1 * p.1 / 2.0).sum();
    for n in [1024usize, 1000] {
        let signal: Vec<f64> = (0..n)
            .map(|j| {
                let x = j as f64 / n as f64;
                parts
                    .iter()
                    .filter(|p| 2 * p.0 <= n)
                    .map(|&(m, h, phase)| h * (2.0 * PI * m as f64 * x + phase).cos())
                    .sum()
            })
            .collect();
        let (q, w) = periodogram(&signal, 1.0 / n as f64);
        assert_eq!(q.len(), n / 2);
        for (k, (&qk, &wk)) in q.iter().zip(&w).enumerate() {
            assert!((qk - 2.0 * PI * (k + 1) as f64).abs() < 1e-9 * qk);
            // A sampled cosine at the Nyquist line is h cos φ (−1)^j: variance h² cos²φ.
            let expected = parts.iter().find(|p| p.0 == k + 1).map_or(0.0, |p| {
                if 2 * p.0 == n {
                    (p.1 * p.2.cos()).powi(2)
                } else {
                    p.1 * p.1 / 2.0
                }
            });
            assert!(
                (wk - expected).abs() < 1e-12 * total,
                "N = {n}, line {}: {wk:e} vs {expected:e}",
                k + 1
            );
        }
    }
}

#[test]
fn detrended_profile_keeps_the_power_of_a_tilted_sum_of_sinusoids() {
    let parts = [(5usize, 0.01, 0.3), (40, 0.003, 1.1), (200, 0.001, 2.0)];
    let signal = |x: f64| -> f64 {
        parts
            .iter()
            .map(|&(m, h, phase)| h * (2.0 * PI * m as f64 * x + phase).cos())
            .sum()
    };
    let total: f64 = parts.iter().map(|p| p.1 * p.1 / 2.0).sum();
    let text = csv_of(1000, |x| 3.0 + 0.5 * x + signal(x));
    let lines = Profile::from_csv(&text, "synthetic.csv")
        .unwrap()
        .spectrum(None, Window::None, Detrend::Line, "synthetic.csv")
        .unwrap();
    // The detrending subtracts b (x − ½), b = −(6/π) Σ s_m/m with s_m = −h sin φ the sine
    // coefficients (∫_0^1 (x − ½) sin 2πmx dx = −1/(2πm), var x = 1/12), and the sawtooth
    // x − ½ = −Σ sin(2πmx)/(πm) adds b/(πm) to every sine coefficient (module doc of `profile`).
    let b = -6.0 / PI
        * parts
            .iter()
            .map(|&(m, h, p)| -h * p.sin() / m as f64)
            .sum::<f64>();
    for &(m, h, phase) in &parts {
        let q = 2.0 * PI * m as f64;
        let i = lines
            .wavenumbers
            .iter()
            .position(|&k| (k - q).abs() < 1e-9 * q)
            .unwrap();
        let sine = -h * phase.sin() + b / (PI * m as f64);
        let expected = 0.5 * ((h * phase.cos()).powi(2) + sine * sine);
        assert!(
            rel(lines.variances[i], expected) < 1e-3,
            "m = {m}: {:e} vs {expected:e}",
            lines.variances[i]
        );
        assert!(rel(lines.variances[i], h * h / 2.0) < 0.05);
    }
    let on_lines: f64 = parts
        .iter()
        .map(|p| {
            let q = 2.0 * PI * p.0 as f64;
            lines.band_variance(q * 0.999, q * 1.001, false)
        })
        .sum();
    assert!(
        lines.variance() - on_lines < 5e-3 * total,
        "power off the lines"
    );
    // The scales of the profile keep its variance.
    let spectrum = Spectrum::Lines(lines);
    let sum: f64 = spectrum
        .scales(2.0)
        .unwrap()
        .iter()
        .map(Scale::variance)
        .sum();
    assert!(rel(sum, spectrum.variance()) < 1e-13);
}

#[test]
fn hann_window_keeps_the_power_of_a_harmonic_in_three_lines_and_stops_the_leakage() {
    // A grid harmonic: h²/12, h²/3, h²/12 in lines m − 1, m, m + 1.
    let (n, m, h) = (512usize, 20usize, 0.01);
    let text = csv_of(n, |x| h * (2.0 * PI * m as f64 * x + 0.7).cos());
    let profile = Profile::from_csv(&text, "h.csv").unwrap();
    let lines = profile
        .spectrum(Some(0.8), Window::Hann, Detrend::Line, "h.csv")
        .unwrap();
    let w = |k: usize| lines.variances[k - 1];
    assert!(rel(w(m), h * h / 3.0) < 1e-3, "{:e}", w(m));
    assert!(rel(w(m - 1), h * h / 12.0) < 1e-2 && rel(w(m + 1), h * h / 12.0) < 1e-2);
    assert!(rel(w(m - 1) + w(m) + w(m + 1), h * h / 2.0) < 1e-3);
    // A sinusoid of 7.3 periods over the record (not periodic): far from its wavenumber the
    // unwindowed periodogram leaks ∝ 1/m², the windowed one far less.
    let text = csv_of(n, |x| h * (2.0 * PI * 7.3 * x).sin());
    let profile = Profile::from_csv(&text, "l.csv").unwrap();
    let far = |window: Window| {
        let l = profile
            .spectrum(Some(0.8), window, Detrend::Line, "l.csv")
            .unwrap();
        l.band_variance(2.0 * PI * 60.0, 2.0 * PI * 256.0, true) / l.variance()
    };
    let (plain, hann) = (far(Window::None), far(Window::Hann));
    assert!(
        plain > 1e-5 && hann < 1e-3 * plain,
        "none: {plain:e}, hann: {hann:e}"
    );
    let total = profile
        .spectrum(Some(0.8), Window::Hann, Detrend::Line, "l.csv")
        .unwrap()
        .variance();
    assert!(
        rel(total, h * h / 2.0) < 0.1,
        "the window keeps the variance on average"
    );
}

#[test]
fn harmonic_nodes_weigh_a_quarter_of_the_squared_amplitude() {
    let s = Spectrum::harmonics(&[(100.0, 0.02), (10.0, 0.1)], 0.8);
    let nodes = s.nodes(10f64.sqrt()).unwrap();
    assert_eq!(nodes.len(), 2);
    assert_eq!(nodes[0].q, 10.0);
    assert!(rel(nodes[0].c1d_dq, 0.1 * 0.1 / 4.0) < 1e-15);
    assert!(rel(nodes[1].c1d_dq, 0.02 * 0.02 / 4.0) < 1e-15);
    // Two bands of ratio √10 between q = 10 and 100: the finer harmonic is scale 0.
    assert_eq!((nodes[1].scale, nodes[0].scale), (0, 1));
    // The scales of a set of harmonics are those harmonics.
    let scales = s.scales(10f64.sqrt()).unwrap();
    assert!(rel(scales[0].wavenumber(), 100.0) < 1e-14 && rel(scales[0].amplitude, 0.02) < 1e-14);
    assert!(rel(scales[1].wavenumber(), 10.0) < 1e-14 && rel(scales[1].amplitude, 0.1) < 1e-14);
}

fn parse(text: &str) -> Result<RoughnessSpec, String> {
    #[derive(serde::Deserialize)]
    struct Wrapper {
        roughness: RoughnessSpec,
    }
    toml::from_str::<Wrapper>(text)
        .map(|w| w.roughness)
        .map_err(|e| e.to_string())
}

fn affine(extra: &str) -> RoughnessSpec {
    parse(&format!(
        "[roughness]\ntype = \"self_affine\"\nroll_off_wavenumber = 1e3\n{extra}\n"
    ))
    .unwrap()
}

#[test]
fn bad_spectra_stop_with_named_errors() {
    let e = |extra: &str| affine(extra).validate().unwrap_err();
    let ok = "cut_off_wavenumber = 1e5\nrms_height = 1e-5\n";
    assert!(affine(&format!("hurst = 0.8\n{ok}")).validate().is_ok());
    assert!(affine(&format!("hurst = 1.0\n{ok}")).validate().is_ok());
    assert!(matches!(
        e("hurst = 0.8\ncut_off_wavenumber = 5e2\nrms_height = 1e-5"),
        RoughnessError::CutOffBelowRollOff { .. }
    ));
    let err = e(&format!("hurst = -0.2\n{ok}"));
    assert!(matches!(err, RoughnessError::HurstOutOfRange { .. }));
    assert!(err.to_string().contains("roughness.hurst = -0.2"));
    assert!(err.to_string().contains("0 < H <= 1"));
    assert!(matches!(
        e(&format!("hurst = 0.0\n{ok}")),
        RoughnessError::HurstOutOfRange { .. }
    ));
    assert!(matches!(
        e(&format!("hurst = 1.2\n{ok}")),
        RoughnessError::HurstOutOfRange { .. }
    ));
    assert!(matches!(
        e(&format!("hurst = 0.8\nlowest_wavenumber = 2e3\n{ok}")),
        RoughnessError::LowestAboveRollOff { .. }
    ));
    assert!(matches!(
        e("hurst = 0.8\ncut_off_wavenumber = 1e5\nrms_height = 1e-5\nc_q0 = 1e-20"),
        RoughnessError::AmplitudeTwice
    ));
    assert!(matches!(
        e("hurst = 0.8\ncut_off_wavenumber = 1e5"),
        RoughnessError::AmplitudeMissing
    ));
    let err = e("hurst = 0.8\ncut_off_wavenumber = 1e5\nrms_height = -1e-5");
    assert_eq!(err.field(), "roughness.rms_height");
    assert!(matches!(
        e("hurst = 0.8\ncut_off_wavenumber = nan\nrms_height = 1e-5"),
        RoughnessError::InvalidParameter { .. }
    ));
    assert!(matches!(
        e("hurst = 0.8\ncut_off_wavenumber = 1e3\nrms_height = 1e-5"),
        RoughnessError::EmptyRange { .. }
    ));
    // The section is a tagged enum with unknown keys refused.
    let unknown = parse("[roughness]\ntype = \"self_affine\"\nhurst = 0.8\nroll_off_wavenumber = 1e3\ncut_off_wavenumber = 1e5\nrms = 1e-5\n");
    assert!(unknown.unwrap_err().contains("unknown field `rms`"));
    let kind = parse("[roughness]\ntype = \"fractal\"\n");
    assert!(kind.unwrap_err().contains("unknown variant `fractal`"));
}

#[test]
fn bad_profiles_stop_with_named_errors() {
    let good = csv_of(MIN_POINTS, |x| (2.0 * PI * x).sin());
    assert!(Profile::from_csv(&good, "p.csv").is_ok());
    let e = |text: &str| Profile::from_csv(text, "p.csv").unwrap_err();
    // Too few points, with the minimum in the message.
    let few = csv_of(MIN_POINTS - 1, |x| x.sin());
    let err = e(&few);
    assert!(matches!(
        err,
        RoughnessError::ProfileTooFewPoints {
            found: 15,
            minimum: 16,
            ..
        }
    ));
    assert!(err.to_string().contains("at least 16"));
    // Row `i` of the file (0-based; line i + 1) replaced.
    let with_row = |i: usize, row: &str| -> String {
        let mut lines: Vec<String> = good.lines().map(String::from).collect();
        lines[i] = row.to_string();
        lines.join("\n")
    };
    let x_of = |i: usize| {
        good.lines()
            .nth(i)
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .to_string()
    };
    // NaN in z, on its line (comment on line 1, header on line 2, samples from line 3).
    let err = e(&with_row(10, &format!("{},NaN", x_of(10))));
    assert!(
        matches!(
            err,
            RoughnessError::ProfileNotFinite {
                line: 11,
                column: "z",
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("p.csv:11"));
    assert!(matches!(
        e(&with_row(10, &format!("{},inf", x_of(10)))),
        RoughnessError::ProfileNotFinite { .. }
    ));
    // Missing column, bad value, empty cell.
    assert!(matches!(
        e(&good.replace("x,z", "x,height")),
        RoughnessError::ProfileMissingColumn { column: "z", .. }
    ));
    assert!(matches!(
        e(&with_row(5, &format!("{},abc", x_of(5)))),
        RoughnessError::ProfileBadValue { line: 6, .. }
    ));
    assert!(matches!(
        e(&with_row(5, &x_of(5))),
        RoughnessError::ProfileBadValue { line: 6, .. }
    ));
    // Non-increasing and uneven x.
    assert!(matches!(
        e(&with_row(5, &format!("{},0.0", x_of(4)))),
        RoughnessError::ProfileNotIncreasing { line: 6, .. }
    ));
    let shifted: f64 = x_of(5).parse::<f64>().unwrap() + 0.1 / MIN_POINTS as f64;
    assert!(matches!(
        e(&with_row(5, &format!("{shifted:e},0.0"))),
        RoughnessError::ProfileUneven { line: 6, .. }
    ));
    // A straight line has no roughness.
    let line = csv_of(64, |x| 1.0 + 2.0 * x);
    let flat = Profile::from_csv(&line, "p.csv").unwrap().spectrum(
        None,
        Window::Hann,
        Detrend::Line,
        "p.csv",
    );
    assert!(matches!(flat, Err(RoughnessError::ProfileFlat { .. })));
    // An unreadable file names itself.
    let missing = Profile::from_file(std::path::Path::new("/nonexistent/road.csv")).unwrap_err();
    assert!(missing.to_string().contains("/nonexistent/road.csv"));
}

/// Heights whose squares overflow stop at the reader with the file, the line and the limit;
/// large heights below the limit give the spectrum of the unit profile times their square.
#[test]
fn huge_heights_are_named_or_scaled_never_a_straight_line() {
    let n = 1 << 16;
    let huge = csv_of(n, |x| 1e300 * (2.0 * PI * 5.0 * x).sin());
    let result = Profile::from_csv(&huge, "huge.csv")
        .and_then(|p| p.spectrum(None, Window::Hann, Detrend::Line, "huge.csv"));
    let message = result.unwrap_err().to_string();
    assert!(
        !message.contains("straight line"),
        "a misleading message: {message}"
    );
    // Line 4: the first sample above 1.34e154 (comment, header and z(0) = 0 on lines 1–3).
    assert!(
        message.contains("huge.csv:4")
            && message.contains("column z")
            && message.contains("1.3408e154"),
        "{message}"
    );
    // 1e152 × two grid cosines: |Z_5|² = (N/2)² 1e304 ≈ 1e313 would overflow the DFT without
    // the scaling.
    let shape = |x: f64| (2.0 * PI * 5.0 * x).cos() + 0.25 * (2.0 * PI * 40.0 * x).cos();
    for window in [Window::Hann, Window::None] {
        let unit = Profile::from_csv(&csv_of(n, shape), "unit.csv")
            .unwrap()
            .spectrum(Some(0.8), window, Detrend::Line, "unit.csv")
            .unwrap();
        let big = Profile::from_csv(&csv_of(n, |x| 1e152 * shape(x)), "big.csv")
            .unwrap()
            .spectrum(Some(0.8), window, Detrend::Line, "big.csv")
            .unwrap();
        let peak = unit.variances.iter().copied().fold(0.0, f64::max);
        for (u, b) in unit.variances.iter().zip(&big.variances) {
            assert!(b.is_finite(), "{b}");
            // Relative to the peak line: the CSV's 17 digits round 1e152·z and z differently.
            assert!((b / 1e304 - u).abs() <= 1e-12 * peak, "{u} against {b}");
        }
        let total: f64 = big.variances.iter().sum();
        // The variance of the two cosines, (1 + 1/16)/2 · 1e304.
        assert!(rel(total, 0.53125e304) < 1e-3, "{total:e}");
    }
}

#[test]
fn a_synthetic_self_affine_profile_returns_its_spectrum_and_hurst_exponent() {
    // z(x) = Σ_n √(2 w_n) cos(q_n x + φ_n) on the grid lines q_n = 2πn/L of L = 1, with
    // w_n = 2 C1D(q_n) Δq of a pure power law (H = 0.8) between lines 8 and 512 and random
    // phases: its CSV, read, detrended and transformed, gives back the band variances and H.
    let (n, hurst) = (2048usize, 0.8);
    let dq = 2.0 * PI;
    let s = SelfAffine::with_rms(hurst, 8.0 * dq, 8.0 * dq, 512.0 * dq, 1e-3);
    let input: Vec<(f64, f64)> = (8..=512)
        .map(|m| (m as f64 * dq, 2.0 * s.c1d(m as f64 * dq) * dq))
        .collect();
    let put = |lo: f64, hi: f64, closed: bool| -> f64 {
        input
            .iter()
            .filter(|(q, _)| *q >= lo && (*q < hi || (closed && *q <= hi)))
            .map(|l| l.1)
            .sum()
    };
    let bands: Vec<(f64, f64, bool)> = (0..3)
        .map(|i| (8.0 * dq * 4f64.powi(i), 8.0 * dq * 4f64.powi(i + 1), i == 2))
        .collect();
    let realizations = 32;
    let (mut hann_mean, mut hann_hurst) = (vec![0.0; bands.len()], 0.0);
    let mut rng = crate::testing::SeededRng::new(11);
    for _ in 0..realizations {
        let phases: Vec<f64> = input.iter().map(|_| rng.uniform(0.0, 2.0 * PI)).collect();
        let text = csv_of(n, |x| {
            input
                .iter()
                .zip(&phases)
                .map(|(&(q, w), phi)| (2.0 * w).sqrt() * (q * x + phi).cos())
                .sum()
        });
        let profile = Profile::from_csv(&text, "self_affine.csv").unwrap();
        for window in [Window::None, Window::Hann] {
            let measured = profile
                .spectrum(None, window, Detrend::Line, "self_affine.csv")
                .unwrap();
            // H from the lines that carry the roughness.
            let (q, w): (Vec<f64>, Vec<f64>) = measured
                .wavenumbers
                .iter()
                .zip(&measured.variances)
                .filter(|(&q, _)| q >= 10.0 * dq && q <= 510.0 * dq)
                .map(|(&q, &w)| (q, w))
                .unzip();
            let fitted = super::profile::fit_hurst(&q, &w);
            if window == Window::None {
                assert!((fitted - hurst).abs() < 0.02, "H = {fitted}");
            } else {
                hann_hurst += fitted / realizations as f64;
            }
            for (i, &(lo, hi, closed)) in bands.iter().enumerate() {
                let got = measured.band_variance(lo, hi, closed);
                if window == Window::None {
                    // Without the window each line keeps its power, up to the detrending (§ profile: a
                    // few per cent of the sine parts of the lowest lines).
                    assert!(rel(got, put(lo, hi, closed)) < 0.03, "band {i}: {got:e}");
                } else {
                    hann_mean[i] += got / realizations as f64;
                }
            }
        }
    }
    // With the window, neighbouring lines mix with their random phases: one realization's band
    // power scatters by about 10 % and its fitted H by about 0.08 (the windowed periodogram is a
    // noisy estimator, as for any measured profile); on average over the phases both are right.
    for (i, &(lo, hi, closed)) in bands.iter().enumerate() {
        let expected = put(lo, hi, closed);
        assert!(
            rel(hann_mean[i], expected) < 0.1,
            "Hann, band {i}: {:e} vs {expected:e}",
            hann_mean[i]
        );
    }
    assert!(
        (hann_hurst - hurst).abs() < 0.08,
        "Hann: mean H = {hann_hurst}"
    );
}
