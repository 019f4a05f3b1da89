//! Rough surfaces resolved with the RVE: the realization of `[surface] type = "spectrum"`, the
//! splines of `"profile"` and `"height_map"`, their statistics, and the checks that the mesh
//! resolves them (docs/theory.md, "Rough surfaces in one RVE").
//!
//! The checks, as warnings that `validate`, `scene --resolve` and `run` print:
//!
//! - elements per shortest wavelength `λ_min` along x (and z): at least [`ELEMENTS_PER_SHORTEST`];
//! - the contact-face element size over the smallest radius of curvature (the largest `‖∇²s‖₂`
//!   sampled on the surface): at most 0.5, as for the analytic surfaces;
//! - the bottom element height against the decay depth `λ_min/2π` of the finest wavelength's
//!   field: at most half of it;
//! - the steepest slope sampled on the surface: at most [`MAX_SLOPE`] `= π/2`, the slope
//!   `2πh/λ` of the steepest sinusoid the analytic surfaces accept (`h/λ ≤ 0.25`).
//!
//! and as an error, the peak-to-valley height of the realization against `H/2`.

use serde::Serialize;

use crate::contact::{FourierSurface, PeriodicSpline, SurfaceShape, SurfaceStatistics};
use crate::roughness::height_map::HeightMap;
use crate::roughness::profile::Profile;
use crate::roughness::{RoughnessSpec, SelfAffine, Spectrum};
use crate::scene::{self, Scene};

/// A rough surface that cannot be resolved; the message starts with the field.
#[derive(Clone, Debug, PartialEq)]
pub struct RoughError(pub String);

/// Fewest elements per shortest wavelength before `validate` warns.
pub const ELEMENTS_PER_SHORTEST: f64 = 8.0;

/// Steepest slope `|∇s|` of a rough surface before `validate` warns: `π/2`, the largest slope
/// `2πh/λ` of a sinusoid within the analytic surfaces' limit `h/λ ≤ 0.25` (steeper surfaces
/// fold the contact face).
pub const MAX_SLOPE: f64 = std::f64::consts::FRAC_PI_2;

/// What the resolved scene reports of a rough surface (`derived.rough_surface`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RoughInfo {
    /// `"spectrum"`, `"profile"` or `"height_map"`.
    pub kind: &'static str,
    /// The realization's seed (spectrum).
    pub seed: Option<u64>,
    /// Fourier modes (spectrum) or grid samples (splines).
    pub modes: Option<usize>,
    pub samples: Option<[usize; 2]>,
    /// The realization's own rms height and slope over the RVE.
    pub rms_height: f64,
    pub rms_slope: f64,
    /// The spectrum's rms height and slope over `[q_L, q1]` (spectrum).
    pub target_rms_height: Option<f64>,
    pub target_rms_slope: Option<f64>,
    pub max_height: f64,
    pub min_height: f64,
    pub shortest_wavelength: f64,
    /// The largest `‖∇²s‖₂` sampled, and the bound the projection uses.
    pub max_curvature: f64,
    pub hessian_bound: f64,
    /// The steepest slope `|∇s|` sampled.
    pub max_slope: f64,
    /// Elements per shortest wavelength along x (and z).
    pub elements_per_shortest_wavelength: Vec<f64>,
}

fn spec_err(field: &str) -> impl Fn(String) -> RoughError + '_ {
    move |m| RoughError(format!("{field}: {m}"))
}

