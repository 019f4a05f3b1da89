//! `rubberfric sweep --merge DIR…`: the shards of a sweep (`sweep --shard I/N`, one folder
//! each, e.g. the tasks of a batch job array) joined into one sweep folder, as a sweep of the
//! whole grid would have written it.
//!
//! Every shard must hold the same scene and the same grid (compared by value; a difference is
//! refused, naming the folders and the differing keys or axis) and the same shard count, and no
//! share may come twice. The merged folder holds `scene.toml`, `grid.toml`, `sweep.csv` in grid
//! order, the plots, and each point's `runs/` folder copied from its shard. Points no shard has
//! are listed; `rubberfric sweep --resume --out OUT` runs them.

use std::path::{Path, PathBuf};

use super::sweep::{
    read_grid, read_points, read_scene, run_name, same_value, Shard, SweepGrid, SweepPoint,
    GRID_FILE, SCENE_FILE,
};
use crate::output::write_atomic;
use crate::scene::Scene;

/// One shard's folder, read.
struct ShardFolder {
    dir: PathBuf,
    scene: Scene,
    grid: SweepGrid,
    shard: Option<Shard>,
    points: Vec<SweepPoint>,
}

fn read_shard(dir: &Path) -> Result<ShardFolder, String> {
    let scene = read_scene(dir)?.ok_or_else(|| {
        format!(
            "--merge {}: no {} (not a sweep folder)",
            dir.display(),
            dir.join(SCENE_FILE).display()
        )
    })?;
    let grid = read_grid(dir)?.ok_or_else(|| {
        format!(
            "--merge {}: no {} (not a sweep folder)",
            dir.display(),
            dir.join(GRID_FILE).display()
        )
    })?;
    Ok(ShardFolder {
        dir: dir.to_path_buf(),
        scene,
        grid,
        shard: Shard::read(dir)?,
        points: read_points(dir)?,
    })
}

/// The axes of two grids that differ, each with both values.
fn grid_differences(a: &SweepGrid, b: &SweepGrid) -> Vec<String> {
    let same = |x: &[f64], y: &[f64]| {
        x.len() == y.len() && x.iter().zip(y).all(|(&u, &v)| same_value(u, v))
    };
    let mut diff = Vec::new();
    for (name, x, y) in [
        ("pressures", &a.pressures, &b.pressures),
        ("velocities", &a.velocities, &b.velocities),
        ("temperatures", &a.temperatures, &b.temperatures),
    ] {
        if !same(x, y) {
            diff.push(format!("{name} {x:?} against {y:?}"));
        }
    }
    diff
}

/// Copies the folder `from` to `to` (files and subfolders).
fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_dir(&entry.path(), &target)?;
        } else {
            std::fs::copy(entry.path(), &target)?;
        }
    }
    Ok(())
}

