//! Invariances of the homogenized friction coefficient (issue 6, "Must show" 3, 4 and 6): the
//! same dimensionless groups in two unit systems, serial against two MPI ranks (2D and 3D), and 3D
//! ridges invariant in z against plane strain.
//!
//! Base scene: `tests/scenes/verification/friction_finite_strain.toml` (h/λ = 0.05, p0 = 0.5 G∞,
//! partial contact, K/G∞ = 100, vτ/λ = 1/(2π), penalty contact).

mod support;

use support::*;

const SCENE: &str = "friction_finite_strain.toml";

/// The base scene in mm, MPa, s and the same groups in m, Pa, ms (λ = 1e-3 m, G∞ = 1e6 Pa,
/// τ = 10 ms, v = λ/(2πτ)) give μ equal to 1e-6 relative. The solver tolerances are
/// scaled by G∞ λ^{d-1} and the penalty by G∞/λ, so the two discrete problems are the same up to
/// round-off and the Newton tolerance (1e-9 relative).
#[test]
fn equal_dimensionless_groups_in_other_units_give_equal_friction() {
    let short = [("loading.steps_per_period", Set::I(16))];
    let a = run_in_process("friction-units-mm", &scene(SCENE, &short));
    let lambda = 1e-3;
    let tau = 10.0;
    let b = run_in_process(
        "friction-units-m",
        &scene(
            SCENE,
            &[
                ("loading.steps_per_period", Set::I(16)),
                ("units.length", Set::S("m")),
                ("units.stress", Set::S("Pa")),
                ("units.time", Set::S("ms")),
                ("geometry.wavelength", Set::F(lambda)),
                ("geometry.height", Set::F(lambda)),
                ("surface.amplitude", Set::F(0.05 * lambda)),
                ("material.shear_modulus", Set::F(1e6)),
                ("material.bulk_modulus", Set::F(1e8)),
                ("loading.pressure", Set::F(5e5)),
                (
                    "loading.velocity",
                    Set::F(lambda / (2.0 * std::f64::consts::PI * tau)),
                ),
                ("material.branches", Set::Branches(&[(9e6, 10.0)])),
            ],
        ),
    );
    for (k, va) in a["dimensionless"].as_object().unwrap() {
        let (x, y) = (
            va.as_f64().unwrap(),
            b["dimensionless"][k].as_f64().unwrap(),
        );
        assert!(
            (x - y).abs() <= 1e-12 * x.abs().max(1.0),
            "group {k}: {x} vs {y}"
        );
    }
    let (ma, mb) = (mu(&a), mu(&b));
    println!(
        "μ(mm, MPa, s) = {ma:.15e}, μ(m, Pa, ms) = {mb:.15e}, relative difference {:e}",
        (ma - mb).abs() / ma.abs()
    );
    assert!(ma > 1e-2, "the scene should show friction, μ = {ma:e}");
    assert!((ma - mb).abs() <= 1e-6 * ma.abs(), "μ = {ma:e} vs {mb:e}");
}

/// `mpirun -n 2` reproduces the serial μ to 1e-8 relative on the 2D scene: both runs assemble the
/// same element and contact contributions and MUMPS solves to round-off, so only the summation
/// order differs.
#[test]
fn two_ranks_reproduce_the_serial_friction_in_2d() {
    let text = scene(SCENE, &[("loading.steps_per_period", Set::I(16))]);
    let serial = run_scene("friction-mpi-2d-serial", &text, 1);
    let parallel = run_scene("friction-mpi-2d-parallel", &text, 2);
    assert_eq!(parallel["solver"]["ranks"], 2);
    let (a, b) = (mu(&serial), mu(&parallel));
    println!(
        "2D: serial μ = {a:.15e} ({:.1} s), 2 ranks μ = {b:.15e} ({:.1} s)",
        wall_s(&serial),
        wall_s(&parallel)
    );
    assert!(
        (a - b).abs() <= 1e-8 * a.abs(),
        "serial μ = {a:e}, 2 ranks μ = {b:e}"
    );
}

/// With Lagrange multipliers (owned by the last rank) `mpirun -n 2` reproduces the serial μ to
/// 1e-10 relative, in 2D and on the coarse 3D ridges.
#[test]
fn two_ranks_reproduce_the_serial_friction_with_lagrange_multipliers() {
    let lm = ("contact.enforcement", Set::S("lagrange_multiplier"));
    let two_d = scene(SCENE, &[("loading.steps_per_period", Set::I(16)), lm]);
    let three_d = scene(
        SCENE,
        &[
            ("loading.steps_per_period", Set::I(8)),
            ("discretization.elements_per_wavelength", Set::I(4)),
            ("discretization.elements_height", Set::I(4)),
            ("geometry.dim", Set::I(3)),
            ("geometry.width_periods", Set::I(1)),
            ("surface.type", Set::S("ridges")),
            (
                "solver.petsc_options",
                Set::S("-ksp_type preonly -pc_type lu -pc_factor_mat_solver_type mumps"),
            ),
            lm,
        ],
    );
    for (name, text) in [("2d", two_d), ("3d", three_d)] {
        let serial = run_scene(&format!("friction-mpi-lm-{name}-serial"), &text, 1);
        let parallel = run_scene(&format!("friction-mpi-lm-{name}-parallel"), &text, 2);
        assert_eq!(parallel["solver"]["ranks"], 2);
        assert_eq!(num(&serial, "solver.uzawa_updates"), 0.0);
        let (a, b) = (mu(&serial), mu(&parallel));
        println!(
            "{name}, Lagrange multipliers: serial μ = {a:.15e} ({} Newton), 2 ranks μ = {b:.15e} ({} Newton)",
            num(&serial, "solver.newton_iterations"),
            num(&parallel, "solver.newton_iterations")
        );
        assert!(
            (a - b).abs() <= 1e-10 * a.abs(),
            "{name}: serial μ = {a:e}, 2 ranks μ = {b:e}"
        );
    }
}

