//! VTK snapshots of the RVE and the rigid surface for ParaView: XML structured grids (`.vts`) with
//! their arrays appended in binary, and a `.pvd` collection that orders them in time.
//!
//! The NURBS field is sampled on a grid of `SAMPLES` points per element edge in each parametric
//! direction, evenly within each knot span (each element's sample cells are its own). The points
//! are the reference positions `X(ξ)` and the point data `displacement` is `u(ξ)`, so that the
//! deformed RVE `x = X + u` is what a warp by the displacement (ParaView's Warp By Vector, scale
//! 1) draws, once: the convention of finite-element output, with one meaning for each of the two.
//! Further point data: `contact_pressure` (on the contact face); cell data `J`,
//! `cauchy_stress` and `dissipation_rate` (element means over the quadrature points). `u(ξ) =
//! Σ_A R_A(ξ) u_A` uses the rational basis of the patch (same evaluation as its geometry map).
//! The rigid surface at the same instant is a grid of its own
//! (`surface_N.vts`, part 1 of the collection): `y = s(x − c_x, z) − drop` over the RVE's extent,
//! with the sliding shift `c_x` of the step, so that rubber and surface overlay as they touch.
//! Every file carries its time as the field data `TimeValue`.
//!
//! Binary layout (VTK XML "appended raw"): each `DataArray` names its `offset` into the
//! `<AppendedData encoding="raw">` block after the `_` marker; there, a little-endian `UInt64`
//! byte count (`header_type="UInt64"`) precedes the array's little-endian `Float64` values.

use std::fmt::Write;
use std::path::Path;

use crate::contact::{RigidSurface, SurfaceShape};
use crate::iga::patch::linear_index;
use crate::iga::{Dof, Patch, Space};
use crate::output::write_atomic;

/// Samples per element edge.
pub const SAMPLES: usize = 3;

/// The arrays of one VTK XML file, appended raw after the XML.
#[derive(Default)]
struct Appended {
    bytes: Vec<u8>,
}

impl Appended {
    /// Appends `values` (tuples of `components`) and returns its `DataArray` element.
    fn array(&mut self, name: Option<&str>, components: usize, values: &[f64]) -> String {
        let offset = self.bytes.len();
        self.bytes
            .extend_from_slice(&((values.len() * 8) as u64).to_le_bytes());
        for v in values {
            self.bytes.extend_from_slice(&v.to_le_bytes());
        }
        let name = name.map_or(String::new(), |n| format!(" Name=\"{n}\""));
        format!(
            "<DataArray type=\"Float64\"{name} NumberOfComponents=\"{components}\" format=\"appended\" offset=\"{offset}\"/>"
        )
    }
}

/// A point array or a cell array: name, components, values.
type Array<'a> = (&'a str, usize, Vec<f64>);

/// The extent attribute of a piece `lo..=hi` per direction.
fn extent_text(lo: [usize; 3], hi: [usize; 3]) -> String {
    format!(
        "{} {} {} {} {} {}",
        lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]
    )
}

/// A structured-grid piece of the points `lo..=hi` (x fastest) of a whole grid `whole` with
/// `points` (3 per point), point data and cell data, at `time`.
fn structured_grid_piece(
    whole: [usize; 3],
    lo: [usize; 3],
    hi: [usize; 3],
    time: f64,
    points: &[f64],
    point_data: &[Array],
    cell_data: &[Array],
) -> Vec<u8> {
    let whole_extent = extent_text([0; 3], whole.map(|n| n - 1));
    let extent = extent_text(lo, hi);
    let mut data = Appended::default();
    let mut arrays = String::new();
    for (name, components, values) in point_data {
        let _ = write!(
            arrays,
            "\n        {}",
            data.array(Some(name), *components, values)
        );
    }
    let mut cells = String::new();
    for (name, components, values) in cell_data {
        let _ = write!(
            cells,
            "\n        {}",
            data.array(Some(name), *components, values)
        );
    }
    let cells = if cell_data.is_empty() {
        String::new()
    } else {
        format!("\n      <CellData>{cells}\n      </CellData>")
    };
    let vectors = point_data
        .iter()
        .find(|a| a.1 == 3)
        .map_or(String::new(), |a| format!(" Vectors=\"{}\"", a.0));
    let points = data.array(None, 3, points);
    let xml = format!(
        r#"<?xml version="1.0"?>
<VTKFile type="StructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <StructuredGrid WholeExtent="{whole_extent}">
    <FieldData>
      <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">{time}</DataArray>
    </FieldData>
    <Piece Extent="{extent}">
      <PointData{vectors}>{arrays}
      </PointData>{cells}
      <Points>
        {points}
      </Points>
    </Piece>
  </StructuredGrid>
  <AppendedData encoding="raw">
   _"#
    );
    let mut bytes = xml.into_bytes();
    bytes.extend_from_slice(&data.bytes);
    bytes.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
    bytes
}

