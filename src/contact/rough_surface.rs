//! Rough rigid surfaces periodic over the RVE `[0, L) × [0, W)`, with exact height, gradient and
//! Hessian (docs/theory.md, "Rough surfaces in one RVE").
//!
//! | surface | `s(x, z)` | bound on `‖∇²s‖₂` |
//! |---|---|---|
//! | [`FourierSurface`] | `Σ_q A_q cos(q·x + φ_q)`, `q = 2π(m/L, n/W)` | `Σ_q A_q |q|²` |
//! | [`PeriodicSpline`] | periodic cubic (bicubic) B-spline interpolating a uniform grid | from the coefficients' second differences |
//!
//! [`FourierSurface::profile`] and [`FourierSurface::isotropic`] realize a self-affine spectrum
//! with random phases from a seed ([`crate::random::SeededRng`]) and deterministic amplitudes:
//! each lattice wavevector carries the variance of the spectrum over its cell (the square of side
//! `Δq` around it, clipped to the band `[q_L, q1]`),
//!
//! ```text
//!   profile (2D RVE):   A_m²/2  = 2 ∫_{(m−½)Δq}^{(m+½)Δq} C1D(q) dq,   q_m = m Δq, Δq = 2π/L,
//!   surface (3D RVE):   A_mn²/2 = 2 ∫_{cell(m,n)} C(|q|) d²q,          q_mn = (m Δq_x, n Δq_z),
//! ```
//!
//! with one cosine per pair `±q` (the factor 2; in 3D the half plane `n > 0` or `n = 0, m > 0`).
//! The cells tile the band, so `⟨s²⟩ = Σ A²/2` equals the spectrum's `2 ∫ C1D dq` (`∫ C d²q`)
//! exactly for every seed (in 3D to the 8 × 8 midpoint rule of each cell), and the rms slope
//! `⟨|∇s|²⟩ = Σ |q|² A²/2` is the cell-centred quadrature of `2 ∫ q² C1D dq`.
//!
//! The spline's second derivative along x is the linear B-spline with coefficients
//! `Δ²_x c/Δx²`, and its mixed derivative the biquadratic one with `Δ_x Δ_z c/(Δx Δz)`; by the
//! convex-hull property of B-splines each is bounded by the largest of its coefficients, and
//! `‖[[a, b], [b, d]]‖₂ ≤ max(|a|, |d|) + |b|` gives the Hessian bound.

use std::f64::consts::PI;

use super::surface::{RigidSurface, SurfaceJet};
use crate::random::SeededRng;
use crate::roughness::SelfAffine;

/// A rough surface that cannot be built, naming the quantity and what was expected.
#[derive(Clone, Debug, PartialEq)]
pub struct RoughSurfaceError(pub String);

impl std::fmt::Display for RoughSurfaceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RoughSurfaceError {}

fn fail<T>(message: String) -> Result<T, RoughSurfaceError> {
    Err(RoughSurfaceError(message))
}

/// One Fourier mode `A cos(q·x + φ)`, `x = (x, z)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FourierMode {
    pub wavevector: [f64; 2],
    pub amplitude: f64,
    pub phase: f64,
}

/// Statistics of a realized surface over its period: rms height `√⟨(s − s̄)²⟩`, rms slope
/// `√⟨|∇s|²⟩`, the largest and smallest heights, and the shortest wavelength it carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceStatistics {
    pub rms_height: f64,
    pub rms_slope: f64,
    pub max_height: f64,
    pub min_height: f64,
    pub shortest_wavelength: f64,
    /// Largest `‖∇²s‖₂` found on the sampled points (at most the Hessian bound).
    pub max_curvature: f64,
    /// Largest slope `|∇s|` found on the sampled points.
    pub max_slope: f64,
}

/// A finite Fourier sum `s(x, z) = Σ_j A_j cos(q_j·(x, z) + φ_j)`.
#[derive(Clone, Debug, PartialEq)]
pub struct FourierSurface {
    modes: Vec<FourierMode>,
    period: [f64; 2],
    bound: f64,
}

/// Most Fourier modes of a profile realization (the sampled extremes cost `16 M²` evaluations).
pub const MAX_PROFILE_MODES: i64 = 4096;
/// Most Fourier modes of a surface realization.
pub const MAX_SURFACE_MODES: i64 = 5000;

