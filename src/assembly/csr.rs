//! A compressed-sparse-row matrix with a fixed pattern, filled through [`MatrixInsert`].
//!
//! Rows `rows` (a global range, the whole system in serial) with sorted columns from a
//! [`SparsityPattern`]; inserting an entry outside the pattern is an error, which makes the matrix a
//! checker of predicted patterns. `y = A x` by the row-wise dot product.

use std::ops::Range;

use super::{InsertError, MatrixInsert};
use crate::iga::{Dof, SparsityPattern};

/// CSR matrix with a fixed sparsity pattern.
#[derive(Debug, Clone, PartialEq)]
pub struct CsrMatrix {
    pattern: SparsityPattern,
    values: Vec<f64>,
    n_columns: usize,
}

impl CsrMatrix {
    /// A zero matrix with the pattern `pattern` and `n_columns` columns.
    pub fn from_pattern(pattern: SparsityPattern, n_columns: usize) -> Self {
        let nnz = pattern.nnz();
        CsrMatrix {
            pattern,
            values: vec![0.0; nnz],
            n_columns,
        }
    }
    /// The pattern.
    pub fn pattern(&self) -> &SparsityPattern {
        &self.pattern
    }
    /// Stored values (in pattern order).
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }
    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.pattern.rows.len()
    }
    /// Number of columns.
    pub fn n_columns(&self) -> usize {
        self.n_columns
    }
    /// Sets all values to zero, keeping the pattern.
    pub fn zero(&mut self) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
    }
    /// Entry `(row, col)` if stored.
    pub fn get(&self, row: usize, col: usize) -> Option<f64> {
        if !self.pattern.rows.contains(&row) {
            return None;
        }
        let i = row - self.pattern.rows.start;
        let (a, b) = (self.pattern.offsets[i], self.pattern.offsets[i + 1]);
        self.pattern.columns[a..b]
            .binary_search(&col)
            .ok()
            .map(|k| self.values[a + k])
    }
    /// Diagonal entries of the local rows (zero where not stored).
    pub fn diagonal(&self) -> Vec<f64> {
        self.pattern
            .rows
            .clone()
            .map(|r| self.get(r, r).unwrap_or(0.0))
            .collect()
    }
    /// `y = A x` (`x` of length `n_columns`, `y` of length `n_rows`).
    pub fn matvec(&self, x: &[f64], y: &mut [f64]) {
        let p = &self.pattern;
        for (i, yi) in y.iter_mut().enumerate().take(p.rows.len()) {
            let (a, b) = (p.offsets[i], p.offsets[i + 1]);
            let mut s = 0.0;
            for k in a..b {
                s += self.values[k] * x[p.columns[k]];
            }
            *yi = s;
        }
    }
    /// `(row, col, value)` of all stored entries with non-zero value.
    pub fn nonzero_entries(&self) -> Vec<(usize, usize, f64)> {
        let p = &self.pattern;
        let mut out = Vec::new();
        for (i, r) in p.rows.clone().enumerate() {
            for k in p.offsets[i]..p.offsets[i + 1] {
                if self.values[k] != 0.0 {
                    out.push((r, p.columns[k], self.values[k]));
                }
            }
        }
        out
    }
}

impl MatrixInsert for CsrMatrix {
    fn add_matrix_block(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        values: &[f64],
    ) -> Result<(), InsertError> {
        let nc = cols.len();
        let p = &self.pattern;
        // Free columns sorted once per block, so each row is one forward merge.
        let mut order: Vec<(usize, usize)> = cols
            .iter()
            .enumerate()
            .filter_map(|(j, c)| c.free().map(|g| (g, j)))
            .collect();
        order.sort_unstable();
        for (i, r) in rows.iter().enumerate() {
            let Dof::Free(row) = *r else { continue };
            if !p.rows.contains(&row) {
                return Err(InsertError {
                    row,
                    column: row,
                    reason: "row not owned by this matrix".into(),
                });
            }
            let li = row - p.rows.start;
            let (a, b) = (p.offsets[li], p.offsets[li + 1]);
            let cols_row = &p.columns[a..b];
            let mut k = 0;
            for &(col, j) in &order {
                while k < cols_row.len() && cols_row[k] < col {
                    k += 1;
                }
                if k == cols_row.len() || cols_row[k] != col {
                    return Err(InsertError {
                        row,
                        column: col,
                        reason: "entry outside the sparsity pattern".into(),
                    });
                }
                self.values[a + k] += values[i * nc + j];
            }
        }
        Ok(())
    }
}

