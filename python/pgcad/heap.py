"""Python's cyclic garbage collector tuned for bulk phases (:func:`bulk_phase`), the
allocator's free memory given back to the system (:func:`release_free_memory`), or kept
for reuse by a run that ends with its process (:func:`keep_freed_memory`), and numpy's
large arrays on plain pages (:func:`no_huge_pages`); numpy's BLAS on one thread is
:mod:`pgcad.blas`.

A city run allocates millions of container objects that live until the run ends (tag
dicts, label categories, shapely geometries' wrappers, lists of ids). CPython's
collector runs a full collection whenever the objects that survived since the last one
exceed a quarter of the long-lived heap: while the heap grows, every few hundred
thousand allocations, each walking the whole heap. Measured on a single-model run of
10^4 buildings: 16 full collections, 1.0 s of 12.9 s CPU; 12 % at 10^5. Nearly none of
it finds garbage (the model's data are numpy arrays and objects freed by reference
counting).

:func:`bulk_phase` raises the thresholds to ``(10000, 20, 20)``: the young
generations are still collected (cycles made and dropped inside the phase are freed),
the full collection comes after about 4 x 10^6 net allocations instead of 7 x 10^4; on
exit the previous thresholds come back. Nothing is frozen (:func:`gc.freeze` would keep
the garbage of one tile of a tiled run from being collected during the next ones). The
output of the code run inside does not change; only when collections happen.
"""

from __future__ import annotations

import contextlib
import gc
import threading
from collections.abc import Iterator

__all__ = [
    "BULK_THRESHOLDS",
    "bulk_phase",
    "keep_freed_memory",
    "no_huge_pages",
    "release_free_memory",
]

#: The collector's thresholds inside :func:`bulk_phase` (generation 0, 1, 2).
BULK_THRESHOLDS = (10000, 20, 20)

_lock = threading.Lock()
_depth = 0  # phases running (in any thread)
_saved: tuple[int, int, int] = (700, 10, 10)


@contextlib.contextmanager
def bulk_phase() -> Iterator[None]:
    """Run the body with fewer cyclic garbage collections (see the module docstring).

    Phases may nest and overlap in several threads (e.g. the tasks of a multi-threaded
    Dask worker): the collector's thresholds are set when the first phase starts and
    restored when the last one ends.

    Examples
    --------
    >>> import gc
    >>> before = gc.get_threshold()
    >>> with bulk_phase():
    ...     gc.get_threshold() == BULK_THRESHOLDS
    True
    >>> gc.get_threshold() == before
    True
    """
    global _depth, _saved
    with _lock:
        if _depth == 0:
            _saved = gc.get_threshold()
            gc.set_threshold(*BULK_THRESHOLDS)
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                gc.set_threshold(*_saved)


def release_free_memory() -> bool:
    """Give the C allocator's free memory back to the system (glibc's ``malloc_trim``).

    After a phase that allocated and freed many small objects (the tile cache's pre-pass
    over a whole PBF file: about 1 GB at 10^6 buildings), glibc keeps the freed pages in
    its arenas, resident, though nothing uses them; a process that goes on for long
    (the client of a tiled run) would hold them to its end.

    Returns
    -------
    bool
        Whether the allocator has the call (False where glibc is not the allocator).

    Examples
    --------
    >>> release_free_memory() in (True, False)
    True
    """
    from pgcad import _core

    return _core.release_free_memory()  # the Rust core's, which its PBF reader calls too


#: glibc's ``mallopt`` parameters (malloc.h) and the values :func:`keep_freed_memory` sets.
_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD = -1, -2, -3
_KEEP = (
    (_M_MMAP_THRESHOLD, 32 << 20),  # glibc's largest: blocks up to 32 MiB from the heap
    (_M_TRIM_THRESHOLD, 2**31 - 1),  # freed heap memory kept (below 2 GiB free)
    (_M_TOP_PAD, 256 << 20),  # the heap grown 256 MiB at a time (address space only)
)


def keep_freed_memory() -> bool:
    """Have glibc's allocator reuse freed memory instead of fresh pages, for the rest of
    the process: blocks up to 32 MiB come from its heap (not each from a new ``mmap``),
    freed heap memory is not given back to the system, and the heap grows 256 MiB of
    address space at a time.

    Each array of a city run that glibc maps on its own (its default for blocks over
    128 KiB to 32 MiB) and unmaps when freed comes back as new pages the kernel zeroes
    on first touch: on the LoD3 Helsinki demo, a quarter of the whole extract's CPU
    time was that zeroing (``clear_page_erms``), and the memory bandwidth it takes
    slows a second process beside it. With the heap reused, its system time is about
    half and its peak RSS within 2 %. For a process that ends with its run (the
    ``pgcad city`` command); a long-lived one would keep its peak's pages to its end.

    Returns
    -------
    bool
        Whether the settings were made (False where glibc is not the allocator).

    Examples
    --------
    >>> keep_freed_memory() in (True, False)
    True
    """
    import ctypes
    import platform

    if platform.libc_ver()[0] != "glibc":
        return False
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    return all(mallopt(param, value) == 1 for param, value in _KEEP)


def no_huge_pages() -> bool:
    """Have numpy stop asking the kernel for transparent huge pages for its arrays (its
    default for arrays of 4 MiB and more, ``madvise(MADV_HUGEPAGE)``), for the rest of
    the process.

    Where the kernel's huge pages are on request (``madvise``, a common default) and its
    memory is fragmented, each such fault may stall while the kernel compacts memory to
    find a free 2 MiB page. On the LoD3 Helsinki demo's whole extract this machine
    measured a median of 0.73 s system time with huge pages and 0.46 s without (10
    runs), for twice the faults of 4 KiB pages. Like setting ``NUMPY_MADVISE_HUGEPAGE=0``
    before numpy is imported.

    Returns
    -------
    bool
        Whether numpy has the switch (its private ``_set_madvise_hugepage``, numpy 1.20+).

    Examples
    --------
    >>> no_huge_pages() in (True, False)
    True
    """
    import numpy as np

    core = getattr(np, "_core", None) or getattr(np, "core", None)
    switch = getattr(getattr(core, "multiarray", None), "_set_madvise_hugepage", None)
    if switch is None:
        return False
    switch(False)
    return True
