//! The outputs of `rubberfric prony-fit` in its output folder:
//!
//! - `material.toml`: the `[material]` section of a scene (ready to paste);
//! - `fit.json`: the data file, the shift law (given or fitted, with the per-temperature shifts
//!   of the overlaps), `G∞`, the branches, `α`, the residuals, the error per decade;
//! - `errors_per_decade.csv`: per decade of reduced frequency, the number of points and the
//!   largest and root-mean-square relative errors of `G'` and `G''`;
//! - `errors_per_temperature.csv`: the same per temperature of the data, with its shift and its
//!   measured and reduced frequency ranges;
//! - `master_curve.csv`: every point with its temperature, shift, reduced frequency, data and fit;
//! - `moduli.svg` (`log10 G'`, `log10 G''`), `tan_delta.svg`: data against fit over the reduced
//!   frequency (at most [`MAX_MARKERS`] markers per temperature: every `k`-th point of a longer
//!   sweep); `shift.svg` (multi-temperature data): `log10 a_T` against `T`.
//!
//! The warnings of the fit ([`FitReport::warnings`]) are comments at the top of `material.toml`,
//! a list in `fit.json` and lines after the tables of [`decade_table`].

use std::path::Path;

use super::{FitReport, FittedPoint};
use crate::output::plot::Plot;
use crate::output::{write_atomic, write_atomic_with, Cell, Csv};
use crate::scene::ShiftLaw;

/// The errors of one decade `[10^d, 10^{d+1})` Hz of reduced frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecadeError {
    pub decade: i32,
    pub points: usize,
    /// Largest `|G'_fit/G' − 1|`, `|G''_fit/G'' − 1|`.
    pub max_storage: f64,
    pub max_loss: f64,
    /// Root mean square over both moduli.
    pub rms: f64,
}

/// The per-decade errors, decades ascending.
pub fn decade_errors(points: &[FittedPoint]) -> Vec<DecadeError> {
    let finite = |x: f64| if x.is_finite() { x.abs() } else { 0.0 };
    // Per decade: points, largest errors, sum of squares (in the order of the points).
    let mut decades: std::collections::BTreeMap<i32, (usize, f64, f64, f64)> =
        std::collections::BTreeMap::new();
    for p in points {
        let d = p.reduced_frequency().log10().floor() as i32;
        let (es, el) = p.errors();
        let e = decades.entry(d).or_insert((0, 0.0, 0.0, 0.0));
        e.0 += 1;
        e.1 = e.1.max(finite(es));
        e.2 = e.2.max(finite(el));
        e.3 += finite(es).powi(2) + finite(el).powi(2);
    }
    decades
        .into_iter()
        .map(|(d, (n, max_storage, max_loss, sq))| DecadeError {
            decade: d,
            points: n,
            max_storage,
            max_loss,
            rms: (sq / (2 * n) as f64).sqrt(),
        })
        .collect()
}

/// The errors of the points of one temperature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TemperatureError {
    /// `None` for data without a temperature column.
    pub temperature: Option<f64>,
    /// `log10 a_T`.
    pub log10_shift: f64,
    pub points: usize,
    /// Lowest and highest measured frequency (Hz).
    pub frequency: (f64, f64),
    /// Lowest and highest reduced frequency `a_T f` (Hz).
    pub reduced: (f64, f64),
    /// Largest `|G'_fit/G' − 1|`, `|G''_fit/G'' − 1|`.
    pub max_storage: f64,
    pub max_loss: f64,
    /// Root mean square over both moduli.
    pub rms: f64,
}