/// One rank's rows of a sparse matrix stored as PETSc's AIJ format keeps them: a diagonal block
/// holding the columns `diag_columns` (stored as their offsets from its start) and an
/// off-diagonal block holding the other columns (stored as indices into the ascending
/// `off_columns`), each row sorted in both. On one rank the off-diagonal block is empty and
/// `diag_columns` covers every column. The arrays are borrowed from the matrix; only the values
/// are written.
#[derive(Clone, Debug)]
pub struct SplitRows<'a> {
    /// The rows described (in the matrix's own numbering).
    pub rows: Range<usize>,
    /// The columns of the diagonal block.
    pub diag_columns: Range<usize>,
    /// Row offsets (`rows.len() + 1`) and column offsets of the diagonal block.
    pub diag_offsets: &'a [i32],
    pub diag_indices: &'a [i32],
    /// Row offsets (`rows.len() + 1`, or empty) and column indices (into `off_columns`) of the
    /// off-diagonal block.
    pub off_offsets: &'a [i32],
    pub off_indices: &'a [i32],
    pub off_columns: &'a [i32],
}

/// Where an entry of a row lives: in the diagonal or off-diagonal block's values, at `k`
/// positions from the row's first entry there. Packed into 32 bits (the top bit: off-diagonal).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Slot(u32);

const OFF_BIT: u32 = 1 << 31;

impl Slot {
    fn new(off: bool, k: usize) -> Option<Slot> {
        (k < OFF_BIT as usize).then_some(Slot(k as u32 | if off { OFF_BIT } else { 0 }))
    }
    fn off(self) -> bool {
        self.0 & OFF_BIT != 0
    }
    fn k(self) -> usize {
        (self.0 & !OFF_BIT) as usize
    }
}

impl SplitRows<'_> {
    /// The slot of `(row, col)` (row local to `rows`), if the entry is stored.
    fn find(&self, local_row: usize, col: usize) -> Option<Slot> {
        if self.diag_columns.contains(&col) {
            let (a, b) = (
                self.diag_offsets[local_row] as usize,
                self.diag_offsets[local_row + 1] as usize,
            );
            let target = (col - self.diag_columns.start) as i32;
            let k = self.diag_indices[a..b].binary_search(&target).ok()?;
            Slot::new(false, k)
        } else if self.off_offsets.is_empty() {
            None
        } else {
            let (a, b) = (
                self.off_offsets[local_row] as usize,
                self.off_offsets[local_row + 1] as usize,
            );
            let target = i32::try_from(col).ok()?;
            let k = self.off_indices[a..b]
                .binary_search_by(|&j| self.off_columns[j as usize].cmp(&target))
                .ok()?;
            Slot::new(true, k)
        }
    }

    /// The position in the block's values of the first entry of local row `row`.
    #[inline]
    fn start(&self, local_row: usize, off: bool) -> usize {
        if off {
            self.off_offsets[local_row] as usize
        } else {
            self.diag_offsets[local_row] as usize
        }
    }

    /// The number of stored entries of the diagonal and the off-diagonal block.
    pub fn nonzeros(&self) -> (usize, usize) {
        let n = self.rows.len();
        let off = if self.off_offsets.is_empty() {
            0
        } else {
            self.off_offsets[n] as usize
        };
        (self.diag_offsets[n] as usize, off)
    }
}

