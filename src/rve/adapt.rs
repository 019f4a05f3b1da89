//! Knots that follow the contact zone (`discretization.adapt = "contact"`, docs/theory.md
//! § "Meshes that follow the contact zone").
//!
//! In steady sliding the contact zone is stationary in the surface frame, so the mesh can be
//! built around it. The contact pressure has a square-root edge; on a uniform mesh the edge falls
//! anywhere inside an element, and the discrete state depends on where it falls (the
//! element-passing ripple). Here the breakpoints along x are placed so that
//!
//! - every contact edge `e_j` (reference coordinate, sorted, periodic) is a breakpoint, and
//! - between two neighbouring edges the element widths grow geometrically away from both, by
//!   the ratio `r` per element, up to a far-field width `H` reached after `ℓ` layers:
//!
//! ```text
//! h_k = H · r^−max(0, ℓ − min(k, m − 1 − k)),   k = 0 … m − 1,   ℓ = ⌈ln 8 / ln r⌉
//! ```
//!
//! so that the elements at an edge are `r^ℓ ≥ 8` times narrower than the far field (`ℓ = 0` and
//! uniform segments for `r = 1`; a segment of fewer than `2ℓ + 1` elements stops short of the
//! far field, its middle element `r^(ℓ − (m−1)/2)` times narrower). The `n` elements of the uniform mesh are dealt out to the
//! segments one by one, each to the segment whose far-field width is the largest, starting from
//! two per segment: the number of unknowns stays that of the uniform mesh, and every segment ends
//! with about the same `H`. The edges of a solve on that mesh move the knots again; the fixed
//! point is reached when every edge lies within a small fraction of its smallest neighbouring
//! element of the knot placed for it ([`edge_misfit`]).

use crate::contact::FaceSamples;

/// The continuity of the basis across the knot on a contact edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeContinuity {
    /// The edge knot repeated to multiplicity p: C⁰ across the edge.
    C0,
    /// A simple edge knot: `C^{p−1}` across the edge.
    Smooth,
}

impl EdgeContinuity {
    /// The scene's name of it.
    pub fn name(self) -> &'static str {
        match self {
            EdgeContinuity::C0 => "c0",
            EdgeContinuity::Smooth => "smooth",
        }
    }
}

/// The multiplicity of each breakpoint (`breakpoints` from 0 to 1, periodic): `degree` on the
/// breakpoints within `1e-12` of an edge (on both ends for an edge at 0), 1 elsewhere; all 1
/// for [`EdgeContinuity::Smooth`].
pub fn edge_multiplicities(
    breakpoints: &[f64],
    edges: &[f64],
    degree: usize,
    continuity: EdgeContinuity,
) -> Vec<usize> {
    let n = breakpoints.len() - 1;
    let mut m = vec![1; n + 1];
    if continuity == EdgeContinuity::Smooth {
        return m;
    }
    for (j, &b) in breakpoints.iter().enumerate().take(n) {
        if edges.iter().any(|&e| {
            let d = (e - b).rem_euclid(1.0);
            d.min(1.0 - d) < 1e-12
        }) {
            m[j] = degree;
        }
    }
    m[n] = m[0];
    m
}

/// The smallest-to-far-field width ratio the grading reaches at an edge.
pub const EDGE_REFINEMENT: f64 = 8.0;

/// The edge/knot fixed point counts as reached when every edge is within this fraction of the
/// smaller of its two neighbouring elements from its knot.
pub const EDGE_TOLERANCE: f64 = 0.05;

/// The graded layers `ℓ = ⌈ln 8 / ln r⌉` on each side of an edge (0 for `r = 1`).
pub fn graded_layers(ratio: f64) -> usize {
    if ratio <= 1.0 {
        0
    } else {
        (EDGE_REFINEMENT.ln() / ratio.ln()).ceil() as usize
    }
}

/// The relative widths `r^−max(0, ℓ − min(k, m − 1 − k))` of a segment of `m` elements.
fn segment_widths(m: usize, ratio: f64, layers: usize) -> Vec<f64> {
    (0..m)
        .map(|k| {
            let from_edge = k.min(m - 1 - k);
            ratio.powi(-(layers.saturating_sub(from_edge) as i32))
        })
        .collect()
}

