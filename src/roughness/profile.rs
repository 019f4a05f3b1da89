//! Measured profiles: a CSV of `x, z`, detrended and turned into a line spectrum by the
//! periodogram.
//!
//! **File.** A header row naming (at least) the columns `x` and `z` (case-insensitive, any order,
//! other columns ignored), then one row per sample, comma-separated; blank lines and lines
//! starting with `#` are skipped. At least [`MIN_POINTS`] samples, `x` strictly increasing and
//! evenly spaced: every step within [`SPACING_TOLERANCE`] (relative) of the mean step
//! `Δx = (x_{N−1} − x_0)/(N − 1)`. The spectrum is made of squared heights, so every value must
//! have a finite square: `|x|, |z| ≤` [`MAX_VALUE`] `= √(largest double) ≈ 1.34·10¹⁵⁴`; a larger
//! value is an error naming the file, the line and the column.
//!
//! **Scaling.** The detrending and the periodogram run on `x/2^a` and `z/2^b`, the powers of two
//! that bring the largest `|x|` and `|z|` into `[1, 2)`; the variances are multiplied back by
//! `4^b`. Scaling by a power of two is exact, so the result is that of the unscaled arithmetic
//! wherever that does not overflow (the DFT's `|Z_n|² ~ N² z²` would from `|z| ~ 10¹⁵⁰` on).
//!
//! **Detrending** ([`Detrend`]). By default the least-squares line `a + b x` is subtracted (mean
//! and tilt of the measurement); `detrend = "mean"` subtracts the mean only, for a record that is
//! already one period of a periodic profile (a synthetic sum of grid harmonics, or a record made
//! periodic). The least-squares line of a periodic record is not zero: on the grid `x_j = jΔx`,
//! `j < N`, a cosine `h cos(2πmx/L)` has `Σ_j j cos(2πmj/N) = −N/2`, so the fitted slope is
//! `b = −6hN/(L(N² − 1)) ≈ −6h/(NL)` and the detrending adds a sawtooth of jump `≈ 6h/N` whose lines
//! (amplitude `6h/(πNm)`, line `m`) carry a slope variance that is the same for every line; the
//! hysteresis integrands weigh `q² Im E*(qv)`, so these lines can carry a large part of μ where
//! the loss peak lies at fine wavelengths (docs/theory.md §18.2). A sine of `m` periods over the record correlates with `x`
//! (`∫_0^1 (x − ½) sin 2πmx dx = −1/(2πm)`), and the subtracted line is a sawtooth
//! `x − ½ = −Σ_m sin(2πmx)/(πm)`: the detrending shifts the sine coefficient of every line `m` by
//! `b/(πm)` (`b` the fitted slope), a bias of the lowest few lines of a measured profile (for one
//! sine at line `m`, `12/(π² m²)` of its power: 5 % at `m = 5`, 0.08 % at `m = 40`).
//!
//! **Periodogram.** The `N` samples are taken as one period `L = N Δx`; with the DFT
//! `Z_n = Σ_j z_j e^{−2πi jn/N}`, Parseval gives `(1/N) Σ z_j² = Σ_{n=1}^{N−1} |Z_n|²/N²` (the mean
//! is zero), so line `q_n = 2πn/L`, `1 ≤ n < N/2`, carries the variance `w_n = 2|Z_n|²/N²` and the
//! Nyquist line `n = N/2` (`N` even) `w = |Z_{N/2}|²/N²`. A harmonic `h cos(q_m x)` on the grid
//! has `Z_m = N h/2`: `w_m = h²/2`, all in one line. The equivalent density is
//! `C1D(q_n) = w_n/(2Δq)`, `Δq = 2π/L`, in the convention `⟨z²⟩ = 2∫_0^∞ C1D dq`.
//!
//! **Window.** A record that is not periodic over `L` (every measured one, and the detrending's
//! residual sawtooth) jumps at its ends; the jump's spectrum falls only as `1/m` in amplitude, and
//! the hysteresis integrands weigh `q² … q³`, so without a window the leakage can dominate the fine
//! scales. The default `window = "hann"` multiplies the detrended samples by
//! `w_j = √(8/3) sin²(πj/N)` (`Σ w_j²/N = 1`): a grid harmonic then puts `h²/12, h²/3, h²/12`
//! into the lines `m − 1, m, m + 1` (sum `h²/2`), and the leakage falls as `m⁻³`. `window = "none"` keeps one line per grid harmonic.

use std::path::Path;

use super::fft::dft_real;
use super::spectrum::LineSpectrum;
use super::RoughnessError;

/// Fewest samples a profile may have.
pub const MIN_POINTS: usize = 16;

