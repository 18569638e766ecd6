"""The notebook widget: binary model, the viewer module sent once, a real view in Chromium.

The comm tests record what ipywidgets would send to the front end (comm open messages
and their binary buffers) through ``comm.create_comm``. The browser test loads the
widget's ``_esm`` in headless Chromium in a page that plays anywidget's front end
(``render({model, el})``, ``model.get/on/off/send``, custom messages with buffers) and
checks that two views load the viewer module once and both draw the model.
"""

from __future__ import annotations

import base64
import http.server
import io
import json
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from glb_fixture import write_glb

import pgcad
import pgcad.viewer as viewer
from pgcad.viewer import widget as widget_module

anywidget = pytest.importorskip("anywidget", reason="pip install 'pgcad[notebook]'")
comm = pytest.importorskip("comm")

MODULE_SIZE = len(widget_module.viewer_module())


class RecordingComm(comm.base_comm.BaseComm):  # type: ignore[misc]
    """A comm that keeps what it would publish to the front end."""

    log: list[tuple[str, dict[str, Any], list[bytes]]] = []

    def publish_msg(
        self,
        msg_type: str,
        data: Any = None,
        metadata: Any = None,
        buffers: Any = None,
        **keys: Any,
    ) -> None:
        sent = [bytes(b) for b in buffers or []]
        RecordingComm.log.append((msg_type, data or {}, sent))


def _size(data: dict[str, Any], buffers: list[bytes]) -> int:
    return len(json.dumps(data, default=str)) + sum(len(b) for b in buffers)


@pytest.fixture
def sent(monkeypatch: pytest.MonkeyPatch) -> list[tuple[str, dict[str, Any], list[bytes]]]:
    RecordingComm.log = []
    monkeypatch.setattr(comm, "create_comm", RecordingComm)
    return RecordingComm.log


@pytest.fixture(scope="module")
def glb(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_glb(tmp_path_factory.mktemp("widget") / "demo.glb")


def _ask_for_module(w: Any) -> None:
    """What the loader in the front end does on the first view: a custom message."""
    w.comm.handle_msg(
        {
            "content": {
                "comm_id": w.comm.comm_id,
                "data": {"method": "custom", "content": {"type": "pgcad:viewer-module"}},
            },
            "buffers": [],
        }
    )


def test_show_gives_a_widget_with_the_model_as_bytes(glb: Path) -> None:
    w = viewer.show(glb, height=300, color_by="kind", camera=(10, 20, 1.2))
    assert isinstance(w, anywidget.AnyWidget)
    assert w.glb == glb.read_bytes() and isinstance(w.glb, bytes) and w.data == w.glb
    assert (w.height, w.color_by) == (300, "kind")
    assert w.camera == {"azimuth": 10.0, "elevation": 20.0, "distance": 1.2}
    from ipywidgets.widgets.widget import _remove_buffers

    state, paths, buffers = _remove_buffers(w.get_state())
    assert paths == [["glb"]] and [bytes(b) for b in buffers] == [glb.read_bytes()]
    text = json.dumps(state)  # what travels as JSON: no model, no viewer
    assert base64.b64encode(glb.read_bytes()[:60]).decode() not in text
    assert len(text) < 5_000 and len(w._esm) < 5_000
    # The cell output is only a reference to the widget model.
    bundle, _ = w._repr_mimebundle_()
    assert set(bundle) == {"text/plain", "application/vnd.jupyter.widget-view+json"}
    assert len(json.dumps(bundle)) < 500
    # The same model as a standalone page, like InlineViewer.save.
    assert "PGCAD_CONFIG" in w.html() and len(w.html()) > MODULE_SIZE // 2


def test_shapelist_show_is_a_widget() -> None:
    f = pgcad.Face(
        pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(4, 0), pgcad.Vertex(4, 3)], closed=True)
    )
    w = pgcad.ShapeList([f]).show(height=200)
    assert w.glb[:4] == b"glTF" and w.height == 200
    assert "ModelWidget" in repr(w) and str(len(w.glb)) in repr(w)


