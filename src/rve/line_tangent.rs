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
//! **The band.** In 3D whole rows of elements are too wide to assemble (a row of `n_x` elements
//! couples `(2p+1)²·n_x·3` columns per matrix row). `W_qk` decays upstream of `q` with the
//! branches' relaxation lengths `vτ_i`, so the band keeps, for each point `q`, only the partners
//! `k` with `|W_qk| ≥ ε·max_k |W_qk|` ([`LineTangent::banded`]): a preconditioner that carries
//! the coupling within the relaxation length, for the Jacobian-free Newton–Krylov solve. Its
//! pattern is, per element, the DOFs of the elements its points keep partners in.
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

/// The truncation of the line coupling to the partners that matter (see the module
/// documentation).
#[derive(Clone, Debug)]
struct Band {
    /// Per distinct positions (as `positions`), per point `i`, the kept partners `j`.
    kept: Vec<Vec<Vec<usize>>>,
    /// Per own element, the global free DOFs of the elements its points keep partners in,
    /// ascending (the columns of its rows).
    columns: HashMap<usize, Vec<usize>>,
    /// Per own element, its own free DOFs (the rows it adds to).
    rows: HashMap<usize, Vec<usize>>,
}

/// The line-coupled part of the steady Jacobian (see the module documentation).
#[derive(Clone, Debug)]
pub struct LineTangent {
    rows: Vec<ElementRow>,
    /// The truncation to a band (`None`: the whole coupling along each line).
    band: Option<Band>,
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
            band: None,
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

    /// The coupling truncated to the partners `k` of each point `q` with
    /// `|W_qk| ≥ tolerance·max_k |W_qk|`, the weights formed with `law` at `velocity` (the band
    /// keeps that pattern at any later velocity). `volume` and `space` as in [`Self::new`];
    /// `owned` are the rows this rank owns (for the pattern).
    #[allow(clippy::too_many_arguments)]
    pub fn banded(
        mut self,
        owned: &std::ops::Range<usize>,
        volume: &mut ElementEvaluator<'_>,
        space: &Space,
        lines: &SteadyLines,
        law: &SteadyViscoelastic<'_>,
        velocity: f64,
        tolerance: f64,
    ) -> LineTangent {
        self.update_weights(law, velocity, lines.length());
        let kept: Vec<Vec<Vec<usize>>> = self
            .positions
            .iter()
            .zip(&self.weights)
            .map(|(x, w)| {
                let n = x.len();
                (0..n)
                    .map(|i| {
                        let row = &w[i * n..(i + 1) * n];
                        let largest = row.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                        (0..n)
                            .filter(|&j| j == i || row[j].abs() >= tolerance * largest)
                            .collect()
                    })
                    .collect()
            })
            .collect();
        let nq = volume.n_points_per_item();
        let mut partners: HashMap<usize, Vec<usize>> = HashMap::new();
        for row in &self.rows {
            for &l in &row.lines {
                let points = &lines.lines()[l];
                let keep = &kept[self.weights_of_line[l]];
                for (i, &pq) in points.iter().enumerate() {
                    let e = pq / nq;
                    let list = partners.entry(e).or_default();
                    list.extend(keep[i].iter().map(|&j| points[j] / nq));
                }
            }
        }
        let mut element_dofs: HashMap<usize, Vec<usize>> = HashMap::new();
        let mut dofs = Vec::new();
        let mut columns = HashMap::new();
        let mut rows = HashMap::new();
        for (e, mut list) in partners {
            let ev = volume.evaluate(e);
            space.element_dofs(&ev.control_points, &mut dofs);
            let own: Vec<usize> = dofs.iter().filter_map(|d| d.free()).collect();
            // Kept for this rank's elements (it inserts their rows) and for the elements that
            // add to rows this rank owns (its pattern).
            if !self.own[e] && !own.iter().any(|g| owned.contains(g)) {
                continue;
            }
            rows.insert(e, own);
            list.sort_unstable();
            list.dedup();
            let mut cols = Vec::new();
            for k in list {
                let free = element_dofs.entry(k).or_insert_with(|| {
                    let ev = volume.evaluate(k);
                    space.element_dofs(&ev.control_points, &mut dofs);
                    dofs.iter().filter_map(|d| d.free()).collect()
                });
                cols.extend_from_slice(free);
            }
            cols.sort_unstable();
            cols.dedup();
            columns.insert(e, cols);
        }
        self.band = Some(Band {
            kept,
            columns,
            rows,
        });
        self
    }

