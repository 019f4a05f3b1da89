//! The multiscale scene: a plain scene used as the template of every scale's RVE, plus a
//! `[multiscale]` section (macroscopic pressure, velocities, how the tables are built) and the
//! scales — given explicitly as harmonics, or decomposed from a `[roughness]` section.
//!
//! ```toml
//! version = 1
//! # … every section of a plain scene: the template of each scale's RVE …
//!
//! [multiscale]
//! pressure = 0.2                 # macroscopic nominal pressure p0
//! velocities = [1e-3, 1e-2, 0.1] # sliding velocities of the macroscopic μ(v)
//! table_pressures = 5            # pressures per interface table to start from
//! table_tolerance = 0.01         # interpolation error of μ·p at the midpoints (relative)
//! max_table_pressures = 12       # the refinement stops there
//! pressure_quantile = 0.05       # lowest local pressure a table covers (quantile over the contact zone)
//! pressure_upper_quantile = 1.0  # highest (1: the largest local pressure)
//! spatial_error = true           # the spatial error of every point (companions one mesh coarser)
//! separation_wavelengths = 2.0   # a contact patch must span this many finer wavelengths
//! harmonics = [{ wavelength = 1.0, amplitude = 0.05 }, { wavelength = 0.1, amplitude = 0.004 }]
//! ```
//!
//! Per scale, the template's `geometry.wavelength` becomes the harmonic's wavelength (the height
//! keeps its ratio `H/λ`), its surface the sinusoid of the harmonic, and `loading.pressure` and
//! `loading.velocity` the table's grid point. Every other field — mesh per wavelength, material,
//! contact, solver — is the template's. The template must be 2D (a 1D profile per scale).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::roughness::{RoughnessSpec, Spectrum};
use crate::scene::{Scene, SceneError, SceneFile, Surface};

/// One scale: the harmonic the rubber slides over.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScaleGeometry {
    /// Wavelength λ_i (length).
    pub wavelength: f64,
    /// Amplitude h_i of `h_i cos(2πx/λ_i)` (length).
    pub amplitude: f64,
}

/// The `[multiscale]` section.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MultiscaleSection {
    /// Macroscopic nominal pressure p0 (stress).
    pub pressure: f64,
    /// Sliding velocities (velocity), ascending; every table has this velocity axis.
    pub velocities: Vec<f64>,
    /// Pressures per interface table to start from, log-spaced over the local pressures the
    /// next scale sees; the axis is then refined (`table_tolerance`).
    #[serde(default = "default_table_pressures")]
    pub table_pressures: u32,
    /// The interpolation error of μ·p a table may have at the midpoints of its pressure
    /// intervals, relative to μ·p there; intervals above it are halved (in ln p).
    #[serde(default = "default_table_tolerance")]
    pub table_tolerance: f64,
    /// The most pressures a table is refined to.
    #[serde(default = "default_max_table_pressures")]
    pub max_table_pressures: u32,
    /// Upper end of a table's pressure range: this quantile of the local contact pressure (1:
    /// the largest), so that a tiny tail of the pressure distribution does not set the grid.
    #[serde(default = "default_upper_quantile")]
    pub pressure_upper_quantile: f64,
    /// Whether every point's error budget gets its spatial term (companion runs on a mesh
    /// halved once, and twice where it keeps 8 elements per wavelength).
    #[serde(default = "default_spatial_error")]
    pub spatial_error: bool,
    /// The fewest wavelengths of the finer scale a contact patch must span for the scales to
    /// count as separated; below it the recursion warns.
    #[serde(default = "default_separation")]
    pub separation_wavelengths: f64,
    /// Lower end of a table's pressure range: this quantile of the local contact pressure over
    /// the contact zone of the coarser scale (the rest of the zone is held at the edge value).
    #[serde(default = "default_quantile")]
    pub pressure_quantile: f64,
    /// Pressures per scale in the pressure pass (frictionless probes that find the local
    /// pressures the next finer scale sees).
    #[serde(default = "default_probes")]
    pub probe_pressures: u32,
    /// Ratio between neighbouring wavelengths when the scales come from `[roughness]`.
    #[serde(default)]
    pub wavelength_ratio: Option<f64>,
    /// The scales, any order (they are run finest first); instead of `[roughness]`.
    #[serde(default)]
    pub harmonics: Vec<ScaleGeometry>,
}

