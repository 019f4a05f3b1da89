//! How a scene reaches the binary: `-` reads it from standard input (every command that reads
//! a scene), `--set section.key=value` edits it (run, sweep, multiscale), and the messages and
//! help texts a first user meets (the default-scene argument of `scene`, `validate`'s files,
//! the PETSc pass-through of `run`).

mod support;

use std::io::Write;
use std::process::{Command, Output, Stdio};

use support::*;

/// `rubberfric ARGS` with `input` on standard input.
fn run_with_stdin(args: &[&str], input: &str) -> Output {
    let mut child = Command::new(binary())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rubberfric binary starts");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

fn default_scene() -> String {
    let o = run(&["scene", "--default"]);
    assert_success(&o, "scene --default");
    String::from_utf8(o.stdout).unwrap()
}

/// A small quick scene: the default on a coarse mesh, one period.
fn quick_scene() -> String {
    default_scene()
        .replace(
            "elements_per_wavelength = 24",
            "elements_per_wavelength = 8",
        )
        .replace("elements_height = 10", "elements_height = 4")
        .replace("sliding_periods = 4", "sliding_periods = 1")
        .replace("steps_per_period = 48", "steps_per_period = 12")
}

#[test]
fn a_dash_reads_the_scene_from_standard_input() {
    let text = default_scene();
    let o = run_with_stdin(&["validate", "-"], &text);
    assert_success(&o, "validate -");
    assert!(text_of(&o).contains("<stdin>: valid"), "{}", text_of(&o));

    let o = run_with_stdin(
        &["scene", "--resolve", "-"],
        &text.replace("pressure = 0.5", "pressure = 0.25"),
    );
    assert_success(&o, "scene --resolve -");
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["scene"]["loading"]["pressure"], 0.25);

    // Without SCENE, --resolve resolves the embedded default scene.
    let o = run(&["scene", "--resolve"]);
    assert_success(&o, "scene --resolve");
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["scene"]["loading"]["pressure"], 0.5);

    // An error in a scene from standard input names <stdin> and the line.
    let o = run_with_stdin(
        &["validate", "-"],
        &text.replace("pressure = 0.5", "pressure = -1"),
    );
    assert!(!o.status.success());
    assert!(text_of(&o).contains("<stdin>:"), "{}", text_of(&o));

    let dir = scratch("stdin-run");
    let out = dir.join("out");
    let input = quick_scene().replace("pressure = 0.5", "pressure = 0.3");
    let o = run_with_stdin(&["run", "-", "--out", out.to_str().unwrap()], &input);
    assert_success(&o, "run -");
    let r = read_json(&out.join("result.json"));
    assert_eq!(r["scene"]["scene"]["loading"]["pressure"], 0.3);
    // The provenance says where the scene came from and keeps its text, which no file holds.
    let p = &r["provenance"];
    assert_eq!(p["scene_file"], "<stdin>", "{p}");
    assert_eq!(r["scene"]["file"], "<stdin>");
    assert_eq!(p["scene_text"].as_str(), Some(input.as_str()), "{p}");
    let hash = p["scene_text_hash"].as_str().unwrap_or_default();
    assert!(
        hash.starts_with("fnv1a64:") && hash.len() == "fnv1a64:".len() + 16,
        "{p}"
    );
    // A scene from a file has neither (its file is named).
    let file_out = dir.join("from-file");
    let path = dir.join("scene.toml");
    std::fs::write(&path, &input).unwrap();
    assert_success(
        &run(&[
            "run",
            path.to_str().unwrap(),
            "--out",
            file_out.to_str().unwrap(),
        ]),
        "run FILE",
    );
    let q = read_json(&file_out.join("result.json"));
    assert_eq!(q["provenance"]["scene_file"], path.to_str().unwrap());
    assert!(
        q["provenance"].get("scene_text").is_none(),
        "{}",
        q["provenance"]
    );
}

