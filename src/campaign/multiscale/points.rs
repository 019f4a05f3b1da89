//! One grid point of a scale: its RVE run, stored in a folder of its own and reused when that
//! folder holds the same scene.
//!
//! Every pass of the recursion is a list of independent points ([`PointJob`]), each evaluated by
//! [`evaluate_point`] alone: its folder (`OUT/scale_K/points/p<p>_v<v>/`) holds the scene it was
//! run with (`scene.toml`), the run's `result.json`, and with `multiscale.spatial_error` the
//! spatial term of its error budget from the companion runs on coarser meshes
//! (`crate::campaign::companions`; where a companion fails, the point stands without it and
//! `no_spatial_error.txt` says why). A list may be run in any order, or shared out to groups of
//! ranks; [`evaluate_all`] runs it in order on all ranks.

use std::path::{Path, PathBuf};

use crate::contact::PRESSURE_QUANTILE_LEVELS;
use crate::petsc::Petsc;
use crate::rve::RveSpec;
use crate::scene::Scene;

/// What one run of a grid point reported that the recursion uses (from its `result.json`).
#[derive(Clone, Debug, PartialEq)]
pub struct PointState {
    pub pressure: f64,
    pub velocity: f64,
    pub mu: f64,
    /// The share of μ carried by the interface law (0 on a frictionless scale).
    pub mu_interface: f64,
    /// Mean local contact pressure over the contact zone.
    pub contact_pressure_mean: f64,
    /// The quantiles of the local contact pressure at [`PRESSURE_QUANTILE_LEVELS`].
    pub contact_pressure_quantiles: Vec<f64>,
    pub contact_fraction: f64,
    /// The relative terms of the run's error budget (`error_budget` in `result.json`), signed,
    /// `None` where the run gives no size: spatial, time integration, transient, contact.
    pub budget: [Option<f64>; 4],
    pub newton_iterations: usize,
    pub wall_s: f64,
}

/// The names of [`PointState::budget`]'s terms, in order.
pub const BUDGET_TERMS: [&str; 4] = ["spatial", "time_integration", "transient", "contact"];

impl PointState {
    /// The local contact pressure at quantile `level`, interpolated linearly between the listed
    /// quantiles.
    pub fn pressure_at(&self, level: f64) -> f64 {
        quantile_at(&self.contact_pressure_quantiles, level)
    }
}

/// The quantile of the local contact pressure at `level`, interpolated linearly between the
/// quantiles `result.json` lists.
pub fn quantile_at(quantiles: &[f64], level: f64) -> f64 {
    let levels = &PRESSURE_QUANTILE_LEVELS;
    let k = levels
        .windows(2)
        .position(|w| level <= w[1])
        .unwrap_or(levels.len() - 2);
    let t = ((level - levels[k]) / (levels[k + 1] - levels[k])).clamp(0.0, 1.0);
    quantiles[k] * (1.0 - t) + quantiles[k + 1] * t
}

/// Reads the numbers the recursion needs from one point's `result.json`.
pub fn read_point(path: &Path) -> Result<PointState, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let num = |ptr: &str| {
        json.pointer(ptr)
            .and_then(serde_json::Value::as_f64)
            .ok_or_else(|| format!("{}: no number at {ptr}", path.display()))
    };
    let quantiles: Vec<f64> = json
        .pointer("/contact/pressure/quantiles")
        .and_then(serde_json::Value::as_array)
        .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
        .unwrap_or_default();
    if quantiles.len() != PRESSURE_QUANTILE_LEVELS.len() {
        return Err(format!(
            "{}: contact.pressure.quantiles has {} values, expected {}",
            path.display(),
            quantiles.len(),
            PRESSURE_QUANTILE_LEVELS.len()
        ));
    }
    let term = |name: &str| num(&format!("/error_budget/{name}/relative")).ok();
    Ok(PointState {
        pressure: num("/scene/scene/loading/pressure")?,
        velocity: num("/scene/scene/loading/velocity")?,
        mu: num("/mu/mean")?,
        mu_interface: num("/mu/interface").unwrap_or(0.0),
        contact_pressure_mean: num("/contact/pressure/mean")?,
        contact_pressure_quantiles: quantiles,
        contact_fraction: num("/contact/fraction").unwrap_or(f64::NAN),
        budget: BUDGET_TERMS.map(term),
        newton_iterations: num("/solver/newton_iterations").unwrap_or(0.0) as usize,
        wall_s: num("/timing/wall_s").unwrap_or(0.0),
    })
}

