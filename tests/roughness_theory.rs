//! The `[roughness]` section end to end: the committed realistic scene (scenes/multiscale/
//! tread.toml) and `rubberfric theory` on good and bad spectra and profiles.

mod support;

use std::path::{Path, PathBuf};

use rubberfric::roughness::Spectrum;
use rubberfric::scene::Scene;
use rubberfric::theory::scene::TheoryScene;

fn tread() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/multiscale/tread.toml")
}

/// The scene text without the sections the plain scene format does not know.
fn plain_part(text: &str) -> String {
    let mut value: toml::Table = toml::from_str(text).unwrap();
    value.remove("roughness");
    value.remove("multiscale");
    toml::to_string(&value).unwrap()
}

#[test]
fn the_tread_scene_is_the_realistic_case_of_the_recursion() {
    let text = std::fs::read_to_string(tread()).unwrap();
    // The plain-scene part is a valid steady scene.
    let scene = Scene::from_str(&plain_part(&text), "tread.toml (plain part)").unwrap();
    assert_eq!(scene.loading.method.name(), "steady");
    let g_inf = scene.material.shear_modulus();
    assert!(scene.material.branches().len() >= 6);
    assert!(scene.material.instantaneous_shear_modulus() / g_inf >= 100.0);
    let k = scene.material.bulk_modulus() / g_inf;
    assert!((100.0..=1000.0).contains(&k));
    // The roughness: H = 0.8, two decades of wavelength, at least 4 scales of moderate slope.
    let t = TheoryScene::from_file(&tread()).unwrap();
    let Spectrum::SelfAffine(s) = &t.spectrum else {
        panic!("a self-affine spectrum")
    };
    assert_eq!(s.hurst, 0.8);
    assert!(s.cut_off / s.lowest >= 100.0 * (1.0 - 1e-12));
    let ratio = t.multiscale.wavelength_ratio.unwrap();
    let scales = t.spectrum.scales(ratio).unwrap();
    assert!(scales.len() >= 4);
    for sc in &scales {
        let slope = sc.amplitude / sc.wavelength;
        assert!(slope > 0.005 && slope < 0.05, "h/λ = {slope}");
    }
    // The RVE of the scene is the coarsest scale's (the recursion overwrites it per scale).
    let coarsest = scales.last().unwrap();
    assert!((scene.geometry.wavelength / coarsest.wavelength - 1.0).abs() < 1e-11);
    let Some(amplitude) = rubberfric::rve::spec::surface_harmonics(&scene).map(|h| h[0].1) else {
        panic!("a sinusoid")
    };
    assert!((amplitude / coarsest.amplitude - 1.0).abs() < 1e-11);
    let velocities = t.multiscale.velocities.clone().unwrap();
    assert!(velocities.last().unwrap() / velocities[0] >= 1e6);
}