fn too_many(count: i64, limit: i64) -> Result<(), RoughSurfaceError> {
    if count > limit {
        return fail(format!(
            "roughness.cut_off_wavenumber: the realization over the RVE would have about {count} \
             Fourier modes, more than {limit}; lower q1 or the RVE's length"
        ));
    }
    Ok(())
}

fn check_length(name: &str, v: f64) -> Result<(), RoughSurfaceError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        fail(format!("{name} must be a finite length > 0, found {v}"))
    }
}

impl FourierSurface {
    /// A surface of the given modes, periodic over `period = [L, W]` (every wavevector a lattice
    /// point `2π(m/L, n/W)` is the caller's business: the sum is evaluated as given).
    pub fn new(modes: Vec<FourierMode>, period: [f64; 2]) -> Result<Self, RoughSurfaceError> {
        if modes.is_empty() {
            return fail(
                "the realization has no Fourier mode: no multiple of 2π/L lies in the spectrum's \
                 range [q_L, q1]"
                    .into(),
            );
        }
        for m in &modes {
            let ok = m.amplitude.is_finite()
                && m.amplitude >= 0.0
                && m.phase.is_finite()
                && m.wavevector.iter().all(|q| q.is_finite());
            if !ok {
                return fail(format!("a Fourier mode is not finite: {m:?}"));
            }
        }
        let bound = modes
            .iter()
            .map(|m| m.amplitude * (m.wavevector[0].powi(2) + m.wavevector[1].powi(2)))
            .sum();
        Ok(Self {
            modes,
            period,
            bound,
        })
    }

    /// One realization of the line-scan spectrum `spectrum` as a profile `s(x)` of period
    /// `length` (module doc): the lines `q_m = 2πm/L` whose cells meet `[q_L, q1]`, one uniform
    /// phase in `[0, 2π)` per line in increasing `m`, drawn from `SeededRng::new(seed)`.
    pub fn profile(
        spectrum: &SelfAffine,
        length: f64,
        seed: u64,
    ) -> Result<Self, RoughSurfaceError> {
        check_length("geometry.wavelength × geometry.periods", length)?;
        let dq = 2.0 * PI / length;
        let (lo, hi) = (spectrum.lowest, spectrum.cut_off);
        let first = ((lo / dq + 0.5).floor() as i64).max(1);
        let last = (hi / dq + 0.5).floor() as i64;
        too_many(last - first + 1, MAX_PROFILE_MODES)?;
        let mut rng = SeededRng::new(seed);
        let mut modes = Vec::new();
        for m in first..=last {
            let q = m as f64 * dq;
            let cell = spectrum.band_variance((q - 0.5 * dq).max(lo), (q + 0.5 * dq).min(hi));
            let phase = rng.uniform(0.0, 2.0 * PI);
            if cell > 0.0 {
                modes.push(FourierMode {
                    wavevector: [q, 0.0],
                    amplitude: (2.0 * cell).sqrt(),
                    phase,
                });
            }
        }
        Self::new(modes, [length, f64::INFINITY])
    }

    /// One realization of the isotropic 2D companion `C(q)` of `spectrum` over `[0, L) × [0, W)`
    /// (module doc): lattice points `(m, n)` of the half plane `n > 0` or `n = 0, m > 0` whose
    /// cells meet the band, phases drawn for every lattice point in the order of increasing `n`,
    /// then `m`.
    pub fn isotropic(
        spectrum: &SelfAffine,
        length: f64,
        width: f64,
        seed: u64,
    ) -> Result<Self, RoughSurfaceError> {
        check_length("geometry.wavelength × geometry.periods", length)?;
        check_length("geometry.wavelength × geometry.width_periods", width)?;
        let (dqx, dqz) = (2.0 * PI / length, 2.0 * PI / width);
        let (lo, hi) = (spectrum.lowest, spectrum.cut_off);
        let mmax = (hi / dqx + 0.5).floor() as i64;
        let nmax = (hi / dqz + 0.5).floor() as i64;
        too_many((2 * mmax + 1) * (nmax + 1), 2 * MAX_SURFACE_MODES)?;
        let mut rng = SeededRng::new(seed);
        let mut modes = Vec::new();
        const SUB: usize = 8;
        for n in 0..=nmax {
            for m in -mmax..=mmax {
                if n == 0 && m <= 0 {
                    continue;
                }
                let q = [m as f64 * dqx, n as f64 * dqz];
                let phase = rng.uniform(0.0, 2.0 * PI);
                // 8 × 8 midpoint rule of C over the cell, C = 0 outside the band; A²/2 = 2 ∫_cell C.
                let mut cell = 0.0;
                for a in 0..SUB {
                    for b in 0..SUB {
                        let qa = q[0] + ((a as f64 + 0.5) / SUB as f64 - 0.5) * dqx;
                        let qb = q[1] + ((b as f64 + 0.5) / SUB as f64 - 0.5) * dqz;
                        let qn = qa.hypot(qb);
                        if (lo..=hi).contains(&qn) {
                            cell += spectrum.c2d(qn);
                        }
                    }
                }
                cell *= dqx * dqz / (SUB * SUB) as f64;
                if cell > 0.0 {
                    modes.push(FourierMode {
                        wavevector: q,
                        amplitude: 2.0 * cell.sqrt(),
                        phase,
                    });
                }
            }
        }
        Self::new(modes, [length, width])
    }

