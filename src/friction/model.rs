//! The RVE boundary-value problem: NURBS patch, DOF space, rubber, contact face, and the global
//! residual and Jacobian handed to PETSc SNES.
//!
//! **Geometry and constraints.** The rubber occupies `[0, L] × [0, H]` (× `[0, W]` in 3D) in the
//! reference configuration, periodic in x (and z). The rigid surface is
//! `y = s(x − c(t)) − s_max`: its highest crests touch the undeformed bottom face, and it slides
//! by `c(t) = v·t` under the RVE. The top face is a rigid plate: its horizontal displacement is
//! fixed (it holds the RVE while the surface slides) and its vertical displacement is one tied DOF
//! that carries the external force `−p(t)·A_top`. Periodicity and the plate leave no free
//! rigid-body mode once the crests are in contact; the first Newton iterate is a uniform downward
//! translation that puts the crests into contact, so no Jacobian is singular.
//!
//! **Residual.** `R(u) = F_int(u) + R_c(u) − F_ext`, with the finite-strain (F-bar or standard)
//! internal force of [`crate::mechanics`], the mortar contact force
//! `R_c,B = −Σ_A p_A ∂g̃_A/∂x_B` of [`crate::contact`], and `F_ext` the plate load.
//!
//! **Distribution.** Each rank assembles the volume elements of its x-slab and owns a contiguous
//! range of DOFs (a slab of control points). The contact face is one-dimensional (two-dimensional
//! in 3D) and cheap, so every rank evaluates all of it and inserts only the rows it owns: the
//! weighted gaps need no reduction and serial and parallel runs sum the same numbers. Ghost values
//! come from one [`GhostScatter`] of all DOFs the rank touches.

use std::ops::Range;

use crate::contact::{
    contact_coupling_pattern, ContactParams, ContactResultants, EggBox, Enforcement, FacePoint,
    Flat, MortarContact, NormalGap, Ridges, RigidSurface, Sinusoid, SinusoidSum, Translated,
};
use crate::iga::{Dof, Domain, ElementEvaluator, Grading, Patch, Side, Space};
use crate::material::{
    Material, MaterialLaw, NeoHookean, NeoHookeanParams, Viscoelastic, ViscoelasticParams,
};
use crate::mechanics::{Locking, SolidKernel};
use crate::petsc::{self, CallbackError, GhostScatter, Int, Matrix, NonlinearProblem, Vector};
use crate::scene::{self, Scene};

/// An error while building the RVE model, naming what was wrong.
#[derive(Debug)]
pub struct ModelError(pub String);

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

fn model_err(what: &str) -> impl Fn(&dyn std::fmt::Display) -> ModelError + '_ {
    move |e| ModelError(format!("{what}: {e}"))
}

/// The rigid surface of a scene in its own frame (before the sliding shift).
pub fn surface_of(scene: &Scene) -> Result<Box<dyn RigidSurface>, ModelError> {
    let lambda = scene.geometry.wavelength;
    let err = |e: crate::contact::ParameterError| ModelError(format!("surface: {e}"));
    Ok(match &scene.surface {
        scene::Surface::Flat => Box::new(Flat::new(0.0).map_err(err)?),
        scene::Surface::Sinusoid { amplitude, phase } => {
            Box::new(Sinusoid::new(*amplitude, lambda, *phase).map_err(err)?)
        }
        scene::Surface::Sum { components } => {
            let terms = components
                .iter()
                .map(|c| Sinusoid::new(c.amplitude, lambda / c.harmonic as f64, c.phase))
                .collect::<Result<Vec<_>, _>>()
                .map_err(err)?;
            Box::new(SinusoidSum::new(terms).map_err(err)?)
        }
        scene::Surface::Ridges { amplitude } => {
            Box::new(Ridges::new(*amplitude, lambda, 0.0).map_err(err)?)
        }
        scene::Surface::EggBox { amplitude } => {
            Box::new(EggBox::new(*amplitude, lambda, lambda).map_err(err)?)
        }
    })
}

/// The rubber law of a scene.
pub fn material_of(scene: &Scene) -> Result<MaterialLaw, ModelError> {
    Ok(match &scene.material {
        scene::Material::NeoHookean {
            shear_modulus,
            bulk_modulus,
        } => MaterialLaw::NeoHookean(
            NeoHookean::new(NeoHookeanParams {
                shear_modulus: *shear_modulus,
                bulk_modulus: *bulk_modulus,
            })
            .map_err(|e| ModelError(format!("material: {e}")))?,
        ),
        scene::Material::Viscoelastic {
            shear_modulus,
            bulk_modulus,
            branches,
        } => MaterialLaw::Viscoelastic(
            Viscoelastic::new(ViscoelasticParams {
                long_term_shear_modulus: *shear_modulus,
                bulk_modulus: *bulk_modulus,
                prony_moduli: branches.iter().map(|b| b.modulus).collect(),
                relaxation_times: branches.iter().map(|b| b.relaxation_time).collect(),
            })
            .map_err(|e| ModelError(format!("material: {e}")))?,
        ),
    })
}

