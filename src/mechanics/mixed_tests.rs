//! Verification of the mixed displacement–pressure kernel ([`super::MixedKernel`]):
//!
//! - element tangent (all four blocks) vs central differences of the element residual, and the
//!   residual vs central differences of the element functional `Π`: 2D/3D, p = 2, 3, Neo-Hookean
//!   (K/μ = 10 and 1e3) and viscoelastic (old history, Δt > 0), random displacements with
//!   |∇u| ≈ 0.2 and random pressures on distorted rational elements;
//! - the tangent is symmetric, and the displacement rows do not depend on `K` (the law's
//!   volumetric stress is removed exactly);
//! - `θ(p)` inverts `U'`, and its derivative;
//! - patch test: a homogeneous deformation with the uniform pressure `p = U'(J)` leaves zero
//!   residual on every interior displacement row and on every pressure row.

use super::tests::{
    distorted_patch, interior_control_points, max_abs, max_displacement_gradient, neo_hookean,
    random_displacement, viscoelastic,
};
use super::*;
use crate::assembly::assemble_with_extra;
use crate::iga::{Dof, Domain, ElementEvaluator, PressureMesh, PressureSpace, Space};
use crate::material::{volumetric_energy, Material};
use crate::testing::{check_gradient, check_jacobian, SeededRng};

struct MixedFd {
    tangent: f64,
    energy: f64,
    asymmetry: f64,
    grad_u: f64,
}

fn mixed_fd_check<M: Material + VolumetricSplit>(
    material: &M,
    dim: usize,
    p: usize,
    viscous: bool,
    seed: u64,
) -> MixedFd {
    let patch = distorted_patch(dim, p, true);
    let pressure = PressureSpace::sub_grid(&patch).unwrap();
    let mut evaluator = ElementEvaluator::new(&patch, Domain::Volume, None).unwrap();
    let element = if dim == 2 { 4 } else { 10 };
    let ev = evaluator.evaluate(element).clone();
    let (mut unknowns, mut pv) = (Vec::new(), Vec::new());
    pressure.element(element, &mut unknowns, &mut pv);
    let scale = 0.7;
    let kernel = MixedKernel::new(material, dim, scale);
    let (nu, np) = (ev.n_basis() * dim, unknowns.len());
    let n = nu + np;
    let mut rng = SeededRng::new(seed);
    let hist = kernel.history_len(&ev);
    let dt = if viscous { 0.15 } else { 0.0 };
    let mut history_old = vec![0.0; hist];
    let k = material.bulk_modulus();
    let random_pressure = |rng: &mut SeededRng| -> Vec<f64> {
        // Pressures of the order of the shear modulus, and of U'(J) for |J − 1| ≈ 0.1.
        let level = 0.1 * k.min(10.0);
        (0..np).map(|_| rng.symmetric(level) / scale).collect()
    };
    if viscous {
        let u0 = random_displacement(&patch, &ev.control_points, dim, &mut rng, 0.2, 0.01);
        let p0 = random_pressure(&mut rng);
        let zero = vec![0.0; hist];
        let mut r = vec![0.0; n];
        kernel
            .residual(&ev, &pv, &u0, &p0, dt, &zero, &mut history_old, &mut r)
            .unwrap();
        assert!(max_abs(&history_old) > 1e-3, "history is nonzero");
    }
    let u = random_displacement(&patch, &ev.control_points, dim, &mut rng, 0.2, 0.015);
    let pr = random_pressure(&mut rng);
    let grad_u = max_displacement_gradient(&ev, &u, dim);
    let mut x = u.clone();
    x.extend_from_slice(&pr);
    let (mut r, mut t, mut h_new) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; hist]);
    kernel
        .residual_and_tangent(
            &ev,
            &pv,
            &u,
            &pr,
            dt,
            &history_old,
            &mut h_new,
            &mut r,
            &mut t,
        )
        .unwrap();
    let mut r2 = vec![0.0; n];
    let mut h2 = vec![0.0; hist];
    kernel
        .residual(&ev, &pv, &u, &pr, dt, &history_old, &mut h2, &mut r2)
        .unwrap();
    for i in 0..n {
        assert!((r[i] - r2[i]).abs() <= 1e-13 * max_abs(&r).max(1.0));
    }
    assert_eq!(h_new, h2);
    let step = 1e-6;
    let tangent = check_jacobian(&x, &t, n, step, |xp, rp| {
        kernel.residual(
            &ev,
            &pv,
            &xp[..nu],
            &xp[nu..],
            dt,
            &history_old,
            &mut h_new,
            rp,
        )
    })
    .unwrap();
    let energy = check_gradient(&x, &r, step, |xp| {
        kernel.energy(&ev, &pv, &xp[..nu], &xp[nu..], dt, &history_old)
    })
    .unwrap();
    let mut asym: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            asym = asym.max((t[i * n + j] - t[j * n + i]).abs());
        }
    }
    MixedFd {
        tangent: tangent.relative_error,
        energy: energy.relative_error,
        asymmetry: asym / max_abs(&t),
        grad_u,
    }
}

