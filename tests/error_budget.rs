//! The error budget of a run (`result.json` `error_budget`, docs/theory.md §8.1 and §10.4) on
//! real runs: the time-integration term from the run's stress spectrum reduces to the linear
//! full-contact prediction in full contact and exceeds it in partial contact, where its load
//! exponent brings it to within 10 % of the measured time-step error; the contact term
//! is zero with Lagrange multipliers, and with the augmented Lagrangian and the penalty
//! `--error-estimate` measures it within a factor 2 of μ against Lagrange multipliers.

mod support;

use support::{num, run_scene, run_scene_with, scene, Set};

/// The small-amplitude full-contact scene (8 × 8 elements) with Lagrange multipliers at
/// vτ/λ = 1, 16 steps per period.
fn full_contact() -> String {
    scene(
        "friction_small_amplitude.toml",
        &[
            ("contact.enforcement", Set::S("lagrange_multiplier")),
            ("loading.velocity", Set::F(100.0)),
            ("loading.steps_per_period", Set::I(16)),
            ("loading.sliding_periods", Set::I(4)),
        ],
    )
}

/// The default scene's rubber, surface and load (partial contact), coarser and in plane strain
/// over H = λ, with `extra` keys set.
fn partial_contact(extra: &[(&str, Set)]) -> String {
    let mut sets = vec![
        ("surface.amplitude", Set::F(0.05)),
        ("geometry.height", Set::F(1.0)),
        ("discretization.elements_height", Set::I(6)),
        ("material.bulk_modulus", Set::F(100.0)),
        ("loading.pressure", Set::F(0.5)),
        ("loading.velocity", Set::F(15.915494309189533)),
    ];
    sets.extend_from_slice(extra);
    scene("friction_small_amplitude.toml", &sets)
}

#[test]
fn in_full_contact_the_spectrum_prediction_is_the_linear_one() {
    let r = run_scene("budget-full-contact", &full_contact(), 1);
    let b = num(&r, "error_budget.time_integration.relative");
    let linear = num(&r, "error_budget.time_integration.linear_full_contact");
    let fundamental = r["error_budget"]["time_integration"]["dissipation_shares"][0]
        .as_f64()
        .expect("the dissipation shares");
    // docs/time-step-bias.md: −1.30 % predicted and measured at N = 16.
    assert!((linear + 0.0130).abs() < 0.0005, "linear {linear}");
    assert!((b - linear).abs() < 0.01 * linear.abs(), "{b} vs {linear}");
    assert!(
        fundamental > 0.999,
        "share of the fundamental {fundamental}"
    );
    assert_eq!(num(&r, "error_budget.contact.relative"), 0.0);
    assert!(num(&r, "error_budget.contact.max_penetration_over_amplitude") < 1e-8);
}

#[test]
fn in_partial_contact_the_harmonics_raise_the_predicted_bias() {
    // 12 × 6 elements, 24 steps per period.
    let text = partial_contact(&[
        ("contact.enforcement", Set::S("lagrange_multiplier")),
        ("discretization.elements_per_wavelength", Set::I(12)),
        ("loading.steps_per_period", Set::I(24)),
        ("loading.sliding_periods", Set::I(3)),
    ]);
    let r = run_scene("budget-partial-contact", &text, 1);
    let b = num(&r, "error_budget.time_integration.relative");
    let linear = num(&r, "error_budget.time_integration.linear_full_contact");
    let fundamental = r["error_budget"]["time_integration"]["dissipation_shares"][0]
        .as_f64()
        .expect("the dissipation shares");
    assert!(num(&r, "contact.fraction") < 0.5, "partial contact");
    assert!(b < 0.0 && b.abs() > 1.8 * linear.abs(), "{b} vs {linear}");
    assert!(fundamental < 0.8, "share of the fundamental {fundamental}");
}

#[test]
fn in_partial_contact_the_load_exponent_brings_the_prediction_to_the_measured_bias() {
    // 12 × 6 elements, Lagrange multipliers, 10 periods with the steady stop at 1e-5. N' = 25
    // meets the 12 elements at 25 phases (the ripple does not alias); μ∞ by Richardson from 50
    // and 100 steps (docs/error-budget.md measures the same way).
    let run = |n: i64| {
        let text = partial_contact(&[
            ("contact.enforcement", Set::S("lagrange_multiplier")),
            ("discretization.elements_per_wavelength", Set::I(12)),
            ("loading.steps_per_period", Set::I(n)),
            ("loading.sliding_periods", Set::I(10)),
            ("loading.steady_tolerance", Set::F(1e-5)),
        ]);
        run_scene(&format!("budget-load-exponent-{n}"), &text, 1)
    };
    let mu = |r: &serde_json::Value| {
        r["mu"]["steady_estimate"]
            .as_f64()
            .unwrap_or_else(|| num(r, "mu.mean"))
    };
    let (r25, r50, r100) = (run(25), run(50), run(100));
    let limit = mu(&r100) + (mu(&r100) - mu(&r50)) / 3.0;
    let measured = mu(&r25) / limit - 1.0;
    let b = num(&r25, "error_budget.time_integration.relative");
    let fixed = num(&r25, "error_budget.time_integration.fixed_strain");
    let alpha = num(&r25, "error_budget.time_integration.load_exponent");
    let fraction = num(&r25, "contact.fraction");
    eprintln!(
        "fraction {fraction:.4}, α {alpha:.3}: measured {measured:e}, budget {b:e}, fixed strain {fixed:e}"
    );
    assert!(
        fraction < 0.5 && alpha > 1.0,
        "partial contact: f = {fraction}, α = {alpha}"
    );
    assert!(measured < 0.0, "the recursion lowers μ: {measured}");
    assert!(
        (b - measured).abs() < 0.1 * measured.abs(),
        "budget {b} against the measured {measured}"
    );
    assert!(
        (fixed - measured).abs() > 1.5 * (b - measured).abs(),
        "the fixed-strain {fixed} should miss the measured {measured} by more than {b}"
    );
}

