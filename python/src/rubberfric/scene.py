"""Scenes: a path, TOML text or a dict; ``section.key`` overrides; the scene as the binary
resolves it.

A scene is given as

* ``None``: the default scene embedded in the binary (``rubberfric scene --default``);
* a :class:`pathlib.Path`, or a string naming an existing file;
* a string of TOML text (any string that contains a newline or ``=`` and is not a file name);
* a dict in the layout of the TOML document (``{"loading": {"velocity": 2.0}, ...}``).

Overrides (``set={"loading.velocity": 2.0}``) are applied to the parsed TOML document, which is
then written out again: comments of the original file are not kept, values are. A dotted key
must exist in the scene as ``rubberfric scene --resolve`` prints it (every default filled in);
optional keys that the resolved scene leaves out while unset (``contact.friction``,
``output.contact_face``, …) are accepted when the binary accepts the scene with them. Anything
else raises :class:`SceneKeyError` naming the key.
"""

from __future__ import annotations

import copy
import difflib
import json
import math
import os
import re
import tempfile
import tomllib
from pathlib import Path

from ._binary import RubberfricError, call

RESOLVED_FORMAT = "rubberfric resolved scene"

# Scene keys that name files, relative to the scene file's folder: a scene written elsewhere
# (with overrides, to a temporary folder) gets them as absolute paths.
FILE_KEYS = (("contact", "friction", "file"), ("roughness", "file"))


class SceneError(ValueError):
    """A scene that cannot be read or written (not TOML, not a file, a value without TOML form)."""


class SceneKeyError(SceneError):
    """An override whose key the scene does not have; ``key`` is the dotted key."""

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(f"set {key!r}: {message}")


class Scene:
    """A scene document: ``doc`` (the TOML as nested dicts), ``origin`` (the folder that relative
    file names in it are relative to) and ``path`` (the file it was read from, if any, and not
    changed since)."""

    def __init__(self, doc: dict | None, origin: Path, path: Path | None = None, default: bool = False):
        self.doc = doc
        self.origin = origin
        self.path = path
        self.default = default

    def text(self) -> str:
        return to_toml(self.doc)


def _looks_like_toml(s: str) -> bool:
    return "\n" in s or "=" in s


def load(scene, binary=None) -> Scene:
    """The :class:`Scene` of any accepted form (see the module documentation)."""
    if scene is None:
        return Scene(None, Path.cwd(), None, default=True)
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, dict):
        return Scene(copy.deepcopy(scene), Path.cwd())
    if isinstance(scene, os.PathLike) or (isinstance(scene, str) and not _looks_like_toml(scene)):
        path = Path(scene)
        try:
            text = path.read_text()
        except OSError as e:
            raise SceneError(f"{path}: cannot read the scene file: {e}") from None
        return Scene(parse(text, str(path)), path.resolve().parent, path)
    if isinstance(scene, str):
        return Scene(parse(scene, "<scene text>"), Path.cwd())
    raise SceneError(f"a scene is a path, TOML text, a dict or None, not {type(scene).__name__}")


def parse(text: str, name: str = "<scene>") -> dict:
    """TOML text → nested dict."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SceneError(f"{name}: not valid TOML: {e}") from None


def default_text(binary=None) -> str:
    """The default scene embedded in the binary, as it prints it (``rubberfric scene --default``)."""
    return call(["scene", "--default"], binary=binary)[1]


# --- TOML output -------------------------------------------------------------------------------

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: str) -> str:
    return k if _BARE_KEY.match(k) else json.dumps(k, ensure_ascii=False)


def toml_value(v) -> str:
    """One TOML value: booleans, integers, floats (round-trip), strings, arrays, inline tables."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {toml_value(x)}" for k, x in v.items()) + " }"
    if hasattr(v, "item"):  # a numpy scalar
        return toml_value(v.item())
    raise SceneError(f"no TOML form for {v!r} ({type(v).__name__})")


