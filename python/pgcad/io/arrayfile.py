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
atomically (a temporary name renamed into place), :func:`array_file` the same piece by
piece; :func:`map_arrays` checks the header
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

import contextlib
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

__all__ = ["ArrayFileWriter", "MappedArrays", "array_file", "map_arrays", "write_arrays"]

_MAGIC = b"PGCADARR"
_ALIGN = 64
#: Dtypes an array file holds (no objects: the file is plain bytes).
_KINDS = frozenset("biuf")


def _aligned(n: int) -> int:
    return -(-n // _ALIGN) * _ALIGN


def _checked(name: str, dtype: Any) -> np.dtype[Any]:
    dt = np.dtype(dtype)
    if dt.kind not in _KINDS:
        raise ValueError(f"write_arrays: {name!r} has dtype {dt}, not a number")
    return dt.newbyteorder("<")


class ArrayFileWriter:
    """An array file being written piece by piece: every array declared up front (name,
    dtype, shape), then filled a run of rows at a time, in any order
    (:meth:`write`), so that an array larger than memory, or gathered in chunks, is
    never held whole. Open it with :func:`array_file`.

    Examples
    --------
    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "w.arrays")
    >>> with array_file(p, {"a": (np.int64, (4,)), "xy": (np.float32, (2, 2))}) as w:
    ...     w.write("a", np.array([2, 3]), start=2)
    ...     w.write("a", np.array([0, 1]))
    ...     w.write("xy", np.ones((2, 2)))
    >>> with map_arrays(p) as m:
    ...     m["a"].tolist(), m["xy"].dtype.name
    ([0, 1, 2, 3], 'float32')
    """

    def __init__(self, f: Any, specs: Mapping[str, tuple[Any, Any]]) -> None:
        self._f = f
        header: dict[str, Any] = {}
        offset = end = 0
        for name, (dtype, shape) in specs.items():
            dt = _checked(name, dtype)
            dims = [int(d) for d in np.atleast_1d(shape)] if np.ndim(shape) else [int(shape)]
            if any(d < 0 for d in dims):
                raise ValueError(f"write_arrays: {name!r} has the shape {dims}")
            header[name] = {"dtype": dt.str, "shape": dims, "offset": offset}
            end = offset + int(np.prod(dims, dtype=np.int64)) * dt.itemsize
            offset = _aligned(end)
        text = json.dumps(header, separators=(",", ":")).encode("utf-8")
        self._start = _aligned(len(_MAGIC) + 8 + len(text))
        self._header = header
        f.write(_MAGIC + len(text).to_bytes(8, "little") + text)
        f.truncate(self._start + end)  # (the gaps and anything not written read as 0)

    def write(self, name: str, values: Any, start: int = 0) -> None:
        """Write ``values`` as rows ``start, start + 1, ...`` of array ``name`` (cast to
        its dtype; the other dimensions must match).

        Raises
        ------
        ValueError
            For rows outside the array, or another row shape.

        Examples
        --------
        >>> import os, tempfile
        >>> p = os.path.join(tempfile.mkdtemp(), "v.arrays")
        >>> with array_file(p, {"a": (np.int32, (2,))}) as w:
        ...     w.write("a", [7, 8, 9])
        Traceback (most recent call last):
        ...
        ValueError: write_arrays: rows 0 to 3 of 'a', which has 2
        """
        meta = self._header[name]
        shape = meta["shape"]
        a = np.asarray(values).astype(np.dtype(meta["dtype"]), copy=False)
        if shape:
            a = a.reshape((-1, *shape[1:])) if a.ndim != len(shape) else a
            rows, whole = int(shape[0]), list(a.shape[1:]) == list(shape[1:])
        else:
            rows, whole = 1, a.size == 1
        if not whole or start < 0 or start + (len(a) if shape else 1) > rows:
            got = f"rows {start} to {start + (len(a) if shape else 1)}"
            raise ValueError(f"write_arrays: {got} of {name!r}, which has {rows}")
        a = np.require(a, requirements="C")
        if not a.nbytes:
            return
        row = int(np.prod(shape[1:], dtype=np.int64)) * a.dtype.itemsize if shape else 0
        self._f.seek(self._start + meta["offset"] + start * row)
        self._f.write(a.reshape(-1).view(np.uint8).data)


@contextlib.contextmanager
def array_file(
    path: str | os.PathLike[str], specs: Mapping[str, tuple[Any, Any]]
) -> Iterator[ArrayFileWriter]:
    """Write an array file piece by piece (:class:`ArrayFileWriter`), atomically: the
    file appears, whole, when the block ends without an error.

    Parameters
    ----------
    path : str or PathLike
    specs : mapping of str to (dtype, shape)
        Every array of the file: booleans, integers or floats.

    Raises
    ------
    ValueError
        For another dtype, or a negative dimension.

    Examples
    --------
    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "e.arrays")
    >>> with array_file(p, {"zeros": (np.uint8, 3)}):
    ...     pass  # (an array not written is zeros)
    >>> with map_arrays(p) as m:
    ...     m["zeros"].tolist()
    [0, 0, 0]
    """
    with atomic_open(path, "wb") as f:
        yield ArrayFileWriter(f, specs)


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
    items = {k: np.asarray(v) for k, v in arrays.items()}
    with array_file(path, {k: (a.dtype, a.shape) for k, a in items.items()}) as w:
        for k, a in items.items():
            w.write(k, a)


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
