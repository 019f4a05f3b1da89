//! The error budget of a run's μ: the terms that can be estimated from the run itself, each with
//! the way it was obtained (docs/theory.md §8 and §14).
//!
//! - **Time integration** (`time_integration`): the relative bias of μ that Simo's recursive
//!   update at the run's sliding time step `Δt = λ/(v·N)` causes. From the run's own isochoric
//!   stress over the last period where it was recorded ([`crate::friction::strain_spectrum`], §8.1): the
//!   discrete-against-exact branch response per harmonic `m kv`, weighted by the dissipation the
//!   harmonic carries, for a dissipation `∝ Im G* |G*|^{−α}` at the prescribed load ([`load_exponent`]:
//!   `α` from 0 in full contact, where the surface prescribes the strain, to 2 for a narrow
//!   contact, where the load prescribes the stress; `fixed_strain` is the value at `α = 0`). Otherwise (and always as `linear_full_contact`) predicted in the linear
//!   full-contact regime from the integrator's discrete complex modulus (§8):
//!   `Σ_j (k_j h_j)² Im E*[G*_Δt](k_j v) / Σ_j (k_j h_j)² Im E*[G*](k_j v) − 1` over the surface's
//!   harmonics `h_j cos(k_j x)` (surfaces invariant in z: sinusoid, sum, ridges; the egg box at its
//!   one frequency `kv`); in partial contact that one is low by 2–2.5× (docs/error-budget.md).
//! - **Transient** (`transient`): the distance of the last period mean from the Aitken
//!   extrapolation of the last three period means (§14), relative; null when the means do not
//!   approach the periodic state geometrically.
//! - **Contact** (`contact`): 0 for Lagrange multipliers (the contact conditions are rows of
//!   Newton's system, exact by construction); for the augmented Lagrangian null with the run's
//!   weighted penetration, measured by `--error-estimate` ([`super::contact_sensitivity`]: the
//!   last state continued at a tenth of the tolerance, the difference extrapolated linearly in
//!   the penetration); the penalty likewise, continued at ten times the penalty.
//!
//! - **Spatial** (`spatial`): the estimate needs a companion run one level coarser
//!   (`--error-estimate`, [`super::error_estimate`]) and is not part of a single run. Where the
//!   contact zone is under-resolved (fewer than [`under_resolved_below`] elements across its
//!   narrowest patch, [`contact_resolution`]) a single run gives a bound of it by default
//!   ([`under_resolved_bound`]).

use serde_json::{json, Value};

use crate::contact::SurfaceShape;
use crate::friction::homogenize::steady_estimate;
use crate::friction::schedule::Phase;
pub use crate::friction::Measured;
use crate::friction::RunSummary;
use crate::rve::{LoadMethod, RveSpec};
use crate::scene::Enforcement;

use super::contact_sensitivity;
use super::strain_spectrum::spectral_bias;

/// One term: its relative size (of μ), or why it is not given, and further numbers (an object
/// whose keys are written beside `relative` and `how`, or null).
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    pub relative: Option<f64>,
    pub how: String,
    pub details: Value,
}

impl Term {
    fn new(relative: Option<f64>, how: impl Into<String>) -> Term {
        Term {
            relative,
            how: how.into(),
            details: Value::Null,
        }
    }
}

/// The terms of [`error_budget`].
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorBudget {
    pub time_integration: Term,
    pub transient: Term,
    pub contact: Term,
    /// How many elements span the narrowest contact patch of the final state (2D partial
    /// contact; `None` otherwise), [`contact_resolution`].
    pub resolution: Option<Resolution>,
    /// Where the contact zone is under-resolved: a bound of the spatial error of μ
    /// ([`under_resolved_bound`]); `None` otherwise.
    pub spatial_bound: Option<SpatialBound>,
}

/// The resolution of the contact zone by the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution {
    /// Elements across the narrowest contact patch (the patch's overlap with each element, in
    /// that element's width, summed), over every recorded contact profile (each surface
    /// position of a steady run).
    pub elements_across: f64,
    /// Contact patches over the RVE.
    pub patches: usize,
    /// The fewest elements across a resolved patch for the run's method
    /// ([`under_resolved_below`]).
    pub threshold: f64,
}

impl Resolution {
    /// Whether the narrowest patch spans fewer than [`Resolution::threshold`] elements.
    pub fn under_resolved(&self) -> bool {
        self.elements_across < self.threshold
    }
}

