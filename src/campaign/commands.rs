//! The commands of `rubberfric` besides `run` (`super::run`): each takes its arguments as
//! plain values and returns the process's exit code or the message of its error.

use std::path::{Path, PathBuf};

use crate::output::write_atomic;
use crate::rve::{resolved_scene_json, RveSpec};
use crate::scene::Scene;

use super::session;

/// Validates one scene file (`-`: standard input) and prints its groups, size and warnings.
fn validate_one(path: &Path) -> Result<(), String> {
    // Read once: standard input cannot be read twice.
    let file = crate::scene::SceneFile::read(path).map_err(|e| e.to_string())?;
    let shown = file.name.clone();
    if file.has_section("multiscale") {
        let ms = crate::campaign::multiscale::MultiscaleScene::from_str(
            &file.text,
            &file.name,
            &file.folder,
        )
        .map_err(|e| e.to_string())?;
        println!(
            "{shown}: valid multiscale scene ({} scales, wavelengths {:e} … {:e}, {} velocities)",
            ms.scales.len(),
            ms.scales[0].wavelength,
            ms.scales[ms.scales.len() - 1].wavelength,
            ms.section.velocities.len()
        );
        let spec = RveSpec::from_scene(&ms.template).map_err(|e| format!("{shown}: {e}"))?;
        for w in &spec.warnings {
            println!("  warning (template): {w}");
        }
        return Ok(());
    }
    let mut scene = Scene::from_str(&file.text, &file.name).map_err(|e| e.to_string())?;
    scene.resolve_paths(&file.folder);
    let spec = RveSpec::from_scene(&scene).map_err(|e| format!("{shown}: {e}"))?;
    let groups: Vec<String> = scene
        .dimensionless_groups()
        .iter()
        .map(|(k, v)| format!("{k} = {v:.6}"))
        .collect();
    println!("{shown}: valid ({})", groups.join(", "));
    let size = scene.size_estimate();
    let (needed, parts) = session::memory_needed(&scene);
    println!(
        "  size: about {} DOFs, {} Jacobian non-zeros, {:.0} MB by the default solvers ({parts})",
        size.dofs,
        size.nonzeros,
        needed as f64 / 1e6
    );
    for w in &spec.warnings {
        println!("  warning: {w}");
    }
    Ok(())
}

/// `rubberfric validate SCENE...`: every scene parsed and checked; an error if any is bad.
pub fn validate(scenes: &[PathBuf]) -> Result<u8, String> {
    let mut invalid = 0;
    for path in scenes {
        if let Err(e) = validate_one(path) {
            eprintln!("rubberfric: error: {e}");
            invalid += 1;
        }
    }
    if invalid > 0 {
        return Err(format!(
            "{invalid} of the {} scene files are invalid",
            scenes.len()
        ));
    }
    Ok(0)
}

/// `rubberfric prony-fit DMA.csv`: a Prony series fitted to DMA data, written into `out`.
#[allow(clippy::too_many_arguments)]
pub fn prony_fit(
    dma: &Path,
    out: &Path,
    per_decade: usize,
    wlf: Option<String>,
    reference_temperature: Option<f64>,
    modulus: Option<String>,
    bulk_modulus: Option<f64>,
) -> Result<u8, String> {
    use crate::dma;
    let law = match wlf {
        None => None,
        Some(w) => {
            let v = crate::campaign::sweep::parse_values(&w, "wlf")?;
            let [c1, c2] = v[..] else {
                return Err(format!(
                    "--wlf: expected two constants C1,C2, found {}",
                    v.len()
                ));
            };
            Some(crate::scene::ShiftLaw::Wlf(crate::scene::Wlf { c1, c2 }))
        }
    };
    if let (Some(_), None) = (&law, reference_temperature) {
        return Err(
            "--wlf needs --reference-temperature (the temperature at which the shift is 1)".into(),
        );
    }
    let modulus = modulus.map(|m| {
        if m == "tensile" {
            dma::Modulus::Tensile
        } else {
            dma::Modulus::Shear
        }
    });
    let options = dma::FitOptions {
        per_decade,
        law,
        reference_temperature,
        bulk_modulus,
    };
    let report = dma::prony_fit(&dma, modulus, &options)?;
    crate::output::check_writable_dir(&out)?;
    dma::report::write_report(&report, &out)?;
    print!("{}", dma::report::material_toml(&report));
    println!();
    print!("{}", dma::report::decade_table(&report));
    println!("prony-fit: {}", out.join("material.toml").display());
    Ok(0)
}

