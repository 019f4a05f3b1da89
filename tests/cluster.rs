//! Sweeps on a cluster, at small size (two ranks, oversubscribed): groups of ranks with a work
//! queue give the serial sweep's numbers; shards merged give the serial sweep and mismatched
//! shards are refused by name; a signal in the middle of a two-group sweep leaves checkpoints
//! that `--resume` continues to the uninterrupted table; `rubberfric schedule` predicts from
//! the measured times.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use support::*;

/// The 12 × 6 element, p = 2 case with one sliding period (19 steps, about a second a point).
fn small_scene(dir: &Path) -> PathBuf {
    let text = with_sets(
        &std::fs::read_to_string(scene_path("stability/degree_2.toml")).unwrap(),
        &[("loading.sliding_periods", Set::I(1))],
        "degree_2.toml",
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const PRESSURES: &str = "0.3,0.6";
const VELOCITIES: &str = "0.05,0.2";

fn sweep_args<'a>(scene: &'a Path, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "sweep",
        s(scene),
        "--pressure",
        PRESSURES,
        "--velocity",
        VELOCITIES,
        "--out",
        s(out),
    ];
    args.extend_from_slice(extra);
    args
}

/// `sweep.csv` without the column of wall times (which no two runs share).
fn table_without_times(dir: &Path) -> Vec<Vec<String>> {
    let csv = std::fs::read_to_string(dir.join("sweep.csv"))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let wall = header.iter().position(|h| h.starts_with("wall_s")).unwrap();
    std::iter::once(header.iter().map(|h| h.to_string()).collect())
        .chain(lines.map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != wall)
                .map(|(_, c)| c.to_string())
                .collect()
        }))
        .collect()
}

/// μ of every point's `result.json`, by run folder, as bits.
fn mu_bits(dir: &Path) -> Vec<(String, u64)> {
    let mut names: Vec<String> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|n| {
            let r = read_json(&dir.join("runs").join(&n).join("result.json"));
            (n, num(&r, "mu.mean").to_bits())
        })
        .collect()
}

/// The serial sweep of the small grid, run once per test binary into `dir`.
fn serial_sweep(dir: &Path, scene: &Path) -> PathBuf {
    let out = dir.join("serial");
    let o = run(&sweep_args(scene, &out, &[]));
    assert_success(&o, "the serial sweep");
    out
}

#[test]
fn two_groups_on_two_ranks_give_the_serial_sweep_bit_for_bit() {
    let dir = scratch("cluster-groups");
    let scene = small_scene(&dir);
    let serial = serial_sweep(&dir, &scene);
    let out = dir.join("groups");
    let o = mpirun(2, &sweep_args(&scene, &out, &[]));
    assert_success(&o, "the sweep on two groups");
    let log = text(&o);
    assert!(
        log.contains("4 points to run on 2 groups of 1 rank(s)"),
        "{log}"
    );
    assert!(
        log.contains("[group 0] sweep") && log.contains("[group 1] sweep"),
        "both groups ran points: {log}"
    );
    assert_eq!(table_without_times(&out), table_without_times(&serial));
    assert_eq!(mu_bits(&out), mu_bits(&serial));
    // One group of both ranks: the points one after the other, on two ranks each.
    let whole = dir.join("whole");
    let o = mpirun(2, &sweep_args(&scene, &whole, &["--ranks-per-point", "2"]));
    assert_success(&o, "the sweep with two ranks per point");
    assert!(!text(&o).contains("[group"), "{}", text(&o));
    let (a, b) = (table_without_times(&whole), table_without_times(&serial));
    assert_eq!(a.len(), b.len());
    // On two ranks the sums go in another order: equal to rounding.
    let mu = a[0].iter().position(|h| h == "mu_mean").unwrap();
    for (x, y) in a[1..].iter().zip(&b[1..]) {
        let (x, y): (f64, f64) = (x[mu].parse().unwrap(), y[mu].parse().unwrap());
        assert!((x - y).abs() <= 1e-9 * y.abs(), "{x} against {y}");
    }
}

#[test]
fn ranks_per_point_and_shard_are_checked() {
    let dir = scratch("cluster-bad-flags");
    let scene = small_scene(&dir);
    let out = dir.join("out");
    for k in ["0", "3"] {
        let o = mpirun(2, &sweep_args(&scene, &out, &["--ranks-per-point", k]));
        assert!(!o.status.success());
        assert!(
            text(&o).contains(&format!("--ranks-per-point {k}: expected 1 … 2")),
            "{}",
            text(&o)
        );
    }
    for bad in ["0/3", "4/3", "2", "a/b"] {
        let o = run(&sweep_args(&scene, &out, &["--shard", bad]));
        assert!(!o.status.success());
        assert!(
            text(&o).contains("--shard: expected I/N with 1 ≤ I ≤ N"),
            "{}",
            text(&o)
        );
    }
}

