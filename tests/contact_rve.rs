//! Contact mechanics of the RVE end to end: the global tangent against PETSc's finite differences
//! (3D, through the `rubberfric run` binary; the 2D and 3D tangents of every surface and
//! enforcement are checked in-process in `rve_conformance.rs`), the contact patch test,
//! Westergaard's sinusoidal contact, and the penalty error against the augmented Lagrangian.
//!
//! The small cases run in this process with the dense Newton solver ([`run_in_process`]); the
//! fine Westergaard mesh and the PETSc Jacobian check run the binary as a subprocess. Lengths are in units of the wavelength
//! `λ = 1` and stresses in units of the shear modulus `G = 1` throughout, so the dimensionless
//! contact penalty of a scene is also its penalty stiffness `ε` (stress per length).

mod support;

use rubberfric::material::prony::{
    plane_strain_modulus_real, westergaard_contact_half_width, westergaard_full_contact_pressure,
};
use serde_json::Value;
use support::*;

/// A scene of the RVE problem, written as TOML by [`Spec::toml`].
#[derive(Clone, Debug)]
struct Spec {
    dim: u32,
    height: f64,
    /// The body of the `[surface]` section, e.g. `type = "flat"`.
    surface: String,
    degree: u32,
    elements_x: u32,
    elements_y: u32,
    grading: f64,
    locking: &'static str,
    /// The body of the `[material]` section.
    material: String,
    enforcement: &'static str,
    penalty: f64,
    tolerance: f64,
    max_uzawa: u32,
    pressure: f64,
    pressure_steps: u32,
    velocity: f64,
    steps_per_period: u32,
    rtol: f64,
    /// Absolute Newton tolerance in units of `G∞·λ` (the scene default 1e-10).
    atol: f64,
}

fn neo_hookean(bulk: f64) -> String {
    format!("type = \"neo_hookean\"\nshear_modulus = 1.0\nbulk_modulus = {bulk:e}")
}

/// One Maxwell branch `G1 = 4 G∞`, `τ = 0.1` (with `v = 1`: `vτ/λ = 0.1`, near the loss peak).
fn viscoelastic(bulk: f64) -> String {
    format!(
        "type = \"viscoelastic\"\nshear_modulus = 1.0\nbulk_modulus = {bulk:e}\n\
         branches = [{{ modulus = 4.0, relaxation_time = 0.1 }}]"
    )
}

impl Spec {
    /// A 2D Neo-Hookean block (`K/G = 20`) on a flat surface under `p0 = 0.1 G`, penalty 1000.
    fn flat_2d() -> Spec {
        Spec {
            dim: 2,
            height: 0.5,
            surface: "type = \"flat\"".into(),
            degree: 2,
            elements_x: 4,
            elements_y: 3,
            grading: 1.0,
            locking: "fbar",
            material: neo_hookean(20.0),
            enforcement: "penalty",
            penalty: 1000.0,
            tolerance: 1e-3,
            max_uzawa: 20,
            pressure: 0.1,
            pressure_steps: 2,
            velocity: 0.0,
            steps_per_period: 4,
            rtol: 1e-9,
            atol: 1e-10,
        }
    }

    /// A 2D sinusoid `h/λ = 0.05` under `p0 = 0.1 G`: partial contact (`p* ≈ 0.62 G`).
    fn sinusoid_2d() -> Spec {
        Spec {
            height: 1.0,
            surface: "type = \"sinusoid\"\namplitude = 0.05".into(),
            elements_x: 12,
            elements_y: 4,
            grading: 3.0,
            penalty: 200.0,
            ..Spec::flat_2d()
        }
    }

