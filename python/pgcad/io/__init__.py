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

from pgcad.errors import PgcadError
from pgcad.io.tempnames import TEMP_SUFFIX, temp_prefix

__all__ = ["FormatError", "atomic_open", "formats", "read", "write"]


class FormatError(PgcadError, ValueError):
    """A file could not be written or read: unknown suffix, bad content, empty selection."""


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
}
_READERS: dict[str, str] = {
    ".glb": "pgcad.io.gltf:read",
    ".gltf": "pgcad.io.gltf:read",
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
    pgcad.io.FormatError: cannot write 'model.xyz': unknown file suffix (known: ...)
    """
    p = Path(path)
    writer = _lookup(_WRITERS, p, "write")
    from pgcad.shapelist import ShapeList

    shapes = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
    if len(shapes) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selection of shapes is empty")
    writer(p, shapes, **options)
    return p


def read(path: str | os.PathLike[str], **options: Any) -> Any:
    """Read a file into pgcad shapes (a ShapeList in a new model); format from the suffix."""
    p = Path(path)
    reader = _lookup(_READERS, p, "read")
    if not p.exists():
        raise FormatError(f"cannot read {str(p)!r}: no such file")
    return reader(p, **options)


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
