"""The pgcad viewer: local server, page in headless Chromium, renders, notebook embedding.

Renders need Debian's Chromium (``apt-get install -y chromium``), driven over its
DevTools pipe; the interactive page tests also need Playwright for Python (``pip install
playwright``; never ``playwright install``). They skip with the reason when one is missing.
"""

from __future__ import annotations

import html
import http.client
import importlib.util
import io
import json
import re
import struct
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from glb_fixture import glb_bytes, write_glb, write_gltf

import pgcad.viewer as viewer
from pgcad.cli import build_parser, main
from pgcad.viewer import ViewerError, ViewerServer

CHROMIUM = viewer.find_chromium()
HAVE_PLAYWRIGHT = importlib.util.find_spec("playwright") is not None
needs_browser = pytest.mark.skipif(
    CHROMIUM is None or not HAVE_PLAYWRIGHT,
    reason=(
        "browser tests need Chromium (apt-get install -y chromium) and Playwright "
        "(pip install playwright): "
        + ("no chromium found" if CHROMIUM is None else "playwright not installed")
    ),
)


@pytest.fixture(scope="module")
def glb(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_glb(tmp_path_factory.mktemp("viewer") / "demo.glb")


@pytest.fixture(scope="module")
def renderer() -> Iterator[viewer.Renderer]:
    if CHROMIUM is None or not HAVE_PLAYWRIGHT:
        pytest.skip("no Chromium or Playwright")
    with viewer.Renderer(timeout=45, engine="playwright") as r:
        yield r


needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="renders need Chromium (apt-get install -y chromium)"
)


@pytest.fixture(scope="module", params=["chromium", "playwright"])
def any_renderer(request: pytest.FixtureRequest) -> Iterator[viewer.Renderer]:
    """A renderer of each engine: the pipe-driven default and Playwright."""
    if CHROMIUM is None:
        pytest.skip("no Chromium found (apt-get install -y chromium)")
    if request.param == "playwright":  # one Playwright per thread: share the module's
        yield request.getfixturevalue("renderer")
        return
    with viewer.Renderer(timeout=45, engine=request.param) as r:
        yield r


@pytest.fixture(scope="module")
def server(glb: Path) -> Iterator[ViewerServer]:
    with ViewerServer(glb) as s:
        yield s


@pytest.fixture
def page(
    request: pytest.FixtureRequest, renderer: viewer.Renderer, server: ViewerServer
) -> Iterator[Any]:
    # batch=1 forces merged draw batches (automatic above 100 meshes, e.g. cities).
    batch = getattr(request, "param", "auto")
    p = renderer.open(f"{server.url}?batch={batch}", (800, 600))
    yield p
    p.close()


def _get(server: ViewerServer, path: str, host: str | None = None) -> tuple[int, bytes]:
    conn = http.client.HTTPConnection(*server.address, timeout=10)
    try:
        headers = {"Host": host} if host else {}
        conn.request("GET", path, headers=headers)
        resp = conn.getresponse()
        return resp.status, resp.read()
    finally:
        conn.close()


# ---- no browser needed --------------------------------------------------------------


def test_fixture_is_valid_glb() -> None:
    data = glb_bytes([])
    magic, version, length = struct.unpack("<4sII", data[:12])
    assert (magic, version, length) == (b"glTF", 2, len(data))
    data = glb_bytes(__import__("glb_fixture").demo_boxes())
    (jlen,) = struct.unpack("<I", data[12:16])
    doc = json.loads(data[20 : 20 + jlen])
    extras = [n["extras"]["pgcad"] for n in doc["nodes"] if "extras" in n]
    assert [e["id"] for e in extras] == ["1", "2", "3", "4"]
    assert extras[0]["labels"][-1] == {"kind": "shed", "height": 3}


def test_server_binds_loopback_and_serves(server: ViewerServer, glb: Path) -> None:
    host, port = server.address
    assert host == "127.0.0.1"
    assert server.url == f"http://127.0.0.1:{port}/"
    status, body = _get(server, "/")
    assert status == 200
    page = body.decode()
    assert '<script src="viewer.js">' in page and '"modelUrl":"model/demo.glb"' in page
    status, body = _get(server, "/viewer.js")
    assert status == 200 and len(body) > 100_000
    assert _get(server, "/model/demo.glb") == (200, glb.read_bytes())
    assert _get(server, "/model/../demo.glb")[0] == 404
    assert _get(server, "/model/other.glb")[0] == 404
    assert _get(server, "/etc/passwd")[0] == 404
    # DNS-rebinding guard: only loopback Host headers are answered.
    assert _get(server, "/", host="evil.example:80")[0] == 403


