"""The scene as the FEniCSx reference solves it, built from the scene *resolved by rubberfric*.

The reference reads no TOML itself: ``rubberfric scene --resolve FILE`` validates the file and prints
every section with every default filled in, plus the derived quantities (penalty stiffness
ε = penalty·G∞/λ, the absolute gap tolerance of the augmented Lagrangian, the force scale
G∞·λ^(dim−1) of ``solver.atol``, the sliding time step, the dimensionless groups; see
:mod:`rubberfric_tools.scene_io`). Defaults and derived quantities thus have one source, the Rust
reader, and the two codes solve the same numbers.

On top of rubberfric's validation this module accepts only what the reference solves:
``geometry.dim`` 2 (plane strain) or 3; surfaces ``flat``, ``sinusoid`` and ``sum`` (in 3D invariant
in z), and in 3D ``ridges`` (``h cos(2πx/λ)``) and ``egg_box`` (``h cos(2πx/λ) cos(2πz/λ)``);
materials ``neo_hookean`` and ``viscoelastic``; contact ``enforcement = "penalty"``,
``"augmented_lagrangian"`` or ``"lagrange_multiplier"`` (solved by Uzawa updates to the resolved gap
tolerance); ``loading.velocity > 0``. Every error names the file and the dotted
field. Fields that only steer rubberfric's own discretization (``degree``, ``locking``) are read and
reported but do not change the reference's Lagrange discretization.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from rubberfric_tools.scene_io import SceneError, check_resolved, resolve_scene

SURFACES = ("flat", "sinusoid", "sum", "ridges", "egg_box")
MATERIALS = ("neo_hookean", "viscoelastic")
ENFORCEMENTS = ("penalty", "augmented_lagrangian", "lagrange_multiplier")

__all__ = ["Harmonic", "Scene", "SceneError", "load_scene", "scene_from_resolved"]


@dataclass
class Harmonic:
    amplitude: float
    harmonic: int
    phase: float = 0.0


@dataclass
class Scene:
    """The fields of a resolved scene the reference uses (all in the scene's consistent units)."""

    file: str
    title: str
    units: dict
    dim: int                            # 2: plane strain, 3: the box [0, L] x [0, H] x [0, W]
    wavelength: float
    periods: int
    height: float
    width_periods: int
    surface_type: str                   # one of SURFACES
    components: list[Harmonic]          # s(x) = Σ h_j cos(2π n_j x/λ + φ_j)  (empty: flat);
                                        # egg_box: s(x, z) = s(x)·cos(2πz/λ)
    degree: int
    elements_per_wavelength: int
    elements_height: int
    elements_width: int                 # 3D: elements along z over W (0 in 2D)
    grading: float
    locking: str
    material_type: str
    shear_modulus: float                # G∞ (the Neo-Hookean μ for an elastic law)
    bulk_modulus: float                 # K
    branch_moduli: list[float]          # G_i
    branch_times: list[float]           # τ_i
    enforcement: str                    # "penalty" | "augmented_lagrangian" | "lagrange_multiplier"
    penalty: float                      # dimensionless; ε is penalty_stiffness
    contact_tolerance: float            # dimensionless; the absolute bound is gap_tolerance
    max_uzawa: int
    pressure: float
    pressure_steps: int
    hold_time: float
    velocity: float
    sliding_periods: int
    steps_per_period: int
    steady_tolerance: float
    max_cutbacks: int
    petsc_options: str
    rtol: float
    atol: float                         # dimensionless; the Newton bound is absolute_atol
    max_newton: int
    # Derived by rubberfric (`derived` of the resolved scene).
    length: float                       # L = periods·λ
    width: float | None                 # 3D: W = width_periods·λ; None in 2D
    face_area: float                    # area of the contact face: L·W in 3D, L per unit depth in 2D
    penalty_stiffness: float            # ε = penalty·G∞/λ
    gap_tolerance: float | None         # augmented Lagrangian: largest admissible penetration
    absolute_atol: float                # atol·G∞·λ^(dim−1), the residual-norm bound
    max_height: float                   # Σ|h_j|: the drop placing the crests at y = 0
    sliding_time_step: float            # λ/(v·steps_per_period)
    dimensionless: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)

    @property
    def instantaneous_shear_modulus(self) -> float:
        """G0 = G∞ + Σ G_i."""
        return self.shear_modulus + sum(self.branch_moduli)

    @property
    def branches(self) -> list[tuple[float, float]]:
        """The Prony series as pairs (G_i, τ_i)."""
        return list(zip(self.branch_moduli, self.branch_times))

    def dimensionless_groups(self) -> dict:
        """The groups of docs/theory.md §6 under the names rubberfric prints."""
        return dict(self.dimensionless)


class _Fields:
    """Typed access to a resolved document; failures name the file and the dotted field."""

    def __init__(self, file: str, doc: dict):
        self.file, self.doc = file, doc

    def fail(self, name: str, message: str):
        raise SceneError(self.file, name, message)

    def get(self, dotted: str, kind=float, section: str = "scene", nullable: bool = False):
        node = self.doc[section]
        for part in dotted.split("."):
            if not isinstance(node, dict) or part not in node:
                self.fail(dotted, f"missing in the resolved scene ({section})")
            node = node[part]
        if node is None and nullable:
            return None
        if kind is float:
            if isinstance(node, bool) or not isinstance(node, (int, float)):
                self.fail(dotted, f"expected a number, found {node!r}")
            return float(node)
        if kind is int:
            if isinstance(node, bool) or not isinstance(node, int):
                self.fail(dotted, f"expected an integer, found {node!r}")
            return node
        if not isinstance(node, kind):
            self.fail(dotted, f"expected {kind.__name__}, found {node!r}")
        return node

    def choice(self, dotted: str, allowed: tuple, what: str) -> str:
        v = self.get(dotted, str)
        if v not in allowed:
            self.fail(dotted, f"the reference solves no {what} {v!r}; it solves "
                              + ", ".join(f'"{a}"' for a in allowed))
        return v