/// Breakpoints on `[0, 1]` (parametric, periodic) for `elements` elements with a breakpoint on
/// every edge of `edges` (parametric positions in `[0, 1)`) and the widths graded by `ratio`
/// away from them (module documentation). Edges closer than `1e-9` are merged. Without edges
/// the breakpoints are uniform. The periodic knot vector needs its first breakpoint at 0: the
/// segment that wraps around is cut there.
pub fn breakpoints(edges: &[f64], elements: usize, ratio: f64) -> Result<Vec<f64>, String> {
    placement(edges, elements, ratio, None).map(|(b, _)| b)
}

/// [`breakpoints`] with the elements per segment (the segment from the first edge on first)
/// given by `counts` instead of dealt out, when their number matches the edges'; returns the
/// breakpoints and the counts used. Keeping the counts of the first placement makes the later
/// placements a continuous function of the edges, so that the edge/knot iteration settles
/// instead of flipping an element between segments.
pub fn placement(
    edges: &[f64],
    elements: usize,
    ratio: f64,
    counts: Option<&[usize]>,
) -> Result<(Vec<f64>, Vec<usize>), String> {
    if !(ratio.is_finite() && ratio >= 1.0) {
        return Err(format!(
            "contact adaptation: growth ratio {ratio} (expected ≥ 1)"
        ));
    }
    let mut e: Vec<f64> = edges
        .iter()
        .map(|x| x.rem_euclid(1.0))
        .filter(|x| x.is_finite())
        .collect();
    e.sort_by(f64::total_cmp);
    e.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    if e.len() > 1 && (e[0] + 1.0 - e[e.len() - 1]) < 1e-9 {
        e.pop();
    }
    if e.is_empty() {
        return Ok((
            (0..=elements).map(|i| i as f64 / elements as f64).collect(),
            Vec::new(),
        ));
    }
    let segments = e.len();
    if elements < 2 * segments {
        return Err(format!(
            "contact adaptation: {segments} contact edges need at least {} elements along x \
             (two between neighbouring edges), the mesh has {elements}",
            2 * segments
        ));
    }
    let lengths: Vec<f64> = (0..segments)
        .map(|j| {
            let next = if j + 1 < segments {
                e[j + 1]
            } else {
                e[0] + 1.0
            };
            next - e[j]
        })
        .collect();
    let layers = graded_layers(ratio);
    let relative = |m: usize| segment_widths(m, ratio, layers).iter().sum::<f64>();
    let given = counts.filter(|c| c.len() == segments && c.iter().sum::<usize>() == elements);
    let mut counts = given.map_or_else(|| vec![2usize; segments], <[usize]>::to_vec);
    let dealt = if given.is_some() {
        elements
    } else {
        2 * segments
    };
    for _ in dealt..elements {
        // The segment with the coarsest far field gets the next element.
        let (j, _) = lengths
            .iter()
            .zip(&counts)
            .map(|(&s, &m)| s / relative(m))
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |best, (j, h)| {
                if h > best.1 {
                    (j, h)
                } else {
                    best
                }
            });
        counts[j] += 1;
    }
    // Walk the segments from the first edge, then rotate so the breakpoints start at 0.
    let mut points = Vec::with_capacity(elements + 1);
    for j in 0..segments {
        let widths = segment_widths(counts[j], ratio, layers);
        let scale = lengths[j] / widths.iter().sum::<f64>();
        let mut x = e[j];
        points.push(x);
        for w in &widths[..widths.len() - 1] {
            x += w * scale;
            points.push(x);
        }
    }
    let mut wrapped: Vec<f64> = points.iter().map(|x| x.rem_euclid(1.0)).collect();
    wrapped.sort_by(f64::total_cmp);
    wrapped.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    if wrapped[0] > 1e-12 {
        // 0 falls inside an element: cut it there (one more element) unless the nearest
        // breakpoint is within a tenth of its element, which is moved to 0 instead.
        let first = wrapped[0];
        let last = 1.0 - wrapped[wrapped.len() - 1];
        let (h_first, h_last) = (
            wrapped.get(1).map_or(1.0, |b| b - first),
            wrapped[wrapped.len() - 1] - wrapped[wrapped.len().saturating_sub(2)],
        );
        if first <= 0.1 * h_first && !is_edge(first, &e) {
            wrapped[0] = 0.0;
        } else if last <= 0.1 * h_last && !is_edge(1.0 - last, &e) {
            wrapped.pop();
            wrapped.insert(0, 0.0);
        } else {
            wrapped.insert(0, 0.0);
        }
    } else {
        wrapped[0] = 0.0;
    }
    wrapped.push(1.0);
    for w in wrapped.windows(2) {
        if !(w[1] > w[0]) {
            return Err(format!(
                "contact adaptation: breakpoints not increasing ({} then {})",
                w[0], w[1]
            ));
        }
    }
    Ok((wrapped, counts))
}

