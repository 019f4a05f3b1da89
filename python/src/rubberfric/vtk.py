"""VTK frames as rubberfric writes them: XML structured grids (``.vts``), their parallel masters
(``.pvts``, one ``.vts`` piece per rank) and the ``.pvd`` collection, read with the standard
library only.

:func:`read_vtk` returns a :class:`Grid`: the points (the reference positions of the rubber; its
deformed positions are ``points + point_data["displacement"]``), the point data (``displacement``,
``contact_pressure``) and cell data (``J``, ``cauchy_stress`` as nine
row-major components, ``dissipation_rate``) and the field data (``TimeValue``). A ``.pvts`` is put
together from its pieces by their extents, so the result is the same as for the serial frame.
Arrays are numpy arrays when numpy is importable (shape ``(n,)`` for one component, ``(n, k)``
for k), else lists (floats, or tuples of k floats). Points and cells are numbered with x fastest,
then y, then z (VTK's structured order).

Supported: ``format="ascii"``, ``"binary"`` (base64) and ``"appended"`` (``raw`` or ``base64``
encoding), ``header_type`` UInt32/UInt64, either byte order, uncompressed.
"""

from __future__ import annotations

import base64
import struct
import xml.etree.ElementTree as ET
from pathlib import Path

_TYPES = {"Float64": "d", "Float32": "f", "Int64": "q", "Int32": "i", "Int16": "h", "Int8": "b",
          "UInt64": "Q", "UInt32": "I", "UInt16": "H", "UInt8": "B"}


def _numpy():
    try:
        import numpy
    except ImportError:
        return None
    return numpy


class Grid:
    """One structured-grid frame. ``extent`` is the whole extent ``(x0, x1, y0, y1, z0, z1)``,
    ``dimensions`` the number of points per direction, ``points`` the point coordinates,
    ``point_data``/``cell_data``/``field_data`` dicts of arrays by name, ``time`` the
    ``TimeValue`` (None when absent), ``path`` the file read."""

    def __init__(self, extent, points, point_data, cell_data, field_data, path=None):
        self.extent = tuple(extent)
        self.points = points
        self.point_data = point_data
        self.cell_data = cell_data
        self.field_data = field_data
        self.path = path
        tv = field_data.get("TimeValue")
        self.time = float(tv[0]) if tv is not None and len(tv) else None

    @property
    def dimensions(self):
        e = self.extent
        return (e[1] - e[0] + 1, e[3] - e[2] + 1, e[5] - e[4] + 1)

    @property
    def cell_dimensions(self):
        return tuple(max(n - 1, 1) for n in self.dimensions)

    @property
    def n_points(self):
        d = self.dimensions
        return d[0] * d[1] * d[2]

    @property
    def n_cells(self):
        d = self.cell_dimensions
        return d[0] * d[1] * d[2]

    def __repr__(self):
        return (f"Grid({self.path}, {self.dimensions} points, point data {list(self.point_data)}, "
                f"cell data {list(self.cell_data)}, time {self.time})")