def test_server_port_option(glb: Path) -> None:
    with ViewerServer(glb) as first:
        port = first.port
    with ViewerServer(glb, port=port) as second:
        assert second.address == ("127.0.0.1", port)


def test_gltf_with_external_buffer(tmp_path: Path) -> None:
    gltf = write_gltf(tmp_path / "m")
    (tmp_path / "secret.txt").write_text("not for the browser")
    with ViewerServer(gltf) as s:
        assert _get(s, "/model/demo.gltf") == (200, gltf.read_bytes())
        assert _get(s, "/model/bin/demo.bin")[1] == (tmp_path / "m/bin/demo.bin").read_bytes()
        assert _get(s, "/model/../secret.txt")[0] == 404
        assert _get(s, "/model/%2e%2e/secret.txt")[0] == 404
        assert _get(s, "/model/./bin/demo.bin")[0] == 200  # the same file, spelled longer


def test_server_serves_only_what_the_model_references(tmp_path: Path) -> None:
    gltf = write_gltf(tmp_path / "m")
    (tmp_path / "m" / "notes.txt").write_text("private, beside the model")
    (tmp_path / "m" / "bin" / "other.bin").write_bytes(b"not referenced")
    (tmp_path / "outside.png").write_bytes(b"\x89PNG outside")
    (tmp_path / "m" / "link.png").symlink_to(tmp_path / "outside.png")
    doc = json.loads(gltf.read_text())
    doc["images"] = [
        {"uri": "link.png"},  # a symlink out of the folder
        {"uri": "../outside.png"},
        {"uri": str(tmp_path / "outside.png")},
        {"uri": "file://" + str(tmp_path / "outside.png")},
        {"uri": "bin%2Fdemo.bin"},  # percent-encoded, inside: fine
    ]
    gltf.write_text(json.dumps(doc))
    with ViewerServer(gltf) as s:
        assert _get(s, "/model/demo.gltf")[0] == 200
        assert _get(s, "/model/bin/demo.bin")[0] == 200
        for path in (
            "/model/notes.txt",
            "/model/bin/other.bin",
            "/model/link.png",
            "/model/../outside.png",
            "/model/" + str(tmp_path / "outside.png"),
            "/model/",
        ):
            assert _get(s, path)[0] == 404, path
    # The same rule for the inline (notebook) embedding: no file from outside the folder.
    with pytest.raises(ViewerError, match=r"link\.png"):
        viewer.model_bytes(gltf)
    # Inline: the buffer becomes a data URI, so the page needs no other file.
    doc = json.loads(viewer.model_bytes(write_gltf(tmp_path / "clean")))
    assert doc["buffers"][0]["uri"].startswith("data:application/octet-stream;base64,")


