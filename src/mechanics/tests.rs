//! Verification of the solid kernel and the dense Newton driver.
//!
//! - element tangent vs central differences of the element residual and residual vs central
//!   differences of the element energy: 2D/3D, p = 1…3, standard and F-bar, Neo-Hookean
//!   (K/μ = 10, 1000) and viscoelastic (nonzero old history, Δt > 0), random displacements with
//!   |∇u| up to ≈ 0.3 on distorted rational elements;
//! - patch test (affine displacement on a distorted net: zero residual at interior DOFs), rigid
//!   rotation (zero element residual), non-physical input;
//! - volumetric locking: plane-strain cantilever at ν = 0.4999 under a small tip shear, tip
//!   deflection under h-refinement against the Timoshenko beam value.

use nalgebra::{DVector, Matrix2, Matrix3, Rotation3, Vector3};

use super::*;
use crate::iga::{Domain, ElementEvaluator, Grading, Patch, Side, Space};
use crate::material::{Material, NeoHookean, NeoHookeanParams, Viscoelastic, ViscoelasticParams};
use crate::testing::{check_gradient, check_jacobian, SeededRng};

pub(super) fn neo_hookean(bulk: f64) -> NeoHookean {
    NeoHookean::new(NeoHookeanParams {
        shear_modulus: 1.0,
        bulk_modulus: bulk,
    })
    .unwrap()
}

pub(super) fn viscoelastic() -> Viscoelastic {
    Viscoelastic::new(ViscoelasticParams {
        long_term_shear_modulus: 1.0,
        bulk_modulus: 20.0,
        prony_moduli: vec![0.7, 1.5],
        relaxation_times: vec![0.3, 2.0],
    })
    .unwrap()
}

/// A distorted, rational patch of degree `p` (2D: graded rectangle 2 × 1; 3D: unit cube).
pub(super) fn distorted_patch(dim: usize, p: usize, rational: bool) -> Patch {
    let mut patch = if dim == 2 {
        Patch::rectangle(
            2.0,
            1.0,
            p,
            [3, 3],
            &Grading::Geometric { ratio: 1.2 },
            false,
        )
        .unwrap()
    } else {
        Patch::cuboid([1.0, 1.0, 1.0], p, [3, 2, 3], &Grading::Uniform, false).unwrap()
    };
    patch
        .distort_interior(0.04 / p as f64, 17 + p as u64)
        .unwrap();
    if rational {
        patch.perturb_weights(0.25, 5 + p as u64).unwrap();
    }
    patch
}

/// Local displacements `u_a = H X_a + noise` with `h_max/2 ≤ |H_ij| ≤ h_max` and noise of `noise` × extent.
pub(super) fn random_displacement(
    patch: &Patch,
    cps: &[usize],
    dim: usize,
    rng: &mut SeededRng,
    h_max: f64,
    noise: f64,
) -> Vec<f64> {
    let mut h = [[0.0; 3]; 3];
    for row in h.iter_mut().take(dim) {
        for v in row.iter_mut().take(dim) {
            let r = rng.symmetric(1.0);
            *v = h_max * (0.5 + 0.5 * r.abs()).copysign(r);
        }
    }
    let mut u = vec![0.0; cps.len() * dim];
    for (a, &cp) in cps.iter().enumerate() {
        let x = patch.unique_control_point(cp);
        for i in 0..dim {
            let hx: f64 = (0..dim).map(|j| h[i][j] * x[j]).sum();
            u[a * dim + i] = hx + noise * rng.symmetric(1.0);
        }
    }
    u
}

/// Largest `|∂u_i/∂X_J|` over the element's points.
pub(super) fn max_displacement_gradient(
    ev: &crate::iga::ElementValues,
    u: &[f64],
    dim: usize,
) -> f64 {
    let mut m: f64 = 0.0;
    for qp in ev.points() {
        for i in 0..dim {
            for j in 0..dim {
                let g: f64 = (0..ev.n_basis())
                    .map(|a| u[a * dim + i] * qp.gradients[a][j])
                    .sum();
                m = m.max(g.abs());
            }
        }
    }
    m
}

pub(super) fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

