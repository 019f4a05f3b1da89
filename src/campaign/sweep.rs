//! Parameter sweeps: μ over a grid of nominal pressures and sliding velocities.
//!
//! Each grid point is a full run of the scene with `loading.pressure` and `loading.velocity`
//! replaced (validated like a scene of its own); all runs share one PETSc. Outputs in the sweep
//! directory: `sweep.csv` (one row per run), `mu_vs_velocity.svg` (μ against log v per pressure,
//! with the linear full-contact theory where it applies), `mu_vs_pressure.svg` (μ against p per
//! velocity), and each run's `result.json`/`timeseries.csv` under `runs/`; `failures.txt` lists
//! the points whose run failed, with the reason; `scene.toml` and `grid.toml` keep the scene and
//! the grid. The whole grid is validated before the first run, `sweep.csv` grows as the points
//! finish, and a failed point does not end the sweep. A resumed sweep keeps the points already
//! in `sweep.csv` and runs the others. Per point, `sweep.csv` also holds the steady estimate and
//! the uncertainty of μ ([`crate::friction::homogenize::transient_uncertainty`]), which
//! [`crate::friction_table`] turns into a friction law.
//!
//! With `--temperature LIST` the grid has a third axis, the rubber's temperature
//! (`[material] temperature`, docs/theory.md §21): `sweep.csv` gains the columns `temperature`
//! and `log10_aT`, the runs are `runs/pXX_vYY_tZZ`, the μ(v) plot has a curve per pressure and
//! temperature, and `mu_master_curve.svg` plots μ against the reduced velocity `a_T v`, on which
//! the temperatures collapse onto one master curve. Without it every file is as before.

use std::path::Path;

use crate::output::plot::Plot;
use crate::output::{write_atomic, Cell, Csv};
use crate::petsc::Petsc;
use crate::rve::RveSpec;
use crate::scene::Scene;

use crate::friction::homogenize::{steady_estimate, transient_uncertainty};
use crate::report::results;

/// Parses a list of values: `"0.1,1,10"` or a log-spaced range `"1e-2:1e2:9"` (start:end:count).
pub fn parse_values(spec: &str, what: &str) -> Result<Vec<f64>, String> {
    let bad = |s: &str| {
        format!(
            "--{what}: cannot read `{}` as a number (expected e.g. 0.1,1,10 or 1e-2:1e2:9)",
            crate::scene::echo(s)
        )
    };
    let parts: Vec<&str> = spec.split(':').collect();
    let values = match parts.as_slice() {
        [a, b, n] => {
            let (a, b) = (
                a.trim().parse::<f64>().map_err(|_| bad(a))?,
                b.trim().parse::<f64>().map_err(|_| bad(b))?,
            );
            let n: usize = n.trim().parse().map_err(|_| bad(n))?;
            if !(a > 0.0 && b > 0.0) || n < 2 {
                return Err(format!("--{what}: a log-spaced range needs positive ends and at least 2 values, found `{}`", crate::scene::echo(spec)));
            }
            (0..n)
                .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
                .collect()
        }
        [_] => spec
            .split(',')
            .map(|s| s.trim().parse::<f64>().map_err(|_| bad(s)))
            .collect::<Result<Vec<_>, _>>()?,
        _ => {
            return Err(format!(
                "--{what}: expected a list `a,b,c` or a range `start:end:count`, found `{}`",
                crate::scene::echo(spec)
            ))
        }
    };
    if values.is_empty() {
        return Err(format!("--{what}: no values"));
    }
    Ok(values)
}

/// One sweep row.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub pressure: f64,
    pub velocity: f64,
    /// The rubber's temperature (sweeps with a temperature axis).
    pub temperature: Option<f64>,
    /// The last whole period's `⟨F_T⟩/⟨F_N⟩`, its smallest and largest `μ(t)`.
    pub mu: Option<f64>,
    pub mu_min: Option<f64>,
    pub mu_max: Option<f64>,
    pub steady: bool,
    /// Geometric extrapolation of the period averages ([`crate::friction::homogenize::steady_estimate`]).
    pub mu_steady_estimate: Option<f64>,
    /// Uncertainty of `mu` as the periodic value ([`crate::friction::homogenize::transient_uncertainty`]).
    pub mu_uncertainty: Option<f64>,
    pub sliding_periods: usize,
    pub mu_linear: Option<f64>,
    pub contact_fraction: f64,
    pub newton_iterations: usize,
    pub wall_s: f64,
}

