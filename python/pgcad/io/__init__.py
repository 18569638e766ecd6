"""Readers and writers of standard formats, one module per format.

``pgcad.io.write(path, shapes, ...)`` and ``pgcad.io.read(path)`` pick the format
from the file suffix. Every writer writes atomically (a temporary file in the
same folder, then a rename), so a failure never leaves a half-written file.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from pgcad.errors import FormatError
from pgcad.io.tempnames import TEMP_SUFFIX, temp_prefix

__all__ = [
    "FormatError",
    "atomic_open",
    "formats",
    "from_geodataframe",
    "read",
    "read_beside",
    "resolve_beside",
    "to_geodataframe",
    "to_shapely",
    "to_trimesh",
    "write",
]


# suffix -> "module:function"; modules are imported on first use.
_WRITERS: dict[str, str] = {
    ".glb": "pgcad.io.gltf:write",
    ".gltf": "pgcad.io.gltf:write",
    ".obj": "pgcad.io.obj:write",
    ".stl": "pgcad.io.stl:write",
    ".ply": "pgcad.io.ply:write",
    ".city.json": "pgcad.io.cityjson:write",
    ".cityjson": "pgcad.io.cityjson:write",
    ".city.jsonl": "pgcad.io.cityjson:write",
    ".jsonl": "pgcad.io.cityjson:write",
    "tileset.json": "pgcad.io.tiles3d:write",
}
_READERS: dict[str, str] = {
    ".glb": "pgcad.io.gltf:read",
    ".gltf": "pgcad.io.gltf:read",
    ".obj": "pgcad.io.obj_read:read",
    ".city.json": "pgcad.io.cityjson:read",
    ".cityjson": "pgcad.io.cityjson:read",
    ".json": "pgcad.io.cityjson:read",
    ".city.jsonl": "pgcad.io.cityjson:read",
    ".jsonl": "pgcad.io.cityjson:read",
    ".osm": "pgcad.io.osm:read",
    ".osm.pbf": "pgcad.io.osm:read",
    ".pbf": "pgcad.io.osm:read",
    ".osm.bz2": "pgcad.io.osm:read",
    ".geojson": "pgcad.io.vector:read",
    ".gpkg": "pgcad.io.vector:read",
    ".shp": "pgcad.io.vector:read",
    ".fgb": "pgcad.io.vector:read",
}


def formats() -> dict[str, list[str]]:
    """The suffixes that :func:`write` and :func:`read` know.

    Examples
    --------
    >>> ".glb" in formats()["write"]
    True
    """
    return {"write": sorted(_WRITERS), "read": sorted(_READERS)}


def _lookup(table: dict[str, str], path: Path, what: str) -> Any:
    name = path.name.lower()
    for suffix in sorted(table, key=len, reverse=True):
        if name.endswith(suffix):
            mod, fn = table[suffix].split(":")
            return getattr(importlib.import_module(mod), fn)
    known = ", ".join(sorted(table))
    raise FormatError(f"cannot {what} {str(path)!r}: unknown file suffix (known: {known})")


def write(path: str | os.PathLike[str], shapes: Iterable[Any], **options: Any) -> Path:
    """Write shapes to ``path``; the format comes from the suffix.

    Parameters
    ----------
    path : str or PathLike
        Output file (``.glb``, ``.gltf``, ``.obj``, ``.stl``, ``.ply``, ``.city.json``).
    shapes : ShapeList or iterable of Shape
        What to export (any selection, e.g. wall sides + roofs, leaving internal faces out).
    **options
        Format options (see each writer).

    Returns
    -------
    Path
        The written file.

    Examples
    --------
    >>> write("model.xyz", [])
    Traceback (most recent call last):
    ...
    pgcad.errors.FormatError: cannot write 'model.xyz': unknown file suffix (known: ...)
    """
    p = Path(path)
    writer = _lookup(_WRITERS, p, "write")
    from pgcad.shapelist import ShapeList

    shapes = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
    if len(shapes) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selection of shapes is empty")
    writer(p, shapes, **options)
    return p


def read(path: str | os.PathLike[str], *, strict: bool = False, **options: Any) -> Any:
    """Read a file into pgcad shapes (a ShapeList in a new model); format from the suffix.

    Nothing in a file is fatal unless the whole file is unreadable: bad features are
    skipped, repaired or have values clamped, each recorded in the
    :class:`~pgcad.io.report.ImportReport` attached as ``model.meta["import_report"]``.

    Parameters
    ----------
    path : str, PathLike or GeoDataFrame
        An OSM (``.osm.pbf``, ``.osm``, ``.osm.bz2``), vector (``.gpkg``, ``.geojson``,
        ``.shp``, ``.fgb``), CityJSON (``.city.json``, ``.city.jsonl``), glTF
        (``.glb``, ``.gltf``) or Wavefront OBJ (``.obj``) file.
        A GeoDataFrame instead of a path goes to :func:`from_geodataframe`.
    strict : bool
        Raise a :class:`~pgcad.errors.FormatError` listing the report's skipped,
        repaired and invalid entries instead of returning shapes with a report.
    **options
        Reader options (see each reader), e.g. ``report=`` (an
        :class:`~pgcad.io.report.ImportReport` to fill).

    Returns
    -------
    ShapeList

    Raises
    ------
    pgcad.errors.FormatError
        The only exception a bad file gives (no such file, unknown suffix, a file that
        cannot be read at all, or with ``strict=True`` any report entry). An unknown
        option raises ``TypeError`` before the file is opened; a bad option value
        (e.g. an unknown OSM kind) a ``FormatError`` too (it is a ``ValueError``).

    Examples
    --------
    >>> import pgcad, pgcad.data
    >>> shapes = read(pgcad.data.demo_path())
    >>> rep = shapes.model.meta["import_report"]
    >>> rep.n_read == len(shapes), rep.n_skipped > 0
    (True, True)
    >>> read(pgcad.data.demo_path(), strict=True)
    Traceback (most recent call last):
    ...
    pgcad.errors.FormatError: cannot read '...': ... entries in the import report (strict): ...
    """
    if is_geodataframe(path):
        return from_geodataframe(path, **options)
    from pgcad.io.report import ImportReport, guarded

    p = Path(path)
    reader = _lookup(_READERS, p, "read")
    if not p.is_file():
        raise FormatError("no such file", path=p)
    rep = options.pop("report", None)
    if rep is None:
        rep = ImportReport(p.name)
    shapes = guarded(reader, p, report=rep, **options)
    if strict:
        bad = [e for e in rep.entries if e.action != "note"]
        if bad:
            shown = "; ".join(str(e) for e in bad[:5]) + ("; ..." if len(bad) > 5 else "")
            raise FormatError(f"{len(bad)} entries in the import report (strict): {shown}", path=p)
    return shapes


def resolve_beside(
    base: str | os.PathLike[str], ref: str, where: str, *, raw: str | None = None
) -> Path:
    """The file ``ref`` names, relative to the folder of ``base``, refused if outside it.

    A model file references its buffers and images by relative paths; a file from
    elsewhere must not make a reader open local files. Refused (as
    :class:`~pgcad.errors.FormatError`): URLs with a scheme (``file:``, ``http:``, ...),
    absolute paths, drive letters, and any path that resolves (``..``, symbolic links)
    outside the folder of ``base``.

    Parameters
    ----------
    base : str or PathLike
        The referencing file.
    ref : str
        The reference (already URI-decoded).
    where : str
        Its place in ``base`` for the message (e.g. the JSON pointer ``/images/0/uri``).
    raw : str, optional
        The reference as written (for the message; default ``ref``).

    Returns
    -------
    Path
        The resolved path (it may not exist).

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> resolve_beside(os.path.join(d, "m.gltf"), "tex/a.png", "/images/0/uri").name
    'a.png'
    >>> resolve_beside(os.path.join(d, "m.gltf"), "../secret.png", "/images/0/uri")
    Traceback (most recent call last):
    ...
    pgcad.errors.FormatError: cannot read '...m.gltf' at /images/0/uri: '../secret.png' is ...
    """
    shown = raw if raw is not None else ref
    why = None
    if "://" in ref or ref.lower().startswith(("file:", "http:", "https:", "ftp:")):
        why = "URLs are not followed (only files beside the model and data: URIs are read)"
    elif ref.startswith(("/", "\\")) or (len(ref) > 1 and ref[1] == ":") or "\0" in ref:
        why = "absolute paths are refused (only files beside the model are read)"
    folder = Path(base).parent.resolve()
    target = (folder / ref).resolve() if why is None else folder
    if why is None and not target.is_relative_to(folder):
        why = "is outside the model's folder (only files beside the model are read)"
        raise FormatError(f"{shown!r} {why}", path=base, where=where)
    if why is not None:
        raise FormatError(f"{shown!r}: {why}", path=base, where=where)
    return target


def read_beside(
    base: str | os.PathLike[str], ref: str, where: str, *, raw: str | None = None
) -> bytes:
    """The bytes of the file ``ref`` beside ``base`` (see :func:`resolve_beside`).

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> _ = open(os.path.join(d, "b.bin"), "wb").write(b"abc")
    >>> read_beside(os.path.join(d, "m.gltf"), "b.bin", "/buffers/0/uri")
    b'abc'
    """
    p = resolve_beside(base, ref, where, raw=raw)
    try:
        return p.read_bytes()
    except OSError as e:
        shown = raw if raw is not None else ref
        raise FormatError(f"cannot read {shown!r}: {e.strerror}", path=base, where=where) from e


def _read_umask() -> int:
    """The process's file mode creation mask (read by setting and restoring it)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: Read once at import: setting the mask to read it is not safe while other threads run.
