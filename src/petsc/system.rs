//! PETSc's side of a [`NonlinearSystem`]: the ghost gather, the insertion into `Vec`/`Mat`, and
//! the collective assembly around the system's local evaluation.
//!
//! [`SnesNewton`] is SNES as a [`NewtonSolver`]: it owns the distributed solution and the scatter
//! of the global indices the system reads, and hands the system to [`super::Snes`] through a
//! [`NonlinearProblem`] adapter for the duration of a solve. The residual is collected as
//! `(row, value)` entries and added with one `VecSetValues(ADD_VALUES)` (off-process rows go
//! through PETSc's stash); matrix blocks go straight to `MatSetValues` with fixed DOFs as `−1`,
//! which PETSc ignores. The local evaluation runs first; the collective assembly then runs on
//! every rank even after a local error, so no rank is left waiting.
//!
//! The linear solver is PETSc's choice by options. Above [`ITERATIVE_ABOVE`] unknowns, unless the
//! options name a solver, it is the scalable one of [`scalable_solver_options`] — for a system
//! with contact multipliers, above [`MULTIPLIERS_ITERATIVE_ABOVE`], the Schur-complement split of
//! [`scalable_saddle_point_options`], on the Jacobian transformed by [`super::augment`]; for the
//! mixed u/p formulation (pressures, no multipliers) the Schur split of
//! [`super::policy::scalable_mixed_options`] with the system's assembled approximation of the
//! Schur complement ([`super::schur`]); the system's named fields
//! ([`NonlinearSystem::fields`]) and near-null space reach the preconditioner in any case (a field
//! split uses them, other preconditioners ignore the fields).

use super::augment::Augmentation;
use super::nest::{FieldLayout, NestInsert};
use super::policy;
use super::schur::SchurApproximation;
use super::snes::{CallbackError, NonlinearProblem};
use super::{Comm, GhostScatter, Int, Matrix, PetscError, Result, Snes, Vector};
use crate::assembly::{
    EvalError, InsertError, MatrixInsert, NewtonSolver, NonlinearSystem, SolveReport, VectorEntries,
};
use crate::iga::Dof;
use mpi::traits::Communicator;

fn index(d: &Dof) -> Int {
    match d {
        Dof::Free(g) => *g as Int,
        Dof::Fixed => -1,
    }
}

impl MatrixInsert for Matrix {
    fn add_matrix_block(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        values: &[f64],
    ) -> std::result::Result<(), InsertError> {
        let r: Vec<Int> = rows.iter().map(index).collect();
        let c: Vec<Int> = cols.iter().map(index).collect();
        self.add_values(&r, &c, values).map_err(|e| InsertError {
            row: rows.iter().find_map(|d| d.free()).unwrap_or(0),
            column: cols.iter().find_map(|d| d.free()).unwrap_or(0),
            reason: e.to_string(),
        })
    }
}

/// Records the coordinate sequence of the blocks inserted into it (fixed DOFs as `−1`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CooPattern {
    pub rows: Vec<Int>,
    pub cols: Vec<Int>,
}

impl MatrixInsert for CooPattern {
    fn add_matrix_block(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        _: &[f64],
    ) -> std::result::Result<(), InsertError> {
        for r in rows {
            for c in cols {
                self.rows.push(index(r));
                self.cols.push(index(c));
            }
        }
        Ok(())
    }
}

/// Counts the entries of the blocks inserted into it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct CooCount(usize);

impl MatrixInsert for CooCount {
    fn add_matrix_block(
        &mut self,
        rows: &[Dof],
        cols: &[Dof],
        _: &[f64],
    ) -> std::result::Result<(), InsertError> {
        self.0 += rows.len() * cols.len();
        Ok(())
    }
}

use super::policy::COO_MAX_ENTRIES;

/// Collects the values of inserted blocks in insertion order (the sequence of a [`CooPattern`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CooValues(pub Vec<f64>);

impl MatrixInsert for CooValues {
    fn add_matrix_block(
        &mut self,
        _: &[Dof],
        _: &[Dof],
        values: &[f64],
    ) -> std::result::Result<(), InsertError> {
        self.0.extend_from_slice(values);
        Ok(())
    }
}

impl From<EvalError> for CallbackError {
    fn from(e: EvalError) -> Self {
        match e {
            EvalError::Domain(m) => CallbackError::Domain(m),
            EvalError::Failure(m) => CallbackError::Failure(m),
        }
    }
}

