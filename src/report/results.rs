//! Result files of a run: `result.json`, `timeseries.csv`, `contact_profile.csv`
//! ([`super::profile`]), `mu.svg` (all written atomically).
//!
//! `result.json` carries the run's `status` (`complete`, `not_steady`, `interrupted`) with a
//! `status_detail` that says why any promised number is null, the homogenized coefficient (`mu.mean/min/max/steady`, over the last whole
//! period), the dimensionless groups of the scene, the small-deformation predictions of
//! docs/theory.md (`analytic.mu_linear`, null outside full contact or for surfaces that vary in z;
//! `analytic.full_contact_pressure`), the contact state, solver statistics and timing; since schema
//! version 2 also the provenance (version, command line, PETSc options), the resolved scene and
//! the list of the run's files ([`RunResult`], typed).

use std::path::Path;

use serde::Serialize;
use serde_json::Value;

use crate::output::plot::Plot;
use crate::output::{write_atomic, Cell, Csv};
use crate::rve::RveSpec;

use crate::friction::homogenize::steady_estimate;
use crate::friction::{Measured, Phase, RunStatus, RunSummary};

/// The version of the `result.json` layout: 2 added `schema_version`, `provenance`, `scene` and
/// `files` to the layout of 1 (whose keys are all kept).
pub const RESULT_SCHEMA_VERSION: u32 = 2;

/// How this process was started, for the provenance of its results: set once by the command
/// line ([`set_invocation`]); empty in tests that run in-process.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Invocation {
    /// The program's arguments, as given.
    pub command_line: Vec<String>,
    /// The PETSc options from the command line (the scene's `[solver] petsc_options` apply where
    /// these are silent).
    pub petsc_options: Vec<String>,
    /// The scene file as given (`(default scene)` for the embedded one, `<stdin>` for `-`).
    pub scene_file: String,
    /// A scene read from standard input: its text as read and the text's hash
    /// (`fnv1a64:…`), since no file keeps it (absent for a scene file).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scene_text: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scene_text_hash: Option<String>,
}

static INVOCATION: std::sync::OnceLock<Invocation> = std::sync::OnceLock::new();

/// Records how this process was started (the first call counts).
pub fn set_invocation(invocation: Invocation) {
    let _ = INVOCATION.set(invocation);
}

fn invocation() -> Invocation {
    let mut invocation = INVOCATION.get().cloned().unwrap_or_default();
    if let Some(text) = crate::scene::stdin_text() {
        invocation.scene_text = Some(text.to_string());
        invocation.scene_text_hash = Some(format!(
            "fnv1a64:{:016x}",
            super::checkpoint::fnv1a(text.as_bytes())
        ));
    }
    invocation
}

