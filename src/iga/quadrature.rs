//! Gauss–Legendre quadrature on `[−1, 1]` and its tensor products.
//!
//! The `n` nodes are the roots of the Legendre polynomial `P_n`, found by Newton's method from the
//! Chebyshev-like guess `cos(π(i + 3/4)/(n + 1/2))`, with `P_n` and `P_n'` from the three-term recurrence
//! `(k+1) P_{k+1} = (2k+1) x P_k − k P_{k−1}`, `P_n'(x) = n (x P_n − P_{n−1})/(x² − 1)`.
//! The weights are `w_i = 2 / ((1 − x_i²) P_n'(x_i)²)`. The rule integrates polynomials of degree
//! `2n − 1` exactly; IGA uses `p + 1` points per direction per element by default.

use std::fmt;

/// Invalid quadrature request.
#[derive(Debug, Clone, PartialEq)]
pub struct QuadratureError(pub String);

impl fmt::Display for QuadratureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "quadrature: {}", self.0)
    }
}
impl std::error::Error for QuadratureError {}

/// A one-dimensional Gauss–Legendre rule on `[−1, 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussLegendre {
    /// Nodes in increasing order.
    pub points: Vec<f64>,
    /// Weights (sum 2).
    pub weights: Vec<f64>,
}

impl GaussLegendre {
    /// The `n`-point rule (`n ≥ 1`).
    pub fn new(n: usize) -> Result<Self, QuadratureError> {
        if n == 0 {
            return Err(QuadratureError(
                "the number of Gauss points must be at least 1".into(),
            ));
        }
        if n > 1000 {
            return Err(QuadratureError(format!(
                "{n} Gauss points requested (at most 1000)"
            )));
        }
        let mut points = vec![0.0; n];
        let mut weights = vec![0.0; n];
        let nf = n as f64;
        for i in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (p, d) = legendre(n, x);
                dp = d;
                let dx = p / d;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, d) = legendre(n, x);
            if d != 0.0 {
                dp = d;
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            points[i] = -x;
            points[n - 1 - i] = x;
            weights[i] = w;
            weights[n - 1 - i] = w;
        }
        if n % 2 == 1 {
            points[n / 2] = 0.0;
        }
        Ok(GaussLegendre { points, weights })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the rule is empty (never, for a constructed rule).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// `(P_n(x), P_n'(x))` by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 1..n {
        let kf = k as f64;
        let p2 = ((2.0 * kf + 1.0) * x * p1 - kf * p0) / (kf + 1.0);
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

/// Tensor product of one-dimensional rules, first direction slowest.
#[derive(Debug, Clone, PartialEq)]
pub struct TensorRule {
    /// Points on `[−1, 1]^d`, zero-padded to three coordinates.
    pub points: Vec<[f64; 3]>,
    /// Products of the one-dimensional weights.
    pub weights: Vec<f64>,
}

impl TensorRule {
    /// Tensor product of `rules` (1 to 3 of them).
    pub fn new(rules: &[GaussLegendre]) -> Result<Self, QuadratureError> {
        if rules.is_empty() || rules.len() > 3 {
            return Err(QuadratureError(format!(
                "tensor rule of dimension {} (1..=3 supported)",
                rules.len()
            )));
        }
        let mut points = vec![[0.0; 3]];
        let mut weights = vec![1.0];
        for (d, r) in rules.iter().enumerate() {
            let mut np = Vec::with_capacity(points.len() * r.len());
            let mut nw = Vec::with_capacity(points.len() * r.len());
            for (pt, w) in points.iter().zip(&weights) {
                for (x, wx) in r.points.iter().zip(&r.weights) {
                    let mut q = *pt;
                    q[d] = *x;
                    np.push(q);
                    nw.push(w * wx);
                }
            }
            points = np;
            weights = nw;
        }
        Ok(TensorRule { points, weights })
    }

    /// `n` Gauss points in each of `dim` directions.
    pub fn uniform(dim: usize, n: usize) -> Result<Self, QuadratureError> {
        let r = GaussLegendre::new(n)?;
        Self::new(&vec![r; dim])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_of_degree_2n_minus_1_exactly() {
        for n in 1..=12 {
            let r = GaussLegendre::new(n).unwrap();
            for k in 0..2 * n {
                let q: f64 = r
                    .points
                    .iter()
                    .zip(&r.weights)
                    .map(|(x, w)| w * x.powi(k as i32))
                    .sum();
                let exact = if k % 2 == 1 {
                    0.0
                } else {
                    2.0 / (k as f64 + 1.0)
                };
                assert!((q - exact).abs() < 1e-14, "n={n} k={k}: {q} vs {exact}");
            }
            // Degree 2n is not integrated exactly: the rule is exactly Gauss, not more.
            if n <= 6 {
                let k = 2 * n;
                let q: f64 = r
                    .points
                    .iter()
                    .zip(&r.weights)
                    .map(|(x, w)| w * x.powi(k as i32))
                    .sum();
                assert!((q - 2.0 / (k as f64 + 1.0)).abs() > 1e-8, "n={n}");
            }
        }
    }

    #[test]
    fn tensor_rule_integrates_monomials() {
        let t = TensorRule::uniform(3, 3).unwrap();
        assert_eq!(t.points.len(), 27);
        let q: f64 = t
            .points
            .iter()
            .zip(&t.weights)
            .map(|(x, w)| w * x[0].powi(4) * x[1].powi(2) * x[2].powi(0))
            .sum();
        assert!((q - (2.0 / 5.0) * (2.0 / 3.0) * 2.0).abs() < 1e-14);
        assert!(GaussLegendre::new(0).is_err());
        assert!(TensorRule::new(&[]).is_err());
    }
}