/// The self-affine spectrum of the scene's `[roughness]` section.
fn self_affine(scene: &Scene) -> Result<SelfAffine, RoughError> {
    let table = scene.roughness.clone().ok_or_else(|| {
        RoughError("surface.type = \"spectrum\" needs a [roughness] section".into())
    })?;
    let spec: RoughnessSpec = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| RoughError(format!("roughness: {}", e.message())))?;
    if let RoughnessSpec::Profile { .. } = spec {
        return Err(RoughError(
            "roughness.type: surface.type = \"spectrum\" realizes a self-affine spectrum \
             (roughness.type = \"self_affine\"); a measured profile is used as it is with \
             surface.type = \"profile\""
                .into(),
        ));
    }
    match spec
        .spectrum(std::path::Path::new(""))
        .map_err(|e| RoughError(format!("{}: {e}", e.field())))?
    {
        Spectrum::SelfAffine(s) => Ok(s),
        Spectrum::Lines(_) => Err(RoughError(
            "roughness.type: surface.type = \"spectrum\" realizes a self-affine spectrum \
             (roughness.type = \"self_affine\"); a measured profile is used as it is with \
             surface.type = \"profile\""
                .into(),
        )),
    }
}

/// `(rms height, rms slope)` of the spectrum over `[q_L, q1]`: line scan in 2D, the isotropic
/// companion `⟨h²⟩ = 2π ∫ q C dq`, `⟨|∇h|²⟩ = 2π ∫ q³ C dq` in 3D.
pub fn target_rms(s: &SelfAffine, dim: usize) -> (f64, f64) {
    if dim == 2 {
        return (
            s.variance().sqrt(),
            s.band_slope_variance(s.lowest, s.cut_off).sqrt(),
        );
    }
    let (ql, q0, q1, h) = (s.lowest, s.roll_off, s.cut_off, s.hurst);
    let c0 = s.c2d_q0();
    let e = 2.0 - 2.0 * h;
    let power = if e.abs() < 1e-12 {
        (q1 / q0).ln()
    } else {
        (q1.powf(e) - q0.powf(e)) / e
    };
    let slope2 = 2.0
        * std::f64::consts::PI
        * c0
        * ((q0.powi(4) - ql.powi(4)) / 4.0 + q0.powf(2.0 + 2.0 * h) * power);
    (s.variance_2d().sqrt(), slope2.sqrt())
}

/// The RVE's periods `[L, W]` (`W` for 3D).
fn periods(scene: &Scene) -> (f64, f64) {
    let g = &scene.geometry;
    (
        g.wavelength * g.periods as f64,
        g.wavelength * g.width_periods as f64,
    )
}

/// The heights of a measured profile made periodic (docs/theory.md): without a rule the last
/// sample must repeat the first (within 1e-6 of the height range) and is dropped; with
/// `end_line` the line through the first and last samples is subtracted and the last dropped.
/// The period is `x_{N−1} − x_0` in both cases; the mean is subtracted.
pub fn periodic_profile(
    profile: &Profile,
    rule: Option<scene::PeriodicRule>,
    name: &str,
) -> Result<(Vec<f64>, f64), String> {
    let n = profile.x.len();
    let (x, z) = (&profile.x, &profile.z);
    let period = x[n - 1] - x[0];
    let range = z.iter().fold(f64::NEG_INFINITY, |a, &v| a.max(v))
        - z.iter().fold(f64::INFINITY, |a, &v| a.min(v));
    let mut heights: Vec<f64> = match rule {
        None => {
            if (z[n - 1] - z[0]).abs() > 1e-6 * range {
                return Err(format!(
                    "the profile {name} is not periodic: z = {} at x = {} but z = {} at x = {} \
                     (a periodic record repeats its first sample at its end); give \
                     surface.periodic = \"end_line\" to subtract the line through the end points",
                    z[0],
                    x[0],
                    z[n - 1],
                    x[n - 1]
                ));
            }
            z[..n - 1].to_vec()
        }
        Some(scene::PeriodicRule::EndLine) => {
            let slope = (z[n - 1] - z[0]) / period;
            (0..n - 1)
                .map(|i| z[i] - z[0] - slope * (x[i] - x[0]))
                .collect()
        }
    };
    let mean = heights.iter().sum::<f64>() / heights.len() as f64;
    heights.iter_mut().for_each(|h| *h -= mean);
    Ok((heights, period))
}