struct FdErrors {
    tangent: f64,
    energy: f64,
    grad_u: f64,
}

/// Relative errors of the tangent (vs central differences of the residual) and of the residual
/// (vs central differences of the energy) on one element.
#[allow(clippy::too_many_arguments)]
fn fd_check<M: Material>(
    material: &M,
    dim: usize,
    p: usize,
    locking: Locking,
    viscous: bool,
    seed: u64,
) -> FdErrors {
    let patch = distorted_patch(dim, p, true);
    let mut evaluator = ElementEvaluator::new(&patch, Domain::Volume, None).unwrap();
    let element = if dim == 2 { 4 } else { 10 };
    let ev = evaluator.evaluate(element).clone();
    let kernel = SolidKernel::new(material, dim, locking);
    let n = ev.n_basis() * dim;
    let mut rng = SeededRng::new(seed);
    let hist = kernel.history_len(&ev);
    let dt = if viscous { 0.15 } else { 0.0 };
    // Old history from a previous step at another deformation.
    let mut history_old = vec![0.0; hist];
    if viscous {
        let u0 = random_displacement(&patch, &ev.control_points, dim, &mut rng, 0.2, 0.01);
        let zero = vec![0.0; hist];
        let mut r = vec![0.0; n];
        kernel
            .residual(&ev, &u0, dt, &zero, &mut history_old, &mut r)
            .unwrap();
        assert!(max_abs(&history_old) > 1e-3, "history is nonzero");
    }
    let u = random_displacement(&patch, &ev.control_points, dim, &mut rng, 0.2, 0.015);
    let grad_u = max_displacement_gradient(&ev, &u, dim);
    let mut r = vec![0.0; n];
    let mut k = vec![0.0; n * n];
    let mut h_new = vec![0.0; hist];
    kernel
        .residual_and_tangent(&ev, &u, dt, &history_old, &mut h_new, &mut r, &mut k)
        .unwrap();
    // Residual of the tangent call equals the residual call.
    let mut r2 = vec![0.0; n];
    let mut h_new2 = vec![0.0; hist];
    kernel
        .residual(&ev, &u, dt, &history_old, &mut h_new2, &mut r2)
        .unwrap();
    for i in 0..n {
        assert!((r[i] - r2[i]).abs() <= 1e-13 * max_abs(&r).max(1.0));
    }
    assert_eq!(h_new, h_new2);

    let step = 1e-6;
    let tangent = check_jacobian(&u, &k, n, step, |up, rp| {
        kernel.residual(&ev, up, dt, &history_old, &mut h_new, rp)
    })
    .unwrap();
    let energy =
        check_gradient(&u, &r, step, |up| kernel.energy(&ev, up, dt, &history_old)).unwrap();
    FdErrors {
        tangent: tangent.relative_error,
        energy: energy.relative_error,
        grad_u,
    }
}

#[test]
fn tangent_and_residual_match_finite_differences() {
    let soft = neo_hookean(10.0);
    let stiff = neo_hookean(1000.0);
    let visco = viscoelastic();
    let mut worst_tangent: f64 = 0.0;
    let mut worst_energy: f64 = 0.0;
    let mut seed = 1;
    for dim in [2, 3] {
        for p in 1..=3 {
            for locking in [Locking::None, Locking::FBar] {
                for (name, e) in [
                    ("NH K/μ=10", fd_check(&soft, dim, p, locking, false, seed)),
                    (
                        "NH K/μ=1000",
                        fd_check(&stiff, dim, p, locking, false, seed + 1),
                    ),
                    ("visco", fd_check(&visco, dim, p, locking, true, seed + 2)),
                ] {
                    println!(
                        "dim {dim} p {p} {locking:?} {name:12}: max|∇u| {:.3}  tangent rel err {:.2e}  residual-vs-energy rel err {:.2e}",
                        e.grad_u, e.tangent, e.energy
                    );
                    assert!(e.grad_u > 0.1 && e.grad_u < 0.45, "|∇u| = {}", e.grad_u);
                    assert!(
                        e.tangent < 1e-6,
                        "dim {dim} p {p} {locking:?} {name}: tangent error {}",
                        e.tangent
                    );
                    assert!(
                        e.energy < 1e-6,
                        "dim {dim} p {p} {locking:?} {name}: energy error {}",
                        e.energy
                    );
                    worst_tangent = worst_tangent.max(e.tangent);
                    worst_energy = worst_energy.max(e.energy);
                }
                seed += 3;
            }
        }
    }
    println!("worst tangent error {worst_tangent:.2e}, worst residual-vs-energy error {worst_energy:.2e}");
}

