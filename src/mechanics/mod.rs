//! Finite-strain solid mechanics on IGA volume elements: the total-Lagrangian element kernel and a
//! small dense Newton driver for verification.
//!
//! - [`solid`]: [`SolidKernel`], the element residual `R_a = ∫ P : ∂F/∂u_a dV`, its exact tangent and
//!   the element energy, plane strain and 3D, standard or F-bar ([`Locking`]); history per point;
//!   domain errors as [`KernelError`];
//! - [`mixed`]: [`MixedKernel`], the displacement–pressure element (pressure of degree `p − 1`) with
//!   its exact tangent, for [`Locking::Mixed`];
//! - [`deformation`]: `F = I + Σ u_a ⊗ ∇R_a`, `det F`, `F⁻ᵀ`, and [`point_deformations`], the `F̄`
//!   (or `F`) each point's law sees and its derivative with respect to the element's DOFs, for
//!   terms coupled beyond one point;
//! - [`scratch`]: [`SolidScratch`], the work arrays of an element evaluation;
//! - [`kernel_error`]: [`Locking`] and [`KernelError`], shared by the kernels;
//! - [`dense_newton`]: global assembly over a [`crate::iga::Patch`] + [`crate::iga::Space`] into dense
//!   nalgebra matrices and a Newton loop with LU, for small verification problems (patch tests,
//!   beams); production solves go through PETSc SNES.
//!
//! The kernel knows nothing about PETSc or the scene format: it consumes
//! [`crate::iga::ElementValues`] and a [`crate::material::Material`].

pub mod deformation;
pub mod dense_newton;
pub mod kernel_error;
pub mod mixed;
pub mod scratch;
pub mod solid;

#[cfg(test)]
mod mixed_tests;
#[cfg(test)]
mod tests;

pub use deformation::{point_deformations, PointDeformation};
pub use dense_newton::{DenseProblem, NewtonInfo, NewtonParams};
pub use mixed::{
    dilatation_of_pressure, schur_coefficient, schur_mass_block, MixedKernel, VolumetricSplit,
};
pub use solid::{KernelError, Locking, SolidKernel, SolidScratch};
