//! The contact-face integrator: the loop over the rubber's contact-face elements that feeds the
//! mortar kernels of [`super::mortar`] and inserts the contact force and tangent.
//!
//! The slave nodes are the control points of one side of the patch (the bottom face of the RVE).
//! One evaluation has two passes over the face quadrature points `x_qp = X_qp + Σ_B N_B u_B`:
//!
//! 1. **gaps**: the gap `g(x_qp)` against the rigid surface (closest-point projection,
//!    [`ContactParams::point_gap`]), accumulated into the weighted gaps `g̃_A = Σ_qp N_A g w_qp`
//!    and nodal areas `m_A`; then the nodal pressures `p_A` of the enforcement;
//! 2. **forces**: the resultants, and optionally the residual `R_B = −Σ_A p_A ∂g̃_A/∂x_B` and the
//!    tangent (curvature part per point, then the outer products `(ε/m_A) G_A ⊗ G_A` of the
//!    active nodes, summed per coupled node pair and inserted for every pair of the coupling
//!    pattern, so that the insertion sequence does not depend on the active set).
//!
//! With Lagrange multipliers ([`ContactFace::use_multiplier_unknowns`]) the pressures are the
//! multiplier unknowns `λ_A` of the global system, the force pass also fills the complementarity
//! rows `C_A` and the couplings `∂r_B/∂λ_A = −G_AB`, `∂C_A/∂x_B`, `∂C_A/∂λ_A` over every node's
//! whole support (again a fixed insertion sequence), and no outer products are formed.
//!
//! With friction ([`ContactFace::set_friction`], [`super::friction`]) the force pass adds the
//! point-wise tangential traction `−μ p_h ŝ`, its element-local tangent, and the pressure
//! coupling `−k_A T_A ⊗ G_A` (penalty, augmented Lagrangian) or `∂r_B/∂λ_A = T_AB` (Lagrange
//! multipliers) over the same node pairs as the normal part. The transient slip rate needs the
//! face points' positions at the last converged state ([`ContactFace::commit_slip_state`]).
//!
//! The face is one-dimensional (two-dimensional in 3D) and cheap, so a distributed run evaluates
//! all of it on every rank and keeps its own rows ([`crate::assembly::OwnedRows`]): the weighted
//! gaps then need no reduction, and serial and parallel runs sum the same numbers.

use std::ops::Range;

use super::friction::{point_friction, Excursion, Friction, SlipRate};
use super::mortar::{
    contact_coupling_pattern, ContactParams, ContactResultants, FacePoint, MortarContact,
    NodeCoupling,
};
use super::projection::NormalGap;
use super::shape::SurfaceShape;
use super::surface::Translated;
use crate::assembly::{EvalError, MatrixInsert, VectorInsert};
use crate::iga::{Dof, Domain, ElementEvaluator, Patch, Side, Space};

/// The local basis functions of a face element that live on the contact face, and their nodes.
#[derive(Clone, Debug)]
struct FaceSlaves {
    local: Vec<usize>,
    nodes: Vec<usize>,
}

/// One face quadrature point of the last gap pass.
#[derive(Clone, Debug)]
struct PointRecord {
    element: usize,
    shape: Vec<f64>,
    weight: f64,
    position: [f64; 3],
    /// The reference position `X`.
    reference: [f64; 3],
    /// `∂x/∂X₁ = e₁ + Σ_B ∂N_B/∂X₁ u_B` (the steady slip rate is `−v` times it).
    tangent_x: [f64; 3],
    /// `∂N_B/∂X₁` of the slave nodes, in the order of `shape`.
    shape_dx: Vec<f64>,
    gap: NormalGap,
}

/// Friction on the face: the law, how the slip rate is formed, and the state it needs.
struct FaceFriction {
    friction: Friction,
    slip_rate: SlipRate,
    /// Positions of the face points at the last converged state (empty: the reference ones).
    previous: Vec<[f64; 3]>,
    /// The surface's translation at the last converged state.
    previous_shift: [f64; 3],
    /// `T_A = [(B, T_AB)]`, `T_AB = Σ_qp N_A N_B (∂f/∂p_h) w`.
    pressure_gradient: Vec<Vec<(usize, nalgebra::Vector3<f64>)>>,
    /// The points of the last force pass beyond a table's grid.
    excursion: Excursion,
}

