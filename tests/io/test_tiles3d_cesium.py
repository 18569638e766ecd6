"""The demo tileset in CesiumJS, in headless Chromium: it loads, draws and keeps its features.

Offline: CesiumJS (npm ``cesium``, installed into tests/io/node by scripts/install.sh) is
served from localhost with the tileset; no Cesium ion, no imagery (a plain globe); any
request leaving localhost fails the test.
"""

from __future__ import annotations

import base64
import functools
import http.server
import io
import json
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from tests.io.test_tiles3d import validator_home

import pgcad.data
from pgcad.io import tiles3d
from pgcad.viewer.render import CHROMIUM_ARGS, find_chromium

NODE_DIR = Path(__file__).parent / "node"

PAGE = """<!doctype html>
<html><head><meta charset="utf-8">
<script>window.CESIUM_BASE_URL = "/cesium/";</script>
<script src="/cesium/Cesium.js"></script>
<link href="/cesium/Widgets/widgets.css" rel="stylesheet">
<style>html, body, #map { margin: 0; width: 100%; height: 100%; overflow: hidden; }</style>
</head><body><div id="map"></div><script>
(async () => {
  try {
    const viewer = new Cesium.Viewer("map", {
      baseLayer: false, baseLayerPicker: false, geocoder: false, timeline: false,
      animation: false, homeButton: false, sceneModePicker: false, infoBox: false,
      navigationHelpButton: false, fullscreenButton: false, selectionIndicator: false,
      terrainProvider: new Cesium.EllipsoidTerrainProvider(), skyBox: false,
      skyAtmosphere: false, contextOptions: { webgl: { preserveDrawingBuffer: true } },
      requestRenderMode: true, maximumRenderTimeChange: Infinity,  // software GL: no idle frames
    });
    viewer.scene.globe.baseColor = Cesium.Color.fromCssColorString("#b0b0b0");
    viewer.scene.globe.showGroundAtmosphere = false;
    const failed = [];
    const tileset = await Cesium.Cesium3DTileset.fromUrl("/ts/tileset.json");
    tileset.tileFailed.addEventListener((e) => failed.push(String(e.message)));
    viewer.scene.primitives.add(tileset);
    window.pgcadShow = (on) => { tileset.show = on; };
    // one frame drawn now, read back from the canvas (no wait for the compositor)
    window.pgcadShot = () => { viewer.render(); return viewer.canvas.toDataURL("image/png"); };
    tileset.allTilesLoaded.addEventListener(() => {
      if (window.pgcadDone) return;
      let features = 0, tiles = 0, ids = [];
      const walk = (t) => {
        if (t.content && t.content.featuresLength) {
          tiles += 1;
          features += t.content.featuresLength;
          ids.push(String(t.content.getFeature(0).getProperty("id")));
        }
        t.children.forEach(walk);
      };
      walk(tileset.root);
      window.pgcadDone = { tiles, features, ids, failed, loaded: tileset.tilesLoaded };
    });
    await viewer.zoomTo(tileset, new Cesium.HeadingPitchRange(0.6, -0.7, 0));
  } catch (e) {
    window.pgcadError = String(e && e.stack ? e.stack : e);
  }
})();
</script></body></html>
"""


def cesium_build() -> Path | None:
    """CesiumJS's built files: tests/io/node (scripts/install.sh), else the validator's copy."""
    for root in (NODE_DIR / "node_modules", validator_home() / "node_modules"):
        build = root / "cesium" / "Build" / "Cesium"
        if (build / "Cesium.js").is_file():
            return build
    return None


@pytest.fixture(scope="module")
def demo_tileset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from pgcad.city.generate import run

    city, _ = run(pgcad.data.demo_path(), None)
    out = tmp_path_factory.mktemp("cesium")
    return tiles3d.write(out / "tileset.json", city.shapes, max_features=400)


@pytest.fixture
def served(demo_tileset: Path, tmp_path: Path) -> Iterator[str]:
    build = cesium_build()
    if build is None:
        pytest.skip("CesiumJS is not installed: run `npm ci --prefix tests/io/node`")
    (tmp_path / "cesium").symlink_to(build)
    (tmp_path / "ts").symlink_to(demo_tileset.parent)
    (tmp_path / "index.html").write_text(PAGE)

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args: Any) -> None:
            pass

    handler = functools.partial(Quiet, directory=str(tmp_path))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


def _png(data_url: str) -> bytes:
    head, _, body = data_url.partition(",")
    assert head == "data:image/png;base64", head[:40]
    return base64.b64decode(body)


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def test_demo_tileset_loads_and_draws_in_cesium(
    served: str, demo_tileset: Path, tmp_path: Path
) -> None:
    chromium = find_chromium()
    if chromium is None:
        pytest.skip("no Chromium (install Debian's chromium)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright (dev extra)")
    pytest.importorskip("PIL", reason="pillow (dev extra)")
    want_features = 0
    for glb in (demo_tileset.parent / "tileset").glob("*.glb"):
        data = glb.read_bytes()
        n = int.from_bytes(data[12:16], "little")
        doc = json.loads(data[20 : 20 + n])
        want_features += doc["extensions"]["EXT_structural_metadata"]["propertyTables"][0]["count"]
    outside: list[str] = []
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium, args=list(CHROMIUM_ARGS))
        try:
            page = browser.new_page(viewport={"width": 800, "height": 600})
            page.set_default_timeout(180_000)  # software WebGL on a busy machine

            def only_local(route: Any) -> None:
                url = route.request.url
                if url.startswith(served) or url.startswith("data:") or url.startswith("blob:"):
                    route.continue_()
                else:
                    outside.append(url)
                    route.abort()

            page.route("**/*", only_local)
            page.goto(served + "/index.html")
            page.wait_for_function(
                "window.pgcadDone || window.pgcadError", timeout=180_000, polling=500
            )
            err = page.evaluate("window.pgcadError || null")
            assert err is None, err
            done = page.evaluate("window.pgcadDone")
            with_tiles = _png(page.evaluate("window.pgcadShot()"))
            page.evaluate("window.pgcadShow(false)")
            without = _png(page.evaluate("window.pgcadShot()"))
        finally:
            browser.close()
    (tmp_path / "cesium.png").write_bytes(with_tiles)
    assert done["failed"] == [] and done["loaded"]
    assert done["tiles"] == len(list((demo_tileset.parent / "tileset").glob("*.glb")))
    assert done["features"] == want_features
    assert any(i.startswith("way/") for i in done["ids"])
    a, b = _pixels(with_tiles), _pixels(without)
    assert len(np.unique(a.reshape(-1, 3), axis=0)) > 50  # not a blank or flat picture
    changed = np.abs(a - b).sum(axis=2) > 30
    assert changed.mean() > 0.05, f"the tileset covers only {changed.mean():.1%} of the view"
    assert outside == []