    fn toml(&self) -> String {
        format!(
            "version = 1\n\
             [geometry]\ndim = {dim}\nwavelength = 1.0\nheight = {height:e}\n\
             [surface]\n{surface}\n\
             [discretization]\ndegree = {degree}\nelements_per_wavelength = {ex}\nelements_height = {ey}\n\
             grading = {grading:e}\nlocking = \"{locking}\"\n\
             [material]\n{material}\n\
             [contact]\nenforcement = \"{enforcement}\"\npenalty = {penalty:e}\ntolerance = {tolerance:e}\n\
             max_uzawa = {max_uzawa}\n\
             [loading]\npressure = {pressure:e}\npressure_steps = {steps}\nvelocity = {velocity:e}\n\
             sliding_periods = 1\nsteps_per_period = {spp}\n\
             [solver]\npetsc_options = \"-ksp_type preonly -pc_type lu\"\nrtol = {rtol:e}\natol = {atol:e}\nmax_newton = 40\n\
             [output]\nno_plots = true\n",
            dim = self.dim,
            height = self.height,
            surface = self.surface,
            degree = self.degree,
            ex = self.elements_x,
            ey = self.elements_y,
            grading = self.grading,
            locking = self.locking,
            material = self.material,
            enforcement = self.enforcement,
            penalty = self.penalty,
            tolerance = self.tolerance,
            max_uzawa = self.max_uzawa,
            pressure = self.pressure,
            steps = self.pressure_steps,
            velocity = self.velocity,
            spp = self.steps_per_period,
            rtol = self.rtol,
            atol = self.atol,
        )
    }
}

/// Runs `spec` serially in the scratch directory `name` with extra PETSc options; returns
/// `result.json` and the log (stdout + stderr).
fn solve(name: &str, spec: &Spec, extra: &[&str]) -> (Value, String) {
    run_scene_with(name, &spec.toml(), 1, extra)
}

/// Runs `spec` in this process; returns the `result.json` document.
fn solve_here(name: &str, spec: &Spec) -> Value {
    run_in_process(name, &spec.toml())
}

// ---------------------------------------------------------------------------------------------
// 1. Global tangent
// ---------------------------------------------------------------------------------------------

/// Bound on `||J − Jfd||_F/||J||_F`. PETSc's forward difference with step `h ≈ √ε_mach·|x|` has a
/// truncation error `~ h·|R''|/|R'|` and a round-off error `~ ε_mach·|R|/h`, about 1e-8 relative
/// for these scenes (K/G ≤ 20, ε ≤ 1000 G/λ). A missing or wrong term of the contact tangent —
/// the curvature term, the outer product `G_A ⊗ G_A`, the F-bar or viscous part — shows as a
/// ratio of order 1e-3 or more, so 1e-6 separates them by two decades each side.
const TANGENT_BOUND: f64 = 1e-6;

/// Runs `spec` under `-snes_test_jacobian`, checks every Newton iterate's ratio against
/// [`TANGENT_BOUND`] and that the final state is in partial contact when `partial` (some but not
/// all slave control points active, so that the comparison includes nodes in and out of contact)
/// or in full contact otherwise. Returns the largest ratio.
fn check_tangent(name: &str, spec: &Spec, partial: bool) -> f64 {
    let (v, log) = solve(name, spec, &["-snes_test_jacobian"]);
    let ratios = snes_test_jacobian_ratios(&log);
    assert!(
        !ratios.is_empty(),
        "{name}: -snes_test_jacobian printed no comparison:\n{log}"
    );
    let worst = ratios.iter().copied().fold(0.0, f64::max);
    let active = num(&v, "contact.active_nodes") as u32;
    let nodes = spec.elements_x.pow(spec.dim - 1);
    eprintln!(
        "{name}: {} Jacobian checks, largest ratio {worst:.3e}, {active}/{nodes} nodes active",
        ratios.len()
    );
    for (i, &q) in ratios.iter().enumerate() {
        assert!(
            q < TANGENT_BOUND,
            "{name}: check {i}: ||J - Jfd||/||J|| = {q:e} (all: {ratios:?})"
        );
    }
    if partial {
        assert!(
            active > 0 && active < nodes,
            "{name}: expected partial contact, {active} of {nodes} nodes active"
        );
    } else {
        assert_eq!(active, nodes, "{name}: expected full contact");
    }
    worst
}

