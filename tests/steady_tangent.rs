//! The steady-sliding Jacobian with the history coupling along the material lines
//! (`solver.steady_tangent = "line"`, docs/theory.md §16), in-process (no PETSc, no MPI): it
//! equals central differences of the steady residual at a state with non-zero history, in 2D
//! and 3D, with F-bar and without, with penalty and Lagrange-multiplier contact; the local
//! tangent alone does not; every entry lies in the preallocated pattern; two ranks' shares add
//! up to the serial Jacobian.

use nalgebra::DMatrix;

use rubberfric::rve::{Partition, Rve, RveProblem, RveSpec, StepState};
use rubberfric::scene::{Scene, SteadyTangent};
use rubberfric::testing::{check_jacobian, rve_jacobian, rve_residual, JacobianCheck, SeededRng};

/// A small steady scene: two branches, `kvτ` = 0.31 and 3.1 at λ = 1, v = 1 (both near their
/// loss peaks), G0/G∞ = 13.
fn scene(dim: u32, enforcement: &str, locking: &str, tangent: SteadyTangent) -> Scene {
    let (geometry, elements, surface) = if dim == 2 {
        (
            "dim = 2\nwavelength = 1.0\nheight = 1.0",
            "elements_per_wavelength = 6\nelements_height = 3",
            "type = \"sinusoid\"\namplitude = 0.05",
        )
    } else {
        (
            "dim = 3\nwavelength = 1.0\nheight = 1.0",
            "elements_per_wavelength = 3\nelements_height = 2\nelements_width = 3",
            "type = \"egg_box\"\namplitude = 0.03",
        )
    };
    let text = format!(
        r#"version = 1
[geometry]
{geometry}
[surface]
{surface}
[discretization]
degree = 2
{elements}
grading = 2.0
locking = "{locking}"
[material]
type = "viscoelastic"
shear_modulus = 1.0
bulk_modulus = 50.0
branches = [{{ modulus = 4.0, relaxation_time = 0.05 }}, {{ modulus = 8.0, relaxation_time = 0.5 }}]
[contact]
enforcement = "{enforcement}"
penalty = 1000.0
[loading]
method = "steady"
pressure = 0.2
velocity = 1.0
[solver]
steady_tangent = "{}"
"#,
        tangent.name()
    );
    Scene::from_str(&text, "steady tangent").expect("valid scene")
}

/// A steady state near first contact: the rigid first iterate pushed into contact plus a random
/// perturbation (so that the stresses, and with them the line histories, vary along every
/// line), the surface shifted off the mesh's symmetry, multipliers of both signs.
fn state(problem: &mut RveProblem, spec: &RveSpec, seed: u64) -> Vec<f64> {
    let depth = problem
        .contact_translation(4.0 * spec.first_contact_margin)
        .expect("first contact");
    let base = problem.initial_guess(depth);
    let mut rng = SeededRng::new(seed);
    let amplitude = 0.02 * spec.surface_drop.max(0.01);
    problem.state = StepState {
        pressure: spec.load.pressure,
        shift: 0.13,
        dt: 0.0,
    };
    let mut u: Vec<f64> = base.iter().map(|b| b + rng.symmetric(amplitude)).collect();
    let first = problem.rve().n_dofs();
    for (a, v) in u[first..first + problem.n_multipliers()]
        .iter_mut()
        .enumerate()
    {
        let sign = if a % 4 == 1 { -0.3 } else { 1.0 };
        *v = spec.load.pressure * sign * (1.0 + rng.symmetric(0.5));
    }
    u
}

/// The FD check of the assembled steady Jacobian at [`state`] (`coupling` of the history).
fn check(scene: &Scene, coupling: f64) -> JacobianCheck {
    let spec = RveSpec::from_scene(scene).expect("spec");
    let rve = Rve::new(&spec).expect("rve");
    let mut problem = RveProblem::new(&rve, &spec, &Partition::serial(&rve)).expect("problem");
    assert!(problem.is_steady());
    problem.set_steady_coupling(coupling);
    let u = state(&mut problem, &spec, 17);
    let mut k = rve_jacobian(&mut problem, &u);
    // The regularizing spring on the plate DOF is on the Jacobian only.
    k[(rve.plate_dof, rve.plate_dof)] -= 1e-8 * spec.penalty_stiffness() * rve.top_area;
    let n = u.len();
    let row_major: Vec<f64> = (0..n * n).map(|m| k[(m / n, m % n)]).collect();
    check_jacobian(&u, &row_major, n, 1e-7, |x, out| {
        rve_residual(&mut problem, x, out)
    })
    .expect("residual")
}