/// The value arrays of one [`SplitRows`] (diagonal block, off-diagonal block).
pub struct SplitValues<'a> {
    pub diag: &'a mut [f64],
    pub off: &'a mut [f64],
}

/// The matrices an insertion writes into: `nf × nf` targets indexed `row field · nf + column
/// field` (`None`: no stored entry), and where each DOF sits, as its field and its index in the
/// field's numbering (`None`: skipped). One AIJ matrix is one field, every free DOF its own index.
pub struct Targets<'a> {
    pub fields: usize,
    pub rows: Vec<Option<SplitRows<'a>>>,
    pub locate: &'a dyn Fn(&Dof) -> Option<(usize, usize)>,
}

impl Targets<'_> {
    /// The target of `(row field, column field)` and the row's local index in it, if the row is
    /// one of its rows.
    #[inline]
    fn row_in(&self, fr: usize, fc: usize, row: usize) -> Option<(&SplitRows<'_>, usize)> {
        let t = self.rows[fr * self.fields + fc].as_ref()?;
        t.rows.contains(&row).then(|| (t, row - t.rows.start))
    }
    /// Whether `row` of field `fr` is one of this rank's rows.
    fn owns(&self, fr: usize, row: usize) -> bool {
        (0..self.fields).any(|fc| self.row_in(fr, fc, row).is_some())
    }
}

/// A group of consecutive rows or columns of one insertion: its length, and what its members are.
const GROUP_LEN: u8 = 0x3f;
const GROUP_SKIP: u8 = 0x40;
const GROUP_REMOTE: u8 = 0x80;

/// One planned insertion: the hash of its DOF lists, where its row and column groups and its
/// slots start.
#[derive(Clone, Copy, Debug)]
struct PlannedCall {
    hash: u64,
    groups: u32,
    slots: u32,
    row_groups: u16,
    col_groups: u16,
}

/// The precomputed positions of a Jacobian's insertions in the value arrays of its matrices.
///
/// Recorded once ([`PlanRecorder`]) for the sequence of blocks an evaluation inserts. Each block's
/// rows and columns are cut into groups of at most `block` consecutive indices (a node's
/// components) that share their layout: the columns of a group are adjacent in every row, and
/// the rows of a group have the same relative positions for every column. One slot (4 bytes)
/// then places a whole `block × block` sub-block, about 0.44 bytes per inserted entry for
/// nodes of three components. [`PlannedInsert`] adds the values of later evaluations through
/// the plan; a block that does not match its recorded DOFs (by a hash) is placed by binary
/// search instead, so the plan only decides the speed, never the matrix.
#[derive(Clone, Debug, Default)]
pub struct InsertionPlan {
    calls: Vec<PlannedCall>,
    groups: Vec<u8>,
    slots: Vec<Slot>,
    block: usize,
}

fn hash_dofs(rows: &[Dof], cols: &[Dof]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ ((rows.len() as u64) << 32 | cols.len() as u64);
    for d in rows.iter().chain(cols) {
        let v = match d {
            Dof::Free(g) => *g as u64 + 1,
            Dof::Fixed => 0,
        };
        h = (h ^ v).wrapping_mul(0x0000_0100_0000_01b3).rotate_left(29);
    }
    h
}

impl InsertionPlan {
    /// Bytes held by the plan.
    pub fn bytes(&self) -> usize {
        self.calls.len() * std::mem::size_of::<PlannedCall>()
            + self.groups.len()
            + self.slots.len() * std::mem::size_of::<Slot>()
    }
    /// Number of recorded insertions.
    pub fn calls(&self) -> usize {
        self.calls.len()
    }
    /// Number of slots (placed sub-blocks).
    pub fn slots(&self) -> usize {
        self.slots.len()
    }
}

/// Records an [`InsertionPlan`] from the blocks inserted into it (values ignored).
pub struct PlanRecorder<'t, 'a> {
    targets: &'t Targets<'a>,
    plan: InsertionPlan,
    rows: Vec<Option<(usize, usize)>>,
    cols: Vec<Option<(usize, usize)>>,
    slots: Vec<Option<Slot>>,
    /// The plan reached its index limits; later blocks are not planned.
    full: bool,
}