_UMASK = _read_umask()


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "wb") -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; rename it onto ``path`` only on success.

    Examples
    --------
    >>> import tempfile, os
    >>> d = tempfile.mkdtemp()
    >>> with atomic_open(os.path.join(d, "a.txt"), "w") as f:
    ...     _ = f.write("hello")
    >>> open(os.path.join(d, "a.txt")).read()
    'hello'
    """
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise FormatError(f"cannot write {str(p)!r}: folder {str(folder)!r} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=temp_prefix(p), suffix=TEMP_SUFFIX, dir=folder)
    except OSError as e:
        raise FormatError(f"cannot write {str(p)!r}: {e.strerror}") from e
    try:
        with os.fdopen(fd, mode) as f:
            yield f
        # mkstemp makes the file private (0600); the output gets the usual mode (umask)
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


# GeoPandas / shapely / trimesh bridges (geopandas and trimesh are imported when used);
# importing them registers the ShapeList conversion methods.
from pgcad.io.geopandas import (  # noqa: E402
    from_geodataframe,
    is_geodataframe,
    to_geodataframe,
    to_shapely,
    to_trimesh,
)

# Insert takes asset files (.glb, .gltf, .obj) through this module's reader.
from pgcad.ops.insert import register_asset_reader  # noqa: E402

register_asset_reader((".glb", ".gltf", ".obj"), read)