    /// Adds the coupling's columns to the owned rows `rows` (row `owned.start + i` at `rows[i]`):
    /// every DOF of a row of elements couples with every DOF of that row (the band: with the
    /// DOFs of the partners of its elements).
    pub fn add_pattern(&self, owned: &std::ops::Range<usize>, rows: &mut [Vec<usize>]) {
        if let Some(band) = &self.band {
            // A DOF's row takes the columns of every element around it: merged as they come
            // (sorted, without repeats) once a row has grown long, so that the pattern never
            // holds the repeats of all its elements at once.
            for (e, cols) in &band.columns {
                for &g in &band.rows[e] {
                    if owned.contains(&g) {
                        let row = &mut rows[g - owned.start];
                        row.extend_from_slice(cols);
                        if row.len() > 4 * cols.len() {
                            row.sort_unstable();
                            row.dedup();
                        }
                    }
                }
            }
            return;
        }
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
        if self.band.is_some() {
            return self.assemble_band(
                volume, space, lines, law, velocity, coupling, inputs, u_local, matrix,
            );
        }
        self.update_weights(law, velocity, lines.length());
        let nc = self.components.len();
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
            let terms = self.point_terms(volume, space, law, row, u_local, |g| position[&g])?;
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
                        add_partner(&mut t, n_row, wij, &tk.g, &tk.map);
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

    /// `G_k` of every point of the elements of `row` and `A_q` of the points of this rank's
    /// elements, with each element's local DOFs mapped by `column(global DOF)` (fixed DOFs:
    /// `usize::MAX`).
    fn point_terms(
        &self,
        volume: &mut ElementEvaluator<'_>,
        space: &Space,
        law: &SteadyViscoelastic<'_>,
        row: &ElementRow,
        u_local: &mut dyn FnMut(&ElementValues, &mut Vec<f64>),
        column: impl Fn(usize) -> usize,
    ) -> Result<HashMap<usize, PointTerms>, EvalError> {
        let nq = volume.n_points_per_item();
        let nc = self.components.len();
        let mut local = Vec::new();
        let mut dofs = Vec::new();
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
                    Dof::Free(g) => column(*g),
                    Dof::Fixed => usize::MAX,
                })
                .collect();
            let n_dof = map.len();
            for (q, pt) in points.iter().enumerate() {
                let fb = &pt.deformation_gradient;
                let ds = law
                    .isochoric_stress_tangent(fb)
                    .map_err(|err| EvalError::Domain(format!("element {e}, point {q}: {err}")))?;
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
        Ok(terms)
    }