impl<'t, 'a> PlanRecorder<'t, 'a> {
    /// A recorder for `targets`, grouping at most `block` consecutive indices (1..=63).
    pub fn new(targets: &'t Targets<'a>, block: usize) -> Self {
        PlanRecorder {
            targets,
            plan: InsertionPlan {
                block: block.clamp(1, GROUP_LEN as usize),
                ..Default::default()
            },
            rows: Vec::new(),
            cols: Vec::new(),
            slots: Vec::new(),
            full: false,
        }
    }
    /// The recorded plan.
    pub fn finish(self) -> InsertionPlan {
        self.plan
    }
}

/// Whether `b` continues the run of `a` (same field, next index).
fn next_in_field(a: Option<(usize, usize)>, b: Option<(usize, usize)>) -> bool {
    matches!((a, b), (Some((fa, ia)), Some((fb, ib))) if fa == fb && ib == ia + 1)
}

impl MatrixInsert for PlanRecorder<'_, '_> {
    fn add_matrix_block(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        _: &[f64],
    ) -> Result<(), InsertError> {
        if self.full {
            return Ok(());
        }
        let t = self.targets;
        let block = self.plan.block;
        self.rows.clear();
        self.rows.extend(rows.iter().map(|d| (t.locate)(d)));
        self.cols.clear();
        self.cols.extend(cols.iter().map(|d| (t.locate)(d)));
        let (nr, nc) = (rows.len(), cols.len());
        // The slot of every (owned row, live column); remote rows are passed on whole.
        let owned: Vec<bool> = self
            .rows
            .iter()
            .map(|r| r.is_some_and(|(f, i)| t.owns(f, i)))
            .collect();
        self.slots.clear();
        self.slots.resize(nr * nc, None);
        for (i, r) in self.rows.iter().enumerate() {
            let Some((fr, row)) = *r else { continue };
            if !owned[i] {
                continue;
            }
            for (j, c) in self.cols.iter().enumerate() {
                let Some((fc, col)) = *c else { continue };
                let slot = t
                    .row_in(fr, fc, row)
                    .and_then(|(target, lr)| target.find(lr, col));
                let Some(slot) = slot else {
                    return Err(InsertError {
                        row: rows[i].free().unwrap_or(0),
                        column: cols[j].free().unwrap_or(0),
                        reason: "entry outside the sparsity pattern".into(),
                    });
                };
                self.slots[i * nc + j] = Some(slot);
            }
        }
        let slot = |i: usize, j: usize| self.slots[i * nc + j];
        // Column groups: adjacent in every owned row.
        let groups_start = self.plan.groups.len();
        let mut col_groups: Vec<(usize, usize)> = Vec::new();
        let mut j = 0;
        while j < nc {
            let mut len = 1;
            if self.cols[j].is_some() {
                while j + len < nc
                    && len < block
                    && next_in_field(self.cols[j + len - 1], self.cols[j + len])
                    && (0..nr).all(|i| match (slot(i, j + len - 1), slot(i, j + len)) {
                        (Some(a), Some(b)) => a.off() == b.off() && b.k() == a.k() + 1,
                        (None, None) => true,
                        _ => false,
                    })
                {
                    len += 1;
                }
            }
            col_groups.push((j, len));
            j += len;
        }
        // Row groups: owned rows with the same relative slots for every column.
        let mut row_groups: Vec<(usize, usize, u8)> = Vec::new();
        let mut i = 0;
        while i < nr {
            let kind = match self.rows[i] {
                None => GROUP_SKIP,
                Some(_) if !owned[i] => GROUP_REMOTE,
                Some(_) => 0,
            };
            let mut len = 1;
            if kind == 0 {
                while i + len < nr
                    && len < block
                    && owned[i + len]
                    && next_in_field(self.rows[i + len - 1], self.rows[i + len])
                    && (0..nc).all(|j| slot(i, j) == slot(i + len, j))
                {
                    len += 1;
                }
            }
            row_groups.push((i, len, kind));
            i += len;
        }
        let slots_start = self.plan.slots.len();
        for &(i, len, kind) in &row_groups {
            self.plan.groups.push(len as u8 | kind);
            if kind != 0 {
                continue;
            }
            for &(j, _) in &col_groups {
                if let Some(s) = slot(i, j) {
                    self.plan.slots.push(s);
                }
            }
        }
        for &(j, len) in &col_groups {
            let kind = if self.cols[j].is_none() {
                GROUP_SKIP
            } else {
                0
            };
            self.plan.groups.push(len as u8 | kind);
        }
        // A plan past 2³² slots or groups, or a block of more than 65 535 groups, is not
        // extended: the blocks after it are placed by search.
        let fits = |n: usize, max: usize| n <= max;
        if fits(self.plan.slots.len(), u32::MAX as usize)
            && fits(self.plan.groups.len(), u32::MAX as usize)
            && fits(row_groups.len().max(col_groups.len()), u16::MAX as usize)
        {
            self.plan.calls.push(PlannedCall {
                hash: hash_dofs(rows, cols),
                groups: groups_start as u32,
                slots: slots_start as u32,
                row_groups: row_groups.len() as u16,
                col_groups: col_groups.len() as u16,
            });
        } else {
            self.plan.slots.truncate(slots_start);
            self.plan.groups.truncate(groups_start);
            self.full = true;
        }
        Ok(())
    }
}

