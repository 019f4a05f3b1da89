//! Validation of a parsed scene: one check per section, in the order of the scene format
//! (version, geometry, surface, discretization, material, contact, loading, solver, output), then
//! the feasibility bounds on counts and derived numbers. The first failure is reported as the
//! dotted field name and the message.

use super::{
    Contact, Discretization, Enforcement, FrictionLawSpec, Geometry, LoadMethod, Loading, Material,
    Output, Scene, Solver, Surface, SCENE_VERSION,
};

/// The outcome of a check: the dotted field and the message of the first failure.
type Check = Result<(), (String, String)>;

impl Scene {
    /// Checks ranges and consistency; on failure returns the dotted field name and the message.
    pub fn validate(&self) -> Result<(), (String, String)> {
        validate_version(self.version)?;
        validate_geometry(&self.geometry)?;
        validate_surface(&self.surface, &self.geometry)?;
        validate_rough_surface(self)?;
        validate_discretization(&self.discretization, &self.geometry)?;
        validate_material(&self.material)?;
        validate_contact(self)?;
        validate_loading(&self.loading)?;
        validate_solver(&self.solver)?;
        validate_output(&self.output)?;
        validate_adaptation(self)?;
        check_feasibility(self)
    }
}

/// `discretization.adapt = "contact"`: a steady 2D run (the contact zone is stationary in the
/// surface frame only in steady sliding; in 3D the knots follow no single edge line).
fn validate_adaptation(scene: &Scene) -> Check {
    if scene.discretization.adapt != Some(super::Adapt::Contact) {
        return Ok(());
    }
    if scene.loading.method != LoadMethod::Steady {
        return err(
            "discretization.adapt",
            "\"contact\" places knots on the contact edges of the steady state and needs \
             loading.method = \"steady\"; use adapt = \"none\" with time stepping"
                .into(),
        );
    }
    if scene.geometry.dim != 2 {
        return err(
            "discretization.adapt",
            "\"contact\" is available in 2D (geometry.dim = 2); a 3D RVE takes uniform knots \
             (adapt = \"none\")"
                .into(),
        );
    }
    Ok(())
}

fn err(field: &str, msg: String) -> Check {
    Err((field.to_string(), msg))
}

/// `version` equals [`SCENE_VERSION`].
fn validate_version(version: u32) -> Check {
    if version != SCENE_VERSION {
        return err(
            "version",
            format!(
                "expected {SCENE_VERSION} (the scene format this program reads), found {version}"
            ),
        );
    }
    Ok(())
}

/// `[geometry]`: dimension 2 or 3, positive lengths, at least one period in x and z.
fn validate_geometry(g: &Geometry) -> Check {
    if g.dim != 2 && g.dim != 3 {
        return err(
            "geometry.dim",
            format!("expected 2 (plane strain) or 3, found {}", g.dim),
        );
    }
    positive("geometry.wavelength", g.wavelength)?;
    positive("geometry.height", g.height)?;
    if g.periods == 0 {
        return err(
            "geometry.periods",
            "expected at least 1 period, found 0".into(),
        );
    }
    if g.width_periods == 0 {
        return err(
            "geometry.width_periods",
            "expected at least 1 period, found 0".into(),
        );
    }
    Ok(())
}

