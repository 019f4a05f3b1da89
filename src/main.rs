//! `rubberfric` command line.
//!
//! ```text
//! rubberfric run [SCENE] [--out DIR] [--checkpoint-every N] [--resume DIR] [--target-error E] [--error-estimate] [PETSc options...]
//! rubberfric sweep [SCENE] [--velocity LIST] [--pressure LIST] [--temperature LIST] [--out DIR] [PETSc options...]
//! rubberfric prony-fit DMA.csv [--out DIR] [--per-decade N] [--wlf C1,C2 --reference-temperature T] [--modulus shear|tensile] [--bulk-modulus K]
//! rubberfric validate SCENE...
//! rubberfric theory SCENE [--pressure P] [--velocity LIST] [--ratio R] [--out DIR]
//! rubberfric scene --default | --resolve SCENE
//! rubberfric bratu [--n N] [--lambda L] [--out FILE] [PETSc options...]
//! rubberfric --version
//! ```
//!
//! Everything from the first single-dash option on (`-snes_monitor -ksp_type gmres ...`) is handed
//! to PETSc untouched; rubberfric's own options are long (`--out`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use mpi::traits::Communicator;

use rubberfric::output::write_atomic;
use rubberfric::petsc::Petsc;
use rubberfric::rve::{resolved_scene_json, RveSpec};
use rubberfric::scene::Scene;

/// The version line, with the BLAS that PETSc and its direct solvers run on.
fn version() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let blas = rubberfric::petsc::blas::loaded()
            .map_or_else(|| "not found".to_string(), |b| b.to_string());
        format!(
            "{}
BLAS: {blas}",
            env!("CARGO_PKG_VERSION")
        )
    })
}