#[test]
fn set_edits_keys_of_the_scene_typed_by_its_schema() {
    let dir = scratch("set-run");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, quick_scene()).unwrap();
    let out = dir.join("out");
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--set",
        "loading.pressure=0.3",
        "--set",
        "material.branches[0].relaxation_time=0.02",
        "--set",
        "title=edited on the command line",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_success(&o, "run --set");
    let r = read_json(&out.join("result.json"));
    let s = &r["scene"]["scene"];
    assert_eq!(s["loading"]["pressure"], 0.3);
    assert_eq!(s["material"]["branches"][0]["relaxation_time"], 0.02);
    assert_eq!(r["title"], "edited on the command line");

    // Errors name the --set argument and the key.
    for (arg, expected) in [
        ("loading.velocty=3", "did you mean `velocity`?"),
        ("loading.velocity=fast", "loading.velocity expects a number"),
        ("loading.pressure_steps=2.5", "expects a whole number"),
        (
            "material.branches[3].modulus=1",
            "there is no material.branches[3]",
        ),
        ("loading.pressure=-1", "loading.pressure"),
        ("loading", "expected SECTION.KEY=VALUE"),
    ] {
        let o = run(&[
            "run",
            scene.to_str().unwrap(),
            "--set",
            arg,
            "--out",
            out.to_str().unwrap(),
        ]);
        let log = text_of(&o);
        assert!(!o.status.success(), "{arg}: {log}");
        assert!(log.contains(&format!("--set {arg}")), "{arg}: {log}");
        assert!(log.contains(expected), "{arg}: {log}");
        assert!(!log.contains("panicked"), "{arg}: {log}");
    }

    // An error elsewhere in the file keeps its line in the file, although --set added a line
    // above it.
    let bad = dir.join("bad.toml");
    let text = quick_scene().replace(
        "[solver]\npetsc_options",
        "[solver]\nrtol = 1e7\npetsc_options",
    );
    std::fs::write(&bad, &text).unwrap();
    let line = text.lines().position(|l| l.starts_with("rtol")).unwrap() + 1;
    let o = run(&[
        "run",
        bad.to_str().unwrap(),
        "--set",
        "loading.hold_time=0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let log = text_of(&o);
    assert!(!o.status.success(), "{log}");
    assert!(
        log.contains(&format!("bad.toml:{line}: solver.rtol")),
        "line {line}: {log}"
    );
}

#[test]
fn sweep_and_multiscale_take_set_too() {
    let dir = scratch("set-sweep");
    let out = dir.join("sweep");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, quick_scene()).unwrap();
    let o = run(&[
        "sweep",
        scene.to_str().unwrap(),
        "--set",
        "loading.velocity=3",
        "--pressure",
        "0.3,0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_success(&o, "sweep --set");
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<&str> = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    assert_eq!(rows.len(), 2, "{csv}");
    for row in rows {
        let v: f64 = row.split(',').nth(1).unwrap().trim().parse().unwrap();
        assert_eq!(v, 3.0, "{csv}");
    }

    let ms = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/multiscale");
    let file = std::fs::read_dir(&ms)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "toml"))
        .expect("a multiscale scene in tests/scenes/multiscale");
    let o = run(&[
        "multiscale",
        file.to_str().unwrap(),
        "--set",
        "multiscale.presure=0.2",
        "--out",
        dir.join("ms").to_str().unwrap(),
    ]);
    let log = text_of(&o);
    assert!(!o.status.success(), "{log}");
    assert!(log.contains("presure"), "{log}");
}

#[test]
fn help_and_messages_of_a_first_hour() {
    let o = run(&["scene"]);
    let log = text_of(&o);
    assert!(!o.status.success());
    assert!(log.contains("--default|--resolve"), "{log}");

    let o = run(&["validate", "--help"]);
    let log = text_of(&o);
    assert!(
        log.contains("standard input") && log.contains("multiscale"),
        "{log}"
    );

    for command in ["run", "sweep", "multiscale"] {
        let o = run(&[command, "--help"]);
        let log = text_of(&o);
        assert!(
            log.contains("PETSc options go after `--`"),
            "{command}: {log}"
        );
        assert!(
            log.contains("--set <SECTION.KEY=VALUE>"),
            "{command}: {log}"
        );
    }
}

fn text_of(o: &Output) -> String {
    text(o)
}