#[test]
fn fbar_differs_from_standard_and_its_tangent_is_a_hessian() {
    let material = neo_hookean(1000.0);
    for dim in [2, 3] {
        let patch = distorted_patch(dim, 2, true);
        let mut evaluator = ElementEvaluator::new(&patch, Domain::Volume, None).unwrap();
        let ev = evaluator.evaluate(1).clone();
        let n = ev.n_basis() * dim;
        let u = random_displacement(
            &patch,
            &ev.control_points,
            dim,
            &mut SeededRng::new(99),
            0.2,
            0.01,
        );
        let (mut r_std, mut r_bar) = (vec![0.0; n], vec![0.0; n]);
        let (mut k_std, mut k_bar) = (vec![0.0; n * n], vec![0.0; n * n]);
        SolidKernel::new(&material, dim, Locking::None)
            .residual_and_tangent(&ev, &u, 0.0, &[], &mut [], &mut r_std, &mut k_std)
            .unwrap();
        SolidKernel::new(&material, dim, Locking::FBar)
            .residual_and_tangent(&ev, &u, 0.0, &[], &mut [], &mut r_bar, &mut k_bar)
            .unwrap();
        let diff: Vec<f64> = r_std.iter().zip(&r_bar).map(|(a, b)| a - b).collect();
        let rel_diff = max_abs(&diff) / max_abs(&r_std);
        let mut asym: f64 = 0.0;
        let mut asym_std: f64 = 0.0;
        for i in 0..n {
            for j in 0..n {
                asym = asym.max((k_bar[i * n + j] - k_bar[j * n + i]).abs());
                asym_std = asym_std.max((k_std[i * n + j] - k_std[j * n + i]).abs());
            }
        }
        println!(
            "dim {dim}: |R_FBar − R_None|/|R_None| = {rel_diff:.2e}, asymmetry FBar {:.2e}, None {:.2e}",
            asym / max_abs(&k_bar),
            asym_std / max_abs(&k_std)
        );
        assert!(rel_diff > 1e-2);
        // R = ∂/∂u ∫ψ(F̄)dV, so K is the Hessian of the element energy: symmetric for a
        // hyperelastic law although it couples all points of the element.
        assert!(asym / max_abs(&k_bar) < 1e-12);
        assert!(asym_std / max_abs(&k_std) < 1e-12);
        let coupled = (0..n).any(|i| (k_bar[i] - k_std[i]).abs() > 1e-6 * max_abs(&k_std));
        assert!(coupled);
    }
}

/// Interior control points of a patch (not on any boundary of an open direction).
pub(super) fn interior_control_points(patch: &Patch) -> Vec<usize> {
    let nu = patch.n_unique();
    (0..patch.n_control_points())
        .filter(|&cp| {
            let i = patch.unique_multi_index(cp);
            (0..patch.dim()).all(|d| i[d] > 0 && i[d] + 1 < nu[d])
        })
        .collect()
}

