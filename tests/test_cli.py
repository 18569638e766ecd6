"""The ``pgcad`` command line, run as users run it: in a subprocess.

Exit codes and one-line messages (never a traceback) for every run that fails or writes
nothing; refusal to overwrite the input; clean-up of temporary files on SIGTERM, SIGINT
and after SIGKILL; the flags of ``pgcad city``.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import struct
import subprocess
import sys
from pathlib import Path

import pytest

import pgcad.data
from pgcad.city.generate import DEMO_CENTRE, square_bbox

ROOT = Path(__file__).resolve().parents[1]
DEMO = pgcad.data.demo_path()
#: A 1 ha square in the middle of the demo data: a few buildings, fast.
SMALL = [f"{v:.6f}" for v in square_bbox(DEMO_CENTRE, 1)]
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "python")}


def cli(
    *args: str | Path, cwd: Path | None = None, timeout: float = 300
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pgcad.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=ENV,
        cwd=cwd,
    )


def one_line_error(r: subprocess.CompletedProcess[str], command: str = "city") -> str:
    """The run failed with exactly one line on stderr, prefixed once, no traceback."""
    assert r.returncode != 0, r.stdout
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert lines[0].startswith(f"pgcad {command}: ")
    assert lines[0].count(f"pgcad {command}") == 1, lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def small_glb(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("cli") / "small.glb"
    r = cli("city", DEMO, "-o", out, "--bbox", *SMALL, "--quiet")
    assert r.returncode == 0, r.stderr
    assert f"wrote {out}" in r.stdout
    return out


# ---- runs that write nothing ---------------------------------------------------------


@pytest.mark.parametrize(
    ("bbox", "says"),
    [
        (["25", "60", "24", "61"], "inverted"),
        (["24", "61", "25", "60"], "inverted"),
        (["nan", "60", "25", "61"], "finite"),
        (["24.9", "60.1", "24.9", "60.2"], "empty"),
        (["24", "95", "25", "96"], "latitudes"),
    ],
)
def test_bad_bbox_exits_2(bbox: list[str], says: str, tmp_path: Path) -> None:
    r = cli("city", DEMO, "-o", tmp_path / "x.glb", "--bbox", *bbox)
    assert says in one_line_error(r) and r.returncode == 2
    assert list(tmp_path.iterdir()) == []


def test_bbox_without_data_and_empty_pbf_exit_1(tmp_path: Path) -> None:
    r = cli("city", DEMO, "-o", tmp_path / "x.glb", "--bbox", "10", "10", "10.1", "10.1", "--quiet")
    assert "nothing to write" in one_line_error(r) and "--bbox" in r.stderr
    assert r.returncode == 1
    import osmium

    empty = tmp_path / "empty.osm.pbf"
    osmium.SimpleWriter(str(empty)).close()
    r = cli("city", empty, "-o", tmp_path / "e.glb", "--quiet")
    assert "nothing to write: 'empty.osm.pbf' has no features" in one_line_error(r)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty.osm.pbf"]


def test_recipe_problems_are_one_line(tmp_path: Path) -> None:
    def run(text: str) -> str:
        recipe = tmp_path / "mine.py"
        recipe.write_text(text)
        r = cli(
            "city", DEMO, "-o", tmp_path / "x.glb", "--bbox", *SMALL, "--quiet", "--recipe", recipe
        )
        assert r.returncode == 1
        return one_line_error(r)

    msg = run("def recipe(shapes, city):\n    pass\n")
    assert "nothing to write: the recipe built no shapes" in msg
    msg = run("x = 1\ndef recipe(shapes, city)\n    pass\n")
    assert "mine.py' line 2: " in msg and "expected ':'" in msg
    msg = run("def build(shapes, city):\n    pass\n")
    assert "mine.py' defines no function recipe(shapes, city)" in msg
    msg = run("import no_such_module_here\n")
    assert "mine.py' line 1 failed to load: ModuleNotFoundError" in msg
    msg = run("def recipe(shapes, city):\n    x = 1\n    return x / 0\n")
    assert "ZeroDivisionError: division by zero" in msg and f"{tmp_path / 'mine.py'} line 3" in msg
    assert not (tmp_path / "x.glb").exists()
    r = cli("city", DEMO, "-o", tmp_path / "x.glb", "--recipe", tmp_path / "gone.py")
    assert "recipe file" in one_line_error(r) and "does not exist" in r.stderr


def test_other_failures_are_one_line(tmp_path: Path) -> None:
    r = cli("city", tmp_path / "missing.osm", "-o", tmp_path / "x.glb")
    assert "missing.osm" in one_line_error(r)
    broken = tmp_path / "broken.osm"
    broken.write_text("<osm><node id='1' lat='nan' lon='x'")
    one_line_error(cli("city", broken, "-o", tmp_path / "x.glb", "--quiet"))
    assert "-o/--output is required" in one_line_error(cli("city", DEMO))
    assert "cannot tell the format" in one_line_error(cli("city", DEMO, "-o", tmp_path / "x.xyz"))
    r = cli("city", DEMO, "-o", tmp_path / "x.glb", "--format", "obj")
    assert "is glb but --format is obj" in one_line_error(r)
    r = cli("city", DEMO, "-o", tmp_path / "x.obj", "--no-merge")
    assert "--no-merge applies to glTF output" in one_line_error(r)
    r = cli("city", DEMO, "-o", tmp_path / "x.glb", "--crs", "EPSG:4326")
    assert "--crs" in one_line_error(r) and "geographic" in r.stderr
    r = cli("city", DEMO, "-o", tmp_path / "nofolder" / "x.glb")
    assert "does not exist" in one_line_error(r)
    r = cli("render", tmp_path / "missing.glb", "-o", tmp_path / "x.png")
    assert "missing.glb" in one_line_error(r, "render")
    assert list(p.name for p in tmp_path.iterdir()) == ["broken.osm"]


# ---- never overwrite the input --------------------------------------------------------


def test_output_that_is_the_input_is_refused(small_glb: Path, tmp_path: Path) -> None:
    before = small_glb.read_bytes()
    folder = small_glb.parent
    link = tmp_path / "link.glb"
    link.symlink_to(small_glb)
    for out in (
        small_glb,
        folder / "." / small_glb.name,
        folder / "sub" / ".." / small_glb.name,
        link,  # a symlink to the input
    ):
        if "sub" in out.parts:
            (folder / "sub").mkdir(exist_ok=True)
        r = cli("city", small_glb, "-o", out)
        assert "refusing to overwrite the input" in one_line_error(r) and r.returncode == 2
    # relative spelling, from the input's folder
    r = cli("city", small_glb.name, "-o", f"./{small_glb.name}", cwd=folder)
    assert "refusing to overwrite" in one_line_error(r)
    r = cli("render", small_glb, "-o", link)
    assert "refusing to overwrite" in one_line_error(r, "render")
    r = cli("city", DEMO, "-o", tmp_path / "x.glb", "--png", DEMO)
    assert "refusing to overwrite" in one_line_error(r)
    assert small_glb.read_bytes() == before


# ---- signals and temporary files ---------------------------------------------------

#: A child that runs the CLI with a glTF writer that stops half-way (temp file open).
_SLOW_WRITER = """
import sys, time
import pgcad.io, pgcad.io.gltf
from pgcad.io import atomic_open

