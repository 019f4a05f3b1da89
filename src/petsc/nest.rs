//! A Jacobian stored by fields: one AIJ block per pair of a system's named fields, held in a
//! PETSc `MATNEST`, so that a field-split preconditioner works on the blocks themselves.
//!
//! `PCFIELDSPLIT` on an AIJ matrix extracts a copy of every diagonal block it preconditions
//! (`MatCreateSubMatrix`): for a 3D displacement field that copy is as large as the Jacobian
//! itself (about 4.4 kB per unknown at p = 2, docs/scaling.md). A `MATNEST` built from the
//! same index sets hands out its blocks without copying. The blocks are numbered in the fields'
//! own global numberings (field `f`'s unknowns owned by rank `r` come after those of the lower
//! ranks, in ascending global order), the diagonal blocks carry the field's node block size (so
//! algebraic multigrid aggregates nodes), and the matrix acts on the ordinary distributed
//! vectors of the system through the index sets.
//!
//! Insertion ([`NestInsert`]) routes every element block to the blocks it touches; the explicit
//! zero pattern inserted at creation fixes each block's non-zero structure, so an insertion
//! outside the system's declared pattern is an error, as in the AIJ Jacobian.

use std::ops::Range;

use mpi::collective::SystemOperation;
use mpi::datatype::PartitionMut;
use mpi::traits::{Communicator, CommunicatorCollectives};

use super::error::{check, Result};
use super::mat::Matrix;
use super::split::IndexSet;
use super::{sys, Comm, Int, PetscError};
use crate::assembly::{Field, InsertError, MatrixInsert};
use crate::iga::Dof;

/// Where every global unknown sits in the field numberings.
pub struct FieldLayout {
    /// The field of each global unknown.
    field_of: Vec<u8>,
    /// The index of each global unknown in its field's global numbering.
    index_in_field: Vec<Int>,
    /// Per field: this rank's range in the field's numbering.
    owned: Vec<Range<Int>>,
    /// Per field: its global size.
    sizes: Vec<Int>,
}

impl FieldLayout {
    /// The layout of `fields`, which partition this rank's rows `owned` (checked by
    /// [`super::split::check_fields`]); `n` is the global number of unknowns. Collective.
    pub fn new(fields: &[Field], owned: Range<usize>, n: usize) -> Result<FieldLayout> {
        let world = crate::petsc::communicator();
        if fields.len() > u8::MAX as usize {
            return Err(PetscError::new(-1, "more than 255 fields"));
        }
        let counts: Vec<Int> = fields.iter().map(|f| f.indices.len() as Int).collect();
        // Field offsets of this rank: the sums of the lower ranks' counts (exclusive scan).
        let mut all_counts = vec![0 as Int; counts.len() * world.size() as usize];
        world.all_gather_into(&counts[..], &mut all_counts[..]);
        let rank = world.rank() as usize;
        let mut owned_ranges = Vec::with_capacity(fields.len());
        let mut sizes = Vec::with_capacity(fields.len());
        for f in 0..fields.len() {
            let column = |r: usize| all_counts[r * fields.len() + f];
            let start: Int = (0..rank).map(column).sum();
            let size: Int = (0..world.size() as usize).map(column).sum();
            owned_ranges.push(start..start + counts[f]);
            sizes.push(size);
        }
        let mut local_field = vec![u8::MAX; owned.len()];
        let mut local_index = vec![-1 as Int; owned.len()];
        for (f, field) in fields.iter().enumerate() {
            for (k, &g) in field.indices.iter().enumerate() {
                local_field[g - owned.start] = f as u8;
                local_index[g - owned.start] = owned_ranges[f].start + k as Int;
            }
        }
        // Every rank owns one contiguous range, in rank order: gather the ranges' entries.
        let size = world.size() as usize;
        let mut rows = vec![0 as Int; size];
        world.all_gather_into(&[owned.len() as Int][..], &mut rows[..]);
        let mut starts = vec![0 as Int; size];
        world.all_gather_into(&[owned.start as Int][..], &mut starts[..]);
        let mut expected = 0;
        for (r, (&s, &c)) in starts.iter().zip(&rows).enumerate() {
            if s != expected {
                return Err(PetscError::new(
                    -1,
                    &format!(
                        "rank {r} owns rows from {s}, expected {expected} (rows in rank order)"
                    ),
                ));
            }
            expected += c;
        }
        if expected as usize != n {
            return Err(PetscError::new(
                -1,
                &format!("the ranks own {expected} rows of {n}"),
            ));
        }
        let mut field_of = vec![0u8; n];
        let mut index_in_field = vec![0 as Int; n];
        {
            let mut part = PartitionMut::new(&mut field_of[..], &rows[..], &starts[..]);
            world.all_gather_varcount_into(&local_field[..], &mut part);
        }
        {
            let mut part = PartitionMut::new(&mut index_in_field[..], &rows[..], &starts[..]);
            world.all_gather_varcount_into(&local_index[..], &mut part);
        }
        Ok(FieldLayout {
            field_of,
            index_in_field,
            owned: owned_ranges,
            sizes,
        })
    }

