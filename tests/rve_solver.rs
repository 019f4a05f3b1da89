//! End-to-end properties of the RVE solver that hold for every scene: global equilibrium (the
//! plate reaction balances the contact force) and scenes pulling in only what they need (no
//! history for elastic rubber), in-process; through the binary: quiet progress when the output is
//! not a terminal, divergence reported with step, time and residual without touching earlier
//! results, and the same Jacobian assembled on one and two ranks. The tangent itself is checked
//! in-process against finite differences in `rve_conformance.rs`.

mod support;

use support::*;

const BASE: &str = r#"
version = 1
title = "coarse viscoelastic RVE"
[geometry]
dim = 2
wavelength = 1.0
height = 1.0
[surface]
type = "sinusoid"
amplitude = 0.05
[discretization]
degree = 2
elements_per_wavelength = 12
elements_height = 6
grading = 3.0
locking = "fbar"
[material]
type = "viscoelastic"
shear_modulus = 1.0
bulk_modulus = 50.0
branches = [{ modulus = 4.0, relaxation_time = 0.05 }]
[contact]
penalty = 500.0
[loading]
pressure = 0.3
pressure_steps = 3
velocity = 3.0
sliding_periods = 1
steps_per_period = 12
[solver]
petsc_options = "-ksp_type preonly -pc_type lu"
"#;

/// The element internal forces sum to zero (partition of unity), so at a converged state the
/// reaction at the fixed top DOFs must balance the tangential contact force, and the normal
/// contact force must equal the plate load p·L.
#[test]
fn plate_reaction_balances_contact_force() {
    let r = run_in_process("equilibrium", BASE);
    let f_n = r["forces"]["normal"].as_f64().unwrap();
    let f_t = r["forces"]["tangential_final"].as_f64().unwrap();
    let reaction = r["forces"]["top_reaction_tangential"].as_f64().unwrap();
    assert!((f_n - 0.3).abs() <= 1e-9, "F_N = {f_n}, expected p·L = 0.3");
    assert!(
        f_t.abs() > 1e-4,
        "a viscoelastic slide has friction, F_T = {f_t}"
    );
    assert!(
        (reaction - f_t).abs() <= 1e-8 * f_n,
        "reaction {reaction} vs contact {f_t}"
    );
    let mu = r["mu"]["mean"].as_f64().unwrap();
    assert!(mu > 0.0 && mu < 0.3, "mu = {mu}");
}

/// An elastic scene allocates no history; a viscoelastic one does.
#[test]
fn elastic_scene_allocates_no_history() {
    let elastic = with_sets(
        BASE,
        &[
            ("material.type", Set::S("neo_hookean")),
            ("material.branches", Set::Remove),
        ],
        "BASE",
    );
    assert_eq!(
        run_in_process("no-history", &elastic)["solver"]["history_values"],
        0
    );
    assert!(
        run_in_process("history", BASE)["solver"]["history_values"]
            .as_u64()
            .unwrap()
            > 0
    );
}

