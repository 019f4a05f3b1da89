//! The element loop: basis tables, quadrature points on volume elements and boundary faces.
//!
//! Written once for 2D and 3D, volumes and faces. For each parametric direction `k`, a table holds the
//! `p_k+1` non-zero B-splines and their first derivatives at the Gauss points of every element of that
//! direction (`(p+1)` points per direction by default), mapped from `[−1, 1]` to the knot span
//! `[ξ_a, ξ_b]` by `ξ = ξ_a + (t+1)(ξ_b−ξ_a)/2`. An element's `(p+1)^d` tensor-product functions at a
//! point are products of table entries, made rational with the weights (see [`super::patch`]), then
//!
//! ```text
//! x = Σ_A R_A P_A,   J = Σ_A P_A ⊗ ∇_ξ R_A,   ∇_x R_A = J^{−T} ∇_ξ R_A,
//! volume:  dΩ = |det J| · Π_k (ξ_b−ξ_a)_k/2 · w_q
//! face ξ_k = const (Nanson):  dΓ = |det J| · |J^{−T} e_k| · Π_{l≠k} (ξ_b−ξ_a)_l/2 · w_q,
//!                               n = ± J^{−T} e_k / |J^{−T} e_k|  (+ on the upper side ξ_k = 1).
//! ```
//!
//! On a face, all `(p+1)^d` functions of the adjacent volume element are evaluated (those not
//! touching the face vanish there for open knot vectors), so gradients — needed for tractions — are
//! available too. Points carry a global index `item · n_points + q` (separate numberings for the
//! volume and for each side) to address per-point history arrays.

use super::patch::{linear_index, multi_index, Patch, PatchError, Side};
use super::quadrature::GaussLegendre;
use std::ops::Range;

/// What an [`ElementEvaluator`] integrates over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Domain {
    /// All elements of the patch.
    Volume,
    /// The boundary faces on one side of an open direction.
    Face(Side),
}

#[derive(Debug, Clone, Default)]
struct DirectionTable {
    n_basis: usize,
    n_points: usize,
    spans: Vec<usize>,
    values: Vec<f64>,
    derivatives: Vec<f64>,
    weights: Vec<f64>,
}

impl DirectionTable {
    fn trivial(n_elements: usize) -> Self {
        DirectionTable {
            n_basis: 1,
            n_points: 1,
            spans: vec![0; n_elements],
            values: vec![1.0; n_elements],
            derivatives: vec![0.0; n_elements],
            weights: vec![1.0; n_elements],
        }
    }
}

/// Values at one quadrature point of one element.
#[derive(Debug, Clone, Copy)]
pub struct QuadPoint<'a> {
    /// Global point index (per domain) for history arrays.
    pub index: usize,
    /// Physical position (zero-padded in 2D).
    pub position: [f64; 3],
    /// Quadrature weight × measure (`|det J|`, or the surface measure on faces).
    pub weight: f64,
    /// Outward unit normal on faces (zero for volume points).
    pub normal: [f64; 3],
    /// Values `R_a` of the element's local basis functions.
    pub basis: &'a [f64],
    /// Physical gradients `∇R_a` (zero-padded in 2D).
    pub gradients: &'a [[f64; 3]],
    /// `det J` of the geometry map at the point.
    pub det_jacobian: f64,
}

/// All quadrature data of one element (or face), produced by [`ElementEvaluator::evaluate`].
#[derive(Debug, Clone, Default)]
pub struct ElementValues {
    /// Item number within the evaluator's domain (element index for volumes, face number for faces).
    pub item: usize,
    /// Index of the (adjacent) volume element.
    pub element: usize,
    /// Per-direction element numbers.
    pub element_multi_index: [usize; 3],
    /// Unique control points of the local basis functions (local order: first direction slowest).
    pub control_points: Vec<usize>,
    n_basis: usize,
    n_points: usize,
    positions: Vec<[f64; 3]>,
    weights: Vec<f64>,
    normals: Vec<[f64; 3]>,
    det: Vec<f64>,
    basis: Vec<f64>,
    gradients: Vec<[f64; 3]>,
}

