//! Vector-valued discrete spaces on a patch: DOF numbering, constraints, ownership, sparsity.
//!
//! The field `u_c(x) = Σ_A R_A(x) u_{A c}` (`c < dim`, `dim = 2` plane strain, 3 in 3D) has one
//! coefficient per (unique control point `A`, component `c`). Each pair maps to a [`Dof`]:
//! `Free(g)` with a global index `g < n_free`, or `Fixed` (Dirichlet; its value is supplied by the
//! caller at assembly time, see [`crate::assembly`]). Identifications share one global index:
//!
//! * **periodic**: inherited from periodic knot vectors of the patch (unique control points already
//!   identify the two copies of a wrapped function);
//! * **tied** groups: a set of (control point, component) pairs with one common DOF, e.g. the vertical
//!   displacement of the whole top face moving as a rigid plate.
//!
//! **Numbering.** Pairs are visited in the order (control point, component), control points with the
//! first parametric direction `x` (sliding) slowest; each new free DOF (or tied group, at its first
//! member) takes the next index. Hence a contiguous range of global indices is a *slab* of control
//! points along `x`: with PETSc's contiguous ownership ranges, each MPI rank owns a slab, couples only
//! to its neighbours in `x` (basis supports span `p+1` control-point layers), and the slab partition of
//! elements ([`crate::iga::Patch::element_partition`]) keeps most contributions local. Periodicity
//! couples the first and last slab, and a tied group couples everything it touches.
//!
//! **Sparsity.** Two control points interact iff their basis supports share an element, i.e. per
//! direction `|i − j| ≤ p` within one knot span (modulo `n` in periodic directions); the pattern of the
//! row of DOF `g` is the set of free DOFs of all components of all control points interacting with
//! any member of `g` ([`Space::row_pattern`]). This is exact for any assembly of element matrices with
//! full component coupling, independent of which rank assembles which element.

use super::patch::{linear_index, multi_index, Patch, PatchError, Side};
use std::fmt;
use std::ops::Range;

/// Where the coefficient of one (control point, component) lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dof {
    /// A free unknown with this global index.
    Free(usize),
    /// A Dirichlet-constrained coefficient.
    Fixed,
}

impl Dof {
    /// The global index if free.
    pub fn free(self) -> Option<usize> {
        match self {
            Dof::Free(g) => Some(g),
            Dof::Fixed => None,
        }
    }
}

/// Errors in space construction.
#[derive(Debug, Clone, PartialEq)]
pub enum SpaceError {
    /// Number of components must be 1..=3.
    Components(usize),
    /// A control point or component index is out of range.
    OutOfRange {
        control_point: usize,
        component: usize,
    },
    /// A (control point, component) is both fixed and tied.
    FixedAndTied {
        control_point: usize,
        component: usize,
    },
    /// A tied group has no member.
    EmptyGroup,
    /// Number of ranks must be ≥ 1.
    Ranks,
    /// Patch-level problem (e.g. a side in a periodic direction).
    Patch(PatchError),
}

impl fmt::Display for SpaceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SpaceError::Components(c) => write!(f, "a space needs 1 to 3 components, got {c}"),
            SpaceError::OutOfRange { control_point, component } => {
                write!(f, "(control point {control_point}, component {component}) is out of range")
            }
            SpaceError::FixedAndTied { control_point, component } => write!(
                f,
                "(control point {control_point}, component {component}) is both Dirichlet-fixed and tied"
            ),
            SpaceError::EmptyGroup => write!(f, "a tied group needs at least one member"),
            SpaceError::Ranks => write!(f, "the number of ranks must be at least 1"),
            SpaceError::Patch(e) => write!(f, "{e}"),
        }
    }
}
impl std::error::Error for SpaceError {}
impl From<PatchError> for SpaceError {
    fn from(e: PatchError) -> Self {
        SpaceError::Patch(e)
    }
}