/// Without a terminal, a run prints a summary per phase and period, not a line per step: the
/// header (title, groups, BLAS, two warnings), one line for the pressure phase and one for the
/// period, and the result (μ, the error budget, the warning that 3.3 elements span the contact
/// patch, the files) — 11 lines for 15 steps.
#[test]
fn progress_is_quiet_without_a_terminal() {
    let (o, _) = try_run_scene("quiet", BASE, 1, &[]);
    assert_success(&o, "coarse RVE");
    let lines = String::from_utf8_lossy(&o.stdout).lines().count();
    assert!(lines <= 11, "{lines} lines of progress:\n{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("period  1: mu ="));
}

/// A solve that cannot converge stops with the step, the time and the last residual, exits
/// non-zero, and leaves the earlier result in place.
#[test]
fn divergence_is_reported_and_earlier_results_survive() {
    let (o, out) = try_run_scene("diverge-first", BASE, 1, &[]);
    assert_success(&o, "coarse RVE");
    let before = std::fs::read_to_string(out.join("result.json")).unwrap();
    let scene = out.join("scene.toml");
    let hard = with_sets(
        BASE,
        &[
            ("solver.max_newton", Set::I(1)),
            ("loading.max_cutbacks", Set::I(1)),
        ],
        "BASE",
    );
    std::fs::write(&scene, hard).unwrap();
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        !o.status.success(),
        "a one-iteration Newton should not converge:\n{}",
        text(&o)
    );
    let t = text(&o);
    assert!(
        t.contains("Newton diverged at step 1 (pressure phase, load 33 % of p0, t = "),
        "{t}"
    );
    assert!(t.contains("last residual norm"), "{t}");
    assert!(t.contains("after 1 cutbacks"), "{t}");
    assert!(!t.contains("panicked"), "{t}");
    assert_eq!(
        std::fs::read_to_string(out.join("result.json")).unwrap(),
        before
    );
    // The failure is recorded beside the earlier result.
    let failed = read_json(&out.join("result.failed.json"));
    assert_eq!(failed["status"], "failed", "{failed}");
    assert!(
        t.contains("the result.json of the earlier run in this folder is kept"),
        "{t}"
    );
}

/// PETSc's binary matrix format: big-endian header (class id, rows, columns, non-zeros), row
/// lengths, column indices, values.
fn read_petsc_matrix(path: &std::path::Path) -> (Vec<i32>, Vec<i32>, Vec<f64>) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let int = |k: usize| i32::from_be_bytes(b[4 * k..4 * k + 4].try_into().unwrap());
    assert_eq!(int(0), 1211216, "not a PETSc matrix file");
    let (m, nz) = (int(1) as usize, int(3) as usize);
    let lengths: Vec<i32> = (0..m).map(|i| int(4 + i)).collect();
    let cols: Vec<i32> = (0..nz).map(|i| int(4 + m + i)).collect();
    let off = 4 * (4 + m + nz);
    let vals: Vec<f64> = (0..nz)
        .map(|i| f64::from_be_bytes(b[off + 8 * i..off + 8 * i + 8].try_into().unwrap()))
        .collect();
    (lengths, cols, vals)
}

/// Distributed assembly (slab-partitioned elements, row-owned contact, off-rank entries through
/// PETSc's stash) produces the serial Jacobian to round-off and the same converged state.
#[test]
fn one_and_two_ranks_assemble_the_same_jacobian() {
    let scene = with_sets(
        BASE,
        &[
            ("loading.velocity", Set::F(0.0)),
            ("loading.pressure_steps", Set::I(1)),
        ],
        "BASE",
    );
    let dir = scratch("mpi-jacobian");
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    let mut results = Vec::new();
    for ranks in [1, 2] {
        let out = dir.join(format!("out{ranks}"));
        let mat = dir.join(format!("J{ranks}.bin"));
        let view = format!("binary:{}", mat.display());
        let args = [
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-mat_view",
            &view,
        ];
        let o = run_on(ranks, &args);
        assert_success(&o, &format!("{ranks} rank(s)"));
        results.push((read_petsc_matrix(&mat), read_json(&out.join("result.json"))));
    }
    let ((l1, c1, v1), r1) = &results[0];
    let ((l2, c2, v2), r2) = &results[1];
    assert_eq!(r2["solver"]["ranks"], 2);
    assert_eq!(l1, l2, "row lengths differ");
    assert_eq!(c1, c2, "column indices differ");
    let vmax = v1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = v1
        .iter()
        .zip(v2)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        diff <= 1e-12 * vmax,
        "Jacobians differ by {diff:e} (max entry {vmax:e})"
    );
    let (f1, f2) = (
        r1["contact"]["fraction_interpolated"].as_f64().unwrap(),
        r2["contact"]["fraction_interpolated"].as_f64().unwrap(),
    );
    assert!((f1 - f2).abs() <= 1e-10, "contact fraction {f1} vs {f2}");
    let (p1, p2) = (
        r1["contact"]["max_penetration"].as_f64().unwrap(),
        r2["contact"]["max_penetration"].as_f64().unwrap(),
    );
    assert!(
        (p1 - p2).abs() <= 1e-9 * p1.abs(),
        "penetration {p1} vs {p2}"
    );
}

