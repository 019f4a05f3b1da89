//! The resolved RVE description: everything the solver needs, derived from a scene once.
//!
//! A [`Scene`] is plain input data; [`RveSpec::from_scene`] turns it into physics objects and
//! numbers that no later stage re-derives (docs/theory.md §10–§12):
//!
//! - geometry `L = periods·λ`, `H`, `W = width_periods·λ`, the top area `A_top` (forces per unit
//!   depth in 2D), the element counts and the geometric grading
//!   `r = grading^(1/(n_y − 1))` between neighbouring element rows;
//! - the rubber law and the locking treatment;
//! - the rigid surface in its own frame and its drop `s_max` (its crests touch the undeformed face);
//! - contact: the penalty stiffness `ε = penalty·G∞/λ`, the gap scale `h_s` (largest surface height,
//!   or `λ` for a flat surface) and the augmented-Lagrangian gap tolerance `δ = tolerance·h_s`;
//! - Newton tolerances, with `atol` scaled by the force scale `G∞·λ^(dim−1)`;
//! - the load path ([`LoadPath`]) and the first-contact margin of the initial iterate;
//! - warnings about the discretization (curvature resolution, time step against the element
//!   passing period), which `validate`, `scene --resolve` and `run` print alike.

use serde::Serialize;

use crate::contact::{ContactParams, EggBox, Flat, Ridges, Sinusoid, SinusoidSum, SurfaceShape};
use crate::contact::{Friction, FrictionLaw, Outside};
use crate::iga::Grading;
use crate::material::prony::plane_strain_modulus;
use crate::material::{
    MaterialLaw, NeoHookean, NeoHookeanParams, Viscoelastic, ViscoelasticParams,
};
use crate::mechanics::Locking;
pub use crate::scene::LoadMethod;
pub use crate::scene::SteadyTangent;

/// The band's default relative weight below which a partner of the line coupling is dropped
/// (`solver.steady_band_tolerance`; docs/steady-sliding.md, the band).
pub const STEADY_BAND_TOLERANCE: f64 = 1e-2;
use crate::scene::{self, Scene};

/// An error while resolving a scene into an RVE, naming what was wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecError(pub String);

impl std::fmt::Display for SpecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SpecError {}

/// Newton tolerances in absolute units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NewtonTolerances {
    /// `atol·G∞·λ^(dim−1)` (a force).
    pub absolute: f64,
    pub relative: f64,
    pub max_iterations: usize,
}

/// The contact settings as a scene words them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactWords {
    /// `contact.enforcement`.
    pub enforcement: scene::Enforcement,
    /// `contact.penalty` (dimensionless, times `G∞/λ`).
    pub penalty: f64,
    /// `contact.tolerance` (relative to the gap scale).
    pub tolerance: f64,
}

/// Small-deformation predictions for a single sinusoid: the full-contact pressure
/// `k h |E*(k v)|/2` (Westergaard `π E* h/λ` at `v = 0`) and, in full contact in plane strain,
/// `μ = (k h)² Im E*(k v)/(4 p0)`, also in 3D for a surface invariant in z (a sinusoid, ridges
/// or a sum), whose field is the plane-strain one; `None` for other surfaces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Analytic {
    pub full_contact_pressure: Option<f64>,
    pub mu_linear: Option<f64>,
}

/// The load path of a run: pressure ramp, then sliding.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LoadPath {
    /// Nominal pressure `p0`.
    pub pressure: f64,
    pub pressure_steps: usize,
    /// Duration of the pressure ramp.
    pub hold_time: f64,
    /// Sliding velocity `v` (0: no sliding phase).
    pub velocity: f64,
    pub sliding_periods: usize,
    pub steps_per_period: usize,
    pub steady_tolerance: f64,
    /// Absolute change of the period average of μ that also counts as steady.
    pub steady_tolerance_absolute: Option<f64>,
    pub max_cutbacks: usize,
    /// The sliding time step `λ/(v·steps_per_period)` (`None` without sliding).
    pub sliding_time_step: Option<f64>,
    /// Shortest relaxation time of the rubber (`None` for elastic rubber).
    pub shortest_relaxation_time: Option<f64>,
    /// Time stepping or the steady state solved directly.
    pub method: LoadMethod,
    /// Steady sliding: surface positions across one element.
    pub steady_shifts: usize,
}