fn failure(e: PetscError) -> CallbackError {
    CallbackError::Failure(e.to_string())
}

/// A borrowed system with the scatter of the values it reads, as SNES calls it back.
struct Callbacks<'s> {
    system: &'s mut dyn NonlinearSystem,
    scatter: &'s mut GhostScatter,
    coo: Option<CooLayout>,
    /// The field layout of a blocked (nest) Jacobian.
    nest: Option<&'s FieldLayout>,
    /// The augmented-Lagrangian transformation of a saddle-point Jacobian.
    augmentation: Option<&'s mut Augmentation>,
    /// The Schur-complement approximation re-assembled with every Jacobian.
    schur: Option<&'s mut SchurApproximation>,
}

/// The declared COO sequence: `prefix` explicit zeros (the full preallocated pattern, so that the
/// non-zero structure never depends on which contact terms are active) followed by the `entries`
/// of the system's insertion sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct CooLayout {
    prefix: usize,
    entries: usize,
}

impl NonlinearProblem for Callbacks<'_> {
    fn residual(&mut self, x: &Vector, f: &mut Vector) -> std::result::Result<(), CallbackError> {
        let u = self.scatter.gather(x).map_err(failure)?.to_vec();
        let mut entries = VectorEntries::default();
        let local = self.system.residual(&u, &mut entries);
        f.set_all(0.0).map_err(failure)?;
        if local.is_ok() {
            let (idx, vals): (Vec<Int>, Vec<f64>) =
                entries.0.iter().map(|&(g, v)| (g as Int, v)).unzip();
            f.set_values(&idx, &vals, true).map_err(failure)?;
        }
        f.assemble().map_err(failure)?;
        local.map_err(CallbackError::from)
    }

    fn jacobian(&mut self, x: &Vector, jac: &mut Matrix) -> std::result::Result<(), CallbackError> {
        let u = self.scatter.gather(x).map_err(failure)?.to_vec();
        if let Some(fields) = self.nest {
            jac.zero_entries().map_err(failure)?;
            let local = match NestInsert::new(jac, fields) {
                Ok(mut blocks) => self.system.jacobian(&u, &mut blocks),
                Err(e) => Err(EvalError::Failure(e.to_string())),
            };
            jac.assemble().map_err(failure)?;
            // Collective: on every rank, also after a local error.
            if let Some(augmentation) = self.augmentation.as_deref_mut() {
                augmentation.transform_matrix().map_err(failure)?;
            }
            // Collective as well; a local error of the Jacobian comes first.
            if let Some(schur) = self.schur.as_deref_mut() {
                let approximation = schur
                    .update(&mut *self.system, fields, jac)
                    .map_err(failure)?;
                local.map_err(CallbackError::from)?;
                return approximation.map_err(CallbackError::from);
            }
            return local.map_err(CallbackError::from);
        }
        let Some(layout) = self.coo else {
            jac.zero_entries().map_err(failure)?;
            let local = self.system.jacobian(&u, jac);
            jac.assemble().map_err(failure)?;
            return local.map_err(CallbackError::from);
        };
        let total = layout.prefix + layout.entries;
        let mut values = CooValues(Vec::with_capacity(total));
        values.0.resize(layout.prefix, 0.0);
        let mut local = self.system.jacobian(&u, &mut values);
        if local.is_ok() && values.0.len() != total {
            local = Err(EvalError::Failure(format!(
                "the Jacobian inserted {} entries where its declared sequence has {}",
                values.0.len() - layout.prefix,
                layout.entries
            )));
        }
        if local.is_err() {
            values.0.clear();
            values.0.resize(total, 0.0);
        }
        // Collective: every rank sets its values, also after a local error.
        jac.set_values_coo(&values.0).map_err(failure)?;
        jac.assemble().map_err(failure)?;
        local.map_err(CallbackError::from)
    }
}

