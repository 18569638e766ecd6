"""Locating, converting and embedding the models that the viewer shows."""

from __future__ import annotations

import base64
import json
import mimetypes
import os
import posixpath
import struct
import tempfile
import urllib.parse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pgcad.errors import PgcadError

__all__ = [
    "STATIC_DIR",
    "Model",
    "ViewerError",
    "model_bytes",
    "prepare_model",
    "referenced_files",
    "viewer_js",
]

#: Folder of the bundled viewer assets (``viewer.js``, built by ``viewer/build.sh``).
STATIC_DIR = Path(__file__).with_name("static")

GLTF_SUFFIXES = (".glb", ".gltf")


class ViewerError(PgcadError, RuntimeError):
    """A model cannot be shown or rendered (missing file, converter, browser...).

    Examples
    --------
    >>> try:
    ...     prepare_model("no/such/model.glb")
    ... except ViewerError as e:
    ...     print(e)
    no such model file: no/such/model.glb
    >>> issubclass(ViewerError, PgcadError)
    True
    """


@dataclass(frozen=True)
class Model:
    """A model ready to be served: a ``.glb``/``.gltf`` file and what it came from.

    Attributes
    ----------
    path : Path
        The glTF file the viewer loads (the source itself, or a converted copy).
    source : Path
        The file the user named.
    converted : bool
        True when ``path`` was written by :func:`pgcad.io.write`.

    Examples
    --------
    >>> import tempfile, pgcad, pgcad.io
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
    ...                           closed=True))
    >>> glb = pgcad.io.write(Path(tempfile.mkdtemp()) / "tri.glb", pgcad.ShapeList([f]))
    >>> m = Model(Path(glb), Path(glb))
    >>> m.path.suffix, m.converted
    ('.glb', False)
    """

    path: Path
    source: Path
    converted: bool = False


def viewer_js() -> str:
    """Return the text of the bundled viewer script.

    Raises
    ------
    ViewerError
        If ``static/viewer.js`` is missing (rebuild it with ``bash viewer/build.sh``).

    Examples
    --------
    >>> js = viewer_js()
    >>> len(js) > 100_000, "pgcadReady" in js
    (True, True)
    """
    js = STATIC_DIR / "viewer.js"
    if not js.is_file():
        raise ViewerError(f"{js} is missing: rebuild it with `bash viewer/build.sh`")
    return js.read_text(encoding="utf-8")


def _convert(source: Path | Any, out: Path) -> None:
    """Write ``source`` (a file pgcad.io reads, or shapes) as GLB to ``out``."""
    try:
        from pgcad import io as pgcad_io

        read, write = pgcad_io.read, pgcad_io.write
    except (ImportError, AttributeError) as exc:
        what = f"{source}" if isinstance(source, Path) else type(source).__name__
        raise ViewerError(
            f"cannot convert {what} to glTF: pgcad.io.read/write is not available ({exc}); "
            "give the viewer a .glb or .gltf file"
        ) from exc
    try:
        shapes = read(source) if isinstance(source, Path) else source
    except ImportError as exc:
        raise ViewerError(
            f"cannot read {source}: its pgcad.io reader is not available ({exc})"
        ) from exc
    except Exception as exc:
        raise ViewerError(f"cannot read {source}: {exc}") from exc
    try:
        write(out, shapes)
    except ImportError as exc:
        raise ViewerError(
            f"cannot write glTF: pgcad.io's glTF writer is not available ({exc})"
        ) from exc
    except Exception as exc:
        raise ViewerError(f"converting {source} to glTF failed: {exc}") from exc
    if not out.is_file():
        raise ViewerError(f"pgcad.io.write did not produce {out}")


def prepare_model(
    path: str | os.PathLike[str], workdir: str | os.PathLike[str] | None = None
) -> Model:
    """Return a servable glTF model for ``path``, converting other formats first.

    Parameters
    ----------
    path : str or PathLike
        A ``.glb``/``.gltf`` file, or any format that :func:`pgcad.io.read` reads
        (e.g. ``.city.json``), which is converted through :func:`pgcad.io.write`.
    workdir : str or PathLike, optional
        Folder for the converted ``.glb`` (a new temporary folder when omitted; the
        caller removes it).

    Returns
    -------
    Model
        The file to load and where it came from.

    Raises
    ------
    ViewerError
        If the file does not exist or cannot be converted.

    Examples
    --------
    >>> import tempfile, pgcad, pgcad.io
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
    ...                           closed=True))
    >>> d = Path(tempfile.mkdtemp())
    >>> src = pgcad.io.write(d / "tri.city.json", pgcad.ShapeList([f]))
    >>> m = prepare_model(src, workdir=d)  # CityJSON: converted to GLB in workdir
    >>> m.path.name, m.source.name, m.converted
    ('tri.glb', 'tri.city.json', True)
    >>> prepare_model(m.path).converted  # a glTF file is served as it is
    False
    """
    source = Path(path).expanduser().resolve()
    if not source.is_file():
        raise ViewerError(f"no such model file: {path}")
    if source.suffix.lower() in GLTF_SUFFIXES:
        return Model(source, source)
    out_dir = Path(workdir) if workdir is not None else Path(tempfile.mkdtemp(prefix="pgcad-view-"))
    name = source.name.split(".")[0] or "model"
    out = out_dir / f"{name}.glb"
    _convert(source, out)
    return Model(out, source, converted=True)