def to_toml(doc: dict) -> str:
    """TOML text of a scene document: top-level keys first, then one ``[section]`` per table
    (tables inside a section as inline tables, arrays of tables as arrays of inline tables)."""
    lines = [f"{_key(k)} = {toml_value(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    for k, v in doc.items():
        if isinstance(v, dict):
            lines.append(f"\n[{_key(k)}]")
            lines += [f"{_key(kk)} = {toml_value(vv)}" for kk, vv in v.items()]
    return "\n".join(lines) + "\n"


# --- overrides ---------------------------------------------------------------------------------

def _parse_assignment(item: str):
    """``"section.key=value"`` → ``("section.key", value)``, the value read as TOML (a bare word
    that is not TOML is taken as a string)."""
    if "=" not in item:
        raise SceneError(f"override {item!r}: expected section.key=value")
    key, raw = item.split("=", 1)
    key, raw = key.strip(), raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def normalize_overrides(overrides) -> dict:
    """``{"section.key": value}`` from a dict or from an iterable of ``"section.key=value"``."""
    if not overrides:
        return {}
    if isinstance(overrides, dict):
        return dict(overrides)
    if isinstance(overrides, str):
        overrides = [overrides]
    return dict(_parse_assignment(item) for item in overrides)


def _suggest(word: str, choices) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def check_key(resolved_scene: dict, key: str) -> bool:
    """Whether ``key`` exists in the resolved scene (``resolved["scene"]``). A key that the
    resolved scene does not have raises :class:`SceneKeyError` when its section does not exist
    either; a missing key in an existing section returns False (it may be an optional key that
    the resolved scene leaves out while unset)."""
    parts = key.split(".")
    if any(not p for p in parts):
        raise SceneKeyError(key, "expected section.key (or a top-level key such as title)")
    node = resolved_scene
    for depth, part in enumerate(parts):
        if not isinstance(node, dict):
            where = ".".join(parts[:depth])
            raise SceneKeyError(key, f"{where} is a value ({toml_value(node)}), not a table")
        if part not in node:
            if depth == 0 and len(parts) > 1:
                sections = sorted(k for k, v in resolved_scene.items() if isinstance(v, dict))
                raise SceneKeyError(
                    key, f"the scene has no section [{part}]{_suggest(part, sections)}; its "
                         f"sections, as resolved by `rubberfric scene --resolve`: {', '.join(sections)}")
            if depth == 0:
                keys = sorted(k for k, v in resolved_scene.items() if not isinstance(v, dict))
                raise SceneKeyError(key, f"the scene has no top-level key {part!r}"
                                         f"{_suggest(part, keys)}; top-level keys: {', '.join(keys)}")
            return False
        node = node[part]
        if node is None and depth < len(parts) - 1:
            return True  # an unset optional table: its keys are the binary's to check
    return True


def set_key(doc: dict, key: str, value) -> None:
    """Sets dotted ``key`` in the document, creating the tables on the way."""
    parts = key.split(".")
    node = doc
    for i, part in enumerate(parts[:-1]):
        child = node.get(part)
        if not isinstance(child, dict):
            if child is not None:
                raise SceneKeyError(key, f"{'.'.join(parts[:i + 1])} is a value in the scene, not a table")
            child = node[part] = {}
        node = child
    node[parts[-1]] = copy.deepcopy(value)


def _coerce(value, resolved_value):
    """An integer where the resolved scene has a float stays a number of the same kind as there."""
    if isinstance(resolved_value, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def _lookup(tree, parts):
    for p in parts:
        if not isinstance(tree, dict) or p not in tree:
            return None
        tree = tree[p]
    return tree


def _absolute_files(doc: dict, origin: Path) -> None:
    for parts in FILE_KEYS:
        holder = _lookup(doc, parts[:-1])
        if isinstance(holder, dict) and isinstance(holder.get(parts[-1]), str):
            f = Path(holder[parts[-1]])
            if not f.is_absolute():
                holder[parts[-1]] = str((origin / f).resolve())


class Prepared:
    """A scene ready for the command line: ``arg`` is the file to name (None: the embedded
    default). Use as a context manager; a scene written for the call is removed afterwards."""

    def __init__(self, arg: str | None, tmp: tempfile.TemporaryDirectory | None, doc: dict | None,
                 label: str | None = None):
        self.arg, self._tmp, self.doc, self.label = arg, tmp, doc, label

    def __enter__(self):
        return self

    def explain(self, error: RubberfricError) -> RubberfricError:
        """``error`` with the temporary file's name replaced by what it holds (its ``stderr``
        stays as the binary printed it)."""
        if self._tmp is None or not self.label or self.arg not in str(error):
            return error
        return RubberfricError(str(error).replace(self.arg, self.label), command=error.command,
                               returncode=error.returncode, stderr=error.stderr, stdout=error.stdout)

    def __exit__(self, *exc):
        if self._tmp is not None:
            self._tmp.cleanup()


def _write_temp(doc: dict, origin: Path, label: str | None = None) -> Prepared:
    doc = copy.deepcopy(doc)
    _absolute_files(doc, origin)
    tmp = tempfile.TemporaryDirectory(prefix="rubberfric-scene-")
    path = Path(tmp.name) / "scene.toml"
    path.write_text(to_toml(doc))
    return Prepared(str(path), tmp, doc, label)


def _label(sc: Scene, overrides: dict) -> str:
    what = ("the default scene" if sc.default else f"the scene {sc.path}" if sc.path is not None
            else "the scene given as TOML text or a dict")
    return f"<{what}, rewritten{' with set=' + repr(overrides) if overrides else ''}>"


def prepare(scene=None, overrides=None, binary=None) -> Prepared:
    """The scene with its overrides, as a file for the binary (see :class:`Prepared`). Every
    override key is checked against the scene as resolved by the binary."""
    sc = load(scene, binary)
    overrides = normalize_overrides(overrides)
    if not overrides:
        if sc.default:
            return Prepared(None, None, None)
        if sc.path is not None:
            return Prepared(str(sc.path), None, sc.doc)
        return _write_temp(sc.doc, sc.origin, _label(sc, {}))
    doc = parse(default_text(binary), "<default scene>") if sc.default else copy.deepcopy(sc.doc)
    with (_write_temp(doc, sc.origin) if sc.path is None else Prepared(str(sc.path), None, doc)) as base:
        resolved = _resolve_file(base.arg, binary)["scene"]
    unchecked = []
    for key, value in overrides.items():
        if not check_key(resolved, key):
            unchecked.append(key)
        set_key(doc, key, _coerce(value, _lookup(resolved, key.split("."))))
    prepared = _write_temp(doc, sc.origin, _label(sc, overrides))
    if unchecked:
        try:
            _resolve_file(prepared.arg, binary)
        except RubberfricError as e:
            message = "\n".join(ln for ln in e.stderr.splitlines() if ln.strip()) or str(e)
            for key in unchecked:
                name = key.split(".")[-1]
                m = re.search(rf"unknown field `{re.escape(name)}`(?:, expected (?:one of )?(.*))?", message)
                if m:
                    prepared.__exit__()
                    section = key.rsplit(".", 1)[0]
                    keys = re.findall(r"`([^`]+)`", m.group(1) or "") or sorted(
                        _lookup(resolved, section.split(".")) or {})
                    raise SceneKeyError(
                        key, f"[{section}] has no key {name!r}{_suggest(name, keys)}: it is not in "
                             f"the scene as resolved by `rubberfric scene --resolve`, and the binary "
                             f"rejects it; the keys of [{section}]: {', '.join(keys)}") from None
            prepared.__exit__()
            raise prepared.explain(e) from None
    return prepared


def error_summary(stderr: str) -> str:
    for line in stderr.splitlines():
        if line.startswith("rubberfric: error:"):
            return line.removeprefix("rubberfric: error:").strip()
    return stderr.strip().splitlines()[-1] if stderr.strip() else ""


# --- resolution --------------------------------------------------------------------------------

def _resolve_file(arg: str | None, binary=None) -> dict:
    out = call(["scene", "--resolve"] + ([arg] if arg is not None else []), binary=binary)[1]
    try:
        doc = json.loads(out)
    except json.JSONDecodeError as e:
        raise RubberfricError(f"rubberfric scene --resolve printed no JSON document: {e}",
                              stdout=out) from None
    if not isinstance(doc, dict) or doc.get("format") != RESOLVED_FORMAT:
        raise RubberfricError(f"rubberfric scene --resolve: expected a document of format "
                              f"{RESOLVED_FORMAT!r}", stdout=out)
    return doc


def resolve(scene=None, set=None, binary=None) -> dict:
    """The scene (with the overrides ``set``) as the binary resolves it: the JSON document of
    ``rubberfric scene --resolve`` (``scene``: every key with its default filled in; ``derived``:
    penalty stiffness, gap tolerance, element counts, time step, dimensionless groups, …;
    ``warnings``)."""
    with prepare(scene, set, binary) as p:
        try:
            return _resolve_file(p.arg, binary)
        except RubberfricError as e:
            raise p.explain(e) from None
