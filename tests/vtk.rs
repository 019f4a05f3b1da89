//! VTK snapshots through the binary: on two ranks every rank writes the piece of its elements
//! and the first rank a `.pvts` master; the pieces, put together by their extents, are the
//! serial frame (points, displacement, cell fields J and Cauchy stress), and the `.pvd` names
//! the masters and the rigid surface at each time. Over a steady period the dissipation-rate
//! field integrates to the work of friction.

mod support;

use std::path::Path;

use support::*;

/// `(lo, hi)` of an `Extent="x0 x1 y0 y1 z0 z1"` attribute.
fn extent(text: &str) -> ([usize; 3], [usize; 3]) {
    let v: Vec<usize> = text
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    ([v[0], v[2], v[4]], [v[1], v[3], v[5]])
}

fn attribute(element: &str, key: &str) -> String {
    element
        .split(&format!("{key}=\""))
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .to_string()
}

fn array(arrays: &[(String, Vec<f64>)], name: &str) -> Vec<f64> {
    arrays
        .iter()
        .find(|a| a.0 == name)
        .unwrap_or_else(|| panic!("no {name}"))
        .1
        .clone()
}

/// The arrays of a `.pvts` master put together from its pieces: point arrays on the whole
/// grid, cell arrays on the whole grid of cells; a point two pieces share must agree.
fn assemble(master: &Path) -> Vec<(String, Vec<f64>)> {
    let text = std::fs::read_to_string(master).unwrap();
    let (_, whole_hi) = extent(&attribute(&text, "WholeExtent"));
    let np = whole_hi.map(|h| h + 1);
    let nc = whole_hi.map(|h| h.max(1));
    let mut out: Vec<(String, Vec<f64>, Vec<bool>)> = Vec::new();
    for piece in text.split("<Piece ").skip(1) {
        let (lo, hi) = extent(&attribute(piece, "Extent"));
        let source = attribute(piece, "Source");
        let arrays = vtk_arrays(&std::fs::read(master.parent().unwrap().join(&source)).unwrap());
        for (name, values) in arrays.iter().filter(|a| a.0 != "TimeValue") {
            // Point arrays have a tuple per point of the piece, cell arrays one per cell.
            let cell = ["J", "cauchy_stress", "dissipation_rate"].contains(&name.as_str());
            let (count, span) = if cell {
                (nc, [0, 1, 2].map(|d| (hi[d] - lo[d]).max(1)))
            } else {
                (np, [0, 1, 2].map(|d| hi[d] - lo[d] + 1))
            };
            let tuples = span.iter().product::<usize>();
            let components = values.len() / tuples;
            let total = count.iter().product::<usize>() * components;
            if !out.iter().any(|o| &o.0 == name) {
                out.push((name.clone(), vec![0.0; total], vec![false; total]));
            }
            let slot = out.iter_mut().find(|o| &o.0 == name).unwrap();
            let mut t = 0;
            for k in 0..span[2] {
                for j in 0..span[1] {
                    for i in 0..span[0] {
                        let g = (lo[0] + i) + count[0] * ((lo[1] + j) + count[1] * (lo[2] + k));
                        for c in 0..components {
                            let (at, v) = (g * components + c, values[t * components + c]);
                            if slot.2[at] {
                                assert!(
                                    (slot.1[at] - v).abs() <= 1e-12 * v.abs().max(1e-300),
                                    "{name}: pieces disagree at a shared point"
                                );
                            }
                            slot.1[at] = v;
                            slot.2[at] = true;
                        }
                        t += 1;
                    }
                }
            }
        }
    }
    out.into_iter()
        .map(|(name, values, set)| {
            assert!(
                set.iter().all(|&s| s),
                "{name}: the pieces leave part of the grid empty"
            );
            (name, values)
        })
        .collect()
}

/// Asserts that the arrays `names` of the frame put together from pieces (`whole`) equal those
/// of the serial frame (`reference`) to 1e-9 of their largest entry.
fn assert_same_frame(
    whole: &[(String, Vec<f64>)],
    reference: &[(String, Vec<f64>)],
    names: &[&str],
) {
    for &name in names {
        let (a, b) = (array(whole, name), array(reference, name));
        assert_eq!(a.len(), b.len(), "{name}");
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = a
            .iter()
            .zip(&b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        eprintln!("{name} within {:.1e} of the serial frame", worst / scale);
        assert!(
            worst <= 1e-9 * scale,
            "{name}: pieces differ from the serial frame by {worst:e} (scale {scale:e})"
        );
    }
}

/// Runs `scene` in `dir` serially and on two ranks; returns the two output folders.
fn serial_and_two_ranks(dir: &Path, scene: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    let (serial, parallel) = (dir.join("serial"), dir.join("parallel"));
    let o = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        serial.to_str().unwrap(),
    ]);
    assert_success(&o, "serial run");
    let o = mpirun(
        2,
        &[
            "run",
            path.to_str().unwrap(),
            "--out",
            parallel.to_str().unwrap(),
        ],
    );
    assert_success(&o, "run on two ranks");
    (serial, parallel)
}

