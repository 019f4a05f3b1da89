//! Test fixture: a B-spline contact face with the data layout of the real face loop.
//!
//! 2D: a curve `X(u) = (u, 0)`, `u ∈ [0, L]`, uniform B-splines of degree `p` on `ne` elements,
//! open (clamped) or periodic. 3D: the tensor product `X(u, v) = (u, 0, v)`. The reference map is
//! evaluated directly (reference Jacobian 1), so the reference weight of a Gauss point is the
//! product of the Gauss weights times `h/2` per direction. Current positions are `x = X(u) + Σ_B N_B d_B` with nodal displacements `d_B`, so
//! `∂x/∂d_B = N_B I` as for control-point positions (and periodic faces need no position jump).

/// Global basis indices of an axis element and its Gauss points `(u, weight·h/2, N values)`.
type AxisElement = (Vec<usize>, Vec<(f64, f64, Vec<f64>)>);

/// One direction of the face.
#[derive(Clone, Debug)]
pub struct Axis {
    pub degree: usize,
    pub n_elements: usize,
    pub length: f64,
    pub periodic: bool,
}

impl Axis {
    pub fn new(degree: usize, n_elements: usize, length: f64, periodic: bool) -> Self {
        assert!(
            !periodic || n_elements > degree,
            "periodic axis needs more elements than the degree"
        );
        Self {
            degree,
            n_elements,
            length,
            periodic,
        }
    }

    pub fn n_basis(&self) -> usize {
        if self.periodic {
            self.n_elements
        } else {
            self.n_elements + self.degree
        }
    }

    fn knots(&self) -> Vec<f64> {
        let (p, ne) = (self.degree, self.n_elements);
        let h = self.length / ne as f64;
        if self.periodic {
            (0..ne + 2 * p + 1)
                .map(|i| (i as f64 - p as f64) * h)
                .collect()
        } else {
            let mut u = vec![0.0; p + 1];
            u.extend((1..ne).map(|i| i as f64 * h));
            u.resize(u.len() + p + 1, self.length);
            u
        }
    }

    /// Per element: global basis indices and, per Gauss point, `(u, weight·h/2, N values)`.
    fn elements(&self) -> Vec<AxisElement> {
        let (p, ne) = (self.degree, self.n_elements);
        let knots = self.knots();
        let h = self.length / ne as f64;
        let (gx, gw) = gauss_legendre(p + 1);
        (0..ne)
            .map(|e| {
                let nodes = (e..=e + p)
                    .map(|i| if self.periodic { i % ne } else { i })
                    .collect();
                let pts = gx
                    .iter()
                    .zip(&gw)
                    .map(|(&xg, &wg)| {
                        let u = (e as f64 + 0.5 * (xg + 1.0)) * h;
                        (u, wg * 0.5 * h, basis_funs(e + p, u, p, &knots))
                    })
                    .collect();
                (nodes, pts)
            })
            .collect()
    }
}

/// Cox–de Boor: the `p + 1` non-zero basis functions on knot span `span` (Piegl & Tiller, A2.2).
fn basis_funs(span: usize, u: f64, p: usize, knots: &[f64]) -> Vec<f64> {
    let mut n = vec![0.0; p + 1];
    let mut left = vec![0.0; p + 1];
    let mut right = vec![0.0; p + 1];
    n[0] = 1.0;
    for j in 1..=p {
        left[j] = u - knots[span + 1 - j];
        right[j] = knots[span + j] - u;
        let mut saved = 0.0;
        for r in 0..j {
            let temp = n[r] / (right[r + 1] + left[j - r]);
            n[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        n[j] = saved;
    }
    n
}

fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    match n {
        2 => {
            let a = 1.0 / 3f64.sqrt();
            (vec![-a, a], vec![1.0, 1.0])
        }
        3 => {
            let a = (0.6f64).sqrt();
            (vec![-a, 0.0, a], vec![5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0])
        }
        4 => {
            let s = (6.0f64 / 5.0).sqrt();
            let (a, b) = (
                ((3.0 - 2.0 * s) / 7.0).sqrt(),
                ((3.0 + 2.0 * s) / 7.0).sqrt(),
            );
            let wa = (18.0 + 30f64.sqrt()) / 36.0;
            let wb = (18.0 - 30f64.sqrt()) / 36.0;
            (vec![-b, -a, a, b], vec![wb, wa, wa, wb])
        }
        _ => panic!("gauss_legendre: {n} points not tabulated"),
    }
}

/// A face quadrature point of the fixture.
#[derive(Clone, Debug)]
pub struct QuadPoint {
    pub element: usize,
    pub shape: Vec<f64>,
    pub weight: f64,
    /// `X(u)` (reference position).
    pub reference: [f64; 3],
}

/// The face: slave nodes `0..n_nodes`, elements, quadrature points.
#[derive(Clone, Debug)]
pub struct TestFace {
    pub dim: usize,
    pub n_nodes: usize,
    pub elements: Vec<Vec<usize>>,
    pub points: Vec<QuadPoint>,
}

impl TestFace {
    /// A curve face in 2D.
    pub fn curve(axis: &Axis) -> Self {
        let mut points = Vec::new();
        let mut elements = Vec::new();
        for (ie, (nodes, pts)) in axis.elements().into_iter().enumerate() {
            for (u, w, n) in pts {
                points.push(QuadPoint {
                    element: ie,
                    shape: n,
                    weight: w,
                    reference: [u, 0.0, 0.0],
                });
            }
            elements.push(nodes);
        }
        Self {
            dim: 2,
            n_nodes: axis.n_basis(),
            elements,
            points,
        }
    }

    /// A tensor-product surface face in 3D; node index `i + nx j`.
    pub fn surface(ax: &Axis, az: &Axis) -> Self {
        let (ex, ez) = (ax.elements(), az.elements());
        let nx = ax.n_basis();
        let mut points = Vec::new();
        let mut elements = Vec::new();
        for (nz_nodes, zpts) in &ez {
            for (nx_nodes, xpts) in &ex {
                let ie = elements.len();
                let nodes: Vec<usize> = nz_nodes
                    .iter()
                    .flat_map(|&j| nx_nodes.iter().map(move |&i| i + nx * j))
                    .collect();
                for (v, wv, nv) in zpts {
                    for (u, wu, nu) in xpts {
                        let shape = nv
                            .iter()
                            .flat_map(|&b| nu.iter().map(move |&a| a * b))
                            .collect();
                        points.push(QuadPoint {
                            element: ie,
                            shape,
                            weight: wu * wv,
                            reference: [*u, 0.0, *v],
                        });
                    }
                }
                elements.push(nodes);
            }
        }
        Self {
            dim: 3,
            n_nodes: nx * az.n_basis(),
            elements,
            points,
        }
    }

    /// Current position of a quadrature point for nodal displacements `d`.
    pub fn position(&self, q: &QuadPoint, d: &[[f64; 3]]) -> [f64; 3] {
        let mut x = q.reference;
        for (&a, &na) in self.elements[q.element].iter().zip(&q.shape) {
            for k in 0..self.dim {
                x[k] += na * d[a][k];
            }
        }
        x
    }
}
