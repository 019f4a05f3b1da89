//! The multiscale recursion against the direct run of the same two-harmonic profile in linear
//! full contact (docs/multiscale/direct-vs-recursion.md): the direct RVE of the longest wavelength
//! carries both harmonics, the recursion runs one RVE per harmonic with the finer one's friction
//! table as the coarser one's interface law. In full contact at small slopes the scales add
//! exactly (docs/theory.md §19, "Linear limit"), and the interface law interpolates μ·p, which
//! is constant there, so the recursion must equal the direct run to the discretization error.

mod support;

use std::f64::consts::PI;

use rubberfric::material::prony::linear_full_contact_mu;
use rubberfric::material::ViscoelasticParams;
use support::*;

/// One RVE of length `wavelength` on `surface`, steady sliding at p0 = 1, v = 0.16.
fn scene(surface: &str, nx: usize, ny: usize, grading: f64, extra: &str) -> String {
    format!(
        r#"version = 1
title = "recursion against direct, linear full contact"

[geometry]
dim = 2
wavelength = 1.0
periods = 1
height = 2.0

[surface]
{surface}

[discretization]
degree = 2
elements_per_wavelength = {nx}
elements_height = {ny}
grading = {grading}
locking = "fbar"

[material]
type = "viscoelastic"
shear_modulus = 1.0
bulk_modulus = 1000.0
branches = [{{ modulus = 9.0, relaxation_time = 0.01 }}]

[contact]
enforcement = "lagrange_multiplier"
penalty = 1.0e4

[loading]
method = "steady"
steady_shifts = 1
pressure = 1.0
pressure_steps = 4
velocity = 0.16
max_cutbacks = 8

[output]
no_plots = true
{extra}"#
    )
}

/// Harmonics λ1 = 1 and λ2 = 1/2 with the slope k h = 0.0314 each; p0 = 1 is above the
/// full-contact bound Σ k h |E*|/2 ≈ 0.14. Direct: 32 × 32 elements graded 8 (16 per λ2);
/// recursion: 16 × 16 per scale graded 4, tables of two pressures (μ·p is constant in full
/// contact, and its monotone cubic is exact there). Tolerance 0.3 %.
#[test]
fn recursion_equals_the_direct_run_in_linear_full_contact() {
    let (h1, h2) = (0.005, 0.0025);
    let direct_text = scene(
        &format!(
            "type = \"sum\"\ncomponents = [{{ amplitude = {h1}, harmonic = 1 }}, \
             {{ amplitude = {h2}, harmonic = 2 }}]"
        ),
        32,
        32,
        8.0,
        "",
    );
    let direct = run_scene("recursion-full-direct", &direct_text, 1);
    let mu_direct = mu(&direct);
    assert!(num(&direct, "contact.fraction") > 0.999);

    let recursion_text = scene(
        &format!("type = \"sinusoid\"\namplitude = {h1}"),
        16,
        16,
        4.0,
        &format!(
            "\n[multiscale]\npressure = 1.0\nvelocities = [0.16]\ntable_pressures = 2\n\
             max_table_pressures = 2\nspatial_error = false\n\
             harmonics = [{{ wavelength = 1.0, amplitude = {h1} }}, \
             {{ wavelength = 0.5, amplitude = {h2} }}]\n"
        ),
    );
    let dir = scratch("recursion-full-recursion");
    let path = dir.join("scene.toml");
    std::fs::write(&path, &recursion_text).unwrap();
    let out = dir.join("out");
    let o = run(&[
        "multiscale",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_success(&o, "multiscale, two harmonics in full contact");
    let report = read_json(&out.join("multiscale.json"));
    let mu_recursion = report["mu"][0].as_f64().unwrap();

    let rubber = ViscoelasticParams {
        long_term_shear_modulus: 1.0,
        bulk_modulus: 1000.0,
        prony_moduli: vec![9.0],
        relaxation_times: vec![0.01],
    };
    let linear: f64 = [(2.0 * PI, h1), (4.0 * PI, h2)]
        .iter()
        .map(|&(k, h)| linear_full_contact_mu(&rubber, k, h, 1.0, 0.16))
        .sum();
    let line = format!(
        "direct {mu_direct:.6e}, recursion {mu_recursion:.6e} ({:+.3} %), linear sum {linear:.6e} \
         (direct {:+.3} %, recursion {:+.3} %)",
        100.0 * (mu_recursion / mu_direct - 1.0),
        100.0 * (mu_direct / linear - 1.0),
        100.0 * (mu_recursion / linear - 1.0)
    );
    println!("{line}");
    assert!((mu_recursion / mu_direct - 1.0).abs() < 3e-3, "{line}");
    assert!((mu_direct / linear - 1.0).abs() < 3e-3, "{line}");
}
