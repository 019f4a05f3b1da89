//! The discretized RVE: NURBS patch, DOF space with the periodic wrap and the top plate.
//!
//! The rubber occupies `[0, L] × [0, H]` (× `[0, W]` in 3D) in the reference configuration,
//! periodic in x (and z). The top face is a rigid plate: its horizontal displacement is fixed (it
//! holds the RVE while the surface slides) and its vertical displacement is one tied DOF that
//! carries the external force `−p(t)·A_top`.

use std::ops::Range;

use super::spec::{RveSpec, SpecError};
use crate::iga::{Patch, PressureSpace, ProcessGrid, Side, Space};
use crate::mechanics::Locking;

/// The discretized RVE.
pub struct Rve {
    pub dim: usize,
    pub patch: Patch,
    pub space: Space,
    /// Global index of the plate's vertical DOF.
    pub plate_dof: usize,
    /// Area of the top face (length in 2D: forces are per unit depth).
    pub top_area: f64,
    /// The grid of ranks the DOFs are numbered for.
    pub grid: ProcessGrid,
    /// The pressure space of `locking = "mixed"` (the sub-grid pair, [`PressureSpace::sub_grid`];
    /// `None` otherwise).
    pub pressure: Option<PressureSpace>,
}

fn err(what: &str) -> impl Fn(&dyn std::fmt::Display) -> SpecError + '_ {
    move |e| SpecError(format!("{what}: {e}"))
}

impl Rve {
    /// Builds the patch and space of a resolved RVE (periodic x/z, plate on top) for one rank.
    pub fn new(spec: &RveSpec) -> Result<Rve, SpecError> {
        Rve::partitioned(spec, 1)
    }

    /// Builds the RVE for `ranks` ranks: the elements and control points are split by a grid of
    /// parts in x and z ([`ProcessGrid::for_patch`]: x-slabs in 2D and for two ranks, blocks in x
    /// and z for more ranks in 3D; steady sliding in 3D: z-slabs, [`ProcessGrid::whole_along_x`],
    /// so that the material lines along x do not cross ranks), and the DOFs are numbered part by part, so that each rank owns
    /// one contiguous range and couples only to the neighbouring parts. One rank gives the
    /// numbering of [`Space`] unchanged.
    pub fn partitioned(spec: &RveSpec, ranks: usize) -> Result<Rve, SpecError> {
        let dim = spec.dim;
        let patch = if dim == 2 {
            Patch::rectangle_graded(
                spec.length,
                spec.height,
                spec.degree,
                [spec.elements[0], spec.elements[1]],
                [&spec.lateral_grading[0], &spec.grading],
                true,
            )
        } else {
            Patch::cuboid_graded(
                [
                    spec.length,
                    spec.height,
                    spec.width.unwrap_or(spec.wavelength),
                ],
                spec.degree,
                [spec.elements[0], spec.elements[1], spec.elements[2]],
                [
                    &spec.lateral_grading[0],
                    &spec.grading,
                    &spec.lateral_grading[1],
                ],
                true,
            )
        }
        .map_err(|e| err("discretization")(&e))?;

        let space_err = err("space");
        let mut builder = Space::builder(&patch, dim).map_err(|e| space_err(&e))?;
        builder.fix_side(Side::Top, 0).map_err(|e| space_err(&e))?;
        if dim == 3 {
            builder.fix_side(Side::Top, 2).map_err(|e| space_err(&e))?;
        }
        builder.tie_side(Side::Top, 1).map_err(|e| space_err(&e))?;
        // Steady sliding keeps each material line (a row of elements along x) on one rank.
        let steady = spec.load.method == super::spec::LoadMethod::Steady;
        let grid = match ProcessGrid::whole_along_x(&patch, ranks).filter(|_| steady) {
            Some(grid) => grid,
            None => ProcessGrid::for_patch(&patch, ranks).map_err(|e| space_err(&e))?,
        };
        let space = builder
            .build_in_parts(
                &|cp| patch.grid_part_of_control_point(&grid, cp),
                grid.n_parts(),
            )
            .map_err(|e| space_err(&e))?;
        let top_cp = patch
            .side_control_points(Side::Top)
            .map_err(|e| space_err(&e))?[0];
        let plate_dof = space
            .dof(top_cp, 1)
            .free()
            .ok_or_else(|| SpecError("the plate DOF is not free".into()))?;
        let pressure = match spec.locking {
            Locking::Mixed => Some(PressureSpace::sub_grid(&patch).map_err(|e| {
                SpecError(format!(
                    "discretization.locking = \"mixed\": the pressure mesh (every other knot of \
                     the displacement mesh, degree {}) needs at least {} elements per periodic \
                     direction: {e}",
                    spec.degree,
                    2 * (spec.degree + 1)
                ))
            })?),
            Locking::None | Locking::FBar => None,
        };
        Ok(Rve {
            dim,
            patch,
            space,
            plate_dof,
            top_area: spec.top_area,
            grid,
            pressure,
        })
    }

    pub fn n_dofs(&self) -> usize {
        self.space.n_free()
    }

    /// The contiguous DOF ranges of `ranks` ranks: the parts of the grid the RVE was built for,
    /// otherwise balanced ranges of the numbering (slabs of control points along x).
    pub fn ownership_ranges(&self, ranks: usize) -> Result<Vec<Range<usize>>, SpecError> {
        self.space
            .ownership_ranges(ranks)
            .map_err(|e| err("partition")(&e))
    }

    /// The volume elements each of `ranks` ranks assembles: the grid's parts for the number of
    /// ranks the RVE was built for, otherwise x-slabs ([`Patch::element_partition`]). Every
    /// element belongs to exactly one rank.
    pub fn element_partition(&self, ranks: usize) -> Result<Vec<Vec<usize>>, SpecError> {
        if ranks == self.grid.n_parts() {
            return Ok((0..ranks)
                .map(|r| self.patch.grid_elements(&self.grid, r))
                .collect());
        }
        Ok(self
            .patch
            .element_partition(ranks)
            .map_err(|e| err("partition")(&e))?
            .into_iter()
            .map(|r| r.collect())
            .collect())
    }
}