/// `[surface]`: finite amplitudes and phases, integer harmonics ≥ 1, a 3D surface only in 3D,
/// the height below `H/2` and the slope `h/λ ≤ 0.25`.
fn validate_surface(surface: &Surface, g: &Geometry) -> Check {
    match surface {
        Surface::Flat => {}
        Surface::Sinusoid { amplitude, phase } => {
            non_negative("surface.amplitude", *amplitude)?;
            finite("surface.phase", *phase)?;
        }
        Surface::Ridges { amplitude } | Surface::EggBox { amplitude } => {
            non_negative("surface.amplitude", *amplitude)?
        }
        Surface::Spectrum { .. } | Surface::Profile { .. } | Surface::HeightMap { .. } => {}
        Surface::Sum { components } => {
            if components.is_empty() {
                return err(
                    "surface.components",
                    "expected at least one component".into(),
                );
            }
            for c in components {
                non_negative("surface.components.amplitude", c.amplitude)?;
                finite("surface.components.phase", c.phase)?;
                if c.harmonic == 0 {
                    return err(
                        "surface.components.harmonic",
                        "expected an integer ≥ 1 (wavelength λ/n), found 0".into(),
                    );
                }
            }
        }
    }
    if surface.needs_3d() && g.dim != 3 {
        return err(
            "surface.type",
            format!(
                "the surface \"{}\" is three-dimensional, but geometry.dim = {}",
                surface.name(),
                g.dim
            ),
        );
    }
    let hmax = surface.max_height();
    if hmax >= 0.5 * g.height {
        return err(
            "surface.amplitude",
            format!(
                "inconsistent geometry: the surface height {hmax} must be well below the RVE height H = {} (at most H/2)",
                g.height
            ),
        );
    }
    if hmax > 0.25 * g.wavelength {
        return err(
            "surface.amplitude",
            format!(
                "expected h/λ ≤ 0.25 (steeper surfaces fold the contact face), found h/λ = {}",
                hmax / g.wavelength
            ),
        );
    }
    Ok(())
}

/// A rough surface: a spectrum needs the `[roughness]` section, a file surface a file name;
/// other surfaces leave `[roughness]` to the commands that read it (`theory`). Heights, slopes
/// and the mesh resolution are checked on the realization (`rve::spec`).
fn validate_rough_surface(scene: &Scene) -> Check {
    match &scene.surface {
        Surface::Spectrum { .. } if scene.roughness.is_none() => err(
            "surface.type",
            "the surface \"spectrum\" realizes the scene's roughness spectrum, but the scene has no \
             [roughness] section (type = \"self_affine\", hurst, roll_off_wavenumber, …)"
                .into(),
        ),
        Surface::Profile { file, .. } | Surface::HeightMap { file } if file.as_os_str().is_empty() => {
            err(
                "surface.file",
                "expected the path of the data file (relative to the scene's folder), found \"\""
                    .into(),
            )
        }
        _ => Ok(()),
    }
}

/// `[discretization]`: degree 1 to 4, enough elements for a periodic spline of that degree, a
/// width only in 3D, a grading ≥ 1.
fn validate_discretization(d: &Discretization, g: &Geometry) -> Check {
    if !(1..=4).contains(&d.degree) {
        return err(
            "discretization.degree",
            format!("expected a degree from 1 to 4, found {}", d.degree),
        );
    }
    if d.elements_per_wavelength == 0 {
        return err(
            "discretization.elements_per_wavelength",
            "expected at least 1 element, found 0".into(),
        );
    }
    if d.elements_height == 0 {
        return err(
            "discretization.elements_height",
            "expected at least 1 element, found 0".into(),
        );
    }
    let along_x = d.elements_per_wavelength as u64 * g.periods as u64;
    if along_x < d.degree as u64 + 1 {
        return err(
            "discretization.elements_per_wavelength",
            format!(
                "a periodic spline of degree {} needs at least {} elements along the RVE, found {along_x}",
                d.degree,
                d.degree + 1
            ),
        );
    }
    if let Some(nz) = d.elements_width {
        if g.dim != 3 {
            return err(
                "discretization.elements_width",
                format!("only 3D scenes have a width, but geometry.dim = {}", g.dim),
            );
        }
        if nz < d.degree + 1 {
            return err(
                "discretization.elements_width",
                format!(
                    "a periodic spline of degree {} needs at least {} elements along z, found {nz}",
                    d.degree,
                    d.degree + 1
                ),
            );
        }
    }
    if !(d.grading.is_finite() && d.grading >= 1.0) {
        return err(
            "discretization.grading",
            format!(
                "expected a ratio ≥ 1 (top/bottom element height), found {}",
                d.grading
            ),
        );
    }
    if let Some(r) = d.adapt_ratio {
        if !(r.is_finite() && (1.0..=3.0).contains(&r)) {
            return err(
                "discretization.adapt_ratio",
                format!(
                    "expected a growth ratio from 1 to 3 between neighbouring elements, found {r}"
                ),
            );
        }
        if d.adapt != Some(super::Adapt::Contact) {
            return err(
                "discretization.adapt_ratio",
                "is the grading of adapt = \"contact\"; set discretization.adapt = \"contact\" or remove it"
                    .into(),
            );
        }
    }
    if d.edge_continuity.is_some() && d.adapt != Some(super::Adapt::Contact) {
        return err(
            "discretization.edge_continuity",
            "is the continuity at the knots of adapt = \"contact\"; set discretization.adapt = \"contact\" or remove it"
                .into(),
        );
    }
    Ok(())
}

