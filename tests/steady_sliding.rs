//! Steady sliding solved directly (`loading.method = "steady"`, docs/theory.md §16): the linear
//! viscoelastic limit with one and two Maxwell branches, serial = MPI, the continuation's
//! diagnosis when no steady state is found, and the scene checks.
//!
//! Base scene: `tests/scenes/verification/steady_linear_limit.toml` (h/λ = 0.005, p0 = G∞,
//! K/G∞ = 1000, H/λ = 2, 16 × 16 elements of degree 2, Lagrange multipliers).

mod support;

use support::*;

const SCENE: &str = "steady_linear_limit.toml";
const TAU: f64 = 0.01;

/// μ against `(kh)² Im E*(kv)/(4p0)` at `vτ_1/λ` in `vts`, every run in full contact; returns
/// the report lines.
fn linear_limit(name: &str, sets: &[(&str, Set)], vts: &[f64], tolerance: f64) -> Vec<String> {
    let mut report = Vec::new();
    for &vt in vts {
        let mut all = sets.to_vec();
        all.push(("loading.velocity", Set::F(vt / TAU)));
        let r = run_scene(&format!("{name}-{vt}"), &scene(SCENE, &all), 1);
        let (m, ml) = (mu(&r), mu_linear(&r));
        let fraction = num(&r, "contact.fraction");
        report.push(format!(
            "vτ/λ = {vt}: μ = {m:.6e}, μ_lin = {ml:.6e}, error {:+.3} %, {} Newton, {:.1} s",
            100.0 * (m / ml - 1.0),
            num(&r, "solver.newton_iterations"),
            num(&r, "timing.wall_s")
        ));
        assert!(fraction > 0.999, "vτ/λ = {vt}: contact fraction {fraction}");
        assert!(
            (m / ml - 1.0).abs() < tolerance,
            "vτ/λ = {vt}: μ = {m:e} vs μ_lin = {ml:e}\n{}",
            report.join("\n")
        );
    }
    report
}

/// One branch, five velocities across its loss peak (kvτ = 1 at vτ/λ = 0.16): within 0.2 %.
#[test]
fn one_branch_matches_linear_viscoelasticity_across_the_loss_peak() {
    let report = linear_limit("steady-one", &[], &[0.03, 0.1, 0.16, 0.3, 1.0], 2e-3);
    println!("{}", report.join("\n"));
}

/// Two branches, the second relaxing 100× faster (G = 9 and 4 G∞, τ = 1e-2 and 1e-4), at p0 =
/// 1.5 G∞ (full contact up to the glassy limit), five velocities across both loss peaks: within
/// 0.2 %. At vτ_1/λ = 0.03 the fast branch relaxes in a hundredth of the distance between
/// neighbouring quadrature points (Δξ/(vτ_2) ≈ 70), where a time step of that length would
/// bias it; the exact kernel does not.
#[test]
fn two_branches_match_linear_viscoelasticity_across_both_loss_peaks() {
    let sets = [
        ("loading.pressure", Set::F(1.5)),
        (
            "material.branches",
            Set::Branches(&[(9.0, 0.01), (4.0, 1e-4)]),
        ),
    ];
    let report = linear_limit("steady-two", &sets, &[0.03, 0.16, 1.0, 16.0, 100.0], 2e-3);
    println!("{}", report.join("\n"));
}

/// Two ranks give the serial result with either tangent: the lines of quadrature points cross
/// the ranks' parts, every rank evaluates the history of the whole RVE alike, and the
/// line-coupled Jacobian's rows of another rank's DOFs reach it by off-process insertion. The
/// two tangents reach the same state to the Newton tolerance.
#[test]
fn two_ranks_give_the_serial_steady_state() {
    let mut mus = Vec::new();
    for tangent in ["line", "local"] {
        let text = scene(
            SCENE,
            &[
                ("surface.amplitude", Set::F(0.05)),
                ("loading.pressure", Set::F(0.5)),
                ("discretization.elements_height", Set::I(8)),
                ("solver.steady_tangent", Set::S(tangent)),
            ],
        );
        let serial = run_scene(&format!("steady-serial-{tangent}"), &text, 1);
        let parallel = run_scene(&format!("steady-mpi-{tangent}"), &text, 2);
        let (a, b) = (mu(&serial), mu(&parallel));
        println!(
            "{tangent}: serial μ = {a:.15e}, 2 ranks μ = {b:.15e}, {} Newton, {} linear",
            num(&serial, "solver.newton_iterations"),
            num(&serial, "steady_solve.linear_iterations")
        );
        assert_eq!(serial["steady_solve"]["tangent"], tangent);
        assert!(
            (a / b - 1.0).abs() < 1e-10,
            "{tangent}: serial μ = {a:e}, two ranks μ = {b:e}"
        );
        assert!(a > 0.0);
        mus.push(a);
    }
    assert!(
        (mus[0] / mus[1] - 1.0).abs() < 1e-7,
        "line tangent μ = {:e}, local tangent μ = {:e}",
        mus[0],
        mus[1]
    );
}

