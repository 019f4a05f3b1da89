//! The solver policy: which linear solver each kind of system gets by default, and from which
//! size on. Options on the command line or in the scene always win; the defaults set here are
//! removed when the run that set them ends ([`super::DefaultsScope`]).
//!
//! | system | default |
//! |---|---|
//! | displacement (and plate) up to [`ITERATIVE_ABOVE`] unknowns | MUMPS LU ([`direct_defaults`]) |
//! | displacement above it | FGMRES + field split with GAMG ([`scalable_solver_options`]) |
//! | contact multipliers up to [`MULTIPLIERS_ITERATIVE_ABOVE`] | MUMPS LU, which pivots |
//! | contact multipliers above it | FGMRES + Schur split ([`scalable_saddle_point_options`]) |
//! | mixed u/p (a pressure field), up to [`ITERATIVE_ABOVE`] | MUMPS LU |
//! | mixed u/p above it, without contact multipliers | FGMRES + Schur split, GAMG on the displacement, the scaled pressure mass matrix for the Schur complement ([`scalable_mixed_options`]) |
//! | mixed u/p with contact multipliers | MUMPS LU at any size |
//! | steady sliding | [`steady_defaults`]: Newton with the line-coupled tangent, or Jacobian-free Newton–Krylov with the local tangent |
//!
//! `-iterative_above N` moves both thresholds.

use super::{Petsc, PetscError, Result};

/// The longest insertion sequence declared for COO insertion of the Jacobian (the pattern's
/// non-zeros plus every element block's entries), about 1.2 GB of PETSc's maps: beyond it the
/// Jacobian is filled by `MatSetValues`.
pub const COO_MAX_ENTRIES: usize = 50_000_000;

/// Bytes per declared COO entry: about 24 inside PETSc, 8 for the values of an evaluation.
pub const COO_BYTES_PER_ENTRY: u64 = 32;

/// What a run's systems are, for [`factors_by_default`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SystemKind {
    pub unknowns: usize,
    /// Contact multipliers among the unknowns.
    pub multipliers: bool,
    /// A pressure field (mixed u/p).
    pub mixed: bool,
    /// Steady sliding, with its tangent.
    pub steady: Option<crate::scene::SteadyTangent>,
}

/// Whether the defaults of this policy factor the system's matrix by MUMPS (options on the
/// command line or in the scene, and `-iterative_above`, are not looked at): what the memory
/// check of a run adds the factors for.
pub fn factors_by_default(kind: SystemKind) -> bool {
    use crate::scene::SteadyTangent;
    let small = kind.unknowns <= ITERATIVE_ABOVE;
    match kind.steady {
        Some(SteadyTangent::Line | SteadyTangent::Band) => true,
        Some(SteadyTangent::Local) => small || kind.multipliers || kind.mixed,
        None => {
            small
                || (kind.multipliers && kind.mixed)
                || (kind.multipliers && kind.unknowns <= MULTIPLIERS_ITERATIVE_ABOVE)
        }
    }
}

/// Unknowns above which the linear solver is, by default, the scalable one
/// ([`scalable_solver_options`]); the option `-iterative_above N` moves the threshold. Below it a
/// sparse direct factorization is faster on one or two cores (3D p = 2: at 2·10⁴ unknowns MUMPS
/// still takes less CPU time than the multigrid path), and its memory still fits.
pub const ITERATIVE_ABOVE: usize = 30_000;

/// Unknowns above which a system with contact multipliers takes the Schur split of
/// [`scalable_saddle_point_options`] by default (`-iterative_above N` moves it as well). Its
/// Krylov iterations grow with the mesh (48 per Newton iteration at 6·10³ unknowns, 105 at
/// 3·10⁴, 3D egg box), so up to here MUMPS is faster (2.6× less CPU time at 3·10⁴, where it
/// needs 2.0 GB against 0.4 GB): the split is the default only where the factorization's memory
/// (about 4 GB at 5·10⁴ unknowns in 3D, growing faster than linearly) stops fitting a node.
pub const MULTIPLIERS_ITERATIVE_ABOVE: usize = 100_000;