/// The per-temperature errors, temperatures ascending.
pub fn temperature_errors(points: &[FittedPoint]) -> Vec<TemperatureError> {
    let mut temps: Vec<f64> = points.iter().filter_map(|p| p.data.temperature).collect();
    temps.sort_by(f64::total_cmp);
    temps.dedup();
    let group = |p: &FittedPoint| match p.data.temperature {
        Some(t) => temps.partition_point(|&u| u < t),
        None => 0,
    };
    let groups = temps.len().max(1);
    let mut out: Vec<TemperatureError> = (0..groups)
        .map(|g| TemperatureError {
            temperature: temps.get(g).copied(),
            log10_shift: 0.0,
            points: 0,
            frequency: (f64::INFINITY, 0.0),
            reduced: (f64::INFINITY, 0.0),
            max_storage: 0.0,
            max_loss: 0.0,
            rms: 0.0,
        })
        .collect();
    let finite = |x: f64| if x.is_finite() { x.abs() } else { 0.0 };
    for p in points {
        let e = &mut out[group(p)];
        let (es, el) = p.errors();
        let (es, el) = (finite(es), finite(el));
        e.log10_shift = p.log10_shift;
        e.points += 1;
        e.frequency = (
            e.frequency.0.min(p.data.frequency),
            e.frequency.1.max(p.data.frequency),
        );
        let f = p.reduced_frequency();
        e.reduced = (e.reduced.0.min(f), e.reduced.1.max(f));
        e.max_storage = e.max_storage.max(es);
        e.max_loss = e.max_loss.max(el);
        // The sum of squares until the division below.
        e.rms += es * es + el * el;
    }
    for e in &mut out {
        e.rms = (e.rms / (2 * e.points.max(1)) as f64).sqrt();
    }
    out.retain(|e| e.points > 0);
    out
}

/// Largest relative errors of `G'` and `G''` over all points.
pub fn max_errors(points: &[FittedPoint]) -> (f64, f64) {
    decade_errors(points).iter().fold((0.0, 0.0), |a, d| {
        (a.0.max(d.max_storage), a.1.max(d.max_loss))
    })
}

fn law_toml(law: &ShiftLaw) -> String {
    match law {
        ShiftLaw::Wlf(w) => format!("wlf = {{ c1 = {:e}, c2 = {:e} }}", w.c1, w.c2),
        ShiftLaw::Arrhenius(a) => {
            format!(
                "arrhenius = {{ activation_energy = {:e} }}",
                a.activation_energy
            )
        }
    }
}

/// The `[material]` section of a scene for the fit (only branches with `G_i > 0`).
pub fn material_toml(r: &FitReport) -> String {
    let (g, t) = r.fit.positive_branches();
    let mut s = format!(
        "# Fitted by `rubberfric prony-fit {}`: {} branches ({} per decade of relaxation time), \
         shear moduli ({} data{}).\n",
        r.data.file,
        g.len(),
        r.per_decade,
        r.data.modulus.name(),
        if r.data.modulus == super::Modulus::Tensile {
            ", G = E/3"
        } else {
            ""
        }
    );
    for w in &r.warnings {
        s += &format!("# warning: {w}\n");
    }
    s += "[material]\ntype = \"viscoelastic\"\n";
    s += &format!("shear_modulus = {:e}   # G∞\n", r.fit.long_term_modulus);
    s += &format!(
        "bulk_modulus = {:e}    # {}\n",
        r.bulk_modulus,
        if r.bulk_given {
            "given (--bulk-modulus)"
        } else {
            "not in DMA data: 1000·G∞ (choose with --bulk-modulus)"
        }
    );
    if let Some((law, t_ref)) = &r.shift.law {
        s += &format!("reference_temperature = {t_ref:e}\n");
        s += &format!("temperature = {t_ref:e}   # the rubber's temperature (a_T = 1 here)\n");
        s += &format!(
            "{}   # {}\n",
            law_toml(law),
            if r.shift.fitted {
                "fitted from the overlaps of the sweeps"
            } else {
                "given"
            }
        );
    }
    s += "branches = [\n";
    for (gi, ti) in g.iter().zip(&t) {
        s += &format!("  {{ modulus = {gi:e}, relaxation_time = {ti:e} }},\n");
    }
    s += "]\n";
    s
}

