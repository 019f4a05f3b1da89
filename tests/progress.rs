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

/// `sweep --quiet`: each point's line and its result, and none of the phase and period lines
/// of its run, which a plain sweep prints; the outputs are the same.
#[test]
fn a_quiet_sweep_prints_each_point_and_its_result_only() {
    let dir = scratch("progress-sweep-quiet");
    let scene = quick_scene(&dir);
    let sweep = |name: &str, quiet: bool| {
        let out = dir.join(name);
        let mut args = vec![
            "sweep",
            scene.to_str().unwrap(),
            "--velocity",
            "1.6,16",
            "--out",
        ];
        let out_s = out.to_str().unwrap().to_string();
        let mut owned: Vec<String> = args.drain(..).map(String::from).collect();
        owned.push(out_s);
        if quiet {
            owned.push("--quiet".into());
        }
        let refs: Vec<&str> = owned.iter().map(String::as_str).collect();
        let o = run(&refs);
        assert_success(&o, "sweep");
        (text(&o), out)
    };
    let (loud, loud_out) = sweep("loud", false);
    let (quiet, quiet_out) = sweep("quiet", true);
    assert!(
        loud.contains("period") || loud.contains("pressure phase"),
        "the plain sweep prints its runs' progress:\n{loud}"
    );
    assert!(
        !quiet.contains("period  1") && !quiet.contains("pressure phase"),
        "{quiet}"
    );
    for k in 1..=2 {
        assert!(quiet.contains(&format!("sweep {k}/2: p = ")), "{quiet}");
    }
    assert_eq!(quiet.matches("  mu = ").count(), 2, "{quiet}");
    assert!(quiet.lines().count() < loud.lines().count());
    // Same numbers either way.
    let rows = |out: &std::path::Path| {
        let t = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        t.lines()
            .skip(1)
            .map(|l| l.split(',').take(5).collect::<Vec<_>>().join(","))
            .collect::<Vec<_>>()
    };
    assert_eq!(rows(&loud_out), rows(&quiet_out));
}
