"""Inline display of a model in Jupyter: the anywidget view, or a self-contained iframe."""

from __future__ import annotations

import base64
import html
import os
import warnings
from pathlib import Path
from typing import Any

from pgcad.viewer._model import model_bytes, viewer_js
from pgcad.viewer._page import camera_config, page_html

__all__ = ["InlineViewer", "show"]


class InlineViewer:
    """A model shown by the bundled viewer, self-contained (no network, no server).

    Jupyter displays it through :meth:`_repr_html_`: an ``<iframe>`` whose
    ``srcdoc`` holds the viewer script (about 0.8 MB) and the model in base64.

    Parameters
    ----------
    data : bytes
        GLB bytes (or ``.gltf`` JSON with inlined resources).
    height : int
        Height of the frame in pixels.
    camera : (azimuth, elevation, distance-factor) or dict, optional
        Initial camera.
    color_by : str, optional
        Label key to colour by at start.
    title : str
        Title of the page.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.viewer import model_bytes
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
    ...                           closed=True))
    >>> v = InlineViewer(model_bytes(pgcad.ShapeList([f])), height=300, color_by="kind")
    >>> frame = v._repr_html_()  # what Jupyter shows
    >>> frame.startswith("<iframe srcdoc="), "height:300px" in frame
    (True, True)
    """

    def __init__(
        self,
        data: bytes,
        *,
        height: int = 480,
        camera: Any = None,
        color_by: str | None = None,
        title: str = "pgcad model",
    ) -> None:
        self.data = bytes(data)
        self.height = int(height)
        self.camera = camera_config(camera)
        self.color_by = color_by
        self.title = title

    def html(self) -> str:
        """Return the complete standalone HTML page of the viewer with the model.

        Examples
        --------
        >>> import pgcad
        >>> from pgcad.viewer import model_bytes
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
        ...                           closed=True))
        >>> page = InlineViewer(model_bytes(pgcad.ShapeList([f])), title="triangle").html()
        >>> page.startswith("<!DOCTYPE"), "<title>triangle</title>" in page, "modelBase64" in page
        (True, True, True)
        """
        config = {
            "modelBase64": base64.b64encode(self.data).decode("ascii"),
            "camera": self.camera,
            "colorBy": self.color_by or "material",
        }
        return page_html(config, script_text=viewer_js(), title=self.title)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write :meth:`html` to ``path`` (a page that works offline) and return it.

        Examples
        --------
        >>> import tempfile, pgcad
        >>> from pgcad.viewer import model_bytes
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
        ...                           closed=True))
        >>> view = InlineViewer(model_bytes(pgcad.ShapeList([f])))
        >>> out = view.save(Path(tempfile.mkdtemp()) / "t.html")
        >>> out.name, out.stat().st_size > 100_000  # the viewer and the model: works offline
        ('t.html', True)
        """
        out = Path(path)
        out.write_text(self.html(), encoding="utf-8")
        return out

    def _repr_html_(self) -> str:
        doc = html.escape(self.html(), quote=True)
        return (
            f'<iframe srcdoc="{doc}" style="width:100%;height:{self.height}px;'
            'border:1px solid #ccc;border-radius:4px" '
            f'title="{html.escape(self.title)}" loading="lazy"></iframe>'
        )

    def __repr__(self) -> str:
        return f"<InlineViewer {self.title!r}: {len(self.data)} bytes of glTF>"


def show(
    model: Any,
    *,
    height: int = 480,
    camera: Any = None,
    color_by: str | None = None,
    title: str | None = None,
    widget: bool | None = None,
) -> Any:
    """Display a model inline in a notebook.

    With anywidget installed (``pip install 'pgcad[notebook]'``) the view is a widget
    (:func:`pgcad.viewer.widget.widget_class`): the model travels as binary GLB bytes, the
    viewer module is sent once per notebook page, and the cell output is a small reference,
    so a notebook with many views stays light. Without it (or with ``widget=False``) the
    view is an :class:`InlineViewer`, a self-contained ``<iframe>`` that carries the viewer
    (about 0.8 MB) and the model in base64 in every cell: it needs no kernel to display.

    Parameters
    ----------
    model : str, PathLike, bytes or shapes
        A ``.glb``/``.gltf`` path, GLB bytes, any file :func:`pgcad.io.read`
        reads, or shapes that :func:`pgcad.io.write` accepts.
    height : int
        Height of the view in pixels.
    camera : (azimuth, elevation, distance-factor) or dict, optional
        Initial camera, degrees and a factor of the framing distance.
    color_by : str, optional
        Label key to colour by at start.
    title : str, optional
        Title (default: the file name).
    widget : bool, optional
        True: the anywidget view (a :class:`~pgcad.viewer.ViewerError` if anywidget is
        missing); False: the self-contained iframe; None (default): the widget when
        anywidget is installed, else the iframe with a warning.

    Returns
    -------
    ModelWidget or InlineViewer
        An object that Jupyter displays; both have ``html()`` and ``save(path)`` for a
        standalone offline page.

    Examples
    --------
    >>> import pgcad
    >>> box = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0),
    ...                              pgcad.Vertex(1, 1)], closed=True))
    >>> view = show(pgcad.ShapeList([box]), widget=False, color_by="kind")
    >>> view.data[:4], "<iframe srcdoc=" in view._repr_html_()
    (b'glTF', True)
    >>> view = show("model.glb", color_by="kind")  # in a notebook: a widget  # doctest: +SKIP
    """
    from pgcad.viewer import widget as widget_module

    if title is None:
        title = Path(model).name if isinstance(model, str | os.PathLike) else "pgcad model"
    if widget is None:
        widget = widget_module.HAVE_ANYWIDGET
        if not widget:
            warnings.warn(
                "pgcad.viewer.show: anywidget is not installed, so the view embeds the "
                "0.8 MB viewer in the cell; pip install 'pgcad[notebook]' for a light widget",
                stacklevel=2,
            )
    data = model_bytes(model)
    if widget:
        cls = widget_module.widget_class()
        return cls(data, height=height, camera=camera, color_by=color_by, title=title)
    return InlineViewer(data, height=height, camera=camera, color_by=color_by, title=title)
