//! Tensor-product NURBS patches in 2D and 3D.
//!
//! A patch of parametric (= physical) dimension `d ∈ {2, 3}` carries one [`KnotVector`] per
//! direction, control points `P_A ∈ ℝ^d` and positive weights `w_A` on the tensor grid of functions
//! `A = (i_0, …, i_{d−1})`. The geometry map is (Cottrell, Hughes & Bazilevs, *Isogeometric Analysis*, §2.3)
//!
//! ```text
//! x(ξ) = Σ_A R_A(ξ) P_A,   R_A = w_A N_A(ξ) / W(ξ),   W = Σ_B w_B N_B(ξ),   N_A = Π_k N_{i_k}(ξ_k),
//! ∂R_A/∂ξ_k = (w_A ∂N_A/∂ξ_k − R_A ∂W/∂ξ_k) / W,     J = ∂x/∂ξ = Σ_A P_A ⊗ ∇_ξ R_A.
//! ```
//!
//! **Numbering.** Multi-indices are linearized with the *first* parametric direction slowest,
//! `A = (i_0·n_1 + i_1)·n_2 + i_2`, for control points and for elements alike.
//!
//! **Periodic directions.** Control points and weights are stored in the *extended* numbering of a
//! periodic knot vector (`n + p` functions per periodic direction): the copies `i` and `i + n`
//! describe the same periodic basis function but carry different geometric positions, shifted by
//! the period length `L`, so that the geometry `x = L·ξ` is single-valued on the unrolled domain.
//! Weights of the two copies are equal (otherwise the rational basis would not be periodic). Fields
//! are attached to the *unique* control points (`i mod n`, see [`Patch::unique_index`]); the
//! position reported for a unique point is the copy with extended index equal to the unique index.
//!
//! **Constructors.** [`Patch::rectangle`] and [`Patch::cuboid`] build `[0,L]×[0,H](×[0,W])` with the
//! linear (identity-up-to-scaling) geometry given by Greville abscissae as control-point coordinates;
//! the `y` direction is open and may be graded toward `y = 0`, the `x` (and `z`) directions may be
//! periodic. [`Patch::distort_interior`] and [`Patch::perturb_weights`] produce distorted control nets
//! and genuinely rational geometries for patch tests; [`Patch::insert_knot`] h-refines open
//! directions by Boehm's algorithm on homogeneous coordinates `(w·P, w)`.

use super::knots::{Grading, KnotError, KnotVector};
use crate::random::SeededRng;
use std::fmt;
use std::ops::Range;

/// Errors of patch construction and queries.
#[derive(Debug, Clone, PartialEq)]
pub enum PatchError {
    /// Knot-vector problem in direction `direction`.
    Knots { direction: usize, source: KnotError },
    /// Only 2D and 3D patches exist.
    Dimension(usize),
    /// Sizes of control points/weights do not match the knot vectors.
    SizeMismatch { expected: usize, got: usize },
    /// A weight is not finite and positive, or a length is not finite and positive.
    InvalidValue(String),
    /// The side does not exist in this dimension or is in a periodic direction.
    InvalidSide(String),
    /// Index out of range.
    OutOfRange(String),
}

impl fmt::Display for PatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PatchError::Knots { direction, source } => write!(f, "direction {direction}: {source}"),
            PatchError::Dimension(d) => {
                write!(f, "patch dimension {d} (only 2 and 3 are supported)")
            }
            PatchError::SizeMismatch { expected, got } => {
                write!(f, "expected {expected} control points/weights, got {got}")
            }
            PatchError::InvalidValue(s)
            | PatchError::InvalidSide(s)
            | PatchError::OutOfRange(s) => f.write_str(s),
        }
    }
}
impl std::error::Error for PatchError {}

/// A face of the parametric box. `x` = direction 0 (sliding), `y` = direction 1 (height), `z` = direction 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// `ξ_0 = 0` (x = 0).
    Left,
    /// `ξ_0 = 1` (x = L).
    Right,
    /// `ξ_1 = 0` (y = 0): the contact face.
    Bottom,
    /// `ξ_1 = 1` (y = H).
    Top,
    /// `ξ_2 = 0` (z = 0), 3D only.
    Back,
    /// `ξ_2 = 1` (z = W), 3D only.
    Front,
}