/// `rubberfric theory SCENE`: the analytic hysteresis friction of the scene's roughness.
pub fn theory(
    scene: &Path,
    pressure: Option<f64>,
    velocity: Option<String>,
    ratio: Option<f64>,
    out: &Path,
) -> Result<u8, String> {
    use crate::theory::{report, scene::TheoryScene};
    let theory_scene = TheoryScene::from_file(&scene)?;
    let keys = &theory_scene.multiscale;
    let pressure = pressure
        .or(keys.pressure)
        .ok_or("theory: no pressure: give --pressure or [multiscale] pressure in the scene")?;
    let velocities = match velocity {
        Some(list) => crate::campaign::sweep::parse_values(&list, "velocity")?,
        None => keys.velocities.clone().ok_or(
            "theory: no velocities: give --velocity or [multiscale] velocities in the scene",
        )?,
    };
    let ratio = ratio
        .or(keys.wavelength_ratio)
        .unwrap_or(report::DEFAULT_RATIO);
    let results = report::compute(&theory_scene, pressure, &velocities, ratio)?;
    let written = report::write(&theory_scene, &results, &out)?;
    println!(
        "theory: {} scales, {} velocities, p0 = {pressure}",
        results.scales.len(),
        velocities.len()
    );
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    println!("results: {}", names.join(", "));
    Ok(0)
}

/// `rubberfric table SWEEP_DIR`: a finished sweep as friction tables.
pub fn table(sweep: &Path, out: Option<PathBuf>, resample: Option<usize>) -> Result<u8, String> {
    use crate::campaign::table::FrictionTable;
    let table = FrictionTable::from_sweep(&sweep)?;
    let table = match resample {
        Some(n) => table.resampled(n)?,
        None => table,
    };
    let out = out.unwrap_or_else(|| sweep.join("table"));
    let scene = crate::campaign::sweep::read_scene(&sweep)?;
    let mut comments = vec![format!(
        "rubberfric {} friction table from {}",
        env!("CARGO_PKG_VERSION"),
        sweep.join("sweep.csv").display()
    )];
    if let Some(n) = resample {
        comments.push(format!(
            "resampled on {n} × {n} points log-uniform in p and v (bilinear in p and ln v)"
        ));
    }
    if let Some(s) = &scene {
        comments.push(format!("scene: {}", s.title));
        comments.push(format!(
            "units: contact pressure in {}, slip rate in {}/{}",
            s.units.stress, s.units.length, s.units.time
        ));
    }
    let written = table.write_all(&out, &comments, scene.as_ref().map(|s| &s.units))?;
    println!(
        "table: {} pressures × {} velocities, mu from {:.6} to {:.6}",
        table.pressures.len(),
        table.velocities.len(),
        table.mean.iter().cloned().fold(f64::INFINITY, f64::min),
        table.mean.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
    );
    let unknown = table.uncertainty.iter().filter(|u| !u.is_finite()).count();
    if unknown > 0 {
        println!(
            "table: the uncertainty is unknown at {unknown} of {} points (steady solves and \
             single-period runs have no transient uncertainty): friction_table.csv leaves those \
             cells empty, the Abaqus files say \"unknown\", and {} is not written",
            table.uncertainty.len(),
            crate::campaign::table::moose_file(crate::contact::table::Quantity::Uncertainty)
        );
    }
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    println!("results: {}", names.join(", "));
    Ok(0)
}

/// `rubberfric scene --default | --resolve [SCENE]` (without SCENE: the default scene; `-`:
/// standard input).
pub fn scene(default: bool, resolve: Option<Option<PathBuf>>) -> Result<u8, String> {
    if default {
        print!("{}", crate::scene::DEFAULT_SCENE);
        return Ok(0);
    }
    let path = resolve.expect("clap requires --default or --resolve");
    let (scene, name) = if let Some(path) = path {
        (
            Scene::from_file(&path).map_err(|e| e.to_string())?,
            crate::scene::display_name(&path),
        )
    } else {
        (Scene::default_scene(), "(default scene)".to_string())
    };
    let json = resolved_scene_json(&scene, &name).map_err(|e| format!("{name}: {e}"))?;
    println!(
        "{}",
        serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?
    );
    Ok(0)
}