    /// [`Self::assemble`] of the band: per element of this rank, its rows and the columns of its
    /// partners' elements, from the kept partners of its points only.
    #[allow(clippy::too_many_arguments)]
    fn assemble_band(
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
        let Some(band) = &self.band else {
            return Ok(());
        };
        let nq = volume.n_points_per_item();
        let nc = self.components.len();
        let mut slot: HashMap<usize, (usize, usize)> = HashMap::new();
        let mut column_of: HashMap<usize, usize> = HashMap::new();
        let mut block = Vec::new();
        let mut t = Vec::new();
        let mut a_rows = Vec::new();
        for row in &self.rows {
            if row.own_dofs.is_empty() {
                continue;
            }
            let terms = self.point_terms(volume, space, law, row, u_local, |g| g)?;
            // Point → (line, position on it).
            slot.clear();
            for &l in &row.lines {
                for (i, &pq) in lines.lines()[l].iter().enumerate() {
                    slot.insert(pq, (l, i));
                }
            }
            for &e in &row.elements {
                if !self.own[e] {
                    continue;
                }
                let (rows, cols) = (&band.rows[&e], &band.columns[&e]);
                let n_cols = cols.len();
                column_of.clear();
                column_of.extend(cols.iter().enumerate().map(|(i, &g)| (g, i)));
                // Each partner element's local DOFs as columns of this element's block.
                let mut partner_columns: HashMap<usize, Vec<usize>> = HashMap::new();
                // T: per point and component, the row Σ_k W'_qk G_k over the block's columns
                // (column-major n_cols × (nq·nc)); A: per point and component, the rows' weights
                // (column-major (nq·nc) × rows). The product T·A, column-major n_cols × rows, is
                // the block row-major.
                let k_len = nq * nc;
                t.clear();
                t.resize(n_cols * k_len, 0.0);
                a_rows.clear();
                a_rows.resize(k_len * rows.len(), 0.0);
                for qe in 0..nq {
                    let pq = e * nq + qe;
                    let (l, i) = slot[&pq];
                    let points = &lines.lines()[l];
                    let n = points.len();
                    let w = &self.weights[self.weights_of_line[l]];
                    let tq = &terms[&pq];
                    let tp = &mut t[qe * nc * n_cols..(qe + 1) * nc * n_cols];
                    for &j in &band.kept[self.weights_of_line[l]][i] {
                        let mut wij = coupling * w[i * n + j];
                        if i == j {
                            wij -= inputs[pq * STEADY_INPUTS + 6];
                        }
                        if wij == 0.0 {
                            continue;
                        }
                        let pk = points[j];
                        let tk = &terms[&pk];
                        let map = partner_columns.entry(pk / nq).or_insert_with(|| {
                            tk.map
                                .iter()
                                .map(|&g| {
                                    if g == usize::MAX {
                                        usize::MAX
                                    } else {
                                        column_of[&g]
                                    }
                                })
                                .collect()
                        });
                        add_partner(tp, n_cols, wij, &tk.g, map);
                    }
                    let mut r = 0;
                    for (a, &g) in tq.map.iter().enumerate() {
                        if g == usize::MAX {
                            continue;
                        }
                        let column = &mut a_rows[r * k_len + qe * nc..r * k_len + (qe + 1) * nc];
                        column.copy_from_slice(&tq.a[a * nc..(a + 1) * nc]);
                        r += 1;
                    }
                }
                let product = nalgebra::DMatrixView::from_slice(&t, n_cols, k_len)
                    * nalgebra::DMatrixView::from_slice(&a_rows, k_len, rows.len());
                block.clear();
                block.extend_from_slice(product.as_slice());
                let row_dofs: Vec<Dof> = rows.iter().map(|&g| Dof::Free(g)).collect();
                let col_dofs: Vec<Dof> = cols.iter().map(|&g| Dof::Free(g)).collect();
                matrix.add_matrix_block(&row_dofs, &col_dofs, &block)?;
            }
        }
        Ok(())
    }
}

/// `t_c += w · G_k,c` for each stress component `c` (rows of `t` of length `stride`), the
/// partner's local DOFs at the columns `map` (`usize::MAX`: fixed, skipped); `g` holds `G_k`
/// row-major, components × local DOFs.
fn add_partner(t: &mut [f64], stride: usize, w: f64, g: &[f64], map: &[usize]) {
    let n_dof = map.len();
    for (c, gc) in g.chunks_exact(n_dof).enumerate() {
        let tc = &mut t[c * stride..(c + 1) * stride];
        for (&col, &gb) in map.iter().zip(gc) {
            if col != usize::MAX {
                tc[col] += w * gb;
            }
        }
    }
}