/// 3D, coarse (4×3×4 elements, p = 2): flat full contact, ridges and egg box (`h/λ = 0.02`) in
/// partial contact, penalty and augmented Lagrangian, Neo-Hookean and viscoelastic.
#[test]
fn tangent_matches_fd_3d() {
    let base = Spec {
        dim: 3,
        elements_x: 4,
        elements_y: 3,
        grading: 2.0,
        height: 1.0,
        pressure_steps: 1,
        ..Spec::sinusoid_2d()
    };
    check_tangent(
        "tangent-flat-3d",
        &Spec {
            surface: "type = \"flat\"".into(),
            ..base.clone()
        },
        false,
    );
    check_tangent(
        "tangent-ridges-3d",
        &Spec {
            surface: "type = \"ridges\"\namplitude = 0.02".into(),
            ..base.clone()
        },
        true,
    );
    // Six elements per wavelength: the egg box touches at isolated crests, and on four elements
    // the weighted gaps of the first iterate are all positive (see the report on the initial
    // guess); partial contact is reached on six.
    let egg = Spec {
        elements_x: 6,
        surface: "type = \"egg_box\"\namplitude = 0.02".into(),
        enforcement: "augmented_lagrangian",
        tolerance: 1e-3,
        material: viscoelastic(20.0),
        locking: "none",
        ..base
    };
    check_tangent("tangent-eggbox-3d-al-visco", &egg.clone(), true);
    // Lagrange multipliers: the multiplier couplings and the complementarity rows.
    check_tangent(
        "tangent-eggbox-3d-lm-visco",
        &Spec {
            enforcement: "lagrange_multiplier",
            ..egg
        },
        true,
    );
}

/// 2D, sinusoid in partial contact, Lagrange multipliers, p = 1, 2, 3: the global tangent with
/// the complementarity rows against PETSc's finite differences.
#[test]
fn tangent_matches_fd_2d_lagrange_multipliers() {
    for degree in 1..=3 {
        let spec = Spec {
            degree,
            enforcement: "lagrange_multiplier",
            material: viscoelastic(20.0),
            velocity: 1.0,
            ..Spec::sinusoid_2d()
        };
        check_tangent(&format!("tangent-2d-lm-p{degree}"), &spec, true);
    }
}

/// The mixed formulation through PETSc: 2D sinusoid in partial contact with Lagrange
/// multipliers and viscous history at K/G∞ = 1e4 (the pressure rows and their couplings), and a
/// coarse 3D egg box (6 × 3 × 6 elements, the smallest the sub-grid pressure mesh allows).
#[test]
fn tangent_matches_fd_mixed() {
    let spec = Spec {
        enforcement: "lagrange_multiplier",
        material: viscoelastic(1e4),
        velocity: 1.0,
        locking: "mixed",
        ..Spec::sinusoid_2d()
    };
    check_tangent("tangent-2d-lm-mixed", &spec, true);
    let egg = Spec {
        dim: 3,
        elements_x: 6,
        elements_y: 3,
        grading: 2.0,
        pressure_steps: 1,
        surface: "type = \"egg_box\"\namplitude = 0.02".into(),
        enforcement: "lagrange_multiplier",
        material: viscoelastic(20.0),
        locking: "mixed",
        ..Spec::sinusoid_2d()
    };
    check_tangent("tangent-eggbox-3d-lm-mixed", &egg, true);
}

// ---------------------------------------------------------------------------------------------
// 2. Contact patch test
// ---------------------------------------------------------------------------------------------

/// Bound on the relative deviation of the nodal contact pressures from `p0`. Under a uniform
/// pressure on a flat surface the exact solution (uniform compression, `u_x = 0`) lies in every
/// NURBS space, and the mortar weighted gaps of a uniform gap are `g·m_A` at every node, so the
/// nodal pressures equal `p0` up to round-off and the Newton residual; 1e-10 leaves about four
/// decades above the round-off of `p0·(1 + κ ε_mach)` for these small, well-conditioned systems.
const PATCH_BOUND: f64 = 1e-10;