/// Prints (on the first rank) the storage of the assembled Jacobian (`-matrix_memory`): PETSc's AIJ
/// format keeps a value and a column index per non-zero (8 + 4 bytes) and about five integers per
/// row (row offsets, lengths, diagonal positions).
fn report_matrix_memory(jacobian: &Matrix, nest: Option<&FieldLayout>, n: usize) -> Result<()> {
    let nz = match nest {
        Some(fields) => super::nest::nest_nonzeros(jacobian, fields.fields())?,
        None => jacobian.nonzeros()?,
    };
    let bytes = 12.0 * nz as f64 + 20.0 * n as f64;
    if crate::petsc::communicator().rank() == 0 {
        println!(
            "Jacobian memory: {bytes:.0} bytes, {:.1} bytes per DOF ({nz} non-zeros, {:.1} per row)",
            bytes / n.max(1) as f64,
            nz as f64 / n.max(1) as f64
        );
    }
    Ok(())
}

/// PETSc SNES as the [`NewtonSolver`] of one [`NonlinearSystem`]: it owns the distributed solution
/// `x`, a saved copy, and the scatter of the values the system reads.
///
/// The Jacobian is filled by coordinate (COO) insertion: the system's insertion sequence is
/// recorded once, at the zero state, and declared to PETSc (`MatSetPreallocationCOO`); each
/// evaluation then hands over its values in that sequence (`MatSetValuesCOO`), which sums them
/// into place without searching column positions (about 2× faster for 3D p = 2 elements, at about
/// 24 bytes per inserted entry). Sequences longer than 5·10⁷ entries, the option
/// `-jacobian_setvalues`, or a recording evaluation that fails on any rank fill the Jacobian by
/// `MatSetValues` instead.
pub struct SnesNewton {
    coo: Option<CooLayout>,
    snes: Snes,
    x: Vector,
    saved: Vector,
    scatter: GhostScatter,
    /// All unknowns on rank 0, created on first use.
    root_gather: Option<GhostScatter>,
    /// The field layout of a Jacobian blocked by fields (the scalable path's field split).
    nest: Option<FieldLayout>,
    /// The saddle-point split's transformation of the Jacobian ([`super::augment`]).
    augmentation: Option<Box<Augmentation>>,
    /// The assembled Schur-complement preconditioner of the mixed u/p split ([`super::schur`]).
    schur: Option<SchurApproximation>,
}

