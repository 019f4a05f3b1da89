//! The schema of a scene: its sections as serde types, with their defaults. Alternatives are
//! tagged by a `type` key (`[surface] type = "sinusoid"`, `[material] type = "viscoelastic"`);
//! every section denies unknown keys.

use serde::{Deserialize, Serialize};

use super::temperature::{self, Arrhenius, TemperatureShift, Wlf};

/// The scene format version this program reads.
pub const SCENE_VERSION: u32 = 1;

/// The scene `rubberfric run` uses when none is given.
pub const DEFAULT_SCENE: &str = include_str!("default.toml");

/// A complete scene.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Scene format version; must equal [`SCENE_VERSION`].
    pub version: u32,
    /// Free text shown in outputs.
    #[serde(default)]
    pub title: String,
    #[serde(default)]
    pub units: Units,
    pub geometry: Geometry,
    pub surface: Surface,
    pub discretization: Discretization,
    pub material: Material,
    pub contact: Contact,
    pub loading: Loading,
    #[serde(default)]
    pub solver: Solver,
    #[serde(default)]
    pub output: Output,
    /// The roughness spectrum that `[surface] type = "spectrum"` realizes (the keys of the
    /// roughness section, checked when the RVE is resolved, where the spectrum's type is known).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roughness: Option<toml::Table>,
}

/// Unit labels (informational; the computation is unit-free).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Units {
    #[serde(default = "Units::default_length")]
    pub length: String,
    #[serde(default = "Units::default_stress")]
    pub stress: String,
    #[serde(default = "Units::default_time")]
    pub time: String,
}

impl Units {
    fn default_length() -> String {
        "mm".into()
    }
    fn default_stress() -> String {
        "MPa".into()
    }
    fn default_time() -> String {
        "s".into()
    }
}

impl Default for Units {
    fn default() -> Self {
        Units {
            length: Self::default_length(),
            stress: Self::default_stress(),
            time: Self::default_time(),
        }
    }
}

/// The RVE: `L = periods·λ` long (periodic in x), `H` high; in 3D also `W = width_periods·λ`
/// deep (periodic in z). The rubber occupies `0 ≤ y ≤ H` in the reference configuration, its
/// bottom face touching the crests of the surface.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Spatial dimension: 2 (plane strain) or 3.
    pub dim: u32,
    /// Surface wavelength λ (length).
    pub wavelength: f64,
    /// Number of wavelengths along x.
    #[serde(default = "one")]
    pub periods: u32,
    /// RVE height H (length).
    pub height: f64,
    /// Number of wavelengths along z (3D only).
    #[serde(default = "one")]
    pub width_periods: u32,
}

fn one() -> u32 {
    1
}

/// The rigid surface below the rubber, `y = s(x[, z])`, periodic with the RVE.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Surface {
    /// `s = 0`.
    Flat,
    /// `s = h·cos(2πx/λ + φ)`.
    Sinusoid {
        amplitude: f64,
        #[serde(default)]
        phase: f64,
    },
    /// `s = Σ h_j·cos(2π n_j x/λ + φ_j)` with integer harmonics `n_j ≥ 1`.
    Sum { components: Vec<Harmonic> },
    /// 3D: `s = h·cos(2πx/λ)`, invariant in z.
    Ridges { amplitude: f64 },
    /// 3D: `s = h·cos(2πx/λ)·cos(2πz/λ)`.
    EggBox { amplitude: f64 },
    /// A seeded realization of the `[roughness]` spectrum, periodic over the RVE (a profile in
    /// 2D, an isotropic surface in 3D; docs/theory.md, "Rough surfaces in one RVE").
    Spectrum { seed: u64 },
    /// A measured line scan (the CSV of `[roughness] type = "profile"`) as a periodic cubic
    /// spline; `periodic` states how a record whose ends differ is made periodic.
    Profile {
        file: std::path::PathBuf,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        periodic: Option<PeriodicRule>,
    },
    /// 3D: a grid of heights over one period (rows of constant z) as a periodic bicubic spline.
    HeightMap { file: std::path::PathBuf },
}

/// How a measured profile is made periodic over its record.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PeriodicRule {
    /// Subtract the line through the first and the last sample, then drop the last sample: the
    /// period is `x_{N−1} − x_0`.
    EndLine,
}

/// One term of a sum of sinusoids.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    pub amplitude: f64,
    pub harmonic: u32,
    #[serde(default)]
    pub phase: f64,
}