/// The end of the error of a pass stopped by SIGINT, SIGTERM or SIGUSR1 (`rubberfric
/// multiscale` then exits with 130).
pub const STOPPED: &str = "stopped by a signal; rerunning the same command keeps the points done";

/// One point of a pass: the RVE scene at its pressure and velocity, and its folder.
#[derive(Clone, Debug)]
pub struct PointJob {
    /// For messages: `scale 2`, `pressure pass, scale 3`.
    pub what: String,
    pub scene: Scene,
    pub dir: PathBuf,
    /// Whether the spatial term of the error budget is measured (companion runs).
    pub spatial_error: bool,
}

/// The folder of the point at `(p, v)` under `base` (named by the values, so that points
/// inserted into a grid keep their folders).
pub fn point_dir(base: &Path, p: f64, v: f64) -> PathBuf {
    base.join(format!("p{p:.9e}_v{v:.9e}"))
}

/// The job of `scene` at `(p, v)` in `base`.
pub fn job(what: &str, scene: &Scene, p: f64, v: f64, base: &Path, spatial: bool) -> PointJob {
    let mut s = scene.clone();
    s.loading.pressure = p;
    s.loading.velocity = v;
    PointJob {
        what: what.to_string(),
        scene: s,
        dir: point_dir(base, p, v),
        spatial_error: spatial,
    }
}

/// The file of a point folder that says why its spatial term is missing (a companion run
/// failed); the point is kept without it.
pub const NO_SPATIAL_FILE: &str = "no_spatial_error.txt";

/// Whether the folder of `job` holds a finished run of its scene (with the spatial term when
/// it is asked for).
fn finished(job: &PointJob) -> bool {
    let Ok(Some(stored)) = super::super::sweep::read_scene(&job.dir) else {
        return false;
    };
    if stored != job.scene {
        return false;
    }
    match read_point(&job.dir.join("result.json")) {
        Ok(s) => {
            !job.spatial_error || s.budget[0].is_some() || job.dir.join(NO_SPATIAL_FILE).exists()
        }
        Err(_) => false,
    }
}

/// Runs the point of `job` (every rank takes part), or reuses its folder's run; returns its
/// state and whether it was run. Every rank reads the stored files, so that all take the same
/// decision.
pub fn evaluate_point(petsc: &Petsc, job: &PointJob) -> Result<(PointState, bool), String> {
    evaluate_point_tagged(petsc, job, "")
}

/// [`evaluate_point`] with its progress lines prefixed by `tag` (the group of ranks).
fn evaluate_point_tagged(
    petsc: &Petsc,
    job: &PointJob,
    tag: &str,
) -> Result<(PointState, bool), String> {
    let say = |line: &str| {
        if petsc.rank() == 0 {
            println!("{tag}{line}");
        }
    };
    let (p, v) = (job.scene.loading.pressure, job.scene.loading.velocity);
    let at = format!("{}: p = {p:.6e}, v = {v:.6e}", job.what);
    let result = job.dir.join("result.json");
    if finished(job) {
        let s = read_point(&result)?;
        say(&format!(
            "{at}: done (mu = {:.6}, {} Newton iterations), kept from {}",
            s.mu,
            s.newton_iterations,
            job.dir.display()
        ));
        return Ok((s, false));
    }
    petsc.barrier();
    say(&at);
    job.scene
        .validate()
        .map_err(|(field, msg)| format!("{at}: {field}: {msg}"))?;
    let spec = RveSpec::from_scene(&job.scene).map_err(|e| format!("{at}: {e}"))?;
    let summary = crate::friction::simulate(petsc, &spec, &mut |line| say(line))
        .map_err(|e| format!("{at}: {e}"))?;
    if summary.status == crate::friction::RunStatus::Interrupted {
        // Nothing is written: the folder is not a finished point, and runs again.
        return Err(format!("{at}: {STOPPED}"));
    }
    if petsc.rank() == 0 {
        std::fs::create_dir_all(&job.dir)
            .map_err(|e| format!("creating {}: {e}", job.dir.display()))?;
        let _ = std::fs::remove_file(job.dir.join(NO_SPATIAL_FILE));
        crate::report::results::write_all(&spec, &summary, &job.dir)
            .map_err(|e| format!("writing {}: {e}", job.dir.display()))?;
    }
    petsc.barrier();
    if job.spatial_error {
        if let Err(e) = crate::campaign::companions::run_companions(petsc, &job.scene, &job.dir) {
            if e.starts_with(crate::campaign::companions::STOPPED_BY_SIGNAL) {
                return Err(format!("{at}: {e}: {STOPPED}"));
            }
            // The point stands; its spatial term is left out of the bar (and listed).
            say(&format!("  warning: no spatial error for this point: {e}"));
            if petsc.rank() == 0 {
                crate::output::write_atomic(&job.dir.join(NO_SPATIAL_FILE), e.as_bytes())
                    .map_err(|e| format!("writing into {}: {e}", job.dir.display()))?;
            }
        }
    }
    // The scene last: a folder with its scene holds a finished point.
    if petsc.rank() == 0 {
        let text = toml::to_string(&job.scene).map_err(|e| e.to_string())?;
        crate::output::write_atomic(
            &job.dir.join(crate::campaign::sweep::SCENE_FILE),
            text.as_bytes(),
        )
        .map_err(|e| format!("writing the scene into {}: {e}", job.dir.display()))?;
    }
    petsc.barrier();
    let s = read_point(&result)?;
    say(&format!(
        "  mu = {:.6}, contact {:.3}, {} Newton iterations, {:.1} s{}",
        s.mu,
        s.contact_fraction,
        s.newton_iterations,
        s.wall_s,
        s.budget[0]
            .map(|r| format!(", spatial error {:+.3} %", 100.0 * r))
            .unwrap_or_default()
    ));
    Ok((s, true))
}

