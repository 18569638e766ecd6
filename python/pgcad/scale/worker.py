"""The set-up of the processes that run tiles: a Dask worker plugin.

A worker runs one tile after another, each a model built and dropped whole, so the
process settings the ``pgcad`` command makes for its own one-model runs serve it too:
freed memory reused rather than handed back and faulted in again as fresh zeroed pages
(:func:`pgcad.heap.keep_freed_memory`; a worker then holds the peak of its largest tile,
its bound either way), and no stalls compacting memory for huge pages
(:func:`pgcad.heap.no_huge_pages`). On the 8 largest tiles of the 10^5 synthetic run
that is 5-7 % less CPU per tile.

:func:`pgcad.scale.run` registers :class:`TileWorkerSetup` with its client, so every
worker that runs its tiles is set up, on a local cluster or an existing one, including
workers that join or are restarted later. (It changes the worker process for the rest of
its life: on a cluster shared with other work, the process keeps the peak of its largest
task's memory.)
"""

from __future__ import annotations

from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin

from pgcad.heap import keep_freed_memory, no_huge_pages

__all__ = ["TileWorkerSetup", "tune_process"]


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


class TileWorkerSetup(WorkerPlugin):
    """The Dask worker plugin that calls :func:`tune_process` in each worker process as
    it joins (``client.register_plugin(TileWorkerSetup())``).

    Examples
    --------
    >>> plugin = TileWorkerSetup()
    >>> plugin.name, plugin.setup(worker=None)
    ('pgcad-tile-worker', None)
    """

    name = "pgcad-tile-worker"

    def setup(self, worker: Any) -> None:
        """Called by Dask in the worker's process as it joins: :func:`tune_process`.

        Examples
        --------
        >>> TileWorkerSetup().setup(worker=None)
        """
        tune_process()
