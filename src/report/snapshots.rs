//! VTK snapshots of a run: the deformed RVE and the rigid surface every `output.vtk_every` steps,
//! gathered on rank 0, with a `.pvd` collection for ParaView; an [`Observer`] of the load path.

use std::path::Path;

use crate::assembly::{NewtonSolver, NonlinearSystem};
use crate::friction::observe::Observer;
use crate::friction::schedule::Step;
use crate::friction::StepRecord;
use crate::rve::{RveProblem, RveSpec};

use super::vtk;
/// VTK snapshots every `every` steps: each rank writes the piece of its elements (on one rank
/// the whole frame `step_N.vts`; on several `step_N_rR.vts`, and the first rank the master
/// `step_N.pvts`), with the cell fields `J` and `cauchy_stress`; with a surface, the first rank
/// writes it beside each frame.
pub struct VtkSnapshots<'d> {
    dir: Option<&'d Path>,
    every: usize,
    rank: usize,
    ranks: usize,
    surface: Option<vtk::SurfaceFrame>,
    /// `(time, part, file)` of the collection.
    written: Vec<(f64, usize, String)>,
}

impl<'d> VtkSnapshots<'d> {
    pub fn new(dir: Option<&'d Path>, every: usize) -> Self {
        VtkSnapshots {
            dir: dir.filter(|_| every > 0),
            every,
            rank: 0,
            ranks: 1,
            surface: None,
            written: Vec::new(),
        }
    }

    /// Snapshots of a run on `ranks` ranks, written by `rank`.
    pub fn on_rank(mut self, rank: usize, ranks: usize) -> Self {
        (self.rank, self.ranks) = (rank, ranks);
        self
    }

    /// The file the collection names for the snapshot after step `number`.
    fn frame_file(&self, number: usize) -> String {
        if self.ranks == 1 {
            frame_name(number)
        } else {
            format!("step_{number:05}.pvts")
        }
    }

    /// Draws the rigid surface `frame` beside each snapshot.
    pub fn with_surface(mut self, frame: vtk::SurfaceFrame) -> Self {
        self.surface = Some(frame);
        self
    }

    /// The collection entries of the snapshot after step `number` at `time`.
    fn entries(&self, number: usize, time: f64) -> Vec<(f64, usize, String)> {
        let mut e = vec![(time, 0, self.frame_file(number))];
        if self.surface.is_some() {
            e.push((time, 1, surface_name(number)));
        }
        e
    }

    /// The snapshots of a run of `spec` on `ranks` ranks written by `rank` into `dir` every
    /// `every` steps, with the rigid surface drawn beside each (eight points per element edge
    /// along the face).
    pub fn of_run(
        dir: Option<&'d Path>,
        every: usize,
        spec: &RveSpec,
        rank: usize,
        ranks: usize,
    ) -> Self {
        VtkSnapshots::new(dir, every)
            .on_rank(rank, ranks)
            .with_surface(vtk::SurfaceFrame {
                shape: spec.surface.clone(),
                drop: spec.surface_drop,
                length: spec.length,
                width: spec.width,
                samples: [
                    8 * spec.elements[0] + 1,
                    8 * spec.elements.get(2).copied().unwrap_or(1) + 1,
                ],
            })
    }
}

/// The file name of the snapshot after step `number`.
fn frame_name(number: usize) -> String {
    format!("step_{number:05}.vts")
}

/// The file name of the rigid surface after step `number`.
fn surface_name(number: usize) -> String {
    format!("surface_{number:05}.vts")
}

/// Removes the snapshots `step_N.vts`, `step_N.pvts`, `step_N_rR.vts` and `surface_N.vts` in
/// `dir` whose step `N` satisfies `which`, and the collection `rve.pvd` when any are removed
/// (other files stay).
pub fn remove_frames(dir: &Path, which: impl Fn(usize) -> bool) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut removed = false;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let number = name
            .strip_prefix("step_")
            .or_else(|| name.strip_prefix("surface_"))
            .filter(|n| n.ends_with(".vts") || n.ends_with(".pvts"))
            .and_then(|n| {
                let digits: String = n.chars().take_while(char::is_ascii_digit).collect();
                digits.parse::<usize>().ok()
            });
        if number.is_some_and(&which) && std::fs::remove_file(e.path()).is_ok() {
            removed = true;
        }
    }
    if removed {
        let _ = std::fs::remove_file(dir.join("rve.pvd"));
    }
}

