//! Scenes: versioned TOML descriptions of one RVE friction problem.
//!
//! A scene has the sections `[geometry]`, `[surface]`, `[discretization]`, `[material]`,
//! `[contact]`, `[loading]` and optionally `[units]`, `[solver]`, `[output]`. Alternatives are
//! tagged by a `type` key (`[surface] type = "sinusoid"`, `[material] type = "viscoelastic"`);
//! unknown keys and unknown types are errors. After parsing, [`Scene::validate`] checks ranges and
//! consistency. Every error names the file, the line (where it can be found), the field and what
//! was expected.
//!
//! Units: any consistent set (e.g. mm, MPa, s); `[units]` only labels the outputs. All derived
//! quantities that enter the friction coefficient are reported as dimensionless groups.
//!
//! | file | job |
//! |---|---|
//! | `schema.rs` | the sections as serde types, their defaults |
//! | `reader.rs` | reading scene files ([`Scene::from_file`], [`SceneFile`] for the sections other readers take) |
//! | `overrides.rs` | `--set section.key=value`: keys set on the command line, written into the scene's text |
//! | `plausibility.rs` | warnings for valid but unlikely values (p/G∞, K < G∞, the sliding frequency against the spectrum, units) |
//! | `validate.rs` | [`Scene::validate`]: one check per section, then the feasibility bounds |
//! | `derived.rs` | quantities derived from a scene: size, penalty stiffness, scales, time step, groups |
//! | `error.rs` | [`SceneError`] and its rendering: line, field, the offending line under carets |
//! | `temperature.rs` | the rubber's temperature and its shift law |

mod derived;
mod error;
mod overrides;
mod plausibility;
mod reader;
mod schema;
pub mod temperature;
mod validate;

pub use derived::{sliding_time_step, SizeEstimate};
pub use error::{echo, SceneError};
pub use overrides::Override;
pub use plausibility::{
    locking_advice, PRESSURE_RATIO_BAND, SLOW_NEWTON_BULK_RATIO, SPECTRUM_MARGIN_DECADES,
};
pub use reader::{display_name, is_stdin, stdin_text, SceneFile};
pub use schema::{
    Adapt, Branch, Contact, Discretization, EdgeContinuity, Enforcement, FrictionLawSpec, Geometry,
    Harmonic, LoadMethod, Loading, Locking, Material, Output, OutsidePolicy, PeriodicRule,
    Predictor, Scene, Solver, SteadyTangent, Surface, TableInterpolation, Units, DEFAULT_SCENE,
    SCENE_VERSION,
};
pub use temperature::{Arrhenius, ShiftLaw, TemperatureShift, Wlf};