impl Side {
    /// Parametric direction normal to the side.
    pub fn direction(self) -> usize {
        match self {
            Side::Left | Side::Right => 0,
            Side::Bottom | Side::Top => 1,
            Side::Back | Side::Front => 2,
        }
    }
    /// Whether the side is at the upper end of its direction.
    pub fn is_upper(self) -> bool {
        matches!(self, Side::Right | Side::Top | Side::Front)
    }
    /// All sides of a `dim`-dimensional box.
    pub fn all(dim: usize) -> &'static [Side] {
        if dim == 2 {
            &[Side::Left, Side::Right, Side::Bottom, Side::Top]
        } else {
            &[
                Side::Left,
                Side::Right,
                Side::Bottom,
                Side::Top,
                Side::Back,
                Side::Front,
            ]
        }
    }
}

/// A tensor-product NURBS patch (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    dim: usize,
    knots: Vec<KnotVector>,
    control_points: Vec<[f64; 3]>,
    weights: Vec<f64>,
    /// Period length per periodic direction (0 for open directions).
    periods: [f64; 3],
}

fn kerr(direction: usize) -> impl Fn(KnotError) -> PatchError {
    move |source| PatchError::Knots { direction, source }
}

/// Linear index of a multi-index, first direction slowest.
#[inline]
pub(crate) fn linear_index(idx: [usize; 3], n: [usize; 3]) -> usize {
    (idx[0] * n[1] + idx[1]) * n[2] + idx[2]
}

/// Multi-index of a linear index, first direction slowest.
#[inline]
pub(crate) fn multi_index(mut a: usize, n: [usize; 3]) -> [usize; 3] {
    let i2 = a % n[2];
    a /= n[2];
    let i1 = a % n[1];
    [a / n[1], i1, i2]
}

/// A grid of parts over the patch's index space for distributed assembly, as in a structured
/// (DMDA-like) layout: `parts[0]` along x, `parts[2]` along z, none along y (`parts[1] = 1`).
/// Part `i_0·parts[2] + i_2` holds the index ranges `⌊i_d·n_d/P_d⌋ .. ⌊(i_d+1)·n_d/P_d⌋` of the
/// elements (and of the unique control points) along x and z.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProcessGrid {
    pub parts: [usize; 3],
}

impl ProcessGrid {
    /// One part.
    pub fn single() -> ProcessGrid {
        ProcessGrid { parts: [1, 1, 1] }
    }

    /// The grid of `nranks` parts with the smallest interface between them: over the
    /// factorizations `P_0·P_2 = nranks` with at most one part per element layer (`P_2 = 1` in 2D),
    /// the least cut area `[P_0 > 1]·P_0·n_z + [P_2 > 1]·P_2·n_x` (in element faces per layer of
    /// y; x and z are periodic, so `P` parts cut `P` times); ties go to more parts along x.
    /// Without such a factorization, x-slabs.
    pub fn for_patch(patch: &Patch, nranks: usize) -> Result<ProcessGrid, PatchError> {
        if nranks == 0 {
            return Err(PatchError::OutOfRange(
                "number of ranks must be at least 1".into(),
            ));
        }
        let ne = patch.n_elements_per_direction();
        let cost = |p0: usize, p2: usize| {
            (if p0 > 1 { p0 * ne[2] } else { 0 }) + (if p2 > 1 { p2 * ne[0] } else { 0 })
        };
        let best = (1..=nranks)
            .rev()
            .filter(|p0| nranks % p0 == 0)
            .map(|p0| (p0, nranks / p0))
            .filter(|&(p0, p2)| p0 <= ne[0] && p2 <= ne[2] && (patch.dim() == 3 || p2 == 1))
            .min_by_key(|&(p0, p2)| cost(p0, p2));
        let (p0, p2) = best.unwrap_or((nranks, 1));
        Ok(ProcessGrid { parts: [p0, 1, p2] })
    }

    /// Slabs across z only (`parts = [1, 1, nranks]`), so that every row of elements along x
    /// stays in one part: the grid of steady sliding, whose material lines run along x (their
    /// history pass then needs no other part's values). `None` in 2D or with more ranks than
    /// element layers along z.
    pub fn whole_along_x(patch: &Patch, nranks: usize) -> Option<ProcessGrid> {
        let ne = patch.n_elements_per_direction();
        (patch.dim() == 3 && nranks >= 1 && nranks <= ne[2]).then_some(ProcessGrid {
            parts: [1, 1, nranks],
        })
    }

    /// Number of parts.
    pub fn n_parts(&self) -> usize {
        self.parts[0] * self.parts[1] * self.parts[2]
    }