/// The rough surface of a scene (`None` for an analytic one).
pub fn surface_of(scene: &Scene) -> Result<Option<SurfaceShape>, RoughError> {
    let (length, width) = periods(scene);
    let dim = scene.geometry.dim;
    Ok(Some(match &scene.surface {
        scene::Surface::Spectrum { seed } => {
            let s = self_affine(scene)?;
            let e = |x: crate::contact::RoughSurfaceError| RoughError(format!("surface: {x}"));
            if dim == 2 {
                SurfaceShape::Fourier(FourierSurface::profile(&s, length, *seed).map_err(e)?)
            } else {
                SurfaceShape::Fourier(
                    FourierSurface::isotropic(&s, length, width, *seed).map_err(e)?,
                )
            }
        }
        scene::Surface::Profile { file, periodic } => {
            let profile = Profile::from_file(file).map_err(|e| {
                RoughError(e.to_string().replacen("roughness.file", "surface.file", 1))
            })?;
            let name = file.display().to_string();
            let (heights, period) =
                periodic_profile(&profile, *periodic, &name).map_err(spec_err("surface.file"))?;
            if (period - length).abs() > 1e-6 * length {
                return Err(RoughError(format!(
                    "geometry.wavelength: the profile {name} has the period {period} (x_{{N−1}} − x_0), \
                     but the RVE is L = periods × wavelength = {length}; set geometry.wavelength = \
                     {} (with periods = {})",
                    period / scene.geometry.periods as f64,
                    scene.geometry.periods
                )));
            }
            let n = heights.len();
            SurfaceShape::Spline(
                PeriodicSpline::new(&heights, [n, 1], [length, f64::INFINITY])
                    .map_err(|e| RoughError(format!("surface.file {name}: {e}")))?,
            )
        }
        scene::Surface::HeightMap { file } => {
            let map = HeightMap::from_file(file).map_err(spec_err("surface.file"))?;
            let mean = map.heights.iter().sum::<f64>() / map.heights.len() as f64;
            let h: Vec<f64> = map.heights.iter().map(|v| v - mean).collect();
            SurfaceShape::Spline(
                PeriodicSpline::new(&h, map.samples, [length, width])
                    .map_err(|e| RoughError(format!("surface.file {}: {e}", file.display())))?,
            )
        }
        _ => return Ok(None),
    }))
}

/// The statistics and checks of a rough surface `shape` of `scene`.
pub fn info(scene: &Scene, shape: &SurfaceShape, st: SurfaceStatistics) -> RoughInfo {
    use crate::contact::RigidSurface;
    let (length, width) = periods(scene);
    let g = &scene.geometry;
    let d = &scene.discretization;
    let nx = (d.elements_per_wavelength * g.periods) as f64;
    let mut per = vec![nx * st.shortest_wavelength / length];
    if g.dim == 3 {
        let nz = d
            .elements_width
            .unwrap_or(d.elements_per_wavelength * g.width_periods) as f64;
        per.push(nz * st.shortest_wavelength / width);
    }
    let (kind, seed, modes, samples) = match (&scene.surface, shape) {
        (scene::Surface::Spectrum { seed }, SurfaceShape::Fourier(f)) => {
            ("spectrum", Some(*seed), Some(f.modes().len()), None)
        }
        (scene::Surface::HeightMap { .. }, SurfaceShape::Spline(s)) => {
            ("height_map", None, None, Some(s.samples()))
        }
        (_, SurfaceShape::Spline(s)) => ("profile", None, None, Some(s.samples())),
        _ => ("profile", None, None, None),
    };
    let target = match &scene.surface {
        scene::Surface::Spectrum { .. } => self_affine(scene)
            .ok()
            .map(|s| target_rms(&s, g.dim as usize)),
        _ => None,
    };
    RoughInfo {
        kind,
        seed,
        modes,
        samples,
        rms_height: st.rms_height,
        rms_slope: st.rms_slope,
        target_rms_height: target.map(|t| t.0),
        target_rms_slope: target.map(|t| t.1),
        max_height: st.max_height,
        min_height: st.min_height,
        shortest_wavelength: st.shortest_wavelength,
        max_curvature: st.max_curvature,
        hessian_bound: shape.hessian_bound(),
        max_slope: st.max_slope,
        elements_per_shortest_wavelength: per,
    }
}

