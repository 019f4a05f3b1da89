"""The deformed contact face of a run, as ``contact_face.csv`` holds it (``output.contact_face``):
every sample of the face grid at the final state, with the gap, the interpolated pressure and the
contact indicator of the area measure (positive in contact, holes under pressure filled;
docs/theory.md §13).

``connected_regions`` counts the contact patches and the open regions of that grid the way the
measure sees them: samples connected through their four grid neighbours, periodic in x and z.
"""

from __future__ import annotations

import csv

from rubberfric_tools.results import column_name


class Face:
    """A periodic ``nx × nz`` grid of samples; every field a list indexed ``j * nx + i``."""

    def __init__(self, nx: int, nz: int, fields: dict[str, list[float]]):
        self.nx, self.nz = nx, nz
        self.fields = fields

    def __getitem__(self, name: str) -> list[float]:
        return self.fields[name]

    def mean(self, name: str, where=None) -> float:
        """The weighted mean of a field over the face (or over the samples ``where(k)`` holds)."""
        w, v = self.fields["weight"], self.fields[name]
        ks = [k for k in range(len(w)) if where is None or where(k)]
        total = sum(w[k] for k in ks)
        return sum(w[k] * v[k] for k in ks) / total if total > 0 else 0.0

    def share(self, where) -> float:
        """The weighted share of the face's reference measure on which ``where(k)`` holds."""
        w = self.fields["weight"]
        return sum(w[k] for k in range(len(w)) if where(k)) / sum(w)


def read_face(path: str) -> Face:
    """``contact_face.csv`` at ``path``; a ValueError naming the file when it is malformed."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ValueError(f"{path}: empty")
    names = [column_name(h) for h in rows[0]]
    for need in ("i", "j", "gap", "pressure", "indicator", "weight"):
        if need not in names:
            raise ValueError(f"{path}: no column {need!r} (found {', '.join(names)})")
    columns = {n: [] for n in names}
    for r in rows[1:]:
        for n, v in zip(names, r):
            columns[n].append(float(v))
    i = [int(v) for v in columns.pop("i")]
    j = [int(v) for v in columns.pop("j")]
    nx, nz = max(i) + 1, max(j) + 1
    if len(i) != nx * nz or any(b * nx + a != k for k, (a, b) in enumerate(zip(i, j))):
        raise ValueError(f"{path}: not a full {nx}×{nz} grid in the order j·nx + i")
    return Face(nx, nz, columns)


def connected_regions(face: Face, inside) -> list[int]:
    """Sizes (sample counts, largest first) of the connected sets of samples ``k`` with
    ``inside(k)``, four grid neighbours each, periodic in both directions (in 2D, ``nz = 1``,
    along x only)."""
    nx, nz = face.nx, face.nz
    seen = [False] * (nx * nz)
    sizes = []
    for start in range(nx * nz):
        if seen[start] or not inside(start):
            continue
        seen[start] = True
        stack, size = [start], 0
        while stack:
            k = stack.pop()
            size += 1
            i, j = k % nx, k // nx
            neighbours = [j * nx + (i + 1) % nx, j * nx + (i - 1) % nx]
            if nz > 1:
                neighbours += [((j + 1) % nz) * nx + i, ((j - 1) % nz) * nx + i]
            for m in neighbours:
                if not seen[m] and inside(m):
                    seen[m] = True
                    stack.append(m)
        sizes.append(size)
    return sorted(sizes, reverse=True)
