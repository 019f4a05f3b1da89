//! What every command that solves shares: MPI and PETSc initialised once, the output folder
//! checked and locked, the memory check, the provenance of the invocation, PETSc's `-help`, and
//! the warning about PETSc options no object read.

use std::path::{Path, PathBuf};

use mpi::traits::Communicator;

use crate::petsc::Petsc;
use crate::rve::RveSpec;
use crate::scene::Scene;

/// The exit code of a run stopped by a signal (128 + SIGINT, as shells report it).
pub const EXIT_INTERRUPTED: u8 = 130;

/// Runs `work` with PETSc initialised on the MPI world with the command line's `options`, the
/// scene's `defaults` (`[solver] petsc_options`, where the command line is silent) and, with
/// `out`, the output folder checked writable and locked. PETSc is finalised before MPI.
pub fn with_petsc<T>(
    options: &[String],
    defaults: Option<&str>,
    out: Option<&Path>,
    work: impl FnOnce(&Petsc) -> Result<T, String>,
) -> Result<T, String> {
    if let Some(out) = out {
        crate::output::check_writable_dir(out)?;
    }
    let universe = mpi::initialize().ok_or("MPI could not be initialised")?;
    let petsc = Petsc::init(&universe, options).map_err(|e| e.to_string())?;
    if let Some(defaults) = defaults {
        petsc
            .set_default_options(defaults)
            .map_err(|e| e.to_string())?;
    }
    let _lock = match out {
        Some(out) => lock_output(&universe, out)?,
        None => None,
    };
    work(&petsc)
}

/// [`with_petsc`] with the world split into groups of `ranks_per_point` ranks
/// ([`super::groups`]): PETSc on this rank's group, the output folder locked once for the world.
/// PETSc is finalised before the groups' communicators are freed, and those before MPI.
pub fn with_petsc_on_groups<T>(
    options: &[String],
    defaults: Option<&str>,
    out: Option<&Path>,
    ranks_per_point: impl FnOnce(usize) -> usize,
    work: impl FnOnce(&Petsc, &super::groups::Groups) -> Result<T, String>,
) -> Result<T, String> {
    if let Some(out) = out {
        crate::output::check_writable_dir(out)?;
    }
    let universe = mpi::initialize().ok_or("MPI could not be initialised")?;
    let _lock = match out {
        Some(out) => lock_output(&universe, out)?,
        None => None,
    };
    let k = ranks_per_point(universe.world().size() as usize);
    let groups = super::groups::Groups::split(k)?;
    let petsc = Petsc::init_on(&universe, groups.group(), options).map_err(|e| e.to_string())?;
    if let Some(defaults) = defaults {
        petsc
            .set_default_options(defaults)
            .map_err(|e| e.to_string())?;
    }
    let result = work(&petsc, &groups);
    drop(petsc);
    drop(groups);
    result
}

/// Whether the PETSc options ask for PETSc's help (`-help`, `-h`).
pub fn wants_petsc_help(options: &[String]) -> bool {
    options.iter().any(|o| o == "-help" || o == "-h")
}

/// PETSc's help for the solver of `scene`: PETSc prints the options of every object the run
/// would set up; nothing runs and nothing is written.
pub fn print_petsc_help(scene: &Scene, petsc_options: &[String]) -> Result<u8, String> {
    let spec = RveSpec::from_scene(scene).map_err(|e| e.to_string())?;
    with_petsc(
        petsc_options,
        Some(&scene.solver.petsc_options),
        None,
        |petsc| {
            crate::friction::solver_help(petsc, &spec)?;
            if petsc.rank() == 0 {
                println!(
                    "rubberfric: -help: PETSc's options for this scene's solver are listed above; nothing was run"
                );
            }
            Ok(0)
        },
    )
}

/// Warns about the PETSc options given on the command line or in the scene that no PETSc object
/// read during the run (a misspelt option, or one for a solver that was not used).
pub fn warn_unused_options(petsc: &Petsc, command_line: &[String], scene_options: &str) {
    if petsc.rank() != 0 {
        return;
    }
    let Ok(unused) = petsc.unused_options() else {
        return;
    };
    let given = |name: &str| {
        command_line.iter().any(|a| a == name)
            || scene_options.split_whitespace().any(|a| a == name)
    };
    for name in unused.iter().filter(|n| given(n)) {
        eprintln!(
            "rubberfric: warning: the PETSc option {name} was given but never used (misspelt, or \
             meant for a solver this run does not use)"
        );
    }
}

