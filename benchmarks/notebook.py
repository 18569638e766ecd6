"""Notebook weight: what each displayed 3D view adds, widget versus self-contained iframe.

Run: ``python benchmarks/notebook.py [--ha 1 10 100]``. For the demo city cut to each
area (square boxes around the demo centre), it writes the GLB once, then measures

* ``iframe``: the bytes of ``InlineViewer._repr_html_()``, what the pre-widget ``.show()``
  put into every cell (the viewer script and the model in base64, HTML-escaped);
* ``widget``: the bytes one more ``.show()`` sends to the front end with anywidget: its
  comm open messages (JSON state and binary buffers, recorded through
  ``comm.create_comm``), the model as one binary buffer; and the cell output itself
  (the widget-view reference);
* ``module``: the viewer module sent once per notebook page, on the first view's request.

``wire`` is iframe / widget (bytes to the browser per view), ``ipynb`` iframe / cell output
(bytes per view in the saved notebook, without saved widget state). Target: a further view
costs its GLB plus a few kilobytes on the wire and a few hundred bytes in the notebook
file; the viewer is never repeated.
Needs anywidget (``pip install 'pgcad[notebook]'``).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path
from typing import Any

import comm
from _util import peak_rss_mb, row

import pgcad.data
import pgcad.viewer as viewer
from pgcad.city.generate import DEMO_CENTRE, run, square_bbox
from pgcad.viewer import widget as widget_module


class _RecordingComm(comm.base_comm.BaseComm):  # type: ignore[misc]
    sent: list[int] = []

    def publish_msg(
        self,
        msg_type: str,
        data: Any = None,
        metadata: Any = None,
        buffers: Any = None,
        **keys: Any,
    ) -> None:
        size = len(json.dumps(data or {}, default=str)) + sum(len(b) for b in buffers or [])
        _RecordingComm.sent.append(size)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ha", type=float, nargs="+", default=[1, 10, 100])
    args = ap.parse_args()
    comm.create_comm = _RecordingComm
    module = len(widget_module.viewer_module())
    print(f"viewer module, sent once per notebook page: {module} B")
    widths = (8, 12, 12, 12, 12, 10, 10)
    print(row("ha", "glb_B", "iframe_B", "widget_B", "cell_out_B", "wire", "ipynb", widths=widths))
    with tempfile.TemporaryDirectory() as tmp:
        for ha in args.ha:
            out = Path(tmp) / f"city-{ha:g}.glb"
            run(pgcad.data.demo_path(), out, bbox=square_bbox(DEMO_CENTRE, ha))
            data = out.read_bytes()
            iframe = len(viewer.show(data, widget=False)._repr_html_())
            _RecordingComm.sent = []
            w = viewer.show(data, widget=True)
            sent = sum(_RecordingComm.sent)
            cell = len(json.dumps(w._repr_mimebundle_()[0]))
            widget = sent + cell
            wire, ipynb = f"{iframe / widget:.1f}x", f"{iframe / cell:.0f}x"
            print(row(f"{ha:g}", len(data), iframe, widget, cell, wire, ipynb, widths=widths))
    print(f"peak RSS {peak_rss_mb():.0f} MiB")


if __name__ == "__main__":
    main()
