"""A one-run process's tuning (glibc's allocator, numpy's huge pages, BLAS threads):
each setting made and seen from the process, in a fresh process (they last to its end)."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import textwrap

PROBE = textwrap.dedent(
    """
    import json, numpy as np
    from pgcad.blas import one_blas_thread
    from pgcad.heap import keep_freed_memory, no_huge_pages
    out = {"keep": keep_freed_memory(), "huge": no_huge_pages(), "blas": one_blas_thread()}
    core = getattr(np, "_core", None) or np.core
    out["huge_after"] = core.multiarray._set_madvise_hugepage(False)  # the previous value
    try:
        from threadpoolctl import threadpool_info
        out["blas_threads"] = [i["num_threads"] for i in threadpool_info()
                               if i["internal_api"] == "openblas"]
    except ImportError:
        out["blas_threads"] = None
    a = np.arange(6.0).reshape(2, 3) @ np.eye(3)  # products still right on one thread
    out["product"] = a.tolist()
    print(json.dumps(out))
    """
)


def probe() -> dict:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    env.pop("OPENBLAS_NUM_THREADS", None)
    run = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_settings_are_made_and_seen() -> None:
    out = probe()
    assert out["keep"] is (platform.libc_ver()[0] == "glibc")
    assert out["huge"] is True and out["huge_after"] is False
    if out["blas_threads"]:  # threadpoolctl sees an OpenBLAS: it is on one thread now
        assert out["blas"] is True and out["blas_threads"] == [1]
    assert out["product"] == [[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]]
