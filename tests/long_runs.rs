//! Long runs that survive: a run killed (SIGKILL) at any point resumes from its last checkpoint to
//! the results of an uninterrupted run, bit for bit serially and to 1e-12 on two MPI ranks (where
//! two uninterrupted runs agree only that far); SIGINT stops
//! a run after the current step with a checkpoint and partial results; an output folder in use by
//! a live run is refused; a checkpoint is refused for another scene or another number of ranks.
//!
//! The kill points are set by `RUBBERFRIC_FAULT` (the run kills or interrupts itself at a given
//! step, see `friction::fault`), so each case is deterministic. Scene: the 12 × 6 element, p = 2
//! case of `tests/scenes/stability` (3 pressure steps, 2 sliding periods of 16 steps) with a VTK
//! snapshot every 5 steps.

mod support;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;
use support::*;

fn base_scene(sets: &[(&str, Set)]) -> String {
    let text = std::fs::read_to_string(scene_path("stability/degree_2.toml")).unwrap();
    let mut all = vec![("output.vtk_every", Set::I(5))];
    all.extend_from_slice(sets);
    with_sets(&text, &all, "degree_2.toml")
}

/// `rubberfric ARGS` on `ranks` ranks with `RUBBERFRIC_FAULT=fault` (if given).
fn run_faulty(ranks: usize, fault: Option<&str>, args: &[&str]) -> Output {
    let mut c = if ranks == 1 {
        Command::new(binary())
    } else {
        let mut c = Command::new("mpirun");
        c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .args(["-n", &ranks.to_string(), "--oversubscribe"])
            .arg(binary());
        c
    };
    if let Some(f) = fault {
        c.env("RUBBERFRIC_FAULT", f);
    }
    c.args(args).output().expect("rubberfric runs")
}

/// `result.json` without what differs between an interrupted-and-resumed run and a straight one
/// (wall time, the step resumed from).
fn comparable(r: &Value) -> Value {
    let mut r = r.clone();
    r.as_object_mut().unwrap().remove("timing");
    // How the process was started (a resumed run has --resume on its command line).
    r.as_object_mut().unwrap().remove("provenance");
    r["scene"].as_object_mut().unwrap().remove("file");
    // The checkpoints a run leaves depend on where it was stopped.
    let files: Vec<Value> = r["files"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| !f.as_str().unwrap().starts_with("checkpoint/"))
        .cloned()
        .collect();
    r["files"] = Value::Array(files);
    r["solver"]
        .as_object_mut()
        .unwrap()
        .remove("resumed_after_step");
    r
}

/// How closely two runs' outputs must agree.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Agreement {
    /// Byte for byte (serial runs).
    Exact,
    /// Every number to 1e-12 relative to the largest of its column or file (on two ranks the
    /// parallel direct solver's dynamic scheduling may reorder sums between any two runs).
    Within1e12,
}

/// The numbers of a text (tokens that parse as `f64`).
fn numbers(text: &str) -> Vec<f64> {
    text.split(|c: char| c.is_whitespace() || c == ',' || c == '"' || c == '<' || c == '>')
        .filter_map(|t| t.parse::<f64>().ok())
        .collect()
}

/// `a` and `b` agree to 1e-12 of their largest magnitude, number by number.
fn assert_close(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: different counts of numbers");
    let scale = a.iter().chain(b).fold(0.0f64, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-12 * scale,
            "{what}: number {i}: {x:e} vs {y:e}"
        );
    }
}

