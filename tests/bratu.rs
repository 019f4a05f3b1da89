//! The PETSc binding end to end: 2D Bratu through SNES with Rust callbacks, serially and on two
//! MPI ranks; the same solution to round-off, quadratic Newton convergence, and PETSc's own
//! finite-difference Jacobian test in agreement with the hand-coded Jacobian.

mod support;

use support::*;

const LU: [&str; 6] = [
    "-ksp_type",
    "preonly",
    "-pc_type",
    "lu",
    "-pc_factor_mat_solver_type",
    "mumps",
];

fn solve(ranks: usize, dir: &std::path::Path, extra: &[&str]) -> (serde_json::Value, String) {
    let out = dir.join(format!("bratu-{ranks}.json"));
    let out_s = out.to_str().unwrap().to_string();
    let mut args = vec!["bratu", "--n", "24", "--lambda", "6", "--out", &out_s];
    args.extend_from_slice(&LU);
    args.extend_from_slice(extra);
    let o = run_on(ranks, &args);
    assert_success(&o, &format!("bratu on {ranks} rank(s)"));
    (read_json(&out), text(&o))
}

fn solution(v: &serde_json::Value) -> Vec<f64> {
    v["solution"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn serial_and_two_ranks_agree_to_round_off() {
    let dir = scratch("bratu-mpi");
    let (serial, _) = solve(1, &dir, &[]);
    let (parallel, _) = solve(2, &dir, &[]);
    assert_eq!(parallel["ranks"], 2);
    let (a, b) = (solution(&serial), solution(&parallel));
    assert_eq!(a.len(), 24 * 24);
    let umax = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        umax > 0.5,
        "the λ = 6 solution has a max well above 0.5, found {umax}"
    );
    let diff = a
        .iter()
        .zip(&b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        diff <= 1e-12 * umax,
        "serial and 2-rank solutions differ by {diff:e}"
    );
}

#[test]
fn newton_converges_quadratically() {
    let dir = scratch("bratu-quadratic");
    let (v, _) = solve(1, &dir, &[]);
    assert_eq!(v["converged"], true);
    let r: Vec<f64> = v["residual_norms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        r.len() >= 4,
        "expected a few Newton iterations, history {r:?}"
    );
    // In the asymptotic range (above round-off) r_{k+1} ≤ C·r_k² with a modest C.
    let pairs: Vec<(f64, f64)> = r
        .windows(2)
        .map(|w| (w[0], w[1]))
        .filter(|&(a, b)| b > 1e-13 && a < 1e-2)
        .collect();
    assert!(pairs.len() >= 2, "too few asymptotic iterations in {r:?}");
    for (a, b) in pairs {
        assert!(
            b <= 20.0 * a * a,
            "not quadratic: {b:e} after {a:e} (history {r:?})"
        );
    }
    assert!(*r.last().unwrap() < 1e-12 * r[0].max(1.0));
}

#[test]
fn hand_coded_jacobian_matches_petsc_finite_differences() {
    let dir = scratch("bratu-testjac");
    let (_, log) = solve(1, &dir, &["-snes_test_jacobian"]);
    let ratios = snes_test_jacobian_ratios(&log);
    assert!(
        !ratios.is_empty(),
        "-snes_test_jacobian printed no comparison:\n{log}"
    );
    for q in ratios {
        assert!(q < 1e-6, "||J - Jfd||/||J|| = {q:e}");
    }
}

#[test]
fn petsc_options_reach_petsc_untouched() {
    let o = run(&[
        "bratu",
        "--n",
        "8",
        "-snes_monitor",
        "-ksp_type",
        "gmres",
        "-snes_view",
    ]);
    assert_success(&o, "bratu with options");
    let t = text(&o);
    assert!(
        t.contains("0 SNES Function norm"),
        "-snes_monitor was not applied:\n{t}"
    );
    assert!(
        t.contains("type: gmres"),
        "-ksp_type gmres was not applied:\n{t}"
    );
}

#[test]
fn unknown_petsc_error_is_reported_not_panicked() {
    let o = run(&["bratu", "--n", "8", "-ksp_type", "no_such_solver"]);
    assert!(!o.status.success());
    let t = text(&o);
    assert!(t.contains("rubberfric: error: PETSc error"), "{t}");
    assert!(t.contains("no_such_solver"), "{t}");
    assert!(!t.contains("panicked"), "{t}");
}

/// Bratu beyond its turning point (λ = 8 > 6.808) has no solution: the backtracking line search
/// creeps along ever shorter steps until PETSc gives up. The stall rule of the steady solves ends
/// it sooner, named; on a solvable λ it changes nothing.
#[test]
fn the_stall_rule_ends_a_creeping_solve_and_leaves_a_converging_one_alone() {
    let dir = scratch("bratu-stall");
    let bt = ["-snes_linesearch_type", "bt"];
    let run_with = |lambda: &str, stall: &str, name: &str| {
        let out = dir.join(name);
        let out_s = out.to_str().unwrap().to_string();
        let mut args = vec![
            "bratu",
            "--n",
            "24",
            "--lambda",
            lambda,
            "--stall-after",
            stall,
            "--out",
            &out_s,
        ];
        args.extend_from_slice(&LU);
        args.extend_from_slice(&bt);
        let o = run_on(1, &args);
        (o, read_json(&out))
    };
    let (o, plain) = run_with("8", "0", "plain.json");
    assert!(!o.status.success(), "λ = 8 has no solution");
    let (o, ruled) = run_with("8", "2", "ruled.json");
    assert!(!o.status.success(), "λ = 8 has no solution");
    assert!(text(&o).contains("DIVERGED_STALLED"), "{}", text(&o));
    assert_eq!(ruled["reason_name"], "DIVERGED_STALLED");
    assert_eq!(plain["reason_name"], "DIVERGED_LINE_SEARCH");
    let (p, r) = (
        plain["iterations"].as_u64().unwrap(),
        ruled["iterations"].as_u64().unwrap(),
    );
    assert!(r < p, "stalled after {r} iterations, PETSc alone after {p}");
    let (_, solvable) = run_with("6", "2", "solvable-ruled.json");
    let (_, reference) = run_with("6", "0", "solvable-plain.json");
    assert_eq!(solvable["converged"], true);
    assert_eq!(solvable["iterations"], reference["iterations"]);
    assert_eq!(solution(&solvable), solution(&reference));
}