/// The discretized RVE: geometry, space, face-to-node maps.
pub struct Rve {
    pub dim: usize,
    pub patch: Patch,
    pub space: Space,
    /// Global index of the plate's vertical DOF.
    pub plate_dof: usize,
    /// Area of the top face (length in 2D: forces are per unit depth).
    pub top_area: f64,
    /// Slave node (index into the contact arrays) → unique control point of the bottom face.
    pub face_control_points: Vec<usize>,
    /// Unique control point → slave node.
    node_of_cp: Vec<Option<usize>>,
}

impl Rve {
    /// Builds the patch and space of a scene (periodic x/z, plate on top).
    pub fn new(scene: &Scene) -> Result<Rve, ModelError> {
        let g = &scene.geometry;
        let d = &scene.discretization;
        let dim = g.dim as usize;
        let degree = d.degree as usize;
        let length = g.wavelength * g.periods as f64;
        let nx = (d.elements_per_wavelength * g.periods) as usize;
        let ny = d.elements_height as usize;
        let grading = if d.grading > 1.0 {
            // `grading` is the top/bottom element height ratio over ny elements.
            Grading::Geometric {
                ratio: d.grading.powf(1.0 / (ny.max(2) - 1) as f64),
            }
        } else {
            Grading::Uniform
        };
        let patch = if dim == 2 {
            Patch::rectangle(length, g.height, degree, [nx, ny], &grading, true)
        } else {
            let width = g.wavelength * g.width_periods as f64;
            let nz = d
                .elements_width
                .unwrap_or(d.elements_per_wavelength * g.width_periods)
                as usize;
            Patch::cuboid(
                [length, g.height, width],
                degree,
                [nx, ny, nz],
                &grading,
                true,
            )
        }
        .map_err(|e| model_err("discretization")(&e))?;

        let mut builder = Space::builder(&patch, dim).map_err(|e| model_err("space")(&e))?;
        builder
            .fix_side(Side::Top, 0)
            .map_err(|e| model_err("space")(&e))?;
        if dim == 3 {
            builder
                .fix_side(Side::Top, 2)
                .map_err(|e| model_err("space")(&e))?;
        }
        builder
            .tie_side(Side::Top, 1)
            .map_err(|e| model_err("space")(&e))?;
        let space = builder.build().map_err(|e| model_err("space")(&e))?;
        let top_cp = patch
            .side_control_points(Side::Top)
            .map_err(|e| model_err("space")(&e))?[0];
        let plate_dof = space
            .dof(top_cp, 1)
            .free()
            .ok_or_else(|| ModelError("the plate DOF is not free".into()))?;

        let face_control_points = patch
            .side_control_points(Side::Bottom)
            .map_err(|e| model_err("contact face")(&e))?;
        let mut node_of_cp = vec![None; patch.n_control_points()];
        for (node, &cp) in face_control_points.iter().enumerate() {
            node_of_cp[cp] = Some(node);
        }
        let top_area = if dim == 2 {
            length
        } else {
            length * g.wavelength * g.width_periods as f64
        };
        Ok(Rve {
            dim,
            patch,
            space,
            plate_dof,
            top_area,
            face_control_points,
            node_of_cp,
        })
    }

    pub fn n_dofs(&self) -> usize {
        self.space.n_free()
    }

