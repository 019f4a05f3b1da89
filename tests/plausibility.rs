//! Plausibility warnings of `validate` and `run` (a value allowed but unlikely to be meant), and
//! the `result.json` of a run that fails: status "failed", the step, the phase, the reason and
//! the likely cause.

mod support;

use support::*;

fn default_scene() -> String {
    let o = run(&["scene", "--default"]);
    assert_success(&o, "scene --default");
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn validate_warns_of_implausible_values() {
    let dir = scratch("plausibility-validate");
    let cases = [
        ("pressure = 0.5", "pressure = 3e5", "far outside p/G∞"),
        ("pressure = 0.5", "pressure = 3e5", "look like pascals"),
        (
            "bulk_modulus = 100.0",
            "bulk_modulus = 0.5",
            "material.bulk_modulus = 0.5",
        ),
        (
            "velocity = 15.915494309189533",
            "velocity = 1e5",
            "decades above",
        ),
        (
            "velocity = 15.915494309189533",
            "velocity = 1e-3",
            "decades below",
        ),
    ];
    for (i, (from, to, expected)) in cases.iter().enumerate() {
        let path = dir.join(format!("s{i}.toml"));
        std::fs::write(&path, default_scene().replace(from, to)).unwrap();
        let o = run(&["validate", path.to_str().unwrap()]);
        let log = text(&o);
        assert_success(&o, "validate");
        assert!(
            log.contains("warning:") && log.contains(expected),
            "{to}: {log}"
        );
    }
    let o = run(&["scene", "--resolve"]);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        json["warnings"],
        serde_json::json!([]),
        "the default scene warns"
    );
}

#[test]
fn a_failed_run_writes_result_json_with_the_step_reason_and_likely_cause() {
    let dir = scratch("plausibility-failed-run");
    let scene = dir.join("pa.toml");
    std::fs::write(
        &scene,
        default_scene()
            .replace("pressure = 0.5", "pressure = 3e5")
            .replace("max_cutbacks = 6", "max_cutbacks = 2"),
    )
    .unwrap();
    let out = dir.join("out");
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(log.contains("likely cause: loading.pressure"), "{log}");
    let r = read_json(&out.join("result.json"));
    assert_eq!(r["status"], "failed", "{r}");
    assert_eq!(r["failure"]["step"], 1, "{r}");
    assert_eq!(r["failure"]["phase"], "pressure", "{r}");
    assert!(
        r["failure"]["reason"]
            .as_str()
            .unwrap()
            .contains("Newton diverged"),
        "{r}"
    );
    assert!(
        r["failure"]["likely_cause"]
            .as_str()
            .unwrap()
            .contains("p/G∞"),
        "{r}"
    );
    assert!(r["mu"]["mean"].is_null());
    assert_eq!(r["scene"]["scene"]["loading"]["pressure"], 3e5);
}
