//! Plausibility of a valid scene: values that are allowed but unlikely to be what was meant
//! (`validate`, `run` and `sweep` print them as warnings; they never refuse a scene).
//!
//! - the nominal pressure far from the rubber's modulus: `p/G∞` outside `1e-4 … 10`;
//! - a bulk modulus below the shear modulus (rubber is nearly incompressible, `K/G∞ ~ 10³`);
//! - the sliding frequency `ω = 2πv/λ` more than two decades outside the relaxation spectrum
//!   `1/τ_max … 1/τ_min` (at the rubber's temperature): every branch is relaxed or glassy and
//!   the hysteresis nearly vanishes;
//! - stresses that look like pascals in a scene labelled MPa (or like MPa in one labelled Pa);
//! - steady sliding with augmented-Lagrangian contact ([`steady_augmented_lagrangian_advice`]).

use super::{Material, Scene};

/// The band of `p/G∞` inside which no warning is given.
pub const PRESSURE_RATIO_BAND: (f64, f64) = (1e-4, 10.0);

/// How many decades the sliding frequency may lie outside the relaxation spectrum.
pub const SPECTRUM_MARGIN_DECADES: f64 = 2.0;

impl Scene {
    /// The plausibility warnings of a valid scene (empty when nothing looks wrong).
    pub fn plausibility_warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        let g_inf = self.material.shear_modulus();
        let k = self.material.bulk_modulus();
        let p = self.loading.pressure;
        let stress = self.units.stress.as_str();
        let ratio = p / g_inf;
        let (low, high) = PRESSURE_RATIO_BAND;
        if ratio > 0.0 && !(low..=high).contains(&ratio) {
            warnings.push(format!(
                "loading.pressure = {p} {stress} is {ratio:.3e} × material.shear_modulus \
                 (G∞ = {g_inf} {stress}), far outside p/G∞ = {low:e} … {high}: {}",
                if ratio > high {
                    "the rubber would be crushed (the run is likely to fail in the pressure phase); \
                     check the units of both values"
                } else {
                    "the contact barely indents the rubber and μ is dominated by round-off; check \
                     the units of both values"
                }
            ));
        }
        if k < g_inf {
            warnings.push(format!(
                "material.bulk_modulus = {k} {stress} is below material.shear_modulus = {g_inf} \
                 {stress} (K/G∞ = {:.3}): rubber is nearly incompressible (K/G∞ ~ 1000); a \
                 Poisson's ratio below 0.125 is unusual for rubber",
                k / g_inf
            ));
        }
        if let (Material::Viscoelastic { .. }, Ok(a_t)) =
            (&self.material, self.material.shift_factor())
        {
            let taus: Vec<f64> = self
                .material
                .branches()
                .iter()
                .map(|b| b.relaxation_time * a_t)
                .collect();
            let v = self.loading.velocity;
            let lambda = self.geometry.wavelength;
            if let (true, Some(t_min), Some(t_max)) = (
                v > 0.0 && lambda > 0.0,
                taus.iter().cloned().reduce(f64::min),
                taus.iter().cloned().reduce(f64::max),
            ) {
                let omega = 2.0 * std::f64::consts::PI * v / lambda;
                let above = (omega * t_min).log10();
                let below = -(omega * t_max).log10();
                let unit = &self.units.time;
                if above > SPECTRUM_MARGIN_DECADES {
                    warnings.push(format!(
                        "the sliding frequency 2πv/λ = {omega:.3e} /{unit} is {above:.1} decades \
                         above the fastest relaxation (1/τ_min = {:.3e} /{unit}): every branch is \
                         glassy and the hysteresis, hence μ, nearly vanishes; check \
                         loading.velocity and the relaxation times (and their units)",
                        1.0 / t_min
                    ));
                } else if below > SPECTRUM_MARGIN_DECADES {
                    warnings.push(format!(
                        "the sliding frequency 2πv/λ = {omega:.3e} /{unit} is {below:.1} decades \
                         below the slowest relaxation (1/τ_max = {:.3e} /{unit}): every branch has \
                         relaxed and the hysteresis, hence μ, nearly vanishes; check \
                         loading.velocity and the relaxation times (and their units)",
                        1.0 / t_max
                    ));
                }
            }
        }
        if let Some(slow) = locking_advice(self) {
            warnings.push(slow);
        }
        if let Some(hint) = unit_hint(self) {
            warnings.push(hint);
        }
        if let Some(advice) = steady_augmented_lagrangian_advice(self) {
            warnings.push(advice);
        }
        warnings
    }
}

