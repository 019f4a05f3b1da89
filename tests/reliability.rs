//! Exit codes that tell the truth: signals honoured in every long phase (steady continuation,
//! sweeps), checkpoints that refuse anything not written together for one scene, friction tables
//! with values outside the physical range refused, the memory check against the process's
//! limits, and a broken pipe on standard output a quiet end.
//!
//! Signals are sent by the run to itself through `RUBBERFRIC_FAULT=interrupt-after-step:N` (see
//! `friction::fault`), so each case is deterministic. `RUBBERFRIC_TEST_BINARY` runs the tests
//! against another build.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use support::*;

/// `rubberfric ARGS` with `RUBBERFRIC_FAULT=fault`.
fn run_with_fault(fault: &str, args: &[&str]) -> Output {
    Command::new(binary())
        .env("RUBBERFRIC_FAULT", fault)
        .args(args)
        .output()
        .expect("rubberfric runs")
}

/// The steady linear-limit scene on an 8 × 8 mesh at three surface positions (about a second).
fn steady_scene() -> String {
    scene(
        "steady_linear_limit.toml",
        &[
            ("discretization.elements_per_wavelength", Set::I(8)),
            ("discretization.elements_height", Set::I(8)),
            ("loading.steady_shifts", Set::I(3)),
        ],
    )
}