/// The scalable linear solver: flexible GMRES (to 1e-8) preconditioned by a multiplicative field
/// split. Its displacement block (node block size, rigid-body near-null space) is one V-cycle of
/// smoothed-aggregation multigrid (GAMG) on the unsquared graph with three Chebyshev-accelerated
/// SOR sweeps per level (SOR, unlike Jacobi smoothing, keeps the iteration count near 40 at
/// K/G∞ = 1000, docs/scaling.md; the tiny diagonal shift keeps SOR defined on coarse nodes whose
/// aggregate cannot carry rotations); the plate DOF, coupled to every control point near the top,
/// is its own field (point Jacobi), so that it neither enters the aggregation graph nor breaks
/// the node blocks. Without fields: GAMG on the whole operator.
pub fn scalable_solver_options(with_fields: bool) -> &'static str {
    if with_fields {
        "-ksp_type fgmres -ksp_gmres_restart 100 -ksp_rtol 1e-8 \
         -pc_type fieldsplit -pc_fieldsplit_type multiplicative \
         -fieldsplit_displacement_ksp_type preonly -fieldsplit_displacement_pc_type gamg \
         -fieldsplit_displacement_pc_gamg_square_graph 0 \
         -fieldsplit_displacement_mg_levels_pc_type sor \
         -fieldsplit_displacement_mg_levels_ksp_max_it 3 \
         -fieldsplit_displacement_mg_levels_pc_sor_diagonal_shift 1e-12 \
         -fieldsplit_plate_ksp_type preonly -fieldsplit_plate_pc_type jacobi"
    } else {
        "-ksp_type fgmres -ksp_gmres_restart 100 -ksp_rtol 1e-8 -pc_type gamg"
    }
}

/// The Schur-complement part of [`scalable_saddle_point_options`].
const SCHUR_SPLIT: &str = "-pc_fieldsplit_type schur -pc_fieldsplit_schur_fact_type upper \
     -pc_fieldsplit_schur_precondition selfp \
     -fieldsplit_constraint_ksp_type preonly -fieldsplit_constraint_pc_type lu \
     -fieldsplit_constraint_pc_factor_mat_solver_type mumps";

/// The scalable linear solver of a saddle point with contact multipliers: the field split of
/// [`scalable_solver_options`] between the displacement and the merged remaining unknowns
/// ([`super::split::saddle_point_fields`]: plate DOF and multipliers, the split
/// "constraint"), as a Schur-complement factorization instead of a multiplicative sweep. The
/// displacement block `A₀₀` keeps its GAMG V-cycle; the Schur complement
/// `S = A₁₁ − A₁₀ A₀₀⁻¹ A₀₁` is preconditioned by its assembled approximation
/// `Ŝ = A₁₁ − A₁₀ diag(A₀₀)⁻¹ A₀₁` (`selfp`), factored by MUMPS (one row per contact control
/// point and the plate: small). The rows of inactive contact nodes are `m_A λ_A` with no
/// displacement coupling, so that `Ŝ` is exact on them.
pub fn scalable_saddle_point_options() -> String {
    saddle_point_options(SCHUR_SPLIT)
}

/// The Schur-complement part of [`scalable_mixed_options`].
const MIXED_SCHUR_SPLIT: &str = "-pc_fieldsplit_type schur -pc_fieldsplit_schur_fact_type upper \
     -pc_fieldsplit_schur_precondition user \
     -fieldsplit_constraint_ksp_type preonly -fieldsplit_constraint_pc_type lu \
     -fieldsplit_constraint_pc_factor_mat_solver_type mumps";