/// The resolved RVE.
#[derive(Clone, Debug)]
pub struct RveSpec {
    pub dim: usize,
    pub wavelength: f64,
    /// `L = periods·λ`.
    pub length: f64,
    pub height: f64,
    /// 3D: `W = width_periods·λ`.
    pub width: Option<f64>,
    /// Area of the top face (its length in 2D).
    pub top_area: f64,
    pub degree: usize,
    /// Elements along x, y (and z).
    pub elements: Vec<usize>,
    pub grading: Grading,
    /// Spacing of the breakpoints along x and z ([`Grading::Uniform`], or the breakpoints of a
    /// mesh adapted to the contact zone, [`crate::rve::adapt`]).
    pub lateral_grading: [Grading; 2],
    /// `discretization.adapt = "contact"`: the growth ratio of the element widths away from the
    /// contact edges (`None`: the knots stay where `lateral_grading` puts them).
    pub contact_adaptation: Option<f64>,
    /// With `contact_adaptation`: whether the knot on each contact edge is repeated to
    /// multiplicity p (C⁰ across the edge) or stays simple (`C^{p−1}`).
    pub edge_continuity: crate::rve::adapt::EdgeContinuity,
    pub locking: Locking,
    pub material: MaterialLaw,
    /// The rigid surface in its own frame.
    pub surface: SurfaceShape,
    /// `s_max`: the surface is lowered by this, so its crests touch the undeformed face.
    pub surface_drop: f64,
    /// Gap scale `h_s`.
    pub gap_scale: f64,
    /// Enforcement with `ε` and `δ`, and the Uzawa bound.
    pub contact: ContactParams,
    /// Friction on the contact face (`None`: frictionless).
    pub friction: Option<Friction>,
    pub newton: NewtonTolerances,
    /// First iterate of a sliding step.
    pub predictor: scene::Predictor,
    /// Steady sliding: the Jacobian of the Newton solve (`solver.steady_tangent`, resolved).
    pub steady_tangent: scene::SteadyTangent,
    /// Steady sliding with the band: the relative weight below which a partner is dropped
    /// (`solver.steady_band_tolerance`, resolved).
    pub steady_band_tolerance: f64,
    /// The pressure scale `G∞` (units of the contact multiplier unknowns).
    pub pressure_scale: f64,
    pub load: LoadPath,
    /// First iterate: the rigid translation that puts the most penetrated node this far into
    /// contact, `2·p0/(n_p·ε) + 10⁻³·s_max` (twice the penalty penetration of the first load step;
    /// for Lagrange multipliers the first term is at most `0.05·h_s`).
    pub first_contact_margin: f64,
    /// The curvature warning, if the contact-face elements are too coarse for the surface.
    pub curvature_warning: Option<String>,
    /// Samples per face element and direction of the contact measures (`output.face_samples`).
    pub face_samples: usize,
    /// Every warning about the discretization.
    pub warnings: Vec<String>,
    /// What the reports echo of the scene: its title, units, outputs and solver options.
    pub title: String,
    pub units: scene::Units,
    pub output: scene::Output,
    pub petsc_options: String,
    /// The contact settings as the scene words them (`contact.penalty`, `contact.tolerance`),
    /// for the error budget's explanations.
    pub contact_words: ContactWords,
    /// The force scale `G∞·λ^(dim−1)` (docs/theory.md §10).
    pub force_scale: f64,
    /// The dimensionless groups of the scene (docs/theory.md §14).
    pub groups: Vec<(&'static str, f64)>,
    /// The estimated size of the discrete problem.
    pub size: scene::SizeEstimate,
    /// The small-strain (Prony) parameters of the rubber at its temperature (NaN relaxation
    /// times where the temperature fields do not validate: no prediction is made from them).
    pub linear: ViscoelasticParams,
    /// The wavenumbers along the sliding direction with their weights in the linear
    /// full-contact dissipation ([`sliding_excitation`]; `None` for a flat surface).
    pub excitation: Option<Vec<(f64, f64)>>,
    /// Small-deformation predictions for a single sinusoid (docs/theory.md §3).
    pub analytic: Analytic,
    /// A rough surface's statistics and resolution (`None` for the analytic surfaces).
    pub rough: Option<super::rough::RoughInfo>,
    /// The scene with every default filled in, as `scene --resolve` prints it under `scene`.
    pub resolved_scene: serde_json::Value,
}

/// The friction of a scene: the law (a table read from its file) and the
/// regularization speed `ε_v = slip_regularization·|v|`.
pub fn friction_of(scene: &Scene) -> Result<Option<Friction>, SpecError> {
    let law = match &scene.contact.friction {
        None => return Ok(None),
        Some(scene::FrictionLawSpec::Constant { coefficient }) => {
            FrictionLaw::Constant { mu: *coefficient }
        }
        Some(scene::FrictionLawSpec::Table {
            file,
            outside,
            interpolation,
        }) => FrictionLaw::Table {
            table: read_table(file, *interpolation)?,
            outside: match outside {
                scene::OutsidePolicy::Clamp => Outside::Clamp,
                scene::OutsidePolicy::Error => Outside::Error,
            },
            source: file.display().to_string(),
        },
    };
    Ok(Some(Friction {
        law,
        regularization: scene.contact.slip_regularization() * scene.loading.velocity.abs(),
    }))
}

/// The friction table in `file` (read when the spec is built, i.e. once per run).
fn read_table(
    file: &std::path::Path,
    interpolation: scene::TableInterpolation,
) -> Result<std::sync::Arc<crate::contact::table::FrictionTable>, SpecError> {
    use crate::contact::table::{FrictionTable, Interpolation};
    let rule = match interpolation {
        scene::TableInterpolation::Linear => Interpolation::Linear,
        scene::TableInterpolation::MonotoneCubic => Interpolation::MonotoneCubic,
    };
    FrictionTable::read(file)
        .and_then(|t| {
            t.with_interpolation(rule)
                .map_err(|e| format!("{}: {e}", file.display()))
        })
        .map(std::sync::Arc::new)
        .map_err(|e| SpecError(format!("contact.friction: {e}")))
}

fn err<E: std::fmt::Display>(what: &str) -> impl Fn(E) -> SpecError + '_ {
    move |e| SpecError(format!("{what}: {e}"))
}

