//! Knot vectors and univariate B-spline bases.
//!
//! A knot vector `Ξ = {ξ_0 ≤ ξ_1 ≤ … ≤ ξ_{m}}` of degree `p` defines `n = m − p` B-splines by the
//! Cox–de Boor recursion (Piegl & Tiller, *The NURBS Book*, eq. 2.5):
//!
//! ```text
//! N_{i,0}(ξ) = 1 if ξ_i ≤ ξ < ξ_{i+1}, else 0
//! N_{i,q}(ξ) = (ξ − ξ_i)/(ξ_{i+q} − ξ_i) · N_{i,q−1}(ξ) + (ξ_{i+q+1} − ξ)/(ξ_{i+q+1} − ξ_{i+1}) · N_{i+1,q−1}(ξ)
//! ```
//!
//! On the knot span `[ξ_k, ξ_{k+1})` exactly the `p+1` functions `N_{k−p..=k}` are non-zero. They and
//! their derivatives are computed together by Piegl–Tiller algorithm A2.3 ([`KnotVector::basis_derivatives`]);
//! the span is found by bisection (A2.1, [`KnotVector::knot_span`]).
//!
//! Two kinds of knot vectors are built here, both on the parametric domain `[0, 1]`:
//!
//! * **open** (clamped): end knots repeated `p+1` times, so the basis interpolates the end control
//!   points; interior breakpoints are simple (maximal continuity `C^{p−1}`), uniform or geometrically
//!   graded toward `ξ = 0` (element sizes `h_{i+1} = r·h_i`), or given explicitly.
//! * **periodic** (unclamped): the breakpoints `b_0 = 0 < … < b_n = 1` are extended by periodicity,
//!   `ξ_{p+j} = b_j`, `ξ_{p−k} = b_{n−k} − 1`, `ξ_{n+p+k} = b_k + 1` (`k = 1..=p`). This gives `n + p`
//!   functions in the *extended* numbering, of which function `i` and `i + n` (`i < p`) are the two
//!   halves of one periodic B-spline; [`KnotVector::wrap`] maps an extended index to the `n` distinct
//!   periodic functions (`i mod n`). A field with coefficients shared in this way is exactly `C^{p−1}`
//!   across `ξ = 0 ≡ 1`. At least `p + 1` elements are required, so that the `p+1` functions of one
//!   element are distinct after wrapping.
//!
//! Greville abscissae `ξ*_i = (ξ_{i+1} + … + ξ_{i+p})/p` reproduce the identity, `Σ_i ξ*_i N_i(ξ) = ξ`
//! (Marsden's identity), for open and (in the extended numbering) periodic knot vectors; the patch
//! constructors use them as control-point coordinates of linear geometries.
//!
//! h-refinement of an existing geometry uses Boehm's knot insertion (Piegl–Tiller A5.1) on open
//! directions ([`KnotVector::insert_knot`]). Degree elevation is not implemented: refined spaces of a
//! higher degree are constructed directly (the geometries of this crate are all linear in the
//! parameters, so the direct construction represents them exactly at any degree). Periodic directions
//! are refined by direct construction as well.

use std::fmt;

/// Errors of knot-vector construction and evaluation.
#[derive(Debug, Clone, PartialEq)]
pub enum KnotError {
    /// The polynomial degree must be at least 1.
    ZeroDegree,
    /// At least one element is needed (open) or `degree + 1` elements (periodic).
    TooFewElements {
        elements: usize,
        minimum: usize,
        periodic: bool,
    },
    /// Breakpoints or knots must be finite and (strictly, for breakpoints) increasing.
    NotIncreasing { index: usize },
    /// The grading ratio must be finite and positive.
    InvalidRatio(f64),
    /// An open knot vector must repeat its end knots `degree + 1` times and interior knots at most `degree` times.
    InvalidMultiplicity {
        knot: f64,
        multiplicity: usize,
        maximum: usize,
    },
    /// The parameter lies outside the parametric domain (or not strictly inside, for insertion).
    OutOfDomain { value: f64, lower: f64, upper: f64 },
    /// The operation is not available for periodic knot vectors.
    PeriodicUnsupported(&'static str),
}

impl fmt::Display for KnotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KnotError::ZeroDegree => write!(f, "B-spline degree must be at least 1"),
            KnotError::TooFewElements {
                elements,
                minimum,
                periodic,
            } => write!(
                f,
                "{} knot vector needs at least {minimum} elements, got {elements}",
                if *periodic { "periodic" } else { "open" }
            ),
            KnotError::NotIncreasing { index } => {
                write!(
                    f,
                    "knots/breakpoints are not finite and increasing at index {index}"
                )
            }
            KnotError::InvalidRatio(r) => {
                write!(f, "grading ratio must be finite and > 0, got {r}")
            }
            KnotError::InvalidMultiplicity {
                knot,
                multiplicity,
                maximum,
            } => write!(
                f,
                "knot {knot} has multiplicity {multiplicity}, allowed at most {maximum}"
            ),
            KnotError::OutOfDomain {
                value,
                lower,
                upper,
            } => {
                write!(f, "parameter {value} outside the domain [{lower}, {upper}]")
            }
            KnotError::PeriodicUnsupported(what) => {
                write!(f, "{what} is not supported on periodic knot vectors (construct the refined space directly)")
            }
        }
    }
}

