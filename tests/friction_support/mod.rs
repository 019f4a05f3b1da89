//! Helpers of the friction verification tests: a verification scene from
//! `tests/scenes/verification` with some keys replaced, run serially or under `mpirun`, and the
//! fields of its `result.json`.

#![allow(dead_code)]

use std::path::Path;

use serde_json::Value;

#[path = "../common/mod.rs"]
mod common;
pub use common::*;

/// A scene value to put in place of `section.key`.
pub enum Set {
    F(f64),
    I(i64),
    S(&'static str),
    /// Removes the key.
    Remove,
    /// Prony branches `(modulus, relaxation_time)`.
    Branches(&'static [(f64, f64)]),
}

/// The text of `tests/scenes/verification/NAME` with each `("section.key", value)` replaced (or
/// added).
pub fn scene(name: &str, sets: &[(&str, Set)]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/scenes/verification")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut doc: toml::Table =
        toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    for (dotted, value) in sets {
        let (section, key) = dotted.split_once('.').expect("keys are section.key");
        let table = doc
            .entry(section.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .unwrap_or_else(|| panic!("{section} is not a table"));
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

/// Runs scene text on `ranks` ranks in the scratch directory `name`; returns `result.json`.
pub fn run_scene(name: &str, text: &str, ranks: usize) -> Value {
    let dir = scratch(name);
    let file = dir.join("scene.toml");
    std::fs::write(&file, text).unwrap();
    let (f, d) = (file.to_str().unwrap(), dir.to_str().unwrap());
    let args = ["run", f, "--out", d];
    let o = if ranks == 1 {
        run(&args)
    } else {
        mpirun(ranks, &args)
    };
    assert_success(&o, &format!("rubberfric run {name} on {ranks} rank(s)"));
    read_json(&dir.join("result.json"))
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
