//! The nonlinear RVE problem of one load step: residual, Jacobian, history and contact state,
//! on plain slices and the insertion traits of [`crate::assembly`] (no PETSc, no MPI).
//!
//! **Residual.** `R(u) = F_int(u) + R_c(u) − F_ext`, with the finite-strain (F-bar or standard)
//! internal force of [`crate::mechanics::SolidKernel`] assembled by the element loop
//! [`crate::assembly::assemble_with`], the mortar contact force `R_c,B = −Σ_A p_A ∂g̃_A/∂x_B` of the
//! contact-face integrator [`ContactFace`], and `F_ext` the plate load `p(t)·A_top` on the plate
//! DOF. The rigid surface is `y = s(x − c(t)) − s_max`: its highest crests touch the undeformed
//! bottom face, and it slides by `c(t)` under the RVE. Periodicity and the plate leave no free
//! rigid-body mode once the crests are in contact; the first Newton iterate is a uniform downward
//! translation that puts the crests into contact ([`RveProblem::contact_translation`]).
//!
//! **Contact multipliers.** With Lagrange multipliers the unknowns are the free DOFs followed by
//! one multiplier `λ_A/G∞` per slave node (global index `n_dofs + A`; in units of the long-term
//! shear modulus, so that a unit-rescaled scene has the same unknowns), and the residual gains the
//! complementarity rows `C_A` of [`crate::contact::mortar`]; the rank whose DOF range ends at
//! `n_dofs` also owns all multipliers (the face is small against the volume).
//!
//! **Distribution.** A [`Partition`] gives this rank's volume elements (a part of the RVE's grid
//! in x and z, [`Rve::element_partition`]) and its contiguous range of owned DOFs. The contact
//! face is evaluated in full on every rank, which keeps
//! only its owned rows. The problem reads the values of [`RveProblem::read_indices`] (every DOF of
//! its elements and of the face) in that order; the caller gathers them (a PETSc scatter, or a
//! plain copy in serial) and sums the per-rank reactions.
//!
//! **History.** The viscoelastic history of this rank's quadrature points: every evaluation reads
//! the committed history and writes a trial history; [`RveProblem::commit_history`] accepts the
//! trial history of the last evaluation after a converged step. A rejected step needs no rollback.
//!
//! | file | job |
//! |---|---|
//! | `mod.rs` | [`RveProblem`]: its state, its set-up, the history, the [`NonlinearSystem`] |
//! | `volume` | the volume integrator: one element loop, the formulation (solid, mixed u/p, steady) |
//! | `contact` | the contact passes, the Uzawa multipliers and the multiplier unknowns |
//! | `fields` | the unknowns: read values, the Jacobian's pattern, the near null space, the field splits |
//! | `schur` | the mixed formulation's Schur-complement approximation (scaled pressure mass matrix) |
//! | `summary` | what a converged state reports: [`ContactSummary`], the element fields |

use std::ops::Range;

use crate::assembly::{EvalError, Field, MatrixInsert, NonlinearSystem, VectorInsert};
use crate::contact::{ContactFace, ContactParams, SlipRate, Translated};
use crate::iga::{Dof, Domain, ElementEvaluator, Side};

use super::discretization::Rve;
use super::spec::{LoadMethod, RveSpec, SpecError};

mod contact;
mod fields;
mod schur;
mod summary;
mod volume;

pub use summary::{interpolated_contact_fraction, outside_message, ContactSummary};
use volume::Volume;

/// This rank's share of a distributed run.
#[derive(Clone, Debug, PartialEq)]
pub struct Partition {
    pub rank: usize,
    pub ranks: usize,
    /// Owned DOFs (global free indices).
    pub owned: Range<usize>,
}

impl Partition {
    /// The whole problem on one rank.
    pub fn serial(rve: &Rve) -> Partition {
        Partition {
            rank: 0,
            ranks: 1,
            owned: 0..rve.n_dofs(),
        }
    }
}