    /// PETSc index of (control point, component): the free DOF, or −1 (ignored) for a fixed one.
    fn petsc_index(&self, cp: usize, comp: usize) -> Int {
        match self.space.dof(cp, comp) {
            Dof::Free(g) => g as Int,
            _ => -1,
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

/// What the contact does at a converged state. The contact fraction reported per step (and as
/// `contact.fraction`) is `fraction_interpolated`: the quadrature-point measure `fraction` counts
/// whole node supports and overestimates the contact length by up to `(p+1)/2` elements per edge.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactSummary {
    /// Total force exerted by the surface on the rubber.
    pub force: [f64; 3],
    /// Contact area fraction: measure of the quadrature points where the interpolated pressure
    /// `p_h = Σ N_A p_A` is positive, over the face measure.
    pub fraction: f64,
    /// 2D: contact length fraction from the zero crossings of the unbracketed pressure
    /// `p̃_h = Σ N_A (λ̄_A − ε g̃_A/m_A)` (which, unlike `p_h ≥ 0`, changes sign at the contact
    /// edge), linearly interpolated between neighbouring quadrature points; equals `fraction` in 3D.
    pub fraction_interpolated: f64,
    /// Largest penetration `max_A |min(g̃_A/m_A, 0)|`.
    pub max_penetration: f64,
    /// Largest change one more Uzawa update would make, `max_A |p_A − λ̄_A|` (0 for penalty).
    pub max_multiplier_change: f64,
    /// Whether the augmented-Lagrangian conditions hold within the gap tolerance
    /// ([`crate::contact::ConstraintCheck::satisfied`]; always true for penalty).
    pub constraint_satisfied: bool,
    /// Number of active slave nodes.
    pub active_nodes: usize,
    /// Smallest and largest nodal contact pressure `p_A` over the active nodes (0 if none).
    pub nodal_pressure_range: [f64; 2],
}

/// The nonlinear RVE problem solved by SNES at each step.
pub struct RveProblem<'a> {
    pub rve: &'a Rve,
    material: MaterialLaw,
    locking: Locking,
    pub contact_params: ContactParams,
    surface: Translated<Box<dyn RigidSurface>>,
    surface_drop: f64,
    pub state: StepState,
    volume: ElementEvaluator<'a>,
    face: ElementEvaluator<'a>,
    elements: Range<usize>,
    owned: Range<usize>,
    history_len: usize,
    points_per_element: usize,
    /// Committed history of this rank's elements.
    history: Vec<f64>,
    /// Trial history written by the last residual/Jacobian evaluation.
    trial_history: Vec<f64>,
    contact: MortarContact,
    /// Per contact-face element: its slave nodes.
    face_slaves: Vec<FaceSlaves>,
    /// Sum of the element internal forces on the fixed (top) DOFs per component, from the last
    /// residual pass on this rank: the reaction that holds the plate.
    fixed_force: [f64; 3],
    /// `(current x, p̃_h)` (unbracketed) at every face point of the last contact pass.
    pressure_profile: Vec<(f64, f64)>,
    /// Reference positions of the slave nodes (face control points) and the RVE length in x.
    face_positions: Vec<[f64; 3]>,
    length: f64,

    ghost_position: Vec<usize>,
    scatter: GhostScatter,
    scratch: Scratch,
}

/// The local basis functions of a face element that live on the contact face, and their slave nodes.
struct FaceSlaves {
    local: Vec<usize>,
    nodes: Vec<usize>,
}

#[derive(Default)]
struct Scratch {
    u_local: Vec<f64>,
    r_local: Vec<f64>,
    k_local: Vec<f64>,
    rows: Vec<Int>,
}

impl<'a> RveProblem<'a> {
    /// Sets up the problem on this rank; `template` is a vector with the RVE's layout.
    pub fn new(
        rve: &'a Rve,
        scene: &Scene,
        template: &Vector,
        rank: usize,
        ranks: usize,
    ) -> Result<Self, ModelError> {
        let material = material_of(scene)?;
        let locking = match scene.discretization.locking {
            scene::Locking::None => Locking::None,
            scene::Locking::Fbar => Locking::FBar,
        };
        let g_inf = scene.material.shear_modulus();
        let lambda = scene.geometry.wavelength;
        let eps = scene.contact.penalty * g_inf / lambda;
        let h_scale = if scene.surface.max_height() > 0.0 {
            scene.surface.max_height()
        } else {
            lambda
        };
        let mut contact_params = match scene.contact.enforcement {
            scene::Enforcement::Penalty => ContactParams::penalty(eps),
            scene::Enforcement::AugmentedLagrangian => {
                ContactParams::augmented_lagrangian(eps, scene.contact.tolerance * h_scale)
            }
        };
        contact_params.max_uzawa_iterations = scene.contact.max_uzawa as usize;
        contact_params
            .validate()
            .map_err(|e| ModelError(format!("contact: {e}")))?;

        let surface_drop = scene.surface.max_height();
        let surface = Translated::new(surface_of(scene)?, [0.0, -surface_drop, 0.0])
            .map_err(|e| ModelError(format!("surface: {e}")))?;

        let volume = ElementEvaluator::new(&rve.patch, Domain::Volume, None)
            .map_err(|e| model_err("quadrature")(&e))?;
        let face = ElementEvaluator::new(&rve.patch, Domain::Face(Side::Bottom), None)
            .map_err(|e| model_err("quadrature")(&e))?;
        let elements = volume
            .partition(ranks)
            .map_err(|e| model_err("partition")(&e))?[rank]
            .clone();
        let owned = template
            .ownership_range()
            .map_err(|e| ModelError(e.to_string()))?;

        let history_len = material.history_len();
        let points_per_element = volume.n_points_per_item();
        let history = vec![0.0; elements.len() * points_per_element * history_len];
        let trial_history = history.clone();

        let contact = MortarContact::new(rve.face_control_points.len(), rve.dim)
            .map_err(|e| ModelError(format!("contact: {e:?}")))?;

        // Ghosts: every DOF of this rank's elements and of the whole contact face.
        let mut needed = vec![false; rve.n_dofs()];
        let mut mark = |cps: &[usize]| {
            for &cp in cps {
                for c in 0..rve.dim {
                    if let Dof::Free(g) = rve.space.dof(cp, c) {
                        needed[g] = true;
                    }
                }
            }
        };
        let mut vol = volume.clone();
        for e in elements.clone() {
            mark(&vol.evaluate(e).control_points);
        }
        let mut fc = face.clone();
        let mut face_slaves = Vec::with_capacity(fc.n_items());
        for f in 0..fc.n_items() {
            let cps = &fc.evaluate(f).control_points;
            mark(cps);
            let local: Vec<usize> = (0..cps.len())
                .filter(|&a| rve.node_of_cp[cps[a]].is_some())
                .collect();
            let nodes = local
                .iter()
                .filter_map(|&a| rve.node_of_cp[cps[a]])
                .collect();
            face_slaves.push(FaceSlaves { local, nodes });
        }
        let ghost_indices: Vec<Int> = (0..rve.n_dofs())
            .filter(|&g| needed[g])
            .map(|g| g as Int)
            .collect();
        let mut ghost_position = vec![usize::MAX; rve.n_dofs()];
        for (k, &g) in ghost_indices.iter().enumerate() {
            ghost_position[g as usize] = k;
        }
        let scatter =
            GhostScatter::new(template, &ghost_indices).map_err(|e| ModelError(e.to_string()))?;

        Ok(RveProblem {
            rve,
            material,
            locking,
            contact_params,
            surface,
            surface_drop,
            state: StepState {
                pressure: 0.0,
                shift: 0.0,
                dt: 0.0,
            },
            volume,
            face,
            elements,
            owned,
            history_len,
            points_per_element,
            history,
            trial_history,
            contact,
            face_slaves,
            pressure_profile: Vec::new(),
            face_positions: rve
                .face_control_points
                .iter()
                .map(|&cp| rve.patch.control_points()[cp])
                .collect(),
            length: scene.geometry.wavelength * scene.geometry.periods as f64,
            fixed_force: [0.0; 3],
            ghost_position,
            scatter,
            scratch: Scratch::default(),
        })
    }