/// Collects constraints before numbering ([`Space::builder`]).
#[derive(Debug, Clone)]
pub struct SpaceBuilder<'p> {
    patch: &'p Patch,
    components: usize,
    fixed: Vec<bool>,
    parent: Vec<usize>,
    tied: Vec<bool>,
}

fn find(parent: &mut [usize], mut a: usize) -> usize {
    while parent[a] != a {
        parent[a] = parent[parent[a]];
        a = parent[a];
    }
    a
}

impl<'p> SpaceBuilder<'p> {
    fn check(&self, cp: usize, comp: usize) -> Result<usize, SpaceError> {
        if cp >= self.patch.n_control_points() || comp >= self.components {
            return Err(SpaceError::OutOfRange {
                control_point: cp,
                component: comp,
            });
        }
        Ok(cp * self.components + comp)
    }

    /// Fixes (Dirichlet) component `comp` of control point `cp`.
    pub fn fix(&mut self, cp: usize, comp: usize) -> Result<&mut Self, SpaceError> {
        let k = self.check(cp, comp)?;
        self.fixed[k] = true;
        Ok(self)
    }

    /// Fixes component `comp` of all control points of an open side.
    pub fn fix_side(&mut self, side: Side, comp: usize) -> Result<&mut Self, SpaceError> {
        for cp in self.patch.side_control_points(side)? {
            self.fix(cp, comp)?;
        }
        Ok(self)
    }

    /// Ties all `(control point, component)` pairs of `members` to one DOF (groups sharing a member merge).
    pub fn tie(&mut self, members: &[(usize, usize)]) -> Result<&mut Self, SpaceError> {
        let Some(&(cp0, c0)) = members.first() else {
            return Err(SpaceError::EmptyGroup);
        };
        let first = self.check(cp0, c0)?;
        self.tied[first] = true;
        for &(cp, c) in &members[1..] {
            let k = self.check(cp, c)?;
            self.tied[k] = true;
            let (ra, rb) = (find(&mut self.parent, first), find(&mut self.parent, k));
            if ra != rb {
                self.parent[rb.max(ra)] = ra.min(rb);
            }
        }
        Ok(self)
    }

    /// Ties component `comp` of all control points of an open side to one DOF.
    pub fn tie_side(&mut self, side: Side, comp: usize) -> Result<&mut Self, SpaceError> {
        let members: Vec<(usize, usize)> = self
            .patch
            .side_control_points(side)?
            .into_iter()
            .map(|cp| (cp, comp))
            .collect();
        self.tie(&members)
    }

    /// Numbers the DOFs (see the module documentation).
    pub fn build(&self) -> Result<Space, SpaceError> {
        self.build_in_parts(&|_| 0, 1)
    }

