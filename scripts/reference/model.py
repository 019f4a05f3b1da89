"""The RVE (plane strain, or the 3D box) as a dolfinx 0.5 / dolfinx_mpc 0.5 problem: mesh, Lagrange
space, rubber law, contact, boundary conditions and a Newton solver.

**Kinematics** (plane strain, ``geometry.dim = 2``). Displacement ``u`` in vector Lagrange Q1/Q2
(quadrilaterals) or P1/P2 (triangles) on the gmsh mesh of ``rve2d.py``; ``F = I + ∇u``
padded to 3×3 with ``F₃₃ = 1``; ``C = FᵀF``, ``J = det F``, ``I₁ = tr C``.

**Kinematics** (3D, ``geometry.dim = 3``). The box [0, L] x [0, H] x [0, W], ``W =
width_periods·λ``, meshed by ``rve3d.py`` (hexahedra, or tetrahedra, graded toward the
contact face as in 2D; ``elements_width`` elements along z); ``u`` in vector Lagrange Q1/Q2 or
P1/P2 with three components, ``F = I + ∇u`` the full 3×3 gradient, the same law and potential.

**Rubber** (the law of ``src/material/viscoelastic.rs``; Simo 1987, Holzapfel §6.10). Per step,
at fixed old history ``(Q_iⁿ, S_isoⁿ)``, with ``β_i = G_i/G∞``, ``e_i = exp(−Δt/(2τ_i))``,
``δ = Σ β_i e_i`` and ``H = Σ e_i (e_i Q_iⁿ − β_i S_isoⁿ)``, the incremental potential is

    W(C) = K/4 (J² − 1 − 2 ln J) + (1 + δ) G∞/2 (J^{-2/3} I₁ − 3) + ½ H:(C − I),

so that ``S = 2∂W/∂C = K/2 (J² − 1) C⁻¹ + (1 + δ) S_iso + H`` with
``S_iso = G∞ J^{-2/3} (I − I₁/3 C⁻¹)``. The internal virtual work is the Gateaux derivative of
``∫ W dX`` (UFL ``derivative``), its tangent the second derivative. After a converged step

    Q_iⁿ⁺¹ = e_i (e_i Q_iⁿ − β_i S_isoⁿ) + β_i e_i S_isoⁿ⁺¹,      S_isoⁿ⁺¹ = S_iso(Cⁿ⁺¹),

evaluated at the quadrature points by ``dolfinx.fem.Expression.eval`` and written into
quadrature-element functions (in-plane components ``[11, 22, 12]``; the out-of-plane ones never
enter the in-plane residual because ``C₃₃ ≡ 1`` and ``F₁₃ = F₂₃ = 0``; in 3D the six components
``[11, 22, 33, 12, 13, 23]``). ``Δt = 0`` is the glassy
response (modulus G0 = G∞ + Σ G_i). A Neo-Hookean scene is the case without branches. The scene's
``locking = "fbar"`` is not reproduced: near-incompressibility is handled by the element order
(order 2 recommended; order 1 locks for K/G∞ ≫ 1).

**Contact** (frictionless, pointwise at the face quadrature points of the reference bottom
``Y = 0``). The rigid surface moved by ``c`` along x is ``y = s(x − c)`` with
``s(ξ) = Σ_j h_j cos(2π n_j ξ/λ + φ_j) − Σ_j |h_j|`` (so the crests touch ``y = 0``). At the current
position ``x = X + u`` of a face point:

    g = (x_y − s(x_x − c)) / √(1 + s'²),     n = (−s', 1)/√(1 + s'²),     p = ε ⟨−g⟩,

with ``ε = penalty·G∞/λ`` (the resolved scene's ``penalty_stiffness``), ``⟨·⟩`` the Macaulay bracket (``ufl.conditional``) and ``s'`` taken at
``x_x − c``. In 3D the surface is ``y = s(x − c, z)`` (sliding along x), with ``s(ξ, z) = s(ξ)``
for ``sinusoid``, ``sum`` and ``ridges`` (``h cos 2πξ/λ``) and ``s(ξ, z) = h cos(2πξ/λ) cos(2πz/λ)
− h`` for ``egg_box``, and

    g = (x_y − s) / √(1 + |∇s|²),     n = (−∂s/∂x, 1, −∂s/∂z)/√(1 + |∇s|²),

the same first-order normal gap: the vertical gap scaled by the slope factor, the first-order approximation of the normal
gap of the closest-point projection (exact for a flat surface; the error is of second order in g
times the curvature s''). The surface
exerts the traction ``p n`` per reference length, so the contact contribution to the residual is
``−∫ p n·v dΓ₀`` and the resultant on the rubber is ``F = ∫ p n dΓ₀``; its tangent is the UFL
derivative of that term (not symmetric, LU is used).

*Augmented Lagrangian* (``enforcement = "augmented_lagrangian"``): ``p = ⟨λ̄_h − ε g⟩`` with the
multiplier ``λ̄_h`` a scalar Lagrange function of the displacement's order (nodal values, the
counterpart of rubberfric's per-control-point ``λ̄_A``). Per step: Newton at fixed ``λ̄``; if the
largest nodal penetration ``max(−g)`` on the face exceeds the resolved ``gap_tolerance``
(``contact.tolerance·h``, λ for a flat surface), the Uzawa update ``λ̄ ← ⟨λ̄ − ε g⟩`` at the face nodes (interpolation of the UFL
expression) and Newton again, at most ``contact.max_uzawa`` updates (more is a failed step). The
multiplier of the previous step is the start of the next. A scene with
``enforcement = "lagrange_multiplier"`` (rubberfric's exact constraint) is solved the same way, to
the same resolved ``gap_tolerance``.

**Boundary conditions.** Periodic in x (dolfinx_mpc geometric constraint, right face slave of the
left face); top ``Y = H``: ``u_x = 0`` and the uniform dead pressure ``p`` (traction ``(0, −p)``).
In 3D periodic in x and z by three constraints whose masters are never slaves: the face ``x = L``
without the edge ``z = W`` tied to ``x = 0``, the face ``z = W`` without the edge ``x = L`` tied
to ``z = 0``, the edge ``x = L, z = W`` tied to the edge ``x = 0, z = 0``; top: ``u_x = u_z = 0``
and the pressure (traction ``(0, −p, 0)``). Resultants are then totals over the face ``L·W`` and
the contact fraction is the active share of that area.
This replaces rubberfric's rigid plate: the two differ by the periodic field that reaches the top,
~(1 + kH)e^{−kH} (1.4 % at H = λ, 5·10⁻⁵ at H = 2λ), so comparisons use H ≥ 2λ.

**Newton.** ``R(u) = 0`` assembled with the MPC (``dolfinx_mpc.assemble_vector``,
``assemble_matrix``), the Dirichlet rows homogeneous (the iterate always satisfies ``u_x = 0`` on
top), ``K δu = −R`` by PETSc KSP (the scene's ``solver.petsc_options``; default LU, MUMPS),
``backsubstitution`` for the slave DOFs. Converged when ``‖R‖₂ ≤ max(rtol·‖R₀‖₂, atol·G∞·λ^(dim−1))`` (the
resolved ``absolute_atol``, as rubberfric's SNES) with ``R₀`` the residual at the step's predictor, or ``‖δu‖∞ ≤ rtol·λ`` (an increment below that is the
round-off floor of the update); failed after ``max_newton`` iterations or on a non-finite residual.
"""