/// The contact face of a patch against a translated rigid surface.
pub struct ContactFace<'p> {
    dim: usize,
    face: ElementEvaluator<'p>,
    slaves: Vec<FaceSlaves>,
    /// Slave node → control point.
    control_points: Vec<usize>,
    /// Slave node → its DOFs (`dim` per node).
    node_dofs: Vec<Dof>,
    /// Reference positions of the slave nodes.
    node_positions: Vec<[f64; 3]>,
    mortar: MortarContact,
    params: ContactParams,
    surface: Translated<SurfaceShape>,
    points: Vec<PointRecord>,
    /// `(current x, p̃_h)` (unbracketed pressure) at every face point of the last force pass.
    pressure_profile: Vec<(f64, f64)>,
    /// Slave nodes coupled by the contact tangent (built on the first tangent evaluation).
    coupling: Option<NodeCoupling>,
    /// The outer-product tangent per coupled pair of the last tangent evaluation.
    pair_blocks: Vec<nalgebra::Matrix3<f64>>,
    /// `S(A)`: the slave nodes sharing a face element with node `A` (sorted).
    supports: Vec<Vec<usize>>,
    /// Lagrange multipliers: the global unknown of each node's multiplier `λ_A`.
    multiplier_dofs: Option<Vec<Dof>>,
    /// Lagrange multipliers: the pressure scale `p_s` of the unknowns, `λ_A = p_s·λ̂_A`.
    multiplier_scale: f64,
    /// Friction (none: frictionless).
    friction: Option<FaceFriction>,
}

impl FaceFriction {
    /// The friction of face point `i` (record `p`) at pressure `p_h` with the surface at `shift`,
    /// and `∂w/∂x_c` (a multiple of I) per slave node of the point; `None` in a transient step
    /// of zero duration (no slip rate). A point with `p_h = 0` carries no traction but its
    /// `∂f/∂p_h` (the multiplier columns of an iterate at `λ = 0`).
    fn point(
        &mut self,
        i: usize,
        p: &PointRecord,
        p_h: f64,
        shift: [f64; 3],
    ) -> Option<(super::friction::PointFriction, Vec<f64>)> {
        let (w, dw) = match self.slip_rate {
            SlipRate::Transient { dt } => {
                if dt.is_nan() || dt <= 0.0 {
                    return None;
                }
                let prev = self.previous.get(i).unwrap_or(&p.reference);
                let w = nalgebra::Vector3::from_fn(|c, _| {
                    ((p.position[c] - prev[c]) - (shift[c] - self.previous_shift[c])) / dt
                });
                (w, p.shape.iter().map(|n| n / dt).collect())
            }
            SlipRate::Steady { velocity } => (
                -velocity * nalgebra::Vector3::from(p.tangent_x),
                p.shape_dx.iter().map(|d| -velocity * d).collect(),
            ),
        };
        let pf = point_friction(
            &self.friction,
            p_h,
            &w,
            &p.gap.gap_gradient,
            &p.gap.gap_hessian,
        );
        if pf.law.outside && p_h > 0.0 {
            self.excursion.add(p_h, pf.slip_speed);
        }
        Some((pf, dw))
    }

    /// `T_AB += N_A N_B (∂f/∂p_h) w` for the nodes of one point.
    fn add_pressure_gradient(
        &mut self,
        nodes: &[usize],
        p: &PointRecord,
        d_pressure: &nalgebra::Vector3<f64>,
    ) {
        for (&a, &na) in nodes.iter().zip(&p.shape) {
            if na == 0.0 {
                continue;
            }
            let ta = (na * p.weight) * d_pressure;
            let list = &mut self.pressure_gradient[a];
            for (&b, &nb) in nodes.iter().zip(&p.shape) {
                match list.iter_mut().find(|(node, _)| *node == b) {
                    Some((_, v)) => *v += nb * ta,
                    None => list.push((b, nb * ta)),
                }
            }
        }
    }
}

fn mortar_failure(e: impl std::fmt::Debug) -> EvalError {
    EvalError::Failure(format!("{e:?}"))
}

