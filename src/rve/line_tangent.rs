//! The non-local part of the steady-sliding Jacobian: the history coupling along the material
//! lines (docs/theory.md §16, the line-coupled tangent).
//!
//! At a point `q` of a line the stress is `S_q = S_vol + (1 + δ_q) S_iso,q + H_q` with
//! `H_q + δ_q S_iso,q = γ Σ_k W_qk S_iso,k` ([`crate::material::steady::line_weights`], `γ` the
//! history coupling). The local tangent holds `(H, δ)` fixed; the rest of the exact Jacobian is
//!
//! ```text
//! ∂R_a/∂u_b |_lines = Σ_q Σ_k A_qa · W'_qk · G_kb,      W'_qk = γ W_qk − δ_q [q = k],
//! A_qa = w_q sym(F̄_qᵀ ∂F̄_q/∂u_a)      (how the residual of DOF a takes a stress at q),
//! G_kb = ∂S_iso/∂F (F̄_k) : ∂F̄_k/∂u_b  (how the isochoric stress at k moves with DOF b),
//! ```
//!
//! summed over the points `q`, `k` of each line. Every DOF of a row of elements along x thus
//! couples with every other DOF of that row: the pattern is a band of whole rows of elements
//! ([`LineTangent::add_pattern`]). `W` depends only on the positions along the line, the law and
//! the velocity: it is formed once per distinct line (lines with the same positions share it) and
//! velocity, and is the same linear map for every stress component. Plane strain needs only the
//! in-plane components `11, 22, 12` (the others meet no in-plane `∂F̄/∂u`).
//!
//! Each rank adds the rows of its own elements (`q` in its elements, `k` anywhere on the line);
//! rows owned by another rank reach it through the matrix's off-process insertion. The
//! insertion sequence is fixed: one block per row of elements, its rows the DOFs of this rank's
//! elements there, its columns all DOFs of the row.

use std::collections::HashMap;

use crate::assembly::{EvalError, MatrixInsert};
use crate::iga::{Dof, ElementEvaluator, ElementValues, Space};
use crate::material::steady::{line_weights, SteadyViscoelastic, STEADY_INPUTS};
use crate::mechanics::{point_deformations, Locking};

use super::steady::SteadyLines;

/// One row of elements along x.
#[derive(Clone, Debug)]
struct ElementRow {
    /// Its elements.
    elements: Vec<usize>,
    /// The global free DOFs of its elements, ascending.
    dofs: Vec<usize>,
    /// The DOFs of this rank's elements in it, ascending (the rows this rank inserts).
    own_dofs: Vec<usize>,
    /// The lines of quadrature points in it.
    lines: Vec<usize>,
}

/// The line-coupled part of the steady Jacobian (see the module documentation).
#[derive(Clone, Debug)]
pub struct LineTangent {
    rows: Vec<ElementRow>,
    /// Whether an element is this rank's.
    own: Vec<bool>,
    /// Per line, its index into `weights`.
    weights_of_line: Vec<usize>,
    /// The distinct positions along a line.
    positions: Vec<Vec<f64>>,
    /// `W` of each distinct line at `velocity` (row-major).
    weights: Vec<Vec<f64>>,
    /// The velocity the weights were formed at (NaN: not yet).
    velocity: f64,
    /// The symmetric stress components that enter (`SYM6_ORDER` indices).
    components: Vec<usize>,
    dim: usize,
    locking: Locking,
}

/// What the assembly of one row keeps per quadrature point.
struct PointTerms {
    /// `G_k`: `components × n_dof` (row-major).
    g: Vec<f64>,
    /// `A_q`: `n_dof × components` (row-major); empty for points of other ranks' elements.
    a: Vec<f64>,
    /// Local DOF → position in the row's DOFs (`usize::MAX`: fixed).
    map: Vec<usize>,
}

