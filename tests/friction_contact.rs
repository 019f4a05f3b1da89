//! Frictional contact with a local law `μ_loc(p, v)` end to end (docs/theory.md §17,
//! docs/friction-contact.md): a constant law on a flat surface gives `μ = μ_c` (2D and 3D, time
//! stepping and steady sliding); a tabulated law gives its value at `(p0, v)`, counts evaluations
//! beyond its grid or stops on them; on a sinusoid with elastic, near-incompressible rubber
//! `μ/μ_c − 1` falls as `(kh)²`; two MPI ranks give the serial μ; the global Jacobian with
//! friction passes PETSc's finite-difference test.

mod support;

use support::*;

/// A scene: `dim`, the `[surface]` body, the `[material]` body, `enforcement`, the friction law
/// (inline table), the pressure and the load method.
#[allow(clippy::too_many_arguments)]
fn scene(
    dim: u32,
    surface: &str,
    elements: u32,
    material: &str,
    enforcement: &str,
    friction: &str,
    pressure: f64,
    method: &str,
) -> String {
    let width = if dim == 3 {
        format!("elements_width = {elements}\n")
    } else {
        String::new()
    };
    format!(
        "version = 1\n\
         [geometry]\ndim = {dim}\nwavelength = 1.0\nheight = 1.0\n\
         [surface]\n{surface}\n\
         [discretization]\ndegree = 2\nelements_per_wavelength = {elements}\n{width}elements_height = 3\n\
         grading = 2.0\nlocking = \"fbar\"\n\
         [material]\n{material}\n\
         [contact]\nenforcement = \"{enforcement}\"\npenalty = 10000.0\ntolerance = 1e-6\n\
         friction = {friction}\n\
         [loading]\npressure = {pressure:e}\npressure_steps = 2\nvelocity = 1.0\n\
         sliding_periods = 2\nsteps_per_period = 8\nmethod = \"{method}\"\n\
         [solver]\npetsc_options = \"-ksp_type preonly -pc_type lu\"\nrtol = 1e-12\n\
         [output]\nno_plots = true\n"
    )
}

const NEO_HOOKEAN: &str = "type = \"neo_hookean\"\nshear_modulus = 1.0\nbulk_modulus = 100.0";
const VISCOELASTIC: &str = "type = \"viscoelastic\"\nshear_modulus = 1.0\nbulk_modulus = 50.0\n\
                            branches = [{ modulus = 4.0, relaxation_time = 0.05 }]";
const CONSTANT: &str = "{ law = \"constant\", coefficient = 0.3 }";

/// `μ`, `mu.interface` and `mu.normal_traction` of a result.
fn split(r: &serde_json::Value) -> (f64, f64, f64) {
    (mu(r), num(r, "mu.interface"), num(r, "mu.normal_traction"))
}

/// On a flat surface the rubber is sheared uniformly and every face point slides: the friction
/// coefficient is the local one, all of it from the interface traction. Viscoelastic rubber in
/// time stepping, elastic in steady sliding; penalty, augmented Lagrangian and multipliers.
#[test]
fn a_constant_law_on_a_flat_surface_gives_its_coefficient() {
    let cases = [
        (2, "lagrange_multiplier", "transient"),
        (2, "augmented_lagrangian", "transient"),
        (3, "penalty", "transient"),
        (2, "lagrange_multiplier", "steady"),
        (3, "lagrange_multiplier", "steady"),
    ];
    for (dim, enforcement, method) in cases {
        let material = if method == "steady" {
            NEO_HOOKEAN
        } else {
            VISCOELASTIC
        };
        let elements = if dim == 3 { 3 } else { 6 };
        let text = scene(
            dim,
            "type = \"flat\"",
            elements,
            material,
            enforcement,
            CONSTANT,
            0.2,
            method,
        );
        let name = format!("friction-flat-{dim}d-{enforcement}-{method}");
        let r = if method == "steady" {
            run_scene(&name, &text, 1)
        } else {
            run_in_process(&name, &text)
        };
        let (m, interface, normal) = split(&r);
        println!("{name}: mu = {m:.15}, interface {interface:.15}, normal traction {normal:e}");
        assert!((m - 0.3).abs() < 1e-9, "{name}: mu = {m}");
        assert!(
            (interface - 0.3).abs() < 1e-9,
            "{name}: mu.interface = {interface}"
        );
        assert!(normal.abs() < 1e-9, "{name}: mu.normal_traction = {normal}");
        assert_eq!(num(&r, "friction.clamped_evaluations"), 0.0);
    }
}