impl<'p> ContactFace<'p> {
    /// The face `side` of `patch` with the DOFs of `space` (`dim` components).
    pub fn new(
        patch: &'p Patch,
        space: &Space,
        side: Side,
        params: ContactParams,
        surface: Translated<SurfaceShape>,
    ) -> Result<Self, String> {
        let dim = space.components();
        let face = ElementEvaluator::new(patch, Domain::Face(side), None)
            .map_err(|e| format!("quadrature: {e}"))?;
        let control_points = patch
            .side_control_points(side)
            .map_err(|e| format!("contact face: {e}"))?;
        let mut node_of_cp = vec![None; patch.n_control_points()];
        for (node, &cp) in control_points.iter().enumerate() {
            node_of_cp[cp] = Some(node);
        }
        let mut fc = face.clone();
        let slaves: Vec<FaceSlaves> = (0..fc.n_items())
            .map(|f| {
                let cps = &fc.evaluate(f).control_points;
                let local: Vec<usize> = (0..cps.len())
                    .filter(|&a| node_of_cp[cps[a]].is_some())
                    .collect();
                let nodes = local.iter().filter_map(|&a| node_of_cp[cps[a]]).collect();
                FaceSlaves { local, nodes }
            })
            .collect();
        let node_dofs = control_points
            .iter()
            .flat_map(|&cp| (0..dim).map(move |c| (cp, c)))
            .map(|(cp, c)| space.dof(cp, c))
            .collect();
        let node_positions = control_points
            .iter()
            .map(|&cp| patch.control_points()[cp])
            .collect();
        let mortar =
            MortarContact::new(control_points.len(), dim).map_err(|e| format!("contact: {e:?}"))?;
        let mut supports: Vec<Vec<usize>> = vec![Vec::new(); control_points.len()];
        for f in &slaves {
            for &a in &f.nodes {
                supports[a].extend_from_slice(&f.nodes);
            }
        }
        for s in &mut supports {
            s.sort_unstable();
            s.dedup();
        }
        Ok(ContactFace {
            dim,
            face,
            slaves,
            control_points,
            node_dofs,
            node_positions,
            mortar,
            params,
            surface,
            points: Vec::new(),
            pressure_profile: Vec::new(),
            coupling: None,
            pair_blocks: Vec::new(),
            supports,
            multiplier_dofs: None,
            multiplier_scale: 1.0,
            friction: None,
        })
    }

    /// Switches friction on (`Some`) or off, with the slip rate of `slip_rate`; the transient
    /// slip rate starts from the reference positions and the current surface position.
    pub fn set_friction(&mut self, friction: Option<Friction>, slip_rate: SlipRate) {
        let n = self.n_nodes();
        let previous_shift = self.surface.shift();
        self.friction = friction.map(|friction| FaceFriction {
            friction,
            slip_rate,
            previous: Vec::new(),
            previous_shift,
            pressure_gradient: vec![Vec::new(); n],
            excursion: Excursion::default(),
        });
    }

    /// The friction law and regularization, if friction is on.
    pub fn friction(&self) -> Option<&Friction> {
        self.friction.as_ref().map(|f| &f.friction)
    }

    /// Sets how the slip rate is formed (the time step, or the steady velocity).
    pub fn set_slip_rate(&mut self, slip_rate: SlipRate) {
        if let Some(f) = &mut self.friction {
            f.slip_rate = slip_rate;
        }
    }

    /// Transient friction: the face-point positions of the last gap pass and the current surface
    /// position become the previous state of the slip rate (call at a converged state).
    pub fn commit_slip_state(&mut self) {
        let shift = self.surface.shift();
        if let Some(f) = &mut self.friction {
            f.previous.clear();
            f.previous.extend(self.points.iter().map(|p| p.position));
            f.previous_shift = shift;
        }
    }

    /// The points of the last force pass that lay beyond the friction table's grid.
    pub fn friction_excursion(&self) -> Excursion {
        self.friction
            .as_ref()
            .map_or_else(Excursion::default, |f| f.excursion)
    }

    /// Number of slave nodes (one multiplier each with Lagrange multipliers).
    pub fn n_nodes(&self) -> usize {
        self.control_points.len()
    }