#[test]
fn two_ranks_write_pieces_that_form_the_serial_frame() {
    let dir = scratch("vtk-pieces");
    let scene = with_sets(
        &std::fs::read_to_string(scene_path("good/ridges_3d.toml")).unwrap(),
        &[
            ("loading.sliding_periods", Set::I(1)),
            ("output.vtk_every", Set::I(8)),
        ],
        "ridges_3d.toml",
    );
    let (serial, parallel) = serial_and_two_ranks(&dir, &scene);

    let pvd = std::fs::read_to_string(parallel.join("vtk/rve.pvd")).unwrap();
    for number in [8, 16] {
        let master = format!("step_{number:05}.pvts");
        assert!(
            pvd.contains(&format!("part=\"0\" file=\"{master}\"")),
            "{pvd}"
        );
        assert!(
            pvd.contains(&format!("part=\"1\" file=\"surface_{number:05}.vts\"")),
            "{pvd}"
        );
        for r in 0..2 {
            assert!(parallel
                .join(format!("vtk/step_{number:05}_r{r}.vts"))
                .exists());
        }
        let whole = assemble(&parallel.join("vtk").join(&master));
        let reference =
            vtk_arrays(&std::fs::read(serial.join(format!("vtk/step_{number:05}.vts"))).unwrap());
        // The iterative solver of this scene (GMRES + GAMG) may leave the two runs apart by its
        // tolerance; they agree to about 1e-12.
        assert_same_frame(
            &whole,
            &reference,
            &[
                "Points",
                "displacement",
                "contact_pressure",
                "J",
                "cauchy_stress",
                "dissipation_rate",
            ],
        );
    }
}

/// The final state of steady sliding solved directly (`loading.method = "steady"`) is a VTK
/// frame like a time step's: on two ranks one piece per rank and the master, with the rigid
/// surface beside it, together the serial frame.
#[test]
fn a_steady_run_on_two_ranks_writes_pieces_that_form_the_serial_frame() {
    let dir = scratch("vtk-steady-pieces");
    let scene = with_sets(
        &std::fs::read_to_string(scene_path("good/default_viscoelastic_2d.toml")).unwrap(),
        &[
            ("loading.method", Set::S("steady")),
            ("loading.steady_shifts", Set::I(2)),
            ("output.vtk_every", Set::I(1)),
        ],
        "default_viscoelastic_2d.toml",
    );
    let (serial, parallel) = serial_and_two_ranks(&dir, &scene);
    let pvd = std::fs::read_to_string(parallel.join("vtk/rve.pvd")).unwrap();
    let master = pvd
        .split("file=\"")
        .skip(1)
        .filter_map(|s| s.split('"').next())
        .find(|f| f.ends_with(".pvts"))
        .unwrap_or_else(|| panic!("no master frame in the collection:\n{pvd}"))
        .to_string();
    let number = master.trim_start_matches("step_").trim_end_matches(".pvts");
    assert!(
        pvd.contains(&format!("file=\"surface_{number}.vts\"")),
        "{pvd}"
    );
    for r in 0..2 {
        assert!(parallel
            .join(format!("vtk/step_{number}_r{r}.vts"))
            .exists());
    }
    let whole = assemble(&parallel.join("vtk").join(&master));
    let reference =
        vtk_arrays(&std::fs::read(serial.join(format!("vtk/step_{number}.vts"))).unwrap());
    assert_same_frame(
        &whole,
        &reference,
        &["Points", "displacement", "contact_pressure", "J"],
    );
}

/// Energy balance of steady sliding: the dissipation rate of the frames, integrated over the
/// rubber (the reference cell areas) and over the last period, equals the work of friction per
/// period, ⟨F_T⟩λ (`energy.dissipated_per_period`). Measured: 3.5 % above it on this coarse scene
/// (the small-strain Maxwell form of the dissipation, element means, Δt/τ = 0.2); a cell field
/// put on the wrong cells (the graded elements along y) gave 62 %.
#[test]
fn the_dissipation_over_a_steady_period_is_the_work_of_friction() {
    let dir = scratch("vtk-dissipation");
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/friction-table/scene.toml");
    let scene = with_sets(
        &std::fs::read_to_string(&base).unwrap(),
        &[("output.vtk_every", Set::I(1))],
        "friction-table scene",
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    let out = dir.join("out");
    let o = run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--checkpoint-every",
        "0",
    ]);
    assert_success(&o, "run");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(r["status"], "complete");
    let steps = r["solver"]["steps"].as_u64().unwrap() as usize;
    let per_period = r["scene"]["scene"]["loading"]["steps_per_period"]
        .as_u64()
        .unwrap() as usize;
    let work = r["energy"]["dissipated_per_period"].as_f64().unwrap();
    let series = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let times: Vec<f64> = series
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    let mut dissipated = 0.0;
    for n in steps + 1 - per_period..=steps {
        let a = vtk_arrays(&std::fs::read(out.join(format!("vtk/step_{n:05}.vts"))).unwrap());
        let rate = array(&a, "dissipation_rate");
        assert!(
            rate.iter().all(|&d| d >= 0.0),
            "step {n}: a negative dissipation rate"
        );
        // The points are the reference positions.
        let x = array(&a, "Points");
        // Points per row: where x falls back.
        let nx = x
            .chunks(3)
            .collect::<Vec<_>>()
            .windows(2)
            .position(|w| w[1][0] < w[0][0])
            .unwrap()
            + 1;
        let ny = x.len() / 3 / nx;
        let p = |i: usize, j: usize| (x[3 * (j * nx + i)], x[3 * (j * nx + i) + 1]);
        let mut power = 0.0;
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let q = [p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)];
                let area = 0.5
                    * (0..4)
                        .map(|k| q[k].0 * q[(k + 1) % 4].1 - q[(k + 1) % 4].0 * q[k].1)
                        .sum::<f64>()
                        .abs();
                power += rate[j * (nx - 1) + i] * area;
            }
        }
        dissipated += power * (times[n - 1] - times[n - 2]);
    }
    eprintln!(
        "dissipated {dissipated:e} against the friction work {work:e} ({:+.2} %)",
        100.0 * (dissipated / work - 1.0)
    );
    assert!(
        (dissipated / work - 1.0).abs() < 0.05,
        "{dissipated:e} against {work:e}"
    );
}