def slow(path, shapes, **opts):
    with atomic_open(path, "wb") as f:
        f.write(b"half a file")
        f.flush()
        print("WRITING", flush=True)
        time.sleep(120)

pgcad.io.gltf.write = slow
from pgcad.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _start_slow(tmp_path: Path, out: Path) -> subprocess.Popen[str]:
    p = subprocess.Popen(
        [sys.executable, "-c", _SLOW_WRITER, "city", str(DEMO), "-o", str(out), "--bbox", *SMALL],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
    )
    assert p.stdout is not None
    for line in p.stdout:
        if line.startswith("WRITING"):
            break
    else:
        pytest.fail(f"the child never started writing: {p.communicate()[1]}")
    return p


def _temp_files(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


@pytest.mark.parametrize(
    ("sig", "code", "word"),
    [(signal.SIGTERM, 143, "terminated"), (signal.SIGINT, 130, "interrupted")],
)
def test_sigterm_and_sigint_remove_temp_files(
    tmp_path: Path, sig: int, code: int, word: str
) -> None:
    out = tmp_path / "city.glb"
    p = _start_slow(tmp_path, out)
    temps = _temp_files(tmp_path)
    assert len(temps) == 1 and temps[0].startswith(f".city.glb.pgcad-{p.pid}-")
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == code
    assert err.strip().splitlines() == [f"pgcad city: {word}"]
    assert list(tmp_path.iterdir()) == []  # no temp file, no output


def test_stale_temp_files_of_a_killed_run_are_removed(tmp_path: Path) -> None:
    out = tmp_path / "city.glb"
    p = _start_slow(tmp_path, out)
    p.kill()  # SIGKILL: no clean-up possible
    p.communicate(timeout=60)
    stale = _temp_files(tmp_path)
    assert len(stale) == 1
    # Files that must stay: a running process's temp file (this one's), other names.
    mine = tmp_path / f".city.glb.pgcad-{os.getpid()}-abcd1234.tmp"
    mine.write_bytes(b"in progress")
    other = tmp_path / ".city.glb.x7y8z9.tmp"
    other.write_bytes(b"not ours")
    side = tmp_path / f".other.bin.pgcad-{p.pid}-q1w2e3r4.tmp"  # a sidecar of the killed run
    side.write_bytes(b"stale too")
    r = cli("city", DEMO, "-o", out, "--bbox", *SMALL, "--quiet")
    assert r.returncode == 0, r.stderr
    assert f"removed {tmp_path / stale[0]} (left by a killed run)" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["city.glb", mine.name, other.name])