/// Displacement and position at a parametric point (zero-padded in 2D).
fn evaluate(
    patch: &Patch,
    space: &Space,
    value: &dyn Fn(usize) -> f64,
    nodal: &dyn Fn(usize) -> f64,
    xi: [f64; 3],
) -> ([f64; 3], [f64; 3], f64) {
    let dim = patch.dim();
    let p = patch.degrees();
    let ne = patch.n_basis_extended();
    let mut spans = [0usize; 3];
    let mut values: Vec<Vec<f64>> = Vec::with_capacity(3);
    for d in 0..3 {
        if d < dim {
            let kv = patch.knot_vector(d);
            spans[d] = kv.knot_span(xi[d]).unwrap_or(p[d]);
            values.push(kv.basis_functions(spans[d], xi[d]));
        } else {
            values.push(vec![1.0]);
        }
    }
    let (mut w_sum, mut xw, mut uw, mut nw) = (0.0, [0.0; 3], [0.0; 3], 0.0);
    for j0 in 0..=p[0] {
        for j1 in 0..=p[1] {
            for j2 in 0..=p[2] {
                let idx = [
                    spans[0] + j0 - p[0],
                    spans[1] + j1 - p[1],
                    spans[2] + j2 - p[2],
                ];
                let a = linear_index(idx, ne);
                let w = patch.weights()[a] * values[0][j0] * values[1][j1] * values[2][j2];
                w_sum += w;
                let pc = patch.control_points()[a];
                let cp = patch.unique_index(a);
                nw += w * nodal(cp);
                for i in 0..3 {
                    xw[i] += w * pc[i];
                }
                for c in 0..dim {
                    if let Dof::Free(g) = space.dof(cp, c) {
                        uw[c] += w * value(g);
                    }
                }
            }
        }
    }
    (xw.map(|v| v / w_sum), uw.map(|v| v / w_sum), nw / w_sum)
}

/// A block of elements, `lo[d]..hi[d]` along each direction (`0..1` beyond the patch's
/// dimension): the share of one rank.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ElementBlock {
    pub lo: [usize; 3],
    pub hi: [usize; 3],
}

impl ElementBlock {
    /// The block that `elements` (indices of `patch`) fill; an error when they do not fill one.
    pub fn of(patch: &Patch, elements: &[usize]) -> Result<ElementBlock, String> {
        let nel = patch.n_elements_per_direction();
        let (mut lo, mut hi) = ([usize::MAX; 3], [0; 3]);
        for &e in elements {
            let idx = crate::iga::patch::multi_index(e, nel);
            for d in 0..3 {
                lo[d] = lo[d].min(idx[d]);
                hi[d] = hi[d].max(idx[d] + 1);
            }
        }
        let count: usize = (0..3).map(|d| hi[d].saturating_sub(lo[d])).product();
        if elements.is_empty() || count != elements.len() {
            return Err(format!(
                "VTK pieces: this rank's {} elements do not fill a block of the patch",
                elements.len()
            ));
        }
        Ok(ElementBlock { lo, hi })
    }

    /// The whole patch.
    pub fn whole(patch: &Patch) -> ElementBlock {
        ElementBlock {
            lo: [0; 3],
            hi: patch.n_elements_per_direction(),
        }
    }
}

/// The parameters of the sample points along direction `d`: `SAMPLES` per element, evenly within
/// each knot span (so that the sample cells of an element are its own, also where the knots are
/// graded), and the end of the last span; one point beyond the patch's dimension.
fn sample_parameters(patch: &Patch, d: usize) -> Vec<f64> {
    if d >= patch.dim() {
        return vec![0.0];
    }
    let spans = patch.knot_vector(d).elements();
    let mut xi = Vec::with_capacity(spans.len() * SAMPLES + 1);
    for span in spans {
        for s in 0..SAMPLES {
            xi.push(span.lower + (span.upper - span.lower) * s as f64 / SAMPLES as f64);
        }
    }
    if let Some(last) = spans.last() {
        // Inside the last span, where its basis is evaluated.
        xi.push(last.upper - 1e-12 * (last.upper - last.lower));
    }
    xi
}