    pub fn modes(&self) -> &[FourierMode] {
        &self.modes
    }

    /// `√(Σ A²/2)`: the rms height over the period, exact.
    pub fn rms_height(&self) -> f64 {
        self.modes
            .iter()
            .map(|m| 0.5 * m.amplitude * m.amplitude)
            .sum::<f64>()
            .sqrt()
    }

    /// `√(Σ |q|² A²/2)`: the rms slope `√⟨|∇s|²⟩` over the period, exact.
    pub fn rms_slope(&self) -> f64 {
        self.modes
            .iter()
            .map(|m| {
                0.5 * (m.amplitude * m.amplitude)
                    * (m.wavevector[0].powi(2) + m.wavevector[1].powi(2))
            })
            .sum::<f64>()
            .sqrt()
    }

    /// `2π / max |q|`.
    pub fn shortest_wavelength(&self) -> f64 {
        let q = self
            .modes
            .iter()
            .map(|m| m.wavevector[0].hypot(m.wavevector[1]))
            .fold(0.0, f64::max);
        2.0 * PI / q
    }

    /// The period `[L, W]` (`W` infinite for a profile).
    pub fn period(&self) -> [f64; 2] {
        self.period
    }

    /// Statistics (rms height and slope exact, extremes sampled and polished by Newton).
    pub fn statistics(&self) -> SurfaceStatistics {
        let lmin = self.shortest_wavelength();
        let e = sampled_extremes(self, self.period, lmin);
        SurfaceStatistics {
            rms_height: self.rms_height(),
            rms_slope: self.rms_slope(),
            max_height: e.max_height,
            min_height: e.min_height,
            shortest_wavelength: lmin,
            max_curvature: e.max_curvature,
            max_slope: e.max_slope,
        }
    }
}

impl RigidSurface for FourierSurface {
    fn jet(&self, x: f64, z: f64) -> SurfaceJet {
        let mut j = SurfaceJet {
            height: 0.0,
            gradient: [0.0; 2],
            hessian: [[0.0; 2]; 2],
        };
        for m in &self.modes {
            let q = m.wavevector;
            let (sin, cos) = (q[0] * x + q[1] * z + m.phase).sin_cos();
            let (a_s, a_c) = (m.amplitude * sin, m.amplitude * cos);
            j.height += a_c;
            j.gradient[0] -= a_s * q[0];
            j.gradient[1] -= a_s * q[1];
            j.hessian[0][0] -= a_c * q[0] * q[0];
            j.hessian[0][1] -= a_c * q[0] * q[1];
            j.hessian[1][1] -= a_c * q[1] * q[1];
        }
        j.hessian[1][0] = j.hessian[0][1];
        j
    }
    fn hessian_bound(&self) -> f64 {
        self.bound
    }
}

/// Spectral norm of a symmetric 2 × 2 matrix.
fn norm2(h: [[f64; 2]; 2]) -> f64 {
    let (a, b, d) = (h[0][0], h[0][1], h[1][1]);
    let m = 0.5 * (a + d);
    let r = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    (m + r).abs().max((m - r).abs())
}