/// Advice for steady sliding with augmented-Lagrangian contact: every solve of the continuation
/// is repeated for each Uzawa update, and the penetration its tolerance leaves lowers μ. On the
/// finite-strain benchmark (scripts/reference/scenes/finite_strain_partial_contact.toml, p = 2,
/// 16 elements per λ, `contact.tolerance = 1e-3`) switched to `loading.method = "steady"`: 482
/// Newton iterations, 19.5 s and μ = 0.062412 (−2.9 % against the benchmark's extrapolated
/// 0.064303) against 43, 1.6 s and 0.063424 (−1.4 %) with Lagrange multipliers, measured one
/// after the other at a load average of 3.5 on 2 cores.
pub fn steady_augmented_lagrangian_advice(scene: &Scene) -> Option<String> {
    if scene.loading.method != super::LoadMethod::Steady
        || scene.contact.enforcement != super::Enforcement::AugmentedLagrangian
    {
        return None;
    }
    Some(
        "contact.enforcement = \"augmented_lagrangian\" with loading.method = \"steady\": every \
         solve of the steady continuation is repeated for each Uzawa update, and the penetration \
         the contact.tolerance leaves lowers μ (on the finite-strain benchmark 482 Newton \
         iterations and μ −2.9 % off, against 43 and −1.4 % with \"lagrange_multiplier\"); \
         contact.enforcement = \"lagrange_multiplier\" enforces the same contact exactly, with no \
         Uzawa loop"
            .to_string(),
    )
}

/// `K/G∞` from which displacement-based elements (`locking = "none"`, `"fbar"`) need markedly
/// more Newton iterations per step (on the sum-of-sinusoids test scene, p = 3: 1.5–1.7 times
/// those at K/G∞ = 10³ at 10⁴, 2.6–7 times at 10⁵; docs/stability.md).
pub const SLOW_NEWTON_BULK_RATIO: f64 = 1e4;

/// Advice for a nearly incompressible rubber on displacement-based elements: `K/G∞` at or
/// above [`SLOW_NEWTON_BULK_RATIO`] with `discretization.locking` other than `"mixed"`.
pub fn locking_advice(scene: &Scene) -> Option<String> {
    let ratio = scene.material.bulk_modulus() / scene.material.shear_modulus();
    let locking = scene.discretization.locking;
    if !(ratio >= SLOW_NEWTON_BULK_RATIO) || locking == super::Locking::Mixed {
        return None;
    }
    let name = match locking {
        super::Locking::None => "none",
        _ => "fbar",
    };
    Some(format!(
        "material.bulk_modulus / material.shear_modulus = K/G∞ = {ratio:.3e} with \
         discretization.locking = \"{name}\": displacement-based elements need more Newton \
         iterations per step as K/G∞ grows (and cutbacks from about 10⁵); discretization.locking \
         = \"mixed\" (degree ≥ 2, transient loading) keeps them at a few per step, or a K/G∞ \
         of 10³ (ν ≈ 0.4995) is incompressible enough for rubber friction"
    ))
}