/// The tables printed by `prony-fit`: the errors per decade of reduced frequency, then per
/// temperature (multi-temperature data), then the warnings, one per line.
pub fn decade_table(r: &FitReport) -> String {
    let mut s = String::from(
        "reduced frequency (Hz) | points | max |dG'/G'| % | max |dG''/G''| % | rms %\n",
    );
    for d in decade_errors(&r.points) {
        s += &format!(
            "1e{:<+3} – 1e{:<+3}         | {:6} | {:14.3} | {:16.3} | {:5.3}\n",
            d.decade,
            d.decade + 1,
            d.points,
            100.0 * d.max_storage,
            100.0 * d.max_loss,
            100.0 * d.rms
        );
    }
    let temps = temperature_errors(&r.points);
    if temps.iter().any(|e| e.temperature.is_some()) {
        s += "\ntemperature | log10 a_T | points | frequency (Hz)        | a_T f (Hz)            | max |dG'/G'| % | max |dG''/G''| % | rms %\n";
        for e in &temps {
            s += &format!(
                "{:11} | {:9.4} | {:6} | {:9.3e} – {:9.3e} | {:9.3e} – {:9.3e} | {:14.3} | {:16.3} | {:5.3}\n",
                e.temperature.unwrap_or(f64::NAN),
                e.log10_shift,
                e.points,
                e.frequency.0,
                e.frequency.1,
                e.reduced.0,
                e.reduced.1,
                100.0 * e.max_storage,
                100.0 * e.max_loss,
                100.0 * e.rms
            );
        }
    }
    for w in &r.warnings {
        s += &format!("warning: {w}\n");
    }
    s
}

/// `fit.json`.
pub fn fit_json(r: &FitReport) -> serde_json::Value {
    let law = r.shift.law.as_ref().map(|(law, t_ref)| match law {
        ShiftLaw::Wlf(w) => serde_json::json!({
            "law": "wlf", "c1": w.c1, "c2": w.c2, "reference_temperature": t_ref,
            "fitted": r.shift.fitted,
        }),
        ShiftLaw::Arrhenius(a) => serde_json::json!({
            "law": "arrhenius", "activation_energy": a.activation_energy,
            "reference_temperature": t_ref, "fitted": r.shift.fitted,
        }),
    });
    let (g, _) = r.fit.positive_branches();
    let moduli: Vec<f64> = r.fit.branches.iter().map(|b| b.0).collect();
    let (es, el) = max_errors(&r.points);
    serde_json::json!({
        "format": "rubberfric prony fit",
        "file": r.data.file,
        "modulus": r.data.modulus.name(),
        "frequency_convention": "f in Hz, omega = 2 pi f, reduced frequency a_T f",
        "points": r.points.len(),
        "shift": law,
        "temperatures": r.shift.temperatures.iter().map(|(t, l, o)| serde_json::json!({
            "temperature": t, "log10_aT": l, "log10_aT_overlap": o,
        })).collect::<Vec<_>>(),
        "long_term_modulus": r.fit.long_term_modulus,
        "bulk_modulus": r.bulk_modulus,
        "per_decade": r.per_decade,
        "grid_branches": r.fit.branches.len(),
        "positive_branches": g.len(),
        "branches": r.fit.branches.iter().map(|(g, t)| serde_json::json!({
            "modulus": g, "relaxation_time": t,
        })).collect::<Vec<_>>(),
        "oscillation": super::oscillation(&moduli),
        "alpha": r.fit.alpha,
        "alpha_scan": r.fit.scan.iter().map(|(a, e, o)| serde_json::json!({"alpha": a, "rms": e, "oscillation": o})).collect::<Vec<_>>(),
        "rms_relative_residual": r.fit.rms,
        "max_relative_error_storage": es,
        "max_relative_error_loss": el,
        "warnings": r.warnings,
        "errors_per_temperature": temperature_errors(&r.points).iter().map(|e| serde_json::json!({
            "temperature": e.temperature,
            "log10_aT": e.log10_shift,
            "points": e.points,
            "frequency_hz": [e.frequency.0, e.frequency.1],
            "reduced_frequency_hz": [e.reduced.0, e.reduced.1],
            "max_relative_error_storage": e.max_storage,
            "max_relative_error_loss": e.max_loss,
            "rms": e.rms,
        })).collect::<Vec<_>>(),
        "errors_per_decade": decade_errors(&r.points).iter().map(|d| serde_json::json!({
            "decade_hz": [10f64.powi(d.decade), 10f64.powi(d.decade + 1)],
            "points": d.points,
            "max_relative_error_storage": d.max_storage,
            "max_relative_error_loss": d.max_loss,
            "rms": d.rms,
        })).collect::<Vec<_>>(),
    })
}