/// `((max height, max ‖∇²s‖₂ sampled), min height)` of a surface periodic over `period` (an
/// infinite `W`: invariant in z), sampled at `λ_min/16` (a profile) or `λ_min/6` (a surface) and
/// the extremes polished by Newton on `∇s = 0`.
/// The sampled extremes of a surface: heights (polished by Newton), curvature and slope.
struct Extremes {
    max_height: f64,
    min_height: f64,
    max_curvature: f64,
    max_slope: f64,
}

fn sampled_extremes<S: RigidSurface + ?Sized>(s: &S, period: [f64; 2], lmin: f64) -> Extremes {
    let per = if period[1].is_finite() { 6.0 } else { 16.0 };
    let nx = ((per * period[0] / lmin).ceil() as usize).max(8);
    let nz = if period[1].is_finite() {
        ((per * period[1] / lmin).ceil() as usize).max(8)
    } else {
        1
    };
    let (dx, dz) = (
        period[0] / nx as f64,
        if nz > 1 { period[1] / nz as f64 } else { 0.0 },
    );
    let (mut hi, mut lo, mut curv, mut slope) = (
        (f64::NEG_INFINITY, [0.0; 2]),
        (f64::INFINITY, [0.0; 2]),
        0.0f64,
        0.0f64,
    );
    for j in 0..nz {
        for i in 0..nx {
            let p = [i as f64 * dx, j as f64 * dz];
            let jet = s.jet(p[0], p[1]);
            curv = curv.max(norm2(jet.hessian));
            slope = slope.max(jet.gradient[0].hypot(jet.gradient[1]));
            if jet.height > hi.0 {
                hi = (jet.height, p);
            }
            if jet.height < lo.0 {
                lo = (jet.height, p);
            }
        }
    }
    let polish = |start: [f64; 2], sign: f64| -> f64 {
        let mut p = start;
        let mut best = s.height(p[0], p[1]);
        for _ in 0..20 {
            let jet = s.jet(p[0], p[1]);
            let (g, h) = (jet.gradient, jet.hessian);
            let step = if nz > 1 {
                let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
                if det.abs() < 1e-300 {
                    break;
                }
                [
                    (h[1][1] * g[0] - h[0][1] * g[1]) / det,
                    (h[0][0] * g[1] - h[1][0] * g[0]) / det,
                ]
            } else {
                if h[0][0].abs() < 1e-300 {
                    break;
                }
                [g[0] / h[0][0], 0.0]
            };
            if step[0].abs() > dx || (nz > 1 && step[1].abs() > dz) {
                break;
            }
            let q = [p[0] - step[0], p[1] - step[1]];
            let v = s.height(q[0], q[1]);
            if sign * v < sign * best {
                break;
            }
            best = v;
            p = q;
            if step[0].abs() + step[1].abs() < 1e-14 * lmin {
                break;
            }
        }
        best
    };
    Extremes {
        max_height: polish(hi.1, 1.0),
        min_height: polish(lo.1, -1.0),
        max_curvature: curv,
        max_slope: slope,
    }
}

/// Coefficients `c` of the periodic cubic B-spline interpolating `f` on a uniform periodic grid:
/// `(c_{i−1} + 4 c_i + c_{i+1})/6 = f_i` (indices mod n), by Gauss–Seidel sweeps (the matrix is
/// diagonally dominant, each sweep shrinks the error by at least 2).
fn interpolate_periodic(f: &[f64]) -> Vec<f64> {
    let n = f.len();
    let mut c = f.to_vec();
    let scale = f
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    for _ in 0..200 {
        let mut change = 0.0f64;
        for i in 0..n {
            let (l, r) = (c[(i + n - 1) % n], c[(i + 1) % n]);
            let new = (6.0 * f[i] - l - r) / 4.0;
            change = change.max((new - c[i]).abs());
            c[i] = new;
        }
        if change <= 1e-16 * scale {
            break;
        }
    }
    c
}

