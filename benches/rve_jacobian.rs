//! RVE Jacobian benchmark: the finite-strain viscoelastic F-bar element kernel, alone and with the
//! insertion into a PETSc AIJ matrix, for p = 1, 2, 3 in 2D and 3D.
//!
//! Each case builds an RVE (sinusoid in 2D, egg box in 3D, one Maxwell branch, augmented
//! Lagrangian) through the same path as a run (`RveSpec` → `Rve` → `RveProblem`), at its first
//! iterate, and times (median of the repetitions, CPU of one process; the variants interleaved):
//! - `kernel`: the element loop with the tangent into a sink that discards it;
//! - the whole Jacobian (volume and contact) into a sink that discards it: the contact face's share;
//! - the whole Jacobian into the preallocated PETSc matrix, with `MatZeroEntries` and the final
//!   assembly, three ways: `MatSetValues`, coordinate (COO) insertion of a declared sequence
//!   (where the sequence has at most 2·10⁸ entries), and straight into the AIJ arrays through the
//!   precomputed offsets of `rubberfric::petsc::record_plan` (`fill_jacobian`).
//!
//! It prints µs per volume element for each, the kernel's quadrature points per second, and the
//! memory of the matrix, of the COO map (resident growth, and the values of an evaluation) and of
//! the plan.
//!
//! `cargo bench --bench rve_jacobian` (add `-- quick` for smaller meshes, `-- case DIM P N RUNS`
//! for one case with N elements per direction).

use std::time::Instant;

use rubberfric::assembly::{InsertError, MatrixInsert, NonlinearSystem};
use rubberfric::iga::Dof;
use rubberfric::petsc::{fill_jacobian, record_plan, CooPattern, CooValues, Int, Matrix, Petsc};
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

fn run_case(petsc: &Petsc, dim: usize, p: usize, n: usize, runs: usize, coo_limit: usize) {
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
    let elements = rve.patch.n_elements();
    let rss0 = vm_kib("VmRSS");
    let mut mat = Matrix::aij_with_pattern(petsc.world(), 0, &pattern).unwrap();
    let matrix_mb = (vm_kib("VmRSS") - rss0) as f64 / 1024.0;
    // Direct insertion: the plan recorded once, at the zero state.
    let rss0 = vm_kib("VmRSS");
    let plan = record_plan(&mat, None, &mut problem, 3).unwrap();
    let plan_mb = (vm_kib("VmRSS") - rss0) as f64 / 1024.0;
    // Coordinate (COO) insertion: the sequence recorded once, then the values of each
    // evaluation in that sequence (only where it fits memory).
    let entries = {
        let mut count = CountEntries(0);
        problem.jacobian(&values, &mut count).unwrap();
        count.0
    };
    let rss0 = vm_kib("VmRSS");
    let coo = if entries <= coo_limit {
        let mut sequence = CooPattern::default();
        problem.jacobian(&values, &mut sequence).unwrap();
        let mut coo = Matrix::aij_with_pattern(petsc.world(), 0, &pattern).unwrap();
        coo.set_preallocation_coo(&sequence.rows, &sequence.cols)
            .unwrap();
        Some(coo)
    } else {
        None
    };
    // The COO matrix less the AIJ matrix it replaces (its map and the values of an evaluation
    // come on top of the matrix).
    let coo_mb = (vm_kib("VmRSS") - rss0) as f64 / 1024.0 - matrix_mb
        + if coo.is_some() {
            8.0 * entries as f64 / 1048576.0
        } else {
            0.0
        };
    drop(pattern);
    let mut coo = coo;
    let (mut kernel, mut unassembled, mut full) = (Vec::new(), Vec::new(), Vec::new());
    let (mut through_coo, mut direct) = (Vec::new(), Vec::new());
    // Interleaved, so that the machine's load affects every variant alike.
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
        if let Some(coo) = coo.as_mut() {
            let t = Instant::now();
            let mut vals = CooValues(Vec::with_capacity(entries));
            problem.jacobian(&values, &mut vals).unwrap();
            coo.set_values_coo(&vals.0).unwrap();
            through_coo.push(t.elapsed().as_secs_f64());
        }
        let t = Instant::now();
        fill_jacobian(&mut mat, None, &plan, &mut problem, &values)
            .unwrap()
            .unwrap();
        direct.push(t.elapsed().as_secs_f64());
    }
    let (k, c, f) = (median(kernel), median(unassembled), median(full));
    if dim == 3 && p >= 2 {
        let (nb, nq) = ((p + 1).pow(3), (p + 1).pow(3));
        let rate = kernel_flops(nb, nq) * elements as f64 / k / 1e9;
        let (blas, small) = dgemm_rates(1000, 3);
        println!(
            "3D p={p}: kernel {rate:.1} GFLOP/s by the blocked products' count ({:.2} MFLOP per element); \
             DGEMM in the same run: system BLAS 1000³ {blas:.1} GFLOP/s ({:.0} %), nalgebra 81×82×81 {small:.1} GFLOP/s ({:.0} %)",
            kernel_flops(nb, nq) / 1e6,
            100.0 * rate / blas,
            100.0 * rate / small
        );
    }
    let d = median(direct);
    let per = |t: f64| 1e6 * t / elements as f64;
    let coo_text = if through_coo.is_empty() {
        format!("{:>8}", "-")
    } else {
        format!("{:>8.1}", per(median(through_coo)))
    };
    let qp = (p + 1).pow(dim as u32) * elements;
    println!(
        "{dim}D p={p} elements={elements:>6} DOFs={:>7}  kernel {:>8.1} µs/element ({:>9.3e} qp/s)  \
         + contact {:>8.1}  Jacobian by MatSetValues {:>8.1}, COO {coo_text}, offsets {:>8.1} µs/element  \
         memory MB: matrix {matrix_mb:.0}, COO {coo_mb:.0}, plan {:.0} ({plan_mb:.0} resident)  (median of {runs})",
        rve.n_dofs(),
        per(k),
        qp as f64 / k,
        per(c - k),
        per(f),
        per(d),
        plan.bytes() as f64 / 1048576.0,
    );
}