impl LineTangent {
    /// The rows of elements and lines of `lines` on the volume `volume`, the DOFs of `space`;
    /// `own` are this rank's elements.
    pub fn new(
        lines: &SteadyLines,
        volume: &mut ElementEvaluator<'_>,
        space: &Space,
        dim: usize,
        locking: Locking,
        own: &[usize],
    ) -> LineTangent {
        let n_elements = volume.n_items();
        let nq = volume.n_points_per_item();
        let mut is_own = vec![false; n_elements];
        for &e in own {
            is_own[e] = true;
        }
        let mut index: HashMap<(usize, usize), usize> = HashMap::new();
        let mut row_of_element = vec![0; n_elements];
        let mut rows: Vec<ElementRow> = Vec::new();
        let mut dofs = Vec::new();
        for e in 0..n_elements {
            let ev = volume.evaluate(e);
            let [_, ey, ez] = ev.element_multi_index;
            let r = *index.entry((ey, ez)).or_insert_with(|| {
                rows.push(ElementRow {
                    elements: Vec::new(),
                    dofs: Vec::new(),
                    own_dofs: Vec::new(),
                    lines: Vec::new(),
                });
                rows.len() - 1
            });
            row_of_element[e] = r;
            space.element_dofs(&ev.control_points, &mut dofs);
            let row = &mut rows[r];
            row.elements.push(e);
            let free = dofs.iter().filter_map(|d| d.free());
            if is_own[e] {
                let free: Vec<usize> = free.collect();
                row.own_dofs.extend_from_slice(&free);
                row.dofs.extend_from_slice(&free);
            } else {
                row.dofs.extend(free);
            }
        }
        for row in &mut rows {
            for v in [&mut row.dofs, &mut row.own_dofs] {
                v.sort_unstable();
                v.dedup();
            }
        }
        let mut positions: Vec<Vec<f64>> = Vec::new();
        let mut weights_of_line = Vec::with_capacity(lines.n_lines());
        for (l, points) in lines.lines().iter().enumerate() {
            rows[row_of_element[points[0] / nq]].lines.push(l);
            let x = lines.positions(l);
            let k = match positions.iter().position(|p| *p == x) {
                Some(k) => k,
                None => {
                    positions.push(x);
                    positions.len() - 1
                }
            };
            weights_of_line.push(k);
        }
        LineTangent {
            rows,
            own: is_own,
            weights_of_line,
            weights: Vec::new(),
            positions,
            velocity: f64::NAN,
            components: if dim == 2 {
                vec![0, 1, 5]
            } else {
                (0..6).collect()
            },
            dim,
            locking,
        }
    }

    /// Adds the band's columns to the owned rows `rows` (row `owned.start + i` at `rows[i]`):
    /// every DOF of a row of elements couples with every DOF of that row.
    pub fn add_pattern(&self, owned: &std::ops::Range<usize>, rows: &mut [Vec<usize>]) {
        for row in &self.rows {
            for &g in &row.dofs {
                if owned.contains(&g) {
                    rows[g - owned.start].extend_from_slice(&row.dofs);
                }
            }
        }
    }

    /// Forms the weights at `velocity` unless they are those already held.
    fn update_weights(&mut self, law: &SteadyViscoelastic<'_>, velocity: f64, length: f64) {
        if self.velocity == velocity && self.weights.len() == self.positions.len() {
            return;
        }
        self.weights = self
            .positions
            .iter()
            .map(|x| line_weights(law.law, velocity, length, x))
            .collect();
        self.velocity = velocity;
    }

