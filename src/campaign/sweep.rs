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
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepPoint {
    #[serde(with = "super::groups::exact")]
    pub pressure: f64,
    #[serde(with = "super::groups::exact")]
    pub velocity: f64,
    /// The rubber's temperature (sweeps with a temperature axis).
    #[serde(with = "super::groups::exact::option")]
    pub temperature: Option<f64>,
    /// The last whole period's `⟨F_T⟩/⟨F_N⟩`, its smallest and largest `μ(t)`.
    #[serde(with = "super::groups::exact::option")]
    pub mu: Option<f64>,
    #[serde(with = "super::groups::exact::option")]
    pub mu_min: Option<f64>,
    #[serde(with = "super::groups::exact::option")]
    pub mu_max: Option<f64>,
    pub steady: bool,
    /// Geometric extrapolation of the period averages ([`crate::friction::homogenize::steady_estimate`]).
    #[serde(with = "super::groups::exact::option")]
    pub mu_steady_estimate: Option<f64>,
    /// Uncertainty of `mu` as the periodic value ([`crate::friction::homogenize::transient_uncertainty`]).
    #[serde(with = "super::groups::exact::option")]
    pub mu_uncertainty: Option<f64>,
    pub sliding_periods: usize,
    #[serde(with = "super::groups::exact::option")]
    pub mu_linear: Option<f64>,
    #[serde(with = "super::groups::exact")]
    pub contact_fraction: f64,
    pub newton_iterations: usize,
    #[serde(with = "super::groups::exact")]
    pub wall_s: f64,
}

/// A grid point that did not produce a result, and why.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepFailure {
    #[serde(with = "super::groups::exact")]
    pub pressure: f64,
    #[serde(with = "super::groups::exact")]
    pub velocity: f64,
    #[serde(with = "super::groups::exact::option")]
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
pub(super) fn scene_differences(
    stored: &Scene,
    scene: &Scene,
    temperature_axis: bool,
) -> Vec<String> {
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

/// Which share of the grid a sweep runs (`--shard I/N`): the points at positions `I-1`,
/// `I-1+N`, … of the grid in the order of the work queue (most expensive first), so that the
/// shards get similar work; each shard writes a sweep folder of its own, which
/// `sweep --merge` joins.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// 1 … `count`.
    pub index: usize,
    pub count: usize,
}

/// The file of a shard's folder that names its share.
pub const SHARD_FILE: &str = "shard.toml";

impl Shard {
    /// Reads `I/N` (1 ≤ I ≤ N).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || {
            format!(
                "--shard: expected I/N with 1 ≤ I ≤ N (e.g. 2/8), found `{}`",
                crate::scene::echo(text)
            )
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether the point at `position` of the queue's order is in this shard.
    pub fn holds(&self, position: usize) -> bool {
        position % self.count == self.index - 1
    }

