//! The contact area measured on the deformed face (docs/theory.md §13).
//!
//! A contact indicator `φ` (positive in contact) is sampled on the deformed contact face at
//! sub-element resolution: [`super::ContactFace::sample_face`] evaluates the NURBS face at
//! `n × n` Gauss points of every face element (`n` per element in 2D), so that the sample grid is
//! a tensor product over the whole periodic face. The measure of `{φ > 0}` is then taken on that
//! grid with `φ` interpolated linearly between neighbouring samples:
//!
//! - **2D** (a curve): each interval between consecutive samples (and the periodic wrap) adds
//!   its length where both ends are positive, and the part `Δx·φ₀/(φ₀ − φ₁)` up to the zero
//!   crossing where they differ in sign; the crossings are the contact edges.
//! - **3D** (a surface): each grid cell is split into two triangles on which `φ` is linear; a
//!   triangle with one positive vertex contributes `A·t₁t₂` (its corner cut at the two zero
//!   crossings `t = φ₊/(φ₊ − φ₋)` of its edges), one with two positive vertices `A·(1 − t₁t₂)` for
//!   the negative corner, and the zero contour inside a triangle is the segment between its two
//!   crossings, whose lengths sum to the perimeter of the contact patches.
//!
//! Both are exact for a piecewise-linear field, so for a smooth field they converge with the
//! square of the sample spacing; the sampling itself resolves the field within the element
//! (a zero crossing is not interpolated from control-point values, which for `p ≥ 2` are not
//! values of the field). Lengths and areas are those of the face projected on the mean plane
//! (`x` in 2D, `x–z` in 3D) in the current configuration; the fraction divides by the nominal
//! face measure (`L`, or `L·W`).
//!
//! The indicator the RVE reports is the gap (§13): `φ = −g` where `g` is the normal gap of the
//! deformed face point against the rigid surface.

/// Samples of a contact indicator on a periodic tensor grid over the face.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceSamples {
    /// Grid points along x and along z (1 in 2D).
    pub shape: [usize; 2],
    /// Samples per element and direction (the element width is `period·samples_per_element/shape`).
    pub samples_per_element: usize,
    /// Period of the face along x and z (`L`, `W`; the z entry is unused in 2D).
    pub period: [f64; 2],
    /// Current position of each sample, index `iz·nx + ix`, increasing with `ix` and `iz` within
    /// one period.
    pub position: Vec<[f64; 3]>,
    /// Normal gap `g` at each sample (`> 0` open, `< 0` penetrated).
    pub gap: Vec<f64>,
    /// Interpolated contact pressure `p_h = Σ_A N_A p_A` at each sample.
    pub pressure: Vec<f64>,
    /// Reference face measure of each sample (Gauss weight × reference surface Jacobian of the
    /// `n`-point rule per element), so that `Σ_k p_k w_k ∂g/∂x|_k` is the contact force of `p_h`
    /// integrated by that rule (empty where the caller gives no weights).
    pub weight: Vec<f64>,
    /// `∂g/∂x` at each sample (the unit surface normal at the foot point for closest-point gaps;
    /// empty where the caller gives none).
    pub gap_gradient: Vec<[f64; 3]>,
}

/// The measure of `{φ > 0}` on the face.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactArea {
    /// Contact fraction of the nominal face measure.
    pub fraction: f64,
    /// 2D: number of contact edges (zero crossings); 3D: length of the contact boundary.
    pub boundary: f64,
    /// 2D: positions (x) of the contact edges in increasing order; empty in 3D.
    pub edges: Vec<f64>,
}

/// Error of malformed samples (a bug of the caller, reported rather than panicking).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleError(pub String);

impl std::fmt::Display for SampleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "contact-area samples: {}", self.0)
    }
}

impl std::error::Error for SampleError {}

/// The levels at which [`FaceSamples::pressure_distribution`] gives the quantiles of the local
/// contact pressure.
pub const PRESSURE_QUANTILE_LEVELS: [f64; 9] = [0.0, 0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 0.95, 1.0];

/// How the local contact pressure is distributed over the contact zone: the pressure seen by a
/// point drawn uniformly from the samples in contact (the samples are uniform in the
/// reference coordinates of the face, so this is the distribution over the reference contact
/// area, in which the nominal pressure is measured).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PressureDistribution {
    /// Fraction of the samples in the contact zone.
    pub loaded_fraction: f64,
    /// Mean pressure over those samples.
    pub mean: f64,
    /// The quantiles at [`PRESSURE_QUANTILE_LEVELS`] (all 0 without contact).
    pub quantiles: [f64; PRESSURE_QUANTILE_LEVELS.len()],
}

impl FaceSamples {
    fn check(&self, phi: &[f64]) -> Result<(), SampleError> {
        let n = self.shape[0] * self.shape[1];
        if n == 0 || self.position.len() != n || phi.len() != n {
            return Err(SampleError(format!(
                "grid {}×{} with {} positions and {} indicator values",
                self.shape[0],
                self.shape[1],
                self.position.len(),
                phi.len()
            )));
        }
        let periods = if self.shape[1] > 1 { 2 } else { 1 };
        for d in 0..periods {
            if !(self.period[d].is_finite() && self.period[d] > 0.0) {
                return Err(SampleError(format!("period {} = {}", d, self.period[d])));
            }
        }
        if phi.iter().any(|v| !v.is_finite()) {
            return Err(SampleError("non-finite indicator value".into()));
        }
        Ok(())
    }

    /// The measure of `{φ > 0}` with `φ` given at every sample (2D when `shape[1] == 1`).
    pub fn measure(&self, phi: &[f64]) -> Result<ContactArea, SampleError> {
        self.check(phi)?;
        if phi.iter().all(|&v| v > 0.0) {
            // Full contact, exactly (a sum of interval lengths may round below 1).
            return Ok(ContactArea {
                fraction: 1.0,
                ..Default::default()
            });
        }
        if self.shape[1] == 1 {
            let profile: Vec<(f64, f64)> = self
                .position
                .iter()
                .zip(phi)
                .map(|(x, &v)| (x[0], v))
                .collect();
            Ok(profile_measure(&profile, self.period[0]))
        } else {
            Ok(self.grid_measure(phi))
        }
    }