/// The 12 × 6 element, p = 2 stability case (3 pressure steps, 2 sliding periods of 16 steps).
fn stepping_scene(sets: &[(&str, Set)]) -> String {
    let text = std::fs::read_to_string(scene_path("stability/degree_2.toml")).unwrap();
    with_sets(&text, sets, "degree_2.toml")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

// ---------------------------------------------------------------------------------------------
// 1. Signals in every long phase
// ---------------------------------------------------------------------------------------------

/// SIGINT during the steady continuation (after its second solve) stops the run: result.json
/// with status "interrupted", μ null, exit 130, and a message that says there is no checkpoint.
#[test]
fn sigint_stops_a_steady_run_with_status_interrupted_and_exit_130() {
    let dir = scratch("reliability-steady-sigint");
    let scene = write(&dir, "scene.toml", &steady_scene());
    let out = dir.join("out");
    let o = run_with_fault(
        "interrupt-after-step:2",
        &["run", s(&scene), "--out", s(&out)],
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(130), "{t}");
    assert!(t.contains("has no checkpoint"), "{t}");
    let r = read_json(&out.join("result.json"));
    assert_eq!(r["status"], "interrupted", "{r}");
    assert!(r["mu"]["mean"].is_null(), "{r}");
    assert_eq!(num(&r, "solver.steps"), 2.0, "{r}");
    assert!(!out.join("checkpoint").exists());
}

/// SIGINT during a sweep point stops that point after its step with a checkpoint in its run
/// folder, writes sweep.csv (no point done), exits 130; the resumed sweep continues the point
/// from its checkpoint and runs the other.
#[test]
fn sigint_stops_a_sweep_with_a_checkpoint_of_the_point_in_progress_and_resume_finishes_it() {
    let dir = scratch("reliability-sweep-sigint");
    let scene = write(&dir, "scene.toml", &stepping_scene(&[]));
    let out = dir.join("sweep");
    let o = run_with_fault(
        "interrupt-after-step:5",
        &[
            "sweep",
            s(&scene),
            "--velocity",
            "0.1,0.2",
            "--out",
            s(&out),
        ],
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(130), "{t}");
    assert!(t.contains("sweep interrupted"), "{t}");
    assert!(
        t.contains("1 stopped with a checkpoint (runs/p00_v00)"),
        "{t}"
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1, "no point done:\n{csv}");
    assert!(out.join("runs/p00_v00/checkpoint/latest").exists());
    assert!(!out.join("runs/p00_v00/result.json").exists());
    assert!(!out.join("runs/p00_v01").exists());
    let o = run(&["sweep", "--resume", "--out", s(&out)]);
    assert_success(&o, "resuming the interrupted sweep");
    let t = text(&o);
    assert!(t.contains("v = 1.000000e-1, from its checkpoint"), "{t}");
    assert!(
        t.contains("resumed from the checkpoint after step 5"),
        "{t}"
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "both points done:\n{csv}");
    assert!(out.join("runs/p00_v00/result.json").exists());
    assert!(!out.join("runs/p00_v00/checkpoint").exists());
}

// ---------------------------------------------------------------------------------------------
// 2, 3. A checkpoint is resumed only as written, for its scene
// ---------------------------------------------------------------------------------------------

/// Interrupts a run of the stepping scene with `loading.pressure = pressure` after `step` into
/// `out`; returns the scene file.
fn interrupted_run(dir: &Path, name: &str, pressure: f64, step: usize) -> (PathBuf, PathBuf) {
    let scene = write(
        dir,
        &format!("{name}.toml"),
        &stepping_scene(&[("loading.pressure", Set::F(pressure))]),
    );
    let out = dir.join(name);
    let o = run_with_fault(
        &format!("interrupt-after-step:{step}"),
        &["run", s(&scene), "--out", s(&out)],
    );
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    (scene, out)
}

/// The newest checkpoint folder of `out`.
fn latest(out: &Path) -> PathBuf {
    let name = std::fs::read_to_string(out.join("checkpoint/latest")).unwrap();
    out.join("checkpoint").join(name.trim())
}

/// Resuming `out` (with `scene`, or its stored copy) must fail, without a result of the resumed
/// run, with a message containing every one of `expected`.
fn assert_resume_refused(out: &Path, scene: Option<&Path>, expected: &[&str], what: &str) {
    let before = std::fs::read(out.join("result.json")).ok();
    let mut args = vec!["run"];
    if let Some(scene) = scene {
        args.push(s(scene));
    }
    args.extend(["--resume", s(out)]);
    let o = run(&args);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{what}: {t}");
    assert!(!t.contains("panicked"), "{what}: {t}");
    for e in expected {
        assert!(t.contains(e), "{what}: expected `{e}` in:\n{t}");
    }
    assert_eq!(
        std::fs::read(out.join("result.json")).ok(),
        before,
        "{what}: the partial result.json changed"
    );
}

/// A rank file of another run (p0 = 0.6, step 20) copied into the checkpoint of a p0 = 0.5 run
/// (step 10) is refused with the file and both mismatches named.
#[test]
fn a_rank_file_of_another_scene_is_refused_on_resume() {
    let dir = scratch("reliability-foreign-rank-file");
    let (scene, out) = interrupted_run(&dir, "a", 0.5, 10);
    let (_, other) = interrupted_run(&dir, "b", 0.6, 20);
    std::fs::copy(
        latest(&other).join("rank-0000.bin"),
        latest(&out).join("rank-0000.bin"),
    )
    .unwrap();
    for given in [Some(scene.as_path()), None] {
        assert_resume_refused(
            &out,
            given,
            &[
                "rank-0000.bin does not belong to the checkpoint",
                "step 20 in the rank file, 10 in state.json",
                "scene hash",
            ],
            "a foreign rank file",
        );
    }
}

/// An edited stored scene.toml, a state.json replaced by garbage, a state.json with an edited
/// step count, and a checkpoint of format 1 are each refused by name; the intact checkpoint
/// resumes.
#[test]
fn an_edited_scene_or_state_and_an_old_format_are_refused_on_resume() {
    let dir = scratch("reliability-edited-checkpoint");
    let (scene, out) = interrupted_run(&dir, "a", 0.5, 10);
    let ck = latest(&out);
    let keep = |name: &str| std::fs::read(ck.join(name)).unwrap();
    let (scene_toml, state_json) = (keep("scene.toml"), keep("state.json"));
    let restore = || {
        std::fs::write(ck.join("scene.toml"), &scene_toml).unwrap();
        std::fs::write(ck.join("state.json"), &state_json).unwrap();
    };
    // The stored scene with another pressure: refused with or without SCENE.
    let edited = String::from_utf8(scene_toml.clone())
        .unwrap()
        .replace("pressure = 0.5", "pressure = 0.6");
    assert_ne!(edited.as_bytes(), &scene_toml[..]);
    std::fs::write(ck.join("scene.toml"), &edited).unwrap();
    assert_resume_refused(
        &out,
        None,
        &["scene.toml was edited after the checkpoint was written"],
        "an edited stored scene, resumed without SCENE",
    );
    assert_resume_refused(
        &out,
        Some(&scene),
        &["scene.toml was edited after the checkpoint was written"],
        "an edited stored scene, resumed with SCENE",
    );
    restore();
    // Garbage for state.json.
    std::fs::write(ck.join("state.json"), "\u{1}garbage{").unwrap();
    assert_resume_refused(
        &out,
        None,
        &["state.json: not a checkpoint state"],
        "garbage state.json",
    );
    // Another step count in state.json.
    let steps = String::from_utf8(state_json.clone())
        .unwrap()
        .replace("\"steps\": 10", "\"steps\": 9");
    assert_ne!(steps.as_bytes(), &state_json[..]);
    std::fs::write(ck.join("state.json"), steps).unwrap();
    assert_resume_refused(
        &out,
        None,
        &["state.json: checksum mismatch"],
        "an edited step count",
    );
    // A checkpoint of the earlier format (its state.json and rank-file magic say 1).
    let old = String::from_utf8(state_json.clone())
        .unwrap()
        .replace("\"format\": 2", "\"format\": 1");
    std::fs::write(ck.join("state.json"), old).unwrap();
    assert_resume_refused(
        &out,
        None,
        &["a checkpoint of format 1", "reads format 2 only"],
        "an old-format state.json",
    );
    restore();
    let rank = ck.join("rank-0000.bin");
    let mut bytes = std::fs::read(&rank).unwrap();
    let intact = bytes.clone();
    bytes[7] = 1;
    std::fs::write(&rank, &bytes).unwrap();
    assert_resume_refused(
        &out,
        None,
        &["rank-0000.bin: a rank file of checkpoint format 1"],
        "an old-format rank file",
    );
    std::fs::write(&rank, intact).unwrap();
    // Intact again: it resumes.
    let o = run(&["run", s(&scene), "--resume", s(&out)]);
    assert_success(&o, "resuming the restored checkpoint");
    assert!(
        text(&o).contains("resumed from the checkpoint after step 10"),
        "{}",
        text(&o)
    );
}

// ---------------------------------------------------------------------------------------------
// 4. Friction tables hold friction coefficients
// ---------------------------------------------------------------------------------------------

/// The stepping scene with the friction law of the table `mu.csv` beside it.
fn table_scene(dir: &Path, rows: &[&str]) -> PathBuf {
    let mut csv = String::from("pressure,velocity,mu_mean,mu_steady,mu_uncertainty\n");
    for r in rows {
        csv.push_str(r);
        csv.push('\n');
    }
    write(dir, "mu.csv", &csv);
    let text = stepping_scene(&[]);
    assert!(text.contains("[contact]\n"));
    let text = text.replace(
        "[contact]\n",
        "[contact]\nfriction = { law = \"table\", file = \"mu.csv\" }\n",
    );
    write(dir, "scene.toml", &text)
}

/// `rubberfric validate` on the table scene with `rows`: must fail naming mu.csv, the line and
/// each of `expected`.
fn assert_table_refused(name: &str, rows: &[&str], expected: &[&str]) {
    let dir = scratch(&format!("reliability-table-{name}"));
    let scene = table_scene(&dir, rows);
    let o = run(&["validate", s(&scene)]);
    let t = text(&o);
    assert!(!o.status.success(), "{name}: accepted:\n{t}");
    assert!(!t.contains("panicked"), "{name}: {t}");
    assert!(t.contains("mu.csv line "), "{name}: {t}");
    for e in expected {
        assert!(t.contains(e), "{name}: expected `{e}` in:\n{t}");
    }
}

const GOOD: [&str; 4] = [
    "0.5,0.1,0.3,0.3,0.01",
    "0.5,1,0.4,0.4,0.01",
    "1,0.1,0.35,0.35,0.01",
    "1,1,0.45,0.45,0.01",
];

#[test]
fn a_friction_table_with_mu_out_of_range_duplicate_or_off_grid_rows_is_refused() {
    let with = |k: usize, row: &'static str| {
        let mut rows = GOOD.to_vec();
        rows[k] = row;
        rows
    };
    assert_table_refused(
        "negative",
        &with(1, "0.5,1,0.4,-5,0.01"),
        &["line 3", "`mu_steady` = -5", "outside 0 ≤ μ ≤ 10"],
    );
    assert_table_refused(
        "huge",
        &with(2, "1,0.1,1e300,0.35,0.01"),
        &["line 4", "`mu_mean` = 1e300", "outside 0 ≤ μ ≤ 10"],
    );
    assert_table_refused(
        "infinite",
        &with(3, "1,1,0.45,inf,0.01"),
        &["line 5", "not a finite number"],
    );
    let mut duplicate = GOOD.to_vec();
    duplicate.insert(2, "0.5,1,0.4,0.4,0.01");
    assert_table_refused(
        "duplicate",
        &duplicate,
        &["line 4", "duplicate row", "also on line 3"],
    );
    let mut off = GOOD.to_vec();
    off.push("1.5,0.3,0.5,0.5,0.01");
    assert_table_refused("off-grid", &off, &["line 6", "off the grid"]);
    // Above 2: accepted with a warning.
    let dir = scratch("reliability-table-high");
    let scene = table_scene(&dir, &with(3, "1,1,0.45,3,0.01"));
    let o = run(&["validate", s(&scene)]);
    assert_success(&o, "validating a table with mu = 3");
    assert!(text(&o).contains("above 2"), "{}", text(&o));
}