impl Surface {
    /// Whether the surface varies in z (needs `geometry.dim = 3`).
    pub(super) fn needs_3d(&self) -> bool {
        matches!(
            self,
            Surface::Ridges { .. } | Surface::EggBox { .. } | Surface::HeightMap { .. }
        )
    }

    /// Whether the surface is rough (a realization or data, resolved with the RVE).
    pub fn is_rough(&self) -> bool {
        matches!(
            self,
            Surface::Spectrum { .. } | Surface::Profile { .. } | Surface::HeightMap { .. }
        )
    }

    /// The `type` of the surface in scenes.
    pub(super) fn name(&self) -> &'static str {
        match self {
            Surface::Flat => "flat",
            Surface::Sinusoid { .. } => "sinusoid",
            Surface::Sum { .. } => "sum",
            Surface::Ridges { .. } => "ridges",
            Surface::EggBox { .. } => "egg_box",
            Surface::Spectrum { .. } => "spectrum",
            Surface::Profile { .. } => "profile",
            Surface::HeightMap { .. } => "height_map",
        }
    }
}

/// The NURBS discretization of the RVE.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Discretization {
    /// Polynomial degree p (1..=4), maximal continuity C^{p-1}.
    pub degree: u32,
    /// Elements per wavelength along x (and z in 3D).
    pub elements_per_wavelength: u32,
    /// Elements over the height.
    pub elements_height: u32,
    /// 3D: elements along z over the whole width (default: `elements_per_wavelength ×
    /// width_periods`); a z-invariant surface (ridges) needs only `degree + 1`.
    #[serde(default)]
    pub elements_width: Option<u32>,
    /// Geometric grading toward the contact face: top element height / bottom element height (≥ 1).
    #[serde(default = "unit_grading")]
    pub grading: f64,
    /// Treatment of near-incompressibility.
    #[serde(default)]
    pub locking: Locking,
    /// Knots along x that follow the contact zone (`loading.method = "steady"`, 2D;
    /// docs/theory.md § "Meshes that follow the contact zone"); unset: uniform knots.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adapt: Option<Adapt>,
    /// `adapt = "contact"`: the growth ratio of the element widths away from each contact edge
    /// (default [`Discretization::DEFAULT_ADAPT_RATIO`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adapt_ratio: Option<f64>,
    /// `adapt = "contact"`: the continuity of the basis across the knot on each contact edge
    /// (default `"c0"`, a knot of multiplicity p; `"smooth"`: a simple knot, `C^{p−1}`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edge_continuity: Option<EdgeContinuity>,
}

impl Discretization {
    /// The default growth ratio of `adapt = "contact"`.
    pub const DEFAULT_ADAPT_RATIO: f64 = 1.3;
}

/// How the knots along the sliding direction are placed.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Adapt {
    /// Uniform knots.
    None,
    /// A knot on every contact edge of a pilot solve, the elements graded geometrically toward
    /// the edges, the edges and knots iterated to a fixed point.
    Contact,
}

/// The continuity of the basis across the knot on a contact edge (`adapt = "contact"`).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum EdgeContinuity {
    /// A knot of multiplicity p: displacement and multiplier are only C⁰ across the edge.
    C0,
    /// A simple knot: C^{p−1} across the edge, as everywhere else.
    Smooth,
}

fn unit_grading() -> f64 {
    1.0
}

/// Locking-free options for near-incompressible rubber.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Locking {
    /// Standard displacement formulation.
    None,
    /// F-bar: the volumetric part of F replaced by its element average.
    #[default]
    Fbar,
    /// Mixed displacement–pressure: an independent pressure of degree `p − 1` on the same knot
    /// spans (needs `degree >= 2`; not with `loading.method = "steady"`), docs/theory.md
    /// § "Mixed displacement–pressure formulation".
    Mixed,
}

/// One Maxwell branch of the Prony series.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Branch {
    /// Prony shear modulus G_i (stress).
    pub modulus: f64,
    /// Relaxation time τ_i (time).
    pub relaxation_time: f64,
}

