//! The scene corpora: every file in `tests/scenes/good` validates; every file in
//! `tests/scenes/bad` is rejected with a non-zero exit and the message its `# expect:` lines name;
//! every file in `tests/scenes/extreme` (sizes, counts and tolerances at their limits, small
//! enough to finish) is accepted, and `run` ends with a named error or a finite result.

mod support;

use std::path::PathBuf;

use support::*;

fn corpus(kind: &str) -> Vec<PathBuf> {
    let dir = scene_path(kind);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn good_scenes_validate() {
    let files = corpus("good");
    assert!(files.len() >= 4);
    for f in files {
        let o = run(&["validate", f.to_str().unwrap()]);
        assert_success(&o, &format!("validate {}", f.display()));
        assert!(text(&o).contains("valid"), "{}", text(&o));
    }
}

#[test]
fn the_embedded_default_scene_is_one_of_the_good_scenes() {
    let good = std::fs::read_to_string(scene_path("good/default_viscoelastic_2d.toml")).unwrap();
    assert_eq!(good, rubberfric::scene::DEFAULT_SCENE);
}

#[test]
fn bad_scenes_fail_with_their_expected_messages() {
    let files = corpus("bad");
    assert!(files.len() >= 10);
    for f in files {
        // Lossy: one bad scene is not UTF-8 on purpose.
        let body = String::from_utf8_lossy(&std::fs::read(&f).unwrap()).into_owned();
        let expected: Vec<&str> = body
            .lines()
            .filter_map(|l| l.strip_prefix("# expect: "))
            .collect();
        assert!(
            !expected.is_empty(),
            "{} has no `# expect:` line",
            f.display()
        );
        let o = run(&["validate", f.to_str().unwrap()]);
        let t = text(&o);
        assert!(!o.status.success(), "{} was accepted:\n{t}", f.display());
        assert!(!t.contains("panicked"), "{}: {t}", f.display());
        let name = f.file_name().unwrap().to_str().unwrap();
        assert!(
            t.contains(name),
            "the message does not name the file {name}: {t}"
        );
        for e in expected {
            assert!(t.contains(e), "{}: expected `{e}` in\n{t}", f.display());
        }
    }
}

#[test]
fn missing_scene_file_is_named() {
    let o = run(&["validate", "/nonexistent/scene.toml"]);
    assert!(!o.status.success());
    let t = text(&o);
    assert!(
        t.contains("/nonexistent/scene.toml: cannot read the scene file"),
        "{t}"
    );
}

#[test]
fn run_rejects_a_bad_scene_before_touching_outputs() {
    let dir = scratch("bad-run");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("result.json"), "{\"earlier\": true}").unwrap();
    let bad = scene_path("bad/negative_modulus.toml");
    let o = run(&["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    assert_eq!(
        std::fs::read_to_string(out.join("result.json")).unwrap(),
        "{\"earlier\": true}"
    );
}

#[test]
fn run_refuses_a_scene_larger_than_the_memory_before_allocating() {
    // 20000 × 20000 elements of degree 2: about 8e8 DOFs and 4e10 non-zeros, far beyond any
    // machine this runs on; `validate` accepts it and prints the estimate, `run` refuses it
    // before the first step.
    let huge = with_sets(
        &std::fs::read_to_string(scene_path("good/elastic_flat_2d.toml")).unwrap(),
        &[
            ("discretization.elements_per_wavelength", Set::I(20000)),
            ("discretization.elements_height", Set::I(20000)),
        ],
        "elastic_flat_2d.toml",
    );
    let dir = scratch("too-large");
    let path = dir.join("huge.toml");
    std::fs::write(&path, huge).unwrap();
    let o = run(&["validate", path.to_str().unwrap()]);
    assert_success(&o, "validate a huge scene");
    assert!(text(&o).contains("size: about 800"), "{}", text(&o));
    let out = dir.join("out");
    let o = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert!(!o.status.success(), "a huge scene ran:\n{t}");
    assert!(
        t.contains("--allow-large") && t.contains("MB available"),
        "{t}"
    );
    assert!(
        !t.contains("pressure phase"),
        "the run started before refusing:\n{t}"
    );
    assert!(!out.join("result.json").exists());
}

/// Steady sliding on 192 × 80 elements of degree 2 in 2D (3.1·10⁴ DOFs): the line tangent's
/// assembled system is about 0.76 GB, its MUMPS factors about 1.6 GB more. Under a 2 GB
/// address-space limit `run` refuses it before the first solve, naming the factors; `validate`
/// prints the parts of the estimate.
#[test]
fn the_memory_check_counts_the_direct_solvers_factors() {
    let dir = scratch("memory-with-factors");
    let scene = with_sets(
        &std::fs::read_to_string(scene_path("good/default_viscoelastic_2d.toml")).unwrap(),
        &[
            ("discretization.elements_per_wavelength", Set::I(192)),
            ("discretization.elements_height", Set::I(80)),
            ("loading.method", Set::S("steady")),
        ],
        "default_viscoelastic_2d.toml",
    );
    let path = dir.join("steady.toml");
    std::fs::write(&path, scene).unwrap();
    let o = run(&["validate", path.to_str().unwrap()]);
    assert_success(&o, "validate");
    let t = text(&o);
    assert!(
        t.contains("for the assembled system and history")
            && t.contains("for the direct solver's factors (MUMPS LU)"),
        "{t}"
    );
    let out = dir.join("out");
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 2000000; exec {} run {} --out {}",
            binary().display(),
            path.display(),
            out.display()
        ))
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains("MB for the direct solver's factors (MUMPS LU)")
            && t.contains("address-space limit RLIMIT_AS"),
        "{t}"
    );
    assert!(!out.join("result.json").exists());
}

