//! Support shared by the integration tests: running a scene in this process (the dense Newton
//! solver, no PETSc), or the `rubberfric` binary as a subprocess (PETSc can be initialised only
//! once per process) serially, under `mpirun` or under a timeout; scratch directories; scenes
//! from `tests/scenes` with some keys replaced; the fields of `result.json` and the Jacobian
//! comparisons printed by `-snes_test_jacobian`.
//!
//! Each test file includes it with `mod support;`, so every item is used by some files only.

#![allow(dead_code)]

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

// ---------------------------------------------------------------------------------------------
// Running the binary
// ---------------------------------------------------------------------------------------------

/// The `rubberfric` binary built for these tests, or the one `RUBBERFRIC_TEST_BINARY` names
/// (to run the tests against another build, e.g. an earlier version).
pub fn binary() -> PathBuf {
    match std::env::var_os("RUBBERFRIC_TEST_BINARY") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from(env!("CARGO_BIN_EXE_rubberfric")),
    }
}

/// `rubberfric ARGS`.
pub fn run(args: &[&str]) -> Output {
    Command::new(binary())
        .args(args)
        .output()
        .expect("the rubberfric binary runs")
}

/// `mpirun -n RANKS rubberfric ARGS` (allowed as root, oversubscription allowed).
pub fn mpirun(ranks: usize, args: &[&str]) -> Output {
    Command::new("mpirun")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1")
        .args(["-n", &ranks.to_string(), "--oversubscribe"])
        .arg(binary())
        .args(args)
        .output()
        .expect("mpirun runs (install openmpi-bin)")
}

/// [`run`] for one rank, [`mpirun`] for more.
pub fn run_on(ranks: usize, args: &[&str]) -> Output {
    if ranks == 1 {
        run(args)
    } else {
        mpirun(ranks, args)
    }
}

