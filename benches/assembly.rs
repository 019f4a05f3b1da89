//! Assembly benchmark: linear-elasticity stiffness on periodic graded RVE patches, 2D and 3D,
//! degrees 1..=3, into the pure-Rust CSR matrix through the insertion seam.
//!
//! Prints per case: DOFs, non-zeros, pattern time, assembly wall time (median of the runs),
//! quadrature points per second and peak resident memory (VmHWM of /proc/self/status). Each case
//! runs in its own child process so that VmHWM is per case. `cargo bench --bench assembly`
//! (optionally `-- quick` for sizes ten times smaller, which also times the per-point kernel path
//! and checks that it gives the same matrix).

use rubberfric::assembly::csr::CsrMatrix;
use rubberfric::assembly::{assemble, assemble_elements, Discard};
use rubberfric::iga::{Domain, ElementEvaluator, Grading, LinearElasticity, Patch, Side, Space};
use std::time::Instant;

fn vm_hwm_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn run_case(dim: usize, p: usize, n: usize, runs: usize, compare: bool) {
    let patch = if dim == 2 {
        Patch::rectangle(
            1.0,
            1.0,
            p,
            [n, n],
            &Grading::Geometric { ratio: 1.01 },
            true,
        )
        .unwrap()
    } else {
        Patch::cuboid(
            [1.0, 1.0, 1.0],
            p,
            [n, n, n],
            &Grading::Geometric { ratio: 1.05 },
            true,
        )
        .unwrap()
    };
    let mut b = Space::builder(&patch, dim).unwrap();
    for c in 0..dim {
        b.fix_side(Side::Top, c).unwrap();
    }
    let space = b.build().unwrap();
    let nfree = space.n_free();
    let t = Instant::now();
    let pattern = space.row_pattern(0..nfree);
    let t_pattern = t.elapsed().as_secs_f64();
    let nnz = pattern.nnz();
    let mut k = CsrMatrix::from_pattern(pattern, nfree);
    let material = LinearElasticity::from_young_poisson(1.0, 0.3, dim).unwrap();
    let mut ev = ElementEvaluator::new(&patch, Domain::Volume, None).unwrap();
    let n_qp = ev.n_points_total();
    let mut times = Vec::new();
    let mut scratch = Vec::new();
    for _ in 0..runs {
        k.zero();
        let t = Instant::now();
        assemble_elements(
            &mut ev,
            &space,
            0..patch.n_elements(),
            None,
            &mut k,
            &mut Discard,
            |vals, ke, _| material.add_element_stiffness(vals, ke, &mut scratch),
        )
        .unwrap();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let median = times[times.len() / 2];
    // Point-kernel path (one run) for comparison, and a check that both agree.
    let t_point = if compare {
        let reference: Vec<f64> = k.values().to_vec();
        k.zero();
        let t = Instant::now();
        assemble(
            &mut ev,
            &space,
            0..patch.n_elements(),
            None,
            &mut k,
            &mut Discard,
            |qp, ke, _| material.add_stiffness(qp, ke),
        )
        .unwrap();
        let t_point = t.elapsed().as_secs_f64();
        let max_diff = reference
            .iter()
            .zip(k.values())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let max_val = reference.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        assert!(
            max_diff <= 1e-12 * max_val,
            "element and point kernels differ by {max_diff}"
        );
        t_point
    } else {
        f64::NAN
    };
    // Keep the result observable.
    let trace: f64 = k.diagonal().iter().sum();
    println!(
        "{dim}D p={p} elems={:>7} DOFs={nfree:>8} nnz={nnz:>11} pattern={t_pattern:>7.3}s assembly={median:>8.3}s (runs {runs}) qp/s={:>10.3e} point-kernel={t_point:>8.3}s VmHWM={:>8.1} MiB trace={trace:.6e}",
        patch.n_elements(),
        n_qp as f64 / median,
        vm_hwm_kib().unwrap_or(0) as f64 / 1024.0,
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--case") {
        let v: Vec<usize> = args[i + 1..i + 5]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        run_case(v[0], v[1], v[2], v[3], args.iter().any(|a| a == "compare"));
        return;
    }
    let quick = args.iter().any(|a| a == "quick");
    // (dim, p, elements per direction, runs): ~2·10^5 DOFs in 2D, ~10^5 in 3D.
    let cases: &[(usize, usize, usize, usize)] = if quick {
        &[
            (2, 1, 100, 3),
            (2, 2, 100, 3),
            (2, 3, 100, 3),
            (3, 1, 15, 3),
            (3, 2, 15, 3),
            (3, 3, 15, 1),
        ]
    } else {
        &[
            (2, 1, 316, 3),
            (2, 2, 316, 3),
            (2, 3, 316, 3),
            (2, 2, 708, 3),
            (3, 1, 32, 3),
            (3, 2, 32, 3),
            (3, 3, 32, 1),
        ]
    };
    let exe = std::env::current_exe().expect("benchmark executable path");
    for &(dim, p, n, runs) in cases {
        let status = std::process::Command::new(&exe)
            .args([
                "--case",
                &dim.to_string(),
                &p.to_string(),
                &n.to_string(),
                &runs.to_string(),
            ])
            .args(if quick { &["compare"][..] } else { &[][..] })
            .status()
            .expect("spawn benchmark case");
        if !status.success() {
            eprintln!("case {dim}D p={p} n={n} failed: {status}");
        }
    }
}