    /// The shard a sweep folder was run as (`None`: a whole sweep).
    pub fn read(dir: &Path) -> Result<Option<Shard>, String> {
        let path = dir.join(SHARD_FILE);
        match std::fs::read_to_string(&path) {
            Ok(text) => toml::from_str(&text)
                .map(Some)
                .map_err(|e| format!("{}: {e}", path.display())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(format!("{}: {e}", path.display())),
        }
    }
}

/// The folder name of grid point `k` under `runs/`: `pXX_vYY` (`pXX_vYY_tZZ` with a
/// temperature axis).
pub fn run_name(k: usize, velocities: usize, temperatures: usize) -> String {
    let axis = temperatures.max(1);
    let (ip, iv, it) = (k / (velocities * axis), (k / axis) % velocities, k % axis);
    if temperatures == 0 {
        format!("p{ip:02}_v{iv:02}")
    } else {
        format!("p{ip:02}_v{iv:02}_t{it:02}")
    }
}

/// How a sweep runs its grid: resumed or not, which share, and the costs that order the
/// queue.
#[derive(Clone, Debug, Default)]
pub struct SweepPlan {
    /// Keep the points already in `sweep.csv`; continue checkpointed points.
    pub resume: bool,
    /// Run only this share of the grid.
    pub shard: Option<Shard>,
    /// The expected cost of each grid point (pressure-major, as `runs/` numbers them), e.g. the
    /// measured seconds of an earlier sweep of the grid or of the previous scale; `None`: the
    /// work model of [`super::session::predicted_seconds`].
    pub costs: Option<Vec<f64>>,
    /// Leave out the progress lines of each point's run (`sweep --quiet`): each point's line
    /// and result, warnings and errors stay.
    pub quiet: bool,
    /// Stop a point's stepped run once it has spent its Newton budget
    /// ([`super::session::newton_budget`]; off with `sweep --allow-long`).
    pub newton_budget: bool,
}

/// The measured seconds (`wall_s`) of the points of an earlier sweep folder `dir` at the grid
/// points of `grid`, in grid order; a point `dir` lacks gets the mean of the others.
pub fn measured_costs(dir: &Path, grid: &SweepGrid) -> Result<Vec<f64>, String> {
    let rows = read_points(dir)?;
    if rows.is_empty() {
        return Err(format!(
            "--costs-from {}: no finished points in {}",
            dir.display(),
            dir.join(SWEEP_CSV).display()
        ));
    }
    let mean = rows.iter().map(|r| r.wall_s).sum::<f64>() / rows.len() as f64;
    let mut costs = Vec::new();
    for &p in &grid.pressures {
        for &v in &grid.velocities {
            for t in temperature_axis(&grid.temperatures) {
                let found = rows.iter().find(|r| {
                    same_value(r.pressure, p)
                        && same_value(r.velocity, v)
                        && same_temperature(r.temperature, t)
                });
                costs.push(found.map_or(mean, |r| r.wall_s));
            }
        }
    }
    Ok(costs)
}

/// What the run of one grid point came to, as it crosses the work queue.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
enum PointOutcome {
    Done(SweepPoint),
    Failed(SweepFailure),
}

/// Runs the sweep and writes its outputs into `out`, every point on all ranks of `petsc`, one
/// after the other ([`run_sweep_on`] with the world as one group).
pub fn run_sweep(
    petsc: &Petsc,
    base: &Scene,
    pressures: &[f64],
    velocities: &[f64],
    temperatures: &[f64],
    out: &Path,
    resume: bool,
) -> Result<SweepOutcome, String> {
    let grid = SweepGrid {
        pressures: pressures.to_vec(),
        velocities: velocities.to_vec(),
        temperatures: temperatures.to_vec(),
    };
    run_sweep_on(
        petsc,
        &super::groups::Groups::whole(),
        base,
        &grid,
        out,
        &SweepPlan {
            resume,
            ..SweepPlan::default()
        },
    )
}

/// Runs the sweep over the groups of ranks `groups` (PETSc on this rank's group) and writes its
/// outputs into `out`. The whole grid is validated before the first run; the scene and the
/// grid are stored (`scene.toml`, `grid.toml`); the points go to the groups most expensive
/// first (the work model of [`super::session::predicted_seconds`]; ties in grid order);
/// world rank 0 rewrites `sweep.csv` as results arrive, in grid order whichever group ran
/// them; a point whose run fails is recorded in `failures.txt` with its reason and the sweep
/// goes on. A signal stops every group: a time-stepping point in progress stops after its
/// step with a checkpoint in its `runs/` folder (a steady point is finished), and no group
/// starts another. With `resume`, the points already in `out/sweep.csv` are not run again (the
/// folder's stored scene must be this one) and a point with a checkpoint continues from it.
/// With a shard, only that share of the grid runs; with costs, they order the queue.
/// Collective on the world; every rank returns the same outcome.
pub fn run_sweep_on(
    petsc: &Petsc,
    groups: &super::groups::Groups,
    base: &Scene,
    grid: &SweepGrid,
    out: &Path,
    plan: &SweepPlan,
) -> Result<SweepOutcome, String> {
    use super::groups::{run_queue, Claim};
    let (resume, shard) = (plan.resume, plan.shard);
    let (pressures, velocities, temperatures) = (
        &grid.pressures[..],
        &grid.velocities[..],
        &grid.temperatures[..],
    );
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
        let stored_shard = Shard::read(out)?;
        if stored_shard.is_some() && stored_shard != shard {
            let s = stored_shard.expect("checked");
            return Err(format!(
                "--resume {}: the folder holds shard {}/{} of a sweep ({}); resume it with \
                 --shard {}/{}",
                out.display(),
                s.index,
                s.count,
                out.join(SHARD_FILE).display(),
                s.index,
                s.count
            ));
        }
        earlier = read_points(out)?;
    }
    if groups.world_rank() == 0 {
        let written = toml::to_string(grid)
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
            })
            .and_then(|_| match shard {
                Some(s) => {
                    let text = format!(
                        "# This folder holds one share of a rubberfric sweep (`sweep --shard {}/{}`); \
                         `rubberfric sweep --merge` joins the shards.\n{}",
                        s.index,
                        s.count,
                        toml::to_string(&s).map_err(|e| e.to_string())?
                    );
                    write_atomic(&out.join(SHARD_FILE), text.as_bytes()).map_err(|e| e.to_string())
                }
                None => Ok(()),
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
    crate::friction::observe::set_step_lines(!plan.quiet);
    let total = scenes.len();
    let root = groups.world_rank() == 0;
    let tag = if groups.count > 1 {
        format!("[group {}] ", groups.index)
    } else {
        String::new()
    };
    let print = |line: &str| {
        if petsc.rank() == 0 {
            println!("{tag}{line}");
        }
    };
    let print_root = |line: &str| {
        if root {
            println!("{line}");
        }
    };
    // The queue's order, the shard's share of it, and the points kept from earlier.
    let costs: Vec<f64> = match &plan.costs {
        Some(c) if c.len() == scenes.len() => c.clone(),
        Some(c) => {
            return Err(format!(
                "the sweep's costs have {} values for {} grid points",
                c.len(),
                scenes.len()
            ))
        }
        None => scenes
            .iter()
            .map(|(s, _, _)| super::session::predicted_seconds(s))
            .collect(),
    };
    let order = super::groups::priority_order(&costs);
    let mut in_shard = vec![shard.is_none(); total];
    if let Some(s) = shard {
        for (position, &k) in order.iter().enumerate() {
            in_shard[k] = s.holds(position);
        }
    }
    let mut done: Vec<Option<SweepPoint>> = vec![None; total];
    let mut to_run = Vec::new();
    for (k, (scene, _, t)) in scenes.iter().enumerate() {
        if !in_shard[k] {
            continue;
        }
        let (p, v) = (scene.loading.pressure, scene.loading.velocity);
        if let Some(row) = earlier.iter().rev().find(|r| at(p, v, *t)(r)) {
            print_root(&format!(
                "sweep {}/{total}: p = {p:.6e}, v = {v:.6e}{}: done (mu = {}), kept from {}",
                k + 1,
                t.map_or(String::new(), |t| format!(", T = {t}")),
                row.mu.map_or("-".into(), |m| format!("{m:.6}")),
                SWEEP_CSV
            ));
            done[k] = Some(row.clone());
        } else {
            to_run.push(k);
        }
    }
    if let Some(s) = shard {
        print_root(&format!(
            "sweep: shard {}/{}: {} of the {total} grid points, {} to run",
            s.index,
            s.count,
            in_shard.iter().filter(|&&x| x).count(),
            to_run.len()
        ));
    }
    if groups.count > 1 {
        print_root(&format!(
            "sweep: {} points to run on {} groups of {} rank(s), most expensive first",
            to_run.len(),
            groups.count,
            groups.ranks_per_group
        ));
    }
    let queue_costs: Vec<f64> = to_run.iter().map(|&k| costs[k]).collect();
    let (nv, nt) = (velocities.len(), temperatures.len());
    // World rank 0's live copy of the results, for sweep.csv as points finish.
    let mut live = done.clone();
    let mut live_failures: Vec<SweepFailure> = Vec::new();
    let mut write_error: Option<String> = None;
    let mut work = |item: usize| -> Result<Claim<PointOutcome>, String> {
        let k = to_run[item];
        let (scene, spec, t) = &scenes[k];
        let t = *t;
        let (p, v) = (scene.loading.pressure, scene.loading.velocity);
        let dir = out.join("runs").join(run_name(k, nv, nt));
        let stepping = spec.load.method != crate::rve::LoadMethod::Steady;
        let store = crate::report::checkpoint::Checkpoints {
            out: dir.clone(),
            scene: super::resume::scene_record(scene),
        };
        let from_checkpoint = stepping
            && crate::report::checkpoint::folder(&dir)
                .join("latest")
                .exists();
        print(&format!(
            "sweep {}/{total}: p = {p:.6e}, v = {v:.6e}{}{}",
            k + 1,
            t.map_or(String::new(), |t| format!(", T = {t}")),
            if from_checkpoint {
                ", from its checkpoint"
            } else {
                ""
            }
        ));
        let (iterations, basis, advice) = super::session::newton_budget(scene);
        let control = |resume: bool| crate::friction::RunControl {
            checkpoint_every: 0,
            checkpoints: stepping.then_some(&store as &dyn crate::friction::CheckpointStore),
            resume: (stepping && resume).then_some(&store as &dyn crate::friction::CheckpointStore),
            interruptible: stepping,
            continue_sliding: false,
            budget: plan.newton_budget.then_some(crate::friction::NewtonBudget {
                iterations,
                basis: &basis,
                advice: &advice,
            }),
        };
        let simulate = |resume: bool| {
            crate::friction::simulate_with(
                petsc,
                spec,
                &mut crate::friction::observe::Unobserved,
                &control(resume),
                &mut |line| {
                    if !plan.quiet || line.trim_start().starts_with("warning") {
                        print(line)
                    }
                },
            )
            .map(|(s, _)| s)
        };
        let result = match injected_failure(k + 1) {
            Some(e) => Err(e),
            None => match simulate(from_checkpoint) {
                Err(e) if from_checkpoint => {
                    print(&format!(
                        "  its checkpoint could not be resumed ({e}); running the point afresh"
                    ));
                    if petsc.rank() == 0 {
                        crate::report::checkpoint::clear(&dir);
                    }
                    petsc.barrier();
                    simulate(false)
                }
                r => r,
            },
        };
        let summary = match result {
            Ok(s) if s.status == crate::friction::RunStatus::Interrupted => {
                print(&format!(
                    "  stopped by a signal after step {}: checkpoint in {}",
                    s.steps.len(),
                    crate::report::checkpoint::folder(&dir).display()
                ));
                return Ok(Claim::Stopped);
            }
            Ok(s) => s,
            Err(e) => {
                print(&format!("  failed: {e}"));
                return Ok(Claim::Done(PointOutcome::Failed(SweepFailure {
                    pressure: p,
                    velocity: v,
                    temperature: t,
                    reason: e,
                })));
            }
        };
        if petsc.rank() == 0 {
            // The point is done: its checkpoint (written when it became steady) goes.
            crate::report::checkpoint::clear(&dir);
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
        Ok(Claim::Done(PointOutcome::Done(point)))
    };
    let mut on_result = |item: usize, outcome: &PointOutcome| {
        match outcome {
            PointOutcome::Done(point) => live[to_run[item]] = Some(point.clone()),
            PointOutcome::Failed(f) => {
                live_failures.push(f.clone());
                if let Err(e) = write_failures(&live_failures, out) {
                    write_error.get_or_insert(format!(
                        "writing {}: {e}",
                        out.join(FAILURES_FILE).display()
                    ));
                }
                return;
            }
        }
        let rows: Vec<SweepPoint> = live.iter().flatten().chain(&extra).cloned().collect();
        if let Err(e) = write_outputs(base, &rows, pressures, velocities, temperatures, out) {
            write_error.get_or_insert(format!("writing the sweep into {}: {e}", out.display()));
        }
    };
    let outcome = run_queue(
        groups,
        &queue_costs,
        &mut work,
        &mut crate::friction::interrupt::requested_on_any_rank,
        &mut on_result,
    )?;
    let write_error = groups.broadcast_text(write_error.unwrap_or_default());
    if !write_error.is_empty() {
        return Err(write_error);
    }
    let mut failures = Vec::new();
    for (item, r) in outcome.results.iter().enumerate() {
        match r {
            Some(PointOutcome::Done(point)) => done[to_run[item]] = Some(point.clone()),
            Some(PointOutcome::Failed(f)) => failures.push(f.clone()),
            None => {}
        }
    }
    let runs = outcome.group_of.iter().flatten().count();
    let interrupted = outcome.stopped;
    if interrupted {
        let in_progress: Vec<String> = outcome
            .stopped_items
            .iter()
            .map(|&i| format!("runs/{}", run_name(to_run[i], nv, nt)))
            .collect();
        print_root(&format!(
            "sweep: stopped by a signal; {} points done{}; `rubberfric sweep --resume --out {}` \
             runs the others",
            done.iter().flatten().count(),
            if in_progress.is_empty() {
                String::new()
            } else {
                format!(
                    ", {} stopped with a checkpoint ({})",
                    in_progress.len(),
                    in_progress.join(", ")
                )
            },
            out.display()
        ));
    }
    let points: Vec<SweepPoint> = done.into_iter().flatten().collect();
    if root {
        // Also when every point was kept or failed: sweep.csv and the plots of this grid.
        let rows: Vec<SweepPoint> = points.iter().chain(&extra).cloned().collect();
        write_outputs(base, &rows, pressures, velocities, temperatures, out)
            .map_err(|e| format!("writing the sweep into {}: {e}", out.display()))?;
        if failures.is_empty() && !interrupted {
            // A resumed sweep that completed leaves no list of the failures it repaired.
            let _ = std::fs::remove_file(out.join(FAILURES_FILE));
        } else if !failures.is_empty() {
            write_failures(&failures, out)
                .map_err(|e| format!("writing {}: {e}", out.join(FAILURES_FILE).display()))?;
        }
    }
    groups.barrier();
    Ok(SweepOutcome {
        points,
        failures,
        runs,
        interrupted,
    })
}

/// Writes `sweep.csv` and the plots of `points` on `grid` into `out`.
pub fn write_sweep_outputs(
    base: &Scene,
    points: &[SweepPoint],
    grid: &SweepGrid,
    out: &Path,
) -> std::io::Result<()> {
    write_outputs(
        base,
        points,
        &grid.pressures,
        &grid.velocities,
        &grid.temperatures,
        out,
    )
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
    // μ(v) is drawn against v in the scene's units (what the command line takes); the
    // dimensionless vτ/λ (or v/λ) is a fixed multiple of it, named in the axis label.
    let velocity_unit = format!("{}/{}", base.units.length, base.units.time);
    if velocities.len() > 1 && velocities.iter().all(|&v| v > 0.0) {
        let x_label = match tau_axis {
            Some(tau) => format!(
                "v [{velocity_unit}]   (v tau / lambda = v x {} {}/{})",
                short(tau / lambda),
                base.units.time,
                base.units.length
            ),
            None => format!(
                "v [{velocity_unit}]   (excitation frequency v / lambda = v x {} /{})",
                short(1.0 / lambda),
                base.units.length
            ),
        };
        let mut plot = Plot::new(
            "friction coefficient against sliding velocity (bars: transient uncertainty)",
            &x_label,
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
                        r.mu.map(|m| (r.velocity, m, r.mu_uncertainty.unwrap_or(f64::NAN)))
                    })
                    .collect();
                let group = plot.series.len();
                plot = plot.error_bars(&label(format!("p = {}", short(p)), t), pts);
                let theory = |v: f64| {
                    let mut s = scene_at(t);
                    s.loading.pressure = p;
                    s.loading.velocity = v;
                    crate::rve::spec::analytic(&s).mu_linear
                };
                // The analytic curve on a fine grid where full contact holds at every v; crosses
                // at the sweep's velocities where it holds at some only.
                let grid: Vec<f64> = (0..=80)
                    .map(|i| vmin * (vmax / vmin).powf(i as f64 / 80.0))
                    .collect();
                let (drawn, note) = theory_series(
                    plot,
                    &label(format!("p = {}", short(p)), t),
                    &grid,
                    velocities,
                    theory,
                    why_no_theory(),
                );
                plot = drawn.colored_as(group);
                notes.extend(note);
            }
        }
        notes.dedup();
        for n in &notes {
            plot = plot.note(n);
        }
        plot.write(&out.join("mu_vs_velocity.svg"))?;
    }
    let x_of = |v: f64| tau_axis.map_or(v / lambda, |t| v * t / lambda);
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
        plot.write(&out.join("mu_master_curve.svg"))?;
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
                plot = plot.error_bars(&label(format!("v = {} {velocity_unit}", short(v)), t), pts);
                let grid: Vec<f64> = (0..=80)
                    .map(|i| {
                        if positive {
                            pmin * (pmax / pmin).powf(i as f64 / 80.0)
                        } else {
                            pmin + (pmax - pmin) * i as f64 / 80.0
                        }
                    })
                    .collect();
                let theory = |p: f64| {
                    let mut s = scene_at(t);
                    s.loading.pressure = p;
                    s.loading.velocity = v;
                    crate::rve::spec::analytic(&s).mu_linear
                };
                let on_axis: Vec<f64> = grid.iter().map(|p| p / g_inf).collect();
                let at: Vec<f64> = pressures.iter().map(|p| p / g_inf).collect();
                let (drawn, note) = theory_series(
                    plot,
                    &label(format!("v = {} {velocity_unit}", short(v)), t),
                    &on_axis,
                    &at,
                    |x| theory(x * g_inf),
                    why_no_theory(),
                );
                plot = drawn.colored_as(group);
                notes.extend(note);
            }
        }
        notes.dedup();
        for n in &notes {
            plot = plot.note(n);
        }
        plot.write(&out.join("mu_vs_pressure.svg"))?;
    }
    Ok(())
}