    /// The number of fields.
    pub fn fields(&self) -> usize {
        self.sizes.len()
    }

    /// Field and field index of the global unknown `g`.
    fn locate(&self, g: usize) -> (usize, Int) {
        (self.field_of[g] as usize, self.index_in_field[g])
    }
}

/// The blocked Jacobian of `fields` with the exact non-zero pattern `pattern` (global columns of
/// the rows `first_row..`), and the fields' index sets, which the field split must be given (the
/// nest finds its blocks by them). Blocks without any non-zero on any rank are left empty.
pub fn nest_with_pattern(
    comm: Comm,
    fields: &[Field],
    layout: &FieldLayout,
    first_row: usize,
    pattern: &[Vec<usize>],
) -> Result<(Matrix, Vec<IndexSet>)> {
    let nf = layout.fields();
    let local = |f: usize| (layout.owned[f].end - layout.owned[f].start) as usize;
    // Per block (row field, column field): non-zeros of each local row inside / outside the
    // column field's owned range.
    let mut diag: Vec<Vec<Int>> = (0..nf * nf).map(|b| vec![0; local(b / nf)]).collect();
    let mut offdiag = diag.clone();
    for (i, cols) in pattern.iter().enumerate() {
        let (fr, r) = layout.locate(first_row + i);
        let r = (r - layout.owned[fr].start) as usize;
        for &c in cols {
            let (fc, jc) = layout.locate(c);
            let b = fr * nf + fc;
            if layout.owned[fc].contains(&jc) {
                diag[b][r] += 1;
            } else {
                offdiag[b][r] += 1;
            }
        }
    }
    let world = crate::petsc::communicator();
    let local_nnz: Vec<i64> = (0..nf * nf)
        .map(|b| diag[b].iter().chain(&offdiag[b]).map(|&k| k as i64).sum())
        .collect();
    let mut global_nnz = vec![0i64; nf * nf];
    world.all_reduce_into(&local_nnz[..], &mut global_nnz[..], SystemOperation::sum());
    let sets = fields
        .iter()
        .map(|f| {
            let indices: Vec<Int> = f.indices.iter().map(|&g| g as Int).collect();
            IndexSet::general(comm, &indices, f.block_size)
        })
        .collect::<Result<Vec<IndexSet>>>()?;
    let mut blocks: Vec<Option<Matrix>> = Vec::with_capacity(nf * nf);
    for b in 0..nf * nf {
        let (fr, fc) = (b / nf, b % nf);
        if global_nnz[b] == 0 {
            blocks.push(None);
            continue;
        }
        blocks.push(Some(Matrix::aij_block(
            comm,
            (local(fr), local(fc)),
            (layout.sizes[fr], layout.sizes[fc]),
            (fields[fr].block_size, fields[fc].block_size),
            &diag[b],
            &offdiag[b],
        )?));
    }
    drop((diag, offdiag));
    // The explicit zeros of the pattern, row by row.
    let mut columns: Vec<Vec<Int>> = vec![Vec::new(); nf];
    for (i, cols) in pattern.iter().enumerate() {
        let (fr, r) = layout.locate(first_row + i);
        columns.iter_mut().for_each(|c| c.clear());
        for &c in cols {
            let (fc, jc) = layout.locate(c);
            columns[fc].push(jc);
        }
        for (fc, cols) in columns.iter().enumerate() {
            if cols.is_empty() {
                continue;
            }
            let zeros = vec![0.0; cols.len()];
            blocks[fr * nf + fc]
                .as_mut()
                .expect("a block with non-zeros exists")
                .add_values(&[r], cols, &zeros)?;
        }
    }
    for m in blocks.iter_mut().flatten() {
        m.assemble()?;
    }
    let raw_sets: Vec<sys::IS> = sets.iter().map(|s| s.raw()).collect();
    let raw_blocks: Vec<sys::Mat> = blocks
        .iter()
        .map(|m| m.as_ref().map_or(std::ptr::null_mut(), |m| m.raw()))
        .collect();
    let mut nest: sys::Mat = std::ptr::null_mut();
    unsafe {
        check(sys::MatCreateNest(
            comm.raw(),
            nf as Int,
            raw_sets.as_ptr(),
            nf as Int,
            raw_sets.as_ptr(),
            raw_blocks.as_ptr(),
            &mut nest,
        ))?;
    }
    // The nest holds its own references to the blocks; ours drop here.
    let mut nest = Matrix::from_raw(nest);
    let standard = super::cstring("standard")?;
    unsafe { check(sys::MatNestSetVecType(nest.raw(), standard.as_ptr()))? };
    nest.assemble()?;
    Ok((nest, sets))
}

