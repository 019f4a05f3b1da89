//! A dense Newton solver for small [`NonlinearSystem`]s in one process (tests, verification).
//!
//! `J(u) Δu = −R(u)` by LU (nalgebra), then a backtracking line search on `‖R‖₂`: the step
//! `α ∈ {1, ½, ¼, …}` is accepted when `‖R(u + αΔu)‖ ≤ (1 − 10⁻⁴α)‖R(u)‖` (Armijo on the
//! residual norm, as PETSc's `bt` line search does); an evaluation outside the domain halves `α`.
//! Converged when `‖R‖ ≤ max(atol, rtol·‖R₀‖)` or the step is below `stol·‖u‖`. Production runs
//! go through PETSc SNES; this solver exists so that whole RVE load paths run in-process.

use nalgebra::{DMatrix, DVector};

use super::sinks::VectorEntries;
use super::system::{EvalError, NewtonSolver, NonlinearSystem, SolveReport};

/// Dense Newton with backtracking.
#[derive(Clone, Debug)]
pub struct DenseNewton {
    pub atol: f64,
    pub rtol: f64,
    pub stol: f64,
    pub max_iterations: usize,
    u: Vec<f64>,
    saved: Vec<f64>,
}

impl DenseNewton {
    /// A solver for `n` unknowns, starting from zero.
    pub fn new(n: usize, atol: f64, rtol: f64, max_iterations: usize) -> Self {
        DenseNewton {
            atol,
            rtol,
            stol: 1e-8,
            max_iterations,
            u: vec![0.0; n],
            saved: vec![0.0; n],
        }
    }

    /// The current solution.
    pub fn solution(&self) -> &[f64] {
        &self.u
    }

    fn residual(system: &mut dyn NonlinearSystem, u: &[f64]) -> Result<DVector<f64>, EvalError> {
        let values: Vec<f64> = system.read_indices().iter().map(|&g| u[g]).collect();
        let mut entries = VectorEntries::default();
        system.residual(&values, &mut entries)?;
        let mut r = DVector::zeros(u.len());
        for (g, v) in entries.0 {
            r[g] += v;
        }
        Ok(r)
    }
}

impl NewtonSolver for DenseNewton {
    fn solve(&mut self, system: &mut dyn NonlinearSystem) -> Result<SolveReport, String> {
        let n = self.u.len();
        let mut domain_error = None;
        let report = |converged, iterations, reason: &str, norm, domain_error| SolveReport {
            converged,
            iterations,
            linear_iterations: iterations,
            reason: reason.to_string(),
            final_residual: norm,
            domain_error,
        };
        let mut r = match Self::residual(system, &self.u) {
            Ok(r) => r,
            Err(EvalError::Domain(m)) => {
                return Ok(report(
                    false,
                    0,
                    "DIVERGED_FUNCTION_DOMAIN",
                    f64::NAN,
                    Some(m),
                ))
            }
            Err(e) => return Err(e.to_string()),
        };
        let tol = self.atol.max(self.rtol * r.norm());
        for it in 0..self.max_iterations {
            let norm = r.norm();
            if norm <= tol {
                return Ok(report(true, it, "CONVERGED_FNORM", norm, domain_error));
            }
            let values: Vec<f64> = system.read_indices().iter().map(|&g| self.u[g]).collect();
            let mut k = DMatrix::zeros(n, n);
            match system.jacobian(&values, &mut k) {
                Ok(()) => {}
                Err(EvalError::Domain(m)) => {
                    return Ok(report(false, it, "DIVERGED_JACOBIAN_DOMAIN", norm, Some(m)))
                }
                Err(e) => return Err(e.to_string()),
            }
            let Some(du) = k.lu().solve(&(-&r)) else {
                return Ok(report(
                    false,
                    it,
                    "DIVERGED_LINEAR_SOLVE",
                    norm,
                    domain_error,
                ));
            };
            let mut alpha = 1.0;
            let accepted = loop {
                let trial: Vec<f64> = self
                    .u
                    .iter()
                    .zip(du.iter())
                    .map(|(u, d)| u + alpha * d)
                    .collect();
                match Self::residual(system, &trial) {
                    Ok(rt) if rt.norm() <= (1.0 - 1e-4 * alpha) * norm => break Some((trial, rt)),
                    Ok(_) => {}
                    Err(EvalError::Domain(m)) => domain_error = Some(m),
                    Err(e) => return Err(e.to_string()),
                }
                alpha *= 0.5;
                if alpha < 1e-6 {
                    break None;
                }
            };
            let Some((trial, rt)) = accepted else {
                return Ok(report(
                    false,
                    it + 1,
                    "DIVERGED_LINE_SEARCH",
                    norm,
                    domain_error,
                ));
            };
            let unorm = trial.iter().map(|v| v * v).sum::<f64>().sqrt();
            self.u = trial;
            r = rt;
            if alpha * du.norm() <= self.stol * unorm {
                return Ok(report(
                    true,
                    it + 1,
                    "CONVERGED_SNORM_RELATIVE",
                    r.norm(),
                    domain_error,
                ));
            }
        }
        let norm = r.norm();
        Ok(report(
            norm <= tol,
            self.max_iterations,
            if norm <= tol {
                "CONVERGED_FNORM"
            } else {
                "DIVERGED_MAX_IT"
            },
            norm,
            domain_error,
        ))
    }

