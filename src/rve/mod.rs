//! The RVE boundary-value problem, from a scene to the nonlinear system of one load step.
//!
//! | file | job |
//! |---|---|
//! | [`spec`] | [`RveSpec`]: the scene resolved once (geometry, law, surface, `ε`, `δ`, tolerances, load path, warnings) |
//! | [`discretization`] | [`Rve`]: NURBS patch and DOF space (periodic in x/z, rigid top plate) |
//! | [`adapt`] | knots along x on the contact edges, graded toward them (`discretization.adapt = "contact"`) |
//! | [`problem`] | [`RveProblem`]: residual, Jacobian, history and contact state on plain slices; its volume integrator (solid, mixed u/p, steady), contact and Uzawa state, fields and summaries |
//! | [`rough`] | rough surfaces resolved with the RVE: realization, splines of data, statistics, resolution warnings |
//! | [`profile`] | [`profile::ContactProfile`]: the contact pressure and gap along the face of a converged state, in the surface frame |
//! | [`steady`] | [`steady::SteadyLines`]: the material lines of quadrature points of steady sliding and their history |
//! | [`line_tangent`] | [`line_tangent::LineTangent`]: the steady Jacobian's coupling along those lines |
//!
//! Nothing here knows PETSc or MPI: [`RveProblem`] implements [`crate::assembly::NonlinearSystem`],
//! which [`crate::petsc::GhostedSystem`] hands to SNES, and which tests drive in-process.

pub mod adapt;
pub mod discretization;
pub mod line_tangent;
pub mod problem;
pub mod profile;
pub mod rough;
pub mod spec;
pub mod steady;

pub use discretization::Rve;
pub use problem::{
    interpolated_contact_fraction, outside_message, ContactSummary, Partition, RveProblem,
    StepState,
};
pub use spec::{
    curvature_warning, linear_params, resolved_scene_json, surface_harmonics, Analytic, LoadMethod,
    LoadPath, RveSpec, SpecError,
};