    /// Number of history values stored on this rank (0 for elastic rubber).
    pub fn history_values(&self) -> usize {
        self.history.len()
    }

    /// The Jacobian's exact non-zero pattern of this rank's rows (global column indices).
    pub fn jacobian_pattern(&self) -> Result<Vec<Vec<Int>>, ModelError> {
        let rve = self.rve;
        let pattern = rve.space.row_pattern(self.owned.clone());
        let mut rows: Vec<Vec<usize>> = self
            .owned
            .clone()
            .map(|r| pattern.row(r).to_vec())
            .collect();
        // Contact couples slave nodes sharing a common node's support.
        let elements: Vec<&[usize]> = self
            .face_slaves
            .iter()
            .map(|f| f.nodes.as_slice())
            .collect();
        let coupling = contact_coupling_pattern(rve.face_control_points.len(), &elements)
            .map_err(|e| ModelError(format!("contact pattern: {e:?}")))?;
        for b in 0..rve.face_control_points.len() {
            let cb = rve.face_control_points[b];
            for kb in 0..rve.dim {
                let Dof::Free(row) = rve.space.dof(cb, kb) else {
                    continue;
                };
                if !self.owned.contains(&row) {
                    continue;
                }
                for &c in coupling.neighbours_of(b) {
                    let cc = rve.face_control_points[c];
                    for kc in 0..rve.dim {
                        if let Dof::Free(col) = rve.space.dof(cc, kc) {
                            rows[row - self.owned.start].push(col);
                        }
                    }
                }
            }
        }
        Ok(rows
            .into_iter()
            .map(|mut r| {
                r.sort_unstable();
                r.dedup();
                r.into_iter().map(|c| c as Int).collect()
            })
            .collect())
    }

    /// The smallest normalized weighted gap `min_A g̃_A/m_A` of the RVE translated rigidly down by
    /// `depth` over the surface at rest.
    pub fn translated_min_gap(&mut self, depth: f64) -> Result<f64, CallbackError> {
        self.state.shift = 0.0;
        self.set_surface_shift()?;
        let mut ghosts = vec![
            0.0;
            self.ghost_position
                .iter()
                .filter(|&&p| p != usize::MAX)
                .count()
        ];
        for cp in 0..self.rve.patch.n_control_points() {
            if let Dof::Free(g) = self.rve.space.dof(cp, 1) {
                if self.ghost_position[g] != usize::MAX {
                    ghosts[self.ghost_position[g]] = -depth;
                }
            }
        }
        self.contact_pass(&ghosts, None, None)?;
        Ok((0..self.contact.n_nodes())
            .map(|a| self.contact.normalized_gap(a))
            .fold(f64::INFINITY, f64::min))
    }