/// The coarse 3D ridges scene (4 × 4 × 4 elements, p = 2) on two ranks against serial (1e-8
/// relative), and against the plane-strain scene with the same x-y mesh (2 %). With
/// `locking = "none"` the z-invariant 3D solution is plane strain exactly (checked to 1e-8); with
/// F-bar the 3D scaling (J̄/J)^{1/3} of all of F differs from the plane-strain scaling
/// (J̄/J)^{1/2} of its in-plane block, a discretization difference (0.13 % on this mesh).
#[test]
fn ridges_in_3d_reproduce_plane_strain_and_the_serial_run() {
    let coarse = |extra: &[(&str, Set)], dim3: bool| {
        let mut sets = vec![
            ("discretization.elements_per_wavelength", Set::I(4)),
            ("discretization.elements_height", Set::I(4)),
            ("loading.steps_per_period", Set::I(8)),
        ];
        if dim3 {
            sets.extend([
                ("geometry.dim", Set::I(3)),
                ("geometry.width_periods", Set::I(1)),
                ("surface.type", Set::S("ridges")),
            ]);
        }
        sets.extend_from_slice(extra);
        scene(SCENE, &sets)
    };
    let plane = run_scene("friction-3d-plane", &coarse(&[], false), 1);
    let serial = run_scene("friction-3d-serial", &coarse(&[], true), 1);
    let parallel = run_scene("friction-3d-parallel", &coarse(&[], true), 2);
    let none = [("discretization.locking", Set::S("none"))];
    let plane_none = run_scene("friction-3d-plane-nolocking", &coarse(&none, false), 1);
    let solid_none = run_scene("friction-3d-solid-nolocking", &coarse(&none, true), 1);
    let (m2, m3s, m3p) = (mu(&plane), mu(&serial), mu(&parallel));
    let (n2, n3) = (mu(&plane_none), mu(&solid_none));
    println!(
        "F-bar: 2D μ = {m2:.10e}, 3D serial {m3s:.15e} ({:.1} s), 3D 2 ranks {m3p:.15e} ({:.1} s), 3D/2D − 1 = {:+.2e}; \
         no locking treatment: 2D {n2:.12e}, 3D {n3:.12e}",
        wall_s(&serial),
        wall_s(&parallel),
        m3p / m2 - 1.0
    );
    assert!(
        (m3s - m3p).abs() <= 1e-8 * m3s.abs(),
        "3D serial μ = {m3s:e}, 2 ranks μ = {m3p:e}"
    );
    assert!(
        (m3p / m2 - 1.0).abs() < 0.02,
        "3D μ = {m3p:e} vs plane strain {m2:e}"
    );
    assert!(
        (n3 - n2).abs() <= 1e-8 * n2.abs(),
        "without F-bar: 3D μ = {n3:e} vs plane strain {n2:e}"
    );
}

/// The same dimensionless scene with every stress scaled by 1e-30, 1 and 1e30 runs identically
/// with the default solver (LU): the system reaches the solver scaled by a power of two near the
/// inverse force scale, so LU's absolute zero-pivot threshold means the same in any units (at
/// G∞ = 1e-30 every unscaled pivot is below it). μ agrees to 1e-10, the Newton iterations exactly.
#[test]
fn stresses_scaled_by_1e30_either_way_give_the_same_friction() {
    let base = std::fs::read_to_string(scene_path("stability/degree_2.toml")).unwrap();
    let run_at = |s: f64| {
        let branches: &'static [(f64, f64)] = Box::leak(Box::new([(9.0 * s, 1.0)]));
        let text = with_sets(
            &base,
            &[
                ("material.shear_modulus", Set::F(s)),
                ("material.bulk_modulus", Set::F(100.0 * s)),
                ("material.branches", Set::Branches(branches)),
                ("loading.pressure", Set::F(0.5 * s)),
            ],
            "degree_2.toml",
        );
        run_scene(&format!("friction-stress-scale-{s:e}"), &text, 1)
    };
    let reference = run_at(1.0);
    let m = mu(&reference);
    assert!(m > 0.05, "μ = {m}");
    for s in [1e-30, 1e30] {
        let r = run_at(s);
        println!("stresses × {s:e}: μ = {:.15e} (× 1: {m:.15e})", mu(&r));
        assert!(
            (mu(&r) - m).abs() <= 1e-10 * m,
            "stresses × {s:e}: μ = {} vs {m}",
            mu(&r)
        );
        assert_eq!(
            num(&r, "solver.newton_iterations"),
            num(&reference, "solver.newton_iterations"),
            "stresses × {s:e}"
        );
        assert_eq!(r["status"], reference["status"]);
    }
}