def test_each_display_adds_only_its_model(glb: Path, sent: list[Any]) -> None:
    data = glb.read_bytes()
    first = viewer.show(data)
    # The widget's comm and its layout's (an ipywidgets Layout: a few hundred bytes).
    opened = [m for m in sent if m[0] == "comm_open"]
    assert len(opened) == 2
    ours = [m for m in opened if "_esm" in m[1]["state"]]
    assert len(ours) == 1 and ours[0][2] == [data]
    first_open = sum(_size(d, b) for _, d, b in opened)
    _ask_for_module(first)  # the first view in the page asks for the viewer once
    replies = [m for m in sent if m[0] == "comm_msg"]
    assert len(replies) == 1
    assert [len(b) for b in replies[0][2]] == [MODULE_SIZE]
    assert replies[0][2][0] == widget_module.viewer_module()
    sent.clear()
    second = viewer.show(data)  # a second .show(): its model and a few KB of state
    assert second.model_id != first.model_id
    second_total = sum(_size(d, b) for _, d, b in sent)
    assert not any(len(b) >= MODULE_SIZE for _, _, bufs in sent for b in bufs)
    assert second_total < len(data) + 8_000, second_total
    assert first_open < len(data) + 8_000
    # The iframe embedding carries the viewer in every cell, as text.
    iframe = len(viewer.show(data, widget=False)._repr_html_())
    assert iframe > MODULE_SIZE > 20 * (second_total - len(data))
    print(
        f"per display: widget {second_total} B (model {len(data)} B), "
        f"iframe {iframe} B ({iframe / second_total:.0f}x); viewer module once: {MODULE_SIZE} B"
    )


def test_widget_traits_update_and_fallback(glb: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    w = viewer.show(glb, widget=True)
    w.color_by = "kind"
    w.camera = {"azimuth": 0.0, "elevation": 90.0, "distance": 1.0}
    assert w.get_state()["color_by"] == "kind"
    assert isinstance(viewer.show(glb, widget=False), viewer.InlineViewer)
    monkeypatch.setattr(widget_module, "HAVE_ANYWIDGET", False)
    with pytest.warns(UserWarning, match=r"pgcad\[notebook\]"):
        assert isinstance(viewer.show(glb), viewer.InlineViewer)


def test_widget_without_anywidget_is_one_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import builtins

    real_import = builtins.__import__

    def no_anywidget(name: str, *args: Any, **kwargs: Any) -> Any:
        if name == "anywidget":
            raise ImportError("No module named 'anywidget'")
        return real_import(name, *args, **kwargs)

    widget_module.widget_class.cache_clear()
    monkeypatch.setattr(builtins, "__import__", no_anywidget)
    try:
        with pytest.raises(viewer.ViewerError, match=r"pip install 'pgcad\[notebook\]'"):
            viewer.show(b"glTF", widget=True)
    finally:
        monkeypatch.undo()
        widget_module.widget_class.cache_clear()


# ---- in headless Chromium --------------------------------------------------------------

CHROMIUM = viewer.find_chromium()

# anywidget's front-end contract, played by the page: model.get/on/off/send, custom
# messages with binary buffers (DataViews), async render returning a cleanup function.
PAGE = """<!DOCTYPE html><html><head><meta charset="utf-8"></head><body>
<div id="cell1" style="width:480px"></div><div id="cell2" style="width:480px"></div>
<script type="module">
import widget from '/loader.js';
window.requests = [];
class Model {
  constructor(state) { this.state = state; this.handlers = {}; }
  get(k) { return this.state[k]; }
  set(k, v) { this.state[k] = v; (this.handlers['change:' + k] || []).forEach((f) => f()); }
  on(ev, f) { (this.handlers[ev] = this.handlers[ev] || []).push(f); }
  off(ev, f) { this.handlers[ev] = (this.handlers[ev] || []).filter((g) => g !== f); }
  send(content) {
    window.requests.push(content);
    fetch('/module.js').then((r) => r.arrayBuffer()).then((b) => {
      const reply = [{ type: content.type }, [new DataView(b)]];
      for (const f of (this.handlers['msg:custom'] || []).slice()) f(...reply);
    });
  }
}
const glb = new DataView(await (await fetch('/model.glb')).arrayBuffer());
const state = () => ({ glb, height: 300, camera: null, color_by: '', background: '' });
window.models = [new Model(state()), new Model(state())];
window.cleanups = await Promise.all(window.models.map((model, i) =>
  widget.render({ model, el: document.getElementById('cell' + (i + 1)) })));
</script></body></html>"""


@pytest.fixture(scope="module")
def widget_site(glb: Path) -> Iterator[str]:
    files = {
        "/": (PAGE.encode(), "text/html"),
        "/loader.js": (widget_module.loader_esm().encode(), "text/javascript"),
        "/module.js": (widget_module.viewer_module(), "text/javascript"),
        "/model.glb": (glb.read_bytes(), "model/gltf-binary"),
    }

    class Handler(http.server.BaseHTTPRequestHandler):
        def do_GET(self) -> None:
            body, kind = files.get(self.path, (b"", ""))
            self.send_response(200 if kind else 404)
            self.send_header("Content-Type", kind or "text/plain")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args: Any) -> None:
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()


