//! `analytic.mu_linear` for 3D surfaces invariant in z: ridges (and a sinusoid) in 3D have the
//! plane-strain field, so the small-deformation full-contact μ is the 2D sinusoid's; the egg box,
//! which varies in z, has none.

mod support;

use rubberfric::material::prony::linear_full_contact_mu;
use rubberfric::rve::spec::analytic;
use rubberfric::scene::Scene;
use support::*;

fn scene(text: &str, sets: &[(&str, Set)]) -> Scene {
    let t = with_sets(text, sets, "analytic scene");
    Scene::from_str(&t, "analytic scene").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn ridges_in_3d_have_the_plane_strain_mu_linear() {
    // The coarse 3D ridges scene, slid slowly enough (kvτ = 0.1) to be in full contact at its
    // pressure (p_full ≈ 1.4e5 Pa < p0 = 2e5 Pa).
    let ridges = with_sets(
        &std::fs::read_to_string(scene_path("good/ridges_3d.toml")).unwrap(),
        &[("loading.velocity", Set::F(0.0016))],
        "ridges_3d.toml",
    );
    let r3 = scene(&ridges, &[]);
    let a3 = analytic(&r3);
    let mu3 = a3
        .mu_linear
        .expect("3D ridges in full contact have analytic.mu_linear");
    // The same rubber, wavelength and amplitude in plane strain.
    let s2 = scene(
        &ridges,
        &[
            ("geometry.dim", Set::I(2)),
            ("geometry.width_periods", Set::Remove),
            ("discretization.elements_width", Set::Remove),
            ("surface.type", Set::S("sinusoid")),
        ],
    );
    let a2 = analytic(&s2);
    assert_eq!(a2.mu_linear, Some(mu3), "3D ridges against the 2D sinusoid");
    assert_eq!(a2.full_contact_pressure, a3.full_contact_pressure);
    // The formula itself: (k h)² Im E*(k v)/(4 p0).
    let params = rubberfric::rve::linear_params(&r3);
    let k = 2.0 * std::f64::consts::PI / r3.geometry.wavelength;
    let expected = linear_full_contact_mu(&params, k, 1e-5, 2e5, 0.0016);
    assert!((mu3 / expected - 1.0).abs() < 1e-14, "{mu3} vs {expected}");
    assert!(mu3 > 0.0 && mu3.is_finite());

    // Outside full contact there is none, in 3D as in 2D.
    let light = scene(&ridges, &[("loading.pressure", Set::F(1e2))]);
    assert!(analytic(&light).full_contact_pressure.unwrap() > 1e2);
    assert!(a3.full_contact_pressure.unwrap() < 2e5);
    assert_eq!(analytic(&light).mu_linear, None);

    // The egg box varies in z: no plane-strain prediction.
    let egg = scene(&ridges, &[("surface.type", Set::S("egg_box"))]);
    assert_eq!(analytic(&egg).mu_linear, None);
}
