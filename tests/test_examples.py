"""Every script under examples/ runs, and the paper example selects exactly what it should."""

from __future__ import annotations

import runpy
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_paper_example_counts():
    mod = runpy.run_path(str(EXAMPLES / "paper_example.py"))
    c = mod["run"](verbose=False)
    assert c["(5) apply(): originals + shells"] == 4
    assert c["    shells"] == 2
    # triangle: 3 corners -> 9 edges; square with hole: 8 corners -> 24 edges; originals 3 + 8
    assert c["(6) edges of the result"] == 9 + 24 + 3 + 8
    assert c["(7) vertical+ring edges, Location=Side ring 0"] == 3 + 4
    assert c["(9) side faces of the hole"] == 4
    assert c["(10) top faces"] == 2
    assert c["(11) walls painted brick"] == 2 * (3 + 8)
    volumes = sorted(v for k, v in c.items() if k.startswith("volume_"))
    assert volumes == [12.5 * 3, 96.0 * 3]


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_example_runs(script, tmp_path):
    r = subprocess.run(
        [sys.executable, str(EXAMPLES / script)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr[-2000:]


def test_readme_quick_start_runs():
    readme = (EXAMPLES.parent / "README.md").read_text()
    blocks = [b.split("```", 1)[0] for b in readme.split("```python\n")[1:]]
    assert blocks, "the README has a Python quick start"
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})
