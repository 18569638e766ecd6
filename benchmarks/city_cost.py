"""CPU cost per building of the default city pipeline, stage by stage, against a baseline.

Usage: ``python benchmarks/city_cost.py [N] [--base PYTHONDIR] [--repeat K]
[--runs single,serial]``.

Each run is a fresh process on the synthetic PBF of about N buildings (default 10^4,
``benchmarks/synthetic_osm.py``, cached in ``$TMPDIR/pgcad-bench``):

- ``single``: :func:`pgcad.city.run` into one GLB (what ``pgcad city IN -o OUT.glb``
  does), with the CPU time (``time.process_time``: every thread of the process) of its
  three stages: read, generate, export;
- ``serial``: :func:`pgcad.scale.run` with 1 km tiles and ``workers=0`` (the tiles one
  after the other in this process, the tile cache built first).

Printed per run: the CPU time of the whole process (user + system, imports included) per
building and per stage. With ``--base DIR`` (the ``python/`` folder of another checkout,
e.g. a worktree of ``main`` with its compiled core copied in) every run is made for the
baseline and for this checkout side by side, alternating which goes first, ``--repeat K``
times; each ratio is the median of the K ratios base / this of runs made side by side
(on a shared machine a run's CPU time varies by 10-20 %, the paired ratios less). The
outputs of each pair are compared byte for byte (the GLB, every tile).
"""

from __future__ import annotations

import argparse
import filecmp
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
THIS = HERE.parent / "python"

# The child: one run, stage CPU times by wrapping the stage functions pgcad.city.run calls.
CHILD = r"""
import json, resource, sys, time
kind, src, out = sys.argv[1:4]
stages = {}
def timed(mod, name, stage):
    f = getattr(mod, name)
    def wrap(*a, **k):
        t = time.process_time()
        try:
            return f(*a, **k)
        finally:
            stages[stage] = stages.get(stage, 0.0) + time.process_time() - t
    setattr(mod, name, wrap)
import pgcad.io
import pgcad.city.generate  # noqa: F401
gen = sys.modules["pgcad.city.generate"]
timed(pgcad.io, "read", "read")
timed(gen, "generate", "generate")
timed(pgcad.io, "write", "export")
if kind == "single":
    city, res = gen.run(src, out)
    n = res.buildings
else:
    import pgcad.scale
    pgcad.scale.run(src, out, tile_size=1000.0, workers=0)
    with open(out + "/manifest.json") as f:
        n = json.load(f)["buildings"]
r = resource.getrusage(resource.RUSAGE_SELF)
print(json.dumps({"cpu": r.ru_utime + r.ru_stime, "buildings": n, "rss_mb": r.ru_maxrss / 1024,
                  **stages}))
"""


def _input(n: int) -> Path:
    path = Path(tempfile.gettempdir()) / "pgcad-bench" / f"synthetic_v2_{n}.osm.pbf"
    if not path.is_file():
        subprocess.run([sys.executable, str(HERE / "synthetic_osm.py"), str(n), str(path)],
                       check=True)  # fmt: skip
    return path


def _one(kind: str, pythonpath: Path, src: Path, out: Path) -> dict[str, float]:
    if out.exists():
        shutil.rmtree(out) if out.is_dir() else out.unlink()
    env = dict(os.environ, PYTHONPATH=str(pythonpath))
    cp = subprocess.run([sys.executable, "-c", CHILD, kind, str(src), str(out)], env=env,
                        capture_output=True, text=True)  # fmt: skip
    if cp.returncode:
        raise SystemExit(f"{kind} run failed:\n{cp.stderr[-2000:]}")
    return json.loads(cp.stdout.strip().splitlines()[-1])


def _same(a: Path, b: Path) -> bool:
    if a.is_file():
        return filecmp.cmp(a, b, shallow=False)
    names = sorted(p.name for p in (a / "tiles").iterdir())
    if names != sorted(p.name for p in (b / "tiles").iterdir()):
        return False
    return all(
        filecmp.cmp(a / "tiles" / x, b / "tiles" / x, shallow=False)
        for x in names
        if not x.endswith(".json")  # the records hold the seconds each tile took
    )


def _line(name: str, r: dict[str, float]) -> str:
    n = max(r["buildings"], 1)
    st = " ".join(f"{k} {1e3 * r[k] / n:.3f}" for k in ("read", "generate", "export") if k in r)
    return f"  {name:>5}: CPU {r['cpu']:7.2f} s, {1e3 * r['cpu'] / n:.3f} ms/building ({st})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="?", type=int, default=10_000)
    ap.add_argument("--base", type=Path, help="the python/ folder of the baseline checkout")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--runs", default="single,serial")
    args = ap.parse_args()
    src = _input(args.n)
    tmp = Path(tempfile.mkdtemp(prefix="pgcad-citycost-"))
    trees = {"this": THIS} if args.base is None else {"base": args.base, "this": THIS}
    print(f"{src.name}, load average {os.getloadavg()[0]:.1f}")
    for kind in args.runs.split(","):
        got: dict[str, list[dict[str, float]]] = {t: [] for t in trees}
        for k in range(args.repeat):
            order = list(trees) if k % 2 == 0 else list(trees)[::-1]
            outs = {}
            for t in order:
                outs[t] = tmp / (f"{kind}_{t}.glb" if kind == "single" else f"{kind}_{t}")
                r = _one(kind, trees[t], src, outs[t])
                got[t].append(r)
                print(f"{kind} #{k + 1}" + _line(t, r), flush=True)
            if len(trees) == 2:
                print(f"  same output: {_same(outs['base'], outs['this'])}")
        if len(trees) == 2:
            for key in ("cpu", "read", "generate", "export"):
                rat = [b[key] / t[key] for b, t in zip(got["base"], got["this"], strict=True)
                       if key in b and key in t]  # fmt: skip
                if rat:
                    print(f"  {kind} {key}: base / this = {statistics.median(rat):.2f} "
                          f"(pairs: {', '.join(f'{x:.2f}' for x in rat)})")  # fmt: skip
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