/// A grid point that did not produce a result, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepFailure {
    pub pressure: f64,
    pub velocity: f64,
    pub temperature: Option<f64>,
    pub reason: String,
}

/// What a sweep did: the grid's finished points (kept or run), the failures, and how many
/// points ran in this invocation.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    pub points: Vec<SweepPoint>,
    pub failures: Vec<SweepFailure>,
    pub runs: usize,
    /// Stopped by SIGINT, SIGTERM or SIGUSR1 after the point in progress: the points done are
    /// written, `--resume` runs the others.
    pub interrupted: bool,
}

/// The grid of a sweep, as `grid.toml` in the sweep folder stores it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepGrid {
    pub pressures: Vec<f64>,
    pub velocities: Vec<f64>,
    /// The temperature axis (empty: none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub temperatures: Vec<f64>,
}

/// The file names of a sweep folder.
pub const SWEEP_CSV: &str = "sweep.csv";
pub const GRID_FILE: &str = "grid.toml";
pub const SCENE_FILE: &str = "scene.toml";
pub const FAILURES_FILE: &str = "failures.txt";

/// Whether two grid values are the same point (`sweep.csv` keeps 13 significant digits).
pub fn same_value(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-11 * a.abs().max(b.abs())
}

/// Reads the grid stored in a sweep folder, `None` when it has none.
pub fn read_grid(dir: &Path) -> Result<Option<SweepGrid>, String> {
    let path = dir.join(GRID_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    toml::from_str(&text)
        .map(Some)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// The scene stored in a sweep folder, `None` when it has none.
pub fn read_scene(dir: &Path) -> Result<Option<Scene>, String> {
    let path = dir.join(SCENE_FILE);
    match std::fs::read_to_string(&path) {
        Ok(text) => Scene::from_str(&text, &path.display().to_string())
            .map(Some)
            .map_err(|e| e.to_string()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// The rows of a sweep folder's `sweep.csv` (none when it has no such file). Every column that
/// [`run_sweep`] writes must be present; an empty cell (or `NaN`) reads as "none".
pub fn read_points(dir: &Path) -> Result<Vec<SweepPoint>, String> {
    let path = dir.join(SWEEP_CSV);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::trim)
        .collect();
    // A column is named without its unit (`pressure [MPa]` is `pressure`).
    let header: Vec<&str> = header
        .iter()
        .map(|h| h.split(" [").next().unwrap_or(h).trim())
        .collect();
    let column = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| {
            format!(
                "{}: no column `{name}` in the header (a sweep.csv of an older rubberfric? rerun the sweep)",
                path.display()
            )
        })
    };
    let names = [
        "pressure",
        "velocity",
        "mu_mean",
        "mu_min",
        "mu_max",
        "steady",
        "mu_steady_estimate",
        "mu_uncertainty",
        "sliding_periods",
        "mu_linear",
        "contact_fraction",
        "newton_iterations",
        "wall_s",
    ];
    let index = names
        .iter()
        .map(|n| column(n))
        .collect::<Result<Vec<_>, _>>()?;
    let temperature_column = header.iter().position(|h| *h == "temperature");
    let mut points = Vec::new();
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let value = |j: usize| -> Result<f64, String> {
            let cell = cells.get(index[j]).ok_or_else(|| {
                format!("{} line {}: no `{}` cell", path.display(), k + 2, names[j])
            })?;
            match *cell {
                "true" => Ok(1.0),
                "false" => Ok(0.0),
                // An empty cell: a number the point could not give (and `NaN` of older files).
                "" => Ok(f64::NAN),
                c => c.parse::<f64>().map_err(|_| {
                    format!(
                        "{} line {}: `{}` = `{}` is not a number",
                        path.display(),
                        k + 2,
                        names[j],
                        crate::scene::echo(c)
                    )
                }),
            }
        };
        let some = |x: f64| x.is_finite().then_some(x);
        let temperature = match temperature_column {
            None => None,
            Some(j) => Some(
                cells
                    .get(j)
                    .and_then(|c| c.parse::<f64>().ok())
                    .ok_or_else(|| {
                        format!(
                            "{} line {}: `temperature` is not a number",
                            path.display(),
                            k + 2
                        )
                    })?,
            ),
        };
        points.push(SweepPoint {
            pressure: value(0)?,
            velocity: value(1)?,
            temperature,
            mu: some(value(2)?),
            mu_min: some(value(3)?),
            mu_max: some(value(4)?),
            steady: value(5)? != 0.0,
            mu_steady_estimate: some(value(6)?),
            mu_uncertainty: some(value(7)?),
            sliding_periods: value(8)? as usize,
            mu_linear: some(value(9)?),
            contact_fraction: value(10)?,
            newton_iterations: value(11)? as usize,
            wall_s: value(12)?,
        });
    }
    Ok(points)
}

/// The scene of one grid point, validated like a scene of its own, and resolved.
fn point_scene(base: &Scene, p: f64, v: f64, t: Option<f64>) -> Result<(Scene, RveSpec), String> {
    let mut scene = base.clone();
    scene.loading.pressure = p;
    scene.loading.velocity = v;
    let at = match t {
        Some(t) => format!("p = {p}, v = {v}, T = {t}"),
        None => format!("p = {p}, v = {v}"),
    };
    if let Some(t) = t {
        scene
            .material
            .set_temperature(t)
            .map_err(|e| format!("{at}: --temperature: {e}"))?;
    }
    scene
        .validate()
        .map_err(|(field, msg)| format!("{at}: {field}: {msg}"))?;
    let spec = RveSpec::from_scene(&scene).map_err(|e| format!("{at}: {e}"))?;
    Ok((scene, spec))
}

/// The temperature axis as a list of optional values (`[None]` without one).
fn temperature_axis(temperatures: &[f64]) -> Vec<Option<f64>> {
    if temperatures.is_empty() {
        vec![None]
    } else {
        temperatures.iter().copied().map(Some).collect()
    }
}

/// Whether two optional temperatures are the same grid value.
fn same_temperature(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => same_value(a, b),
        _ => false,
    }
}

