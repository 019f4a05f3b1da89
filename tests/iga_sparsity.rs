//! The predicted sparsity pattern equals the entries produced by assembly (periodic space with a
//! tied group and Dirichlet DOFs), per-rank assembly of the slab partition sums to the serial matrix,
//! and MPIAIJ preallocation counts match the assembled rows.

use rubberfric::assembly::csr::CsrMatrix;
use rubberfric::assembly::{assemble, Discard};
use rubberfric::iga::{Domain, ElementEvaluator, Grading, LinearElasticity, Patch, Side, Space};
use std::collections::BTreeSet;

fn spaces() -> Vec<(Patch, Space)> {
    let mut out = Vec::new();
    for (p, dim) in [(1, 2), (2, 2), (3, 2), (2, 3)] {
        let patch = if dim == 2 {
            Patch::rectangle(
                2.0,
                1.0,
                p,
                [p + 5, 4],
                &Grading::Geometric { ratio: 1.4 },
                true,
            )
            .unwrap()
        } else {
            Patch::cuboid([1.0, 1.0, 1.0], p, [6, 4, 6], &Grading::Uniform, true).unwrap()
        };
        let mut b = Space::builder(&patch, dim).unwrap();
        for c in 0..dim {
            b.fix_side(Side::Bottom, c).unwrap();
        }
        b.tie_side(Side::Top, 1).unwrap();
        let space = b.build().unwrap();
        out.push((patch, space));
    }
    out
}

/// Assembles `∫ R_a R_b` into every component pair: positive wherever supports overlap, so the
/// assembled non-zeros are exactly the structural entries.
fn assemble_full_coupling(
    patch: &Patch,
    space: &Space,
    items: std::ops::Range<usize>,
    m: &mut CsrMatrix,
) {
    let nc = space.components();
    let mut ev = ElementEvaluator::new(patch, Domain::Volume, None).unwrap();
    assemble(&mut ev, space, items, None, m, &mut Discard, |qp, ke, _| {
        let n = qp.basis.len() * nc;
        for a in 0..qp.basis.len() {
            for b in 0..qp.basis.len() {
                let v = qp.weight * qp.basis[a] * qp.basis[b];
                for i in 0..nc {
                    for j in 0..nc {
                        ke[(a * nc + i) * n + b * nc + j] += v;
                    }
                }
            }
        }
    })
    .unwrap();
}

#[test]
fn predicted_pattern_equals_assembled_entries() {
    for (patch, space) in spaces() {
        let n = space.n_free();
        let pattern = space.row_pattern(0..n);
        let mut m = CsrMatrix::from_pattern(pattern.clone(), n);
        assemble_full_coupling(&patch, &space, 0..patch.n_elements(), &mut m);
        let produced: BTreeSet<(usize, usize)> =
            m.nonzero_entries().iter().map(|e| (e.0, e.1)).collect();
        let predicted: BTreeSet<(usize, usize)> = (0..n)
            .flat_map(|r| pattern.row(r).iter().map(move |&c| (r, c)))
            .collect();
        assert_eq!(
            produced,
            predicted,
            "dim {} p {:?}",
            patch.dim(),
            patch.degrees()
        );
        // The tied DOF couples to (at least) every free DOF of the layers below the top face.
        let top = patch.side_control_points(Side::Top).unwrap();
        let g = space.dof(top[0], 1).free().unwrap();
        assert!(pattern.row(g).len() > top.len() * space.components());
        // Elasticity fits into the same pattern (insertion outside it would be an error).
        let material = LinearElasticity::new(1.0, 1.0, patch.dim()).unwrap();
        let mut k = CsrMatrix::from_pattern(pattern.clone(), n);
        let mut ev = ElementEvaluator::new(&patch, Domain::Volume, None).unwrap();
        assemble(
            &mut ev,
            &space,
            0..patch.n_elements(),
            None,
            &mut k,
            &mut Discard,
            |qp, ke, _| material.add_stiffness(qp, ke),
        )
        .unwrap();
        println!(
            "dim {} p {:?}: {} DOFs, {} non-zeros",
            patch.dim(),
            patch.degrees(),
            n,
            pattern.nnz()
        );
    }
}

#[test]
fn pattern_outside_entries_are_rejected() {
    let (patch, space) = spaces().remove(1);
    let n = space.n_free();
    // A pattern with only the diagonal cannot take element matrices.
    let diag = rubberfric::iga::SparsityPattern {
        rows: 0..n,
        offsets: (0..=n).collect(),
        columns: (0..n).collect(),
    };
    let mut m = CsrMatrix::from_pattern(diag, n);
    let mut ev = ElementEvaluator::new(&patch, Domain::Volume, None).unwrap();
    let r = assemble(
        &mut ev,
        &space,
        0..1,
        None,
        &mut m,
        &mut Discard,
        |qp, ke, _| {
            LinearElasticity::new(1.0, 1.0, 2)
                .unwrap()
                .add_stiffness(qp, ke)
        },
    );
    assert!(r.is_err());
}

#[test]
fn slab_partition_assembles_every_element_once_and_matches_serial() {
    for (patch, space) in spaces() {
        let n = space.n_free();
        let mut serial = CsrMatrix::from_pattern(space.row_pattern(0..n), n);
        assemble_full_coupling(&patch, &space, 0..patch.n_elements(), &mut serial);
        for nranks in 1..=3 {
            let parts = patch.element_partition(nranks).unwrap();
            let mut count = vec![0usize; patch.n_elements()];
            let mut summed = CsrMatrix::from_pattern(space.row_pattern(0..n), n);
            for part in &parts {
                for e in part.clone() {
                    count[e] += 1;
                }
                // Each rank assembles its slab; rows owned by other ranks receive contributions too.
                assemble_full_coupling(&patch, &space, part.clone(), &mut summed);
            }
            assert!(count.iter().all(|&c| c == 1), "nranks {nranks}: {count:?}");
            for (a, b) in serial.values().iter().zip(summed.values()) {
                assert!((a - b).abs() <= 1e-14 * a.abs().max(1.0));
            }
            // Face partitions: every bottom face exactly once.
            let ev = ElementEvaluator::new(&patch, Domain::Face(Side::Bottom), None).unwrap();
            let fparts = ev.partition(nranks).unwrap();
            let total: usize = fparts.iter().map(|r| r.len()).sum();
            assert_eq!(total, ev.n_items());
            for w in fparts.windows(2) {
                assert_eq!(w[0].end, w[1].start);
            }
            // Preallocation for each ownership range matches the assembled rows.
            let mut rows = vec![Vec::new(); n];
            for (r, c, _) in serial.nonzero_entries() {
                rows[r].push(c);
            }
            for range in space.ownership_ranges(nranks).unwrap() {
                let (d, o) = space.preallocation(range.clone());
                for (i, row) in range.clone().enumerate() {
                    let cols = &rows[row];
                    let inside = cols.iter().filter(|c| range.contains(c)).count();
                    assert_eq!((d[i], o[i]), (inside, cols.len() - inside), "row {row}");
                }
            }
        }
    }
}
