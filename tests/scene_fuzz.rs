//! Seeded mutation fuzzing of the scene reader and resolver, in-process: 12 000 mutations of the
//! good scenes (values replaced by extremes of every type, lines deleted, duplicated or cut, keys
//! renamed, bytes flipped). No mutation may panic; every rejection names the file, and the line
//! wherever the offending key is written in the text; every accepted scene resolves into an
//! `RveSpec` or is refused with a message, and a small accepted scene builds its discretization.

mod support;

use std::panic::{catch_unwind, AssertUnwindSafe};

use rubberfric::rve::{Rve, RveSpec};
use rubberfric::scene::Scene;
use rubberfric::testing::SeededRng;
use support::*;

#[test]
fn mutated_scenes_never_panic_and_errors_name_file_and_line() {
    let sources: Vec<String> = [
        "good/default_viscoelastic_2d.toml",
        "good/elastic_flat_2d.toml",
        "good/ridges_3d.toml",
        "good/sum_of_sinusoids_2d.toml",
    ]
    .iter()
    .map(|p| std::fs::read_to_string(scene_path(p)).unwrap())
    .collect();
    let mut rng = SeededRng::new(20261215);
    let (mut accepted, mut rejected, mut built) = (0usize, 0usize, 0usize);
    let mut failures = Vec::new();
    for k in 0..12_000 {
        let base = &sources[k % sources.len()];
        // One to three mutations on top of each other.
        let mut text = base.clone();
        for _ in 0..1 + rng.next_u64() % 3 {
            text = mutate(&text, &mut rng);
        }
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            match Scene::from_str(&text, "fuzz.toml") {
                Ok(scene) => {
                    let spec = RveSpec::from_scene(&scene);
                    let small = scene.size_estimate().bytes < 20_000_000;
                    let rve = match (&spec, small) {
                        (Ok(spec), true) => Some(Rve::new(spec).map(|_| ())),
                        _ => None,
                    };
                    (Ok(()), spec.err().map(|e| e.to_string()), rve)
                }
                Err(e) => (Err(e), None, None),
            }
        }));
        match outcome {
            Err(_) => failures.push(format!("panic on mutation {k}:\n{text}")),
            Ok((Ok(()), spec_error, rve)) => {
                accepted += 1;
                if let Some(e) = spec_error {
                    failures.push(format!(
                        "accepted scene {k} does not resolve ({e}):\n{text}"
                    ));
                }
                if let Some(r) = rve {
                    built += 1;
                    if let Err(e) = r {
                        failures.push(format!("accepted scene {k} builds no RVE ({e}):\n{text}"));
                    }
                }
            }
            Ok((Err(e), _, _)) => {
                rejected += 1;
                let shown = e.to_string();
                if !shown.starts_with("fuzz.toml") {
                    failures.push(format!("error without the file name: {shown}"));
                }
                // Where the offending key is written in the text, the line must be named.
                let key = e.field.rsplit('.').next().unwrap_or("");
                let written = !key.is_empty()
                    && text.lines().any(|l| {
                        l.trim_start().starts_with(&format!("{key} "))
                            || l.trim_start().starts_with(&format!("{key}="))
                    });
                if (written || e.field.is_empty()) && e.line.is_none() {
                    failures.push(format!("error without a line: {shown}\n{text}"));
                }
            }
        }
    }
    println!("{accepted} accepted ({built} discretized), {rejected} rejected");
    assert!(
        accepted > 500 && rejected > 5000,
        "{accepted} accepted, {rejected} rejected"
    );
    assert!(
        failures.is_empty(),
        "{} failures, the first ones:\n{}",
        failures.len(),
        failures
            .iter()
            .take(5)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n---\n")
    );
}
