//! The command line of `rubberfric`: the arguments (clap), the split between rubberfric's
//! options and PETSc's, and the dispatch of each command to the campaign layer.
//!
//! ```text
//! rubberfric run [SCENE] [--set SECTION.KEY=VALUE]... [--quiet] [--out DIR] [--checkpoint-every N] [--resume DIR] [--target-error E] [--error-estimate] [PETSc options...]
//! rubberfric sweep [SCENE] [--set SECTION.KEY=VALUE]... [--velocity LIST] [--pressure LIST] [--temperature LIST] [--quiet] [--out DIR] [PETSc options...]
//! rubberfric prony-fit DMA.csv [--out DIR] [--per-decade N] [--wlf C1,C2 --reference-temperature T] [--modulus shear|tensile] [--bulk-modulus K]
//! rubberfric validate SCENE...
//! rubberfric theory SCENE [--pressure P] [--velocity LIST] [--ratio R] [--out DIR]
//! rubberfric scene --default | --resolve [SCENE]
//! rubberfric multiscale SCENE [--set SECTION.KEY=VALUE]... [--out DIR] [--ranks-per-point K] [PETSc options...]
//! rubberfric bratu [--n N] [--lambda L] [--out FILE] [PETSc options...]
//! rubberfric --version
//! ```
//!
//! Everything from the first single-dash option on (`-snes_monitor -ksp_type gmres ...`) is handed
//! to PETSc untouched; rubberfric's own options are long (`--out`). A SCENE of `-` is read from
//! standard input, by every command that reads a scene.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::campaign::commands;
use crate::campaign::run::{run, RunRequest};

/// The version line, with the BLAS that PETSc and its direct solvers run on.
fn version() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let blas =
            crate::petsc::blas::loaded().map_or_else(|| "not found".to_string(), |b| b.to_string());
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
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Runs a scene (the embedded default scene when none is given).
    #[command(after_help = PETSC_PASS_THROUGH)]
    Run(RunRequest),
    /// Runs a scene over a grid of pressures and velocities (lists `a,b,c` or log ranges `start:end:count`).
    #[command(after_help = PETSC_PASS_THROUGH)]
    Sweep {
        /// Scene file (TOML; `-` reads it from standard input); the embedded default scene when
        /// omitted.
        scene: Option<PathBuf>,
        /// Sets a key of the scene, `--set section.key=value` (repeatable; typed by the scene's
        /// schema; `material.branches[0].relaxation_time=0.02` for an entry of a list).
        #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
        set: Vec<String>,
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
        /// Run even when the predicted work of the sweep exceeds the bound of the work check
        /// (8 hours of solving on one core), and let each point take more Newton iterations
        /// than its budget (20 times the work check's per load step).
        #[arg(long)]
        allow_long: bool,
        /// Print only each point's line and result, warnings and errors (no per-run progress).
        #[arg(long)]
        quiet: bool,
        /// Under mpirun: ranks that solve one grid point together; the ranks form groups of
        /// this many, each solving its own points (default: 1 where the RVE fits one rank).
        #[arg(long, value_name = "K")]
        ranks_per_point: Option<usize>,
        /// Run only the share I of N of the grid into --out (for a batch job array; join the
        /// shards' folders with --merge).
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Join the sweep folders of shards into --out (nothing runs); refuses shards of
        /// another scene or grid.
        #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with_all = ["scene", "shard", "resume"])]
        merge: Vec<PathBuf>,
        /// Order the points by the measured times of an earlier sweep folder (e.g. a coarse
        /// pilot of the grid), most expensive first (default: the scene's work estimate).
        #[arg(long, value_name = "DIR")]
        costs_from: Option<PathBuf>,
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
        /// Write the tables on N pressures × N velocities, log-uniform over the sweep's range,
        /// interpolated as the library does (bilinear in p and ln v): for macro codes that
        /// interpolate linearly in v.
        #[arg(long, value_name = "N")]
        resample: Option<usize>,
    },
    /// Multiscale recursion over the scales of a rough surface: each scale's μ(p, v) table,
    /// from the finest up, is the interface law of the next coarser one; the coarsest at the
    /// macroscopic pressure gives μ(v). Finished points in OUT are reused.
    #[command(after_help = PETSC_PASS_THROUGH)]
    Multiscale {
        /// Multiscale scene file (TOML; `-` reads it from standard input): a plain scene as
        /// template plus [multiscale].
        scene: PathBuf,
        /// Sets a key of the scene, `--set section.key=value` (repeatable; typed by the scene's
        /// schema; `multiscale.pressure=0.2` or a key of the template's sections).
        #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
        set: Vec<String>,
        /// Output directory.
        #[arg(long, default_value = "out/multiscale")]
        out: PathBuf,
        /// Under mpirun: ranks that solve one grid point together; the ranks form groups of
        /// this many, and each pass of the recursion (a scale's probes, its table, each
        /// refinement round) shares its points out to the groups, the scales in order
        /// (default: 1 where the scales' RVEs fit one rank).
        #[arg(long, value_name = "K")]
        ranks_per_point: Option<usize>,
    },
    /// Predicts the wall time of a finished campaign on N groups of ranks from its measured
    /// per-point times (list scheduling, most expensive first; stages in order), naming the
    /// critical path.
    Schedule {
        /// Sweep folders (each a stage), or folders holding them (a multiscale output).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Numbers of groups, `a,b,c`.
        #[arg(long, value_name = "LIST", default_value = "1,2,4,8,16,32,64")]
        groups: String,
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
        /// Scene files (TOML): plain scenes, theory scenes or multiscale scenes; `-` reads one
        /// from standard input. Each is reported; the exit is non-zero if any is invalid.
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
    },
    /// Prints the embedded default scene (TOML), or a scene resolved (JSON: every default filled
    /// in, the derived values such as the penalty stiffness, and the warnings).
    #[command(group(clap::ArgGroup::new("what").required(true).args(["default", "resolve"])))]
    Scene {
        /// Print the embedded default scene (TOML).
        #[arg(long, conflicts_with = "resolve")]
        default: bool,
        /// Print a scene resolved, as JSON: the file SCENE (`-` reads it from standard input),
        /// or the embedded default scene when SCENE is omitted.
        #[arg(long, value_name = "SCENE")]
        resolve: Option<Option<PathBuf>>,
    },
    /// Analytic hysteresis friction μ(v) of the scene's [roughness] and [material]: Persson (2D
    /// isotropic and 1D line scan, with contact area and in full contact) and Klüppel–Heinrich,
    /// as CSV, SVG and JSON.
    Theory {
        /// Scene file (TOML; `-` reads it from standard input) with a [roughness] section.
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
        /// End the solve as stalled after this many consecutive line-search steps shorter than
        /// the steady solves' limit (the rule of steady sliding; 0: off).
        #[arg(long, default_value_t = 0)]
        stall_after: usize,
    },
}

