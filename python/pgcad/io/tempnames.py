"""Names of the temporary files of atomic writes, and the clean-up of stale ones.

Every atomic write (:func:`pgcad.io.atomic_open`) first writes
``.{name}.pgcad-{pid}-{random}.tmp`` beside its target ``name``, then renames it. A run
killed with SIGKILL (or a power cut) leaves that file behind; the process id in the
name tells later runs whether its writer is gone, so they can remove it safely: a file
of a process that still runs (a parallel export to the same folder) is never touched.
"""

from __future__ import annotations

import contextlib
import os
import re
from pathlib import Path

__all__ = ["TEMP_SUFFIX", "is_stale", "remove_stale_temp_files", "temp_prefix"]

TEMP_SUFFIX = ".tmp"
_PATTERN = re.compile(r"^\..+\.pgcad-(?P<pid>[0-9]+)-[A-Za-z0-9_]+\.tmp$")


def temp_prefix(target: str | os.PathLike[str]) -> str:
    """The prefix (for :func:`tempfile.mkstemp`) of this process's temporary files for
    ``target``; the suffix is :data:`TEMP_SUFFIX`.

    Examples
    --------
    >>> import os
    >>> temp_prefix("out/city.glb") == f".city.glb.pgcad-{os.getpid()}-"
    True
    """
    return f".{Path(target).name}.pgcad-{os.getpid()}-"


def _alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):  # another user's process, or not a pid
        return True
    return True


def is_stale(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a temporary file of an atomic write whose process is gone.

    Examples
    --------
    >>> is_stale(temp_prefix("a.glb") + "x1y2z3.tmp")  # this process: alive
    False
    >>> is_stale(".a.glb.tmp"), is_stale("a.glb")  # not pgcad's names
    (False, False)
    """
    m = _PATTERN.match(Path(path).name)
    return m is not None and int(m["pid"]) != os.getpid() and not _alive(int(m["pid"]))


def remove_stale_temp_files(folder: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary files of killed atomic writes in ``folder`` (not below it).

    Only files named by :func:`temp_prefix` whose process no longer runs are removed;
    other files, and those of running processes, stay.

    Parameters
    ----------
    folder : str or PathLike
        The folder of an output (a missing folder has nothing to clean).

    Returns
    -------
    list of Path
        The files removed, sorted.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> (d / ".city.glb.pgcad-999999999-abcd1234.tmp").write_bytes(b"half")
    4
    >>> [p.name for p in remove_stale_temp_files(d)], sorted(d.iterdir())
    (['.city.glb.pgcad-999999999-abcd1234.tmp'], [])
    """
    root = Path(folder)
    if not root.is_dir():
        return []
    removed = []
    with os.scandir(root) as entries:
        for e in entries:
            if e.is_file(follow_symlinks=False) and is_stale(e.name):
                with contextlib.suppress(FileNotFoundError):  # removed by a parallel run
                    os.unlink(e.path)
                    removed.append(Path(e.path))
    return sorted(removed)
