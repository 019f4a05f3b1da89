//! The recursion driver: the pressure pass (top-down, frictionless) finds the local pressures
//! each scale hands to the next finer one; the table pass (bottom-up) builds each scale's
//! μ(p, v) table with the finer table as its interface law, refining its pressure axis until the
//! interpolation meets `multiscale.table_tolerance` ([`super::refine`]) and widening it to the
//! pressures the coarser scale's frictional runs hand down; the coarsest scale at the
//! macroscopic pressure gives μ(v), with its error bar propagated from every scale
//! ([`super::errors`]) and the scale-separation checks (docs/theory.md, "Multiscale recursion").
//!
//! Folder layout of a run (`OUT`):
//!
//! ```text
//! OUT/scene.toml                           the multiscale scene as given
//! OUT/pressure_pass/scale_K/points/…       frictionless probes (scale K = 2 … N)
//! OUT/scale_K/points/p<p>_v<v>/            one grid point of scale K (its scene and result.json)
//! OUT/scale_K/table/friction_table.csv     its table (scales 1 … N−1), the interface of scale K+1
//! OUT/multiscale.json, OUT/mu_vs_velocity.csv, OUT/mu_vs_velocity.svg
//! ```
//!
//! Every pass is a list of independent points ([`super::points`]); a point whose folder holds its
//! scene is kept, so a run that stopped continues where it was. A scale's scene names the
//! fingerprint of its interface table in its title: when a finer table changed, the coarser
//! points no longer match their stored scene and run again.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::campaign::groups::Groups;
use crate::campaign::table::{FrictionTable, CSV_FILE};
use crate::output::plot::Plot;
use crate::output::{write_atomic, Csv};
use crate::petsc::Petsc;
use crate::scene::Scene;

use super::errors::{propagate, Propagation, ScaleErrors};
use super::points::{evaluate_all, evaluate_on_groups, job, PointJob, PointState};
use super::refine::AdaptiveAxis;
use super::scene::{scale_scene, MultiscaleScene};

/// One grid point as run, for the report.
#[derive(Clone, Debug, Serialize)]
pub struct PointReport {
    pub pressure: f64,
    pub velocity: f64,
    pub mu: f64,
    pub contact_fraction: f64,
    pub newton_iterations: usize,
    pub wall_s: f64,
}

/// One pass of the recursion as run: its points side by side (each scale's probes, table,
/// refinement rounds and widening are passes, one after the other), for `rubberfric schedule`.
#[derive(Clone, Debug, Serialize)]
pub struct PassReport {
    /// `scale 2`, `pressure pass, scale 3`, …
    pub what: String,
    /// Its points in the order of the grid, with their measured wall times (s; of the run that
    /// produced the point, also where this invocation kept it from an earlier one).
    pub points: Vec<PassPoint>,
}

/// One point of a [`PassReport`].
#[derive(Clone, Debug, Serialize)]
pub struct PassPoint {
    pub pressure: f64,
    pub velocity: f64,
    pub wall_s: f64,
}

/// One scale of the recursion, as run.
#[derive(Clone, Debug, Serialize)]
pub struct ScaleReport {
    /// 1 is the finest.
    pub index: usize,
    pub wavelength: f64,
    pub amplitude: f64,
    /// The pressures of its table (the macroscopic pressure alone for the coarsest scale).
    pub pressures: Vec<f64>,
    /// Rounds of midpoint tests of its pressure axis; the largest interpolation error estimated
    /// (relative, of μ·p) and whether every interval met `multiscale.table_tolerance` (null for
    /// the coarsest scale).
    pub refinement_rounds: usize,
    pub interpolation_error: Option<f64>,
    pub table_tolerance_met: Option<bool>,
    /// Whether its axis was widened to the pressures the coarser scale's frictional runs hand
    /// down (the coarser scale then ran again with the widened table).
    pub widened: bool,
    /// The local pressures its frictional runs hand to the finer scale, `[low quantile, upper
    /// quantile]` over all its points (null for the finest scale).
    pub pressures_handed_down: Option<[f64; 2]>,
    /// The interface table it used (null for the finest scale).
    pub interface_table: Option<String>,
    pub runs: usize,
    pub newton_iterations: usize,
    /// Wall time of its points and of its probes in the pressure pass (s), in this invocation
    /// (points reused from an earlier one cost nothing).
    pub wall_s: f64,
    pub pressure_pass_wall_s: f64,
    /// CPU time of the first rank for the same (s).
    pub cpu_s: f64,
    pub pressure_pass_cpu_s: f64,
    /// Every point of its final grid, pressure-major.
    pub points: Vec<PointReport>,
}

/// One failed scale-separation check (docs/theory.md §19, "Scale separation").
#[derive(Clone, Debug, Serialize)]
pub struct SeparationIssue {
    /// The coarser scale of the pair (1 is the finest).
    pub scale: usize,
    /// `patch_width`: its contact patch spans fewer than `multiscale.separation_wavelengths`
    /// wavelengths of the finer scale; `pressure_range`: it hands down local pressures outside
    /// the finer table.
    pub check: String,
    /// Points of its grid that fail, of all.
    pub points: usize,
    pub of: usize,
    /// The worst value: the patch width in finer wavelengths, or the handed-down range.
    pub worst: Vec<f64>,
    /// Velocities at which a failing point lies.
    pub velocities: Vec<f64>,
    pub message: String,
}