/// The rigid surface of a scene in its own frame (before the sliding shift).
pub fn surface_of(scene: &Scene) -> Result<SurfaceShape, SpecError> {
    if let Some(rough) = super::rough::surface_of(scene).map_err(|e| SpecError(e.0))? {
        return Ok(rough);
    }
    let lambda = scene.geometry.wavelength;
    let e = |x: crate::contact::ParameterError| SpecError(format!("surface: {x}"));
    Ok(match &scene.surface {
        scene::Surface::Flat => SurfaceShape::Flat(Flat::new(0.0).map_err(e)?),
        scene::Surface::Sinusoid { amplitude, phase } => {
            SurfaceShape::Sinusoid(Sinusoid::new(*amplitude, lambda, *phase).map_err(e)?)
        }
        scene::Surface::Sum { components } => {
            let terms = components
                .iter()
                .map(|c| Sinusoid::new(c.amplitude, lambda / c.harmonic as f64, c.phase))
                .collect::<Result<Vec<_>, _>>()
                .map_err(e)?;
            SurfaceShape::Sum(SinusoidSum::new(terms).map_err(e)?)
        }
        scene::Surface::Ridges { amplitude } => {
            SurfaceShape::Ridges(Ridges::new(*amplitude, lambda, 0.0).map_err(e)?)
        }
        scene::Surface::EggBox { amplitude } => {
            SurfaceShape::EggBox(EggBox::new(*amplitude, lambda, lambda).map_err(e)?)
        }
        scene::Surface::Spectrum { .. }
        | scene::Surface::Profile { .. }
        | scene::Surface::HeightMap { .. } => unreachable!("rough surfaces are resolved above"),
    })
}