#[test]
fn mixed_tangent_and_residual_match_finite_differences() {
    let soft = neo_hookean(10.0);
    let stiff = neo_hookean(1e3);
    let visco = viscoelastic();
    let mut seed = 11;
    for (dim, p) in [(2, 2), (2, 3), (3, 2)] {
        for (name, e) in [
            ("NH K/μ=10", mixed_fd_check(&soft, dim, p, false, seed)),
            (
                "NH K/μ=1e4",
                mixed_fd_check(&stiff, dim, p, false, seed + 1),
            ),
            ("visco", mixed_fd_check(&visco, dim, p, true, seed + 2)),
        ] {
            println!(
                "mixed dim {dim} p {p} {name:11}: max|∇u| {:.3}  tangent rel err {:.2e}  \
                 residual-vs-Π rel err {:.2e}  asymmetry {:.2e}",
                e.grad_u, e.tangent, e.energy, e.asymmetry
            );
            assert!(e.grad_u > 0.1 && e.grad_u < 0.45, "|∇u| = {}", e.grad_u);
            assert!(
                e.tangent < 1e-6,
                "dim {dim} p {p} {name}: tangent {}",
                e.tangent
            );
            assert!(e.energy < 1e-6, "dim {dim} p {p} {name}: Π {}", e.energy);
            // Neo-Hookean: Hessian of Π. Simo's viscoelastic tangent is symmetric too.
            assert!(
                e.asymmetry < 1e-11,
                "dim {dim} p {p} {name}: {}",
                e.asymmetry
            );
        }
        seed += 3;
    }
}

#[test]
fn displacement_rows_do_not_depend_on_the_bulk_modulus() {
    let (a, b) = (neo_hookean(10.0), neo_hookean(1e5));
    for dim in [2, 3] {
        let patch = distorted_patch(dim, 2, true);
        let pressure = PressureSpace::new(&patch, 1, PressureMesh::Same, 3).unwrap();
        let ev = ElementEvaluator::new(&patch, Domain::Volume, None)
            .unwrap()
            .evaluate(1)
            .clone();
        let (mut unknowns, mut pv) = (Vec::new(), Vec::new());
        pressure.element(1, &mut unknowns, &mut pv);
        let mut rng = SeededRng::new(5);
        let u = random_displacement(&patch, &ev.control_points, dim, &mut rng, 0.1, 0.01);
        let pr: Vec<f64> = (0..unknowns.len()).map(|_| rng.symmetric(1.0)).collect();
        let n = u.len() + pr.len();
        let (mut ra, mut rb) = (vec![0.0; n], vec![0.0; n]);
        MixedKernel::new(&a, dim, 1.0)
            .residual(&ev, &pv, &u, &pr, 0.0, &[], &mut [], &mut ra)
            .unwrap();
        MixedKernel::new(&b, dim, 1.0)
            .residual(&ev, &pv, &u, &pr, 0.0, &[], &mut [], &mut rb)
            .unwrap();
        let nu = u.len();
        let diff = (0..nu).fold(0.0f64, |m, i| m.max((ra[i] - rb[i]).abs()));
        println!(
            "dim {dim}: max |R_u(K=10) − R_u(K=1e5)| = {diff:.2e} (|R_u| {:.2e})",
            max_abs(&ra[..nu])
        );
        // Round-off of removing U'(J) ≈ 1e5·0.1 from the law's stress.
        assert!(diff < 1e-10 * max_abs(&ra[..nu]).max(1.0), "{diff}");
        // The pressure rows do depend on K (through θ(p)).
        let dp = (nu..n).fold(0.0f64, |m, i| m.max((ra[i] - rb[i]).abs()));
        assert!(dp > 0.01 * max_abs(&ra[nu..]), "{dp}");
    }
}