#[test]
fn run_checks_the_output_directory_before_the_first_step() {
    let dir = scratch("out-is-a-file");
    let file = dir.join("occupied");
    std::fs::write(&file, "not a directory").unwrap();
    let scene = scene_path("good/default_viscoelastic_2d.toml");
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        file.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains("--out") && t.contains("occupied"), "{t}");
    assert!(
        !t.contains("pressure phase"),
        "the run started before failing:\n{t}"
    );
}

#[test]
fn a_megabyte_value_is_echoed_in_80_characters() {
    let dir = scratch("megabyte-value");
    let good = std::fs::read_to_string(scene_path("good/elastic_flat_2d.toml")).unwrap();
    for (key, value) in [
        ("dim = 2", format!("dim = \"{}\"", "y".repeat(1 << 20))),
        (
            "type = \"flat\"",
            format!("type = \"{}\"", "z".repeat(1 << 20)),
        ),
    ] {
        let path = dir.join("long.toml");
        std::fs::write(&path, good.replace(key, &value)).unwrap();
        let o = run(&["validate", path.to_str().unwrap()]);
        let t = text(&o);
        assert!(!o.status.success());
        assert!(t.len() < 600, "{} bytes of message", t.len());
        assert!(
            t.contains(&format!("{}…", &value[value.len() - 81..value.len() - 1])),
            "{t}"
        );
        assert!(t.contains("long.toml:"), "{t}");
    }
}

#[test]
fn accepted_extreme_scenes_end_with_a_named_error_or_a_finite_result() {
    let files = corpus("extreme");
    assert!(files.len() >= 10);
    let (mut finished, mut stopped) = (0, 0);
    for f in files {
        let name = f.file_stem().unwrap().to_str().unwrap().to_string();
        let o = run(&["validate", f.to_str().unwrap()]);
        assert_success(&o, &format!("validate {name}"));
        let dir = scratch(&format!("extreme-{name}"));
        let (code, log) = run_with_timeout(
            &["run", f.to_str().unwrap(), "--out", dir.to_str().unwrap()],
            std::time::Duration::from_secs(120),
            &name,
        );
        assert!(!log.contains("panicked"), "{name}: panic:\n{log}");
        if code == Some(0) {
            finished += 1;
            let r = read_json(&dir.join("result.json"));
            assert!(
                r["status"] == "complete" || r["status"] == "not_steady",
                "{name}: {}",
                r["status"]
            );
            for key in [
                "mu.mean",
                "mu.min",
                "mu.max",
                "forces.normal",
                "forces.tangential_mean",
            ] {
                assert!(num(&r, key).is_finite(), "{name}: {key} in {r}");
            }
            let series = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
            assert!(
                !series.to_lowercase().contains("nan") && !series.contains("inf"),
                "{name}: non-finite rows in timeseries.csv"
            );
        } else {
            stopped += 1;
            assert_eq!(code, Some(1), "{name}: exit {code:?}\n{log}");
            let error = log
                .lines()
                .find(|l| l.starts_with("rubberfric: error: "))
                .unwrap_or_else(|| panic!("{name}: no error line in\n{log}"));
            // Named: the step and time where it stopped, or the setting to change.
            assert!(
                error.contains("step ") && error.contains("t = "),
                "{name}: {error}"
            );
            // The failure is recorded: result.json says "failed", with the reason and no μ.
            let r = read_json(&dir.join("result.json"));
            assert_eq!(r["status"], "failed", "{name}: {r}");
            assert!(r["mu"]["mean"].is_null(), "{name}: {r}");
            assert!(
                r["failure"]["reason"]
                    .as_str()
                    .is_some_and(|reason| error.contains(reason.lines().next().unwrap())),
                "{name}: {r}"
            );
        }
    }
    println!("{finished} finished with finite results, {stopped} stopped with a named error");
    assert!(
        finished >= 5 && stopped >= 3,
        "{finished} finished, {stopped} stopped"
    );
}
