//! The Prony fit of DMA data (docs/prony-fit.md) on the synthetic sets of `scripts/dma-synthetic`
//! (tests/data/dma/): a known 12-branch series is reproduced within 1 %, its WLF constants are
//! recovered from 5 temperatures, 2 % noise gives neither negative nor oscillating branches, the
//! fitted material is a valid scene section with the temperature shift, and every bad file stops
//! with its named error.

mod support;

use std::path::{Path, PathBuf};

use rubberfric::dma::{self, report, FitOptions, FitReport, Modulus};
use rubberfric::scene::{Scene, ShiftLaw};
use support::*;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/dma")
        .join(name)
}

fn fit(name: &str, per_decade: usize) -> FitReport {
    let options = FitOptions {
        per_decade,
        law: None,
        reference_temperature: None,
        bulk_modulus: None,
    };
    dma::prony_fit(&data(name), None, &options).unwrap()
}

fn wlf(r: &FitReport) -> (f64, f64, f64) {
    match r.shift.law {
        Some((ShiftLaw::Wlf(w), t_ref)) => (w.c1, w.c2, t_ref),
        ref other => panic!("expected a WLF law, found {other:?}"),
    }
}

/// Largest relative deviation of the fit from the noise-free moduli of `clean` (same rows) over
/// the points at least `margin` decades inside the range of reduced frequencies.
fn deviation_from(r: &FitReport, clean: &str, margin: f64) -> (f64, f64) {
    let truth = dma::read_dma(&data(clean), Some(Modulus::Shear)).unwrap();
    assert_eq!(truth.points.len(), r.points.len());
    let x = |p: &dma::FittedPoint| p.reduced_frequency().log10();
    let lo = r.points.iter().map(x).fold(f64::INFINITY, f64::min) + margin;
    let hi = r.points.iter().map(x).fold(f64::NEG_INFINITY, f64::max) - margin;
    r.points
        .iter()
        .zip(&truth.points)
        .filter(|(p, _)| (lo..=hi).contains(&x(p)))
        .fold((0.0f64, 0.0f64), |acc, (p, t)| {
            assert_eq!(p.data.frequency, t.frequency);
            (
                acc.0.max((p.model.0 / t.storage - 1.0).abs()),
                acc.1.max((p.model.1 / t.loss - 1.0).abs()),
            )
        })
}

fn branch_moduli(r: &FitReport) -> Vec<f64> {
    r.fit.branches.iter().map(|b| b.0).collect()
}

#[test]
fn a_known_series_is_reproduced_within_one_percent() {
    let r = fit("synthetic_master.csv", 1);
    let (es, el) = report::max_errors(&r.points);
    assert!(
        es < 0.01 && el < 0.01,
        "max errors G' {es:.2e}, G'' {el:.2e}"
    );
    assert!(r.shift.law.is_none());
    // G∞ = 1e6 of the series; the data reach down to 1e-4 Hz, where the slowest branch
    // (τ = 1e4 s) still adds to G'.
    assert!(
        (r.fit.long_term_modulus / 1e6 - 1.0).abs() < 0.1,
        "{}",
        r.fit.long_term_modulus
    );
}

#[test]
fn five_temperatures_give_back_the_wlf_constants_and_the_series() {
    let r = fit("synthetic_5T.csv", 1);
    let (c1, c2, t_ref) = wlf(&r);
    assert_eq!(t_ref, 10.0, "the median temperature is the reference");
    assert!(
        (c1 / 8.86 - 1.0).abs() < 1e-3 && (c2 / 101.6 - 1.0).abs() < 1e-3,
        "C1 = {c1}, C2 = {c2}"
    );
    let (es, el) = report::max_errors(&r.points);
    assert!(
        es < 0.01 && el < 0.01,
        "max errors G' {es:.2e}, G'' {el:.2e}"
    );
    // The overlap shifts themselves lie on the fitted law.
    for (t, law, overlap) in &r.shift.temperatures {
        let o = overlap.expect("fitted shifts carry the overlap values");
        assert!((o - law).abs() < 0.01, "T = {t}: {o} against {law}");
    }
}

