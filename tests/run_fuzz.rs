//! A bounded, seeded fuzz of runs (not only of `validate`): mutated good scenes that the reader
//! accepts and whose predicted work is small are run by the binary under a wall-clock limit.
//! No run may panic or abort, none may run past its limit (a hang: ten times the work check's
//! estimate, at least 120 s), and every exit 0 must report finite numbers (no NaN as success);
//! a refusal must be a named error (`rubberfric: error: …`, exit 1) with a `result.json` of
//! status "failed" when the run had started.
//!
//! `RUBBERFRIC_RUN_FUZZ=N` runs N scenes instead of 100 (the counts are printed), and
//! `RUBBERFRIC_RUN_FUZZ_FIRST=K` starts at the K-th runnable scene of the same seeded sequence
//! (the first K are drawn and classified but not run), so that runs of `FIRST = 0, N = 700` and
//! `FIRST = 700, N = 300` together cover the 1000 scenes of one `N = 1000` run.

mod support;

use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rubberfric::campaign::session::predicted_work;
use rubberfric::rve::RveSpec;
use rubberfric::scene::Scene;
use rubberfric::testing::SeededRng;
use support::*;

/// Predicted work above which a mutated scene is not run (seconds of the work check's estimate).
const MAX_PREDICTED_S: f64 = 30.0;

/// `rubberfric ARGS` killed after `limit`: `(exit code, log, timed out)`.
fn run_limited(args: &[&str], limit: Duration) -> (Option<i32>, String, bool) {
    let mut child = Command::new(binary())
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rubberfric binary starts");
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    let (status, timed_out) = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break (status, false);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            break (child.wait().unwrap(), true);
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let log = format!("{}{}", t_out.join().unwrap(), t_err.join().unwrap());
    (status.code(), log, timed_out)
}

#[derive(Default, Debug)]
struct Counts {
    mutated: usize,
    rejected_by_reader: usize,
    predicted_long: usize,
    /// Runnable scenes before `RUBBERFRIC_RUN_FUZZ_FIRST`, not run.
    skipped: usize,
    run: usize,
    finished: usize,
    named_errors: usize,
    /// Of the named errors: runs stopped at their Newton budget.
    newton_budget: usize,
    panics: usize,
    hangs: usize,
    nan_successes: usize,
    other: usize,
}

#[test]
fn mutated_scenes_run_without_panics_hangs_or_nan() {
    let wanted: usize = std::env::var("RUBBERFRIC_RUN_FUZZ")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100);
    let first: usize = std::env::var("RUBBERFRIC_RUN_FUZZ_FIRST")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    // Small bases (coarse meshes, few steps) so that most mutations run in seconds.
    let coarse = |text: String| {
        with_sets(
            &text,
            &[
                ("loading.sliding_periods", Set::I(1)),
                ("loading.steps_per_period", Set::I(12)),
                ("output.vtk_every", Set::I(0)),
            ],
            "fuzz base",
        )
    };
    let sources: Vec<String> = [
        "good/default_viscoelastic_2d.toml",
        "good/elastic_flat_2d.toml",
        "good/sum_of_sinusoids_2d.toml",
    ]
    .iter()
    .map(|p| std::fs::read_to_string(scene_path(p)).unwrap())
    .map(coarse)
    .collect();
    let dir = scratch("run-fuzz");
    let mut rng = SeededRng::new(20261225);
    let mut c = Counts::default();
    let mut failures = Vec::new();
    while c.run < wanted && c.mutated < 200 * (wanted + first) {
        let base = &sources[c.mutated % sources.len()];
        c.mutated += 1;
        let text = mutate(base, &mut rng);
        let Ok(scene) = Scene::from_str(&text, "fuzz.toml") else {
            c.rejected_by_reader += 1;
            continue;
        };
        if RveSpec::from_scene(&scene).is_err() {
            c.rejected_by_reader += 1;
            continue;
        }
        let predicted = predicted_work(&scene, 1).0;
        if predicted > MAX_PREDICTED_S || scene.size_estimate().bytes > 200_000_000 {
            c.predicted_long += 1;
            continue;
        }
        if c.skipped < first {
            c.skipped += 1;
            continue;
        }
        c.run += 1;
        if c.run % 100 == 0 {
            eprintln!("run fuzz so far: {c:?} ({} failures)", failures.len());
        }
        let path = dir.join("scene.toml");
        std::fs::write(&path, &text).unwrap();
        let out = dir.join("out");
        let _ = std::fs::remove_dir_all(&out);
        let limit = Duration::from_secs_f64((10.0 * predicted).max(120.0));
        let (code, log, timed_out) = run_limited(
            &[
                "run",
                path.to_str().unwrap(),
                "--quiet",
                "--out",
                out.to_str().unwrap(),
            ],
            limit,
        );
        let case = || {
            format!(
                "scene {} (predicted {predicted:.1} s):\n{text}\n--- log:\n{log}",
                c.mutated
            )
        };
        if log.contains("panicked") {
            c.panics += 1;
            failures.push(format!("panic: {}", case()));
        } else if timed_out {
            c.hangs += 1;
            failures.push(format!("no end within {limit:?}: {}", case()));
            eprintln!("{}", failures.last().unwrap());
        } else if code == Some(0) {
            let r = read_json(&out.join("result.json"));
            let sliding = scene.loading.velocity > 0.0;
            let finite = ["mu.mean", "mu.min", "mu.max"]
                .iter()
                .all(|k| try_num(&r, k).is_some_and(f64::is_finite));
            let series = std::fs::read_to_string(out.join("timeseries.csv")).unwrap_or_default();
            let csv_finite =
                !series.to_ascii_lowercase().contains("nan") && !series.contains("inf");
            if (sliding && !finite) || !csv_finite {
                c.nan_successes += 1;
                failures.push(format!("exit 0 without finite numbers: {}", case()));
            } else {
                c.finished += 1;
            }
        } else if code == Some(1) && log.contains("rubberfric: error: ") {
            c.named_errors += 1;
            if log.contains("the Newton budget of the run is spent") {
                c.newton_budget += 1;
            }
            // A run that started and failed says so in result.json.
            if let Ok(t) = std::fs::read_to_string(out.join("result.json")) {
                let r: serde_json::Value = serde_json::from_str(&t).unwrap();
                if r["status"] != "failed" {
                    failures.push(format!(
                        "result.json of a failed run: {}: {}",
                        r["status"],
                        case()
                    ));
                }
            }
        } else {
            c.other += 1;
            failures.push(format!("exit {code:?}: {}", case()));
        }
    }
    println!("run fuzz: {c:?}");
    assert!(c.run >= wanted.min(50), "too few runnable mutations: {c:?}");
    assert!(
        failures.is_empty(),
        "{c:?}\n{} failures, the first:\n{}",
        failures.len(),
        failures
            .iter()
            .take(3)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n=====\n")
    );
}