    /// The rigid downward translation at which the most penetrated node's normalized weighted gap
    /// is `−margin`: a few secant-free fixed-point updates `δ ← δ + min_gap(δ) + margin` (the gap
    /// of a translated face falls by about `δ·n_y`, so this converges in a few updates).
    pub fn contact_translation(&mut self, margin: f64) -> Result<f64, CallbackError> {
        let mut depth = 0.0;
        for _ in 0..20 {
            let g = self.translated_min_gap(depth)?;
            if g <= -0.5 * margin {
                break;
            }
            depth += g + margin;
        }
        Ok(depth)
    }

    /// The initial guess: a uniform downward translation by `depth`.
    pub fn initial_guess(&self, x: &mut Vector, depth: f64) -> petsc::Result<()> {
        let rve = self.rve;
        let mut values = vec![0.0; self.owned.len()];
        for cp in 0..rve.patch.n_control_points() {
            if let Dof::Free(g) = rve.space.dof(cp, 1) {
                if self.owned.contains(&g) {
                    values[g - self.owned.start] = -depth;
                }
            }
        }
        let mut w = x.write()?;
        w.copy_from_slice(&values);
        Ok(())
    }

    /// Accepts the trial history of the last converged evaluation.
    pub fn commit_history(&mut self) {
        self.history.copy_from_slice(&self.trial_history);
    }

    fn set_surface_shift(&mut self) -> Result<(), CallbackError> {
        self.surface
            .set_shift([self.state.shift, -self.surface_drop, 0.0])
            .map_err(|e| CallbackError::Failure(e.to_string()))
    }

    /// Evaluates the whole contact face at the ghosted displacement: pressures, and optionally the
    /// owned rows of the contact residual and tangent.
    fn contact_pass(
        &mut self,
        ghosts: &[f64],
        mut residual: Option<&mut Vec<(Int, f64)>>,
        mut tangent: Option<&mut Matrix>,
    ) -> Result<ContactResultants, CallbackError> {
        let dim = self.rve.dim;
        let rve = self.rve;
        let nf = self.face.n_items();
        let mut points: Vec<(usize, Vec<f64>, f64, [f64; 3], NormalGap)> = Vec::new();
        let mut u = Vec::new();
        self.contact.begin_gap_pass();
        for f in 0..nf {
            let ev = self.face.evaluate(f);
            gather_local(
                rve,
                &self.ghost_position,
                ghosts,
                &ev.control_points,
                &mut u,
            );
            let slaves = &self.face_slaves[f];
            for qp in ev.points() {
                let mut x = qp.position;
                for (a, &na) in qp.basis.iter().enumerate() {
                    for c in 0..dim {
                        x[c] += na * u[a * dim + c];
                    }
                }
                let shape: Vec<f64> = slaves.local.iter().map(|&a| qp.basis[a]).collect();
                let fp = FacePoint {
                    nodes: &slaves.nodes,
                    shape: &shape,
                    weight: qp.weight,
                    position: x,
                };
                let gap = self
                    .contact_params
                    .point_gap(&self.surface, dim, x)
                    .map_err(|e| CallbackError::Domain(format!("contact gap: {e}")))?;
                self.contact
                    .add_gap_point(&fp, &gap)
                    .map_err(|e| CallbackError::Failure(format!("{e:?}")))?;
                points.push((f, shape, qp.weight, x, gap));
            }
        }
        self.contact
            .update_pressures(&self.contact_params.enforcement)
            .map_err(|e| CallbackError::Failure(format!("{e:?}")))?;

        let mut resultants = ContactResultants::default();
        let owned = self.owned.clone();
        self.pressure_profile.clear();
        // Unbracketed nodal pressures λ̄_A − ε g̃_A/m_A: they change sign at the contact edge.
        let eps = self.contact_params.enforcement.penalty();
        let trial: Vec<f64> = (0..self.contact.n_nodes())
            .map(|a| self.contact.multipliers()[a] - eps * self.contact.normalized_gap(a))
            .collect();
        if tangent.is_some() {
            self.contact.begin_gradient_pass();
        }
        for (f, shape, weight, x, gap) in &points {
            let nodes = &self.face_slaves[*f].nodes;
            let fp = FacePoint {
                nodes,
                shape,
                weight: *weight,
                position: *x,
            };
            self.contact.add_point_resultants(&fp, gap, &mut resultants);
            let trial_h: f64 = nodes
                .iter()
                .zip(shape.iter())
                .map(|(&a, &na)| na * trial[a])
                .sum();
            self.pressure_profile.push((x[0], trial_h));
            if let Some(res) = residual.as_deref_mut() {
                let mut r = vec![nalgebra::Vector3::zeros(); nodes.len()];
                self.contact
                    .add_point_residual(&fp, gap, &mut r)
                    .map_err(|e| CallbackError::Failure(format!("{e:?}")))?;
                for (b, &node) in nodes.iter().enumerate() {
                    let cp = rve.face_control_points[node];
                    for c in 0..dim {
                        let g = rve.petsc_index(cp, c);
                        if g >= 0 && owned.contains(&(g as usize)) && r[b][c] != 0.0 {
                            res.push((g, r[b][c]));
                        }
                    }
                }
            }
            if let Some(jac) = tangent.as_deref_mut() {
                let nen = nodes.len();
                let mut k = vec![nalgebra::Matrix3::zeros(); nen * nen];
                self.contact
                    .add_point_curvature_tangent(&fp, gap, &mut k)
                    .map_err(|e| CallbackError::Failure(format!("{e:?}")))?;
                self.contact
                    .add_gradient_point(&fp, gap)
                    .map_err(|e| CallbackError::Failure(format!("{e:?}")))?;
                for b in 0..nen {
                    for c in 0..nen {
                        insert_block(jac, rve, &owned, nodes[b], nodes[c], &k[b * nen + c])?;
                    }
                }
            }
        }
        if let Some(jac) = tangent {
            let mut failure = None;
            self.contact.for_each_outer_tangent(
                |_| true,
                |b, c, block| {
                    if failure.is_none() {
                        if let Err(e) = insert_block(jac, rve, &owned, b, c, block) {
                            failure = Some(e);
                        }
                    }
                },
            );
            if let Some(e) = failure {
                return Err(e);
            }
        }
        Ok(resultants)
    }