#[test]
#[allow(clippy::needless_range_loop)]
fn homogeneous_deformation_passes_the_patch_test() {
    let material = neo_hookean(1000.0);
    // 2D: F = [[1.2, 0.25], [−0.1, 0.9]]; 3D: a general F with det F ≈ 1.1.
    let h2 = [[0.2, 0.25, 0.0], [-0.1, -0.1, 0.0], [0.0; 3]];
    let h3 = [[0.15, 0.2, -0.1], [-0.1, -0.05, 0.12], [0.05, 0.1, 0.1]];
    for dim in [2, 3] {
        for p in 1..=3 {
            if dim == 3 && p == 3 {
                continue;
            }
            // Polynomial (non-rational) distorted net: p+1 Gauss points (p+2 in 3D) integrate
            // cof(∂x/∂ξ)·∇_ξR exactly, so the discrete divergence theorem holds to round-off.
            let patch = distorted_patch(dim, p, false);
            let space = Space::new(&patch, dim).unwrap();
            let h = if dim == 2 { h2 } else { h3 };
            let mut u = vec![0.0; space.n_free()];
            for cp in 0..patch.n_control_points() {
                let x = patch.unique_control_point(cp);
                for i in 0..dim {
                    let g = space.dof(cp, i).free().unwrap();
                    u[g] = (0..dim).map(|j| h[i][j] * x[j]).sum::<f64>() + 0.3 * (i as f64 + 1.0);
                }
            }
            let interior = interior_control_points(&patch);
            assert!(!interior.is_empty());
            for locking in [Locking::None, Locking::FBar] {
                let kernel = SolidKernel::new(&material, dim, locking);
                let ppd = if dim == 3 { Some(p + 2) } else { None };
                let mut problem = DenseProblem::new(&patch, &space, kernel, ppd).unwrap();
                let r = problem.assemble(&u, None).unwrap();
                let scale = r.amax();
                let mut worst: f64 = 0.0;
                for &cp in &interior {
                    for i in 0..dim {
                        worst = worst.max(r[space.dof(cp, i).free().unwrap()].abs());
                    }
                }
                println!(
                    "patch test dim {dim} p {p} {locking:?}: max interior |r| / max |r| = {:.2e}",
                    worst / scale
                );
                assert!(scale > 1.0, "boundary forces of the stressed state");
                assert!(
                    worst <= 1e-11 * scale,
                    "dim {dim} p {p} {locking:?}: {worst:e} vs {scale:e}"
                );
            }
        }
    }
}

#[test]
fn rigid_rotation_gives_zero_residual() {
    let nh = neo_hookean(1000.0);
    let visco = viscoelastic();
    for dim in [2, 3] {
        let q: Matrix3<f64> = if dim == 2 {
            let t: f64 = 0.7;
            let r2 = Matrix2::new(t.cos(), -t.sin(), t.sin(), t.cos());
            crate::material::embed_plane_strain(&r2)
        } else {
            Rotation3::from_axis_angle(
                &nalgebra::Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5)),
                1.1,
            )
            .into_inner()
        };
        for p in 1..=3 {
            let patch = distorted_patch(dim, p, true);
            let mut evaluator = ElementEvaluator::new(&patch, Domain::Volume, None).unwrap();
            let ev = evaluator.evaluate(2).clone();
            let n = ev.n_basis() * dim;
            let mut u = vec![0.0; n];
            for (a, &cp) in ev.control_points.iter().enumerate() {
                let x = patch.unique_control_point(cp);
                let xv = Vector3::new(x[0], x[1], x[2]);
                let y = q * xv - xv + Vector3::new(0.3, -0.2, 0.1);
                for i in 0..dim {
                    u[a * dim + i] = y[i];
                }
            }
            for locking in [Locking::None, Locking::FBar] {
                let mut r = vec![0.0; n];
                let kernel = SolidKernel::new(&nh, dim, locking);
                kernel.residual(&ev, &u, 0.0, &[], &mut [], &mut r).unwrap();
                assert!(
                    max_abs(&r) < 1e-11,
                    "NH dim {dim} p {p} {locking:?}: {:e}",
                    max_abs(&r)
                );
                let kernel = SolidKernel::new(&visco, dim, locking);
                let hist = kernel.history_len(&ev);
                let (old, mut new) = (vec![0.0; hist], vec![0.0; hist]);
                kernel
                    .residual(&ev, &u, 0.1, &old, &mut new, &mut r)
                    .unwrap();
                assert!(
                    max_abs(&r) < 1e-11,
                    "visco dim {dim} p {p} {locking:?}: {:e}",
                    max_abs(&r)
                );
                // A non-rigid motion of the same size is not stress-free.
                let mut u_stretch = u.clone();
                u_stretch.iter_mut().step_by(dim).for_each(|v| *v *= 1.1);
                SolidKernel::new(&nh, dim, locking)
                    .residual(&ev, &u_stretch, 0.0, &[], &mut [], &mut r)
                    .unwrap();
                assert!(max_abs(&r) > 1e-3);
            }
        }
    }
}