/// Counts inserted entries.
struct CountEntries(usize);

impl MatrixInsert for CountEntries {
    fn add_matrix_block(&mut self, r: &[Dof], c: &[Dof], _: &[f64]) -> Result<(), InsertError> {
        self.0 += r.len() * c.len();
        Ok(())
    }
}

/// A field of /proc/self/status in KiB.
fn vm_kib(field: &str) -> i64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with(field))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

#[link(name = "blas")]
extern "C" {
    fn dgemm_(
        transa: *const u8,
        transb: *const u8,
        m: *const i32,
        n: *const i32,
        k: *const i32,
        alpha: *const f64,
        a: *const f64,
        lda: *const i32,
        b: *const f64,
        ldb: *const i32,
        beta: *const f64,
        c: *mut f64,
        ldc: *const i32,
    );
}

/// GFLOP/s of the system BLAS's DGEMM (`n × n`, best of `runs`; one thread with
/// `OPENBLAS_NUM_THREADS=1`) and of the matrix product the kernel uses (nalgebra, the shapes of
/// a 3D p = 2 element: 81 × 82 times 82 × 81).
fn dgemm_rates(n: usize, runs: usize) -> (f64, f64) {
    let a = vec![1.0 / 3.0; n * n];
    let b = vec![0.7; n * n];
    let mut c = vec![0.0; n * n];
    let ni = n as i32;
    let mut best = f64::MAX;
    for _ in 0..runs {
        let t = Instant::now();
        unsafe {
            dgemm_(
                b"N".as_ptr(),
                b"N".as_ptr(),
                &ni,
                &ni,
                &ni,
                &1.0,
                a.as_ptr(),
                &ni,
                b.as_ptr(),
                &ni,
                &0.0,
                c.as_mut_ptr(),
                &ni,
            )
        };
        best = best.min(t.elapsed().as_secs_f64());
    }
    let blas = 2.0 * (n as f64).powi(3) / best / 1e9;
    let x = nalgebra::DMatrix::<f64>::from_element(81, 82, 0.3);
    let y = nalgebra::DMatrix::<f64>::from_element(82, 81, 0.2);
    let mut z = nalgebra::DMatrix::<f64>::zeros(81, 81);
    let reps = 2000;
    let mut best = f64::MAX;
    for _ in 0..runs {
        let t = Instant::now();
        for _ in 0..reps {
            z.gemm(1.0, &x, &y, 1.0);
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    let small = 2.0 * 81.0 * 82.0 * 81.0 * reps as f64 / best / 1e9;
    (blas, small)
}

/// Floating-point operations of the blocked 3D F-bar tangent per element (`nb` basis functions
/// and `nq` points) as the kernel forms it for a symmetric law: the D term's products, the
/// rank-two and mean terms in one product and the swapped product, each over the lower node
/// panels only (`P` panels of at most 9 nodes: a share `(P + 1) / 2P` of the full products), and
/// the contracted tangent's columns.
fn kernel_flops(nb: usize, nq: usize) -> f64 {
    let panels = nb.div_ceil(9) as f64;
    let share = (panels + 1.0) / (2.0 * panels);
    let (d, n) = (3.0, 3.0 * nb as f64);
    let (nb, nq) = (nb as f64, nq as f64);
    share * (2.0 * nb * nq * d * d * n + 2.0 * n * n * (3.0 * nq + 1.0) + 2.0 * n * n * nq)
        + 2.0 * nq * d * d * nb * d * d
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
    // `-- case DIM P N RUNS`: that case alone (COO only up to 2·10⁸ entries, about 5 GB).
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "case") {
        let v: Vec<usize> = args[i + 1..i + 5]
            .iter()
            .map(|a| a.parse().expect("case DIM P N RUNS"))
            .collect();
        run_case(&petsc, v[0], v[1], v[2], v[3], 200_000_000);
        return;
    }
    for &(dim, p, n, runs) in cases {
        run_case(&petsc, dim, p, n, runs, 200_000_000);
    }
}