    /// Lagrange multipliers: the multiplier of node `A` is the global unknown `first + A`, in units
    /// of the pressure `scale` (`λ_A = scale·λ̂_A`), so that the unknowns of a scene and of its
    /// unit-rescaled twin are the same numbers.
    pub fn use_multiplier_unknowns(&mut self, first: usize, scale: f64) {
        self.multiplier_dofs = Some((0..self.n_nodes()).map(|a| Dof::Free(first + a)).collect());
        self.multiplier_scale = scale;
    }

    /// Lagrange multipliers: the pressure scale of the unknowns.
    pub fn multiplier_scale(&self) -> f64 {
        self.multiplier_scale
    }

    /// Lagrange multipliers: the complementarity function of the multiplier rows.
    pub fn set_ncp(&mut self, ncp: super::mortar::Ncp) {
        self.mortar.set_ncp(ncp);
    }

    /// Lagrange multipliers: the unknowns `λ̂_A` of the iterate to evaluate next.
    pub fn set_multiplier_values(&mut self, values: &[f64]) -> Result<(), EvalError> {
        let scale = self.multiplier_scale;
        let lambda: Vec<f64> = values.iter().map(|v| scale * v).collect();
        self.mortar
            .set_multiplier_unknowns(&lambda)
            .map_err(mortar_failure)
    }

    /// Reference positions of the slave nodes.
    pub fn node_positions(&self) -> &[[f64; 3]] {
        &self.node_positions
    }

    /// The control points of the face elements, one list per element (for ghost sets).
    pub fn element_control_points(&self) -> Vec<Vec<usize>> {
        let mut fc = self.face.clone();
        (0..fc.n_items())
            .map(|f| fc.evaluate(f).control_points.clone())
            .collect()
    }

    /// Slave node → control point.
    pub fn control_points(&self) -> &[usize] {
        &self.control_points
    }

    pub fn params(&self) -> &ContactParams {
        &self.params
    }

    pub fn mortar(&self) -> &MortarContact {
        &self.mortar
    }

    pub fn mortar_mut(&mut self) -> &mut MortarContact {
        &mut self.mortar
    }

    /// Moves the rigid surface to `shift` (its translation `(c_x, c_y, c_z)`).
    pub fn set_surface_shift(&mut self, shift: [f64; 3]) -> Result<(), EvalError> {
        self.surface
            .set_shift(shift)
            .map_err(|e| EvalError::Failure(e.to_string()))
    }

    /// `(current x, p̃_h)` at every face point of the last force pass, `p̃_h = Σ N_A (λ̄_A − ε g̃_A/m_A)`
    /// the unbracketed pressure, which changes sign at the contact edge.
    pub fn pressure_profile_mut(&mut self) -> &mut Vec<(f64, f64)> {
        &mut self.pressure_profile
    }

    /// Augmented Lagrangian: carries the multipliers with the surface by `shift` along x
    /// ([`MortarContact::convect_multipliers`]) on a face of length `period`.
    pub fn convect_multipliers(&mut self, shift: f64, period: f64) -> Result<(), EvalError> {
        self.mortar
            .convect_multipliers(&self.node_positions, shift, period)
            .map_err(mortar_failure)
    }

    /// Pass 1: gaps, weighted gaps and nodal pressures at the displacement given by `gather`, which
    /// writes the displacement coefficients of a list of control points (`out[a·dim + c]`).
    pub fn gap_pass(
        &mut self,
        gather: &mut dyn FnMut(&[usize], &mut Vec<f64>),
    ) -> Result<(), EvalError> {
        let dim = self.dim;
        let mut u = Vec::new();
        self.points.clear();
        self.mortar.begin_gap_pass();
        for f in 0..self.face.n_items() {
            let ev = self.face.evaluate(f);
            gather(&ev.control_points, &mut u);
            let slaves = &self.slaves[f];
            for qp in ev.points() {
                let mut x = qp.position;
                for (a, &na) in qp.basis.iter().enumerate() {
                    for c in 0..dim {
                        x[c] += na * u[a * dim + c];
                    }
                }
                let shape: Vec<f64> = slaves.local.iter().map(|&a| qp.basis[a]).collect();
                let shape_dx: Vec<f64> = slaves.local.iter().map(|&a| qp.gradients[a][0]).collect();
                let mut tangent_x = [1.0, 0.0, 0.0];
                for (&a, &da) in slaves.local.iter().zip(&shape_dx) {
                    for c in 0..dim {
                        tangent_x[c] += da * u[a * dim + c];
                    }
                }
                let fp = FacePoint {
                    nodes: &slaves.nodes,
                    shape: &shape,
                    weight: qp.weight,
                    position: x,
                };
                let gap = self
                    .params
                    .point_gap(&self.surface, dim, x)
                    .map_err(|e| EvalError::Domain(format!("contact gap: {e}")))?;
                self.mortar
                    .add_gap_point(&fp, &gap)
                    .map_err(mortar_failure)?;
                self.points.push(PointRecord {
                    element: f,
                    shape,
                    weight: qp.weight,
                    position: x,
                    reference: qp.position,
                    tangent_x,
                    shape_dx,
                    gap,
                });
            }
        }
        self.mortar
            .update_pressures(&self.params.enforcement)
            .map_err(mortar_failure)
    }