/// `rubberfric table` refuses a sweep.csv with a duplicate row or a negative μ, naming the line.
#[test]
fn rubberfric_table_refuses_duplicate_rows_and_negative_mu_in_a_sweep() {
    let dir = scratch("reliability-table-sweep");
    let scene = write(&dir, "scene.toml", &stepping_scene(&[]));
    let out = dir.join("sweep");
    let o = run(&[
        "sweep",
        s(&scene),
        "--velocity",
        "0.1,0.2",
        "--out",
        s(&out),
    ]);
    assert_success(&o, "the sweep");
    let o = run(&["table", s(&out)]);
    assert_success(&o, "the table of the intact sweep");
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3, "{csv}");
    let refused = |contents: String, expected: &[&str]| {
        std::fs::write(out.join("sweep.csv"), contents).unwrap();
        let o = run(&["table", s(&out)]);
        let t = text(&o);
        assert!(!o.status.success(), "accepted:\n{t}");
        assert!(!t.contains("panicked"), "{t}");
        for e in expected {
            assert!(t.contains(e), "expected `{e}` in:\n{t}");
        }
    };
    refused(
        format!("{}\n{}\n{}\n{}\n", lines[0], lines[1], lines[2], lines[2]),
        &["sweep.csv line 4", "duplicate row", "also on line 3"],
    );
    let column = lines[0].split(',').position(|c| c == "mu_mean").unwrap();
    let mut cells: Vec<String> = lines[2].split(',').map(str::to_string).collect();
    cells[column] = "-5".into();
    refused(
        format!("{}\n{}\n{}\n", lines[0], lines[1], cells.join(",")),
        &["sweep.csv line 3", "`mu_mean` = -5", "outside 0 ≤ μ ≤ 10"],
    );
}