impl std::error::Error for KnotError {}

/// How breakpoints of an open direction are spaced.
#[derive(Debug, Clone, PartialEq)]
pub enum Grading {
    /// Equal element sizes.
    Uniform,
    /// Geometric grading toward `ξ = 0`: `h_{i+1} = ratio · h_i` (`ratio > 1` refines toward 0).
    Geometric { ratio: f64 },
    /// Explicit breakpoints, strictly increasing from 0 to 1.
    Breakpoints(Vec<f64>),
    /// Explicit breakpoints, each repeated `multiplicity[j]` times in the knot vector
    /// (`1 ≤ multiplicity ≤ p`: continuity `C^{p−m}` there; periodic: the first and last are
    /// the same point and carry the same multiplicity).
    Repeated {
        breakpoints: Vec<f64>,
        multiplicity: Vec<usize>,
    },
}

impl Grading {
    /// Breakpoints `0 = b_0 < … < b_n = 1` for `n` elements.
    pub fn breakpoints(&self, elements: usize) -> Result<Vec<f64>, KnotError> {
        if elements == 0 {
            return Err(KnotError::TooFewElements {
                elements,
                minimum: 1,
                periodic: false,
            });
        }
        match self {
            Grading::Uniform => Ok((0..=elements).map(|i| i as f64 / elements as f64).collect()),
            Grading::Geometric { ratio } => {
                if !(ratio.is_finite() && *ratio > 0.0) {
                    return Err(KnotError::InvalidRatio(*ratio));
                }
                let mut b = Vec::with_capacity(elements + 1);
                let mut h = 1.0;
                let mut s = 0.0;
                b.push(0.0);
                for _ in 0..elements {
                    s += h;
                    b.push(s);
                    h *= ratio;
                }
                let total = s;
                for v in b.iter_mut() {
                    *v /= total;
                }
                b[elements] = 1.0;
                Ok(b)
            }
            Grading::Breakpoints(b) => {
                if b.len() != elements + 1 {
                    return Err(KnotError::TooFewElements {
                        elements: b.len().saturating_sub(1),
                        minimum: elements,
                        periodic: false,
                    });
                }
                check_increasing(b)?;
                Ok(b.clone())
            }
            Grading::Repeated { breakpoints, .. } => {
                Grading::Breakpoints(breakpoints.clone()).breakpoints(elements)
            }
        }
    }

    /// The multiplicity of each breakpoint (1 unless [`Grading::Repeated`]).
    pub fn multiplicities(&self, elements: usize) -> Result<Vec<usize>, KnotError> {
        match self {
            Grading::Repeated {
                breakpoints,
                multiplicity,
            } => {
                if multiplicity.len() != breakpoints.len() {
                    return Err(KnotError::TooFewElements {
                        elements: multiplicity.len().saturating_sub(1),
                        minimum: breakpoints.len().saturating_sub(1),
                        periodic: false,
                    });
                }
                Ok(multiplicity.clone())
            }
            _ => Ok(vec![1; elements + 1]),
        }
    }
}

fn check_increasing(b: &[f64]) -> Result<(), KnotError> {
    for (i, w) in b.windows(2).enumerate() {
        if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
            return Err(KnotError::NotIncreasing { index: i + 1 });
        }
    }
    Ok(())
}

/// One non-empty knot span: an element of the univariate mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnotSpan {
    /// Index `k` with `ξ_k < ξ_{k+1}`; the non-zero functions are `k−p..=k` (extended numbering).
    pub span: usize,
    /// Lower parametric bound `ξ_k`.
    pub lower: f64,
    /// Upper parametric bound `ξ_{k+1}`.
    pub upper: f64,
}

/// A knot vector of a given degree, open or periodic (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct KnotVector {
    degree: usize,
    knots: Vec<f64>,
    periodic: bool,
    spans: Vec<KnotSpan>,
}