/// Evaluates the jobs in order; returns their states and how many were run.
pub fn evaluate_all(petsc: &Petsc, jobs: &[PointJob]) -> Result<(Vec<PointState>, usize), String> {
    let mut states = Vec::with_capacity(jobs.len());
    let mut runs = 0;
    for job in jobs {
        if crate::friction::interrupt::requested_on_any_rank() {
            return Err(format!("{}: {STOPPED}", job.what));
        }
        let (s, ran) = evaluate_point(petsc, job)?;
        runs += ran as usize;
        states.push(s);
    }
    Ok((states, runs))
}

/// A point's state as it crosses the work queue: every `f64` by its bits, so that the state a
/// group read from its `result.json` reaches every rank exactly (NaN included).
#[derive(serde::Serialize, serde::Deserialize)]
struct StateBits {
    /// pressure, velocity, mu, mu_interface, contact_pressure_mean, contact_fraction, wall_s.
    values: [u64; 7],
    quantiles: Vec<u64>,
    budget: [Option<u64>; 4],
    newton_iterations: usize,
    /// Whether the point was run (not kept from its folder).
    ran: bool,
}

impl StateBits {
    fn of(s: &PointState, ran: bool) -> StateBits {
        StateBits {
            values: [
                s.pressure,
                s.velocity,
                s.mu,
                s.mu_interface,
                s.contact_pressure_mean,
                s.contact_fraction,
                s.wall_s,
            ]
            .map(f64::to_bits),
            quantiles: s
                .contact_pressure_quantiles
                .iter()
                .map(|x| x.to_bits())
                .collect(),
            budget: s.budget.map(|b| b.map(f64::to_bits)),
            newton_iterations: s.newton_iterations,
            ran,
        }
    }

    fn state(&self) -> PointState {
        let [pressure, velocity, mu, mu_interface, contact_pressure_mean, contact_fraction, wall_s] =
            self.values.map(f64::from_bits);
        PointState {
            pressure,
            velocity,
            mu,
            mu_interface,
            contact_pressure_mean,
            contact_pressure_quantiles: self.quantiles.iter().map(|&b| f64::from_bits(b)).collect(),
            contact_fraction,
            budget: self.budget.map(|b| b.map(f64::from_bits)),
            newton_iterations: self.newton_iterations,
            wall_s,
        }
    }
}