class _Raw:
    """A file's XML head, parsed, and its appended block (bytes after the ``_`` marker)."""

    def __init__(self, path: Path):
        data = path.read_bytes()
        at = data.find(b"<AppendedData")
        self.appended = b""
        self.appended_encoding = None
        if at >= 0:
            tag_end = data.index(b">", at)
            tag = data[at:tag_end + 1].decode("ascii", "replace")
            self.appended_encoding = "base64" if 'encoding="base64"' in tag else "raw"
            underscore = data.index(b"_", tag_end)
            end = data.rfind(b"</AppendedData>")
            body = data[underscore + 1:end if end > underscore else len(data)]
            self.appended = body.rstrip(b" \n\r\t") if self.appended_encoding == "base64" else body
            root_xml = data[:at] + b"</VTKFile>"
        else:
            root_xml = data
        try:
            self.root = ET.fromstring(root_xml)
        except ET.ParseError as e:
            raise ValueError(f"{path}: not a VTK XML file: {e}") from None
        if self.root.tag != "VTKFile":
            raise ValueError(f"{path}: not a VTK XML file (root <{self.root.tag}>)")
        if self.root.get("compressor"):
            raise ValueError(f"{path}: compressed data ({self.root.get('compressor')}) is not supported")
        self.path = path
        self.endian = "<" if self.root.get("byte_order", "LittleEndian") == "LittleEndian" else ">"
        self.header = "Q" if self.root.get("header_type", "UInt32") == "UInt64" else "I"

    def values(self, el) -> list:
        """The flat list of values of ``<DataArray>`` ``el``."""
        kind = el.get("type", "Float64")
        if kind not in _TYPES:
            raise ValueError(f"{self.path}: DataArray type {kind} is not supported")
        code = _TYPES[kind]
        fmt = el.get("format", "ascii")
        if fmt == "ascii":
            conv = float if code in "fd" else int
            return [conv(x) for x in (el.text or "").split()]
        hsize = struct.calcsize(self.header)
        if fmt == "binary":
            raw = base64.b64decode("".join((el.text or "").split()))
            (nbytes,) = struct.unpack(self.endian + self.header, raw[:hsize])
            block = raw[hsize:hsize + nbytes]
        elif fmt == "appended":
            offset = int(el.get("offset", "0"))
            if self.appended_encoding == "base64":
                # Each array is encoded on its own: the offset counts base64 characters.
                head = base64.b64decode(self.appended[offset:offset + 4 * ((hsize + 2) // 3)])
                (nbytes,) = struct.unpack(self.endian + self.header, head[:hsize])
                chars = 4 * ((hsize + nbytes + 2) // 3)
                block = base64.b64decode(self.appended[offset:offset + chars])[hsize:hsize + nbytes]
            else:
                (nbytes,) = struct.unpack(self.endian + self.header, self.appended[offset:offset + hsize])
                block = self.appended[offset + hsize:offset + hsize + nbytes]
            if len(block) != nbytes:
                raise ValueError(f"{self.path}: array at offset {offset} is cut short")
        else:
            raise ValueError(f"{self.path}: DataArray format {fmt!r} is not supported")
        count = len(block) // struct.calcsize(code)
        return list(struct.unpack(f"{self.endian}{count}{code}", block))


def _extent(text: str):
    e = [int(x) for x in text.split()]
    if len(e) != 6:
        raise ValueError(f"expected an extent of six integers, found {text!r}")
    return e


def _arrays(raw: _Raw, parent) -> dict:
    out = {}
    if parent is None:
        return out
    for el in parent.findall("DataArray"):
        out[el.get("Name", "")] = (int(el.get("NumberOfComponents", "1")), raw.values(el))
    return out


def _piece(path: Path):
    """``(whole extent, piece extent, points, point arrays, cell arrays, field arrays)`` of a .vts,
    arrays as ``(components, flat values)``."""
    raw = _Raw(path)
    grid = raw.root.find("StructuredGrid")
    if grid is None:
        raise ValueError(f"{path}: not a StructuredGrid file (type {raw.root.get('type')})")
    piece = grid.find("Piece")
    if piece is None:
        raise ValueError(f"{path}: no <Piece>")
    whole = _extent(grid.get("WholeExtent", piece.get("Extent")))
    ext = _extent(piece.get("Extent"))
    pts_el = piece.find("Points/DataArray")
    points = (3, raw.values(pts_el)) if pts_el is not None else (3, [])
    return (whole, ext, points, _arrays(raw, piece.find("PointData")),
            _arrays(raw, piece.find("CellData")), _arrays(raw, grid.find("FieldData")))


def _shape(comps: int, flat: list):
    np = _numpy()
    if np is not None:
        a = np.asarray(flat, dtype=float)
        return a if comps == 1 else a.reshape(-1, comps)
    if comps == 1:
        return list(flat)
    return [tuple(flat[i:i + comps]) for i in range(0, len(flat), comps)]


def _dims(e, cells: bool):
    n = (e[1] - e[0] + 1, e[3] - e[2] + 1, e[5] - e[4] + 1)
    return tuple(max(k - 1, 1) for k in n) if cells else n


def _scatter(target: list, whole, ext, comps: int, flat: list, cells: bool) -> None:
    """Copies a piece's flat array into the whole grid's flat array by their extents."""
    W, L = _dims(whole, cells), _dims(ext, cells)
    ox, oy, oz = ext[0] - whole[0], ext[2] - whole[2], ext[4] - whole[4]
    for k in range(L[2]):
        for j in range(L[1]):
            src = (j + L[1] * k) * L[0]
            dst = ((oy + j) + W[1] * (oz + k)) * W[0] + ox
            target[dst * comps:(dst + L[0]) * comps] = flat[src * comps:(src + L[0]) * comps]


def read_vtk(path) -> Grid:
    """A ``.vts`` frame, or a ``.pvts`` master with its pieces put together (see the module
    documentation)."""
    path = Path(path)
    if path.suffix == ".pvd":
        raise ValueError(f"{path}: a collection; read it with read_pvd and each frame with read_vtk")
    head = path.read_bytes()[:4096]
    if b'type="PStructuredGrid"' not in head:
        whole, ext, points, pdata, cdata, fdata = _piece(path)
        return Grid(ext, _shape(*points), {k: _shape(*v) for k, v in pdata.items()},
                    {k: _shape(*v) for k, v in cdata.items()}, {k: v[1] for k, v in fdata.items()}, path)
    raw = _Raw(path)
    master = raw.root.find("PStructuredGrid")
    whole = _extent(master.get("WholeExtent"))
    fdata = {k: v[1] for k, v in _arrays(raw, master.find("FieldData")).items()}
    npts = _dims(whole, False)
    ncells = _dims(whole, True)
    n_p, n_c = npts[0] * npts[1] * npts[2], ncells[0] * ncells[1] * ncells[2]
    points, pdata, cdata = None, {}, {}
    pieces = master.findall("Piece")
    if not pieces:
        raise ValueError(f"{path}: no <Piece> in the master file")
    for pc in pieces:
        source = path.parent / pc.get("Source")
        _, ext, pts, pd, cd, _ = _piece(source)
        if points is None:
            points = [0.0] * (n_p * 3)
        _scatter(points, whole, ext, 3, pts[1], False)
        for name, (comps, flat) in pd.items():
            target = pdata.setdefault(name, (comps, [0.0] * (n_p * comps)))[1]
            _scatter(target, whole, ext, comps, flat, False)
        for name, (comps, flat) in cd.items():
            target = cdata.setdefault(name, (comps, [0.0] * (n_c * comps)))[1]
            _scatter(target, whole, ext, comps, flat, True)
    return Grid(whole, _shape(3, points), {k: _shape(*v) for k, v in pdata.items()},
                {k: _shape(*v) for k, v in cdata.items()}, fdata, path)


def read_pvd(path) -> list[dict]:
    """The frames of a ``.pvd`` collection in file order: ``{"time", "part", "file"}`` with the
    file as an absolute path (part 0: the rubber, part 1: the rigid surface)."""
    path = Path(path)
    root = ET.parse(path).getroot()
    out = []
    for ds in root.iter("DataSet"):
        out.append({"time": float(ds.get("timestep", "nan")), "part": int(ds.get("part", "0")),
                    "file": (path.parent / ds.get("file")).resolve()})
    return out