/// `[material]`: positive moduli and relaxation times, consistent temperature fields.
fn validate_material(m: &Material) -> Check {
    positive("material.shear_modulus", m.shear_modulus())?;
    positive("material.bulk_modulus", m.bulk_modulus())?;
    if let Material::Viscoelastic { branches, .. } = m {
        for (i, b) in branches.iter().enumerate() {
            positive(&format!("material.branches[{i}].modulus"), b.modulus)?;
            positive(
                &format!("material.branches[{i}].relaxation_time"),
                b.relaxation_time,
            )?;
        }
    }
    m.temperature_shift()?;
    Ok(())
}

/// `[contact]`: a penalty stiff enough for the nominal pressure, a positive tolerance, a
/// non-negative friction coefficient, sliding for friction, at least one Uzawa update.
fn validate_contact(scene: &Scene) -> Check {
    let c: &Contact = &scene.contact;
    positive("contact.penalty", c.penalty)?;
    // The penalty penetration under the nominal pressure must stay small against the surface
    // (Lagrange multipliers leave none, whatever the complementarity parameter).
    let eps = scene.penalty_stiffness();
    let scale = scene.gap_scale();
    if c.enforcement != Enforcement::LagrangeMultiplier
        && scene.loading.pressure / eps > 0.1 * scale
    {
        return err(
            "contact.penalty",
            format!(
                "the penalty penetration p0/ε = {:.3e} exceeds 10 % of the surface amplitude {scale:.3e} \
                 (ε = penalty·G∞/λ); expected penalty ≥ {:.3e}",
                scene.loading.pressure / eps,
                10.0 * scene.loading.pressure * scene.geometry.wavelength
                    / (scene.material.shear_modulus() * scale)
            ),
        );
    }
    positive("contact.tolerance", c.tolerance)?;
    if let Some(FrictionLawSpec::Constant { coefficient }) = c.friction {
        if !(coefficient.is_finite() && coefficient >= 0.0) {
            return err(
                "contact.friction",
                format!("expected a finite coefficient >= 0, found {coefficient:e}"),
            );
        }
    }
    if c.friction.is_some() {
        positive("contact.slip_regularization", c.slip_regularization())?;
        if !(scene.loading.velocity.is_finite() && scene.loading.velocity > 0.0) {
            return err(
                "contact.friction",
                "friction needs loading.velocity > 0 (the regularization speed is \
                 contact.slip_regularization·|loading.velocity|)"
                    .into(),
            );
        }
    }
    if c.max_uzawa == 0 {
        return err(
            "contact.max_uzawa",
            "expected at least 1 update, found 0".into(),
        );
    }
    Ok(())
}

