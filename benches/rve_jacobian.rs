//! RVE Jacobian benchmark: the finite-strain viscoelastic F-bar element kernel, alone and with the
//! insertion into a PETSc AIJ matrix, for p = 1, 2, 3 in 2D and 3D.
//!
//! Each case builds an RVE (sinusoid in 2D, egg box in 3D, one Maxwell branch, augmented
//! Lagrangian) through the same path as a run (`RveSpec` → `Rve` → `RveProblem`), at its first
//! iterate, and times (median of the repetitions, CPU of one process):
//! - `kernel`: the element loop with the tangent into a sink that discards it;
//! - the whole Jacobian (volume and contact) into a sink that discards it: the contact face's share;
//! - the whole Jacobian into the preallocated PETSc matrix, with `MatZeroEntries` and the final
//!   assembly: the insertion's share.
//! It prints µs per volume element for each part and the kernel's quadrature points per second.
//!
//! `cargo bench --bench rve_jacobian` (add `-- quick` for smaller meshes).

use std::time::Instant;

use rubberfric::assembly::{InsertError, MatrixInsert, NonlinearSystem};
use rubberfric::iga::Dof;
use rubberfric::petsc::{CooPattern, CooValues, Int, Matrix, Petsc};
use rubberfric::rve::{Partition, Rve, RveProblem, RveSpec};
use rubberfric::scene::Scene;

/// Discards matrix blocks (the kernel alone).
struct NoMatrix;

impl MatrixInsert for NoMatrix {
    fn add_matrix_block(&mut self, _: &[Dof], _: &[Dof], _: &[f64]) -> Result<(), InsertError> {
        Ok(())
    }
}

fn scene(dim: usize, p: usize, n: usize) -> Scene {
    let (geometry, surface, elements) = if dim == 2 {
        (
            "dim = 2\nwavelength = 1.0\nheight = 1.0",
            "type = \"sinusoid\"\namplitude = 0.02",
            format!("elements_per_wavelength = {n}\nelements_height = {n}"),
        )
    } else {
        (
            "dim = 3\nwavelength = 1.0\nheight = 1.0",
            "type = \"egg_box\"\namplitude = 0.02",
            format!("elements_per_wavelength = {n}\nelements_height = {n}\nelements_width = {n}"),
        )
    };
    let text = format!(
        "version = 1\n[geometry]\n{geometry}\n[surface]\n{surface}\n[discretization]\ndegree = {p}\n{elements}\n\
         grading = 2.0\n[material]\ntype = \"viscoelastic\"\nshear_modulus = 1.0\nbulk_modulus = 100.0\n\
         branches = [{{ modulus = 9.0, relaxation_time = 0.01 }}]\n[contact]\nenforcement = \"augmented_lagrangian\"\n\
         penalty = 10000.0\n[loading]\npressure = 0.2\nvelocity = 1.0\n"
    );
    Scene::from_str(&text, "bench").expect("bench scene")
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn run_case(petsc: &Petsc, dim: usize, p: usize, n: usize, runs: usize) {
    let scene = scene(dim, p, n);
    let spec = RveSpec::from_scene(&scene).unwrap();
    let rve = Rve::new(&spec).unwrap();
    let partition = Partition::serial(&rve);
    let mut problem = RveProblem::new(&rve, &spec, &partition).unwrap();
    let depth = problem
        .contact_translation(spec.first_contact_margin)
        .unwrap();
    let u = problem.initial_guess(depth);
    let values = problem.read_values(&u);
    problem.state.pressure = spec.load.pressure;
    problem.state.dt = 1e-3;
    let pattern: Vec<Vec<Int>> = problem
        .jacobian_pattern()
        .unwrap()
        .into_iter()
        .map(|r| r.into_iter().map(|c| c as Int).collect())
        .collect();
    let mut mat = Matrix::aij_with_pattern(petsc.world(), 0, &pattern).unwrap();
    let elements = rve.patch.n_elements();
    let (mut kernel, mut unassembled, mut full) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..runs {
        let t = Instant::now();
        problem.volume_tangent(&values, &mut NoMatrix).unwrap();
        kernel.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        problem.jacobian(&values, &mut NoMatrix).unwrap();
        unassembled.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        mat.zero_entries().unwrap();
        problem.jacobian(&values, &mut mat).unwrap();
        mat.assemble().unwrap();
        full.push(t.elapsed().as_secs_f64());
    }
    // The same Jacobian through coordinate (COO) insertion: the sequence recorded once, then the
    // values of each evaluation in that sequence.
    let mut sequence = CooPattern::default();
    problem.jacobian(&values, &mut sequence).unwrap();
    let mut coo = Matrix::aij_with_pattern(petsc.world(), 0, &pattern).unwrap();
    coo.set_preallocation_coo(&sequence.rows, &sequence.cols)
        .unwrap();
    let mut through_coo = Vec::new();
    for _ in 0..runs {
        let t = Instant::now();
        let mut vals = CooValues(Vec::with_capacity(sequence.rows.len()));
        problem.jacobian(&values, &mut vals).unwrap();
        coo.set_values_coo(&vals.0).unwrap();
        through_coo.push(t.elapsed().as_secs_f64());
    }
    let (k, c, f) = (median(kernel), median(unassembled), median(full));
    let f_coo = median(through_coo);
    let qp = (p + 1).pow(dim as u32) * elements;
    println!(
        "{dim}D p={p} elements={elements:>6} DOFs={:>7}  kernel {:>8.1} µs/element ({:>9.3e} qp/s)  \
         + contact {:>8.1}  + PETSc insertion {:>8.1} = Jacobian {:>8.1} µs/element; with COO insertion {:>8.1}  (median of {runs})",
        rve.n_dofs(),
        1e6 * k / elements as f64,
        qp as f64 / k,
        1e6 * (c - k) / elements as f64,
        1e6 * (f - c) / elements as f64,
        1e6 * f / elements as f64,
        1e6 * f_coo / elements as f64,
    );
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let universe = mpi::initialize().expect("MPI");
    let petsc = Petsc::init(&universe, &[]).expect("PETSc");
    // (dim, p, elements per direction, repetitions)
    let cases: &[(usize, usize, usize, usize)] = if quick {
        &[
            (2, 1, 16, 3),
            (2, 2, 16, 3),
            (2, 3, 16, 3),
            (3, 1, 4, 3),
            (3, 2, 4, 3),
            (3, 3, 4, 3),
        ]
    } else {
        &[
            (2, 1, 64, 5),
            (2, 2, 64, 5),
            (2, 3, 64, 5),
            (3, 1, 12, 3),
            (3, 2, 12, 3),
            (3, 3, 8, 3),
        ]
    };
    for &(dim, p, n, runs) in cases {
        run_case(&petsc, dim, p, n, runs);
    }
}