    /// Numbers the DOFs part by part: `part_of(cp) < n_parts` assigns each control point to a
    /// part (an MPI rank), and the DOFs of part 0 come first, then those of part 1, ...; within a
    /// part, in the order of [`SpaceBuilder::build`] (a tied group at its first member in this
    /// order, in that member's part). Each part then owns one contiguous range of global indices
    /// ([`Space::ownership_ranges`] with `n_parts` ranks). One part gives `build`'s numbering.
    pub fn build_in_parts(
        &self,
        part_of: &dyn Fn(usize) -> usize,
        n_parts: usize,
    ) -> Result<Space, SpaceError> {
        if n_parts == 0 {
            return Err(SpaceError::Ranks);
        }
        let nc = self.components;
        let total = self.fixed.len();
        let mut parent = self.parent.clone();
        for k in 0..total {
            if self.fixed[k] && self.tied[k] {
                return Err(SpaceError::FixedAndTied {
                    control_point: k / nc,
                    component: k % nc,
                });
            }
        }
        let n_cp = total / nc;
        let mut order: Vec<usize> = (0..n_cp).collect();
        if n_parts > 1 {
            let parts: Vec<usize> = (0..n_cp).map(part_of).collect();
            if let Some(&bad) = parts.iter().find(|&&p| p >= n_parts) {
                return Err(SpaceError::OutOfRange {
                    control_point: parts.iter().position(|&p| p == bad).unwrap_or(0),
                    component: 0,
                });
            }
            order.sort_by_key(|&cp| parts[cp]);
        }
        let mut number = vec![usize::MAX; total];
        let mut map = vec![Dof::Fixed; total];
        let mut n_free = 0;
        let mut part_ranges = vec![0..0; n_parts];
        let mut current = 0;
        for &cp in &order {
            let part = if n_parts > 1 { part_of(cp) } else { 0 };
            if part != current {
                part_ranges[current].end = n_free;
                for r in &mut part_ranges[current + 1..=part] {
                    *r = n_free..n_free;
                }
                current = part;
            }
            for k in cp * nc..(cp + 1) * nc {
                if self.fixed[k] {
                    continue;
                }
                let r = find(&mut parent, k);
                if number[r] == usize::MAX {
                    number[r] = n_free;
                    n_free += 1;
                }
                map[k] = Dof::Free(number[r]);
            }
        }
        part_ranges[current].end = n_free;
        for r in &mut part_ranges[current + 1..] {
            *r = n_free..n_free;
        }
        // Members of each DOF (CSR).
        let mut offsets = vec![0usize; n_free + 1];
        for d in &map {
            if let Dof::Free(g) = d {
                offsets[g + 1] += 1;
            }
        }
        for g in 0..n_free {
            offsets[g + 1] += offsets[g];
        }
        let mut fill = offsets.clone();
        let mut members = vec![0usize; offsets[n_free]];
        for (k, d) in map.iter().enumerate() {
            if let Dof::Free(g) = d {
                members[fill[*g]] = k;
                fill[*g] += 1;
            }
        }
        // Directional interaction lists on unique indices.
        let patch = self.patch;
        let mut neighbours: Vec<Vec<Vec<usize>>> = vec![vec![vec![0]]; 3];
        for d in 0..patch.dim() {
            let kv = patch.knot_vector(d);
            let p = kv.degree();
            let mut lists = vec![Vec::new(); kv.n_unique()];
            for s in kv.elements() {
                for a in 0..=p {
                    for b in 0..=p {
                        lists[kv.wrap(s.span - p + a)].push(kv.wrap(s.span - p + b));
                    }
                }
            }
            for l in lists.iter_mut() {
                l.sort_unstable();
                l.dedup();
            }
            neighbours[d] = lists;
        }
        Ok(Space {
            components: nc,
            n_unique: patch.n_unique(),
            map,
            n_free,
            member_offsets: offsets,
            members,
            neighbours,
            part_ranges,
        })
    }
}

/// A vector-valued space with its DOF map (see the module documentation).
#[derive(Debug, Clone)]
pub struct Space {
    components: usize,
    n_unique: [usize; 3],
    map: Vec<Dof>,
    n_free: usize,
    member_offsets: Vec<usize>,
    members: Vec<usize>,
    neighbours: Vec<Vec<Vec<usize>>>,
    /// The contiguous index ranges of the parts the space was numbered in.
    part_ranges: Vec<Range<usize>>,
}

/// Rows of a sparsity pattern in compressed form.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SparsityPattern {
    /// The global rows described.
    pub rows: Range<usize>,
    /// `offsets[i]..offsets[i+1]` indexes `columns` for row `rows.start + i`.
    pub offsets: Vec<usize>,
    /// Sorted column indices per row.
    pub columns: Vec<usize>,
}

impl SparsityPattern {
    /// Columns of global row `row` (must lie in `rows`).
    pub fn row(&self, row: usize) -> &[usize] {
        let i = row - self.rows.start;
        &self.columns[self.offsets[i]..self.offsets[i + 1]]
    }
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.columns.len()
    }
}