/// Presses a block on a flat surface with `p0 = 0.1 G` and checks that every slave node is active
/// and carries `p0`: returns `(max − min)/p0` and `max |p_A − p0|/p0`.
fn check_patch(name: &str, spec: &Spec) -> (f64, f64) {
    let v = solve_here(name, spec);
    let p0 = spec.pressure;
    let (lo, hi) = (
        num(&v, "contact.nodal_pressure_min"),
        num(&v, "contact.nodal_pressure_max"),
    );
    let spread = (hi - lo) / p0;
    let error = ((hi - p0).abs()).max((lo - p0).abs()) / p0;
    let active = num(&v, "contact.active_nodes") as u32;
    let nodes = spec.elements_x.pow(spec.dim - 1);
    eprintln!(
        "{name}: p = {}, {}x{} elements, grading {}, {}: spread {spread:.2e}, |p_A - p0|/p0 ≤ {error:.2e}, F_N = {}",
        spec.degree, spec.elements_x, spec.elements_y, spec.grading, spec.enforcement, num(&v, "forces.normal")
    );
    assert_eq!(active, nodes, "{name}: every slave node must be in contact");
    assert!(
        spread <= PATCH_BOUND,
        "{name}: nodal pressures range over [{lo:e}, {hi:e}], spread {spread:e}"
    );
    assert!(
        error <= PATCH_BOUND,
        "{name}: nodal pressures [{lo:e}, {hi:e}] differ from p0 = {p0:e} by {error:e}"
    );
    // The top face has area λ (2D, per unit depth) or λ² (3D) with λ = 1.
    let force = num(&v, "forces.normal");
    assert!(
        (force - p0).abs() <= PATCH_BOUND * p0,
        "{name}: total contact force {force:e} ≠ p0·A = {p0:e}"
    );
    (spread, error)
}

/// The meshes of the 2D patch test: (elements along x, elements over the height, grading).
/// Several x-to-y ratios and a geometrically graded mesh; degree p needs at least p + 1 elements
/// along the periodic x direction.
const PATCH_MESHES_2D: [(u32, u32, f64); 4] = [(4, 5, 1.0), (7, 2, 1.0), (5, 4, 6.0), (9, 3, 2.5)];

/// 2D contact patch test, penalty, p = 1, 2, 3 on all meshes of [`PATCH_MESHES_2D`].
#[test]
fn patch_test_uniform_pressure_2d_penalty() {
    for degree in 1..=3 {
        for (ex, ey, grading) in PATCH_MESHES_2D {
            let spec = Spec {
                degree,
                elements_x: ex,
                elements_y: ey,
                grading,
                rtol: 1e-13,
                ..Spec::flat_2d()
            };
            check_patch(&format!("patch-2d-pen-p{degree}-{ex}x{ey}"), &spec);
        }
    }
}

/// 2D contact patch test with the augmented Lagrangian (multipliers after Uzawa updates), with
/// the standard displacement formulation and F-bar.
#[test]
fn patch_test_uniform_pressure_2d_augmented_lagrangian() {
    for degree in 1..=3 {
        for (k, (ex, ey, grading)) in PATCH_MESHES_2D.into_iter().enumerate() {
            let spec = Spec {
                degree,
                elements_x: ex,
                elements_y: ey,
                grading,
                enforcement: "augmented_lagrangian",
                penalty: 100.0,
                tolerance: 1e-8,
                locking: if k % 2 == 0 { "fbar" } else { "none" },
                rtol: 1e-13,
                ..Spec::flat_2d()
            };
            check_patch(&format!("patch-2d-al-p{degree}-{ex}x{ey}"), &spec);
        }
    }
}

/// 2D contact patch test with Lagrange multipliers (semismooth Newton), p = 1, 2, 3.
#[test]
fn patch_test_uniform_pressure_2d_lagrange_multipliers() {
    for degree in 1..=3 {
        for (k, (ex, ey, grading)) in PATCH_MESHES_2D.into_iter().enumerate() {
            let spec = Spec {
                degree,
                elements_x: ex,
                elements_y: ey,
                grading,
                enforcement: "lagrange_multiplier",
                locking: if k % 2 == 0 { "fbar" } else { "none" },
                rtol: 1e-13,
                ..Spec::flat_2d()
            };
            check_patch(&format!("patch-2d-lm-p{degree}-{ex}x{ey}"), &spec);
        }
    }
}

