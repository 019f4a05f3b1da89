//! Solver self-check: the 2D Bratu problem through PETSc SNES with Rust callbacks.
//!
//! `−Δu − λ·eᵘ = 0` on the unit square, `u = 0` on the boundary, five-point finite differences on
//! an `n × n` grid of interior points (`h = 1/(n+1)`), scaled by `h²` as in PETSc's
//! `snes/tutorials/ex5`:
//!
//! `F_ij = 4u_ij − u_{i−1,j} − u_{i+1,j} − u_{i,j−1} − u_{i,j+1} − h²λ·e^{u_ij}`,
//! `∂F_ij/∂u_ij = 4 − h²λ·e^{u_ij}`, `−1` for the four neighbours.
//!
//! Rows are distributed in contiguous blocks (PETSc's default layout); each rank gathers the
//! ghost rows `±n` around its block through a [`GhostScatter`]. The check exercises the whole
//! binding: initialisation on the rsmpi world, options, preallocated MPIAIJ, scatters, SNES
//! callbacks, convergence history; it is run serially and under `mpirun` by the test suite.

use crate::petsc::{
    self, CallbackError, GhostScatter, Int, Matrix, NonlinearProblem, Petsc, Snes, Vector,
};

/// Outcome of a Bratu solve.
#[derive(Clone, Debug)]
pub struct BratuReport {
    pub n: usize,
    pub lambda: f64,
    pub ranks: usize,
    pub info: petsc::SolveInfo,
    /// The whole solution, gathered on rank 0 (empty on other ranks).
    pub solution: Vec<f64>,
}

struct Bratu {
    n: usize,
    lambda: f64,
    rows: std::ops::Range<usize>,
    ghost_lo: usize,
    scatter: GhostScatter,
}

impl Bratu {
    fn h2(&self) -> f64 {
        let h = 1.0 / (self.n as f64 + 1.0);
        h * h
    }
}

impl NonlinearProblem for Bratu {
    fn residual(&mut self, x: &Vector, f: &mut Vector) -> Result<(), CallbackError> {
        let fail = |e: petsc::PetscError| CallbackError::Failure(e.to_string());
        let (n, h2l, lo, glo) = (
            self.n,
            self.h2() * self.lambda,
            self.rows.start,
            self.ghost_lo,
        );
        let rows = self.rows.clone();
        let u = self.scatter.gather(x).map_err(fail)?;
        let at = |k: usize| u[k - glo];
        let mut out = f.write().map_err(fail)?;
        for k in rows {
            let (i, j) = (k / n, k % n);
            let mut r = 4.0 * at(k) - h2l * at(k).exp();
            if i > 0 {
                r -= at(k - n);
            }
            if i + 1 < n {
                r -= at(k + n);
            }
            if j > 0 {
                r -= at(k - 1);
            }
            if j + 1 < n {
                r -= at(k + 1);
            }
            if !r.is_finite() {
                return Err(CallbackError::Domain(format!(
                    "non-finite residual at grid point ({i}, {j})"
                )));
            }
            out[k - lo] = r;
        }
        Ok(())
    }

    fn jacobian(&mut self, x: &Vector, jac: &mut Matrix) -> Result<(), CallbackError> {
        let fail = |e: petsc::PetscError| CallbackError::Failure(e.to_string());
        let (n, h2l, glo) = (self.n, self.h2() * self.lambda, self.ghost_lo);
        let rows = self.rows.clone();
        let u: Vec<f64> = self.scatter.gather(x).map_err(fail)?.to_vec();
        jac.zero_entries().map_err(fail)?;
        for k in rows {
            let (i, j) = (k / n, k % n);
            let mut cols: Vec<Int> = vec![k as Int];
            let mut vals = vec![4.0 - h2l * u[k - glo].exp()];
            let mut nb = |c: usize| {
                cols.push(c as Int);
                vals.push(-1.0);
            };
            if i > 0 {
                nb(k - n);
            }
            if i + 1 < n {
                nb(k + n);
            }
            if j > 0 {
                nb(k - 1);
            }
            if j + 1 < n {
                nb(k + 1);
            }
            jac.add_values(&[k as Int], &cols, &vals).map_err(fail)?;
        }
        jac.assemble().map_err(fail)
    }
}

/// Solves Bratu on an `n × n` grid with parameter `lambda` (< 6.808 for a solution to exist),
/// starting from `u = 0`.
pub fn solve_bratu(
    petsc: &Petsc,
    n: usize,
    lambda: f64,
    stall: Option<crate::assembly::StallRule>,
) -> petsc::Result<BratuReport> {
    let world = petsc.world();
    let total = n * n;
    let mut x = Vector::mpi(world, None, Some(total))?;
    let rows = x.ownership_range()?;
    let local = rows.len();

    // Exact preallocation of the five-point stencil.
    let (mut diag, mut offdiag) = (vec![0 as Int; local], vec![0 as Int; local]);
    for k in rows.clone() {
        let (i, j) = (k / n, k % n);
        let mut cols = vec![k];
        if i > 0 {
            cols.push(k - n);
        }
        if i + 1 < n {
            cols.push(k + n);
        }
        if j > 0 {
            cols.push(k - 1);
        }
        if j + 1 < n {
            cols.push(k + 1);
        }
        for c in cols {
            if rows.contains(&c) {
                diag[k - rows.start] += 1;
            } else {
                offdiag[k - rows.start] += 1;
            }
        }
    }
    let jac = Matrix::aij(world, local, &diag, &offdiag)?;

    let ghost_lo = rows.start.saturating_sub(n);
    let ghost_hi = (rows.end + n).min(total);
    let ghosts: Vec<Int> = (ghost_lo..ghost_hi).map(|k| k as Int).collect();
    let scatter = GhostScatter::new(&x, &ghosts)?;
    let mut problem = Bratu {
        n,
        lambda,
        rows,
        ghost_lo,
        scatter,
    };

    x.set_all(0.0)?;
    let mut snes = Snes::new(world, &x, jac, None)?;
    snes.set_tolerances(1e-12, 1e-10, 50)?;
    snes.set_stall_rule(stall.map(|r| (r.step, r.iterations)));
    let info = snes.solve(&mut problem, &mut x)?;

    let all: Vec<Int> = if petsc.rank() == 0 {
        (0..total as Int).collect()
    } else {
        Vec::new()
    };
    let mut gather = GhostScatter::new(&x, &all)?;
    let solution = gather.gather(&x)?.to_vec();
    Ok(BratuReport {
        n,
        lambda,
        ranks: petsc.size(),
        info,
        solution,
    })
}