#[test]
fn dilatation_inverts_the_volumetric_derivative() {
    for k in [1.0, 100.0, 1e5] {
        for p in [-0.9 * k, -3.0, -1e-3, 0.0, 1e-3, 2.0, 5.0 * k] {
            let (theta, dtheta) = dilatation_of_pressure(p, k);
            let (_, du, d2u) = volumetric_energy(theta, k);
            assert!(
                (du - p).abs() <= 1e-12 * p.abs().max(k * 1e-3),
                "K {k} p {p}: U'(θ) = {du}"
            );
            assert!((dtheta * d2u - 1.0).abs() < 1e-14);
            let h = 1e-6 * k.max(p.abs());
            let fd = (dilatation_of_pressure(p + h, k).0 - dilatation_of_pressure(p - h, k).0)
                / (2.0 * h);
            assert!(
                (fd - dtheta).abs() < 1e-6 * dtheta,
                "K {k} p {p}: {fd} vs {dtheta}"
            );
        }
    }
    assert_eq!(dilatation_of_pressure(0.0, 7.0).0, 1.0);
}

#[test]
#[allow(clippy::needless_range_loop)]
fn homogeneous_deformation_with_uniform_pressure_passes_the_patch_test() {
    let material = neo_hookean(1e4);
    let h2 = [[0.2, 0.25, 0.0], [-0.1, -0.1, 0.0], [0.0; 3]];
    let h3 = [[0.15, 0.2, -0.1], [-0.1, -0.05, 0.12], [0.05, 0.1, 0.1]];
    for (dim, p) in [(2, 2), (2, 3), (3, 2)] {
        // Polynomial distorted net (see the displacement patch test).
        let patch = distorted_patch(dim, p, false);
        let ppd = if dim == 3 { p + 2 } else { p + 1 };
        // Both the sub-grid space and the same-span space of degree p − 1.
        for pressure in [
            PressureSpace::new(&patch, p, PressureMesh::Coarsened, ppd).unwrap(),
            PressureSpace::new(&patch, p - 1, PressureMesh::Same, ppd).unwrap(),
        ] {
            let space = Space::new(&patch, dim).unwrap();
            let h = if dim == 2 { h2 } else { h3 };
            let mut f = nalgebra::Matrix3::<f64>::identity();
            for i in 0..dim {
                for j in 0..dim {
                    f[(i, j)] += h[i][j];
                }
            }
            let j_det = f.determinant();
            let (_, phi, _) = volumetric_energy(j_det, 1e4);
            let scale = 0.5;
            let nu = space.n_free();
            let np = pressure.n_unknowns();
            let mut x = vec![0.0; nu + np];
            for cp in 0..patch.n_control_points() {
                let xc = patch.unique_control_point(cp);
                for i in 0..dim {
                    let g = space.dof(cp, i).free().unwrap();
                    x[g] = (0..dim).map(|j| h[i][j] * xc[j]).sum::<f64>() + 0.3 * (i as f64 + 1.0);
                }
            }
            // p = s Σ N_m p̂_m = U'(J) everywhere (partition of unity).
            for m in 0..np {
                x[nu + m] = phi / scale;
            }
            let kernel = MixedKernel::new(&material, dim, scale);
            let mut ev = ElementEvaluator::new(&patch, Domain::Volume, Some(ppd)).unwrap();
            let n_extra = pressure.n_basis_per_element();
            let mut r = vec![0.0; nu + np];
            let (mut ul, mut pl) = (Vec::new(), Vec::new());
            let (mut unknowns, mut basis, mut scratch) = (Vec::new(), Vec::new(), Vec::new());
            let mut extra = Vec::new();
            assemble_with_extra::<super::dense_newton::NewtonError, _, _>(
                &mut ev,
                &space,
                0..patch.n_elements(),
                None,
                None,
                Some(&mut r),
                n_extra,
                |values, dofs| {
                    pressure.element(values.element, &mut extra, &mut scratch);
                    dofs.extend(extra.iter().map(|&m| Dof::Free(nu + m)));
                },
                |_, values, _, fe| {
                    ul.clear();
                    for &cp in &values.control_points {
                        for c in 0..dim {
                            ul.push(x[space.dof(cp, c).free().unwrap()]);
                        }
                    }
                    pressure.element(values.element, &mut unknowns, &mut basis);
                    pl.clear();
                    pl.extend(unknowns.iter().map(|&m| x[nu + m]));
                    kernel
                        .residual(values, &basis, &ul, &pl, 0.0, &[], &mut [], fe)
                        .map_err(Into::into)
                },
            )
            .unwrap();
            let scale_r = max_abs(&r[..nu]);
            let mut worst: f64 = 0.0;
            for &cp in &interior_control_points(&patch) {
                for i in 0..dim {
                    worst = worst.max(r[space.dof(cp, i).free().unwrap()].abs());
                }
            }
            let worst_p = max_abs(&r[nu..]);
            println!(
            "mixed patch test dim {dim} p {p}: interior |r_u| / max |r_u| = {:.2e}, max |r_p| = {worst_p:.2e}",
            worst / scale_r
        );
            assert!(scale_r > 1.0);
            assert!(worst <= 1e-11 * scale_r, "dim {dim} p {p}: {worst:e}");
            assert!(
                worst_p <= 1e-12,
                "dim {dim} p {p}: pressure rows {worst_p:e}"
            );
        }
    }
}

