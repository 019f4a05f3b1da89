"""Readers of rubberfric's outputs: ``result.json``, ``timeseries.csv``, ``sweep.csv`` and the
friction table ``friction_table.csv``.

The CSV readers return a pandas DataFrame when pandas is importable and ``as_frame`` is not
False, else a list of dicts (one per row). Values are numbers where the text is a number
(integers as ``int``, ``NaN`` as ``float('nan')``), else strings; column names lose the unit a
header may carry (``"F_N [MPa*mm]"`` → ``"F_N"``).
"""

from __future__ import annotations

import bisect
import csv
import json
import math
import re
from pathlib import Path

_INT = re.compile(r"^[+-]?\d+$")


def have_pandas() -> bool:
    try:
        import pandas  # noqa: F401
    except ImportError:
        return False
    return True


def _frame(rows: list[dict], columns: list[str], as_frame):
    if as_frame is False or (as_frame is None and not have_pandas()):
        return rows
    try:
        import pandas
    except ImportError:
        raise ImportError("as_frame=True needs pandas (Debian: apt-get install python3-pandas)") from None
    return pandas.DataFrame(rows, columns=columns)


def number(text: str):
    """``int`` for an integer, ``float`` for any other number (``NaN``, ``1e-3``), NaN for an
    empty cell (a number the run could not give), else the string."""
    s = text.strip()
    if not s:
        return math.nan
    if _INT.match(s):
        return int(s)
    try:
        return float(s)
    except ValueError:
        return s


def column_name(header: str) -> str:
    """A column's name without its unit (``"t [s]"`` → ``"t"``)."""
    return header.split(" [", 1)[0].strip()


def column_units(path) -> dict:
    """The units the header of a CSV file names, ``{"t": "s", "F_N": "MPa*mm", ...}``."""
    with open(path, newline="") as fh:
        header = next(csv.reader(fh), [])
    units = {}
    for h in header:
        m = re.match(r"^(.*?) \[(.*)\]$", h.strip())
        if m:
            units[m.group(1)] = m.group(2)
    return units


def _in_folder(path, name: str) -> Path:
    p = Path(path)
    return p / name if p.is_dir() else p


def read_csv(path, as_frame=None):
    """Any of rubberfric's CSV files (see the module documentation)."""
    path = Path(path)
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header is None:
            raise ValueError(f"{path}: empty file, no header")
        columns = [column_name(h) for h in header]
        rows = []
        for lineno, fields in enumerate(reader, start=2):
            if not fields:
                continue
            if len(fields) != len(columns):
                raise ValueError(f"{path}:{lineno}: {len(fields)} fields, the header has {len(columns)}")
            rows.append({c: number(f) for c, f in zip(columns, fields)})
    # A column with any non-integer number is a float column throughout.
    for c in columns:
        if any(isinstance(r[c], float) for r in rows):
            for r in rows:
                if isinstance(r[c], int):
                    r[c] = float(r[c])
    return _frame(rows, columns, as_frame)


def read_result(path) -> dict:
    """``result.json`` of a run (``path``: the file or the run's folder) as nested dicts. The
    keys are described in docs/outputs.md; :func:`lookup` reads a dotted key."""
    with open(_in_folder(path, "result.json")) as fh:
        return json.load(fh)


def lookup(result: dict, dotted: str, default=None):
    """``result["mu"]["mean"]`` for ``"mu.mean"``; ``default`` when a part is absent."""
    node = result
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return default
        node = node[part]
    return node


def read_timeseries(path, as_frame=None):
    """``timeseries.csv`` of a run (the file or the run's folder): one row per step with ``t``,
    ``mu``, ``F_N``, ``F_T``, ``contact_fraction``, ``newton_iterations``, ``phase``
    (``pressure``/``sliding``), ``cutbacks``, ``step``. The units are in
    :func:`column_units`."""
    return read_csv(_in_folder(path, "timeseries.csv"), as_frame)


def read_sweep(path, as_frame=None):
    """``sweep.csv`` of a sweep (the file or the sweep's folder): one row per finished grid point
    (``pressure``, ``velocity``, ``mu_mean``, ``mu_steady_estimate``, ``mu_uncertainty``,
    ``steady`` 0/1, ``contact_fraction``, …; docs/outputs.md)."""
    return read_csv(_in_folder(path, "sweep.csv"), as_frame)


def _table_file(path) -> Path:
    p = Path(path)
    if p.is_dir():
        for candidate in (p / "friction_table.csv", p / "table" / "friction_table.csv"):
            if candidate.is_file():
                return candidate
        raise FileNotFoundError(f"{p}: no friction_table.csv in it or in {p / 'table'}")
    return p