/// Adds inserted blocks straight into the value arrays of [`Targets`] through an
/// [`InsertionPlan`] (by binary search where a block does not match the plan). Rows this rank
/// does not own go to `remote` (for PETSc: `MatSetValues`, which sends them at assembly), with
/// the owned rows marked fixed.
pub struct PlannedInsert<'p, 't, 'a, 'v> {
    plan: &'p InsertionPlan,
    targets: &'t Targets<'a>,
    values: Vec<SplitValues<'v>>,
    remote: &'p mut dyn MatrixInsert,
    call: usize,
    /// Insertions placed by the plan and by search.
    pub planned: usize,
    pub searched: usize,
    rows: Vec<Option<(usize, usize)>>,
    cols: Vec<Option<(usize, usize)>>,
    remote_rows: Vec<Dof>,
}

impl<'p, 't, 'a, 'v> PlannedInsert<'p, 't, 'a, 'v> {
    /// Insertion into `values` (one per target, `None` targets with empty arrays), laid out by
    /// `targets`, through `plan`.
    pub fn new(
        plan: &'p InsertionPlan,
        targets: &'t Targets<'a>,
        values: Vec<SplitValues<'v>>,
        remote: &'p mut dyn MatrixInsert,
    ) -> Self {
        PlannedInsert {
            plan,
            targets,
            values,
            remote,
            call: 0,
            planned: 0,
            searched: 0,
            rows: Vec::new(),
            cols: Vec::new(),
            remote_rows: Vec::new(),
        }
    }