/// Largest magnitude of a value of the file: the square root of the largest double.
pub const MAX_VALUE: f64 = 1.340_780_792_994_259_6e154;

/// The power of two `2^k` that brings the largest `|v|` into `[1, 2)` (1 when all are zero).
fn binary_scale(v: &[f64]) -> f64 {
    let m = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if !(m > 0.0 && m.is_finite()) {
        return 1.0;
    }
    2f64.powi((m.log2().floor() as i32).clamp(-1000, 1000))
}

/// Largest relative departure of a step of `x` from the mean step.
pub const SPACING_TOLERANCE: f64 = 0.01;

/// The data window of the periodogram.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Window {
    /// `w_j = √(8/3) sin²(πj/N)` (module doc): leakage falling as `m⁻³`.
    #[default]
    Hann,
    /// No window: a line per grid harmonic, leakage `∝ 1/m` from the ends' mismatch.
    None,
}

/// What the periodogram subtracts from the samples first (module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Detrend {
    /// The least-squares line `a + b x` (mean and tilt of a measurement).
    #[default]
    Line,
    /// The mean only: the record is one period of a periodic profile.
    Mean,
}

/// An evenly sampled profile.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Abscissae (increasing, even steps).
    pub x: Vec<f64>,
    /// Heights.
    pub z: Vec<f64>,
}

impl Profile {
    /// Reads and checks the CSV file `path` (`name` is used in errors).
    pub fn from_file(path: &Path) -> Result<Profile, RoughnessError> {
        let name = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|e| RoughnessError::ProfileUnreadable {
                file: name.clone(),
                reason: e.to_string(),
            })?;
        Profile::from_csv(&text, &name)
    }

    /// Parses and checks CSV text (`name` is used in errors).
    pub fn from_csv(text: &str, name: &str) -> Result<Profile, RoughnessError> {
        let mut rows = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (_, header) = rows.next().ok_or(RoughnessError::ProfileTooFewPoints {
            file: name.into(),
            found: 0,
            minimum: MIN_POINTS,
        })?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_lowercase()).collect();
        let column = |c: &'static str| {
            names
                .iter()
                .position(|n| n == c)
                .ok_or(RoughnessError::ProfileMissingColumn {
                    file: name.into(),
                    column: c,
                    header: header.into(),
                })
        };
        let (ix, iz) = (column("x")?, column("z")?);
        let mut profile = Profile {
            x: Vec::new(),
            z: Vec::new(),
        };
        let mut lines = Vec::new();
        for (line, row) in rows {
            let cells: Vec<&str> = row.split(',').map(str::trim).collect();
            let value = |i: usize, c: &'static str| -> Result<f64, RoughnessError> {
                let text = cells.get(i).copied().unwrap_or("");
                let v: f64 = text.parse().map_err(|_| RoughnessError::ProfileBadValue {
                    file: name.into(),
                    line,
                    column: c,
                    text: text.into(),
                })?;
                if !v.is_finite() {
                    return Err(RoughnessError::ProfileNotFinite {
                        file: name.into(),
                        line,
                        column: c,
                    });
                }
                if v.abs() > MAX_VALUE {
                    return Err(RoughnessError::ProfileTooLarge {
                        file: name.into(),
                        line,
                        column: c,
                        value: v,
                        limit: MAX_VALUE,
                    });
                }
                Ok(v)
            };
            profile.x.push(value(ix, "x")?);
            profile.z.push(value(iz, "z")?);
            lines.push(line);
        }
        profile.check(name, &lines)?;
        Ok(profile)
    }

    /// Checks the number of points and the spacing; `lines[i]` is the file line of sample `i`.
    fn check(&self, name: &str, lines: &[usize]) -> Result<(), RoughnessError> {
        let n = self.x.len();
        if n < MIN_POINTS {
            return Err(RoughnessError::ProfileTooFewPoints {
                file: name.into(),
                found: n,
                minimum: MIN_POINTS,
            });
        }
        for (w, &line) in self.x.windows(2).zip(&lines[1..]) {
            if w[1] <= w[0] {
                return Err(RoughnessError::ProfileNotIncreasing {
                    file: name.into(),
                    line,
                });
            }
        }
        let mean_step = self.step();
        for (w, &line) in self.x.windows(2).zip(&lines[1..]) {
            let step = w[1] - w[0];
            if (step - mean_step).abs() > SPACING_TOLERANCE * mean_step {
                return Err(RoughnessError::ProfileUneven {
                    file: name.into(),
                    line,
                    step,
                    mean_step,
                    tolerance: SPACING_TOLERANCE,
                });
            }
        }
        Ok(())
    }

    /// Mean step `Δx = (x_{N−1} − x_0)/(N − 1)`.
    pub fn step(&self) -> f64 {
        (self.x[self.x.len() - 1] - self.x[0]) / (self.x.len() - 1) as f64
    }

    /// The heights minus their least-squares line `a + b x` ([`Detrend::Line`]) or their mean
    /// ([`Detrend::Mean`]).
    pub fn detrended(&self, detrend: Detrend) -> Vec<f64> {
        let (z, scale) = self.detrended_scaled(detrend);
        z.into_iter().map(|v| v * scale).collect()
    }

    /// [`Profile::detrended`] divided by the power of two `2^b` of the heights (module doc), and
    /// `2^b`.
    fn detrended_scaled(&self, detrend: Detrend) -> (Vec<f64>, f64) {
        let (sx, sz) = (binary_scale(&self.x), binary_scale(&self.z));
        let x: Vec<f64> = self.x.iter().map(|v| v / sx).collect();
        let z: Vec<f64> = self.z.iter().map(|v| v / sz).collect();
        let n = x.len() as f64;
        let mx = x.iter().sum::<f64>() / n;
        let mz = z.iter().sum::<f64>() / n;
        let sxx: f64 = x.iter().map(|x| (x - mx) * (x - mx)).sum();
        let sxz: f64 = x.iter().zip(&z).map(|(x, z)| (x - mx) * (z - mz)).sum();
        let b = match detrend {
            Detrend::Line => sxz / sxx,
            Detrend::Mean => 0.0,
        };
        let detrended = x
            .iter()
            .zip(&z)
            .map(|(x, z)| z - mz - b * (x - mx))
            .collect();
        (detrended, sz)
    }

    /// The periodogram of the detrended (and, with [`Window::Hann`], windowed) profile as lines
    /// `q_n = 2πn/(N Δx)` with variances `w_n` (module doc); `hurst` for the 2D companion, or
    /// `None` to fit it ([`fit_hurst`]).
    pub fn spectrum(
        &self,
        hurst: Option<f64>,
        window: Window,
        detrend: Detrend,
        name: &str,
    ) -> Result<LineSpectrum, RoughnessError> {
        let (mut z, sz) = self.detrended_scaled(detrend);
        if window == Window::Hann {
            let n = z.len() as f64;
            let c = (8.0f64 / 3.0).sqrt();
            for (j, zj) in z.iter_mut().enumerate() {
                *zj *= c * (std::f64::consts::PI * j as f64 / n).sin().powi(2);
            }
        }
        let scale: f64 = self.z.iter().map(|v| (v / sz).abs()).fold(0.0, f64::max);
        let (wavenumbers, mut variances) = periodogram(&z, self.step());
        let total: f64 = variances.iter().sum();
        if total <= 1e-24 * scale * scale {
            return Err(RoughnessError::ProfileFlat { file: name.into() });
        }
        variances.iter_mut().for_each(|w| *w *= sz * sz);
        let hurst = hurst.unwrap_or_else(|| fit_hurst(&wavenumbers, &variances));
        Ok(LineSpectrum {
            wavenumbers,
            variances,
            hurst,
        })
    }
}

