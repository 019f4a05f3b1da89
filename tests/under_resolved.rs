//! Partial contact resolved by a few elements (docs/steady-adapted/under-resolved.md): the
//! eight-branch SI scene on 24 elements per wavelength, its μ on uniform and on contact-adapted
//! knots against the adapted 48-element value, and the two discrete steady states of the
//! benchmark at n = 16, p = 3, both covered by the spatial bound the run reports.

mod support;

use serde_json::Value;
use support::*;

/// The finite-strain benchmark as steady sliding with Lagrange multipliers (16 × 12, p = 2).
const BENCHMARK: &str = "steady_partial_contact.toml";
const SI: &str = "si_eight_branches.toml";

/// μ of the SI scene at 1 m/s on adapted knots with 48 elements per wavelength (the default
/// edge knots, which give way to simple ones there; the uniform 96-element run gives 0.7 % less
/// with 6.0 elements across, docs/steady-adapted/under-resolved.md).
const SI_MU_48: f64 = 0.0208252;

fn spatial(r: &Value) -> &Value {
    &r["error_budget"]["spatial"]
}

/// At 1 m/s the contact spans 1.7 of the 24 uniform elements: μ over the 8 surface positions is
/// a sawtooth (it changes sign) and their mean is 43 % low. The run warns and its bound, the
/// spread over the positions, covers that. With the knots on the contact edges the same 24
/// elements give μ within 1 % of the 48-element value: the C⁰ edge knots (the default) do not
/// reach the edge/knot fixed point there, and the simple edge knots they give way to do.
#[test]
fn the_si_scene_is_reported_on_uniform_knots_and_resolved_on_adapted_ones() {
    let fast = [("loading.velocity", Set::F(1.0))];
    let (r, log) = run_scene_with("si-uniform-24", &scene(SI, &fast), 1, &[]);
    let s = spatial(&r);
    assert_eq!(s["under_resolved"], Value::Bool(true), "{s}");
    assert!(log.contains("under-resolved"), "{log}");
    assert!(
        num(&r, "mu.min") < 0.0 && num(&r, "mu.max") > 0.02,
        "{}",
        r["mu"]
    );
    let error = (mu(&r) / SI_MU_48 - 1.0).abs();
    let bound = s["bound"].as_f64().unwrap();
    assert!(error > 0.3 && bound >= error, "error {error}: {s}");
    let adapted = [
        ("loading.velocity", Set::F(1.0)),
        ("discretization.adapt", Set::S("contact")),
    ];
    let (r, log) = run_scene_with("si-adapted-24", &scene(SI, &adapted), 1, &[]);
    let a = &r["steady_solve"]["adaptation"];
    assert_eq!(a["converged"], Value::Bool(true), "{a}");
    assert_eq!(a["edge_continuity"], "smooth", "{a}");
    assert!(log.contains("simple edge knots"), "{log}");
    let error = mu(&r) / SI_MU_48 - 1.0;
    assert!(
        error.abs() < 0.01,
        "adapted 24: μ = {} ({error:+e})",
        mu(&r)
    );
}

/// At 53.75 % of the benchmark's pressure on 16 uniform elements of degree 3 (one surface
/// position) the discrete steady problem has two solutions: pressed in one step it ends with one
/// active multiplier node (μ = 0.03947), in four steps with two (the second carrying 0.2 % of the
/// load, μ = 0.03272); the Fischer–Burmeister rows reach the second from either path. Both are
/// converged, and on 32 elements the paths agree (μ = 0.04106). Each run reports itself as
/// under-resolved, with a bound that covers the distance to the other state.
#[test]
fn the_two_states_of_an_under_resolved_contact_lie_within_its_bound() {
    let with = |steps: i64| {
        [
            ("discretization.adapt", Set::S("none")),
            ("discretization.degree", Set::I(3)),
            ("loading.steady_shifts", Set::I(1)),
            ("loading.pressure", Set::F(0.26875)),
            ("loading.pressure_steps", Set::I(steps)),
        ]
    };
    let (one, log_one) = run_scene_with("two-states-1", &scene(BENCHMARK, &with(1)), 1, &[]);
    let (four, log_four) = run_scene_with("two-states-4", &scene(BENCHMARK, &with(4)), 1, &[]);
    let (a, b) = (mu(&one), mu(&four));
    let apart = (a - b).abs() / a.min(b);
    assert!(apart > 0.1, "the two paths reached one state: μ = {a}, {b}");
    for (r, log) in [(&one, &log_one), (&four, &log_four)] {
        let s = spatial(r);
        assert_eq!(s["under_resolved"], Value::Bool(true), "{s}");
        assert!(log.contains("under-resolved"), "{log}");
        assert!(s["bound"].as_f64().unwrap() >= apart, "{apart}: {s}");
    }
}
