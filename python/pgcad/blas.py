"""numpy's BLAS on one thread in the processes the ``pgcad`` command runs.

pgcad's matrix products are many tiny ones (3x3 and 4x4 frames applied to long point
arrays): a BLAS thread pool gains nothing on them, and OpenBLAS's idle threads spin
for a while after every call, taking a core from whatever else runs (the demo's second
process, a Dask worker): 4 % of the LoD3 demo's CPU samples, and one thread cut the
demo's CPU, both processes, by 6-8 % on this machine. Dask's nanny already starts its
workers with one BLAS thread; :func:`one_blas_thread` does the same for the command's
own processes, through ``threadpoolctl`` for the numpy already loaded and the
environment for the processes started later. A library user's process is left as it is.
"""

from __future__ import annotations

import os

__all__ = ["THREAD_VARIABLES", "one_blas_thread"]

#: The environment variables the BLAS and OpenMP runtimes read when they load.
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def one_blas_thread() -> bool:
    """Run BLAS and OpenMP on one thread in this process and the ones it starts (an
    environment variable already set is kept: the user's choice wins).

    Returns
    -------
    bool
        Whether a BLAS loaded in this process now runs on one thread.

    Examples
    --------
    >>> import numpy  # (its BLAS loaded)
    >>> from threadpoolctl import threadpool_info
    >>> one_blas_thread()
    True
    >>> sorted({p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"})
    [1]
    >>> import os
    >>> os.environ["OPENBLAS_NUM_THREADS"]
    '1'
    """
    from threadpoolctl import threadpool_info, threadpool_limits

    wanted = {}
    for var in THREAD_VARIABLES:
        os.environ.setdefault(var, "1")
        wanted[var] = os.environ[var]
    if wanted["OPENBLAS_NUM_THREADS"] != "1":
        return False
    threadpool_limits(1, user_api="blas")
    return any(p["user_api"] == "blas" for p in threadpool_info())