#[test]
fn inverted_or_invalid_elements_are_non_physical() {
    let material = neo_hookean(10.0);
    for dim in [2, 3] {
        let patch = distorted_patch(dim, 2, true);
        let mut evaluator = ElementEvaluator::new(&patch, Domain::Volume, None).unwrap();
        let ev = evaluator.evaluate(3).clone();
        let n = ev.n_basis() * dim;
        // Reflection x → −x: F = diag(−1, 1(, 1)), det F = −1.
        let mut u = vec![0.0; n];
        for (a, &cp) in ev.control_points.iter().enumerate() {
            u[a * dim] = -2.0 * patch.unique_control_point(cp)[0];
        }
        for locking in [Locking::None, Locking::FBar] {
            let kernel = SolidKernel::new(&material, dim, locking);
            let mut r = vec![1.0; n];
            let mut k = vec![1.0; n * n];
            let err = kernel
                .residual_and_tangent(&ev, &u, 0.0, &[], &mut [], &mut r, &mut k)
                .unwrap_err();
            match err {
                KernelError::NonPhysical {
                    element,
                    point,
                    det_f,
                } => {
                    assert_eq!(element, ev.element);
                    assert!(point < ev.n_points());
                    assert!(det_f <= 0.0, "det F = {det_f}");
                }
                other => panic!("expected NonPhysical, got {other}"),
            }
            assert!(r.iter().chain(&k).all(|v| *v == 0.0), "outputs zeroed");
            assert!(matches!(
                kernel.energy(&ev, &u, 0.0, &[]),
                Err(KernelError::NonPhysical { .. })
            ));
            // NaN displacement.
            let mut bad = vec![0.0; n];
            bad[1] = f64::NAN;
            let err = kernel
                .residual(&ev, &bad, 0.0, &[], &mut [], &mut r)
                .unwrap_err();
            assert!(matches!(err, KernelError::NonPhysical { .. }), "{err}");
            assert!(r.iter().all(|v| v.is_finite()));
            // Wrong sizes are errors, not panics.
            assert!(matches!(
                kernel.residual(&ev, &u[..n - 1], 0.0, &[], &mut [], &mut r),
                Err(KernelError::Size {
                    argument: "u_local",
                    ..
                })
            ));
            assert!(matches!(
                kernel.residual(&ev, &vec![0.0; n], 0.0, &[], &mut [], &mut r[..n - 1]),
                Err(KernelError::Size {
                    argument: "residual",
                    ..
                })
            ));
        }
        // Dimension and history-length errors.
        let mut r = vec![0.0; n];
        assert!(matches!(
            SolidKernel::new(&material, 4, Locking::None).residual(
                &ev,
                &vec![0.0; n],
                0.0,
                &[],
                &mut [],
                &mut r
            ),
            Err(KernelError::Dimension(4))
        ));
        let visco = viscoelastic();
        let kernel = SolidKernel::new(&visco, dim, Locking::FBar);
        let err = kernel
            .residual(&ev, &vec![0.0; n], 0.1, &[], &mut [], &mut r)
            .unwrap_err();
        assert!(
            matches!(
                err,
                KernelError::Size {
                    argument: "history_old",
                    ..
                }
            ),
            "{err}"
        );
        let hist = kernel.history_len(&ev);
        let err = kernel
            .residual(
                &ev,
                &vec![0.0; n],
                -1.0,
                &vec![0.0; hist],
                &mut vec![0.0; hist],
                &mut r,
            )
            .unwrap_err();
        assert!(matches!(err, KernelError::Material { .. }), "{err}");
    }
}