#[test]
fn two_percent_noise_gives_no_negative_and_no_oscillating_branches() {
    // The 12-branch series (one branch per decade) on its own grid density.
    let r = fit("synthetic_5T_noisy.csv", 1);
    assert_eq!(r.data.modulus, Modulus::Tensile, "E', E'' columns");
    let g = branch_moduli(&r);
    assert!(g.iter().all(|&x| x >= 0.0), "{g:?}");
    assert!(
        dma::oscillation(&g) <= 1,
        "oscillation {}: {g:?}",
        dma::oscillation(&g)
    );
    let (c1, c2, _) = wlf(&r);
    assert!(
        (c1 / 8.86 - 1.0).abs() < 0.02 && (c2 / 101.6 - 1.0).abs() < 0.02,
        "C1 = {c1}, C2 = {c2}"
    );
    // Against the noise-free moduli: within 4 % (measured 3.1 %) but for the outer half decade at either end,
    // where the last few noisy points pull the fit (within 7 % there).
    let (ds, dl) = deviation_from(&r, "synthetic_5T.csv", 0.5);
    assert!(
        ds < 0.04 && dl < 0.04,
        "against the noise-free moduli: G' {ds:.2e}, G'' {dl:.2e}"
    );
    let (ds, dl) = deviation_from(&r, "synthetic_5T.csv", 0.0);
    assert!(ds < 0.07 && dl < 0.07, "G' {ds:.2e}, G'' {dl:.2e}");

    // A continuous spectrum, two branches per decade.
    let r = fit("compound20_noisy.csv", 2);
    let g = branch_moduli(&r);
    assert!(g.iter().all(|&x| x >= 0.0));
    assert!(
        dma::oscillation(&g) <= 1,
        "oscillation {}: {g:?}",
        dma::oscillation(&g)
    );
    let (ds, dl) = deviation_from(&r, "compound20.csv", 0.5);
    assert!(
        ds < 0.03 && dl < 0.03,
        "against the noise-free moduli: G' {ds:.2e}, G'' {dl:.2e}"
    );
}

/// The unregularized end of the α scan does oscillate on a grid finer than the data resolve:
/// the penalty is what removes it (the measure can fail).
#[test]
fn without_smoothing_the_fine_grid_oscillates() {
    let r = fit("synthetic_5T_noisy.csv", 2);
    let (alpha, _, osc) = r.fit.scan[0];
    assert_eq!(alpha, 1e-8);
    assert!(osc > 3, "oscillation {osc} at α = {alpha}");
}

#[test]
fn the_fitted_material_is_a_valid_scene_section_shifted_by_temperature() {
    let r = fit("compound20.csv", 2);
    let (_, pos) = r.fit.positive_branches();
    assert_eq!(pos.len(), 20, "the 20-branch compound");
    let section = report::material_toml(&r);
    // The default scene with the fitted [material] in place of its own.
    let default = rubberfric::scene::DEFAULT_SCENE;
    let (head, rest) = default.split_once("[material]").unwrap();
    let (_, tail) = rest.split_once("[contact]").unwrap();
    let text = format!("{head}{section}\n[contact]{tail}");
    let scene = Scene::from_str(&text, "fitted.toml").unwrap();
    scene.validate().unwrap();
    let shift = scene.material.temperature_shift().unwrap().unwrap();
    assert_eq!(shift.reference_temperature, 20.0);
    // At 50 degrees every relaxation time is a_T(50) times shorter than at 20.
    let mut warm = scene.clone();
    warm.material.set_temperature(50.0).unwrap();
    let (c1, c2, _) = wlf(&r);
    let a = 10f64.powf(-c1 * 30.0 / (c2 + 30.0));
    let cold = rubberfric::rve::linear_params(&scene);
    let hot = rubberfric::rve::linear_params(&warm);
    for (t0, t1) in cold.relaxation_times.iter().zip(&hot.relaxation_times) {
        assert!((t1 / t0 / a - 1.0).abs() < 1e-12);
    }
}