#[test]
fn line_tangent_matches_finite_differences_of_the_steady_residual() {
    let mut failures = Vec::new();
    for (dim, enforcement, locking) in [
        (2, "lagrange_multiplier", "fbar"),
        (2, "penalty", "none"),
        (3, "lagrange_multiplier", "fbar"),
    ] {
        for coupling in [1.0, 0.5] {
            let c = check(
                &scene(dim, enforcement, locking, SteadyTangent::Line),
                coupling,
            );
            let name = format!("{dim}D {enforcement} {locking} coupling {coupling}");
            println!("{name}: {c}");
            if c.relative_error.is_nan() || c.relative_error > 1e-7 {
                failures.push(format!("{name}: {c}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "tangent mismatches:\n{}",
        failures.join("\n")
    );
}

#[test]
fn the_local_tangent_misses_the_line_coupling() {
    // Negative control: the same check of the local tangent fails by far more than its
    // tolerance (the line coupling is of the order of the branch stiffness).
    let c = check(
        &scene(2, "lagrange_multiplier", "fbar", SteadyTangent::Local),
        1.0,
    );
    println!("local tangent: {c}");
    assert!(c.relative_error > 1e-2, "{c}");
}

/// The non-zero entries of `k` outside the pattern of `problem` (rows `owned`).
fn outside_pattern(problem: &RveProblem, k: &DMatrix<f64>) -> usize {
    let pattern = problem.jacobian_pattern().expect("pattern");
    let owned = problem.owned();
    let mut outside = 0;
    for (i, row) in pattern.iter().enumerate() {
        let r = owned.start + i;
        for c in 0..k.ncols() {
            if k[(r, c)] != 0.0 && row.binary_search(&c).is_err() {
                outside += 1;
            }
        }
    }
    outside
}

#[test]
fn two_ranks_shares_add_up_to_the_serial_jacobian_within_the_pattern() {
    let s = scene(2, "lagrange_multiplier", "fbar", SteadyTangent::Line);
    let spec = RveSpec::from_scene(&s).unwrap();
    let rve = Rve::new(&spec).unwrap();
    let mut serial = RveProblem::new(&rve, &spec, &Partition::serial(&rve)).unwrap();
    let u = state(&mut serial, &spec, 5);
    let n = u.len();
    let k_serial = rve_jacobian(&mut serial, &u);
    assert_eq!(outside_pattern(&serial, &k_serial), 0);
    // The band: a DOF couples with the whole row of elements along x.
    let pattern = serial.jacobian_pattern().unwrap();
    let local = {
        let local_spec = RveSpec::from_scene(&scene(
            2,
            "lagrange_multiplier",
            "fbar",
            SteadyTangent::Local,
        ))
        .unwrap();
        let p = RveProblem::new(&rve, &local_spec, &Partition::serial(&rve)).unwrap();
        p.jacobian_pattern().unwrap()
    };
    let (band, narrow): (usize, usize) = (
        pattern.iter().map(Vec::len).sum(),
        local.iter().map(Vec::len).sum(),
    );
    println!("pattern: {band} entries with the line band, {narrow} without");
    assert!(band > narrow);
    let mut k_sum = DMatrix::zeros(n, n);
    let mut owned_rows = DMatrix::<f64>::zeros(n, n);
    for (rank, owned) in rve.ownership_ranges(2).unwrap().into_iter().enumerate() {
        let part = Partition {
            rank,
            ranks: 2,
            owned,
        };
        let mut p = RveProblem::new(&rve, &spec, &part).unwrap();
        p.state = serial.state;
        let k = rve_jacobian(&mut p, &u);
        k_sum += &k;
        // What each rank preallocates covers what all ranks insert into its rows.
        let pattern = p.jacobian_pattern().unwrap();
        for (i, row) in pattern.iter().enumerate() {
            for &c in row {
                owned_rows[(p.owned().start + i, c)] = 1.0;
            }
        }
    }
    let dk = (&k_serial - &k_sum).amax();
    assert!(
        dk <= 1e-12 * k_serial.amax(),
        "jacobian: {dk:e} of {:e}",
        k_serial.amax()
    );
    let uncovered = (0..n * n)
        .filter(|&m| k_sum[(m / n, m % n)] != 0.0 && owned_rows[(m / n, m % n)] == 0.0)
        .count();
    assert_eq!(uncovered, 0, "entries outside the ranks' preallocation");
}