    /// Adds the line-coupled part of the Jacobian at the state the steady `inputs` were
    /// evaluated at (`STEADY_INPUTS` values per point, `δ` last) into `matrix`, for this rank's
    /// elements. `u_local(values, out)` gathers an element's local displacements.
    #[allow(clippy::too_many_arguments)]
    pub fn assemble(
        &mut self,
        volume: &mut ElementEvaluator<'_>,
        space: &Space,
        lines: &SteadyLines,
        law: &SteadyViscoelastic<'_>,
        velocity: f64,
        coupling: f64,
        inputs: &[f64],
        u_local: &mut dyn FnMut(&ElementValues, &mut Vec<f64>),
        matrix: &mut dyn MatrixInsert,
    ) -> Result<(), EvalError> {
        self.update_weights(law, velocity, lines.length());
        let nq = volume.n_points_per_item();
        let nc = self.components.len();
        let mut local = Vec::new();
        let mut dofs = Vec::new();
        let mut values = Vec::new();
        let mut position: HashMap<usize, usize> = HashMap::new();
        for row in &self.rows {
            if row.own_dofs.is_empty() {
                continue;
            }
            let n_row = row.dofs.len();
            position.clear();
            position.extend(row.dofs.iter().enumerate().map(|(i, &g)| (g, i)));
            // G_k (every element of the row) and A_q (this rank's elements), per point.
            let mut terms: HashMap<usize, PointTerms> = HashMap::new();
            for &e in &row.elements {
                let ev = volume.evaluate(e);
                u_local(ev, &mut local);
                let points = point_deformations(ev, &local, self.dim, self.locking)
                    .map_err(|err| EvalError::Domain(err.to_string()))?;
                space.element_dofs(&ev.control_points, &mut dofs);
                let map: Vec<usize> = dofs
                    .iter()
                    .map(|d| match d {
                        Dof::Free(g) => position[g],
                        Dof::Fixed => usize::MAX,
                    })
                    .collect();
                let n_dof = map.len();
                for (q, pt) in points.iter().enumerate() {
                    let fb = &pt.deformation_gradient;
                    let ds = law.isochoric_stress_tangent(fb).map_err(|err| {
                        EvalError::Domain(format!("element {e}, point {q}: {err}"))
                    })?;
                    let mut g = vec![0.0; nc * n_dof];
                    for (c, &comp) in self.components.iter().enumerate() {
                        for (b, d) in pt.derivative.iter().enumerate() {
                            g[c * n_dof + b] = (0..9).map(|rc| ds[comp][rc] * d[rc]).sum();
                        }
                    }
                    let mut a = Vec::new();
                    if self.own[e] {
                        a = vec![0.0; n_dof * nc];
                        for (i, d) in pt.derivative.iter().enumerate() {
                            // M = F̄ᵀ ∂F̄/∂u_i; a symmetric stress contracts with sym(M).
                            let m = |k: usize, j: usize| -> f64 {
                                (0..3).map(|r| fb[(r, k)] * d[3 * r + j]).sum()
                            };
                            for (c, &comp) in self.components.iter().enumerate() {
                                let (ka, kb) = crate::material::SYM6_ORDER[comp];
                                let v = if ka == kb {
                                    m(ka, ka)
                                } else {
                                    m(ka, kb) + m(kb, ka)
                                };
                                a[i * nc + c] = pt.weight * v;
                            }
                        }
                    }
                    terms.insert(
                        e * nq + q,
                        PointTerms {
                            g,
                            a,
                            map: map.clone(),
                        },
                    );
                }
            }
            // M_R = Σ_lines Σ_q Â_q Σ_k W'_qk Ĝ_k over this rank's q.
            let mut block = vec![0.0; n_row * n_row];
            let mut t = vec![0.0; nc * n_row];
            for &l in &row.lines {
                let points = &lines.lines()[l];
                let n = points.len();
                let w = &self.weights[self.weights_of_line[l]];
                for (i, &pq) in points.iter().enumerate() {
                    let tq = &terms[&pq];
                    if tq.a.is_empty() {
                        continue;
                    }
                    t.iter_mut().for_each(|v| *v = 0.0);
                    for (j, &pk) in points.iter().enumerate() {
                        let mut wij = coupling * w[i * n + j];
                        if i == j {
                            wij -= inputs[pq * STEADY_INPUTS + 6];
                        }
                        if wij == 0.0 {
                            continue;
                        }
                        let tk = &terms[&pk];
                        let n_dof = tk.map.len();
                        for c in 0..nc {
                            let (gc, tc) = (&tk.g[c * n_dof..(c + 1) * n_dof], &mut t[c * n_row..]);
                            for (b, &col) in tk.map.iter().enumerate() {
                                if col != usize::MAX {
                                    tc[col] += wij * gc[b];
                                }
                            }
                        }
                    }
                    for (a, &r) in tq.map.iter().enumerate() {
                        if r == usize::MAX {
                            continue;
                        }
                        let out = &mut block[r * n_row..(r + 1) * n_row];
                        for c in 0..nc {
                            let s = tq.a[a * nc + c];
                            if s == 0.0 {
                                continue;
                            }
                            for (o, v) in out.iter_mut().zip(&t[c * n_row..(c + 1) * n_row]) {
                                *o += s * v;
                            }
                        }
                    }
                }
            }
            values.clear();
            for g in &row.own_dofs {
                let r = position[g];
                values.extend_from_slice(&block[r * n_row..(r + 1) * n_row]);
            }
            let rows: Vec<Dof> = row.own_dofs.iter().map(|&g| Dof::Free(g)).collect();
            let cols: Vec<Dof> = row.dofs.iter().map(|&g| Dof::Free(g)).collect();
            matrix.add_matrix_block(&rows, &cols, &values)?;
        }
        Ok(())
    }
}
