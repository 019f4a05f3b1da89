//! The volume integrator of the RVE problem: one [`Volume`] over this rank's elements, whose
//! [`Formulation`] is the finite-strain solid (standard or F-bar), the mixed u/p formulation or
//! steady sliding. Every pass runs the element loop [`assemble_with_extra`] with that
//! formulation's element kernel ([`Volume::assemble`]); the element means of a state iterate the
//! same elements through [`for_each_element`] ([`Volume::element_fields`]).

use std::ops::Range;

use crate::assembly::{
    assemble_with, assemble_with_extra, for_each_element, EvalError, MatrixInsert, ReactionSink,
    VectorInsert,
};
use crate::iga::{Dof, ElementEvaluator, ElementValues, PressureSpace};
use crate::material::steady::{SteadyViscoelastic, STEADY_INPUTS};
use crate::material::{Material, MaterialLaw, Viscoelastic};
use crate::mechanics::{Locking, MixedKernel, SolidKernel};

use super::super::discretization::Rve;
use super::super::line_tangent::LineTangent;
use super::super::spec::{LoadMethod, RveSpec, SpecError, SteadyTangent};
use super::super::steady::SteadyLines;
use super::Reader;

/// The pressure unknowns of the mixed formulation: `p̂_m` at global index `first + m`, after the
/// displacements and the multipliers; the pressure is `p = s Σ N_m p̂_m` with `s = G∞/λ`
/// ([`crate::mechanics::mixed`]).
pub(super) struct MixedPressure<'a> {
    /// Global index of the first pressure unknown.
    pub(super) first: usize,
    /// Number of pressure unknowns.
    pub(super) count: usize,
    /// The scale `s`.
    scale: f64,
    /// The pressure space (basis at the volume quadrature points, unknowns per element).
    space: &'a PressureSpace,
}

/// Steady sliding of viscoelastic rubber: the history of every point comes from the isochoric
/// stresses along its material line ([`SteadyLines`]). When every line lies in this rank's
/// elements or in none of them (the z-slabs of [`crate::iga::ProcessGrid::whole_along_x`]),
/// a rank evaluates its own lines only; otherwise (lines across the ranks' parts) every rank
/// evaluates the whole RVE, with the same values on every rank.
pub(super) struct SteadyMode {
    law: Viscoelastic,
    pub(super) velocity: f64,
    /// Scale of the branch stresses: 1 is the steady state, 0 the relaxed elastic response.
    pub(super) coupling: f64,
    lines: SteadyLines,
    /// The lines of this rank's elements, when no line crosses into another rank's elements;
    /// `None`: every line, through every element.
    own_lines: Option<Vec<usize>>,
    /// The Jacobian's coupling along the lines (`solver.steady_tangent = "line"`; `None`: the
    /// local tangent alone).
    line_tangent: Option<LineTangent>,
    /// `S_iso` of every point (`STEADY_INPUTS` values per point).
    s_iso: Vec<f64>,
    /// The steady inputs `[H | δ]` of every point.
    inputs: Vec<f64>,
    /// Zero inputs (the first pass) and discarded outputs (the second), per point.
    zeros: Vec<f64>,
    scratch: Vec<f64>,
}

/// How the volume is integrated: the element kernel of a pass and what a point's history is.
pub(super) enum Formulation<'a> {
    /// The displacement formulation of [`SolidKernel`] (standard or F-bar); the history of a
    /// point is its viscoelastic state (none for elastic rubber).
    Solid,
    /// The mixed u/p formulation of [`MixedKernel`] (`locking = "mixed"`): the element's
    /// pressure unknowns follow its displacement DOFs; history as [`Formulation::Solid`].
    Mixed(MixedPressure<'a>),
    /// Steady sliding (`loading.method = "steady"` with viscoelastic rubber): the history of a
    /// point is its steady input, from the stresses along its material line.
    Steady(Box<SteadyMode>),
}

/// The per-element means `(J, σ, D)` of [`Volume::element_fields`], the Cauchy stress row-major.
pub(super) type ElementMeans = (f64, [f64; 9], f64);