#[derive(Parser, Debug)]
#[command(
    name = "rubberfric",
    version = version(),
    about = "Homogenized hysteretic rubber friction on rigid rough surfaces (NURBS IGA + mortar contact + PETSc)",
    after_help = "PETSc options go after `--` (rubberfric run scene.toml --out D -- -snes_monitor -ksp_type gmres), \
                  or from the first single-dash option on (rubberfric's own long options, such as --out, still count \
                  there); the scene's [solver] petsc_options apply where the command line is silent; options that \
                  no PETSc object reads are reported at the end. `rubberfric run SCENE -help` (or `sweep ... -help`) \
                  prints PETSc's options for the scene's solver and exits without running."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Runs a scene (the embedded default scene when none is given).
    Run {
        /// Scene file (TOML).
        scene: Option<PathBuf>,
        /// Output directory (default: `out`, or the folder given to --resume).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run even when the estimated memory exceeds what the machine has available.
        #[arg(long)]
        allow_large: bool,
        /// Write a checkpoint into OUT/checkpoint every N steps (default: every sliding period;
        /// 0: none).
        #[arg(long, value_name = "N")]
        checkpoint_every: Option<usize>,
        /// Continue the run whose checkpoint is in the output folder DIR (without SCENE: with the
        /// scene stored in the checkpoint).
        #[arg(long, value_name = "DIR")]
        resume: Option<PathBuf>,
        /// Choose loading.steps_per_period so that the predicted time-integration bias of μ is
        /// below E (a fraction, 0.005, or a percentage, 0.5%).
        #[arg(long, value_name = "E")]
        target_error: Option<String>,
        /// Estimate the spatial error of μ from companion runs on meshes halved once and twice
        /// (error_budget.spatial in result.json).
        #[arg(long)]
        error_estimate: bool,
        /// With --target-error: also choose discretization.elements_per_wavelength (and the
        /// height's elements) from pilot runs on the scene's mesh and coarser ones (40 % of E for
        /// the spatial error), then the steps per period for that mesh.
        #[arg(long)]
        refine_mesh: bool,
    },
    /// Runs a scene over a grid of pressures and velocities (lists `a,b,c` or log ranges `start:end:count`).
    Sweep {
        /// Scene file (TOML); the embedded default scene when omitted.
        scene: Option<PathBuf>,
        /// Sliding velocities (default: the scene's).
        #[arg(long)]
        velocity: Option<String>,
        /// Nominal pressures (default: the scene's).
        #[arg(long)]
        pressure: Option<String>,
        /// Rubber temperatures, a third grid axis (`[material] temperature`; the scene needs
        /// reference_temperature and a shift law). Default: none (the scene's temperature).
        #[arg(long, allow_negative_numbers = true)]
        temperature: Option<String>,
        /// Output directory.
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        /// Continue the sweep in --out: the points already in its sweep.csv are not run again
        /// (without SCENE, --pressure or --velocity: the folder's stored scene and grid).
        #[arg(long)]
        resume: bool,
    },
    /// Turns a sweep's results (SWEEP/sweep.csv) into a friction table μ(p, v): a CSV grid, MOOSE
    /// PiecewiseBilinear data files and Abaqus *FRICTION tables (period mean, steady estimate,
    /// uncertainty).
    Table {
        /// The sweep's output folder.
        sweep: PathBuf,
        /// Where the tables go (default: SWEEP/table).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Multiscale recursion over the scales of a rough surface: each scale's μ(p, v) table,
    /// from the finest up, is the interface law of the next coarser one; the coarsest at the
    /// macroscopic pressure gives μ(v). Finished points in OUT are reused.
    Multiscale {
        /// Multiscale scene file (TOML): a plain scene as template plus [multiscale].
        scene: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "out/multiscale")]
        out: PathBuf,
    },
    /// Fits a Prony series to DMA data (CSV with a header naming frequency in Hz, G' and G'' or
    /// E' and E'', and optionally temperature): writes the scene's [material] section, plots of
    /// data against fit and the error per decade (docs/prony-fit.md).
    PronyFit {
        /// The DMA file (CSV).
        dma: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "out/prony-fit")]
        out: PathBuf,
        /// Relaxation times per decade of the fit's grid.
        #[arg(long, default_value_t = 2)]
        per_decade: usize,
        /// WLF constants C1,C2 (with --reference-temperature); fitted from the overlaps of the
        /// sweeps when omitted and the data have several temperatures.
        #[arg(long, value_name = "C1,C2")]
        wlf: Option<String>,
        /// The temperature of the fitted branches (default: the median temperature of the data).
        #[arg(long, value_name = "T", allow_negative_numbers = true)]
        reference_temperature: Option<f64>,
        /// Whether the moduli are shear (G) or tensile (E = 3G) moduli (default: from the header).
        #[arg(long, value_parser = ["shear", "tensile"])]
        modulus: Option<String>,
        /// Bulk modulus K to write into [material] (default 1000·G∞).
        #[arg(long, value_name = "K")]
        bulk_modulus: Option<f64>,
    },
    /// Parses and validates scene files; prints their dimensionless groups and warnings.
    Validate {
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
    },
    /// Prints the embedded default scene (TOML), or a scene resolved (JSON: every default filled
    /// in, the derived values such as the penalty stiffness, and the warnings).
    Scene {
        /// Print the embedded default scene.
        #[arg(long, conflicts_with = "resolve", required_unless_present = "resolve")]
        default: bool,
        /// Print this scene resolved, as JSON (`-` for the embedded default scene).
        #[arg(long, value_name = "SCENE")]
        resolve: Option<PathBuf>,
    },
    /// Analytic hysteresis friction μ(v) of the scene's [roughness] and [material]: Persson (2D
    /// isotropic and 1D line scan, with contact area and in full contact) and Klüppel–Heinrich,
    /// as CSV, SVG and JSON.
    Theory {
        /// Scene file (TOML) with a [roughness] section.
        scene: PathBuf,
        /// Nominal pressure (default: [multiscale] pressure).
        #[arg(long)]
        pressure: Option<f64>,
        /// Sliding velocities, `a,b,c` or `start:end:count` (default: [multiscale] velocities).
        #[arg(long)]
        velocity: Option<String>,
        /// Wavelength ratio between neighbouring scales (default: [multiscale] wavelength_ratio,
        /// else √10).
        #[arg(long)]
        ratio: Option<f64>,
        /// Output directory.
        #[arg(long, default_value = "out/theory")]
        out: PathBuf,
    },
    /// Solver self-check: the 2D Bratu problem through PETSc SNES with Rust callbacks.
    Bratu {
        /// Interior grid points per direction.
        #[arg(long, default_value_t = 32)]
        n: usize,
        /// Bratu parameter λ (a solution exists for λ < 6.808).
        #[arg(long, default_value_t = 6.0)]
        lambda: f64,
        /// Write the report (residual history, solution) as JSON here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Long options of rubberfric that take no value.
const FLAGS: [&str; 6] = [
    "--allow-large",
    "--default",
    "--error-estimate",
    "--help",
    "--refine-mesh",
    "--version",
];

/// Splits the arguments into rubberfric's and PETSc's. Everything after `--` goes to PETSc;
/// without `--`, PETSc's options start at the first single-dash option (`-snes_monitor`), and a
/// long option of rubberfric among them (`--out DIR`, with its value unless it is a flag or
/// written `--out=DIR`) still goes to rubberfric.
fn split_petsc_options(args: Vec<String>) -> (Vec<String>, Vec<String>) {
    if let Some(i) = args.iter().position(|a| a == "--") {
        let mut ours = args;
        let petsc = ours.split_off(i + 1);
        ours.pop();
        return (ours, petsc);
    }
    let is_petsc = |a: &str| {
        a.len() > 2
            && a.starts_with('-')
            && !a.starts_with("--")
            && a.as_bytes()[1].is_ascii_alphabetic()
    };
    let Some(i) = args.iter().skip(1).position(|a| is_petsc(a)) else {
        return (args, Vec::new());
    };
    let mut ours = args;
    let rest = ours.split_off(i + 1);
    let mut petsc = Vec::new();
    let mut it = rest.into_iter().peekable();
    while let Some(a) = it.next() {
        if a.starts_with("--") && a.len() > 2 {
            let takes_value = !a.contains('=') && !FLAGS.contains(&a.as_str());
            ours.push(a);
            if takes_value {
                if let Some(v) = it.next_if(|v| !is_petsc(v)) {
                    ours.push(v);
                }
            }
        } else {
            petsc.push(a);
        }
    }
    (ours, petsc)
}

/// Whether the PETSc options ask for PETSc's help (`-help`, `-h`).
fn wants_petsc_help(options: &[String]) -> bool {
    options.iter().any(|o| o == "-help" || o == "-h")
}

/// PETSc's help for the solver of `scene`: PETSc prints the options of every object the run
/// would set up; nothing runs and nothing is written.
fn print_petsc_help(scene: &Scene, petsc_options: &[String]) -> Result<u8, String> {
    let universe = mpi::initialize().ok_or("MPI could not be initialised")?;
    let petsc = Petsc::init(&universe, petsc_options).map_err(|e| e.to_string())?;
    petsc
        .set_default_options(&scene.solver.petsc_options)
        .map_err(|e| e.to_string())?;
    rubberfric::friction::solver_help(&petsc, scene)?;
    if petsc.rank() == 0 {
        println!("rubberfric: -help: PETSc's options for this scene's solver are listed above; nothing was run");
    }
    Ok(0)
}

/// Warns about the PETSc options given on the command line or in the scene that no PETSc object
/// read during the run (a misspelt option, or one for a solver that was not used).
fn warn_unused_options(petsc: &Petsc, command_line: &[String], scene_options: &str) {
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

fn main() -> ExitCode {
    // A panic on one MPI rank must not leave the others waiting in a collective: abort the job.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        default_hook(info);
        if mpi::environment::is_initialized() && !mpi::environment::is_finalized() {
            mpi::topology::SimpleCommunicator::world().abort(70);
        }
    }));
    let (ours, petsc_options) = split_petsc_options(std::env::args().collect());
    let cli = Cli::parse_from(ours);
    match run(cli, petsc_options) {
        Ok(code) => ExitCode::from(code),
        Err(message) => {
            eprintln!("rubberfric: error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// Refuses a scene whose estimated memory exceeds the memory available on this machine.
fn check_memory(scene: &Scene) -> Result<(), String> {
    let size = scene.size_estimate();
    let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines()
            .find(|l| l.starts_with("MemAvailable:"))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
            .map(|kib| kib * 1024)
    });
    match available {
        Some(avail) if size.bytes > avail => Err(format!(
            "the scene needs about {:.0} MB for its assembled system alone ({} DOFs from \
             discretization.elements_per_wavelength/elements_height/elements_width and geometry.periods), \
             more than the {:.0} MB available; coarsen the mesh, or pass --allow-large to run anyway",
            size.bytes as f64 / 1e6,
            size.dofs,
            avail as f64 / 1e6
        )),
        _ => Ok(()),
    }
}

/// The exit code of a run stopped by a signal (128 + SIGINT, as shells report it).
const EXIT_INTERRUPTED: u8 = 130;

/// Locks the output folder on the first rank; every rank fails when that fails.
fn lock_output(
    universe: &mpi::environment::Universe,
    out: &std::path::Path,
) -> Result<Option<rubberfric::output::OutputLock>, String> {
    use mpi::collective::SystemOperation;
    use mpi::traits::CommunicatorCollectives;
    let world = universe.world();
    let lock = if world.rank() == 0 {
        rubberfric::output::OutputLock::acquire(out).map(Some)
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

/// Validates one scene file and prints its groups, size and warnings.
fn validate_one(path: &std::path::Path) -> Result<(), String> {
    if rubberfric::multiscale::scene::is_multiscale_file(path) {
        let ms =
            rubberfric::multiscale::MultiscaleScene::from_file(path).map_err(|e| e.to_string())?;
        println!(
            "{}: valid multiscale scene ({} scales, wavelengths {:e} … {:e}, {} velocities)",
            path.display(),
            ms.scales.len(),
            ms.scales[0].wavelength,
            ms.scales[ms.scales.len() - 1].wavelength,
            ms.section.velocities.len()
        );
        let spec =
            RveSpec::from_scene(&ms.template).map_err(|e| format!("{}: {e}", path.display()))?;
        for w in &spec.warnings {
            println!("  warning (template): {w}");
        }
        return Ok(());
    }
    let scene = Scene::from_file(path).map_err(|e| e.to_string())?;
    let spec = RveSpec::from_scene(&scene).map_err(|e| format!("{}: {e}", path.display()))?;
    let groups: Vec<String> = scene
        .dimensionless_groups()
        .iter()
        .map(|(k, v)| format!("{k} = {v:.6}"))
        .collect();
    println!("{}: valid ({})", path.display(), groups.join(", "));
    let size = scene.size_estimate();
    println!(
        "  size: about {} DOFs, {} Jacobian non-zeros, {:.0} MB assembled (without a direct solver's factors)",
        size.dofs,
        size.nonzeros,
        size.bytes as f64 / 1e6
    );
    for w in &spec.warnings {
        println!("  warning: {w}");
    }
    Ok(())
}

/// Records how this process was started, for the provenance in `result.json`.
fn record_invocation(scene: &Option<PathBuf>, petsc_options: &[String], stored: &str) {
    rubberfric::friction::results::set_invocation(rubberfric::friction::results::Invocation {
        command_line: std::env::args().collect(),
        petsc_options: petsc_options.to_vec(),
        scene_file: scene
            .as_ref()
            .map_or_else(|| stored.to_string(), |p| p.display().to_string()),
    });
}

fn run(cli: Cli, petsc_options: Vec<String>) -> Result<u8, String> {
    match cli.command {
        Command::PronyFit {
            dma,
            out,
            per_decade,
            wlf,
            reference_temperature,
            modulus,
            bulk_modulus,
        } => {
            use rubberfric::dma;
            let law = match wlf {
                None => None,
                Some(w) => {
                    let v = rubberfric::friction::sweep::parse_values(&w, "wlf")?;
                    let [c1, c2] = v[..] else {
                        return Err(format!(
                            "--wlf: expected two constants C1,C2, found {}",
                            v.len()
                        ));
                    };
                    Some(rubberfric::scene::ShiftLaw::Wlf(rubberfric::scene::Wlf {
                        c1,
                        c2,
                    }))
                }
            };
            if let (Some(_), None) = (&law, reference_temperature) {
                return Err(
                    "--wlf needs --reference-temperature (the temperature at which the shift is 1)"
                        .into(),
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
            rubberfric::output::check_writable_dir(&out)?;
            dma::report::write_report(&report, &out)?;
            print!("{}", dma::report::material_toml(&report));
            println!();
            print!("{}", dma::report::decade_table(&report));
            println!("prony-fit: {}", out.join("material.toml").display());
            Ok(0)
        }
        Command::Validate { scenes } => {
            let mut invalid = 0;
            for path in &scenes {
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
        Command::Theory {
            scene,
            pressure,
            velocity,
            ratio,
            out,
        } => {
            use rubberfric::theory::{report, scene::TheoryScene};
            let theory_scene = TheoryScene::from_file(&scene)?;
            let keys = &theory_scene.multiscale;
            let pressure = pressure.or(keys.pressure).ok_or(
                "theory: no pressure: give --pressure or [multiscale] pressure in the scene",
            )?;
            let velocities = match velocity {
                Some(list) => rubberfric::friction::sweep::parse_values(&list, "velocity")?,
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
        Command::Table { sweep, out } => {
            use rubberfric::friction_table::FrictionTable;
            let table = FrictionTable::from_sweep(&sweep)?;
            let out = out.unwrap_or_else(|| sweep.join("table"));
            let scene = rubberfric::friction::sweep::read_scene(&sweep)?;
            let mut comments = vec![format!(
                "rubberfric {} friction table from {}",
                env!("CARGO_PKG_VERSION"),
                sweep.join("sweep.csv").display()
            )];
            if let Some(s) = &scene {
                comments.push(format!("scene: {}", s.title));
                comments.push(format!(
                    "units: contact pressure in {}, slip rate in {}/{}",
                    s.units.stress, s.units.length, s.units.time
                ));
            }
            let written = table.write_all(&out, &comments)?;
            println!(
                "table: {} pressures × {} velocities, mu from {:.6} to {:.6}",
                table.pressures.len(),
                table.velocities.len(),
                table.mean.iter().cloned().fold(f64::INFINITY, f64::min),
                table.mean.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            );
            let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
            println!("results: {}", names.join(", "));
            Ok(0)
        }
        Command::Scene { default, resolve } => {
            if default {
                print!("{}", rubberfric::scene::DEFAULT_SCENE);
                return Ok(0);
            }
            let path = resolve.expect("clap requires --default or --resolve");
            let (scene, name) = if path.as_os_str() == "-" {
                (Scene::default_scene(), "(default scene)".to_string())
            } else {
                (
                    Scene::from_file(&path).map_err(|e| e.to_string())?,
                    path.display().to_string(),
                )
            };
            let json = resolved_scene_json(&scene, &name).map_err(|e| format!("{name}: {e}"))?;
            println!(
                "{}",
                serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?
            );
            Ok(0)
        }
        Command::Run {
            scene,
            out,
            allow_large,
            checkpoint_every,
            resume,
            target_error,
            error_estimate,
            refine_mesh,
        } => {
            record_invocation(
                &scene,
                &petsc_options,
                if resume.is_some() {
                    "(the scene stored in the checkpoint)"
                } else {
                    "(default scene)"
                },
            );
            let scene = match (&scene, &resume) {
                (Some(p), _) => Scene::from_file(p).map_err(|e| e.to_string())?,
                (None, Some(dir)) => rubberfric::friction::checkpoint::stored_scene(dir)?,
                (None, None) => Scene::default_scene(),
            };
            if wants_petsc_help(&petsc_options) {
                return print_petsc_help(&scene, &petsc_options);
            }
            let target = target_error
                .as_deref()
                .map(|text| rubberfric::friction::target::parse_relative(text, "--target-error"))
                .transpose()?;
            if refine_mesh && (target.is_none() || resume.is_some()) {
                return Err(
                    "--refine-mesh chooses the mesh for --target-error E: give --target-error, and \
                     no --resume (a resumed run keeps its mesh)"
                        .into(),
                );
            }
            let (scene, target_line) = match target {
                Some(e) => {
                    let (s, line) = rubberfric::friction::target::apply_target(&scene, e)?;
                    (s, Some(line))
                }
                None => (scene, None),
            };
            if let Some(dir) = &resume {
                rubberfric::friction::checkpoint::check_scene(dir, &scene)?;
            }
            let out = out
                .or_else(|| resume.clone())
                .unwrap_or_else(|| PathBuf::from("out"));
            if !allow_large {
                check_memory(&scene)?;
            }
            if error_estimate {
                // Before the run: its companion one level coarser must exist.
                rubberfric::friction::error_estimate::coarser(&scene, 1)?;
            }
            rubberfric::output::check_writable_dir(&out)?;
            let universe = mpi::initialize().ok_or("MPI could not be initialised")?;
            let petsc = Petsc::init(&universe, &petsc_options).map_err(|e| e.to_string())?;
            petsc
                .set_default_options(&scene.solver.petsc_options)
                .map_err(|e| e.to_string())?;
            let _lock = lock_output(&universe, &out)?;
            let (scene, target_lines) = match (refine_mesh, target) {
                (true, Some(e)) => {
                    let (s, lines) =
                        rubberfric::friction::error_estimate::refine_for_target(&petsc, &scene, e)?;
                    if !allow_large {
                        check_memory(&s)?;
                    }
                    (s, lines)
                }
                _ => (scene, target_line.into_iter().collect()),
            };
            if petsc.rank() == 0 {
                for line in &target_lines {
                    println!("rubberfric: {line}");
                }
            }
            // After PETSc's initialization, which installs its own SIGTERM handler.
            rubberfric::friction::interrupt::install()?;
            if petsc.rank() == 0 && resume.is_none() {
                // A new run: nothing of an earlier run in this folder mixes with its outputs.
                rubberfric::friction::checkpoint::clear(&out);
                rubberfric::friction::observe::remove_frames(&out.join("vtk"), |_| true);
            }
            let control = rubberfric::friction::RunControl {
                checkpoint_every: checkpoint_every
                    .unwrap_or_else(|| rubberfric::friction::RunControl::default_interval(&scene)),
                out: Some(out.clone()),
                resume,
                interruptible: true,
                continue_sliding: false,
            };
            let status = rubberfric::friction::run_scene(&petsc, &scene, &out, &control)?;
            if error_estimate && status != rubberfric::friction::RunStatus::Interrupted {
                rubberfric::friction::error_estimate::run_companions(&petsc, &scene, &out)?;
            }
            warn_unused_options(&petsc, &petsc_options, &scene.solver.petsc_options);
            if status == rubberfric::friction::RunStatus::Interrupted {
                if petsc.rank() == 0 {
                    eprintln!(
                        "rubberfric: interrupted (partial results and a checkpoint in {})",
                        out.display()
                    );
                }
                return Ok(EXIT_INTERRUPTED);
            }
            Ok(0)
        }
        Command::Sweep {
            scene,
            velocity,
            pressure,
            temperature,
            out,
            resume,
        } => {
            use rubberfric::friction::sweep;
            record_invocation(
                &scene,
                &petsc_options,
                if resume {
                    "(the scene stored in the sweep folder)"
                } else {
                    "(default scene)"
                },
            );
            let stored_scene = if resume {
                sweep::read_scene(&out)?
            } else {
                None
            };
            let stored_grid = if resume {
                sweep::read_grid(&out)?
            } else {
                None
            };
            let scene = match (&scene, stored_scene) {
                (Some(p), _) => Scene::from_file(p).map_err(|e| e.to_string())?,
                (None, Some(s)) => s,
                (None, None) => Scene::default_scene(),
            };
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
            if wants_petsc_help(&petsc_options) {
                return print_petsc_help(&scene, &petsc_options);
            }
            check_memory(&scene)?;
            rubberfric::output::check_writable_dir(&out)?;
            let universe = mpi::initialize().ok_or("MPI could not be initialised")?;
            let petsc = Petsc::init(&universe, &petsc_options).map_err(|e| e.to_string())?;
            petsc
                .set_default_options(&scene.solver.petsc_options)
                .map_err(|e| e.to_string())?;
            let _lock = lock_output(&universe, &out)?;
            let outcome = rubberfric::friction::sweep::run_sweep(
                &petsc,
                &scene,
                &pressures,
                &velocities,
                &temperatures,
                &out,
                resume,
            )?;
            if outcome.runs > 0 {
                // A resumed sweep with nothing left to run set up no solver.
                warn_unused_options(&petsc, &petsc_options, &scene.solver.petsc_options);
            }
            if petsc.rank() == 0 {
                println!("sweep: {}", out.join("sweep.csv").display());
            }
            let failures = outcome.failures;
            if !failures.is_empty() {
                return Err(format!(
                    "{} of the {} sweep points failed (listed with their reasons in {}); \
                     `rubberfric sweep --resume --out {}` runs them again",
                    failures.len(),
                    pressures.len() * velocities.len() * temperatures.len().max(1),
                    out.join("failures.txt").display(),
                    out.display()
                ));
            }
            Ok(0)
        }
        Command::Multiscale { scene, out } => {
            record_invocation(&Some(scene.clone()), &petsc_options, "");
            let ms = rubberfric::multiscale::MultiscaleScene::from_file(&scene)
                .map_err(|e| e.to_string())?;
            rubberfric::output::check_writable_dir(&out)?;
            let universe = mpi::initialize().ok_or("MPI could not be initialised")?;
            let petsc = Petsc::init(&universe, &petsc_options).map_err(|e| e.to_string())?;
            petsc
                .set_default_options(&ms.template.solver.petsc_options)
                .map_err(|e| e.to_string())?;
            let _lock = lock_output(&universe, &out)?;
            rubberfric::multiscale::run_multiscale(&petsc, &ms, &out)?;
            Ok(0)
        }
        Command::Bratu { n, lambda, out } => {
            if n == 0 {
                return Err("--n: expected at least 1 grid point".into());
            }
            let universe = mpi::initialize().ok_or("MPI could not be initialised")?;
            let petsc = Petsc::init(&universe, &petsc_options).map_err(|e| e.to_string())?;
            let report =
                rubberfric::selfcheck::solve_bratu(&petsc, n, lambda).map_err(|e| e.to_string())?;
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
        }
    }
}

#[cfg(test)]
mod tests {
    use super::split_petsc_options;

    fn split(line: &str) -> (Vec<String>, Vec<String>) {
        split_petsc_options(line.split_whitespace().map(String::from).collect())
    }

    #[test]
    fn petsc_options_after_a_double_dash() {
        let (ours, petsc) = split("rubberfric run s.toml --out d -- -snes_monitor -ksp_type gmres");
        assert_eq!(ours, ["rubberfric", "run", "s.toml", "--out", "d"]);
        assert_eq!(petsc, ["-snes_monitor", "-ksp_type", "gmres"]);
    }

    #[test]
    fn long_options_after_petsc_options_stay_with_rubberfric() {
        let (ours, petsc) =
            split("rubberfric run s.toml -snes_max_it 30 --out d --allow-large -snes_monitor");
        assert_eq!(
            ours,
            ["rubberfric", "run", "s.toml", "--out", "d", "--allow-large"]
        );
        assert_eq!(petsc, ["-snes_max_it", "30", "-snes_monitor"]);
        let (ours, petsc) = split("rubberfric run -ksp_type gmres --out=d --checkpoint-every 5");
        assert_eq!(
            ours,
            ["rubberfric", "run", "--out=d", "--checkpoint-every", "5"]
        );
        assert_eq!(petsc, ["-ksp_type", "gmres"]);
    }

    #[test]
    fn without_petsc_options_everything_is_ours() {
        let (ours, petsc) = split("rubberfric validate a.toml b.toml");
        assert_eq!(ours.len(), 4);
        assert!(petsc.is_empty());
    }
}