/// The linear theory `theory(x)` in `plot` beside the data of `what` (`p = 0.5`): a line over
/// `grid` where it applies at every point of it; where it applies only in part (full contact
/// only), crosses at the sweep's values `at` where it applies, labelled so, since a curve over
/// the few grid points left looks like a drawing error; none where it applies nowhere. Returns
/// the plot and the note that says why the line is absent or partial.
fn theory_series(
    plot: Plot,
    what: &str,
    grid: &[f64],
    at: &[f64],
    theory: impl Fn(f64) -> Option<f64>,
    why_not: Option<String>,
) -> (Plot, Option<String>) {
    let curve: Vec<(f64, f64)> = grid
        .iter()
        .filter_map(|&x| theory(x).map(|m| (x, m)))
        .collect();
    if curve.len() == grid.len() {
        return (plot.line(&format!("linear theory, {what}"), curve), None);
    }
    if let Some(why) = why_not {
        return (plot, Some(why));
    }
    let crosses: Vec<(f64, f64)> = at
        .iter()
        .filter_map(|&x| theory(x).map(|m| (x, m)))
        .collect();
    if crosses.is_empty() {
        return (
            plot,
            Some(format!(
                "linear theory absent for {what}: partial contact (p0 below the full-contact \
                 pressure) at every point"
            )),
        );
    }
    (
        plot.crosses(
            &format!("linear theory (full contact only), {what}"),
            crosses,
        ),
        Some(format!(
            "linear theory for {what} only where p0 reaches the full-contact pressure (crosses)"
        )),
    )
}