/// Evaluates the jobs over the groups of ranks `groups` (PETSc on this rank's group): the
/// points whose folders hold a finished run are read on every rank, the others go to the
/// groups' work queue, most expensive first by `costs` (one per job). Each group runs its
/// points as [`evaluate_point`] does and writes their folders; every rank returns the same
/// states, in the order of `jobs`, and how many were run. A signal on any rank stops the queue:
/// the points in progress are finished and no group takes another (as [`evaluate_all`] stops
/// before its next point); with points left undone, the pass fails naming the signal.
/// Collective on the world.
pub fn evaluate_on_groups(
    petsc: &Petsc,
    groups: &crate::campaign::groups::Groups,
    jobs: &[PointJob],
    costs: &[f64],
) -> Result<(Vec<PointState>, usize), String> {
    use crate::campaign::groups::{run_queue, Claim};
    let root = groups.world_rank() == 0;
    let mut states: Vec<Option<PointState>> = vec![None; jobs.len()];
    let mut to_run = Vec::new();
    for (i, job) in jobs.iter().enumerate() {
        if finished(job) {
            let s = read_point(&job.dir.join("result.json"))?;
            if root {
                let (p, v) = (job.scene.loading.pressure, job.scene.loading.velocity);
                println!(
                    "{}: p = {p:.6e}, v = {v:.6e}: done (mu = {:.6}, {} Newton iterations), kept from {}",
                    job.what,
                    s.mu,
                    s.newton_iterations,
                    job.dir.display()
                );
            }
            states[i] = Some(s);
        } else {
            to_run.push(i);
        }
    }
    if to_run.is_empty() {
        return Ok((states.into_iter().flatten().collect(), 0));
    }
    if root {
        println!(
            "{}: {} points to run on {} groups of {} rank(s), most expensive first",
            jobs[to_run[0]].what,
            to_run.len(),
            groups.count,
            groups.ranks_per_group
        );
    }
    let tag = format!("[group {}] ", groups.index);
    let queue_costs: Vec<f64> = to_run.iter().map(|&i| costs[i]).collect();
    let mut work = |item: usize| -> Result<Claim<StateBits>, String> {
        let (s, ran) = evaluate_point_tagged(petsc, &jobs[to_run[item]], &tag)?;
        Ok(Claim::Done(StateBits::of(&s, ran)))
    };
    let outcome = run_queue(
        groups,
        &queue_costs,
        &mut work,
        &mut crate::friction::interrupt::requested_on_any_rank,
        &mut |_, _| {},
    )?;
    let mut runs = 0;
    for (item, r) in outcome.results.iter().enumerate() {
        if let Some(bits) = r {
            runs += bits.ran as usize;
            states[to_run[item]] = Some(bits.state());
        }
    }
    // Stopped before every point was done (a signal during the last points lets the pass end;
    // the signal stays recorded, and the next pass stops at its first claim, as the serial
    // recursion stops before its next point).
    if let Some(i) = states.iter().position(Option::is_none) {
        let what = &jobs[i].what;
        return Err(format!("{what}: {STOPPED}"));
    }
    Ok((states.into_iter().flatten().collect(), runs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_the_listed_levels() {
        let q: Vec<f64> = PRESSURE_QUANTILE_LEVELS.iter().map(|l| 10.0 * l).collect();
        assert!((quantile_at(&q, 0.05) - 0.5).abs() < 1e-12);
        assert!((quantile_at(&q, 0.3) - 3.0).abs() < 1e-12);
        assert!((quantile_at(&q, 1.0) - 10.0).abs() < 1e-12);
    }

    #[test]
    fn a_state_crosses_the_queue_bit_for_bit() {
        let s = PointState {
            pressure: 0.1 + 0.2,
            velocity: 1e-300,
            mu: 0.063711859250823,
            mu_interface: -0.0,
            contact_pressure_mean: 1.0 / 3.0,
            contact_pressure_quantiles: PRESSURE_QUANTILE_LEVELS.iter().map(|l| l / 7.0).collect(),
            contact_fraction: f64::NAN,
            budget: [Some(1e-3 / 3.0), None, Some(0.0), None],
            newton_iterations: 17,
            wall_s: 2.5,
        };
        let text = serde_json::to_string(&StateBits::of(&s, true)).unwrap();
        let back: StateBits = serde_json::from_str(&text).unwrap();
        assert!(back.ran);
        let t = back.state();
        let bits = |s: &PointState| {
            let mut b: Vec<u64> = [
                s.pressure,
                s.velocity,
                s.mu,
                s.mu_interface,
                s.contact_pressure_mean,
                s.contact_fraction,
                s.wall_s,
            ]
            .iter()
            .chain(&s.contact_pressure_quantiles)
            .map(|x| x.to_bits())
            .collect();
            b.extend(s.budget.iter().map(|x| x.map_or(1, f64::to_bits)));
            b.push(s.newton_iterations as u64);
            b
        };
        assert_eq!(bits(&t), bits(&s));
    }

    #[test]
    fn point_folders_are_named_by_their_values() {
        let a = point_dir(Path::new("x"), 0.1, 1.0);
        let b = point_dir(Path::new("x"), 0.1 * (1.0 + 1e-12), 1.0);
        assert_eq!(a, b);
        assert_ne!(a, point_dir(Path::new("x"), 0.2, 1.0));
    }
}