/// The differences between the scene a sweep folder was started with and `scene`, but for the
/// pressure and velocity (and the temperature, with a temperature axis) that the grid sets.
fn scene_differences(stored: &Scene, scene: &Scene, temperature_axis: bool) -> Vec<String> {
    let strip = |s: &Scene| {
        let mut s = s.clone();
        s.loading.pressure = 0.0;
        s.loading.velocity = 0.0;
        if temperature_axis {
            let _ = s.material.set_temperature(0.0);
        }
        toml::Value::try_from(s).expect("a scene is a TOML table")
    };
    let mut diff = Vec::new();
    super::resume::differences(&strip(stored), &strip(scene), "", &mut diff);
    diff
}

/// Fault injection for the sweep tests: with `RUBBERFRIC_FAULT=fail-sweep-point:K` in the
/// environment, the run of grid point `K` (1-based, pressure-major) fails.
fn injected_failure(k: usize) -> Option<String> {
    let spec = std::env::var("RUBBERFRIC_FAULT").ok()?;
    (spec.split_once(':') == Some(("fail-sweep-point", &k.to_string())))
        .then(|| "injected failure (RUBBERFRIC_FAULT=fail-sweep-point)".to_string())
}

/// Runs the sweep and writes its outputs into `out`. The whole grid is validated before the
/// first run; the scene and the grid are stored (`scene.toml`, `grid.toml`); `sweep.csv` is
/// rewritten after every point; a point whose run fails is recorded in `failures.txt` with its
/// reason and the sweep goes on. With `resume`, the points already in `out/sweep.csv` are not run
/// again (the folder's stored scene must be this one).
pub fn run_sweep(
    petsc: &Petsc,
    base: &Scene,
    pressures: &[f64],
    velocities: &[f64],
    temperatures: &[f64],
    out: &Path,
    resume: bool,
) -> Result<SweepOutcome, String> {
    let axis = temperature_axis(temperatures);
    let mut scenes = Vec::new();
    let mut invalid = Vec::new();
    for &p in pressures {
        for &v in velocities {
            for &t in &axis {
                match point_scene(base, p, v, t) {
                    Ok((s, spec)) => scenes.push((s, spec, t)),
                    Err(e) => invalid.push(e),
                }
            }
        }
    }
    if !invalid.is_empty() {
        let shown: Vec<&str> = invalid.iter().take(10).map(String::as_str).collect();
        return Err(format!(
            "{} of the {} sweep points are invalid (nothing was run):\n  {}{}",
            invalid.len(),
            pressures.len() * velocities.len() * axis.len(),
            shown.join("\n  "),
            if invalid.len() > shown.len() {
                "\n  …"
            } else {
                ""
            }
        ));
    }
    // Earlier results: every rank reads them, so that all skip the same points.
    let mut earlier = Vec::new();
    if resume {
        if let Some(stored) = read_scene(out)? {
            let diff = scene_differences(&stored, base, !temperatures.is_empty());
            if !diff.is_empty() {
                return Err(format!(
                    "--resume {}: the sweep was started with another scene ({}): {}; resume with \
                     the folder's scene (omit SCENE to use its stored copy) or choose another --out",
                    out.display(),
                    out.join(SCENE_FILE).display(),
                    diff.join("; ")
                ));
            }
        }
        earlier = read_points(out)?;
    }
    if petsc.rank() == 0 {
        let grid = SweepGrid {
            pressures: pressures.to_vec(),
            velocities: velocities.to_vec(),
            temperatures: temperatures.to_vec(),
        };
        let written = toml::to_string(&grid)
            .map_err(|e| e.to_string())
            .and_then(|g| {
                let text = format!(
                    "# The grid of a rubberfric sweep: every pressure with every velocity{}.\n{g}",
                    if temperatures.is_empty() {
                        ""
                    } else {
                        " and every temperature"
                    }
                );
                write_atomic(&out.join(GRID_FILE), text.as_bytes()).map_err(|e| e.to_string())
            })
            .and_then(|_| {
                let text = toml::to_string(base).map_err(|e| e.to_string())?;
                write_atomic(&out.join(SCENE_FILE), text.as_bytes()).map_err(|e| e.to_string())
            });
        written.map_err(|e| {
            format!(
                "writing the sweep's grid and scene into {}: {e}",
                out.display()
            )
        })?;
    }
    let at = |p: f64, v: f64, t: Option<f64>| {
        move |r: &SweepPoint| {
            same_value(r.pressure, p)
                && same_value(r.velocity, v)
                && same_temperature(r.temperature, t)
        }
    };
    // Rows of an earlier grid that this one lacks stay in sweep.csv, after the grid's rows.
    let extra: Vec<SweepPoint> = earlier
        .iter()
        .filter(|r| {
            !pressures.iter().any(|&p| {
                velocities
                    .iter()
                    .any(|&v| axis.iter().any(|&t| at(p, v, t)(r)))
            })
        })
        .cloned()
        .collect();
    // After PETSc's initialization, which installs its own SIGTERM handler.
    crate::friction::interrupt::install()?;
    let mut interrupted = false;
    let mut done: Vec<Option<SweepPoint>> = vec![None; scenes.len()];
    let mut failures = Vec::new();
    let mut runs = 0;
    let total = scenes.len();
    let print = |line: &str| {
        if petsc.rank() == 0 {
            println!("{line}");
        }
    };
    for (k, (scene, spec, t)) in scenes.iter().enumerate() {
        let t = *t;
        let (ip, iv, it) = (
            k / (velocities.len() * axis.len()),
            (k / axis.len()) % velocities.len(),
            k % axis.len(),
        );
        let (p, v) = (scene.loading.pressure, scene.loading.velocity);
        let at_t = t.map_or(String::new(), |t| format!(", T = {t}"));
        if let Some(row) = earlier.iter().rev().find(|r| at(p, v, t)(r)) {
            print(&format!(
                "sweep {}/{total}: p = {p:.6e}, v = {v:.6e}{at_t}: done (mu = {}), kept from {}",
                k + 1,
                row.mu.map_or("-".into(), |m| format!("{m:.6}")),
                SWEEP_CSV
            ));
            done[k] = Some(row.clone());
            continue;
        }
        // Between points: a signal during a point stops the sweep after that point.
        if crate::friction::interrupt::requested_on_any_rank() {
            interrupted = true;
            print(&format!(
                "sweep: stopped by a signal before point {}/{total}; {} points done; \
                 `rubberfric sweep --resume --out {}` runs the others",
                k + 1,
                done.iter().flatten().count(),
                out.display()
            ));
            break;
        }
        print(&format!(
            "sweep {}/{total}: p = {p:.6e}, v = {v:.6e}{at_t}",
            k + 1
        ));
        runs += 1;
        let result = match injected_failure(k + 1) {
            Some(e) => Err(e),
            None => crate::friction::simulate(petsc, spec, &mut |line| print(line)),
        };
        let summary = match result {
            Ok(s) => s,
            Err(e) => {
                print(&format!("  failed: {e}"));
                failures.push(SweepFailure {
                    pressure: p,
                    velocity: v,
                    temperature: t,
                    reason: e,
                });
                if petsc.rank() == 0 {
                    write_failures(&failures, out).map_err(|e| {
                        format!("writing {}: {e}", out.join(FAILURES_FILE).display())
                    })?;
                }
                continue;
            }
        };
        if petsc.rank() == 0 {
            let name = match t {
                None => format!("p{ip:02}_v{iv:02}"),
                Some(_) => format!("p{ip:02}_v{iv:02}_t{it:02}"),
            };
            let dir = out.join("runs").join(name);
            results::write_all(spec, &summary, &dir)
                .map_err(|e| format!("writing {}: {e}", dir.display()))?;
        }
        let last = summary.periods.last();
        let point = SweepPoint {
            pressure: p,
            velocity: v,
            temperature: t,
            mu: last.map(|s| s.mean),
            mu_min: last.map(|s| s.min),
            mu_max: last.map(|s| s.max),
            steady: summary.steady,
            mu_steady_estimate: steady_estimate(&summary.periods).map(|e| e.mu),
            mu_uncertainty: transient_uncertainty(&summary.periods),
            sliding_periods: summary.periods.len(),
            mu_linear: spec.analytic.mu_linear,
            contact_fraction: summary.steps.last().map_or(0.0, |s| s.contact_fraction),
            newton_iterations: summary.newton_iterations,
            wall_s: summary.wall_s,
        };
        print(&format!(
            "  mu = {}{} (linear theory {}), contact {:.3}, {:.1} s",
            point.mu.map_or("-".into(), |m| format!("{m:.6}")),
            point.mu_uncertainty.map_or_else(
                || match spec.load.method {
                    crate::rve::LoadMethod::Steady =>
                        " (steady solve: no transient uncertainty)".to_string(),
                    _ => " (one sliding period: no transient uncertainty)".to_string(),
                },
                |m| format!(" ± {m:.1e}")
            ),
            point.mu_linear.map_or("n/a".into(), |m| format!("{m:.6}")),
            point.contact_fraction,
            point.wall_s
        ));
        done[k] = Some(point);
        if petsc.rank() == 0 {
            let rows: Vec<SweepPoint> = done.iter().flatten().chain(&extra).cloned().collect();
            write_outputs(base, &rows, pressures, velocities, temperatures, out)
                .map_err(|e| format!("writing the sweep into {}: {e}", out.display()))?;
        }
    }
    let points: Vec<SweepPoint> = done.into_iter().flatten().collect();
    if petsc.rank() == 0 {
        // Also when every point was kept or failed: sweep.csv and the plots of this grid.
        let rows: Vec<SweepPoint> = points.iter().chain(&extra).cloned().collect();
        write_outputs(base, &rows, pressures, velocities, temperatures, out)
            .map_err(|e| format!("writing the sweep into {}: {e}", out.display()))?;
        if failures.is_empty() && !interrupted {
            // A resumed sweep that completed leaves no list of the failures it repaired.
            let _ = std::fs::remove_file(out.join(FAILURES_FILE));
        }
    }
    Ok(SweepOutcome {
        points,
        failures,
        runs,
        interrupted,
    })
}