/// The fewest elements across the narrowest contact patch of a resolved run:
/// [`UNDER_RESOLVED_ELEMENTS`] for steady sliding, where every ladder behind it was measured,
/// [`UNDER_RESOLVED_ELEMENTS_STEPPED`] for time stepping, whose period mean averages the
/// element-passing ripple over every position of the surface against the mesh.
pub fn under_resolved_below(method: crate::scene::LoadMethod) -> f64 {
    match method {
        crate::scene::LoadMethod::Steady => UNDER_RESOLVED_ELEMENTS,
        _ => UNDER_RESOLVED_ELEMENTS_STEPPED,
    }
}

/// [`under_resolved_below`] for time-stepped runs. Measured by the companion runs of
/// docs/error-budget.md (twice the elements): the default scene, 5.0 elements across, is within
/// +0.08 % of the finer level; the CI comparison scene, 3.3 elements across, −1.2 %.
pub const UNDER_RESOLVED_ELEMENTS_STEPPED: f64 = 4.0;

/// A contact patch spanned by fewer elements counts as under-resolved. Measured (the error of
/// μ against the converged value over the elements across the narrowest patch, 42 levels:
/// docs/steady-adapted/under-resolved.md, `scripts/under-resolved`): the finite-strain benchmark
/// on uniform knots (steady, 8 surface positions) and on contact-adapted knots, and the
/// eight-branch SI scene (tests/scenes/verification/si_eight_branches.toml) at three velocities
/// on 24, 48 and 96 elements per λ. The 15 levels with 8 or more elements across are within
/// 0.26 % of their converged μ; below 8, 21 of 27 are off by more than 0.5 %: 0.15–1.1 % at 5–8
/// elements, 0.3–11 % at 2.8–3.4 and 43–60 % below 2.
pub const UNDER_RESOLVED_ELEMENTS: f64 = 8.0;

/// The fitted envelope `|error| ≤ C / e³` of the relative error of μ at one surface position on
/// `e` elements across the contact, for runs without a ripple to measure it by
/// ([`under_resolved_bound`]): the smallest integer `C` that bounds every under-resolved level
/// of the ladders of docs/steady-adapted/under-resolved.md taken one surface position at a time
/// (the adapted levels, and the worst position of each uniform steady level); the binding one is
/// the worst position of the eight-branch SI scene at 3e-2 m/s on 48 uniform elements (5.55
/// elements across, 3.9 %: `|error| e³` = 6.7).
pub const ENVELOPE_COEFFICIENT: f64 = 7.0;

/// How the bound of [`SpatialBound`] was obtained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BoundSource {
    /// The spread `(max − min)/|mean|` of μ over the run's own samples: the surface positions
    /// of a steady run, the steps of the last period of a time-stepped one. On the
    /// under-resolved levels of the ladders the |error| of the mean is at most 0.73 of it
    /// (docs/steady-adapted/under-resolved.md).
    Ripple,
    /// [`ENVELOPE_COEFFICIENT`]` / e³` (one sample: no spread to measure; or a spread larger
    /// than it).
    Envelope,
}

/// A bound of the relative spatial error of μ, `|μ/μ_exact − 1| ≤ relative_bound`, where the
/// contact zone is under-resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialBound {
    pub relative_bound: f64,
    pub source: BoundSource,
    /// The spread of μ over the samples (`None` with one sample).
    pub ripple: Option<f64>,
    /// [`ENVELOPE_COEFFICIENT`]` / e³` at the run's elements across.
    pub envelope: f64,
}

/// The spatial bound of an under-resolved run ([`Resolution::under_resolved`]), `None` for a
/// resolved one: the smaller of the spread of μ over its samples, when it has more than one
/// (steady surface positions, the steps of a period), and the fitted envelope. The envelope
/// bounds every sample of the measured levels, so it bounds their mean too; the spread is the
/// tighter one where the samples vary little.
pub fn under_resolved_bound(
    s: &RunSummary,
    resolution: Option<Resolution>,
) -> Option<SpatialBound> {
    let r = resolution.filter(Resolution::under_resolved)?;
    let envelope = ENVELOPE_COEFFICIENT / r.elements_across.max(1e-3).powi(3);
    let samples = match s.steady_report.as_ref() {
        Some(report) => report.surface_positions,
        None => s.steps.len(),
    };
    let ripple = s
        .periods
        .last()
        .filter(|p| samples >= 2 && p.mean != 0.0 && p.max.is_finite() && p.min.is_finite())
        .map(|p| (p.max - p.min) / p.mean.abs());
    Some(match ripple {
        Some(spread) if spread <= envelope => SpatialBound {
            relative_bound: spread,
            source: BoundSource::Ripple,
            ripple,
            envelope,
        },
        _ => SpatialBound {
            relative_bound: envelope,
            source: BoundSource::Envelope,
            ripple,
            envelope,
        },
    })
}