/// The help text on PETSc options of the commands that solve.
const PETSC_PASS_THROUGH: &str = "PETSc options go after `--` (rubberfric run scene.toml --out D -- -snes_monitor \
     -ksp_type gmres), or from the first single-dash option on; the scene's [solver] petsc_options apply \
     where the command line is silent; options that no PETSc object reads are reported at the end. \
     `-help` prints PETSc's options for the scene's solver and exits without running.";

/// Long options of rubberfric that take no value.
const FLAGS: [&str; 8] = [
    "--allow-large",
    "--allow-long",
    "--default",
    "--error-estimate",
    "--help",
    "--quiet",
    "--refine-mesh",
    "--version",
];

/// Splits the arguments into rubberfric's and PETSc's. Everything after `--` goes to PETSc;
/// without `--`, PETSc's options start at the first single-dash option (`-snes_monitor`), and a
/// long option of rubberfric among them (`--out DIR`, with its value unless it is a flag or
/// written `--out=DIR`) still goes to rubberfric.
pub fn split_petsc_options(args: Vec<String>) -> (Vec<String>, Vec<String>) {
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

/// Runs the command `cli` with the PETSc options `petsc_options`: the exit code, or the message
/// of the error.
pub fn dispatch(cli: Cli, petsc_options: Vec<String>) -> Result<u8, String> {
    match cli.command {
        Command::Run(request) => run(RunRequest {
            petsc_options,
            ..request
        }),
        Command::Sweep {
            scene,
            set,
            velocity,
            pressure,
            temperature,
            out,
            resume,
            allow_long,
            quiet,
            ranks_per_point,
            shard,
            merge,
            costs_from,
        } => commands::sweep(
            scene,
            &set,
            velocity,
            pressure,
            temperature,
            &out,
            (resume, allow_long, quiet),
            &commands::SweepCluster {
                ranks_per_point,
                shard,
                merge,
                costs_from,
            },
            &petsc_options,
        ),
        Command::Table {
            sweep,
            out,
            resample,
        } => commands::table(&sweep, out, resample),
        Command::Schedule { dirs, groups } => {
            let groups = groups
                .split(',')
                .map(|g| g.trim().parse::<usize>())
                .collect::<Result<Vec<_>, _>>()
                .map_err(|_| {
                    format!("--groups: expected a list of whole numbers such as 1,8,64, found `{groups}`")
                })?;
            crate::campaign::schedule::schedule(&dirs, &groups)
        }
        Command::Multiscale {
            scene,
            set,
            out,
            ranks_per_point,
        } => commands::multiscale(&scene, &set, &out, ranks_per_point, &petsc_options),
        Command::PronyFit {
            dma,
            out,
            per_decade,
            wlf,
            reference_temperature,
            modulus,
            bulk_modulus,
        } => commands::prony_fit(
            &dma,
            &out,
            per_decade,
            wlf,
            reference_temperature,
            modulus,
            bulk_modulus,
        ),
        Command::Validate { scenes } => commands::validate(&scenes),
        Command::Scene { default, resolve } => commands::scene(default, resolve),
        Command::Theory {
            scene,
            pressure,
            velocity,
            ratio,
            out,
        } => commands::theory(&scene, pressure, velocity, ratio, &out),
        Command::Bratu {
            n,
            lambda,
            out,
            stall_after,
        } => commands::bratu(n, lambda, out, stall_after, &petsc_options),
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
