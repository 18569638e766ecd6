"""Inline, offline display of a model in Jupyter (an ``<iframe srcdoc>``)."""

from __future__ import annotations

import base64
import html
import os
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
        """Return the complete standalone HTML page of the viewer with the model."""
        config = {
            "modelBase64": base64.b64encode(self.data).decode("ascii"),
            "camera": self.camera,
            "colorBy": self.color_by or "material",
        }
        return page_html(config, script_text=viewer_js(), title=self.title)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write :meth:`html` to ``path`` (a page that works offline) and return it."""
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
) -> InlineViewer:
    """Display a model inline in a notebook, offline.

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

    Returns
    -------
    InlineViewer
        An object that Jupyter shows through ``_repr_html_``.

    Examples
    --------
    >>> view = show("model.glb", color_by="kind")  # doctest: +SKIP
    >>> view  # in a notebook cell: the interactive viewer  # doctest: +SKIP
    """
    if title is None:
        title = Path(model).name if isinstance(model, str | os.PathLike) else "pgcad model"
    return InlineViewer(
        model_bytes(model), height=height, camera=camera, color_by=color_by, title=title
    )