/// The macroscopic result.
#[derive(Clone, Debug, Serialize)]
pub struct MultiscaleReport {
    pub pressure: f64,
    pub velocities: Vec<f64>,
    /// μ(v) of the coarsest scale at the macroscopic pressure: the recursion's result.
    pub mu: Vec<f64>,
    /// One standard bar of `mu` (absolute), propagated from every scale ([`super::errors`]).
    pub mu_error: Vec<f64>,
    /// The bar's sources, their signed parts of μ and shares of the variance, the macroscopic
    /// μ's sensitivity to each table, and the terms without a size.
    pub error: Propagation,
    /// Per scale (finest first), its share of `mu` at each velocity; the shares add up to `mu`
    /// ([`contributions`]).
    pub contributions: Vec<Vec<f64>>,
    /// The single-scale linear full-contact prediction `Σ_i (k_i h_i)² Im E*(k_i v)/(4 p0)`
    /// (docs/theory.md §5), for comparison.
    pub mu_linear_sum: Vec<f64>,
    pub scales: Vec<ScaleReport>,
    /// The analytic theories for the same spectrum and rubber (scenes with `[roughness]`).
    pub theories: Option<Theories>,
    /// The scale-separation checks that failed.
    pub separation: Vec<SeparationIssue>,
    /// Every warning printed (separation, refinement stopped at its largest table).
    pub warnings: Vec<String>,
    /// The passes in the order they ran ([`PassReport`]).
    pub passes: Vec<PassReport>,
    pub wall_s: f64,
    pub cpu_s: f64,
}

/// μ(v) of the analytic theories at the macroscopic pressure (small strain, half-space;
/// docs/theory.md §18).
#[derive(Clone, Debug, Serialize)]
pub struct Theories {
    /// Persson's theory for the line-scan (1D) spectrum, with its contact area function and in
    /// full contact (`P = 1`).
    pub persson_1d: Vec<f64>,
    pub persson_1d_full_contact: Vec<f64>,
    /// Persson's 2D isotropic theory for the companion isotropic surface.
    pub persson_2d: Vec<f64>,
    pub klueppel_heinrich: Vec<f64>,
    /// Persson 1D per scale (`[scale][velocity]`, finest first): the theory's share of each band.
    pub persson_1d_per_scale: Vec<Vec<f64>>,
}

fn theories(ms: &MultiscaleScene) -> Result<Option<Theories>, String> {
    let Some((spec, spectrum)) = &ms.roughness else {
        return Ok(None);
    };
    let scene = crate::theory::scene::TheoryScene {
        file: PathBuf::new(),
        units: ms.template.units.clone(),
        rubber: crate::rve::spec::material_linear_params(&ms.template.material),
        roughness: spec.clone(),
        spectrum: spectrum.clone(),
        multiscale: Default::default(),
    };
    let ratio = ms
        .section
        .wavelength_ratio
        .unwrap_or(crate::theory::report::DEFAULT_RATIO);
    let r =
        crate::theory::report::compute(&scene, ms.section.pressure, &ms.section.velocities, ratio)?;
    let n = r.scales.len();
    Ok(Some(Theories {
        persson_1d: r.persson_1d.mu.clone(),
        persson_1d_full_contact: r.persson_1d_full.mu.clone(),
        persson_2d: r.persson_2d.mu.clone(),
        klueppel_heinrich: r.klueppel_heinrich.mu.clone(),
        persson_1d_per_scale: (0..n)
            .map(|k| r.persson_1d.per_scale.iter().map(|v| v[k]).collect())
            .collect(),
    }))
}

/// CPU time of this process so far (user + system, s).
fn cpu_seconds() -> f64 {
    // SAFETY: getrusage writes into the struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } != 0 {
        return f64::NAN;
    }
    let t = |tv: libc::timeval| tv.tv_sec as f64 + 1e-6 * tv.tv_usec as f64;
    t(usage.ru_utime) + t(usage.ru_stime)
}

/// A short, stable fingerprint of a file's bytes (FNV-1a, 64 bit), for scene titles.
fn fingerprint(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// `n` values from `lo` to `hi`, spaced evenly in `ln`; a degenerate range is widened by ±5 %.
pub fn log_spaced(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (lo, hi) = if hi <= lo * (1.0 + 1e-6) {
        (lo / 1.05, hi * 1.05)
    } else {
        (lo, hi)
    };
    if n == 1 {
        return vec![(lo * hi).sqrt()];
    }
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// The points of one scale: rows of ascending pressure, each with every velocity.
#[derive(Clone, Debug, Default)]
struct Grid {
    rows: Vec<(f64, Vec<PointState>)>,
    runs: usize,
    wall_s: f64,
    cpu_s: f64,
}

impl Grid {
    fn all(&self) -> impl Iterator<Item = &PointState> {
        self.rows.iter().flat_map(|r| r.1.iter())
    }

    fn points(&self) -> Vec<Vec<PointState>> {
        self.rows.iter().map(|r| r.1.clone()).collect()
    }

    /// Adds rows, keeping the pressures ascending.
    fn insert(&mut self, rows: Vec<(f64, Vec<PointState>)>) {
        self.rows.extend(rows);
        self.rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    }

    /// `[lowest low quantile, largest upper quantile]` of the local contact pressure over all
    /// points.
    fn handed_down(&self, low: f64, high: f64) -> [f64; 2] {
        let lo = self
            .all()
            .map(|p| p.pressure_at(low))
            .filter(|p| *p > 0.0)
            .fold(f64::INFINITY, f64::min);
        let hi = self.all().map(|p| p.pressure_at(high)).fold(0.0, f64::max);
        [lo, hi]
    }
}

/// Where the recursion runs: PETSc on this rank's group, and the groups of the world (one group
/// of every rank when the points run one after the other).
struct On<'a> {
    petsc: &'a Petsc<'a>,
    groups: &'a Groups,
    /// The passes run so far.
    passes: std::cell::RefCell<Vec<PassReport>>,
}

impl On<'_> {
    /// Whether this rank writes the recursion's files and prints its lines: world rank 0.
    fn root(&self) -> bool {
        self.groups.world_rank() == 0
    }

    /// Waits for every rank of the world.
    fn barrier(&self) {
        self.groups.barrier();
    }
}