// ---------------------------------------------------------------------------------------------
// 5. The memory check honours the process's limits
// ---------------------------------------------------------------------------------------------

/// `rubberfric ARGS` under the shell's `ulimit FLAG KIB`, with a wall-clock limit.
fn run_limited(flag: &str, kib: u64, args: &[&str]) -> (Option<i32>, String) {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit {flag} {kib} && exec \"$0\" \"$@\""))
        .arg(binary())
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sh runs");
    let start = std::time::Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > std::time::Duration::from_secs(120) {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let o = child.wait_with_output().unwrap();
    (o.status.code(), text(&o))
}

/// A scene estimated at about 3.1 GB (1000 × 1000 elements of degree 2) is refused at once under
/// a 2 GB address-space or data-segment limit, naming the limit, though the machine has more.
#[test]
fn the_memory_check_compares_with_rlimit_as_and_rlimit_data() {
    let dir = scratch("reliability-memory-limits");
    let scene = write(
        &dir,
        "scene.toml",
        &stepping_scene(&[
            ("discretization.elements_per_wavelength", Set::I(1000)),
            ("discretization.elements_height", Set::I(1000)),
        ]),
    );
    for (flag, name) in [("-v", "RLIMIT_AS"), ("-d", "RLIMIT_DATA")] {
        let out = dir.join(name);
        let (code, t) = run_limited(flag, 2_000_000, &["run", s(&scene), "--out", s(&out)]);
        assert_eq!(code, Some(1), "{name}: {t}");
        assert!(
            t.contains("the scene needs about 3091 MB")
                && t.contains(&format!(
                    "2048 MB available: the {}",
                    match name {
                        "RLIMIT_AS" => "address-space limit RLIMIT_AS",
                        _ => "data-segment limit RLIMIT_DATA",
                    }
                )),
            "{name}: {t}"
        );
        assert!(!out.join("result.json").exists());
    }
}