/// `[loading]`: a positive pressure, non-negative velocity and hold time, enough steps, positive
/// steady-state tolerances, a sliding velocity for the steady method.
// `!(v > 0.0)` also rejects NaN.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn validate_loading(l: &Loading) -> Check {
    positive("loading.pressure", l.pressure)?;
    non_negative("loading.velocity", l.velocity)?;
    non_negative("loading.hold_time", l.hold_time)?;
    if l.pressure_steps == 0 {
        return err(
            "loading.pressure_steps",
            "expected at least 1 step, found 0".into(),
        );
    }
    if l.steps_per_period < 2 {
        return err(
            "loading.steps_per_period",
            format!(
                "expected at least 2 steps per period, found {}",
                l.steps_per_period
            ),
        );
    }
    positive("loading.steady_tolerance", l.steady_tolerance)?;
    if l.steady_shifts == 0 {
        return err(
            "loading.steady_shifts",
            "expected at least 1 surface position, found 0".into(),
        );
    }
    if l.method == LoadMethod::Steady && !(l.velocity > 0.0) {
        return err(
            "loading.velocity",
            format!(
                "loading.method = \"steady\" solves the state of steady sliding and needs a \
                 velocity > 0, found {}",
                l.velocity
            ),
        );
    }
    if let Some(a) = l.steady_tolerance_absolute {
        positive("loading.steady_tolerance_absolute", a)?;
    }
    Ok(())
}

/// `[solver]`: positive tolerances, at least one Newton iteration.
fn validate_solver(s: &Solver) -> Check {
    positive("solver.rtol", s.rtol)?;
    positive("solver.atol", s.atol)?;
    if let Some(t) = s.steady_band_tolerance {
        if !(0.0..1.0).contains(&t) {
            return err(
                "solver.steady_band_tolerance",
                format!("expected a relative weight in [0, 1), found {t}"),
            );
        }
    }
    if s.max_newton == 0 {
        return err(
            "solver.max_newton",
            "expected at least 1 iteration, found 0".into(),
        );
    }
    Ok(())
}

/// `[output]`: 2 to 32 face samples per element and direction.
fn validate_output(o: &Output) -> Check {
    if let Some(n) = o.face_samples {
        if !(2..=32).contains(&n) {
            return err(
                "output.face_samples",
                format!("expected 2 to 32 samples per face element and direction, found {n}"),
            );
        }
    }
    Ok(())
}

/// Bounds on every count and on the derived numbers, so that no run overflows an index,
/// allocates without limit, or loops for ever (the limits are far beyond any useful run).
fn check_feasibility(scene: &Scene) -> Check {
    feasible_mesh(scene)?;
    feasible_iterations(scene)?;
    feasible_derived_numbers(scene)
}

/// `value ≤ limit`, else the field with the limit and what it bounds.
fn at_most(field: &str, value: u64, limit: u64, why: &str) -> Check {
    if value > limit {
        Err((
            field.to_string(),
            format!("expected at most {limit} ({why}), found {value}"),
        ))
    } else {
        Ok(())
    }
}

/// The periods, the elements per direction and along the RVE, the grading, and the DOFs within
/// PETSc's 32-bit indices.
fn feasible_mesh(scene: &Scene) -> Check {
    let (g, d) = (&scene.geometry, &scene.discretization);
    at_most(
        "geometry.periods",
        g.periods.into(),
        4096,
        "periods of the RVE",
    )?;
    at_most(
        "geometry.width_periods",
        g.width_periods.into(),
        4096,
        "periods of the RVE",
    )?;
    let mesh = "elements of one direction";
    at_most(
        "discretization.elements_per_wavelength",
        d.elements_per_wavelength.into(),
        100_000,
        mesh,
    )?;
    at_most(
        "discretization.elements_height",
        d.elements_height.into(),
        100_000,
        mesh,
    )?;
    if let Some(nz) = d.elements_width {
        at_most("discretization.elements_width", nz.into(), 1_000_000, mesh)?;
    }
    at_most(
        "discretization.elements_per_wavelength",
        d.elements_per_wavelength as u64 * g.periods as u64,
        1_000_000,
        "elements along the RVE, elements_per_wavelength × periods",
    )?;
    if d.grading > 1e6 {
        return err(
            "discretization.grading",
            format!("expected a ratio of at most 1e6, found {:e}", d.grading),
        );
    }
    let size = scene.size_estimate();
    if size.dofs > i32::MAX as u64 {
        return err(
            "discretization.elements_per_wavelength",
            format!(
                "the mesh has about {} DOFs, more than the 32-bit indices of PETSc hold ({})",
                size.dofs,
                i32::MAX
            ),
        );
    }
    Ok(())
}

