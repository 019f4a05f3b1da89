//! No NaN or inf in what the commands write or print: numbers a run cannot give are empty CSV
//! cells, `null` in JSON or a word saying why; units in the CSV headers; integers as integers;
//! one progress line per phase of a steady run.

mod support;

use std::path::Path;

use support::*;

/// Every file below `dir` (text files only) without `NaN` or `inf` as a value.
fn assert_no_non_finite(dir: &Path) {
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let Ok(text) = std::fs::read_to_string(&p) else {
                continue;
            };
            for (i, line) in text.lines().enumerate() {
                // Values are separated by these; `G_inf` or `int_0^inf` are words, not values.
                let non_finite = line
                    .split(|c: char| c.is_whitespace() || ",:;=()[]{}\"'".contains(c))
                    .any(|w| {
                        let w = w.trim_start_matches(['-', '+']).to_ascii_lowercase();
                        w == "nan" || w == "inf" || w == "infinity"
                    });
                assert!(!non_finite, "{}:{}: {line}", p.display(), i + 1);
            }
        }
    }
}

#[test]
fn a_steady_sweep_and_its_tables_hold_no_nan() {
    let dir = scratch("finite-steady-sweep");
    let out = dir.join("sweep");
    let o = run(&[
        "sweep",
        "--set",
        "loading.method=steady",
        "--set",
        "discretization.elements_per_wavelength=8",
        "--set",
        "discretization.elements_height=4",
        "--set",
        "solver.petsc_options=-pc_type lu",
        "--pressure",
        "0.3,0.5",
        "--velocity",
        "5,15",
        "--out",
        out.to_str().unwrap(),
    ]);
    let log = text(&o);
    assert_success(&o, "steady sweep");
    assert!(!log.contains("± ?"), "{log}");
    assert!(log.contains("no transient uncertainty"), "{log}");
    // One line per surface position, each named by where it is.
    let positions: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("steady: surface position"))
        .collect();
    assert!(!positions.is_empty(), "{log}");
    assert!(
        !log.contains("surface position 100.0 %"),
        "positions shown as percentages: {log}"
    );
    let o = run(&["table", out.to_str().unwrap()]);
    let log = text(&o);
    assert_success(&o, "table");
    assert!(
        log.contains("moose_mu_uncertainty.csv is not written"),
        "the missing file is not named: {log}"
    );
    assert!(!out.join("table/moose_mu_uncertainty.csv").exists());
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("pressure [MPa],velocity [mm/s],") && header.contains("wall_s [s]"),
        "{header}"
    );
    assert_no_non_finite(&out);
    // The library reads the table with its unknown uncertainties back.
    let t =
        rubberfric::contact::FrictionTable::read(&out.join("table/friction_table.csv")).unwrap();
    assert!(t.uncertainty.iter().all(|u| u.is_nan()));
    // And a resumed sweep reads its sweep.csv with empty cells back.
    let o = run(&["sweep", "--resume", "--out", out.to_str().unwrap()]);
    assert_success(&o, "sweep --resume");
    assert!(text(&o).contains("kept from sweep.csv"), "{}", text(&o));
}

#[test]
fn a_flat_surface_names_its_penetration_without_an_amplitude() {
    let dir = scratch("finite-flat");
    let out = dir.join("out");
    let scene = scene_path("good/elastic_flat_2d.toml");
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--set",
        "contact.enforcement=augmented_lagrangian",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_success(&o, "flat run");
    let r = read_json(&out.join("result.json"));
    let how = r["error_budget"]["contact"]["how"]
        .as_str()
        .unwrap_or("")
        .to_string();
    assert!(how.contains("a flat surface has no amplitude"), "{how}");
    assert_no_non_finite(&out);
}

#[test]
fn theory_tables_have_units_and_integer_scales() {
    let dir = scratch("finite-theory");
    let out = dir.join("theory");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/multiscale/tread.toml");
    let o = run(&[
        "theory",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_success(&o, "theory");
    let scales = std::fs::read_to_string(out.join("scales.csv")).unwrap();
    let mut lines = scales.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("scale,wavelength ["), "{header}");
    assert!(header.contains("q_lo [1/"), "{header}");
    assert_eq!(
        lines.next().unwrap().split(',').next(),
        Some("0"),
        "{scales}"
    );
    let theory = std::fs::read_to_string(out.join("theory.csv")).unwrap();
    assert!(theory.starts_with("velocity ["), "{theory}");
    assert_no_non_finite(&out);
}

/// `prony-fit` of data at one temperature: `master_curve.csv` leaves the temperature cells
/// empty (they were `NaN`), and no file it writes holds NaN or inf; the plots come as SVG and
/// PNG.
#[test]
fn a_single_temperature_fit_writes_no_nan() {
    let out = scratch("outputs-finite-prony");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dma/synthetic_master.csv");
    let o = run(&[
        "prony-fit",
        data.to_str().unwrap(),
        "--per-decade",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_success(&o, "prony-fit");
    let curve = std::fs::read_to_string(out.join("master_curve.csv")).unwrap();
    let second = curve.lines().nth(1).unwrap();
    assert_eq!(second.split(',').nth(1), Some(""), "{second}");
    assert_no_non_finite(&out);
    for f in ["moduli", "tan_delta"] {
        assert!(out.join(format!("{f}.svg")).exists());
        assert_eq!(
            &std::fs::read(out.join(format!("{f}.png"))).unwrap()[..4],
            b"\x89PNG"
        );
    }
}
