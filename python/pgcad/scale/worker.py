"""The set-up of a process that runs tiles: a Dask preload module.

A worker runs one tile after another, each a model built and dropped whole, so the
process settings the ``pgcad`` command makes for its own one-model runs serve it too:
freed memory reused rather than handed back and faulted in again as fresh zeroed pages
(:func:`pgcad.heap.keep_freed_memory`; a worker then holds the peak of its largest tile,
its bound either way), and no stalls compacting memory for huge pages
(:func:`pgcad.heap.no_huge_pages`). On the 8 largest tiles of the 10^5 synthetic run
that is 5-7 % less CPU per tile.

A local cluster's workers load it (:data:`pgcad.scale.cluster.WORKER_PRELOAD`); the
workers of an existing cluster load it with ``dask worker --preload pgcad.scale.worker``.
"""

from __future__ import annotations

from typing import Any

from pgcad.heap import keep_freed_memory, no_huge_pages

__all__ = ["dask_setup", "tune_process"]


def tune_process() -> dict[str, bool]:
    """Make this process's settings for running tiles (see the module docstring).

    Returns
    -------
    dict
        Which settings were made (``keep_freed_memory``, ``no_huge_pages``): False
        where the platform lacks them (another C library, an older numpy).

    Examples
    --------
    >>> sorted(tune_process())
    ['keep_freed_memory', 'no_huge_pages']
    """
    return {"keep_freed_memory": keep_freed_memory(), "no_huge_pages": no_huge_pages()}


def dask_setup(worker: Any = None) -> None:
    """Dask's preload hook: called once in each worker process as it starts.

    Examples
    --------
    >>> dask_setup()
    """
    tune_process()
