//! The steady-sliding Jacobian with the history coupling along the material lines
//! (`solver.steady_tangent = "line"`, docs/theory.md §16), in-process (no PETSc, no MPI): it
//! equals central differences of the steady residual at a state with non-zero history, in 2D
//! and 3D, with F-bar and without, with penalty and Lagrange-multiplier contact; the local
//! tangent alone does not; every entry lies in the preallocated pattern; two ranks' shares add
//! up to the serial Jacobian.

use nalgebra::DMatrix;

use rubberfric::assembly::NonlinearSystem;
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

/// [`scene`] with the band of the line coupling truncated at `tolerance`.
fn band_scene(dim: u32, enforcement: &str, tolerance: f64) -> Scene {
    let mut s = scene(dim, enforcement, "fbar", SteadyTangent::Band);
    s.solver.steady_band_tolerance = Some(tolerance);
    s
}

/// The serial Jacobian of `scene` at [`state`] (seed 11) and its pattern's entry count.
fn serial_jacobian(scene: &Scene) -> (DMatrix<f64>, usize) {
    let spec = RveSpec::from_scene(scene).unwrap();
    let rve = Rve::new(&spec).unwrap();
    let mut problem = RveProblem::new(&rve, &spec, &Partition::serial(&rve)).unwrap();
    let u = state(&mut problem, &spec, 11);
    let k = rve_jacobian(&mut problem, &u);
    assert_eq!(
        outside_pattern(&problem, &k),
        0,
        "entries outside the pattern"
    );
    let entries = problem
        .jacobian_pattern()
        .unwrap()
        .iter()
        .map(Vec::len)
        .sum();
    (k, entries)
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

#[test]
fn the_band_without_truncation_is_the_line_tangent() {
    for dim in [2, 3] {
        let (line, line_entries) =
            serial_jacobian(&scene(dim, "penalty", "fbar", SteadyTangent::Line));
        let (band, band_entries) = serial_jacobian(&band_scene(dim, "penalty", 0.0));
        let dk = (&line - &band).amax();
        println!(
            "{dim}D: band(0) − line = {dk:e} of {:e}; pattern {band_entries} / {line_entries}",
            line.amax()
        );
        assert!(dk <= 1e-12 * line.amax(), "{dim}D: {dk:e}");
        assert!(band_entries <= line_entries);
    }
}

#[test]
fn the_truncated_band_lies_between_the_local_and_the_exact_tangent() {
    // 3D, two branches with vτ = 0.05 and 0.5 on a period of 1: the band at 1e-2 keeps the
    // partners within a few relaxation lengths (on this coarse mesh, every element of a row),
    // and its error against finite differences is well below the local tangent's.
    let band = check(&band_scene(3, "penalty", 1e-2), 1.0);
    let local = check(&scene(3, "penalty", "fbar", SteadyTangent::Local), 1.0);
    let exact = check(&scene(3, "penalty", "fbar", SteadyTangent::Line), 1.0);
    println!("band 1e-2: {band}\nlocal: {local}\nline: {exact}");
    assert!(exact.relative_error < 1e-7, "{exact}");
    assert!(
        band.relative_error < 0.5 * local.relative_error,
        "band {band}, local {local}"
    );
    // A coarse band (0.3) drops partners: fewer entries than whole rows, and still closer
    // to the exact tangent than the local one (0.17 against 0.30 when written).
    let coarse = check(&band_scene(3, "penalty", 0.3), 1.0);
    println!("band 0.3: {coarse}");
    assert!(
        coarse.relative_error < local.relative_error,
        "band {coarse}, local {local}"
    );
    // On three elements per period every element touches every control point of its row: the
    // entries shrink on a longer row.
    let longer = |mut s: Scene| {
        s.discretization.elements_per_wavelength = 8;
        s
    };
    let (_, band_entries) = serial_jacobian(&longer(band_scene(3, "penalty", 0.3)));
    let (_, line_entries) =
        serial_jacobian(&longer(scene(3, "penalty", "fbar", SteadyTangent::Line)));
    println!(
        "pattern: {band_entries} entries with the band at 0.3, {line_entries} with whole lines"
    );
    assert!(band_entries < line_entries);
}

#[test]
fn z_slabs_keep_the_lines_whole_and_the_shares_add_up() {
    // Steady sliding in 3D on two ranks: slabs across z, so that every line is on one rank
    // and each rank reads only its own part; the shares of the band Jacobian and of the
    // residual add up to the serial ones, within each rank's preallocation.
    let mut s = band_scene(3, "lagrange_multiplier", 1e-2);
    // Six layers along z and four in y: each rank's elements and the contact face touch a
    // part of the control points only.
    s.discretization.elements_width = Some(6);
    s.discretization.elements_height = 4;
    let spec = RveSpec::from_scene(&s).unwrap();
    let serial_rve = Rve::new(&spec).unwrap();
    let mut serial = RveProblem::new(&serial_rve, &spec, &Partition::serial(&serial_rve)).unwrap();
    let u_serial = state(&mut serial, &spec, 3);
    let rve = Rve::partitioned(&spec, 2).unwrap();
    assert_eq!(rve.grid.parts, [1, 1, 2], "steady 3D on two ranks: z-slabs");
    // The two numberings differ: carry the state over by control point and component.
    let n = u_serial.len();
    let mut to_serial = vec![usize::MAX; n];
    for cp in 0..rve.patch.n_control_points() {
        for c in 0..3 {
            if let (Some(a), Some(b)) = (
                rve.space.dof(cp, c).free(),
                serial_rve.space.dof(cp, c).free(),
            ) {
                to_serial[a] = b;
            }
        }
    }
    for g in rve.n_dofs()..n {
        to_serial[g] = g;
    }
    assert!(to_serial.iter().all(|&g| g != usize::MAX));
    let u: Vec<f64> = (0..n).map(|g| u_serial[to_serial[g]]).collect();
    let k_serial = rve_jacobian(&mut serial, &u_serial);
    let mut r_serial = vec![0.0; n];
    rve_residual(&mut serial, &u_serial, &mut r_serial).unwrap();
    let mut k_sum = DMatrix::zeros(n, n);
    let mut r_sum = vec![0.0; n];
    for (rank, owned) in rve.ownership_ranges(2).unwrap().into_iter().enumerate() {
        let part = Partition {
            rank,
            ranks: 2,
            owned,
        };
        let mut p = RveProblem::new(&rve, &spec, &part).unwrap();
        p.state = serial.state;
        assert!(
            p.read_indices().len() < n,
            "rank {rank} reads every unknown"
        );
        let k = rve_jacobian(&mut p, &u);
        let mut r = vec![0.0; n];
        rve_residual(&mut p, &u, &mut r).unwrap();
        for (a, v) in r.iter().enumerate() {
            r_sum[to_serial[a]] += v;
        }
        let pattern = p.jacobian_pattern().unwrap();
        for a in 0..n {
            for b in 0..n {
                let v = k[(a, b)];
                if v == 0.0 {
                    continue;
                }
                k_sum[(to_serial[a], to_serial[b])] += v;
                // Rows another rank owns reach it by off-process insertion: check them there.
                if p.owned().contains(&a) {
                    let row = &pattern[a - p.owned().start];
                    assert!(
                        row.binary_search(&b).is_ok(),
                        "rank {rank}: ({a}, {b}) outside the pattern"
                    );
                }
            }
        }
    }
    let dk = (&k_serial - &k_sum).amax();
    assert!(
        dk <= 1e-12 * k_serial.amax(),
        "jacobian: {dk:e} of {:e}",
        k_serial.amax()
    );
    let scale = r_serial.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let dr = r_serial
        .iter()
        .zip(&r_sum)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(dr <= 1e-12 * scale, "residual: {dr:e} of {scale:e}");
}