/// The rubber law of a scene.
pub fn material_of(scene: &Scene) -> Result<MaterialLaw, SpecError> {
    let e = |x: &dyn std::fmt::Display| SpecError(format!("material: {x}"));
    Ok(match &scene.material {
        scene::Material::NeoHookean {
            shear_modulus,
            bulk_modulus,
        } => MaterialLaw::NeoHookean(
            NeoHookean::new(NeoHookeanParams {
                shear_modulus: *shear_modulus,
                bulk_modulus: *bulk_modulus,
            })
            .map_err(|x| e(&x))?,
        ),
        scene::Material::Viscoelastic { .. } => MaterialLaw::Viscoelastic(
            Viscoelastic::new(viscoelastic_params(scene)?).map_err(|x| e(&x))?,
        ),
    })
}

/// The small-strain (Prony) parameters of the scene's rubber at its temperature: every
/// relaxation time is the scene's `τ_i` (at `reference_temperature`) times the shift factor `a_T`
/// of `temperature` (docs/theory.md §21; `a_T = 1` without a temperature). The physics code sees
/// only the shifted times.
pub fn viscoelastic_params(scene: &Scene) -> Result<ViscoelasticParams, SpecError> {
    let a_t = scene
        .material
        .shift_factor()
        .map_err(|(field, msg)| SpecError(format!("{field}: {msg}")))?;
    Ok(shifted_params(scene, a_t))
}

fn shifted_params(scene: &Scene, a_t: f64) -> ViscoelasticParams {
    ViscoelasticParams::of_scene_material_at(&scene.material, a_t)
}

/// A warning when the contact-face elements are too coarse for the surface's curvature
/// ([`Scene::curvature_resolution`] above 0.5; docs/theory.md §11).
pub fn curvature_warning(scene: &Scene) -> Option<String> {
    let r = scene.curvature_resolution();
    (r > 0.5).then(|| {
        format!(
            "the contact-face elements (λ/{} = {:.3e}) are {r:.2} of the smallest radius of curvature of the surface \
             ({:.3e}): the rubber face cannot follow the valleys and Newton may stall; use \
             discretization.elements_per_wavelength ≥ {}",
            scene.discretization.elements_per_wavelength,
            scene.geometry.wavelength / scene.discretization.elements_per_wavelength as f64,
            1.0 / scene.surface.max_curvature(scene.geometry.wavelength),
            scene.elements_for_curvature()
        )
    })
}