#[test]
fn the_command_writes_the_report() {
    let out = scratch("prony-fit-cli");
    let file = data("synthetic_5T.csv");
    let o = run(&[
        "prony-fit",
        file.to_str().unwrap(),
        "--per-decade",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_success(&o, "prony-fit");
    let log = text(&o);
    assert!(
        log.contains("[material]") && log.contains("wlf = { c1 = "),
        "{log}"
    );
    for f in [
        "material.toml",
        "fit.json",
        "errors_per_decade.csv",
        "errors_per_temperature.csv",
        "master_curve.csv",
        "moduli.svg",
        "tan_delta.svg",
        "shift.svg",
        "moduli.png",
        "tan_delta.png",
        "shift.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let j = read_json(&out.join("fit.json"));
    assert!(num(&j, "max_relative_error_loss") < 0.01);
    // Given constants are used as given.
    let o = run(&[
        "prony-fit",
        file.to_str().unwrap(),
        "--wlf",
        "8.86,101.6",
        "--reference-temperature",
        "10",
        "--per-decade",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_success(&o, "prony-fit --wlf");
    let j = read_json(&out.join("fit.json"));
    assert_eq!(j["shift"]["c1"].as_f64(), Some(8.86));
    assert_eq!(j["shift"]["fitted"], serde_json::json!(false));
    let o = run(&["prony-fit", file.to_str().unwrap(), "--wlf", "8.86,101.6"]);
    assert!(!o.status.success() && text(&o).contains("--wlf needs --reference-temperature"));
}

#[test]
fn bad_files_stop_with_named_errors() {
    let dir = data("bad");
    let expected = std::fs::read_to_string(dir.join("EXPECTED")).unwrap();
    let mut n = 0;
    for line in expected.lines().filter(|l| !l.starts_with('#')) {
        let (file, fragment) = line.split_once(" | ").unwrap();
        let path = dir.join(file);
        let o = run(&[
            "prony-fit",
            path.to_str().unwrap(),
            "--out",
            scratch("bad-dma").to_str().unwrap(),
        ]);
        let log = text(&o);
        assert!(!o.status.success(), "{file}: {log}");
        assert!(
            log.contains(&format!("{}", path.display())) && log.contains(fragment),
            "{file}: expected `{fragment}` in\n{log}"
        );
        assert!(!log.contains("panicked"), "{log}");
        n += 1;
    }
    assert_eq!(n, 7);
}

/// The 12-branch series of `scripts/dma-synthetic` (`G∞ = 1 MPa`, `τ_i = 10^{−7} … 10^{4}` s,
/// `log10 G_i = 7.3 − 0.05 (log10 τ_i + 3)²`): `(G', G'')` at `ω`.
fn series(omega: f64) -> (f64, f64) {
    (0..12).fold((1e6, 0.0), |(gp, gpp), i| {
        let tau = 10f64.powi(i - 7);
        let g = 10f64.powf(7.3 - 0.05 * (tau.log10() + 3.0).powi(2));
        let wt = omega * tau;
        (
            gp + g * wt * wt / (1.0 + wt * wt),
            gpp + g * wt / (1.0 + wt * wt),
        )
    })
}

/// A DMA file of [`series`]: at each temperature `per_sweep` frequencies evenly in `log10 f`
/// over `[lo, hi]` decades, shifted by the WLF law `(c1, c2)` at `t_ref`.
fn write_sweeps(
    path: &Path,
    temps: &[f64],
    (lo, hi, per_sweep): (f64, f64, usize),
    (c1, c2, t_ref): (f64, f64, f64),
) {
    use std::io::Write;
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    writeln!(f, "frequency,G',G'',temperature").unwrap();
    for &t in temps {
        let a = 10f64.powf(-c1 * (t - t_ref) / (c2 + t - t_ref));
        for k in 0..per_sweep {
            let freq = 10f64.powf(lo + (hi - lo) * k as f64 / (per_sweep - 1) as f64);
            let (gp, gpp) = series(2.0 * std::f64::consts::PI * a * freq);
            writeln!(f, "{freq:.10e},{gp:.10e},{gpp:.10e},{t}").unwrap();
        }
    }
}

/// The tester's case: 7 temperatures 10 degrees apart, 0.1–100 Hz (6 points per decade), WLF
/// 17.44/51.6 at 20. Neighbouring shifts are 13.2, 6.85, 4.19, 2.83, 2.04 and 1.54 decades, so
/// the four lowest pairs have less than the half decade in common that fixes a shift.
fn non_overlapping(dir: &Path) -> PathBuf {
    let path = dir.join("seven_sweeps.csv");
    let temps = [-10.0, 0.0, 10.0, 20.0, 30.0, 40.0, 50.0];
    write_sweeps(&path, &temps, (-1.0, 2.0, 19), (17.44, 51.6, 20.0));
    path
}

#[test]
fn sweeps_that_do_not_overlap_stop_with_the_pairs_named() {
    let dir = scratch("prony-fit-apart");
    let path = non_overlapping(&dir);
    let options = FitOptions {
        per_decade: 2,
        law: None,
        reference_temperature: None,
        bulk_modulus: None,
    };
    let message = match dma::prony_fit(&path, None, &options) {
        Err(e) => e,
        Ok(r) => {
            let (c1, c2, _) = wlf(&r);
            let (es, el) = report::max_errors(&r.points);
            panic!(
                "fitted C1 = {c1}, C2 = {c2} (true 17.44, 51.6) from sweeps that do not overlap, max errors \
                 G' {es:.3}, G'' {el:.3}"
            )
        }
    };
    let sweep = "(1.000e-1 Hz … 1.000e2 Hz)";
    for (a, b) in [(-10, 0), (0, 10), (10, 20), (20, 30)] {
        let pair = format!("T = {a} {sweep} and T = {b} {sweep}");
        assert!(message.contains(&pair), "`{pair}` not named in\n{message}");
    }
    for (a, b) in [(30, 40), (40, 50)] {
        let pair = format!("T = {a} {sweep} and T = {b} {sweep}");
        assert!(!message.contains(&pair), "`{pair}` overlaps:\n{message}");
    }
    assert!(
        message.contains("4 of the 6 pairs") && message.contains("--wlf C1,C2"),
        "{message}"
    );
    // The sweeps moved by the bound shift, in Hz on the lower temperature's scale.
    assert!(
        message.contains("covers 3.162e-4 Hz … 3.162e-1 Hz against 1.000e-1 Hz … 1.000e2 Hz"),
        "{message}"
    );
    let o = run(&[
        "prony-fit",
        path.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(
        log.contains(path.to_str().unwrap()) && log.contains("do not overlap enough"),
        "{log}"
    );
    assert!(!log.contains("panicked"), "{log}");
}

/// Per temperature of `master_curve.csv`: `(T, points, max |G'_fit/G' − 1|, max |G''_fit/G'' − 1|)`.
fn errors_from_master_curve(out: &Path) -> Vec<(f64, usize, f64, f64)> {
    let text = std::fs::read_to_string(out.join("master_curve.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, s, l, sf, lf) = (
        col("temperature"),
        col("storage"),
        col("loss"),
        col("storage_fit"),
        col("loss_fit"),
    );
    let mut out: Vec<(f64, usize, f64, f64)> = Vec::new();
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let es = (v[sf] / v[s] - 1.0).abs();
        let el = (v[lf] / v[l] - 1.0).abs();
        match out.iter_mut().find(|e| e.0 == v[t]) {
            Some(e) => *e = (e.0, e.1 + 1, e.2.max(es), e.3.max(el)),
            None => out.push((v[t], 1, es, el)),
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[test]
fn a_given_law_fits_sweeps_that_do_not_overlap_and_names_the_gaps() {
    let dir = scratch("prony-fit-apart-given");
    let path = non_overlapping(&dir);
    let out = dir.join("out");
    let o = run(&[
        "prony-fit",
        path.to_str().unwrap(),
        "--wlf",
        "17.44,51.6",
        "--reference-temperature",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_success(&o, "prony-fit --wlf");
    let log = text(&o);
    let j = read_json(&out.join("fit.json"));
    assert_eq!(j["shift"]["c1"].as_f64(), Some(17.44));
    let warnings: Vec<String> = j["warnings"]
        .as_array()
        .unwrap_or_else(|| panic!("no warnings in fit.json: {j}"))
        .iter()
        .map(|w| w.as_str().unwrap().to_string())
        .collect();
    // The gaps of the shifted sweeps, from the warm end: each between the temperatures on
    // either side, with the gap log10 a_T(T) − log10 a_T(T + 10) − 3 decades.
    let shift = |t: f64| -17.44 * (t - 20.0) / (51.6 + t - 20.0);
    for (warm, cold) in [(20.0, 10.0), (10.0, 0.0), (0.0, -10.0)] {
        let gap = shift(cold) - shift(warm) - 3.0;
        let text = format!("T = {warm} reaches");
        let w = warnings
            .iter()
            .find(|w| w.contains(&text) && w.contains(&format!("T = {cold} starts")))
            .unwrap_or_else(|| panic!("no gap between {warm} and {cold} in {warnings:?}"));
        assert!(w.contains(&format!("a gap of {gap:.2} decades")), "{w}");
        assert!(log.contains(w.as_str()), "warning not printed: {w}");
    }
    // The per-temperature errors in fit.json and errors_per_temperature.csv are those of the
    // points in master_curve.csv.
    let recomputed = errors_from_master_curve(&out);
    let listed = j["errors_per_temperature"].as_array().unwrap();
    assert_eq!(listed.len(), 7);
    let csv = std::fs::read_to_string(out.join("errors_per_temperature.csv")).unwrap();
    assert_eq!(csv.lines().count(), 8, "{csv}");
    for (e, (t, n, es, el)) in listed.iter().zip(&recomputed) {
        assert_eq!(num(e, "temperature"), *t);
        assert_eq!(num(e, "points") as usize, *n);
        let (js, jl) = (
            num(e, "max_relative_error_storage"),
            num(e, "max_relative_error_loss"),
        );
        assert!(
            (js - es).abs() <= 1e-9 * es.max(1e-3) && (jl - el).abs() <= 1e-9 * el.max(1e-3),
            "T = {t}: {js} {jl} against {es} {el}"
        );
        assert!(log.contains(&format!("{t:11} | ")), "T = {t} not printed");
    }
    // Where the shifted sweeps lie inside the series' relaxation times (20 … 50) the fit
    // follows the data; the colder sweeps reach 10^10 … 10^26 Hz, the glassy limit, where
    // G''/G' falls below 10⁻⁶ (the floor of the fit's weights), and are named.
    for (t, _, es, el) in &recomputed {
        if *t >= 20.0 {
            assert!(*es < 0.05 && *el < 0.1, "T = {t}: {es} {el}");
        } else if *el > 0.1 {
            assert!(
                warnings
                    .iter()
                    .any(|w| w.contains(&format!("misses the data at T = {t} "))),
                "T = {t}: {el} not warned in {warnings:?}"
            );
        }
    }
}

/// CPU time (s) of the finished children of this process.
fn children_cpu() -> f64 {
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut u) };
    let t = |v: libc::timeval| v.tv_sec as f64 + 1e-6 * v.tv_usec as f64;
    t(u.ru_utime) + t(u.ru_stime)
}

/// 10⁶ rows (5 temperatures × 2·10⁵ frequencies, 0.01–100 Hz, the 12-branch series with WLF
/// 8.86/101.6 at 10): the whole command within 10 s of CPU, the constants and the series as
/// from the 105-row file.
#[test]
fn a_million_rows_fit_within_ten_seconds() {
    let dir = scratch("prony-fit-million");
    let path = dir.join("million.csv");
    write_sweeps(
        &path,
        &[-20.0, -5.0, 10.0, 25.0, 40.0],
        (-2.0, 2.0, 200_000),
        (8.86, 101.6, 10.0),
    );
    let out = dir.join("out");
    let (cpu0, wall0) = (children_cpu(), std::time::Instant::now());
    let o = run(&[
        "prony-fit",
        path.to_str().unwrap(),
        "--per-decade",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (cpu, wall) = (children_cpu() - cpu0, wall0.elapsed().as_secs_f64());
    assert_success(&o, "prony-fit of 10⁶ rows");
    eprintln!("prony-fit of 10⁶ rows: {cpu:.2} s CPU, {wall:.2} s wall");
    assert!(cpu <= 10.0, "{cpu:.1} s CPU ({wall:.1} s wall)");
    let j = read_json(&out.join("fit.json"));
    assert_eq!(num(&j, "points"), 1e6);
    let (c1, c2) = (num(&j, "shift.c1"), num(&j, "shift.c2"));
    assert!(
        (c1 / 8.86 - 1.0).abs() < 1e-3 && (c2 / 101.6 - 1.0).abs() < 1e-3,
        "C1 = {c1}, C2 = {c2}"
    );
    let (es, el) = (
        num(&j, "max_relative_error_storage"),
        num(&j, "max_relative_error_loss"),
    );
    assert!(
        es < 0.01 && el < 0.01,
        "max errors G' {es:.2e}, G'' {el:.2e}"
    );
    // The plots stay plots: at most 400 markers per temperature and series.
    let svg = std::fs::metadata(out.join("moduli.svg")).unwrap().len();
    assert!(svg < 2_000_000, "moduli.svg has {svg} bytes");
}