/// The volume of this rank: its elements, their quadrature and history, and the formulation.
pub(super) struct Volume<'a> {
    evaluator: ElementEvaluator<'a>,
    /// This rank's volume elements.
    elements: Vec<usize>,
    material: MaterialLaw,
    locking: Locking,
    formulation: Formulation<'a>,
    /// History values per element.
    history_per_element: usize,
    /// Committed history of this rank's elements.
    history: Vec<f64>,
    /// Trial history written by the last residual/Jacobian evaluation.
    trial_history: Vec<f64>,
}

impl<'a> Volume<'a> {
    /// The volume of `elements`, whose pressure unknowns (mixed formulation) start at global
    /// index `first_pressure`.
    pub(super) fn new(
        rve: &'a Rve,
        spec: &RveSpec,
        evaluator: ElementEvaluator<'a>,
        elements: Vec<usize>,
        owned: &Range<usize>,
        first_pressure: usize,
    ) -> Result<Self, SpecError> {
        let pressure = rve.pressure.as_ref().map(|field| MixedPressure {
            first: first_pressure,
            count: field.n_unknowns(),
            scale: spec.pressure_scale / spec.wavelength,
            space: field,
        });
        let formulation = match (&spec.load.method, &spec.material, pressure) {
            (LoadMethod::Steady, MaterialLaw::Viscoelastic(_), Some(_)) => {
                return Err(SpecError(
                    "discretization.locking = \"mixed\" is not available with steady sliding \
                     (the steady material lines carry no pressure unknowns)"
                        .into(),
                ))
            }
            (LoadMethod::Steady, MaterialLaw::Viscoelastic(law), None) => {
                let mut vol = evaluator.clone();
                let lines = SteadyLines::new(&mut vol, spec.length).map_err(SpecError)?;
                let n = lines.n_points() * STEADY_INPUTS;
                let own_lines = lines.local_to(&elements, vol.n_items(), vol.n_points_per_item());
                let line_tangent = match spec.steady_tangent {
                    SteadyTangent::Local => None,
                    SteadyTangent::Line | SteadyTangent::Band => {
                        let full = LineTangent::new(
                            &lines,
                            &mut vol,
                            &rve.space,
                            rve.dim,
                            spec.locking,
                            &elements,
                        );
                        Some(match spec.steady_tangent {
                            SteadyTangent::Band => full.banded(
                                owned,
                                &mut vol,
                                &rve.space,
                                &lines,
                                &SteadyViscoelastic { law },
                                spec.load.velocity,
                                spec.steady_band_tolerance,
                            ),
                            _ => full,
                        })
                    }
                };
                Formulation::Steady(Box::new(SteadyMode {
                    line_tangent,
                    law: law.clone(),
                    velocity: spec.load.velocity,
                    coupling: 1.0,
                    lines,
                    own_lines,
                    s_iso: vec![0.0; n],
                    inputs: vec![0.0; n],
                    zeros: vec![0.0; n],
                    scratch: vec![0.0; n],
                }))
            }
            (_, _, Some(pressure)) => Formulation::Mixed(pressure),
            (_, _, None) => Formulation::Solid,
        };
        let history_per_element = match &formulation {
            Formulation::Steady(_) => 0,
            _ => spec.material.history_len() * evaluator.n_points_per_item(),
        };
        let history = vec![0.0; elements.len() * history_per_element];
        Ok(Volume {
            evaluator,
            elements,
            material: spec.material.clone(),
            locking: spec.locking,
            formulation,
            history_per_element,
            trial_history: history.clone(),
            history,
        })
    }

    /// This rank's volume elements.
    pub(super) fn elements(&self) -> &[usize] {
        &self.elements
    }

    /// The control points of every element of this rank, `visit(control points)`.
    pub(super) fn control_points(&self, mut visit: impl FnMut(&[usize])) {
        let mut vol = self.evaluator.clone();
        let _ = for_each_element(&mut vol, self.elements.iter().copied(), |_, ev| {
            visit(&ev.control_points);
            Ok::<(), ()>(())
        });
    }