fn is_edge(x: f64, edges: &[f64]) -> bool {
    edges.iter().any(|e| (e - x).abs() < 1e-12)
}

/// The contact edges of a 2D profile in the reference coordinate along x (sorted, in
/// `[0, L)`): the refined edges of [`FaceSamples::contact_area`] on the deformed face, mapped to
/// the reference face by interpolating between the reference positions of the two samples that
/// bracket each edge. `None` when the samples carry no reference positions.
pub fn reference_edges(samples: &FaceSamples) -> Result<Option<Vec<f64>>, String> {
    if samples.reference.len() != samples.position.len() || samples.shape[1] != 1 {
        return Ok(None);
    }
    let area = samples
        .contact_area()
        .map_err(|e| format!("contact adaptation: {e}"))?;
    let n = samples.position.len();
    let length = samples.period[0];
    let current: Vec<f64> = samples.position.iter().map(|p| p[0]).collect();
    let reference: Vec<f64> = samples.reference.iter().map(|p| p[0]).collect();
    let mut edges = Vec::with_capacity(area.edges.len());
    for &x in &area.edges {
        // The interval [k, k+1] (periodic) whose current positions bracket x.
        let mut mapped = None;
        for k in 0..n {
            let j = (k + 1) % n;
            let wrap = if j == 0 { length } else { 0.0 };
            let (a, b) = (current[k], current[j] + wrap);
            for image in [x, x + length, x - length] {
                if a <= image && image <= b && b > a {
                    let t = (image - a) / (b - a);
                    let (ra, rb) = (reference[k], reference[j] + wrap);
                    mapped = Some((ra + t * (rb - ra)).rem_euclid(length));
                }
            }
            if mapped.is_some() {
                break;
            }
        }
        // Beyond the first or last sample: shift by the displacement of the nearest one.
        let mapped = mapped.unwrap_or_else(|| {
            let k = (0..n)
                .min_by(|&a, &b| {
                    let d = |i: usize| {
                        let d = (current[i] - x).rem_euclid(length);
                        d.min(length - d)
                    };
                    d(a).total_cmp(&d(b))
                })
                .unwrap_or(0);
            (x - (current[k] - reference[k])).rem_euclid(length)
        });
        edges.push(mapped);
    }
    edges.sort_by(f64::total_cmp);
    Ok(Some(edges))
}

/// The smaller of the two elements beside the breakpoint nearest `t` (parametric, periodic).
pub fn knot_cell(t: f64, breakpoints: &[f64]) -> f64 {
    let n = breakpoints.len() - 1;
    let distance = |b: f64| {
        let d = (t - b).rem_euclid(1.0);
        d.min(1.0 - d)
    };
    let i = (0..n)
        .min_by(|&a, &b| distance(breakpoints[a]).total_cmp(&distance(breakpoints[b])))
        .unwrap_or(0);
    let left = if i == 0 {
        breakpoints[n] - breakpoints[n - 1]
    } else {
        breakpoints[i] - breakpoints[i - 1]
    };
    left.min(breakpoints[i + 1] - breakpoints[i])
}