/// Load and time of the step being solved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepState {
    /// Nominal pressure applied now.
    pub pressure: f64,
    /// Sliding shift of the surface `c(t)`.
    pub shift: f64,
    /// Time step (for the viscous update).
    pub dt: f64,
}

/// The nonlinear RVE problem on one rank.
pub struct RveProblem<'a> {
    rve: &'a Rve,
    contact_params: ContactParams,
    surface_drop: f64,
    /// The RVE length (the period of the multiplier convection).
    length: f64,
    pub state: StepState,
    /// This rank's volume elements, their history and formulation.
    volume: Volume<'a>,
    /// Owned unknowns (DOFs, and the multipliers on the rank that owns them).
    owned: Range<usize>,
    /// Number of multiplier unknowns (0 unless contact uses Lagrange multipliers).
    n_multipliers: usize,
    face: ContactFace<'a>,
    /// Sum of the element internal forces on the fixed (top) DOFs per component, from the last
    /// residual evaluation on this rank.
    fixed_force: [f64; 3],
    /// The global indices read, and global index → position in them (`usize::MAX`: not read).
    read_indices: Vec<usize>,
    read_position: Vec<usize>,
    /// `loading.method = "steady"`: the friction's slip rate is `−v F e₁`.
    steady_slip: bool,
    /// Gauss points per element and face direction at which the contact area is sampled.
    face_samples: usize,
    /// The mixed formulation's Schur-complement approximation (`None` without pressures).
    schur: Option<schur::PressureSchur<'a>>,
}

/// The values `u` of one evaluation (this rank's read values, in the order of
/// [`RveProblem::read_indices`]) and where each global index sits among them.
struct Reader<'r> {
    rve: &'r Rve,
    read_position: &'r [usize],
    u: &'r [f64],
}

impl Reader<'_> {
    /// The value of the global unknown `g`.
    fn value(&self, g: usize) -> f64 {
        self.u[self.read_position[g]]
    }

    /// The displacement coefficients of the control points `cps` (`out[a·dim + c]`); fixed
    /// components are zero.
    fn gather(&self, cps: &[usize], out: &mut Vec<f64>) {
        out.clear();
        for &cp in cps {
            for c in 0..self.rve.dim {
                out.push(match self.rve.space.dof(cp, c) {
                    Dof::Free(g) => self.u[self.read_position[g]],
                    _ => 0.0,
                });
            }
        }
    }
}

impl<'a> RveProblem<'a> {
    /// Sets up this rank's part of the problem.
    pub fn new(rve: &'a Rve, spec: &RveSpec, partition: &Partition) -> Result<Self, SpecError> {
        let surface = Translated::new(spec.surface.clone(), [0.0, -spec.surface_drop, 0.0])
            .map_err(|e| SpecError(format!("surface: {e}")))?;
        let evaluator = ElementEvaluator::new(&rve.patch, Domain::Volume, None)
            .map_err(|e| SpecError(format!("quadrature: {e}")))?;
        let mut face =
            ContactFace::new(&rve.patch, &rve.space, Side::Bottom, spec.contact, surface)
                .map_err(SpecError)?;
        let steady_slip = spec.load.method == LoadMethod::Steady;
        face.set_friction(
            spec.friction.clone(),
            if steady_slip {
                SlipRate::Steady {
                    velocity: spec.load.velocity,
                }
            } else {
                SlipRate::Transient { dt: 0.0 }
            },
        );
        let n_multipliers = if spec.contact.enforcement.is_lagrange_multiplier() {
            face.use_multiplier_unknowns(rve.n_dofs(), spec.pressure_scale);
            face.n_nodes()
        } else {
            0
        };
        let elements = rve.element_partition(partition.ranks)?[partition.rank].clone();
        let schur = (spec.load.method != LoadMethod::Steady)
            .then_some(rve.pressure.as_ref())
            .flatten()
            .map(|space| {
                schur::PressureSchur::new(
                    evaluator.clone(),
                    space,
                    spec.pressure_scale / spec.wavelength,
                    rve.n_dofs() + n_multipliers,
                    spec.material.clone(),
                )
            });
        let volume = Volume::new(
            rve,
            spec,
            evaluator,
            elements,
            &partition.owned,
            rve.n_dofs() + n_multipliers,
        )?;
        let n_unknowns = rve.n_dofs() + n_multipliers + volume.n_pressures();
        let mut owned = partition.owned.clone();
        if owned.end == rve.n_dofs() {
            owned.end = n_unknowns;
        }
        let (read_indices, read_position) = fields::read_indices(rve, &volume, &face, n_unknowns);
        Ok(RveProblem {
            rve,
            contact_params: spec.contact,
            surface_drop: spec.surface_drop,
            length: spec.length,
            state: StepState {
                pressure: 0.0,
                shift: 0.0,
                dt: 0.0,
            },
            volume,
            owned,
            n_multipliers,
            face,
            fixed_force: [0.0; 3],
            read_indices,
            read_position,
            steady_slip,
            face_samples: spec.face_samples,
            schur,
        })
    }

