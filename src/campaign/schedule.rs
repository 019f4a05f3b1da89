//! `rubberfric schedule DIR… --groups N`: the wall time of a finished campaign predicted on `N`
//! groups of ranks from its measured per-point times (`wall_s` of `sweep.csv`), to size a job.
//!
//! Each sweep folder is a stage, and so is each pass of a multiscale output folder (the passes
//! its `multiscale.json` lists: probes, tables, refinement rounds, widenings); stages run one
//! after the other, the points of a stage side by side. Within a stage the work queue hands out the
//! points most expensive first to the group that is free first: with the measured times that is
//! list scheduling in the longest-processing-time order (LPT, docs/theory.md §23), whose makespan is at most
//! `4/3 − 1/(3N)` times the optimum and never below `max(total / N, longest point)`. The point
//! that ends last is the stage's critical path; when the longest point exceeds `total / N`, it
//! alone bounds the wall time and more groups do not help.

use std::path::{Path, PathBuf};

use super::sweep::SWEEP_CSV;

/// One point of a stage: its name and measured seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    pub name: String,
    pub seconds: f64,
}

/// A point placed on a group.
#[derive(Clone, Debug, PartialEq)]
pub struct Placed {
    pub task: usize,
    pub group: usize,
    pub start: f64,
    pub end: f64,
}

