"""glTF binary containers: the GLB chunks, the buffer the writer fills with accessors,
and the reader's parsed document with its buffers and accessor decoding.
"""

from __future__ import annotations

import base64
import json
import os
import struct
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.io import FormatError, read_beside

FLOAT, _UINT8, UINT16, UINT32 = 5126, 5121, 5123, 5125


ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


GLB_MAGIC, JSON_CHUNK, BIN_CHUNK = 0x46546C67, 0x4E4F534A, 0x004E4942


# ----------------------------------------------------------------------------- buffer
#: The zero bytes that align a view (index: their number).
_PADS = [memoryview(b"\0" * k) for k in range(8)]


class Buffer:
    """The binary buffer being assembled: aligned parts, written without concatenation."""

    def __init__(self) -> None:
        self.parts: list[memoryview] = []
        self.size = 0
        self.views: list[dict[str, Any]] = []

    def view(self, data: bytes | memoryview | NDArray[Any], **extra: Any) -> int:
        """Append ``data`` (8-byte aligned) as a new buffer view; return its index.

        Examples
        --------
        >>> b = Buffer()
        >>> b.view(b"abc"), b.view(np.zeros(2, np.float32), target=ARRAY_BUFFER), b.size
        (0, 1, 16)
        >>> b.views[1]
        {'buffer': 0, 'byteOffset': 8, 'byteLength': 8, 'target': 34962}
        """
        size = self.size
        pad = -size % 8
        if pad:
            self.parts.append(_PADS[pad])
            size += pad
        if isinstance(data, np.ndarray):
            mv = np.ascontiguousarray(data).data.cast("B")
        elif type(data) is memoryview and data.format == "B" and data.contiguous:
            mv = data  # (a table's text and offsets: slices of one byte buffer each)
        else:
            mv = memoryview(data).cast("B")
        n = mv.nbytes
        view = {"buffer": 0, "byteOffset": size, "byteLength": n}
        if extra:
            view.update(extra)
        self.views.append(view)
        self.parts.append(mv)
        self.size = size + n
        return len(self.views) - 1

    def view_pair(self, first: memoryview, second: memoryview) -> int:
        """Append two byte views (1-D contiguous ``"B"`` memoryviews, a STRING property's
        values and offsets), each 8-byte aligned; return the index of the first.

        Examples
        --------
        >>> b = Buffer()
        >>> b.view_pair(memoryview(b"abc"), memoryview(b"\\0\\3")), b.size, b.views[1]["byteOffset"]
        (0, 10, 8)
        """
        size, parts, views = self.size, self.parts, self.views
        for mv in (first, second):
            pad = -size % 8
            if pad:
                parts.append(_PADS[pad])
                size += pad
            n = mv.nbytes
            views.append({"buffer": 0, "byteOffset": size, "byteLength": n})
            parts.append(mv)
            size += n
        self.size = size
        return len(views) - 2

    def padded_size(self) -> int:
        return self.size + (-self.size) % 4

    def tail(self) -> bytes:
        return b"\0" * ((-self.size) % 4)

    def tobytes(self) -> bytes:
        return b"".join(self.parts) + self.tail()


#: Buffers handed to one ``writev`` (POSIX guarantees at least 16; Linux takes 1024).
_IOV_MAX = 1024


def write_parts(f: Any, parts: list[memoryview | bytes]) -> None:
    """Write many buffers to a binary file in order: one ``os.writev`` per 1024 of them
    (a tile's hundreds of property arrays are otherwise a system call each), or one
    ``write`` each where the file has no descriptor.

    Examples
    --------
    >>> import io
    >>> f = io.BytesIO()
    >>> write_parts(f, [b"ab", memoryview(b"cd")])
    >>> f.getvalue()
    b'abcd'
    """
    try:
        fd = f.fileno()
    except (AttributeError, OSError, ValueError):
        fd = None
    if fd is None or not hasattr(os, "writev"):
        for part in parts:
            f.write(part)
        return
    f.flush()  # what was written through the file object goes first
    for i in range(0, len(parts), _IOV_MAX):
        batch = parts[i : i + _IOV_MAX]
        done = os.writev(fd, batch)
        # a short write (rare on files): the rest, buffer by buffer
        for part in batch:
            mv = memoryview(part).cast("B")
            if done >= mv.nbytes:
                done -= mv.nbytes
                continue
            mv = mv[done:]
            done = 0
            while mv.nbytes:
                mv = mv[os.write(fd, mv) :]