/// JSON values equal, numbers to 1e-12 relative (1e-15 absolute near zero).
fn assert_json_close(a: &Value, b: &Value, path: &str) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut kx: Vec<_> = x.keys().collect();
            let mut ky: Vec<_> = y.keys().collect();
            kx.sort();
            ky.sort();
            assert_eq!(kx, ky, "{path}: keys differ");
            for k in kx {
                assert_json_close(&x[k], &y[k], &format!("{path}.{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: lengths differ");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                assert_json_close(u, v, &format!("{path}[{i}]"));
            }
        }
        (Value::Number(_), Value::Number(_)) => {
            let (u, v) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!(
                (u - v).abs() <= 1e-12 * u.abs().max(v.abs()) + 1e-15,
                "{path}: {u:e} vs {v:e}"
            );
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

/// Asserts that the outputs in `b` are those in `a`: `timeseries.csv`, `contact_profile.csv`,
/// `result.json` but for the wall time, and every VTK file.
fn assert_same_outputs(a: &Path, b: &Path, agreement: Agreement, what: &str) {
    let read =
        |p: &Path| std::fs::read(p).unwrap_or_else(|e| panic!("{what}: {}: {e}", p.display()));
    let same = |x: &Path, y: &Path, file: &str| match agreement {
        Agreement::Exact => assert!(read(x) == read(y), "{what}: {file} differs"),
        Agreement::Within1e12 => {
            let text = |p: &Path| String::from_utf8(read(p)).unwrap();
            if file.ends_with(".vts") {
                // Array by array, decoded from the binary appended data.
                let (ax, ay) = (vtk_arrays(&read(x)), vtk_arrays(&read(y)));
                assert_eq!(ax.len(), ay.len(), "{what}: {file}: arrays");
                for ((nx, vx), (ny, vy)) in ax.iter().zip(&ay) {
                    assert_eq!(nx, ny, "{what}: {file}");
                    assert_close(vx, vy, &format!("{what}: {file} {nx}"));
                }
            } else if file.ends_with(".csv") {
                let (tx, ty) = (text(x), text(y));
                // Column by column.
                let rows = |t: &str| -> Vec<Vec<f64>> { t.lines().skip(1).map(numbers).collect() };
                let (rx, ry) = (rows(&tx), rows(&ty));
                assert_eq!(rx.len(), ry.len(), "{what}: {file}: rows");
                for c in 0..rx[0].len() {
                    let col = |r: &[Vec<f64>]| r.iter().map(|row| row[c]).collect::<Vec<_>>();
                    assert_close(&col(&rx), &col(&ry), &format!("{what}: {file} column {c}"));
                }
            } else {
                let (tx, ty) = (text(x), text(y));
                assert_close(&numbers(&tx), &numbers(&ty), &format!("{what}: {file}"));
            }
        }
    };
    same(
        &a.join("timeseries.csv"),
        &b.join("timeseries.csv"),
        "timeseries.csv",
    );
    same(
        &a.join("contact_profile.csv"),
        &b.join("contact_profile.csv"),
        "contact_profile.csv",
    );
    let (ra, rb) = (
        read_json(&a.join("result.json")),
        read_json(&b.join("result.json")),
    );
    match agreement {
        Agreement::Exact => {
            assert_eq!(
                comparable(&ra),
                comparable(&rb),
                "{what}: result.json differs"
            )
        }
        Agreement::Within1e12 => {
            let (mut ca, mut cb) = (comparable(&ra), comparable(&rb));
            // The quadrature-point measure of the contact counts the points with a positive
            // interpolated pressure: a point at the contact edge whose pressure is zero to
            // round-off may count in one run and not in the other (two ranks sum in an order
            // that varies, so the states agree to 1e-12, not bit for bit). It may differ by one
            // point's share; the continuous measures and the pressure profile above are held to
            // 1e-12.
            let key = "fraction_pointwise";
            let (fa, fb) = (
                num(&ca, "contact.fraction_pointwise"),
                num(&cb, "contact.fraction_pointwise"),
            );
            // One element's share of the face along x (the elements of the resolved mesh).
            let across = ca["scene"]["derived"]["elements"][0].as_f64().unwrap();
            assert!(
                (fa - fb).abs() <= 1.0 / across + 1e-12,
                "{what}: contact.{key}: {fa} vs {fb} ({across} elements along x)"
            );
            for c in [&mut ca, &mut cb] {
                c["contact"].as_object_mut().unwrap().remove(key);
            }
            assert_json_close(&ca, &cb, "result")
        }
    }
    let frames = |d: &Path| {
        let mut names: Vec<String> = std::fs::read_dir(d.join("vtk"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    let names = frames(a);
    assert_eq!(names, frames(b), "{what}: the VTK frames differ");
    assert!(names.len() > 5, "{names:?}");
    for n in &names {
        same(
            &a.join("vtk").join(n),
            &b.join("vtk").join(n),
            &format!("vtk/{n}"),
        );
    }
}

/// Runs the scene uninterrupted, then for each fault a run killed by it and its resumption, and
/// compares the outputs.
fn kill_and_resume(ranks: usize, faults: &[(&str, usize)], tag: &str) {
    let dir = scratch(&format!("long-runs-{tag}"));
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, base_scene(&[])).unwrap();
    let scene = scene.to_str().unwrap();
    let reference = dir.join("reference");
    let r = reference.to_str().unwrap();
    let o = run_faulty(
        ranks,
        None,
        &["run", scene, "--out", r, "--checkpoint-every", "2"],
    );
    assert_success(&o, "the uninterrupted run");
    let straight = read_json(&reference.join("result.json"));
    assert_eq!(straight["status"], "not_steady", "{straight}");
    for &(fault, resumed_after) in faults {
        let out = dir.join(fault.replace([':', '@'], "-"));
        let d = out.to_str().unwrap();
        let o = run_faulty(
            ranks,
            Some(fault),
            &["run", scene, "--out", d, "--checkpoint-every", "2"],
        );
        assert!(
            !o.status.success(),
            "{fault}: the run was not stopped:\n{}",
            text(&o)
        );
        if fault.starts_with("interrupt") {
            // Every rank stops after the same step, with partial results and the lock released.
            let partial = read_json(&out.join("result.json"));
            assert_eq!(partial["status"], "interrupted", "{fault}");
            assert_eq!(
                num(&partial, "solver.steps"),
                resumed_after as f64,
                "{fault}"
            );
            assert!(!out.join(".rubberfric.lock").exists());
        } else {
            assert!(
                !out.join("result.json").exists(),
                "{fault}: a killed run wrote results"
            );
            // The killed run's lock file stays behind; the resumed run takes it over.
            assert!(out.join(".rubberfric.lock").exists());
        }
        let o = run_faulty(ranks, None, &["run", "--resume", d]);
        assert_success(&o, &format!("resuming after {fault}"));
        assert!(
            text(&o).contains(&format!(
                "resumed from the checkpoint after step {resumed_after}"
            )),
            "{fault}:\n{}",
            text(&o)
        );
        let agreement = if ranks == 1 {
            Agreement::Exact
        } else {
            Agreement::Within1e12
        };
        assert_same_outputs(&reference, &out, agreement, fault);
        let resumed = read_json(&out.join("result.json"));
        assert_eq!(
            num(&resumed, "solver.resumed_after_step"),
            resumed_after as f64
        );
        assert!(!out.join(".rubberfric.lock").exists());
    }
}

/// Killed in the pressure ramp, while a checkpoint is being written (its files complete, `latest`
/// not yet pointing at them: the previous checkpoint is used), and in the middle of the second
/// sliding period: each resumption ends with the uninterrupted run's outputs, bit for bit.
#[test]
fn a_run_killed_at_three_points_resumes_to_identical_results() {
    kill_and_resume(
        1,
        &[
            ("kill-after-step:3", 2),
            ("kill-before-publish:12", 10),
            ("kill-after-step:30", 28),
        ],
        "serial",
    );
}

/// On two ranks: killed in sliding, and interrupted by SIGINT on the second rank alone (the ranks
/// agree on the interruption once per step and stop after the same step).
#[test]
fn a_run_killed_on_two_ranks_resumes_to_identical_results() {
    // SIGINT on the second rank only: the ranks agree to stop after the step.
    kill_and_resume(
        2,
        &[
            ("kill-after-step:27", 26),
            ("interrupt-after-step:11@1", 11),
        ],
        "two-ranks",
    );
}

/// SIGINT (here sent by the run to itself after step 10) finishes the step, writes a checkpoint
/// and a partial `result.json` with status "interrupted", and exits 130; the checkpoint resumes
/// to the uninterrupted results.
#[test]
fn sigint_leaves_partial_results_and_a_checkpoint_that_resumes() {
    let dir = scratch("long-runs-sigint");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, base_scene(&[])).unwrap();
    let scene = scene.to_str().unwrap();
    let (a, b) = (dir.join("straight"), dir.join("interrupted"));
    let o = run_faulty(1, None, &["run", scene, "--out", a.to_str().unwrap()]);
    assert_success(&o, "the uninterrupted run");
    let o = run_faulty(
        1,
        Some("interrupt-after-step:10"),
        &["run", scene, "--out", b.to_str().unwrap()],
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(130), "{t}");
    assert!(t.contains("interrupted after step 10"), "{t}");
    let partial = read_json(&b.join("result.json"));
    assert_eq!(partial["status"], "interrupted");
    assert!(partial["status_detail"]
        .as_str()
        .unwrap()
        .contains("after step 10"));
    assert_eq!(num(&partial, "solver.steps"), 10.0);
    // Step 10 is in the first sliding period: no whole period yet, and the status says why.
    assert!(partial["mu"]["mean"].is_null());
    let latest = std::fs::read_to_string(b.join("checkpoint/latest")).unwrap();
    assert_eq!(latest.trim(), "step-000010");
    let o = run_faulty(1, None, &["run", "--resume", b.to_str().unwrap()]);
    assert_success(&o, "resuming the interrupted run");
    assert_same_outputs(&a, &b, Agreement::Exact, "resumed after SIGINT");
}

/// A checkpoint resumes only the scene it was written for, on as many ranks as wrote it.
#[test]
fn a_checkpoint_refuses_another_scene_and_another_rank_count() {
    let dir = scratch("long-runs-refusals");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, base_scene(&[])).unwrap();
    let other = dir.join("other.toml");
    std::fs::write(&other, base_scene(&[("loading.velocity", Set::F(0.3))])).unwrap();
    let out = dir.join("out");
    let d = out.to_str().unwrap();
    let o = run_faulty(
        1,
        Some("kill-after-step:9"),
        &[
            "run",
            scene.to_str().unwrap(),
            "--out",
            d,
            "--checkpoint-every",
            "4",
        ],
    );
    assert!(!o.status.success());
    let o = run(&["run", other.to_str().unwrap(), "--resume", d]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(
        t.contains("the checkpoint was written for a different scene")
            && t.contains("loading.velocity: 0.159")
            && t.contains("0.3 now"),
        "{t}"
    );
    assert!(!out.join("result.json").exists());
    let o = mpirun(2, &["run", "--resume", d]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains("written by 1 MPI ranks, this run has 2"), "{t}");
    let o = run(&["run", "--resume", dir.join("nothing").to_str().unwrap()]);
    assert!(
        text(&o).contains("no checkpoint to resume from"),
        "{}",
        text(&o)
    );
}

/// A second run into an output folder that a live run holds is refused with the holder's PID;
/// SIGINT from outside stops the holder with a checkpoint, exit 130 and the lock released.
#[test]
fn a_locked_output_folder_is_refused_and_sigint_stops_the_holder() {
    let dir = scratch("long-runs-lock");
    let scene = dir.join("scene.toml");
    // Never steady, a thousand periods: the run is still going when it is stopped.
    std::fs::write(
        &scene,
        base_scene(&[
            ("loading.sliding_periods", Set::I(1000)),
            ("loading.steady_tolerance", Set::F(1e-300)),
        ]),
    )
    .unwrap();
    let out = dir.join("out");
    let mut holder = Command::new(binary())
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--checkpoint-every", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !out.join("checkpoint/latest").exists() {
        assert!(
            holder.try_wait().unwrap().is_none(),
            "the long run ended early"
        );
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no checkpoint after 2 minutes"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(
        t.contains("the output folder is in use by another run")
            && t.contains(&format!("process {}", holder.id())),
        "{t}"
    );
    unsafe {
        libc::kill(holder.id() as libc::pid_t, libc::SIGINT);
    }
    let status = holder.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let partial = read_json(&out.join("result.json"));
    assert_eq!(partial["status"], "interrupted");
    assert!(!out.join(".rubberfric.lock").exists());
}

/// A new run into a folder clears the VTK frames and the checkpoint of the run before it.
#[test]
fn a_new_run_clears_the_frames_and_checkpoint_of_an_earlier_run() {
    let dir = scratch("long-runs-fresh");
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("vtk")).unwrap();
    std::fs::create_dir_all(out.join("checkpoint/step-000999")).unwrap();
    std::fs::write(out.join("checkpoint/latest"), "step-000999\n").unwrap();
    std::fs::write(out.join("vtk/step_00999.vts"), "an earlier run").unwrap();
    std::fs::write(out.join("vtk/notes.txt"), "not a frame").unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        base_scene(&[("loading.sliding_periods", Set::I(1))]),
    )
    .unwrap();
    // Checkpoints at one sliding period (16 steps), asked for: a run this short writes none by
    // default.
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--checkpoint-every",
        "16",
    ]);
    assert_success(&o, "the run");
    assert!(!out.join("vtk/step_00999.vts").exists());
    assert!(out.join("vtk/notes.txt").exists());
    assert!(out.join("vtk/step_00005.vts").exists());
    assert!(!out.join("checkpoint/step-000999").exists());
    // The last checkpoint after 16 steps.
    assert_eq!(
        std::fs::read_to_string(out.join("checkpoint/latest"))
            .unwrap()
            .trim(),
        "step-000016"
    );
}

/// A run that reached its steady state leaves a checkpoint of its last step; resuming it writes
/// the same results again without another step.
#[test]
fn resuming_a_finished_run_repeats_its_results() {
    let dir = scratch("long-runs-finished");
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        base_scene(&[("loading.steady_tolerance", Set::F(0.5))]),
    )
    .unwrap();
    let out = dir.join("out");
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--checkpoint-every",
        "16",
    ]);
    assert_success(&o, "the run");
    let first = read_json(&out.join("result.json"));
    assert_eq!(first["status"], "complete");
    let steps = num(&first, "solver.steps") as usize;
    assert_eq!(
        std::fs::read_to_string(out.join("checkpoint/latest"))
            .unwrap()
            .trim(),
        format!("step-{steps:06}")
    );
    let o = run(&["run", "--resume", out.to_str().unwrap()]);
    assert_success(&o, "resuming the finished run");
    let t = text(&o);
    assert!(
        t.contains(&format!("resumed from the checkpoint after step {steps}")),
        "{t}"
    );
    assert!(!t.contains("period  3"), "{t}");
    let again = read_json(&out.join("result.json"));
    assert_eq!(comparable(&first), comparable(&again));
}