def _covered(png_data_url: str) -> float:
    from PIL import Image

    img = Image.open(io.BytesIO(base64.b64decode(png_data_url.split(",", 1)[1]))).convert("RGB")
    counts = img.getcolors(maxcolors=img.width * img.height) or []
    return 1 - max(n for n, _ in counts) / (img.width * img.height)


@pytest.mark.skipif(CHROMIUM is None, reason="needs Chromium (apt-get install -y chromium)")
def test_two_views_in_chromium_load_the_viewer_once(widget_site: str) -> None:
    pytest.importorskip("PIL")
    hosts = "[...document.querySelectorAll('.pgcad-widget')]"
    with viewer.HeadlessChromium(CHROMIUM, viewer.CHROMIUM_ARGS, size=(520, 700)) as b:
        b.navigate(widget_site)
        b.wait_for(
            f"{hosts}.length === 2 && {hosts}.every((h) => h.dataset.pgcadReady === 'true' "
            "|| h.dataset.pgcadError)",
            timeout=60,
        )
        assert b.evaluate(f"{hosts}.map((h) => h.dataset.pgcadError || null)") == [None, None]
        # Two views, one request for the viewer module (cached in the page by its hash).
        requests = b.evaluate("window.requests")
        assert [r["type"] for r in requests] == ["pgcad:viewer-module"]
        assert requests[0]["hash"] in widget_module.loader_esm()
        for i in range(2):
            api = f"{hosts}[{i}].pgcadViewer"
            assert len(b.evaluate(f"{api}.shapes()")) == 4
            size = b.evaluate(
                f"(() => {{ const c = {api}.viewer.renderer.domElement; "
                "return [c.clientWidth, c.clientHeight]; })()"
            )
            assert 296 <= size[1] <= 300 and 400 < size[0] <= 480, size  # less the border
            assert _covered(b.evaluate(f"{api}.snapshot()")) > 0.05
        # A trait change reaches the view: colour by a label key.
        before = b.evaluate(f"{hosts}[0].pgcadViewer.snapshot()")
        b.evaluate("window.models[0].set('color_by', 'kind')")
        legend = b.evaluate(f"{hosts}[0].pgcadViewer.legend()")
        after = b.evaluate(f"{hosts}[0].pgcadViewer.snapshot()")
        assert [e["value"] for e in legend] == ["garage", "shed", "tower", "(none)"]
        assert after != before
        # Cleanup (the cell is cleared): the view and its WebGL context go.
        b.evaluate("window.cleanups[1]()")
        assert b.evaluate(f"{hosts}.length") == 1


# ---- in a real kernel ---------------------------------------------------------------------


def test_saved_notebook_stays_light(glb: Path) -> None:
    """Three views executed in an IPython kernel (nbclient): the saved notebook holds a
    reference per view; with the widget state saved too, each model once and no viewer."""
    nbformat = pytest.importorskip("nbformat", reason="pip install nbclient")
    nbclient = pytest.importorskip("nbclient", reason="pip install nbclient")
    pytest.importorskip("ipykernel", reason="pip install ipykernel")
    cells = [
        "import pgcad, pgcad.viewer\n"
        "w = pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(4, 0), pgcad.Vertex(4, 3)],"
        " closed=True)\nshapes = pgcad.ShapeList([pgcad.Face(w)])\nshapes",
        "shapes.show()",
        f"pgcad.viewer.show({str(glb)!r}, color_by='kind')",
        f"pgcad.viewer.show({str(glb)!r}, height=300)",
    ]
    sizes = {}
    for store in (False, True):
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
        client = nbclient.NotebookClient(nb, timeout=120, store_widget_state=store)
        client.execute()
        text = nbformat.writes(nb)
        sizes[store] = len(text)
        assert "PGCAD_CONFIG" not in text and "srcdoc" not in text
        repr_out = nb.cells[0].outputs[0]["data"]
        assert set(repr_out) == {"text/plain"} and "ShapeList(1 shapes" in repr_out["text/plain"]
        for cell in nb.cells[1:]:
            (out,) = cell.outputs
            assert set(out["data"]) == {"text/plain", "application/vnd.jupyter.widget-view+json"}
    models = 2 * len(glb.read_bytes()) * 4 / 3 + 2_000  # base64 of the two file views, + ours
    assert sizes[False] < 5_000, sizes
    assert sizes[True] < models + 3 * 8_000 < MODULE_SIZE, sizes