def scene_from_resolved(doc: dict, file: str | None = None) -> Scene:
    """The :class:`Scene` of a resolved-scene document (``rubberfric scene --resolve``)."""
    file = str(file or doc.get("file") or "<resolved scene>")
    check_resolved(doc, file)
    f = _Fields(file, doc)
    dim = f.get("geometry.dim", int)
    if dim not in (2, 3):
        f.fail("geometry.dim", f"the reference solves 2 (plane strain) or 3, found {dim}")

    stype = f.choice("surface.type", SURFACES, "surface type")
    components: list[Harmonic] = []
    if stype == "sinusoid":
        components = [Harmonic(f.get("surface.amplitude"), 1, f.get("surface.phase"))]
    elif stype in ("ridges", "egg_box"):
        components = [Harmonic(f.get("surface.amplitude"), 1, 0.0)]
    elif stype == "sum":
        comps = f.get("surface.components", list)
        for i, c in enumerate(comps):
            if not isinstance(c, dict) or not {"amplitude", "harmonic"} <= set(c):
                f.fail(f"surface.components[{i}]", f"expected {{amplitude, harmonic, phase}}, found {c!r}")
            components.append(Harmonic(float(c["amplitude"]), int(c["harmonic"]), float(c.get("phase", 0.0))))

    mtype = f.choice("material.type", MATERIALS, "material type")
    moduli, times = [], []
    if mtype == "viscoelastic":
        for i, b in enumerate(f.get("material.branches", list)):
            if not isinstance(b, dict) or not {"modulus", "relaxation_time"} <= set(b):
                f.fail(f"material.branches[{i}]", f"expected {{modulus, relaxation_time}}, found {b!r}")
            moduli.append(float(b["modulus"]))
            times.append(float(b["relaxation_time"]))

    enforcement = f.choice("contact.enforcement", ENFORCEMENTS, "contact enforcement")
    velocity = f.get("loading.velocity")
    if not velocity > 0:
        f.fail("loading.velocity", f"the reference slides by whole wavelengths and needs a positive velocity, "
                                   f"found {velocity}")
    gap_tolerance = f.get("gap_tolerance", section="derived", nullable=True)
    if enforcement != "penalty" and gap_tolerance is None:
        what = "the augmented Lagrangian" if enforcement == "augmented_lagrangian" else "Lagrange multipliers"
        f.fail("gap_tolerance", f"missing in the resolved scene (derived) for {what}")
    elements_width = f.get("discretization.elements_width", int, nullable=True)
    if dim == 3 and elements_width is None:
        f.fail("discretization.elements_width", "missing in the resolved scene of a 3D scene")
    units = f.get("units", dict)

    return Scene(
        file=file, title=f.get("title", str), units=dict(units), dim=dim,
        wavelength=f.get("geometry.wavelength"), periods=f.get("geometry.periods", int),
        height=f.get("geometry.height"), width_periods=f.get("geometry.width_periods", int),
        surface_type=stype, components=components,
        degree=f.get("discretization.degree", int),
        elements_per_wavelength=f.get("discretization.elements_per_wavelength", int),
        elements_height=f.get("discretization.elements_height", int),
        elements_width=elements_width if dim == 3 else 0,
        grading=f.get("discretization.grading"), locking=f.get("discretization.locking", str),
        material_type=mtype, shear_modulus=f.get("material.shear_modulus"),
        bulk_modulus=f.get("material.bulk_modulus"), branch_moduli=moduli, branch_times=times,
        enforcement=enforcement, penalty=f.get("contact.penalty"),
        contact_tolerance=f.get("contact.tolerance"), max_uzawa=f.get("contact.max_uzawa", int),
        pressure=f.get("loading.pressure"), pressure_steps=f.get("loading.pressure_steps", int),
        hold_time=f.get("loading.hold_time"), velocity=velocity,
        sliding_periods=f.get("loading.sliding_periods", int),
        steps_per_period=f.get("loading.steps_per_period", int),
        steady_tolerance=f.get("loading.steady_tolerance"), max_cutbacks=f.get("loading.max_cutbacks", int),
        petsc_options=f.get("solver.petsc_options", str), rtol=f.get("solver.rtol"),
        atol=f.get("solver.atol"), max_newton=f.get("solver.max_newton", int),
        length=f.get("length", section="derived"),
        width=f.get("width", section="derived", nullable=True),
        face_area=f.get("top_area", section="derived"),
        penalty_stiffness=f.get("penalty_stiffness", section="derived"),
        gap_tolerance=gap_tolerance,
        absolute_atol=f.get("absolute_atol", section="derived"),
        max_height=f.get("surface_drop", section="derived"),
        sliding_time_step=f.get("sliding_time_step", section="derived"),
        dimensionless={k: float(v) for k, v in f.get("dimensionless", dict, section="derived").items()},
        warnings=list(doc.get("warnings") or []),
    )


def load_scene(path: str | Path, binary: str | None = None) -> Scene:
    """Resolves ``path`` with the rubberfric binary (``binary``, else ``$RUBBERFRIC_BIN``, else
    ``target/release/rubberfric``) and builds the reference's :class:`Scene`; raises
    :class:`SceneError` naming the file and field."""
    return scene_from_resolved(resolve_scene(path, binary), str(path))