/// Mean tip deflection of the plane-strain cantilever `[0, 10] × [0, 1]`, clamped at `x = 0`, under
/// a uniform shear traction `−τ e_y` on `x = 10`, Neo-Hookean with `μ = 1`, `K` from `ν`.
fn cantilever_tip_deflection(
    p: usize,
    elements: [usize; 2],
    locking: Locking,
    nu: f64,
    tau: f64,
) -> (f64, usize) {
    let mu = 1.0;
    let bulk = 2.0 * mu * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu));
    let material = neo_hookean(bulk);
    let patch = Patch::rectangle(10.0, 1.0, p, elements, &Grading::Uniform, false).unwrap();
    let mut builder = Space::builder(&patch, 2).unwrap();
    builder
        .fix_side(Side::Left, 0)
        .unwrap()
        .fix_side(Side::Left, 1)
        .unwrap();
    let space = builder.build().unwrap();
    let kernel = SolidKernel::new(&material, 2, locking);
    let mut problem = DenseProblem::new(&patch, &space, kernel, None).unwrap();
    problem
        .add_surface_traction(Side::Right, [0.0, -tau, 0.0])
        .unwrap();
    let mut u = DVector::zeros(problem.n_free());
    let params = NewtonParams {
        rtol: 1e-10,
        atol: 1e-14,
        stol: 1e-9,
        max_iterations: 10,
    };
    let info = problem.solve(&mut u, &params).unwrap();
    (
        -problem.side_average(u.as_slice(), Side::Right, 1).unwrap(),
        info.iterations,
    )
}

#[test]
fn fbar_removes_volumetric_locking_of_a_cantilever() {
    // ν = 0.4999 → K/μ = 2(1+ν)/(3(1−2ν)) ≈ 5.0e3. Load P = τ·h = 1e-5 μ: tip rotation ≈ 1.5e-3,
    // geometrically linear to ≈ 1e-6.
    let nu: f64 = 0.4999;
    let tau = 1e-5;
    let (length, height, mu): (f64, f64, f64) = (10.0, 1.0, 1.0);
    // Timoshenko beam, plane strain: E' = E/(1−ν²) = 2μ/(1−ν), I = h³/12, κ = 5/6.
    let bulk = 2.0 * mu * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu));
    let e_plane = crate::material::prony::plane_strain_modulus_real(mu, bulk);
    let inertia = height * height * height / 12.0;
    let load = tau * height;
    let reference = load * length.powi(3) / (3.0 * e_plane * inertia)
        + load * length / (5.0 / 6.0 * mu * height);
    println!("reference (Timoshenko, κ = 5/6): {reference:.6e}");
    println!("| mesh | p | None | FBar | None/ref | FBar/ref | Newton its (None, FBar) |");
    let meshes: [[usize; 2]; 4] = [[10, 1], [20, 2], [40, 4], [80, 8]];
    let mut finest_fbar = [0.0; 4];
    for p in [1, 2] {
        for (m, &mesh) in meshes.iter().enumerate() {
            // p = 2 with one element through the thickness is excluded: plane-strain F-bar
            // (F̄ = θF in-plane, F̄33 = 1) then admits the conformal mode
            // u = κ(−xy, (x² − y²)/2) about the mid-line, whose dilatation has zero mean in every
            // element, so F̄ is a rotation and the mode has no energy to first order.
            if p == 2 && m == 0 {
                continue;
            }
            let (none, it_none) = cantilever_tip_deflection(p, mesh, Locking::None, nu, tau);
            let (fbar, it_fbar) = cantilever_tip_deflection(p, mesh, Locking::FBar, nu, tau);
            println!(
                "| {}×{} | {p} | {none:.5e} | {fbar:.5e} | {:.4} | {:.4} | {it_none}, {it_fbar} |",
                mesh[0],
                mesh[1],
                none / reference,
                fbar / reference
            );
            if p == 1 {
                assert!(
                    none < 0.5 * reference,
                    "p = 1 None must lock: {none:e} vs {reference:e}"
                );
            }
            if p == 1 && m == 3 || p == 2 && m >= 1 {
                assert!(
                    (fbar / reference - 1.0).abs() < 0.03,
                    "FBar p {p} mesh {mesh:?}: {fbar:e} vs {reference:e}"
                );
            }
            if m > 0 {
                assert!(fbar > none);
            }
            finest_fbar[p] = fbar;
        }
    }
    let spread = (finest_fbar[1] - finest_fbar[2]).abs() / finest_fbar[2];
    println!("finest FBar p=1 vs p=2: relative difference {spread:.2e}");
    assert!(spread < 0.02);
}