    /// The distribution of the interpolated pressure `p_h` over the samples of the contact zone
    /// (where [`Self::contact_indicator`] is positive: the gap closed, or a hole under pressure),
    /// [`PressureDistribution`]; quantiles by the nearest-rank rule on the sorted samples. The
    /// samples just beyond the contact edges, where `p_h` is positive only through the support
    /// of the last active node, are left out.
    pub fn pressure_distribution(&self) -> Result<PressureDistribution, SampleError> {
        let phi = self.contact_indicator()?;
        let mut loaded: Vec<f64> = self
            .pressure
            .iter()
            .zip(&phi)
            .filter(|(p, f)| **f > 0.0 && p.is_finite())
            .map(|(p, _)| p.max(0.0))
            .collect();
        if loaded.is_empty() {
            return Ok(PressureDistribution::default());
        }
        loaded.sort_by(f64::total_cmp);
        let n = loaded.len();
        let quantiles = PRESSURE_QUANTILE_LEVELS
            .map(|q| loaded[((q * (n - 1) as f64).round() as usize).min(n - 1)]);
        Ok(PressureDistribution {
            loaded_fraction: n as f64 / self.pressure.len().max(1) as f64,
            mean: loaded.iter().sum::<f64>() / n as f64,
            quantiles,
        })
    }

    /// Contact where the gap is below `tolerance` (`φ = tolerance − g`).
    pub fn gap_area(&self, tolerance: f64) -> Result<ContactArea, SampleError> {
        let phi: Vec<f64> = self.gap.iter().map(|g| tolerance - g).collect();
        self.measure(&phi)
    }

    /// The contact area on the deformed face: the zero crossings of the gap, `φ = −g`, with the
    /// holes filled. Inside a contact zone the discrete gap is zero only weakly (`∫ N_A g = 0`
    /// for every active node `A`) and oscillates about zero, so `{g > 0}` also has small islands
    /// inside the zone. An island is a hole, not a separation, when the interpolated pressure is
    /// positive on all of it; a separated region holds samples without pressure (beyond the
    /// support of the last active node). Holes count as contact ([`Self::contact_indicator`]).
    ///
    /// Each edge is then refined from the open side (in 3D along the grid lines in x and in z,
    /// the area being the mean of the two integrals of the refined chords): near a smooth
    /// contact edge the gap opens like `g = A d^{3/2}(1 + c d + …)` (Westergaard, Hertz;
    /// docs/theory.md §4, §13), so `g^{2/3} = α d + β d² + O(d³)` in the distance `d` from the
    /// edge. Its least-squares quadratic through the open samples 1 to 4 elements beyond the
    /// crossing ([`QUADRATIC_WINDOW`]), extrapolated to its zero, places the edge without the weak
    /// constraint's oscillation of the gap next to it and without the bias a straight line takes
    /// from the curvature `β`. Where that window is not all open (a neighbouring patch, a coarse
    /// mesh) the straight line over 0.5–2 elements ([`LINEAR_WINDOW`]) stands in; the crossing
    /// stands where neither window is all open, the fit has no positive slope, or it moves the
    /// edge by more than [`MAX_SHIFT`] elements.
    /// [`Self::crossing_area`] is the measure without the refinement.
    pub fn contact_area(&self) -> Result<ContactArea, SampleError> {
        let phi = self.contact_indicator()?;
        let mut area = self.measure(&phi)?;
        if self.samples_per_element == 0 || phi.iter().all(|&v| v > 0.0) {
            return Ok(area);
        }
        let [nx, nz] = self.shape;
        let [lx, lz] = self.period;
        if nz == 1 {
            let line = Line {
                coordinate: self.position.iter().map(|p| p[0]).collect(),
                phi: phi.clone(),
                gap: self.gap.clone(),
                length: lx,
                width: lx * self.samples_per_element as f64 / nx as f64,
            };
            let (grown, edges) = line.refined_edges();
            area.fraction = (area.fraction + grown / lx).clamp(0.0, 1.0);
            area.edges = edges;
            return Ok(area);
        }
        // 3D: the area as the integral of the refined contact chords along the x-lines over z,
        // and along the z-lines over x, averaged (each line refined as in 2D).
        let chords = |along_x: bool| -> f64 {
            let (n_line, n_lines, length, other) = if along_x {
                (nx, nz, lx, lz)
            } else {
                (nz, nx, lz, lx)
            };
            let width = length * self.samples_per_element as f64 / n_line as f64;
            let index = |i: usize, j: usize| if along_x { j * nx + i } else { i * nx + j };
            let coord = |k: usize| {
                if along_x {
                    self.position[k][0]
                } else {
                    self.position[k][2]
                }
            };
            let mut total = 0.0;
            for j in 0..n_lines {
                let ks: Vec<usize> = (0..n_line).map(|i| index(i, j)).collect();
                let line = Line {
                    coordinate: ks.iter().map(|&k| coord(k)).collect(),
                    phi: ks.iter().map(|&k| phi[k]).collect(),
                    gap: ks.iter().map(|&k| self.gap[k]).collect(),
                    length,
                    width,
                };
                let crossing = profile_measure(
                    &line
                        .coordinate
                        .iter()
                        .copied()
                        .zip(line.phi.iter().copied())
                        .collect::<Vec<_>>(),
                    length,
                );
                let (grown, _) = line.refined_edges();
                // Spacing of line j across the lines (midpoints between neighbours, periodic).
                let across = |m: usize| {
                    let k = index(0, m % n_lines);
                    let c = if along_x {
                        self.position[k][2]
                    } else {
                        self.position[k][0]
                    };
                    c + if m >= n_lines { other } else { 0.0 }
                };
                let below = if j == 0 {
                    across(n_lines - 1) - other
                } else {
                    across(j - 1)
                };
                let spacing = 0.5 * (across(j + 1) - below);
                total += spacing * (crossing.fraction * length + grown);
            }
            total / (length * other)
        };
        area.fraction = (0.5 * (chords(true) + chords(false))).clamp(0.0, 1.0);
        Ok(area)
    }

    /// The contact measure from the zero crossings alone (holes filled, no edge refinement).
    pub fn crossing_area(&self) -> Result<ContactArea, SampleError> {
        let phi = self.contact_indicator()?;
        self.measure(&phi)
    }