/// Joins the sweep folders `dirs` into `out`; the exit code, or why the shards do not fit
/// together (or which points are missing, after the merged folder is written).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<u8, String> {
    let shards = dirs
        .iter()
        .map(|d| read_shard(d))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &shards[0];
    for s in &shards[1..] {
        let with_t = !first.grid.temperatures.is_empty();
        // Each difference names the two folders ("KEY: A in FIRST, B in OTHER").
        let diff: Vec<String> = super::sweep::scene_differences(&first.scene, &s.scene, with_t)
            .into_iter()
            .map(|d| {
                let d = d.replacen(
                    " in the checkpoint, ",
                    &format!(" in {}, ", first.dir.display()),
                    1,
                );
                match d.strip_suffix(" now") {
                    Some(head) => format!("{head} in {}", s.dir.display()),
                    None => d,
                }
            })
            .collect();
        if !diff.is_empty() {
            return Err(format!(
                "--merge: {} was run with another scene than {}: {}; only shards of one sweep \
                 can be merged",
                s.dir.display(),
                first.dir.display(),
                diff.join("; ")
            ));
        }
        let diff = grid_differences(&first.grid, &s.grid);
        if !diff.is_empty() {
            return Err(format!(
                "--merge: {} has another grid than {}: {}; only shards of one sweep can be merged",
                s.dir.display(),
                first.dir.display(),
                diff.join("; ")
            ));
        }
    }
    // The shares: one count, each index once.
    for (i, a) in shards.iter().enumerate() {
        for b in &shards[i + 1..] {
            match (a.shard, b.shard) {
                (Some(x), Some(y)) if x.count != y.count => {
                    return Err(format!(
                        "--merge: {} is shard {}/{} and {} is shard {}/{}: the shards of one \
                         sweep share their count",
                        a.dir.display(),
                        x.index,
                        x.count,
                        b.dir.display(),
                        y.index,
                        y.count
                    ))
                }
                (Some(x), Some(y)) if x == y => {
                    return Err(format!(
                        "--merge: {} and {} are both shard {}/{}",
                        a.dir.display(),
                        b.dir.display(),
                        x.index,
                        x.count
                    ))
                }
                _ => {}
            }
        }
    }
    let grid = &first.grid;
    let (nv, nt) = (grid.velocities.len(), grid.temperatures.len());
    let axis: Vec<Option<f64>> = if nt == 0 {
        vec![None]
    } else {
        grid.temperatures.iter().copied().map(Some).collect()
    };
    let mut rows: Vec<SweepPoint> = Vec::new();
    let mut missing = Vec::new();
    let mut k = 0;
    std::fs::create_dir_all(out).map_err(|e| format!("--out {}: {e}", out.display()))?;
    for &p in &grid.pressures {
        for &v in &grid.velocities {
            for &t in &axis {
                let is = |r: &SweepPoint| {
                    same_value(r.pressure, p)
                        && same_value(r.velocity, v)
                        && match (r.temperature, t) {
                            (Some(a), Some(b)) => same_value(a, b),
                            (None, None) => true,
                            _ => false,
                        }
                };
                let found = shards
                    .iter()
                    .find_map(|s| s.points.iter().rev().find(|r| is(r)).map(|r| (s, r)));
                let name = run_name(k, nv, nt);
                match found {
                    Some((s, r)) => {
                        rows.push(r.clone());
                        let from = s.dir.join("runs").join(&name);
                        if from.is_dir() {
                            let to = out.join("runs").join(&name);
                            let _ = std::fs::remove_dir_all(&to);
                            copy_dir(&from, &to).map_err(|e| {
                                format!(
                                    "--merge: copying {} to {}: {e}",
                                    from.display(),
                                    to.display()
                                )
                            })?;
                        }
                    }
                    None => missing.push(match t {
                        Some(t) => format!("p = {p:e}, v = {v:e}, T = {t:e}"),
                        None => format!("p = {p:e}, v = {v:e}"),
                    }),
                }
                k += 1;
            }
        }
    }
    let text = toml::to_string(&first.scene).map_err(|e| e.to_string())?;
    write_atomic(&out.join(SCENE_FILE), text.as_bytes())
        .map_err(|e| format!("writing {}: {e}", out.join(SCENE_FILE).display()))?;
    let g = toml::to_string(grid).map_err(|e| e.to_string())?;
    write_atomic(
        &out.join(GRID_FILE),
        format!(
            "# The grid of a rubberfric sweep, merged from {} shards.\n{g}",
            shards.len()
        )
        .as_bytes(),
    )
    .map_err(|e| format!("writing {}: {e}", out.join(GRID_FILE).display()))?;
    super::sweep::write_sweep_outputs(&first.scene, &rows, grid, out)
        .map_err(|e| format!("writing the sweep into {}: {e}", out.display()))?;
    println!(
        "sweep --merge: {} shards, {} of the {k} grid points: {}",
        shards.len(),
        rows.len(),
        out.join(super::sweep::SWEEP_CSV).display()
    );
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(10).map(String::as_str).collect();
        return Err(format!(
            "--merge: {} of the {k} grid points are in no shard ({}{}); `rubberfric sweep \
             --resume --out {}` runs them",
            missing.len(),
            shown.join("; "),
            if missing.len() > shown.len() {
                "; …"
            } else {
                ""
            },
            out.display()
        ));
    }
    Ok(0)
}