/// The scalable linear solver of the mixed u/p saddle point (a pressure field, no contact
/// multipliers): the Schur-complement split of [`scalable_saddle_point_options`] between the
/// displacement (GAMG V-cycle, node blocks, rigid-body near-null space) and the merged plate DOF
/// and pressures ([`super::split::saddle_point_fields`]), with the Schur complement
/// `S = A₁₁ − A₁₀ A₀₀⁻¹ A₀₁` preconditioned by the system's assembled approximation
/// (`user`, [`crate::assembly::NonlinearSystem::schur_approximation`]): the pressure mass
/// matrix scaled by `−s² (1/K + 3/(4 G_Δt))`, spectrally equivalent to `S` uniformly in `K/G`
/// and in the mesh (docs/theory.md), factored by MUMPS (one row per pressure unknown, about a
/// 24th of the displacement DOFs in 3D). `-pc_fieldsplit_schur_precondition selfp` takes the
/// diagonal approximation `A₁₁ − A₁₀ diag(A₀₀)⁻¹ A₀₁` instead (docs/scaling.md compares them).
pub fn scalable_mixed_options() -> String {
    saddle_point_options(MIXED_SCHUR_SPLIT)
}

/// The options of [`scalable_solver_options`] without its multiplicative split and its plate
/// field, followed by the Schur split `schur`.
fn saddle_point_options(schur: &str) -> String {
    let mut options: Vec<String> = super::parse_options(scalable_solver_options(true))
        .into_iter()
        .filter(|(name, _)| {
            name != "-pc_fieldsplit_type" && !name.starts_with("-fieldsplit_plate_")
        })
        .map(|(name, value)| match value {
            Some(v) => format!("{name} {v}"),
            None => name,
        })
        .collect();
    options.push(schur.to_string());
    options.join(" ")
}

/// Whether a system of `n` unknowns gets the scalable solver by default: more than
/// [`ITERATIVE_ABOVE`] unknowns (or `-iterative_above`), and neither `-ksp_type` nor `-pc_type`
/// given.
pub fn wants_scalable(n: usize) -> Result<bool> {
    wants_scalable_above(n, ITERATIVE_ABOVE)
}

/// [`wants_scalable`] with `threshold` in place of [`ITERATIVE_ABOVE`] (`-iterative_above`
/// still overrides it).
fn wants_scalable_above(n: usize, threshold: usize) -> Result<bool> {
    if super::has_option("-ksp_type")? || super::has_option("-pc_type")? {
        return Ok(false);
    }
    let above = super::int_option("-iterative_above")?.map_or(threshold as i64, |v| v.max(0));
    Ok(n as i64 > above)
}

/// Sets the scalable solver's options as defaults when the system has more than
/// `threshold` unknowns (or `-iterative_above`) and neither `-ksp_type` nor `-pc_type`
/// chose a solver; below it, or with a chosen solver, nothing (see [`direct_defaults`]). A run
/// removes the defaults it set when it ends ([`super::DefaultsScope`]), so that each run of a
/// process (a sweep's points, companion runs on coarser meshes) chooses for its own size.
pub(super) fn scalable_defaults(n: usize, threshold: usize, options: &str) -> Result<bool> {
    if !wants_scalable_above(n, threshold)? {
        return Ok(false);
    }
    for (name, value) in super::parse_options(options) {
        super::set_default_option(&name, value.as_deref())?;
    }
    Ok(true)
}

/// The direct solver, for the systems that do not take the scalable one: small ones, and the
/// mixed formulation's saddle point (a "pressure" field) with contact multipliers at any size,
/// for which no Schur split combines the two constraint fields yet (contact multipliers alone,
/// whose rows of active nodes have a zero diagonal, take the Schur split of
/// [`scalable_saddle_point_options`] above [`MULTIPLIERS_ITERATIVE_ABOVE`]; pressures alone the
/// one of [`scalable_mixed_options`] above [`ITERATIVE_ABOVE`]).
/// Unless the options chose a solver,
/// `-ksp_type preonly -pc_type lu` by MUMPS, which runs on several ranks. Contact multipliers
/// (`pivoting`) are factored by MUMPS, which pivots, also when the options chose LU without
/// naming the factorization: PETSc's own LU does not pivot and fails on their zero diagonal in a
/// fill-reducing order.
/// PETSc's own default, GMRES with ILU(0) to a relative 1e-5, gives Newton directions too
/// inexact for near-incompressible rubber: a 3D egg box at 7 600 DOFs with penalty contact
/// stalls in its first pressure step with it.
pub(super) fn direct_defaults(pivoting: bool) -> Result<()> {
    let chosen = super::has_option("-ksp_type")? || super::has_option("-pc_type")?;
    if !chosen {
        super::set_default_option("-ksp_type", Some("preonly"))?;
        super::set_default_option("-pc_type", Some("lu"))?;
    }
    if pivoting || !chosen {
        super::set_default_option("-pc_factor_mat_solver_type", Some("mumps"))?;
    }
    Ok(())
}