#[test]
fn step_shear_modulus_spans_the_instantaneous_and_the_long_term_modulus() {
    let law = viscoelastic();
    // G∞ = 1, G₁ = 0.7 (τ = 0.3), G₂ = 1.5 (τ = 2).
    assert!((law.step_shear_modulus(0.0) - 3.2).abs() < 1e-14);
    assert!((law.step_shear_modulus(1e6) - 1.0).abs() < 1e-14);
    let dt = 0.4;
    let expected = 1.0 + 0.7 * (-0.5 * dt / 0.3f64).exp() + 1.5 * (-0.5 * dt / 2.0f64).exp();
    assert!((law.step_shear_modulus(dt) - expected).abs() < 1e-14);
    assert_eq!(neo_hookean(50.0).step_shear_modulus(0.7), 1.0);
    let c = schur_coefficient(&neo_hookean(50.0), 0.0);
    assert!((c - (1.0 / 50.0 + 0.75)).abs() < 1e-15);
}

#[test]
fn schur_block_is_the_pressure_block_of_the_tangent_rescaled() {
    // At the undeformed state with zero pressure the tangent's pressure block is
    // −s² θ'(0) M = −(s²/K) M: the Schur block with coefficient c is it times c K.
    for dim in [2, 3] {
        let law = neo_hookean(1e3);
        let patch = distorted_patch(dim, 2, true);
        let pressure = PressureSpace::sub_grid(&patch).unwrap();
        let ev = ElementEvaluator::new(&patch, Domain::Volume, None)
            .unwrap()
            .evaluate(1)
            .clone();
        let (mut unknowns, mut pv) = (Vec::new(), Vec::new());
        pressure.element(1, &mut unknowns, &mut pv);
        let (nu, np) = (ev.n_basis() * dim, unknowns.len());
        let n = nu + np;
        let s = 0.7;
        let (mut r, mut t) = (vec![0.0; n], vec![0.0; n * n]);
        MixedKernel::new(&law, dim, s)
            .residual_and_tangent(
                &ev,
                &pv,
                &vec![0.0; nu],
                &vec![0.0; np],
                0.0,
                &[],
                &mut [],
                &mut r,
                &mut t,
            )
            .unwrap();
        let c = schur_coefficient(&law, 0.0);
        let mut block = vec![0.0; np * np];
        schur_mass_block(&ev, &pv, np, s, c, &mut block).unwrap();
        let mut diff = 0.0f64;
        for m in 0..np {
            for k in 0..np {
                let expected = c * 1e3 * t[(nu + m) * n + nu + k];
                diff = diff.max((block[m * np + k] - expected).abs());
            }
        }
        assert!(diff < 1e-12 * max_abs(&block), "dim {dim}: {diff}");
        // Partition of unity: the entries sum to −s² c times the element's volume.
        let volume: f64 = ev.points().map(|q| q.weight).sum();
        let sum: f64 = block.iter().sum();
        assert!(
            (sum + s * s * c * volume).abs() < 1e-12 * volume,
            "dim {dim}: {sum} against {}",
            -s * s * c * volume
        );
        // Wrong sizes are errors, not panics.
        assert!(schur_mass_block(&ev, &pv[1..], np, s, c, &mut block).is_err());
        assert!(schur_mass_block(&ev, &pv, np, s, c, &mut block[1..]).is_err());
    }
}