/// The coarse 3D scene (`good/ridges_3d.toml`) as an egg box with penalty contact, one period of
/// sliding in `steps` steps, no solver options, and `extra` keys set.
fn egg_box_penalty(steps: i64, extra: &[(&str, Set)]) -> String {
    let text = std::fs::read_to_string(scene_path("good/ridges_3d.toml")).unwrap();
    let mut sets = vec![
        ("surface.type", Set::S("egg_box")),
        ("contact.enforcement", Set::S("penalty")),
        ("loading.sliding_periods", Set::I(1)),
        ("loading.steps_per_period", Set::I(steps)),
        ("solver.petsc_options", Set::S("")),
    ];
    sets.extend_from_slice(extra);
    with_sets(&text, &sets, "ridges_3d.toml")
}

/// The scalable linear solver (the default above the DOF threshold, forced here with
/// `-iterative_above 0`: Krylov with the plate/displacement field split and GAMG) converges to
/// the state the direct solver finds, on one, two and four ranks (where the plate field is empty
/// on all ranks but one), with the Jacobian stored by fields (a nest) and, the same to 1e-10, as
/// one AIJ matrix.
#[test]
fn the_scalable_solver_reaches_the_direct_solution() {
    let scene = egg_box_penalty(8, &[]);
    let (direct, _) = run_scene_with(
        "scalable-direct",
        &scene,
        1,
        &["-ksp_type", "preonly", "-pc_type", "lu"],
    );
    for ranks in [1, 2, 4] {
        let (r, log) = run_scene_with(
            &format!("scalable-{ranks}"),
            &scene,
            ranks,
            &[
                "-iterative_above",
                "0",
                "-ksp_converged_reason",
                "-snes_view",
            ],
        );
        // The field split reached PETSc: both fields and the displacement block's GAMG.
        assert!(
            log.contains("type: fieldsplit")
                && log.contains("Split number 0")
                && log.contains("fieldsplit_displacement_")
                && log.contains("fieldsplit_plate_"),
            "{ranks} rank(s): the scalable path is the displacement/plate field split:\n{log}"
        );
        let its = krylov_iterations(&log);
        assert!(
            !its.is_empty() && its.iter().all(|&k| k > 1),
            "{ranks} rank(s): the Krylov path reports its iterations: {its:?}"
        );
        // Its Jacobian is stored by fields (a nest of AIJ blocks, no extracted copies).
        assert!(
            log.contains("type: nest"),
            "{ranks} rank(s): the scalable path's Jacobian is a nest of field blocks:\n{log}"
        );
        let (m1, m2) = (mu(&direct), mu(&r));
        assert!(
            (m1 - m2).abs() <= 1e-6 * m1.abs(),
            "{ranks} rank(s): mu {m2} against the direct solver's {m1}"
        );
        // The same field split on one AIJ matrix (blocks extracted by PETSc) gives the same μ.
        let (aij, log) = run_scene_with(
            &format!("scalable-aij-{ranks}"),
            &scene,
            ranks,
            &["-iterative_above", "0", "-jacobian_aij", "-snes_view"],
        );
        assert!(
            log.contains("fieldsplit_displacement_") && !log.contains("type: nest"),
            "{ranks} rank(s): -jacobian_aij keeps the AIJ Jacobian:\n{log}"
        );
        let m3 = mu(&aij);
        assert!(
            (m3 - m2).abs() <= 1e-10 * m2.abs(),
            "{ranks} rank(s): mu {m3} with the AIJ Jacobian against {m2} with the nest"
        );
    }
}