    pub(super) fn is_steady(&self) -> bool {
        matches!(self.formulation, Formulation::Steady(_))
    }

    /// Whether a pass reads every unknown of the RVE: steady sliding with material lines that
    /// cross into other ranks' elements.
    pub(super) fn reads_every_unknown(&self) -> bool {
        matches!(&self.formulation, Formulation::Steady(s) if s.own_lines.is_none())
    }

    pub(super) fn steady_mut(&mut self) -> Option<&mut SteadyMode> {
        match &mut self.formulation {
            Formulation::Steady(s) => Some(&mut **s),
            _ => None,
        }
    }

    /// The mixed formulation's pressure unknowns.
    pub(super) fn pressure(&self) -> Option<&MixedPressure<'a>> {
        match &self.formulation {
            Formulation::Mixed(p) => Some(p),
            _ => None,
        }
    }

    /// Number of pressure unknowns (0 unless `locking = "mixed"`).
    pub(super) fn n_pressures(&self) -> usize {
        self.pressure().map_or(0, |p| p.count)
    }

    pub(super) fn history(&self) -> &[f64] {
        &self.history
    }

    pub(super) fn commit_history(&mut self) {
        self.history.copy_from_slice(&self.trial_history);
    }

    /// Sets the committed and the trial history (of the same length as [`Self::history`]).
    pub(super) fn restore_history(&mut self, history: &[f64]) {
        self.history.copy_from_slice(history);
        self.trial_history.copy_from_slice(history);
    }

    /// The volume pass at the state `read`: internal forces (into `rhs`, returning the summed
    /// internal forces on the fixed DOFs per component) and/or the tangent (into `matrix`), and
    /// the trial history, with the formulation's element kernel.
    pub(super) fn assemble(
        &mut self,
        read: &Reader<'_>,
        dt: f64,
        rhs: Option<&mut dyn VectorInsert>,
        matrix: Option<&mut dyn MatrixInsert>,
    ) -> Result<Option<[f64; 3]>, EvalError> {
        let rve = read.rve;
        let Volume {
            evaluator,
            elements,
            material,
            locking,
            formulation,
            history_per_element,
            history,
            trial_history,
        } = self;
        match formulation {
            Formulation::Solid => {
                let kernel = SolidKernel::new(&*material, rve.dim, *locking);
                let hl = *history_per_element;
                let (history, trial) = (&*history, &mut *trial_history);
                let mut u_local = Vec::new();
                let element_kernel = |k: usize,
                                      ev: &ElementValues,
                                      ke: Option<&mut [f64]>,
                                      fe: &mut [f64]| {
                    read.gather(&ev.control_points, &mut u_local);
                    let old = &history[k * hl..(k + 1) * hl];
                    let new = &mut trial[k * hl..(k + 1) * hl];
                    match ke {
                        Some(ke) => kernel.residual_and_tangent(ev, &u_local, dt, old, new, fe, ke),
                        None => kernel.residual(ev, &u_local, dt, old, new, fe),
                    }
                    .map_err(|e| EvalError::Domain(e.to_string()))
                };
                element_loop(
                    evaluator,
                    rve,
                    elements,
                    rhs,
                    matrix,
                    (0, no_extra_dofs),
                    element_kernel,
                )
            }
            Formulation::Mixed(pressure) => {
                let kernel = MixedKernel::new(&*material, rve.dim, pressure.scale);
                let hl = *history_per_element;
                let (history, trial) = (&*history, &mut *trial_history);
                let (first, space) = (pressure.first, pressure.space);
                let n_extra = space.n_basis_per_element();
                let (mut u_local, mut p_local) = (Vec::new(), Vec::new());
                let (mut unknowns, mut pvals) = (Vec::new(), Vec::new());
                let (mut extra_unknowns, mut extra_basis) = (Vec::new(), Vec::new());
                let element_kernel = |k: usize,
                                      ev: &ElementValues,
                                      ke: Option<&mut [f64]>,
                                      fe: &mut [f64]| {
                    read.gather(&ev.control_points, &mut u_local);
                    space.element(ev.element, &mut unknowns, &mut pvals);
                    p_local.clear();
                    p_local.extend(unknowns.iter().map(|m| read.value(first + m)));
                    let old = &history[k * hl..(k + 1) * hl];
                    let new = &mut trial[k * hl..(k + 1) * hl];
                    match ke {
                        Some(ke) => kernel.residual_and_tangent(
                            ev, &pvals, &u_local, &p_local, dt, old, new, fe, ke,
                        ),
                        None => kernel.residual(ev, &pvals, &u_local, &p_local, dt, old, new, fe),
                    }
                    .map_err(|e| EvalError::Domain(e.to_string()))
                };
                let extra = |ev: &ElementValues, dofs: &mut Vec<Dof>| {
                    space.element(ev.element, &mut extra_unknowns, &mut extra_basis);
                    dofs.extend(extra_unknowns.iter().map(|m| Dof::Free(first + m)));
                };
                element_loop(
                    evaluator,
                    rve,
                    elements,
                    rhs,
                    matrix,
                    (n_extra, extra),
                    element_kernel,
                )
            }
            Formulation::Steady(steady) => {
                steady_pass(evaluator, elements, *locking, steady, read, rhs, matrix)
            }
        }
    }

    /// Steady sliding with the line-coupled tangent: adds the Jacobian's coupling along the
    /// material lines ([`LineTangent`]) at the state `read`, whose steady inputs the volume pass
    /// has just evaluated. Does nothing otherwise.
    pub(super) fn add_line_tangent(
        &mut self,
        read: &Reader<'_>,
        matrix: &mut dyn MatrixInsert,
    ) -> Result<(), EvalError> {
        let Formulation::Steady(steady) = &mut self.formulation else {
            return Ok(());
        };
        let Some(tangent) = steady.line_tangent.as_mut() else {
            return Ok(());
        };
        let law = SteadyViscoelastic { law: &steady.law };
        tangent.assemble(
            &mut self.evaluator,
            &read.rve.space,
            &steady.lines,
            &law,
            steady.velocity,
            steady.coupling,
            &steady.inputs,
            &mut |ev, out| read.gather(&ev.control_points, out),
            matrix,
        )
    }

    /// The volume's couplings in the owned rows `rows` (of the unknowns `owned`): those of the
    /// steady lines ([`LineTangent`]), and in the mixed formulation those of every element's
    /// displacement DOFs and pressure unknowns, both ways.
    pub(super) fn add_pattern(&self, rve: &Rve, owned: &Range<usize>, rows: &mut [Vec<usize>]) {
        match &self.formulation {
            Formulation::Solid => {}
            Formulation::Steady(steady) => {
                if let Some(t) = &steady.line_tangent {
                    t.add_pattern(owned, rows);
                }
            }
            Formulation::Mixed(pressure) => {
                let mut volume = self.evaluator.clone();
                let (mut dofs, mut unknowns, mut basis) = (Vec::new(), Vec::new(), Vec::new());
                let _ = for_each_element(&mut volume, 0..self.evaluator.n_items(), |_, ev| {
                    rve.space.element_dofs(&ev.control_points, &mut dofs);
                    let mut columns: Vec<usize> = dofs.iter().filter_map(|d| d.free()).collect();
                    pressure
                        .space
                        .element(ev.element, &mut unknowns, &mut basis);
                    columns.extend(unknowns.iter().map(|m| pressure.first + m));
                    for &r in &columns {
                        if owned.contains(&r) {
                            rows[r - owned.start].extend_from_slice(&columns);
                        }
                    }
                    Ok::<(), ()>(())
                });
            }
        }
    }

    /// Per element of this rank (in the order of [`Self::elements`]), the means over its volume
    /// (quadrature-weighted) of `J = det F`, of the Cauchy stress and of the dissipation rate
    /// per unit reference volume at the committed state `read`. Of a steady state: the steady
    /// inputs evaluated at `read`, the stresses from them; the dissipation rate is not available
    /// (NaN), since only the branch sum is kept.
    pub(super) fn element_fields(
        &mut self,
        read: &Reader<'_>,
    ) -> Result<Vec<ElementMeans>, EvalError> {
        if self.is_steady() {
            self.assemble(read, 0.0, None, None)?;
        }
        let rve = read.rve;
        let Volume {
            evaluator,
            elements,
            material,
            locking,
            formulation,
            history_per_element,
            history,
            ..
        } = self;
        let mut u_local = Vec::new();
        let mut out = Vec::with_capacity(elements.len());
        let items = elements.iter().copied();
        match formulation {
            Formulation::Solid => {
                let kernel = SolidKernel::new(&*material, rve.dim, *locking);
                let hl = *history_per_element;
                for_each_element(evaluator, items, |k, ev| {
                    read.gather(&ev.control_points, &mut u_local);
                    let points = kernel
                        .cauchy_stresses(ev, &u_local, &history[k * hl..(k + 1) * hl])
                        .map_err(|e| EvalError::Domain(e.to_string()))?;
                    out.push(element_means(ev, &points));
                    Ok::<(), EvalError>(())
                })?;
            }
            Formulation::Mixed(pressure) => {
                let kernel = MixedKernel::new(&*material, rve.dim, pressure.scale);
                let hl = *history_per_element;
                let mut p_local = Vec::new();
                for_each_element(evaluator, items, |k, ev| {
                    read.gather(&ev.control_points, &mut u_local);
                    let (mut unknowns, mut basis) = (Vec::new(), Vec::new());
                    pressure.space.element(ev.item, &mut unknowns, &mut basis);
                    p_local.clear();
                    p_local.extend(unknowns.iter().map(|m| read.value(pressure.first + m)));
                    let points = kernel
                        .cauchy_stresses(
                            ev,
                            &basis,
                            &u_local,
                            &p_local,
                            &history[k * hl..(k + 1) * hl],
                        )
                        .map_err(|e| EvalError::Domain(e.to_string()))?;
                    out.push(element_means(ev, &points));
                    Ok::<(), EvalError>(())
                })?;
            }
            Formulation::Steady(steady) => {
                let law = SteadyViscoelastic { law: &steady.law };
                let kernel = SolidKernel::new(&law, rve.dim, *locking);
                let hl = STEADY_INPUTS * evaluator.n_points_per_item();
                for_each_element(evaluator, items, |_, ev| {
                    read.gather(&ev.control_points, &mut u_local);
                    let e = ev.item;
                    let points = kernel
                        .cauchy_stresses(ev, &u_local, &steady.inputs[e * hl..(e + 1) * hl])
                        .map_err(|e| EvalError::Domain(e.to_string()))?;
                    let (j, sigma, _) = element_means(ev, &points);
                    out.push((j, sigma, f64::NAN));
                    Ok::<(), EvalError>(())
                })?;
            }
        }
        Ok(out)
    }
}