impl SnesNewton {
    /// SNES on `comm` for `system`, with the preallocated Jacobian pattern of its owned rows
    /// (`owned_start` is the first owned row; rows are global column lists).
    pub fn new(
        comm: Comm,
        system: &mut dyn NonlinearSystem,
        owned_start: usize,
        pattern: &[Vec<usize>],
        tolerances: (f64, f64, usize),
    ) -> Result<SnesNewton> {
        let n = system.n_unknowns();
        let mut fields = system.fields();
        super::split::check_fields(&fields, owned_start..owned_start + pattern.len())
            .map_err(|e| PetscError::new(-1, &e))?;
        let multipliers = fields.iter().any(|f| f.name == "multiplier");
        let pressure = fields.iter().any(|f| f.name == "pressure");
        let mut schur_split = false;
        let mut schur_user = false;
        let scalable = if pressure {
            // The mixed u/p saddle point: the Schur split with the system's approximation of
            // the Schur complement (not with contact multipliers as well).
            match super::split::saddle_point_fields(&fields) {
                Some(split)
                    if !multipliers
                        && system.has_schur_approximation()
                        && policy::scalable_defaults(
                            n,
                            policy::ITERATIVE_ABOVE,
                            &policy::scalable_mixed_options(),
                        )? =>
                {
                    fields = split;
                    schur_user = true;
                    true
                }
                _ => false,
            }
        } else if multipliers {
            // Contact multipliers: the Schur split between the displacement and the rest.
            match super::split::saddle_point_fields(&fields) {
                Some(split)
                    if policy::scalable_defaults(
                        n,
                        policy::MULTIPLIERS_ITERATIVE_ABOVE,
                        &policy::scalable_saddle_point_options(),
                    )? =>
                {
                    fields = split;
                    schur_split = true;
                    true
                }
                _ => false,
            }
        } else {
            let options = policy::scalable_solver_options(!fields.is_empty());
            policy::scalable_defaults(n, policy::ITERATIVE_ABOVE, options)?
        };
        if !scalable {
            policy::direct_defaults(multipliers)?;
        }
        let x = Vector::mpi(comm, Some(pattern.len()), Some(n))?;
        // A field split over the system's fields (the scalable path's, or one the options chose)
        // works on the blocks of a nest, without copies of them.
        let field_split =
            scalable || super::string_option("-pc_type")?.as_deref() == Some("fieldsplit");
        let blocked = field_split && fields.len() > 1 && !super::has_option("-jacobian_aij")?;
        let new_snes = |jac: Matrix| -> Result<Snes> {
            let mut snes = Snes::new(comm, &x, jac, None)?;
            let (atol, rtol, max_it) = tolerances;
            snes.set_tolerances(atol, rtol, max_it)?;
            Ok(snes)
        };
        let (mut snes, coo, nest, sets) = if blocked {
            let layout = FieldLayout::new(&fields, owned_start..owned_start + pattern.len(), n)?;
            let (jac, sets) =
                super::nest::nest_with_pattern(comm, &fields, &layout, owned_start, pattern)?;
            (new_snes(jac)?, None, Some(layout), Some(sets))
        } else {
            let pattern: Vec<Vec<Int>> = pattern
                .iter()
                .map(|r| r.iter().map(|&c| c as Int).collect())
                .collect();
            let mut snes = new_snes(Matrix::aij_with_pattern(comm, owned_start, &pattern)?)?;
            let coo = Self::declare_coo(&mut snes, system, owned_start, &pattern)?;
            (snes, coo, None, None)
        };
        // The near-null space for algebraic multigrid (unused by direct solvers).
        let null_space = system.near_null_space();
        let modes = null_space
            .iter()
            .map(|m| {
                let mut v = x.duplicate()?;
                v.write()?.copy_from_slice(m);
                Ok(v)
            })
            .collect::<Result<Vec<Vector>>>()?;
        if !modes.is_empty() {
            snes.jacobian_mut().set_near_null_space(comm, modes)?;
        }
        if !fields.is_empty() {
            super::split::define_fields(
                snes.pc()?,
                comm,
                &fields,
                sets.as_deref(),
                &null_space,
                owned_start,
            )?;
        }
        // The assembled Schur-complement approximation, unless the options chose another one.
        let schur = match &nest {
            Some(_)
                if schur_user
                    && super::string_option("-pc_fieldsplit_schur_precondition")?.as_deref()
                        == Some("user") =>
            {
                Some(SchurApproximation::new(snes.jacobian(), snes.pc()?)?)
            }
            _ => None,
        };
        let augmentation = match sets {
            Some(sets) if schur_split => {
                Augmentation::new(comm, snes.jacobian(), sets, snes.ksp()?)?
            }
            _ => None,
        };
        if super::has_option("-matrix_memory")? {
            report_matrix_memory(snes.jacobian(), nest.as_ref(), n)?;
        }
        let indices: Vec<Int> = system.read_indices().iter().map(|&g| g as Int).collect();
        let scatter = GhostScatter::new(&x, &indices)?;
        let saved = x.duplicate()?;
        Ok(SnesNewton {
            coo,
            snes,
            x,
            saved,
            scatter,
            root_gather: None,
            nest,
            augmentation,
            schur,
        })
    }

    /// Records the system's insertion sequence at the zero state and declares it, after the full
    /// pattern as explicit zeros; `None` (fill by `MatSetValues`) if the recording fails on any rank.
    fn declare_coo(
        snes: &mut Snes,
        system: &mut dyn NonlinearSystem,
        owned_start: usize,
        pattern: &[Vec<Int>],
    ) -> Result<Option<CooLayout>> {
        use mpi::collective::SystemOperation;
        use mpi::traits::CommunicatorCollectives;
        // The declared sequence costs about 24 bytes per entry inside PETSc (and 8 per evaluation
        // for the values): beyond COO_MAX_ENTRIES, or with -jacobian_setvalues, the Jacobian is
        // filled by MatSetValues, which needs no memory beyond the matrix.
        let zero = vec![0.0; system.read_indices().len()];
        let mut count = CooCount::default();
        let counted = system.jacobian(&zero, &mut count).is_ok();
        let prefix: usize = pattern.iter().map(|r| r.len()).sum();
        let wanted = counted
            && prefix + count.0 <= COO_MAX_ENTRIES
            && !super::has_option("-jacobian_setvalues")?;
        let mut all_wanted = 0i32;
        crate::petsc::communicator().all_reduce_into(
            &(wanted as i32),
            &mut all_wanted,
            SystemOperation::min(),
        );
        if all_wanted == 0 {
            return Ok(None);
        }
        let mut sequence = CooPattern::default();
        for (i, cols) in pattern.iter().enumerate() {
            for &c in cols {
                sequence.rows.push((owned_start + i) as Int);
                sequence.cols.push(c);
            }
        }
        let local_ok = system.jacobian(&zero, &mut sequence).is_ok() as i32;
        let mut all_ok = 0i32;
        crate::petsc::communicator().all_reduce_into(
            &local_ok,
            &mut all_ok,
            SystemOperation::min(),
        );
        if all_ok == 0 {
            return Ok(None);
        }
        snes.jacobian_mut()
            .set_preallocation_coo(&sequence.rows, &sequence.cols)?;
        Ok(Some(CooLayout {
            prefix,
            entries: sequence.rows.len() - prefix,
        }))
    }

