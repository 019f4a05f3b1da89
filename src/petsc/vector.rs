//! RAII PETSc vectors and ghost-value scatters.

use std::ops::{Deref, DerefMut, Range};

use super::error::{check, Result};
use super::{sys, Comm, Int};

/// An owned PETSc `Vec` (destroyed on drop), or a borrowed one inside a SNES callback.
pub struct Vector {
    raw: sys::Vec,
    owned: bool,
}

impl Vector {
    /// A distributed vector with `local` entries on this rank (`None`: let PETSc decide from `global`).
    pub fn mpi(comm: Comm, local: Option<usize>, global: Option<usize>) -> Result<Vector> {
        let mut raw: sys::Vec = std::ptr::null_mut();
        let local = local.map_or(-1, |n| n as Int);
        let global = global.map_or(-1, |n| n as Int);
        unsafe { check(sys::VecCreateMPI(comm.raw(), local, global, &mut raw))? };
        Ok(Vector { raw, owned: true })
    }

    /// A sequential vector of length `n` on `MPI_COMM_SELF`.
    pub fn seq(n: usize) -> Result<Vector> {
        let mut raw: sys::Vec = std::ptr::null_mut();
        unsafe {
            check(sys::VecCreateSeq(
                Comm::self_comm().raw(),
                n as Int,
                &mut raw,
            ))?
        };
        Ok(Vector { raw, owned: true })
    }

    /// Takes ownership of a vector created by PETSc.
    pub(crate) fn from_raw(raw: sys::Vec) -> Vector {
        Vector { raw, owned: true }
    }

    /// A non-owning view of a vector PETSc passes to a callback.
    pub(crate) fn borrowed(raw: sys::Vec) -> Vector {
        Vector { raw, owned: false }
    }

    pub(crate) fn raw(&self) -> sys::Vec {
        self.raw
    }

    /// A new vector with the same layout (entries not copied).
    pub fn duplicate(&self) -> Result<Vector> {
        let mut raw: sys::Vec = std::ptr::null_mut();
        unsafe { check(sys::VecDuplicate(self.raw, &mut raw))? };
        Ok(Vector { raw, owned: true })
    }

    /// Copies the entries of `self` into `other` (same layout).
    pub fn copy_to(&self, other: &mut Vector) -> Result<()> {
        unsafe { check(sys::VecCopy(self.raw, other.raw)) }
    }

    /// The global dot product `self · other`.
    pub fn dot(&self, other: &Vector) -> Result<f64> {
        let mut d = 0.0;
        unsafe { check(sys::VecDot(self.raw, other.raw, &mut d))? };
        Ok(d)
    }

    /// `self ← alpha·self`.
    pub fn scale(&mut self, alpha: f64) -> Result<()> {
        unsafe { check(sys::VecScale(self.raw, alpha)) }
    }

    /// Sets every entry to `value`.
    pub fn set_all(&mut self, value: f64) -> Result<()> {
        unsafe { check(sys::VecSet(self.raw, value)) }
    }

    /// `self += alpha * x`.
    pub fn axpy(&mut self, alpha: f64, x: &Vector) -> Result<()> {
        unsafe { check(sys::VecAXPY(self.raw, alpha, x.raw)) }
    }

    /// Adds (or inserts) entries by global index; call [`Vector::assemble`] afterwards.
    pub fn set_values(&mut self, indices: &[Int], values: &[f64], add: bool) -> Result<()> {
        assert_eq!(
            indices.len(),
            values.len(),
            "indices and values differ in length"
        );
        let mode = if add {
            sys::InsertMode_ADD_VALUES
        } else {
            sys::InsertMode_INSERT_VALUES
        };
        unsafe {
            check(sys::VecSetValues(
                self.raw,
                indices.len() as Int,
                indices.as_ptr(),
                values.as_ptr(),
                mode,
            ))
        }
    }

    /// Communicates off-rank entries set with [`Vector::set_values`].
    pub fn assemble(&mut self) -> Result<()> {
        unsafe {
            check(sys::VecAssemblyBegin(self.raw))?;
            check(sys::VecAssemblyEnd(self.raw))
        }
    }

    /// Global length.
    pub fn len(&self) -> Result<usize> {
        let mut n: Int = 0;
        unsafe { check(sys::VecGetSize(self.raw, &mut n))? };
        Ok(n as usize)
    }

    /// Whether the vector has no entries.
    pub fn is_empty(&self) -> Result<bool> {
        Ok(self.len()? == 0)
    }

    /// Global index range owned by this rank.
    pub fn ownership_range(&self) -> Result<Range<usize>> {
        let (mut lo, mut hi): (Int, Int) = (0, 0);
        unsafe { check(sys::VecGetOwnershipRange(self.raw, &mut lo, &mut hi))? };
        Ok(lo as usize..hi as usize)
    }