/// The volume pass of steady sliding: `S_iso` at every point of the lines (first pass: this
/// rank's lines, or the whole RVE on every rank when lines cross ranks), the steady inputs along
/// those lines, then this rank's `elements` with those inputs (second pass), as
/// [`Volume::assemble`].
fn steady_pass(
    evaluator: &mut ElementEvaluator<'_>,
    elements: &[usize],
    locking: Locking,
    steady: &mut SteadyMode,
    read: &Reader<'_>,
    rhs: Option<&mut dyn VectorInsert>,
    matrix: Option<&mut dyn MatrixInsert>,
) -> Result<Option<[f64; 3]>, EvalError> {
    let rve = read.rve;
    let law = SteadyViscoelastic { law: &steady.law };
    let kernel = SolidKernel::new(&law, rve.dim, locking);
    let hl = STEADY_INPUTS * evaluator.n_points_per_item();
    let mut u_local = Vec::new();
    {
        let (zeros, s_iso) = (&steady.zeros, &mut steady.s_iso);
        let first = |_: usize, ev: &ElementValues, _: Option<&mut [f64]>, fe: &mut [f64]| {
            read.gather(&ev.control_points, &mut u_local);
            let e = ev.item;
            kernel
                .residual(
                    ev,
                    &u_local,
                    0.0,
                    &zeros[e * hl..(e + 1) * hl],
                    &mut s_iso[e * hl..(e + 1) * hl],
                    fe,
                )
                .map_err(|e| EvalError::Domain(e.to_string()))
        };
        match &steady.own_lines {
            Some(_) => {
                let items = elements.iter().copied();
                assemble_with(evaluator, &rve.space, items, None, None, None, first)?;
            }
            None => {
                let all = 0..evaluator.n_items();
                assemble_with(evaluator, &rve.space, all, None, None, None, first)?;
            }
        }
    }
    steady.lines.inputs(
        steady.own_lines.as_deref(),
        &steady.law,
        steady.velocity,
        steady.coupling,
        &steady.s_iso,
        &mut steady.inputs,
    );
    let (inputs, scratch) = (&steady.inputs, &mut steady.scratch);
    let second = |_: usize, ev: &ElementValues, ke: Option<&mut [f64]>, fe: &mut [f64]| {
        read.gather(&ev.control_points, &mut u_local);
        let e = ev.item;
        let (old, new) = (
            &inputs[e * hl..(e + 1) * hl],
            &mut scratch[e * hl..(e + 1) * hl],
        );
        match ke {
            Some(ke) => kernel.residual_and_tangent(ev, &u_local, 0.0, old, new, fe, ke),
            None => kernel.residual(ev, &u_local, 0.0, old, new, fe),
        }
        .map_err(|e| EvalError::Domain(e.to_string()))
    };
    element_loop(
        evaluator,
        rve,
        elements,
        rhs,
        matrix,
        (0, no_extra_dofs),
        second,
    )
}

