//! The rubber's temperature through the binary: `sweep --temperature` adds a temperature axis,
//! and μ depends on the velocity and the temperature only through `a_T v` (time–temperature
//! superposition, docs/theory.md §21): a point at `T` with `a_T = 10` equals the point at the
//! reference temperature and ten times the velocity. `rubberfric table` refuses the axis.

mod support;

use support::*;

#[test]
fn a_temperature_axis_collapses_onto_the_master_curve() {
    let out = scratch("sweep-temperature");
    std::fs::create_dir_all(&out).unwrap();
    // The default scene (one branch, τ = 0.01 at T_ref = 20) solved steady; WLF C1 = 1,
    // C2 = 10: log10 a_T(15) = −1·(−5)/(10 − 5) = 1, a_T = 10 exactly.
    let default = rubberfric::scene::DEFAULT_SCENE;
    let text_scene = default
        .replace(
            "branches = [{ modulus = 9.0, relaxation_time = 0.01 }]",
            "branches = [{ modulus = 9.0, relaxation_time = 0.01 }]\nreference_temperature = 20.0\n\
             wlf = { c1 = 1.0, c2 = 10.0 }",
        )
        .replace("sliding_periods = 4", "sliding_periods = 4\nmethod = \"steady\"\nsteady_shifts = 2")
        .replace(
            "petsc_options = \"-ksp_type preonly -pc_type lu\"",
            "petsc_options = \"\"",
        );
    assert!(text_scene.contains("wlf = ") && text_scene.contains("steady_shifts"));
    let path = out.join("scene.toml");
    std::fs::write(&path, &text_scene).unwrap();
    let sweep = out.join("sweep");
    let o = run(&[
        "sweep",
        path.to_str().unwrap(),
        "--velocity",
        "1.5915494309189533,15.915494309189533",
        "--temperature",
        "15,20",
        "--out",
        sweep.to_str().unwrap(),
    ]);
    assert_success(&o, "sweep --temperature");
    let csv = std::fs::read_to_string(sweep.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h.split(" [").next() == Some(n))
            .unwrap()
    };
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.trim().parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 4, "{csv}");
    let find = |v: f64, t: f64| {
        rows.iter()
            .find(|r| (r[col("velocity")] / v - 1.0).abs() < 1e-9 && r[col("temperature")] == t)
            .unwrap_or_else(|| panic!("no row v = {v}, T = {t} in\n{csv}"))
    };
    let cold = find(1.5915494309189533, 15.0);
    let warm = find(15.915494309189533, 20.0);
    assert_eq!(cold[col("log10_aT")], 1.0);
    assert_eq!(warm[col("log10_aT")], 0.0);
    let (mu_cold, mu_warm) = (cold[col("mu_mean")], warm[col("mu_mean")]);
    assert!(mu_warm > 0.01, "{csv}");
    assert!(
        (mu_cold / mu_warm - 1.0).abs() < 1e-6,
        "μ(v, 15) = {mu_cold} against μ(10 v, 20) = {mu_warm}"
    );
    // The other pair differs: the temperature does change μ at a fixed velocity.
    let slow_warm = find(1.5915494309189533, 20.0)[col("mu_mean")];
    assert!(
        (slow_warm / mu_cold - 1.0).abs() > 0.05,
        "{slow_warm} {mu_cold}"
    );
    for f in [
        "mu_master_curve.svg",
        "mu_vs_velocity.svg",
        "runs/p00_v00_t00/result.json",
    ] {
        assert!(sweep.join(f).exists(), "{f} missing");
    }
    let grid = std::fs::read_to_string(sweep.join("grid.toml")).unwrap();
    assert!(grid.contains("temperatures = [15.0, 20.0]"), "{grid}");
    let o = run(&["table", sweep.to_str().unwrap()]);
    assert!(
        !o.status.success() && text(&o).contains("temperature axis"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_temperature_needs_a_shift_law() {
    let out = scratch("sweep-temperature-bad");
    let o = run(&[
        "sweep",
        "--temperature",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(
        log.contains(
            "T = 20: material.temperature: a temperature needs material.reference_temperature"
        ),
        "{log}"
    );
}