/// PETSc's `-snes_test_jacobian` (finite differences of the residual, colour-free, at every
/// Newton iterate) agrees with the line-coupled Jacobian on a small steady scene with two
/// branches near their loss peaks, in partial contact.
#[test]
fn petsc_finite_differences_agree_with_the_line_tangent() {
    let text = scene(
        SCENE,
        &[
            ("surface.amplitude", Set::F(0.05)),
            ("loading.pressure", Set::F(0.3)),
            ("loading.pressure_steps", Set::I(1)),
            ("loading.velocity", Set::F(10.0)),
            ("discretization.elements_per_wavelength", Set::I(6)),
            ("discretization.elements_height", Set::I(3)),
            ("material.bulk_modulus", Set::F(50.0)),
            (
                "material.branches",
                Set::Branches(&[(9.0, 0.01), (4.0, 0.05)]),
            ),
            ("solver.steady_tangent", Set::S("line")),
        ],
    );
    let (r, log) = run_scene_with("steady-test-jacobian", &text, 1, &["-snes_test_jacobian"]);
    let ratios = snes_test_jacobian_ratios(&log);
    assert!(!ratios.is_empty(), "no comparison printed:\n{log}");
    let worst = ratios.iter().copied().fold(0.0, f64::max);
    println!(
        "{} checks, largest ||J - Jfd||/||J|| = {worst:.3e}, mu = {}",
        ratios.len(),
        mu(&r)
    );
    assert!(worst < 1e-6, "ratios {ratios:?}");
}

/// A continuation that cannot converge stops with the parameter, how far it got and the last
/// residual, after the scene's cutbacks; a steady scene without velocity is refused by name.
#[test]
fn failures_are_diagnosed() {
    let failing = scene(SCENE, &[("loading.max_cutbacks", Set::I(1))]);
    let (o, _) = try_run_scene("steady-fails", &failing, 1, &["--", "-snes_max_it", "1"]);
    let log = text(&o);
    assert!(
        !o.status.success(),
        "a run that cannot converge succeeded:\n{log}"
    );
    assert!(
        log.contains("no steady state found")
            && log.contains("history coupling")
            && log.contains("last residual norm"),
        "{log}"
    );
    let still = scene(SCENE, &[("loading.velocity", Set::F(0.0))]);
    let (o, _) = try_run_scene("steady-still", &still, 1, &[]);
    let log = text(&o);
    assert!(!o.status.success());
    assert!(
        log.contains("loading.velocity") && log.contains("steady"),
        "{log}"
    );
}

/// Above the size threshold (forced here with `-iterative_above 0`) a 3D steady solve with the
/// local tangent preconditions its Jacobian-free Krylov solve by the scalable field split (GAMG on
/// the displacement block of the nest Jacobian) instead of factoring the local tangent; it reaches
/// the same state.
#[test]
fn a_large_3d_steady_solve_takes_the_scalable_preconditioner() {
    let text = std::fs::read_to_string(scene_path("good/ridges_3d.toml")).unwrap();
    let scene = with_sets(
        &text,
        &[
            ("contact.enforcement", Set::S("penalty")),
            ("loading.method", Set::S("steady")),
            ("loading.steady_shifts", Set::I(2)),
            ("solver.petsc_options", Set::S("")),
        ],
        "ridges_3d.toml",
    );
    let (factored, log) = run_scene_with("steady-3d-factored", &scene, 1, &["-snes_view"]);
    assert!(
        !log.contains("type: nest"),
        "below the threshold the local tangent is factored:\n{log}"
    );
    let (scalable, log) = run_scene_with(
        "steady-3d-scalable",
        &scene,
        1,
        &["-iterative_above", "0", "-snes_view"],
    );
    assert!(
        log.contains("type: mffd") && log.contains("type: nest") && log.contains("fieldsplit_displacement_"),
        "above the threshold: Jacobian-free Krylov, preconditioned by the field split on the nest:\n{log}"
    );
    let (m1, m2) = (mu(&factored), mu(&scalable));
    assert!(
        (m1 - m2).abs() <= 1e-8 * m1.abs(),
        "μ {m2} with the scalable preconditioner against {m1} factored"
    );
}