impl KnotVector {
    /// Open knot vector of maximal continuity `C^{p−1}` on the given breakpoints.
    pub fn open(degree: usize, breakpoints: &[f64]) -> Result<Self, KnotError> {
        if degree == 0 {
            return Err(KnotError::ZeroDegree);
        }
        if breakpoints.len() < 2 {
            return Err(KnotError::TooFewElements {
                elements: 0,
                minimum: 1,
                periodic: false,
            });
        }
        check_increasing(breakpoints)?;
        let n = breakpoints.len() - 1;
        let mut knots = Vec::with_capacity(n + 2 * degree + 1);
        knots.extend(std::iter::repeat(breakpoints[0]).take(degree));
        knots.extend_from_slice(breakpoints);
        knots.extend(std::iter::repeat(breakpoints[n]).take(degree));
        Ok(Self::from_parts(degree, knots, false))
    }

    /// Open knot vector with `elements` elements spaced by `grading` on `[0, 1]`.
    pub fn open_graded(
        degree: usize,
        elements: usize,
        grading: &Grading,
    ) -> Result<Self, KnotError> {
        if degree == 0 {
            return Err(KnotError::ZeroDegree);
        }
        Self::open(degree, &grading.breakpoints(elements)?)
    }

    /// Open uniform knot vector with `elements` elements on `[0, 1]`.
    pub fn open_uniform(degree: usize, elements: usize) -> Result<Self, KnotError> {
        Self::open_graded(degree, elements, &Grading::Uniform)
    }