#[test]
fn three_shards_merged_give_the_serial_sweep_and_mismatched_shards_are_refused() {
    let dir = scratch("cluster-shards");
    let scene = small_scene(&dir);
    let serial = serial_sweep(&dir, &scene);
    let shards: Vec<PathBuf> = (1..=3).map(|i| dir.join(format!("shard-{i}"))).collect();
    for (i, out) in shards.iter().enumerate() {
        let share = format!("{}/3", i + 1);
        let o = run(&sweep_args(&scene, out, &["--shard", &share]));
        assert_success(&o, &format!("shard {share}"));
        assert!(out.join("shard.toml").exists());
    }
    // 4 points over 3 shards: 2, 1, 1.
    let rows: Vec<usize> = shards
        .iter()
        .map(|d| table_without_times(d).len() - 1)
        .collect();
    assert_eq!(rows, [2, 1, 1]);
    let merged = dir.join("merged");
    let mut args = vec!["sweep", "--merge"];
    args.extend(shards.iter().map(|p| s(p)));
    args.extend(["--out", s(&merged)]);
    let o = run(&args);
    assert_success(&o, "the merge");
    assert_eq!(table_without_times(&merged), table_without_times(&serial));
    assert_eq!(mu_bits(&merged), mu_bits(&serial));
    let table = run(&["table", s(&merged)]);
    assert_success(&table, "the table of the merged sweep");

    // Another scene, another grid, a share twice, a missing share.
    let other_scene = dir.join("other.toml");
    std::fs::write(
        &other_scene,
        with_sets(
            &std::fs::read_to_string(&scene).unwrap(),
            &[("geometry.height", Set::F(2.0))],
            "other",
        ),
    )
    .unwrap();
    let other = dir.join("other-scene");
    let mut a = sweep_args(&other_scene, &other, &["--shard", "3/3"]);
    a[3] = "0.3";
    assert_success(&run(&a), "a shard of another scene");
    let o = run(&[
        "sweep",
        "--merge",
        s(&shards[0]),
        s(&other),
        "--out",
        s(&dir.join("m1")),
    ]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(
        log.contains(&format!(
            "{} was run with another scene than {}",
            other.display(),
            shards[0].display()
        )) && log.contains("geometry.height"),
        "{log}"
    );
    let o = run(&[
        "sweep",
        "--merge",
        s(&shards[0]),
        s(&shards[0]),
        "--out",
        s(&dir.join("m2")),
    ]);
    assert!(text(&o).contains("are both shard 1/3"), "{}", text(&o));
    let coarse = dir.join("other-grid");
    let mut a = sweep_args(&scene, &coarse, &["--shard", "2/3"]);
    a[5] = "0.05";
    assert_success(&run(&a), "a shard of another grid");
    let o = run(&[
        "sweep",
        "--merge",
        s(&shards[0]),
        s(&coarse),
        "--out",
        s(&dir.join("m3")),
    ]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(
        log.contains("has another grid than")
            && log.contains("velocities [0.05, 0.2] against [0.05]"),
        "{log}"
    );
    // Without shard 3 the merged folder lacks one point; --resume runs it.
    let partial = dir.join("partial");
    let o = run(&[
        "sweep",
        "--merge",
        s(&shards[0]),
        s(&shards[1]),
        "--out",
        s(&partial),
    ]);
    let log = text(&o);
    assert!(!o.status.success(), "{log}");
    assert!(
        log.contains("1 of the 4 grid points are in no shard"),
        "{log}"
    );
    let o = run(&["sweep", "--resume", "--out", s(&partial)]);
    assert_success(&o, "resuming the partial merge");
    assert_eq!(text(&o).matches("kept from sweep.csv").count(), 3);
    assert_eq!(table_without_times(&partial), table_without_times(&serial));
}

/// The fault injection `interrupt-after-step:5` raises SIGINT on both ranks in the fifth step
/// of their first point: each group stops its point with a checkpoint, no group starts
/// another, the sweep exits 130. `--resume` continues both points from their checkpoints and
/// runs the others: the table of the uninterrupted serial sweep, bit for bit.
#[test]
fn a_signal_in_a_two_group_sweep_checkpoints_its_points_and_resume_completes_it() {
    let dir = scratch("cluster-signal");
    let scene = small_scene(&dir);
    let serial = serial_sweep(&dir, &scene);
    let out = dir.join("groups");
    let o = Command::new("mpirun")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("RUBBERFRIC_FAULT", "interrupt-after-step:5")
        .args(["-x", "RUBBERFRIC_FAULT", "-n", "2", "--oversubscribe"])
        .arg(binary())
        .args(sweep_args(&scene, &out, &[]))
        .output()
        .unwrap();
    let log = text(&o);
    assert_eq!(o.status.code(), Some(130), "{log}");
    assert!(
        log.contains("2 stopped with a checkpoint") && log.contains("sweep interrupted"),
        "{log}"
    );
    for run in ["p00_v00", "p00_v01"] {
        assert!(
            out.join("runs")
                .join(run)
                .join("checkpoint/latest")
                .exists(),
            "{run}: {log}"
        );
    }
    assert_eq!(table_without_times(&out).len(), 1, "no point done: {log}");
    let o = mpirun(2, &["sweep", "--resume", "--out", s(&out)]);
    let log = text(&o);
    assert_success(&o, "resuming the two-group sweep");
    assert_eq!(log.matches("from its checkpoint").count(), 2, "{log}");
    assert_eq!(table_without_times(&out), table_without_times(&serial));
    assert_eq!(mu_bits(&out), mu_bits(&serial));
    assert!(
        !out.join("runs/p00_v00/checkpoint").exists(),
        "a finished point keeps no checkpoint"
    );
}

/// SIGUSR1 to `mpirun` (which forwards it to the ranks; the Slurm `--signal=USR1@T` pattern)
/// once a point is done: the sweep stops with exit 130, and `--resume` completes the table.
#[test]
fn sigusr1_to_mpirun_stops_a_two_group_sweep_that_resume_completes() {
    let dir = scratch("cluster-sigusr1");
    let scene = small_scene(&dir);
    let out = dir.join("groups");
    let mut child = Command::new("mpirun")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .args(["-n", "2", "--oversubscribe"])
        .arg(binary())
        .args({
            let mut a = sweep_args(&scene, &out, &[]);
            a[3] = "0.3,0.45,0.6";
            a
        })
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let rows = |d: &Path| {
        std::fs::read_to_string(d.join("sweep.csv")).map_or(0, |c| c.lines().count().max(1) - 1)
    };
    while rows(&out) < 1 {
        assert!(start.elapsed() < Duration::from_secs(300), "no point done");
        assert!(child.try_wait().unwrap().is_none(), "the sweep ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
    unsafe {
        libc::kill(child.id() as i32, libc::SIGUSR1);
    }
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let done = rows(&out);
    assert!(
        done < 6,
        "the signal stopped the sweep before its end ({done} rows)"
    );
    let o = mpirun(2, &["sweep", "--resume", "--out", s(&out)]);
    assert_success(&o, "resuming");
    assert_eq!(rows(&out), 6);
    // The schedule of the finished sweep on 1 and 2 groups.
    let o = run(&["schedule", s(&out), "--groups", "1,2"]);
    let log = text(&o);
    assert_success(&o, "schedule");
    assert!(
        log.contains("6 points") && log.contains("1 group(s):") && log.contains("2 group(s):"),
        "{log}"
    );
    assert!(
        log.contains("critical path:") || log.contains("bounded by its slowest point"),
        "{log}"
    );
}

#[test]
fn schedule_refuses_a_folder_without_a_sweep() {
    let dir = scratch("cluster-schedule-empty");
    let o = run(&["schedule", s(&dir)]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("no sweep.csv in it or in its folders"),
        "{}",
        text(&o)
    );
    let o = run(&["schedule", s(&dir), "--groups", "0"]);
    assert!(text(&o).contains("--groups: expected"), "{}", text(&o));
}

/// A duration as `schedule` prints it.
fn shown(x: f64) -> String {
    if x < 120.0 {
        format!("{x:.1} s")
    } else {
        format!("{:.1} min", x / 60.0)
    }
}

/// The committed pressure sweep of docs/ (a sweep.csv of an earlier version, 7 points): on one
/// group the prediction is the sum of its measured times, on 7 groups its slowest point.
#[test]
fn schedule_of_a_committed_sweep() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/pressure-sweep");
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let wall = header.iter().position(|h| h.starts_with("wall_s")).unwrap();
    let times: Vec<f64> = lines
        .map(|l| l.split(',').nth(wall).unwrap().parse().unwrap())
        .collect();
    let o = run(&["schedule", s(&dir), "--groups", "1,7"]);
    let log = text(&o);
    assert_success(&o, "schedule");
    let total: f64 = times.iter().sum();
    let longest = times.iter().cloned().fold(0.0, f64::max);
    assert!(
        log.contains(&format!("1 group(s): {} predicted wall time", shown(total))),
        "{log}"
    );
    assert!(
        log.contains(&format!(
            "7 group(s): {} predicted wall time",
            shown(longest)
        )) && log.contains("bounded by its slowest point"),
        "{log}"
    );
}

/// `--costs-from DIR` orders the queue by an earlier sweep's measured times: the point that
/// took longest there runs first (here the last grid point, made the slowest by hand).
#[test]
fn measured_costs_put_the_slowest_point_first() {
    let dir = scratch("cluster-costs");
    let scene = small_scene(&dir);
    let pilot = serial_sweep(&dir, &scene);
    let csv = std::fs::read_to_string(pilot.join("sweep.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let wall = lines[0]
        .split(',')
        .position(|h| h.starts_with("wall_s"))
        .unwrap();
    let last = lines.len() - 1;
    let mut cells: Vec<String> = lines[last].split(',').map(String::from).collect();
    cells[wall] = "1e6".into();
    lines[last] = cells.join(",");
    std::fs::write(pilot.join("sweep.csv"), lines.join("\n") + "\n").unwrap();
    let out = dir.join("ordered");
    let o = run(&sweep_args(&scene, &out, &["--costs-from", s(&pilot)]));
    assert_success(&o, "the sweep ordered by measured costs");
    let log = text(&o);
    let first = log.lines().find(|l| l.starts_with("sweep ")).unwrap();
    assert!(first.starts_with("sweep 4/4:"), "{log}");
    let o = run(&sweep_args(
        &scene,
        &dir.join("x"),
        &["--costs-from", s(&dir)],
    ));
    assert!(
        text(&o).contains("--costs-from") && text(&o).contains("no finished points"),
        "{}",
        text(&o)
    );
}

/// A point that fails on one group (fault injection on grid point 3) is listed with its reason
/// while the other points finish on both groups; `--resume` on two groups runs only that point.
#[test]
fn a_failed_point_on_one_group_is_listed_and_resume_runs_it() {
    let dir = scratch("cluster-failure");
    let scene = small_scene(&dir);
    let out = dir.join("groups");
    let o = Command::new("mpirun")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("RUBBERFRIC_FAULT", "fail-sweep-point:3")
        .args(["-x", "RUBBERFRIC_FAULT", "-n", "2", "--oversubscribe"])
        .arg(binary())
        .args(sweep_args(&scene, &out, &[]))
        .output()
        .unwrap();
    let log = text(&o);
    assert_eq!(o.status.code(), Some(1), "{log}");
    assert!(log.contains("1 of the 4 sweep points failed"), "{log}");
    let failures = std::fs::read_to_string(out.join("failures.txt")).unwrap();
    assert!(
        failures.starts_with("p = 6e-1, v = 5e-2: injected failure"),
        "{failures}"
    );
    assert_eq!(table_without_times(&out).len(), 4, "three points done");
    let o = mpirun(2, &["sweep", "--resume", "--out", s(&out)]);
    let log = text(&o);
    assert_success(&o, "resuming");
    assert_eq!(log.matches("kept from sweep.csv").count(), 3, "{log}");
    assert_eq!(table_without_times(&out).len(), 5);
    assert!(!out.join("failures.txt").exists());
}

// ---------------------------------------------------------------------------------------------
// The multiscale recursion on groups
// ---------------------------------------------------------------------------------------------

/// Two scales in the linear regime at two velocities (tests/scenes/multiscale/
/// linear_two_scales.toml): a pressure pass, a table of 3 pressures refined by one round of
/// midpoints, the coarse scale; 13 points of 1–2 s.
fn multiscale_scene(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(scene_path("multiscale/linear_two_scales.toml")).unwrap();
    let one = "velocities = [16.0]";
    assert!(text.contains(one));
    let path = dir.join("multiscale.toml");
    std::fs::write(&path, text.replace(one, "velocities = [4.0, 16.0]")).unwrap();
    path
}

/// The serial recursion of [`multiscale_scene`], run once for the tests of this binary.
///
/// Every run of these tests (serial and under `mpirun`) uses one BLAS thread: MUMPS's dense
/// kernels round differently with another OpenBLAS thread count, and a rank bound to one core
/// runs one thread where a serial run takes every core (1e-13 relative on this recursion). Bit
/// for bit holds at the same thread count.
fn serial_multiscale() -> &'static (PathBuf, PathBuf) {
    std::env::set_var("OPENBLAS_NUM_THREADS", "1");
    static SERIAL: std::sync::OnceLock<(PathBuf, PathBuf)> = std::sync::OnceLock::new();
    SERIAL.get_or_init(|| {
        let dir = scratch("cluster-multiscale-serial");
        let scene = multiscale_scene(&dir);
        let out = dir.join("serial");
        let o = run(&["multiscale", s(&scene), "--out", s(&out)]);
        assert_success(&o, "the serial recursion");
        (scene, out)
    })
}

/// What two recursions must share bit for bit: μ(v), its bar and every point's μ of
/// `multiscale.json` as bits, the tables byte for byte.
fn multiscale_numbers(dir: &Path) -> (Vec<u64>, Vec<u64>, Vec<Vec<(u64, u64, u64)>>, String) {
    let r = read_json(&dir.join("multiscale.json"));
    let bits = |key: &str| -> Vec<u64> {
        r[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap().to_bits())
            .collect()
    };
    let points = r["scales"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            s["points"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| {
                    let f = |k: &str| p[k].as_f64().unwrap().to_bits();
                    (f("pressure"), f("velocity"), f("mu"))
                })
                .collect()
        })
        .collect();
    let table = std::fs::read_to_string(dir.join("scale_1/table/friction_table.csv")).unwrap();
    (bits("mu"), bits("mu_error"), points, table)
}

/// The finished point folders below a recursion's folder (each holds its `scene.toml`).
fn point_folders(dir: &Path) -> usize {
    let mut count = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        if path.is_dir() {
            count += path.join("scene.toml").exists() as usize + point_folders(&path);
        }
    }
    count
}

/// `mpirun -n 2 rubberfric multiscale` forms two groups of one rank (the default where the RVE
/// fits one rank): both groups run points of every pass, world rank 0 alone prints the
/// recursion's lines, and μ(v), its bar, every point and the table equal the serial recursion's
/// bit for bit. Run again, every point is kept from its folder, with the same numbers.
#[test]
fn the_multiscale_recursion_on_two_groups_gives_the_serial_numbers_bit_for_bit() {
    let (scene, serial) = serial_multiscale();
    let dir = scratch("cluster-multiscale-groups");
    let out = dir.join("groups");
    let o = mpirun(2, &["multiscale", s(scene), "--out", s(&out)]);
    assert_success(&o, "the recursion on two groups");
    let log = text(&o);
    assert!(
        log.contains("scale 1: 6 points to run on 2 groups of 1 rank(s)")
            && log.contains("scale 1: 4 points to run on 2 groups of 1 rank(s)"),
        "the table and its refinement round on the queue: {log}"
    );
    assert!(
        log.contains("[group 0] scale 1: p = ") && log.contains("[group 1] scale 1: p = "),
        "both groups ran points of the table: {log}"
    );
    assert_eq!(
        log.matches("multiscale: scale 2/2: wavelength").count(),
        1,
        "the recursion's lines once, from world rank 0: {log}"
    );
    assert_eq!(multiscale_numbers(&out), multiscale_numbers(serial));

    let o = mpirun(2, &["multiscale", s(scene), "--out", s(&out)]);
    assert_success(&o, "the recursion on two groups, again");
    let log = text(&o);
    assert!(!log.contains("points to run"), "nothing to run: {log}");
    assert_eq!(
        log.matches("kept from").count(),
        point_folders(&out),
        "{log}"
    );
    assert_eq!(multiscale_numbers(&out), multiscale_numbers(serial));

    // One group of both ranks is the recursion on two ranks, one point after the other.
    let o = mpirun(
        2,
        &[
            "multiscale",
            s(scene),
            "--out",
            s(&dir.join("whole")),
            "--ranks-per-point",
            "2",
        ],
    );
    assert_success(&o, "the recursion with two ranks per point");
    assert!(!text(&o).contains("[group"), "{}", text(&o));
    // On two ranks a point's sums go in another order: equal to rounding.
    let (whole, serial_mu) = (
        multiscale_numbers(&dir.join("whole")).0,
        multiscale_numbers(serial).0,
    );
    for (a, b) in whole.iter().zip(&serial_mu) {
        let (a, b) = (f64::from_bits(*a), f64::from_bits(*b));
        assert!((a - b).abs() <= 1e-9 * b.abs(), "{a} against {b}");
    }
    let o = mpirun(
        2,
        &[
            "multiscale",
            s(scene),
            "--out",
            s(&dir.join("bad")),
            "--ranks-per-point",
            "3",
        ],
    );
    assert!(!o.status.success());
    assert!(
        text(&o).contains("--ranks-per-point 3: expected 1 … 2"),
        "{}",
        text(&o)
    );
}

/// SIGUSR1 to `mpirun` while the two groups solve the finest table: as in the serial
/// recursion, the points in progress are finished, no group takes another, and the command
/// fails naming the signal; the same command run again keeps the points done and completes
/// the recursion with the serial numbers.
#[test]
fn a_signal_stops_the_recursion_on_two_groups_and_the_same_command_completes_it() {
    let (scene, serial) = serial_multiscale();
    let dir = scratch("cluster-multiscale-signal");
    let out = dir.join("groups");
    let log_file = dir.join("log.txt");
    let log_handle = std::fs::File::create(&log_file).unwrap();
    let mut child = Command::new("mpirun")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .args(["-n", "2", "--oversubscribe"])
        .arg(binary())
        .args(["multiscale", s(scene), "--out", s(&out)])
        .stdout(log_handle.try_clone().unwrap())
        .stderr(log_handle)
        .spawn()
        .unwrap();
    let done = |d: &Path| {
        std::fs::read_dir(d.join("scale_1/points")).map_or(0, |entries| {
            entries
                .filter(|e| e.as_ref().unwrap().path().join("scene.toml").exists())
                .count()
        })
    };
    let start = Instant::now();
    while done(&out) < 1 {
        assert!(start.elapsed() < Duration::from_secs(300), "no point done");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the recursion ended early"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    unsafe {
        libc::kill(child.id() as i32, libc::SIGUSR1);
    }
    let status = child.wait().unwrap();
    let log = std::fs::read_to_string(&log_file).unwrap();
    assert_eq!(status.code(), Some(130), "{log}");
    assert!(
        log.contains("stopped by a signal; rerunning the same command keeps the points done"),
        "{log}"
    );
    assert!(
        !out.join("multiscale.json").exists(),
        "the recursion stopped before its end: {log}"
    );
    let kept = done(&out);
    assert!(
        (1..10).contains(&kept),
        "{kept} points of scale 1 done: {log}"
    );
    let o = mpirun(2, &["multiscale", s(scene), "--out", s(&out)]);
    assert_success(&o, "the recursion run again");
    let log = text(&o);
    assert!(log.matches("kept from").count() >= kept, "{log}");
    assert_eq!(multiscale_numbers(&out), multiscale_numbers(serial));
}

/// `schedule` on a multiscale output folder: its stages are the passes `multiscale.json` lists,
/// in order; on one group the prediction is the sum of every point's measured time, and on as
/// many groups as the largest pass has points, the sum of each pass's slowest point.
#[test]
fn schedule_of_a_multiscale_folder_takes_its_passes_as_stages() {
    let (_, serial) = serial_multiscale();
    let r = read_json(&serial.join("multiscale.json"));
    let passes = r["passes"].as_array().expect("a passes list");
    let times: Vec<Vec<f64>> = passes
        .iter()
        .map(|p| {
            p["points"]
                .as_array()
                .unwrap()
                .iter()
                .map(|q| q["wall_s"].as_f64().unwrap())
                .collect()
        })
        .collect();
    assert!(times.len() >= 2, "{times:?}");
    let widest = times.iter().map(Vec::len).max().unwrap();
    let total: f64 = times.iter().flatten().sum();
    let bound: f64 = times
        .iter()
        .map(|t| t.iter().cloned().fold(0.0, f64::max))
        .sum();
    let groups = format!("1,{widest}");
    let o = run(&["schedule", s(serial), "--groups", &groups]);
    let log = text(&o);
    assert_success(&o, "schedule of a multiscale folder");
    assert!(
        log.contains(&format!("schedule: {} stage(s) in order", times.len())),
        "{log}"
    );
    assert!(
        log.contains(&format!("1 group(s): {} predicted wall time", shown(total))),
        "{log}"
    );
    assert!(
        log.contains(&format!(
            "{widest} group(s): {} predicted wall time",
            shown(bound)
        )),
        "{log}"
    );
    assert!(log.contains("scale 1"), "{log}");
}