/// Steady sliding in 3D with the band of the line coupling (`solver.steady_tangent = "band"`,
/// its defaults: MUMPS, reused for ten Newton iterations): two ranks (z-slabs, every material
/// line on one rank, each rank evaluating its own lines) give the serial μ, and the band reaches
/// the state of the local tangent.
#[test]
fn steady_3d_with_the_band_on_two_ranks_gives_the_serial_state() {
    let text = std::fs::read_to_string(scene_path("good/ridges_3d.toml")).unwrap();
    let with = |tangent: &'static str| {
        with_sets(
            &text,
            &[
                ("contact.enforcement", Set::S("penalty")),
                ("loading.method", Set::S("steady")),
                ("loading.steady_shifts", Set::I(2)),
                ("discretization.elements_width", Set::I(4)),
                ("solver.petsc_options", Set::S("")),
                ("solver.steady_tangent", Set::S(tangent)),
            ],
            "ridges_3d.toml",
        )
    };
    let band = with("band");
    let serial = run_scene("steady-3d-band-serial", &band, 1);
    let parallel = run_scene("steady-3d-band-mpi", &band, 2);
    let local = run_scene("steady-3d-local", &with("local"), 1);
    let (a, b, c) = (mu(&serial), mu(&parallel), mu(&local));
    println!(
        "band: serial μ = {a:.15e} ({} linear), 2 ranks μ = {b:.15e}; local μ = {c:.15e} ({} linear)",
        num(&serial, "steady_solve.linear_iterations"),
        num(&local, "steady_solve.linear_iterations")
    );
    assert_eq!(serial["steady_solve"]["tangent"], "band");
    assert!(a > 0.0);
    assert!(
        (a / b - 1.0).abs() < 1e-9,
        "serial μ = {a:e}, two ranks μ = {b:e}"
    );
    assert!(
        (a / c - 1.0).abs() < 1e-7,
        "band μ = {a:e}, local μ = {c:e}"
    );
}

/// Where the steady state jumps between neighbouring surface positions (a contact zone about one
/// element wide, whose μ ramps over the positions and then snaps back), the continuation from the
/// previous position cannot follow; that position is pressed afresh, the run completes, and
/// `result.json` names the position.
#[test]
fn a_position_the_continuation_cannot_reach_is_pressed_afresh() {
    let text =
        std::fs::read_to_string(scene_path("verification/steady_jumping_state.toml")).unwrap();
    let (r, log) = run_scene_with("steady-jumping", &text, 1, &[]);
    let afresh: Vec<u64> = r["steady_solve"]["pressed_afresh"]
        .as_array()
        .expect("steady_solve.pressed_afresh")
        .iter()
        .map(|j| j.as_u64().unwrap())
        .collect();
    assert!(!afresh.is_empty(), "no position was pressed afresh:\n{log}");
    assert!(log.contains("pressing afresh there"), "{log}");
    assert_eq!(r["status"], "complete");
    assert_eq!(r["steady_solve"]["surface_positions"], 8);
    let (m, lo, hi) = (mu(&r), num(&r, "mu.min"), num(&r, "mu.max"));
    assert!(
        lo < m && m < hi,
        "mean μ {m} outside the positions' range {lo} … {hi}"
    );
    // The sawtooth: the positions' μ spread over more than the mean itself.
    assert!(
        hi - lo > m,
        "μ from {lo} to {hi} around {m}: no jump between positions"
    );
    for j in afresh {
        assert!((1..8).contains(&j), "position {j} of 8");
    }
}

/// Pressing far beyond the modulus the sliding excites (5 MPa on a rubber of |G*| ≈ 1 MPa at
/// 1e-4 mm/s), the first pressure step is the nominal `1/pressure_steps` halved until it is at
/// most `0.15·|G*(2πv/λ)|/p0` of the pressure (0.25 → 1/64 here), and the steps grow from
/// there.
#[test]
fn the_first_pressure_step_strains_the_rubber_by_a_tenth() {
    let text =
        std::fs::read_to_string(scene_path("verification/steady_jumping_state.toml")).unwrap();
    let scene = with_sets(
        &text,
        &[
            ("loading.velocity", Set::F(1e-4)),
            ("loading.pressure", Set::F(5.0)),
            ("loading.steady_shifts", Set::I(2)),
        ],
        "steady_jumping_state.toml",
    );
    let (_, dir) = try_run_scene("steady-first-step", &scene, 1, &[]);
    let r = read_json(&dir.join("result.json"));
    assert_eq!(r["status"], "complete");
    // |G*(ω)| of the scene's rubber at ω = 2πv/λ.
    let branches = [
        (120.0, 1.0e-7),
        (80.0, 1.0e-6),
        (50.0, 1.0e-5),
        (25.0, 1.0e-4),
        (12.0, 1.0e-3),
        (6.0, 1.0e-2),
        (3.0, 1.0e-1),
        (1.5, 1.0),
    ];
    let omega = 2.0 * std::f64::consts::PI * 1e-4 / 0.18965379494164888;
    let (mut re, mut im) = (1.0f64, 0.0f64);
    for (g, tau) in branches {
        let wt: f64 = omega * tau;
        re += g * wt * wt / (1.0 + wt * wt);
        im += g * wt / (1.0 + wt * wt);
    }
    let cap = 0.15 * re.hypot(im) / 5.0;
    let mut expected = 0.25;
    while expected > cap {
        expected *= 0.5;
    }
    assert_eq!(expected, 1.0 / 64.0);
    let series = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let first: Vec<&str> = series.lines().nth(1).unwrap().split(',').collect();
    let (t, phase): (f64, &str) = (first[0].parse().unwrap(), first[6]);
    assert_eq!(phase, "pressure");
    assert!(
        (t - expected).abs() <= 1e-9 * expected,
        "first pressure step at {t} of the pressure, expected {expected}"
    );
}