from __future__ import annotations

import logging
import math

import basix
import gmsh
import numpy as np
import ufl
from dolfinx import fem
from dolfinx.io import gmshio
from mpi4py import MPI
from petsc4py import PETSc

import dolfinx_mpc

from . import rve2d, rve3d  # the gmsh geometry sources, 2D and 3D

# The JIT build (setuptools) logs every compiler call at INFO through the root logger's handler,
# which ffcx installs; keep only warnings and errors on it.
for _handler in logging.getLogger().handlers:
    _handler.addFilter(lambda record: record.levelno >= logging.WARNING)


class NewtonFailure(Exception):
    """Newton did not converge; carries the residual history."""

    def __init__(self, message: str, residuals: list):
        super().__init__(message)
        self.residuals = residuals


CELLS = {2: ("quadrilateral", "triangle"), 3: ("hexahedron", "tetrahedron")}


def default_cell(scene) -> str:
    """Quadrilaterals in 2D, hexahedra in 3D."""
    return CELLS[scene.dim][0]


def mesh_counts(scene, h_factor: float) -> tuple:
    """Elements along x, over the height and (3D) along z: the scene's counts divided by
    ``h_factor``; ``(nx, ny)`` in 2D, ``(nx, ny, nz)`` in 3D."""
    if not h_factor > 0:
        raise ValueError(f"--h-factor must be positive, got {h_factor}")
    nx = max(1, math.ceil(scene.elements_per_wavelength * scene.periods / h_factor))
    ny = max(1, math.ceil(scene.elements_height / h_factor))
    if scene.dim == 3:
        return nx, ny, max(1, math.ceil(scene.elements_width / h_factor))
    return nx, ny


