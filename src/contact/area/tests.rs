//! Tests of the contact measures of [`super`]: edges against closed forms, sampling, the
//! triangle measure of the 3D face.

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
        let wiggle = 0.03 * w.powf(1.5) * (2.0 * PI * x / w).cos() * (-(2.0 * d / w).powi(2)).exp();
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
        widths: vec![s.period[0] * s.samples_per_element as f64 / s.shape[0] as f64; s.shape[0]],
    };
    let width = line.widths[0];
    let crossing = s.measure(&phi).unwrap();
    let mut grown = 0.0;
    for (i, &xc) in crossing.edges.iter().enumerate() {
        // Edges alternate: the zone |x| < a about 0 ends at the first edge (open side +x).
        let direction = if i == 0 { 1.0 } else { -1.0 };
        grown += line
            .window_fit(xc, direction, width, window, degree)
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
        widths: vec![w; s.position.len()],
    };
    // The inner edge of the first zone, open towards +x.
    let xc = c1 + r;
    assert_eq!(line.window_fit(xc, 1.0, w, QUADRATIC_WINDOW, 2), None);
    let linear = line.window_fit(xc, 1.0, w, LINEAR_WINDOW, 1).unwrap();
    assert_eq!(line.edge_shift(xc, 1.0, w), Some(linear));
    // The outer edge has an open quadratic window; d^{3/2} exactly: the edge found to 1e-3
    // elements by the quadratic.
    let outer = line.edge_shift(c1 - r, -1.0, w).unwrap();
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