/// `rubberfric sweep`: a scene over a grid of pressures, velocities (and temperatures).
pub fn sweep(
    scene: Option<PathBuf>,
    set: &[String],
    velocity: Option<String>,
    pressure: Option<String>,
    temperature: Option<String>,
    out: &Path,
    (resume, allow_long, quiet): (bool, bool, bool),
    cluster: &SweepCluster,
    petsc_options: &[String],
) -> Result<u8, String> {
    use crate::campaign::sweep;
    if !cluster.merge.is_empty() {
        return super::shards::merge(&cluster.merge, out);
    }
    let shard = cluster
        .shard
        .as_deref()
        .map(sweep::Shard::parse)
        .transpose()?;
    session::record_invocation(
        &scene,
        petsc_options,
        if resume {
            "(the scene stored in the sweep folder)"
        } else {
            "(default scene)"
        },
    );
    let stored_scene = if resume {
        sweep::read_scene(out)?
    } else {
        None
    };
    let stored_grid = if resume { sweep::read_grid(out)? } else { None };
    let sets = crate::scene::Override::parse_all(set)?;
    let scene = match (&scene, stored_scene) {
        (Some(p), _) => Scene::from_file_with(p, &sets),
        (None, Some(s)) => {
            Scene::with_overrides(s, "(the scene stored in the sweep folder)", &sets)
        }
        (None, None) => Scene::with_overrides(Scene::default_scene(), "(default scene)", &sets),
    }
    .map_err(|e| e.to_string())?;
    let velocities = match (velocity, &stored_grid) {
        (Some(v), _) => sweep::parse_values(&v, "velocity")?,
        (None, Some(g)) => g.velocities.clone(),
        (None, None) => vec![scene.loading.velocity],
    };
    let pressures = match (pressure, &stored_grid) {
        (Some(p), _) => sweep::parse_values(&p, "pressure")?,
        (None, Some(g)) => g.pressures.clone(),
        (None, None) => vec![scene.loading.pressure],
    };
    let temperatures = match (temperature, &stored_grid) {
        (Some(t), _) => sweep::parse_values(&t, "temperature")?,
        (None, Some(g)) => g.temperatures.clone(),
        (None, None) => Vec::new(),
    };
    if session::wants_petsc_help(petsc_options) {
        return session::print_petsc_help(&scene, petsc_options);
    }
    session::check_memory(&scene)?;
    if !allow_long {
        session::check_work(
            &scene,
            pressures.len() * velocities.len() * temperatures.len().max(1),
        )?;
    }
    let unknowns = scene.size_estimate().dofs as usize;
    session::with_petsc_on_groups(
        petsc_options,
        Some(&scene.solver.petsc_options),
        Some(out),
        |ranks| {
            cluster
                .ranks_per_point
                .unwrap_or_else(|| super::groups::default_ranks_per_point(unknowns, ranks))
        },
        |petsc, groups| {
            let grid = sweep::SweepGrid {
                pressures: pressures.clone(),
                velocities: velocities.clone(),
                temperatures: temperatures.clone(),
            };
            let costs = match &cluster.costs_from {
                Some(dir) => Some(sweep::measured_costs(dir, &grid)?),
                None => None,
            };
            let plan = sweep::SweepPlan {
                resume,
                shard,
                costs,
                quiet,
                newton_budget: !allow_long,
            };
            let outcome = sweep::run_sweep_on(petsc, groups, &scene, &grid, out, &plan)?;
            let root = groups.world_rank() == 0;
            if outcome.runs > 0 && root {
                // A resumed sweep with nothing left to run set up no solver.
                session::warn_unused_options(petsc, petsc_options, &scene.solver.petsc_options);
            }
            if root {
                println!("sweep: {}", out.join("sweep.csv").display());
            }
            let failures = outcome.failures;
            let again = match shard {
                Some(s) => format!(
                    "`rubberfric sweep --resume --shard {}/{} --out {}`",
                    s.index,
                    s.count,
                    out.display()
                ),
                None => format!("`rubberfric sweep --resume --out {}`", out.display()),
            };
            if outcome.interrupted {
                if root {
                    eprintln!(
                        "rubberfric: sweep interrupted (the points done are in {}; {again} runs \
                         the others, and continues a point stopped with a checkpoint from it)",
                        out.join("sweep.csv").display(),
                    );
                }
                return Ok(session::EXIT_INTERRUPTED);
            }
            if !failures.is_empty() {
                return Err(format!(
                    "{} of the {} sweep points failed (listed with their reasons in {}); \
                     {again} runs them again",
                    failures.len(),
                    pressures.len() * velocities.len() * temperatures.len().max(1),
                    out.join("failures.txt").display(),
                ));
            }
            Ok(0)
        },
    )
}