/// The rubber.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Material {
    /// Compressible Neo-Hookean with shear modulus μ and bulk modulus K.
    NeoHookean {
        shear_modulus: f64,
        bulk_modulus: f64,
    },
    /// Finite-strain generalized Maxwell: long-term shear modulus G∞, bulk modulus K, branches;
    /// optionally a temperature with its shift law ([`temperature`](super::temperature)): the relaxation times are
    /// those at `reference_temperature`, multiplied by `a_T` at `temperature`.
    Viscoelastic {
        shear_modulus: f64,
        bulk_modulus: f64,
        branches: Vec<Branch>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        temperature: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reference_temperature: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wlf: Option<Wlf>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        arrhenius: Option<Arrhenius>,
    },
}

impl Material {
    /// Long-term shear modulus G∞.
    pub fn shear_modulus(&self) -> f64 {
        match self {
            Material::NeoHookean { shear_modulus, .. }
            | Material::Viscoelastic { shear_modulus, .. } => *shear_modulus,
        }
    }

    /// Bulk modulus K.
    pub fn bulk_modulus(&self) -> f64 {
        match self {
            Material::NeoHookean { bulk_modulus, .. }
            | Material::Viscoelastic { bulk_modulus, .. } => *bulk_modulus,
        }
    }

    /// Instantaneous shear modulus G0 = G∞ + Σ G_i.
    pub fn instantaneous_shear_modulus(&self) -> f64 {
        match self {
            Material::NeoHookean { shear_modulus, .. } => *shear_modulus,
            Material::Viscoelastic {
                shear_modulus,
                branches,
                ..
            } => shear_modulus + branches.iter().map(|b| b.modulus).sum::<f64>(),
        }
    }

    /// The Prony branches (empty for elastic laws), at the reference temperature.
    pub fn branches(&self) -> &[Branch] {
        match self {
            Material::NeoHookean { .. } => &[],
            Material::Viscoelastic { branches, .. } => branches,
        }
    }

    /// The rubber's temperature with its shift law, checked (`None` without temperature fields);
    /// errors name the field.
    pub fn temperature_shift(&self) -> Result<Option<TemperatureShift>, (String, String)> {
        match self {
            Material::NeoHookean { .. } => Ok(None),
            Material::Viscoelastic {
                temperature,
                reference_temperature,
                wlf,
                arrhenius,
                ..
            } => temperature::resolve(*temperature, *reference_temperature, *wlf, *arrhenius),
        }
    }

    /// The shift factor `a_T` that multiplies every relaxation time (1 without a temperature).
    pub fn shift_factor(&self) -> Result<f64, (String, String)> {
        match self.temperature_shift()? {
            None => Ok(1.0),
            Some(s) => s.factor().map_err(|e| ("material.temperature".into(), e)),
        }
    }

    /// Sets the temperature of a viscoelastic rubber (a sweep's temperature axis); an error for
    /// an elastic one.
    pub fn set_temperature(&mut self, t: f64) -> Result<(), String> {
        match self {
            Material::NeoHookean { .. } => {
                Err("an elastic (neo_hookean) rubber has no temperature".into())
            }
            Material::Viscoelastic { temperature, .. } => {
                *temperature = Some(t);
                Ok(())
            }
        }
    }
}

/// How contact is enforced on the weighted gaps.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Enforcement {
    #[default]
    Penalty,
    AugmentedLagrangian,
    /// Multipliers as unknowns, solved by a semismooth (primal–dual active set) Newton;
    /// `penalty` sets the complementarity parameter `c = penalty·G∞/λ`.
    LagrangeMultiplier,
}

/// Contact between the rubber's bottom face and the rigid surface (frictionless unless `friction`
/// is set).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    #[serde(default)]
    pub enforcement: Enforcement,
    /// Dimensionless penalty: the penalty stiffness is `ε = penalty·G∞/λ` (stress per length).
    pub penalty: f64,
    /// Augmented Lagrangian: with `δ = tolerance·h` (h the surface amplitude, or λ for a flat
    /// surface), Uzawa updates stop when no node penetrates by more than `δ` and no multiplier
    /// would change by more than `ε·δ` in one more update (complementarity). The accuracy of μ
    /// follows δ: on the finite-strain benchmark, tolerance 1e-3 leaves about 0.3 % in μ and 1e-4
    /// about 0.02 %.
    #[serde(default = "Contact::default_tolerance")]
    pub tolerance: f64,
    /// Augmented Lagrangian: maximum Uzawa updates per step.
    #[serde(default = "Contact::default_max_uzawa")]
    pub max_uzawa: u32,
    /// Friction in full sliding with a local law (unset: frictionless), docs/theory.md §17.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionLawSpec>,
    /// The regularization speed of the friction near zero slip, `ε_v`, relative to
    /// `|loading.velocity|` (default 1e-3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_regularization: Option<f64>,
}

