"""Where a tiled run writes: a local folder, or any fsspec URL (``s3://``, ``gs://``, ...).

Workers write their tiles straight to the output location. A local folder (or a
``file://`` URL) is written in place, each file atomically (a temporary file renamed).
Any other URL goes through fsspec (a dependency of Dask): a tile is written into a
local temporary folder, then each file is put as one object (object stores make a put
atomic: a reader sees the whole object or none), the record after the content.

Examples
--------
>>> s = OutputStore("memory://pgcad-doc/run")
>>> s.write_text("tiles/a.json", "{}")
>>> s.read_text("tiles/a.json"), s.exists("tiles/b.json"), s.is_local
('{}', False, False)
>>> OutputStore("/tmp/x").url, OutputStore("file:///tmp/x").is_local
('/tmp/x', True)
"""

from __future__ import annotations

import contextlib
import os
import posixpath
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = ["OutputStore"]


def _local_path(url: str) -> Path | None:
    """The local path of a plain path or ``file://`` URL, None for another URL."""
    if "://" not in url:
        return Path(url)
    if url.startswith("file://"):
        return Path(url[len("file://") :])
    return None


class OutputStore:
    """The output location of a run: files by path relative to it.

    Parameters
    ----------
    url : str or PathLike
        A folder, or an fsspec URL (``memory://``, ``s3://bucket/prefix``, ...).

    Raises
    ------
    ValueError
        For a URL whose protocol fsspec does not know (or whose package is missing).

    Examples
    --------
    >>> s = OutputStore("memory://pgcad-doc/x")
    >>> s.join("tiles/0_0.glb")
    'memory://pgcad-doc/x/tiles/0_0.glb'
    """

    def __init__(self, url: str | os.PathLike[str]) -> None:
        text = os.fspath(url)
        local = _local_path(text)
        self.local: Path | None = local.resolve() if local is not None else None
        self.url = str(self.local) if self.local is not None else text.rstrip("/")
        self._fs: Any = None
        self._made: set[str] = set()
        if self.local is None:
            import fsspec

            try:
                self._fs, self._root = fsspec.core.url_to_fs(self.url)
            except (ImportError, ValueError) as e:
                raise ValueError(f"cannot write to {text!r}: {e}") from e

    @property
    def is_local(self) -> bool:
        """Whether the output is a local folder."""
        return self.local is not None

    def join(self, rel: str) -> str:
        """The URL (or local path) of ``rel`` below the output.

        Examples
        --------
        >>> OutputStore("memory://pgcad-doc/j").join("manifest.json")
        'memory://pgcad-doc/j/manifest.json'
        """
        if self.local is not None:
            return str(self.local / rel)
        return f"{self.url}/{rel}"

    def _remote(self, rel: str, parents: bool = False) -> str:
        path = f"{self._root.rstrip('/')}/{rel}"
        parent = posixpath.dirname(path)
        if parents and parent not in self._made:  # local-like file systems need folders
            self._fs.makedirs(parent, exist_ok=True)
            self._made.add(parent)
        return path

    def exists(self, rel: str) -> bool:
        """Whether the file ``rel`` exists.

        Examples
        --------
        >>> s = OutputStore("memory://pgcad-doc/e")
        >>> s.write_text("a.json", "1")
        >>> s.exists("a.json"), s.exists("b.json")
        (True, False)
        """
        if self.local is not None:
            return (self.local / rel).is_file()
        return bool(self._fs.isfile(self._remote(rel)))

    def read_text(self, rel: str) -> str | None:
        """The text of ``rel``, or None if it cannot be read.

        Examples
        --------
        >>> OutputStore("memory://pgcad-doc/r").read_text("missing.json") is None
        True
        """
        try:
            if self.local is not None:
                return (self.local / rel).read_text(encoding="utf-8")
            data: bytes = self._fs.cat_file(self._remote(rel))
            return data.decode("utf-8")
        except (OSError, UnicodeDecodeError):
            return None

    def write_text(self, rel: str, text: str) -> None:
        """Write ``rel`` atomically (a local file renamed into place, or one object put).

        Examples
        --------
        >>> import tempfile
        >>> s = OutputStore(tempfile.mkdtemp())
        >>> s.write_text("tiles/x.json", "{}")
        >>> (s.local / "tiles" / "x.json").read_text()
        '{}'
        """
        if self.local is not None:
            from pgcad.io import atomic_open

            path = self.local / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            with atomic_open(path, "w") as f:
                f.write(text)
            return
        self._fs.pipe_file(self._remote(rel, parents=True), text.encode("utf-8"))

    @contextlib.contextmanager
    def writing(self, rel: str) -> Iterator[Path]:
        """A local path to write ``rel`` to: in place for a local output (the writer is
        atomic), else a temporary file put to the store when the block ends.

        Examples
        --------
        >>> s = OutputStore("memory://pgcad-doc/w")
        >>> with s.writing("tiles/t.txt") as p:
        ...     _ = p.write_text("hi")
        >>> s.read_text("tiles/t.txt")
        'hi'
        """
        if self.local is not None:
            path = self.local / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            yield path
            return
        with tempfile.TemporaryDirectory(prefix="pgcad-out-") as d:
            path = Path(d) / Path(rel).name
            yield path
            self.put(path, rel)

    def put(self, local: Path, rel: str) -> None:
        """Copy the local file ``local`` to ``rel`` (atomically; a no-op when it is
        already there).

        Examples
        --------
        >>> import pathlib, tempfile
        >>> f = pathlib.Path(tempfile.mkdtemp()) / "t.glb"
        >>> _ = f.write_bytes(b"glTF")
        >>> s = OutputStore("memory://pgcad-doc/p")
        >>> s.put(f, "tiles/t.glb")
        >>> s.exists("tiles/t.glb")
        True
        """
        if self.local is not None:
            target = self.local / rel
            if target.resolve() == local.resolve():
                return
            target.parent.mkdir(parents=True, exist_ok=True)
            tmp = target.with_name(f".{target.name}.{os.getpid()}.part")
            shutil.copyfile(local, tmp)
            os.replace(tmp, target)
            return
        self._fs.put_file(str(local), self._remote(rel, parents=True))