/// [`Resolution`] of the final state of a 2D run in partial contact, from its contact profiles
/// (the narrowest over them: each surface position of a steady run): the contact edges on the
/// reference face ([`crate::rve::adapt::reference_edges`]), the intervals between them
/// alternately in and out of contact (the parity whose length is nearer the contact fraction),
/// each contact interval measured in the widths of the elements it overlaps (the breakpoints of
/// a contact-adapted mesh, uniform ones otherwise).
pub fn contact_resolution(spec: &RveSpec, s: &RunSummary) -> Option<Resolution> {
    if spec.dim != 2 {
        return None;
    }
    let length = spec.length;
    let knots: Vec<f64> = match s.steady_report.as_ref().and_then(|r| r.adaptation.as_ref()) {
        Some(a) => a.breakpoints.clone(),
        None => {
            let n = spec.elements[0];
            (0..=n).map(|i| length * i as f64 / n as f64).collect()
        }
    };
    let threshold = under_resolved_below(spec.load.method);
    s.contact_profiles
        .iter()
        .filter_map(|p| profile_resolution(&p.samples, &knots, length))
        .min_by(|a, b| a.elements_across.total_cmp(&b.elements_across))
        .map(|r| Resolution { threshold, ..r })
}

/// [`Resolution`] of one contact profile on the breakpoints `knots` (reference x, 0 to `length`).
fn profile_resolution(
    samples: &crate::contact::FaceSamples,
    knots: &[f64],
    length: f64,
) -> Option<Resolution> {
    let area = samples.contact_area().ok()?;
    let edges = crate::rve::adapt::reference_edges(samples).ok()??;
    if edges.len() < 2 || edges.len() % 2 != 0 || area.fraction >= 1.0 {
        return None;
    }
    let m = edges.len();
    let interval = |i: usize| {
        let a = edges[i];
        let b = if i + 1 < m {
            edges[i + 1]
        } else {
            edges[0] + length
        };
        (a, b)
    };
    let total = |parity: usize| -> f64 {
        (parity..m)
            .step_by(2)
            .map(|i| {
                let (a, b) = interval(i);
                b - a
            })
            .sum()
    };
    let target = area.fraction * length;
    let parity = if (total(0) - target).abs() <= (total(1) - target).abs() {
        0
    } else {
        1
    };
    // The overlap of [a, b] (b may exceed L) with the elements, in element widths.
    let across = |a: f64, b: f64| -> f64 {
        let mut sum = 0.0;
        for shift in [0.0, length] {
            for w in knots.windows(2) {
                let (lo, hi) = (w[0] + shift, w[1] + shift);
                let overlap = (hi.min(b) - lo.max(a)).max(0.0);
                sum += overlap / (hi - lo);
            }
        }
        sum
    };
    let narrowest = (parity..m)
        .step_by(2)
        .map(|i| {
            let (a, b) = interval(i);
            across(a, b)
        })
        .fold(f64::INFINITY, f64::min);
    narrowest.is_finite().then_some(Resolution {
        elements_across: narrowest,
        patches: m / 2,
        threshold: UNDER_RESOLVED_ELEMENTS,
    })
}

impl ErrorBudget {
    /// The term of largest relative size, by name.
    pub fn dominant(&self) -> Option<(&'static str, f64)> {
        [
            ("time_integration", self.time_integration.relative),
            ("transient", self.transient.relative),
            ("contact", self.contact.relative),
            ("spatial", self.spatial_bound.map(|b| b.relative_bound)),
        ]
        .into_iter()
        .filter_map(|(name, r)| r.map(|r| (name, r)))
        .filter(|(_, r)| *r != 0.0)
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
    }

