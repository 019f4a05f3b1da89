//! Multiscale recursion (`rubberfric multiscale`, docs/theory.md §19): a one-scale recursion is a
//! plain run of the same RVE and carries that RVE's error budget as its bar, a finished
//! recursion is reused, the propagated sensitivity to a finer table matches the exact one of the
//! linear regime, a recursion without scale separation says so, and bad multiscale scenes stop
//! with the offending field named.

mod support;

use support::*;

fn multiscale(out: &std::path::Path, scene: &str) -> std::process::Output {
    run(&[
        "multiscale",
        scene_path(scene).to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn a_one_scale_recursion_is_a_plain_run_of_its_rve() {
    let out = scratch("multiscale-one");
    let o = multiscale(&out, "multiscale/one_scale.toml");
    assert_success(&o, "rubberfric multiscale one_scale.toml");
    let report = read_json(&out.join("multiscale.json"));
    let mu_ms = report["mu"][0].as_f64().unwrap();
    // mu_vs_velocity.csv: the velocity with its unit, μ as in multiscale.json; the plot also as
    // a PNG.
    let csv = std::fs::read_to_string(out.join("mu_vs_velocity.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    // The scene's [units] are mm and s.
    assert_eq!(header[0], "velocity [mm/s]", "{csv}");
    assert_eq!(&header[1..4], ["mu", "mu_error", "mu_linear_sum"], "{csv}");
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    assert!((first[1] / mu_ms - 1.0).abs() < 1e-11, "{csv}");
    assert_eq!(
        &std::fs::read(out.join("mu_vs_velocity.png")).unwrap()[..4],
        b"\x89PNG"
    );
    // The same RVE as a plain scene: the template with its own sinusoid, pressure and velocity.
    let plain = scene(
        "steady_linear_limit.toml",
        &[
            ("loading.pressure", Set::F(1.0)),
            ("loading.velocity", Set::F(16.0)),
        ],
    );
    let r = run_scene("multiscale-one-plain", &plain, 1);
    let mu_plain = mu(&r);
    assert!(
        (mu_ms / mu_plain - 1.0).abs() < 1e-10,
        "multiscale μ = {mu_ms:e}, plain run μ = {mu_plain:e}"
    );
    assert_eq!(report["contributions"][0][0].as_f64(), Some(mu_ms));

    // Its error bar is the RVE's error budget: the spatial term of the point's result.json (the
    // other terms are 0 for steady sliding with Lagrange multipliers).
    let points: Vec<_> = std::fs::read_dir(out.join("scale_1").join("points"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(points.len(), 1, "{points:?}");
    let point = read_json(&points[0].join("result.json"));
    let budget = &point["error_budget"];
    let spatial = budget["spatial"]["relative"]
        .as_f64()
        .expect("a spatial term");
    for term in ["time_integration", "transient", "contact"] {
        assert_eq!(
            budget[term]["relative"].as_f64(),
            Some(0.0),
            "{term}: {budget}"
        );
    }
    let bar = report["mu_error"][0].as_f64().unwrap();
    assert_eq!(report["mu_error"].as_array().map(Vec::len), Some(1));
    assert!(spatial != 0.0);
    assert!(
        (bar - (spatial * mu_ms).abs()).abs() <= 1e-12 * bar,
        "bar {bar:e}, budget {spatial:e} × μ {mu_ms:e}"
    );
    assert_eq!(report["error"]["sources"][0]["source"], "spatial");
    assert_eq!(
        report["error"]["sources"][0]["share"][0].as_f64(),
        Some(1.0)
    );

    // Run again: every point is kept, nothing is solved, the result is the same.
    let o = multiscale(&out, "multiscale/one_scale.toml");
    assert_success(&o, "rubberfric multiscale one_scale.toml, again");
    let again = read_json(&out.join("multiscale.json"));
    assert_eq!(again["mu"][0].as_f64(), Some(mu_ms));
    assert_eq!(again["scales"][0]["runs"].as_u64(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("done (mu = "), "{}", text(&o));
    assert!(text(&o).contains("kept from"), "{}", text(&o));
}

#[test]
fn bad_multiscale_scenes_name_the_field() {
    let template = std::fs::read_to_string(scene_path("multiscale/one_scale.toml")).unwrap();
    let head = template.split("[multiscale]").next().unwrap().to_string();
    let cases = [
        ("", "multiscale: missing"),
        (
            "[multiscale]\npressure = 1.0\nvelocities = [16.0, 1.0]\nharmonics = [{ wavelength = 1.0, amplitude = 0.005 }]",
            "multiscale.velocities",
        ),
        (
            "[multiscale]\npressure = 1.0\nvelocities = [16.0]\nharmonics = [{ wavelength = -1.0, amplitude = 0.005 }]",
            "multiscale.harmonics[0].wavelength",
        ),
        (
            "[multiscale]\npressure = 1.0\nvelocities = [16.0]\nharmonics = [{ wavelength = 1.0, amplitude = 0.4 }]",
            "in the RVE of scale 1",
        ),
        (
            "[multiscale]\npressure = 1.0\nvelocities = [16.0]\n[roughness]\ntype = \"self_affine\"\nhurst = 0.8\n\
             roll_off_wavenumber = 6.0\ncut_off_wavenumber = 60.0\nrms_height = 0.01",
            "multiscale.wavelength_ratio",
        ),
        (
            "[multiscale]\npressure = 1.0\nvelocities = [16.0]\nwavelength_ratio = 3.0\n[roughness]\n\
             type = \"self_affine\"\nhurst = 0.8\nroll_off_wavenumber = 6.0\ncut_off_wavenumber = 3.0\nrms_height = 0.01",
            "roughness.cut_off_wavenumber",
        ),
        (
            "[multiscale]\npressure = 1.0\nvelocities = [16.0]\nwavelength_ratio = 3.0\n[roughness]\n\
             type = \"self_affine\"\nhurst = -0.8\nroll_off_wavenumber = 6.0\ncut_off_wavenumber = 60.0\nrms_height = 0.01",
            "roughness.hurst",
        ),
        (
            "[multiscale]\npressure = 1.0\nvelocities = [16.0]\nwavelength_ratio = 3.0\n[roughness]\n\
             type = \"profile\"\nfile = \"no-such-profile.csv\"",
            "roughness.file",
        ),
    ];
    for (k, (section, expected)) in cases.iter().enumerate() {
        let dir = scratch(&format!("multiscale-bad-{k}"));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("scene.toml");
        std::fs::write(&file, format!("{head}{section}\n")).unwrap();
        let o = run(&[
            "multiscale",
            file.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ]);
        assert!(!o.status.success(), "case {k} succeeded");
        let t = text(&o);
        assert!(
            t.contains(expected),
            "case {k}: expected `{expected}` in\n{t}"
        );
        assert!(!t.contains("panicked"), "case {k} panicked:\n{t}");
    }
}

#[test]
fn three_scales_in_full_contact_add_up_to_the_sum_of_the_linear_predictions() {
    // Wavelengths 1, 1/3, 1/9 at h/λ = 0.002, p0 = G∞, ωτ = 1, 3, 9: the recursion's μ against
    // Σ (k_i h_i)² Im E*(k_i v)/(4 p0) (docs/theory.md §19).
    let out = scratch("multiscale-three");
    let o = multiscale(&out, "multiscale/linear_three_scales.toml");
    assert_success(&o, "rubberfric multiscale linear_three_scales.toml");
    let report = read_json(&out.join("multiscale.json"));
    let mu = report["mu"][0].as_f64().unwrap();
    let sum = report["mu_linear_sum"][0].as_f64().unwrap();
    // μ·p is nearly constant over each table (full contact): the monotone cubic of μ·p meets
    // the tolerance at the first midpoints, 4 pressures become 7 and the refinement stops.
    let pressures: Vec<usize> = (0..3)
        .map(|k| report["scales"][k]["pressures"].as_array().unwrap().len())
        .collect();
    assert_eq!(pressures, [7, 7, 1], "{report}");
    for k in 0..2 {
        assert_eq!(report["scales"][k]["refinement_rounds"].as_u64(), Some(1));
        assert_eq!(
            report["scales"][k]["table_tolerance_met"].as_bool(),
            Some(true)
        );
    }
    assert!(
        (mu / sum - 1.0).abs() < 0.02,
        "recursion μ = {mu:e}, sum of the linear predictions {sum:e} ({:+.3} %)",
        100.0 * (mu / sum - 1.0)
    );
    // Every scale's frictional runs stay inside the table they use, and every contact patch
    // (full contact) spans three finer wavelengths: no warning.
    assert_eq!(
        report["warnings"].as_array().map(Vec::len),
        Some(0),
        "{report}"
    );
    assert_eq!(report["separation"].as_array().map(Vec::len), Some(0));
    let total: f64 = report["contributions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c[0].as_f64().unwrap())
        .sum();
    assert!(
        (total - mu).abs() <= 1e-12 * mu,
        "shares {total:e} vs μ {mu:e}"
    );
}

#[test]
fn the_sensitivity_to_the_finer_table_is_the_exact_one_of_the_linear_regime() {
    // Two scales in linear full contact: μ = Σ_i (k_i h_i)² Im E*(k_i v)/(4 p0), so scaling the
    // finer amplitude by √(1 + ε) scales its table by 1 + ε and moves μ by ε times its share,
    // (k_1 h_1)² Im E*(k_1 v)/(4 p0) — the change of the linear sum.
    let eps: f64 = 0.1;
    let base_out = scratch("multiscale-sensitivity-base");
    let o = multiscale(&base_out, "multiscale/linear_two_scales.toml");
    assert_success(&o, "rubberfric multiscale linear_two_scales.toml");
    let base = read_json(&base_out.join("multiscale.json"));

    let text_of = std::fs::read_to_string(scene_path("multiscale/linear_two_scales.toml")).unwrap();
    let fine = "amplitude = 6.666666666666667e-4 }";
    assert!(text_of.contains(fine));
    let scaled = format!(
        "amplitude = {:e} }}",
        6.666666666666667e-4 * (1.0 + eps).sqrt()
    );
    let dir = scratch("multiscale-sensitivity-perturbed");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("scene.toml");
    std::fs::write(&file, text_of.replace(fine, &scaled)).unwrap();
    let o = run(&[
        "multiscale",
        file.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_success(&o, "rubberfric multiscale, finer amplitude scaled");
    let perturbed = read_json(&dir.join("out").join("multiscale.json"));

    let f = |r: &serde_json::Value, key: &str| r[key][0].as_f64().unwrap();
    let exact = (f(&perturbed, "mu_linear_sum") - f(&base, "mu_linear_sum")) / eps;
    let actual = (f(&perturbed, "mu") - f(&base, "mu")) / eps;
    let predicted = base["error"]["sensitivity"][0][0].as_f64().unwrap();
    assert!(
        (predicted / exact - 1.0).abs() < 0.01,
        "propagated ∂μ/∂ln μ_1 = {predicted:e}, exact {exact:e}"
    );
    assert!(
        (predicted / actual - 1.0).abs() < 0.005,
        "propagated ∂μ/∂ln μ_1 = {predicted:e}, two recursions {actual:e}"
    );
    // The coarse scale keeps its own hysteresis: the sensitivity is below μ.
    assert!(predicted < 0.5 * f(&base, "mu"));
}

#[test]
fn a_coarse_contact_narrower_than_a_fine_wavelength_is_not_separated() {
    let out = scratch("multiscale-separation");
    let o = multiscale(&out, "multiscale/no_separation.toml");
    assert_success(&o, "rubberfric multiscale no_separation.toml");
    let t = text(&o);
    assert!(
        t.contains("warning: scale 2: no scale separation"),
        "no separation warning:\n{t}"
    );
    let report = read_json(&out.join("multiscale.json"));
    let issues = report["separation"].as_array().unwrap();
    let patch = issues
        .iter()
        .find(|i| i["check"] == "patch_width")
        .unwrap_or_else(|| panic!("no patch_width issue: {report}"));
    assert_eq!(patch["scale"].as_u64(), Some(2));
    // The coarse contact patch, fraction × λ_2, is narrower than one λ_1.
    let width = patch["worst"][0].as_f64().unwrap();
    let fraction = report["scales"][1]["points"][0]["contact_fraction"]
        .as_f64()
        .unwrap();
    assert!(width < 1.0, "{patch}");
    assert!(
        (width - fraction * 1.0 / 0.5).abs() < 1e-12,
        "{width} vs {fraction}"
    );
    assert!(patch["message"].as_str().unwrap().contains("separation"));
    assert!(report["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("separation")));
}