/// The height check (an error): the peak-to-valley height below `H/2`.
pub fn check(scene: &Scene, info: &RoughInfo) -> Result<(), RoughError> {
    let ptv = info.max_height - info.min_height;
    if ptv >= 0.5 * scene.geometry.height {
        return Err(RoughError(format!(
            "surface: the {} surface's peak-to-valley height {ptv:.4e} must be well below the RVE \
             height H = {} (at most H/2)",
            info.kind, scene.geometry.height
        )));
    }
    Ok(())
}

/// Height of the bottom element row: `H (r − 1)/(r^n − 1)`, `r = grading^{1/(n−1)}`.
fn bottom_element_height(scene: &Scene) -> f64 {
    let d = &scene.discretization;
    let (h, n) = (scene.geometry.height, d.elements_height as f64);
    if d.grading > 1.0 && n > 1.0 {
        let r = d.grading.powf(1.0 / (n - 1.0));
        h * (r - 1.0) / (r.powf(n) - 1.0)
    } else {
        h / n
    }
}

/// The resolution warnings of a rough surface (module doc), naming the shortest wavelength.
pub fn warnings(scene: &Scene, info: &RoughInfo) -> Vec<String> {
    let mut out = Vec::new();
    let lmin = info.shortest_wavelength;
    let d = &scene.discretization;
    let g = &scene.geometry;
    let (length, width) = periods(scene);
    for (axis, &n) in ["x", "z"]
        .iter()
        .zip(&info.elements_per_shortest_wavelength)
    {
        if n < ELEMENTS_PER_SHORTEST {
            let fix = if *axis == "x" {
                format!(
                    "discretization.elements_per_wavelength ≥ {}",
                    (ELEMENTS_PER_SHORTEST * g.wavelength / lmin).ceil()
                )
            } else {
                format!(
                    "discretization.elements_width ≥ {}",
                    (ELEMENTS_PER_SHORTEST * width / lmin).ceil()
                )
            };
            out.push(format!(
                "surface: the shortest wavelength of the {} surface, λ_min = {lmin:.4e}, spans {n:.2} \
                 elements along {axis} (fewer than {ELEMENTS_PER_SHORTEST} do not resolve it); use {fix}",
                info.kind
            ));
        }
    }
    let _ = length;
    let h_face = g.wavelength / d.elements_per_wavelength as f64;
    let r = h_face * info.max_curvature;
    if r > 0.5 {
        out.push(format!(
            "surface: the contact-face elements (λ/{} = {h_face:.3e}) are {r:.2} of the smallest radius \
             of curvature of the {} surface ({:.3e}, largest curvature sampled): the rubber face \
             cannot follow its valleys; use discretization.elements_per_wavelength ≥ {}",
            d.elements_per_wavelength,
            info.kind,
            1.0 / info.max_curvature,
            (g.wavelength * info.max_curvature / 0.4).ceil()
        ));
    }
    if info.max_slope > MAX_SLOPE {
        out.push(format!(
            "surface: the steepest slope of the {} surface is {:.3} (rms {:.3}), above π/2 = {MAX_SLOPE:.3},              the slope 2πh/λ of the steepest sinusoid the analytic surfaces accept (h/λ ≤ 0.25): the              contact face may fold; lower the roughness (rms_height or the heights of the file)",
            info.kind, info.max_slope, info.rms_slope
        ));
    }
    let depth = lmin / (2.0 * std::f64::consts::PI);
    let h0 = bottom_element_height(scene);
    if h0 > 0.5 * depth {
        out.push(format!(
            "discretization.elements_height: the bottom element row ({h0:.3e} high) is more than half \
             the decay depth λ_min/2π = {depth:.3e} of the shortest wavelength λ_min = {lmin:.4e}; \
             refine elements_height or raise grading"
        ));
    }
    out
}
