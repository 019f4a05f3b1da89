//! The Schur-complement approximation of the mixed u/p saddle point: the pressure mass matrix
//! scaled by `−s² (1/K + 3/(4 G_Δt))` ([`crate::mechanics::schur_coefficient`]), for a
//! block preconditioner that eliminates the pressure (docs/theory.md § "Mixed
//! displacement–pressure formulation"). It depends on the time step (through the law's shear
//! modulus of the step), not on the state.

use crate::assembly::{for_each_element, EvalError, MatrixInsert};
use crate::iga::{Dof, ElementEvaluator, PressureSpace};
use crate::material::MaterialLaw;
use crate::mechanics::{schur_coefficient, schur_mass_block};

/// What the approximation needs of the mixed formulation: the volume quadrature, the pressure
/// space, its scale and first global index, and the law.
pub(super) struct PressureSchur<'a> {
    evaluator: ElementEvaluator<'a>,
    space: &'a PressureSpace,
    /// The scale `s` of the pressure unknowns.
    scale: f64,
    /// Global index of the first pressure unknown.
    first: usize,
    material: MaterialLaw,
}

impl<'a> PressureSchur<'a> {
    pub(super) fn new(
        evaluator: ElementEvaluator<'a>,
        space: &'a PressureSpace,
        scale: f64,
        first: usize,
        material: MaterialLaw,
    ) -> Self {
        PressureSchur {
            evaluator,
            space,
            scale,
            first,
            material,
        }
    }

    /// Adds `Ŝ_mn = −s² c ∫ N_m N_n dV` of `elements` into `matrix`, with `c` at the step `dt`.
    pub(super) fn assemble(
        &mut self,
        elements: &[usize],
        dt: f64,
        matrix: &mut dyn MatrixInsert,
    ) -> Result<(), EvalError> {
        let coefficient = schur_coefficient(&self.material, dt);
        let n_p = self.space.n_basis_per_element();
        let (mut unknowns, mut basis) = (Vec::new(), Vec::new());
        let mut block = vec![0.0; n_p * n_p];
        let mut dofs = Vec::with_capacity(n_p);
        let (space, scale, first) = (self.space, self.scale, self.first);
        for_each_element(&mut self.evaluator, elements.iter().copied(), |_, ev| {
            space.element(ev.element, &mut unknowns, &mut basis);
            schur_mass_block(ev, &basis, unknowns.len(), scale, coefficient, &mut block)
                .map_err(|e| EvalError::Failure(e.to_string()))?;
            dofs.clear();
            dofs.extend(unknowns.iter().map(|m| Dof::Free(first + m)));
            matrix
                .add_matrix_block(&dofs, &dofs, &block)
                .map_err(EvalError::from)
        })
    }
}