    /// Places one block through its planned call.
    fn add_planned(&mut self, call: PlannedCall, nc: usize, values: &[f64]) -> bool {
        let t = self.targets;
        let nf = t.fields;
        let groups = &self.plan.groups[call.groups as usize..];
        let (row_groups, col_groups) = groups.split_at(call.row_groups as usize);
        let col_groups = &col_groups[..call.col_groups as usize];
        let mut slots = self.plan.slots[call.slots as usize..].iter();
        let mut remote = false;
        let mut i = 0;
        for &g in row_groups {
            let rlen = (g & GROUP_LEN) as usize;
            if g & GROUP_REMOTE != 0 {
                remote = true;
            }
            if g & (GROUP_SKIP | GROUP_REMOTE) != 0 {
                i += rlen;
                continue;
            }
            let (fr, row) = self.rows[i].expect("an owned row");
            let mut j = 0;
            for &h in col_groups {
                let clen = (h & GROUP_LEN) as usize;
                if h & GROUP_SKIP != 0 {
                    j += clen;
                    continue;
                }
                let (fc, _) = self.cols[j].expect("a live column");
                let slot = *slots.next().expect("a slot per live group");
                let target = t.rows[fr * nf + fc].as_ref().expect("a planned target");
                let lr = row - target.rows.start;
                let out = &mut self.values[fr * nf + fc];
                let (off, k) = (slot.off(), slot.k());
                let array: &mut [f64] = if off { out.off } else { out.diag };
                for c in 0..rlen {
                    let base = target.start(lr + c, off) + k;
                    let src = &values[(i + c) * nc + j..(i + c) * nc + j + clen];
                    for (dst, v) in array[base..base + clen].iter_mut().zip(src) {
                        *dst += v;
                    }
                }
                j += clen;
            }
            i += rlen;
        }
        remote
    }

    /// Places one block by binary search; `Ok(true)` if it has rows of other ranks.
    fn add_searched(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        values: &[f64],
    ) -> Result<bool, InsertError> {
        let t = self.targets;
        let nc = cols.len();
        let mut remote = false;
        for (i, r) in self.rows.iter().enumerate() {
            let Some((fr, row)) = *r else { continue };
            if !t.owns(fr, row) {
                remote = true;
                continue;
            }
            for (j, c) in self.cols.iter().enumerate() {
                let Some((fc, col)) = *c else { continue };
                let found = t.row_in(fr, fc, row).and_then(|(target, lr)| {
                    target.find(lr, col).map(|s| (s, target.start(lr, s.off())))
                });
                let Some((slot, start)) = found else {
                    return Err(InsertError {
                        row: rows[i].free().unwrap_or(0),
                        column: cols[j].free().unwrap_or(0),
                        reason: "entry outside the sparsity pattern".into(),
                    });
                };
                let out = &mut self.values[fr * t.fields + fc];
                let array: &mut [f64] = if slot.off() { out.off } else { out.diag };
                array[start + slot.k()] += values[i * nc + j];
            }
        }
        Ok(remote)
    }
}