    /// The gap `g` and the interpolated pressure `p_h = Σ_A N_A p_A` (the nodal pressures of the
    /// last gap pass) on the deformed face at `n` Gauss points per element and face direction,
    /// as a periodic grid over the face (`period`: the face's period along x and z) for
    /// [`super::area`], with the reference weight of each sample and `∂g/∂x` there (so that the
    /// samples integrate the contact force of `p_h`). `gather` writes displacement coefficients
    /// as for [`Self::gap_pass`].
    pub fn sample_face(
        &self,
        n: usize,
        period: [f64; 2],
        gather: &mut dyn FnMut(&[usize], &mut Vec<f64>),
    ) -> Result<super::area::FaceSamples, EvalError> {
        let dim = self.dim;
        let patch = self.face.patch();
        let side = match self.face.domain() {
            crate::iga::Domain::Face(side) => side,
            crate::iga::Domain::Volume => {
                return Err(EvalError::Failure("contact face over a volume".into()))
            }
        };
        let mut fine = ElementEvaluator::new(patch, crate::iga::Domain::Face(side), Some(n))
            .map_err(|e| EvalError::Failure(format!("contact-area sampling: {e}")))?;
        let ne = patch.n_elements_per_direction();
        let nz_el = if dim == 3 { ne[2] } else { 1 };
        let nq_z = if dim == 3 { n } else { 1 };
        let shape = [ne[0] * n, nz_el * nq_z];
        let total = shape[0] * shape[1];
        if fine.n_items() * fine.n_points_per_item() != total {
            return Err(EvalError::Failure(format!(
                "contact-area sampling: {} face elements of {} points for a {}×{} grid",
                fine.n_items(),
                fine.n_points_per_item(),
                shape[0],
                shape[1]
            )));
        }
        let mut samples = super::area::FaceSamples {
            shape,
            samples_per_element: n,
            period,
            position: vec![[0.0; 3]; total],
            gap: vec![0.0; total],
            pressure: vec![0.0; total],
            weight: vec![0.0; total],
            gap_gradient: vec![[0.0; 3]; total],
            reference: vec![[0.0; 3]; total],
            element_width: Vec::new(),
        };
        // The reference widths of the face elements along x and z (the patch maps the knots
        // linearly onto the periods), given where they differ.
        let widths = |d: usize| -> Vec<f64> {
            let kv = patch.knot_vector(d);
            kv.elements()
                .iter()
                .map(|e| (e.upper - e.lower) * period[if d == 0 { 0 } else { 1 }])
                .collect()
        };
        let wx = widths(0);
        let wz = if dim == 3 { widths(2) } else { vec![0.0] };
        let graded = wx.windows(2).any(|w| w[0] != w[1]) || wz.windows(2).any(|w| w[0] != w[1]);
        if graded {
            samples.element_width = vec![[0.0; 2]; total];
        }
        let pressures = self.mortar.pressures();
        let mut u = Vec::new();
        for f in 0..fine.n_items() {
            let ev = fine.evaluate(f);
            gather(&ev.control_points, &mut u);
            let slaves = &self.slaves[f];
            let [ix, _, iz] = ev.element_multi_index;
            for (q, qp) in ev.points().enumerate() {
                let (q0, q2) = (q / nq_z, q % nq_z);
                let k = (iz * nq_z + q2) * shape[0] + ix * n + q0;
                let mut x = qp.position;
                for (a, &na) in qp.basis.iter().enumerate() {
                    for c in 0..dim {
                        x[c] += na * u[a * dim + c];
                    }
                }
                let gap = self
                    .params
                    .point_gap(&self.surface, dim, x)
                    .map_err(|e| EvalError::Domain(format!("contact gap: {e}")))?;
                samples.position[k] = x;
                samples.reference[k] = qp.position;
                if graded {
                    samples.element_width[k] = [wx[ix], wz[iz.min(wz.len() - 1)]];
                }
                samples.gap[k] = gap.gap;
                samples.weight[k] = qp.weight;
                samples.gap_gradient[k] = [
                    gap.gap_gradient[0],
                    gap.gap_gradient[1],
                    gap.gap_gradient[2],
                ];
                samples.pressure[k] = slaves
                    .local
                    .iter()
                    .zip(&slaves.nodes)
                    .map(|(&a, &node)| qp.basis[a] * pressures[node])
                    .sum();
            }
        }
        Ok(samples)
    }