/// The local friction law of `contact.friction`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum FrictionLawSpec {
    /// `μ = coefficient`.
    Constant { coefficient: f64 },
    /// `μ(p, v)` from a friction table CSV (the layout `rubberfric table` writes), relative to
    /// the scene file's folder; `outside` the table's range: hold the edge value and count
    /// (`"clamp"`) or stop (`"error"`); `interpolation` between its grid points: bilinear in
    /// `(p, ln v)` (`"linear"`) or monotone cubic in `(ln p, ln v)` of `μ·p`
    /// (`"monotone_cubic"`).
    Table {
        file: std::path::PathBuf,
        #[serde(default)]
        outside: OutsidePolicy,
        #[serde(default, skip_serializing_if = "TableInterpolation::is_linear")]
        interpolation: TableInterpolation,
    },
}

/// How a friction table interpolates between its grid points.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TableInterpolation {
    #[default]
    Linear,
    MonotoneCubic,
}

impl TableInterpolation {
    fn is_linear(&self) -> bool {
        *self == TableInterpolation::Linear
    }
}

/// What a friction table does beyond its grid.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum OutsidePolicy {
    #[default]
    Clamp,
    Error,
}

impl Contact {
    /// `contact.slip_regularization` or its default.
    pub fn slip_regularization(&self) -> f64 {
        self.slip_regularization.unwrap_or(1e-3)
    }
    fn default_tolerance() -> f64 {
        1e-3
    }
    fn default_max_uzawa() -> u32 {
        20
    }
}

/// The load path: nominal pressure ramped in `pressure_steps` and held; then sliding at
/// `velocity` over `sliding_periods` wavelengths in `steps_per_period` steps per wavelength.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Loading {
    /// Nominal pressure p0 (stress) on the top face.
    pub pressure: f64,
    #[serde(default = "Loading::default_pressure_steps")]
    pub pressure_steps: u32,
    /// Duration of the pressure ramp (time); 0 (default) loads the rubber instantaneously, at its
    /// instantaneous modulus.
    #[serde(default)]
    pub hold_time: f64,
    /// Sliding velocity v (length/time).
    pub velocity: f64,
    #[serde(default = "Loading::default_sliding_periods")]
    pub sliding_periods: u32,
    #[serde(default = "Loading::default_steps_per_period")]
    pub steps_per_period: u32,
    /// Steady state: relative change of the period average of μ between consecutive periods.
    #[serde(default = "Loading::default_steady_tolerance")]
    pub steady_tolerance: f64,
    /// Steady state also when the period average of μ changes by at most this much (absolute):
    /// for coefficients near zero, where a relative change never becomes small (unset: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steady_tolerance_absolute: Option<f64>,
    /// Maximum number of successive step halvings after a failed Newton solve.
    #[serde(default = "Loading::default_max_cutbacks")]
    pub max_cutbacks: u32,
    /// How μ is obtained: `"transient"` slides period after period until the period means
    /// settle; `"steady"` solves for the steady sliding state in the frame of the surface
    /// directly (docs/theory.md §16), without time steps.
    #[serde(default)]
    pub method: LoadMethod,
    /// Steady sliding: the number of surface positions across one element the steady state is
    /// solved at; μ is their mean and min/max show the element-passing ripple.
    #[serde(default = "Loading::default_steady_shifts")]
    pub steady_shifts: u32,
}

/// How the sliding state is obtained.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum LoadMethod {
    /// Time stepping: pressure ramp, then sliding period after period.
    #[default]
    Transient,
    /// The periodic steady state in the surface frame, one nonlinear solve (with continuation).
    Steady,
}

impl LoadMethod {
    /// The name in scenes and `result.json`.
    pub fn name(self) -> &'static str {
        match self {
            LoadMethod::Transient => "transient",
            LoadMethod::Steady => "steady",
        }
    }
}

impl Loading {
    fn default_pressure_steps() -> u32 {
        5
    }
    fn default_sliding_periods() -> u32 {
        2
    }
    fn default_steps_per_period() -> u32 {
        32
    }
    fn default_steady_tolerance() -> f64 {
        0.01
    }
    fn default_max_cutbacks() -> u32 {
        6
    }
    fn default_steady_shifts() -> u32 {
        8
    }
}