/// Uniform cubic B-spline basis on a cell at `t ∈ [0, 1)` with its first and second derivatives
/// in `t`: `B_0 = (1 − t)³/6, B_1 = (3t³ − 6t² + 4)/6, B_2 = (−3t³ + 3t² + 3t + 1)/6, B_3 = t³/6`.
fn basis(t: f64) -> [[f64; 4]; 3] {
    let (t2, t3, u) = (t * t, t * t * t, 1.0 - t);
    [
        [
            u * u * u / 6.0,
            (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
            t3 / 6.0,
        ],
        [
            -0.5 * u * u,
            1.5 * t2 - 2.0 * t,
            -1.5 * t2 + t + 0.5,
            0.5 * t2,
        ],
        [u, 3.0 * t - 2.0, -3.0 * t + 1.0, t],
    ]
}

/// A periodic cubic (2D RVE) or bicubic (3D) B-spline through the samples of a uniform grid:
/// `n_x` samples at `x_i = i L/n_x` (and `n_z` at `z_j = j W/n_z`), one period, the last sample
/// not repeated. With `n_z = 1` the surface is invariant in z.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicSpline {
    n: [usize; 2],
    period: [f64; 2],
    /// Coefficients, row-major in z: `c[j n_x + i]`.
    coefficients: Vec<f64>,
    bound: f64,
}

/// Fewest samples per periodic direction of a spline surface.
pub const MIN_SPLINE_SAMPLES: usize = 4;

impl PeriodicSpline {
    /// The spline through `heights[j n_x + i]` (`n = [n_x, n_z]`, `n_z = 1` for a profile) over
    /// `period = [L, W]` (`W` ignored for a profile).
    pub fn new(
        heights: &[f64],
        n: [usize; 2],
        period: [f64; 2],
    ) -> Result<Self, RoughSurfaceError> {
        let [nx, nz] = n;
        if nx < MIN_SPLINE_SAMPLES || (nz != 1 && nz < MIN_SPLINE_SAMPLES) {
            return fail(format!(
                "a periodic spline needs at least {MIN_SPLINE_SAMPLES} samples per period in each \
                 direction, found {nx} × {nz}"
            ));
        }
        if heights.len() != nx * nz {
            return fail(format!(
                "expected {nx} × {nz} = {} heights, found {}",
                nx * nz,
                heights.len()
            ));
        }
        if let Some(i) = heights.iter().position(|h| !h.is_finite()) {
            return fail(format!(
                "the height of sample {} (x index {}, z index {}) is not finite: {}",
                i,
                i % nx,
                i / nx,
                heights[i]
            ));
        }
        check_length("the period along x", period[0])?;
        if nz > 1 {
            check_length("the period along z", period[1])?;
        }
        // Interpolate along x on every row, then along z on every column.
        let mut c = vec![0.0; nx * nz];
        for j in 0..nz {
            let row = interpolate_periodic(&heights[j * nx..(j + 1) * nx]);
            c[j * nx..(j + 1) * nx].copy_from_slice(&row);
        }
        if nz > 1 {
            for i in 0..nx {
                let col: Vec<f64> = (0..nz).map(|j| c[j * nx + i]).collect();
                for (j, v) in interpolate_periodic(&col).into_iter().enumerate() {
                    c[j * nx + i] = v;
                }
            }
        }
        let dx = period[0] / nx as f64;
        let dz = if nz > 1 { period[1] / nz as f64 } else { 1.0 };
        let at = |i: usize, j: usize| c[(j % nz) * nx + (i % nx)];
        let (mut a, mut d, mut b) = (0.0f64, 0.0f64, 0.0f64);
        for j in 0..nz {
            for i in 0..nx {
                a = a.max((at(i + nx - 1, j) - 2.0 * at(i, j) + at(i + 1, j)).abs());
                if nz > 1 {
                    d = d.max((at(i, j + nz - 1) - 2.0 * at(i, j) + at(i, j + 1)).abs());
                    b = b.max((at(i + 1, j + 1) - at(i, j + 1) - at(i + 1, j) + at(i, j)).abs());
                }
            }
        }
        let bound = (a / (dx * dx)).max(d / (dz * dz)) + b / (dx * dz);
        Ok(Self {
            n,
            period: [period[0], if nz > 1 { period[1] } else { f64::INFINITY }],
            coefficients: c,
            bound,
        })
    }

    /// Samples per period `[n_x, n_z]`.
    pub fn samples(&self) -> [usize; 2] {
        self.n
    }

    /// The period `[L, W]` (`W` infinite for a profile).
    pub fn period(&self) -> [f64; 2] {
        self.period
    }

    /// The shortest wavelength the grid carries: the Nyquist wavelength `2 min(Δx, Δz)` of its
    /// finer direction.
    pub fn shortest_wavelength(&self) -> f64 {
        let dx = self.period[0] / self.n[0] as f64;
        if self.n[1] > 1 {
            2.0 * dx.min(self.period[1] / self.n[1] as f64)
        } else {
            2.0 * dx
        }
    }