/// The memory a run of `scene` needs by the defaults of the solver policy, in bytes, with what
/// it is made of: the assembled system and history, and where the policy factors the matrix
/// ([`policy::factors_by_default`]) the direct solver's factors and the COO insertion maps
/// (where the sequence fits [`policy::COO_MAX_ENTRIES`]). Options that pick another solver are
/// not seen. Against the peak resident memory of one Newton iteration less the process's 65 MB
/// at start (docs/solvers.md, "Memory"): within −15 … +7 % from 8·10³ to 3·10⁴ DOFs.
pub fn memory_needed(scene: &Scene) -> (u64, String) {
    use crate::petsc::policy;
    let size = scene.size_estimate();
    let kind = policy::SystemKind {
        unknowns: size.dofs as usize,
        multipliers: scene.contact.enforcement == crate::scene::Enforcement::LagrangeMultiplier,
        mixed: scene.discretization.locking == crate::scene::Locking::Mixed,
        steady: scene.steady_tangent(),
    };
    let factored = policy::factors_by_default(kind);
    let factors = if factored { size.factor_bytes } else { 0 };
    // The scalable path stores its Jacobian by fields, filled by MatSetValues.
    let coo_entries = size.nonzeros.saturating_add(size.insertion_entries);
    let coo = if factored && coo_entries <= policy::COO_MAX_ENTRIES as u64 {
        coo_entries.saturating_mul(policy::COO_BYTES_PER_ENTRY)
    } else {
        0
    };
    let mb = |b: u64| format!("{:.0} MB", b as f64 / 1e6);
    let mut parts = vec![format!(
        "{} for the assembled system and history",
        mb(size.bytes)
    )];
    if coo > 0 {
        parts.push(format!("{} for the insertion maps", mb(coo)));
    }
    if factors > 0 {
        parts.push(format!(
            "{} for the direct solver's factors (MUMPS LU)",
            mb(factors)
        ));
    }
    (
        size.bytes.saturating_add(coo).saturating_add(factors),
        parts.join(", "),
    )
}

/// Refuses a scene whose estimated memory ([`memory_needed`]) exceeds the smallest of the
/// limits on this process: the memory available on this machine, the address-space and
/// data-segment limits (`RLIMIT_AS`, `RLIMIT_DATA`: `ulimit -v`/`-d`, `prlimit`) and the memory
/// limit of its control group (cgroup v2 `memory.max`, v1 `memory.limit_in_bytes`). The message
/// names the limit that refuses.
pub fn check_memory(scene: &Scene) -> Result<(), String> {
    let size = scene.size_estimate();
    let (needed, parts) = memory_needed(scene);
    let limits = memory_limits();
    let Some((name, limit)) = limits.iter().min_by_key(|(_, b)| *b) else {
        return Ok(());
    };
    if needed <= *limit {
        return Ok(());
    }
    let others: Vec<String> = limits
        .iter()
        .filter(|(n, _)| n != name)
        .map(|(n, b)| format!("{n}: {:.0} MB", *b as f64 / 1e6))
        .collect();
    Err(format!(
        "the scene needs about {:.0} MB ({parts}; {} DOFs from \
         discretization.elements_per_wavelength/elements_height/elements_width and geometry.periods), \
         more than the {:.0} MB available: {name} is the smallest limit on this process{}; coarsen the mesh, \
         raise the limit, or pass --allow-large to run anyway",
        needed as f64 / 1e6,
        size.dofs,
        *limit as f64 / 1e6,
        if others.is_empty() {
            String::new()
        } else {
            format!(" (the others: {})", others.join(", "))
        }
    ))
}

/// The bound of [`check_work`]: predicted hours of solving on one core.
pub const WORK_BOUND_HOURS: f64 = 8.0;

/// Newton iterations per load step assumed by [`check_work`] (the default scene takes 4.7).
const NEWTON_PER_STEP: f64 = 5.0;

/// Seconds per Jacobian nonzero and Newton iteration assumed by [`check_work`] (assembly and
/// factorization; the default scene takes about 17 ms per iteration), and the least time of an
/// iteration.
const SECONDS_PER_NONZERO: f64 = 1e-6;
const LEAST_ITERATION_S: f64 = 0.01;

/// Refuses a scene (run `points` times, e.g. over a sweep's grid) whose predicted work exceeds
/// [`WORK_BOUND_HOURS`]: load steps (`pressure_steps` + `sliding_periods × steps_per_period`;
/// steady: `pressure_steps` + `steady_shifts` surface positions) × [`NEWTON_PER_STEP`] Newton
/// iterations × the cost of an iteration from the size estimate. `--allow-long` skips it.
pub fn check_work(scene: &Scene, points: usize) -> Result<(), String> {
    let (seconds, steps, what, per_iteration) = predicted_work(scene, points);
    let size = scene.size_estimate();
    if seconds <= WORK_BOUND_HOURS * 3600.0 {
        return Ok(());
    }
    Err(format!(
        "the run is predicted to take about {:.0} hours of solving{}: {steps:.0} load steps \
         ({what}) × {NEWTON_PER_STEP} Newton iterations × {:.3} s per iteration ({} Jacobian \
         nonzeros at {SECONDS_PER_NONZERO:e} s each, at least {LEAST_ITERATION_S} s); runs \
         predicted beyond {WORK_BOUND_HOURS} hours are refused: reduce the steps, coarsen the \
         mesh, or pass --allow-long to run anyway",
        seconds / 3600.0,
        if points > 1 {
            format!(" over {points} sweep points")
        } else {
            String::new()
        },
        per_iteration,
        size.nonzeros
    ))
}