    /// Contact forces and measures at the state `x` (after a converged solve).
    pub fn contact_summary(&mut self, x: &Vector) -> Result<ContactSummary, CallbackError> {
        self.set_surface_shift()?;
        let ghosts = self
            .scatter
            .gather(x)
            .map_err(|e| CallbackError::Failure(e.to_string()))?
            .to_vec();
        let r = self.contact_pass(&ghosts, None, None)?;
        let check = self.contact.constraint_check();
        let al = self.is_augmented_lagrangian();
        Ok(ContactSummary {
            force: [r.force[0], r.force[1], r.force[2]],
            fraction: r.area_fraction(),
            fraction_interpolated: if self.rve.dim == 2 {
                interpolated_contact_fraction(&mut self.pressure_profile, self.rve.top_area)
            } else {
                r.area_fraction()
            },
            max_penetration: check.max_penetration,
            max_multiplier_change: if al { check.max_multiplier_change } else { 0.0 },
            constraint_satisfied: !al
                || check.satisfied(
                    self.contact_params.gap_tolerance,
                    self.contact_params.enforcement.penalty(),
                ),
            active_nodes: check.active_nodes,
            nodal_pressure_range: {
                let active: Vec<f64> = self
                    .contact
                    .pressures()
                    .iter()
                    .copied()
                    .filter(|&p| p > 0.0)
                    .collect();
                if active.is_empty() {
                    [0.0, 0.0]
                } else {
                    [
                        active.iter().copied().fold(f64::INFINITY, f64::min),
                        active.iter().copied().fold(0.0, f64::max),
                    ]
                }
            },
        })
    }

    /// Reaction force of the plate on the rubber's fixed top DOFs (summed over ranks) at the state
    /// of the last residual evaluation — after a converged solve, the converged state with the
    /// history update of that step. Equilibrium demands `−reaction = contact force` (the element
    /// internal forces sum to zero by partition of unity).
    pub fn top_reaction(&self) -> [f64; 3] {
        use mpi::collective::SystemOperation;
        use mpi::traits::CommunicatorCollectives;
        let local = self.fixed_force.map(|f| -f);
        let mut total = [0.0; 3];
        mpi::topology::SimpleCommunicator::world().all_reduce_into(
            &local[..],
            &mut total[..],
            SystemOperation::sum(),
        );
        total
    }

    /// Augmented Lagrangian: one Uzawa update of the multipliers at the converged state; returns
    /// whether the constraint conditions already held before the update.
    pub fn uzawa_step(&mut self, x: &Vector) -> Result<bool, CallbackError> {
        if self.constraint_satisfied(x)? {
            return Ok(true);
        }
        self.contact.uzawa_update();
        Ok(false)
    }

    /// Whether the augmented-Lagrangian conditions hold at `x` within the gap tolerance.
    pub fn constraint_satisfied(&mut self, x: &Vector) -> Result<bool, CallbackError> {
        Ok(self.contact_summary(x)?.constraint_satisfied)
    }