impl ElementValues {
    /// Number of local basis functions `(p+1)^d`.
    pub fn n_basis(&self) -> usize {
        self.n_basis
    }
    /// Number of quadrature points.
    pub fn n_points(&self) -> usize {
        self.n_points
    }
    /// Quadrature point `q`.
    #[inline]
    pub fn point(&self, q: usize) -> QuadPoint<'_> {
        let nb = self.n_basis;
        QuadPoint {
            index: self.item * self.n_points + q,
            position: self.positions[q],
            weight: self.weights[q],
            normal: self.normals[q],
            basis: &self.basis[q * nb..(q + 1) * nb],
            gradients: &self.gradients[q * nb..(q + 1) * nb],
            det_jacobian: self.det[q],
        }
    }
    /// All quadrature points.
    pub fn points(&self) -> impl Iterator<Item = QuadPoint<'_>> + '_ {
        (0..self.n_points).map(move |q| self.point(q))
    }
}

/// Evaluates basis functions, geometry and quadrature weights element by element.
#[derive(Debug, Clone)]
pub struct ElementEvaluator<'p> {
    patch: &'p Patch,
    domain: Domain,
    tables: [DirectionTable; 3],
    items: Vec<usize>,
    values: ElementValues,
    local_points: Vec<[f64; 3]>,
    local_weights: Vec<f64>,
    scratch: Vec<f64>,
}

impl<'p> ElementEvaluator<'p> {
    /// An evaluator over `domain` with `points_per_direction` Gauss points (default: degree + 1).
    pub fn new(
        patch: &'p Patch,
        domain: Domain,
        points_per_direction: Option<usize>,
    ) -> Result<Self, PatchError> {
        let dim = patch.dim();
        let items = match domain {
            Domain::Volume => Vec::new(),
            Domain::Face(side) => patch.side_elements(side)?,
        };
        let ne = patch.n_elements_per_direction();
        let mut tables: [DirectionTable; 3] = Default::default();
        for d in 0..3 {
            if d >= dim {
                tables[d] = DirectionTable::trivial(1);
                continue;
            }
            let kv = patch.knot_vector(d);
            let p = kv.degree();
            let nb = p + 1;
            let face_here = matches!(domain, Domain::Face(s) if s.direction() == d);
            let nq = if face_here {
                1
            } else {
                points_per_direction.unwrap_or(p + 1)
            };
            let rule = GaussLegendre::new(nq.max(1))
                .map_err(|e| PatchError::InvalidValue(e.to_string()))?;
            let mut t = DirectionTable {
                n_basis: nb,
                n_points: nq,
                ..Default::default()
            };
            let mut ders = vec![0.0; 2 * nb];
            for s in kv.elements() {
                t.spans.push(s.span);
                let half = 0.5 * (s.upper - s.lower);
                for q in 0..nq {
                    let (u, w) = if face_here {
                        let upper = matches!(domain, Domain::Face(side) if side.is_upper());
                        (if upper { s.upper } else { s.lower }, 1.0)
                    } else {
                        (
                            s.lower + (rule.points[q] + 1.0) * half,
                            rule.weights[q] * half,
                        )
                    };
                    kv.basis_derivatives_into(s.span, u, 1, &mut ders);
                    t.values.extend_from_slice(&ders[..nb]);
                    t.derivatives.extend_from_slice(&ders[nb..2 * nb]);
                    t.weights.push(w);
                }
            }
            debug_assert_eq!(t.spans.len(), ne[d]);
            tables[d] = t;
        }
        let nb = tables[0].n_basis * tables[1].n_basis * tables[2].n_basis;
        let nq = tables[0].n_points * tables[1].n_points * tables[2].n_points;
        let values = ElementValues {
            n_basis: nb,
            n_points: nq,
            control_points: vec![0; nb],
            positions: vec![[0.0; 3]; nq],
            weights: vec![0.0; nq],
            normals: vec![[0.0; 3]; nq],
            det: vec![0.0; nq],
            basis: vec![0.0; nq * nb],
            gradients: vec![[0.0; 3]; nq * nb],
            ..Default::default()
        };
        Ok(ElementEvaluator {
            patch,
            domain,
            tables,
            items,
            values,
            local_points: vec![[0.0; 3]; nb],
            local_weights: vec![0.0; nb],
            scratch: vec![0.0; 4 * nb],
        })
    }