    /// Pass 2 at the state of the last gap pass: the resultants, and the contact residual and
    /// tangent into the given targets.
    pub fn force_pass(
        &mut self,
        mut residual: Option<&mut dyn VectorInsert>,
        mut tangent: Option<&mut dyn MatrixInsert>,
    ) -> Result<ContactResultants, EvalError> {
        let dim = self.dim;
        let mut resultants = ContactResultants::default();
        self.pressure_profile.clear();
        let eps = self.params.enforcement.penalty();
        let trial: Vec<f64> = (0..self.mortar.n_nodes())
            .map(|a| self.mortar.multipliers()[a] - eps * self.mortar.normalized_gap(a))
            .collect();
        if tangent.is_some() {
            self.mortar.begin_gradient_pass();
        }
        let mut friction = self.friction.take();
        if let Some(fr) = friction.as_mut() {
            fr.excursion = Excursion::default();
            fr.pressure_gradient.iter_mut().for_each(|t| t.clear());
        }
        let shift = self.surface.shift();
        let mut rows = Vec::new();
        for (i, p) in self.points.iter().enumerate() {
            let nodes = &self.slaves[p.element].nodes;
            let fp = FacePoint {
                nodes,
                shape: &p.shape,
                weight: p.weight,
                position: p.position,
            };
            self.mortar
                .add_point_resultants(&fp, &p.gap, &mut resultants);
            let point_friction = match friction.as_mut() {
                Some(fr) => {
                    let pf = fr.point(i, p, self.mortar.point_pressure(&fp), shift);
                    if let Some((pf, _)) = &pf {
                        let force = -p.weight * pf.force;
                        resultants.force += force;
                        resultants.friction_force += force;
                        if tangent.is_some() {
                            fr.add_pressure_gradient(nodes, p, &pf.d_pressure);
                        }
                    }
                    pf
                }
                None => None,
            };
            let trial_h: f64 = nodes
                .iter()
                .zip(p.shape.iter())
                .map(|(&a, &na)| na * trial[a])
                .sum();
            self.pressure_profile.push((p.position[0], trial_h));
            if let Some(res) = residual.as_deref_mut() {
                let mut r = vec![nalgebra::Vector3::zeros(); nodes.len()];
                self.mortar
                    .add_point_residual(&fp, &p.gap, &mut r)
                    .map_err(mortar_failure)?;
                if let Some((pf, _)) = &point_friction {
                    for (r, &nb) in r.iter_mut().zip(&p.shape) {
                        *r += (nb * p.weight) * pf.force;
                    }
                }
                for (b, &node) in nodes.iter().enumerate() {
                    rows.clear();
                    rows.extend_from_slice(&self.node_dofs[node * dim..(node + 1) * dim]);
                    res.add_vector(&rows, &r[b].as_slice()[..dim])?;
                }
            }
            if let Some(jac) = tangent.as_deref_mut() {
                let nen = nodes.len();
                let mut k = vec![nalgebra::Matrix3::zeros(); nen * nen];
                self.mortar
                    .add_point_curvature_tangent(&fp, &p.gap, &mut k)
                    .map_err(mortar_failure)?;
                self.mortar
                    .add_gradient_point(&fp, &p.gap)
                    .map_err(mortar_failure)?;
                if let Some((pf, dw)) = &point_friction {
                    // N_b w [(∂f/∂x) N_c + (∂f/∂w) ∂w/∂x_c], ∂w/∂x_c = dw_c I.
                    for (b, &nb) in p.shape.iter().enumerate() {
                        for (c, &nc) in p.shape.iter().enumerate() {
                            k[b * nen + c] +=
                                (nb * p.weight) * (nc * pf.d_position + dw[c] * pf.d_velocity);
                        }
                    }
                }
                for b in 0..nen {
                    for c in 0..nen {
                        insert_block(
                            jac,
                            &self.node_dofs,
                            dim,
                            nodes[b],
                            nodes[c],
                            &k[b * nen + c],
                        )?;
                    }
                }
            }
        }
        self.friction = friction;
        if let Some(lm) = self.multiplier_dofs.as_deref() {
            return self
                .multiplier_rows(lm, residual, tangent)
                .map(|()| resultants);
        }
        if let Some(jac) = tangent {
            // The outer products (ε/m_A) G_A ⊗ G_A of the active nodes, summed per coupled node
            // pair and inserted for every pair of the coupling pattern (zero blocks where no node
            // is active): the insertion sequence is then the same at every evaluation.
            if self.coupling.is_none() {
                let elements: Vec<&[usize]> =
                    self.slaves.iter().map(|f| f.nodes.as_slice()).collect();
                self.coupling = Some(
                    contact_coupling_pattern(self.control_points.len(), &elements)
                        .map_err(mortar_failure)?,
                );
            }
            let coupling = self.coupling.as_ref().expect("built above");
            let blocks = &mut self.pair_blocks;
            blocks.clear();
            blocks.resize(coupling.neighbours.len(), nalgebra::Matrix3::zeros());
            let mut outside = None;
            self.mortar.for_each_outer_tangent(
                |_| true,
                |b, c, block| match coupling.neighbours_of(b).binary_search(&c) {
                    Ok(k) => blocks[coupling.offsets[b] + k] += block,
                    Err(_) => outside = Some((b, c)),
                },
            );
            if let Some(fr) = &self.friction {
                // The friction's pressure coupling −k_A T_AB ⊗ G_AC.
                for (a, t) in fr.pressure_gradient.iter().enumerate() {
                    let k = self.mortar.stiffness(a);
                    if k == 0.0 {
                        continue;
                    }
                    for &(b, tb) in t {
                        let kb = -k * tb;
                        for &(c, gc) in self.mortar.gap_gradient(a) {
                            match coupling.neighbours_of(b).binary_search(&c) {
                                Ok(j) => blocks[coupling.offsets[b] + j] += kb * gc.transpose(),
                                Err(_) => outside = Some((b, c)),
                            }
                        }
                    }
                }
            }
            if let Some((b, c)) = outside {
                return Err(EvalError::Failure(format!(
                    "contact tangent couples slave nodes {b} and {c} outside the coupling pattern"
                )));
            }
            for b in 0..self.control_points.len() {
                for (k, &c) in coupling.neighbours_of(b).iter().enumerate() {
                    let block = &blocks[coupling.offsets[b] + k];
                    insert_block(jac, &self.node_dofs, dim, b, c, block)?;
                }
            }
        }
        Ok(resultants)
    }