    /// Augmented Lagrangian: carries the multipliers with the surface, which moved by `shift`
    /// along x since the last converged state ([`MortarContact::convect_multipliers`]).
    pub fn convect_multipliers(&mut self, shift: f64) -> Result<(), ModelError> {
        if !self.is_augmented_lagrangian() || shift == 0.0 {
            return Ok(());
        }
        self.contact
            .convect_multipliers(&self.face_positions, shift, self.length)
            .map_err(|e| ModelError(format!("{e:?}")))
    }

    pub fn multipliers(&self) -> Vec<f64> {
        self.contact.multipliers().to_vec()
    }

    pub fn restore_multipliers(&mut self, values: &[f64]) -> Result<(), ModelError> {
        self.contact
            .set_multipliers(values)
            .map_err(|e| ModelError(format!("{e:?}")))
    }

    pub fn is_augmented_lagrangian(&self) -> bool {
        matches!(
            self.contact_params.enforcement,
            Enforcement::AugmentedLagrangian { .. }
        )
    }

    fn volume_pass(
        &mut self,
        ghosts: &[f64],
        mut vec_out: Option<&mut Vec<(Int, f64)>>,
        mut jac: Option<&mut Matrix>,
    ) -> Result<(), CallbackError> {
        let dim = self.rve.dim;
        let kernel = SolidKernel::new(&self.material, dim, self.locking);
        let hl = self.history_len * self.points_per_element;
        let mut s = std::mem::take(&mut self.scratch);
        if vec_out.is_some() {
            self.fixed_force = [0.0; 3];
        }
        let result = (|| {
            for (k, e) in self.elements.clone().enumerate() {
                let ev = self.volume.evaluate(e);
                let n = ev.n_basis() * dim;
                gather_local(
                    self.rve,
                    &self.ghost_position,
                    ghosts,
                    &ev.control_points,
                    &mut s.u_local,
                );
                s.r_local.resize(n, 0.0);
                let old = &self.history[k * hl..(k + 1) * hl];
                let new = &mut self.trial_history[k * hl..(k + 1) * hl];
                if jac.is_some() {
                    s.k_local.resize(n * n, 0.0);
                    kernel
                        .residual_and_tangent(
                            ev,
                            &s.u_local,
                            self.state.dt,
                            old,
                            new,
                            &mut s.r_local,
                            &mut s.k_local,
                        )
                        .map_err(|e| CallbackError::Domain(e.to_string()))?;
                } else {
                    kernel
                        .residual(ev, &s.u_local, self.state.dt, old, new, &mut s.r_local)
                        .map_err(|e| CallbackError::Domain(e.to_string()))?;
                }
                s.rows.clear();
                for &cp in &ev.control_points {
                    for c in 0..dim {
                        s.rows.push(self.rve.petsc_index(cp, c));
                    }
                }
                if let Some(out) = vec_out.as_deref_mut() {
                    for (i, &g) in s.rows.iter().enumerate() {
                        if g >= 0 {
                            out.push((g, s.r_local[i]));
                        } else {
                            self.fixed_force[i % dim] += s.r_local[i];
                        }
                    }
                }
                if let Some(j) = jac.as_deref_mut() {
                    j.add_values(&s.rows, &s.rows, &s.k_local)
                        .map_err(|e| CallbackError::Failure(e.to_string()))?;
                }
            }
            Ok(())
        })();
        self.scratch = s;
        result
    }
}

/// Length fraction of a periodic 1D profile `(x, p)` (period `length`) where `p > 0`, with the
/// zero crossings interpolated linearly between neighbouring points.
pub fn interpolated_contact_fraction(profile: &mut [(f64, f64)], length: f64) -> f64 {
    if profile.is_empty() {
        return 0.0;
    }
    profile.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = profile.len();
    let mut active = 0.0;
    for i in 0..n {
        let (x0, p0) = profile[i];
        let (mut x1, p1) = profile[(i + 1) % n];
        if i + 1 == n {
            x1 += length;
        }
        let dx = x1 - x0;
        active += match (p0 > 0.0, p1 > 0.0) {
            (true, true) => dx,
            (false, false) => 0.0,
            (true, false) => dx * p0 / (p0 - p1),
            (false, true) => dx * p1 / (p1 - p0),
        };
    }
    active / length
}

/// Displacement coefficients of the control points `cps` (`out[a·dim + c]`) from the ghosted free
/// values; fixed components are zero.
fn gather_local(
    rve: &Rve,
    ghost_position: &[usize],
    ghosts: &[f64],
    cps: &[usize],
    out: &mut Vec<f64>,
) {
    out.clear();
    for &cp in cps {
        for c in 0..rve.dim {
            out.push(match rve.space.dof(cp, c) {
                Dof::Free(g) => ghosts[ghost_position[g]],
                _ => 0.0,
            });
        }
    }
}

fn insert_block(
    jac: &mut Matrix,
    rve: &Rve,
    owned: &Range<usize>,
    b: usize,
    c: usize,
    block: &nalgebra::Matrix3<f64>,
) -> Result<(), CallbackError> {
    let dim = rve.dim;
    let (cb, cc) = (rve.face_control_points[b], rve.face_control_points[c]);
    let rows: Vec<Int> = (0..dim)
        .map(|k| rve.petsc_index(cb, k))
        .map(|g| {
            if g >= 0 && owned.contains(&(g as usize)) {
                g
            } else {
                -1
            }
        })
        .collect();
    if rows.iter().all(|&g| g < 0) {
        return Ok(());
    }
    let cols: Vec<Int> = (0..dim).map(|k| rve.petsc_index(cc, k)).collect();
    let mut vals = Vec::with_capacity(dim * dim);
    for i in 0..dim {
        for j in 0..dim {
            vals.push(block[(i, j)]);
        }
    }
    jac.add_values(&rows, &cols, &vals)
        .map_err(|e| CallbackError::Failure(e.to_string()))
}

fn flush(f: &mut Vector, entries: &[(Int, f64)]) -> Result<(), CallbackError> {
    let (idx, vals): (Vec<Int>, Vec<f64>) = entries.iter().copied().unzip();
    f.set_values(&idx, &vals, true)
        .map_err(|e| CallbackError::Failure(e.to_string()))
}

impl NonlinearProblem for RveProblem<'_> {
    fn residual(&mut self, x: &Vector, f: &mut Vector) -> Result<(), CallbackError> {
        let fail = |e: petsc::PetscError| CallbackError::Failure(e.to_string());
        self.set_surface_shift()?;
        let ghosts = self.scatter.gather(x).map_err(fail)?.to_vec();
        let mut entries = Vec::new();
        // Local work first; the collective assembly below runs on every rank even after an error.
        let local = self
            .volume_pass(&ghosts, Some(&mut entries), None)
            .and_then(|_| {
                self.contact_pass(&ghosts, Some(&mut entries), None)
                    .map(|_| ())
            });
        if self.owned.contains(&self.rve.plate_dof) {
            entries.push((
                self.rve.plate_dof as Int,
                self.state.pressure * self.rve.top_area,
            ));
        }
        f.set_all(0.0).map_err(fail)?;
        if local.is_ok() {
            flush(f, &entries)?;
        }
        f.assemble().map_err(fail)?;
        local
    }