def test_serve_cli_prints_url(glb: Path) -> None:
    import subprocess
    import sys
    import urllib.request

    proc = subprocess.Popen(
        [sys.executable, "-m", "pgcad.cli", "view", str(glb), "--no-browser"],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        url = re.search(r"http://127\.0\.0\.1:\d+/", line)
        assert url, line
        with urllib.request.urlopen(url.group(0), timeout=10) as resp:
            assert b"viewer.js" in resp.read()
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def test_missing_or_unconvertible_model(tmp_path: Path) -> None:
    with pytest.raises(ViewerError, match="no such model file"):
        ViewerServer(tmp_path / "nope.glb")
    odd = tmp_path / "model.xyz"
    odd.write_text("?")
    with pytest.raises(ViewerError, match=r"cannot (read|convert)"):
        ViewerServer(odd)


def test_inline_viewer_html(glb: Path) -> None:
    v = viewer.show(glb, height=300, color_by="kind", camera=(10, 20, 1.2), widget=False)
    assert v.data == glb.read_bytes()
    frame = v._repr_html_()
    assert frame.startswith("<iframe srcdoc=") and "height:300px" in frame
    doc = html.unescape(re.search(r'srcdoc="([^"]*)"', frame, re.S).group(1))  # type: ignore[union-attr]
    assert doc == v.html()
    assert "<script src=" not in doc  # everything inline: works offline
    cfg = json.loads(re.search(r"PGCAD_CONFIG = (\{.*?\});</script>", doc).group(1))  # type: ignore[union-attr]
    assert cfg["colorBy"] == "kind"
    assert cfg["camera"] == {"azimuth": 10.0, "elevation": 20.0, "distance": 1.2}
    assert viewer.show(glb.read_bytes(), widget=False).data == glb.read_bytes()


def test_cli_parser() -> None:
    args = build_parser().parse_args(
        ["render", "m.glb", "-o", "p.png", "--size", "64", "48", "--camera", "0", "90", "2"]
    )
    assert (args.path, args.output, tuple(args.size), args.camera) == (
        "m.glb",
        "p.png",
        (64, 48),
        [0.0, 90.0, 2.0],
    )
    args = build_parser().parse_args(["view", "m.glb", "--no-browser", "--port", "8123"])
    assert args.no_browser and args.port == 8123


def test_cli_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["view", str(tmp_path / "missing.glb"), "--no-browser"]) == 1
    assert "no such model file" in capsys.readouterr().err
    assert main(["render", str(tmp_path / "missing.glb"), "-o", str(tmp_path / "x.png")]) == 1
    assert not (tmp_path / "x.png").exists()


# ---- in headless Chromium -------------------------------------------------------------


@needs_browser
def test_page_loads_model(page: Any) -> None:
    assert page.evaluate("window.pgcadReady") is True
    assert page.evaluate("window.pgcadError") is None
    assert page.evaluate("pgcadViewer.labelKeys()") == ["height", "kind", "name"]
    shapes = page.evaluate("pgcadViewer.shapes()")
    assert sorted(s["id"] for s in shapes) == ["1", "2", "3", "4"]
    options = page.eval_on_selector_all("#pgcad-colorby option", "os => os.map(o => o.value)")
    assert options == ["material", "height", "kind", "name"]
    assert page.evaluate("pgcadViewer.viewer.batching") is False  # 4 meshes: drawn as they are
    # The texture of box 2 was decoded (a map on its material).
    assert page.evaluate(
        "pgcadViewer.viewer.meshes.some(m => m.material.map && m.material.map.image)"
    )


BATCHING = pytest.mark.parametrize("page", ["auto", "1"], indirect=True, ids=["plain", "batched"])


@needs_browser
@BATCHING
def test_click_shows_labels(page: Any) -> None:
    info = page.locator("#pgcad-info")
    pos = page.evaluate("pgcadViewer.screenPositionOf('2')")
    page.mouse.click(pos["x"], pos["y"])
    info.get_by_text("Beta").wait_for(timeout=5000)
    text = info.inner_text()
    assert "SOLID 2" in text and "tower" in text and "Alpha" not in text
    # Box 3's mesh node has no pgcad extras: picking walks up to its group.
    pos = page.evaluate("pgcadViewer.screenPositionOf('3')")
    page.mouse.click(pos["x"], pos["y"])
    info.get_by_text("Gamma").wait_for(timeout=5000)
    assert "COMPOUND 3" in info.inner_text()
    # Box 1 has two labels: both are listed.
    pos = page.evaluate("pgcadViewer.screenPositionOf('1')")
    page.mouse.click(pos["x"], pos["y"])
    info.get_by_text("Alpha").wait_for(timeout=5000)
    text = info.inner_text()
    assert "house" in text and "shed" in text and "label 2" in text
    # Clicking the background clears the panel.
    page.mouse.click(5, 590)
    info.get_by_text("Click a shape").wait_for(timeout=5000)


def _pixel(page: Any, shape_id: str) -> tuple[int, int, int]:
    from PIL import Image

    pos = page.evaluate(f"pgcadViewer.screenPositionOf('{shape_id}')")
    url = page.evaluate("pgcadViewer.snapshot()")
    img = Image.open(io.BytesIO(__import__("base64").b64decode(url.split(",", 1)[1])))
    r, g, b, *_ = img.convert("RGB").getpixel((int(pos["x"]), int(pos["y"])))
    return r, g, b


