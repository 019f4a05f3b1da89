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

/// The grid point `K` fails by fault injection on the first run; `--resume` (with the folder's
/// stored scene and grid) runs only that point, keeps the finished rows byte for byte, and
/// completes the sweep. Piped, the sweep prints the period lines of each run. A resume with
/// another scene is refused before anything runs.
#[test]
fn a_resumed_sweep_runs_only_the_points_it_lacks() {
    let out = scratch("sweep-resume");
    let base =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/friction-table/scene.toml");
    let text_scene = with_sets(
        &std::fs::read_to_string(&base).unwrap(),
        &[("loading.sliding_periods", Set::I(2))],
        "friction-table scene",
    );
    let path = out.join("scene.in.toml");
    std::fs::write(&path, &text_scene).unwrap();
    let sweep_dir = out.join("sweep");
    let first = std::process::Command::new(binary())
        .env("RUBBERFRIC_FAULT", "fail-sweep-point:2")
        .args([
            "sweep",
            path.to_str().unwrap(),
            "--pressure",
            "0.5",
            "--velocity",
            "1.6,16,160",
            "--out",
            sweep_dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let log = text(&first);
    assert!(!first.status.success(), "{log}");
    assert!(log.contains("1 of the 3 sweep points failed"), "{log}");
    assert!(
        log.contains("period  1: mu = "),
        "piped, the period lines are printed: {log}"
    );
    let failures = std::fs::read_to_string(sweep_dir.join("failures.txt")).unwrap();
    assert!(
        failures.starts_with("p = 5e-1, v = 1.6e1: injected failure"),
        "{failures}"
    );
    let csv1 = std::fs::read_to_string(sweep_dir.join("sweep.csv")).unwrap();
    let rows1: Vec<&str> = csv1.lines().skip(1).collect();
    assert_eq!(rows1.len(), 2, "{csv1}");

    // Another scene for the same folder: refused, nothing runs.
    let other = out.join("other.toml");
    std::fs::write(
        &other,
        with_sets(&text_scene, &[("geometry.height", Set::F(2.0))], "other"),
    )
    .unwrap();
    let o = run(&[
        "sweep",
        other.to_str().unwrap(),
        "--resume",
        "--out",
        sweep_dir.to_str().unwrap(),
    ]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(
        log.contains("the sweep was started with another scene") && log.contains("geometry.height"),
        "{log}"
    );

    let second = run(&["sweep", "--resume", "--out", sweep_dir.to_str().unwrap()]);
    let log = text(&second);
    assert_success(&second, "sweep --resume");
    assert_eq!(
        log.matches("pressure phase:").count(),
        1,
        "only the missing point runs: {log}"
    );
    assert!(
        log.contains("sweep 1/3: p = 5.000000e-1, v = 1.600000e0: done"),
        "{log}"
    );
    assert!(
        log.contains("sweep 3/3: p = 5.000000e-1, v = 1.600000e2: done"),
        "{log}"
    );
    let csv2 = std::fs::read_to_string(sweep_dir.join("sweep.csv")).unwrap();
    let rows2: Vec<&str> = csv2.lines().skip(1).collect();
    assert_eq!(rows2.len(), 3, "{csv2}");
    // The finished rows are kept as they were (their wall times too), in grid order.
    assert_eq!((rows2[0], rows2[2]), (rows1[0], rows1[1]));
    assert!(
        rows2[1].starts_with("5.000000000000e-1,1.600000000000e1,"),
        "{csv2}"
    );
    assert!(
        !sweep_dir.join("failures.txt").exists(),
        "the repaired failure is no longer listed"
    );
    let table = run(&["table", sweep_dir.to_str().unwrap()]);
    assert_success(&table, "table of the resumed sweep");
    // μ(v) is drawn against v in the scene's units, as the command line gave it; the label
    // gives the factor to vτ/λ.
    let svg = std::fs::read_to_string(sweep_dir.join("mu_vs_velocity.svg")).unwrap();
    assert!(
        svg.contains("v [mm/s]") && svg.contains("(v tau / lambda = v x 0.01 s/mm)"),
        "{svg}"
    );
}
