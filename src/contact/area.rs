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
    /// Reference position of each sample (empty where the caller gives none).
    pub reference: Vec<[f64; 3]>,
    /// Reference width along x and z of the element each sample lies in (empty: the elements
    /// are uniform, `period·samples_per_element/shape`).
    pub element_width: Vec<[f64; 2]>,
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
    /// The reference width along x (`direction = 0`) or z (`1`) of the element of sample `k`.
    pub fn width_at(&self, k: usize, direction: usize) -> f64 {
        match self.element_width.get(k) {
            Some(w) => w[direction],
            None => {
                self.period[direction] * self.samples_per_element as f64
                    / self.shape[direction] as f64
            }
        }
    }

    /// Whether the face elements are of equal widths (no widths given, or all the same).
    pub fn is_uniform(&self) -> bool {
        self.element_width.windows(2).all(|w| w[0] == w[1])
    }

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
                widths: (0..nx).map(|k| self.width_at(k, 0)).collect(),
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
                    widths: ks
                        .iter()
                        .map(|&k| self.width_at(k, if along_x { 0 } else { 1 }))
                        .collect(),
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
    /// Reference width along the line of each sample's element.
    widths: Vec<f64>,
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
            // The open side is towards x1 when x0 is in contact; the windows count in widths of
            // the first open sample's element.
            let (direction, width) = if p0 > 0.0 {
                (1.0, self.widths[j])
            } else {
                (-1.0, self.widths[i])
            };
            let shift = self.edge_shift(xc, direction, width).unwrap_or(0.0);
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
    fn edge_shift(&self, xc: f64, direction: f64, width: f64) -> Option<f64> {
        self.window_fit(xc, direction, width, QUADRATIC_WINDOW, 2)
            .or_else(|| self.window_fit(xc, direction, width, LINEAR_WINDOW, 1))
    }

    /// The shift of the edge by the least-squares polynomial of `degree` (1 or 2) in the distance
    /// `t` (element widths) from the crossing, fitted to `g^{2/3}` at the samples with `t` in
    /// `window`, evaluated at its zero of positive slope. `None` when a sample up to the window's
    /// end is in contact (or not open), the fit has fewer than `degree + 2` points, its slope is
    /// not positive over the window and at the zero, or the shift exceeds [`MAX_SHIFT`] elements.
    fn window_fit(
        &self,
        xc: f64,
        direction: f64,
        width: f64,
        window: [f64; 2],
        degree: usize,
    ) -> Option<f64> {
        let length = self.length;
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
mod tests;