/// The list schedule of `tasks` on `groups` groups, longest first, each to the group that is
/// free first (ties: the lowest group). Returns the placements in the order handed out.
pub fn list_schedule(tasks: &[Task], groups: usize) -> Vec<Placed> {
    let groups = groups.max(1);
    let mut order: Vec<usize> = (0..tasks.len()).collect();
    order.sort_by(|&a, &b| {
        tasks[b]
            .seconds
            .partial_cmp(&tasks[a].seconds)
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut free = vec![0.0f64; groups];
    let mut placed = Vec::with_capacity(tasks.len());
    for task in order {
        let (group, start) =
            free.iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |best, (g, t)| {
                        if t < best.1 {
                            (g, t)
                        } else {
                            best
                        }
                    },
                );
        let end = start + tasks[task].seconds;
        free[group] = end;
        placed.push(Placed {
            task,
            group,
            start,
            end,
        });
    }
    placed
}

/// What a stage takes on `groups` groups.
#[derive(Clone, Debug)]
pub struct StagePrediction {
    pub makespan: f64,
    pub total: f64,
    /// `max(total / groups, longest)`: no schedule is shorter.
    pub lower_bound: f64,
    /// The point that ends last.
    pub critical: Option<Placed>,
    /// The longest point.
    pub longest: Option<usize>,
}

pub fn predict(tasks: &[Task], groups: usize) -> StagePrediction {
    let placed = list_schedule(tasks, groups);
    let total: f64 = tasks.iter().map(|t| t.seconds).sum();
    let longest = (0..tasks.len()).max_by(|&a, &b| {
        tasks[a]
            .seconds
            .partial_cmp(&tasks[b].seconds)
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    // The first placed of those that end last (ties: the longer point).
    let critical = placed
        .iter()
        .fold(None::<&Placed>, |best, p| match best {
            Some(b) if p.end <= b.end => Some(b),
            _ => Some(p),
        })
        .cloned();
    StagePrediction {
        makespan: critical.as_ref().map_or(0.0, |c| c.end),
        total,
        lower_bound: (total / groups.max(1) as f64).max(longest.map_or(0.0, |l| tasks[l].seconds)),
        critical,
        longest,
    }
}

/// The sweep folders under `dir` (itself when it holds `sweep.csv`), sorted by path.
fn stages_under(dir: &Path, depth: usize, found: &mut Vec<PathBuf>) {
    if dir.join(SWEEP_CSV).is_file() {
        found.push(dir.to_path_buf());
        return;
    }
    if depth == 0 {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut subdirs: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir() && p.file_name().is_some_and(|n| n != "runs"))
        .collect();
    subdirs.sort();
    for d in subdirs {
        stages_under(&d, depth - 1, found);
    }
}

/// The tasks of one sweep folder, named by their grid values: the columns `pressure`,
/// `velocity`, `wall_s` (and `temperature`, where there is one) of its `sweep.csv`, so that the
/// sweeps of earlier versions count too.
fn read_stage(dir: &Path) -> Result<Vec<Task>, String> {
    let path = dir.join(SWEEP_CSV);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .unwrap_or("")
        .split(',')
        // A column is named without its unit (`pressure [MPa]` is `pressure`).
        .map(|h| h.split(" [").next().unwrap_or(h).trim())
        .collect();
    let column = |name: &str| header.iter().position(|h| *h == name);
    let need = |name: &str| {
        column(name).ok_or_else(|| format!("{}: no column `{name}` in the header", path.display()))
    };
    let (p, v, w) = (need("pressure")?, need("velocity")?, need("wall_s")?);
    let t = column("temperature");
    let mut tasks = Vec::new();
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let value = |j: usize, name: &str| -> Result<f64, String> {
            cells
                .get(j)
                .and_then(|c| c.parse::<f64>().ok())
                .ok_or_else(|| {
                    format!(
                        "{} line {}: `{name}` is not a number",
                        path.display(),
                        k + 2
                    )
                })
        };
        let seconds = value(w, "wall_s")?;
        if !(seconds.is_finite() && seconds >= 0.0) {
            continue;
        }
        let name = match t {
            Some(j) => format!(
                "p = {:e}, v = {:e}, T = {:e}",
                value(p, "pressure")?,
                value(v, "velocity")?,
                value(j, "temperature")?
            ),
            None => format!(
                "p = {:e}, v = {:e}",
                value(p, "pressure")?,
                value(v, "velocity")?
            ),
        };
        tasks.push(Task { name, seconds });
    }
    Ok(tasks)
}

/// The file of a multiscale output folder that lists its passes.
const MULTISCALE_JSON: &str = "multiscale.json";

/// The stages of a multiscale output folder: its passes in the order they ran, each named
/// `DIR: what` and holding the measured times of its points.
fn multiscale_stages(dir: &Path) -> Result<Vec<(PathBuf, Vec<Task>)>, String> {
    let path = dir.join(MULTISCALE_JSON);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let passes = json
        .get("passes")
        .and_then(|p| p.as_array())
        .ok_or_else(|| {
            format!(
                "{}: no `passes` list (written by this version of `rubberfric multiscale`; run \
                 the recursion again in that folder: it keeps every finished point)",
                path.display()
            )
        })?;
    let mut stages = Vec::with_capacity(passes.len());
    for (k, pass) in passes.iter().enumerate() {
        let what = pass.get("what").and_then(|w| w.as_str()).unwrap_or("pass");
        let number = |point: &serde_json::Value, key: &str| -> Result<f64, String> {
            point.get(key).and_then(|x| x.as_f64()).ok_or_else(|| {
                format!(
                    "{}: passes[{k}] ({what}): a point without a number `{key}`",
                    path.display()
                )
            })
        };
        let mut tasks = Vec::new();
        for point in pass
            .get("points")
            .and_then(|p| p.as_array())
            .map(Vec::as_slice)
            .unwrap_or_default()
        {
            let seconds = number(point, "wall_s")?;
            if seconds.is_finite() && seconds >= 0.0 {
                tasks.push(Task {
                    name: format!(
                        "p = {:e}, v = {:e}",
                        number(point, "pressure")?,
                        number(point, "velocity")?
                    ),
                    seconds,
                });
            }
        }
        if !tasks.is_empty() {
            stages.push((PathBuf::from(format!("{}: {what}", dir.display())), tasks));
        }
    }
    Ok(stages)
}

/// A duration for people: seconds, minutes or hours.
fn human(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.2} h", s / 3600.0)
    }
}