impl Observer for VtkSnapshots<'_> {
    /// Removes the frames written so far (on the first rank; the other ranks' pieces too) and
    /// forgets them.
    fn restart(&mut self, root: bool) {
        if let (Some(dir), true) = (self.dir, root) {
            let numbers: Vec<usize> = self
                .written
                .iter()
                .filter_map(|(_, _, name)| {
                    let digits: String = name
                        .trim_start_matches(|c: char| !c.is_ascii_digit())
                        .chars()
                        .take_while(char::is_ascii_digit)
                        .collect();
                    digits.parse().ok()
                })
                .collect();
            remove_frames(dir, |n| numbers.contains(&n));
        }
        self.written.clear();
    }

    /// Continues the snapshots of a run resumed after `steps`: the collection lists the frames
    /// written up to there, and on the first rank (`root`) the frames the interrupted run wrote
    /// after its checkpoint are removed.
    fn resume(&mut self, steps: &[StepRecord], root: bool) {
        let Some(dir) = self.dir else {
            return;
        };
        self.written = (self.every..=steps.len())
            .step_by(self.every)
            .flat_map(|n| self.entries(n, steps[n - 1].time))
            .collect();
        if root {
            remove_frames(dir, |n| n > steps.len());
        }
    }

    /// A snapshot of the final state of a run as step `number`, whatever the interval.
    fn final_state(
        &mut self,
        step: &Step,
        record: &StepRecord,
        number: usize,
        solver: &mut dyn NewtonSolver,
        problem: &mut RveProblem,
    ) -> Result<(), String> {
        let every = self.every;
        self.every = 1;
        let written = self.step(step, record, number, solver, problem);
        self.every = every;
        written
    }

    fn step(
        &mut self,
        step: &Step,
        _: &StepRecord,
        number: usize,
        solver: &mut dyn NewtonSolver,
        problem: &mut RveProblem,
    ) -> Result<(), String> {
        let Some(dir) = self.dir else {
            return Ok(());
        };
        if number % self.every != 0 {
            return Ok(());
        }
        // Every rank: its share of the solution with the neighbours' DOFs it reads (collective),
        // the cell fields of its elements, its piece.
        let read = solver.read_values(&*problem)?;
        let fields = problem
            .element_fields(&read)
            .map_err(|e| format!("VTK cell fields at step {number}: {e:?}"))?;
        let pressures = problem
            .nodal_contact_pressures(&read)
            .map_err(|e| format!("VTK contact pressures at step {number}: {e:?}"))?;
        let rve = problem.rve();
        let patch = &rve.patch;
        let mut nodal = vec![0.0; patch.n_control_points()];
        for (cp, p) in pressures {
            nodal[cp] = p;
        }
        let block = vtk::ElementBlock::of(patch, problem.elements())?;
        let nel = patch.n_elements_per_direction();
        let span = [0, 1, 2].map(|d| block.hi[d] - block.lo[d]);
        let n = fields.len();
        let (mut jacobian, mut cauchy_stress, mut dissipation) =
            (vec![0.0; n], vec![[0.0; 9]; n], vec![0.0; n]);
        for (&e, (j, sigma, d)) in problem.elements().iter().zip(&fields) {
            let idx = crate::iga::patch::multi_index(e, nel);
            let at = (idx[0] - block.lo[0])
                + span[0] * ((idx[1] - block.lo[1]) + span[1] * (idx[2] - block.lo[2]));
            jacobian[at] = *j;
            cauchy_stress[at] = *sigma;
            dissipation[at] = *d;
        }
        let indices = problem.read_indices();
        let value = |g: usize| indices.binary_search(&g).map_or(0.0, |k| read[k]);
        let piece = if self.ranks == 1 {
            frame_name(number)
        } else {
            format!("step_{number:05}_r{}.vts", self.rank)
        };
        let cell_fields = vtk::ElementFields {
            jacobian: &jacobian,
            cauchy_stress: &cauchy_stress,
            dissipation_rate: &dissipation,
        };
        vtk::write_piece(
            &dir.join(&piece),
            patch,
            &rve.space,
            &value,
            &|cp| nodal[cp],
            &block,
            Some(&cell_fields),
            step.time,
        )
        .map_err(|e| format!("writing {}: {e}", dir.join(&piece).display()))?;
        if self.rank != 0 {
            return Ok(());
        }
        if self.ranks > 1 {
            let parts = rve
                .element_partition(self.ranks)
                .map_err(|e| format!("VTK pieces: {e}"))?;
            let pieces = parts
                .iter()
                .enumerate()
                .map(|(r, elements)| {
                    vtk::ElementBlock::of(patch, elements)
                        .map(|b| (b, format!("step_{number:05}_r{r}.vts")))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let path = dir.join(self.frame_file(number));
            vtk::write_master(&path, patch, &pieces, true, step.time)
                .map_err(|e| format!("writing {}: {e}", path.display()))?;
        }
        if let Some(frame) = &self.surface {
            let path = dir.join(surface_name(number));
            vtk::write_surface(&path, frame, step.target.shift, step.time)
                .map_err(|e| format!("writing {}: {e}", path.display()))?;
        }
        let entries = self.entries(number, step.time);
        self.written.extend(entries);
        vtk::write_collection(&dir.join("rve.pvd"), &self.written)
            .map_err(|e| format!("writing {}: {e}", dir.join("rve.pvd").display()))?;
        Ok(())
    }
}
