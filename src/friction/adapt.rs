//! Steady sliding on knots that follow the contact zone (`discretization.adapt = "contact"`,
//! docs/theory.md § "Meshes that follow the contact zone").
//!
//! A pilot solve on the scene's uniform knots finds the contact edges; the knots are placed on
//! them with the elements graded toward them ([`crate::rve::adapt::breakpoints`], the same
//! number of elements), and the state is solved again. The edges of that state move the knots
//! once more, until every edge lies within [`EDGE_TOLERANCE`] of its smallest neighbouring
//! element of its knot, or after [`MAX_PLACEMENTS`] placements (then the run says so). With the
//! edges on knots the state does not depend on where the surface sits against the mesh, so each
//! solve takes one surface position. With [`EdgeContinuity::C0`] the knot on each edge is
//! repeated to multiplicity p, so that displacement and multiplier may turn a corner there.
//!
//! The knots are moved by a secant step per edge on `g(t) = e(t) − t`, the distance of the
//! discrete edge `e` from the knot `t` placed for it: the first placement puts the knots on the
//! pilot's edges, the second goes halfway (the measured slope `de/dt` is about −1, so
//! `g' ≈ −2`), the later ones take the secant of the last two placements of that edge,
//! `t ← t − g (t − t_prev)/(g − g_prev)`, falling back to the halfway step when the secant slope
//! is not clearly negative and limiting a step to twice the edge's distance.

use std::time::Instant;

use crate::iga::Grading;
use crate::petsc::Petsc;
use crate::rve::adapt::{self, edge_misfit, reference_edges, EdgeContinuity, EDGE_TOLERANCE};
use crate::rve::RveSpec;

use super::observe::Observer;
use super::{Measured, RunControl, RunStatus, RunSummary};

/// The share of an edge's move the knots follow at the second placement, and whenever the
/// secant slope is unusable.
pub const RELAXATION: f64 = 0.5;

/// The most placements of the knots after the pilot solve.
pub const MAX_PLACEMENTS: usize = 6;

/// The next knot of each edge from the last two placements `(t, g)` of it (`g = e − t`, periodic
/// differences, parametric): the secant root of `g`, or `t + RELAXATION · g` without a usable
/// slope (`previous` absent or of another edge count, `dg/dt ≥ −0.2`, or the knots not moved).
/// A step is at most `2 |g|`.
pub fn secant_knots(
    targeted: &[f64],
    edges: &[f64],
    previous: Option<(&[f64], &[f64])>,
) -> Vec<f64> {
    let wrap = |d: f64| d - d.round();
    targeted
        .iter()
        .zip(edges)
        .enumerate()
        .map(|(j, (&t, &e))| {
            let g = wrap(e - t);
            let mut step = RELAXATION * g;
            if let Some((tp, ep)) =
                previous.filter(|(tp, ep)| tp.len() == targeted.len() && ep.len() == edges.len())
            {
                let dt = wrap(t - tp[j]);
                let gp = wrap(ep[j] - tp[j]);
                if dt.abs() > 1e-12 {
                    let slope = (g - gp) / dt;
                    if slope.is_finite() && slope < -0.2 {
                        step = (-g / slope).clamp(-2.0 * g.abs(), 2.0 * g.abs());
                    }
                }
            }
            (t + step).rem_euclid(1.0)
        })
        .collect()
}

/// How the knots were placed on the contact edges.
#[derive(Clone, Debug, PartialEq)]
pub struct Adaptation {
    /// The growth ratio of the element widths away from the edges.
    pub ratio: f64,
    /// The continuity across the edge knots.
    pub continuity: EdgeContinuity,
    /// The contact edges of the final state, reference x (sorted, in `[0, L)`).
    pub edges: Vec<f64>,
    /// The largest distance of an edge from its knot, in widths of its smaller neighbouring
    /// element (0 without edges).
    pub misfit: f64,
    /// Whether the edge/knot fixed point was reached ([`EDGE_TOLERANCE`]).
    pub converged: bool,
    /// Elements along x of the final mesh, and its narrowest and widest element (reference
    /// widths).
    pub elements: usize,
    pub narrowest: f64,
    pub widest: f64,
    /// The breakpoints of the final mesh along x (reference x, from 0 to L).
    pub breakpoints: Vec<f64>,
    /// Each solve, the pilot on uniform knots first: μ, Newton iterations, the misfit of its
    /// edges against the knots placed for them (`None` for the pilot), wall time.
    pub solves: Vec<AdaptationSolve>,
}