/// `rubberfric ARGS` with a wall-clock limit: the exit code (`None` for a signal) and the
/// combined output. Panics naming `what` when the limit passes (a hang is a failure).
pub fn run_with_timeout(args: &[&str], timeout: Duration, what: &str) -> (Option<i32>, String) {
    let mut child = Command::new(binary())
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rubberfric binary starts");
    // Drain both pipes on threads so that a verbose run cannot block on a full pipe.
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
    let status = loop {
        if let Some(status) = child.try_wait().expect("waiting for rubberfric") {
            break status;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: no result after {timeout:?} (hang)");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let log = format!("{}{}", t_out.join().unwrap(), t_err.join().unwrap());
    (status.code(), log)
}

/// Standard output followed by standard error.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

pub fn assert_success(o: &Output, what: &str) {
    assert!(o.status.success(), "{what} failed:\n{}", text(o));
}

/// A fresh scratch directory under the target directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

// ---------------------------------------------------------------------------------------------
// Scenes
// ---------------------------------------------------------------------------------------------

/// `tests/scenes/RELATIVE`.
pub fn scene_path(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/scenes")
        .join(relative)
}

/// A scene value to put in place of `section.key`.
#[derive(Clone, Copy, Debug)]
pub enum Set {
    F(f64),
    I(i64),
    S(&'static str),
    /// Removes the key.
    Remove,
    /// Prony branches `(modulus, relaxation_time)`.
    Branches(&'static [(f64, f64)]),
}

/// The scene `text` with each `("section.key", value)` replaced (or added, with its section if
/// need be); `origin` names the text in panic messages.
pub fn with_sets(text: &str, sets: &[(&str, Set)], origin: &str) -> String {
    let mut doc: toml::Table = toml::from_str(text).unwrap_or_else(|e| panic!("{origin}: {e}"));
    for (dotted, value) in sets {
        let (section, key) = dotted.split_once('.').expect("keys are section.key");
        let table = doc
            .entry(section.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .unwrap_or_else(|| panic!("{origin}: {section} is not a table"));
        let v = match value {
            Set::Remove => {
                table.remove(key);
                continue;
            }
            Set::F(x) => toml::Value::Float(*x),
            Set::I(i) => toml::Value::Integer(*i),
            Set::S(s) => toml::Value::String(s.to_string()),
            Set::Branches(b) => toml::Value::Array(
                b.iter()
                    .map(|&(g, tau)| {
                        let mut t = toml::Table::new();
                        t.insert("modulus".into(), toml::Value::Float(g));
                        t.insert("relaxation_time".into(), toml::Value::Float(tau));
                        toml::Value::Table(t)
                    })
                    .collect(),
            ),
        };
        table.insert(key.to_string(), v);
    }
    toml::to_string(&doc).expect("a scene serializes")
}

/// The text of `tests/scenes/verification/NAME` with each `("section.key", value)` replaced (or
/// added).
pub fn scene(name: &str, sets: &[(&str, Set)]) -> String {
    let path = scene_path("verification").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    with_sets(&text, sets, &path.display().to_string())
}

/// Writes scene `text` to `scene.toml` in the scratch directory `name` and runs
/// `rubberfric run scene.toml --out DIR EXTRA…` on `ranks` ranks, the outputs going to the same
/// directory. Returns the process output and the directory; asserts nothing.
pub fn try_run_scene(name: &str, text: &str, ranks: usize, extra: &[&str]) -> (Output, PathBuf) {
    let dir = scratch(name);
    let file = dir.join("scene.toml");
    std::fs::write(&file, text).unwrap();
    let mut args = vec![
        "run",
        file.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    (run_on(ranks, &args), dir)
}

/// [`try_run_scene`], asserting success; returns `result.json` and the log (stdout + stderr).
pub fn run_scene_with(
    name: &str,
    scene_text: &str,
    ranks: usize,
    extra: &[&str],
) -> (Value, String) {
    let (o, dir) = try_run_scene(name, scene_text, ranks, extra);
    assert_success(&o, &format!("rubberfric run {name} on {ranks} rank(s)"));
    (read_json(&dir.join("result.json")), text(&o))
}

/// Runs scene text in this process with the dense Newton solver
/// ([`rubberfric::friction::simulate_in_process`]); returns the `result.json` document it would
/// write. For small RVEs (up to about a thousand DOFs).
pub fn run_in_process(name: &str, scene_text: &str) -> Value {
    let scene = rubberfric::scene::Scene::from_str(scene_text, name)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let spec =
        rubberfric::rve::RveSpec::from_scene(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
    let summary = rubberfric::friction::simulate_in_process(&spec, &mut |_| {})
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    rubberfric::report::results::result_json(&spec, &summary)
}

/// Runs scene text on `ranks` ranks in the scratch directory `name`; returns `result.json`.
pub fn run_scene(name: &str, scene_text: &str, ranks: usize) -> Value {
    run_scene_with(name, scene_text, ranks, &[]).0
}

// ---------------------------------------------------------------------------------------------
// Results
// ---------------------------------------------------------------------------------------------

pub fn read_json(path: &Path) -> Value {
    serde_json::from_str(
        &std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The number at the dotted `path` (`"contact.active_nodes"`), `None` where it is missing or not a
/// number (NaN and infinities are written as `null`).
pub fn try_num(v: &Value, path: &str) -> Option<f64> {
    path.split('.').fold(v, |x, key| &x[key]).as_f64()
}

/// The number at the dotted `path`; panics where there is none.
pub fn num(v: &Value, path: &str) -> f64 {
    try_num(v, path).unwrap_or_else(|| panic!("{path} is not a number in {v}"))
}

/// The homogenized coefficient of the last whole period.
pub fn mu(r: &Value) -> f64 {
    r["mu"]["mean"].as_f64().expect("mu.mean is a number")
}

/// `analytic.mu_linear` (panics where the scene is outside full contact).
pub fn mu_linear(r: &Value) -> f64 {
    r["analytic"]["mu_linear"]
        .as_f64()
        .expect("analytic.mu_linear is a number: the scene is in full contact")
}

pub fn wall_s(r: &Value) -> f64 {
    r["timing"]["wall_s"].as_f64().unwrap()
}

/// Every `||J − Jfd||_F/||J||_F` ratio printed by `-snes_test_jacobian` in `log`.
pub fn snes_test_jacobian_ratios(log: &str) -> Vec<f64> {
    log.lines()
        .filter_map(|l| l.split("||J - Jfd||_F/||J||_F = ").nth(1))
        .map(|s| s.split(',').next().unwrap().trim().parse::<f64>().unwrap())
        .collect()
}

/// The arrays of a VTK XML file with raw appended data (as `rubberfric` writes them): the ASCII
/// ones (`TimeValue`) and every appended `Float64` array, by name (`Points` for the points), in
/// the order of the XML.
pub fn vtk_arrays(bytes: &[u8]) -> Vec<(String, Vec<f64>)> {
    let marker = b"<AppendedData encoding=\"raw\">";
    let start = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .expect("a VTK file with appended raw data");
    let base = start + bytes[start..].iter().position(|&b| b == b'_').unwrap() + 1;
    let head = std::str::from_utf8(&bytes[..start]).expect("the XML head is UTF-8");
    let attr = |element: &str, key: &str| -> Option<String> {
        let at = element.find(&format!(" {key}=\""))? + key.len() + 3;
        Some(element[at..].split('"').next()?.to_string())
    };
    let mut arrays = Vec::new();
    for piece in head.split("<DataArray").skip(1) {
        let element = &piece[..piece.find('>').unwrap()];
        let name = attr(element, "Name").unwrap_or_else(|| "Points".into());
        match attr(element, "format").as_deref() {
            Some("ascii") => {
                let body = &piece[piece.find('>').unwrap() + 1..piece.find('<').unwrap()];
                arrays.push((
                    name,
                    body.split_whitespace()
                        .map(|t| t.parse().unwrap())
                        .collect(),
                ));
            }
            Some("appended") => {
                let offset: usize = attr(element, "offset").unwrap().parse().unwrap();
                let at = base + offset;
                let len = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
                let values = bytes[at + 8..at + 8 + len]
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                    .collect();
                arrays.push((name, values));
            }
            other => panic!("a DataArray of format {other:?}"),
        }
    }
    arrays
}

// ---------------------------------------------------------------------------------------------
// Fuzzing scenes
// ---------------------------------------------------------------------------------------------

/// Values a scene fuzzer puts in place of a key's value (extremes of every type).
pub const EXTREMES: &[&str] = &[
    "0",
    "-1",
    "1",
    "2",
    "4294967295",
    "4294967296",
    "-4294967296",
    "9223372036854775807",
    "1e308",
    "-1e308",
    "5e-324",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "0.5",
    "\"\"",
    "\"egg_box\"",
    "\"ridges\"",
    "\"sum\"",
    "\"flat\"",
    "\"neo_hookean\"",
    "\"penalty\"",
    "\"none\"",
    "true",
    "[]",
    "[{ modulus = 1e308, relaxation_time = 5e-324 }]",
    "{}",
    "1979-05-27",
];

/// One seeded mutation of scene text: a value replaced by an extreme (most mutations), a line
/// deleted, duplicated or its key renamed, or the text cut or a byte inserted.
pub fn mutate(text: &str, rng: &mut rubberfric::testing::SeededRng) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() {
        return "version = 1\n[".to_string();
    }
    let pick =
        |rng: &mut rubberfric::testing::SeededRng, n: usize| (rng.next_u64() % n as u64) as usize;
    let i = pick(rng, lines.len());
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    match rng.next_u64() % 8 {
        // Replace a value by an extreme (most mutations).
        0..=3 => {
            if let Some((key, _)) = out[i].split_once('=') {
                let v = EXTREMES[pick(rng, EXTREMES.len())];
                out[i] = format!("{}= {v}", key);
            }
        }
        4 => {
            out.remove(i);
        }
        5 => {
            let l = out[i].clone();
            out.insert(i, l);
        }
        6 => {
            if let Some((key, value)) = out[i].split_once('=') {
                out[i] = format!("{}x ={value}", key.trim_end());
            }
        }
        _ => {
            // Cut the text at a random byte (on a character boundary) or flip a byte to '#'/'['.
            let joined = out.join("\n");
            let mut cut = pick(rng, joined.len().max(1));
            while !joined.is_char_boundary(cut) {
                cut -= 1;
            }
            return if rng.next_u64() % 2 == 0 {
                joined[..cut].to_string()
            } else {
                let mut s = joined[..cut].to_string();
                s.push(if rng.next_u64() % 2 == 0 { '[' } else { '"' });
                s.push_str(&joined[cut..]);
                s
            };
        }
    }
    out.join("\n")
}
