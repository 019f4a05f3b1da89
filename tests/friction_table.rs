//! `rubberfric table` through the binary and the committed 3 × 5 friction table of
//! `docs/friction-table/`: every layout read back (by the parsing here, not the library's) against
//! the sweep's own `sweep.csv`, the library reader against the sweep, the committed tables against
//! a fresh `rubberfric table`, and an incomplete grid refused with its missing points named.

mod support;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use rubberfric::campaign::table::{FrictionTable, Quantity};
use support::*;

fn docs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/friction-table")
}

/// The rows of a sweep.csv as maps from column name to value.
fn sweep_rows(path: &Path) -> Vec<HashMap<String, f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(|c| c.parse::<f64>().unwrap()))
                .collect()
        })
        .collect()
}

/// The sweep's (mean, steady, uncertainty) at `(p, v)`: the steady estimate where the sweep has
/// one, else the mean.
fn expected(rows: &[HashMap<String, f64>], p: f64, v: f64) -> [f64; 3] {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-11 * a.abs().max(b.abs());
    let r = rows
        .iter()
        .find(|r| close(r["pressure"], p) && close(r["velocity"], v))
        .unwrap_or_else(|| panic!("no sweep row at p = {p}, v = {v}"));
    let mean = r["mu_mean"];
    let est = r["mu_steady_estimate"];
    [
        mean,
        if est.is_nan() { mean } else { est },
        r["mu_uncertainty"],
    ]
}

fn numbers(line: &str) -> Vec<f64> {
    line.split(',')
        .map(|c| {
            c.trim()
                .parse::<f64>()
                .unwrap_or_else(|_| panic!("`{c}` in `{line}`"))
        })
        .collect()
}

#[test]
fn the_committed_tables_hold_the_sweep_values_in_every_layout() {
    let rows = sweep_rows(&docs().join("sweep/sweep.csv"));
    let table = docs().join("table");
    assert_eq!(rows.len(), 15, "a 3 × 5 sweep");

    // CSV: pressure-major, both axes ascending.
    let csv = std::fs::read_to_string(table.join("friction_table.csv")).unwrap();
    let mut lines = csv.lines();
    // The axes with the units of the sweep's scene.
    assert_eq!(
        lines.next().unwrap(),
        "pressure [MPa],velocity [mm/s],mu_mean,mu_steady,mu_uncertainty"
    );
    let grid: Vec<Vec<f64>> = lines.map(numbers).collect();
    assert_eq!(grid.len(), 15);
    let mut pressures: Vec<f64> = grid.iter().map(|r| r[0]).collect();
    pressures.dedup();
    let velocities: Vec<f64> = grid.iter().take(5).map(|r| r[1]).collect();
    assert_eq!(pressures.len(), 3, "{pressures:?}");
    assert!(
        pressures.windows(2).all(|w| w[0] < w[1]) && velocities.windows(2).all(|w| w[0] < w[1])
    );
    for (k, r) in grid.iter().enumerate() {
        assert_eq!((r[0], r[1]), (pressures[k / 5], velocities[k % 5]));
        assert_eq!(
            r[2..].to_vec(),
            expected(&rows, r[0], r[1]).to_vec(),
            "row {k}"
        );
    }

    // MOOSE: first line the velocities, then a pressure and μ at every velocity.
    for (q, column) in [("mean", 0), ("steady", 1), ("uncertainty", 2)] {
        let text = std::fs::read_to_string(table.join(format!("moose_mu_{q}.csv"))).unwrap();
        let lines: Vec<Vec<f64>> = text.lines().map(numbers).collect();
        assert_eq!(lines.len(), 4, "{q}: the axis line and three pressures");
        assert_eq!(lines[0], velocities, "{q}");
        for (ip, line) in lines[1..].iter().enumerate() {
            assert_eq!(line[0], pressures[ip]);
            for (iv, &mu) in line[1..].iter().enumerate() {
                assert_eq!(
                    mu,
                    expected(&rows, pressures[ip], velocities[iv])[column],
                    "{q}"
                );
            }
        }
    }

    // Abaqus: the data lines of *FRICTION are μ, slip rate, contact pressure; slip rate
    // ascending within each pressure.
    for (q, column) in [("mean", 0), ("steady", 1)] {
        let text = std::fs::read_to_string(table.join(format!("abaqus_friction_{q}.inp"))).unwrap();
        let keywords: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with('*') && !l.starts_with("**"))
            .collect();
        assert_eq!(
            keywords,
            [
                format!("*SURFACE INTERACTION, NAME=RUBBERFRIC_{}", q.to_uppercase()).as_str(),
                "*FRICTION"
            ]
        );
        let data: Vec<Vec<f64>> = text
            .lines()
            .filter(|l| !l.starts_with('*'))
            .map(numbers)
            .collect();
        assert_eq!(data.len(), 15, "{q}");
        for (k, d) in data.iter().enumerate() {
            let (p, v) = (pressures[k / 5], velocities[k % 5]);
            assert_eq!((d[1], d[2]), (v, p), "{q}: line {k}");
            assert_eq!(d[0], expected(&rows, p, v)[column], "{q}: line {k}");
        }
    }

    // The library: the CSV reader and the table made from the sweep folder agree.
    let read = FrictionTable::read(&table.join("friction_table.csv")).unwrap();
    let made = FrictionTable::from_sweep(&docs().join("sweep")).unwrap();
    assert_eq!(read, made);
    // The interface law at a grid point is the steady value, between points it lies between.
    let (p, v) = (pressures[1], velocities[2]);
    assert_eq!(read.mu(p, v), expected(&rows, p, v)[1]);
    let between = read.mu(p, (velocities[2] * velocities[3]).sqrt());
    let (a, b) = (
        read.at(Quantity::Steady, 1, 2),
        read.at(Quantity::Steady, 1, 3),
    );
    assert!(
        between >= a.min(b) && between <= a.max(b) && (between - 0.5 * (a + b)).abs() < 1e-15,
        "{between} between {a} and {b}"
    );
}