    /// Lagrange multipliers: the complementarity rows `C_A` into `residual`, and into `tangent` the
    /// blocks `∂r_B/∂λ_A = −G_AB`, `∂C_A/∂x_B` and `∂C_A/∂λ_A` for every node `A` and every `B` of
    /// its support (zeros where the derivative vanishes, so the sequence is fixed).
    fn multiplier_rows(
        &self,
        lm: &[Dof],
        residual: Option<&mut dyn VectorInsert>,
        tangent: Option<&mut dyn MatrixInsert>,
    ) -> Result<(), EvalError> {
        let dim = self.dim;
        let c = self.params.enforcement.penalty();
        if let Some(res) = residual {
            for (a, dof) in lm.iter().enumerate() {
                let (value, _, _) = self.mortar.complementarity(a, c);
                res.add_vector(std::slice::from_ref(dof), &[value])?;
            }
        }
        if let Some(jac) = tangent {
            let scale = self.multiplier_scale;
            let mut column = [0.0; 3];
            let mut row = [0.0; 3];
            for (a, dof) in lm.iter().enumerate() {
                let (_, dc_dg, dc_dlambda) = self.mortar.complementarity(a, c);
                let gradient = self.mortar.gap_gradient(a);
                let find = |list: &[(usize, nalgebra::Vector3<f64>)], b: usize| {
                    list.iter()
                        .find(|(node, _)| *node == b)
                        .map_or(nalgebra::Vector3::zeros(), |(_, g)| *g)
                };
                for &b in &self.supports[a] {
                    let g = find(gradient, b);
                    // ∂r_B/∂λ_A = −G_AB (+ T_AB with friction).
                    let t = self
                        .friction
                        .as_ref()
                        .map_or(nalgebra::Vector3::zeros(), |fr| {
                            find(&fr.pressure_gradient[a], b)
                        });
                    for k in 0..dim {
                        column[k] = (t[k] - g[k]) * scale;
                        row[k] = dc_dg * g[k];
                    }
                    let node = &self.node_dofs[b * dim..(b + 1) * dim];
                    jac.add_matrix_block(node, std::slice::from_ref(dof), &column[..dim])?;
                    jac.add_matrix_block(std::slice::from_ref(dof), node, &row[..dim])?;
                }
                jac.add_matrix_block(
                    std::slice::from_ref(dof),
                    std::slice::from_ref(dof),
                    &[dc_dlambda * scale],
                )?;
            }
        }
        Ok(())
    }