    fn jacobian(&mut self, x: &Vector, jac: &mut Matrix) -> Result<(), CallbackError> {
        let fail = |e: petsc::PetscError| CallbackError::Failure(e.to_string());
        self.set_surface_shift()?;
        let ghosts = self.scatter.gather(x).map_err(fail)?.to_vec();
        jac.zero_entries().map_err(fail)?;
        let local = self
            .volume_pass(&ghosts, None, Some(jac))
            .and_then(|_| self.contact_pass(&ghosts, None, Some(jac)).map(|_| ()));
        if local.is_ok() && self.owned.contains(&self.rve.plate_dof) {
            // The plate's vertical mode is held by contact alone; when a Newton iterate lifts the
            // last nodes off the surface it is singular. A spring of 1e-8 of the full-contact
            // penalty stiffness on the Jacobian only (not the residual) keeps the linear systems
            // regular without changing the converged state.
            let k = 1e-8 * self.contact_params.enforcement.penalty() * self.rve.top_area;
            let g = self.rve.plate_dof as Int;
            jac.add_values(&[g], &[g], &[k]).map_err(fail)?;
        }
        jac.assemble().map_err(fail)?;
        local
    }
}

#[cfg(test)]
mod tests {
    use super::interpolated_contact_fraction;

    #[test]
    fn interpolated_fraction_of_a_cosine_profile() {
        // p = cos(2πx) − cos(2π·0.2) is positive on |x| < 0.2 (mod 1): fraction 0.4.
        let c = (2.0 * std::f64::consts::PI * 0.2).cos();
        let mut profile: Vec<(f64, f64)> = (0..400)
            .map(|i| {
                (
                    i as f64 / 400.0 + 0.001,
                    (2.0 * std::f64::consts::PI * (i as f64 / 400.0 + 0.001)).cos() - c,
                )
            })
            .collect();
        let f = interpolated_contact_fraction(&mut profile, 1.0);
        assert!((f - 0.4).abs() < 1e-4, "{f}");
        let mut none: Vec<(f64, f64)> = (0..10).map(|i| (i as f64 / 10.0, -1.0)).collect();
        assert_eq!(interpolated_contact_fraction(&mut none, 1.0), 0.0);
    }
}