/// The element loop of a volume pass over `elements` with `kernel`: into `rhs` (returning the
/// summed internal forces on the fixed DOFs per component) and/or `matrix`.
/// `extra` is the number of further unknowns per element and the function that appends them
/// ([`assemble_with_extra`]; `(0, no_extra_dofs)` for the displacement formulations).
fn element_loop<K, X>(
    volume: &mut ElementEvaluator<'_>,
    rve: &Rve,
    elements: &[usize],
    rhs: Option<&mut dyn VectorInsert>,
    matrix: Option<&mut dyn MatrixInsert>,
    extra: (usize, X),
    kernel: K,
) -> Result<Option<[f64; 3]>, EvalError>
where
    K: FnMut(usize, &ElementValues, Option<&mut [f64]>, &mut [f64]) -> Result<(), EvalError>,
    X: FnMut(&ElementValues, &mut Vec<Dof>),
{
    let items = elements.iter().copied();
    let (n_extra, extra_dofs) = extra;
    match rhs {
        Some(rhs) => {
            let mut reactions = ReactionSink::new(rhs, rve.dim);
            assemble_with_extra(
                volume,
                &rve.space,
                items,
                None,
                matrix,
                Some(&mut reactions),
                n_extra,
                extra_dofs,
                kernel,
            )?;
            Ok(Some(reactions.reaction))
        }
        None => {
            assemble_with_extra(
                volume, &rve.space, items, None, matrix, None, n_extra, extra_dofs, kernel,
            )?;
            Ok(None)
        }
    }
}

/// No further unknowns per element (the displacement formulations).
fn no_extra_dofs(_: &ElementValues, _: &mut Vec<Dof>) {}

/// The means over an element's volume (quadrature-weighted) of the per-point `(J, σ, D)`, the
/// Cauchy stress row-major.
fn element_means(
    ev: &ElementValues,
    points: &[(f64, nalgebra::Matrix3<f64>, f64)],
) -> ElementMeans {
    let w: Vec<f64> = (0..points.len()).map(|q| ev.point(q).weight).collect();
    let total: f64 = w.iter().sum();
    let mean = |f: &dyn Fn(usize) -> f64| (0..w.len()).map(|q| w[q] * f(q)).sum::<f64>() / total;
    let mut sigma = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            sigma[3 * r + c] = mean(&|q| points[q].1[(r, c)]);
        }
    }
    (mean(&|q| points[q].0), sigma, mean(&|q| points[q].2))
}
