//! The `[roughness]` scene section (plain data) and its validation.
//!
//! ```toml
//! [roughness]
//! type = "self_affine"
//! hurst = 0.8                    # 0 < H <= 1
//! roll_off_wavenumber = 1.0e3    # q0 (1/length); C1D(q) = C1D(q0) for q_L <= q < q0
//! cut_off_wavenumber = 1.0e5     # q1 >= q0
//! lowest_wavenumber = 1.0e3      # q_L <= q0, optional (default q0)
//! rms_height = 1.0e-5            # or c_q0 = C1D(q0) (length^3): exactly one of the two
//! ```
//!
//! ```toml
//! [roughness]
//! type = "profile"
//! file = "road.csv"   # columns x, z (header), scene units; relative to the scene's folder
//! hurst = 0.8         # optional: H of the 2D companion spectrum (default: fitted)
//! window = "hann"     # or "none": data window of the periodogram (default hann)
//! detrend = "line"    # or "mean": subtract the least-squares line (default) or the mean only
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::profile::{Detrend, Profile, Window};
use super::spectrum::{SelfAffine, Spectrum};
use super::RoughnessError;

/// The `[roughness]` section.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RoughnessSpec {
    /// Self-affine line-scan spectrum with roll-off (docs/theory.md §18.1).
    SelfAffine {
        hurst: f64,
        roll_off_wavenumber: f64,
        cut_off_wavenumber: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        lowest_wavenumber: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rms_height: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        c_q0: Option<f64>,
    },
    /// A measured profile (CSV `x, z`), spectrum by its periodogram.
    Profile {
        file: PathBuf,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        hurst: Option<f64>,
        #[serde(default)]
        window: Window,
        #[serde(default)]
        detrend: Detrend,
    },
}

/// `value` finite and `> 0`, or an error naming `field`.
fn positive(field: &str, value: f64) -> Result<f64, RoughnessError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(RoughnessError::InvalidParameter {
            field: field.into(),
            value,
            expected: "a finite number > 0".into(),
        })
    }
}

fn hurst_in_range(hurst: f64) -> Result<f64, RoughnessError> {
    if hurst.is_finite() && hurst > 0.0 && hurst <= 1.0 {
        Ok(hurst)
    } else {
        Err(RoughnessError::HurstOutOfRange { hurst })
    }
}

impl RoughnessSpec {
    /// Checks ranges and consistency without reading files: `0 < H ≤ 1`, wavenumbers finite and
    /// positive, `q_L ≤ q0 ≤ q1`, `q_L < q1`, exactly one of `rms_height`/`c_q0` (finite, > 0).
    pub fn validate(&self) -> Result<(), RoughnessError> {
        self.checked_self_affine().map(|_| ())
    }

    /// [`RoughnessSpec::validate`]; the self-affine spectrum it describes (`None` for a profile).
    fn checked_self_affine(&self) -> Result<Option<SelfAffine>, RoughnessError> {
        match self {
            RoughnessSpec::SelfAffine {
                hurst,
                roll_off_wavenumber: q0,
                cut_off_wavenumber: q1,
                lowest_wavenumber,
                rms_height,
                c_q0,
            } => {
                let h = hurst_in_range(*hurst)?;
                let q0 = positive("roughness.roll_off_wavenumber", *q0)?;
                let q1 = positive("roughness.cut_off_wavenumber", *q1)?;
                if q1 < q0 {
                    return Err(RoughnessError::CutOffBelowRollOff {
                        roll_off: q0,
                        cut_off: q1,
                    });
                }
                let ql = positive(
                    "roughness.lowest_wavenumber",
                    lowest_wavenumber.unwrap_or(q0),
                )?;
                if ql > q0 {
                    return Err(RoughnessError::LowestAboveRollOff {
                        lowest: ql,
                        roll_off: q0,
                    });
                }
                if ql >= q1 {
                    return Err(RoughnessError::EmptyRange { wavenumber: ql });
                }
                let spectrum = match (rms_height, c_q0) {
                    (Some(_), Some(_)) => return Err(RoughnessError::AmplitudeTwice),
                    (None, None) => return Err(RoughnessError::AmplitudeMissing),
                    (Some(r), None) => {
                        SelfAffine::with_rms(h, ql, q0, q1, positive("roughness.rms_height", *r)?)
                    }
                    (None, Some(c)) => SelfAffine {
                        hurst: h,
                        lowest: ql,
                        roll_off: q0,
                        cut_off: q1,
                        c_q0: positive("roughness.c_q0", *c)?,
                    },
                };
                Ok(Some(spectrum))
            }
            RoughnessSpec::Profile { file, hurst, .. } => {
                if file.as_os_str().is_empty() {
                    return Err(RoughnessError::ProfileUnreadable {
                        file: String::new(),
                        reason: "roughness.file is empty: expected the path of a CSV file".into(),
                    });
                }
                if let Some(h) = hurst {
                    hurst_in_range(*h)?;
                }
                Ok(None)
            }
        }
    }

    /// The validated spectrum; a profile's file is read relative to `base` (the scene's folder).
    pub fn spectrum(&self, base: &Path) -> Result<Spectrum, RoughnessError> {
        if let Some(s) = self.checked_self_affine()? {
            return Ok(Spectrum::SelfAffine(s));
        }
        let RoughnessSpec::Profile {
            file,
            hurst,
            window,
            detrend,
        } = self
        else {
            unreachable!("a spec without a self-affine spectrum is a profile")
        };
        let path = base.join(file);
        let profile = Profile::from_file(&path)?;
        let name = path.display().to_string();
        Ok(Spectrum::Lines(
            profile.spectrum(*hurst, *window, *detrend, &name)?,
        ))
    }
}