/// Where a result comes from.
#[derive(Clone, Debug, Serialize)]
pub struct Provenance {
    pub rubberfric_version: &'static str,
    #[serde(flatten)]
    pub invocation: Invocation,
    /// The scene's `[solver] petsc_options`.
    pub scene_petsc_options: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct Units {
    pub length: String,
    pub stress: String,
    pub time: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct MuResult {
    pub mean: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub steady: bool,
    pub periods: Vec<f64>,
    pub steady_estimate: Option<f64>,
    pub transient_ratio: Option<f64>,
    /// [`crate::friction::homogenize::transient_uncertainty`] of `mean`.
    pub uncertainty: Option<f64>,
    /// With friction: the interface part of `mean`, `⟨F_T,friction⟩/⟨F_N⟩` (the tangential force
    /// of the friction traction over the normal force); `mean − interface` is the part of the
    /// normal traction (geometric and hysteretic).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interface: Option<f64>,
    /// With friction: `mean − interface`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normal_traction: Option<f64>,
}

/// The interface friction of a run (`contact.friction`).
#[derive(Clone, Debug, Serialize)]
pub struct FrictionResult {
    /// The law, e.g. `constant mu = 0.3` or the table file and its range.
    pub law: String,
    /// The regularization speed `ε_v` (velocity units).
    pub regularization_speed: f64,
    /// Face points evaluated beyond the table's grid (held at the edge values), summed over the
    /// converged states; with the pressures and slip speeds they spanned.
    pub clamped_evaluations: usize,
    pub clamped_pressure: Option<[f64; 2]>,
    pub clamped_velocity: Option<[f64; 2]>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Analytic {
    pub mu_linear: Option<f64>,
    pub full_contact_pressure: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct ContactResult {
    pub fraction: Option<f64>,
    pub fraction_interpolated: f64,
    pub fraction_pointwise: f64,
    /// 2D: the number of contact edges; 3D: the boundary length of the contact area.
    pub boundary: f64,
    /// The gap's zero crossings without the edge refinement.
    pub fraction_crossing: f64,
    pub max_penetration: f64,
    pub max_multiplier_change: f64,
    pub active_nodes: usize,
    pub nodal_pressure_min: f64,
    pub nodal_pressure_max: f64,
    /// The local contact pressure over the contact zone at the final state.
    pub pressure: PressureResult,
}

/// `contact.pressure`: the distribution of the interpolated contact pressure over the face
/// samples under pressure (`contact::PressureDistribution`).
#[derive(Clone, Debug, Serialize)]
pub struct PressureResult {
    pub mean: f64,
    pub loaded_fraction: f64,
    pub quantile_levels: Vec<f64>,
    pub quantiles: Vec<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Forces {
    pub normal: Option<f64>,
    pub tangential_mean: Option<f64>,
    pub tangential_final: Option<f64>,
    pub top_reaction_tangential: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Energy {
    pub dissipated_per_period: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SolverResult {
    pub dofs: usize,
    pub contact_multipliers: usize,
    pub ranks: usize,
    pub newton_iterations: usize,
    pub cutbacks: usize,
    pub uzawa_updates: usize,
    pub complementarity_retries: usize,
    pub steps: usize,
    pub resumed_after_step: usize,
    pub history_values: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct Timing {
    pub wall_s: f64,
}

/// The `result.json` document.
#[derive(Clone, Debug, Serialize)]
pub struct RunResult {
    pub schema_version: u32,
    pub status: &'static str,
    pub status_detail: String,
    /// `"transient"` (time stepping) or `"steady"` (the steady state solved directly).
    pub method: &'static str,
    /// Steady sliding: how the state was reached.
    pub steady_solve: Option<SteadySolve>,
    pub title: String,
    pub units: Units,
    pub mu: MuResult,
    pub dimensionless: std::collections::BTreeMap<String, f64>,
    pub analytic: Analytic,
    pub error_budget: Value,
    pub contact: ContactResult,
    /// Interface friction (absent for frictionless contact).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionResult>,
    pub forces: Forces,
    pub energy: Energy,
    pub solver: SolverResult,
    pub timing: Timing,
    pub provenance: Provenance,
    /// The scene as the program resolved it (`rubberfric scene --resolve`).
    pub scene: Value,
    /// The files of the run in its output folder, relative to it (this one included).
    pub files: Vec<String>,
}

/// How a steady state was reached (`loading.method = "steady"`).
#[derive(Clone, Debug, Serialize)]
pub struct SteadySolve {
    /// `"direct"` or `"coupling"` (relaxed press, then the history coupling raised).
    pub start: &'static str,
    /// Why the direct start failed.
    pub direct_failure: Option<String>,
    /// Surface positions across one element that μ averages.
    pub surface_positions: u32,
    /// The positions that could not be reached by continuation from the previous one and were
    /// pressed afresh (a state that jumps between neighbouring positions).
    pub pressed_afresh: Vec<usize>,
    /// The Jacobian of the Newton solves: `"line"` (exact, with the history coupling along the
    /// material lines) or `"local"` (preconditioner of the Jacobian-free solve).
    pub tangent: &'static str,
    /// Linear-solver iterations over all solves.
    pub linear_iterations: u64,
    /// The knots placed on the contact edges (`discretization.adapt = "contact"`; absent
    /// otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adaptation: Option<AdaptationRecord>,
}

/// How the mesh was adapted to the contact zone (docs/theory.md § "Meshes that follow the
/// contact zone").
#[derive(Clone, Debug, Serialize)]
pub struct AdaptationRecord {
    /// Growth ratio of the element widths away from each edge.
    pub ratio: f64,
    /// The continuity across the knot on each edge (`"c0"`: multiplicity p; `"smooth"`).
    pub edge_continuity: &'static str,
    /// Whether every edge ended within `misfit_tolerance` of its knot.
    pub converged: bool,
    /// The largest distance of an edge from its knot, in widths of its smaller neighbouring
    /// element.
    pub misfit: f64,
    pub misfit_tolerance: f64,
    /// The widest bracket of an edge's knot search, in widths of the smaller element beside
    /// its knot (null while no edge is bracketed; within `misfit_tolerance` the fixed point
    /// counts as reached at the jump where the discrete edge hops across its knot).
    pub bracket: Option<f64>,
    /// The contact edges of the final state (reference x, length unit).
    pub edges: Vec<f64>,
    /// Elements along x, the narrowest and the widest (length unit).
    pub elements: usize,
    pub narrowest_element: f64,
    pub widest_element: f64,
    /// The breakpoints of the final mesh along x (reference x, from 0 to L).
    pub breakpoints: Vec<f64>,
    /// Each solve, the pilot on uniform knots first.
    pub solves: Vec<AdaptationSolveRecord>,
}

/// One solve of the adaptation.
#[derive(Clone, Debug, Serialize)]
pub struct AdaptationSolveRecord {
    pub mu: Option<f64>,
    pub newton_iterations: usize,
    /// The edges' distance from the knots placed for them (null for the pilot).
    pub misfit: Option<f64>,
    /// Its contact edges (reference x).
    pub edges: Vec<f64>,
    pub wall_s: f64,
}

/// The `result.json` document of a run whose output folder holds `files`.
pub fn run_result(spec: &RveSpec, s: &RunSummary, files: Vec<String>) -> RunResult {
    let last = s.periods.last();
    let steady = steady_estimate(&s.periods);
    let crate::rve::Analytic {
        full_contact_pressure: p_full,
        mu_linear,
    } = spec.analytic;
    let friction = s.friction.as_ref();
    let invocation = invocation();
    let detail = match s.status {
        RunStatus::Interrupted if spec.load.method.name() == "steady" => format!(
            "stopped by a signal (SIGINT, SIGTERM or SIGUSR1) after {} steps of the steady \
             continuation{}: no steady state, mu is null; a steady run is one solve and writes no \
             checkpoint (nothing in checkpoint/ resumes it): run it again",
            s.steps.len(),
            s.steady_report
                .as_ref()
                .map_or(String::new(), |r| format!(", {} surface positions solved", r.surface_positions))
        ),
        RunStatus::Interrupted => format!(
            "stopped by a signal (SIGINT, SIGTERM or SIGUSR1) after step {} of the load path; the numbers are those of the \
             steps so far (mu: the last whole period, null before the first); the checkpoint in \
             checkpoint/ resumes the run (rubberfric run --resume)",
            s.steps.len()
        ),
        RunStatus::NotSteady => format!(
            "loading.sliding_periods = {} ran out before two period averages of mu agreed within \
             loading.steady_tolerance; mu is the last period's, mu.steady_estimate extrapolates",
            spec.load.sliding_periods
        ),
        RunStatus::Complete if s.periods.is_empty() => {
            "no sliding phase (loading.velocity = 0): mu and the sliding quantities are null".into()
        }
        RunStatus::Complete
            if s
                .steady_report
                .as_ref()
                .is_some_and(|r| r.adaptation.is_some()) =>
        {
            "the steady sliding state solved directly (docs/theory.md §16) on knots placed on its \
             contact edges (steady_solve.adaptation), at one surface position"
                .into()
        }
        RunStatus::Complete if s.steady_report.is_some() => {
            let solved = s.steady_report.as_ref().map_or(0, |r| r.surface_positions);
            format!(
                "the steady sliding state solved directly (docs/theory.md §16) at {solved} surface \
                 position{} across one element{}: mu is their mean, mu.min/max the element-passing \
                 ripple",
                if solved == 1 { "" } else { "s" },
                if solved as u64 != spec.load.steady_shifts as u64 {
                    format!(" (loading.steady_shifts = {})", spec.load.steady_shifts)
                } else {
                    String::new()
                }
            )
        }
        RunStatus::Complete => "the sliding reached its steady state".into(),
    };
    let resolved = spec.resolved_json(&invocation.scene_file);
    RunResult {
        schema_version: RESULT_SCHEMA_VERSION,
        status: s.status.name(),
        status_detail: detail,
        method: spec.load.method.name(),
        steady_solve: s.steady_report.as_ref().map(|r| SteadySolve {
            start: r.start,
            direct_failure: r.direct_failure.clone(),
            surface_positions: r.surface_positions as u32,
            pressed_afresh: r.pressed_afresh.clone(),
            tangent: r.tangent.name(),
            linear_iterations: r.linear_iterations as u64,
            adaptation: r.adaptation.as_ref().map(|a| AdaptationRecord {
                ratio: a.ratio,
                edge_continuity: a.continuity.name(),
                converged: a.converged,
                misfit: a.misfit,
                misfit_tolerance: crate::rve::adapt::EDGE_TOLERANCE,
                bracket: a.bracket,
                edges: a.edges.clone(),
                elements: a.elements,
                narrowest_element: a.narrowest,
                widest_element: a.widest,
                breakpoints: a.breakpoints.clone(),
                solves: a
                    .solves
                    .iter()
                    .map(|x| AdaptationSolveRecord {
                        mu: x.mu.is_finite().then_some(x.mu),
                        newton_iterations: x.newton_iterations,
                        misfit: x.misfit.filter(|m| m.is_finite()),
                        edges: x.edges.clone(),
                        wall_s: x.wall_s,
                    })
                    .collect(),
            }),
        }),
        title: spec.title.clone(),
        units: Units {
            length: spec.units.length.clone(),
            stress: spec.units.stress.clone(),
            time: spec.units.time.clone(),
        },
        mu: MuResult {
            mean: last.map(|p| p.mean),
            min: last.map(|p| p.min),
            max: last.map(|p| p.max),
            steady: s.steady,
            periods: s.periods.iter().map(|p| p.mean).collect(),
            steady_estimate: steady.map(|e| e.mu),
            transient_ratio: steady.map(|e| e.ratio),
            uncertainty: crate::friction::homogenize::transient_uncertainty(&s.periods),
            interface: friction
                .is_some()
                .then(|| last.map(|p| p.mean_interface_force / p.mean_normal_force))
                .flatten(),
            normal_traction: friction
                .is_some()
                .then(|| {
                    last.map(|p| {
                        (p.mean_tangential_force - p.mean_interface_force) / p.mean_normal_force
                    })
                })
                .flatten(),
        },
        dimensionless: spec
            .groups
            .iter()
            .map(|&(k, v)| (k.to_string(), v))
            .collect(),
        analytic: Analytic {
            mu_linear,
            full_contact_pressure: p_full,
        },
        error_budget: crate::estimate::error_budget::error_budget(spec, s).to_json(),
        contact: ContactResult {
            fraction: s.steps.last().map(|r| r.contact_fraction),
            fraction_interpolated: s.final_contact.fraction_interpolated,
            fraction_pointwise: s.final_contact.fraction,
            boundary: s.final_contact.area_boundary,
            fraction_crossing: s.final_contact.area_fraction_crossing,
            max_penetration: s.final_contact.max_penetration,
            max_multiplier_change: s.final_contact.max_multiplier_change,
            active_nodes: s.final_contact.active_nodes,
            nodal_pressure_min: s.final_contact.nodal_pressure_range[0],
            nodal_pressure_max: s.final_contact.nodal_pressure_range[1],
            pressure: PressureResult {
                mean: s.final_contact.pressure_distribution.mean,
                loaded_fraction: s.final_contact.pressure_distribution.loaded_fraction,
                quantile_levels: crate::contact::PRESSURE_QUANTILE_LEVELS.to_vec(),
                quantiles: s.final_contact.pressure_distribution.quantiles.to_vec(),
            },
        },
        friction: friction.map(|f| {
            let c = &s.friction_clamped;
            FrictionResult {
                law: f.law.describe(),
                regularization_speed: f.regularization,
                clamped_evaluations: c.points,
                clamped_pressure: (c.points > 0).then_some(c.pressure),
                clamped_velocity: (c.points > 0).then_some(c.velocity),
            }
        }),
        forces: Forces {
            normal: s.steps.last().map(|r| r.normal_force),
            tangential_mean: last.map(|p| p.mean_tangential_force),
            tangential_final: s.steps.last().map(|r| r.tangential_force),
            top_reaction_tangential: s.top_reaction[0],
        },
        energy: Energy {
            dissipated_per_period: last.map(|p| p.mean_tangential_force * spec.wavelength),
        },
        solver: SolverResult {
            dofs: s.dofs,
            contact_multipliers: s.multipliers,
            ranks: s.ranks,
            newton_iterations: s.newton_iterations,
            cutbacks: s.cutbacks,
            uzawa_updates: s.uzawa_updates,
            complementarity_retries: s.complementarity_retries,
            steps: s.steps.len(),
            resumed_after_step: s.resumed_steps,
            history_values: s.history_values,
        },
        timing: Timing { wall_s: s.wall_s },
        provenance: Provenance {
            rubberfric_version: env!("CARGO_PKG_VERSION"),
            invocation,
            scene_petsc_options: spec.petsc_options.clone(),
        },
        scene: resolved,
        files,
    }
}

/// Where and why a run failed, parsed from the solver's message (`Newton diverged at step 3
/// (pressure phase, …`), with the likely cause.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Failure {
    /// The load step that failed (1-based), when the message names it.
    pub step: Option<usize>,
    /// `"pressure"`, `"hold"` or `"sliding"`, when the message names it.
    pub phase: Option<String>,
    /// The solver's message.
    pub reason: String,
    /// The most likely cause: a plausibility warning of the scene where there is one, else the
    /// advice of the message.
    pub likely_cause: String,
}

impl Failure {
    /// The failure of a run of `spec` that ended with the error `reason`.
    pub fn of(spec: &RveSpec, reason: &str) -> Failure {
        let step = reason.find("at step ").and_then(|i| {
            let digits: String = reason[i + 8..]
                .chars()
                .take_while(char::is_ascii_digit)
                .collect();
            digits.parse().ok()
        });
        let phase = ["pressure", "hold", "sliding"]
            .iter()
            .find(|p| reason.contains(&format!("{p} phase")))
            .map(|p| p.to_string());
        let plausibility = spec
            .warnings
            .iter()
            .find(|w| {
                w.contains("far outside p/G∞")
                    || w.contains("look like")
                    || w.contains("material.bulk_modulus")
            })
            .cloned();
        let advice = reason.find("Try ").map(|i| reason[i..].trim().to_string());
        let likely_cause = plausibility.or(advice).unwrap_or_else(|| {
            "not known: the reason is the solver's; run with -snes_monitor -snes_converged_reason              for the Newton history"
                .to_string()
        });
        Failure {
            step,
            phase,
            reason: reason.to_string(),
            likely_cause,
        }
    }
}

/// The `result.json` document of a run of `spec` that failed with `failure`: status
/// `"failed"`, the failure, no μ (null), the groups, warnings, provenance and the resolved scene.
pub fn failed_result(spec: &RveSpec, failure: &Failure, files: Vec<String>) -> Value {
    let invocation = invocation();
    let detail = format!(
        "the run failed{}{}: {}; likely cause: {}",
        failure
            .step
            .map_or(String::new(), |s| format!(" at step {s}")),
        failure
            .phase
            .as_ref()
            .map_or(String::new(), |p| format!(" ({p} phase)")),
        failure.reason,
        failure.likely_cause
    );
    serde_json::json!({
        "schema_version": RESULT_SCHEMA_VERSION,
        "status": "failed",
        "status_detail": detail,
        "failure": failure,
        "method": spec.load.method.name(),
        "title": spec.title,
        "units": Units {
            length: spec.units.length.clone(),
            stress: spec.units.stress.clone(),
            time: spec.units.time.clone(),
        },
        "mu": { "mean": null, "min": null, "max": null, "steady": false, "periods": [] },
        "dimensionless": spec
            .groups
            .iter()
            .map(|&(k, v)| (k.to_string(), v))
            .collect::<std::collections::BTreeMap<_, _>>(),
        "warnings": spec.warnings,
        "provenance": Provenance {
            rubberfric_version: env!("CARGO_PKG_VERSION"),
            invocation: invocation.clone(),
            scene_petsc_options: spec.petsc_options.clone(),
        },
        "scene": spec.resolved_json(&invocation.scene_file),
        "files": files,
    })
}

/// Writes the `result.json` of a failed run into `dir` (listing the files already there).
pub fn write_failed(
    spec: &RveSpec,
    failure: &Failure,
    dir: &Path,
) -> std::io::Result<std::path::PathBuf> {
    // The result of an earlier run that finished stays: the failure goes beside it.
    let earlier = std::fs::read_to_string(dir.join("result.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .is_some_and(|v| v["status"] != "failed");
    let name = if earlier { FAILED_FILE } else { "result.json" };
    let mut files = vec![name.to_string()];
    files.extend(files_below(dir, "vtk"));
    files.extend(files_below(dir, "checkpoint"));
    let json = failed_result(spec, failure, files);
    std::fs::create_dir_all(dir)?;
    let path = dir.join(name);
    write_atomic(
        &path,
        serde_json::to_string_pretty(&json)
            .expect("result JSON serializes")
            .as_bytes(),
    )?;
    Ok(path)
}

/// Where a failed run writes its record when the folder holds the `result.json` of an earlier
/// run that finished (which is kept).
pub const FAILED_FILE: &str = "result.failed.json";

/// The `result.json` document as JSON (the result files of [`write_all`] listed).
pub fn result_json(spec: &RveSpec, s: &RunSummary) -> Value {
    serde_json::to_value(run_result(spec, s, result_files(spec, s)))
        .expect("the result document serializes")
}

/// The contact profile of [`super::profile`] in the output folder.
pub const PROFILE_FILE: &str = "contact_profile.csv";

/// Every sample of the contact face at the final state (`output.contact_face`).
pub const FACE_FILE: &str = "contact_face.csv";

/// The result files [`write_all`] writes for `s`, relative to the output folder.
fn result_files(spec: &RveSpec, s: &RunSummary) -> Vec<String> {
    let mut files = vec!["result.json".to_string(), "timeseries.csv".to_string()];
    if !spec.output.no_plots {
        files.push("mu.svg".into());
        files.push("mu.png".into());
    }
    if !s.contact_profiles.is_empty() {
        files.push(PROFILE_FILE.into());
        if spec.output.contact_face {
            files.push(FACE_FILE.into());
        }
    }
    files
}

/// The files below `dir/sub`, relative to `dir`, sorted (none when it does not exist); the
/// temporary files of atomic writes left out.
pub fn files_below(dir: &Path, sub: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.join(sub)];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if !e.file_name().to_string_lossy().contains(".tmp") {
                if let Ok(rel) = p.strip_prefix(dir) {
                    out.push(rel.display().to_string());
                }
            }
        }
    }
    out.sort();
    out
}

/// The per-step table; the header names the units (`[units]` of the scene): time, and the
/// contact forces as stress × length (per unit depth in plane strain) or stress × length² (3D).
pub fn timeseries(spec: &RveSpec, s: &RunSummary) -> Csv {
    let u = &spec.units;
    let force = if spec.dim == 2 {
        format!("{}*{}", u.stress, u.length)
    } else {
        format!("{}*{}^2", u.stress, u.length)
    };
    let (t, f_n, f_t) = (
        format!("t [{}]", u.time),
        format!("F_N [{force}]"),
        format!("F_T [{force}]"),
    );
    let mut csv = Csv::new(&[
        t.as_str(),
        "mu",
        f_n.as_str(),
        f_t.as_str(),
        "contact_fraction",
        "newton_iterations",
        "phase",
        "cutbacks",
        "step",
    ]);
    for (k, r) in s.steps.iter().enumerate() {
        csv.push_cells(vec![
            Cell::Real(r.time),
            Cell::Real(r.mu),
            Cell::Real(r.normal_force),
            Cell::Real(r.tangential_force),
            Cell::Real(r.contact_fraction),
            Cell::Int(r.newton_iterations as i64),
            Cell::Word(r.phase.name()),
            Cell::Int(r.cutbacks as i64),
            Cell::Int(k as i64 + 1),
        ]);
    }
    csv
}

/// Writes all result files into `dir`; returns their paths. `result.json` lists them, and the
/// VTK snapshots (`vtk/`) and checkpoint (`checkpoint/`) files the run left in `dir`; it is
/// written last, so that it stands for a complete set of outputs.
pub fn write_all(spec: &RveSpec, s: &RunSummary, dir: &Path) -> std::io::Result<Vec<String>> {
    write_all_with(spec, s, &Measured::none("not recorded"), dir)
}

/// [`write_all`] with the error budget from what the run recorded (`measured`).
pub fn write_all_with(
    spec: &RveSpec,
    s: &RunSummary,
    measured: &Measured,
    dir: &Path,
) -> std::io::Result<Vec<String>> {
    let mut written = Vec::new();
    let mut files = result_files(spec, s);
    files.extend(files_below(dir, "vtk"));
    files.extend(files_below(dir, "checkpoint"));
    let mut result = run_result(spec, s, files);
    result.error_budget =
        crate::estimate::error_budget::error_budget_with(spec, s, measured).to_json();
    let json = serde_json::to_string_pretty(&result).expect("result JSON serializes");
    let p = dir.join("timeseries.csv");
    timeseries(spec, s).write(&p)?;
    written.push(p.display().to_string());
    if !s.contact_profiles.is_empty() {
        let p = dir.join(PROFILE_FILE);
        super::profile::table(&spec.units, spec.dim, &s.contact_profiles)
            .map_err(std::io::Error::other)?
            .write(&p)?;
        written.push(p.display().to_string());
        if spec.output.contact_face {
            if let Some(last) = s.contact_profiles.last() {
                let p = dir.join(FACE_FILE);
                super::profile::face_table(&spec.units, last)
                    .map_err(std::io::Error::other)?
                    .write(&p)?;
                written.push(p.display().to_string());
            }
        }
    }
    if !spec.output.no_plots {
        let sliding: Vec<(f64, f64)> = s
            .steps
            .iter()
            .filter(|r| r.phase == Phase::Sliding)
            .map(|r| (r.time, r.mu))
            .collect();
        let mut plot = Plot::new(
            "friction coefficient during sliding",
            &format!("t [{}]", spec.units.time),
            "mu = F_T / F_N",
        )
        .line("mu(t)", sliding.clone());
        if let (Some(last), Some(first), Some(end)) =
            (s.periods.last(), sliding.first(), sliding.last())
        {
            plot = plot.line(
                "last-period mean",
                vec![(first.0, last.mean), (end.0, last.mean)],
            );
        }
        if let Some(mu_lin) = spec.analytic.mu_linear {
            if let (Some(first), Some(end)) = (sliding.first(), sliding.last()) {
                plot = plot.line(
                    "linear theory (full contact)",
                    vec![(first.0, mu_lin), (end.0, mu_lin)],
                );
            }
        }
        let p = dir.join("mu.svg");
        let png = plot.write(&p)?;
        written.push(p.display().to_string());
        written.push(png.display().to_string());
    }
    // Last, so that a result.json that lists the files is written only when they are.
    let p = dir.join("result.json");
    write_atomic(&p, json.as_bytes())?;
    written.insert(0, p.display().to_string());
    Ok(written)
}