    /// The values `u` of this rank's read indices, for the passes.
    fn reader<'r>(rve: &'r Rve, read_position: &'r [usize], u: &'r [f64]) -> Reader<'r> {
        Reader {
            rve,
            read_position,
            u,
        }
    }

    /// Steady sliding: whether the history comes from the material lines.
    pub fn is_steady(&self) -> bool {
        self.volume.is_steady()
    }

    /// Steady sliding: scales the branch stresses (1: the steady state; 0: the relaxed, elastic
    /// response), the continuation parameter of a start that fails at full coupling.
    pub fn set_steady_coupling(&mut self, coupling: f64) {
        if let Some(s) = self.volume.steady_mut() {
            s.coupling = coupling;
        }
    }

    /// Steady sliding: the sliding velocity (a continuation parameter too).
    pub fn set_steady_velocity(&mut self, velocity: f64) {
        if let Some(s) = self.volume.steady_mut() {
            s.velocity = velocity;
        }
        if self.steady_slip {
            self.face.set_slip_rate(SlipRate::Steady { velocity });
        }
    }

    pub fn rve(&self) -> &Rve {
        self.rve
    }

    /// This rank's volume elements.
    pub fn elements(&self) -> &[usize] {
        self.volume.elements()
    }

    /// Number of history values stored on this rank (0 for elastic rubber).
    pub fn history_values(&self) -> usize {
        self.volume.history().len()
    }

    /// The committed history of this rank's quadrature points.
    pub fn history(&self) -> &[f64] {
        self.volume.history()
    }

    /// Accepts the trial history of the last converged evaluation.
    pub fn commit_history(&mut self) {
        self.volume.commit_history();
    }

    /// Restores a checkpoint's committed history of this rank's quadrature points and the
    /// fixed-DOF forces of its last residual evaluation.
    pub fn restore_committed(
        &mut self,
        history: &[f64],
        fixed_force: [f64; 3],
    ) -> Result<(), SpecError> {
        let stored = self.volume.history().len();
        if history.len() != stored {
            return Err(SpecError(format!(
                "the checkpoint holds {} history values for this rank, the problem {}",
                history.len(),
                stored
            )));
        }
        self.volume.restore_history(history);
        self.fixed_force = fixed_force;
        Ok(())
    }

    /// Sum of the internal forces on this rank's fixed top DOFs at the last residual evaluation,
    /// per component: minus the plate's reaction on the rubber (this rank's share).
    pub fn fixed_force(&self) -> [f64; 3] {
        self.fixed_force
    }

    /// The volume pass: internal forces (into `rhs`, with the reaction on fixed DOFs) and/or the
    /// tangent (into `matrix`), and the trial history.
    fn volume_pass(
        &mut self,
        u: &[f64],
        rhs: Option<&mut dyn VectorInsert>,
        matrix: Option<&mut dyn MatrixInsert>,
    ) -> Result<(), EvalError> {
        let read = Self::reader(self.rve, &self.read_position, u);
        if let Some(reaction) = self.volume.assemble(&read, self.state.dt, rhs, matrix)? {
            self.fixed_force = reaction;
        }
        Ok(())
    }

    /// The volume part of the Jacobian alone (the element loop with the solid kernel), into `j`.
    pub fn volume_tangent(&mut self, u: &[f64], j: &mut dyn MatrixInsert) -> Result<(), EvalError> {
        self.volume_pass(u, None, Some(j))
    }
}