impl RveSpec {
    /// Resolves a (validated) scene.
    pub fn from_scene(scene: &Scene) -> Result<RveSpec, SpecError> {
        let g = &scene.geometry;
        let d = &scene.discretization;
        let dim = g.dim as usize;
        let lambda = g.wavelength;
        let length = lambda * g.periods as f64;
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
        let (width, elements) = if dim == 2 {
            (None, vec![nx, ny])
        } else {
            let width = lambda * g.width_periods as f64;
            let nz = d
                .elements_width
                .unwrap_or(d.elements_per_wavelength * g.width_periods)
                as usize;
            (Some(width), vec![nx, ny, nz])
        };
        let locking = match d.locking {
            scene::Locking::None => Locking::None,
            scene::Locking::Fbar => Locking::FBar,
            scene::Locking::Mixed => {
                if d.degree < 2 {
                    return Err(SpecError(format!(
                        "discretization.locking = \"mixed\" needs discretization.degree >= 2 (the \
                         pressure has degree p - 1), got degree = {}",
                        d.degree
                    )));
                }
                if scene.loading.method == LoadMethod::Steady {
                    return Err(SpecError(
                        "discretization.locking = \"mixed\" is not available with loading.method = \
                         \"steady\" (the steady material lines carry no pressure unknowns); use \
                         locking = \"fbar\" or loading.method = \"transient\""
                            .into(),
                    ));
                }
                Locking::Mixed
            }
        };

        let surface = surface_of(scene)?;
        let rough = surface
            .rough_statistics()
            .map(|st| super::rough::info(scene, &surface, st));
        if let Some(r) = &rough {
            super::rough::check(scene, r).map_err(|e| SpecError(e.0))?;
        }
        let eps = scene.penalty_stiffness();
        // A rough surface's gap scale and drop are its realization's largest height.
        let gap_scale = rough
            .as_ref()
            .map_or(scene.gap_scale(), |r| r.max_height.max(f64::MIN_POSITIVE));
        let mut contact = match scene.contact.enforcement {
            scene::Enforcement::Penalty => ContactParams::penalty(eps),
            scene::Enforcement::AugmentedLagrangian => {
                ContactParams::augmented_lagrangian(eps, scene.contact.tolerance * gap_scale)
            }
            // The gap tolerance is unused by the exact constraint; it is the tolerance that a
            // comparison solver with Uzawa updates (the FEniCSx reference) applies.
            scene::Enforcement::LagrangeMultiplier => ContactParams {
                gap_tolerance: scene.contact.tolerance * gap_scale,
                ..ContactParams::lagrange_multiplier(eps)
            },
        };
        contact.max_uzawa_iterations = scene.contact.max_uzawa as usize;
        contact.validate().map_err(err("contact"))?;

        let l = &scene.loading;
        let tau_min = linear_params(scene)
            .relaxation_times
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let load = LoadPath {
            pressure: l.pressure,
            pressure_steps: l.pressure_steps as usize,
            hold_time: l.hold_time,
            velocity: l.velocity,
            sliding_periods: l.sliding_periods as usize,
            steps_per_period: l.steps_per_period as usize,
            steady_tolerance: l.steady_tolerance,
            steady_tolerance_absolute: l.steady_tolerance_absolute,
            max_cutbacks: l.max_cutbacks as usize,
            sliding_time_step: scene.sliding_time_step(l.steps_per_period),
            shortest_relaxation_time: tau_min.is_finite().then_some(tau_min),
            method: l.method,
            steady_shifts: l.steady_shifts as usize,
        };
        let first = l.pressure / l.pressure_steps as f64;
        let surface_drop = rough
            .as_ref()
            .map_or(scene.surface.max_height(), |r| r.max_height);

        let curvature = curvature_warning(scene);
        let mut warnings: Vec<String> = curvature.iter().cloned().collect();
        if let Some(r) = &rough {
            warnings.extend(super::rough::warnings(scene, r));
        }
        warnings.extend(scene.plausibility_warnings());
        let elements_per_wavelength = d.elements_per_wavelength;
        let transient = l.method == crate::scene::LoadMethod::Transient;
        let linear = linear_params(scene);
        let excitation = sliding_excitation(scene);
        if let (true, Some(dt)) = (transient, load.sliding_time_step) {
            if let Ok(bias) = bias_of(&linear, excitation.as_deref(), l.velocity, dt) {
                if bias.abs() > 0.01 {
                    // The bias falls as Δt²: N·√(|bias|/0.5 %) steps keep it below 0.5 %.
                    let needed = (l.steps_per_period as f64 * (bias.abs() / 0.005).sqrt()).ceil();
                    warnings.push(format!(
                        "loading.steps_per_period = {}: the recursive update of the viscous history at \
                         Δt = {dt:.3e} biases μ by about {:+.1} % (linear full-contact prediction, \
                         docs/theory.md §8{}); about {needed} steps per period keep it below 0.5 %",
                        l.steps_per_period,
                        100.0 * bias,
                        if dt > 0.5 * tau_min {
                            ", pessimistic where Δt exceeds half the shortest relaxation time"
                        } else {
                            ""
                        }
                    ));
                }
            }
        }
        if transient && l.velocity > 0.0 && l.steps_per_period < 2 * elements_per_wavelength {
            warnings.push(format!(
                "loading.steps_per_period = {} < 2 × elements_per_wavelength = {}: the contact force \
                 ripples with the element passing period, and fewer than two samples per ripple bias the period mean",
                l.steps_per_period,
                2 * elements_per_wavelength
            ));
        }

        let local_tangent = scene
            .solver
            .steady_tangent
            .unwrap_or(scene::SteadyTangent::default_for(g.dim))
            != scene::SteadyTangent::Line;
        if !transient && local_tangent {
            let words: Vec<&str> = scene.solver.petsc_options.split_whitespace().collect();
            if words.windows(2).any(|w| w == ["-ksp_type", "preonly"]) {
                warnings.push(
                    "solver.petsc_options: -ksp_type preonly with loading.method = \"steady\": the \
                     steady solve is Jacobian-free (-snes_mf_operator) and its local tangent omits the \
                     coupling along the material lines, so one factorization per step is not a \
                     Newton step; leave -ksp_type out (GMRES) unless the continuation is known to \
                     converge with it"
                        .to_string(),
                );
            }
        }
        let force_scale = scene.force_scale();
        let mut resolved_scene = serde_json::to_value(scene).map_err(err("scene"))?;
        if dim == 3 {
            resolved_scene["discretization"]["elements_width"] = serde_json::json!(elements[2]);
        }
        Ok(RveSpec {
            dim,
            wavelength: lambda,
            length,
            height: g.height,
            width,
            top_area: scene.top_area(),
            degree: d.degree as usize,
            elements,
            grading,
            lateral_grading: [Grading::Uniform, Grading::Uniform],
            contact_adaptation: match d.adapt {
                Some(scene::Adapt::Contact) => Some(
                    d.adapt_ratio
                        .unwrap_or(scene::Discretization::DEFAULT_ADAPT_RATIO),
                ),
                Some(scene::Adapt::None) | None => None,
            },
            edge_continuity: match d.edge_continuity {
                Some(scene::EdgeContinuity::Smooth) => crate::rve::adapt::EdgeContinuity::Smooth,
                Some(scene::EdgeContinuity::C0) | None => crate::rve::adapt::EdgeContinuity::C0,
            },
            locking,
            material: material_of(scene)?,
            analytic: analytic_with(scene, &linear, &surface),
            surface,
            surface_drop,
            gap_scale,
            contact,
            friction: friction_of(scene)?,
            newton: NewtonTolerances {
                absolute: scene.solver.atol * force_scale,
                relative: scene.solver.rtol,
                max_iterations: scene.solver.max_newton as usize,
            },
            predictor: scene.solver.predictor,
            steady_tangent: scene
                .solver
                .steady_tangent
                .unwrap_or(scene::SteadyTangent::default_for(g.dim)),
            steady_band_tolerance: scene
                .solver
                .steady_band_tolerance
                .unwrap_or(STEADY_BAND_TOLERANCE),
            pressure_scale: scene.material.shear_modulus(),
            load,
            first_contact_margin: if contact.enforcement.is_lagrange_multiplier() {
                // Any penetration activates a node; c only scales the prediction.
                (2.0 * first / eps).min(0.05 * gap_scale) + 1e-3 * surface_drop
            } else {
                2.0 * first / eps + 1e-3 * surface_drop
            },
            curvature_warning: curvature,
            face_samples: scene.output.face_samples() as usize,
            warnings,
            title: scene.title.clone(),
            units: scene.units.clone(),
            output: scene.output.clone(),
            petsc_options: scene.solver.petsc_options.clone(),
            contact_words: ContactWords {
                enforcement: scene.contact.enforcement,
                penalty: scene.contact.penalty,
                tolerance: scene.contact.tolerance,
            },
            force_scale: scene.force_scale(),
            groups: scene.dimensionless_groups(),
            size: scene.size_estimate(),
            rough,
            linear,
            excitation,
            resolved_scene,
        })
    }