    /// `error_budget.spatial` of result.json: the companion runs' estimate is not part of a
    /// single run (`relative` null); where the contact zone is under-resolved, `bound` bounds
    /// `|μ/μ_exact − 1|` ([`under_resolved_bound`]).
    fn spatial_json(&self) -> Value {
        let mut v = json!({
            "relative": null,
            "how": "needs a companion run one level coarser (not computed)",
            "elements_across_contact": self.resolution.map(|r| r.elements_across),
            "under_resolved": self.resolution.map(|r| r.under_resolved()),
            "under_resolved_below": self.resolution.map(|r| r.threshold),
            "bound": self.spatial_bound.map(|b| b.relative_bound),
        });
        if let (Some(b), Some(r)) = (self.spatial_bound, self.resolution) {
            v["bound_how"] = json!(match b.source {
                BoundSource::Ripple => format!(
                    "the contact zone is under-resolved ({:.2} elements across its narrowest \
                     patch, fewer than {}): |error| ≤ the spread \
                     (max − min)/|mean| of μ over the run's samples (surface positions or the \
                     steps of the last period), which bounds the error on every under-resolved \
                     level of the ladders of docs/steady-adapted/under-resolved.md; so \
                     resolved, the discrete steady problem can have more than one solution, and \
                     the bound covers those measured; the companion runs of --error-estimate \
                     give a signed estimate",
                    r.elements_across, r.threshold
                ),
                BoundSource::Envelope => format!(
                    "the contact zone is under-resolved ({:.2} elements across its narrowest \
                     patch, fewer than {}): |error| ≤ \
                     {ENVELOPE_COEFFICIENT} / e³ (below the spread of μ over the run's samples, \
                     if it has several), the envelope fitted to the \
                     under-resolved levels of the ladders of docs/steady-adapted/under-resolved.md; \
                     so resolved, the discrete steady problem can have more than one solution, \
                     and the bound covers those measured; the companion runs of \
                     --error-estimate give a signed estimate",
                    r.elements_across, r.threshold
                ),
            });
            v["ripple"] = json!(b.ripple);
            v["envelope"] = json!(b.envelope);
        }
        v
    }

    pub fn to_json(&self) -> Value {
        let term = |t: &Term| {
            let mut v = json!({ "relative": t.relative, "how": t.how });
            if let Value::Object(extra) = &t.details {
                for (k, x) in extra {
                    v[k] = x.clone();
                }
            }
            v
        };
        json!({
            "time_integration": term(&self.time_integration),
            "transient": term(&self.transient),
            "contact": term(&self.contact),
            "dominant": self.dominant().map(|(name, _)| name),
            "spatial": self.spatial_json(),
        })
    }
}

/// The error budget of a finished run, without what the run recorded (the time-integration term
/// from the linear prediction, no measured contact term).
pub fn error_budget(spec: &RveSpec, s: &RunSummary) -> ErrorBudget {
    error_budget_with(spec, s, &Measured::none("not recorded"))
}

/// The error budget of a finished run with what it recorded (`measured`).
pub fn error_budget_with(spec: &RveSpec, s: &RunSummary, measured: &Measured) -> ErrorBudget {
    let l = &spec.load;
    let steady = l.method == LoadMethod::Steady;
    let time_integration = if steady {
        Term::new(
            Some(0.0),
            "steady sliding: the history is the exact convolution along the material lines for \
             stresses linear between quadrature points (docs/theory.md §16); no time step",
        )
    } else if let Some(dt) = l.sliding_time_step {
        let linear = spec.time_integration_bias(dt);
        let omega = 2.0 * std::f64::consts::PI * l.velocity / spec.wavelength;
        let prony = spec.linear.prony();
        let (alpha, alpha_narrow) = load_exponent(spec, last_period_fraction(spec, s));
        let spectral = measured.spectrum.as_ref().ok().and_then(|e| {
            let (b, shares) = spectral_bias(&prony, omega, dt, e, alpha)?;
            let (fixed_strain, _) = spectral_bias(&prony, omega, dt, e, 0.0)?;
            Some((b, fixed_strain, shares, e.len()))
        });
        match (spectral, linear) {
            (Some((b, fixed_strain, shares, harmonics)), linear) => Term {
                relative: Some(b),
                how: format!(
                    "predicted from the run's isochoric stress over the last period: the discrete \
                     against the exact branch response of each of its {} harmonics, weighted by the \
                     dissipation it carries ({:.1} % in the fundamental), at Δt = {dt:.4e}, for a \
                     dissipation ∝ Im G* |G*|^(−α) with α = {alpha:.3} = {alpha_narrow:.3} × (1 − \
                     contact fraction) (docs/theory.md §8.1)",
                    harmonics - 1,
                    100.0 * shares.first().copied().unwrap_or(0.0)
                ),
                details: json!({
                    "linear_full_contact": linear.ok(),
                    "dissipation_shares": shares,
                    "load_exponent": alpha,
                    "fixed_strain": fixed_strain,
                }),
            },
            (None, Ok(r)) => Term {
                relative: Some(r),
                how: format!(
                    "predicted for the linear full-contact regime from the discrete complex modulus of \
                     the recursive update at Δt = {dt:.4e} (docs/theory.md §8){}",
                    match &measured.spectrum {
                        Err(why) if why != "not recorded" => {
                            format!("; no stress spectrum of the run: {why}")
                        }
                        _ => String::new(),
                    }
                ),
                details: json!({ "linear_full_contact": r }),
            },
            (None, Err(why)) => Term::new(None, why),
        }
    } else {
        Term::new(None, "no sliding phase")
    };
    let transient = match (steady_estimate(&s.periods), s.periods.last()) {
        _ if steady => Term::new(
            Some(0.0),
            "steady sliding: the periodic state is solved for directly",
        ),
        (Some(e), Some(last)) if last.mean != 0.0 => Term::new(
            Some((e.mu - last.mean) / last.mean),
            format!(
                "Aitken extrapolation of the last three period means (ratio {:.3} per period)",
                e.ratio
            ),
        ),
        _ => Term::new(
            None,
            "the period means do not approach the periodic state geometrically (or fewer than \
             three periods)",
        ),
    };
    let contact = contact_term(spec, s, measured);
    let resolution = contact_resolution(spec, s);
    ErrorBudget {
        time_integration,
        transient,
        contact,
        resolution,
        spatial_bound: under_resolved_bound(s, resolution),
    }
}