def build_mesh(scene, counts: tuple, cell: str, comm):
    """The gmsh RVE (built on rank 0) distributed by ``gmshio.model_to_mesh``."""
    if cell not in CELLS[scene.dim]:
        raise ValueError(f"--cell {cell}: a {scene.dim}D scene takes {' or '.join(CELLS[scene.dim])}")
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        if comm.rank == 0:
            if scene.dim == 3:
                nx, ny, nz = counts
                rve3d.build_rve3d(scene.length, scene.height, scene.width, nx, ny, nz, scene.grading,
                                  hexahedra=(cell == "hexahedron"))
            else:
                nx, ny = counts
                rve2d.build_rve2d(scene.length, scene.height, nx, ny, scene.grading,
                                  quadrilaterals=(cell == "quadrilateral"))
        msh, _, facet_tags = gmshio.model_to_mesh(gmsh.model, comm, 0, gdim=scene.dim)
    finally:
        gmsh.finalize()
    return msh, facet_tags


def _sym(q):
    """3×3 tensor from in-plane components [11, 22, 12] (zero out-of-plane)."""
    return ufl.as_matrix([[q[0], q[2], 0], [q[2], q[1], 0], [0, 0, 0]])


def _inplane(t):
    return ufl.as_vector([t[0, 0], t[1, 1], t[0, 1]])


def _sym6(q):
    """3×3 symmetric tensor from the components [11, 22, 33, 12, 13, 23] (3D history)."""
    return ufl.as_matrix([[q[0], q[3], q[4]], [q[3], q[1], q[5]], [q[4], q[5], q[2]]])


def _voigt6(t):
    return ufl.as_vector([t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2]])