/// The estimated cost of each point of `pressures` × `velocities` (pressure-major), for the order
/// of the work queue: from the measured times of `own`, the points of the same scale run so far
/// (the larger of the two rows around the pressure, at the same velocity), else from those of
/// `finer`, the next finer scale (the row at the same place in its pressure range), else the
/// pressure itself: without a measurement the higher pressures go first (a deeper contact
/// takes more Newton iterations: 35–133 below 1 MPa, about 1 000 at 1.8–2.4 MPa in the reduced
/// tread case of docs/multiscale/README.md).
fn estimated_costs(
    pressures: &[f64],
    velocities: &[f64],
    own: &Grid,
    finer: Option<&Grid>,
) -> Vec<f64> {
    let at = |row: &[PointState], v: f64| {
        row.iter()
            .find(|s| s.velocity == v)
            .map(|s| s.wall_s)
            .unwrap_or(0.0)
    };
    let np = pressures.len();
    pressures
        .iter()
        .enumerate()
        .flat_map(|(ip, &p)| {
            velocities.iter().map(move |&v| {
                if !own.rows.is_empty() {
                    let rows = &own.rows;
                    let above = rows.partition_point(|r| r.0 < p).min(rows.len() - 1);
                    let below = above.saturating_sub(1);
                    return at(&rows[below].1, v).max(at(&rows[above].1, v));
                }
                match finer.filter(|g| !g.rows.is_empty()) {
                    Some(g) => {
                        let t = if np > 1 {
                            ip as f64 / (np - 1) as f64
                        } else {
                            0.5
                        };
                        let k = (t * (g.rows.len() - 1) as f64).round() as usize;
                        at(&g.rows[k].1, v)
                    }
                    None => p,
                }
            })
        })
        .collect()
}

/// Runs (or keeps) the points of `scene` at `pressures` × `velocities` under `base`: the rows.
/// On more than one group the points go to the groups' work queue, ordered by `costs`
/// ([`estimated_costs`]).
#[allow(clippy::too_many_arguments)]
fn run_rows(
    on: &On,
    scene: &Scene,
    pressures: &[f64],
    velocities: &[f64],
    base: &Path,
    spatial: bool,
    what: &str,
    grid: &mut Grid,
    costs: &dyn Fn() -> Vec<f64>,
) -> Result<Vec<(f64, Vec<PointState>)>, String> {
    let start = Instant::now();
    let cpu = cpu_seconds();
    let jobs: Vec<PointJob> = pressures
        .iter()
        .flat_map(|&p| {
            velocities
                .iter()
                .map(move |&v| job(what, scene, p, v, base, spatial))
        })
        .collect();
    let (states, runs) = if on.groups.count > 1 {
        evaluate_on_groups(on.petsc, on.groups, &jobs, &costs())?
    } else {
        evaluate_all(on.petsc, &jobs)?
    };
    grid.runs += runs;
    on.passes.borrow_mut().push(PassReport {
        what: what.to_string(),
        points: states
            .iter()
            .map(|s| PassPoint {
                pressure: s.pressure,
                velocity: s.velocity,
                wall_s: s.wall_s,
            })
            .collect(),
    });
    grid.wall_s += start.elapsed().as_secs_f64();
    grid.cpu_s += cpu_seconds() - cpu;
    let nv = velocities.len();
    Ok(pressures
        .iter()
        .enumerate()
        .map(|(ip, &p)| (p, states[ip * nv..(ip + 1) * nv].to_vec()))
        .collect())
}

fn mu_rows(rows: &[(f64, Vec<PointState>)]) -> Vec<(f64, Vec<f64>)> {
    rows.iter()
        .map(|(p, r)| (*p, r.iter().map(|s| s.mu).collect()))
        .collect()
}

/// The velocities the pressure pass probes: the ends of the list and its middle.
fn probe_velocities(velocities: &[f64]) -> Vec<f64> {
    let mut v = vec![velocities[0]];
    if velocities.len() > 2 {
        v.push(velocities[velocities.len() / 2]);
    }
    if velocities.len() > 1 {
        v.push(velocities[velocities.len() - 1]);
    }
    v
}

/// The RVE scene of a scale with the given interface table (none: frictionless), titled with
/// the table's fingerprint.
fn scale_base(
    ms: &MultiscaleScene,
    index: usize,
    pressure: f64,
    interface: Option<&Path>,
) -> Result<Scene, String> {
    let scale = &ms.scales[index];
    let mut scene = scale_scene(&ms.template, scale, pressure, ms.section.velocities[0]);
    let tag = match interface {
        Some(table) => {
            let bytes = std::fs::read(table).map_err(|e| format!("{}: {e}", table.display()))?;
            super::interface::set_table_law(&mut scene, table)?;
            format!("interface table {}", fingerprint(&bytes))
        }
        None => "frictionless".to_string(),
    };
    scene.title = format!(
        "multiscale scale {}/{}: wavelength {:e}, amplitude {:e}; {tag}",
        index + 1,
        ms.scales.len(),
        scale.wavelength,
        scale.amplitude
    );
    scene
        .validate()
        .map_err(|(f, m)| format!("scale {}: {f}: {m}", index + 1))?;
    Ok(scene)
}

/// The margin by which a table is widened beyond the pressures the coarser scale's frictional
/// runs hand down (so that the rerun with the widened table, whose pressures move a little,
/// stays inside).
pub const WIDEN_MARGIN: f64 = 0.02;

/// The table file of scale `k` (0 is the finest).
fn table_file(out: &Path, k: usize) -> PathBuf {
    out.join(format!("scale_{}", k + 1))
        .join("table")
        .join(CSV_FILE)
}

/// Writes the table of scale `k` from its axis (rank 0), all ranks wait.
fn write_table(
    on: &On,
    ms: &MultiscaleScene,
    out: &Path,
    k: usize,
    axis: &AdaptiveAxis,
) -> Result<(), String> {
    if on.root() {
        let t = axis.table()?;
        let table = FrictionTable::new(
            t.pressures.clone(),
            t.velocities.clone(),
            t.mean.clone(),
            t.steady.clone(),
            t.uncertainty.clone(),
        )?;
        let dir = table_file(out, k)
            .parent()
            .expect("the table folder")
            .to_path_buf();
        table.write_all(
            &dir,
            &[format!(
                "rubberfric multiscale: scale {}/{} (wavelength {:e}, amplitude {:e})",
                k + 1,
                ms.scales.len(),
                ms.scales[k].wavelength,
                ms.scales[k].amplitude
            )],
            Some(&ms.template.units),
        )?;
    }
    on.barrier();
    Ok(())
}