/// The predicted solving time in seconds of a scene run `points` times (the estimate of
/// [`check_work`]), with the load steps, what they count and the seconds per Newton iteration.
pub fn predicted_work(scene: &Scene, points: usize) -> (f64, f64, &'static str, f64) {
    let l = &scene.loading;
    let (steps, what) = if l.method == crate::scene::LoadMethod::Steady {
        (
            l.pressure_steps as f64 + l.steady_shifts.max(1) as f64,
            "loading.pressure_steps + loading.steady_shifts",
        )
    } else {
        (
            l.pressure_steps as f64 + l.sliding_periods as f64 * l.steps_per_period as f64,
            "loading.pressure_steps + loading.sliding_periods × loading.steps_per_period",
        )
    };
    let size = scene.size_estimate();
    let per_iteration = (size.nonzeros as f64 * SECONDS_PER_NONZERO).max(LEAST_ITERATION_S);
    let seconds = points as f64 * steps * NEWTON_PER_STEP * per_iteration;
    (seconds, steps, what, per_iteration)
}

/// How many times the Newton iterations of [`check_work`]'s model a stepped run may take before
/// it is stopped ([`newton_budget`]): 100 per load step on average. Of the stability suite's
/// cases only F-bar at K/G∞ = 10⁵ takes more (202 per step, 40 times; the mixed formulation
/// takes 4 there), the next is at 5 times; a run whose every step converges only through
/// cutbacks takes hundreds of times (1 000 per step at K/G∞ = 2³² on displacement elements).
pub const NEWTON_BUDGET_FACTOR: f64 = 20.0;

/// The Newton budget of one stepped run of `scene`: [`NEWTON_BUDGET_FACTOR`] × the load steps ×
/// [`NEWTON_PER_STEP`], plus the iterations of one step cut back `loading.max_cutbacks` times
/// (so that a step that fails within the cutbacks the scene allows fails by them, with their
/// message), with how it was set and what to change. `--allow-long` runs without it.
pub fn newton_budget(scene: &Scene) -> (usize, String, String) {
    let (_, steps, what, _) = predicted_work(scene, 1);
    let cutbacks = scene.loading.max_cutbacks as usize;
    let per_solve = scene.solver.max_newton as usize;
    let iterations = (NEWTON_BUDGET_FACTOR * steps * NEWTON_PER_STEP).ceil() as usize
        + (cutbacks + 1) * per_solve;
    let basis = format!(
        "{NEWTON_BUDGET_FACTOR} × the work check's {NEWTON_PER_STEP} per load step over {steps:.0} \
         steps ({what}), plus {} for one step cut back loading.max_cutbacks = {cutbacks} times \
         at solver.max_newton = {per_solve}",
        (cutbacks + 1) * per_solve
    );
    let mut advice = Vec::new();
    if crate::scene::locking_advice(scene).is_some() {
        advice.push(format!(
            "discretization.locking = \"mixed\" for K/G∞ = {:.3e} (the scene's warning says why)",
            scene.material.bulk_modulus() / scene.material.shear_modulus()
        ));
    }
    advice.push(
        "more steps (loading.pressure_steps / loading.steps_per_period), or pass --allow-long \
         to run without the budget"
            .to_string(),
    );
    (iterations, basis, advice.join("; "))
}

/// The predicted seconds of solving of one run of `scene` on one core, by the model of
/// [`check_work`] (load steps × Newton iterations × the cost of an iteration).
pub fn predicted_seconds(scene: &Scene) -> f64 {
    predicted_work(scene, 1).0
}

/// The limits on this process's memory that are set, each with its name, in bytes.
fn memory_limits() -> Vec<(String, u64)> {
    let mut limits = Vec::new();
    if let Some(avail) = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines()
            .find(|l| l.starts_with("MemAvailable:"))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
            .map(|kib| kib * 1024)
    }) {
        limits.push((
            "the memory available on this machine (MemAvailable in /proc/meminfo)".to_string(),
            avail,
        ));
    }
    for (resource, name) in [
        (
            libc::RLIMIT_AS,
            "the address-space limit RLIMIT_AS (ulimit -v, prlimit --as)",
        ),
        (
            libc::RLIMIT_DATA,
            "the data-segment limit RLIMIT_DATA (ulimit -d, prlimit --data)",
        ),
    ] {
        let mut r = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: getrlimit writes into the struct it is given.
        if unsafe { libc::getrlimit(resource, &mut r) } == 0 && r.rlim_cur != libc::RLIM_INFINITY {
            limits.push((name.to_string(), r.rlim_cur));
        }
    }
    limits.extend(cgroup_limit());
    limits
}

