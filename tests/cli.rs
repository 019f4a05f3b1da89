//! The command line through the binary: `validate` reports every file, PETSc's `-help` prints
//! the solver's options and runs nothing, `--help` documents the PETSc pass-through.

mod support;

use support::*;

/// A bad file between two good ones: both good files are reported valid, the bad one with its
/// error, and the exit is non-zero.
#[test]
fn validate_reports_every_file() {
    let good_a = scene_path("good/elastic_flat_2d.toml");
    let bad = scene_path("bad/endless_cutbacks.toml");
    let good_b = scene_path("good/ridges_3d.toml");
    let o = run(&[
        "validate",
        good_a.to_str().unwrap(),
        bad.to_str().unwrap(),
        good_b.to_str().unwrap(),
    ]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    for good in [&good_a, &good_b] {
        assert!(log.contains(&format!("{}: valid", good.display())), "{log}");
    }
    assert!(
        log.contains("endless_cutbacks.toml:") && log.contains("loading.max_cutbacks"),
        "{log}"
    );
    assert!(log.contains("1 of the 3 scene files are invalid"), "{log}");
}

/// `-help` after the scene: PETSc lists the options of the scene's solver objects, and the run
/// neither runs nor creates its output folder.
#[test]
fn petsc_help_prints_the_solver_options_and_runs_nothing() {
    let out = scratch("cli-help").join("out");
    let scene =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/friction-table/scene.toml");
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-help",
    ]);
    let log = text(&o);
    assert_success(&o, "run -help");
    assert!(
        log.contains("-snes_type") && log.contains("-ksp_type"),
        "{log}"
    );
    assert!(log.contains("nothing was run"), "{log}");
    assert!(!log.contains("pressure phase"), "a step ran: {log}");
    assert!(!out.exists(), "-help created the output folder");
}

#[test]
fn help_documents_the_petsc_pass_through() {
    let o = run(&["--help"]);
    let log = text(&o);
    assert_success(&o, "--help");
    assert!(log.contains("PETSc options go after `--`"), "{log}");
    assert!(
        log.contains("-help") && log.contains("exits without running"),
        "{log}"
    );
    assert!(log.contains("table"), "the table command is listed: {log}");
}