    /// `φ = −g`, raised to the smallest positive number on the open islands that carry pressure
    /// at every sample (pressure above `1e-10` of the largest; see [`Self::contact_area`]).
    pub fn contact_indicator(&self) -> Result<Vec<f64>, SampleError> {
        self.check(&self.gap)?;
        if self.pressure.len() != self.gap.len() {
            return Err(SampleError(format!(
                "{} pressure values for {} samples",
                self.pressure.len(),
                self.gap.len()
            )));
        }
        let [nx, nz] = self.shape;
        let pmax = self.pressure.iter().copied().fold(0.0, f64::max);
        let loaded = |k: usize| self.pressure[k] > 1e-10 * pmax;
        let open = |k: usize| self.gap[k] > 0.0;
        let mut phi: Vec<f64> = self.gap.iter().map(|g| -g).collect();
        let mut seen = vec![false; phi.len()];
        let mut island = Vec::new();
        let mut stack = Vec::new();
        for start in 0..phi.len() {
            if seen[start] || !open(start) {
                continue;
            }
            // The island of open samples connected to `start` (4-neighbourhood, periodic).
            island.clear();
            stack.push(start);
            seen[start] = true;
            while let Some(k) = stack.pop() {
                island.push(k);
                let (i, j) = (k % nx, k / nx);
                let mut neighbours = [usize::MAX; 4];
                neighbours[0] = j * nx + (i + 1) % nx;
                neighbours[1] = j * nx + (i + nx - 1) % nx;
                if nz > 1 {
                    neighbours[2] = ((j + 1) % nz) * nx + i;
                    neighbours[3] = ((j + nz - 1) % nz) * nx + i;
                }
                for m in neighbours {
                    if m != usize::MAX && !seen[m] && open(m) {
                        seen[m] = true;
                        stack.push(m);
                    }
                }
            }
            if pmax > 0.0 && island.iter().all(|&k| loaded(k)) {
                for &k in &island {
                    phi[k] = f64::MIN_POSITIVE;
                }
            }
        }
        Ok(phi)
    }

    /// Contact where the interpolated pressure exceeds `threshold` (`φ = p_h − threshold`).
    pub fn pressure_area(&self, threshold: f64) -> Result<ContactArea, SampleError> {
        let phi: Vec<f64> = self.pressure.iter().map(|p| p - threshold).collect();
        self.measure(&phi)
    }

    fn grid_measure(&self, phi: &[f64]) -> ContactArea {
        let [nx, nz] = self.shape;
        let [lx, lz] = self.period;
        // Position of grid point (i, j) for i ≤ nx, j ≤ nz: the periodic image beyond the last.
        let point = |i: usize, j: usize| -> ([f64; 2], f64) {
            let k = (j % nz) * nx + (i % nx);
            let p = self.position[k];
            (
                [
                    p[0] + if i >= nx { lx } else { 0.0 },
                    p[2] + if j >= nz { lz } else { 0.0 },
                ],
                phi[k],
            )
        };
        let (mut area, mut boundary) = (0.0, 0.0);
        for j in 0..nz {
            for i in 0..nx {
                let a = point(i, j);
                let b = point(i + 1, j);
                let c = point(i + 1, j + 1);
                let d = point(i, j + 1);
                for tri in [[a, b, c], [a, c, d]] {
                    let (s, l) = triangle_measure(tri);
                    area += s;
                    boundary += l;
                }
            }
        }
        ContactArea {
            fraction: area / (lx * lz),
            boundary,
            edges: Vec::new(),
        }
    }
}

/// One periodic line of samples (the 2D face, or a grid line of the 3D face) for the edge
/// refinement of [`FaceSamples::contact_area`].
struct Line {
    coordinate: Vec<f64>,
    phi: Vec<f64>,
    gap: Vec<f64>,
    length: f64,
    /// Element width along the line.
    width: f64,
}

impl Line {
    /// The total growth of the contact length by the refined edges, and the refined edge
    /// positions (sorted).
    fn refined_edges(&self) -> (f64, Vec<f64>) {
        let n = self.coordinate.len();
        let mut edges = Vec::new();
        let mut grown = 0.0;
        for i in 0..n {
            let j = (i + 1) % n;
            let (x0, p0) = (self.coordinate[i], self.phi[i]);
            let (x1, p1) = (
                self.coordinate[j] + if j == 0 { self.length } else { 0.0 },
                self.phi[j],
            );
            if (p0 > 0.0) == (p1 > 0.0) {
                continue;
            }
            let t = p0 / (p0 - p1);
            let xc = x0 + t * (x1 - x0);
            // The open side is towards x1 when x0 is in contact.
            let direction = if p0 > 0.0 { 1.0 } else { -1.0 };
            let shift = self.edge_shift(xc, direction).unwrap_or(0.0);
            grown += shift;
            edges.push((xc + direction * shift).rem_euclid(self.length));
        }
        edges.sort_by(f64::total_cmp);
        (grown, edges)
    }

    /// How far the edge at the crossing `xc` (open side in `direction`, ±1) moves into the open
    /// side: the zero of the quadratic fit of `g^{2/3}` over [`QUADRATIC_WINDOW`], else (that
    /// window not all open, or its fit failing) of the linear fit over [`LINEAR_WINDOW`]
    /// (docs/theory.md §13); `None` when neither applies.
    fn edge_shift(&self, xc: f64, direction: f64) -> Option<f64> {
        self.window_fit(xc, direction, QUADRATIC_WINDOW, 2)
            .or_else(|| self.window_fit(xc, direction, LINEAR_WINDOW, 1))
    }

    /// The shift of the edge by the least-squares polynomial of `degree` (1 or 2) in the distance
    /// `t` (element widths) from the crossing, fitted to `g^{2/3}` at the samples with `t` in
    /// `window`, evaluated at its zero of positive slope. `None` when a sample up to the window's
    /// end is in contact (or not open), the fit has fewer than `degree + 2` points, its slope is
    /// not positive over the window and at the zero, or the shift exceeds [`MAX_SHIFT`] elements.
    fn window_fit(&self, xc: f64, direction: f64, window: [f64; 2], degree: usize) -> Option<f64> {
        let (length, width) = (self.length, self.width);
        let mut points = Vec::new();
        for k in 0..self.coordinate.len() {
            let d = direction * (self.coordinate[k] - xc);
            let d = d - length * (d / length).round(); // nearest periodic image
            if d <= 0.0 || d > window[1] * width {
                continue;
            }
            if self.phi[k] > 0.0 || self.gap[k] <= 0.0 {
                return None;
            }
            if d >= window[0] * width {
                points.push((d / width, self.gap[k].powf(2.0 / 3.0)));
            }
        }
        if points.len() < degree + 2 {
            return None;
        }
        let zero = polynomial_zero(&points, degree, window)?;
        (zero.abs() <= MAX_SHIFT).then_some(zero * width)
    }
}