/// The memory limit of this process's control group: cgroup v2 `memory.max`, or v1
/// `memory.limit_in_bytes` (none when unlimited or unreadable).
fn cgroup_limit() -> Option<(String, u64)> {
    let own = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    cgroup_limit_in(Path::new("/sys/fs/cgroup"), &own)
}

/// [`cgroup_limit`] for the membership `own` (the text of `/proc/self/cgroup`) under the cgroup
/// file system mounted at `root`.
fn cgroup_limit_in(root: &Path, own: &str) -> Option<(String, u64)> {
    let read = |file: PathBuf| -> Option<(String, u64)> {
        let text = std::fs::read_to_string(&file).ok()?;
        let bytes = text.trim().parse::<u64>().ok()?;
        // cgroup v1 writes "no limit" as the largest page-aligned i64.
        (bytes < 1 << 62).then(|| (format!("the cgroup memory limit {}", file.display()), bytes))
    };
    for line in own.lines() {
        let mut parts = line.splitn(3, ':');
        let (_, controllers, path) = (parts.next()?, parts.next()?, parts.next()?);
        let path = path.trim_start_matches('/');
        if controllers.is_empty() {
            if let Some(l) = read(root.join(path).join("memory.max")) {
                return Some(l);
            }
        } else if controllers.split(',').any(|c| c == "memory") {
            let base = root.join("memory");
            if let Some(l) = read(base.join(path).join("memory.limit_in_bytes"))
                .or_else(|| read(base.join("memory.limit_in_bytes")))
            {
                return Some(l);
            }
        }
    }
    None
}

/// Locks the output folder on the first rank; every rank fails when that fails.
fn lock_output(
    universe: &mpi::environment::Universe,
    out: &Path,
) -> Result<Option<crate::output::OutputLock>, String> {
    use mpi::collective::SystemOperation;
    use mpi::traits::CommunicatorCollectives;
    let world = universe.world();
    let lock = if world.rank() == 0 {
        crate::output::OutputLock::acquire(out).map(Some)
    } else {
        Ok(None)
    };
    let mut failed = 0i32;
    world.all_reduce_into(&(lock.is_err() as i32), &mut failed, SystemOperation::max());
    match lock {
        Err(e) => Err(e),
        Ok(_) if failed != 0 => Err(format!(
            "--out {}: the output folder could not be locked",
            out.display()
        )),
        Ok(l) => Ok(l),
    }
}

/// Records how this process was started, for the provenance in `result.json`.
pub fn record_invocation(scene: &Option<PathBuf>, petsc_options: &[String], stored: &str) {
    crate::report::results::set_invocation(crate::report::results::Invocation {
        command_line: std::env::args().collect(),
        petsc_options: petsc_options.to_vec(),
        scene_file: scene
            .as_ref()
            .map_or_else(|| stored.to_string(), |p| crate::scene::display_name(p)),
        ..Default::default()
    });
}

#[cfg(test)]
mod tests {
    use super::cgroup_limit_in;

    #[test]
    fn the_cgroup_memory_limit_is_read_from_v2_and_v1_and_max_is_no_limit() {
        let root = std::env::temp_dir().join(format!("rubberfric-cgroup-{}", std::process::id()));
        let v2 = root.join("user.slice/job");
        std::fs::create_dir_all(&v2).unwrap();
        std::fs::write(v2.join("memory.max"), "8000000000\n").unwrap();
        let (name, bytes) = cgroup_limit_in(&root, "0::/user.slice/job\n").unwrap();
        assert_eq!(bytes, 8_000_000_000);
        assert!(name.contains("memory.max"), "{name}");
        std::fs::write(v2.join("memory.max"), "max\n").unwrap();
        assert_eq!(cgroup_limit_in(&root, "0::/user.slice/job\n"), None);
        let v1 = root.join("memory/batch");
        std::fs::create_dir_all(&v1).unwrap();
        std::fs::write(v1.join("memory.limit_in_bytes"), "4294967296\n").unwrap();
        let own = "12:cpu,cpuacct:/batch\n11:memory:/batch\n";
        let (name, bytes) = cgroup_limit_in(&root, own).unwrap();
        assert_eq!(bytes, 4_294_967_296);
        assert!(name.contains("memory.limit_in_bytes"), "{name}");
        // v1's "no limit" is the largest page-aligned i64.
        std::fs::write(v1.join("memory.limit_in_bytes"), "9223372036854771712\n").unwrap();
        assert_eq!(cgroup_limit_in(&root, own), None);
        std::fs::remove_dir_all(&root).unwrap();
    }
}