class RVEProblem:
    """The discrete RVE at one load state: call :meth:`set_state`, :meth:`solve`, :meth:`commit`."""

    def __init__(self, scene, order: int, counts: tuple, cell: str | None = None,
                 comm=MPI.COMM_WORLD):
        self.scene, self.order, self.comm = scene, order, comm
        self.dim = dim = scene.dim
        cell = cell or default_cell(scene)
        self.msh, facet_tags = build_mesh(scene, counts, cell, comm)
        msh = self.msh
        lam, length = scene.wavelength, scene.length
        self.V = fem.VectorFunctionSpace(msh, ("Lagrange", order))
        V = self.V

        # Top: u_x = 0 (and u_z = 0 in 3D).
        fdim = msh.topology.dim - 1
        top_facets = facet_tags.indices[facet_tags.values == rve2d.TOP]
        self.bcs = []
        for comp in ((0,) if dim == 2 else (0, 2)):
            top_dofs = fem.locate_dofs_topological(V.sub(comp), fdim, top_facets)
            self.bcs.append(fem.dirichletbc(PETSc.ScalarType(0), top_dofs, V.sub(comp)))

        tol = 1e-8 * lam
        self.mpc = dolfinx_mpc.MultiPointConstraint(V)
        if dim == 2:
            # Periodic in x: u(L, y) = u(0, y).
            def right(x):
                return np.isclose(x[0], length, atol=tol)

            def to_left(x):
                y = x.copy()
                y[0] = x[0] - length
                return y

            self.mpc.create_periodic_constraint_geometrical(V, right, to_left, self.bcs)
        else:
            # Periodic in x and z, every slave tied to a DOF that is not itself a slave:
            # x = L (without the edge z = W) -> x = 0; z = W (without the edge x = L) -> z = 0;
            # the edge x = L, z = W -> the edge x = 0, z = 0.
            width = scene.width

            def shifted(dx, dz):
                def relation(x):
                    y = x.copy()
                    y[0] = x[0] - dx
                    y[2] = x[2] - dz
                    return y
                return relation

            def x_face(x):
                return np.isclose(x[0], length, atol=tol) & ~np.isclose(x[2], width, atol=tol)

            def z_face(x):
                return np.isclose(x[2], width, atol=tol) & ~np.isclose(x[0], length, atol=tol)

            def edge(x):
                return np.isclose(x[0], length, atol=tol) & np.isclose(x[2], width, atol=tol)

            self.mpc.create_periodic_constraint_geometrical(V, x_face, shifted(length, 0.0), self.bcs)
            self.mpc.create_periodic_constraint_geometrical(V, z_face, shifted(0.0, width), self.bcs)
            self.mpc.create_periodic_constraint_geometrical(V, edge, shifted(length, width), self.bcs)
        self.mpc.finalize()
        self.u = fem.Function(self.mpc.function_space, name="u")
        self.u_saved = self.u.vector.copy()

        # Quadrature (volume) and history spaces.
        qdeg = 2 * order
        self.qdeg = qdeg
        dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": qdeg, "quadrature_scheme": "default"})
        ds = ufl.Measure("ds", domain=msh, subdomain_data=facet_tags,
                         metadata={"quadrature_degree": 2 * order + 6})
        ds_bottom, ds_top = ds(rve2d.BOTTOM), ds(rve2d.TOP)
        nhist = 3 if dim == 2 else 6    # [11, 22, 12] in plane strain, [11, 22, 33, 12, 13, 23] in 3D
        sym, voigt = (_sym, _inplane) if dim == 2 else (_sym6, _voigt6)
        qe = ufl.VectorElement("Quadrature", msh.ufl_cell(), degree=qdeg, dim=nhist, quad_scheme="default")
        Q = fem.FunctionSpace(msh, qe)
        nbr = len(scene.branch_moduli)
        self.q_old = [fem.Function(Q, name=f"Q{i + 1}") for i in range(nbr)]
        self.s_old = fem.Function(Q, name="S_iso")

        # Step parameters.
        g_inf, kb = scene.shear_modulus, scene.bulk_modulus
        self.beta = [gi / g_inf for gi in scene.branch_moduli]
        self.e = [fem.Constant(msh, PETSc.ScalarType(1.0)) for _ in range(nbr)]
        self.delta = fem.Constant(msh, PETSc.ScalarType(sum(self.beta)))
        self.p_top = fem.Constant(msh, PETSc.ScalarType(0.0))
        self.shift = fem.Constant(msh, PETSc.ScalarType(0.0))

        # Rubber.
        u, v, du = self.u, ufl.TestFunction(V), ufl.TrialFunction(V)
        if dim == 2:
            f2 = ufl.Identity(2) + ufl.grad(u)
            f = ufl.as_matrix([[f2[0, 0], f2[0, 1], 0], [f2[1, 0], f2[1, 1], 0], [0, 0, 1]])
        else:
            f = ufl.Identity(3) + ufl.grad(u)
        c = f.T * f
        j = ufl.det(f)
        i1 = ufl.tr(c)
        eye = ufl.Identity(3)
        s_iso = g_inf * j ** (-2.0 / 3.0) * (eye - i1 / 3.0 * ufl.inv(c))
        h_sum = ufl.as_matrix([[0] * 3] * 3)
        h_i = []
        for i in range(nbr):
            hi = self.e[i] * (self.e[i] * sym(self.q_old[i]) - self.beta[i] * sym(self.s_old))
            h_i.append(hi)
            h_sum = h_sum + hi
        w = (kb / 4.0 * (j ** 2 - 1.0 - 2.0 * ufl.ln(j))
             + (1.0 + self.delta) * g_inf / 2.0 * (j ** (-2.0 / 3.0) * i1 - 3.0)
             + 0.5 * ufl.inner(h_sum, c - eye))
        residual = ufl.derivative(w * dx, u, v)

        # Top pressure (dead load, traction (0, -p)).
        residual += self.p_top * v[1] * ds_top

        # Contact.
        k = 2.0 * math.pi / lam
        x_ref = ufl.SpatialCoordinate(msh)
        xc = x_ref + u
        xi = xc[0] - self.shift
        # s(x − c[, z]) = profile(x − c)·w(z) − Σ|h_j|, w = cos(kz) for the egg-box, 1 otherwise.
        profile, dprofile = 0, 0
        for comp in scene.components:
            arg = comp.harmonic * k * xi + comp.phase
            profile = profile + comp.amplitude * ufl.cos(arg)
            dprofile = dprofile - comp.amplitude * comp.harmonic * k * ufl.sin(arg)
        if scene.surface_type == "egg_box":
            s = profile * ufl.cos(k * xc[2]) - scene.max_height
            ds_dx = dprofile * ufl.cos(k * xc[2])
            ds_dz = -profile * k * ufl.sin(k * xc[2])
        else:
            s = -scene.max_height + profile
            ds_dx, ds_dz = dprofile, 0
        wslope = ufl.sqrt(1.0 + ds_dx ** 2 + ds_dz ** 2)
        gap = (xc[1] - s) / wslope
        normal = ufl.as_vector([-ds_dx / wslope, 1.0 / wslope] + ([-ds_dz / wslope] if dim == 3 else []))
        eps = scene.penalty_stiffness
        # Lagrange multipliers (rubberfric's exact constraint) are matched by Uzawa updates to the
        # resolved gap tolerance.
        self.augmented = scene.enforcement in ("augmented_lagrangian", "lagrange_multiplier")
        if self.augmented:
            self.L = fem.FunctionSpace(msh, ("Lagrange", order))
            self.multiplier = fem.Function(self.L, name="multiplier")
            self.multiplier_saved = self.multiplier.vector.copy()
            trial_pressure = self.multiplier - eps * gap
        else:
            trial_pressure = -eps * gap
        pressure = ufl.conditional(ufl.gt(trial_pressure, 0.0), trial_pressure, 0.0)
        residual += -pressure * ufl.dot(normal, v) * ds_bottom

        self.residual_form = fem.form(residual)
        self.jacobian_form = fem.form(ufl.derivative(residual, u, du))
        self.force_forms = [fem.form(pressure * normal[0] * ds_bottom),
                            fem.form(pressure * normal[1] * ds_bottom),
                            fem.form(ufl.conditional(ufl.gt(trial_pressure, 0.0), 1.0, 0.0) * ds_bottom)]
        if self.augmented:
            nodes = self.L.element.interpolation_points()
            self.gap_expr = fem.Expression(gap, nodes)
            self.pressure_expr = fem.Expression(pressure, nodes)
            bottom_facets = facet_tags.indices[facet_tags.values == rve2d.BOTTOM]
            self.face_dofs = fem.locate_dofs_topological(self.L, fdim, bottom_facets)
            self.face_dofs_owned = self.face_dofs[self.face_dofs < self.L.dofmap.index_map.size_local]
            self.gap_h = fem.Function(self.L)
            self.pressure_h = fem.Function(self.L)
            self.penetration_limit = scene.gap_tolerance

        # History update expressions at the quadrature points of dx.
        cell_type = basix.cell.string_to_type(msh.topology.cell_name())
        points, _ = basix.make_quadrature(cell_type, qdeg)
        self.s_new_expr = fem.Expression(voigt(s_iso), points)
        self.q_new_expr = [fem.Expression(voigt(h_i[i] + self.beta[i] * self.e[i] * s_iso), points)
                           for i in range(nbr)]
        imap = msh.topology.index_map(msh.topology.dim)
        self.cells = np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32)
        qdofs = Q.dofmap.list.array.reshape(len(self.cells), -1)
        bs = Q.dofmap.index_map_bs
        self.qindex = (qdofs[:, :, None] * bs + np.arange(bs)).ravel()

        # Linear algebra.
        self.A = dolfinx_mpc.assemble_matrix(self.jacobian_form, self.mpc, bcs=self.bcs)
        self.b = dolfinx_mpc.assemble_vector(self.residual_form, self.mpc)
        self.du = self.u.vector.copy()
        self.ksp = PETSc.KSP().create(comm)
        self.ksp.setOperators(self.A)
        prefix = "rfref_"
        self.ksp.setOptionsPrefix(prefix)
        opts = PETSc.Options()
        given = _parse_petsc_options(scene.petsc_options)
        given.setdefault("ksp_type", "preonly")
        given.setdefault("pc_type", "lu")
        if given.get("pc_type") == "lu":
            given.setdefault("pc_factor_mat_solver_type", "mumps")
        for key, val in given.items():
            opts[prefix + key] = val
        self.ksp.setFromOptions()

        n_slaves = comm.allreduce(self.mpc.num_local_slaves, op=MPI.SUM)
        self.dofs_total = V.dofmap.index_map.size_global * V.dofmap.index_map_bs
        self.dofs = self.dofs_total - n_slaves

    # -- load state -----------------------------------------------------------------------------

    def set_state(self, dt: float, pressure: float, shift: float):
        """Sets the step length (history factors), the top pressure and the surface shift."""
        es = [math.exp(-0.5 * dt / tau) for tau in self.scene.branch_times]
        for const, e in zip(self.e, es):
            const.value = e
        self.delta.value = sum(b * e for b, e in zip(self.beta, es))
        self.p_top.value = pressure
        self.shift.value = shift

    def set_uniform_displacement(self, uy: float):
        """The initial iterate u = (0, uy[, 0]) (satisfies the periodic and top conditions)."""
        with self.u.vector.localForm() as loc:
            loc.set(0.0)
        if self.dim == 2:
            self.u.interpolate(lambda x: np.vstack([np.zeros(x.shape[1]), np.full(x.shape[1], uy)]))
        else:
            self.u.interpolate(lambda x: np.vstack([np.zeros(x.shape[1]), np.full(x.shape[1], uy),
                                                    np.zeros(x.shape[1])]))
        self.u.x.scatter_forward()

    # -- Newton ---------------------------------------------------------------------------------

    def _residual(self):
        with self.b.localForm() as loc:
            loc.set(0.0)
        dolfinx_mpc.assemble_vector(self.residual_form, self.mpc, b=self.b)
        self.b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        fem.petsc.set_bc(self.b, self.bcs)
        return self.b.norm()

    def solve(self) -> int:
        """Newton from the current iterate; returns the iterations, raises :class:`NewtonFailure`."""
        sc = self.scene
        r0 = self._residual()
        history = [r0]
        if not math.isfinite(r0):
            raise NewtonFailure("non-finite residual at the predictor", history)
        if r0 <= sc.absolute_atol:
            return 0
        for it in range(1, sc.max_newton + 1):
            self.A.zeroEntries()
            dolfinx_mpc.assemble_matrix(self.jacobian_form, self.mpc, bcs=self.bcs, A=self.A)
            self.b.scale(-1.0)
            self.ksp.solve(self.b, self.du)
            reason = self.ksp.getConvergedReason()
            if reason < 0:
                raise NewtonFailure(f"linear solver failed (KSP reason {reason})", history)
            self.du.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
            self.mpc.backsubstitution(self.du)
            self.u.vector.axpy(1.0, self.du)
            self.u.x.scatter_forward()
            step = self.du.norm(PETSc.NormType.NORM_INFINITY)
            r = self._residual()
            history.append(r)
            if not math.isfinite(r):
                raise NewtonFailure(f"non-finite residual at iteration {it}", history)
            if r <= max(sc.rtol * r0, sc.absolute_atol) or step <= sc.rtol * sc.wavelength:
                return it
        raise NewtonFailure(f"no convergence in solver.max_newton = {sc.max_newton} iterations", history)

    def solve_contact(self) -> tuple[int, int]:
        """Newton (penalty), or Newton with Uzawa updates (augmented Lagrangian).

        Returns (Newton iterations, Uzawa updates); raises :class:`NewtonFailure`.
        """
        its = self.solve()
        if not self.augmented:
            return its, 0
        for update in range(self.scene.max_uzawa + 1):
            pen = self.max_penetration()
            if pen <= self.penetration_limit:
                return its, update
            if update == self.scene.max_uzawa:
                break
            self.pressure_h.interpolate(self.pressure_expr)
            self.multiplier.x.array[self.face_dofs] = self.pressure_h.x.array[self.face_dofs]
            self.multiplier.x.scatter_forward()
            its += self.solve()
        raise NewtonFailure(f"largest penetration {pen:.3e} above the gap tolerance {self.penetration_limit:.3e} "
                            f"after contact.max_uzawa = {self.scene.max_uzawa} updates", [])

    def max_penetration(self) -> float:
        """max(−g) over the face nodes (0 if none penetrates)."""
        self.gap_h.interpolate(self.gap_expr)
        local = self.gap_h.x.array[self.face_dofs_owned]
        pen = float(-local.min()) if local.size else 0.0
        return max(0.0, self.comm.allreduce(pen, op=MPI.MAX))

    def save(self):
        """Keeps the current displacement and multiplier (restored by :meth:`restore`)."""
        self.u.vector.copy(self.u_saved)
        if self.augmented:
            self.multiplier.vector.copy(self.multiplier_saved)

    def restore(self):
        self.u_saved.copy(self.u.vector)
        self.u.x.scatter_forward()
        if self.augmented:
            self.multiplier_saved.copy(self.multiplier.vector)
            self.multiplier.x.scatter_forward()

    def commit(self):
        """Updates the history (Q_i, S_iso) at every volume quadrature point after convergence."""
        q_new = [expr.eval(self.cells) for expr in self.q_new_expr]
        s_new = self.s_new_expr.eval(self.cells)
        for fq, val in zip(self.q_old, q_new):
            fq.x.array[self.qindex] = val.ravel()
        self.s_old.x.array[self.qindex] = s_new.ravel()

    # -- resultants -----------------------------------------------------------------------------

    def contact_resultants(self) -> tuple[float, float, float]:
        """(F_x, F_y, contact fraction): force of the surface on the rubber (per unit depth in 2D),
        active share of the face."""
        vals = [self.comm.allreduce(fem.assemble_scalar(fm), op=MPI.SUM) for fm in self.force_forms]
        return vals[0], vals[1], vals[2] / self.scene.face_area


def _parse_petsc_options(text: str) -> dict:
    """``"-ksp_type preonly -pc_type lu -flag"`` -> ``{"ksp_type": "preonly", "pc_type": "lu", "flag": ""}``."""
    out, tokens, i = {}, text.split(), 0
    while i < len(tokens):
        tok = tokens[i]
        if not tok.startswith("-"):
            raise ValueError(f"solver.petsc_options: expected an option starting with '-', found {tok!r}")
        key = tok.lstrip("-")
        if i + 1 < len(tokens) and not tokens[i + 1].startswith("-"):
            out[key] = tokens[i + 1]
            i += 2
        else:
            out[key] = ""
            i += 1
    return out
