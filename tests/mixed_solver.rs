//! The scalable solver of the mixed u/p saddle point (`locking = "mixed"`, penalty contact):
//! above the DOF threshold (forced here with `-iterative_above 0`) FGMRES with the
//! Schur-complement field split whose Schur complement is preconditioned by the assembled,
//! scaled pressure mass matrix reaches the state MUMPS finds, on one and two ranks, in the same
//! Newton iterations; `selfp` in its place as well.

mod support;

use support::*;

/// A 3D egg box with the mixed formulation (6 × 4 × 6 elements of degree 2, K/G∞ = 1000,
/// viscoelastic, penalty contact): the pressure ramp and one period of sliding in 4 steps.
fn mixed_egg_box() -> String {
    let text = std::fs::read_to_string(scene_path("good/ridges_3d.toml")).unwrap();
    with_sets(
        &text,
        &[
            ("surface.type", Set::S("egg_box")),
            ("discretization.locking", Set::S("mixed")),
            ("discretization.elements_per_wavelength", Set::I(6)),
            ("discretization.elements_width", Set::I(6)),
            ("contact.enforcement", Set::S("penalty")),
            ("loading.sliding_periods", Set::I(1)),
            ("loading.steps_per_period", Set::I(4)),
            ("solver.petsc_options", Set::S("")),
        ],
        "ridges_3d.toml",
    )
}

/// The column `name` of a run's `timeseries.csv`, one value per step.
fn column(dir: &std::path::Path, name: &str) -> Vec<f64> {
    let series = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|&h| h == name)
        .unwrap_or_else(|| panic!("a {name} column in {header:?}"));
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

/// The iteration counts of `-ksp_converged_reason` in a run's log.
fn krylov_iterations(log: &str) -> Vec<usize> {
    log.lines()
        .filter(|l| l.contains("Linear solve converged"))
        .filter_map(|l| l.split("iterations ").nth(1))
        .filter_map(|n| n.trim().parse().ok())
        .collect()
}

#[test]
fn the_mixed_schur_split_reaches_the_direct_solution() {
    let scene = mixed_egg_box();
    let (direct, dd) = try_run_scene("mixed-direct", &scene, 1, &["-snes_view"]);
    assert_success(&direct, "the direct solver");
    assert!(
        text(&direct).contains("mumps") && !text(&direct).contains("Schur"),
        "below the threshold the mixed saddle point is factored by MUMPS"
    );
    let mu = column(&dd, "mu");
    let tangential = column(&dd, "F_T [Pa*m^2]");
    let normal = column(&dd, "F_N [Pa*m^2]");
    let newton = column(&dd, "newton_iterations");
    let scale = mu.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let force = normal.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 1e-4, "the runs carry friction: {mu:?}");
    for (ranks, schur) in [(1, "user"), (2, "user"), (1, "selfp")] {
        let name = format!("mixed-schur-{ranks}-{schur}");
        let mut args = vec![
            "-iterative_above",
            "0",
            "-ksp_converged_reason",
            "-snes_view",
        ];
        if schur != "user" {
            args.extend(["-pc_fieldsplit_schur_precondition", schur]);
        }
        let (o, dir) = try_run_scene(&name, &scene, ranks, &args);
        assert_success(&o, &name);
        let log = text(&o);
        let expected = if schur == "user" {
            "Preconditioner for the Schur complement formed from user provided matrix"
        } else {
            "Preconditioner for the Schur complement formed from Sp"
        };
        assert!(
            log.contains("FieldSplit with Schur preconditioner")
                && log.contains(expected)
                && log.contains("fieldsplit_displacement_")
                && log.contains("fieldsplit_constraint_")
                && log.contains("type: gamg")
                && log.contains("type: nest"),
            "{name}: the Schur split on the nest:\n{log}"
        );
        let its = krylov_iterations(&log);
        assert!(
            !its.is_empty() && its.iter().all(|&k| k > 1),
            "{name}: the Krylov path reports its iterations: {its:?}"
        );
        if schur == "user" {
            // Measured 14–21 on this mesh; the bound is the target of the scalable path.
            assert!(
                its.iter().all(|&k| k <= 40),
                "{name}: Krylov iterations per Newton step {its:?}"
            );
        }
        let series = column(&dir, "mu");
        assert_eq!(series.len(), mu.len(), "{name}: the same steps");
        let largest = mu
            .iter()
            .zip(&series)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        eprintln!(
            "{name}: Krylov iterations per Newton step {its:?}; largest mu difference {:.1e} of {scale:.6e}",
            largest
        );
        for (k, (a, b)) in mu.iter().zip(&series).enumerate() {
            assert!(
                (a - b).abs() <= 1e-8 * scale,
                "{name}: step {k}: mu {b} against MUMPS's {a}"
            );
        }
        for (what, reference, values) in [
            ("F_N", &normal, column(&dir, "F_N [Pa*m^2]")),
            ("F_T", &tangential, column(&dir, "F_T [Pa*m^2]")),
        ] {
            for (k, (a, b)) in reference.iter().zip(&values).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-8 * force,
                    "{name}: step {k}: {what} {b} against MUMPS's {a}"
                );
            }
        }
        assert_eq!(
            column(&dir, "newton_iterations"),
            newton,
            "{name}: Newton iterations per step"
        );
    }
}