/// Four ranks on a 3D RVE of 3 × 3 elements in x × z split it into a 2 × 2 grid of parts in x
/// and z (each rank numbering its control points' DOFs as one contiguous range); the converged
/// contact state equals the serial one.
#[test]
fn four_ranks_on_an_x_z_grid_reach_the_serial_state() {
    let text = std::fs::read_to_string(scene_path("good/ridges_3d.toml")).unwrap();
    let scene = with_sets(
        &text,
        &[
            ("surface.type", Set::S("egg_box")),
            ("discretization.elements_per_wavelength", Set::I(3)),
            ("discretization.elements_width", Set::I(3)),
            ("contact.enforcement", Set::S("penalty")),
            ("loading.velocity", Set::F(0.0)),
            ("loading.pressure_steps", Set::I(2)),
            (
                "solver.petsc_options",
                Set::S("-ksp_type preonly -pc_type lu"),
            ),
        ],
        "ridges_3d.toml",
    );
    let serial = run_scene("xz-grid-1", &scene, 1);
    let grid = run_scene("xz-grid-4", &scene, 4);
    assert_eq!(grid["solver"]["ranks"], 4);
    for key in ["max_penetration", "fraction"] {
        let (a, b) = (
            serial["contact"][key].as_f64().unwrap(),
            grid["contact"][key].as_f64().unwrap(),
        );
        assert!(
            (a - b).abs() <= 1e-10 * a.abs().max(1e-30),
            "contact.{key}: {a} serial, {b} on four ranks"
        );
    }
}

/// The iteration counts of `-ksp_converged_reason` in a run's log.
fn krylov_iterations(log: &str) -> Vec<usize> {
    log.lines()
        .filter_map(|l| l.split("iterations ").nth(1))
        .filter_map(|n| n.trim().parse().ok())
        .collect()
}

/// The `mu` column of a run's `timeseries.csv`, one value per step.
fn mu_series(dir: &std::path::Path) -> Vec<f64> {
    column_series(dir, "mu")
}

/// The column `name` of a run's `timeseries.csv`, one value per step.
fn column_series(dir: &std::path::Path, name: &str) -> Vec<f64> {
    let series = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = header
        .iter()
        .position(|&h| h == name)
        .unwrap_or_else(|| panic!("a {name} column"));
    lines
        .map(|l| l.split(',').nth(column).unwrap().parse().unwrap())
        .collect()
}

/// Without solver options, a system below the DOF threshold is factored (`preonly`, LU by
/// MUMPS), not left to PETSc's own default of GMRES with ILU(0): the 3D egg box with penalty
/// contact presses and slides with it.
#[test]
fn a_small_run_without_solver_options_is_factored() {
    let scene = egg_box_penalty(4, &[]);
    for ranks in [1, 2] {
        let (_, log) = run_scene_with(
            &format!("small-default-{ranks}"),
            &scene,
            ranks,
            &["-snes_view"],
        );
        assert!(
            log.contains("type: preonly") && log.contains("type: lu") && log.contains("mumps"),
            "{ranks} rank(s): the default below the threshold is LU by MUMPS:\n{log}"
        );
        assert!(
            !log.contains("type: ilu") && !log.contains("type: gmres"),
            "{ranks} rank(s): no GMRES/ILU by default:\n{log}"
        );
    }
}

/// An RVE of 2 × 2 egg-box periods on the same mesh per period as one of a single period solves
/// the same problem when the state is periodic with the surface: μ and the contact fraction of
/// every step agree. (The 4 × 4-period RVE of 113 569 DOFs in docs/scaling.md reproduces its
/// one-period counterpart the same way.)
#[test]
fn an_rve_of_several_egg_box_periods_reproduces_one_period() {
    let one = egg_box_penalty(6, &[]);
    let four = egg_box_penalty(
        6,
        &[
            ("geometry.periods", Set::I(2)),
            ("geometry.width_periods", Set::I(2)),
            ("discretization.elements_width", Set::I(6)),
        ],
    );
    let (o1, d1) = try_run_scene("tiling-1x1", &one, 1, &[]);
    assert_success(&o1, "one period");
    let (o4, d4) = try_run_scene("tiling-2x2", &four, 2, &[]);
    assert_success(&o4, "2 x 2 periods");
    let (r1, r4) = (
        read_json(&d1.join("result.json")),
        read_json(&d4.join("result.json")),
    );
    assert!(
        num(&r4, "solver.dofs") > 3.5 * num(&r1, "solver.dofs"),
        "the 2 x 2 RVE has four times the unknowns"
    );
    let (s1, s4) = (mu_series(&d1), mu_series(&d4));
    assert_eq!(s1.len(), s4.len(), "the same steps");
    let scale = s1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 1e-4, "the runs carry friction: {s1:?}");
    for (k, (a, b)) in s1.iter().zip(&s4).enumerate() {
        assert!(
            (a - b).abs() <= 1e-8 * scale,
            "step {k}: mu {b} (2 x 2) against {a} (1 x 1)"
        );
    }
    let (f1, f4) = (num(&r1, "contact.fraction"), num(&r4, "contact.fraction"));
    assert!(
        (f1 - f4).abs() <= 1e-8,
        "contact fraction {f4} against {f1}"
    );
}