/// 3D contact patch test with Lagrange multipliers, p = 1, 2, 3, on a graded mesh.
#[test]
fn patch_test_uniform_pressure_3d_lagrange_multipliers() {
    for degree in 1..=3 {
        let spec = Spec {
            dim: 3,
            degree,
            elements_x: 4,
            elements_y: 3,
            grading: 4.0,
            enforcement: "lagrange_multiplier",
            pressure_steps: 1,
            rtol: 1e-13,
            ..Spec::flat_2d()
        };
        check_patch(&format!("patch-3d-lm-p{degree}-4x3x4"), &spec);
    }
}

/// 3D contact patch test, p = 1, 2, 3, penalty and augmented Lagrangian, on a uniform and a
/// graded mesh with different element counts along x (= z) and y.
#[test]
fn patch_test_uniform_pressure_3d() {
    for degree in 1..=3 {
        for (k, (ex, ey, grading)) in [(4u32, 2u32, 1.0), (5, 3, 4.0)].into_iter().enumerate() {
            let spec = Spec {
                dim: 3,
                degree,
                elements_x: ex,
                elements_y: ey,
                grading,
                enforcement: if k == 0 {
                    "penalty"
                } else {
                    "augmented_lagrangian"
                },
                tolerance: 1e-8,
                pressure_steps: 1,
                rtol: 1e-13,
                ..Spec::flat_2d()
            };
            check_patch(&format!("patch-3d-p{degree}-{ex}x{ey}x{ex}"), &spec);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Westergaard: elastic half-plane on a sinusoid
// ---------------------------------------------------------------------------------------------

/// Amplitude `h/λ` of the Westergaard scenes: small enough that the finite-strain deviation from
/// the small-strain solution (∝ h/λ; at h/λ = 1e-3 it moves 2a by up to 1e-3 λ for ν = 0.3,
/// `docs/contact-area.md`) is far below the discretization error of the contact width.
const WESTERGAARD_AMPLITUDE: f64 = 1e-5;

/// The Westergaard scene: Neo-Hookean `K/G = 100`, `h/λ` = [`WESTERGAARD_AMPLITUDE`] (strains
/// ~ kh ≈ 6e-5, the finite-strain law in its linear range), `H = 2λ` (the periodic field decays to ~5e-5),
/// p = 2 with 64 elements per wavelength and 16 over the height graded 64:1 toward the contact
/// face (face elements about half as tall as wide, as in `scripts/contact-area`), augmented
/// Lagrangian (ε = 1e4 G/λ) to a penetration tolerance of 1e-4·h, so that the constraint error
/// is negligible against the contact width; the absolute Newton tolerance scales with the load
/// (1e-10 G λ at h/λ = 1e-3).
fn westergaard(p0: f64) -> Spec {
    Spec {
        height: 2.0,
        surface: format!("type = \"sinusoid\"\namplitude = {WESTERGAARD_AMPLITUDE:e}"),
        atol: 1e-7 * WESTERGAARD_AMPLITUDE,
        degree: 2,
        elements_x: 64,
        elements_y: 16,
        grading: 64.0,
        material: neo_hookean(100.0),
        enforcement: "augmented_lagrangian",
        penalty: 1e4,
        tolerance: 1e-4,
        max_uzawa: 40,
        pressure: p0,
        pressure_steps: 1,
        ..Spec::flat_2d()
    }
}

/// `p* = π E* h/λ` of the Westergaard scene ([`westergaard`]: K/G = 100, h/λ =
/// [`WESTERGAARD_AMPLITUDE`]).
fn westergaard_p_star() -> f64 {
    westergaard_full_contact_pressure(
        plane_strain_modulus_real(1.0, 100.0),
        WESTERGAARD_AMPLITUDE,
        1.0,
    )
}

/// Below `p* = π E* h/λ` the contact length fraction `2a/λ` (`contact.fraction`, measured on the
/// deformed face, docs/theory.md §13) must match `p0 = p*·sin²(πa/λ)` (Johnson 1985, §13.2) within
/// 0.2 element widths in total at p0/p* = 0.1, 0.3, 0.6, with the augmented Lagrangian and with
/// Lagrange multipliers (`docs/contact-area.md`, at h/λ = 1e-5: at most 0.17 over 24 cases, 0.17
/// on this mesh with ν = 0.3 and 0.4999; 0.126 here, K/G = 100, p0/p* = 0.1; 0.21 before, with
/// the straight-line edge fit). At h/λ = 1e-3 the finite-strain deviation from the small-strain
/// theory adds up to 1e-3 λ for compressible rubber. The earlier measure `fraction_interpolated`
/// is low by 1.3–2 elements here and fails.
#[test]
fn westergaard_contact_half_width_below_full_contact_pressure() {
    let p_star = westergaard_p_star();
    let width = 1.0 / 64.0;
    let mut failures = Vec::new();
    let cases = [
        (0.1, "augmented_lagrangian"),
        (0.3, "augmented_lagrangian"),
        (0.6, "augmented_lagrangian"),
        (0.1, "lagrange_multiplier"),
        (0.3, "lagrange_multiplier"),
        (0.6, "lagrange_multiplier"),
    ];
    for (ratio, enforcement) in cases {
        let (v, _) = solve(
            &format!("westergaard-{ratio}-{enforcement}"),
            &Spec {
                enforcement,
                ..westergaard(ratio * p_star)
            },
            &[],
        );
        let exact = 2.0 * westergaard_contact_half_width(ratio * p_star, p_star, 1.0);
        let computed = num(&v, "contact.fraction");
        let elements = (computed - exact) / width;
        eprintln!(
            "westergaard p0/p* = {ratio}, {enforcement}: 2a/λ = {computed:.5} vs {exact:.5} ({elements:+.3} elements; \
             fraction_interpolated {:+.3}), {} Newton, {} Uzawa, {:.1} s",
            (num(&v, "contact.fraction_interpolated") - exact) / width,
            num(&v, "solver.newton_iterations"),
            num(&v, "solver.uzawa_updates"),
            num(&v, "timing.wall_s")
        );
        if elements.abs() > 0.2 {
            failures.push(format!(
                "p0/p* = {ratio}, {enforcement}: 2a/λ = {computed} vs {exact} ({elements:+.3} elements)"
            ));
        }
        assert_eq!(
            num(&v, "contact.boundary"),
            2.0,
            "two contact edges per period"
        );
    }
    assert!(
        failures.is_empty(),
        "Westergaard contact width off by more than 0.2 element widths: {failures:?}"
    );
}

/// At and above `p*` the contact is complete: every slave node active, contact fraction 1, and
/// the smallest nodal pressure positive (at p0 = 1.2 p*, Westergaard's pressure minimum is
/// `p0 − p* = 0.2 p*`).
#[test]
fn westergaard_full_contact_above_full_contact_pressure() {
    let p_star = westergaard_p_star();
    let spec = Spec {
        elements_x: 32,
        elements_y: 12,
        ..westergaard(1.2 * p_star)
    };
    let v = solve_here("westergaard-full", &spec);
    let active = num(&v, "contact.active_nodes") as u32;
    let (fraction, pmin) = (
        num(&v, "contact.fraction_interpolated"),
        num(&v, "contact.nodal_pressure_min"),
    );
    eprintln!("westergaard p0/p* = 1.2: {active}/{} active, fraction {fraction}, min nodal pressure {:.3} p*", spec.elements_x, pmin / p_star);
    assert_eq!(
        active, spec.elements_x,
        "all slave nodes in contact at 1.2 p*"
    );
    assert!(
        (fraction - 1.0).abs() < 1e-12,
        "contact fraction {fraction} at 1.2 p*"
    );
    let on_face = num(&v, "contact.fraction");
    assert_eq!(on_face, 1.0, "contact.fraction {on_face} at 1.2 p*");
    assert_eq!(
        num(&v, "contact.boundary"),
        0.0,
        "no contact edge in full contact"
    );
    assert!(
        pmin > 0.1 * p_star,
        "smallest nodal pressure {pmin:e} ≤ 0.1 p* at p0 = 1.2 p*"
    );
}

/// `output.contact_face` writes every face sample with the measure's contact indicator
/// (`contact_face.csv`, listed in `result.json`'s files), at the density `output.face_samples`;
/// the samples with a positive indicator span the crossing measure `contact.fraction_crossing`
/// to within one sample spacing per edge, and `face_samples = 8` is the default, bit for bit.
#[test]
fn contact_face_file_holds_every_sample_at_the_chosen_density() {
    let p_star = westergaard_p_star();
    let spec = Spec {
        elements_x: 32,
        elements_y: 8,
        enforcement: "lagrange_multiplier",
        ..westergaard(0.3 * p_star)
    };
    let default = solve("contact-face-default", &spec, &[]).0;
    for samples in [4u32, 8] {
        let text = format!(
            "{}contact_face = true\nface_samples = {samples}\n",
            spec.toml()
        );
        let (o, dir) = try_run_scene(&format!("contact-face-{samples}"), &text, 1, &[]);
        assert_success(&o, "rubberfric run with output.contact_face");
        let v = read_json(&dir.join("result.json"));
        let files = v["files"].as_array().expect("result.json files");
        assert!(
            files.iter().any(|f| f == "contact_face.csv"),
            "files: {files:?}"
        );
        let csv = std::fs::read_to_string(dir.join("contact_face.csv")).unwrap();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let column = |name: &str| header.iter().position(|h| h.starts_with(name)).unwrap();
        let (ci, cj, ind) = (column("i"), column("j"), column("indicator"));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        let n = 32 * samples as usize;
        assert_eq!(rows.len(), n, "one row per sample");
        assert!(rows
            .iter()
            .enumerate()
            .all(|(k, r)| r[ci] as usize == k && r[cj] == 0.0));
        let inside = rows.iter().filter(|r| r[ind] > 0.0).count() as f64 / n as f64;
        let crossing = num(&v, "contact.fraction_crossing");
        assert!(
            (inside - crossing).abs() <= 2.0 / n as f64 + 1e-12,
            "{samples} samples: {inside} of the samples inside, crossing measure {crossing}"
        );
        if samples == 8 {
            assert_eq!(
                num(&v, "contact.fraction"),
                num(&default, "contact.fraction")
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 4. Penalty error
// ---------------------------------------------------------------------------------------------

/// The largest nodal penetration of the pure penalty method decays as O(1/ε): the fitted log–log
/// slope over ε = 1e2, 1e3, 1e4 G/λ (partial contact on a sinusoid h/λ = 0.01 at p0 = 0.3 p*)
/// lies in [−1.2, −0.8]. The full study is `scripts/penalty-study` → `docs/penalty-study.md`.
#[test]
fn penalty_penetration_decays_as_inverse_penalty() {
    let p_star =
        westergaard_full_contact_pressure(plane_strain_modulus_real(1.0, 100.0), 0.01, 1.0);
    let base = Spec {
        height: 1.0,
        surface: "type = \"sinusoid\"\namplitude = 0.01".into(),
        elements_x: 16,
        elements_y: 4,
        grading: 4.0,
        material: neo_hookean(100.0),
        pressure: 0.3 * p_star,
        ..Spec::flat_2d()
    };
    let penalties = [1e2, 1e3, 1e4];
    let mut logs = Vec::new();
    for eps in penalties {
        let v = solve_here(
            &format!("penalty-{eps:e}"),
            &Spec {
                penalty: eps,
                ..base.clone()
            },
        );
        let delta = num(&v, "contact.max_penetration");
        eprintln!(
            "penalty ε = {eps:e}: max penetration {:.4e} h, {} Newton",
            delta / 0.01,
            num(&v, "solver.newton_iterations")
        );
        assert!(delta > 0.0, "penalty ε = {eps:e}: no penetration at all");
        logs.push((eps.log10(), delta.log10()));
    }
    let n = logs.len() as f64;
    let (mx, my) = (
        logs.iter().map(|l| l.0).sum::<f64>() / n,
        logs.iter().map(|l| l.1).sum::<f64>() / n,
    );
    let slope = logs.iter().map(|l| (l.0 - mx) * (l.1 - my)).sum::<f64>()
        / logs.iter().map(|l| (l.0 - mx).powi(2)).sum::<f64>();
    eprintln!("penalty study: fitted slope {slope:.3}");
    assert!(
        (-1.2..=-0.8).contains(&slope),
        "max penetration ~ ε^{slope:.3}, expected ε^-1"
    );
}