    /// The distributed solution.
    pub fn solution(&self) -> &Vector {
        &self.x
    }
}

fn text(e: PetscError) -> String {
    e.to_string()
}

impl NewtonSolver for SnesNewton {
    fn solve(
        &mut self,
        system: &mut dyn NonlinearSystem,
    ) -> std::result::Result<SolveReport, String> {
        let mut callbacks = Callbacks {
            system,
            scatter: &mut self.scatter,
            coo: self.coo,
            nest: self.nest.as_ref(),
            augmentation: self.augmentation.as_deref_mut(),
            schur: self.schur.as_mut(),
        };
        let info = self.snes.solve(&mut callbacks, &mut self.x).map_err(text)?;
        Ok(SolveReport {
            converged: info.converged(),
            iterations: info.iterations,
            linear_iterations: info.linear_iterations,
            reason: info.reason_name().to_string(),
            final_residual: info.final_residual(),
            domain_error: info.domain_error,
        })
    }

    fn set_stall_rule(
        &mut self,
        rule: Option<crate::assembly::StallRule>,
    ) -> std::result::Result<(), String> {
        self.snes
            .set_stall_rule(rule.map(|r| (r.step, r.iterations)));
        Ok(())
    }

    fn set_line_search(
        &mut self,
        kind: crate::assembly::LineSearch,
    ) -> std::result::Result<(), String> {
        if super::has_option("-snes_linesearch_type").map_err(text)? {
            return Ok(());
        }
        self.snes
            .set_line_search_type(match kind {
                crate::assembly::LineSearch::Backtracking => "bt",
                crate::assembly::LineSearch::Secant => "l2",
            })
            .map_err(text)
    }

    fn read_values(&mut self, _: &dyn NonlinearSystem) -> std::result::Result<Vec<f64>, String> {
        Ok(self.scatter.gather(&self.x).map_err(text)?.to_vec())
    }

    fn set_owned(&mut self, values: &[f64]) -> std::result::Result<(), String> {
        let mut w = self.x.write().map_err(text)?;
        if w.len() != values.len() {
            return Err(format!(
                "{} values for {} owned unknowns",
                values.len(),
                w.len()
            ));
        }
        w.copy_from_slice(values);
        Ok(())
    }

    fn owned_values(&mut self) -> std::result::Result<Vec<f64>, String> {
        Ok(self.x.read().map_err(text)?.to_vec())
    }

    fn save(&mut self) -> std::result::Result<(), String> {
        self.x.copy_to(&mut self.saved).map_err(text)
    }

    fn restore(&mut self) -> std::result::Result<(), String> {
        self.saved.copy_to(&mut self.x).map_err(text)
    }

    fn sum_over_ranks(&self, local: [f64; 3]) -> [f64; 3] {
        use mpi::collective::SystemOperation;
        use mpi::traits::CommunicatorCollectives;
        let mut total = [0.0; 3];
        crate::petsc::communicator().all_reduce_into(
            &local[..],
            &mut total[..],
            SystemOperation::sum(),
        );
        total
    }

    fn gather_on_root(&mut self) -> std::result::Result<Option<Vec<f64>>, String> {
        if self.root_gather.is_none() {
            let n = self.x.len().map_err(text)?;
            let rank = crate::petsc::communicator().rank();
            let all: Vec<Int> = if rank == 0 {
                (0..n as Int).collect()
            } else {
                Vec::new()
            };
            self.root_gather = Some(GhostScatter::new(&self.x, &all).map_err(text)?);
        }
        let gather = self.root_gather.as_mut().expect("created above");
        let u = gather.gather(&self.x).map_err(text)?.to_vec();
        let rank = crate::petsc::communicator().rank();
        Ok((rank == 0).then_some(u))
    }
}