/// Refines `axis` (the table of `scene`'s scale) by rounds of midpoint runs until every
/// interval meets the tolerance or the table is full; returns the rounds.
#[allow(clippy::too_many_arguments)]
fn refine(
    on: &On,
    axis: &mut AdaptiveAxis,
    scene: &Scene,
    dir: &Path,
    spatial: bool,
    what: &str,
    grid: &mut Grid,
) -> Result<usize, String> {
    let mut rounds = 0;
    let velocities = axis.velocities.clone();
    loop {
        let mids = axis.next_midpoints();
        if mids.is_empty() {
            let (worst, met) = axis.worst();
            if on.root() {
                println!(
                    "multiscale: {what}: table of {} pressures, interpolation error ≤ {:.3e}{}",
                    axis.rows.len(),
                    worst,
                    if met {
                        ""
                    } else {
                        " (not every interval met the tolerance)"
                    }
                );
            }
            return Ok(rounds);
        }
        rounds += 1;
        if on.root() {
            println!(
                "multiscale: {what}: refinement round {rounds}: midpoints {}",
                mids.iter()
                    .map(|p| format!("{p:.4e}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        let own = grid.clone();
        let rows = run_rows(
            on,
            scene,
            &mids,
            &velocities,
            dir,
            spatial,
            what,
            grid,
            &|| estimated_costs(&mids, &velocities, &own, None),
        )?;
        grid.insert(rows.clone());
        axis.insert_midpoints(mu_rows(&rows))?;
    }
}

/// Runs the recursion of `ms` into `out` and writes its outputs; returns the macroscopic
/// report. Every point finished earlier in `out` with the same scene is reused.
pub fn run_multiscale(
    petsc: &Petsc,
    ms: &MultiscaleScene,
    out: &Path,
) -> Result<MultiscaleReport, String> {
    run_multiscale_on(petsc, &Groups::whole(), ms, out)
}

/// [`run_multiscale`] over the groups of ranks `groups` (PETSc on this rank's group): the
/// points of every pass (each scale's probes, table, refinement rounds and widening) go to the
/// groups' work queue, the passes and the scales stay in their order, with a barrier of the
/// world between them; world rank 0 alone writes the recursion's files (its scene, the tables,
/// the results) and prints its lines, each group writes the folders of the points it ran.
/// Every rank receives every point's state bit for bit, so the tables, the error bars and
/// μ(v) are those of the recursion on one group. Collective on the world.
pub fn run_multiscale_on(
    petsc: &Petsc,
    groups: &Groups,
    ms: &MultiscaleScene,
    out: &Path,
) -> Result<MultiscaleReport, String> {
    let on = On {
        petsc,
        groups,
        passes: Default::default(),
    };
    let start = Instant::now();
    let cpu = cpu_seconds();
    let n = ms.scales.len();
    let s = &ms.section;
    let (q_lo, q_hi) = (s.pressure_quantile, s.pressure_upper_quantile);
    let spatial = s.spatial_error;
    let say = |line: &str| {
        if on.root() {
            println!("{line}");
        }
    };
    // After PETSc's initialization, which installs its own SIGTERM handler.
    crate::friction::interrupt::install()?;
    if on.root() {
        std::fs::create_dir_all(out).map_err(|e| format!("creating {}: {e}", out.display()))?;
        write_atomic(&out.join("scene.toml"), ms.text.as_bytes())
            .map_err(|e| format!("writing {}: {e}", out.join("scene.toml").display()))?;
    }
    for (i, sc) in ms.scales.iter().enumerate() {
        say(&format!(
            "multiscale: scale {}/{n}: wavelength {:e}, amplitude {:e} (h/λ = {:.4})",
            i + 1,
            sc.wavelength,
            sc.amplitude,
            sc.amplitude / sc.wavelength
        ));
    }

    // Pressure pass, coarsest to finest: the local pressures each scale hands down.
    let mut ranges: Vec<Option<[f64; 2]>> = vec![None; n];
    let mut pass_wall = vec![0.0; n];
    let mut pass_cpu = vec![0.0; n];
    let mut probes = vec![s.pressure];
    for k in (1..n).rev() {
        say(&format!(
            "multiscale: pressure pass, scale {}/{n} at p = {:?}",
            k + 1,
            probes
        ));
        let base = scale_base(ms, k, probes[0], None)?;
        let dir = out
            .join("pressure_pass")
            .join(format!("scale_{}", k + 1))
            .join("points");
        let mut grid = Grid::default();
        let velocities = probe_velocities(&s.velocities);
        let rows = run_rows(
            &on,
            &base,
            &probes,
            &velocities,
            &dir,
            false,
            &format!("pressure pass, scale {}", k + 1),
            &mut grid,
            &|| estimated_costs(&probes, &velocities, &Grid::default(), None),
        )?;
        grid.insert(rows);
        pass_wall[k] = grid.wall_s;
        pass_cpu[k] = grid.cpu_s;
        let [lo, hi] = grid.handed_down(q_lo, q_hi);
        if !(lo.is_finite() && hi > 0.0) {
            return Err(format!(
                "pressure pass, scale {}: no contact pressure to hand down (results in {})",
                k + 1,
                dir.display()
            ));
        }
        ranges[k - 1] = Some([lo, hi]);
        probes = log_spaced(lo, hi, s.probe_pressures as usize);
    }

    // Table pass, finest to coarsest.
    let mut axes: Vec<Option<AdaptiveAxis>> = vec![None; n];
    let mut grids: Vec<Grid> = (0..n).map(|_| Grid::default()).collect();
    let mut widened = vec![false; n];
    let mut rounds = vec![0usize; n];
    let mut interfaces: Vec<Option<PathBuf>> = vec![None; n];
    let mut k = 0;
    while k < n {
        let interface = (k > 0).then(|| table_file(out, k - 1));
        let what = format!("scale {}", k + 1);
        let pressures = match ranges[k] {
            Some([lo, hi]) => log_spaced(lo, hi, s.table_pressures as usize),
            None => vec![s.pressure],
        };
        say(&format!(
            "multiscale: scale {}/{n}: {} pressures × {} velocities{}",
            k + 1,
            pressures.len(),
            s.velocities.len(),
            interface
                .as_ref()
                .map(|t| format!(", interface {}", t.display()))
                .unwrap_or_default()
        ));
        let base = scale_base(ms, k, pressures[0], interface.as_deref())?;
        let dir = out.join(format!("scale_{}", k + 1)).join("points");
        // The measured times of an earlier run of this scale (before a widening of the finer
        // table), else of the finer scale, order the queue.
        let earlier = Grid {
            rows: std::mem::take(&mut grids[k].rows),
            ..Grid::default()
        };
        let finer = (k > 0).then(|| grids[k - 1].clone());
        let rows = run_rows(
            &on,
            &base,
            &pressures,
            &s.velocities,
            &dir,
            spatial,
            &what,
            &mut grids[k],
            &|| estimated_costs(&pressures, &s.velocities, &earlier, finer.as_ref()),
        )?;
        grids[k].insert(rows.clone());
        if k + 1 < n {
            let mut axis = AdaptiveAxis::new(
                s.velocities.clone(),
                mu_rows(&rows),
                s.table_tolerance,
                s.max_table_pressures as usize,
            );
            rounds[k] = refine(&on, &mut axis, &base, &dir, spatial, &what, &mut grids[k])?;
            write_table(&on, ms, out, k, &axis)?;
            axes[k] = Some(axis);
        }
        interfaces[k] = interface;
        // The frictional runs against the range of the finer table: widen it once.
        if k > 0 && !widened[k - 1] {
            let [lo, hi] = grids[k].handed_down(q_lo, q_hi);
            let p = axes[k - 1].as_ref().expect("the finer axis").pressures();
            let (tlo, thi) = (p[0], p[p.len() - 1]);
            let mut new = Vec::new();
            if lo < tlo * (1.0 - 1e-9) {
                new.push(lo / (1.0 + WIDEN_MARGIN));
            }
            if hi > thi * (1.0 + 1e-9) {
                new.push(hi * (1.0 + WIDEN_MARGIN));
            }
            if !new.is_empty() {
                say(&format!(
                    "multiscale: scale {}: its frictional runs hand down local pressures {lo:.4e} … \
                     {hi:.4e}, beyond the table of scale {k} ({tlo:.4e} … {thi:.4e}): widening that \
                     table to {} and running scale {} again",
                    k + 1,
                    new.iter()
                        .map(|p| format!("{p:.4e}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    k + 1
                ));
                let fine_what = format!("scale {k}");
                let fine_base = scale_base(ms, k - 1, new[0], interfaces[k - 1].as_deref())?;
                let fine_dir = out.join(format!("scale_{k}")).join("points");
                let own = grids[k - 1].clone();
                let rows = run_rows(
                    &on,
                    &fine_base,
                    &new,
                    &s.velocities,
                    &fine_dir,
                    spatial,
                    &fine_what,
                    &mut grids[k - 1],
                    &|| estimated_costs(&new, &s.velocities, &own, None),
                )?;
                grids[k - 1].insert(rows.clone());
                let mut axis = axes[k - 1].take().expect("the finer axis");
                for (p, mu) in mu_rows(&rows) {
                    axis.extend(p, mu);
                }
                rounds[k - 1] += refine(
                    &on,
                    &mut axis,
                    &fine_base,
                    &fine_dir,
                    spatial,
                    &fine_what,
                    &mut grids[k - 1],
                )?;
                write_table(&on, ms, out, k - 1, &axis)?;
                axes[k - 1] = Some(axis);
                widened[k - 1] = true;
                on.barrier();
                continue;
            }
        }
        // The scales in order: every rank has the states of this one before the next starts.
        on.barrier();
        k += 1;
    }

    let mut warnings = Vec::new();
    for (k, axis) in axes.iter().enumerate() {
        if let Some(axis) = axis {
            let (worst, met) = axis.worst();
            let untested = axis
                .intervals
                .iter()
                .any(|i| matches!(i, super::refine::Interval::Pending(None)));
            if !met {
                let n = axis.rows.len();
                let cap = s.max_table_pressures as usize;
                warnings.push(format!(
                    "scale {}: its table stopped refining at {n} pressures (multiscale.max_table_pressures = {cap}{}) {}",
                    k + 1,
                    if n > cap {
                        ", and the pressures its widening added"
                    } else {
                        ""
                    },
                    if untested {
                        "with intervals not tested at their midpoints (no interpolation error)"
                            .to_string()
                    } else {
                        format!(
                            "with interpolation errors up to {worst:.3e} (tolerance {:e})",
                            s.table_tolerance
                        )
                    }
                ));
            }
        }
    }
    let separation = separation_checks(ms, &grids, &axes);
    warnings.extend(separation.iter().map(|i| i.message.clone()));
    for w in &warnings {
        say(&format!("multiscale: warning: {w}"));
    }

    let points: Vec<Vec<Vec<PointState>>> = grids.iter().map(Grid::points).collect();
    let error = propagate(
        &(0..n)
            .map(|k| ScaleErrors {
                points: &points[k],
                axis: axes[k].as_ref(),
            })
            .collect::<Vec<_>>(),
    )?;
    let coarsest = &grids[n - 1].rows[0].1;
    let mu: Vec<f64> = coarsest.iter().map(|p| p.mu).collect();
    let contributions = contributions(&grids);
    let mu_linear_sum = s
        .velocities
        .iter()
        .map(|&v| linear_sum(ms, v))
        .collect::<Result<Vec<_>, _>>()?;
    let reports = (0..n)
        .map(|k| {
            let g = &grids[k];
            let axis = axes[k].as_ref();
            ScaleReport {
                index: k + 1,
                wavelength: ms.scales[k].wavelength,
                amplitude: ms.scales[k].amplitude,
                pressures: g.rows.iter().map(|r| r.0).collect(),
                refinement_rounds: rounds[k],
                interpolation_error: axis.map(|a| a.worst().0),
                table_tolerance_met: axis.map(|a| a.worst().1),
                widened: widened[k],
                pressures_handed_down: (k > 0).then(|| g.handed_down(q_lo, q_hi)),
                interface_table: interfaces[k].as_ref().map(|p| p.display().to_string()),
                runs: g.runs,
                newton_iterations: g.all().map(|p| p.newton_iterations).sum(),
                wall_s: g.wall_s,
                pressure_pass_wall_s: pass_wall[k],
                cpu_s: g.cpu_s,
                pressure_pass_cpu_s: pass_cpu[k],
                points: g
                    .all()
                    .map(|p| PointReport {
                        pressure: p.pressure,
                        velocity: p.velocity,
                        mu: p.mu,
                        contact_fraction: p.contact_fraction,
                        newton_iterations: p.newton_iterations,
                        wall_s: p.wall_s,
                    })
                    .collect(),
            }
        })
        .collect();
    let report = MultiscaleReport {
        pressure: s.pressure,
        velocities: s.velocities.clone(),
        mu,
        mu_error: error.mu_error.clone(),
        error,
        contributions,
        mu_linear_sum,
        scales: reports,
        theories: theories(ms)?,
        separation,
        warnings,
        passes: on.passes.take(),
        wall_s: start.elapsed().as_secs_f64(),
        cpu_s: cpu_seconds() - cpu,
    };
    if on.root() {
        write_outputs(&report, &ms.template.units, out)?;
        for (iv, v) in report.velocities.iter().enumerate() {
            let dominant = report
                .error
                .sources
                .iter()
                .filter(|d| d.share[iv] > 0.0)
                .max_by(|a, b| a.share[iv].total_cmp(&b.share[iv]))
                .map(|d| format!(", mostly scale {} {}", d.scale, d.source))
                .unwrap_or_default();
            println!(
                "multiscale: v = {v:.4e}: mu = {:.6} ± {:.2e} ({:.2} %{dominant}) (linear sum of the scales {:.6})",
                report.mu[iv],
                report.mu_error[iv],
                100.0 * report.mu_error[iv] / report.mu[iv],
                report.mu_linear_sum[iv]
            );
        }
        if !report.error.not_estimated.is_empty() {
            println!(
                "multiscale: not in the error bar (no size): {}",
                report.error.not_estimated.join("; ")
            );
        }
        for s in &report.scales {
            println!(
                "multiscale: scale {}: {} pressures, {} runs, {} Newton iterations, {:.1} s wall ({:.1} s CPU), pressure pass {:.1} s wall ({:.1} s CPU)",
                s.index, s.pressures.len(), s.runs, s.newton_iterations, s.wall_s, s.cpu_s, s.pressure_pass_wall_s, s.pressure_pass_cpu_s
            );
        }
        println!(
            "multiscale: {} scales in {:.1} s wall ({:.1} s CPU); results in {}",
            n,
            report.wall_s,
            report.cpu_s,
            out.display()
        );
    }
    Ok(report)
}

/// The scale-separation checks of every scale against the next finer one (docs/theory.md §19,
/// "Scale separation"): its contact patch, `contact fraction × λ_k`, must span at least
/// `multiscale.separation_wavelengths` wavelengths `λ_{k−1}`, and the local pressures it hands
/// down (quantiles `pressure_quantile` … `pressure_upper_quantile`) must lie inside the finer
/// table.
fn separation_checks(
    ms: &MultiscaleScene,
    grids: &[Grid],
    axes: &[Option<AdaptiveAxis>],
) -> Vec<SeparationIssue> {
    let s = &ms.section;
    let mut issues = Vec::new();
    for k in 1..ms.scales.len() {
        let (coarse, fine) = (ms.scales[k].wavelength, ms.scales[k - 1].wavelength);
        let all: Vec<&PointState> = grids[k].all().collect();
        let velocities_of = |bad: &[&PointState]| {
            let mut v: Vec<f64> = bad.iter().map(|p| p.velocity).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let width = |p: &PointState| p.contact_fraction * coarse / fine;
        let narrow: Vec<&PointState> = all
            .iter()
            .copied()
            .filter(|p| width(p) < s.separation_wavelengths)
            .collect();
        if let Some(w) = narrow
            .iter()
            .copied()
            .min_by(|a, b| width(a).total_cmp(&width(b)))
        {
            issues.push(SeparationIssue {
                scale: k + 1,
                check: "patch_width".into(),
                points: narrow.len(),
                of: all.len(),
                worst: vec![width(w)],
                velocities: velocities_of(&narrow),
                message: format!(
                    "scale {}: no scale separation at {} of its {} points: its contact patch \
                     (contact fraction × λ = {:.4e} at the narrowest) spans fewer than \
                     multiscale.separation_wavelengths = {} wavelengths of scale {} (λ = {:.4e}): \
                     {:.2} at p = {:.4e}, v = {:.4e}, contact fraction {:.3}",
                    k + 1,
                    narrow.len(),
                    all.len(),
                    w.contact_fraction * coarse,
                    s.separation_wavelengths,
                    k,
                    fine,
                    width(w),
                    w.pressure,
                    w.velocity,
                    w.contact_fraction
                ),
            });
        }
        let Some(axis) = &axes[k - 1] else { continue };
        let p = axis.pressures();
        let (tlo, thi) = (p[0], p[p.len() - 1]);
        let (lo_q, hi_q) = (s.pressure_quantile, s.pressure_upper_quantile);
        let outside: Vec<&PointState> = all
            .iter()
            .copied()
            .filter(|p| {
                let (lo, hi) = (p.pressure_at(lo_q), p.pressure_at(hi_q));
                (lo > 0.0 && lo < tlo * (1.0 - 1e-9)) || hi > thi * (1.0 + 1e-9)
            })
            .collect();
        if !outside.is_empty() {
            let [lo, hi] = grids[k].handed_down(lo_q, hi_q);
            issues.push(SeparationIssue {
                scale: k + 1,
                check: "pressure_range".into(),
                points: outside.len(),
                of: all.len(),
                worst: vec![lo, hi],
                velocities: velocities_of(&outside),
                message: format!(
                    "scale {}: scale separation: at {} of its {} points its frictional runs hand \
                     down local pressures outside the table of scale {} ({lo:.4e} … {hi:.4e}, \
                     quantile {lo_q} to {hi_q}, against {tlo:.4e} … {thi:.4e}); the table holds \
                     its edge values beyond",
                    k + 1,
                    outside.len(),
                    all.len(),
                    k
                ),
            });
        }
    }
    issues
}

/// Sum over the scales of the linear full-contact prediction at the macroscopic pressure.
fn linear_sum(ms: &MultiscaleScene, v: f64) -> Result<f64, String> {
    // (Result: the interface of the linear theory may need the scene's table in the future.)
    let mut total = 0.0;
    for sc in &ms.scales {
        let scene = scale_scene(&ms.template, sc, ms.section.pressure, v);
        let params = crate::rve::linear_params(&scene);
        let k = 2.0 * std::f64::consts::PI / sc.wavelength;
        total += crate::material::prony::linear_full_contact_mu(
            &params,
            k,
            sc.amplitude,
            ms.section.pressure,
            v,
        );
    }
    Ok(total)
}

/// μ at `p` along one velocity column of a table grid, linear in `p`, held beyond the ends
/// (the interpolation of [`FrictionTable::interpolate`] at a grid velocity).
fn along_pressure(pressures: &[f64], values: &[f64], p: f64) -> f64 {
    if p <= pressures[0] {
        return values[0];
    }
    for k in 1..pressures.len() {
        if p <= pressures[k] {
            let t = (p - pressures[k - 1]) / (pressures[k] - pressures[k - 1]);
            return values[k - 1] * (1.0 - t) + values[k] * t;
        }
    }
    values[values.len() - 1]
}

/// Each scale's share of the macroscopic μ at every velocity (finest first).
///
/// The coarsest scale's μ splits into its hysteretic part `μ_N − ι_N` and the interface part
/// `ι_N` its finer table carries. That part is passed down the chain at the mean local contact
/// pressure `p̄` each scale sees: scale `k` keeps the fraction `(μ_k − ι_k)/μ_k` of what reaches
/// it, interpolated at `p̄_k` in its table, and passes on the rest at its own mean local pressure
/// at `p̄_k`. The finest scale, frictionless, keeps all. The shares add up to `μ_N` exactly; they
/// attribute the interface friction by the hysteretic fraction at the mean pressure, an
/// approximation where the local pressure varies widely.
pub fn contributions_of(
    coarsest: &[(f64, f64, f64)],
    finer: &[(Vec<f64>, Vec<Vec<(f64, f64, f64)>>)],
) -> Vec<Vec<f64>> {
    // coarsest[iv] = (μ, ι, p̄); finer[k] = (table pressures, grid[ip][iv] = (μ, ι, p̄)),
    // finest first.
    let n = finer.len() + 1;
    let nv = coarsest.len();
    let mut shares = vec![vec![0.0; nv]; n];
    for iv in 0..nv {
        let (mu, iota, mut p_bar) = coarsest[iv];
        shares[n - 1][iv] = mu - iota;
        let mut reaching = iota;
        for k in (0..n - 1).rev() {
            let (pressures, grid) = &finer[k];
            let column = |f: &dyn Fn(&(f64, f64, f64)) -> f64| -> Vec<f64> {
                grid.iter().map(|row| f(&row[iv])).collect()
            };
            let kept = if k == 0 {
                1.0
            } else {
                let fractions = column(&|x| if x.0 != 0.0 { (x.0 - x.1) / x.0 } else { 1.0 });
                along_pressure(pressures, &fractions, p_bar)
            };
            shares[k][iv] = reaching * kept;
            reaching *= 1.0 - kept;
            p_bar = along_pressure(pressures, &column(&|x| x.2), p_bar);
        }
    }
    shares
}

fn contributions(grids: &[Grid]) -> Vec<Vec<f64>> {
    let triple = |p: &PointState| (p.mu, p.mu_interface, p.contact_pressure_mean);
    let n = grids.len();
    let coarsest: Vec<(f64, f64, f64)> = grids[n - 1].rows[0].1.iter().map(triple).collect();
    let finer: Vec<(Vec<f64>, Vec<Vec<(f64, f64, f64)>>)> = (0..n - 1)
        .map(|k| {
            (
                grids[k].rows.iter().map(|r| r.0).collect(),
                grids[k]
                    .rows
                    .iter()
                    .map(|r| r.1.iter().map(triple).collect())
                    .collect(),
            )
        })
        .collect();
    contributions_of(&coarsest, &finer)
}

fn write_outputs(
    report: &MultiscaleReport,
    units: &crate::scene::Units,
    out: &Path,
) -> Result<(), String> {
    let text = |e: &dyn std::fmt::Display| {
        format!("writing the multiscale results into {}: {e}", out.display())
    };
    let json = serde_json::to_string_pretty(report).map_err(|e| text(&e))?;
    write_atomic(&out.join("multiscale.json"), json.as_bytes()).map_err(|e| text(&e))?;
    let n = report.scales.len();
    // The velocity carries its unit (`velocity [mm/s]`); μ and its parts have none.
    let mut header: Vec<String> = vec![
        format!("velocity [{}/{}]", units.length, units.time),
        "mu".into(),
        "mu_error".into(),
        "mu_linear_sum".into(),
    ];
    header.extend((1..=n).map(|k| format!("share_scale_{k}")));
    if report.theories.is_some() {
        header.extend(
            [
                "persson_1d",
                "persson_1d_full_contact",
                "persson_2d",
                "klueppel_heinrich",
            ]
            .map(String::from),
        );
    }
    let names: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut csv = Csv::new(&names);
    for (iv, &v) in report.velocities.iter().enumerate() {
        let mut row = vec![
            v,
            report.mu[iv],
            report.mu_error[iv],
            report.mu_linear_sum[iv],
        ];
        row.extend(report.contributions.iter().map(|c| c[iv]));
        if let Some(t) = &report.theories {
            row.extend([
                t.persson_1d[iv],
                t.persson_1d_full_contact[iv],
                t.persson_2d[iv],
                t.klueppel_heinrich[iv],
            ]);
        }
        csv.push(row);
    }
    csv.write(&out.join("mu_vs_velocity.csv"))
        .map_err(|e| text(&e))?;
    let xy = |values: &[f64]| -> Vec<(f64, f64)> {
        report
            .velocities
            .iter()
            .copied()
            .zip(values.iter().copied())
            .collect()
    };
    let mut plot = Plot::new(
        &format!("multiscale friction at p0 = {:.4e}", report.pressure),
        "sliding velocity",
        "mu",
    )
    .log_x()
    .line("recursion (all scales)", xy(&report.mu))
    .error_bars(
        "recursion ± one standard bar (propagated)",
        report
            .velocities
            .iter()
            .zip(&report.mu)
            .zip(&report.mu_error)
            .map(|((&v, &m), &e)| (v, m, e))
            .collect(),
    )
    .line(
        "sum of single-scale linear predictions",
        xy(&report.mu_linear_sum),
    );
    for (k, c) in report.contributions.iter().enumerate() {
        plot = plot.markers(
            &format!(
                "share of scale {} (wavelength {:.3e})",
                k + 1,
                report.scales[k].wavelength
            ),
            xy(c),
        );
    }
    plot.write(&out.join("mu_vs_velocity.svg"))
        .map_err(|e| text(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_spacing_hits_the_ends() {
        let v = log_spaced(0.1, 10.0, 3);
        assert!(
            (v[0] - 0.1).abs() < 1e-15 && (v[1] - 1.0).abs() < 1e-14 && (v[2] - 10.0).abs() < 1e-13
        );
        let w = log_spaced(1.0, 1.0, 2);
        assert!(w[0] < 1.0 && w[1] > 1.0);
    }

    #[test]
    fn shares_add_up_to_the_coarsest_mu() {
        // Three scales, two velocities; finer grids of two pressures.
        let coarsest = [(0.5, 0.3, 1.0), (0.4, 0.1, 2.0)];
        let grid = |a: f64| vec![vec![(a, 0.5 * a, 1.5), (a, 0.2 * a, 2.5)]; 2];
        let finer = vec![
            (vec![0.5, 4.0], vec![vec![(0.2, 0.0, 3.0); 2]; 2]),
            (vec![0.5, 4.0], grid(0.3)),
        ];
        let shares = contributions_of(&coarsest, &finer);
        for iv in 0..2 {
            let total: f64 = shares.iter().map(|s| s[iv]).sum();
            assert!((total - coarsest[iv].0).abs() < 1e-15, "{shares:?}");
        }
        // Scale 3 keeps its hysteretic part; scale 2 keeps half (v0) or 0.8 (v1) of ι.
        assert!((shares[2][0] - 0.2).abs() < 1e-15);
        assert!((shares[1][0] - 0.15).abs() < 1e-15);
        assert!((shares[1][1] - 0.08).abs() < 1e-15);
    }

    fn state(p: f64, v: f64, wall_s: f64) -> PointState {
        PointState {
            pressure: p,
            velocity: v,
            mu: 0.1,
            mu_interface: 0.0,
            contact_pressure_mean: p,
            contact_pressure_quantiles: vec![p; crate::contact::PRESSURE_QUANTILE_LEVELS.len()],
            contact_fraction: 0.5,
            budget: [None; 4],
            newton_iterations: 10,
            wall_s,
        }
    }

    #[test]
    fn the_queue_is_ordered_by_measured_times_else_by_pressure() {
        let v = [0.1, 1.0];
        let grid = |rows: &[(f64, [f64; 2])]| Grid {
            rows: rows
                .iter()
                .map(|&(p, w)| (p, vec![state(p, v[0], w[0]), state(p, v[1], w[1])]))
                .collect(),
            ..Grid::default()
        };
        // A midpoint costs the larger of its neighbours at the same velocity.
        let own = grid(&[(1.0, [2.0, 5.0]), (4.0, [3.0, 40.0])]);
        assert_eq!(
            estimated_costs(&[2.0, 8.0], &v, &own, None),
            [3.0, 40.0, 3.0, 40.0]
        );
        // A first pass costs what the finer scale's point at the same place of its range did.
        let finer = grid(&[(0.1, [1.0, 2.0]), (0.3, [3.0, 4.0]), (0.9, [5.0, 6.0])]);
        assert_eq!(
            estimated_costs(&[10.0, 100.0], &v, &Grid::default(), Some(&finer)),
            [1.0, 2.0, 5.0, 6.0]
        );
        // Without a measurement, the higher pressure first.
        let c = estimated_costs(&[0.5, 2.0], &v, &Grid::default(), None);
        assert_eq!(
            crate::campaign::groups::priority_order(&c),
            [2, 3, 0, 1],
            "{c:?}"
        );
    }

    #[test]
    fn fingerprints_differ_with_the_content() {
        assert_ne!(fingerprint(b"a"), fingerprint(b"b"));
        assert_eq!(fingerprint(b"abc").len(), 16);
    }
}