/// The PETSc defaults of steady sliding with the band of the line coupling
/// (`solver.steady_tangent = "band"`): Jacobian-free Newton–Krylov, GMRES to 1e-5, the band
/// factored by MUMPS at any size and reused for ten Newton iterations across the
/// continuation's solves (`-snes_lag_jacobian 10` and `-snes_lag_preconditioner 10`, both
/// persisting). The residual products dominate the cost: on a 3.6·10³-DOF egg box the band
/// refactored at every iteration took 4.9 GMRES iterations per Newton step, reused for five
/// 6.1, for ten 7.9, never refactored 14.8, the local tangent never refactored 25.6; one
/// V-cycle of GAMG on the band 63–83 (docs/steady-sliding.md, the band).
fn banded_defaults(petsc: &Petsc) -> Result<()> {
    petsc.set_default_option("-snes_mf_operator", None)?;
    if !petsc.has_option("-pc_type")? {
        petsc.set_default_options("-ksp_type gmres -pc_type lu")?;
        petsc.set_default_option("-pc_factor_mat_solver_type", Some("mumps"))?;
    }
    petsc.set_default_options(
        "-ksp_gmres_restart 200 -ksp_max_it 400 -ksp_rtol 1e-5 -snes_max_linear_solve_fail 50 \
         -snes_lag_jacobian 10 -snes_lag_jacobian_persists \
         -snes_lag_preconditioner 10 -snes_lag_preconditioner_persists",
    )
}