impl MatrixInsert for PlannedInsert<'_, '_, '_, '_> {
    fn add_matrix_block(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        values: &[f64],
    ) -> Result<(), InsertError> {
        let t = self.targets;
        self.rows.clear();
        self.rows.extend(rows.iter().map(|d| (t.locate)(d)));
        self.cols.clear();
        self.cols.extend(cols.iter().map(|d| (t.locate)(d)));
        let planned = self
            .plan
            .calls
            .get(self.call)
            .copied()
            .filter(|c| c.hash == hash_dofs(rows, cols));
        self.call += 1;
        let remote = match planned {
            Some(call) => {
                self.planned += 1;
                self.add_planned(call, cols.len(), values)
            }
            None => {
                self.searched += 1;
                self.add_searched(rows, cols, values)?
            }
        };
        if remote {
            self.remote_rows.clear();
            self.remote_rows
                .extend(rows.iter().zip(&self.rows).map(|(d, r)| match r {
                    Some((f, i)) if !t.owns(*f, *i) => *d,
                    _ => Dof::Fixed,
                }));
            self.remote
                .add_matrix_block(&self.remote_rows, cols, values)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::for_each_element;
    use crate::iga::{Domain, ElementEvaluator, Grading, Patch, Side, Space};

    /// The element blocks of a 2D p = 2 space (components 2, some DOFs fixed), with values that
    /// differ per element and entry.
    fn element_blocks(space: &Space, patch: &Patch) -> Vec<(Vec<Dof>, Vec<f64>)> {
        let mut ev = ElementEvaluator::new(patch, Domain::Volume, None).unwrap();
        let mut out = Vec::new();
        let mut dofs = Vec::new();
        let _ = for_each_element(&mut ev, 0..patch.n_elements(), |e, values| {
            space.element_dofs(&values.control_points, &mut dofs);
            let n = dofs.len();
            let vals = (0..n * n)
                .map(|k| ((e * 7919 + k * 104_729) % 1_000_003) as f64 / 997.0 - 0.3)
                .collect();
            out.push((dofs.clone(), vals));
            Ok::<(), ()>(())
        });
        out
    }

    /// The AIJ arrays of rows `owned` of `pattern` split at the columns `owned`.
    struct Split {
        diag_offsets: Vec<i32>,
        diag_indices: Vec<i32>,
        off_offsets: Vec<i32>,
        off_indices: Vec<i32>,
        off_columns: Vec<i32>,
    }

    fn split(pattern: &SparsityPattern, owned: Range<usize>) -> Split {
        let mut off_columns: Vec<i32> = owned
            .clone()
            .flat_map(|r| pattern.row(r).iter().copied())
            .filter(|c| !owned.contains(c))
            .map(|c| c as i32)
            .collect();
        off_columns.sort_unstable();
        off_columns.dedup();
        let mut s = Split {
            diag_offsets: vec![0],
            diag_indices: Vec::new(),
            off_offsets: vec![0],
            off_indices: Vec::new(),
            off_columns,
        };
        for r in owned.clone() {
            for &c in pattern.row(r) {
                if owned.contains(&c) {
                    s.diag_indices.push((c - owned.start) as i32);
                } else {
                    let j = s.off_columns.binary_search(&(c as i32)).unwrap();
                    s.off_indices.push(j as i32);
                }
            }
            s.diag_offsets.push(s.diag_indices.len() as i32);
            s.off_offsets.push(s.off_indices.len() as i32);
        }
        s
    }

    /// One AIJ matrix's rows `owned` (columns `owned` in the diagonal block) as a target.
    fn targets<'a>(
        s: &'a Split,
        owned: Range<usize>,
        locate: &'a dyn Fn(&Dof) -> Option<(usize, usize)>,
    ) -> Targets<'a> {
        Targets {
            fields: 1,
            rows: vec![Some(SplitRows {
                rows: owned.clone(),
                diag_columns: owned,
                diag_offsets: &s.diag_offsets,
                diag_indices: &s.diag_indices,
                off_offsets: &s.off_offsets,
                off_indices: &s.off_indices,
                off_columns: &s.off_columns,
            })],
            locate,
        }
    }

    /// Planned insertion into one target's `diag` and `off` values.
    fn planned<'p, 't, 'a, 'v>(
        plan: &'p InsertionPlan,
        targets: &'t Targets<'a>,
        diag: &'v mut [f64],
        off: &'v mut [f64],
        remote: &'p mut dyn MatrixInsert,
    ) -> PlannedInsert<'p, 't, 'a, 'v> {
        PlannedInsert::new(plan, targets, vec![SplitValues { diag, off }], remote)
    }