    /// The contact couplings of the rows in `owned`: pushes onto `rows[g − owned.start]` the
    /// columns that the contact tangent can fill (slave nodes sharing a common node's support;
    /// with Lagrange multipliers, also each node's multiplier and the multipliers' rows).
    pub fn add_pattern(&self, owned: &Range<usize>, rows: &mut [Vec<usize>]) -> Result<(), String> {
        if let Some(lm) = self.multiplier_dofs.as_deref() {
            let dim = self.dim;
            for (a, dof) in lm.iter().enumerate() {
                let Dof::Free(la) = *dof else { continue };
                for &b in &self.supports[a] {
                    for k in 0..dim {
                        let Dof::Free(g) = self.node_dofs[b * dim + k] else {
                            continue;
                        };
                        if owned.contains(&g) {
                            rows[g - owned.start].push(la);
                        }
                        if owned.contains(&la) {
                            rows[la - owned.start].push(g);
                        }
                    }
                }
                if owned.contains(&la) {
                    rows[la - owned.start].push(la);
                }
            }
        }
        let elements: Vec<&[usize]> = self.slaves.iter().map(|f| f.nodes.as_slice()).collect();
        let coupling = contact_coupling_pattern(self.control_points.len(), &elements)
            .map_err(|e| format!("contact pattern: {e:?}"))?;
        let dim = self.dim;
        for b in 0..self.control_points.len() {
            for kb in 0..dim {
                let Dof::Free(row) = self.node_dofs[b * dim + kb] else {
                    continue;
                };
                if !owned.contains(&row) {
                    continue;
                }
                for &c in coupling.neighbours_of(b) {
                    for kc in 0..dim {
                        if let Dof::Free(col) = self.node_dofs[c * dim + kc] {
                            rows[row - owned.start].push(col);
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// Inserts the leading `dim × dim` block of `block` at (node `b`, node `c`).
fn insert_block(
    jac: &mut dyn MatrixInsert,
    node_dofs: &[Dof],
    dim: usize,
    b: usize,
    c: usize,
    block: &nalgebra::Matrix3<f64>,
) -> Result<(), EvalError> {
    let mut vals = [0.0; 9];
    for i in 0..dim {
        for j in 0..dim {
            vals[i * dim + j] = block[(i, j)];
        }
    }
    jac.add_matrix_block(
        &node_dofs[b * dim..(b + 1) * dim],
        &node_dofs[c * dim..(c + 1) * dim],
        &vals[..dim * dim],
    )?;
    Ok(())
}