/// A grid value for a legend: four significant digits, no trailing zeros.
fn short(x: f64) -> String {
    let text = format!("{:.4}", x);
    if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e5) {
        return format!("{x:.3e}");
    }
    let digits = (4 - 1 - x.abs().log10().floor() as i32).max(0) as usize;
    let t = format!("{x:.digits$}");
    let t = if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    };
    if t.is_empty() {
        text
    } else {
        t
    }
}

/// `failures.txt`: one line per failed point, `p, v: reason`.
fn write_failures(failures: &[SweepFailure], out: &Path) -> std::io::Result<()> {
    let text: String = failures
        .iter()
        .map(|f| match f.temperature {
            None => format!("p = {:e}, v = {:e}: {}\n", f.pressure, f.velocity, f.reason),
            Some(t) => format!(
                "p = {:e}, v = {:e}, T = {t:e}: {}\n",
                f.pressure, f.velocity, f.reason
            ),
        })
        .collect();
    write_atomic(&out.join(FAILURES_FILE), text.as_bytes())
}

fn write_outputs(
    base: &Scene,
    points: &[SweepPoint],
    pressures: &[f64],
    velocities: &[f64],
    temperatures: &[f64],
    out: &Path,
) -> std::io::Result<()> {
    let axis = temperature_axis(temperatures);
    let with_t = !temperatures.is_empty();
    // The scene at a temperature of the axis, and its shift factor a_T (1 without temperature).
    let scene_at = |t: Option<f64>| {
        let mut s = base.clone();
        if let Some(t) = t {
            let _ = s.material.set_temperature(t);
        }
        s
    };
    let a_t = |t: Option<f64>| scene_at(t).material.shift_factor().unwrap_or(f64::NAN);
    let tau = base.material.branches().first().map(|b| b.relaxation_time);
    let lambda = base.geometry.wavelength;
    let g_inf = base.material.shear_modulus();
    // Units in the headers (`name [unit]`, the scene's [units]); the other columns are
    // dimensionless or counts.
    let u = &base.units;
    let (pressure, velocity) = (
        format!("pressure [{}]", u.stress),
        format!("velocity [{}/{}]", u.length, u.time),
    );
    let mut header = vec![pressure.as_str(), velocity.as_str()];
    if with_t {
        header.extend(["temperature", "log10_aT"]);
    }
    header.extend([
        "v_tau_over_lambda",
        "p_over_G_inf",
        "mu_mean",
        "mu_min",
        "mu_max",
        "steady",
        "mu_linear",
        "contact_fraction",
        "newton_iterations",
        "wall_s [s]",
        "mu_steady_estimate",
        "mu_uncertainty",
        "sliding_periods",
    ]);
    let mut csv = Csv::new(&header);
    let nan = f64::NAN;
    for r in points {
        use Cell::{Int, Real};
        let shift = a_t(r.temperature);
        let mut cells = vec![Real(r.pressure), Real(r.velocity)];
        if with_t {
            cells.extend([Real(r.temperature.unwrap_or(nan)), Real(shift.log10())]);
        }
        cells.extend([
            Real(tau.map_or(nan, |t| r.velocity * t * shift / lambda)),
            Real(r.pressure / g_inf),
            Real(r.mu.unwrap_or(nan)),
            Real(r.mu_min.unwrap_or(nan)),
            Real(r.mu_max.unwrap_or(nan)),
            Int(r.steady as i64),
            Real(r.mu_linear.unwrap_or(nan)),
            Real(r.contact_fraction),
            Int(r.newton_iterations as i64),
            Real(r.wall_s),
            Real(r.mu_steady_estimate.unwrap_or(nan)),
            Real(r.mu_uncertainty.unwrap_or(nan)),
            Int(r.sliding_periods as i64),
        ]);
        csv.push_cells(cells);
    }
    csv.write(&out.join(SWEEP_CSV))?;

    // The x axis of μ(v): vτ/λ with the relaxation time of a single Maxwell branch (at the
    // scene's temperature; at the reference temperature on a temperature axis); with several
    // branches no one τ stands for the rubber, and the axis is the excitation frequency v/λ.
    let branches = base.material.branches();
    let tau_axis = (branches.len() == 1)
        .then(|| branches[0].relaxation_time * if with_t { 1.0 } else { a_t(None) });
    let why_no_theory = || -> Option<String> {
        if !matches!(base.surface, crate::scene::Surface::Sinusoid { .. }) {
            return Some("no linear theory: it is for a single sinusoid".into());
        }
        if base.geometry.dim != 2 {
            return Some("no linear theory: it is for plane strain".into());
        }
        None
    };
    let label = |head: String, t: Option<f64>| match t {
        Some(t) => format!("{head}, T = {}", short(t)),
        None => head,
    };
    let x_of = |v: f64| tau_axis.map_or(v / lambda, |t| v * t / lambda);
    if velocities.len() > 1 && velocities.iter().all(|&v| v > 0.0) {
        let x_label = if tau_axis.is_some() {
            "v tau / lambda"
        } else {
            "v / lambda (excitation frequency)"
        };
        let mut plot = Plot::new(
            "friction coefficient against sliding velocity (bars: transient uncertainty)",
            x_label,
            "mu",
        )
        .log_x();
        let (vmin, vmax) = (
            velocities.iter().cloned().fold(f64::INFINITY, f64::min),
            velocities.iter().cloned().fold(0.0, f64::max),
        );
        let mut notes = Vec::new();
        for &p in pressures {
            for &t in &axis {
                let pts: Vec<(f64, f64, f64)> = points
                    .iter()
                    .filter(|r| same_value(r.pressure, p) && same_temperature(r.temperature, t))
                    .filter_map(|r| {
                        r.mu.map(|m| (x_of(r.velocity), m, r.mu_uncertainty.unwrap_or(f64::NAN)))
                    })
                    .collect();
                let group = plot.series.len();
                plot = plot.error_bars(&label(format!("p = {}", short(p)), t), pts);
                // The analytic curve on a fine grid, where full contact holds.
                let grid: Vec<(f64, Option<f64>)> = (0..=80)
                    .map(|i| {
                        let v = vmin * (vmax / vmin).powf(i as f64 / 80.0);
                        let mut s = scene_at(t);
                        s.loading.pressure = p;
                        s.loading.velocity = v;
                        (v, crate::rve::spec::analytic(&s).mu_linear)
                    })
                    .collect();
                let curve: Vec<(f64, f64)> = grid
                    .iter()
                    .filter_map(|&(v, m)| m.map(|m| (x_of(v), m)))
                    .collect();
                if curve.len() < grid.len() {
                    notes.push(match why_no_theory() {
                        Some(why) => why,
                        None if curve.is_empty() => format!(
                            "linear theory absent for p = {}: partial contact (p0 below the full-contact pressure) at every v",
                            short(p)
                        ),
                        None => format!(
                            "linear theory for p = {} only where p0 reaches the full-contact pressure",
                            short(p)
                        ),
                    });
                }
                if !curve.is_empty() {
                    plot = plot
                        .line(&label(format!("linear theory, p = {}", short(p)), t), curve)
                        .colored_as(group);
                }
            }
        }
        notes.dedup();
        for n in &notes {
            plot = plot.note(n);
        }
        write_atomic(&out.join("mu_vs_velocity.svg"), plot.to_svg().as_bytes())?;
    }
    if with_t && velocities.iter().all(|&v| v > 0.0) {
        // Time–temperature superposition: μ(v, T) = μ(a_T v, T_ref) when only τ depends on T.
        let mut plot = Plot::new(
            "master curve: friction coefficient against the reduced velocity a_T v",
            if tau_axis.is_some() {
                "a_T v tau_ref / lambda"
            } else {
                "a_T v / lambda (excitation frequency at the reference temperature)"
            },
            "mu",
        )
        .log_x();
        for &p in pressures {
            for &t in &axis {
                let shift = a_t(t);
                let pts: Vec<(f64, f64, f64)> = points
                    .iter()
                    .filter(|r| same_value(r.pressure, p) && same_temperature(r.temperature, t))
                    .filter_map(|r| {
                        r.mu.map(|m| {
                            (
                                x_of(shift * r.velocity),
                                m,
                                r.mu_uncertainty.unwrap_or(f64::NAN),
                            )
                        })
                    })
                    .collect();
                plot = plot.error_bars(&label(format!("p = {}", short(p)), t), pts);
            }
        }
        write_atomic(&out.join("mu_master_curve.svg"), plot.to_svg().as_bytes())?;
    }
    if pressures.len() > 1 {
        let positive = pressures.iter().all(|&p| p > 0.0);
        let mut plot = Plot::new(
            "friction coefficient against nominal pressure (bars: transient uncertainty)",
            "p0 / G_inf",
            "mu",
        );
        if positive {
            plot = plot.log_x();
        }
        let (pmin, pmax) = (
            pressures.iter().cloned().fold(f64::INFINITY, f64::min),
            pressures.iter().cloned().fold(0.0, f64::max),
        );
        let mut notes = Vec::new();
        for &v in velocities {
            for &t in &axis {
                let pts: Vec<(f64, f64, f64)> = points
                    .iter()
                    .filter(|r| same_value(r.velocity, v) && same_temperature(r.temperature, t))
                    .filter_map(|r| {
                        r.mu.map(|m| (r.pressure / g_inf, m, r.mu_uncertainty.unwrap_or(f64::NAN)))
                    })
                    .collect();
                let group = plot.series.len();
                plot = plot.error_bars(&label(format!("v = {}", short(v)), t), pts);
                // The analytic curve where full contact holds, on a fine grid.
                let lin: Vec<(f64, f64)> = (0..=80)
                    .filter_map(|i| {
                        let p = if positive {
                            pmin * (pmax / pmin).powf(i as f64 / 80.0)
                        } else {
                            pmin + (pmax - pmin) * i as f64 / 80.0
                        };
                        let mut s = scene_at(t);
                        s.loading.pressure = p;
                        s.loading.velocity = v;
                        crate::rve::spec::analytic(&s)
                            .mu_linear
                            .map(|m| (p / g_inf, m))
                    })
                    .collect();
                if lin.len() < 81 {
                    notes.push(why_no_theory().unwrap_or_else(|| {
                        "linear theory only where p0 reaches the full-contact pressure".into()
                    }));
                }
                if !lin.is_empty() {
                    plot = plot
                        .line(&label(format!("linear theory, v = {}", short(v)), t), lin)
                        .colored_as(group);
                }
            }
        }
        notes.dedup();
        for n in &notes {
            plot = plot.note(n);
        }
        write_atomic(&out.join("mu_vs_pressure.svg"), plot.to_svg().as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_values;

    #[test]
    fn a_long_value_is_echoed_shortened() {
        let long = "9".repeat(100_000) + "x";
        let e = parse_values(&long, "velocity").unwrap_err();
        assert!(
            e.len() < 300 && e.contains(&format!("`{}…`", "9".repeat(80))),
            "{e}"
        );
    }

    #[test]
    fn value_lists_and_log_ranges() {
        assert_eq!(
            parse_values("0.1, 1,10", "velocity").unwrap(),
            vec![0.1, 1.0, 10.0]
        );
        let r = parse_values("1e-2:1e2:5", "velocity").unwrap();
        assert_eq!(r.len(), 5);
        assert!((r[2] - 1.0).abs() < 1e-12 && (r[4] - 100.0).abs() < 1e-9);
        assert!(parse_values("a,b", "pressure")
            .unwrap_err()
            .contains("--pressure: cannot read `a`"));
        assert!(parse_values("0:1:3", "velocity").is_err());
    }
}