    /// The index ranges along x and z of part `part` for `n` indices per direction.
    fn ranges(&self, part: usize, n: [usize; 3]) -> [Range<usize>; 2] {
        let (i0, i2) = (part / self.parts[2], part % self.parts[2]);
        let range = |i: usize, n: usize, p: usize| i * n / p..(i + 1) * n / p;
        [
            range(i0, n[0], self.parts[0]),
            range(i2, n[2], self.parts[2]),
        ]
    }
}

impl Patch {
    /// A patch from knot vectors (2 or 3), control points and weights in the extended numbering.
    /// `periods[d]` is the geometric period of periodic direction `d` (the shift between copies).
    pub fn new(
        knots: Vec<KnotVector>,
        control_points: Vec<[f64; 3]>,
        weights: Vec<f64>,
        periods: [f64; 3],
    ) -> Result<Self, PatchError> {
        let dim = knots.len();
        if dim != 2 && dim != 3 {
            return Err(PatchError::Dimension(dim));
        }
        let expected: usize = knots.iter().map(|k| k.n_basis()).product();
        if control_points.len() != expected {
            return Err(PatchError::SizeMismatch {
                expected,
                got: control_points.len(),
            });
        }
        if weights.len() != expected {
            return Err(PatchError::SizeMismatch {
                expected,
                got: weights.len(),
            });
        }
        if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
            return Err(PatchError::InvalidValue(format!(
                "NURBS weight {w} is not finite and positive"
            )));
        }
        for (d, kv) in knots.iter().enumerate() {
            if kv.is_periodic() && !(periods[d].is_finite() && periods[d] > 0.0) {
                return Err(PatchError::InvalidValue(format!(
                    "periodic direction {d} needs a positive period"
                )));
            }
        }
        let patch = Patch {
            dim,
            knots,
            control_points,
            weights,
            periods,
        };
        // Copies of one periodic function must carry equal weights.
        let ne = patch.n_basis_extended();
        for a in 0..expected {
            let idx = multi_index(a, ne);
            let canon = patch.extended_of_unique(patch.unique_index(a));
            if (patch.weights[a] - patch.weights[canon]).abs() > 1e-14 * patch.weights[canon] {
                return Err(PatchError::InvalidValue(format!(
                    "weights of periodic copies differ at control point {idx:?}"
                )));
            }
        }
        Ok(patch)
    }

    /// A patch on `[0, extents_0] × … ` whose geometry is the scaling `x_k = extents_k · ξ_k`:
    /// control points at the Greville abscissae, unit weights.
    pub fn tensor_block(extents: &[f64], knots: Vec<KnotVector>) -> Result<Self, PatchError> {
        if extents.len() != knots.len() {
            return Err(PatchError::Dimension(extents.len()));
        }
        if let Some(e) = extents.iter().find(|e| !(e.is_finite() && **e > 0.0)) {
            return Err(PatchError::InvalidValue(format!(
                "patch extent {e} is not finite and positive"
            )));
        }
        let dim = knots.len();
        if dim != 2 && dim != 3 {
            return Err(PatchError::Dimension(dim));
        }
        let mut n = [1usize; 3];
        let mut grev: Vec<Vec<f64>> = vec![vec![0.0]; 3];
        for d in 0..dim {
            n[d] = knots[d].n_basis();
            grev[d] = knots[d]
                .greville_abscissae()
                .iter()
                .map(|g| g * extents[d])
                .collect();
        }
        let total = n[0] * n[1] * n[2];
        let mut cps = Vec::with_capacity(total);
        for a in 0..total {
            let i = multi_index(a, n);
            cps.push([
                grev[0][i[0]],
                grev[1][i[1]],
                if dim == 3 { grev[2][i[2]] } else { 0.0 },
            ]);
        }
        let mut periods = [0.0; 3];
        for d in 0..dim {
            if knots[d].is_periodic() {
                periods[d] = extents[d];
            }
        }
        Patch::new(knots, cps, vec![1.0; total], periods)
    }

    /// The rectangle `[0, length] × [0, height]` at degree `degree` with `elements = [n_x, n_y]`,
    /// `y` graded by `grading_y` (toward `y = 0` for a geometric ratio > 1), `x` periodic if asked.
    pub fn rectangle(
        length: f64,
        height: f64,
        degree: usize,
        elements: [usize; 2],
        grading_y: &Grading,
        periodic_x: bool,
    ) -> Result<Self, PatchError> {
        Patch::rectangle_graded(
            length,
            height,
            degree,
            elements,
            [&Grading::Uniform, grading_y],
            periodic_x,
        )
    }

    /// [`Patch::rectangle`] with the breakpoints along x spaced by `grading[0]` as well (a
    /// periodic x takes [`Grading::Uniform`], [`Grading::Breakpoints`] or [`Grading::Repeated`]).
    pub fn rectangle_graded(
        length: f64,
        height: f64,
        degree: usize,
        elements: [usize; 2],
        grading: [&Grading; 2],
        periodic_x: bool,
    ) -> Result<Self, PatchError> {
        let kx = lateral_knots(degree, elements[0], grading[0], periodic_x).map_err(kerr(0))?;
        let ky = KnotVector::open_graded(degree, elements[1], grading[1]).map_err(kerr(1))?;
        Patch::tensor_block(&[length, height], vec![kx, ky])
    }

    /// The box `[0, L] × [0, H] × [0, W]` (`extents = [L, H, W]`) at degree `degree`,
    /// `y` graded by `grading_y`, `x` and `z` periodic if `periodic_xz`.
    pub fn cuboid(
        extents: [f64; 3],
        degree: usize,
        elements: [usize; 3],
        grading_y: &Grading,
        periodic_xz: bool,
    ) -> Result<Self, PatchError> {
        Patch::cuboid_graded(
            extents,
            degree,
            elements,
            [&Grading::Uniform, grading_y, &Grading::Uniform],
            periodic_xz,
        )
    }

    /// [`Patch::cuboid`] with the breakpoints along x and z spaced by `grading[0]` and
    /// `grading[2]` as well.
    pub fn cuboid_graded(
        extents: [f64; 3],
        degree: usize,
        elements: [usize; 3],
        grading: [&Grading; 3],
        periodic_xz: bool,
    ) -> Result<Self, PatchError> {
        let kx = lateral_knots(degree, elements[0], grading[0], periodic_xz).map_err(kerr(0))?;
        let ky = KnotVector::open_graded(degree, elements[1], grading[1]).map_err(kerr(1))?;
        let kz = lateral_knots(degree, elements[2], grading[2], periodic_xz).map_err(kerr(2))?;
        Patch::tensor_block(&extents, vec![kx, ky, kz])
    }

    /// Spatial and parametric dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }
    /// Knot vector of direction `d`.
    pub fn knot_vector(&self, d: usize) -> &KnotVector {
        &self.knots[d]
    }
    /// All knot vectors.
    pub fn knot_vectors(&self) -> &[KnotVector] {
        &self.knots
    }
    /// Degree per direction (1 for unused directions... reported as 0).
    pub fn degrees(&self) -> [usize; 3] {
        let mut p = [0; 3];
        for d in 0..self.dim {
            p[d] = self.knots[d].degree();
        }
        p
    }
    /// Whether direction `d` is periodic.
    pub fn is_periodic(&self, d: usize) -> bool {
        d < self.dim && self.knots[d].is_periodic()
    }
    /// Geometric period of direction `d` (0 if open).
    pub fn period(&self, d: usize) -> f64 {
        self.periods[d]
    }
    /// Functions per direction in the extended numbering (1 in unused directions).
    pub fn n_basis_extended(&self) -> [usize; 3] {
        let mut n = [1; 3];
        for d in 0..self.dim {
            n[d] = self.knots[d].n_basis();
        }
        n
    }
    /// Distinct (unique) control points per direction (1 in unused directions).
    pub fn n_unique(&self) -> [usize; 3] {
        let mut n = [1; 3];
        for d in 0..self.dim {
            n[d] = self.knots[d].n_unique();
        }
        n
    }
    /// Number of unique control points (those carrying field coefficients).
    pub fn n_control_points(&self) -> usize {
        let n = self.n_unique();
        n[0] * n[1] * n[2]
    }
    /// Elements per direction (1 in unused directions).
    pub fn n_elements_per_direction(&self) -> [usize; 3] {
        let mut n = [1; 3];
        for d in 0..self.dim {
            n[d] = self.knots[d].n_elements();
        }
        n
    }
    /// Total number of elements.
    pub fn n_elements(&self) -> usize {
        let n = self.n_elements_per_direction();
        n[0] * n[1] * n[2]
    }
    /// Multi-index (per direction element numbers) of element `e`.
    pub fn element_multi_index(&self, e: usize) -> [usize; 3] {
        multi_index(e, self.n_elements_per_direction())
    }
    /// Element index of a multi-index.
    pub fn element_index(&self, idx: [usize; 3]) -> usize {
        linear_index(idx, self.n_elements_per_direction())
    }
    /// Unique control-point index of the extended control point `a`.
    pub fn unique_index(&self, a: usize) -> usize {
        let i = multi_index(a, self.n_basis_extended());
        self.unique_of_multi(i)
    }
    /// Unique index of an extended multi-index.
    #[inline]
    pub fn unique_of_multi(&self, i: [usize; 3]) -> usize {
        let mut w = [0; 3];
        for d in 0..3 {
            w[d] = if d < self.dim {
                self.knots[d].wrap(i[d])
            } else {
                0
            };
        }
        linear_index(w, self.n_unique())
    }
    /// Multi-index of a unique control point.
    pub fn unique_multi_index(&self, cp: usize) -> [usize; 3] {
        multi_index(cp, self.n_unique())
    }
    /// The extended index of the canonical copy of unique control point `cp`.
    pub fn extended_of_unique(&self, cp: usize) -> usize {
        linear_index(multi_index(cp, self.n_unique()), self.n_basis_extended())
    }
    /// Control points (extended numbering).
    pub fn control_points(&self) -> &[[f64; 3]] {
        &self.control_points
    }
    /// Weights (extended numbering).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }
    /// Position of the canonical copy of unique control point `cp`.
    pub fn unique_control_point(&self, cp: usize) -> [f64; 3] {
        self.control_points[self.extended_of_unique(cp)]
    }

    /// Unique control points on a side (open directions only).
    pub fn side_control_points(&self, side: Side) -> Result<Vec<usize>, PatchError> {
        let d = side.direction();
        if d >= self.dim {
            return Err(PatchError::InvalidSide(format!(
                "side {side:?} does not exist in {}D",
                self.dim
            )));
        }
        if self.is_periodic(d) {
            return Err(PatchError::InvalidSide(format!(
                "side {side:?} lies in periodic direction {d}"
            )));
        }
        let n = self.n_unique();
        let fixed = if side.is_upper() { n[d] - 1 } else { 0 };
        Ok((0..self.n_control_points())
            .filter(|&cp| multi_index(cp, n)[d] == fixed)
            .collect())
    }

    /// Elements touching a side, in increasing element order (first direction slowest).
    pub fn side_elements(&self, side: Side) -> Result<Vec<usize>, PatchError> {
        let d = side.direction();
        if d >= self.dim {
            return Err(PatchError::InvalidSide(format!(
                "side {side:?} does not exist in {}D",
                self.dim
            )));
        }
        if self.is_periodic(d) {
            return Err(PatchError::InvalidSide(format!(
                "side {side:?} lies in periodic direction {d}"
            )));
        }
        let ne = self.n_elements_per_direction();
        let fixed = if side.is_upper() { ne[d] - 1 } else { 0 };
        Ok((0..self.n_elements())
            .filter(|&e| multi_index(e, ne)[d] == fixed)
            .collect())
    }

    /// Slab partition of the elements among `nranks` ranks: rank `r` gets the contiguous element
    /// range made of the layers `⌊r·n_x/N⌋ .. ⌊(r+1)·n_x/N⌋` of elements along the first direction
    /// (ranks get no element if `N > n_x`). Every element belongs to exactly one range.
    pub fn element_partition(&self, nranks: usize) -> Result<Vec<Range<usize>>, PatchError> {
        if nranks == 0 {
            return Err(PatchError::OutOfRange(
                "number of ranks must be at least 1".into(),
            ));
        }
        let ne = self.n_elements_per_direction();
        let layer = ne[1] * ne[2];
        Ok((0..nranks)
            .map(|r| (r * ne[0] / nranks) * layer..((r + 1) * ne[0] / nranks) * layer)
            .collect())
    }

    /// The elements of part `part` of `grid`: the elements whose index along each direction `d`
    /// lies in the part's range `⌊i·n_d/P_d⌋ .. ⌊(i+1)·n_d/P_d⌋` (part `i_0·P_2 + i_2`, `P_1 = 1`),
    /// ascending. The parts of a grid hold every element exactly once.
    pub fn grid_elements(&self, grid: &ProcessGrid, part: usize) -> Vec<usize> {
        let ne = self.n_elements_per_direction();
        let [r0, r2] = grid.ranges(part, ne);
        let mut out = Vec::with_capacity(r0.len() * ne[1] * r2.len());
        for e0 in r0 {
            for e1 in 0..ne[1] {
                for e2 in r2.clone() {
                    out.push(linear_index([e0, e1, e2], ne));
                }
            }
        }
        out
    }

    /// The part of `grid` that owns unique control point `cp`: the part whose ranges (over the
    /// unique control-point indices, split like the elements) hold its indices along x and z.
    pub fn grid_part_of_control_point(&self, grid: &ProcessGrid, cp: usize) -> usize {
        let nu = self.n_unique();
        let i = multi_index(cp, nu);
        let part = |index: usize, n: usize, parts: usize| {
            (0..parts)
                .find(|&k| index < (k + 1) * n / parts)
                .unwrap_or(parts - 1)
        };
        part(i[0], nu[0], grid.parts[0]) * grid.parts[2] + part(i[2], nu[2], grid.parts[2])
    }

    /// Physical point and Jacobian `J_{ik} = ∂x_i/∂ξ_k` at the parametric point `xi`
    /// (zero-padded to 3; unused rows/columns of `J` are zero).
    pub fn map(&self, xi: [f64; 3]) -> Result<([f64; 3], [[f64; 3]; 3]), PatchError> {
        let mut spans = [0usize; 3];
        let mut ders: Vec<Vec<Vec<f64>>> = Vec::new();
        for d in 0..self.dim {
            let kv = &self.knots[d];
            spans[d] = kv.knot_span(xi[d]).map_err(kerr(d))?;
            ders.push(kv.basis_derivatives(spans[d], xi[d], 1));
        }
        while ders.len() < 3 {
            ders.push(vec![vec![1.0], vec![0.0]]);
        }
        let p = self.degrees();
        let ne = self.n_basis_extended();
        let (mut w_sum, mut dw) = (0.0, [0.0; 3]);
        let mut xw = [0.0; 3];
        let mut dxw = [[0.0; 3]; 3];
        for j0 in 0..=p[0] {
            for j1 in 0..=p[1] {
                for j2 in 0..=p[2] {
                    let idx = [
                        spans[0] - p[0] + j0,
                        spans[1] - p[1] + j1,
                        spans[2] + j2 - p[2],
                    ];
                    let a = linear_index(idx, ne);
                    let w = self.weights[a];
                    let n = ders[0][0][j0] * ders[1][0][j1] * ders[2][0][j2];
                    let dn = [
                        ders[0][1][j0] * ders[1][0][j1] * ders[2][0][j2],
                        ders[0][0][j0] * ders[1][1][j1] * ders[2][0][j2],
                        ders[0][0][j0] * ders[1][0][j1] * ders[2][1][j2],
                    ];
                    w_sum += w * n;
                    for k in 0..3 {
                        dw[k] += w * dn[k];
                    }
                    let pc = self.control_points[a];
                    for i in 0..3 {
                        xw[i] += w * n * pc[i];
                        for k in 0..3 {
                            dxw[i][k] += w * dn[k] * pc[i];
                        }
                    }
                }
            }
        }
        let mut x = [0.0; 3];
        let mut jac = [[0.0; 3]; 3];
        for i in 0..self.dim {
            x[i] = xw[i] / w_sum;
            for k in 0..self.dim {
                jac[i][k] = (dxw[i][k] - x[i] * dw[k]) / w_sum;
            }
        }
        Ok((x, jac))
    }

    /// Moves every control point not lying on a boundary of an open direction by a pseudo-random
    /// vector with components in `[−amplitude, amplitude)` (absolute length; `seed` makes it
    /// reproducible). Periodic copies move together, preserving periodicity. Keep the amplitude
    /// well below the control-point spacing so that the map stays invertible.
    pub fn distort_interior(&mut self, amplitude: f64, seed: u64) -> Result<(), PatchError> {
        if !amplitude.is_finite() || amplitude < 0.0 {
            return Err(PatchError::InvalidValue(format!(
                "distortion amplitude {amplitude}"
            )));
        }
        let nu = self.n_unique();
        let mut rng = SeededRng::new(seed);
        let shifts: Vec<[f64; 3]> = (0..self.n_control_points())
            .map(|cp| {
                let i = multi_index(cp, nu);
                let on_boundary =
                    (0..self.dim).any(|d| !self.is_periodic(d) && (i[d] == 0 || i[d] == nu[d] - 1));
                let mut s = [0.0; 3];
                for v in s.iter_mut().take(self.dim) {
                    *v = amplitude * rng.symmetric(1.0);
                }
                if on_boundary {
                    [0.0; 3]
                } else {
                    s
                }
            })
            .collect();
        for a in 0..self.control_points.len() {
            let s = shifts[self.unique_index(a)];
            for d in 0..3 {
                self.control_points[a][d] += s[d];
            }
        }
        Ok(())
    }

    /// Multiplies every weight by `1 + amplitude·r` with pseudo-random `r ∈ [−1, 1)` (periodic copies
    /// alike). The geometry changes only where control points are not collinear; the space becomes rational.
    pub fn perturb_weights(&mut self, amplitude: f64, seed: u64) -> Result<(), PatchError> {
        if !(amplitude.is_finite() && (0.0..1.0).contains(&amplitude)) {
            return Err(PatchError::InvalidValue(format!(
                "weight perturbation {amplitude} (must be in [0, 1))"
            )));
        }
        let mut rng = SeededRng::new(seed);
        let factors: Vec<f64> = (0..self.n_control_points())
            .map(|_| 1.0 + amplitude * rng.symmetric(1.0))
            .collect();
        for a in 0..self.weights.len() {
            self.weights[a] *= factors[self.unique_index(a)];
        }
        Ok(())
    }

    /// Inserts the knot `u` once in open direction `d` (Boehm's algorithm on `(w·P, w)`);
    /// the geometry is unchanged.
    pub fn insert_knot(&mut self, d: usize, u: f64) -> Result<(), PatchError> {
        if d >= self.dim {
            return Err(PatchError::OutOfRange(format!(
                "direction {d} in a {}D patch",
                self.dim
            )));
        }
        let (kv, combos) = self.knots[d].insert_knot(u).map_err(kerr(d))?;
        let n_old = self.n_basis_extended();
        let mut n_new = n_old;
        n_new[d] += 1;
        let total = n_new[0] * n_new[1] * n_new[2];
        let mut cps = Vec::with_capacity(total);
        let mut ws = Vec::with_capacity(total);
        for a in 0..total {
            let i = multi_index(a, n_new);
            let mut hw = [0.0; 4];
            for &(old, alpha) in &combos[i[d]] {
                if alpha == 0.0 {
                    continue;
                }
                let mut j = i;
                j[d] = old;
                let b = linear_index(j, n_old);
                let w = self.weights[b];
                for k in 0..3 {
                    hw[k] += alpha * w * self.control_points[b][k];
                }
                hw[3] += alpha * w;
            }
            cps.push([hw[0] / hw[3], hw[1] / hw[3], hw[2] / hw[3]]);
            ws.push(hw[3]);
        }
        self.knots[d] = kv;
        self.control_points = cps;
        self.weights = ws;
        Ok(())
    }

    /// Splits every element of open direction `d` in two, `times` times.
    pub fn refine_uniformly(&mut self, d: usize, times: usize) -> Result<(), PatchError> {
        if d >= self.dim {
            return Err(PatchError::OutOfRange(format!(
                "direction {d} in a {}D patch",
                self.dim
            )));
        }
        for _ in 0..times {
            let mids: Vec<f64> = self.knots[d]
                .elements()
                .iter()
                .map(|s| 0.5 * (s.lower + s.upper))
                .collect();
            for u in mids {
                self.insert_knot(d, u)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_geometry_including_periodic_directions() {
        for p in 1..=4 {
            let patch = Patch::rectangle(
                2.0,
                0.5,
                p,
                [p + 2, 3],
                &Grading::Geometric { ratio: 1.5 },
                true,
            )
            .unwrap();
            for &(u, v) in &[(0.0, 0.0), (0.3, 0.7), (1.0, 1.0), (0.999, 0.01)] {
                let (x, j) = patch.map([u, v, 0.0]).unwrap();
                assert!(
                    (x[0] - 2.0 * u).abs() < 1e-13 && (x[1] - 0.5 * v).abs() < 1e-13,
                    "{x:?}"
                );
                assert!((j[0][0] - 2.0).abs() < 1e-12 && (j[1][1] - 0.5).abs() < 1e-12);
                assert!(j[0][1].abs() < 1e-12 && j[1][0].abs() < 1e-12);
            }
        }
        let cube = Patch::cuboid([1.0, 2.0, 3.0], 2, [3, 2, 4], &Grading::Uniform, true).unwrap();
        let (x, _) = cube.map([0.25, 0.5, 0.75]).unwrap();
        assert!(
            (x[0] - 0.25).abs() < 1e-13
                && (x[1] - 1.0).abs() < 1e-13
                && (x[2] - 2.25).abs() < 1e-13
        );
        assert_eq!(cube.n_control_points(), 3 * 4 * 4);
    }

    #[test]
    fn knot_insertion_keeps_the_rational_geometry() {
        let mut patch = Patch::rectangle(1.0, 1.0, 3, [4, 3], &Grading::Uniform, false).unwrap();
        patch.distort_interior(0.05, 7).unwrap();
        patch.perturb_weights(0.3, 11).unwrap();
        let before = patch.clone();
        patch.insert_knot(1, 0.4).unwrap();
        patch.refine_uniformly(0, 1).unwrap();
        assert_eq!(patch.n_elements(), 8 * 4);
        for &(u, v) in &[(0.1, 0.2), (0.55, 0.41), (0.9, 0.99)] {
            let (a, ja) = before.map([u, v, 0.0]).unwrap();
            let (b, jb) = patch.map([u, v, 0.0]).unwrap();
            for i in 0..2 {
                assert!((a[i] - b[i]).abs() < 1e-13);
                for k in 0..2 {
                    assert!((ja[i][k] - jb[i][k]).abs() < 1e-11);
                }
            }
        }
    }

    #[test]
    fn invalid_patches_are_rejected() {
        assert!(Patch::rectangle(1.0, 1.0, 0, [2, 2], &Grading::Uniform, false).is_err());
        assert!(Patch::rectangle(1.0, 1.0, 3, [3, 2], &Grading::Uniform, true).is_err());
        assert!(Patch::rectangle(-1.0, 1.0, 1, [3, 2], &Grading::Uniform, false).is_err());
        let p = Patch::rectangle(1.0, 1.0, 2, [3, 2], &Grading::Uniform, true).unwrap();
        assert!(p.side_control_points(Side::Left).is_err());
        assert!(p.side_control_points(Side::Front).is_err());
        assert_eq!(p.side_control_points(Side::Bottom).unwrap().len(), 3);
        assert!(p.element_partition(0).is_err());
    }

    #[test]
    fn grid_parts_hold_every_element_once() {
        let patch = Patch::cuboid([1.0, 1.0, 1.0], 2, [5, 2, 7], &Grading::Uniform, true).unwrap();
        for ranks in [1, 2, 3, 4, 6, 12] {
            let grid = ProcessGrid::for_patch(&patch, ranks).unwrap();
            assert_eq!(grid.n_parts(), ranks, "{ranks} ranks: {grid:?}");
            let mut count = vec![0; patch.n_elements()];
            for part in 0..ranks {
                for e in patch.grid_elements(&grid, part) {
                    count[e] += 1;
                }
            }
            assert!(count.iter().all(|&c| c == 1), "{ranks} ranks: {grid:?}");
        }
        let plane = Patch::rectangle(1.0, 1.0, 2, [6, 3], &Grading::Uniform, true).unwrap();
        assert_eq!(ProcessGrid::for_patch(&plane, 4).unwrap().parts, [4, 1, 1]);
    }
}

/// The knot vector of a lateral direction: periodic or open, uniform or spaced by `grading`.
fn lateral_knots(
    degree: usize,
    elements: usize,
    grading: &Grading,
    periodic: bool,
) -> Result<KnotVector, KnotError> {
    match (periodic, grading) {
        (true, Grading::Uniform) => KnotVector::periodic_uniform(degree, elements),
        (true, g @ Grading::Repeated { .. }) => KnotVector::periodic_with_multiplicity(
            degree,
            &g.breakpoints(elements)?,
            &g.multiplicities(elements)?,
        ),
        (true, g) => KnotVector::periodic(degree, &g.breakpoints(elements)?),
        (false, g @ Grading::Repeated { .. }) => {
            let (b, m) = (g.breakpoints(elements)?, g.multiplicities(elements)?);
            let mut knots = vec![b[0]; degree + 1];
            for j in 1..elements {
                knots.extend(std::iter::repeat(b[j]).take(m[j]));
            }
            knots.extend(std::iter::repeat(b[elements]).take(degree + 1));
            KnotVector::open_from_knots(degree, knots)
        }
        (false, g) => KnotVector::open_graded(degree, elements, g),
    }
}