fn default_table_pressures() -> u32 {
    5
}
fn default_quantile() -> f64 {
    0.05
}
fn default_table_tolerance() -> f64 {
    0.01
}
fn default_max_table_pressures() -> u32 {
    12
}
fn default_upper_quantile() -> f64 {
    1.0
}
fn default_spatial_error() -> bool {
    true
}
fn default_separation() -> f64 {
    2.0
}
fn default_probes() -> u32 {
    3
}

/// A multiscale scene, read and checked.
#[derive(Clone, Debug)]
pub struct MultiscaleScene {
    /// The plain-scene part: the template of every scale.
    pub template: Scene,
    pub section: MultiscaleSection,
    /// The scales, finest (shortest wavelength) first.
    pub scales: Vec<ScaleGeometry>,
    /// The `[roughness]` section and its spectrum, when the scales come from it.
    pub roughness: Option<(RoughnessSpec, Spectrum)>,
    /// The scene file's text (kept with the results).
    pub text: String,
    /// The scene file's folder (relative paths in the scene are relative to it).
    pub folder: PathBuf,
}

/// Whether the file reads as TOML with a `[multiscale]` table (then it is a multiscale scene).
pub fn is_multiscale_file(path: &Path) -> bool {
    SceneFile::read(path).is_ok_and(|f| f.has_section("multiscale"))
}

/// The sections a multiscale scene adds to a plain one.
const OWN_SECTIONS: [&str; 2] = ["multiscale", "roughness"];

