//! What a run prints and keeps: the same progress lines serially and under `mpirun` (rank 0's
//! standard output only, whatever the launcher hands the ranks), none with `--quiet`, and
//! checkpoints by default only for runs predicted to take minutes.

mod support;

use support::*;

fn quick_scene(dir: &std::path::Path) -> std::path::PathBuf {
    let o = run(&["scene", "--default"]);
    let text = String::from_utf8(o.stdout)
        .unwrap()
        .replace(
            "elements_per_wavelength = 24",
            "elements_per_wavelength = 8",
        )
        .replace("elements_height = 10", "elements_height = 4")
        .replace("sliding_periods = 4", "sliding_periods = 2")
        .replace("steps_per_period = 48", "steps_per_period = 16");
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The progress lines of a log, without their numbers (timings and iteration counts differ).
fn shape(log: &str) -> Vec<String> {
    log.lines()
        .filter(|l| l.starts_with("  ") && !l.contains("BLAS"))
        .map(|l| l.split_whitespace().next().unwrap_or("").to_string())
        .collect()
}

#[test]
fn the_same_progress_lines_serially_and_under_mpirun_and_none_with_quiet() {
    let dir = scratch("progress-lines");
    let scene = quick_scene(&dir);
    let serial = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        dir.join("a").to_str().unwrap(),
    ]);
    assert_success(&serial, "serial run");
    let parallel = mpirun(
        2,
        &[
            "run",
            scene.to_str().unwrap(),
            "--out",
            dir.join("b").to_str().unwrap(),
        ],
    );
    assert_success(&parallel, "mpirun -n 2");
    let (a, b) = (text(&serial), text(&parallel));
    assert_eq!(shape(&a), shape(&b), "serial:\n{a}\nmpirun:\n{b}");
    assert!(
        !b.contains("press   1/"),
        "per-step lines under mpirun:\n{b}"
    );

    let quiet = run(&[
        "run",
        scene.to_str().unwrap(),
        "--quiet",
        "--out",
        dir.join("c").to_str().unwrap(),
    ]);
    assert_success(&quiet, "run --quiet");
    let q = text(&quiet);
    assert!(
        !q.contains("period  1") && !q.contains("pressure phase"),
        "{q}"
    );
    assert!(q.contains("mu = ") && q.contains("results: "), "{q}");
}

#[test]
fn a_short_run_keeps_no_checkpoint_unless_asked() {
    let dir = scratch("progress-checkpoints");
    let scene = quick_scene(&dir);
    let (a, b) = (dir.join("a"), dir.join("b"));
    let o = run(&["run", scene.to_str().unwrap(), "--out", a.to_str().unwrap()]);
    assert_success(&o, "run");
    assert!(
        !a.join("checkpoint").exists(),
        "a short run left a checkpoint"
    );
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--checkpoint-every",
        "16",
        "--out",
        b.to_str().unwrap(),
    ]);
    assert_success(&o, "run --checkpoint-every");
    assert!(b.join("checkpoint/latest").exists());
}