/// How a sweep uses a cluster: ranks per grid point, a shard of the grid, or shards to join.
#[derive(Clone, Debug, Default)]
pub struct SweepCluster {
    /// Ranks that solve one grid point together (default: one where the RVE fits one rank).
    pub ranks_per_point: Option<usize>,
    /// `I/N`: run only this share of the grid.
    pub shard: Option<String>,
    /// Shard folders to join into `--out` (nothing runs).
    pub merge: Vec<PathBuf>,
    /// An earlier sweep folder whose measured point times order the queue.
    pub costs_from: Option<PathBuf>,
}

/// `rubberfric multiscale SCENE`: the recursion over the scales of a rough surface; under
/// `mpirun` each pass's points run side by side on groups of `ranks_per_point` ranks (default:
/// one where a scale's RVE fits one rank).
pub fn multiscale(
    scene: &Path,
    set: &[String],
    out: &Path,
    ranks_per_point: Option<usize>,
    petsc_options: &[String],
) -> Result<u8, String> {
    session::record_invocation(&Some(scene.to_path_buf()), petsc_options, "");
    let sets = crate::scene::Override::parse_all(set)?;
    let file = crate::scene::SceneFile::read_with(scene, &sets).map_err(|e| e.to_string())?;
    let ms = super::multiscale::MultiscaleScene::from_str(&file.text, &file.name, &file.folder)
        .map_err(|e| e.to_string())?;
    // The largest RVE of the scales sets the default ranks per point.
    let unknowns = ms
        .scales
        .iter()
        .map(|sc| {
            super::multiscale::scale_scene(&ms.template, sc, ms.section.pressure, 1.0)
                .size_estimate()
                .dofs as usize
        })
        .max()
        .unwrap_or(0);
    session::with_petsc_on_groups(
        petsc_options,
        Some(&ms.template.solver.petsc_options),
        Some(out),
        |ranks| {
            ranks_per_point
                .unwrap_or_else(|| super::groups::default_ranks_per_point(unknowns, ranks))
        },
        |petsc, groups| match super::multiscale::driver::run_multiscale_on(petsc, groups, &ms, out)
        {
            Ok(_) => Ok(0),
            // A signal: the points done are kept, and the exit code says it (as `sweep`'s).
            Err(e) if e.contains(super::multiscale::points::STOPPED) => {
                if groups.world_rank() == 0 {
                    eprintln!("rubberfric: {e}");
                }
                Ok(130)
            }
            Err(e) => Err(e),
        },
    )
}

/// `rubberfric bratu`: the solver self-check.
pub fn bratu(
    n: usize,
    lambda: f64,
    out: Option<PathBuf>,
    stall_after: usize,
    petsc_options: &[String],
) -> Result<u8, String> {
    if n == 0 {
        return Err("--n: expected at least 1 grid point".into());
    }
    let stall = (stall_after > 0).then_some(crate::assembly::StallRule {
        iterations: stall_after,
        ..crate::friction::steady::STEADY_STALL
    });
    session::with_petsc(petsc_options, None, None, |petsc| {
        let report =
            crate::selfcheck::solve_bratu(petsc, n, lambda, stall).map_err(|e| e.to_string())?;
        if petsc.rank() == 0 {
            let info = &report.info;
            println!(
            "bratu n = {n}, lambda = {lambda}, ranks = {}: {} after {} Newton iterations, |F| = {:.3e}",
            report.ranks,
            info.reason_name(),
            info.iterations,
            info.final_residual()
        );
            if let Some(path) = out {
                let json = serde_json::json!({
                    "n": n,
                    "lambda": lambda,
                    "ranks": report.ranks,
                    "reason": info.reason,
                    "reason_name": info.reason_name(),
                    "converged": info.converged(),
                    "iterations": info.iterations,
                    "linear_iterations": info.linear_iterations,
                    "residual_norms": info.residual_norms,
                    "solution": report.solution,
                });
                write_atomic(
                    &path,
                    serde_json::to_string_pretty(&json)
                        .expect("JSON")
                        .as_bytes(),
                )
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            }
            if !info.converged() {
                return Err(format!("Bratu did not converge: {}", info.reason_name()));
            }
        }
        Ok(0)
    })
}