/// A hint when the stresses look like another unit than the scene's label.
fn unit_hint(scene: &Scene) -> Option<String> {
    let mut stresses = vec![
        (
            "material.shear_modulus".to_string(),
            scene.material.shear_modulus(),
        ),
        (
            "material.bulk_modulus".to_string(),
            scene.material.bulk_modulus(),
        ),
        ("loading.pressure".to_string(), scene.loading.pressure),
    ];
    for (i, b) in scene.material.branches().iter().enumerate() {
        stresses.push((format!("material.branches[{i}].modulus"), b.modulus));
    }
    let label = scene.units.stress.as_str();
    let named = |test: &dyn Fn(f64) -> bool, factor: f64, unit: &str| {
        let hits: Vec<String> = stresses
            .iter()
            .filter(|(_, v)| test(*v))
            .map(|(k, v)| format!("{k} = {v} ({:e} {unit})", v * factor))
            .collect();
        (!hits.is_empty()).then(|| hits.join(", "))
    };
    let g = scene.material.shear_modulus();
    match label.to_ascii_lowercase().as_str() {
        // No rubber is stiffer than 10 GPa, and no contact pressure of interest is 10⁴ MPa.
        "mpa" => named(&|v| v >= 1e4, 1e-6, "MPa if it is in Pa").map(|values| {
            format!(
                "stresses that look like pascals in a scene whose units.stress is \"MPa\": \
                 {values}; 10⁴ MPa is 10 GPa, stiffer than any rubber"
            )
        }),
        // No rubber is softer than 100 Pa.
        "pa" if g < 1e2 => Some(format!(
            "stresses that look like MPa in a scene whose units.stress is \"Pa\": \
             material.shear_modulus = {g} ({:e} Pa if it is in MPa); no rubber is softer than \
             100 Pa",
            g * 1e6
        )),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Branch, Material, Scene};

    fn with(f: impl FnOnce(&mut Scene)) -> Vec<String> {
        let mut s = Scene::default_scene();
        f(&mut s);
        s.plausibility_warnings()
    }

    #[test]
    fn the_default_scene_is_plausible() {
        assert_eq!(with(|_| {}), Vec::<String>::new());
    }

    #[test]
    fn steady_sliding_with_the_augmented_lagrangian_gets_the_multiplier_advice() {
        use super::super::{Enforcement, LoadMethod};
        let advised = |w: &[String]| {
            w.iter()
                .any(|w| w.contains("\"lagrange_multiplier\" enforces"))
        };
        for (method, enforcement, expected) in [
            (LoadMethod::Steady, Enforcement::AugmentedLagrangian, true),
            (LoadMethod::Steady, Enforcement::LagrangeMultiplier, false),
            (LoadMethod::Steady, Enforcement::Penalty, false),
            (
                LoadMethod::Transient,
                Enforcement::AugmentedLagrangian,
                false,
            ),
        ] {
            let w = with(|s| {
                s.loading.method = method;
                s.contact.enforcement = enforcement;
            });
            assert_eq!(advised(&w), expected, "{method:?}, {enforcement:?}: {w:?}");
        }
    }

    #[test]
    fn displacement_based_elements_at_a_large_bulk_ratio_get_the_locking_advice() {
        use super::super::Locking;
        let set = |k: f64, locking: Locking| {
            with(|s| {
                if let Material::Viscoelastic { bulk_modulus, .. } = &mut s.material {
                    *bulk_modulus = k;
                }
                s.discretization.locking = locking;
            })
        };
        let advised = |w: &[String]| w.iter().any(|w| w.contains("locking = \"mixed\""));
        let g = Scene::default_scene().material.shear_modulus();
        for locking in [Locking::None, Locking::Fbar] {
            assert!(advised(&set(1e4 * g, locking)), "{locking:?}");
            assert!(!advised(&set(0.99e4 * g, locking)), "{locking:?}");
        }
        assert!(!advised(&set(1e9 * g, Locking::Mixed)));
        let w = set(4294967296.0 * g, Locking::None);
        assert!(
            w.iter()
                .any(|w| w.contains("K/G∞ = 4.295e9") && w.contains("locking = \"none\"")),
            "{w:?}"
        );
    }

    #[test]
    fn each_implausible_value_is_named() {
        let w = with(|s| s.loading.pressure = 3e5);
        assert!(
            w.iter()
                .any(|w| w.contains("loading.pressure") && w.contains("crushed")),
            "{w:?}"
        );
        assert!(
            w.iter()
                .any(|w| w.contains("look like pascals") && w.contains("loading.pressure = 300000")),
            "{w:?}"
        );
        let w = with(|s| s.loading.pressure = 1e-6);
        assert!(w.iter().any(|w| w.contains("barely indents")), "{w:?}");
        let w = with(|s| {
            if let Material::Viscoelastic { bulk_modulus, .. } = &mut s.material {
                *bulk_modulus = 0.5;
            }
        });
        assert!(
            w.iter().any(|w| w.contains("material.bulk_modulus")),
            "{w:?}"
        );
        let w = with(|s| s.loading.velocity = 1e4);
        assert!(w.iter().any(|w| w.contains("decades above")), "{w:?}");
        let w = with(|s| s.loading.velocity = 1e-2);
        assert!(w.iter().any(|w| w.contains("decades below")), "{w:?}");
        // Two decades either side of a spectrum from 1e-4 to 1 s are still inside.
        let w = with(|s| {
            if let Material::Viscoelastic { branches, .. } = &mut s.material {
                *branches = vec![
                    Branch {
                        modulus: 1.0,
                        relaxation_time: 1e-4,
                    },
                    Branch {
                        modulus: 1.0,
                        relaxation_time: 1.0,
                    },
                ];
            }
            s.loading.velocity = 1e5 / (2.0 * std::f64::consts::PI);
        });
        assert!(w.iter().all(|w| !w.contains("decades")), "{w:?}");
        let w = with(|s| {
            s.units.stress = "Pa".into();
        });
        assert!(w.iter().any(|w| w.contains("look like MPa")), "{w:?}");
    }
}