/// How far each edge (`edges`, parametric, sorted) lies from the nearest breakpoint, in units of
/// the smaller of that breakpoint's two neighbouring elements; the largest over the edges (0
/// without edges). A different number of edges than of targeted knots counts as not converged
/// (`f64::INFINITY`).
pub fn edge_misfit(edges: &[f64], targeted: &[f64], breakpoints: &[f64]) -> f64 {
    if edges.len() != targeted.len() {
        return f64::INFINITY;
    }
    let n = breakpoints.len() - 1;
    let mut worst = 0.0f64;
    for &x in edges {
        let x = x.rem_euclid(1.0);
        let mut best = f64::INFINITY;
        for i in 0..n {
            let b = breakpoints[i];
            let left = if i == 0 {
                breakpoints[n] - breakpoints[n - 1]
            } else {
                b - breakpoints[i - 1]
            };
            let right = breakpoints[i + 1] - b;
            let d = (x - b)
                .abs()
                .min((x - b + 1.0).abs())
                .min((x - b - 1.0).abs());
            best = best.min(d / left.min(right));
        }
        worst = worst.max(best);
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn given_counts_are_kept_while_the_edges_move() {
        let (_, counts) = placement(&[0.3, 0.5], 24, 1.3, None).unwrap();
        let (b, kept) = placement(&[0.31, 0.52], 24, 1.3, Some(&counts)).unwrap();
        assert_eq!(kept, counts);
        assert!(b.iter().any(|x| (x - 0.31).abs() < 1e-12));
        // Counts that do not fit (another number of edges) are dealt out afresh.
        let (_, fresh) = placement(&[0.2, 0.4, 0.6, 0.8], 24, 1.3, Some(&counts)).unwrap();
        assert_eq!(fresh.len(), 4);
        assert_eq!(fresh.iter().sum::<usize>(), 24);
    }

    #[test]
    fn every_edge_is_a_breakpoint_and_the_count_is_kept() {
        for edges in [vec![0.3, 0.62], vec![0.9, 0.1], vec![0.0, 0.5], vec![0.25]] {
            for n in [8, 16, 33] {
                let b = breakpoints(&edges, n, 1.3).unwrap();
                assert_eq!(b[0], 0.0);
                assert_eq!(*b.last().unwrap(), 1.0);
                let elements = b.len() - 1;
                assert!(elements == n || elements == n + 1, "{n} → {elements}");
                for &e in &edges {
                    assert!(
                        b.iter().any(|x| (x - e).abs() < 1e-12),
                        "edge {e} not a breakpoint of {b:?}"
                    );
                }
                assert_eq!(edge_misfit(&edges, &edges, &b), 0.0);
            }
        }
    }

    #[test]
    fn widths_grow_by_the_ratio_away_from_an_edge() {
        // 32 elements per segment: more than 2ℓ + 1 = 17, so the far field is reached.
        let b = breakpoints(&[0.25, 0.75], 64, 1.3).unwrap();
        let w: Vec<f64> = b.windows(2).map(|p| p[1] - p[0]).collect();
        let at = |x: f64| b.iter().position(|y| (y - x).abs() < 1e-12).unwrap();
        let i = at(0.25);
        // Right of the edge: r per element until the far field.
        assert!((w[i + 1] / w[i] - 1.3).abs() < 1e-9, "{:?}", &w[i..i + 3]);
        // Left of the edge the same, mirrored.
        assert!((w[i - 2] / w[i - 1] - 1.3).abs() < 1e-9);
        let far = w.iter().cloned().fold(0.0, f64::max);
        let near = w.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(far / near >= EDGE_REFINEMENT, "{far} / {near}");
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn uniform_without_edges_or_growth() {
        assert_eq!(
            breakpoints(&[], 4, 1.3).unwrap(),
            vec![0.0, 0.25, 0.5, 0.75, 1.0]
        );
        let b = breakpoints(&[0.0, 0.5], 8, 1.0).unwrap();
        for (i, x) in b.iter().enumerate() {
            assert!((x - i as f64 / 8.0).abs() < 1e-12, "{b:?}");
        }
    }

    #[test]
    fn too_few_elements_and_bad_ratio_are_refused() {
        assert!(breakpoints(&[0.1, 0.2, 0.3], 5, 1.3)
            .unwrap_err()
            .contains("at least 6 elements"));
        assert!(breakpoints(&[0.1], 8, 0.5).unwrap_err().contains("ratio"));
        assert!(breakpoints(&[0.1], 8, f64::NAN).is_err());
    }

    #[test]
    fn c0_repeats_the_edge_breakpoints_only() {
        let b = breakpoints(&[0.0, 0.3], 8, 1.3).unwrap();
        let m = edge_multiplicities(&b, &[0.0, 0.3], 3, EdgeContinuity::C0);
        assert_eq!(m.len(), b.len());
        for (x, k) in b.iter().zip(&m) {
            let edge = x.abs() < 1e-12 || (x - 0.3).abs() < 1e-12 || (x - 1.0).abs() < 1e-12;
            assert_eq!(*k, if edge { 3 } else { 1 }, "{b:?} {m:?}");
        }
        assert!(
            edge_multiplicities(&b, &[0.0, 0.3], 3, EdgeContinuity::Smooth)
                .iter()
                .all(|&k| k == 1)
        );
    }

    #[test]
    fn misfit_counts_in_the_smaller_neighbouring_element() {
        let b = vec![0.0, 0.1, 0.5, 1.0];
        // 0.01 from the knot at 0.1, whose smaller neighbour is 0.1 wide.
        assert!((edge_misfit(&[0.11], &[0.1], &b) - 0.1).abs() < 1e-12);
        assert_eq!(edge_misfit(&[0.11, 0.5], &[0.1], &b), f64::INFINITY);
    }
}
