//! Quantities derived from a scene: its problem size, the penalty stiffness, the gap and force
//! scales, the top area, the sliding time step, the curvature resolution of the mesh and the
//! dimensionless groups (docs/theory.md §6, §10–§12). Each is computed here and only here.

use super::{Material, Scene, Surface};

/// The size of a scene's discrete problem ([`Scene::size_estimate`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SizeEstimate {
    pub dofs: u64,
    pub nonzeros: u64,
    /// Assembled Jacobian, vectors and history (without a direct solver's factors).
    pub bytes: u64,
    /// Entries the element blocks insert into the Jacobian per assembly (the sequence of COO
    /// insertion, beside the pattern's non-zeros).
    pub insertion_entries: u64,
    /// Bytes of a sparse LU factorization (MUMPS) of the Jacobian the run solves with: of the
    /// local tangent, or in 2D steady sliding with the line tangent, of that denser matrix
    /// ([`factor_bytes`]; in 3D the line and band tangents count as the local one, a lower
    /// bound).
    pub factor_bytes: u64,
}

/// Entries of the LU factors of a local-coupling Jacobian of `dofs` unknowns under MUMPS's
/// nested-dissection ordering, and the bytes of the factorization per entry (factors and
/// workspace), fitted to MUMPS 5.5 (`INFOG(29)`, `INFOG(22)`) on p = 2 meshes: 2D
/// 2 112 / 8 064 / 31 488 unknowns gave 0.60 / 3.18 / 16.3·10⁶ entries (growth `n^1.22`), 3D
/// 3 600 / 9 408 unknowns 5.58 / 26.1·10⁶ (`n^1.6` in this range, the separators' regime, above
/// the asymptotic `n^{4/3}`), at 1.21–1.52 × 8 bytes per entry (docs/solvers.md, "Memory").
fn local_factor_entries(dim: u32, dofs: u64) -> f64 {
    let n = dofs as f64;
    if dim == 3 {
        1550.0 * n * (n / 3600.0).powf(0.6)
    } else {
        286.0 * n * (n / 2112.0).powf(0.22)
    }
}

/// Bytes per factor entry: MUMPS's measured total over 8 × its entries was 1.21–1.52 for local
/// tangents and 2.1–2.5 for the 2D line tangent.
const FACTOR_BYTES_PER_ENTRY_LOCAL: f64 = 8.0 * 1.5;
const FACTOR_BYTES_PER_ENTRY_LINE: f64 = 8.0 * 2.5;

/// The bytes of the LU factorization of the Jacobian of a mesh of `nx × ny(+p) (× nz)` control
/// points with `dofs` unknowns ([`SizeEstimate::factor_bytes`]). The 2D line tangent couples
/// every control point with its whole row of elements: each row of `ny + p` is a dense block of
/// `nx·dim·(p+1)` unknowns, and the factors hold about `0.75·(ny + p)·(nx·dim·(p+1))²` entries
/// (measured 0.93 / 10.4·10⁶ at 48 × 20 / 96 × 40 elements against 1.37 / 10.5·10⁶ from the
/// rule); with fewer, the local estimate.
fn factor_bytes(dim: u32, p: u64, (nx, ny): (u64, u64), dofs: u64, line_tangent: bool) -> u64 {
    let local = local_factor_entries(dim, dofs);
    if line_tangent {
        let block = (nx * dim as u64 * (p + 1)) as f64;
        let line = 0.75 * (ny + p) as f64 * block * block;
        (local.max(line) * FACTOR_BYTES_PER_ENTRY_LINE) as u64
    } else {
        (local * FACTOR_BYTES_PER_ENTRY_LOCAL) as u64
    }
}

impl Surface {
    /// Peak-to-mean height of the surface (the largest `s`).
    pub fn max_height(&self) -> f64 {
        match self {
            Surface::Flat => 0.0,
            Surface::Sinusoid { amplitude, .. }
            | Surface::Ridges { amplitude }
            | Surface::EggBox { amplitude } => amplitude.abs(),
            Surface::Sum { components } => components.iter().map(|c| c.amplitude.abs()).sum(),
            // Known once realized: the resolved RVE checks and uses the realization's.
            Surface::Spectrum { .. } | Surface::Profile { .. } | Surface::HeightMap { .. } => 0.0,
        }
    }