    /// General open knot vector: end knots of multiplicity `degree + 1`, interior ones at most `degree`.
    pub fn open_from_knots(degree: usize, knots: Vec<f64>) -> Result<Self, KnotError> {
        if degree == 0 {
            return Err(KnotError::ZeroDegree);
        }
        if knots.len() < 2 * degree + 2 {
            return Err(KnotError::TooFewElements {
                elements: 0,
                minimum: 1,
                periodic: false,
            });
        }
        for (i, w) in knots.windows(2).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite() && w[1] >= w[0]) {
                return Err(KnotError::NotIncreasing { index: i + 1 });
            }
        }
        let (a, b) = (knots[0], knots[knots.len() - 1]);
        if b <= a {
            return Err(KnotError::NotIncreasing {
                index: knots.len() - 1,
            });
        }
        let mut i = 0;
        while i < knots.len() {
            let mut j = i;
            while j < knots.len() && knots[j] == knots[i] {
                j += 1;
            }
            let mult = j - i;
            let end = knots[i] == a || knots[i] == b;
            let (required, maximum) = if end {
                (degree + 1, degree + 1)
            } else {
                (1, degree)
            };
            if mult > maximum || mult < required {
                return Err(KnotError::InvalidMultiplicity {
                    knot: knots[i],
                    multiplicity: mult,
                    maximum,
                });
            }
            i = j;
        }
        Ok(Self::from_parts(degree, knots, false))
    }

    /// Periodic (unclamped) knot vector on the breakpoints `0 = b_0 < … < b_n = 1` (period 1 in the
    /// parameter), maximal continuity everywhere including across the period boundary.
    pub fn periodic(degree: usize, breakpoints: &[f64]) -> Result<Self, KnotError> {
        if degree == 0 {
            return Err(KnotError::ZeroDegree);
        }
        let n = breakpoints.len().saturating_sub(1);
        if n < degree + 1 {
            return Err(KnotError::TooFewElements {
                elements: n,
                minimum: degree + 1,
                periodic: true,
            });
        }
        check_increasing(breakpoints)?;
        let period = breakpoints[n] - breakpoints[0];
        let mut knots = Vec::with_capacity(n + 2 * degree + 1);
        for k in (1..=degree).rev() {
            knots.push(breakpoints[n - k] - period);
        }
        knots.extend_from_slice(breakpoints);
        for k in 1..=degree {
            knots.push(breakpoints[k] + period);
        }
        Ok(Self::from_parts(degree, knots, true))
    }

    /// Periodic knot vector on the breakpoints `0 = b_0 < … < b_n = 1` with breakpoint `b_j`
    /// repeated `multiplicity[j]` times (`1 ≤ m_j ≤ p`, `m_0 = m_n`: the same point of the
    /// period). One period holds the knots `s_0 ≤ … ≤ s_{N−1}` (`N = Σ_{j<n} m_j`, `s_0 = 0`);
    /// the extended vector is `s_{N−k} − 1` (`k = p…1`), `s_0 … s_{N−1}`, `s_k + 1` (`k = 0…p`),
    /// with `N` distinct periodic functions (function `i` and `i + N` are one). The basis is
    /// `C^{p−m_j}` at `b_j` (C⁰ for `m_j = p`) and `C^{p−1}` elsewhere; the elements are the
    /// `n` non-empty spans. All multiplicities 1 give [`KnotVector::periodic`].
    pub fn periodic_with_multiplicity(
        degree: usize,
        breakpoints: &[f64],
        multiplicity: &[usize],
    ) -> Result<Self, KnotError> {
        if degree == 0 {
            return Err(KnotError::ZeroDegree);
        }
        let n = breakpoints.len().saturating_sub(1);
        if n == 0 || multiplicity.len() != n + 1 {
            return Err(KnotError::TooFewElements {
                elements: n,
                minimum: degree + 1,
                periodic: true,
            });
        }
        check_increasing(breakpoints)?;
        for (j, &m) in multiplicity.iter().enumerate() {
            if m == 0 || m > degree || (j == n && m != multiplicity[0]) {
                return Err(KnotError::InvalidMultiplicity {
                    knot: breakpoints[j],
                    multiplicity: m,
                    maximum: if j == n { multiplicity[0] } else { degree },
                });
            }
        }
        let period = breakpoints[n] - breakpoints[0];
        let one: Vec<f64> = (0..n)
            .flat_map(|j| std::iter::repeat(breakpoints[j]).take(multiplicity[j]))
            .collect();
        let total = one.len();
        if total < degree + 1 {
            return Err(KnotError::TooFewElements {
                elements: n,
                minimum: degree + 1,
                periodic: true,
            });
        }
        let mut knots = Vec::with_capacity(total + 2 * degree + 1);
        for k in (1..=degree).rev() {
            knots.push(one[total - k] - period);
        }
        knots.extend_from_slice(&one);
        for &s in one.iter().cycle().take(degree + 1) {
            knots.push(s + period);
        }
        Ok(Self::from_parts(degree, knots, true))
    }

    /// Periodic uniform knot vector with `elements` elements on `[0, 1]`.
    pub fn periodic_uniform(degree: usize, elements: usize) -> Result<Self, KnotError> {
        if degree == 0 {
            return Err(KnotError::ZeroDegree);
        }
        if elements < degree + 1 {
            return Err(KnotError::TooFewElements {
                elements,
                minimum: degree + 1,
                periodic: true,
            });
        }
        Self::periodic(degree, &Grading::Uniform.breakpoints(elements)?)
    }

    fn from_parts(degree: usize, knots: Vec<f64>, periodic: bool) -> Self {
        let nb = knots.len() - degree - 1;
        let spans = (degree..nb)
            .filter(|&k| knots[k + 1] > knots[k])
            .map(|k| KnotSpan {
                span: k,
                lower: knots[k],
                upper: knots[k + 1],
            })
            .collect();
        KnotVector {
            degree,
            knots,
            periodic,
            spans,
        }
    }

    /// Polynomial degree `p`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The knots (for periodic vectors: the extended sequence).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Whether the basis is periodic.
    pub fn is_periodic(&self) -> bool {
        self.periodic
    }

    /// Number of B-splines in the extended numbering, `m − p` (open: all functions).
    pub fn n_basis(&self) -> usize {
        self.knots.len() - self.degree - 1
    }

    /// Number of distinct functions: `n_basis − p` for periodic vectors, `n_basis` otherwise.
    pub fn n_unique(&self) -> usize {
        if self.periodic {
            self.n_basis() - self.degree
        } else {
            self.n_basis()
        }
    }

    /// Distinct function of extended index `i` (`i mod n_unique` if periodic).
    #[inline]
    pub fn wrap(&self, i: usize) -> usize {
        if self.periodic {
            i % self.n_unique()
        } else {
            i
        }
    }

    /// Parametric domain `[ξ_p, ξ_{n}]`.
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[self.degree], self.knots[self.n_basis()])
    }

    /// The elements (non-empty knot spans inside the domain), in increasing order.
    pub fn elements(&self) -> &[KnotSpan] {
        &self.spans
    }

    /// Number of elements.
    pub fn n_elements(&self) -> usize {
        self.spans.len()
    }

    /// Knot span index `k` with `ξ_k ≤ u < ξ_{k+1}` (the last non-empty span for `u` = upper end),
    /// Piegl–Tiller A2.1. Errors if `u` is outside the domain.
    pub fn knot_span(&self, u: f64) -> Result<usize, KnotError> {
        let (lo, hi) = self.domain();
        if !(u >= lo && u <= hi) {
            return Err(KnotError::OutOfDomain {
                value: u,
                lower: lo,
                upper: hi,
            });
        }
        let n = self.n_basis() - 1;
        let p = self.degree;
        let t = &self.knots;
        if u >= t[n + 1] {
            // Last non-empty span.
            let mut k = n;
            while k > p && t[k] == t[k + 1] {
                k -= 1;
            }
            return Ok(k);
        }
        let (mut low, mut high) = (p, n + 1);
        let mut mid = (low + high) / 2;
        while u < t[mid] || u >= t[mid + 1] {
            if u < t[mid] {
                high = mid;
            } else {
                low = mid;
            }
            mid = (low + high) / 2;
        }
        Ok(mid)
    }

    /// Values of the `p+1` non-zero basis functions `N_{span−p..=span}(u)` (Piegl–Tiller A2.2).
    pub fn basis_functions(&self, span: usize, u: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.degree + 1];
        self.basis_derivatives_into(span, u, 0, &mut out);
        out
    }

    /// Values and derivatives up to order `n_derivatives` of the `p+1` non-zero functions at `u`
    /// (Piegl–Tiller A2.3). Returned row-major: `ders[k][j] = d^k N_{span−p+j}/du^k`.
    pub fn basis_derivatives(&self, span: usize, u: f64, n_derivatives: usize) -> Vec<Vec<f64>> {
        let p = self.degree;
        let mut flat = vec![0.0; (n_derivatives + 1) * (p + 1)];
        self.basis_derivatives_into(span, u, n_derivatives, &mut flat);
        flat.chunks(p + 1).map(|c| c.to_vec()).collect()
    }

    /// As [`Self::basis_derivatives`], writing `ders[k*(p+1)+j]` into `out`
    /// (length `(n_derivatives+1)·(p+1)`). `span` must come from [`Self::knot_span`] or [`Self::elements`].
    pub fn basis_derivatives_into(
        &self,
        span: usize,
        u: f64,
        n_derivatives: usize,
        out: &mut [f64],
    ) {
        let p = self.degree;
        let t = &self.knots;
        let nd = n_derivatives.min(p);
        assert!(
            out.len() >= (n_derivatives + 1) * (p + 1),
            "output buffer too small"
        );
        assert!(
            span >= p && span < self.n_basis(),
            "knot span index out of range"
        );
        // ndu[j][r]: basis functions (upper triangle incl. diagonal) and knot differences (lower).
        let mut ndu = vec![vec![0.0; p + 1]; p + 1];
        let mut left = vec![0.0; p + 1];
        let mut right = vec![0.0; p + 1];
        ndu[0][0] = 1.0;
        for j in 1..=p {
            left[j] = u - t[span + 1 - j];
            right[j] = t[span + j] - u;
            let mut saved = 0.0;
            for r in 0..j {
                ndu[j][r] = right[r + 1] + left[j - r];
                let temp = ndu[r][j - 1] / ndu[j][r];
                ndu[r][j] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            ndu[j][j] = saved;
        }
        for v in out.iter_mut() {
            *v = 0.0;
        }
        for j in 0..=p {
            out[j] = ndu[j][p];
        }
        let mut a = vec![vec![0.0; p + 1]; 2];
        for r in 0..=p {
            let (mut s1, mut s2) = (0usize, 1usize);
            a[0][0] = 1.0;
            for k in 1..=nd {
                let mut d = 0.0;
                let rk = r as isize - k as isize;
                let pk = p - k;
                if r >= k {
                    a[s2][0] = a[s1][0] / ndu[pk + 1][rk as usize];
                    d = a[s2][0] * ndu[rk as usize][pk];
                }
                let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
                let j2 = if (r as isize - 1) <= pk as isize {
                    k - 1
                } else {
                    p - r
                };
                for j in j1..=j2 {
                    let idx = (rk + j as isize) as usize;
                    a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][idx];
                    d += a[s2][j] * ndu[idx][pk];
                }
                if r <= pk {
                    a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                    d += a[s2][k] * ndu[r][pk];
                }
                out[k * (p + 1) + r] = d;
                std::mem::swap(&mut s1, &mut s2);
            }
        }
        let mut factor = p as f64;
        for k in 1..=nd {
            for j in 0..=p {
                out[k * (p + 1) + j] *= factor;
            }
            factor *= (p - k) as f64;
        }
    }

    /// Value of the (extended-numbering) function `i` at `u`, zero outside its support.
    pub fn basis_value(&self, i: usize, u: f64) -> Result<f64, KnotError> {
        let span = self.knot_span(u)?;
        let p = self.degree;
        if i + p < span || i > span {
            return Ok(0.0);
        }
        Ok(self.basis_functions(span, u)[i + p - span])
    }

    /// Greville abscissae `ξ*_i = (ξ_{i+1} + … + ξ_{i+p})/p` of all functions (extended numbering).
    pub fn greville_abscissae(&self) -> Vec<f64> {
        let p = self.degree;
        (0..self.n_basis())
            .map(|i| self.knots[i + 1..=i + p].iter().sum::<f64>() / p as f64)
            .collect()
    }

    /// Boehm knot insertion (Piegl–Tiller A5.1 with `r = 1`): inserts `u` once. Returns the refined
    /// knot vector and, for each new function `i`, its control point as the combination
    /// `Q_i = α·P_a + (1−α)·P_b` of old control points, given as `[(a, α), (b, 1−α)]`
    /// (apply to homogeneous coordinates `(w·x, w)` for NURBS).
    pub fn insert_knot(&self, u: f64) -> Result<(KnotVector, Vec<[(usize, f64); 2]>), KnotError> {
        if self.periodic {
            return Err(KnotError::PeriodicUnsupported("knot insertion"));
        }
        let (lo, hi) = self.domain();
        if !(u > lo && u < hi) {
            return Err(KnotError::OutOfDomain {
                value: u,
                lower: lo,
                upper: hi,
            });
        }
        let p = self.degree;
        let mult = self.knots.iter().filter(|&&t| t == u).count();
        if mult + 1 > p {
            return Err(KnotError::InvalidMultiplicity {
                knot: u,
                multiplicity: mult + 1,
                maximum: p,
            });
        }
        let k = self.knot_span(u)?;
        let n_old = self.n_basis();
        let t = &self.knots;
        let mut combos = Vec::with_capacity(n_old + 1);
        for i in 0..=n_old {
            if i + p <= k {
                combos.push([(i, 1.0), (i, 0.0)]);
            } else if i > k {
                combos.push([(i - 1, 1.0), (i - 1, 0.0)]);
            } else {
                let alpha = (u - t[i]) / (t[i + p] - t[i]);
                combos.push([(i, alpha), (i - 1, 1.0 - alpha)]);
            }
        }
        let mut knots = self.knots.clone();
        knots.insert(k + 1, u);
        Ok((Self::from_parts(p, knots, false), combos))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_vectors() -> Vec<KnotVector> {
        let mut v = Vec::new();
        for p in 1..=5 {
            v.push(KnotVector::open_uniform(p, 5).unwrap());
            v.push(KnotVector::open_graded(p, 6, &Grading::Geometric { ratio: 1.4 }).unwrap());
            v.push(KnotVector::periodic_uniform(p, p + 2).unwrap());
            v.push(
                KnotVector::periodic(
                    p,
                    &Grading::Geometric { ratio: 1.3 }
                        .breakpoints(p + 3)
                        .unwrap(),
                )
                .unwrap(),
            );
        }
        for p in 1..=4 {
            v.push(repeated_sample(p, p));
            v.push(repeated_sample(p, 1.max(p - 1)));
        }
        v.push(
            KnotVector::open_from_knots(
                3,
                vec![0., 0., 0., 0., 0.3, 0.3, 0.5, 0.8, 0.8, 0.8, 1., 1., 1., 1.],
            )
            .unwrap(),
        );
        v
    }

    /// Uneven periodic breakpoints with multiplicity `m` at 0 (≡ 1) and at 0.4 and 0.47.
    fn repeated_sample(p: usize, m: usize) -> KnotVector {
        let b = [0.0, 0.15, 0.4, 0.47, 0.55, 0.8, 1.0];
        let mult = [m, 1, m, m, 1, 1, m];
        KnotVector::periodic_with_multiplicity(p, &b, &mult).unwrap()
    }

    /// Derivatives `0..=p` from the left and the right of `u` of the periodic field `Σ c_{wrap(i)} N_i`.
    fn one_sided(kv: &KnotVector, coeff: &[f64], u: f64) -> (Vec<f64>, Vec<f64>) {
        let p = kv.degree();
        let eval = |span: usize, x: f64| -> Vec<f64> {
            let d = kv.basis_derivatives(span, x, p);
            (0..=p)
                .map(|k| {
                    (0..=p)
                        .map(|j| coeff[kv.wrap(span - p + j)] * d[k][j])
                        .sum()
                })
                .collect()
        };
        let elements = kv.elements();
        // The element ending at u (the last one for u = 0 ≡ 1) and the one starting there.
        let ends = if u == 0.0 { 1.0 } else { u };
        let left = elements.iter().find(|s| s.upper == ends).unwrap();
        let right = elements.iter().find(|s| s.lower == u).unwrap();
        (eval(left.span, left.upper), eval(right.span, right.lower))
    }

    /// A knot of multiplicity `m` makes the periodic field exactly `C^{p−m}` there: derivatives up
    /// to `p − m` agree on both sides, the next one jumps (for a generic field); simple knots and
    /// the period boundary behave the same way.
    #[test]
    fn repeated_periodic_knots_lower_the_continuity_there_only() {
        for p in 1..=4 {
            for m in 1..=p {
                let kv = repeated_sample(p, m);
                assert_eq!(kv.n_elements(), 6);
                assert_eq!(kv.n_unique(), 3 + 3 * m);
                assert!(kv.is_periodic());
                let coeff: Vec<f64> = (0..kv.n_unique())
                    .map(|i| ((i * 7 + 3) % 5) as f64 - 1.3 * i as f64 + 0.2 * (i * i) as f64)
                    .collect();
                for (b, mult) in [
                    (0.0, m),
                    (0.15, 1),
                    (0.4, m),
                    (0.47, m),
                    (0.55, 1),
                    (0.8, 1),
                ] {
                    let (l, r) = one_sided(&kv, &coeff, b);
                    let smooth = p - mult;
                    for k in 0..=smooth {
                        let scale = 1.0 + l[k].abs() + r[k].abs();
                        assert!(
                            (l[k] - r[k]).abs() < 1e-9 * scale,
                            "p={p} m={m} knot {b}: derivative {k} {} vs {}",
                            l[k],
                            r[k]
                        );
                    }
                    let k = smooth + 1;
                    assert!(
                        (l[k] - r[k]).abs() > 1e-6 * (1.0 + l[k].abs()),
                        "p={p} m={m} knot {b}: derivative {k} does not jump ({} vs {})",
                        l[k],
                        r[k]
                    );
                }
            }
        }
    }

    /// Multiplicity 1 everywhere is the plain periodic vector; bad multiplicities are refused.
    #[test]
    fn periodic_multiplicities_are_checked() {
        let b = [0.0, 0.2, 0.5, 0.7, 1.0];
        assert_eq!(
            KnotVector::periodic_with_multiplicity(2, &b, &[1; 5]).unwrap(),
            KnotVector::periodic(2, &b).unwrap()
        );
        for bad in [[1, 3, 1, 1, 1], [1, 0, 1, 1, 1], [2, 1, 1, 1, 1]] {
            assert!(
                matches!(
                    KnotVector::periodic_with_multiplicity(2, &b, &bad),
                    Err(KnotError::InvalidMultiplicity { .. })
                ),
                "{bad:?}"
            );
        }
        assert!(KnotVector::periodic_with_multiplicity(2, &b, &[1; 4]).is_err());
        assert!(KnotVector::periodic_with_multiplicity(2, &[0.0, 0.5, 0.5, 1.0], &[1; 4]).is_err());
        // Two elements of degree 2 are too few unless a knot is repeated.
        assert!(KnotVector::periodic_with_multiplicity(2, &[0.0, 0.5, 1.0], &[1; 3]).is_err());
        let kv = KnotVector::periodic_with_multiplicity(2, &[0.0, 0.5, 1.0], &[2, 1, 2]).unwrap();
        assert_eq!((kv.n_elements(), kv.n_unique()), (2, 3));
    }

    #[test]
    fn partition_of_unity_and_nonnegativity() {
        for kv in sample_vectors() {
            let (a, b) = kv.domain();
            for s in 0..=200 {
                let u = a + (b - a) * s as f64 / 200.0;
                let span = kv.knot_span(u).unwrap();
                let n = kv.basis_functions(span, u);
                let sum: f64 = n.iter().sum();
                assert!(
                    (sum - 1.0).abs() < 1e-13,
                    "sum {sum} at {u} for p={}",
                    kv.degree()
                );
                assert!(n.iter().all(|&v| v >= -1e-15));
                // Derivatives of a partition of unity sum to zero.
                let d = kv.basis_derivatives(span, u, kv.degree().min(3));
                for row in d.iter().skip(1) {
                    let s: f64 = row.iter().sum();
                    assert!(s.abs() < 1e-8 * (1.0 + row.iter().map(|v| v.abs()).sum::<f64>()));
                }
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for kv in sample_vectors() {
            let p = kv.degree();
            for &span_info in kv.elements() {
                let u = span_info.lower + 0.37 * (span_info.upper - span_info.lower);
                let h = 1e-6 * (span_info.upper - span_info.lower);
                let nd = p.min(3);
                let d = kv.basis_derivatives(span_info.span, u, nd);
                let dp = kv.basis_derivatives(span_info.span, u + h, nd);
                let dm = kv.basis_derivatives(span_info.span, u - h, nd);
                for k in 0..nd {
                    for j in 0..=p {
                        let fd = (dp[k][j] - dm[k][j]) / (2.0 * h);
                        let scale = 1.0 + d[k + 1][j].abs();
                        assert!(
                            (fd - d[k + 1][j]).abs() < 1e-5 * scale,
                            "p={p} k={k} j={j}: fd {fd} vs {}",
                            d[k + 1][j]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn greville_reproduces_identity() {
        for kv in sample_vectors() {
            let g = kv.greville_abscissae();
            let p = kv.degree();
            let (a, b) = kv.domain();
            for s in 0..=50 {
                let u = a + (b - a) * s as f64 / 50.0;
                let span = kv.knot_span(u).unwrap();
                let n = kv.basis_functions(span, u);
                let x: f64 = (0..=p).map(|j| g[span - p + j] * n[j]).sum();
                assert!((x - u).abs() < 1e-13, "{x} vs {u}");
            }
        }
    }

    /// The periodic field `Σ c_{wrap(i)} N_i` and its derivatives up to order p−1 agree at ξ = 0 and ξ = 1.
    #[test]
    fn periodic_basis_is_continuous_across_the_wrap() {
        for p in 1..=5 {
            let kv = KnotVector::periodic(
                p,
                &Grading::Geometric { ratio: 1.2 }
                    .breakpoints(p + 2)
                    .unwrap(),
            )
            .unwrap();
            let n = kv.n_unique();
            let coeff: Vec<f64> = (0..n)
                .map(|i| ((i * 7 + 3) % 5) as f64 - 1.7 * i as f64)
                .collect();
            let eval = |u: f64| -> Vec<f64> {
                let span = kv.knot_span(u).unwrap();
                let d = kv.basis_derivatives(span, u, p - 1);
                (0..p)
                    .map(|k| {
                        (0..=p)
                            .map(|j| coeff[kv.wrap(span - p + j)] * d[k][j])
                            .sum()
                    })
                    .collect()
            };
            let (left, right) = (eval(0.0), eval(1.0));
            for k in 0..p {
                assert!(
                    (left[k] - right[k]).abs() < 1e-9 * (1.0 + left[k].abs()),
                    "p={p}, derivative {k}: {} vs {}",
                    left[k],
                    right[k]
                );
            }
            // A non-trivial field: the derivative of order p jumps somewhere, so the test is sharp.
            assert!(left[0].abs() > 1e-3);
        }
    }

    #[test]
    fn knot_insertion_preserves_the_curve() {
        let kv = KnotVector::open_graded(3, 4, &Grading::Geometric { ratio: 1.5 }).unwrap();
        let cps: Vec<f64> = (0..kv.n_basis()).map(|i| (i as f64 * 1.3).sin()).collect();
        let (kv2, combos) = kv.insert_knot(0.41).unwrap();
        let cps2: Vec<f64> = combos
            .iter()
            .map(|c| c[0].1 * cps[c[0].0] + c[1].1 * cps[c[1].0])
            .collect();
        assert_eq!(kv2.n_elements(), 5);
        for s in 0..=40 {
            let u = s as f64 / 40.0;
            let f = |kv: &KnotVector, c: &[f64]| {
                let span = kv.knot_span(u).unwrap();
                let n = kv.basis_functions(span, u);
                (0..=3).map(|j| c[span - 3 + j] * n[j]).sum::<f64>()
            };
            assert!((f(&kv, &cps) - f(&kv2, &cps2)).abs() < 1e-14);
        }
    }

    #[test]
    fn invalid_input_is_rejected() {
        assert_eq!(KnotVector::open_uniform(0, 3), Err(KnotError::ZeroDegree));
        assert!(matches!(
            KnotVector::periodic_uniform(3, 3),
            Err(KnotError::TooFewElements { .. })
        ));
        assert!(matches!(
            KnotVector::open_uniform(2, 0),
            Err(KnotError::TooFewElements { .. })
        ));
        assert!(matches!(
            KnotVector::open_graded(2, 3, &Grading::Geometric { ratio: -1.0 }),
            Err(KnotError::InvalidRatio(_))
        ));
        assert!(matches!(
            KnotVector::open(2, &[0.0, 0.5, 0.5, 1.0]),
            Err(KnotError::NotIncreasing { .. })
        ));
        let kv = KnotVector::open_uniform(2, 2).unwrap();
        assert!(kv.knot_span(1.5).is_err());
        assert!(kv.insert_knot(0.0).is_err());
        let kv = kv.insert_knot(0.5).unwrap().0;
        assert!(matches!(
            kv.insert_knot(0.5),
            Err(KnotError::InvalidMultiplicity { .. })
        ));
        assert!(KnotVector::periodic_uniform(2, 4)
            .unwrap()
            .insert_knot(0.3)
            .is_err());
    }
}
