"""Array files: named numpy arrays in one file, mapped into memory rather than read.

A tiled run's cache holds a whole region's features, and each tile takes a few
thousand rows of them. An array file lets a tile do that without reading the file: its
arrays are views of one read-only memory map, so a tile touches the pages of its own
rows only, the operating system shares those pages between the worker processes of a
machine, and opening the file costs one ``mmap`` and a short JSON header, whatever the
number of arrays (a ``.npy`` file per array costs a header parse and a map each, ``.npz``
a read of every member).

The layout: the 8 bytes ``PGCADARR``, the header's length (little-endian uint64), the
header (UTF-8 JSON: per array its dtype, shape and offset), then each array's bytes,
C order, at an offset that is a multiple of 64. :func:`write_arrays` writes the file
atomically (a temporary name renamed into place); :func:`map_arrays` checks the header
against the file's size and refuses anything else with one error naming the file.

Examples
--------
>>> import os, tempfile
>>> p = os.path.join(tempfile.mkdtemp(), "a.arrays")
>>> write_arrays(p, {"ids": np.arange(5), "xy": np.ones((2, 2), np.float32)})
>>> with map_arrays(p) as a:
...     sorted(a), a["ids"][[1, 3]].tolist(), a["xy"].shape, a["ids"].flags.writeable
(['ids', 'xy'], [1, 3], (2, 2), False)
"""

from __future__ import annotations

import json
import mmap
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.errors import FormatError
from pgcad.io import atomic_open

__all__ = ["MappedArrays", "map_arrays", "write_arrays"]

_MAGIC = b"PGCADARR"
_ALIGN = 64
#: Dtypes an array file holds (no objects: the file is plain bytes).
_KINDS = frozenset("biuf")


def _aligned(n: int) -> int:
    return -(-n // _ALIGN) * _ALIGN


def write_arrays(path: str | os.PathLike[str], arrays: Mapping[str, Any]) -> None:
    """Write named arrays to one array file, atomically.

    Parameters
    ----------
    path : str or PathLike
    arrays : mapping of str to array_like
        Booleans, integers or floats of any shape (each stored little-endian).

    Raises
    ------
    ValueError
        For an array of another dtype (objects, strings).

    Examples
    --------
    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "b.arrays")
    >>> write_arrays(p, {"empty": np.zeros(0, np.uint8), "flag": np.array([True])})
    >>> with map_arrays(p) as a:
    ...     a["empty"].tolist(), a["flag"].tolist()
    ([], [True])
    """
    items = []
    header: dict[str, Any] = {}
    offset = 0
    for name, value in arrays.items():
        a = np.asarray(value)
        if a.dtype.kind not in _KINDS:
            raise ValueError(f"write_arrays: {name!r} has dtype {a.dtype}, not a number")
        a = np.require(a.astype(a.dtype.newbyteorder("<"), copy=False), requirements="C")
        header[name] = {"dtype": a.dtype.str, "shape": list(a.shape), "offset": offset}
        items.append(a)
        offset = _aligned(offset + a.nbytes)
    text = json.dumps(header, separators=(",", ":")).encode("utf-8")
    start = _aligned(len(_MAGIC) + 8 + len(text))
    with atomic_open(path, "wb") as f:
        f.write(_MAGIC + len(text).to_bytes(8, "little") + text)
        f.write(b"\0" * (start - len(_MAGIC) - 8 - len(text)))
        at = 0
        for a, meta in zip(items, header.values(), strict=True):
            f.write(b"\0" * (meta["offset"] - at))
            if a.nbytes:
                f.write(a.reshape(-1).view(np.uint8).data)
            at = meta["offset"] + a.nbytes


class MappedArrays(Mapping[str, NDArray[Any]]):
    """The arrays of an array file, read-only views of one memory map (see
    :func:`map_arrays`); a context manager that unmaps the file on exit (views taken
    from it must not be used afterwards: copy what outlives it).

    Examples
    --------
    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "c.arrays")
    >>> write_arrays(p, {"a": np.arange(3)})
    >>> with map_arrays(p) as m:
    ...     len(m), int(m["a"].sum()), m.path.name
    (1, 3, 'c.arrays')
    """

    def __init__(self, path: Path, arrays: dict[str, NDArray[Any]], mapped: Any) -> None:
        self.path = path
        self._arrays = arrays
        self._mapped = mapped

    def __getitem__(self, name: str) -> NDArray[Any]:
        return self._arrays[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._arrays)

    def __len__(self) -> int:
        return len(self._arrays)

    def close(self) -> None:
        """Drop the views and unmap the file (a no-op when done already).

        Examples
        --------
        >>> import os, tempfile
        >>> p = os.path.join(tempfile.mkdtemp(), "d.arrays")
        >>> write_arrays(p, {"a": np.arange(3)})
        >>> m = map_arrays(p)
        >>> m.close(); m.close(); len(m)
        0
        """
        self._arrays = {}
        if self._mapped is not None:
            try:
                self._mapped.close()
            except BufferError:  # a view still exported: the map goes with its last user
                pass
            self._mapped = None

    def __enter__(self) -> MappedArrays:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def map_arrays(path: str | os.PathLike[str]) -> MappedArrays:
    """Map an array file written by :func:`write_arrays`.

    Raises
    ------
    FormatError
        If the file is missing, not an array file, or shorter than its header says.

    Examples
    --------
    >>> map_arrays("/nonexistent.arrays")
    Traceback (most recent call last):
    ...
    pgcad.errors.FormatError: cannot read '/nonexistent.arrays': not an array file (...)
    """
    p = Path(path)

    def bad(why: str) -> FormatError:
        return FormatError(f"not an array file ({why})", path=p)

    try:
        with open(p, "rb") as f:
            size = os.fstat(f.fileno()).st_size
            head = f.read(len(_MAGIC) + 8)
            if len(head) < len(_MAGIC) + 8 or head[: len(_MAGIC)] != _MAGIC:
                raise bad("no array file header")
            n = int.from_bytes(head[len(_MAGIC) :], "little")
            if n > size:
                raise bad(f"a header of {n} bytes in a file of {size}")
            header = json.loads(f.read(n).decode("utf-8"))
            mapped = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) if size else None
    except FormatError:
        raise
    except (OSError, ValueError) as e:  # (json and unicode errors are ValueErrors)
        raise bad(f"{type(e).__name__}: {e}") from e
    start = _aligned(len(_MAGIC) + 8 + n)
    arrays: dict[str, NDArray[Any]] = {}
    try:
        for name, meta in header.items():
            dtype = np.dtype(meta["dtype"])
            shape = tuple(int(s) for s in meta["shape"])
            count = int(np.prod(shape, dtype=np.int64))
            at = start + int(meta["offset"])
            if dtype.kind not in _KINDS or min(shape, default=0) < 0 or at < start:
                raise bad(f"{name!r}: {meta}")
            if at + count * dtype.itemsize > size:
                raise bad(f"{name!r} runs past the end of the file")
            buf = mapped if mapped is not None and count else b""
            arrays[name] = np.frombuffer(
                buf, dtype=dtype, count=count, offset=at if count else 0
            ).reshape(shape)
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        arrays.clear()  # (the views go before their map)
        if mapped is not None:
            mapped.close()
        if isinstance(e, FormatError):
            raise
        raise bad(f"{type(e).__name__}: {e}") from e
    return MappedArrays(p, arrays, mapped)