    /// The penalty stiffness `ε`.
    pub fn penalty_stiffness(&self) -> f64 {
        self.contact.enforcement.penalty()
    }

    /// Whether contact is enforced by the augmented Lagrangian (with Uzawa updates).
    pub fn is_augmented_lagrangian(&self) -> bool {
        matches!(
            self.contact.enforcement,
            crate::contact::Enforcement::AugmentedLagrangian { .. }
        )
    }
}

impl RveSpec {
    /// The resolved scene as JSON (`rubberfric scene --resolve`, and `scene` in `result.json`):
    /// the scene with every default filled in, the derived values and the warnings; `file`
    /// names where the scene came from.
    pub fn resolved_json(&self, file: &str) -> serde_json::Value {
        let dimensionless: serde_json::Map<String, serde_json::Value> = self
            .groups
            .iter()
            .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
            .collect();
        let grading_ratio = match self.grading {
            Grading::Geometric { ratio } => ratio,
            _ => 1.0,
        };
        serde_json::json!({
            "format": "rubberfric resolved scene",
            "version": scene::SCENE_VERSION,
            "file": file,
            "scene": self.resolved_scene,
            "derived": {
                "length": self.length,
                "width": self.width,
                "top_area": self.top_area,
                "elements": self.elements,
                "element_height_ratio": grading_ratio,
                "penalty_stiffness": self.penalty_stiffness(),
                "gap_scale": self.gap_scale,
                "gap_tolerance": (self.is_augmented_lagrangian()
                    || self.contact.enforcement.is_lagrange_multiplier())
                    .then_some(self.contact.gap_tolerance),
                "force_scale": self.force_scale,
                "absolute_atol": self.newton.absolute,
                "surface_drop": self.surface_drop,
                "sliding_time_step": self.load.sliding_time_step,
                "first_contact_margin": self.first_contact_margin,
                "rough_surface": self.rough,
                "dimensionless": dimensionless,
            },
            "warnings": self.warnings,
        })
    }

