//! A compressed-sparse-row matrix with a fixed pattern, filled through [`MatrixInsert`].
//!
//! Rows `rows` (a global range, the whole system in serial) with sorted columns from a
//! [`SparsityPattern`]; inserting an entry outside the pattern is an error, which makes the matrix a
//! checker of predicted patterns. `y = A x` by the row-wise dot product.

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