    /// Statistics by 4-point Gauss quadrature per cell (exact for the squared height and slope of
    /// a profile, whose integrands are polynomials of degree 6 per cell; to the quadrature's
    /// accuracy for a bicubic surface), extremes sampled and polished by Newton.
    pub fn statistics(&self) -> SurfaceStatistics {
        const G: [(f64, f64); 4] = [
            (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
            (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
            (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
            (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
        ];
        let [nx, nz] = self.n;
        let dx = self.period[0] / nx as f64;
        let dz = if nz > 1 {
            self.period[1] / nz as f64
        } else {
            0.0
        };
        let zpts: &[(f64, f64)] = if nz > 1 { &G } else { &[(0.0, 1.0)] };
        let (mut s1, mut s2, mut g2, mut w) = (0.0, 0.0, 0.0, 0.0);
        for j in 0..nz {
            for i in 0..nx {
                for &(tx, wx) in &G {
                    for &(tz, wz) in zpts {
                        let jet = self.jet((i as f64 + tx) * dx, (j as f64 + tz) * dz);
                        let ww = wx * wz;
                        s1 += ww * jet.height;
                        s2 += ww * jet.height * jet.height;
                        g2 += ww * (jet.gradient[0].powi(2) + jet.gradient[1].powi(2));
                        w += ww;
                    }
                }
            }
        }
        let mean = s1 / w;
        let lmin = self.shortest_wavelength();
        let e = sampled_extremes(self, self.period, lmin);
        SurfaceStatistics {
            rms_height: (s2 / w - mean * mean).max(0.0).sqrt(),
            rms_slope: (g2 / w).sqrt(),
            max_height: e.max_height,
            min_height: e.min_height,
            shortest_wavelength: lmin,
            max_curvature: e.max_curvature,
            max_slope: e.max_slope,
        }
    }
}

/// Cell index and local coordinate of `x` on a periodic grid of `n` cells of size `d`.
fn locate(x: f64, d: f64, n: usize) -> (usize, f64) {
    let s = x / d;
    let f = s.floor();
    let t = s - f;
    let i = (f as i64).rem_euclid(n as i64) as usize;
    (i, t.clamp(0.0, 1.0))
}

impl RigidSurface for PeriodicSpline {
    fn jet(&self, x: f64, z: f64) -> SurfaceJet {
        let [nx, nz] = self.n;
        let dx = self.period[0] / nx as f64;
        let (i, t) = locate(x, dx, nx);
        let bx = basis(t);
        let c = &self.coefficients;
        if nz == 1 {
            let mut v = [0.0; 3];
            for r in 0..4 {
                let ci = c[(i + nx + r - 1) % nx];
                for (k, vk) in v.iter_mut().enumerate() {
                    *vk += ci * bx[k][r];
                }
            }
            return SurfaceJet {
                height: v[0],
                gradient: [v[1] / dx, 0.0],
                hessian: [[v[2] / (dx * dx), 0.0], [0.0, 0.0]],
            };
        }
        let dz = self.period[1] / nz as f64;
        let (j, u) = locate(z, dz, nz);
        let bz = basis(u);
        // v[a][b]: ∂^a_t ∂^b_u of the tensor sum.
        let mut v = [[0.0; 3]; 3];
        for s in 0..4 {
            let row = (j + nz + s - 1) % nz;
            let mut along = [0.0; 3];
            for r in 0..4 {
                let ci = c[row * nx + (i + nx + r - 1) % nx];
                for (a, va) in along.iter_mut().enumerate() {
                    *va += ci * bx[a][r];
                }
            }
            for (a, va) in v.iter_mut().enumerate() {
                for (b, vab) in va.iter_mut().enumerate() {
                    if a + b <= 2 {
                        *vab += along[a] * bz[b][s];
                    }
                }
            }
        }
        let sxz = v[1][1] / (dx * dz);
        SurfaceJet {
            height: v[0][0],
            gradient: [v[1][0] / dx, v[0][1] / dz],
            hessian: [[v[2][0] / (dx * dx), sxz], [sxz, v[0][2] / (dz * dz)]],
        }
    }
    fn hessian_bound(&self) -> f64 {
        self.bound
    }
}