@needs_browser
@BATCHING
def test_color_by(page: Any) -> None:
    before = {i: _pixel(page, i) for i in "1234"}
    page.select_option("#pgcad-colorby", "kind")
    legend = page.locator("#pgcad-legend")
    legend.get_by_text("garage").wait_for(timeout=5000)
    text = legend.inner_text()
    # Values sorted, "(none)" last; box 1's value comes from its last label with "kind".
    assert re.findall(r"^(\S+) \(\d+\)$", text, re.M) == ["garage", "shed", "tower", "(none)"]
    assert "house" not in text
    colours = {e["value"]: e["color"] for e in page.evaluate("pgcadViewer.legend()")}
    assert len(set(colours.values())) == 4
    after = {i: _pixel(page, i) for i in "1234"}
    assert len(set(after.values())) == 4
    assert after["1"] != before["1"] and after["2"] != before["2"]
    page.select_option("#pgcad-colorby", "material")
    assert page.locator("#pgcad-legend").is_hidden()
    assert {i: _pixel(page, i) for i in "1234"} == before


def _check_picture(path: Path, size: tuple[int, int]) -> set[tuple[int, int, int]]:
    from PIL import Image

    img = Image.open(path).convert("RGB")
    assert img.size == size
    counts = img.getcolors(maxcolors=size[0] * size[1])
    assert counts is not None
    background_count = max(n for n, _ in counts)
    covered = 1 - background_count / (size[0] * size[1])
    assert covered > 0.05, f"only {covered:.1%} of the picture differs from the background"
    colours = {c for _, c in counts}
    assert len(colours) > 50
    return colours


def test_render_png(any_renderer: viewer.Renderer, glb: Path, tmp_path: Path) -> None:
    renderer = any_renderer
    out = renderer.render(glb, tmp_path / "a.png", size=(320, 240))
    assert out == tmp_path / "a.png"
    plain = _check_picture(out, (320, 240))
    out = renderer.render(
        glb, tmp_path / "b.png", size=(200, 150), camera=(0, 89, 1.0), color_by="kind"
    )
    coloured = _check_picture(out, (200, 150))
    assert plain != coloured
    with pytest.raises(ViewerError, match=r"no label key 'nope'.*kind"):
        renderer.render(glb, tmp_path / "c.png", color_by="nope")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.png"]  # no temp files
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"glTF\x02\x00\x00\x00garbage")
    with pytest.raises(ViewerError, match="could not show the model"):
        renderer.render(broken, tmp_path / "d.png", size=(64, 64))
    assert not (tmp_path / "d.png").exists()


@needs_chromium
def test_render_function_and_cli(glb: Path, tmp_path: Path) -> None:
    out = tmp_path / "cli.png"
    assert main(["render", str(glb), "-o", str(out), "--size", "160", "120"]) == 0
    _check_picture(out, (160, 120))


@needs_browser
def test_gltf_page(renderer: viewer.Renderer, tmp_path: Path) -> None:
    with ViewerServer(write_gltf(tmp_path)) as s:
        p = renderer.open(s.url, (400, 300))
        try:
            assert len(p.evaluate("pgcadViewer.shapes()")) == 4
        finally:
            p.close()


@needs_browser
def test_inline_page_works_offline(renderer: viewer.Renderer, glb: Path) -> None:
    p = renderer.browser.new_page(viewport={"width": 640, "height": 480})
    requests: list[str] = []
    p.on("request", lambda r: requests.append(r.url))
    try:
        p.route(re.compile(r"^https?://"), lambda route: route.abort())
        # Exactly what Jupyter shows: the iframe of _repr_html_.
        p.set_content(viewer.show(glb, height=400, widget=False)._repr_html_())
        frame = p.frame_locator("iframe")
        frame.locator("#pgcad-root canvas").wait_for(timeout=45_000)
        inner = p.frames[1]
        inner.wait_for_function("window.pgcadReady === true || !!window.pgcadError", timeout=45_000)
        assert inner.evaluate("window.pgcadError") is None
        assert len(inner.evaluate("pgcadViewer.shapes()")) == 4
        assert p.locator("iframe").bounding_box()["height"] == pytest.approx(400, abs=4)
    finally:
        p.close()
    assert not [u for u in requests if u.startswith(("http:", "https:"))]