def document_bytes(doc: dict[str, Any], big: dict[str, str]) -> list[bytes]:
    """The JSON text in pieces: ``doc`` plus the pre-rendered arrays of ``big``."""
    s = json.dumps(doc, separators=(",", ":"), allow_nan=False, ensure_ascii=False)
    out = [s[:-1].encode("utf-8")]
    for k, v in big.items():
        out.append(f',"{k}":['.encode())
        out.append(v.encode("utf-8"))
        out.append(b"]")
    out.append(b"}")
    return out


# ----------------------------------------------------------------------------- reader
_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


_DTYPES = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}


_NORM = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}


class GltfDocument:
    """A parsed glTF document with its buffers and an accessor reader."""

    def __init__(self, path: Path) -> None:
        raw = path.read_bytes()
        self.path = path
        self.folder = path.parent.resolve()
        binary: bytes | None = None
        if raw[:4] == b"glTF":
            if len(raw) < 20:
                raise FormatError(f"{str(path)!r}: truncated GLB header")
            _magic, version, length = struct.unpack_from("<III", raw, 0)
            if version != 2:
                raise FormatError(f"{str(path)!r}: GLB version {version} (only 2 is supported)")
            off, js = 12, None
            while off + 8 <= min(length, len(raw)):
                clen, ctype = struct.unpack_from("<II", raw, off)
                chunk = raw[off + 8 : off + 8 + clen]
                if ctype == JSON_CHUNK:
                    js = chunk
                elif ctype == BIN_CHUNK and binary is None:
                    binary = chunk
                off += 8 + clen
            if js is None:
                raise FormatError(f"{str(path)!r}: GLB without a JSON chunk")
            where = "byte 20 (the JSON chunk)"
        else:
            js, where = raw, "byte 0"
        try:
            text = js.decode("utf-8")
        except UnicodeDecodeError as e:
            raise FormatError(f"the glTF JSON is not UTF-8 ({e.reason} at its byte {e.start})",
                              path=path, where=where) from e  # fmt: skip
        try:
            self.doc: dict[str, Any] = json.loads(text)
        except (json.JSONDecodeError, RecursionError) as e:
            raise FormatError(f"invalid glTF JSON ({e})", path=path, where=where) from e
        asset = self.doc.get("asset") if isinstance(self.doc, dict) else None
        if not isinstance(asset, dict) or not str(asset.get("version", "")).startswith("2"):
            raise FormatError("not a glTF 2.0 asset", path=path, where="/asset/version")
        self.buffers: list[bytes] = []
        bufs = self.doc.get("buffers", [])
        for i, b in enumerate(bufs if isinstance(bufs, list) else []):
            uri = b.get("uri") if isinstance(b, dict) else None
            if uri is None:
                if binary is None:
                    raise FormatError("buffer has no data", path=path, where=f"/buffers/{i}")
                self.buffers.append(binary)
            else:
                self.buffers.append(self.uri(uri, f"/buffers/{i}/uri"))

    def uri(self, uri: Any, where: str) -> bytes:
        """The bytes of a ``data:`` URI, or of a file in the model's own folder.

        Absolute paths, ``..`` escapes, ``file:`` and network URLs are refused (a
        model from elsewhere must not read local files)."""
        if not isinstance(uri, str):
            raise FormatError("the URI is not a string", path=self.path, where=where)
        if uri.startswith("data:"):
            head, _, data = uri.partition(",")
            try:
                return base64.b64decode(data) if head.endswith(";base64") else data.encode()
            except ValueError as e:
                raise FormatError(f"bad base64 data URI ({e})", path=self.path, where=where) from e
        from urllib.parse import unquote

        return read_beside(self.path, unquote(uri), where, raw=uri)

    def view_bytes(self, i: int) -> tuple[bytes, int, int | None]:
        bv = self.doc["bufferViews"][i]
        buf = self.buffers[bv["buffer"]]
        off = bv.get("byteOffset", 0)
        return buf, off, bv.get("byteStride")

    def accessor(self, i: int) -> NDArray[Any]:
        """``(count, components)`` array of an accessor (normalized ints scaled to floats)."""
        a = self.doc["accessors"][i]
        k = _COMPONENTS[a["type"]]
        ct = a["componentType"]
        dt = np.dtype(_DTYPES[ct])
        count = a["count"]
        if "bufferView" in a:
            buf, off, stride = self.view_bytes(a["bufferView"])
            off += a.get("byteOffset", 0)
            item = dt.itemsize * k
            stride = stride or item
            if stride == item:
                out = np.frombuffer(buf, dtype=dt, count=count * k, offset=off).reshape(count, k)
            else:
                rows = np.frombuffer(
                    buf, dtype=np.uint8, count=stride * (count - 1) + item, offset=off
                )
                idx = (np.arange(count) * stride)[:, None] + np.arange(item)[None, :]
                out = rows[idx].copy().view(dt).reshape(count, k)
        else:
            out = np.zeros((count, k), dtype=dt)
        sparse = a.get("sparse")
        if sparse:
            out = out.copy()
            si = sparse["indices"]
            buf, off, _ = self.view_bytes(si["bufferView"])
            ind = np.frombuffer(
                buf,
                dtype=_DTYPES[si["componentType"]],
                count=sparse["count"],
                offset=off + si.get("byteOffset", 0),
            )
            sv = sparse["values"]
            buf, off, _ = self.view_bytes(sv["bufferView"])
            vals = np.frombuffer(
                buf, dtype=dt, count=sparse["count"] * k, offset=off + sv.get("byteOffset", 0)
            ).reshape(-1, k)
            out[ind.astype(np.int64)] = vals
        if a.get("normalized") and ct in _NORM:
            return np.maximum(out.astype(np.float64) / _NORM[ct], -1.0)
        return out

    def image(self, i: int) -> bytes:
        im = self.doc["images"][i]
        if "bufferView" in im:
            buf, off, _ = self.view_bytes(im["bufferView"])
            return buf[off : off + self.doc["bufferViews"][im["bufferView"]]["byteLength"]]
        return self.uri(im.get("uri"), f"/images/{i}/uri")