/// The mean contact fraction of the last period of sliding (1 when no step was recorded).
fn last_period_fraction(spec: &RveSpec, s: &RunSummary) -> f64 {
    let n = spec.load.steps_per_period;
    let last: Vec<f64> = s
        .steps
        .iter()
        .rev()
        .filter(|r| r.phase == Phase::Sliding)
        .take(n)
        .map(|r| r.contact_fraction)
        .collect();
    if last.is_empty() {
        1.0
    } else {
        last.iter().sum::<f64>() / last.len() as f64
    }
}

/// The exponent `α` of `|G*|` in the dissipation at a prescribed load, `D ∝ Im G* |G*|^{−α}`
/// (docs/theory.md §8.1), interpolated in the contact fraction `f` between full contact, where
/// the surface prescribes the strain (`α = 0`), and a narrow contact, where the load does: a
/// contact strip of half-width `a² ∝ P R/E` (plane strain, or a surface invariant in z) gives
/// `D ∝ (P/E)²`, `α = 2`; a contact spot of radius `a³ ∝ P R/E` (the egg box) `D ∝ (P/E)^{5/3}`,
/// `α = 5/3`. Returns `(α, α_narrow)`.
pub fn load_exponent(spec: &RveSpec, fraction: f64) -> (f64, f64) {
    let narrow = match spec.surface {
        SurfaceShape::EggBox(_) if spec.dim == 3 => 5.0 / 3.0,
        _ => 2.0,
    };
    (narrow * (1.0 - fraction.clamp(0.0, 1.0)), narrow)
}