/// `rubberfric schedule DIR… --groups LIST`: prints the predicted wall time of the campaign in
/// `dirs` on each number of groups in `groups`.
pub fn schedule(dirs: &[PathBuf], groups: &[usize]) -> Result<u8, String> {
    if groups.is_empty() || groups.contains(&0) {
        return Err("--groups: expected numbers of groups of at least 1 (e.g. 1,8,64)".into());
    }
    let mut stages = Vec::new();
    for d in dirs {
        if d.join(MULTISCALE_JSON).is_file() {
            let passes = multiscale_stages(d)?;
            if passes.is_empty() {
                return Err(format!(
                    "{}: {MULTISCALE_JSON} lists no pass with a finished point",
                    d.display()
                ));
            }
            stages.extend(passes);
            continue;
        }
        let mut found = Vec::new();
        stages_under(d, 3, &mut found);
        if found.is_empty() {
            return Err(format!(
                "{}: no {SWEEP_CSV} in it or in its folders (expected a finished sweep or \
                 multiscale output folder)",
                d.display()
            ));
        }
        for f in found {
            let tasks = read_stage(&f)?;
            if tasks.is_empty() {
                return Err(format!(
                    "{}: {SWEEP_CSV} has no finished points",
                    f.join(SWEEP_CSV).display()
                ));
            }
            stages.push((f, tasks));
        }
    }
    let work: f64 = stages.iter().flat_map(|(_, t)| t).map(|t| t.seconds).sum();
    let points: usize = stages.iter().map(|(_, t)| t.len()).sum();
    println!(
        "schedule: {} stage(s) in order, {points} points, {} of measured work (wall_s of each \
         point, on the ranks per point it ran with)",
        stages.len(),
        human(work)
    );
    for &n in groups {
        let mut wall = 0.0;
        let mut lines = Vec::new();
        for (dir, tasks) in &stages {
            let p = predict(tasks, n);
            wall += p.makespan;
            let critical = p.critical.as_ref().expect("a stage has points");
            let longest = p.longest.expect("a stage has points");
            let bound = if tasks[longest].seconds >= p.total / n as f64 {
                format!(
                    "bounded by its slowest point {} ({})",
                    tasks[longest].name,
                    human(tasks[longest].seconds)
                )
            } else {
                format!(
                    "critical path: {} ends last on group {} ({} → {})",
                    tasks[critical.task].name,
                    critical.group,
                    human(critical.start),
                    human(critical.end)
                )
            };
            lines.push(format!(
                "    {}: {} points, {} (lower bound {}), {bound}",
                dir.display(),
                tasks.len(),
                human(p.makespan),
                human(p.lower_bound)
            ));
        }
        println!(
            "  {n} group(s): {} predicted wall time, efficiency {:.0} %",
            human(wall),
            100.0 * work / (n as f64 * wall).max(f64::MIN_POSITIVE)
        );
        for l in lines {
            println!("{l}");
        }
    }
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tasks(seconds: &[f64]) -> Vec<Task> {
        seconds
            .iter()
            .enumerate()
            .map(|(i, &s)| Task {
                name: format!("t{i}"),
                seconds: s,
            })
            .collect()
    }

    #[test]
    fn the_longest_first_on_the_group_free_first() {
        // 7, 5, 4, 3, 1 on two groups: 7 | 5, then 4 → group 1 (free at 5), 3 → group 0
        // (free at 7 < 9), 1 → group 1 (free at 9 < 10).
        let p = predict(&tasks(&[3.0, 7.0, 1.0, 5.0, 4.0]), 2);
        assert_eq!(p.makespan, 10.0);
        assert_eq!(p.total, 20.0);
        assert_eq!(p.lower_bound, 10.0);
        let c = p.critical.unwrap();
        assert_eq!((c.task, c.group, c.end), (0, 0, 10.0));
    }

    #[test]
    fn the_slowest_point_bounds_many_groups() {
        let t = tasks(&[800.0, 5.0, 5.0, 5.0, 20.0]);
        let p = predict(&t, 64);
        assert_eq!(p.makespan, 800.0);
        assert_eq!(p.longest, Some(0));
        assert_eq!(p.lower_bound, 800.0);
        // One group: everything in a row.
        assert_eq!(predict(&t, 1).makespan, 835.0);
    }

    #[test]
    fn lpt_stays_within_its_bound_of_the_optimum() {
        // The classic worst case of LPT on 2 groups: 3, 3, 2, 2, 2 (optimum 6, LPT 7 ≤ 4/3·6).
        let p = predict(&tasks(&[3.0, 3.0, 2.0, 2.0, 2.0]), 2);
        assert_eq!(p.makespan, 7.0);
        assert!(p.makespan <= (4.0 / 3.0 - 1.0 / 6.0) * 6.0 + 1e-12);
    }
}