impl Space {
    /// Starts a space with `components` components on `patch` (no constraints yet).
    pub fn builder(patch: &Patch, components: usize) -> Result<SpaceBuilder<'_>, SpaceError> {
        if components == 0 || components > 3 {
            return Err(SpaceError::Components(components));
        }
        let total = patch.n_control_points() * components;
        Ok(SpaceBuilder {
            patch,
            components,
            fixed: vec![false; total],
            parent: (0..total).collect(),
            tied: vec![false; total],
        })
    }

    /// Unconstrained space (periodic identifications only).
    pub fn new(patch: &Patch, components: usize) -> Result<Space, SpaceError> {
        Self::builder(patch, components)?.build()
    }

    /// Number of field components.
    pub fn components(&self) -> usize {
        self.components
    }
    /// Number of (unique) control points.
    pub fn n_control_points(&self) -> usize {
        self.n_unique[0] * self.n_unique[1] * self.n_unique[2]
    }
    /// Number of (control point, component) coefficients.
    pub fn n_coefficients(&self) -> usize {
        self.map.len()
    }
    /// Number of free DOFs (global system size).
    pub fn n_free(&self) -> usize {
        self.n_free
    }
    /// The DOF of component `comp` of control point `cp`.
    #[inline]
    pub fn dof(&self, cp: usize, comp: usize) -> Dof {
        self.map[cp * self.components + comp]
    }
    /// DOF map indexed by `cp * components + comp`.
    pub fn dof_map(&self) -> &[Dof] {
        &self.map
    }
    /// The (control point, component) pairs sharing DOF `g`.
    pub fn members(&self, g: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let nc = self.components;
        self.members[self.member_offsets[g]..self.member_offsets[g + 1]]
            .iter()
            .map(move |&k| (k / nc, k % nc))
    }
    /// Local DOFs of an element with control points `cps`, ordered `a * components + c`.
    pub fn element_dofs(&self, cps: &[usize], out: &mut Vec<Dof>) {
        out.clear();
        for &cp in cps {
            out.extend_from_slice(&self.map[cp * self.components..(cp + 1) * self.components]);
        }
    }

    /// Contiguous ownership ranges of the free DOFs for `nranks` ranks: the parts' ranges for a
    /// space numbered in `nranks` parts ([`SpaceBuilder::build_in_parts`]); otherwise balanced
    /// ranges (`n/N` rows each, the first `n mod N` ranks one more), slabs along `x` by
    /// construction.
    pub fn ownership_ranges(&self, nranks: usize) -> Result<Vec<Range<usize>>, SpaceError> {
        if nranks == 0 {
            return Err(SpaceError::Ranks);
        }
        if nranks > 1 && nranks == self.part_ranges.len() {
            return Ok(self.part_ranges.clone());
        }
        let (q, r) = (self.n_free / nranks, self.n_free % nranks);
        let mut start = 0;
        Ok((0..nranks)
            .map(|k| {
                let len = q + usize::from(k < r);
                let range = start..start + len;
                start += len;
                range
            })
            .collect())
    }

    /// Full coefficient vector (indexed `cp * components + comp`) from free values and Dirichlet values
    /// (`dirichlet` indexed the same way; only its fixed entries are read).
    pub fn expand(&self, free: &[f64], dirichlet: &[f64]) -> Vec<f64> {
        self.map
            .iter()
            .enumerate()
            .map(|(k, d)| match d {
                Dof::Free(g) => free[*g],
                Dof::Fixed => dirichlet.get(k).copied().unwrap_or(0.0),
            })
            .collect()
    }

    fn push_cp_columns(&self, cp: usize, cols: &mut Vec<usize>) {
        let i = multi_index(cp, self.n_unique);
        let nc = self.components;
        for &j0 in &self.neighbours[0][i[0]] {
            for &j1 in &self.neighbours[1][i[1]] {
                for &j2 in &self.neighbours[2][i[2]] {
                    let q = linear_index([j0, j1, j2], self.n_unique);
                    for d in &self.map[q * nc..(q + 1) * nc] {
                        if let Dof::Free(g) = d {
                            cols.push(*g);
                        }
                    }
                }
            }
        }
    }

    /// Exact sparsity pattern of the given rows (free-DOF indices), see the module documentation.
    pub fn row_pattern(&self, rows: Range<usize>) -> SparsityPattern {
        let rows = rows.start.min(self.n_free)..rows.end.min(self.n_free);
        let mut offsets = Vec::with_capacity(rows.len() + 1);
        offsets.push(0);
        let mut columns = Vec::new();
        let mut cached: Option<(usize, Vec<usize>)> = None;
        let mut scratch = Vec::new();
        for g in rows.clone() {
            let n_members = self.member_offsets[g + 1] - self.member_offsets[g];
            if n_members == 1 {
                let cp = self.members[self.member_offsets[g]] / self.components;
                // All components of a control point share their columns.
                if cached.as_ref().map(|c| c.0) != Some(cp) {
                    scratch.clear();
                    self.push_cp_columns(cp, &mut scratch);
                    scratch.sort_unstable();
                    scratch.dedup();
                    cached = Some((cp, scratch.clone()));
                }
                columns.extend_from_slice(&cached.as_ref().map(|c| &c.1).unwrap()[..]);
            } else {
                scratch.clear();
                let mut cps: Vec<usize> = self.members(g).map(|(cp, _)| cp).collect();
                cps.dedup();
                for cp in cps {
                    self.push_cp_columns(cp, &mut scratch);
                }
                scratch.sort_unstable();
                scratch.dedup();
                columns.extend_from_slice(&scratch);
            }
            offsets.push(columns.len());
        }
        SparsityPattern {
            rows,
            offsets,
            columns,
        }
    }

    /// MPIAIJ preallocation for the rows `owned`: per row, the number of columns inside `owned`
    /// (diagonal block, `d_nnz`) and outside it (off-diagonal block, `o_nnz`).
    pub fn preallocation(&self, owned: Range<usize>) -> (Vec<usize>, Vec<usize>) {
        let pattern = self.row_pattern(owned.clone());
        let mut d = Vec::with_capacity(owned.len());
        let mut o = Vec::with_capacity(owned.len());
        for g in pattern.rows.clone() {
            let row = pattern.row(g);
            let inside = row.iter().filter(|&&c| owned.contains(&c)).count();
            d.push(inside);
            o.push(row.len() - inside);
        }
        (d, o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iga::knots::Grading;

    #[test]
    fn periodic_numbering_and_constraints() {
        let patch = Patch::rectangle(1.0, 1.0, 2, [4, 3], &Grading::Uniform, true).unwrap();
        // 4 unique x functions × 5 y functions, 2 components.
        assert_eq!(patch.n_control_points(), 20);
        let mut b = Space::builder(&patch, 2).unwrap();
        b.fix_side(Side::Bottom, 1).unwrap();
        b.fix_side(Side::Bottom, 0).unwrap();
        b.tie_side(Side::Top, 1).unwrap();
        let space = b.build().unwrap();
        assert_eq!(space.n_free(), 40 - 8 - 4 + 1);
        let top = patch.side_control_points(Side::Top).unwrap();
        let g = space.dof(top[0], 1);
        assert!(top.iter().all(|&cp| space.dof(cp, 1) == g));
        assert_eq!(space.members(g.free().unwrap()).count(), 4);
        // Numbering is monotone in (cp, comp) apart from tied members.
        let mut last = None;
        for cp in 0..patch.n_control_points() {
            for c in 0..2 {
                if let Dof::Free(k) = space.dof(cp, c) {
                    if !(c == 1 && top.contains(&cp)) {
                        assert!(last.map_or(true, |l| k > l));
                        last = Some(k);
                    }
                }
            }
        }
        let mut b = Space::builder(&patch, 2).unwrap();
        b.fix(0, 0).unwrap();
        b.tie(&[(0, 0), (1, 0)]).unwrap();
        assert!(matches!(b.build(), Err(SpaceError::FixedAndTied { .. })));
        assert!(Space::builder(&patch, 0).is_err());
        assert!(Space::builder(&patch, 2)
            .unwrap()
            .fix_side(Side::Left, 0)
            .is_err());
        assert!(Space::builder(&patch, 2).unwrap().fix(1000, 0).is_err());
    }

    #[test]
    fn ownership_ranges_are_balanced_and_cover() {
        let patch = Patch::rectangle(1.0, 1.0, 3, [5, 4], &Grading::Uniform, true).unwrap();
        let space = Space::new(&patch, 2).unwrap();
        for n in 1..=7 {
            let r = space.ownership_ranges(n).unwrap();
            assert_eq!(r[0].start, 0);
            assert_eq!(r[n - 1].end, space.n_free());
            for w in r.windows(2) {
                assert_eq!(w[0].end, w[1].start);
            }
            let (mn, mx) = (
                r.iter().map(|x| x.len()).min().unwrap(),
                r.iter().map(|x| x.len()).max().unwrap(),
            );
            assert!(mx - mn <= 1);
        }
        assert!(space.ownership_ranges(0).is_err());
    }

    #[test]
    fn numbering_in_parts_gives_contiguous_owned_ranges() {
        use crate::iga::ProcessGrid;
        let patch = Patch::cuboid([1.0, 1.0, 1.0], 2, [4, 3, 6], &Grading::Uniform, true).unwrap();
        let constrained = |patch| {
            let mut b = Space::builder(patch, 3).unwrap();
            b.fix_side(Side::Top, 0).unwrap();
            b.tie_side(Side::Top, 1).unwrap();
            b
        };
        let natural = constrained(&patch).build().unwrap();
        // One part: the natural numbering, unchanged.
        let one = constrained(&patch).build_in_parts(&|_| 0, 1).unwrap();
        assert_eq!(one.dof_map(), natural.dof_map());
        for ranks in [2, 3, 4, 6] {
            let grid = ProcessGrid::for_patch(&patch, ranks).unwrap();
            assert_eq!(grid.n_parts(), ranks);
            let part_of = |cp| patch.grid_part_of_control_point(&grid, cp);
            let space = constrained(&patch).build_in_parts(&part_of, ranks).unwrap();
            assert_eq!(space.n_free(), natural.n_free());
            let ranges = space.ownership_ranges(ranks).unwrap();
            assert_eq!(ranges[0].start, 0);
            assert_eq!(ranges[ranks - 1].end, space.n_free());
            for w in ranges.windows(2) {
                assert_eq!(w[0].end, w[1].start);
            }
            // Every DOF of a single control point lies in that control point's part.
            for cp in 0..patch.n_control_points() {
                for c in 0..3 {
                    if let Dof::Free(g) = space.dof(cp, c) {
                        if space.members(g).count() == 1 {
                            assert!(ranges[part_of(cp)].contains(&g), "cp {cp} comp {c}");
                        }
                    }
                }
            }
        }
        // On 4 × 6 elements in x × z, slabs across the longer direction cut the least; on 8 × 8,
        // sixteen ranks form a 4 × 4 grid (cut 64 element faces per y layer, against 80 for 2 × 8).
        assert_eq!(ProcessGrid::for_patch(&patch, 4).unwrap().parts, [1, 1, 4]);
        assert_eq!(ProcessGrid::for_patch(&patch, 2).unwrap().parts, [1, 1, 2]);
        assert_eq!(ProcessGrid::for_patch(&patch, 1).unwrap().parts, [1, 1, 1]);
        let square = Patch::cuboid([1.0, 1.0, 1.0], 2, [8, 2, 8], &Grading::Uniform, true).unwrap();
        assert_eq!(
            ProcessGrid::for_patch(&square, 16).unwrap().parts,
            [4, 1, 4]
        );
        assert_eq!(ProcessGrid::for_patch(&square, 2).unwrap().parts, [2, 1, 1]);
    }
}