def test_view_removes_its_temporary_folder_on_sigterm(tmp_path: Path) -> None:
    from pgcad.city import run

    src = tmp_path / "small.city.json"
    run(DEMO, src, bbox=square_bbox(DEMO_CENTRE, 1))
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    p = subprocess.Popen(
        [sys.executable, "-m", "pgcad.cli", "view", str(src), "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**ENV, "TMPDIR": str(tmp)},
    )
    assert p.stdout is not None
    line = p.stdout.readline()
    assert line.startswith("pgcad viewer: http://127.0.0.1:"), p.communicate()[1]
    made = [d.name for d in tmp.iterdir()]
    assert len(made) == 1 and made[0].startswith("pgcad-view-")
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 143 and err.strip().splitlines() == ["pgcad view: terminated"]
    assert list(tmp.iterdir()) == []


# ---- flags ------------------------------------------------------------------------


def _glb_json(path: Path) -> dict:
    data = path.read_bytes()
    (n,) = struct.unpack("<I", data[12:16])
    return json.loads(data[20 : 20 + n])


def test_merge_and_center_reach_the_gltf_writer(tmp_path: Path) -> None:
    runs = {
        "merged": [],
        "split": ["--no-merge"],
        "placed": ["--no-center"],
    }
    docs = {}
    for name, flags in runs.items():
        out = tmp_path / f"{name}.glb"
        r = cli("city", DEMO, "-o", out, "--bbox", *SMALL, "--quiet", *flags)
        assert r.returncode == 0, r.stderr
        docs[name] = _glb_json(out)
    assert len(docs["split"]["nodes"]) > len(docs["merged"]["nodes"])

    def x_range(doc: dict) -> tuple[float, float]:
        pos = [a for a in doc["accessors"] if a.get("type") == "VEC3" and "min" in a]
        return min(a["min"][0] for a in pos), max(a["max"][0] for a in pos)

    lo, hi = x_range(docs["merged"])
    assert abs(lo + hi) < 1e-3  # centred on x
    assert x_range(docs["placed"]) != (lo, hi)


def test_instancing_flag(tmp_path: Path) -> None:
    docs = {}
    for name, flags in {"on": [], "off": ["--no-instancing"]}.items():
        out = tmp_path / f"{name}.glb"
        r = cli("city", DEMO, "-o", out, "--bbox", *SMALL, "--lod", "3", "--quiet", *flags)
        assert r.returncode == 0, r.stderr
        docs[name] = _glb_json(out)
    assert "EXT_mesh_gpu_instancing" in docs["on"]["extensionsUsed"]
    assert "EXT_mesh_gpu_instancing" not in docs["off"]["extensionsUsed"]
    r = cli("city", DEMO, "-o", tmp_path / "x.obj", "--no-instancing")
    assert "--no-instancing applies to glTF output" in one_line_error(r)


def test_format_and_crs(tmp_path: Path) -> None:
    r = cli("city", DEMO, "-o", tmp_path / "a", "--format", "cityjson", "--bbox", *SMALL, "--quiet")
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "a.city.json").read_text())
    assert doc["metadata"]["referenceSystem"].endswith("/EPSG/0/32635")  # default: UTM 35N
    r = cli(
        "city",
        DEMO,
        "-o",
        tmp_path / "b.city.json",
        "--crs",
        "epsg:3067",
        "--bbox",
        *SMALL,
        "--quiet",
    )
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "b.city.json").read_text())
    assert doc["metadata"]["referenceSystem"].endswith("/EPSG/0/3067")
    # the vertices are in metres of that frame: ETRS-TM35FIN puts Helsinki near 385 km E
    t = doc["transform"]
    x = doc["vertices"][0][0] * t["scale"][0] + t["translate"][0]
    assert 380_000 < x < 390_000