/// With Lagrange-multiplier contact, the scalable path (forced with `-iterative_above 0`) is the
/// Schur-complement field split between the displacement and the plate with the multipliers,
/// with the augmented-Lagrangian transformation of the displacement block (and, with
/// `-contact_augmentation 0`, without it); on one and two ranks it reaches the state MUMPS finds
/// (μ and the contact fraction of every step of a period of sliding) in the same Newton
/// iterations.
#[test]
fn the_schur_split_for_contact_multipliers_reaches_the_direct_solution() {
    let scene = egg_box_penalty(4, &[("contact.enforcement", Set::S("lagrange_multiplier"))]);
    let (direct, dd) = try_run_scene("schur-direct", &scene, 1, &["-snes_view"]);
    assert_success(&direct, "the direct solver");
    assert!(
        text(&direct).contains("mumps") && !text(&direct).contains("Schur"),
        "below the threshold the multipliers are factored by MUMPS"
    );
    let reference = mu_series(&dd);
    let newton = column_series(&dd, "newton_iterations");
    let fraction = num(&read_json(&dd.join("result.json")), "contact.fraction");
    let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 1e-4, "the runs carry friction: {reference:?}");
    for (ranks, extra) in [(1, None), (2, None), (1, Some("0"))] {
        let mut args = vec![
            "-iterative_above",
            "0",
            "-ksp_converged_reason",
            "-snes_view",
        ];
        if let Some(gamma) = extra {
            args.extend(["-contact_augmentation", gamma]);
        }
        let name = format!("schur-{ranks}-{}", extra.unwrap_or("default"));
        let (o, dir) = try_run_scene(&name, &scene, ranks, &args);
        assert_success(&o, &name);
        let log = text(&o);
        assert!(
            log.contains("FieldSplit with Schur preconditioner")
                && log.contains("fieldsplit_displacement_")
                && log.contains("fieldsplit_constraint_")
                && log.contains("type: nest"),
            "{name}: the Schur split on the nest:\n{log}"
        );
        let its = krylov_iterations(&log);
        assert!(
            !its.is_empty() && its.iter().all(|&k| k > 1),
            "{name}: the Krylov path reports its iterations: {its:?}"
        );
        let series = mu_series(&dir);
        assert_eq!(series.len(), reference.len(), "{name}: the same steps");
        for (k, (a, b)) in reference.iter().zip(&series).enumerate() {
            // Measured: 6e-12 (KSP to 1e-8 relative, Newton to its tolerance).
            assert!(
                (a - b).abs() <= 1e-9 * scale,
                "{name}: step {k}: mu {b} against MUMPS's {a}"
            );
        }
        // Exact Newton directions (to the Krylov tolerance) keep MUMPS's Newton iterations: a
        // right-hand side left untransformed takes 50 iterations instead of 29.
        assert_eq!(
            column_series(&dir, "newton_iterations"),
            newton,
            "{name}: Newton iterations per step"
        );
        let f = num(&read_json(&dir.join("result.json")), "contact.fraction");
        assert!(
            (f - fraction).abs() <= 1e-10,
            "{name}: contact fraction {f} against MUMPS's {fraction}"
        );
    }
}