    /// Upper bound of the surface curvature `|s''|` (for the egg box, of its principal
    /// curvatures at small slope), for the wavelength `λ`: `h k²` for one sinusoid,
    /// `Σ |h_j| (n_j k)²` for a sum, with `k = 2π/λ`.
    pub fn max_curvature(&self, wavelength: f64) -> f64 {
        let k = 2.0 * std::f64::consts::PI / wavelength;
        match self {
            Surface::Flat => 0.0,
            Surface::Sinusoid { amplitude, .. }
            | Surface::Ridges { amplitude }
            | Surface::EggBox { amplitude } => amplitude.abs() * k * k,
            Surface::Sum { components } => components
                .iter()
                .map(|c| c.amplitude.abs() * (c.harmonic as f64 * k).powi(2))
                .sum(),
            // Known once realized (the resolved RVE's resolution warning).
            Surface::Spectrum { .. } | Surface::Profile { .. } | Surface::HeightMap { .. } => 0.0,
        }
    }
}

impl Scene {
    /// The Jacobian of a steady run (`solver.steady_tangent`, else the default of the dimension);
    /// `None` for time stepping.
    pub fn steady_tangent(&self) -> Option<super::SteadyTangent> {
        (self.loading.method == super::LoadMethod::Steady).then(|| {
            self.solver
                .steady_tangent
                .unwrap_or(super::SteadyTangent::default_for(self.geometry.dim))
        })
    }

    /// An estimate of the size of the discrete problem: DOFs, non-zeros of the Jacobian and the
    /// bytes of the assembled system and the history (a direct solver's factors come on top).
    pub fn size_estimate(&self) -> SizeEstimate {
        let (g, d) = (&self.geometry, &self.discretization);
        let p = d.degree as u64;
        let dim = g.dim as u64;
        let nx = d.elements_per_wavelength as u64 * g.periods as u64;
        let ny = d.elements_height as u64;
        let nz = if g.dim == 3 {
            d.elements_width
                .map(u64::from)
                .unwrap_or(d.elements_per_wavelength as u64 * g.width_periods as u64)
        } else {
            1
        };
        // Periodic in x (and z): one control point per element; open in y: n + p.
        let points = nx.saturating_mul(ny + p).saturating_mul(nz);
        let dofs = points.saturating_mul(dim);
        let line_tangent = g.dim == 2 && self.steady_tangent() == Some(super::SteadyTangent::Line);
        // The 2D line tangent couples a control point with every one of the 2p + 1 rows of
        // control points its elements touch, along the whole line.
        let coupled = if line_tangent {
            (2 * p + 1) * nx.min(points)
        } else {
            (2 * p + 1).pow(g.dim)
        };
        let nnz = dofs
            .saturating_mul(coupled * dim)
            .min(dofs.saturating_mul(dofs));
        let elements = nx.saturating_mul(ny).saturating_mul(nz);
        let history_per_point = match &self.material {
            Material::Viscoelastic { branches, .. } => 6 * branches.len() as u64 + 6,
            Material::NeoHookean { .. } => 0,
        };
        let history = elements
            .saturating_mul((p + 1).pow(g.dim))
            .saturating_mul(history_per_point)
            .saturating_mul(2 * 8);
        // AIJ: a value and a column index per non-zero; vectors: a few per DOF.
        let bytes = nnz
            .saturating_mul(12)
            .saturating_add(dofs.saturating_mul(8 * 10))
            .saturating_add(history);
        let element_dofs = dim * (p + 1).pow(g.dim);
        // The line tangent adds one dense block per row of elements, over the (p + 1) rows of
        // control points along the whole line.
        let row_block = if line_tangent { (p + 1) * nx * dim } else { 0 };
        SizeEstimate {
            dofs,
            nonzeros: nnz,
            bytes,
            insertion_entries: elements
                .saturating_mul(element_dofs * element_dofs)
                .saturating_add(ny.saturating_mul(row_block.saturating_mul(row_block))),
            factor_bytes: factor_bytes(g.dim, p, (nx, ny), dofs, line_tangent),
        }
    }

    /// Contact-face element size over the smallest radius of curvature of the surface,
    /// `(λ/n)·max|s''|`. Above about 0.5 the rubber face cannot follow the valleys: Newton's line
    /// search stalls in sliding (h/λ = 0.25 on 12 elements per λ: 0.82 stalls, 24: 0.41 converges).
    pub fn curvature_resolution(&self) -> f64 {
        let g = &self.geometry;
        g.wavelength / self.discretization.elements_per_wavelength as f64
            * self.surface.max_curvature(g.wavelength)
    }

    /// Elements per wavelength for a curvature resolution of 0.4 (docs/theory.md §11).
    pub fn elements_for_curvature(&self) -> u32 {
        let g = &self.geometry;
        (g.wavelength * self.surface.max_curvature(g.wavelength) / 0.4).ceil() as u32
    }