    /// The patch.
    pub fn patch(&self) -> &'p Patch {
        self.patch
    }
    /// The integration domain.
    pub fn domain(&self) -> Domain {
        self.domain
    }
    /// Number of items (elements or faces).
    pub fn n_items(&self) -> usize {
        match self.domain {
            Domain::Volume => self.patch.n_elements(),
            Domain::Face(_) => self.items.len(),
        }
    }
    /// Quadrature points per item.
    pub fn n_points_per_item(&self) -> usize {
        self.values.n_points
    }
    /// Total number of quadrature points of the domain (size of per-point history arrays).
    pub fn n_points_total(&self) -> usize {
        self.n_items() * self.values.n_points
    }
    /// Local basis functions per item.
    pub fn n_basis_per_item(&self) -> usize {
        self.values.n_basis
    }
    /// Volume element of item `item`.
    pub fn volume_element(&self, item: usize) -> usize {
        match self.domain {
            Domain::Volume => item,
            Domain::Face(_) => self.items[item],
        }
    }

    /// Items assembled by each of `nranks` ranks: an item goes to the rank whose slab
    /// ([`Patch::element_partition`]) holds its volume element. Contiguous, disjoint, covering.
    pub fn partition(&self, nranks: usize) -> Result<Vec<Range<usize>>, PatchError> {
        let slabs = self.patch.element_partition(nranks)?;
        Ok(match self.domain {
            Domain::Volume => slabs,
            Domain::Face(_) => slabs
                .iter()
                .map(|s| {
                    let a = self.items.partition_point(|&e| e < s.start);
                    let b = self.items.partition_point(|&e| e < s.end);
                    a..b
                })
                .collect(),
        })
    }

    /// Evaluates item `item` (element index for [`Domain::Volume`], face number for faces).
    pub fn evaluate(&mut self, item: usize) -> &ElementValues {
        let patch = self.patch;
        let dim = patch.dim();
        let element = self.volume_element(item);
        let ne = patch.n_elements_per_direction();
        let eidx = multi_index(element, ne);
        let t = &self.tables;
        let nbd = [t[0].n_basis, t[1].n_basis, t[2].n_basis];
        let nqd = [t[0].n_points, t[1].n_points, t[2].n_points];
        let nb = nbd[0] * nbd[1] * nbd[2];
        // Local control points (extended copies for geometry, unique for DOFs).
        let next = patch.n_basis_extended();
        let mut first = [0usize; 3];
        for d in 0..3 {
            first[d] = t[d].spans[eidx[d].min(t[d].spans.len() - 1)] + 1 - nbd[d];
        }
        let v = &mut self.values;
        v.item = item;
        v.element = element;
        v.element_multi_index = eidx;
        let (cps, wts) = (patch.control_points(), patch.weights());
        let mut a = 0;
        for j0 in 0..nbd[0] {
            for j1 in 0..nbd[1] {
                for j2 in 0..nbd[2] {
                    let ext = [first[0] + j0, first[1] + j1, first[2] + j2];
                    let e = linear_index(ext, next);
                    v.control_points[a] = patch.unique_of_multi(ext);
                    self.local_points[a] = cps[e];
                    self.local_weights[a] = wts[e];
                    a += 1;
                }
            }
        }
        let face_dir = match self.domain {
            Domain::Face(side) => {
                Some((side.direction(), if side.is_upper() { 1.0 } else { -1.0 }))
            }
            Domain::Volume => None,
        };
        let (nw, rest) = self.scratch.split_at_mut(nb);
        let (dnw0, rest) = rest.split_at_mut(nb);
        let (dnw1, dnw2) = rest.split_at_mut(nb);
        let mut q = 0;
        for q0 in 0..nqd[0] {
            let o0 = (eidx[0].min(t[0].spans.len() - 1) * nqd[0] + q0) * nbd[0];
            let (v0, d0) = (
                &t[0].values[o0..o0 + nbd[0]],
                &t[0].derivatives[o0..o0 + nbd[0]],
            );
            let w0 = t[0].weights[o0 / nbd[0]];
            for q1 in 0..nqd[1] {
                let o1 = (eidx[1].min(t[1].spans.len() - 1) * nqd[1] + q1) * nbd[1];
                let (v1, d1) = (
                    &t[1].values[o1..o1 + nbd[1]],
                    &t[1].derivatives[o1..o1 + nbd[1]],
                );
                let w1 = t[1].weights[o1 / nbd[1]];
                for q2 in 0..nqd[2] {
                    let o2 = (eidx[2].min(t[2].spans.len() - 1) * nqd[2] + q2) * nbd[2];
                    let (v2, d2) = (
                        &t[2].values[o2..o2 + nbd[2]],
                        &t[2].derivatives[o2..o2 + nbd[2]],
                    );
                    let w2 = t[2].weights[o2 / nbd[2]];
                    // Weighted tensor-product values and parametric derivatives.
                    let (mut wsum, mut dw) = (0.0, [0.0; 3]);
                    let mut a = 0;
                    for j0 in 0..nbd[0] {
                        for j1 in 0..nbd[1] {
                            let n01 = v0[j0] * v1[j1];
                            let dn0 = d0[j0] * v1[j1];
                            let dn1 = v0[j0] * d1[j1];
                            for j2 in 0..nbd[2] {
                                let w = self.local_weights[a];
                                nw[a] = w * n01 * v2[j2];
                                dnw0[a] = w * dn0 * v2[j2];
                                dnw1[a] = w * dn1 * v2[j2];
                                dnw2[a] = w * n01 * d2[j2];
                                wsum += nw[a];
                                dw[0] += dnw0[a];
                                dw[1] += dnw1[a];
                                dw[2] += dnw2[a];
                                a += 1;
                            }
                        }
                    }
                    let inv_w = 1.0 / wsum;
                    let mut x = [0.0; 3];
                    let mut jac = [[0.0; 3]; 3];
                    let basis = &mut v.basis[q * nb..(q + 1) * nb];
                    for a in 0..nb {
                        let r = nw[a] * inv_w;
                        basis[a] = r;
                        let dr = [
                            (dnw0[a] - r * dw[0]) * inv_w,
                            (dnw1[a] - r * dw[1]) * inv_w,
                            (dnw2[a] - r * dw[2]) * inv_w,
                        ];
                        // Reuse the derivative slots for the rational derivatives.
                        dnw0[a] = dr[0];
                        dnw1[a] = dr[1];
                        dnw2[a] = dr[2];
                        let p = self.local_points[a];
                        for i in 0..dim {
                            x[i] += r * p[i];
                            for k in 0..dim {
                                jac[i][k] += p[i] * dr[k];
                            }
                        }
                    }
                    let (det, inv) = invert(&jac, dim);
                    let grads = &mut v.gradients[q * nb..(q + 1) * nb];
                    for a in 0..nb {
                        let dr = [dnw0[a], dnw1[a], dnw2[a]];
                        let mut g = [0.0; 3];
                        for i in 0..dim {
                            for k in 0..dim {
                                g[i] += dr[k] * inv[k][i];
                            }
                        }
                        grads[a] = g;
                    }
                    let mut weight = w0 * w1 * w2 * det.abs();
                    let mut normal = [0.0; 3];
                    if let Some((d, sign)) = face_dir {
                        let row = inv[d];
                        let norm = (row[0] * row[0] + row[1] * row[1] + row[2] * row[2]).sqrt();
                        weight *= norm;
                        for i in 0..dim {
                            normal[i] = sign * row[i] / norm;
                        }
                    }
                    v.positions[q] = x;
                    v.weights[q] = weight;
                    v.normals[q] = normal;
                    v.det[q] = det;
                    q += 1;
                }
            }
        }
        &self.values
    }
}

