//! The Jacobian's direct insertion into PETSc's AIJ arrays through precomputed offsets (the
//! default) against `MatSetValues` and coordinate (COO) insertion: with
//! `-jacobian_insertion_check` every Jacobian of a run is filled both ways and compared entry by
//! entry, bit for bit, in 2D and 3D, on one and two ranks, with contact multipliers, mixed u/p
//! pressures and the blocked (nest) Jacobian of the scalable path.

mod support;

use support::{mu, run_scene_with, scene_path, with_sets, Set};

/// The checks a run printed: (differing entries, entries) per Jacobian.
fn checks(log: &str) -> Vec<(u64, u64)> {
    log.lines()
        .filter_map(|l| l.strip_prefix("Jacobian insertion check: "))
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w[0].parse().unwrap(), w[2].parse().unwrap())
        })
        .collect()
}

fn assert_identical(name: &str, log: &str, newton: u64) {
    let c = checks(log);
    assert!(
        c.len() as u64 >= newton && newton > 0,
        "{name}: {} checked Jacobians for {newton} Newton iterations:\n{log}",
        c.len()
    );
    assert!(
        c.iter().all(|&(d, n)| d == 0 && n > 0),
        "{name}: entries differ from MatSetValues: {c:?}"
    );
}

fn newton(r: &serde_json::Value) -> u64 {
    r["solver"]["newton_iterations"].as_u64().unwrap()
}

/// The default scene (2D, Lagrange multipliers) shortened to one period of 8 steps.
fn short_default_scene() -> String {
    let text = std::fs::read_to_string(scene_path("good/default_viscoelastic_2d.toml")).unwrap();
    with_sets(
        &text,
        &[
            ("loading.sliding_periods", Set::I(1)),
            ("loading.steps_per_period", Set::I(8)),
            ("loading.pressure_steps", Set::I(2)),
        ],
        "default_viscoelastic_2d.toml",
    )
}

#[test]
fn direct_insertion_gives_the_matsetvalues_jacobian_bit_for_bit_in_2d() {
    let scene = short_default_scene();
    for ranks in [1, 2] {
        let name = format!("insertion-2d-{ranks}");
        let (r, log) = run_scene_with(&name, &scene, ranks, &["-jacobian_insertion_check"]);
        assert_identical(&name, &log, newton(&r));
        // The same matrices give the same run (without the check, whose second evaluation of
        // every Jacobian may move the last bits); COO sums in another order.
        let (r, _) = run_scene_with(&format!("{name}-offsets"), &scene, ranks, &[]);
        let (s, _) = run_scene_with(
            &format!("{name}-setvalues"),
            &scene,
            ranks,
            &["-jacobian_insertion", "setvalues"],
        );
        assert_eq!(
            mu(&s).to_bits(),
            mu(&r).to_bits(),
            "{name}: mu by MatSetValues"
        );
        let (c, _) = run_scene_with(
            &format!("{name}-coo"),
            &scene,
            ranks,
            &["-jacobian_insertion", "coo"],
        );
        assert!(
            (mu(&c) - mu(&r)).abs() <= 1e-12 * mu(&r).abs(),
            "{name}: mu {} by COO against {}",
            mu(&c),
            mu(&r)
        );
    }
}

#[test]
fn direct_insertion_gives_the_matsetvalues_jacobian_bit_for_bit_in_3d() {
    let text = std::fs::read_to_string(scene_path("good/ridges_3d.toml")).unwrap();
    let base = [
        ("surface.type", Set::S("egg_box")),
        ("loading.velocity", Set::F(0.0)),
        ("loading.pressure_steps", Set::I(1)),
        ("solver.petsc_options", Set::S("")),
    ];
    let variants: [(&str, &[(&str, Set)]); 3] = [
        ("penalty", &[("contact.enforcement", Set::S("penalty"))]),
        (
            "multipliers",
            &[("contact.enforcement", Set::S("lagrange_multiplier"))],
        ),
        (
            "mixed",
            &[
                ("contact.enforcement", Set::S("penalty")),
                ("discretization.locking", Set::S("mixed")),
                ("discretization.elements_per_wavelength", Set::I(6)),
                ("discretization.elements_width", Set::I(6)),
                ("discretization.elements_height", Set::I(4)),
            ],
        ),
    ];
    for (variant, sets) in variants {
        let mut all = base.to_vec();
        all.extend_from_slice(sets);
        let scene = with_sets(&text, &all, "ridges_3d.toml");
        for ranks in [1, 2] {
            // The direct solver's AIJ Jacobian, and the scalable path's nest of field blocks.
            for (solver, options) in [
                ("direct", &["-jacobian_insertion_check"][..]),
                (
                    "nest",
                    &["-jacobian_insertion_check", "-iterative_above", "0"][..],
                ),
            ] {
                let name = format!("insertion-3d-{variant}-{solver}-{ranks}");
                let (r, log) = run_scene_with(&name, &scene, ranks, options);
                assert_identical(&name, &log, newton(&r));
            }
        }
    }
}

#[test]
fn an_unknown_insertion_is_refused_by_name() {
    let scene = short_default_scene();
    let (o, _) = support::try_run_scene(
        "insertion-unknown",
        &scene,
        1,
        &["-jacobian_insertion", "hash"],
    );
    let log = support::text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(
        log.contains("-jacobian_insertion hash: expected offsets, coo or setvalues"),
        "{log}"
    );
}
