//! The unknowns of the RVE problem and their structure: which values a rank reads, the owned
//! range, the Jacobian's non-zero pattern, the rigid-body near null space and the named fields of
//! a field split (displacement, plate, multiplier, pressure).

use std::ops::Range;

use crate::assembly::Field;
use crate::contact::ContactFace;
use crate::iga::Dof;

use super::super::discretization::Rve;
use super::super::spec::SpecError;
use super::volume::Volume;
use super::RveProblem;

/// The global indices a rank reads, every DOF of its elements and of the whole contact face (all
/// unknowns in steady sliding when the material lines cross ranks: a history depends on its
/// whole line), and global index →
/// position among them (`usize::MAX`: not read). The multipliers and pressures are always read.
pub(super) fn read_indices(
    rve: &Rve,
    volume: &Volume<'_>,
    face: &ContactFace<'_>,
    n_unknowns: usize,
) -> (Vec<usize>, Vec<usize>) {
    let mut needed = vec![false; rve.n_dofs()];
    let mut mark = |cps: &[usize]| {
        for &cp in cps {
            for c in 0..rve.dim {
                if let Dof::Free(g) = rve.space.dof(cp, c) {
                    needed[g] = true;
                }
            }
        }
    };
    volume.control_points(&mut mark);
    for cps in face.element_control_points() {
        mark(&cps);
    }
    needed.resize(n_unknowns, true);
    if volume.reads_every_unknown() {
        // The history of every point depends on its whole line, which crosses into other
        // ranks' elements: read everything.
        needed.iter_mut().for_each(|n| *n = true);
    }
    let read_indices: Vec<usize> = (0..n_unknowns).filter(|&g| needed[g]).collect();
    let mut read_position = vec![usize::MAX; n_unknowns];
    for (k, &g) in read_indices.iter().enumerate() {
        read_position[g] = k;
    }
    (read_indices, read_position)
}

impl RveProblem<'_> {
    /// This rank's owned unknowns: its DOF range of the [`super::Partition`], extended by the
    /// multipliers on the rank whose range ends at the last DOF.
    pub fn owned(&self) -> Range<usize> {
        self.owned.clone()
    }

    /// Number of pressure unknowns (0 unless `locking = "mixed"`); they follow the multipliers.
    pub fn n_pressures(&self) -> usize {
        self.volume.n_pressures()
    }

    /// The values this rank reads, taken from a full vector of all free DOFs (serial use).
    pub fn read_values(&self, full: &[f64]) -> Vec<f64> {
        self.read_indices.iter().map(|&g| full[g]).collect()
    }

    /// The Jacobian's exact non-zero pattern of the owned rows (global column indices).
    pub fn jacobian_pattern(&self) -> Result<Vec<Vec<usize>>, SpecError> {
        let n = self.rve.n_dofs();
        let dofs = self.owned.start.min(n)..self.owned.end.min(n);
        let pattern = self.rve.space.row_pattern(dofs);
        let mut rows: Vec<Vec<usize>> = self
            .owned
            .clone()
            .map(|r| {
                if r < n {
                    pattern.row(r).to_vec()
                } else {
                    Vec::new()
                }
            })
            .collect();
        self.face
            .add_pattern(&self.owned, &mut rows)
            .map_err(SpecError)?;
        self.volume.add_pattern(self.rve, &self.owned, &mut rows);
        Ok(rows
            .into_iter()
            .map(|mut r| {
                r.sort_unstable();
                r.dedup();
                r
            })
            .collect())
    }

    /// The rigid-body modes of the rubber on the owned unknowns (zero on multipliers and
    /// pressures), [`crate::assembly::NonlinearSystem::near_null_space`].
    pub(super) fn rigid_body_modes(&self) -> Vec<Vec<f64>> {
        let rve = self.rve;
        let dim = rve.dim;
        let points = rve.patch.control_points();
        let n = points.len().max(1) as f64;
        let mut centre = [0.0; 3];
        for p in points {
            for c in 0..3 {
                centre[c] += p[c] / n;
            }
        }
        // Rotation axes: e_z in 2D; e_x, e_y, e_z in 3D.
        let axes: &[usize] = if dim == 2 { &[2] } else { &[0, 1, 2] };
        let mode_value = |mode: usize, cp: usize, comp: usize| -> f64 {
            if mode < dim {
                return if comp == mode { 1.0 } else { 0.0 };
            }
            let axis = axes[mode - dim];
            let r: Vec<f64> = (0..3).map(|c| points[cp][c] - centre[c]).collect();
            // (e_axis × r)_comp
            let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
            if comp == a {
                -r[b]
            } else if comp == b {
                r[a]
            } else {
                0.0
            }
        };
        (0..dim + axes.len())
            .map(|mode| {
                self.owned
                    .clone()
                    .map(|g| {
                        if g >= rve.n_dofs() {
                            return 0.0; // multipliers
                        }
                        let (mut sum, mut count) = (0.0, 0.0);
                        for (cp, comp) in rve.space.members(g) {
                            sum += mode_value(mode, cp, comp);
                            count += 1.0;
                        }
                        sum / count
                    })
                    .collect()
            })
            .collect()
    }

    /// The named fields of the owned unknowns, [`crate::assembly::NonlinearSystem::fields`].
    pub(super) fn field_splits(&self) -> Vec<Field> {
        let space = &self.rve.space;
        let plate = self.rve.plate_dof;
        let n_dofs = self.rve.n_dofs();
        let displacement: Vec<usize> = self
            .owned
            .clone()
            .filter(|&g| g != plate && g < n_dofs)
            .collect();
        // Runs of `dim` consecutive indices that are the components 0..dim of one control point.
        let dim = self.rve.dim;
        let blocked = displacement.len() % dim == 0
            && displacement.chunks(dim).all(|run| {
                run.iter().enumerate().all(|(c, &g)| {
                    let mut m = space.members(g);
                    matches!((m.next(), m.next()), (Some((cp, comp)), None)
                        if comp == c && (c == 0 || g == run[0] + c) && space.dof(cp, 0) == Dof::Free(run[0]))
                })
            });
        let mut fields = vec![Field {
            name: "displacement",
            indices: displacement,
            block_size: if blocked { dim } else { 1 },
            near_null_space: true,
        }];
        fields.push(Field {
            name: "plate",
            indices: if self.owned.contains(&plate) {
                vec![plate]
            } else {
                Vec::new()
            },
            block_size: 1,
            near_null_space: false,
        });
        let n_contact = n_dofs + self.n_multipliers;
        if self.n_multipliers > 0 {
            fields.push(Field {
                name: "multiplier",
                indices: self
                    .owned
                    .clone()
                    .filter(|&g| g >= n_dofs && g < n_contact)
                    .collect(),
                block_size: 1,
                near_null_space: false,
            });
        }
        if self.volume.pressure().is_some() {
            fields.push(Field {
                name: "pressure",
                indices: self.owned.clone().filter(|&g| g >= n_contact).collect(),
                block_size: 1,
                near_null_space: false,
            });
        }
        fields
    }
}