/// The sample points of the whole patch per direction.
fn sample_counts(patch: &Patch) -> [usize; 3] {
    let nel = patch.n_elements_per_direction();
    let mut counts = [1; 3];
    for d in 0..patch.dim() {
        counts[d] = nel[d] * SAMPLES + 1;
    }
    counts
}

/// Cell fields of a piece: per element of its block (x fastest, as [`ElementBlock`] orders
/// them), `J`, the Cauchy stress (row-major 3 × 3) and the dissipation rate per unit reference
/// volume.
pub struct ElementFields<'a> {
    pub jacobian: &'a [f64],
    pub cauchy_stress: &'a [[f64; 9]],
    pub dissipation_rate: &'a [f64],
}

/// Writes the piece of the RVE over `block` at time `time` to `path`: the sample points at their
/// reference positions, point data `displacement` (from `value`, the displacement
/// unknown of a global DOF) and `contact_pressure` (`p_h = Σ_A R_A p_A` on the contact face, the
/// bottom row of points, from `pressure`, the nodal pressure of a control point; 0 elsewhere),
/// and with `fields` the cell data `J` and `cauchy_stress` (each element's value on its sample
/// cells).
#[allow(clippy::too_many_arguments)]
pub fn write_piece(
    path: &Path,
    patch: &Patch,
    space: &Space,
    value: &dyn Fn(usize) -> f64,
    pressure: &dyn Fn(usize) -> f64,
    block: &ElementBlock,
    fields: Option<&ElementFields>,
    time: f64,
) -> std::io::Result<()> {
    let dim = patch.dim();
    let counts = sample_counts(patch);
    let (lo, hi) = piece_extent(patch, block);
    let n: usize = (0..3).map(|d| hi[d] - lo[d] + 1).product();
    let (mut points, mut disp, mut contact) = (
        Vec::with_capacity(3 * n),
        Vec::with_capacity(3 * n),
        Vec::with_capacity(n),
    );
    let params = [0, 1, 2].map(|d| sample_parameters(patch, d));
    debug_assert!((0..3).all(|d| params[d].len() == counts[d]));
    for k in lo[2]..=hi[2] {
        for j in lo[1]..=hi[1] {
            for i in lo[0]..=hi[0] {
                let xi = [params[0][i], params[1][j], params[2][k]];
                let none = |_: usize| 0.0;
                let on_face: &dyn Fn(usize) -> f64 = if j == 0 { pressure } else { &none };
                let (x, u, p) = evaluate(patch, space, value, on_face, xi);
                points.extend_from_slice(&x);
                disp.extend_from_slice(&u);
                contact.push(p);
            }
        }
    }
    let mut cells: Vec<Array> = Vec::new();
    if let Some(f) = fields {
        let span = [
            block.hi[0] - block.lo[0],
            block.hi[1] - block.lo[1],
            block.hi[2] - block.lo[2],
        ];
        let sub = |d: usize| if d < dim { SAMPLES } else { 1 };
        let (mut jac, mut sigma, mut diss) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..span[2] * sub(2) {
            for j in 0..span[1] * sub(1) {
                for i in 0..span[0] * sub(0) {
                    let e = (i / sub(0)) + span[0] * ((j / sub(1)) + span[1] * (k / sub(2)));
                    jac.push(f.jacobian[e]);
                    sigma.extend_from_slice(&f.cauchy_stress[e]);
                    diss.push(f.dissipation_rate[e]);
                }
            }
        }
        cells.push(("J", 1, jac));
        cells.push(("cauchy_stress", 9, sigma));
        cells.push(("dissipation_rate", 1, diss));
    }
    let doc = structured_grid_piece(
        counts,
        lo,
        hi,
        time,
        &points,
        &[("displacement", 3, disp), ("contact_pressure", 1, contact)],
        &cells,
    );
    write_atomic(path, &doc)
}

