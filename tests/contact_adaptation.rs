//! Steady sliding on knots that follow the contact zone (`discretization.adapt = "contact"`,
//! docs/theory.md §16.2): the edges end on knots, the knot vector stays periodic, the adapted
//! run agrees with a finer uniform run within its discretization error, two ranks equal one,
//! full contact keeps the uniform knots, and the scene checks.
//!
//! Base scene: `tests/scenes/verification/steady_partial_contact.toml` (the finite-strain
//! benchmark, 16 × 12 elements of degree 2, Lagrange multipliers, about a fifth in contact).

mod support;

use serde_json::Value;
use support::*;

const SCENE: &str = "steady_partial_contact.toml";

fn adaptation(r: &Value) -> &Value {
    &r["steady_solve"]["adaptation"]
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn contact_edges_end_on_knots_of_a_periodic_graded_mesh() {
    let r = run_scene("adapt-edges", &scene(SCENE, &[]), 1);
    let a = adaptation(&r);
    assert_eq!(a["converged"], Value::Bool(true), "{a:#}");
    let misfit = a["misfit"].as_f64().unwrap();
    assert!(misfit <= a["misfit_tolerance"].as_f64().unwrap(), "{a:#}");
    let edges = floats(&a["edges"]);
    let knots = floats(&a["breakpoints"]);
    assert_eq!(edges.len(), 2, "one contact patch: {a:#}");
    // Periodic over [0, L]: the breakpoints run from 0 to L = 1, increasing.
    assert_eq!(knots[0], 0.0);
    assert_eq!(*knots.last().unwrap(), 1.0);
    assert!(knots.windows(2).all(|w| w[1] > w[0]), "{knots:?}");
    // Same number of elements as the uniform mesh (one more where 0 falls inside one).
    let n = knots.len() - 1;
    assert!(n == 16 || n == 17, "{n} elements");
    assert_eq!(a["elements"].as_u64().unwrap() as usize, n);
    // Every edge within the tolerance of the narrower neighbour of its nearest knot.
    for &e in &edges {
        let (i, d) = knots
            .iter()
            .enumerate()
            .map(|(i, k)| (i, (k - e).abs()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let left = if i == 0 {
            knots[n] - knots[n - 1]
        } else {
            knots[i] - knots[i - 1]
        };
        let right = if i == n {
            knots[1] - knots[0]
        } else {
            knots[i + 1] - knots[i]
        };
        assert!(
            d <= 0.05 * left.min(right) + 1e-12,
            "edge {e}: {d} from knot {}",
            knots[i]
        );
    }
    // Graded toward the edges: the narrowest elements touch an edge, and (16 elements in two
    // segments do not reach the far field) the widest is more than r³ = 2.2 times wider.
    let (narrow, wide) = (
        a["narrowest_element"].as_f64().unwrap(),
        a["widest_element"].as_f64().unwrap(),
    );
    assert!(wide / narrow > 1.3f64.powi(3), "{narrow} .. {wide}");
    let widths: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
    // An edge lies within the tolerance (a twentieth of the element) of one end of it.
    let at_edge = |i: usize| {
        let near = 0.05 * widths[i] + 1e-12;
        edges
            .iter()
            .any(|e| (knots[i] - e).abs() <= near || (knots[i + 1] - e).abs() <= near)
    };
    let narrowest = (0..n)
        .min_by(|&i, &j| widths[i].total_cmp(&widths[j]))
        .unwrap();
    assert!(
        at_edge(narrowest),
        "narrowest element {narrowest} of {knots:?}"
    );
    // The pilot plus at least one placement, each with its μ; one surface position.
    let solves = a["solves"].as_array().unwrap();
    assert!(solves.len() >= 2, "{a:#}");
    assert!(solves[0]["misfit"].is_null());
    assert_eq!(r["steady_solve"]["surface_positions"].as_u64(), Some(1));
    let total: u64 = solves
        .iter()
        .map(|s| s["newton_iterations"].as_u64().unwrap())
        .sum();
    assert_eq!(num(&r, "solver.newton_iterations") as u64, total);
    assert_eq!(
        mu(&r),
        solves.last().unwrap()["mu"].as_f64().unwrap(),
        "μ is the final mesh's"
    );
}

/// `edge_continuity = "c0"` (the default) repeats the knot on each edge to multiplicity p: more
/// unknowns than the simple edge knots of `"smooth"` on the same number of elements, the edges
/// still on knots, and both states within the n = 16 discretization error of each other.
#[test]
fn c0_edges_repeat_the_edge_knots() {
    let c0 = run_scene("adapt-c0", &scene(SCENE, &[]), 1);
    let smooth = run_scene(
        "adapt-smooth",
        &scene(
            SCENE,
            &[("discretization.edge_continuity", Set::S("smooth"))],
        ),
        1,
    );
    let (a, b) = (adaptation(&c0), adaptation(&smooth));
    assert_eq!(a["edge_continuity"], "c0", "{a:#}");
    assert_eq!(b["edge_continuity"], "smooth", "{b:#}");
    assert_eq!(a["converged"], Value::Bool(true), "{a:#}");
    assert_eq!(b["converged"], Value::Bool(true), "{b:#}");
    assert_eq!(floats(&a["edges"]).len(), 2);
    let (na, nb) = (
        num(&c0, "solver.dofs") as i64,
        num(&smooth, "solver.dofs") as i64,
    );
    // Degree 2: one more function across x at each of the two edges, for every row along y.
    assert!(na > nb, "c0 {na} DOFs, smooth {nb}");
    assert_eq!((na - nb) % 2, 0, "c0 {na} DOFs, smooth {nb}");
    let gap = (mu(&c0) / mu(&smooth) - 1.0).abs();
    assert!(
        gap < 0.01,
        "c0 {} vs smooth {}: {gap:e}",
        mu(&c0),
        mu(&smooth)
    );
}

/// The adapted run at n = 16 and the uniform one at n = 32 (eight surface positions) differ by
/// less than the uniform n = 16 error against the benchmark's extrapolated μ (about 1 %).
#[test]
fn an_adapted_run_agrees_with_a_finer_uniform_run() {
    let adapted = mu(&run_scene("adapt-vs-uniform-a", &scene(SCENE, &[]), 1));
    let uniform = mu(&run_scene(
        "adapt-vs-uniform-u",
        &scene(
            SCENE,
            &[
                ("discretization.adapt", Set::S("none")),
                ("discretization.elements_per_wavelength", Set::I(32)),
                ("discretization.elements_height", Set::I(24)),
                ("loading.steady_shifts", Set::I(8)),
            ],
        ),
        1,
    ));
    let gap = (adapted / uniform - 1.0).abs();
    assert!(
        gap < 0.01,
        "adapted {adapted} vs uniform n = 32 {uniform}: {gap:e}"
    );
}

#[test]
fn two_ranks_equal_serial_on_an_adapted_mesh() {
    let text = scene(SCENE, &[]);
    let serial = run_scene("adapt-serial", &text, 1);
    let parallel = run_scene("adapt-two-ranks", &text, 2);
    let (a, b) = (mu(&serial), mu(&parallel));
    assert!((a / b - 1.0).abs() < 1e-9, "serial {a} vs two ranks {b}");
    assert_eq!(
        floats(&adaptation(&serial)["breakpoints"]).len(),
        floats(&adaptation(&parallel)["breakpoints"]).len()
    );
}

/// In full contact there are no edges: the pilot's uniform knots stay and it is the only solve.
#[test]
fn full_contact_keeps_the_uniform_knots() {
    let r = run_scene(
        "adapt-full-contact",
        &scene(
            "steady_linear_limit.toml",
            &[("discretization.adapt", Set::S("contact"))],
        ),
        1,
    );
    let a = adaptation(&r);
    assert_eq!(a["solves"].as_array().unwrap().len(), 1, "{a:#}");
    assert!(floats(&a["edges"]).is_empty());
    let knots = floats(&a["breakpoints"]);
    let n = knots.len() - 1;
    for (i, k) in knots.iter().enumerate() {
        assert!((k - i as f64 / n as f64).abs() < 1e-12, "{knots:?}");
    }
}

#[test]
fn the_scene_checks_name_the_adaptation_keys() {
    let cases: [(&[(&str, Set)], &str, &str); 6] = [
        (
            &[("discretization.edge_continuity", Set::S("c1"))],
            "edge_continuity",
            "c0",
        ),
        (
            &[
                ("discretization.adapt", Set::S("none")),
                ("discretization.edge_continuity", Set::S("smooth")),
            ],
            "discretization.edge_continuity",
            "adapt = \"contact\"",
        ),
        (
            &[("loading.method", Set::S("transient"))],
            "discretization.adapt",
            "loading.method = \"steady\"",
        ),
        (
            &[("discretization.adapt_ratio", Set::F(0.5))],
            "discretization.adapt_ratio",
            "from 1 to 3",
        ),
        (
            &[
                ("discretization.adapt", Set::S("none")),
                ("discretization.adapt_ratio", Set::F(1.2)),
            ],
            "discretization.adapt_ratio",
            "adapt = \"contact\"",
        ),
        (
            &[("discretization.adapt", Set::S("everywhere"))],
            "adapt",
            "contact",
        ),
    ];
    for (i, (sets, field, words)) in cases.iter().enumerate() {
        let dir = scratch(&format!("adapt-bad-{i}"));
        let file = dir.join("scene.toml");
        std::fs::write(&file, scene(SCENE, sets)).unwrap();
        let o = run(&["validate", file.to_str().unwrap()]);
        let t = text(&o);
        assert!(!o.status.success(), "case {i} validated:\n{t}");
        assert!(t.contains(field) && t.contains(words), "case {i}: {t}");
    }
}

/// The benchmark's converged μ (docs/steady-adapted.md: the Richardson limit of its adapted
/// ladders, ± 0.03 %).
const MU_INF: f64 = 0.064303;

/// A uniform mesh of 16 elements per wavelength leaves about 3.3 elements across the contact
/// patch: the run warns, and result.json says so with a spatial bound, the spread of μ over
/// the 8 surface positions (below the envelope 7/e³ there), which covers the known error of the mean (−1.4 %) and is within ten
/// times of it. The same scene on 48 elements (about 9.6 across) does not warn and has no bound.
#[test]
fn an_under_resolved_contact_zone_is_reported() {
    let coarse = [
        ("discretization.adapt", Set::S("none")),
        ("loading.steady_shifts", Set::I(8)),
    ];
    let (r, log) = run_scene_with("adapt-under-resolved", &scene(SCENE, &coarse), 1, &[]);
    let spatial = &r["error_budget"]["spatial"];
    let across = spatial["elements_across_contact"].as_f64().unwrap();
    assert!((2.5..4.0).contains(&across), "{spatial}");
    assert_eq!(spatial["under_resolved"], Value::Bool(true));
    assert!(
        log.contains("under-resolved") && log.contains("adapt = \"contact\""),
        "{log}"
    );
    let error = (mu(&r) / MU_INF - 1.0).abs();
    let bound = spatial["bound"].as_f64().unwrap();
    let spread = (num(&r, "mu.max") - num(&r, "mu.min")) / mu(&r);
    assert!((bound - spread).abs() <= 1e-12, "{spatial}");
    assert!(spread < spatial["envelope"].as_f64().unwrap(), "{spatial}");
    assert!(
        error > 0.005 && bound >= error && bound <= 10.0 * error,
        "error {error}: {spatial}"
    );
    assert_eq!(r["error_budget"]["dominant"], "spatial");
    let fine = [
        ("discretization.adapt", Set::S("none")),
        ("discretization.elements_per_wavelength", Set::I(48)),
        ("discretization.elements_height", Set::I(24)),
        ("loading.steady_shifts", Set::I(2)),
    ];
    let (r, log) = run_scene_with("adapt-resolved", &scene(SCENE, &fine), 1, &[]);
    let spatial = &r["error_budget"]["spatial"];
    assert_eq!(spatial["under_resolved"], Value::Bool(false), "{spatial}");
    assert!(spatial["bound"].is_null(), "{spatial}");
    assert!(!log.contains("under-resolved"), "{log}");
}

/// One surface position on adapted knots at 16 elements per wavelength (about 5 elements across
/// the contact): no spread to measure, so the bound is the fitted envelope C/e³, which covers the
/// known error (−0.7 %) and is within ten times of it.
#[test]
fn a_single_position_gets_the_envelope_bound() {
    let (r, log) = run_scene_with("adapt-envelope", &scene(SCENE, &[]), 1, &[]);
    let spatial = &r["error_budget"]["spatial"];
    let across = spatial["elements_across_contact"].as_f64().unwrap();
    assert!((4.0..8.0).contains(&across), "{spatial}");
    let error = (mu(&r) / MU_INF - 1.0).abs();
    let bound = spatial["bound"].as_f64().unwrap();
    let envelope = spatial["envelope"].as_f64().unwrap();
    assert!(spatial["ripple"].is_null(), "{spatial}");
    assert!((bound - envelope).abs() <= 1e-15, "{spatial}");
    assert!(
        (envelope - 7.0 / across.powi(3)).abs() <= 1e-12,
        "{spatial}"
    );
    assert!(
        error > 0.002 && bound >= error && bound <= 10.0 * error,
        "error {error}: {spatial}"
    );
    assert!(log.contains("under-resolved"), "{log}");
}