/// `result.json` says where it comes from (schema version, version, command line, PETSc
/// options, the resolved scene) and lists the run's files, each of which exists;
/// `timeseries.csv` writes integers as integers and the phase as a word.
#[test]
fn results_describe_themselves() {
    let dir = scratch("cli-self-describing");
    let out = dir.join("out");
    let base =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/friction-table/scene.toml");
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        with_sets(
            &std::fs::read_to_string(&base).unwrap(),
            &[("output.vtk_every", Set::I(30))],
            "friction-table scene",
        ),
    )
    .unwrap();
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        // A short run keeps a checkpoint only when asked.
        "--checkpoint-every",
        "32",
        "--",
        "-snes_rtol",
        "1e-9",
    ]);
    assert_success(&o, "run");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(r["schema_version"], 2);
    let p = &r["provenance"];
    assert_eq!(p["rubberfric_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(
        p["petsc_options"],
        serde_json::json!(["-snes_rtol", "1e-9"])
    );
    assert_eq!(p["scene_file"], scene.to_str().unwrap());
    assert_eq!(p["scene_petsc_options"], "-ksp_type preonly -pc_type lu");
    let line: Vec<&str> = p["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    assert_eq!(&line[1..3], ["run", scene.to_str().unwrap()]);
    assert_eq!(r["scene"]["format"], "rubberfric resolved scene");
    assert_eq!(r["scene"]["scene"]["loading"]["steps_per_period"], 32);
    let files: Vec<&str> = r["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    // The result files, then the VTK frames and the checkpoint the run left.
    assert_eq!(
        files[..5],
        [
            "result.json",
            "timeseries.csv",
            "mu.svg",
            "mu.png",
            "contact_profile.csv"
        ]
    );
    assert!(
        files.contains(&"vtk/rve.pvd") && files.contains(&"checkpoint/latest"),
        "{files:?}"
    );
    assert!(
        files[5..]
            .iter()
            .all(|f| f.starts_with("vtk/") || f.starts_with("checkpoint/")),
        "{files:?}"
    );
    let series = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    // Column names without the unit a header carries ("F_N [MPa*mm]").
    let col = |k: &str| {
        header
            .iter()
            .position(|h| h.split(" [").next() == Some(k))
            .unwrap()
    };
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // The header names the units of the scene's [units] (the default MPa, mm, s; 2D forces
    // per unit depth).
    assert_eq!(
        &header[..4],
        ["t [s]", "mu", "F_N [MPa*mm]", "F_T [MPa*mm]"]
    );
    // Each VTK file carries its time, the one the .pvd gives it; each rubber frame (part 0) has
    // its rigid surface (part 1) at the same time, and the rubber's face lies on the surface.
    // The mortar constraint holds in the weighted sense: between nodes, samples of the face on
    // this coarse mesh (12 elements per λ) dip up to 5 % of the amplitude below the surface, and
    // a surface drawn with the opposite shift would cut 40 % into the face. No sample more than
    // 10 % below, some within 5 %.
    let pvd = std::fs::read_to_string(out.join("vtk/rve.pvd")).unwrap();
    let frames: Vec<(f64, String, String)> = pvd
        .lines()
        .filter_map(|l| {
            let field = |key: &str| Some(l.split(key).nth(1)?.split('"').next()?.to_string());
            Some((
                field("timestep=\"")?.parse().ok()?,
                field("part=\"")?,
                field("file=\"")?,
            ))
        })
        .collect();
    let rubber: Vec<&(f64, String, String)> = frames.iter().filter(|f| f.1 == "0").collect();
    let surface: Vec<&(f64, String, String)> = frames.iter().filter(|f| f.1 == "1").collect();
    assert!(rubber.len() >= 2 && rubber.len() == surface.len(), "{pvd}");
    let amplitude = 0.05;
    for (r, s) in rubber.iter().zip(&surface) {
        assert_eq!(r.0, s.0, "{pvd}");
        let arrays = |f: &str| vtk_arrays(&std::fs::read(out.join("vtk").join(f)).unwrap());
        let get = |a: &[(String, Vec<f64>)], name: &str| {
            a.iter()
                .find(|x| x.0 == name)
                .unwrap_or_else(|| panic!("no {name}"))
                .1
                .clone()
        };
        let (ra, sa) = (arrays(&r.2), arrays(&s.2));
        assert_eq!(get(&ra, "TimeValue"), vec![r.0], "{}", r.2);
        assert_eq!(get(&sa, "TimeValue"), vec![s.0], "{}", s.2);
        assert_eq!(get(&ra, "displacement").len(), get(&ra, "Points").len());
        // The points are the reference positions, the displacement takes them to the deformed
        // RVE: the bottom row of points (the contact face) is the straight reference face, and
        // its displacement follows the surface (it varies along x).
        {
            let (pts, disp) = (get(&ra, "Points"), get(&ra, "displacement"));
            let row = pts
                .chunks(3)
                .collect::<Vec<_>>()
                .windows(2)
                .position(|w| w[1][0] < w[0][0])
                .unwrap()
                + 1;
            let y0 = pts[1];
            assert!(
                (0..row).all(|i| (pts[3 * i + 1] - y0).abs() < 1e-12),
                "{}: the points of the face are not on one line (deformed points?)",
                r.2
            );
            let uy: Vec<f64> = (0..row).map(|i| disp[3 * i + 1]).collect();
            let spread = uy.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - uy.iter().cloned().fold(f64::INFINITY, f64::min);
            assert!(spread > 0.0, "{}: the face's displacement is uniform", r.2);
        }
        // Cell fields: J near 1 (K/G∞ = 100), symmetric Cauchy stresses, and the top row of
        // cells carries the contact forces of the step (per unit depth on L = 1): mean σ_yy = −F_N,
        // mean σ_xy = −F_T.
        let jac = get(&ra, "J");
        let sigma = get(&ra, "cauchy_stress");
        assert_eq!(sigma.len(), 9 * jac.len());
        assert!(
            jac.iter().all(|j| (j - 1.0).abs() < 0.05),
            "J outside 1 ± 0.05"
        );
        assert!(sigma
            .chunks(9)
            .all(|c| (c[1] - c[3]).abs() < 1e-12 && (c[2] - c[6]).abs() < 1e-12));
        let step: usize =
            r.2.trim_start_matches("step_")
                .trim_end_matches(".vts")
                .parse()
                .unwrap();
        let forces = &rows[step - 1];
        let (f_n, f_t): (f64, f64) = (
            forces[col("F_N")].parse().unwrap(),
            forces[col("F_T")].parse().unwrap(),
        );
        let xs: Vec<f64> = get(&ra, "Points").chunks(3).map(|p| p[0]).collect();
        let cells_x = xs.windows(2).position(|w| w[1] < w[0]).unwrap();
        let top: Vec<&[f64]> = sigma.chunks(9).rev().take(cells_x).collect();
        let mean = |k: usize| top.iter().map(|c| c[k]).sum::<f64>() / cells_x as f64;
        assert!(
            (mean(4) + f_n).abs() < 2e-3 * f_n,
            "{}: top σ_yy {} against F_N {f_n}",
            r.2,
            mean(4)
        );
        assert!(
            (mean(1) + f_t).abs() < 1e-2 * f_t.abs(),
            "{}: top σ_xy {} against F_T {f_t}",
            r.2,
            mean(1)
        );
        // The contact pressure on the face (the bottom row of points) integrates to F_N (up to
        // the trapezoidal rule on the samples and the face's slope), and is 0 off the face.
        let pressure = get(&ra, "contact_pressure");
        // The points are the reference positions (the deformed face is them plus the
        // displacement).
        let reference = get(&ra, "Points");
        let (face_p, face_x): (Vec<f64>, Vec<f64>) = (0..cells_x + 1)
            .map(|i| (pressure[i], reference[3 * i]))
            .unzip();
        let integral: f64 = (1..face_p.len())
            .map(|i| 0.5 * (face_p[i] + face_p[i - 1]) * (face_x[i] - face_x[i - 1]))
            .sum();
        assert!(
            (integral - f_n).abs() < 0.03 * f_n,
            "{}: ∫p dx = {integral} against F_N = {f_n}",
            r.2
        );
        assert!(face_p.iter().all(|&p| p > -1e-9) && face_p.iter().any(|&p| p > 0.0));
        assert!(pressure[cells_x + 1..].iter().all(|&p| p == 0.0));
        // The surface as a polyline y(x), ascending in x.
        let sp = get(&sa, "Points");
        let line: Vec<(f64, f64)> = sp.chunks(3).map(|p| (p[0], p[1])).collect();
        let height = |x: f64| {
            let i = line.partition_point(|p| p.0 <= x).clamp(1, line.len() - 1);
            let ((x0, y0), (x1, y1)) = (line[i - 1], line[i]);
            y0 + (y1 - y0) * (x - x0) / (x1 - x0)
        };
        // The rubber's lowest sample row is its contact face, deformed: points + displacement.
        let displacement = get(&ra, "displacement");
        let points: Vec<f64> = get(&ra, "Points")
            .iter()
            .zip(&displacement)
            .map(|(x, u)| x + u)
            .collect();
        let xs: Vec<f64> = points.chunks(3).map(|p| p[0]).collect();
        let row = xs.windows(2).position(|w| w[1] < w[0]).unwrap() + 1;
        let face: Vec<(f64, f64)> = points.chunks(3).take(row).map(|p| (p[0], p[1])).collect();
        let gaps: Vec<f64> = face.iter().map(|&(x, y)| y - height(x)).collect();
        let min = gaps.iter().cloned().fold(f64::INFINITY, f64::min);
        let touching = gaps.iter().filter(|g| g.abs() < 5e-2 * amplitude).count();
        assert!(
            min > -0.1 * amplitude,
            "{}: the face is {min:e} below the surface",
            r.2
        );
        assert!(
            touching > 0,
            "{}: no sample of the face touches the surface ({min:e})",
            r.2
        );
    }
    for (k, row) in rows.iter().enumerate() {
        assert!(
            row[col("newton_iterations")].parse::<u32>().is_ok(),
            "{row:?}"
        );
        assert!(
            ["pressure", "sliding"].contains(&row[col("phase")]),
            "{row:?}"
        );
        assert_eq!(row[col("step")], (k + 1).to_string());
    }
    assert_eq!(rows[0][col("phase")], "pressure");
    assert_eq!(rows.last().unwrap()[col("phase")], "sliding");
}
