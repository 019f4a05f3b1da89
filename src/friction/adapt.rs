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
//! The knots are moved by a root search per edge on `g(t) = e(t) − t`, the distance of the
//! discrete edge `e` from the knot `t` placed for it ([`EdgeSearch`]): the first placement puts
//! the knots on the pilot's edges, the second goes halfway (the measured slope `de/dt` is about
//! −1, so `g' ≈ −2`), the later ones take the secant of the last two placements of that edge
//! until `g` changes sign, then regula falsi (Illinois) on the bracket. The discrete edge hops
//! between the samples of the face, so `e(t)` has small jumps; the search stops when every edge
//! is within [`EDGE_TOLERANCE`] of its knot, or its bracket is narrower than that (the knot then
//! sits at the jump). C⁰ edge knots that do not get there in [`MAX_PLACEMENTS`] placements give
//! way to simple edge knots for as many more ([`fall_back_to_simple_knots`]).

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

/// The search for one edge's knot: the root of `g(t) = e(t) − t` (periodic differences,
/// parametric). Until `g` changes sign: the halfway step, then the secant of the last two
/// placements (used when `dg/dt < −0.2`, a step at most `2 |g|`). Once two placements bracket
/// the root: regula falsi with the Illinois modification (the end kept twice in a row has its
/// `g` halved), so that the bracket shrinks onto the root, or onto the jump where the discrete
/// edge hops from one side of its knot to the other.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EdgeSearch {
    last: Option<(f64, f64)>,
    bracket: Option<((f64, f64), (f64, f64))>,
}

fn wrap(d: f64) -> f64 {
    d - d.round()
}

impl EdgeSearch {
    /// The next knot after the knot `t` gave the edge `e`.
    pub fn next(&mut self, t: f64, e: f64) -> f64 {
        let g = wrap(e - t);
        let falsi = |(ta, ga): (f64, f64), (tb, gb): (f64, f64)| {
            let dt = wrap(tb - ta);
            if (gb - ga).abs() > 0.0 {
                tb - gb * dt / (gb - ga)
            } else {
                tb - 0.5 * dt
            }
        };
        let next = if let Some((a, b)) = self.bracket {
            // b was the latest point: a sign change keeps b as the new far end, else a stays
            // with its g halved (Illinois).
            let a = if g * b.1 < 0.0 { b } else { (a.0, 0.5 * a.1) };
            self.bracket = Some((a, (t, g)));
            falsi(a, (t, g))
        } else if let Some(p) = self.last.filter(|p| p.1 * g < 0.0) {
            self.bracket = Some((p, (t, g)));
            falsi(p, (t, g))
        } else {
            let mut step = RELAXATION * g;
            if let Some((tp, gp)) = self.last {
                let dt = wrap(t - tp);
                if dt.abs() > 1e-12 {
                    let slope = (g - gp) / dt;
                    if slope.is_finite() && slope < -0.2 {
                        step = (-g / slope).clamp(-2.0 * g.abs(), 2.0 * g.abs());
                    }
                }
            }
            t + step
        };
        self.last = Some((t, g));
        next.rem_euclid(1.0)
    }