    /// Euclidean norm over all ranks.
    pub fn norm2(&self) -> Result<f64> {
        let mut n = 0.0;
        unsafe { check(sys::VecNorm(self.raw, sys::NormType_NORM_2, &mut n))? };
        Ok(n)
    }

    /// Read access to the locally owned entries.
    pub fn read(&self) -> Result<ReadArray<'_>> {
        let mut ptr: *const f64 = std::ptr::null();
        unsafe { check(sys::VecGetArrayRead(self.raw, &mut ptr))? };
        let len = self.local_len()?;
        Ok(ReadArray {
            vec: self,
            ptr,
            len,
        })
    }

    /// Write access to the locally owned entries.
    pub fn write(&mut self) -> Result<WriteArray<'_>> {
        let mut ptr: *mut f64 = std::ptr::null_mut();
        let len = self.local_len()?;
        unsafe { check(sys::VecGetArray(self.raw, &mut ptr))? };
        Ok(WriteArray {
            vec: self,
            ptr,
            len,
        })
    }

    fn local_len(&self) -> Result<usize> {
        let mut n: Int = 0;
        unsafe { check(sys::VecGetLocalSize(self.raw, &mut n))? };
        Ok(n as usize)
    }
}

impl Drop for Vector {
    fn drop(&mut self) {
        if self.owned && !self.raw.is_null() {
            unsafe {
                sys::VecDestroy(&mut self.raw);
            }
        }
    }
}

/// Locally owned entries of a [`Vector`], read-only; restored on drop.
pub struct ReadArray<'a> {
    vec: &'a Vector,
    ptr: *const f64,
    len: usize,
}

impl Deref for ReadArray<'_> {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        if self.len == 0 {
            return &[];
        }
        unsafe { std::slice::from_raw_parts(self.ptr, self.len) }
    }
}

impl Drop for ReadArray<'_> {
    fn drop(&mut self) {
        unsafe {
            sys::VecRestoreArrayRead(self.vec.raw, &mut self.ptr);
        }
    }
}

/// Locally owned entries of a [`Vector`], writable; restored on drop.
pub struct WriteArray<'a> {
    vec: &'a mut Vector,
    ptr: *mut f64,
    len: usize,
}

impl Deref for WriteArray<'_> {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        if self.len == 0 {
            return &[];
        }
        unsafe { std::slice::from_raw_parts(self.ptr, self.len) }
    }
}

impl DerefMut for WriteArray<'_> {
    fn deref_mut(&mut self) -> &mut [f64] {
        if self.len == 0 {
            return &mut [];
        }
        unsafe { std::slice::from_raw_parts_mut(self.ptr, self.len) }
    }
}

impl Drop for WriteArray<'_> {
    fn drop(&mut self) {
        unsafe {
            sys::VecRestoreArray(self.vec.raw, &mut self.ptr);
        }
    }
}

/// Gathers chosen global entries of a distributed vector into a local sequential vector
/// (the ghost values an element loop on this rank needs).
pub struct GhostScatter {
    scatter: sys::VecScatter,
    local: Vector,
}

impl GhostScatter {
    /// Prepares a scatter of `indices` (global, any rank) of vectors laid out like `template`.
    pub fn new(template: &Vector, indices: &[Int]) -> Result<GhostScatter> {
        let local = Vector::seq(indices.len())?;
        let mut is: sys::IS = std::ptr::null_mut();
        let mut scatter: sys::VecScatter = std::ptr::null_mut();
        unsafe {
            check(sys::ISCreateGeneral(
                Comm::self_comm().raw(),
                indices.len() as Int,
                indices.as_ptr(),
                sys::PetscCopyMode_PETSC_COPY_VALUES,
                &mut is,
            ))?;
            let created = check(sys::VecScatterCreate(
                template.raw(),
                is,
                local.raw(),
                std::ptr::null_mut(),
                &mut scatter,
            ));
            sys::ISDestroy(&mut is);
            created?;
        }
        Ok(GhostScatter { scatter, local })
    }

    /// Scatters the current entries of `global` and returns them in the order of `indices`.
    pub fn gather(&mut self, global: &Vector) -> Result<ReadArray<'_>> {
        unsafe {
            check(sys::VecScatterBegin(
                self.scatter,
                global.raw(),
                self.local.raw(),
                sys::InsertMode_INSERT_VALUES,
                sys::ScatterMode_SCATTER_FORWARD,
            ))?;
            check(sys::VecScatterEnd(
                self.scatter,
                global.raw(),
                self.local.raw(),
                sys::InsertMode_INSERT_VALUES,
                sys::ScatterMode_SCATTER_FORWARD,
            ))?;
        }
        self.local.read()
    }
}

impl Drop for GhostScatter {
    fn drop(&mut self) {
        unsafe {
            sys::VecScatterDestroy(&mut self.scatter);
        }
    }
}