def test_demo_prints_all_table1_rows_and_writes_cityjson(tmp_path: Path) -> None:
    r = cli(
        "city", "--demo", "--no-png", "--quiet", "-o", "demo.city.json", cwd=tmp_path, timeout=600
    )
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    rows = [ln.split()[0:2] for ln in lines[1:6]]
    assert rows == [["1", "ha"], ["5", "ha"], ["10", "ha"], ["100", "ha"], ["whole", "extract"]]
    assert (tmp_path / "demo.city.json").is_file() and "wrote demo.city.json" in r.stdout
    assert "Warning" not in r.stderr  # warnings are single lines: "pgcad city: warning: ..."
    if shutil.which("cjval"):
        v = subprocess.run(
            ["cjval", "-s", "demo.city.json"], capture_output=True, text=True, cwd=tmp_path
        )
        assert v.returncode == 0 and "is valid" in v.stdout + v.stderr, v.stdout + v.stderr
    names = sorted(p.name for p in tmp_path.iterdir())
    assert all(
        n == "demo.city.json" or (n.startswith("demo_") and n.endswith(".png")) for n in names
    )


# ---- render without Playwright ----------------------------------------------------------

CHROMIUM = Path("/usr/bin/chromium")


@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs the system Chromium at /usr/bin/chromium")
def test_render_without_playwright(small_glb: Path, tmp_path: Path) -> None:
    """``pgcad render`` with Playwright made unimportable: the system Chromium alone."""
    import numpy as np
    from PIL import Image

    code = (
        "import sys; sys.modules['playwright'] = None\n"  # `import playwright` now fails
        "from pgcad.cli import main; sys.exit(main(sys.argv[1:]))"
    )
    out = tmp_path / "small.png"
    r = subprocess.run(
        [
            sys.executable,
            "-c",
            code,
            "render",
            str(small_glb),
            "-o",
            str(out),
            "--size",
            "320",
            "240",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        env={**ENV, "PGCAD_CHROMIUM": str(CHROMIUM)},
    )
    assert r.returncode == 0, r.stderr
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape == (240, 320, 3)
    background = img[0, 0]
    drawn = np.any(np.abs(img.astype(int) - background) > 16, axis=2)
    assert 0.02 < drawn.mean() < 0.98  # the model covers part of the picture
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20  # shaded, not flat
    assert oct(out.stat().st_mode & 0o777) == oct(0o666 & ~_umask())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["small.png"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_missing_chromium_is_one_line(small_glb: Path, tmp_path: Path) -> None:
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pgcad.cli",
            "render",
            str(small_glb),
            "-o",
            str(tmp_path / "x.png"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env={**ENV, "PGCAD_CHROMIUM": str(tmp_path / "no-such-browser")},
    )
    msg = one_line_error(r, "render")
    assert "no Chromium found" in msg and r.returncode == 1
    r = subprocess.run(
        [sys.executable, "-m", "pgcad.cli", "city", str(DEMO), "-o", str(tmp_path / "c.glb"),
         "--bbox", *SMALL, "--quiet", "--png", str(tmp_path / "c.png")],
        capture_output=True,
        text=True,
        timeout=300,
        env={**ENV, "PGCAD_CHROMIUM": str(tmp_path / "no-such-browser")},
    )  # fmt: skip
    msg = one_line_error(r)
    assert msg.startswith(f"pgcad city: wrote {tmp_path / 'c.glb'} but no picture: no Chromium")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.glb"]


def test_demo_table1_rows_run_beside_the_whole_extract_and_stop_with_it(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The demo's Table 1 rows run in a second process (two cores here): their rows come
    back whole, and an error of the main run stops that process at once."""
    import multiprocessing

    from pgcad import cli as pgcad_cli

    monkeypatch.setattr(pgcad_cli, "_spawn_is_safe", lambda: True)  # (pytest's main is)

    with pgcad_cli._table1_soon(DEMO, (2, None), None, "glb", {}, True) as table1:
        rows = table1()
    assert [name for name, _r in rows] == ["1 ha", "5 ha", "10 ha", "100 ha"]
    assert all(r.buildings > 0 and r.output is not None for _n, r in rows[1:])
    with pytest.raises(RuntimeError, match="main run"):
        with pgcad_cli._table1_soon(DEMO, (2, None), None, "glb", {}, True):
            raise RuntimeError("the main run failed")
    assert multiprocessing.active_children() == []
    with pgcad_cli._table1_soon(DEMO, (2, None), None, "glb", {}, False) as none:
        assert none() == []


def test_demo_from_a_script_without_the_main_guard(tmp_path: Path) -> None:
    """A script calling ``main`` at its top level (no ``if __name__ == "__main__"``) runs
    the demo once: a spawned process would import the script and run it again, so the
    Table 1 rows run in its own process instead."""
    script = tmp_path / "run_demo.py"
    script.write_text(
        "from pgcad.cli import main\n"
        "main(['city', '--demo', '--lod', '2', '--no-png', '--quiet', '-o', 'd.glb'])\n"
    )
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       timeout=300, env=ENV, cwd=tmp_path)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("whole extract") == 1 and r.stdout.count("100 ha") == 1
    assert "Error" not in r.stderr and (tmp_path / "d.glb").is_file()