#[test]
fn theory_command_writes_the_curves_of_the_tread_scene() {
    let out = support::scratch("theory_tread");
    let o = support::run(&[
        "theory",
        tread().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    support::assert_success(&o, "rubberfric theory tread.toml");
    let csv = std::fs::read_to_string(out.join("theory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.split(" [").next() == Some(name))
            .unwrap()
    };
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 7, "the [multiscale] velocities");
    for r in &rows {
        let (p2, p1, full, kh) = (
            r[col("persson_2d")],
            r[col("persson_1d")],
            r[col("persson_1d_full_contact")],
            r[col("klueppel_heinrich")],
        );
        assert!(p2 > 0.0 && p1 > 0.0 && kh > 0.0);
        // Partial contact lowers the friction below the full-contact value.
        assert!(p1 < full);
        let area = r[col("contact_area_1d")];
        assert!(area > 0.0 && area < 1.0);
        // Klüppel–Heinrich with its upper cut-off inside the spectrum [2π/10, 2π/0.1] mm⁻¹.
        let q_max = r[col("cut_off_wavenumber_kh")];
        let (q_l, q_1) = (
            2.0 * std::f64::consts::PI / 10.0,
            2.0 * std::f64::consts::PI / 0.1,
        );
        assert!(q_max >= q_l * (1.0 - 1e-12) && q_max <= q_1 * (1.0 + 1e-12));
        assert!(kh < 1.0, "K–H μ = {kh}");
    }
    for f in [
        "theory_per_scale.csv",
        "scales.csv",
        "theory.svg",
        "theory_full_contact.svg",
        "theory_per_scale.svg",
        "theory.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The same with the grid given on the command line.
    let o = support::run(&[
        "theory",
        tread().to_str().unwrap(),
        "--pressure",
        "0.5",
        "--velocity",
        "1e-2:1e2:5",
        "--ratio",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    support::assert_success(&o, "rubberfric theory --pressure --velocity --ratio");
    let scales = std::fs::read_to_string(out.join("scales.csv")).unwrap();
    assert_eq!(
        scales.lines().count() - 1,
        7,
        "2 decades at ratio 2: 7 bands"
    );
}

/// The tread scene with `[roughness]` replaced by `roughness`, written into `dir`.
fn scene_with_roughness(dir: &Path, roughness: &str) -> PathBuf {
    let text = std::fs::read_to_string(tread()).unwrap();
    let cut = text.find("[roughness]").unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(&path, format!("{}{roughness}\n", &text[..cut])).unwrap();
    path
}

/// `rubberfric theory SCENE` at p = 0.2 and the given velocities, into `out`.
fn theory_at(scene: &Path, velocities: &str, out: &Path) -> std::process::Output {
    support::run(&[
        "theory",
        scene.to_str().unwrap(),
        "--pressure",
        "0.2",
        "--velocity",
        velocities,
        "--out",
        out.to_str().unwrap(),
    ])
}

fn theory_fails(dir: &Path, roughness: &str, expected: &[&str]) {
    let scene = scene_with_roughness(dir, roughness);
    let o = theory_at(&scene, "1", &dir.join("out"));
    let text = support::text(&o);
    assert!(!o.status.success(), "{roughness}: succeeded:\n{text}");
    assert!(!text.contains("panicked"), "{text}");
    for e in expected {
        assert!(text.contains(e), "{roughness}: `{e}` missing from:\n{text}");
    }
}

#[test]
fn bad_spectra_and_profiles_stop_theory_with_named_errors() {
    let dir = support::scratch("theory_bad");
    let affine = |body: &str| format!("[roughness]\ntype = \"self_affine\"\n{body}");
    theory_fails(
        &dir,
        &affine(
            "hurst = 0.8\nroll_off_wavenumber = 10.0\ncut_off_wavenumber = 5.0\nrms_height = 0.01",
        ),
        &["roughness.cut_off_wavenumber", "q0 <= q1"],
    );
    theory_fails(
        &dir,
        &affine(
            "hurst = -0.5\nroll_off_wavenumber = 1.0\ncut_off_wavenumber = 50.0\nrms_height = 0.01",
        ),
        &["roughness.hurst = -0.5", "0 < H <= 1"],
    );
    theory_fails(
        &dir,
        &affine("hurst = 0.8\nroll_off_wavenumber = 1.0\nlowest_wavenumber = 2.0\ncut_off_wavenumber = 50.0\nrms_height = 0.01"),
        &["roughness.lowest_wavenumber", "qL <= q0"],
    );
    theory_fails(
        &dir,
        &affine("hurst = 0.8\nroll_off_wavenumber = 1.0\ncut_off_wavenumber = 50.0"),
        &["rms_height", "c_q0"],
    );
    theory_fails(
        &dir,
        &affine("hurst = 0.8\nroll_off_wavenumber = 1.0\ncut_off_wavenumber = 50.0\nrms_height = 0.01\nc_q0 = 1e-3"),
        &["both given"],
    );
    // Profiles.
    let write = |name: &str, rows: usize, nan_at: Option<usize>| {
        let mut s = String::from("x,z\n");
        for j in 0..rows {
            let x = 0.01 * j as f64;
            let z = if nan_at == Some(j) {
                "NaN".to_string()
            } else {
                format!("{}", 0.01 * (2.0 * std::f64::consts::PI * 7.0 * x).sin())
            };
            s.push_str(&format!("{x},{z}\n"));
        }
        std::fs::write(dir.join(name), s).unwrap();
    };
    write("nan.csv", 64, Some(20));
    theory_fails(
        &dir,
        "[roughness]\ntype = \"profile\"\nfile = \"nan.csv\"",
        &["nan.csv:22", "NaN"],
    );
    write("few.csv", 10, None);
    theory_fails(
        &dir,
        "[roughness]\ntype = \"profile\"\nfile = \"few.csv\"",
        &["few.csv", "10 points", "at least 16"],
    );
    theory_fails(
        &dir,
        "[roughness]\ntype = \"profile\"\nfile = \"absent.csv\"",
        &["absent.csv", "cannot read"],
    );
    // A good profile runs (its file relative to the scene's folder).
    write("good.csv", 256, None);
    theory_fails(
        &dir,
        "[roughness]\ntype = \"profile\"\nfile = \"good.csv\"\ndetrend = \"linear\"",
        &[
            "[roughness]",
            "unknown variant `linear`",
            "`line` or `mean`",
        ],
    );
    for (keys, out) in [
        ("", "good"),
        ("detrend = \"mean\"\nwindow = \"none\"", "good_mean"),
    ] {
        let scene = scene_with_roughness(
            &dir,
            &format!("[roughness]\ntype = \"profile\"\nfile = \"good.csv\"\n{keys}"),
        );
        let o = theory_at(&scene, "1,10", &dir.join(out));
        support::assert_success(&o, &format!("theory on a profile ({keys})"));
    }
}