/// Lines `q_n = 2πn/(N Δx)`, `1 ≤ n ≤ N/2`, and their variances `w_n` (`2|Z_n|²/N²`, the Nyquist
/// line `|Z_{N/2}|²/N²`) of samples `z` (mean zero) at spacing `step` (module doc).
pub fn periodogram(z: &[f64], step: f64) -> (Vec<f64>, Vec<f64>) {
    let n = z.len();
    let zz = dft_real(z);
    let dq = 2.0 * std::f64::consts::PI / (n as f64 * step);
    let nf = n as f64;
    zz.iter()
        .enumerate()
        .take(n / 2 + 1)
        .skip(1)
        .map(|(k, zk)| {
            let factor = if 2 * k == n { 1.0 } else { 2.0 };
            (k as f64 * dq, factor * zk.norm_sqr() / (nf * nf))
        })
        .unzip()
}

/// Least-squares Hurst exponent of lines: the slope `s` of `ln w` against `ln q` (lines with
/// `w > 10⁻¹² max w`, above round-off) is that of `C1D ∝ q^{−(1+2H)}`, so `H = −(1 + s)/2`,
/// clamped to `[0.05, 1]`.
pub fn fit_hurst(q: &[f64], w: &[f64]) -> f64 {
    let floor = 1e-12 * w.iter().copied().fold(0.0, f64::max);
    let pts: Vec<(f64, f64)> = q
        .iter()
        .zip(w)
        .filter(|(_, &w)| w > floor)
        .map(|(&q, &w)| (q.ln(), w.ln()))
        .collect();
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return 1.0;
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (-(1.0 + sxy / sxx) / 2.0).clamp(0.05, 1.0)
}