/// Default PETSc options of a steady solve with viscoelastic rubber (options on the command line
/// or in the scene win). With the line-coupled tangent: Newton with the exact Jacobian factored
/// by MUMPS, unless `-snes_mf_operator` asks for the Jacobian-free solve with it as
/// preconditioner. With the local tangent: Jacobian-free Newton–Krylov with the factored local
/// tangent as preconditioner: factored for systems of up to
/// [`ITERATIVE_ABOVE`] unknowns (`-iterative_above`), beyond them (and without a
/// saddle point, i.e. contact multipliers or a pressure field) the scalable field split of
/// [`scalable_solver_options`] on the local tangent.
pub fn steady_defaults(
    petsc: &Petsc,
    line_tangent: bool,
    banded: bool,
    unknowns: usize,
    saddle_point: bool,
) -> std::result::Result<(), String> {
    let text = |e: PetscError| e.to_string();
    if banded {
        return banded_defaults(petsc).map_err(text);
    }
    let scalable = !line_tangent && !saddle_point && wants_scalable(unknowns).map_err(text)?;
    if line_tangent {
        if !petsc.has_option("-snes_mf_operator").map_err(text)? {
            if !petsc.has_option("-pc_type").map_err(text)? {
                petsc
                    .set_default_options("-ksp_type preonly -pc_type lu")
                    .map_err(text)?;
            }
            return petsc
                .set_default_option("-pc_factor_mat_solver_type", Some("mumps"))
                .map_err(text);
        }
    } else {
        petsc
            .set_default_option("-snes_mf_operator", None)
            .map_err(text)?;
    }
    if !scalable && !petsc.has_option("-pc_type").map_err(text)? {
        petsc
            .set_default_options("-ksp_type gmres -pc_type lu")
            .map_err(text)?;
    }
    // A GMRES solve that stops short of its tolerance still gives a descent direction: Newton
    // goes on with it (inexact Newton) instead of failing the step. The local-tangent
    // preconditioner omits the history coupling along the material lines, which dominates for
    // stiff compounds (G0/G∞ ≈ 100, relaxation times near λ/v): on such a 20-branch compound the
    // surface-position continuation failed with DIVERGED_LINEAR_SOLVE and finished with this.
    petsc
        .set_default_options(
            "-ksp_gmres_restart 200 -ksp_max_it 400 -ksp_rtol 1e-5 -snes_max_linear_solve_fail 50",
        )
        .map_err(text)?;
    if scalable {
        // After the inexact-Newton settings above, which keep their values.
        petsc
            .set_default_options(scalable_solver_options(true))
            .map_err(text)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{scalable_mixed_options, scalable_saddle_point_options};
    use crate::petsc::parse_options;

    #[test]
    fn the_mixed_split_is_the_saddle_point_split_with_the_assembled_schur_approximation() {
        let mixed = parse_options(&scalable_mixed_options());
        let contact = parse_options(&scalable_saddle_point_options());
        let value = |options: &[(String, Option<String>)], name: &str| {
            options
                .iter()
                .find(|(n, _)| n == name)
                .and_then(|(_, v)| v.clone())
        };
        assert_eq!(
            value(&mixed, "-pc_fieldsplit_schur_precondition").as_deref(),
            Some("user")
        );
        assert_eq!(
            value(&contact, "-pc_fieldsplit_schur_precondition").as_deref(),
            Some("selfp")
        );
        assert_eq!(
            value(&mixed, "-pc_fieldsplit_type").as_deref(),
            Some("schur")
        );
        assert_eq!(
            value(&mixed, "-fieldsplit_displacement_pc_type").as_deref(),
            Some("gamg")
        );
        assert_eq!(
            value(&mixed, "-fieldsplit_constraint_ksp_type").as_deref(),
            Some("preonly")
        );
        // One field-split type, no plate field (the plate joins the constraint split).
        assert_eq!(
            mixed
                .iter()
                .filter(|(n, _)| n == "-pc_fieldsplit_type")
                .count(),
            1
        );
        assert!(mixed
            .iter()
            .all(|(n, _)| !n.starts_with("-fieldsplit_plate_")));
        // Apart from the Schur complement's preconditioner the two splits are the same.
        let without = |options: &[(String, Option<String>)]| -> Vec<(String, Option<String>)> {
            options
                .iter()
                .filter(|(n, _)| n != "-pc_fieldsplit_schur_precondition")
                .cloned()
                .collect()
        };
        assert_eq!(without(&mixed), without(&contact));
    }

    /// The memory check's view of the policy follows the table at the top of this file.
    #[test]
    fn what_the_defaults_factor() {
        use super::{factors_by_default, SystemKind, ITERATIVE_ABOVE, MULTIPLIERS_ITERATIVE_ABOVE};
        use crate::scene::SteadyTangent;
        let kind = |unknowns, multipliers, mixed, steady| SystemKind {
            unknowns,
            multipliers,
            mixed,
            steady,
        };
        let big = ITERATIVE_ABOVE + 1;
        assert!(factors_by_default(kind(
            ITERATIVE_ABOVE,
            false,
            false,
            None
        )));
        assert!(!factors_by_default(kind(big, false, false, None)));
        assert!(factors_by_default(kind(big, true, false, None)));
        assert!(!factors_by_default(kind(
            MULTIPLIERS_ITERATIVE_ABOVE + 1,
            true,
            false,
            None
        )));
        assert!(factors_by_default(kind(10 * big, true, true, None)));
        assert!(!factors_by_default(kind(big, false, true, None)));
        for t in [SteadyTangent::Line, SteadyTangent::Band] {
            assert!(factors_by_default(kind(10 * big, false, false, Some(t))));
        }
        assert!(!factors_by_default(kind(
            big,
            false,
            false,
            Some(SteadyTangent::Local)
        )));
        assert!(factors_by_default(kind(
            big,
            true,
            false,
            Some(SteadyTangent::Local)
        )));
    }
}