    /// The penalty stiffness `ε = penalty·G∞/λ` (stress per length; docs/theory.md §10.3).
    pub fn penalty_stiffness(&self) -> f64 {
        self.contact.penalty * self.material.shear_modulus() / self.geometry.wavelength
    }

    /// The length that scales gaps: the surface's largest height `h`, or `λ` for a flat surface.
    pub fn gap_scale(&self) -> f64 {
        let h = self.surface.max_height();
        if h > 0.0 {
            h
        } else {
            self.geometry.wavelength
        }
    }

    /// Area of the RVE's top face, `L·W` with `L = periods·λ`, `W = width_periods·λ` (its length
    /// `L` in 2D, where forces are per unit depth).
    pub fn top_area(&self) -> f64 {
        let g = &self.geometry;
        let length = g.wavelength * g.periods as f64;
        if g.dim == 3 {
            length * g.wavelength * g.width_periods as f64
        } else {
            length
        }
    }

    /// The sliding time step `λ/(v N)` at `steps_per_period = N` ([`sliding_time_step`]).
    pub fn sliding_time_step(&self, steps_per_period: u32) -> Option<f64> {
        sliding_time_step(
            self.geometry.wavelength,
            self.loading.velocity,
            steps_per_period as u64,
        )
    }

    /// The force scale `G∞·λ^(dim−1)` of the Newton tolerance `solver.atol` (docs/theory.md §12).
    pub fn force_scale(&self) -> f64 {
        self.material.shear_modulus() * self.geometry.wavelength.powi(self.geometry.dim as i32 - 1)
    }

    /// The index of the branch with the largest share of the loss modulus
    /// `Im G*(ω) = Σ G_i ωτ_i / (1 + ω²τ_i²)` at the sliding frequency `ω = 2πv/λ` (the
    /// shortest τ without sliding); `None` without branches.
    pub fn dominant_branch(&self) -> Option<usize> {
        let branches = self.material.branches();
        let omega = 2.0 * std::f64::consts::PI * self.loading.velocity / self.geometry.wavelength;
        let a_t = self.material.shift_factor().unwrap_or(1.0);
        let loss = |b: &super::Branch| {
            let wt = omega * b.relaxation_time * a_t;
            b.modulus * wt / (1.0 + wt * wt)
        };
        if !(omega > 0.0 && omega.is_finite()) {
            return (0..branches.len()).min_by(|&i, &j| {
                branches[i]
                    .relaxation_time
                    .total_cmp(&branches[j].relaxation_time)
            });
        }
        (0..branches.len()).max_by(|&i, &j| loss(&branches[i]).total_cmp(&loss(&branches[j])))
    }

    /// Dimensionless groups of docs/theory.md §6: `(name, value)`; `v*tau/lambda` with the
    /// τ of the [dominant branch](Scene::dominant_branch).
    pub fn dimensionless_groups(&self) -> Vec<(&'static str, f64)> {
        let lambda = self.geometry.wavelength;
        let g_inf = self.material.shear_modulus();
        // The relaxation time at the rubber's temperature (a_T τ_i) of the dominant branch.
        let a_t = self.material.shift_factor().unwrap_or(f64::NAN);
        let tau = self
            .dominant_branch()
            .map(|i| self.material.branches()[i].relaxation_time * a_t);
        let mut groups = vec![
            ("p/G_inf", self.loading.pressure / g_inf),
            ("h/lambda", self.surface.max_height() / lambda),
            (
                "G0/G_inf",
                self.material.instantaneous_shear_modulus() / g_inf,
            ),
            ("K/G_inf", self.material.bulk_modulus() / g_inf),
            ("H/lambda", self.geometry.height / lambda),
            ("L/lambda", self.geometry.periods as f64),
        ];
        if self.geometry.dim == 3 {
            groups.push(("W/lambda", self.geometry.width_periods as f64));
        }
        if let Some(tau) = tau {
            groups.insert(0, ("v*tau/lambda", self.loading.velocity * tau / lambda));
        }
        groups
    }
}

/// The sliding time step `λ/(v N)` of `N` steps per period of wavelength `λ` at velocity `v`
/// (`None` without sliding, `v ≤ 0`): the one place the time step is computed.
pub fn sliding_time_step(wavelength: f64, velocity: f64, steps_per_period: u64) -> Option<f64> {
    (velocity > 0.0).then(|| wavelength / (velocity * steps_per_period as f64))
}