@needs_browser
def test_merged_mesh_is_split_into_shapes(renderer: viewer.Renderer, tmp_path: Path) -> None:
    """A GLB written with merge=True (one mesh, shapes as features) shows one shape per
    feature, with its labels, exactly like a file with a node per shape."""
    import pgcad
    from pgcad.io import gltf

    with pgcad.Model():
        faces = [
            pgcad.Face(
                pgcad.Wire(
                    [
                        pgcad.Vertex(x, 0),
                        pgcad.Vertex(x + 4, 0),
                        pgcad.Vertex(x + 4, 4),
                        pgcad.Vertex(x, 4),
                    ],
                    closed=True,
                )
            )
            for x in (0.0, 8.0, 16.0)
        ]
        for f, name in zip(faces, ["north", "middle", "south"], strict=True):
            f.add_label(Name=name)
        shells = pgcad.FaceExtrusion("E", faces).set_value(3.0).apply()
    shells = shells.of_type(pgcad.ShapeType.SHELL)
    path = gltf.write(tmp_path / "merged.glb", shells, merge=True)
    with ViewerServer(path) as srv:
        p = renderer.open(srv.url, (800, 600))
        try:
            assert p.evaluate("window.pgcadError") is None
            shapes = p.evaluate("pgcadViewer.shapes()")
            assert sorted(s["id"] for s in shapes) == sorted(f"Shell#{s.index}" for s in shells)
            assert p.evaluate("pgcadViewer.labelKeys()") == ["Name", "Operation"]
            pos = p.evaluate(f"pgcadViewer.screenPositionOf('Shell#{shells[1].index}')")
            p.mouse.click(pos["x"], pos["y"])
            info = p.locator("#pgcad-info")
            info.get_by_text("middle").wait_for(timeout=5000)
            assert "north" not in info.inner_text()
        finally:
            p.close()


@needs_browser
def test_gpu_instances_are_shapes(renderer: viewer.Renderer, tmp_path: Path) -> None:
    """Insert's copies written as GPU instances (EXT_mesh_gpu_instancing) show as the
    shapes they belong to: listed, pickable and coloured like the rest."""
    import pgcad
    from pgcad.assets import window_frame
    from pgcad.io import gltf

    with pgcad.Model():
        walls = [
            pgcad.Face(
                pgcad.Wire(
                    [pgcad.Vertex(x, 0, 0), pgcad.Vertex(x + 4, 0, 0),
                     pgcad.Vertex(x + 4, 0, 4), pgcad.Vertex(x, 0, 4)],
                    closed=True,
                )
            )
            for x in (0.0, 8.0, 16.0)
        ]  # fmt: skip
        frames = pgcad.Insert("Frame", walls, window_frame(seated=True)).apply()
    frames = frames.of_type(pgcad.ShapeType.SHELL)
    for f, name in zip(frames, ["north", "middle", "south"], strict=True):
        f.add_label(Name=name)
    path = gltf.write(tmp_path / "inst.glb", frames, merge=True)
    assert "EXT_mesh_gpu_instancing" in path.read_bytes()[:20000].decode("ascii", "replace")
    with ViewerServer(path) as srv:
        p = renderer.open(srv.url, (800, 600))
        try:
            assert p.evaluate("window.pgcadError") is None
            shapes = p.evaluate("pgcadViewer.shapes()")
            assert sorted(s["id"] for s in shapes) == sorted(f"Shell#{s.index}" for s in frames)
            legend = p.evaluate("pgcadViewer.setColorBy('Name')")
            assert sorted((e["value"], e["count"]) for e in legend) == [
                ("middle", 1), ("north", 1), ("south", 1)]  # fmt: skip
            pos = p.evaluate(f"pgcadViewer.screenPositionOf('Shell#{frames[1].index}')")
            # the centre of a frame is its open pane: aim at its bottom bar instead
            got = None
            for dy in range(0, 200, 4):
                got = p.evaluate(f"pgcadViewer.pickAt({pos['x']}, {pos['y'] + dy})")
                if got:
                    break
            assert got is not None and got["id"] == f"Shell#{frames[1].index}"
            assert {"Name": "middle"} in got["labels"]
        finally:
            p.close()
