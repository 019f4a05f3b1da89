//! `rubberfric theory`: μ(v) of the analytic theories for a scene with `[roughness]`, written as
//! CSV tables, SVG plots and a JSON summary.
//!
//! Files in the output folder:
//!
//! - `theory.csv`: `velocity`, `persson_2d`, `persson_2d_full_contact`, `persson_1d`,
//!   `persson_1d_full_contact`, `klueppel_heinrich`, `harmonic_sum` (the linear full-contact sum
//!   over the scales' harmonics), `contact_area_2d`, `contact_area_1d`, `contact_area_kh`,
//!   `penetration_depth_kh`, `cut_off_wavenumber_kh` (Klüppel–Heinrich's `q_max = 2π/λ_min`);
//! - `theory_per_scale.csv`: the same theories per scale (`scale` 0 the finest);
//! - `scales.csv`: the harmonics (`wavelength`, `amplitude`, `q_lo`, `q_hi`, `h_over_lambda`);
//! - `theory.svg` (the three theories with contact area), `theory_full_contact.svg` (`P = 1` and
//!   the sum over harmonics), `theory_per_scale.svg`; `theory.json` (inputs, spectrum, scales).

use std::path::{Path, PathBuf};

use super::scene::TheoryScene;
use super::{harmonic_sum, klueppel_heinrich, persson_1d, persson_2d, ContactArea, FrictionCurve};
use crate::output::plot::Plot;
use crate::output::{write_atomic, Csv};
use crate::roughness::{Scale, Spectrum};

/// Default wavelength ratio between neighbouring scales (half a decade).
pub const DEFAULT_RATIO: f64 = 3.162_277_660_168_379_5;

/// All theories for one scene, pressure and list of velocities.
pub struct TheoryResults {
    pub pressure: f64,
    pub ratio: f64,
    pub scales: Vec<Scale>,
    pub persson_2d: FrictionCurve,
    pub persson_2d_full: FrictionCurve,
    pub persson_1d: FrictionCurve,
    pub persson_1d_full: FrictionCurve,
    pub klueppel_heinrich: FrictionCurve,
    pub penetration_depth: Vec<f64>,
    /// Klüppel–Heinrich's upper cut-off `q_max(v) = 2π/λ_min`.
    pub cut_off_kh: Vec<f64>,
    /// `harmonic_sum[i][s]`: `(k_s h_s)² Im E*(k_s v_i)/(4σ0)` of scale `s`'s harmonic.
    pub harmonic_sum: Vec<Vec<f64>>,
}

/// Evaluates every theory; `pressure > 0`, `velocities > 0` (finite), `ratio > 1`.
pub fn compute(
    scene: &TheoryScene,
    pressure: f64,
    velocities: &[f64],
    ratio: f64,
) -> Result<TheoryResults, String> {
    if !(pressure.is_finite() && pressure > 0.0) {
        return Err(format!(
            "--pressure {pressure}: expected a finite pressure > 0"
        ));
    }
    if velocities.is_empty() || velocities.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err("--velocity: expected finite velocities > 0".into());
    }
    let spectrum: &Spectrum = &scene.spectrum;
    let scales = spectrum.scales(ratio).map_err(|e| e.to_string())?;
    let nodes = spectrum.nodes(ratio).map_err(|e| e.to_string())?;
    let rubber = &scene.rubber;
    let kh = klueppel_heinrich(rubber, spectrum, &nodes, &scales, pressure, velocities);
    let harmonics: Vec<(f64, f64)> = scales
        .iter()
        .map(|s| (s.wavenumber(), s.amplitude))
        .collect();
    let (v, p0) = (velocities, pressure);
    Ok(TheoryResults {
        pressure,
        ratio,
        persson_2d: persson_2d(
            rubber,
            spectrum,
            &nodes,
            &scales,
            p0,
            v,
            ContactArea::Persson,
        ),
        persson_2d_full: persson_2d(rubber, spectrum, &nodes, &scales, p0, v, ContactArea::Full),
        persson_1d: persson_1d(
            rubber,
            spectrum,
            &nodes,
            &scales,
            p0,
            v,
            ContactArea::Persson,
        ),
        persson_1d_full: persson_1d(rubber, spectrum, &nodes, &scales, p0, v, ContactArea::Full),
        klueppel_heinrich: kh.curve,
        penetration_depth: kh.depth,
        cut_off_kh: kh.cut_off,
        harmonic_sum: velocities
            .iter()
            .map(|&v| harmonic_sum(rubber, &harmonics, pressure, v))
            .collect(),
        scales,
    })
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("cannot write {}: {e}", path.display())
}

