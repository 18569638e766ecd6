"""The notebook widget: a model shown through anywidget, the viewer sent once per page.

A widget's state is small: its ``_esm`` is the loader ``static/widget_loader.js`` (a few
kilobytes) and its model is the binary trait ``glb`` (sent as a binary buffer of the
comm message, never as base64 text). The viewer module itself (``static/widget.js``,
three.js and the viewer, about 0.8 MB) is sent at most once per notebook page: the first
view asks the kernel for it with a custom message, every later view reuses the copy it
cached in the page. The cell output is only the widget's reference (its model id).

anywidget is an optional dependency (``pip install 'pgcad[notebook]'``), imported when
:func:`widget_class` is first called, so importing :mod:`pgcad.viewer` never needs it.
"""

from __future__ import annotations

import functools
import hashlib
from typing import Any

from pgcad.viewer._model import STATIC_DIR, ViewerError
from pgcad.viewer._page import camera_config

__all__ = ["HAVE_ANYWIDGET", "loader_esm", "viewer_module", "widget_class"]

#: The custom message type by which a view asks for (and receives) the viewer module.
MODULE_MESSAGE = "pgcad:viewer-module"


def _have_anywidget() -> bool:
    import importlib.util

    return importlib.util.find_spec("anywidget") is not None


#: Whether anywidget is installed (``pgcad[notebook]``); decided when this module loads.
HAVE_ANYWIDGET = _have_anywidget()


@functools.cache
def viewer_module() -> bytes:
    """Return the viewer's ES module (``static/widget.js``), the bytes sent once per page.

    Returns
    -------
    bytes
        The module's UTF-8 text; it exports ``mount(element, model)`` and anywidget's
        ``{render}``.

    Raises
    ------
    ViewerError
        If ``static/widget.js`` is missing (rebuild it with ``bash viewer/build.sh``).

    Examples
    --------
    >>> code = viewer_module()
    >>> b"export" in code[-4000:] and len(code) > 100_000
    True
    """
    path = STATIC_DIR / "widget.js"
    if not path.is_file():
        raise ViewerError(f"{path} is missing: rebuild it with `bash viewer/build.sh`")
    return path.read_bytes()


@functools.cache
def loader_esm() -> str:
    """Return the widget's ``_esm``: the small loader, naming the viewer module's hash.

    The page caches the viewer module under this hash, so a notebook that runs against
    a newer pgcad loads the new module instead of reusing an old one.

    Returns
    -------
    str
        JavaScript text (a few kilobytes), an ES module with a default ``{render}``.

    Examples
    --------
    >>> esm = loader_esm()
    >>> len(esm) < 5_000, "export default" in esm, "__PGCAD_VIEWER_HASH__" in esm
    (True, True, False)
    """
    text = (STATIC_DIR / "widget_loader.js").read_text(encoding="utf-8")
    digest = hashlib.sha256(viewer_module()).hexdigest()[:16]
    return text.replace("__PGCAD_VIEWER_HASH__", digest)


@functools.cache
def widget_class() -> type[Any]:
    """Return the anywidget class of the 3D view (defined on the first call).

    The class is ``ModelWidget(glb, *, height=480, camera=None, color_by=None,
    background=None, title="pgcad model")``; its traits ``glb`` (bytes), ``height``
    (int), ``camera`` (dict or None), ``color_by`` (str) and ``background`` (str) are
    synced with the view, so assigning one (``w.color_by = "kind"``) updates the view.
    ``w.html()`` and ``w.save(path)`` give the standalone offline page of the same model
    (:class:`pgcad.viewer.InlineViewer`); ``w.data`` is the model's GLB bytes.

    Returns
    -------
    type
        A subclass of ``anywidget.AnyWidget``.

    Raises
    ------
    ViewerError
        If anywidget is not installed (``pip install 'pgcad[notebook]'``).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.viewer import model_bytes
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
    ...                           closed=True))
    >>> if HAVE_ANYWIDGET:  # pip install 'pgcad[notebook]'
    ...     w = widget_class()(model_bytes(pgcad.ShapeList([f])), color_by="kind")
    ...     assert w.glb[:4] == b"glTF" and w.color_by == "kind" and w.height == 480
    ...     w.color_by = "material"  # the view follows
    """
    try:
        import anywidget
        import traitlets
    except ImportError as exc:
        raise ViewerError(
            f"the notebook widget needs anywidget ({exc}): pip install 'pgcad[notebook]'"
        ) from exc

    from pgcad.viewer.notebook import InlineViewer

    class ModelWidget(anywidget.AnyWidget):  # type: ignore[misc]
        """The 3D view of a model in a notebook (see :func:`widget_class`)."""

        _esm = loader_esm()
        glb = traitlets.Bytes(b"").tag(sync=True)
        height = traitlets.Int(480).tag(sync=True)
        camera = traitlets.Dict(allow_none=True, default_value=None).tag(sync=True)
        color_by = traitlets.Unicode("").tag(sync=True)
        background = traitlets.Unicode("").tag(sync=True)

        def __init__(
            self,
            glb: bytes,
            *,
            height: int = 480,
            camera: Any = None,
            color_by: str | None = None,
            background: str | None = None,
            title: str = "pgcad model",
        ) -> None:
            super().__init__(
                glb=bytes(glb),
                height=int(height),
                camera=camera_config(camera),
                color_by=color_by or "",
                background=background or "",
            )
            self.title = title
            self.on_msg(self._answer)

        def _answer(self, _widget: Any, content: Any, _buffers: Any) -> None:
            if isinstance(content, dict) and content.get("type") == MODULE_MESSAGE:
                try:
                    module = viewer_module()
                except ViewerError as exc:
                    self.send({"type": MODULE_MESSAGE, "error": str(exc)})
                    return
                self.send({"type": MODULE_MESSAGE}, buffers=[module])

        @property
        def data(self) -> bytes:
            """The model's GLB bytes (``glb``; as :attr:`InlineViewer.data`)."""
            return bytes(self.glb)

        def html(self) -> str:
            """Return the standalone offline HTML page of this model."""
            return self._inline().html()

        def save(self, path: Any) -> Any:
            """Write the standalone offline page of this model to ``path``; return it."""
            return self._inline().save(path)

        def _inline(self) -> InlineViewer:
            return InlineViewer(
                self.glb,
                height=self.height,
                camera=self.camera,
                color_by=self.color_by or None,
                title=self.title,
            )

        def __repr__(self) -> str:
            return f"<pgcad ModelWidget {self.title!r}: {len(self.glb)} bytes of glTF>"

    ModelWidget.__module__ = __name__
    ModelWidget.__qualname__ = "ModelWidget"
    return ModelWidget
