//! `rubberfric sweep` through the binary: the grid is validated before the first run, and a
//! point whose run fails is recorded with its reason while the sweep goes on.

mod support;

use support::*;

/// A negative pressure among the grid points stops the sweep before any run, naming the point.
#[test]
fn an_invalid_grid_point_stops_the_sweep_before_any_run() {
    let out = scratch("sweep-invalid");
    let scene = scene_path("stability/steep_h0.2.toml");
    let o = run(&[
        "sweep",
        scene.to_str().unwrap(),
        "--pressure",
        "0.5,-1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(
        log.contains("1 of the 2 sweep points are invalid (nothing was run)")
            && log.contains("p = -1"),
        "{log}"
    );
    assert!(!out.join("sweep.csv").exists(), "no point may have run");
}

/// On h/λ = 0.2, p/G∞ = 0.5 converges and p/G∞ = 3 folds the bottom element (det F < 0,
/// docs/stability.md `pressure_3_steep`): the sweep writes the good row, lists the failure
/// with its reason, and exits non-zero.
#[test]
fn a_failed_point_is_recorded_and_the_sweep_goes_on() {
    let out = scratch("sweep-failure");
    let base = scene_path("stability/steep_h0.2.toml");
    let text_scene = with_sets(
        &std::fs::read_to_string(&base).unwrap(),
        &[
            ("loading.sliding_periods", Set::I(1)),
            ("loading.pressure_steps", Set::I(6)),
        ],
        "steep_h0.2.toml",
    );
    let path = out.join("scene.toml");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(&path, text_scene).unwrap();
    let o = run(&[
        "sweep",
        path.to_str().unwrap(),
        "--pressure",
        "3,0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(log.contains("1 of the 2 sweep points failed"), "{log}");
    let failures = std::fs::read_to_string(out.join("failures.txt")).unwrap();
    assert!(
        failures.starts_with("p = 3e0, v = ") && failures.contains("Newton diverged"),
        "{failures}"
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 1, "{csv}");
    let mu: f64 = rows[0].split(',').nth(4).unwrap().parse().unwrap();
    assert!(mu.is_finite() && mu > 0.0, "{csv}");
}