/// The steps, periods, cutbacks, Uzawa updates and Newton iterations, and the relative
/// tolerances below 1.
fn feasible_iterations(scene: &Scene) -> Check {
    let (l, c, s) = (&scene.loading, &scene.contact, &scene.solver);
    at_most(
        "loading.pressure_steps",
        l.pressure_steps.into(),
        1_000_000,
        "steps",
    )?;
    at_most(
        "loading.steps_per_period",
        l.steps_per_period.into(),
        1_000_000,
        "steps",
    )?;
    at_most(
        "loading.sliding_periods",
        l.sliding_periods.into(),
        100_000,
        "periods",
    )?;
    at_most(
        "loading.max_cutbacks",
        l.max_cutbacks.into(),
        50,
        "successive halvings; 50 leave 1e-15 of a step",
    )?;
    at_most(
        "contact.max_uzawa",
        c.max_uzawa.into(),
        10_000,
        "updates per step",
    )?;
    at_most(
        "solver.max_newton",
        s.max_newton.into(),
        10_000,
        "iterations per solve",
    )?;
    if s.rtol >= 1.0 {
        return err(
            "solver.rtol",
            format!("expected a relative tolerance below 1, found {:e}", s.rtol),
        );
    }
    if !(c.tolerance >= 1e-14 && c.tolerance < 1.0) {
        return err(
            "contact.tolerance",
            format!(
                "expected a relative gap tolerance from 1e-14 to below 1, found {:e}",
                c.tolerance
            ),
        );
    }
    Ok(())
}

/// `v` is a positive, normal floating-point number, else the field with what `v` is.
fn normal(field: &str, what: &str, v: f64) -> Check {
    if v.is_normal() && v > 0.0 {
        Ok(())
    } else {
        Err((
            field.to_string(),
            format!(
                "{what} = {v:e} is not a positive, normal floating-point number; rescale the units"
            ),
        ))
    }
}

/// The derived numbers are normal floating-point numbers (penalty stiffness, gap tolerance,
/// absolute Newton tolerance, time step, top area), and the plate load is well above the
/// absolute Newton tolerance.
// `!(load >= floor)` also rejects NaN.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn feasible_derived_numbers(scene: &Scene) -> Check {
    let (l, c, s) = (&scene.loading, &scene.contact, &scene.solver);
    normal(
        "contact.penalty",
        "the penalty stiffness ε = penalty·G∞/λ",
        scene.penalty_stiffness(),
    )?;
    normal(
        "contact.tolerance",
        "the gap tolerance δ = tolerance·h",
        c.tolerance * scene.gap_scale(),
    )?;
    normal(
        "solver.atol",
        "the absolute Newton tolerance atol·G∞·λ^(dim−1)",
        s.atol * scene.force_scale(),
    )?;
    if let Some(dt) = scene.sliding_time_step(l.steps_per_period) {
        normal(
            "loading.velocity",
            "the sliding time step λ/(v·steps_per_period)",
            dt,
        )?;
    }
    let top_area = scene.top_area();
    normal("geometry.wavelength", "the top area of the RVE", top_area)?;
    let load = l.pressure * top_area;
    let floor = 1e3 * s.atol * scene.force_scale();
    if !(load >= floor) {
        return err(
            "loading.pressure",
            format!(
                "the plate load p0·A = {load:.3e} is below 1000 × the absolute Newton tolerance \
                 (solver.atol·G∞·λ^(dim−1) = {:.3e}): Newton would accept the unloaded state; raise \
                 loading.pressure or lower solver.atol",
                s.atol * scene.force_scale()
            ),
        );
    }
    Ok(())
}

fn positive(field: &str, v: f64) -> Check {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((
            field.to_string(),
            format!("expected a positive number, found {v}"),
        ))
    }
}

fn non_negative(field: &str, v: f64) -> Check {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err((
            field.to_string(),
            format!("expected a non-negative number, found {v}"),
        ))
    }
}

fn finite(field: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err((
            field.to_string(),
            format!("expected a finite number, found {v}"),
        ))
    }
}
