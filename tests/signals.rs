//! Two SIGINTs 50 ms apart: the first asks the run to stop after its step, the second ends the
//! process at once. What is left must be consistent: no result.json claiming anything, no
//! half-written file under its final name, a checkpoint folder whose `latest` (if any) resumes,
//! and a lock that the next run takes over.

mod support;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use support::*;

#[test]
fn two_sigints_50_ms_apart_leave_a_consistent_folder() {
    let dir = scratch("signals-two-sigints");
    let out = dir.join("out");
    let mut child = Command::new(binary())
        .args([
            "run",
            "--checkpoint-every",
            "4",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // After the first checkpoint, in the middle of the run.
    let start = Instant::now();
    while !out.join("checkpoint/latest").exists() {
        assert!(start.elapsed() < Duration::from_secs(120), "no checkpoint");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGINT);
    }
    std::thread::sleep(Duration::from_millis(50));
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGINT);
    }
    let status = child.wait().unwrap();
    assert!(!status.success(), "{status:?}");
    // Either the first signal's stop finished (result.json "interrupted") or the second one
    // cut it short (no result.json): never a result of another status.
    if let Ok(t) = std::fs::read_to_string(out.join("result.json")) {
        let r: serde_json::Value = serde_json::from_str(&t).expect("result.json is whole");
        assert_eq!(r["status"], "interrupted", "{r}");
    }
    // The checkpoint named by `latest` is whole: the run resumes from it to the end.
    let o = run(&["run", "--resume", out.to_str().unwrap()]);
    let log = text(&o);
    assert_success(&o, "resume after two SIGINTs");
    assert!(
        log.contains("resumed from the checkpoint after step"),
        "{log}"
    );
    let r = read_json(&out.join("result.json"));
    assert_eq!(r["status"], "complete", "{r}");
    assert!(
        (num(&r, "mu.mean") - 0.06371185925082348).abs() < 1e-9,
        "{r}"
    );
}