#[test]
fn the_augmented_lagrangian_and_penalty_terms_are_measured_within_a_factor_two() {
    // The coarse partial-contact scene with the augmented Lagrangian at tolerance 1e-3 (penalty
    // 1e3) and with the penalty 1e4, against the same with Lagrange multipliers (the exact
    // constraint).
    let base = |enforcement: &'static str, penalty: f64| {
        partial_contact(&[
            ("contact.enforcement", Set::S(enforcement)),
            ("contact.penalty", Set::F(penalty)),
            ("contact.tolerance", Set::F(1e-3)),
            ("discretization.elements_per_wavelength", Set::I(16)),
            ("loading.steps_per_period", Set::I(33)),
            ("loading.sliding_periods", Set::I(6)),
            ("loading.steady_tolerance", Set::F(1e-9)),
        ])
    };
    let lm = run_scene("budget-contact-lm", &base("lagrange_multiplier", 1000.0), 1);
    let limit = |r: &serde_json::Value| {
        support::try_num(r, "mu.steady_estimate").unwrap_or_else(|| support::mu(r))
    };
    // Measured on this scene: −0.31 % against −0.26 %, and −1.82 % against −1.76 %.
    for (name, enforcement, penalty) in [
        ("budget-contact-al", "augmented_lagrangian", 1000.0),
        ("budget-contact-penalty", "penalty", 1e4),
    ] {
        let (r, log) = run_scene_with(name, &base(enforcement, penalty), 1, &["--error-estimate"]);
        let measured = limit(&r) / limit(&lm) - 1.0;
        let predicted = num(&r, "error_budget.contact.relative");
        assert!(
            log.contains("contact error"),
            "{name}: the continuation ran:\n{log}"
        );
        assert!(
            predicted * measured > 0.0
                && predicted.abs() <= 2.0 * measured.abs()
                && measured.abs() <= 2.0 * predicted.abs(),
            "{name}: predicted {predicted:e}, measured {measured:e}"
        );
    }
}

/// `--error-estimate` on two ranks: the contact continuation and the coarser companions give the
/// serial budget (every rank takes its decisions from the same `result.json`); each companion
/// chooses its linear solver for its own size; a mesh with no coarser companion is refused
/// before the run, on one rank and on two, instead of after it.
#[test]
fn the_error_estimate_on_two_ranks_is_the_serial_one() {
    let mut sets = vec![
        ("contact.enforcement", Set::S("penalty")),
        ("contact.penalty", Set::F(100.0)),
        ("discretization.elements_per_wavelength", Set::I(16)),
        ("loading.steps_per_period", Set::I(16)),
        ("loading.sliding_periods", Set::I(2)),
    ];
    let text = partial_contact(&sets);
    let (serial, _) = run_scene_with("budget-mpi-1", &text, 1, &["--error-estimate"]);
    let (two, _) = run_scene_with("budget-mpi-2", &text, 2, &["--error-estimate"]);
    for key in [
        "mu.mean",
        "error_budget.contact.relative",
        "error_budget.contact.mean_weighted_penetration",
        "error_budget.contact.tight.mean_weighted_penetration",
        "error_budget.spatial.relative",
    ] {
        let (a, b) = (num(&serial, key), num(&two, key));
        assert!(
            a != 0.0 && (a - b).abs() <= 1e-9 * a.abs(),
            "{key}: {b} on two ranks against {a} serial"
        );
    }
    // Each run of the process chooses its own solver: with the threshold between the run's size
    // and its companions', the run takes the scalable Krylov path and the companions, which come
    // after it in the same process, the factorization (one iteration per linear solve).
    let threshold = (num(&serial, "solver.dofs") / 2.0).round().to_string();
    sets.push(("solver.petsc_options", Set::S("")));
    let unchosen = partial_contact(&sets);
    let (_, log) = run_scene_with(
        "budget-mpi-threshold",
        &unchosen,
        1,
        &[
            "--error-estimate",
            "-iterative_above",
            &threshold,
            "-ksp_converged_reason",
        ],
    );
    let iterations = |part: &str| -> Vec<usize> {
        part.lines()
            .filter(|l| l.contains("Linear solve converged"))
            .filter_map(|l| l.split("iterations ").nth(1)?.trim().parse().ok())
            .collect()
    };
    let (run, companions) = log
        .split_once("companion run at")
        .expect("the companions ran");
    let (first, second) = (iterations(run), iterations(companions));
    assert!(
        !first.is_empty() && first.iter().all(|&k| k > 1),
        "the run above the threshold is iterative: {first:?}"
    );
    assert!(
        !second.is_empty() && second.iter().all(|&k| k == 1),
        "the companions below it are factored: {second:?}"
    );
    let coarse = partial_contact(&[
        ("contact.enforcement", Set::S("penalty")),
        ("discretization.elements_per_wavelength", Set::I(12)),
    ]);
    for ranks in [1, 2] {
        let (o, dir) = support::try_run_scene(
            &format!("budget-no-companion-{ranks}"),
            &coarse,
            ranks,
            &["--error-estimate"],
        );
        let log = support::text(&o);
        assert!(
            !o.status.success() && log.contains("elements_per_wavelength = 12 cannot be halved"),
            "{ranks} rank(s): refused with the field named:\n{log}"
        );
        assert!(
            !dir.join("result.json").exists(),
            "{ranks} rank(s): refused before the run"
        );
    }
}