/// The text with the lines of the tables `names` (and their sub-tables) blanked, so that the
/// rest parses as a plain scene and keeps its line numbers in error messages.
fn without_sections(text: &str, names: &[&str]) -> String {
    let mut skipping = false;
    text.lines()
        .map(|line| {
            let t = line.trim_start();
            if t.starts_with('[') {
                let header = t.trim_start_matches('[').trim_start();
                skipping = names.iter().any(|n| {
                    header
                        .strip_prefix(n)
                        .is_some_and(|rest| rest.trim_start().starts_with([']', '.']))
                });
            }
            if skipping {
                ""
            } else {
                line
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn error(file: &str, field: &str, message: String) -> SceneError {
    SceneError {
        file: file.to_string(),
        line: None,
        field: field.to_string(),
        message,
    }
}

impl MultiscaleScene {
    /// Reads and checks a multiscale scene file.
    pub fn from_file(path: &Path) -> Result<MultiscaleScene, SceneError> {
        MultiscaleScene::from_scene_file(&SceneFile::read(path)?)
    }

    /// Parses and checks multiscale scene text; `name` is used in messages, `folder` resolves
    /// relative paths.
    pub fn from_str(text: &str, name: &str, folder: &Path) -> Result<MultiscaleScene, SceneError> {
        MultiscaleScene::from_scene_file(&SceneFile::from_text(text.to_string(), name, folder)?)
    }

    /// Checks a scene file read by the scene reader: the template (the file without its own
    /// sections) as a plain scene, then `[multiscale]` and the scales.
    fn from_scene_file(file: &SceneFile) -> Result<MultiscaleScene, SceneError> {
        let (name, folder) = (file.name.as_str(), file.folder.as_path());
        let mut template = Scene::from_str(&without_sections(&file.text, &OWN_SECTIONS), name)?;
        template.resolve_paths(folder);
        let Some(section) = file.section::<MultiscaleSection>("multiscale")? else {
            return Err(error(
                name,
                "multiscale",
                "missing: a multiscale scene needs a [multiscale] section (pressure, velocities, …)"
                    .into(),
            ));
        };
        let (scales, roughness) = scales_of(file, &section)?;
        let scene = MultiscaleScene {
            template,
            section,
            scales,
            roughness,
            text: file.text.clone(),
            folder: folder.to_path_buf(),
        };
        scene.check(name)?;
        Ok(scene)
    }

    fn check(&self, name: &str) -> Result<(), SceneError> {
        let s = &self.section;
        let fail = |field: &str, message: String| Err(error(name, field, message));
        if self.template.geometry.dim != 2 {
            return fail(
                "geometry.dim",
                format!(
                    "expected 2: each scale of the recursion is a plane-strain RVE on a 1D profile, found {}",
                    self.template.geometry.dim
                ),
            );
        }
        if !(s.pressure.is_finite() && s.pressure > 0.0) {
            return fail(
                "multiscale.pressure",
                format!(
                    "expected a positive macroscopic pressure, found {}",
                    s.pressure
                ),
            );
        }
        if s.velocities.is_empty() {
            return fail(
                "multiscale.velocities",
                "expected at least one velocity".into(),
            );
        }
        if s.velocities.iter().any(|v| !(v.is_finite() && *v > 0.0))
            || s.velocities.windows(2).any(|w| w[0] >= w[1])
        {
            return fail(
                "multiscale.velocities",
                format!(
                    "expected positive velocities in strictly ascending order, found {:?}",
                    s.velocities
                ),
            );
        }
        if s.table_pressures < 2 {
            return fail(
                "multiscale.table_pressures",
                format!("expected at least 2, found {}", s.table_pressures),
            );
        }
        if !(s.table_tolerance.is_finite() && s.table_tolerance > 0.0) {
            return fail(
                "multiscale.table_tolerance",
                format!(
                    "expected a positive relative error (e.g. 0.01), found {}",
                    s.table_tolerance
                ),
            );
        }
        if s.max_table_pressures < s.table_pressures {
            return fail(
                "multiscale.max_table_pressures",
                format!(
                    "expected at least multiscale.table_pressures = {}, found {}",
                    s.table_pressures, s.max_table_pressures
                ),
            );
        }
        if !(s.separation_wavelengths.is_finite() && s.separation_wavelengths >= 0.0) {
            return fail(
                "multiscale.separation_wavelengths",
                format!(
                    "expected a number of wavelengths ≥ 0, found {}",
                    s.separation_wavelengths
                ),
            );
        }
        if s.probe_pressures < 1 {
            return fail(
                "multiscale.probe_pressures",
                format!("expected at least 1, found {}", s.probe_pressures),
            );
        }
        if !(0.0..1.0).contains(&s.pressure_quantile) {
            return fail(
                "multiscale.pressure_quantile",
                format!(
                    "expected a quantile in [0, 1), found {}",
                    s.pressure_quantile
                ),
            );
        }
        if !(s.pressure_upper_quantile > s.pressure_quantile && s.pressure_upper_quantile <= 1.0) {
            return fail(
                "multiscale.pressure_upper_quantile",
                format!(
                    "expected a quantile above multiscale.pressure_quantile = {} and at most 1, found {}",
                    s.pressure_quantile, s.pressure_upper_quantile
                ),
            );
        }
        for (i, w) in self.scales.windows(2).enumerate() {
            if w[0].wavelength >= w[1].wavelength {
                return fail(
                    "multiscale.harmonics",
                    format!(
                        "two scales with the wavelength {} (scales {} and {}): every scale needs its own wavelength",
                        w[0].wavelength,
                        i + 1,
                        i + 2
                    ),
                );
            }
        }
        // Every scale's RVE must be a valid scene at every grid pressure and velocity.
        for (i, scale) in self.scales.iter().enumerate() {
            for &v in &s.velocities {
                scale_scene(&self.template, scale, s.pressure, v)
                    .validate()
                    .map_err(|(field, message)| {
                        error(
                            name,
                            &field,
                            format!(
                                "in the RVE of scale {} (λ = {}, h = {}, v = {v}): {message}",
                                i + 1,
                                scale.wavelength,
                                scale.amplitude
                            ),
                        )
                    })?;
            }
        }
        Ok(())
    }
}

/// The scales of `[roughness]`: its spectrum cut into bands of `multiscale.wavelength_ratio`.
fn roughness_scales(
    spec: RoughnessSpec,
    section: &MultiscaleSection,
    name: &str,
    folder: &Path,
) -> Result<(Vec<ScaleGeometry>, (RoughnessSpec, Spectrum)), SceneError> {
    let spectrum = spec
        .spectrum(folder)
        .map_err(|e| error(name, &e.field(), e.to_string()))?;
    let ratio = section.wavelength_ratio.ok_or_else(|| {
        error(
            name,
            "multiscale.wavelength_ratio",
            "missing: scales from [roughness] need the ratio between neighbouring wavelengths (e.g. 3.16)"
                .into(),
        )
    })?;
    let scales = spectrum
        .scales(ratio)
        .map_err(|e| error(name, &e.field(), e.to_string()))?;
    let mut geometry: Vec<ScaleGeometry> = scales
        .iter()
        .map(|s| ScaleGeometry {
            wavelength: s.wavelength,
            amplitude: s.amplitude,
        })
        .collect();
    geometry.sort_by(|a, b| a.wavelength.total_cmp(&b.wavelength));
    Ok((geometry, (spec, spectrum)))
}

/// The scales of the scene: `multiscale.harmonics` or the bands of `[roughness]`, sorted
/// finest first.
#[allow(clippy::type_complexity)]
fn scales_of(
    file: &SceneFile,
    section: &MultiscaleSection,
) -> Result<(Vec<ScaleGeometry>, Option<(RoughnessSpec, Spectrum)>), SceneError> {
    let (name, folder) = (file.name.as_str(), file.folder.as_path());
    if file.has_section("roughness") && !section.harmonics.is_empty() {
        return Err(error(
            name,
            "multiscale.harmonics",
            "give the scales either as multiscale.harmonics or as a [roughness] section, not both"
                .into(),
        ));
    }
    if let Some(spec) = file.section::<RoughnessSpec>("roughness")? {
        let (scales, roughness) = roughness_scales(spec, section, name, folder)?;
        return Ok((scales, Some(roughness)));
    }
    let mut scales = section.harmonics.clone();
    if scales.is_empty() {
        return Err(error(
            name,
            "multiscale.harmonics",
            "no scales: give multiscale.harmonics = [{ wavelength, amplitude }, …] or a [roughness] section"
                .into(),
        ));
    }
    for (i, s) in scales.iter().enumerate() {
        if !(s.wavelength.is_finite() && s.wavelength > 0.0) {
            return Err(error(
                name,
                &format!("multiscale.harmonics[{i}].wavelength"),
                format!("expected a positive length, found {}", s.wavelength),
            ));
        }
        if !(s.amplitude.is_finite() && s.amplitude > 0.0) {
            return Err(error(
                name,
                &format!("multiscale.harmonics[{i}].amplitude"),
                format!("expected a positive length, found {}", s.amplitude),
            ));
        }
    }
    scales.sort_by(|a, b| a.wavelength.total_cmp(&b.wavelength));
    Ok((scales, None))
}

/// The RVE of one scale at one grid point: the template with the scale's wavelength (height
/// scaled with it), its sinusoid, and the pressure and velocity of the point. The interface law
/// is set by the caller.
pub fn scale_scene(template: &Scene, scale: &ScaleGeometry, pressure: f64, velocity: f64) -> Scene {
    let mut s = template.clone();
    let ratio = scale.wavelength / template.geometry.wavelength;
    s.geometry.wavelength = scale.wavelength;
    s.geometry.height = template.geometry.height * ratio;
    s.surface = Surface::Sinusoid {
        amplitude: scale.amplitude,
        phase: 0.0,
    };
    s.loading.pressure = pressure;
    s.loading.velocity = velocity;
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEMPLATE: &str = crate::scene::DEFAULT_SCENE;

    fn scene(extra: &str) -> Result<MultiscaleScene, SceneError> {
        let text = format!("{TEMPLATE}\n{extra}");
        MultiscaleScene::from_str(&text, "ms.toml", Path::new("."))
    }

    #[test]
    fn the_own_sections_are_blanked_line_for_line() {
        let text = "a = 1\n[multiscale]\npressure = 1\n[multiscale.x]\ny = 2\n[loading]\nz = 3";
        let out = without_sections(text, &OWN_SECTIONS);
        assert_eq!(out, "a = 1\n\n\n\n\n[loading]\nz = 3");
    }

    #[test]
    fn scales_are_sorted_finest_first_and_the_template_is_kept() {
        let s = scene(
            "[multiscale]\npressure = 0.5\nvelocities = [1.0, 10.0]\n\
             harmonics = [{ wavelength = 1.0, amplitude = 0.05 }, { wavelength = 0.1, amplitude = 0.004 }]",
        )
        .unwrap();
        assert_eq!(s.scales[0].wavelength, 0.1);
        assert_eq!(s.scales[1].wavelength, 1.0);
        assert_eq!(s.template, Scene::default_scene());
        let fine = scale_scene(&s.template, &s.scales[0], 0.3, 2.0);
        assert_eq!(fine.geometry.wavelength, 0.1);
        assert!((fine.geometry.height - 0.1).abs() < 1e-15);
        assert_eq!(fine.loading.pressure, 0.3);
        assert_eq!(fine.loading.velocity, 2.0);
    }

    #[test]
    fn errors_in_the_multiscale_section_name_their_line_with_carets() {
        let extra = "[multiscale]\npressure = 1\nvelocities = [1.0]\nbogus = 1\n\
                     harmonics = [{ wavelength = 1.0, amplitude = 0.05 }]";
        let line = format!("{TEMPLATE}\n{extra}")
            .lines()
            .position(|l| l == "bogus = 1")
            .unwrap()
            + 1;
        let e = scene(extra).unwrap_err();
        assert_eq!((e.line, e.field.as_str()), (Some(line), "multiscale"));
        assert!(e.message.contains("unknown field `bogus`"), "{e}");
        assert!(e.message.contains(&format!("{line} | bogus = 1")), "{e}");
        let e = scene(&extra.replace("pressure = 1", "pressure = \"high\"")).unwrap_err();
        assert_eq!(
            (e.line, e.field.as_str()),
            (Some(line - 2), "multiscale.pressure")
        );
    }

    #[test]
    fn bad_sections_are_named() {
        let cases = [
            ("", "multiscale"),
            ("[multiscale]\npressure = -1\nvelocities = [1.0]\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale.pressure"),
            ("[multiscale]\npressure = 1\nvelocities = [2.0, 1.0]\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale.velocities"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\nharmonics = []", "multiscale.harmonics"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\nharmonics = [{ wavelength = 1.0, amplitude = 0.0 }]", "multiscale.harmonics[0].amplitude"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\ntable_pressures = 1\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale.table_pressures"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\nbogus = 1\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\ntable_tolerance = 0.0\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale.table_tolerance"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\ntable_tolerance = nan\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale.table_tolerance"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\ntable_pressures = 5\nmax_table_pressures = 4\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale.max_table_pressures"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\npressure_upper_quantile = 0.01\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale.pressure_upper_quantile"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\npressure_upper_quantile = 1.5\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale.pressure_upper_quantile"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\nseparation_wavelengths = -1\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale.separation_wavelengths"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\nspatial_error = \"yes\"\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }]", "multiscale.spatial_error"),
            ("[multiscale]\npressure = 1\nvelocities = [1.0]\nharmonics = [{ wavelength = 1.0, amplitude = 0.05 }, { wavelength = 1.0, amplitude = 0.01 }]", "multiscale.harmonics"),
        ];
        for (extra, field) in cases {
            let e = scene(extra).expect_err(extra);
            assert_eq!(e.field, field, "{extra}: {e}");
        }
    }
}