impl NonlinearSystem for RveProblem<'_> {
    fn n_unknowns(&self) -> usize {
        self.rve.n_dofs() + self.n_multipliers + self.n_pressures()
    }

    /// The rigid-body modes of the rubber, evaluated at the control points: translations `e_c`
    /// and rotations `ω × (X − X_c)` about the patch centre (one in 2D, three in 3D). A DOF shared
    /// by several control points (the plate) takes the mean of their values.
    fn near_null_space(&self) -> Vec<Vec<f64>> {
        self.rigid_body_modes()
    }

    /// Two fields: "displacement" (the owned control-point displacements, in runs of `dim`
    /// components of one control point) and "plate" (the tied vertical DOF of the top plate,
    /// coupled to every control point near the top; on the rank that owns it); then "multiplier"
    /// and "pressure" when there are such unknowns.
    fn fields(&self) -> Vec<Field> {
        self.field_splits()
    }

    fn read_indices(&self) -> &[usize] {
        &self.read_indices
    }

    /// With pressure unknowns: the pressure rows of `Ŝ = −s² (1/K + 3/(4 G_Δt)) M`, the scaled
    /// pressure mass matrix ([`crate::mechanics::schur_coefficient`]); the plate and the
    /// multipliers are left empty.
    fn has_schur_approximation(&self) -> bool {
        self.schur.is_some()
    }

    fn schur_approximation(&mut self, matrix: &mut dyn MatrixInsert) -> Result<(), EvalError> {
        match &mut self.schur {
            Some(schur) => schur.assemble(self.volume.elements(), self.state.dt, matrix),
            None => Ok(()),
        }
    }

    fn residual(&mut self, u: &[f64], r: &mut dyn VectorInsert) -> Result<(), EvalError> {
        self.set_surface_shift()?;
        self.volume_pass(u, Some(&mut *r), None)?;
        self.contact_pass(u, Some(&mut *r), None)?;
        if self.owned.contains(&self.rve.plate_dof) {
            r.add_vector(
                &[Dof::Free(self.rve.plate_dof)],
                &[self.state.pressure * self.rve.top_area],
            )?;
        }
        Ok(())
    }

    fn jacobian(&mut self, u: &[f64], j: &mut dyn MatrixInsert) -> Result<(), EvalError> {
        self.set_surface_shift()?;
        self.volume_pass(u, None, Some(&mut *j))?;
        let read = Self::reader(self.rve, &self.read_position, u);
        self.volume.add_line_tangent(&read, &mut *j)?;
        self.contact_pass(u, None, Some(&mut *j))?;
        if self.owned.contains(&self.rve.plate_dof) {
            // The plate's vertical mode is held by contact alone; when a Newton iterate lifts the
            // last nodes off the surface it is singular. A spring of 1e-8 of the full-contact
            // penalty stiffness on the Jacobian only (not the residual) keeps the linear systems
            // regular without changing the converged state.
            let k = 1e-8 * self.contact_params.enforcement.penalty() * self.rve.top_area;
            let g = Dof::Free(self.rve.plate_dof);
            j.add_matrix_block(&[g], &[g], &[k])?;
        }
        Ok(())
    }
}