    /// The predicted relative time-integration bias of μ at sliding time step `dt` (linear
    /// full-contact regime, docs/theory.md §8):
    /// `Σ_j w_j Im E*[G*_Δt](k_j v) / Σ_j w_j Im E*[G*](k_j v) − 1` over the surface's excitation
    /// `(k_j, w_j)` (`w_j = (k_j h_j)²`; one frequency for the egg box), or why there is none.
    pub fn time_integration_bias(&self, dt: f64) -> Result<f64, String> {
        bias_of(
            &self.linear,
            self.excitation.as_deref(),
            self.load.velocity,
            dt,
        )
    }

    /// Elements along x per wavelength (`discretization.elements_per_wavelength`).
    pub fn elements_per_wavelength(&self) -> usize {
        (self.elements[0] as f64 * self.wavelength / self.length).round() as usize
    }

    /// The sliding time step `λ/(v N)` at `n` steps per period (`None` without sliding).
    pub fn time_step_for(&self, n: u64) -> Option<f64> {
        crate::scene::sliding_time_step(self.wavelength, self.load.velocity, n)
    }
}

/// The resolved scene as JSON ([`RveSpec::resolved_json`]).
pub fn resolved_scene_json(scene: &Scene, file: &str) -> Result<serde_json::Value, SpecError> {
    Ok(RveSpec::from_scene(scene)?.resolved_json(file))
}

/// The small-deformation predictions of a scene ([`Analytic`]).
pub fn analytic(scene: &Scene) -> Analytic {
    match surface_of(scene) {
        Ok(surface) => analytic_with(scene, &linear_params(scene), &surface),
        Err(_) => Analytic::default(),
    }
}

/// [`analytic`] with the scene's rubber `params` and its resolved `surface`. A profile of
/// several harmonics `(k_i, h_i)` (a sum, or a spectrum's realization in 2D) adds their
/// contributions: `μ = Σ (k_i h_i)² Im E*(k_i v)/(4 p0)`, with the full-contact pressure bounded
/// by `Σ k_i h_i |E*(k_i v)|/2` (each harmonic's pressure amplitude; their sum is sufficient
/// for full contact, and exact for one sinusoid); docs/theory.md §5.
fn analytic_with(scene: &Scene, params: &ViscoelasticParams, surface: &SurfaceShape) -> Analytic {
    use crate::material::prony::{linear_full_contact_mu, linear_full_contact_pressure};
    let k = 2.0 * std::f64::consts::PI / scene.geometry.wavelength;
    let harmonics: Vec<(f64, f64)> = match (&scene.surface, surface) {
        (scene::Surface::Sinusoid { amplitude, .. }, _)
        | (scene::Surface::Ridges { amplitude }, _) => vec![(k, *amplitude)],
        (scene::Surface::Sum { .. }, SurfaceShape::Sum(sum)) => sum
            .terms()
            .iter()
            .map(|t| (t.wavenumber(), t.amplitude()))
            .collect(),
        (scene::Surface::Spectrum { .. }, SurfaceShape::Fourier(f)) if scene.geometry.dim == 2 => f
            .modes()
            .iter()
            .map(|m| (m.wavevector[0], m.amplitude))
            .collect(),
        _ => return Analytic::default(),
    };
    let v = scene.loading.velocity;
    let p_full: f64 = harmonics
        .iter()
        .map(|&(k, h)| linear_full_contact_pressure(params, k, h, v))
        .sum();
    let p0 = scene.loading.pressure;
    // The harmonics above are those of surfaces invariant in z (in 3D too: the field is the
    // plane-strain one, docs/theory.md §5).
    let mu = (p0 >= p_full).then(|| {
        harmonics
            .iter()
            .map(|&(k, h)| linear_full_contact_mu(params, k, h, p0, v))
            .sum()
    });
    Analytic {
        full_contact_pressure: Some(p_full),
        mu_linear: mu,
    }
}

