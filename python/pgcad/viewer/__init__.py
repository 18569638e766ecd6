"""The pgcad model viewer: offline three.js in the browser, headless renders, notebooks.

* :func:`serve` (``pgcad view PATH``) serves a model on 127.0.0.1 and opens the
  browser: orbit/pan/zoom, PBR materials, click a shape to see its labels, colour
  the shapes by a label key.
* :func:`render` (``pgcad render PATH -o out.png``) takes a snapshot of the same
  page in the system's headless Chromium, driven over its DevTools pipe
  (:class:`HeadlessChromium`; Playwright optional); :class:`Renderer` reuses one browser.
* :func:`show` displays a model inline in Jupyter: an anywidget view (``pgcad[notebook]``,
  :mod:`pgcad.viewer.widget`) that sends the model as binary and the viewer once per
  notebook page, or a self-contained ``<iframe>`` (no server, no network, no kernel).

The viewer reads the pgcad metadata of each glTF node,
``extras = {"pgcad": {"id": ..., "type": ..., "labels": [{key: value}, ...]}}``.
The page itself is ``static/viewer.js``, three.js bundled by ``viewer/build.sh``.
"""

from __future__ import annotations

from pgcad.viewer._model import (
    STATIC_DIR,
    ViewerError,
    model_bytes,
    prepare_model,
    referenced_files,
)
from pgcad.viewer.chromium import HeadlessChromium
from pgcad.viewer.notebook import InlineViewer, show
from pgcad.viewer.render import CHROMIUM_ARGS, Renderer, find_chromium, render
from pgcad.viewer.server import HOST, ViewerServer, serve

__all__ = [
    "CHROMIUM_ARGS",
    "HOST",
    "HeadlessChromium",
    "STATIC_DIR",
    "InlineViewer",
    "Renderer",
    "ViewerError",
    "ViewerServer",
    "find_chromium",
    "model_bytes",
    "prepare_model",
    "referenced_files",
    "render",
    "serve",
    "show",
]