/// Number of stored non-zeros of a nest's blocks over all ranks.
pub fn nest_nonzeros(nest: &Matrix, fields: usize) -> Result<usize> {
    let mut total = 0;
    for b in 0..fields * fields {
        if let Some(block) = sub_matrix(nest, b / fields, b % fields)? {
            total += block.nonzeros()?;
        }
    }
    Ok(total)
}

/// The block `(i, j)` of a nest (borrowed), or `None` if it is empty.
pub(super) fn sub_matrix(nest: &Matrix, i: usize, j: usize) -> Result<Option<Matrix>> {
    let mut raw: sys::Mat = std::ptr::null_mut();
    unsafe {
        check(sys::MatNestGetSubMat(
            nest.raw(),
            i as Int,
            j as Int,
            &mut raw,
        ))?
    };
    Ok((!raw.is_null()).then(|| Matrix::borrowed(raw)))
}

/// Element blocks into a nest's blocks: each global index is translated into its field's
/// numbering, and the entries of each pair of fields go to that pair's block.
pub struct NestInsert<'a> {
    layout: &'a FieldLayout,
    blocks: Vec<Option<Matrix>>,
    rows: Vec<(usize, Int)>,
    cols: Vec<(usize, Int)>,
    masked_rows: Vec<Int>,
    masked_cols: Vec<Int>,
}

impl<'a> NestInsert<'a> {
    /// Insertion into `nest` (borrowed for the evaluation), laid out by `layout`.
    pub fn new(nest: &Matrix, layout: &'a FieldLayout) -> Result<NestInsert<'a>> {
        let nf = layout.fields();
        let blocks = (0..nf * nf)
            .map(|b| sub_matrix(nest, b / nf, b % nf))
            .collect::<Result<Vec<_>>>()?;
        Ok(NestInsert {
            layout,
            blocks,
            rows: Vec::new(),
            cols: Vec::new(),
            masked_rows: Vec::new(),
            masked_cols: Vec::new(),
        })
    }
}

/// Field and field index of a DOF (`usize::MAX` for a fixed one).
pub(super) fn locate_dof(layout: &FieldLayout, d: &Dof) -> (usize, Int) {
    match d {
        Dof::Free(g) => layout.locate(*g),
        Dof::Fixed => (usize::MAX, -1),
    }
}

impl MatrixInsert for NestInsert<'_> {
    fn add_matrix_block(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        values: &[f64],
    ) -> std::result::Result<(), InsertError> {
        let layout = self.layout;
        self.rows.clear();
        self.rows.extend(rows.iter().map(|d| locate_dof(layout, d)));
        self.cols.clear();
        self.cols.extend(cols.iter().map(|d| locate_dof(layout, d)));
        let nf = layout.fields();
        let present = |v: &[(usize, Int)], f: usize| v.iter().any(|&(g, _)| g == f);
        for fr in (0..nf).filter(|&f| present(&self.rows, f)) {
            self.masked_rows.clear();
            self.masked_rows
                .extend(self.rows.iter().map(|&(f, i)| if f == fr { i } else { -1 }));
            for fc in (0..nf).filter(|&f| present(&self.cols, f)) {
                self.masked_cols.clear();
                self.masked_cols
                    .extend(self.cols.iter().map(|&(f, i)| if f == fc { i } else { -1 }));
                let failure = |reason: String| InsertError {
                    row: rows.iter().find_map(|d| d.free()).unwrap_or(0),
                    column: cols.iter().find_map(|d| d.free()).unwrap_or(0),
                    reason,
                };
                let block = self.blocks[fr * nf + fc].as_mut().ok_or_else(|| {
                    failure(format!("fields {fr} and {fc} have no block in the pattern"))
                })?;
                block
                    .add_values(&self.masked_rows, &self.masked_cols, values)
                    .map_err(|e| failure(e.to_string()))?;
            }
        }
        Ok(())
    }
}