/// The committed tables are what `rubberfric table` makes of the committed sweep today.
#[test]
fn the_committed_tables_are_regenerated_identically() {
    let out = scratch("table-regenerated");
    let o = std::process::Command::new(binary())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "table",
            "docs/friction-table/sweep",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_success(&o, "rubberfric table");
    let mut names: Vec<String> = std::fs::read_dir(docs().join("table"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 6, "{names:?}");
    for name in names {
        let a = std::fs::read_to_string(docs().join("table").join(&name)).unwrap();
        let b = std::fs::read_to_string(out.join(&name))
            .unwrap_or_else(|e| panic!("{name} not regenerated: {e}"));
        assert_eq!(a, b, "{name} differs from a fresh rubberfric table");
    }
}

/// Two points missing, one of them failed: `rubberfric table` names both, the failure with its
/// reason, exits non-zero and writes no table.
#[test]
fn an_incomplete_grid_names_the_missing_points() {
    let dir = scratch("table-incomplete");
    for f in ["grid.toml", "scene.toml"] {
        std::fs::copy(docs().join("sweep").join(f), dir.join(f)).unwrap();
    }
    let csv = std::fs::read_to_string(docs().join("sweep/sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let kept: Vec<&str> = lines
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 2 && *i != 15)
        .map(|(_, l)| *l)
        .collect();
    std::fs::write(dir.join("sweep.csv"), kept.join("\n") + "\n").unwrap();
    // Data line i is grid point i − 1 (pressure-major), named by its exact grid values.
    let grid: toml::Table =
        toml::from_str(&std::fs::read_to_string(dir.join("grid.toml")).unwrap()).unwrap();
    let axis = |name: &str| -> Vec<f64> {
        grid[name]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect()
    };
    let (ps, vs) = (axis("pressures"), axis("velocities"));
    let point = |i: usize| (ps[(i - 1) / vs.len()], vs[(i - 1) % vs.len()]);
    let (p2, v2) = point(2);
    let (p15, v15) = point(15);
    std::fs::write(
        dir.join("failures.txt"),
        format!("p = {p2:e}, v = {v2:e}: Newton diverged at step 7\n"),
    )
    .unwrap();
    let o = run(&["table", dir.to_str().unwrap()]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(log.contains("lacks 2 points"), "{log}");
    assert!(
        log.contains(&format!(
            "p = {p2:e}, v = {v2:e} (failed: Newton diverged at step 7)"
        )),
        "{log}"
    );
    assert!(
        log.contains(&format!("p = {p15:e}, v = {v15:e} (not run)")),
        "{log}"
    );
    assert!(
        !dir.join("table").exists(),
        "no table from an incomplete grid"
    );
}