/// One solve of the adaptation.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptationSolve {
    pub mu: f64,
    pub newton_iterations: usize,
    pub misfit: Option<f64>,
    /// Its contact edges (reference x).
    pub edges: Vec<f64>,
    pub wall_s: f64,
}

/// The parametric breakpoints of the x direction of `spec` (uniform unless given).
fn breakpoints_of(spec: &RveSpec) -> Result<Vec<f64>, String> {
    spec.lateral_grading[0]
        .breakpoints(spec.elements[0])
        .map_err(|e| format!("contact adaptation: {e}"))
}

/// Runs the steady state of `spec` on knots adapted to its contact edges (module documentation).
pub(super) fn adapted(
    petsc: &Petsc,
    spec: &RveSpec,
    snapshots: &mut dyn Observer,
    control: &RunControl,
    progress: &mut dyn FnMut(&str),
) -> Result<(RunSummary, Measured), String> {
    let start = Instant::now();
    let ratio = spec
        .contact_adaptation
        .ok_or("contact adaptation without a growth ratio")?;
    let length = spec.length;
    let mut current = spec.clone();
    current.load.steady_shifts = 1;
    let mut targeted: Option<Vec<f64>> = None;
    // The knots and edges of the placement before the last (for the secant step).
    let mut previous: Option<(Vec<f64>, Vec<f64>)> = None;
    let mut counts: Option<Vec<usize>> = None;
    let mut solves: Vec<AdaptationSolve> = Vec::new();
    let mut earlier = (0usize, 0usize, 0usize, 0usize);
    loop {
        let placement = solves.len();
        if placement == 0 {
            progress("  contact adaptation: pilot solve on uniform knots");
        } else {
            progress(&format!(
                "  contact adaptation: solve {placement} with the knots on {} contact edges",
                targeted.as_ref().map_or(0, Vec::len)
            ));
        }
        let began = Instant::now();
        let (mut summary, measured) =
            super::simulate_on_mesh(petsc, &current, snapshots, control, progress)?;
        if summary.status == RunStatus::Interrupted {
            summary.wall_s = start.elapsed().as_secs_f64();
            return Ok((summary, measured));
        }
        let profile = summary
            .contact_profiles
            .last()
            .ok_or("contact adaptation: the steady state has no contact profile")?;
        let edges: Vec<f64> = reference_edges(&profile.samples)?
            .ok_or("contact adaptation: the contact profile has no reference positions")?
            .into_iter()
            .map(|x| x / length)
            .collect();
        let knots = breakpoints_of(&current)?;
        let misfit = targeted.as_ref().map(|t| edge_misfit(&edges, t, &knots));
        let mu = summary.periods.last().map_or(f64::NAN, |p| p.mean);
        solves.push(AdaptationSolve {
            mu,
            newton_iterations: summary.newton_iterations,
            misfit,
            edges: edges.iter().map(|x| x * length).collect(),
            wall_s: began.elapsed().as_secs_f64(),
        });
        let converged = edges.is_empty() || misfit.is_some_and(|m| m <= EDGE_TOLERANCE);
        let last = placement == MAX_PLACEMENTS;
        if converged || last {
            if !converged {
                progress(&format!(
                    "  warning: contact adaptation: after {MAX_PLACEMENTS} placements an edge is still {:.3} \
                     of its smallest neighbouring element from its knot (tolerance {EDGE_TOLERANCE}); \
                     μ of the last mesh is reported",
                    misfit.unwrap_or(f64::INFINITY)
                ));
            } else if edges.is_empty() {
                progress(
                    "  contact adaptation: no contact edges (full contact): the uniform knots stay",
                );
            } else {
                progress(&format!(
                    "  contact adaptation: edges on knots to {:.1e} of an element after {placement} placement(s)",
                    misfit.unwrap_or(0.0)
                ));
            }
            let widths: Vec<f64> = knots.windows(2).map(|w| (w[1] - w[0]) * length).collect();
            let (newton, cutbacks, uzawa, retries) = earlier;
            summary.newton_iterations += newton;
            summary.cutbacks += cutbacks;
            summary.uzawa_updates += uzawa;
            summary.complementarity_retries += retries;
            summary.wall_s = start.elapsed().as_secs_f64();
            if let Some(report) = summary.steady_report.as_mut() {
                report.adaptation = Some(Adaptation {
                    ratio,
                    continuity: spec.edge_continuity,
                    edges: edges.iter().map(|x| x * length).collect(),
                    misfit: misfit.unwrap_or(0.0),
                    converged,
                    elements: widths.len(),
                    narrowest: widths.iter().cloned().fold(f64::INFINITY, f64::min),
                    widest: widths.iter().cloned().fold(0.0, f64::max),
                    breakpoints: knots.iter().map(|x| x * length).collect(),
                    solves,
                });
            }
            return Ok((summary, measured));
        }
        earlier.0 += summary.newton_iterations;
        earlier.1 += summary.cutbacks;
        earlier.2 += summary.uzawa_updates;
        earlier.3 += summary.complementarity_retries;
        // The edges of a solve move away from the knots placed for them about as much as those
        // were off (the discrete edge stays clear of a node): a secant step per edge.
        let next = match targeted.as_ref() {
            Some(t) if t.len() == edges.len() => {
                let before = previous
                    .as_ref()
                    .map(|(tp, ep)| (tp.as_slice(), ep.as_slice()));
                secant_knots(t, &edges, before)
            }
            _ => edges.clone(),
        };
        previous = targeted
            .take()
            .filter(|t| t.len() == edges.len())
            .map(|t| (t, edges.clone()));
        let (placed, used) = adapt::placement(&next, spec.elements[0], ratio, counts.as_deref())?;
        counts = Some(used);
        current.elements[0] = placed.len() - 1;
        let multiplicity =
            adapt::edge_multiplicities(&placed, &next, spec.degree, spec.edge_continuity);
        current.lateral_grading[0] = if multiplicity.iter().all(|&m| m == 1) {
            Grading::Breakpoints(placed)
        } else {
            Grading::Repeated {
                breakpoints: placed,
                multiplicity,
            }
        };
        targeted = Some(next);
        snapshots.restart(petsc.rank() == 0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a linear edge map `e(t) = c − t` (the measured slope −1) the halfway step lands on
    /// the fixed point `c/2`, and from two placements the secant does too, with periodic
    /// differences across 0 ≡ 1.
    #[test]
    fn the_secant_step_finds_the_fixed_point_of_a_linear_map() {
        // e(t) = f + s (t − f): fixed point f, slope s.
        let edge = |t: f64, f: f64, s: f64| (f + s * (t - f)).rem_euclid(1.0);
        let (f, s) = (0.98, -1.0);
        let t0 = [0.9];
        let e0 = [edge(t0[0], f, s)];
        let t1 = secant_knots(&t0, &e0, None);
        assert!((t1[0] - f).abs() < 1e-12, "{t1:?}");
        // Slope −3: halfway overshoots, the secant from two points is exact (across the wrap).
        let s = -3.0;
        let t0 = [0.95];
        let e0 = [edge(t0[0], f, s)];
        let t1 = secant_knots(&t0, &e0, None);
        let e1 = [edge(t1[0], f, s)];
        assert!((t1[0] - f).abs() > 1e-3);
        let t2 = secant_knots(&t1, &e1, Some((&t0, &e0)));
        let d = (t2[0] - f).abs();
        assert!(d.min(1.0 - d) < 1e-12, "{t2:?}");
        // A positive secant slope of g is not used: the halfway step instead.
        let t = secant_knots(&[0.5], &[0.52], Some((&[0.4], &[0.41])));
        assert!((t[0] - 0.51).abs() < 1e-12, "{t:?}");
    }
}