/// The sample-point extent `lo..=hi` of an element block.
fn piece_extent(patch: &Patch, block: &ElementBlock) -> ([usize; 3], [usize; 3]) {
    let dim = patch.dim();
    let (mut lo, mut hi) = ([0; 3], [0; 3]);
    for d in 0..dim {
        lo[d] = block.lo[d] * SAMPLES;
        hi[d] = block.hi[d] * SAMPLES;
    }
    (lo, hi)
}

/// Writes the `.pvts` master of the pieces `(block, file)` of one snapshot at `time`: a
/// parallel structured grid that a VTK reader opens as one dataset.
pub fn write_master(
    path: &Path,
    patch: &Patch,
    pieces: &[(ElementBlock, String)],
    with_fields: bool,
    time: f64,
) -> std::io::Result<()> {
    let whole = extent_text([0; 3], sample_counts(patch).map(|n| n - 1));
    let mut doc = format!(
        r#"<?xml version="1.0"?>
<VTKFile type="PStructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <PStructuredGrid WholeExtent="{whole}" GhostLevel="0">
    <FieldData>
      <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">{time}</DataArray>
    </FieldData>
    <PPointData Vectors="displacement">
      <PDataArray type="Float64" Name="displacement" NumberOfComponents="3"/>
      <PDataArray type="Float64" Name="contact_pressure" NumberOfComponents="1"/>
    </PPointData>
"#
    );
    if with_fields {
        doc.push_str(
            "    <PCellData>\n      <PDataArray type=\"Float64\" Name=\"J\" NumberOfComponents=\"1\"/>\n      \
             <PDataArray type=\"Float64\" Name=\"cauchy_stress\" NumberOfComponents=\"9\"/>\n      \
             <PDataArray type=\"Float64\" Name=\"dissipation_rate\" NumberOfComponents=\"1\"/>\n    </PCellData>\n",
        );
    }
    doc.push_str("    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n    </PPoints>\n");
    for (block, file) in pieces {
        let (lo, hi) = piece_extent(patch, block);
        let _ = writeln!(
            doc,
            "    <Piece Extent=\"{}\" Source=\"{file}\"/>",
            extent_text(lo, hi)
        );
    }
    doc.push_str("  </PStructuredGrid>\n</VTKFile>\n");
    write_atomic(path, doc.as_bytes())
}

/// The rigid surface of a run as the snapshots draw it.
#[derive(Clone, Debug)]
pub struct SurfaceFrame {
    pub shape: SurfaceShape,
    /// The surface's translation down, `y = s(x − c_x, z) − drop`.
    pub drop: f64,
    /// The RVE's extent in x and (3D) z.
    pub length: f64,
    pub width: Option<f64>,
    /// Points along x and z.
    pub samples: [usize; 2],
}

/// Writes the rigid surface at sliding shift `shift` (along x) and time `time` to `path`.
pub fn write_surface(
    path: &Path,
    frame: &SurfaceFrame,
    shift: f64,
    time: f64,
) -> std::io::Result<()> {
    let nx = frame.samples[0].max(2);
    let nz = if frame.width.is_some() {
        frame.samples[1].max(2)
    } else {
        1
    };
    let mut points = Vec::with_capacity(3 * nx * nz);
    let mut height = Vec::with_capacity(nx * nz);
    for k in 0..nz {
        let z = frame.width.map_or(0.0, |w| w * k as f64 / (nz - 1) as f64);
        for i in 0..nx {
            let x = frame.length * i as f64 / (nx - 1) as f64;
            let y = frame.shape.height(x - shift, z) - frame.drop;
            points.extend_from_slice(&[x, y, z]);
            height.push(y);
        }
    }
    let doc = structured_grid_piece(
        [nx, 1, nz],
        [0; 3],
        [nx - 1, 0, nz - 1],
        time,
        &points,
        &[("height", 1, height)],
        &[],
    );
    write_atomic(path, &doc)
}

/// Writes the `.pvd` collection of `(time, part, file name)` snapshots (part 0: the rubber,
/// part 1: the rigid surface).
pub fn write_collection(path: &Path, entries: &[(f64, usize, String)]) -> std::io::Result<()> {
    let mut doc = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n",
    );
    for (t, part, file) in entries {
        let _ = writeln!(
            doc,
            "    <DataSet timestep=\"{t}\" part=\"{part}\" file=\"{file}\"/>"
        );
    }
    doc.push_str("  </Collection>\n</VTKFile>\n");
    write_atomic(path, doc.as_bytes())
}