    /// The width of the bracket (parametric), once the root is bracketed.
    pub fn bracket_width(&self) -> Option<f64> {
        self.bracket.map(|(a, b)| wrap(b.0 - a.0).abs())
    }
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
    /// The widest bracket of an edge's root search, in widths of the smaller element beside
    /// its knot (`None` while no edge is bracketed).
    pub bracket: Option<f64>,
    /// Whether the edge/knot fixed point was reached ([`EDGE_TOLERANCE`]: every edge within it
    /// of its knot, or bracketed that narrowly).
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

/// Whether knots of `continuity` that did not reach the edge/knot fixed point in
/// [`MAX_PLACEMENTS`] placements give way to simple edge knots for as many more, placed afresh
/// from the pilot's edges (as a run with `edge_continuity = "smooth"` places them). On the
/// eight-branch SI scene (tests/scenes/verification/si_eight_branches.toml, 24 elements per λ,
/// p = 2) the C⁰ edge knots stopped after six placements at 2 of 3 velocities (an edge 0.29–0.30
/// of its smallest neighbouring element from its knot: the edge hops between face samples as
/// its knot moves) while simple edge knots reached the fixed point in 3 placements at every
/// velocity, within 0.5 % of the adapted 48-element μ (docs/steady-adapted/under-resolved.md).
fn fall_back_to_simple_knots(continuity: EdgeContinuity, degree: usize) -> bool {
    continuity == EdgeContinuity::C0 && degree > 1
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
    // The root search of each edge (restarted when the number of edges changes).
    let mut searches: Vec<EdgeSearch> = Vec::new();
    let mut counts: Option<Vec<usize>> = None;
    let mut solves: Vec<AdaptationSolve> = Vec::new();
    let mut earlier = (0usize, 0usize, 0usize, 0usize);
    let mut continuity = spec.edge_continuity;
    // The solve from which the placements of the current continuity are counted.
    let mut first = 0usize;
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
        // The next knots: the root search per edge, or the edges themselves after the pilot or
        // when the number of edges changed.
        let next = match targeted.as_ref() {
            Some(t) if t.len() == edges.len() => {
                if searches.len() != t.len() {
                    searches = vec![EdgeSearch::default(); t.len()];
                }
                t.iter()
                    .zip(&edges)
                    .zip(searches.iter_mut())
                    .map(|((&t, &e), s)| s.next(t, e))
                    .collect()
            }
            _ => {
                searches.clear();
                edges.clone()
            }
        };
        // Every edge within the tolerance of its knot, or its bracket narrower than that.
        let bracketed = targeted.as_ref().is_some_and(|t| {
            !searches.is_empty()
                && t.iter().zip(&edges).zip(&searches).all(|((&t, &e), s)| {
                    let h = adapt::knot_cell(t, &knots);
                    let d = (e - t) - (e - t).round();
                    d.abs() <= EDGE_TOLERANCE * h
                        || s.bracket_width().is_some_and(|w| w <= EDGE_TOLERANCE * h)
                })
        });
        let bracket = searches
            .iter()
            .filter_map(EdgeSearch::bracket_width)
            .zip(targeted.iter().flatten())
            .map(|(w, &t)| w / adapt::knot_cell(t, &knots))
            .fold(None, |m: Option<f64>, w| Some(m.map_or(w, |m| m.max(w))));
        let converged =
            edges.is_empty() || misfit.is_some_and(|m| m <= EDGE_TOLERANCE) || bracketed;
        let last = placement - first == MAX_PLACEMENTS;
        let next = if last && !converged && fall_back_to_simple_knots(continuity, spec.degree) {
            progress(&format!(
                "  contact adaptation: with C⁰ edge knots an edge is still {:.3} of its smallest \
                 neighbouring element from its knot after {MAX_PLACEMENTS} placements; simple \
                 edge knots from the pilot's edges",
                misfit.unwrap_or(f64::INFINITY)
            ));
            continuity = EdgeContinuity::Smooth;
            first = placement;
            searches.clear();
            counts = None;
            solves[0].edges.iter().map(|x| x / length).collect()
        } else {
            next
        };
        let last = placement - first == MAX_PLACEMENTS;
        if converged || last {
            if converged && misfit.is_some_and(|m| m > EDGE_TOLERANCE) {
                progress(&format!(
                    "  contact adaptation: the edges hop across their knots: bracketed to {:.1e} \
                     of an element after {placement} placement(s), {:.3} from the knot",
                    bracket.unwrap_or(0.0),
                    misfit.unwrap_or(0.0)
                ));
            } else if !converged {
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
                    continuity,
                    edges: edges.iter().map(|x| x * length).collect(),
                    misfit: misfit.unwrap_or(0.0),
                    bracket,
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
        let (placed, used) = adapt::placement(&next, spec.elements[0], ratio, counts.as_deref())?;
        counts = Some(used);
        current.elements[0] = placed.len() - 1;
        let multiplicity = adapt::edge_multiplicities(&placed, &next, spec.degree, continuity);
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

    /// Iterates the search on the edge map `edge` from the knot `t0` (the first placement),
    /// returning the knots placed.
    fn iterate(edge: impl Fn(f64) -> f64, t0: f64, placements: usize) -> (Vec<f64>, EdgeSearch) {
        let mut s = EdgeSearch::default();
        let mut t = vec![t0];
        for _ in 1..placements {
            let last = *t.last().unwrap();
            t.push(s.next(last, edge(last)));
        }
        (t, s)
    }

    /// On a linear edge map of slope −1 the halfway step lands on the fixed point; on slope −3
    /// (halfway overshoots, g changes sign) regula falsi is exact on the next placement, across
    /// the period boundary 0 ≡ 1.
    #[test]
    fn the_search_finds_the_fixed_point_of_a_linear_map() {
        let f = 0.98;
        let (t, _) = iterate(|t| (f - (t - f)).rem_euclid(1.0), 0.9, 2);
        assert!((t[1] - f).abs() < 1e-12, "{t:?}");
        let (t, s) = iterate(|t| (f - 3.0 * wrap(t - f)).rem_euclid(1.0), 0.95, 3);
        assert!(wrap(t[1] - f).abs() > 1e-3, "{t:?}");
        assert!(wrap(t[2] - f).abs() < 1e-12, "{t:?}");
        assert!(s.bracket_width().is_some());
        // Without a sign change and with a positive slope of g: the halfway step.
        let mut s = EdgeSearch::default();
        s.next(0.4, 0.41);
        assert!((s.next(0.5, 0.52) - 0.51).abs() < 1e-12);
    }

    /// An edge map that jumps across the knot (the discrete edge hops from one sample to the
    /// next at t = 0.5): the bracket closes onto the jump, one end at a time (Illinois).
    #[test]
    fn the_bracket_closes_onto_a_jump_of_the_edge_map() {
        let edge = |t: f64| {
            if t < 0.5 {
                0.53 - 0.2 * (t - 0.5)
            } else {
                0.47 - 0.2 * (t - 0.5)
            }
        };
        let (t, s) = iterate(edge, 0.3, 14);
        let w = s.bracket_width().unwrap();
        assert!(w < 1e-3, "bracket {w}: {t:?}");
        assert!((t.last().unwrap() - 0.5).abs() < 1e-3, "{t:?}");
    }
}