    #[test]
    fn planned_insertion_gives_the_searched_matrix_bit_for_bit_with_remote_rows() {
        let patch = Patch::rectangle(1.0, 1.0, 2, [6, 4], &Grading::Uniform, true).unwrap();
        let mut b = Space::builder(&patch, 2).unwrap();
        b.fix_side(Side::Top, 0).unwrap();
        b.fix_side(Side::Top, 1).unwrap();
        b.fix_side(Side::Bottom, 1).unwrap();
        let space = b.build().unwrap();
        let n = space.n_free();
        let pattern = space.row_pattern(0..n);
        let blocks = element_blocks(&space, &patch);
        let mut reference = CsrMatrix::from_pattern(pattern.clone(), n);
        for (dofs, vals) in &blocks {
            reference.add_matrix_block(dofs, dofs, vals).unwrap();
        }
        // This "rank" owns the first 40 % of the rows; the others' rows go to `remote`.
        let owned = 0..2 * n / 5;
        let s = split(&pattern, owned.clone());
        let locate = |d: &Dof| d.free().map(|g| (0, g));
        let targets = targets(&s, owned.clone(), &locate);
        let mut recorder = PlanRecorder::new(&targets, 2);
        for (dofs, vals) in &blocks {
            recorder.add_matrix_block(dofs, dofs, vals).unwrap();
        }
        let plan = recorder.finish();
        let entries: usize = blocks.iter().map(|(d, _)| d.len() * d.len()).sum();
        assert!(
            plan.slots() * 3 < entries,
            "{} slots for {entries} entries",
            plan.slots()
        );
        // Twice through the plan, then with the first block left out (every later block is
        // then searched, as its position in the sequence no longer matches).
        for skip in [0, 0, 1] {
            let (nd, no) = targets.rows[0].as_ref().unwrap().nonzeros();
            let (mut diag, mut off) = (vec![0.0; nd], vec![0.0; no]);
            let mut remote = CsrMatrix::from_pattern(pattern.clone(), n);
            let mut insert = planned(&plan, &targets, &mut diag, &mut off, &mut remote);
            for (dofs, vals) in &blocks[skip..] {
                insert.add_matrix_block(dofs, dofs, vals).unwrap();
            }
            let (planned, searched) = (insert.planned, insert.searched);
            if skip == 0 {
                assert_eq!((planned, searched), (blocks.len(), 0));
            } else {
                assert_eq!(searched, blocks.len() - 1);
            }
            let mut expected = CsrMatrix::from_pattern(pattern.clone(), n);
            for (dofs, vals) in &blocks[skip..] {
                expected.add_matrix_block(dofs, dofs, vals).unwrap();
            }
            for r in 0..n {
                for (k, &c) in pattern.row(r).iter().enumerate() {
                    let want = expected.get(r, c).unwrap();
                    let got = if owned.contains(&r) {
                        let d = &s;
                        if owned.contains(&c) {
                            diag[d.diag_offsets[r] as usize
                                + d.diag_indices
                                    [d.diag_offsets[r] as usize..d.diag_offsets[r + 1] as usize]
                                    .iter()
                                    .position(|&x| x as usize == c - owned.start)
                                    .unwrap()]
                        } else {
                            let a = d.off_offsets[r] as usize;
                            let j = d.off_columns.binary_search(&(c as i32)).unwrap();
                            off[a + d.off_indices[a..d.off_offsets[r + 1] as usize]
                                .iter()
                                .position(|&x| x as usize == j)
                                .unwrap()]
                        }
                    } else {
                        remote.get(r, c).unwrap()
                    };
                    assert_eq!(
                        want.to_bits(),
                        got.to_bits(),
                        "row {r} column {c} (entry {k}), skip {skip}"
                    );
                }
            }
            if skip == 0 {
                for r in 0..n {
                    for &c in pattern.row(r) {
                        assert_eq!(expected.get(r, c), reference.get(r, c));
                    }
                }
            }
        }
    }

    #[test]
    fn an_entry_outside_the_pattern_is_an_error_in_both_paths() {
        let pattern = SparsityPattern {
            rows: 0..2,
            offsets: vec![0, 1, 2],
            columns: vec![0, 1],
        };
        let s = split(&pattern, 0..2);
        let locate = |d: &Dof| d.free().map(|g| (0, g));
        let targets = targets(&s, 0..2, &locate);
        let dofs = [Dof::Free(0), Dof::Free(1)];
        let mut recorder = PlanRecorder::new(&targets, 2);
        let e = recorder
            .add_matrix_block(&dofs, &dofs, &[1.0; 4])
            .unwrap_err();
        assert_eq!((e.row, e.column), (0, 1));
        let plan = recorder.finish();
        let (mut diag, mut off) = (vec![0.0; 2], vec![]);
        let mut remote = crate::assembly::Discard;
        let mut insert = planned(&plan, &targets, &mut diag, &mut off, &mut remote);
        assert!(insert.add_matrix_block(&dofs, &dofs, &[1.0; 4]).is_err());
    }
}