#[cfg(test)]
mod tests {
    use super::parse_values;

    #[test]
    fn the_linear_theory_is_a_line_where_it_applies_everywhere_and_crosses_where_in_part() {
        use crate::output::plot::{Plot, Style};
        let grid: Vec<f64> = (0..=10).map(|i| 1.0 + i as f64).collect();
        let at = [1.0, 5.0, 11.0];
        let everywhere = |x: f64| Some(0.1 * x);
        let (p, note) = super::theory_series(
            Plot::new("t", "x", "y"),
            "p = 1",
            &grid,
            &at,
            everywhere,
            None,
        );
        assert_eq!(p.series.len(), 1);
        assert_eq!(p.series[0].style, Style::Line);
        assert_eq!(p.series[0].points.len(), grid.len());
        assert_eq!(note, None);
        // Full contact below x = 3 only: a stub of two grid points would look like a drawing
        // error; crosses at the sweep's point there instead, with the legend and a note.
        let low = |x: f64| (x < 3.0).then_some(0.1 * x);
        let (p, note) =
            super::theory_series(Plot::new("t", "x", "y"), "p = 1", &grid, &at, low, None);
        assert_eq!(p.series.len(), 1);
        assert_eq!(p.series[0].style, Style::Crosses);
        assert_eq!(
            p.series[0].label,
            "linear theory (full contact only), p = 1"
        );
        assert_eq!(p.series[0].points, vec![(1.0, 0.1, 0.0)]);
        assert!(note
            .unwrap()
            .contains("only where p0 reaches the full-contact pressure"));
        assert!(p
            .to_svg()
            .contains("linear theory (full contact only), p = 1"));
        // Nowhere: nothing drawn, a note; and a reason given by the caller wins.
        let (p, note) = super::theory_series(
            Plot::new("t", "x", "y"),
            "p = 1",
            &grid,
            &at,
            |_| None,
            None,
        );
        assert!(p.series.is_empty());
        assert!(note.unwrap().contains("absent for p = 1"));
        let why = Some("no linear theory: it is for a single sinusoid".to_string());
        let (p, note) = super::theory_series(
            Plot::new("t", "x", "y"),
            "p = 1",
            &grid,
            &at,
            low,
            why.clone(),
        );
        assert!(p.series.is_empty());
        assert_eq!(note, why);
    }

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