/// Writes the files of the module doc into `out` (created); returns their paths.
pub fn write(scene: &TheoryScene, r: &TheoryResults, out: &Path) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("--out {}: {e}", out.display()))?;
    let mut written = Vec::new();
    let v = &r.persson_1d.velocities;
    // Units in the headers: `name [unit]` (of the scene's [units]); the others are dimensionless.
    let u = &scene.units;
    let velocity = format!("velocity [{}/{}]", u.length, u.time);
    let length = |name: &str| format!("{name} [{}]", u.length);
    let per_length = |name: &str| format!("{name} [1/{}]", u.length);
    let (wavelength, amplitude) = (length("wavelength"), length("amplitude"));
    let (q_lo, q_hi) = (per_length("q_lo"), per_length("q_hi"));
    let depth = length("penetration_depth_kh");
    let cut_off = per_length("cut_off_wavenumber_kh");
    let mut table = Csv::new(&[
        &velocity,
        "persson_2d",
        "persson_2d_full_contact",
        "persson_1d",
        "persson_1d_full_contact",
        "klueppel_heinrich",
        "harmonic_sum",
        "contact_area_2d",
        "contact_area_1d",
        "contact_area_kh",
        &depth,
        &cut_off,
    ]);
    for (i, &vi) in v.iter().enumerate() {
        table.push(vec![
            vi,
            r.persson_2d.mu[i],
            r.persson_2d_full.mu[i],
            r.persson_1d.mu[i],
            r.persson_1d_full.mu[i],
            r.klueppel_heinrich.mu[i],
            r.harmonic_sum[i].iter().sum(),
            r.persson_2d.contact_area[i],
            r.persson_1d.contact_area[i],
            r.klueppel_heinrich.contact_area[i],
            r.penetration_depth[i],
            r.cut_off_kh[i],
        ]);
    }
    let path = out.join("theory.csv");
    table.write(&path).map_err(io(&path))?;
    written.push(path);

    let mut per_scale = Csv::new(&[
        &velocity,
        "scale",
        &wavelength,
        "persson_2d",
        "persson_1d",
        "persson_1d_full_contact",
        "klueppel_heinrich",
        "harmonic",
    ]);
    for (i, &vi) in v.iter().enumerate() {
        for (s, sc) in r.scales.iter().enumerate() {
            use crate::output::Cell::{Int, Real};
            per_scale.push_cells(vec![
                Real(vi),
                Int(s as i64),
                Real(sc.wavelength),
                Real(r.persson_2d.per_scale[i][s]),
                Real(r.persson_1d.per_scale[i][s]),
                Real(r.persson_1d_full.per_scale[i][s]),
                Real(r.klueppel_heinrich.per_scale[i][s]),
                Real(r.harmonic_sum[i][s]),
            ]);
        }
    }
    let path = out.join("theory_per_scale.csv");
    per_scale.write(&path).map_err(io(&path))?;
    written.push(path);

    let mut scales = Csv::new(&[
        "scale",
        &wavelength,
        &amplitude,
        &q_lo,
        &q_hi,
        "h_over_lambda",
    ]);
    for (s, sc) in r.scales.iter().enumerate() {
        use crate::output::Cell::{Int, Real};
        scales.push_cells(vec![
            Int(s as i64),
            Real(sc.wavelength),
            Real(sc.amplitude),
            Real(sc.q_lo),
            Real(sc.q_hi),
            Real(sc.amplitude / sc.wavelength),
        ]);
    }
    let path = out.join("scales.csv");
    scales.write(&path).map_err(io(&path))?;
    written.push(path);

    let units = &scene.units;
    let x_label = format!("sliding velocity v ({}/{})", units.length, units.time);
    let curve = |mu: &[f64]| {
        v.iter()
            .copied()
            .zip(mu.iter().copied())
            .collect::<Vec<_>>()
    };
    let sum: Vec<f64> = r.harmonic_sum.iter().map(|h| h.iter().sum()).collect();
    let plot = Plot::new(
        &format!(
            "analytic hysteresis friction, p0 = {} {}",
            r.pressure, units.stress
        ),
        &x_label,
        "friction coefficient μ",
    )
    .log_x()
    .line("Persson 2D (isotropic)", curve(&r.persson_2d.mu))
    .line("Persson 1D (line scan)", curve(&r.persson_1d.mu))
    .line("Klüppel–Heinrich", curve(&r.klueppel_heinrich.mu));
    let path = out.join("theory.svg");
    let png = plot.write(&path).map_err(io(&path))?;
    written.push(path);
    written.push(png);

    let plot = Plot::new(
        &format!("full contact, p0 = {} {}", r.pressure, units.stress),
        &x_label,
        "friction coefficient μ",
    )
    .log_x()
    .line("Persson 1D, P = 1", curve(&r.persson_1d_full.mu))
    .line("Persson 2D, P = 1", curve(&r.persson_2d_full.mu))
    .markers("Σ harmonics (k h)² Im E*(kv)/(4 p0)", curve(&sum));
    let path = out.join("theory_full_contact.svg");
    let png = plot.write(&path).map_err(io(&path))?;
    written.push(path);
    written.push(png);

    let mut plot = Plot::new("Persson 1D per scale", &x_label, "friction coefficient μ")
        .log_x()
        .line("total", curve(&r.persson_1d.mu));
    for (s, sc) in r.scales.iter().enumerate().take(5) {
        let part: Vec<f64> = r.persson_1d.per_scale.iter().map(|p| p[s]).collect();
        plot = plot.line(
            &format!("scale {s}: λ = {:.3e}", sc.wavelength),
            curve(&part),
        );
    }
    let path = out.join("theory_per_scale.svg");
    let png = plot.write(&path).map_err(io(&path))?;
    written.push(path);
    written.push(png);

    let spectrum = match &scene.spectrum {
        Spectrum::SelfAffine(s) => serde_json::json!({
            "type": "self_affine", "hurst": s.hurst, "lowest_wavenumber": s.lowest,
            "roll_off_wavenumber": s.roll_off, "cut_off_wavenumber": s.cut_off, "c_q0": s.c_q0,
            "rms_height": s.variance().sqrt(), "rms_height_2d": s.variance_2d().sqrt(),
        }),
        Spectrum::Lines(l) => serde_json::json!({
            "type": "lines", "lines": l.wavenumbers.len(), "hurst": l.hurst,
            "lowest_wavenumber": l.wavenumbers[0], "rms_height": l.variance().sqrt(),
        }),
    };
    let json = serde_json::json!({
        "scene": scene.file.display().to_string(),
        "pressure": r.pressure,
        "wavelength_ratio": r.ratio,
        "spectrum": spectrum,
        "scales": r.scales.iter().map(|s| serde_json::json!({
            "wavelength": s.wavelength, "amplitude": s.amplitude, "q_lo": s.q_lo, "q_hi": s.q_hi,
        })).collect::<Vec<_>>(),
        "conventions": "C1D line-scan spectrum, <z^2> = 2 int_0^inf C1D dq; scales finest first; docs/theory.md §18",
    });
    let path = out.join("theory.json");
    let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
    write_atomic(&path, text.as_bytes()).map_err(io(&path))?;
    written.push(path);
    Ok(written)
}