// ---------------------------------------------------------------------------------------------
// 7. A closed standard output
// ---------------------------------------------------------------------------------------------

/// `rubberfric validate` writing into a pipe whose reader has gone (`… | head` after its
/// lines): a quiet end by SIGPIPE, no panic.
#[test]
fn a_broken_pipe_on_stdout_ends_quietly() {
    use std::os::fd::{FromRawFd, OwnedFd};
    use std::os::unix::process::ExitStatusExt;
    let dir = scratch("reliability-broken-pipe");
    let scene = write(&dir, "scene.toml", &stepping_scene(&[]));
    let mut fds = [0; 2];
    assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0);
    // The reader closes before the first line is written.
    unsafe { libc::close(fds[0]) };
    let writer = unsafe { OwnedFd::from_raw_fd(fds[1]) };
    let o = Command::new(binary())
        .args(["validate", s(&scene)])
        .stdout(Stdio::from(writer))
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(
        o.status.signal(),
        Some(libc::SIGPIPE),
        "{:?}: {err}",
        o.status
    );
}

// ---------------------------------------------------------------------------------------------
// 6. Work that validates but would run for hours
// ---------------------------------------------------------------------------------------------

/// A steady run of 10⁶ pressure steps and 1000 surface positions is refused at once with the
/// rule stated; `--allow-long` lifts the refusal (the run then starts, and SIGTERM stops it).
#[test]
fn a_run_predicted_far_beyond_the_work_bound_is_refused_unless_allow_long() {
    let dir = scratch("reliability-long-work");
    let scene = write(
        &dir,
        "scene.toml",
        &scene(
            "steady_linear_limit.toml",
            &[
                ("discretization.elements_per_wavelength", Set::I(8)),
                ("discretization.elements_height", Set::I(8)),
                ("loading.pressure_steps", Set::I(1_000_000)),
                ("loading.steady_shifts", Set::I(1000)),
            ],
        ),
    );
    let out = dir.join("out");
    let (code, t) = run_with_timeout(
        &["run", s(&scene), "--out", s(&out)],
        std::time::Duration::from_secs(60),
        "the long steady run",
    );
    assert_eq!(code, Some(1), "{t}");
    assert!(
        t.contains("1001000 load steps")
            && t.contains("runs predicted beyond 8 hours are refused")
            && t.contains("--allow-long"),
        "{t}"
    );
    assert!(!out.join("result.json").exists());
    let sweep = dir.join("sweep");
    let (code, t) = run_with_timeout(
        &["sweep", s(&scene), "--out", s(&sweep)],
        std::time::Duration::from_secs(60),
        "the long sweep",
    );
    assert_eq!(code, Some(1), "{t}");
    assert!(t.contains("--allow-long"), "{t}");
    // With --allow-long it runs: stopped by SIGTERM after a second, status "interrupted".
    let mut child = Command::new(binary())
        .args(["run", s(&scene), "--out", s(&out), "--allow-long"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_secs(2));
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    assert_eq!(read_json(&out.join("result.json"))["status"], "interrupted");
}

/// A scene that validates and is predicted at a second, but whose steps converge only through
/// cutback after cutback (displacement-only elements, p = 3, at K/G∞ = 2³², as the run fuzz
/// drew it): the run stops at its Newton budget, 20 × the work check's 5 iterations per load
/// step (5 steps) plus one step's 7 × 25 for its cutbacks = 675, with a named error, the
/// locking advice as the likely cause and a failed result.json, instead of going on for minutes
/// (before: 17 490 iterations, 392 cutbacks and 160 s for the fuzz's 17-step version, exit 0).
#[test]
fn a_run_that_converges_only_through_cutbacks_stops_at_its_newton_budget() {
    let dir = scratch("reliability-newton-budget");
    let text = std::fs::read_to_string(scene_path("good/sum_of_sinusoids_2d.toml")).unwrap();
    let scene = write(
        &dir,
        "scene.toml",
        &with_sets(
            &text,
            &[
                ("loading.sliding_periods", Set::I(1)),
                ("loading.steps_per_period", Set::I(4)),
                ("loading.pressure_steps", Set::I(1)),
                ("output.vtk_every", Set::I(0)),
                ("material.bulk_modulus", Set::F(4294967296.0)),
            ],
            "sum_of_sinusoids_2d.toml",
        ),
    );
    let predicted = {
        let parsed = rubberfric::scene::Scene::from_file(&scene).unwrap();
        rubberfric::campaign::session::predicted_seconds(&parsed)
    };
    assert!(predicted < 2.0, "predicted {predicted} s");
    let out = dir.join("out");
    let (code, t) = run_with_timeout(
        &["run", s(&scene), "--quiet", "--out", s(&out)],
        std::time::Duration::from_secs(120),
        "the run at K/G = 2^32",
    );
    assert_eq!(code, Some(1), "{t}");
    assert!(
        t.contains("rubberfric: error: the Newton budget of the run is spent at step ")
            && t.contains("more than the 675 allowed")
            && t.contains("--allow-long")
            && t.contains("discretization.locking = \"mixed\""),
        "{t}"
    );
    // The budget is checked after every solve: at most one solve (solver.max_newton = 25) over.
    let spent: usize = t
        .split("spent at step ")
        .nth(1)
        .and_then(|r| r.split(": ").nth(1))
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("the iterations spent in {t}"));
    assert!((676..=675 + 25).contains(&spent), "{spent}: {t}");
    let r = read_json(&out.join("result.json"));
    assert_eq!(r["status"], "failed");
    assert!(r["failure"]["step"].as_u64().is_some(), "{r}");
    let cause = r["failure"]["likely_cause"].as_str().unwrap();
    assert!(
        cause.contains("K/G∞ = 4.295e9") && cause.contains("locking = \"none\""),
        "{cause}"
    );
}

