//! Scale-free Newton systems: the residual and the Jacobian multiplied by a power of two.
//!
//! A scene and its unit-rescaled twin (all stresses times `s`) have residuals and Jacobians that
//! differ by the factor `s`; the Newton updates `−J⁻¹R` are the same. Linear solvers, though, have
//! absolute thresholds (LU's zero-pivot tolerance, about 1e-14): at `G∞ = 1e-30` every pivot is
//! below it and the factorization fails. [`Scaled`] multiplies `R` and `J` by `c = 2^k`, the power
//! of two nearest to `1/F` for the force scale `F = G∞·λ^(dim−1)` ([`power_of_two_near_inverse`]),
//! so that the solver sees entries of order one whatever the units. Multiplying by a power of two
//! is exact in floating point (short of overflow or underflow): LU's multipliers `(c a)/(c p)`,
//! its triangular solves and the Newton update are bit for bit those of the unscaled system, so
//! results do not change; norms scale by `c` exactly, and the absolute Newton tolerance is scaled
//! with them ([`ScaledNewton`] does both). For a scene with `F = 1` the factor is 1 and nothing is
//! touched.

use crate::iga::Dof;

use super::{
    EvalError, InsertError, MatrixInsert, NewtonSolver, NonlinearSystem, SolveReport, VectorInsert,
};

/// `2^k` with `k = −round(log₂ scale)`, so that `scale·2^k ∈ [1/√2, √2]`; 1 for a scale that is
/// not a positive normal number. `k` stays within ±1000, so the factor is a normal number.
pub fn power_of_two_near_inverse(scale: f64) -> f64 {
    if !(scale.is_normal() && scale > 0.0) {
        return 1.0;
    }
    let k = (-scale.log2().round()).clamp(-1000.0, 1000.0) as i64;
    f64::from_bits(((1023 + k) as u64) << 52)
}

/// A system whose residual and Jacobian are those of `system` times `factor` (a power of two).
pub struct Scaled<'s> {
    system: &'s mut dyn NonlinearSystem,
    factor: f64,
}

impl<'s> Scaled<'s> {
    pub fn new(system: &'s mut dyn NonlinearSystem, factor: f64) -> Self {
        Scaled { system, factor }
    }
}

/// Multiplies the values inserted through it by `factor`.
struct ScaledSink<'t, T: ?Sized> {
    target: &'t mut T,
    factor: f64,
    buffer: Vec<f64>,
}

impl<T: ?Sized> ScaledSink<'_, T> {
    fn scaled(&mut self, values: &[f64]) -> &[f64] {
        self.buffer.clear();
        self.buffer.extend(values.iter().map(|v| v * self.factor));
        &self.buffer
    }
}

impl VectorInsert for ScaledSink<'_, dyn VectorInsert + '_> {
    fn add_vector(&mut self, rows: &[Dof], values: &[f64]) -> Result<(), InsertError> {
        self.scaled(values);
        self.target.add_vector(rows, &self.buffer)
    }
}

impl MatrixInsert for ScaledSink<'_, dyn MatrixInsert + '_> {
    fn add_matrix_block(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        values: &[f64],
    ) -> Result<(), InsertError> {
        self.scaled(values);
        self.target.add_matrix_block(rows, cols, &self.buffer)
    }
}

impl NonlinearSystem for Scaled<'_> {
    fn n_unknowns(&self) -> usize {
        self.system.n_unknowns()
    }

    fn read_indices(&self) -> &[usize] {
        self.system.read_indices()
    }

    fn residual(&mut self, u: &[f64], r: &mut dyn VectorInsert) -> Result<(), EvalError> {
        if self.factor == 1.0 {
            return self.system.residual(u, r);
        }
        let mut sink = ScaledSink {
            target: r,
            factor: self.factor,
            buffer: Vec::new(),
        };
        self.system.residual(u, &mut sink)
    }

    fn jacobian(&mut self, u: &[f64], j: &mut dyn MatrixInsert) -> Result<(), EvalError> {
        if self.factor == 1.0 {
            return self.system.jacobian(u, j);
        }
        let mut sink = ScaledSink {
            target: j,
            factor: self.factor,
            buffer: Vec::new(),
        };
        self.system.jacobian(u, &mut sink)
    }

    fn near_null_space(&self) -> Vec<Vec<f64>> {
        self.system.near_null_space()
    }

    fn fields(&self) -> Vec<super::Field> {
        self.system.fields()
    }

    fn has_schur_approximation(&self) -> bool {
        self.system.has_schur_approximation()
    }

    /// The system's approximation times `factor`, as the Jacobian it approximates.
    fn schur_approximation(&mut self, matrix: &mut dyn MatrixInsert) -> Result<(), EvalError> {
        if self.factor == 1.0 {
            return self.system.schur_approximation(matrix);
        }
        let mut sink = ScaledSink {
            target: matrix,
            factor: self.factor,
            buffer: Vec::new(),
        };
        self.system.schur_approximation(&mut sink)
    }
}