/// Writes every output into `out`.
pub fn write_report(r: &FitReport, out: &Path) -> Result<(), String> {
    let w = |name: &str, bytes: &[u8]| {
        write_atomic(&out.join(name), bytes)
            .map_err(|e| format!("writing {}: {e}", out.join(name).display()))
    };
    w("material.toml", material_toml(r).as_bytes())?;
    let json = serde_json::to_string_pretty(&fit_json(r)).map_err(|e| e.to_string())?;
    w("fit.json", json.as_bytes())?;
    let mut csv = Csv::new(&[
        "decade_from_hz",
        "decade_to_hz",
        "points",
        "max_rel_error_storage",
        "max_rel_error_loss",
        "rms_rel_error",
    ]);
    for d in decade_errors(&r.points) {
        csv.push_cells(vec![
            Cell::Real(10f64.powi(d.decade)),
            Cell::Real(10f64.powi(d.decade + 1)),
            Cell::Int(d.points as i64),
            Cell::Real(d.max_storage),
            Cell::Real(d.max_loss),
            Cell::Real(d.rms),
        ]);
    }
    w("errors_per_decade.csv", csv.to_text().as_bytes())?;
    let mut csv = Csv::new(&[
        "temperature",
        "log10_aT",
        "points",
        "frequency_from_hz",
        "frequency_to_hz",
        "reduced_frequency_from_hz",
        "reduced_frequency_to_hz",
        "max_rel_error_storage",
        "max_rel_error_loss",
        "rms_rel_error",
    ]);
    for e in temperature_errors(&r.points) {
        csv.push_cells(vec![
            Cell::Real(e.temperature.unwrap_or(f64::NAN)),
            Cell::Real(e.log10_shift),
            Cell::Int(e.points as i64),
            Cell::Real(e.frequency.0),
            Cell::Real(e.frequency.1),
            Cell::Real(e.reduced.0),
            Cell::Real(e.reduced.1),
            Cell::Real(e.max_storage),
            Cell::Real(e.max_loss),
            Cell::Real(e.rms),
        ]);
    }
    w("errors_per_temperature.csv", csv.to_text().as_bytes())?;
    // Streamed: one row per data point (the cells formatted as `Csv` does).
    let path = out.join("master_curve.csv");
    write_atomic_with(&path, |f| {
        use std::io::Write;
        let mut b = std::io::BufWriter::with_capacity(1 << 16, f);
        writeln!(
            b,
            "line,temperature,log10_aT,frequency_hz,reduced_frequency_hz,storage,loss,storage_fit,loss_fit"
        )?;
        for p in &r.points {
            writeln!(
                b,
                "{},{},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}",
                p.data.line,
                // Data of one temperature: an empty cell, not NaN.
                p.data
                    .temperature
                    .map_or(String::new(), |t| format!("{t:.12e}")),
                p.log10_shift,
                p.data.frequency,
                p.reduced_frequency(),
                p.master.storage,
                p.master.loss,
                p.model.0,
                p.model.1
            )?;
        }
        b.flush()
    })
    .map_err(|e| format!("writing {}: {e}", path.display()))?;
    for (name, plot) in plots(r) {
        let path = out.join(name);
        plot.write(&path)
            .map_err(|e| format!("writing {}: {e}", path.display()))?;
    }
    Ok(())
}

/// Most markers a plot draws per temperature.
pub const MAX_MARKERS: usize = 400;