def position_rounding(accessor: dict[str, Any], values: NDArray[np.float64]) -> NDArray[np.float64]:
    """How far each position read from an accessor may be off the point it was written
    for: the rounding of its component type.

    float32 rounds each coordinate to within ``2**-24`` of its magnitude (so a small face
    far from the origin is rounded by much more than its own size would suggest);
    integer types (KHR_mesh_quantization) to half a step.

    Parameters
    ----------
    accessor : dict
        The accessor's JSON object (its ``componentType`` and ``normalized``).
    values : (n, 3) float64
        The positions read from it (before any node transform).

    Returns
    -------
    (n,) float64
        The bound, in the accessor's units (times the transform's gain once placed).

    Examples
    --------
    >>> p = np.array([[385000.0, 0, 0], [1.0, 0, 0]])
    >>> position_rounding({"componentType": 5126}, p).round(9).tolist()
    [0.022947788, 6e-08]
    >>> position_rounding({"componentType": 5123, "normalized": True}, p[:1]).round(7).tolist()
    [1.32e-05]
    """
    ct = accessor.get("componentType", 5126)
    n = len(values)
    if ct == 5126:
        return np.asarray(2.0**-24 * np.linalg.norm(values, axis=1), dtype=np.float64)
    step = 1.0 / _NORM[ct] if accessor.get("normalized") and ct in _NORM else 1.0
    return np.full(n, 0.5 * np.sqrt(3.0) * step)