/// A Newton solver that solves every system [`Scaled`] by `factor`; its reports give the residual
/// norms of the unscaled system. The solver inside must have been given the absolute tolerance
/// times `factor`.
pub struct ScaledNewton<'n> {
    inner: &'n mut dyn NewtonSolver,
    factor: f64,
}

impl<'n> ScaledNewton<'n> {
    pub fn new(inner: &'n mut dyn NewtonSolver, factor: f64) -> Self {
        ScaledNewton { inner, factor }
    }
}

impl NewtonSolver for ScaledNewton<'_> {
    fn solve(&mut self, system: &mut dyn NonlinearSystem) -> Result<SolveReport, String> {
        let mut report = self.inner.solve(&mut Scaled::new(system, self.factor))?;
        report.final_residual /= self.factor;
        Ok(report)
    }
    fn set_line_search(&mut self, kind: super::LineSearch) -> Result<(), String> {
        self.inner.set_line_search(kind)
    }
    fn set_stall_rule(&mut self, rule: Option<super::StallRule>) -> Result<(), String> {
        self.inner.set_stall_rule(rule)
    }
    fn read_values(&mut self, system: &dyn NonlinearSystem) -> Result<Vec<f64>, String> {
        self.inner.read_values(system)
    }
    fn set_owned(&mut self, values: &[f64]) -> Result<(), String> {
        self.inner.set_owned(values)
    }
    fn owned_values(&mut self) -> Result<Vec<f64>, String> {
        self.inner.owned_values()
    }
    fn save(&mut self) -> Result<(), String> {
        self.inner.save()
    }
    fn restore(&mut self) -> Result<(), String> {
        self.inner.restore()
    }
    fn sum_over_ranks(&self, local: [f64; 3]) -> [f64; 3] {
        self.inner.sum_over_ranks(local)
    }
    fn gather_on_root(&mut self) -> Result<Option<Vec<f64>>, String> {
        self.inner.gather_on_root()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_are_powers_of_two_near_the_inverse_scale() {
        assert_eq!(power_of_two_near_inverse(1.0), 1.0);
        assert_eq!(power_of_two_near_inverse(3.0), 0.25);
        assert_eq!(power_of_two_near_inverse(1e-30), 2f64.powi(100));
        for s in [1e-300, 1e-30, 0.7, 1.0, 1.5, 1e30, 1e300] {
            let c = power_of_two_near_inverse(s);
            assert_eq!(c.to_bits() & ((1u64 << 52) - 1), 0, "{c} is a power of two");
            let r = s * c;
            assert!((0.7..=1.42).contains(&r), "scale {s}: {r}");
        }
        assert_eq!(power_of_two_near_inverse(0.0), 1.0);
        assert_eq!(power_of_two_near_inverse(f64::NAN), 1.0);
    }

    #[test]
    fn scaled_residual_and_jacobian_are_exact_multiples() {
        struct Quadratic;
        impl NonlinearSystem for Quadratic {
            fn n_unknowns(&self) -> usize {
                1
            }
            fn read_indices(&self) -> &[usize] {
                &[0]
            }
            fn residual(&mut self, u: &[f64], r: &mut dyn VectorInsert) -> Result<(), EvalError> {
                Ok(r.add_vector(&[Dof::Free(0)], &[u[0] * u[0] - 0.3])?)
            }
            fn jacobian(&mut self, u: &[f64], j: &mut dyn MatrixInsert) -> Result<(), EvalError> {
                Ok(j.add_matrix_block(&[Dof::Free(0)], &[Dof::Free(0)], &[2.0 * u[0]])?)
            }
        }
        let mut q = Quadratic;
        let c = power_of_two_near_inverse(1e-30);
        let mut scaled = Scaled::new(&mut q, c);
        let mut r = vec![0.0];
        scaled.residual(&[0.7], &mut r).unwrap();
        assert_eq!(r[0], (0.7f64 * 0.7 - 0.3) * c);
        let mut j = nalgebra::DMatrix::<f64>::zeros(1, 1);
        scaled.jacobian(&[0.7], &mut j).unwrap();
        assert_eq!(j[(0, 0)], 1.4 * c);
    }
}