/// The small-strain parameters of the scene's rubber ([`viscoelastic_params`]; for a scene whose
/// temperature fields do not validate the relaxation times are NaN, so that no prediction is
/// made from them).
pub fn linear_params(scene: &Scene) -> ViscoelasticParams {
    material_linear_params(&scene.material)
}

/// The small-strain parameters of a `[material]` section, its relaxation times shifted to its
/// temperature (NaN where the temperature fields do not validate, as [`linear_params`]).
pub fn material_linear_params(material: &scene::Material) -> ViscoelasticParams {
    ViscoelasticParams::of_scene_material(material)
}

/// The harmonics `(k_j, h_j)` of a surface invariant in z (a spectrum's realization in 2D
/// included; `None` otherwise).
pub fn surface_harmonics(scene: &Scene) -> Option<Vec<(f64, f64)>> {
    let k = 2.0 * std::f64::consts::PI / scene.geometry.wavelength;
    match &scene.surface {
        scene::Surface::Sinusoid { amplitude, .. } | scene::Surface::Ridges { amplitude } => {
            Some(vec![(k, *amplitude)])
        }
        scene::Surface::Sum { components } => Some(
            components
                .iter()
                .map(|c| (k * c.harmonic as f64, c.amplitude))
                .collect(),
        ),
        scene::Surface::Spectrum { .. } if scene.geometry.dim == 2 => match surface_of(scene) {
            Ok(SurfaceShape::Fourier(f)) => Some(
                f.modes()
                    .iter()
                    .map(|m| (m.wavevector[0], m.amplitude))
                    .collect(),
            ),
            _ => None,
        },
        scene::Surface::Flat
        | scene::Surface::EggBox { .. }
        | scene::Surface::Spectrum { .. }
        | scene::Surface::Profile { .. }
        | scene::Surface::HeightMap { .. } => None,
    }
}

/// The wavenumbers along the sliding direction `k_j` with which the surface excites the rubber,
/// each with its weight in the linear full-contact dissipation: `(k_j h_j)²` for a surface
/// invariant in z; for the egg box `h cos kx cos kz` its two modes `cos k(x ± z)` share the one
/// wavenumber `k` along x, so every material point sees the one frequency `kv` and the weight
/// cancels from the ratio of [`time_integration_bias`]. `None` for a flat surface.
fn sliding_excitation(scene: &Scene) -> Option<Vec<(f64, f64)>> {
    match scene.surface {
        scene::Surface::EggBox { .. } => Some(vec![(
            2.0 * std::f64::consts::PI / scene.geometry.wavelength,
            1.0,
        )]),
        _ => surface_harmonics(scene).map(|harmonics| {
            harmonics
                .into_iter()
                .map(|(k, h)| (k, (k * h) * (k * h)))
                .collect()
        }),
    }
}

/// The time-integration bias of rubber `params` under the sliding `excitation` at velocity `v`
/// and time step `dt` ([`RveSpec::time_integration_bias`]).
fn bias_of(
    params: &ViscoelasticParams,
    excitation: Option<&[(f64, f64)]>,
    v: f64,
    dt: f64,
) -> Result<f64, String> {
    if params.prony_moduli.is_empty() {
        return Err("elastic rubber: no history to integrate".into());
    }
    let Some(excitation) = excitation else {
        return Err(
            "no linear prediction for a flat surface: it does not excite the rubber".into(),
        );
    };
    let prony = params.prony();
    let (mut exact, mut discrete) = (0.0, 0.0);
    for &(k, w) in excitation {
        let omega = k * v;
        exact += w * plane_strain_modulus(prony.complex_modulus(omega), params.bulk_modulus).im;
        discrete += w * plane_strain_modulus(
            prony.discrete_complex_modulus(omega, dt),
            params.bulk_modulus,
        )
        .im;
    }
    if !(exact.abs() > 0.0 && discrete.is_finite()) {
        return Err("the linear loss modulus vanishes at this velocity".into());
    }
    Ok(discrete / exact - 1.0)
}