/// The window of the quadratic edge fit, in element widths beyond the crossing: it leaves out
/// the first element, where the weak constraint's oscillation of the gap lives.
pub const QUADRATIC_WINDOW: [f64; 2] = [1.0, 4.0];

/// The window of the linear edge fit (the fallback where the quadratic window is not all open).
pub const LINEAR_WINDOW: [f64; 2] = [0.5, 2.0];

/// The largest shift of an edge by the refinement, in element widths.
pub const MAX_SHIFT: f64 = 0.5;

/// The zero of positive slope of the least-squares polynomial `y = b₀ + b₁s + b₂s²` (`degree` 1
/// or 2; `s = t − t̄` about the mean of the points), in `t`; `None` when the normal equations are
/// singular, the slope is not positive at both ends of `window` or the polynomial has no such
/// zero. The zero `s* = −2b₀/(b₁ + √(b₁² − 4b₀b₂))` is the root on the increasing branch, in
/// the form that stays accurate (and tends to `−b₀/b₁`) as `b₂ → 0`.
fn polynomial_zero(points: &[(f64, f64)], degree: usize, window: [f64; 2]) -> Option<f64> {
    let m = points.len() as f64;
    let mean = points.iter().map(|p| p.0).sum::<f64>() / m;
    let n = degree + 1;
    // Normal equations Σ s^(i+j) b_j = Σ s^i y.
    let mut a = [[0.0; 4]; 3];
    for &(t, y) in points {
        let s = t - mean;
        let powers = [1.0, s, s * s];
        for i in 0..n {
            for j in 0..n {
                a[i][j] += powers[i] * powers[j];
            }
            a[i][3] += powers[i] * y;
        }
    }
    let b = solve_small(&mut a, n)?;
    let (b0, b1, b2) = (b[0], b[1], if degree == 2 { b[2] } else { 0.0 });
    let slope = |t: f64| b1 + 2.0 * b2 * (t - mean);
    if slope(window[0]) <= 0.0 || slope(window[1]) <= 0.0 {
        return None;
    }
    let discriminant = b1 * b1 - 4.0 * b0 * b2;
    if discriminant < 0.0 {
        return None;
    }
    let denominator = b1 + discriminant.sqrt();
    if denominator <= 0.0 {
        return None;
    }
    Some(mean - 2.0 * b0 / denominator)
}

/// Gaussian elimination with partial pivoting of the `n × n` system in `a` (right-hand side in
/// column 3); `None` when it is singular.
fn solve_small(a: &mut [[f64; 4]; 3], n: usize) -> Option<[f64; 3]> {
    let scale = (0..n).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    for c in 0..n {
        let pivot = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        let size = a[pivot][c].abs();
        if size.is_nan() || size <= 1e-12 * scale {
            return None;
        }
        a.swap(c, pivot);
        let row = a[c];
        for below in a.iter_mut().take(n).skip(c + 1) {
            let f = below[c] / row[c];
            for (x, y) in below[c..].iter_mut().zip(&row[c..]) {
                *x -= f * y;
            }
        }
    }
    let mut x = [0.0; 3];
    for r in (0..n).rev() {
        let mut v = a[r][3];
        for k in r + 1..n {
            v -= a[r][k] * x[k];
        }
        x[r] = v / a[r][r];
    }
    Some(x)
}

/// Length fraction of a periodic profile `(x, φ)` (x increasing within one period `length`) where
/// `φ > 0`, with the zero crossings interpolated linearly; the crossings are the edges.
pub fn profile_measure(profile: &[(f64, f64)], length: f64) -> ContactArea {
    let n = profile.len();
    let mut active = 0.0;
    let mut edges = Vec::new();
    for i in 0..n {
        let (x0, p0) = profile[i];
        let (mut x1, p1) = profile[(i + 1) % n];
        if i + 1 == n {
            x1 += length;
        }
        let dx = x1 - x0;
        match (p0 > 0.0, p1 > 0.0) {
            (true, true) => active += dx,
            (false, false) => {}
            (true, false) => {
                let t = p0 / (p0 - p1);
                active += dx * t;
                edges.push(x0 + t * dx);
            }
            (false, true) => {
                let t = p1 / (p1 - p0);
                active += dx * t;
                edges.push(x1 - t * dx);
            }
        }
    }
    for e in &mut edges {
        *e = e.rem_euclid(length);
    }
    edges.sort_by(f64::total_cmp);
    ContactArea {
        fraction: active / length,
        boundary: edges.len() as f64,
        edges,
    }
}