/// A table `μ(p, v)` (0.2 + 0.1 p − 0.02 ln v on p ∈ [0.1, 1], v ∈ [0.1, 10]) written next to the
/// scene and named relative to it.
fn write_table(dir: &std::path::Path) {
    let mut text = String::from("pressure,velocity,mu_mean,mu_steady,mu_uncertainty\n");
    for p in [0.1, 0.5, 1.0] {
        for v in [0.1, 1.0, 10.0] {
            let mu = 0.2 + 0.1 * p - 0.02 * f64::ln(v);
            text.push_str(&format!("{p:e},{v:e},{mu:e},{mu:e},0\n"));
        }
    }
    std::fs::write(dir.join("mu.csv"), text).unwrap();
}

/// The tabulated law on a flat surface: inside the grid μ is the table's (bilinear in (p, ln v),
/// exact for this law); at a pressure beyond it the edge value is held, the evaluations are
/// counted and a warning names the range; with `outside = "error"` the run stops naming the
/// point and the range.
#[test]
fn a_tabulated_law_gives_the_table_value_and_applies_its_policy_outside() {
    let law = "{ law = \"table\", file = \"mu.csv\" }";
    let table_mu = |p: f64, v: f64| 0.2 + 0.1 * p - 0.02 * f64::ln(v);
    for (pressure, expected, clamped) in [
        (0.3, table_mu(0.3, 1.0), false),
        (2.0, table_mu(1.0, 1.0), true),
    ] {
        let toml = scene(
            2,
            "type = \"flat\"",
            6,
            NEO_HOOKEAN,
            "lagrange_multiplier",
            law,
            pressure,
            "steady",
        );
        let name = format!("friction-table-p{pressure}");
        let dir = scratch(&name);
        write_table(&dir);
        let file = dir.join("scene.toml");
        std::fs::write(&file, &toml).unwrap();
        let out = run(&[
            "run",
            file.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert_success(&out, &name);
        let r = read_json(&dir.join("result.json"));
        let m = mu(&r);
        println!("{name}: mu = {m:.15} (table {expected:.15})");
        assert!(
            (m - expected).abs() < 1e-9,
            "{name}: mu = {m}, expected {expected}"
        );
        let count = num(&r, "friction.clamped_evaluations");
        if clamped {
            assert!(count > 0.0, "{name}: no clamped evaluation counted");
            let log = text(&out);
            assert_eq!(
                log.matches("beyond the friction law's grid").count(),
                1,
                "{log}"
            );
            assert_beyond_the_grid(&log);
        } else {
            assert_eq!(count, 0.0);
        }
    }
    // The same pressure beyond the grid with the error policy.
    let toml = scene(
        2,
        "type = \"flat\"",
        6,
        NEO_HOOKEAN,
        "lagrange_multiplier",
        "{ law = \"table\", file = \"mu.csv\", outside = \"error\" }",
        2.0,
        "steady",
    );
    let dir = scratch("friction-table-error");
    write_table(&dir);
    std::fs::write(dir.join("scene.toml"), &toml).unwrap();
    let out = run(&[
        "run",
        dir.join("scene.toml").to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    let log = text(&out);
    assert!(
        !out.status.success(),
        "the error policy did not stop the run:\n{log}"
    );
    assert!(log.contains("beyond the friction law's grid"), "{log}");
    assert_beyond_the_grid(&log);
    // A table that is not there.
    let missing = toml.replace("mu.csv", "nothere.csv");
    std::fs::write(dir.join("missing.toml"), &missing).unwrap();
    let out = run(&[
        "run",
        dir.join("missing.toml").to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    let log = text(&out);
    assert!(
        !out.status.success() && log.contains("nothere.csv"),
        "{log}"
    );
}

/// Elastic, near-incompressible rubber (K/G = 100) in full contact on a sinusoid with a constant
/// local μ_c: the normal traction contributes through the slope of the surface weighted by the
/// part of the pressure that friction moves out of phase, both of order kh, so
/// μ/μ_c − 1 = O((kh)²): halving h quarters it.
#[test]
fn on_a_sinusoid_mu_over_mu_c_minus_one_falls_as_kh_squared() {
    let mut deviations = Vec::new();
    for h in [0.04, 0.02, 0.01] {
        let text = scene(
            2,
            &format!("type = \"sinusoid\"\namplitude = {h}"),
            12,
            NEO_HOOKEAN,
            "penalty",
            CONSTANT,
            1.0,
            "steady",
        );
        let r = run_scene(&format!("friction-sinusoid-h{h}"), &text, 1);
        assert_eq!(
            num(&r, "contact.fraction"),
            1.0,
            "h = {h}: not in full contact"
        );
        let (m, interface, normal) = split(&r);
        let k = 2.0 * std::f64::consts::PI;
        println!(
            "h/λ = {h}: mu = {m:.9}, mu/mu_c - 1 = {:.6e}, (mu/mu_c - 1)/(kh)² = {:.4}, interface {interface:.9}, normal traction {normal:.6e}",
            m / 0.3 - 1.0,
            (m / 0.3 - 1.0) / (k * h).powi(2)
        );
        deviations.push(m / 0.3 - 1.0);
    }
    for w in deviations.windows(2) {
        let order = (w[0] / w[1]).log2();
        println!("observed order {order:.4}");
        assert!(
            w[1] > 0.0 && (1.8..2.2).contains(&order),
            "observed order {order} from {deviations:?}"
        );
    }
}

/// Two ranks give the serial μ (and its interface part) of a frictional run in time stepping on a
/// sinusoid in partial contact.
#[test]
fn two_ranks_give_the_serial_friction_coefficient() {
    let text = scene(
        2,
        "type = \"sinusoid\"\namplitude = 0.03",
        8,
        VISCOELASTIC,
        "lagrange_multiplier",
        "{ law = \"constant\", coefficient = 0.2 }",
        0.2,
        "transient",
    );
    let serial = run_scene("friction-ranks-1", &text, 1);
    let parallel = run_scene("friction-ranks-2", &text, 2);
    let (a, ai, _) = split(&serial);
    let (b, bi, _) = split(&parallel);
    println!(
        "serial mu = {a:.15e} (interface {ai:.15e}), two ranks {b:.15e} (interface {bi:.15e})"
    );
    assert!((a - b).abs() <= 1e-10 * a.abs(), "{a} vs {b}");
    assert!((ai - bi).abs() <= 1e-10 * ai.abs(), "{ai} vs {bi}");
    assert!(
        a > ai && ai > 0.0,
        "hysteresis and friction both positive: {a}, {ai}"
    );
}

/// PETSc's finite-difference Jacobian against the assembled one with friction: 2D transient with
/// viscous rubber on a sinusoid in partial contact (penalty), and 3D steady on a flat surface
/// (multipliers, full contact: the semismooth rows have no kink to cross, which a finite
/// difference across would fail for reasons other than the tangent).
#[test]
fn the_global_jacobian_with_friction_matches_finite_differences() {
    let cases = [
        (
            "friction-fd-2d",
            scene(
                2,
                "type = \"sinusoid\"\namplitude = 0.03",
                6,
                VISCOELASTIC,
                "penalty",
                "{ law = \"constant\", coefficient = 0.3 }",
                0.1,
                "transient",
            )
            .replace("penalty = 10000.0", "penalty = 1000.0")
            .replace("sliding_periods = 2", "sliding_periods = 1")
            .replace("steps_per_period = 8", "steps_per_period = 2"),
        ),
        (
            "friction-fd-3d",
            scene(
                3,
                "type = \"flat\"",
                3,
                NEO_HOOKEAN,
                "lagrange_multiplier",
                "{ law = \"constant\", coefficient = 0.3 }",
                1.0,
                "steady",
            )
            .replace("bulk_modulus = 100.0", "bulk_modulus = 20.0"),
        ),
    ];
    for (name, text) in cases {
        let (r, log) = run_scene_with(name, &text, 1, &["-snes_test_jacobian"]);
        let ratios = snes_test_jacobian_ratios(&log);
        assert!(!ratios.is_empty(), "{name}: no comparison printed");
        let worst = ratios.iter().copied().fold(0.0, f64::max);
        println!(
            "{name}: {} checks, largest ||J - Jfd||/||J|| = {worst:.3e}, mu = {}",
            ratios.len(),
            mu(&r)
        );
        assert!(worst < 1e-6, "{name}: ratios {ratios:?}");
        assert!(num(&r, "mu.interface") > 0.0);
    }
}

/// The message of a run pressed beyond the table's pressures (1.0) to 2.0 names the table's grid
/// and the pressures of the first state beyond it: a pressure step above 1.0, at most 2.0.
fn assert_beyond_the_grid(log: &str) {
    let first: f64 = log
        .split("contact pressures p in [")
        .nth(1)
        .and_then(|rest| rest.split(',').next())
        .and_then(|p| p.trim().parse().ok())
        .unwrap_or_else(|| panic!("no pressure range in the message:\n{log}"));
    assert!(
        first > 1.0 && first <= 2.0,
        "first pressure beyond the grid {first}:\n{log}"
    );
    assert!(
        log.contains("mu.csv (p in [1e-1, 1e0], v in [1e-1, 1e1])"),
        "{log}"
    );
}