def _gltf_json(path: Path) -> dict[str, Any]:
    """The JSON document of a ``.gltf`` file or of a GLB's JSON chunk ({} if unreadable)."""
    try:
        data = path.read_bytes()
        if data[:4] == b"glTF":
            (length, kind) = struct.unpack("<II", data[12:20])
            if kind != 0x4E4F534A:  # "JSON"
                return {}
            data = data[20 : 20 + length]
        doc = json.loads(data)
    except (OSError, ValueError, struct.error):
        return {}
    return doc if isinstance(doc, dict) else {}


def referenced_files(path: str | os.PathLike[str]) -> dict[str, Path]:
    """The files a glTF model may load: itself and the relative buffer and image URIs it
    names that resolve inside its own folder (absolute paths, ``..`` escapes, symlinks out
    of the folder, ``file:``/network URLs and ``data:`` URIs are left out).

    Parameters
    ----------
    path : str or PathLike
        A ``.glb`` or ``.gltf`` file.

    Returns
    -------
    dict of str to Path
        The URL path below the model's folder (percent-decoded, normalised) -> the file.

    Examples
    --------
    >>> import json, tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> (d / "m.bin").write_bytes(b"1234")
    4
    >>> doc = {"buffers": [{"uri": "m.bin"}, {"uri": "../x.bin"}, {"uri": "/etc/passwd"}]}
    >>> _ = (d / "m.gltf").write_text(json.dumps(doc))
    >>> sorted(referenced_files(d / "m.gltf"))
    ['m.bin', 'm.gltf']
    """
    model = Path(path).resolve()
    root = model.parent
    files = {model.name: model}
    doc = _gltf_json(model)
    for item in [*doc.get("buffers", []), *doc.get("images", [])]:
        uri = item.get("uri") if isinstance(item, dict) else None
        if not isinstance(uri, str) or not uri or uri.startswith("data:"):
            continue
        if urllib.parse.urlsplit(uri).scheme or uri.startswith(("/", "\\")):
            continue  # file:, http:, absolute paths
        rel = posixpath.normpath(urllib.parse.unquote(uri))
        if rel.startswith("../") or rel == ".." or "\\" in rel:
            continue
        target = (root / rel).resolve()
        if root in target.parents and target.is_file():
            files[rel] = target
    return files


def _inline_gltf(path: Path) -> bytes:
    """A ``.gltf`` file with its external buffers and images turned into data URIs."""
    doc = json.loads(path.read_text(encoding="utf-8"))
    refs = referenced_files(path)
    for item in [*doc.get("buffers", []), *doc.get("images", [])]:
        uri = item.get("uri")
        if not uri or uri.startswith("data:"):
            continue
        ref = refs.get(posixpath.normpath(urllib.parse.unquote(uri)))
        if ref is None:
            raise ViewerError(
                f"{path} refers to {uri!r}: missing, or not a relative path inside its folder"
            )
        mime = item.get("mimeType") or mimetypes.guess_type(ref.name)[0]
        mime = mime or "application/octet-stream"
        item["uri"] = f"data:{mime};base64," + base64.b64encode(ref.read_bytes()).decode("ascii")
    return json.dumps(doc, separators=(",", ":")).encode("utf-8")


def model_bytes(model: Any) -> bytes:
    """Return a self-contained glTF (GLB bytes, or ``.gltf`` JSON bytes) for ``model``.

    Parameters
    ----------
    model : bytes, str, PathLike or shapes
        GLB/glTF bytes; a path to a ``.glb``/``.gltf`` (external resources are
        inlined) or any file :func:`pgcad.io.read` reads; or shapes that
        :func:`pgcad.io.write` accepts.

    Returns
    -------
    bytes
        Data that three.js's ``GLTFLoader.parse`` loads with no other request.

    Examples
    --------
    >>> import pgcad
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
    ...                           closed=True))
    >>> data = model_bytes(pgcad.ShapeList([f]))  # shapes: written as GLB
    >>> data[:4], model_bytes(data) == data
    (b'glTF', True)
    """
    if isinstance(model, bytes | bytearray | memoryview):
        return bytes(model)
    with tempfile.TemporaryDirectory(prefix="pgcad-view-") as tmp:
        if isinstance(model, str | os.PathLike):
            m = prepare_model(model, tmp)
            path = m.path
        else:
            path = Path(tmp) / "model.glb"
            _convert(model, path)
        if path.suffix.lower() == ".gltf":
            return _inline_gltf(path)
        return path.read_bytes()