/// Area of `{φ > 0}` and length of `{φ = 0}` in a triangle on which `φ` is linear.
fn triangle_measure(t: [([f64; 2], f64); 3]) -> (f64, f64) {
    let cross = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs() / 2.0
    };
    let full = cross(t[0].0, t[1].0, t[2].0);
    let positive = [t[0].1 > 0.0, t[1].1 > 0.0, t[2].1 > 0.0];
    let count = positive.iter().filter(|&&p| p).count();
    if count == 0 {
        return (0.0, 0.0);
    }
    if count == 3 {
        return (full, 0.0);
    }
    // The vertex alone on its side (positive if count == 1, else the non-positive one).
    let lone = (0..3)
        .find(|&k| positive[k] == (count == 1))
        .expect("one vertex differs");
    let (p, fp) = t[lone];
    let mut hits = [[0.0; 2]; 2];
    let mut ts = [0.0; 2];
    for (m, k) in [(lone + 1) % 3, (lone + 2) % 3].into_iter().enumerate() {
        let (q, fq) = t[k];
        let s = fp / (fp - fq);
        ts[m] = s;
        hits[m] = [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])];
    }
    let corner = full * ts[0] * ts[1];
    let length = ((hits[0][0] - hits[1][0]).powi(2) + (hits[0][1] - hits[1][1]).powi(2)).sqrt();
    if count == 1 {
        (corner, length)
    } else {
        (full - corner, length)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Gauss–Legendre-like sampling: `n` points per element of `ne` elements on `[0, l)`.
    fn element_points(ne: usize, n: usize, l: f64) -> Vec<f64> {
        let rule = crate::iga::quadrature::GaussLegendre::new(n).unwrap();
        let h = l / ne as f64;
        (0..ne)
            .flat_map(|e| {
                rule.points
                    .iter()
                    .map(move |t| (e as f64 + 0.5 * (t + 1.0)) * h)
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    fn samples_2d(ne: usize, n: usize, gap: impl Fn(f64) -> f64) -> FaceSamples {
        let xs = element_points(ne, n, 1.0);
        FaceSamples {
            shape: [xs.len(), 1],
            samples_per_element: n,
            period: [1.0, 0.0],
            position: xs.iter().map(|&x| [x, 0.0, 0.0]).collect(),
            gap: xs.iter().map(|&x| gap(x)).collect(),
            pressure: vec![0.0; xs.len()],
            ..Default::default()
        }
    }

    fn samples_3d(ne: usize, n: usize, gap: impl Fn(f64, f64) -> f64) -> FaceSamples {
        let xs = element_points(ne, n, 1.0);
        let m = xs.len();
        let mut s = FaceSamples {
            shape: [m, m],
            samples_per_element: n,
            period: [1.0, 1.0],
            ..Default::default()
        };
        for &z in &xs {
            for &x in &xs {
                s.position.push([x, 0.0, z]);
                s.gap.push(gap(x, z));
                s.pressure.push(0.0);
            }
        }
        s
    }

    #[test]
    fn profile_of_a_cosine_has_its_exact_length_and_edges() {
        // φ = cos 2πx − cos 2π·0.2 > 0 on |x| < 0.2 (mod 1): fraction 0.4, edges 0.2 and 0.8.
        let c = (2.0 * PI * 0.2).cos();
        let xs = element_points(16, 8, 1.0);
        let profile: Vec<(f64, f64)> = xs.iter().map(|&x| (x, (2.0 * PI * x).cos() - c)).collect();
        let m = profile_measure(&profile, 1.0);
        assert!((m.fraction - 0.4).abs() < 1e-4, "{}", m.fraction);
        assert_eq!(m.edges.len(), 2);
        assert!(
            (m.edges[0] - 0.2).abs() < 1e-4 && (m.edges[1] - 0.8).abs() < 1e-4,
            "{:?}",
            m.edges
        );
        let none: Vec<(f64, f64)> = xs.iter().map(|&x| (x, -1.0 - x)).collect();
        assert_eq!(profile_measure(&none, 1.0).fraction, 0.0);
        let all: Vec<(f64, f64)> = xs.iter().map(|&x| (x, 1.0 + x)).collect();
        assert!((profile_measure(&all, 1.0).fraction - 1.0).abs() < 1e-15);
    }

    #[test]
    fn gap_area_2d_locates_a_contact_edge_to_a_fraction_of_the_sample_spacing() {
        // g = cos 2πa − cos 2πx < 0 on |x| < a (mod 1). At 8 elements per λ and 8 samples per
        // element the edges are found to within 1e-3 λ, 1/125 of an element (0.125 λ).
        for a in [0.05, 0.15, 0.31] {
            let c = (2.0 * PI * a).cos();
            let s = samples_2d(8, 8, |x| c - (2.0 * PI * x).cos());
            let m = s.gap_area(0.0).unwrap();
            assert!(
                (m.fraction - 2.0 * a).abs() < 1e-3,
                "a = {a}: {}",
                m.fraction
            );
            assert_eq!(m.boundary, 2.0);
            assert!((m.edges[0] - a).abs() < 5e-4, "{:?}", m.edges);
            assert!((m.edges[1] - (1.0 - a)).abs() < 5e-4, "{:?}", m.edges);
        }
        // A tolerance widens the zone to cos 2πx > cos 2πa − t.
        let (a, t) = (0.2, 0.05);
        let c = (2.0 * PI * a).cos();
        let m = samples_2d(8, 8, |x| c - (2.0 * PI * x).cos())
            .gap_area(t)
            .unwrap();
        let wider = (c - t).acos() / PI;
        assert!(
            (m.fraction - wider).abs() < 1e-3,
            "{} vs {wider}",
            m.fraction
        );
    }

    #[test]
    fn pressure_area_uses_the_pressure_threshold() {
        let mut s = samples_2d(10, 4, |_| 0.0);
        s.pressure = s.position.iter().map(|x| (2.0 * PI * x[0]).cos()).collect();
        let m = s.pressure_area(0.0).unwrap();
        assert!((m.fraction - 0.5).abs() < 1e-4, "{}", m.fraction);
        let m = s.pressure_area((2.0 * PI * 0.1).cos()).unwrap();
        assert!((m.fraction - 0.2).abs() < 1e-3, "{}", m.fraction);
    }

    #[test]
    fn gap_area_3d_of_a_circular_patch_converges_with_its_perimeter() {
        // Contact on a disc of radius r = 0.3 about (0.5, 0.5): area π r², perimeter 2π r. The
        // piecewise-linear measure converges with the square of the sample spacing.
        let r = 0.3;
        let gap = |x: f64, z: f64| ((x - 0.5).powi(2) + (z - 0.5).powi(2)).sqrt() - r;
        let mut errors = Vec::new();
        for ne in [4, 8, 16] {
            let m = samples_3d(ne, 4, gap).gap_area(0.0).unwrap();
            let e = (m.fraction - PI * r * r).abs();
            assert!(e < 3e-3, "{ne} elements: {} vs {}", m.fraction, PI * r * r);
            assert!((m.boundary - 2.0 * PI * r).abs() < 1e-2, "{}", m.boundary);
            errors.push(e);
        }
        assert!(errors[2] < errors[0] / 8.0, "no convergence: {errors:?}");
    }

    #[test]
    fn gap_area_3d_of_an_egg_box_band_crosses_the_periodic_seam() {
        // φ = cos 2πx·cos 2πz − c > 0 on four quarter-patches around the corners (which meet
        // across both seams) and one in the middle. Reference: a fine midpoint count.
        let c = 0.3;
        let phi = |x: f64, z: f64| (2.0 * PI * x).cos() * (2.0 * PI * z).cos() - c;
        let n = 2000;
        let mut count = 0usize;
        for i in 0..n {
            for j in 0..n {
                let (x, z) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                count += usize::from(phi(x, z) > 0.0);
            }
        }
        let reference = count as f64 / (n * n) as f64;
        let m = samples_3d(16, 4, |x, z| -phi(x, z)).gap_area(0.0).unwrap();
        assert!(
            (m.fraction - reference).abs() < 5e-4,
            "{} vs {reference}",
            m.fraction
        );
        // Shifting the grid by half a period moves the patches across the seam, not the area.
        let shifted = samples_3d(16, 4, |x, z| -phi(x + 0.5, z + 0.25))
            .gap_area(0.0)
            .unwrap();
        assert!((shifted.fraction - m.fraction).abs() < 5e-4);
        assert!((shifted.boundary - m.boundary).abs() < 1e-2 * m.boundary);
    }

    #[test]
    fn holes_under_pressure_are_filled_and_separations_are_not() {
        // Gap oscillating about zero (a weakly satisfied constraint, negative at the edges) on
        // |x| < 0.2 under pressure,
        // open beyond with no pressure past 0.25: the zone measures 0.4, not the ≈ 0.2 of g ≤ 0.
        let gap = |x: f64| {
            let d = x.min(1.0 - x);
            if d < 0.2 {
                (d - 0.2) * (1.0 - 3.0 * (2.0 * PI * 40.0 * x).cos() * (1.0 - (d / 0.2).powi(2)))
            } else {
                (d - 0.2).powf(1.5)
            }
        };
        let mut s = samples_2d(32, 8, gap);
        s.pressure = s
            .position
            .iter()
            .map(|p| {
                let d = p[0].min(1.0 - p[0]);
                (0.25 - d).max(0.0)
            })
            .collect();
        let raw = s.gap_area(0.0).unwrap();
        assert!(raw.fraction < 0.3, "{}", raw.fraction);
        let m = s.contact_area().unwrap();
        assert!((m.fraction - 0.4).abs() < 1e-3, "{}", m.fraction);
        assert_eq!(m.boundary, 2.0, "{:?}", m.edges);
        // Without pressure the same islands are separations.
        s.pressure.iter_mut().for_each(|p| *p = 0.0);
        assert_eq!(s.crossing_area().unwrap().fraction, raw.fraction);
        // Full contact: every open island under pressure, fraction 1.
        s.pressure.iter_mut().for_each(|p| *p = 1.0);
        assert_eq!(s.contact_area().unwrap().fraction, 1.0);
    }

    #[test]
    fn holes_under_pressure_are_filled_in_3d() {
        // Contact disc r = 0.3 with a gap oscillating inside it (negative towards its edge, as the
        // edge node's weak constraint makes it), pressure on r < 0.33.
        let r = 0.3;
        let gap = |x: f64, z: f64| {
            let d = ((x - 0.5).powi(2) + (z - 0.5).powi(2)).sqrt();
            if d < r {
                -(r - d).powf(1.5)
                    * (1.0 - 5.0 * (60.0 * x).sin() * (60.0 * z).cos() * (1.0 - (d / r).powi(2)))
            } else {
                (d - r).powf(1.5)
            }
        };
        let mut s = samples_3d(16, 4, gap);
        s.pressure = s
            .position
            .iter()
            .map(|p| (0.33 - ((p[0] - 0.5).powi(2) + (p[2] - 0.5).powi(2)).sqrt()).max(0.0))
            .collect();
        let raw = s.gap_area(0.0).unwrap().fraction;
        assert!(raw < 0.95 * PI * r * r, "{raw}");
        let m = s.crossing_area().unwrap();
        assert!(
            (m.fraction - PI * r * r).abs() < 2e-3,
            "{} vs {}",
            m.fraction,
            PI * r * r
        );
        assert!((m.boundary - 2.0 * PI * r).abs() < 3e-2, "{}", m.boundary);
        // The edge refinement moves it by less than 0.1 element widths over the perimeter.
        let refined = s.contact_area().unwrap().fraction;
        assert!(
            (refined - m.fraction).abs() < 0.1 * 2.0 * PI * r / 16.0,
            "{refined}"
        );
    }

    #[test]
    fn edge_refinement_removes_the_oscillation_next_to_a_westergaard_edge() {
        // A d^{3/2} gap beyond the edges x = ±a, with the weak constraint's oscillation inside
        // (amplitude 3 % of the gap one element out) which moves the crossing by a fraction of
        // an element; the g^{2/3} line from the open side finds the edge again.
        let (a, ne) = (0.2, 32);
        let w = 1.0 / ne as f64;
        let gap = |x: f64| {
            let d = x.min(1.0 - x) - a;
            let wiggle =
                0.03 * w.powf(1.5) * (2.0 * PI * x / w).cos() * (-(2.0 * d / w).powi(2)).exp();
            d.max(0.0).powf(1.5) + wiggle
        };
        let mut s = samples_2d(ne, 8, gap);
        s.pressure = s
            .position
            .iter()
            .map(|p| (a + w - p[0].min(1.0 - p[0])).max(0.0))
            .collect();
        let crossing = s.crossing_area().unwrap();
        let refined = s.contact_area().unwrap();
        let (ec, er) = (
            (crossing.fraction - 2.0 * a) / w,
            (refined.fraction - 2.0 * a) / w,
        );
        assert!(
            ec.abs() > 0.1,
            "the wiggle should move the crossing: {ec} elements"
        );
        assert!(
            er.abs() < 0.05,
            "refined edge off by {er} elements (crossing {ec})"
        );
        assert!(
            (refined.edges[0] - a).abs() < 0.03 * w,
            "{:?}",
            refined.edges
        );
        // No open window (full contact): the crossing measure stands.
        s.pressure.iter_mut().for_each(|p| *p = 1.0);
        assert_eq!(s.contact_area().unwrap().fraction, 1.0);
    }

    /// Unit pressure on the closed samples (`g < 0`), none on the open ones.
    fn press_where_closed(s: &mut FaceSamples) {
        s.pressure = s
            .gap
            .iter()
            .map(|&g| if g < 0.0 { 1.0 } else { 0.0 })
            .collect();
    }

    /// The exact small-strain gap of the periodic Westergaard problem (λ = 1, h = 1) outside its
    /// contact zone |x| < a, ψ = sin(πa): g'(x) = 2hk cos(πx) √(sin²(πx) − ψ²), so with
    /// s = sin(π|x|), g = 2h [s √(s² − ψ²) − ψ² ln((s + √(s² − ψ²))/ψ)] (→ h(1 − cos 2πx) as
    /// ψ → 0); inside it is closed.
    fn westergaard_gap(x: f64, psi: f64) -> f64 {
        let s = (PI * x.min(1.0 - x)).sin();
        if s <= psi {
            return -1e-12;
        }
        let r = (s * s - psi * psi).sqrt();
        2.0 * (s * r - psi * psi * ((s + r) / psi).ln())
    }

    /// The exact Westergaard gap at `ne` elements of 8 samples, pressure where it is closed.
    fn westergaard_samples(ne: usize, ratio: f64) -> (FaceSamples, f64) {
        let a = ratio.sqrt().asin() / PI;
        let psi = (PI * a).sin();
        let mut s = samples_2d(ne, 8, |x| westergaard_gap(x, psi));
        press_where_closed(&mut s);
        (s, a)
    }

    /// The contact length of 2D samples with every edge refined by one fit alone (`window`,
    /// `degree`), the crossing where it fails.
    fn fraction_with_fit(s: &FaceSamples, window: [f64; 2], degree: usize) -> f64 {
        let phi = s.contact_indicator().unwrap();
        let line = Line {
            coordinate: s.position.iter().map(|p| p[0]).collect(),
            phi: phi.clone(),
            gap: s.gap.clone(),
            length: s.period[0],
            width: s.period[0] * s.samples_per_element as f64 / s.shape[0] as f64,
        };
        let crossing = s.measure(&phi).unwrap();
        let mut grown = 0.0;
        for (i, &xc) in crossing.edges.iter().enumerate() {
            // Edges alternate: the zone |x| < a about 0 ends at the first edge (open side +x).
            let direction = if i == 0 { 1.0 } else { -1.0 };
            grown += line
                .window_fit(xc, direction, window, degree)
                .unwrap_or(0.0);
        }
        crossing.fraction + grown / s.period[0]
    }

    #[test]
    fn edge_refinement_on_the_exact_westergaard_gap_has_a_bias_of_second_order_in_the_element() {
        // The measure applied to the exact small-strain gap (no discretization error at all).
        // g^{2/3} = α d + β d² + O(d³) from the edge: a straight line over 0.5–2 elements
        // ignores β, which puts the edge inside by up to 0.22 elements in total at n = 32
        // (p0/p* = 0.6, where its window spans a quarter of the open gap), falling like one
        // element width (first order in the width, in element widths). The quadratic over 1–4
        // elements leaves the O(d³) rest: a bias falling like the square of the element width.
        for ratio in [0.1f64, 0.3, 0.6] {
            let mut previous = [f64::INFINITY; 2];
            for ne in [32, 64, 128, 256] {
                let (s, a) = westergaard_samples(ne, ratio);
                let area = s.contact_area().unwrap();
                assert_eq!(area.edges.len(), 2);
                let bias = (area.fraction - 2.0 * a) * ne as f64;
                let linear = (fraction_with_fit(&s, LINEAR_WINDOW, 1) - 2.0 * a) * ne as f64;
                let quadratic = (fraction_with_fit(&s, QUADRATIC_WINDOW, 2) - 2.0 * a) * ne as f64;
                eprintln!(
                    "p0/p* = {ratio}, n = {ne}: bias {bias:+.5} elements \
                     (quadratic alone {quadratic:+.5}, linear alone {linear:+.5})"
                );
                // The measure takes the quadratic fit at every edge here.
                assert_eq!(bias, quadratic);
                // Measured: at most 0.085, 0.020, 0.0061, 0.0014 elements at n = 32…256.
                let bound = match ne {
                    32 => 0.1,
                    64 => 0.025,
                    128 => 0.008,
                    _ => 0.002,
                };
                assert!(
                    bias.abs() < bound,
                    "p0/p* = {ratio}, n = {ne}: {bias} elements"
                );
                if ratio == 0.6 {
                    // The linear fit's bias halves with each doubling of n (in element widths),
                    // the quadratic's quarters (at least by 3).
                    assert!(
                        linear.abs() * 1.8 < previous[0],
                        "{linear} after {previous:?}"
                    );
                    assert!(bias.abs() * 3.0 < previous[1], "{bias} after {previous:?}");
                    assert!(bias.abs() < 0.3 * linear.abs(), "{bias} vs {linear}");
                    previous = [linear.abs(), bias.abs()];
                }
            }
        }
    }

    #[test]
    fn polynomial_zero_recovers_the_root_of_an_exact_quadratic_and_refuses_a_falling_one() {
        // y = 0.7 (t + 0.3) + 0.2 (t + 0.3)²: zero of positive slope at t = −0.3.
        let f = |t: f64| 0.7 * (t + 0.3) + 0.2 * (t + 0.3).powi(2);
        let points: Vec<(f64, f64)> = (0..20)
            .map(|i| 1.0 + 0.15 * i as f64)
            .map(|t| (t, f(t)))
            .collect();
        let zero = polynomial_zero(&points, 2, [1.0, 4.0]).unwrap();
        assert!((zero + 0.3).abs() < 1e-12, "{zero}");
        // A straight line through the same points misses it by the curvature.
        let line = polynomial_zero(&points, 1, [1.0, 4.0]).unwrap();
        assert!(line - (-0.3) > 0.3, "{line}");
        // Exact for a line, with b₂ → 0.
        let points: Vec<(f64, f64)> = (0..10)
            .map(|i| 1.0 + 0.3 * i as f64)
            .map(|t| (t, 2.0 * (t - 0.1)))
            .collect();
        assert!((polynomial_zero(&points, 2, [1.0, 4.0]).unwrap() - 0.1).abs() < 1e-12);
        assert!((polynomial_zero(&points, 1, [1.0, 4.0]).unwrap() - 0.1).abs() < 1e-12);
        // Falling over the window, or a parabola without a real zero: no edge.
        let falling: Vec<(f64, f64)> = points.iter().map(|&(t, y)| (t, -y)).collect();
        assert_eq!(polynomial_zero(&falling, 2, [1.0, 4.0]), None);
        let above: Vec<(f64, f64)> = (0..10)
            .map(|i| 1.0 + 0.3 * i as f64)
            .map(|t| (t, 1.0 + (t - 0.5).powi(2)))
            .collect();
        assert_eq!(polynomial_zero(&above, 2, [1.0, 4.0]), None);
        // Too few distinct points: singular normal equations.
        assert_eq!(
            polynomial_zero(&[(1.0, 1.0), (1.0, 2.0), (1.0, 3.0)], 2, [1.0, 4.0]),
            None
        );
    }

    #[test]
    fn edge_refinement_falls_back_to_the_line_where_the_quadratic_window_meets_contact() {
        // Two contact zones 3 elements apart: the quadratic window (1–4 elements) of the first
        // zone's edge facing the second reaches it, the linear one (0.5–2) does not.
        let ne = 32;
        let w = 1.0 / ne as f64;
        let (c1, c2, r) = (0.25, 0.25 + 5.0 * w, w);
        let gap = |x: f64| {
            let d = (x - c1).abs() - r;
            if (x - c2).abs() < r {
                -1.0
            } else {
                d.max(0.0).powf(1.5) - (-d).max(0.0)
            }
        };
        let mut s = samples_2d(ne, 8, gap);
        press_where_closed(&mut s);
        let phi = s.contact_indicator().unwrap();
        let line = Line {
            coordinate: s.position.iter().map(|p| p[0]).collect(),
            phi,
            gap: s.gap.clone(),
            length: 1.0,
            width: w,
        };
        // The inner edge of the first zone, open towards +x.
        let xc = c1 + r;
        assert_eq!(line.window_fit(xc, 1.0, QUADRATIC_WINDOW, 2), None);
        let linear = line.window_fit(xc, 1.0, LINEAR_WINDOW, 1).unwrap();
        assert_eq!(line.edge_shift(xc, 1.0), Some(linear));
        // The outer edge has an open quadratic window; d^{3/2} exactly: the edge found to 1e-3
        // elements by the quadratic.
        let outer = line.edge_shift(c1 - r, -1.0).unwrap();
        assert!(outer.abs() < 1e-3 * w, "{}", outer / w);
    }

    #[test]
    fn edge_refinement_in_3d_of_a_curved_gap_around_a_disc_converges_at_second_order() {
        // g = d^{3/2}(1 + 4d) outside a disc r = 0.3 (d the distance from its edge), no wiggle.
        // The crossing measure's error (in element widths of the perimeter) stays at ~0.06
        // elements (the piecewise-linear interpolation of a d^{3/2} gap); the refinement's falls
        // at second order or faster once the 1–4 element windows fit between the disc and the
        // periodic images (n = 16: the disc's diameter is 9.6 elements, its surroundings 6.4, so
        // many lines fall back to the straight line or the crossing and the error is 0.08).
        let r = 0.3;
        let gap = |x: f64, z: f64| {
            let d = ((x - 0.5).powi(2) + (z - 0.5).powi(2)).sqrt() - r;
            if d < 0.0 {
                d
            } else {
                d.powf(1.5) * (1.0 + 4.0 * d)
            }
        };
        let exact = PI * r * r;
        let (mut refined, mut crossing) = (Vec::new(), Vec::new());
        for ne in [16, 32, 64] {
            let w = 1.0 / ne as f64;
            let mut s = samples_3d(ne, 8, gap);
            press_where_closed(&mut s);
            let per = |a: f64| (a - exact) / (2.0 * PI * r * w);
            refined.push(per(s.contact_area().unwrap().fraction));
            crossing.push(per(s.crossing_area().unwrap().fraction));
            eprintln!(
                "disc, n = {ne}: refined {:+.5}, crossing {:+.5} elements",
                refined.last().unwrap(),
                crossing.last().unwrap()
            );
        }
        assert!(refined[0].abs() < 0.1, "{refined:?}");
        assert!(
            refined[1].abs() < crossing[1].abs() / 5.0,
            "{refined:?} {crossing:?}"
        );
        assert!(refined[2].abs() < 1e-3, "{refined:?}");
        assert!(refined[2].abs() < refined[1].abs() / 4.0, "{refined:?}");
    }

    #[test]
    fn edge_refinement_in_3d_removes_the_oscillation_around_a_contact_disc() {
        // The 3D analogue: a d^{3/2} gap outside a disc r = 0.3, a wiggle of the weak constraint
        // along the edge, pressure on r < 0.3 + one element.
        let (r, ne) = (0.3, 16);
        let w = 1.0 / ne as f64;
        let gap = |x: f64, z: f64| {
            let d = ((x - 0.5).powi(2) + (z - 0.5).powi(2)).sqrt() - r;
            let wiggle = 0.05
                * w.powf(1.5)
                * (2.0 * PI * x / w).cos()
                * (2.0 * PI * z / w).cos()
                * (-(2.0 * d / w).powi(2)).exp();
            d.max(0.0).powf(1.5) + wiggle
        };
        let mut s = samples_3d(ne, 8, gap);
        s.pressure = s
            .position
            .iter()
            .map(|p| (r + w - ((p[0] - 0.5).powi(2) + (p[2] - 0.5).powi(2)).sqrt()).max(0.0))
            .collect();
        let exact = PI * r * r;
        let crossing = s.crossing_area().unwrap().fraction;
        let refined = s.contact_area().unwrap().fraction;
        // Area errors in element widths of the perimeter: (A − πr²)/(2πr·w).
        let per = |a: f64| (a - exact) / (2.0 * PI * r * w);
        assert!(
            per(crossing).abs() > 0.05,
            "the wiggle should move the crossing: {}",
            per(crossing)
        );
        // Lines nearly tangent to the edge keep their crossings, so the 3D refinement removes
        // about half of the shift (the 2D one nearly all of it).
        assert!(
            per(refined).abs() < 0.6 * per(crossing).abs(),
            "refined {} vs crossing {}",
            per(refined),
            per(crossing)
        );
    }

    #[test]
    fn malformed_samples_are_errors() {
        let mut s = samples_2d(4, 2, |_| 1.0);
        s.gap.pop();
        assert!(s.gap_area(0.0).is_err());
        let mut s = samples_2d(4, 2, |_| 1.0);
        s.period[0] = 0.0;
        assert!(s.gap_area(0.0).is_err());
        let mut s = samples_2d(4, 2, |_| 1.0);
        s.gap[0] = f64::NAN;
        assert!(s.gap_area(0.0).is_err());
    }
}