/// The plots `(SVG file name, plot)`; each is written as an SVG and a PNG beside it.
pub fn plots(r: &FitReport) -> Vec<(&'static str, Plot)> {
    let (lo, hi) = r.points.iter().fold((f64::INFINITY, 0.0f64), |a, p| {
        (a.0.min(p.master.omega), a.1.max(p.master.omega))
    });
    let grid: Vec<f64> = (0..=200)
        .map(|i| lo * (hi / lo).powf(i as f64 / 200.0))
        .collect();
    let model: Vec<(f64, (f64, f64))> = grid
        .iter()
        .map(|&w| (w / (2.0 * std::f64::consts::PI), r.fit.moduli(w)))
        .collect();
    let groups: Vec<Option<f64>> = {
        let t = r.data.temperatures();
        if t.is_empty() {
            vec![None]
        } else {
            t.into_iter().map(Some).collect()
        }
    };
    let label = |t: Option<f64>, what: &str| match t {
        Some(t) => format!("{what}, T = {t}"),
        None => what.to_string(),
    };
    let shown: Vec<Vec<&FittedPoint>> = groups
        .iter()
        .map(|&t| {
            let all: Vec<&FittedPoint> = r
                .points
                .iter()
                .filter(|p| t.is_none() || p.data.temperature == t)
                .collect();
            let k = all.len().div_ceil(MAX_MARKERS).max(1);
            all.into_iter().step_by(k).collect()
        })
        .collect();
    let of = |t: Option<f64>, f: &dyn Fn(&FittedPoint) -> f64| -> Vec<(f64, f64)> {
        let g = groups.iter().position(|&u| u == t).unwrap_or(0);
        shown[g]
            .iter()
            .map(|p| (p.reduced_frequency(), f(p)))
            .collect()
    };
    let x_label = "reduced frequency a_T f (Hz)";
    let many = groups.len() > 1;
    let mut moduli = Plot::new(
        "storage and loss moduli: data (markers) and Prony fit (lines)",
        x_label,
        "log10 modulus (shear, stress unit of the data)",
    )
    .log_x();
    for &t in &groups {
        moduli = moduli.markers(
            &label(t, if many { "G'" } else { "G' data" }),
            of(t, &|p| p.master.storage.log10()),
        );
    }
    moduli = moduli.line(
        "G' fit",
        model.iter().map(|m| (m.0, m.1 .0.log10())).collect(),
    );
    for &t in &groups {
        moduli = moduli.markers(
            &label(t, if many { "G''" } else { "G'' data" }),
            of(t, &|p| {
                if p.master.loss > 0.0 {
                    p.master.loss.log10()
                } else {
                    f64::NAN
                }
            }),
        );
    }
    moduli = moduli.line(
        "G'' fit",
        model.iter().map(|m| (m.0, m.1 .1.log10())).collect(),
    );
    let mut tan = Plot::new("loss factor tan δ = G''/G': data and fit", x_label, "tan δ").log_x();
    for &t in &groups {
        tan = tan.markers(
            &label(t, "data"),
            of(t, &|p| p.master.loss / p.master.storage),
        );
    }
    tan = tan.line(
        "fit",
        model.iter().map(|m| (m.0, m.1 .1 / m.1 .0)).collect(),
    );
    let mut out = vec![("moduli.svg", moduli), ("tan_delta.svg", tan)];
    if many {
        let mut shift = Plot::new(
            "shift factor: WLF law and the overlaps of the sweeps",
            "temperature",
            "log10 a_T",
        );
        let overlap: Vec<(f64, f64)> = r
            .shift
            .temperatures
            .iter()
            .filter_map(|(t, _, o)| o.map(|o| (*t, o)))
            .collect();
        if !overlap.is_empty() {
            shift = shift.markers("overlap of neighbouring sweeps", overlap);
        }
        if let Some((law, t_ref)) = &r.shift.law {
            let ts: Vec<f64> = r.shift.temperatures.iter().map(|e| e.0).collect();
            let (a, b) = (ts[0], ts[ts.len() - 1]);
            let curve = (0..=100)
                .map(|i| a + (b - a) * i as f64 / 100.0)
                .filter_map(|t| law.log10_shift(t, *t_ref).ok().map(|l| (t, l)))
                .collect();
            shift = shift.line(
                if r.shift.fitted {
                    "WLF fit"
                } else {
                    "WLF law (given)"
                },
                curve,
            );
        }
        out.push(("shift.svg", shift));
    }
    out
}