/// Solver settings; PETSc options given on the command line override `petsc_options`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// PETSc options, e.g. `"-ksp_type preonly -pc_type lu"`.
    #[serde(default)]
    pub petsc_options: String,
    /// Relative residual tolerance of Newton.
    #[serde(default = "Solver::default_rtol")]
    pub rtol: f64,
    /// Absolute residual tolerance of Newton, relative to the force scale `G∞·λ^(dim−1)` (so that
    /// scenes in different units converge alike).
    #[serde(default = "Solver::default_atol")]
    pub atol: f64,
    /// Maximum Newton iterations per step.
    #[serde(default = "Solver::default_max_newton")]
    pub max_newton: u32,
    /// First Newton iterate of a sliding step: `"secant"` extrapolates the last two converged
    /// states in the sliding shift, `"none"` starts from the last converged state.
    #[serde(default)]
    pub predictor: Predictor,
    /// Steady sliding (`loading.method = "steady"`): the Jacobian of its Newton solve (docs/theory.md
    /// §16). Unset: `"line"` in 2D, `"local"` in 3D.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steady_tangent: Option<SteadyTangent>,
    /// Steady sliding with `steady_tangent = "band"`: the relative weight below which the band
    /// drops a partner point of the line coupling (0 keeps the whole line). Unset: 1e-2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steady_band_tolerance: Option<f64>,
}

/// The Jacobian of the steady-sliding Newton solve.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SteadyTangent {
    /// The exact Jacobian, with the history coupling along the material lines (a band of whole
    /// rows of elements), factored: plain Newton.
    Line,
    /// The local tangent (the line inputs held fixed) as the preconditioner of Jacobian-free
    /// Newton–Krylov.
    Local,
    /// The local tangent plus the line coupling within the relaxation lengths (the band of
    /// [`crate::rve::line_tangent`]) as the preconditioner of Jacobian-free Newton–Krylov.
    Band,
}

impl SteadyTangent {
    /// The tangent of a scene of dimension `dim` that does not choose one: the line-coupled
    /// Jacobian in 2D, where its band is narrow and the factorization cheap, the local tangent in
    /// 3D (docs/steady-sliding.md, the line-coupled tangent).
    pub fn default_for(dim: u32) -> SteadyTangent {
        if dim == 2 {
            SteadyTangent::Line
        } else {
            SteadyTangent::Local
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            SteadyTangent::Line => "line",
            SteadyTangent::Local => "local",
            SteadyTangent::Band => "band",
        }
    }
}

/// The first Newton iterate of a sliding step.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Predictor {
    /// The last converged state.
    #[default]
    None,
    /// `u_n + (Δc/Δc_prev)(u_n − u_{n−1})`: linear extrapolation in the sliding shift `c`.
    Secant,
}

impl Solver {
    fn default_rtol() -> f64 {
        1e-9
    }
    fn default_atol() -> f64 {
        1e-10
    }
    fn default_max_newton() -> u32 {
        25
    }
}

impl Default for Solver {
    fn default() -> Self {
        Solver {
            petsc_options: String::new(),
            rtol: Self::default_rtol(),
            atol: Self::default_atol(),
            max_newton: Self::default_max_newton(),
            predictor: Predictor::default(),
            steady_tangent: None,
            steady_band_tolerance: None,
        }
    }
}

/// What is written besides `result.json` and `timeseries.csv`.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Write a VTK snapshot every this many steps (0: none).
    #[serde(default)]
    pub vtk_every: u32,
    /// Skip the plots.
    #[serde(default)]
    pub no_plots: bool,
    /// Samples per face element and direction of the contact measures on the deformed face
    /// (`contact.fraction`, `contact_profile.csv`; docs/theory.md §13); unset: 8.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub face_samples: Option<u32>,
    /// Also write `contact_face.csv`: every sample of the deformed contact face at the final
    /// state (the whole face in 3D, not only the middle line of `contact_profile.csv`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub contact_face: bool,
}

impl Output {
    /// Samples per face element and direction when `face_samples` is unset.
    pub const DEFAULT_FACE_SAMPLES: u32 = 8;

    /// `face_samples`, resolved.
    pub fn face_samples(&self) -> u32 {
        self.face_samples.unwrap_or(Self::DEFAULT_FACE_SAMPLES)
    }
}