class FrictionTable:
    """A friction law μ(p, v) from ``friction_table.csv`` (what ``rubberfric table`` writes).

    ``pressures`` and ``velocities`` are the ascending grid axes; ``mean``, ``steady`` and
    ``uncertainty`` are lists of rows, ``steady[i][j]`` at ``pressures[i]``, ``velocities[j]``
    (numpy arrays when numpy is importable). :meth:`mu` interpolates like the Rust
    ``FrictionTable::mu``: bilinearly in (p, ln v), held constant beyond the grid."""

    QUANTITIES = ("mean", "steady", "uncertainty")

    def __init__(self, pressures, velocities, mean, steady, uncertainty, path=None):
        self.pressures = list(pressures)
        self.velocities = list(velocities)
        self._values = {"mean": mean, "steady": steady, "uncertainty": uncertainty}
        self.path = path
        np = _numpy()
        for q in self.QUANTITIES:
            setattr(self, q, np.array(self._values[q]) if np else self._values[q])

    @classmethod
    def read(cls, path) -> "FrictionTable":
        """Reads ``friction_table.csv`` (the file, the table folder or the sweep folder)."""
        file = _table_file(path)
        rows = read_csv(file, as_frame=False)
        need = {"pressure", "velocity", "mu_mean", "mu_steady", "mu_uncertainty"}
        if not rows or not need <= set(rows[0]):
            raise ValueError(f"{file}: expected the columns {', '.join(sorted(need))}")
        pressures = sorted({float(r["pressure"]) for r in rows})
        velocities = sorted({float(r["velocity"]) for r in rows})
        grid = {q: [[math.nan] * len(velocities) for _ in pressures] for q in cls.QUANTITIES}
        seen = set()
        for r in rows:
            i, j = pressures.index(float(r["pressure"])), velocities.index(float(r["velocity"]))
            seen.add((i, j))
            for q in cls.QUANTITIES:
                grid[q][i][j] = float(r[f"mu_{q}"])
        if len(seen) != len(pressures) * len(velocities):
            raise ValueError(f"{file}: {len(seen)} points, not the full grid of {len(pressures)} "
                             f"pressures × {len(velocities)} velocities")
        return cls(pressures, velocities, grid["mean"], grid["steady"], grid["uncertainty"], file)

    def value(self, quantity: str, i: int, j: int) -> float:
        return self._values[quantity][i][j]

    def mu(self, pressure: float, velocity: float, quantity: str = "steady") -> float:
        """μ at (p, v): bilinear in (p, ln v) inside the grid (in v when the grid has a zero
        velocity), the edge value held beyond it."""
        log = self.velocities[0] > 0.0
        fmap = (lambda v: math.log(max(v, 5e-324))) if log else (lambda v: v)
        vs = [fmap(v) for v in self.velocities]
        ip, tp = _cell(self.pressures, pressure)
        iv, tv = _cell(vs, fmap(velocity))
        ip1, iv1 = min(ip + 1, len(self.pressures) - 1), min(iv + 1, len(vs) - 1)
        at = lambda i, j: self.value(quantity, i, j)  # noqa: E731
        lo = at(ip, iv) * (1 - tv) + at(ip, iv1) * tv
        if tp == 0.0:
            return lo
        hi = at(ip1, iv) * (1 - tv) + at(ip1, iv1) * tv
        return lo * (1 - tp) + hi * tp

    def rows(self) -> list[dict]:
        """One dict per grid point, pressure-major, as in the CSV."""
        return [{"pressure": p, "velocity": v, "mu_mean": self.value("mean", i, j),
                 "mu_steady": self.value("steady", i, j),
                 "mu_uncertainty": self.value("uncertainty", i, j)}
                for i, p in enumerate(self.pressures) for j, v in enumerate(self.velocities)]

    def to_frame(self, as_frame=None):
        """:meth:`rows` as a DataFrame (a list of dicts without pandas)."""
        return _frame(self.rows(), ["pressure", "velocity", "mu_mean", "mu_steady", "mu_uncertainty"],
                      as_frame)

    def __repr__(self):
        return (f"FrictionTable({len(self.pressures)} pressures {self.pressures} × "
                f"{len(self.velocities)} velocities {self.velocities})")


def _cell(axis, x):
    n = len(axis)
    if n == 1 or x <= axis[0]:
        return 0, 0.0
    if x >= axis[-1]:
        return n - 1, 0.0
    i = bisect.bisect_right(axis, x) - 1
    return i, (x - axis[i]) / (axis[i + 1] - axis[i])


def read_friction_table(path) -> FrictionTable:
    """:meth:`FrictionTable.read`."""
    return FrictionTable.read(path)


def _numpy():
    try:
        import numpy
    except ImportError:
        return None
    return numpy