#[cfg(test)]
mod tests {
    use super::super::Harmonic;
    use super::*;

    /// The factor model against the MUMPS 5.5 figures it was fitted to (entries of the
    /// factors, `INFOG(29)`): within a quarter at each size, in 2D and 3D, with the local and
    /// the line tangent.
    #[test]
    fn the_factor_estimate_follows_the_measured_mumps_factors() {
        let entries = |dim, p, n: (u64, u64), dofs, line| {
            let per = if line {
                FACTOR_BYTES_PER_ENTRY_LINE
            } else {
                FACTOR_BYTES_PER_ENTRY_LOCAL
            };
            factor_bytes(dim, p, n, dofs, line) as f64 / per
        };
        for (dim, n, dofs, line, measured) in [
            (2, (48, 20), 2_112, false, 603_191.0),
            (2, (96, 40), 8_064, false, 3_177_841.0),
            (2, (192, 80), 31_488, false, 16_261_163.0),
            (2, (384, 160), 124_416, false, 79_000_137.0),
            (3, (10, 10), 3_600, false, 5_580_001.0),
            (3, (14, 14), 9_408, false, 26_083_345.0),
            (3, (18, 18), 19_440, false, 85_327_471.0),
            (3, (22, 22), 34_848, false, 202_576_537.0),
            (2, (96, 40), 8_064, true, 10_364_987.0),
            (2, (192, 80), 31_488, true, 85_803_517.0),
        ] {
            let e = entries(dim, 2, n, dofs, line);
            assert!(
                (e / measured - 1.0).abs() < 0.25,
                "{dim}D, {dofs} DOFs, line {line}: {e:.3e} against {measured:.3e}"
            );
        }
        // The line tangent's matrix is denser than the local one, and so are its factors.
        let mut s = Scene::default_scene();
        let local = s.size_estimate();
        s.loading.method = super::super::LoadMethod::Steady;
        let line = s.size_estimate();
        assert!(line.nonzeros > 2 * local.nonzeros && line.factor_bytes > local.factor_bytes);
    }

    #[test]
    fn dimensionless_groups_of_the_default_scene() {
        let s = Scene::default_scene();
        let g: std::collections::HashMap<_, _> = s.dimensionless_groups().into_iter().collect();
        assert!((g["v*tau/lambda"] - 1.0 / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
        assert!((g["G0/G_inf"] - 10.0).abs() < 1e-12);
    }

    #[test]
    fn v_tau_over_lambda_is_the_dominant_branchs() {
        // Three branches, 1e-4, 1e-2 and 1 s; ω = 2πv/λ = 100 /s puts the middle one at its
        // loss peak (ωτ = 1) although the first is the shortest.
        let mut s = Scene::default_scene();
        if let super::super::Material::Viscoelastic { branches, .. } = &mut s.material {
            *branches = [1e-4, 1e-2, 1.0]
                .iter()
                .map(|&t| super::super::Branch {
                    modulus: 3.0,
                    relaxation_time: t,
                })
                .collect();
        }
        s.loading.velocity = 100.0 / (2.0 * std::f64::consts::PI);
        assert_eq!(s.dominant_branch(), Some(1));
        let g: std::collections::HashMap<_, _> = s.dimensionless_groups().into_iter().collect();
        assert!((g["v*tau/lambda"] - s.loading.velocity * 1e-2).abs() < 1e-12);
    }

    #[test]
    fn curvature_resolution_of_sinusoids() {
        let mut s = Scene::default_scene();
        // h/λ = 0.05 on 24 elements per λ: (λ/24)·h k².
        let k = 2.0 * std::f64::consts::PI;
        assert!((s.curvature_resolution() - 0.05 * k * k / 24.0).abs() < 1e-12);
        s.surface = Surface::Sinusoid {
            amplitude: 0.25,
            phase: 0.0,
        };
        s.discretization.elements_per_wavelength = 12;
        assert!((s.curvature_resolution() - 0.25 * k * k / 12.0).abs() < 1e-12);
        assert_eq!(s.elements_for_curvature(), 25);
        s.surface = Surface::Sum {
            components: vec![
                Harmonic {
                    amplitude: 0.01,
                    harmonic: 1,
                    phase: 0.0,
                },
                Harmonic {
                    amplitude: -0.002,
                    harmonic: 3,
                    phase: 0.5,
                },
            ],
        };
        assert!((s.surface.max_curvature(1.0) - (0.01 + 0.002 * 9.0) * k * k).abs() < 1e-12);
        assert_eq!(Surface::Flat.max_curvature(1.0), 0.0);
    }
}