    fn read_values(&mut self, system: &dyn NonlinearSystem) -> Result<Vec<f64>, String> {
        Ok(system.read_indices().iter().map(|&g| self.u[g]).collect())
    }

    fn set_owned(&mut self, values: &[f64]) -> Result<(), String> {
        if values.len() != self.u.len() {
            return Err(format!(
                "{} values for {} unknowns",
                values.len(),
                self.u.len()
            ));
        }
        self.u.copy_from_slice(values);
        Ok(())
    }

    fn owned_values(&mut self) -> Result<Vec<f64>, String> {
        Ok(self.u.clone())
    }

    fn save(&mut self) -> Result<(), String> {
        self.saved.copy_from_slice(&self.u);
        Ok(())
    }

    fn restore(&mut self) -> Result<(), String> {
        self.u.copy_from_slice(&self.saved);
        Ok(())
    }

    fn sum_over_ranks(&self, local: [f64; 3]) -> [f64; 3] {
        local
    }

    fn gather_on_root(&mut self) -> Result<Option<Vec<f64>>, String> {
        Ok(Some(self.u.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::{InsertError, MatrixInsert, VectorInsert};
    use crate::iga::Dof;

    /// `R(u) = (u₀³ + u₁ − 9, u₀ − 2u₁)`, root `(2, 1)`, domain `u₀ ≥ −5`.
    struct Cubic([usize; 2]);

    impl NonlinearSystem for Cubic {
        fn n_unknowns(&self) -> usize {
            2
        }
        fn read_indices(&self) -> &[usize] {
            &self.0
        }
        fn residual(&mut self, u: &[f64], r: &mut dyn VectorInsert) -> Result<(), EvalError> {
            if u[0] < -5.0 {
                return Err(EvalError::Domain("u0 < -5".into()));
            }
            r.add_vector(
                &[Dof::Free(0), Dof::Free(1)],
                &[u[0].powi(3) + u[1] - 9.0, u[0] - 2.0 * u[1]],
            )
            .map_err(|e: InsertError| e.into())
        }
        fn jacobian(&mut self, u: &[f64], j: &mut dyn MatrixInsert) -> Result<(), EvalError> {
            j.add_matrix_block(
                &[Dof::Free(0), Dof::Free(1)],
                &[Dof::Free(0), Dof::Free(1)],
                &[3.0 * u[0] * u[0], 1.0, 1.0, -2.0],
            )?;
            Ok(())
        }
    }

    #[test]
    fn converges_to_the_root_and_restores_saved_states() {
        let mut solver = DenseNewton::new(2, 1e-12, 1e-12, 50);
        solver.set_owned(&[10.0, 0.0]).unwrap();
        solver.save().unwrap();
        let mut system = Cubic([0, 1]);
        let report = solver.solve(&mut system).unwrap();
        assert!(report.converged, "{report:?}");
        // The root (2, 1).
        let u = solver.solution().to_vec();
        assert!(
            (u[0] - 2.0).abs() < 1e-10 && (u[1] - 1.0).abs() < 1e-10,
            "{u:?}"
        );
        solver.restore().unwrap();
        assert_eq!(solver.solution(), &[10.0, 0.0]);
    }
}