/// The contact-tolerance term (module docs).
fn contact_term(spec: &RveSpec, s: &RunSummary, measured: &Measured) -> Term {
    let h = spec.surface_drop;
    let absolute = s.final_contact.max_penetration;
    // Relative to the amplitude; a flat surface has none, and the penetration stays absolute.
    let penetration = (h > 0.0 && absolute.is_finite()).then(|| absolute / h);
    let shown = penetration.map_or_else(
        || format!("{absolute:.2e} (absolute: a flat surface has no amplitude)"),
        |r| format!("{r:.2e} of the amplitude"),
    );
    let words = &spec.contact_words;
    match words.enforcement {
        Enforcement::LagrangeMultiplier => Term {
            relative: Some(0.0),
            how: "Lagrange multipliers: the contact conditions are rows of Newton's system, exact \
                  by construction (the remaining largest penetration, at the Newton tolerance, is \
                  max_penetration_over_amplitude)"
                .into(),
            details: json!({
                "max_penetration_over_amplitude": penetration,
                "max_penetration": absolute.is_finite().then_some(absolute),
            }),
        },
        Enforcement::AugmentedLagrangian | Enforcement::Penalty => {
            let period = spec.load.steps_per_period;
            let p = contact_sensitivity::mean_penetration(&measured.contact_trace, period);
            let al = words.enforcement == Enforcement::AugmentedLagrangian;
            Term {
                relative: None,
                how: format!(
                    "{} (final largest penetration {shown}{}): measured \
                     by --error-estimate (the last state continued {})",
                    if al {
                        format!(
                            "augmented Lagrangian at contact.tolerance = {:e}",
                            words.tolerance
                        )
                    } else {
                        format!("penalty {:e}", words.penalty)
                    },
                    p.map(|p| format!(", mean weighted penetration {p:.3e} over the last period"))
                        .unwrap_or_default(),
                    if al {
                        "at a tenth of the tolerance"
                    } else {
                        "at ten times the penalty"
                    }
                ),
                details: json!({
                    "mean_weighted_penetration": p,
                    "max_penetration_over_amplitude": penetration,
                    "max_penetration": absolute.is_finite().then_some(absolute),
                }),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{self, Scene};

    /// The predicted time-integration bias of the resolved `scene` at `dt`.
    fn time_integration_bias(scene: &Scene, dt: f64) -> Result<f64, String> {
        RveSpec::from_scene(scene)
            .expect("resolves")
            .time_integration_bias(dt)
    }

    fn scene(steps_per_period: u32, velocity: f64) -> Scene {
        let text = format!(
            "version = 1\n[geometry]\ndim = 2\nwavelength = 1.0\nheight = 1.0\n\
             [surface]\ntype = \"sinusoid\"\namplitude = 0.01\n\
             [discretization]\ndegree = 2\nelements_per_wavelength = 8\nelements_height = 4\n\
             [material]\ntype = \"viscoelastic\"\nshear_modulus = 1.0\nbulk_modulus = 1000.0\n\
             branches = [{{ modulus = 9.0, relaxation_time = 1.0 }}]\n\
             [contact]\npenalty = 1000.0\n\
             [loading]\npressure = 0.5\nvelocity = {velocity:e}\nsteps_per_period = {steps_per_period}\n"
        );
        Scene::from_str(&text, "budget").expect("scene")
    }

    #[test]
    fn time_integration_bias_reproduces_the_tabulated_predictions() {
        // docs/theory.md §8: G0/G∞ = 10, K/G∞ = 1000; (vτ/λ, N) → predicted bias of μ.
        let table = [
            (1.0, 8, -0.0526),
            (1.0, 16, -0.0130),
            (1.0, 32, -0.0033),
            (0.03, 32, -0.0471),
            (0.03, 64, -0.0120),
        ];
        for (v, n, expected) in table {
            let s = scene(n, v);
            let dt = 1.0 / (v * n as f64);
            let r = time_integration_bias(&s, dt).unwrap();
            assert!(
                (r - expected).abs() < 0.02 * expected.abs(),
                "vτ/λ = {v}, N = {n}: {r} vs {expected}"
            );
        }
    }

    #[test]
    fn the_bias_vanishes_with_the_time_step_at_second_order() {
        let s = scene(16, 0.3);
        let r1 = time_integration_bias(&s, 1e-2).unwrap();
        let r2 = time_integration_bias(&s, 5e-3).unwrap();
        let order = (r1 / r2).abs().log2();
        assert!((order - 2.0).abs() < 0.1, "order {order} ({r1:e}, {r2:e})");
        assert!(time_integration_bias(&s, 1e-9).unwrap().abs() < 1e-12);
    }

    #[test]
    fn an_egg_box_is_predicted_at_its_one_sliding_frequency() {
        // h cos kx cos kz slid along x: both modes cos k(x ± z) are met at ω = kv, the
        // frequency of the sinusoid of the same wavelength.
        let sinusoid = scene(16, 0.3);
        let mut egg_box = scene(16, 0.3);
        egg_box.surface = scene::Surface::EggBox { amplitude: 0.01 };
        for dt in [1e-2, 5e-2, 0.3] {
            let (b, e) = (
                time_integration_bias(&sinusoid, dt).unwrap(),
                time_integration_bias(&egg_box, dt).unwrap(),
            );
            assert!(
                b < 0.0 && (e - b).abs() <= 1e-12 * b.abs(),
                "Δt = {dt}: {e} vs {b}"
            );
        }
    }

    #[test]
    fn elastic_and_flat_scenes_have_no_prediction() {
        let mut s = scene(16, 1.0);
        s.surface = scene::Surface::Flat;
        assert!(time_integration_bias(&s, 0.1).is_err());
        let mut e = scene(16, 1.0);
        e.material = scene::Material::NeoHookean {
            shear_modulus: 1.0,
            bulk_modulus: 10.0,
        };
        assert!(time_integration_bias(&e, 0.1).is_err());
    }
}