// ---------------------------------------------------------------------------------------------
// A results stage that cannot write
// ---------------------------------------------------------------------------------------------

/// A result file that cannot be written at the results stage (here a folder stands where
/// `timeseries.csv` goes, so its rename fails as a full disk fails a write) ends the run with exit 1
/// and the folder named, and leaves no `result.json`: written last, it stands only for a
/// complete set of outputs. (Before, `result.json` was written first and said "complete"
/// beside the missing files.)
#[test]
fn a_result_file_that_cannot_be_written_leaves_no_result_json() {
    let dir = scratch("results-unwritable");
    let scene = write(&dir, "scene.toml", &steady_scene());
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("timeseries.csv")).unwrap();
    std::fs::write(
        out.join("timeseries.csv").join("keep"),
        "a folder where a result goes",
    )
    .unwrap();
    let o = run(&["run", s(&scene), "--out", s(&out)]);
    let t = text(&o);
    assert!(!t.contains("panicked"), "{t}");
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains("writing results into") && t.contains(s(&out)),
        "the message names the folder: {t}"
    );
    assert!(
        !out.join("result.json").exists(),
        "a result.json beside a missing timeseries.csv: {}",
        std::fs::read_to_string(out.join("result.json")).unwrap_or_default()
    );
    // Once the obstacle is gone the same run writes everything.
    std::fs::remove_dir_all(out.join("timeseries.csv")).unwrap();
    let o = run(&["run", s(&scene), "--out", s(&out)]);
    assert_success(&o, "run after the folder is cleared");
    let r = read_json(&out.join("result.json"));
    assert_eq!(r["status"], "complete");
    for f in r["files"].as_array().unwrap() {
        assert!(
            out.join(f.as_str().unwrap()).exists(),
            "{f} is listed but missing"
        );
    }
}