/// Determinant and inverse of the leading `dim × dim` block.
#[inline]
fn invert(j: &[[f64; 3]; 3], dim: usize) -> (f64, [[f64; 3]; 3]) {
    let mut inv = [[0.0; 3]; 3];
    if dim == 2 {
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let id = 1.0 / det;
        inv[0][0] = j[1][1] * id;
        inv[0][1] = -j[0][1] * id;
        inv[1][0] = -j[1][0] * id;
        inv[1][1] = j[0][0] * id;
        (det, inv)
    } else {
        let c00 = j[1][1] * j[2][2] - j[1][2] * j[2][1];
        let c01 = j[1][2] * j[2][0] - j[1][0] * j[2][2];
        let c02 = j[1][0] * j[2][1] - j[1][1] * j[2][0];
        let det = j[0][0] * c00 + j[0][1] * c01 + j[0][2] * c02;
        let id = 1.0 / det;
        inv[0][0] = c00 * id;
        inv[1][0] = c01 * id;
        inv[2][0] = c02 * id;
        inv[0][1] = (j[0][2] * j[2][1] - j[0][1] * j[2][2]) * id;
        inv[1][1] = (j[0][0] * j[2][2] - j[0][2] * j[2][0]) * id;
        inv[2][1] = (j[0][1] * j[2][0] - j[0][0] * j[2][1]) * id;
        inv[0][2] = (j[0][1] * j[1][2] - j[0][2] * j[1][1]) * id;
        inv[1][2] = (j[0][2] * j[1][0] - j[0][0] * j[1][2]) * id;
        inv[2][2] = (j[0][0] * j[1][1] - j[0][1] * j[1][0]) * id;
        (det, inv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iga::knots::Grading;

    #[test]
    fn volumes_areas_and_normals() {
        // Distorted interior + rational weights leave the boundary (hence area/perimeter) unchanged.
        for p in 1..=3 {
            let mut patch = Patch::rectangle(
                2.0,
                0.5,
                p,
                [p + 2, 3],
                &Grading::Geometric { ratio: 1.3 },
                false,
            )
            .unwrap();
            patch.distort_interior(0.02, 3).unwrap();
            let mut ev = ElementEvaluator::new(&patch, Domain::Volume, None).unwrap();
            let mut area = 0.0;
            let mut centroid_x = 0.0;
            for e in 0..ev.n_items() {
                let vals = ev.evaluate(e);
                for qp in vals.points() {
                    area += qp.weight;
                    centroid_x += qp.weight * qp.position[0];
                    let s: f64 = qp.basis.iter().sum();
                    assert!((s - 1.0).abs() < 1e-13);
                    let g: f64 = qp.gradients.iter().map(|g| g[0]).sum();
                    assert!(g.abs() < 1e-10);
                }
            }
            assert!((area - 1.0).abs() < 1e-12, "area {area}");
            assert!((centroid_x / area - 1.0).abs() < 1e-3);
            for &side in Side::all(2) {
                let mut fe = ElementEvaluator::new(&patch, Domain::Face(side), None).unwrap();
                let mut len = 0.0;
                for f in 0..fe.n_items() {
                    for qp in fe.evaluate(f).points() {
                        len += qp.weight;
                        let expect = match side {
                            Side::Left => [-1.0, 0.0],
                            Side::Right => [1.0, 0.0],
                            Side::Bottom => [0.0, -1.0],
                            _ => [0.0, 1.0],
                        };
                        assert!(
                            (qp.normal[0] - expect[0]).abs() < 1e-12
                                && (qp.normal[1] - expect[1]).abs() < 1e-12
                        );
                    }
                }
                let expect = if side.direction() == 0 { 0.5 } else { 2.0 };
                assert!((len - expect).abs() < 1e-12, "{side:?}: {len}");
            }
        }
        let mut cube =
            Patch::cuboid([1.0, 2.0, 3.0], 2, [3, 2, 4], &Grading::Uniform, true).unwrap();
        cube.distort_interior(0.03, 5).unwrap();
        cube.perturb_weights(0.2, 9).unwrap();
        // The rational map is not integrated exactly by p+1 points; a rich rule converges to L·W.
        let mut ev = ElementEvaluator::new(&cube, Domain::Face(Side::Bottom), Some(12)).unwrap();
        let mut a = 0.0;
        for f in 0..ev.n_items() {
            a += ev.evaluate(f).points().map(|q| q.weight).sum::<f64>();
        }
        assert!((a - 3.0).abs() < 1e-10, "bottom area {a}");
    }
}
