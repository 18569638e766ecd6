"""Headless snapshots of the viewer page (``pgcad render``) in the system Chromium.

By default Chromium is driven directly over its DevTools pipe
(:class:`pgcad.viewer.chromium.HeadlessChromium`), so a plain ``pip install pgcad``
plus a system Chromium is enough; ``engine="playwright"`` uses Playwright for Python
instead (optional; it also gives the interactive page to tests and tools).
"""

from __future__ import annotations

import asyncio
import base64
import concurrent.futures
import os
import shutil
import urllib.parse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pgcad.io import atomic_open
from pgcad.viewer._model import ViewerError
from pgcad.viewer._page import camera_config
from pgcad.viewer.chromium import HeadlessChromium
from pgcad.viewer.server import ViewerServer

__all__ = ["CHROMIUM_ARGS", "Renderer", "find_chromium", "render"]

#: Chromium flags for an offline, root-friendly browser with software WebGL (SwiftShader).
#: Both engines add ``--headless`` and a fresh temporary ``--user-data-dir`` themselves.
CHROMIUM_ARGS: tuple[str, ...] = (
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
)

_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")


def find_chromium() -> str | None:
    """Return the Chromium executable to use, or None.

    ``$PGCAD_CHROMIUM`` wins, then Debian's ``/usr/bin/chromium`` and a few usual
    names on ``PATH``.

    Examples
    --------
    >>> exe = find_chromium()
    >>> exe is None or os.access(exe, os.X_OK)
    True
    """
    env = os.environ.get("PGCAD_CHROMIUM")
    if env:
        return env if os.access(env, os.X_OK) else None
    for cand in _CANDIDATES:
        if os.access(cand, os.X_OK):
            return cand
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


def _write_atomic(data: bytes, out: Path) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_open(out, "wb") as f:
        f.write(data)


#: What the page says when it has drawn the model, or failed to.
_DONE = "(window.pgcadReady === true || !!window.pgcadError)"

ENGINES = ("chromium", "playwright")


class Renderer:
    """A headless Chromium that renders snapshots; reuse it for many pictures.

    Parameters
    ----------
    chromium : str, optional
        The browser executable (default :func:`find_chromium`).
    timeout : float
        Seconds to wait for the browser and for a model to be drawn.
    engine : {"chromium", "playwright"}
        ``"chromium"`` (the default) drives the browser over its DevTools pipe with no
        other package; ``"playwright"`` needs Playwright for Python and gives
        :attr:`browser` and :meth:`open` (interactive pages, for tests and tools).

    Raises
    ------
    ViewerError
        If no Chromium is found, Playwright is missing for ``engine="playwright"``, or
        the browser does not start.

    Examples
    --------
    >>> with Renderer() as r:  # doctest: +SKIP
    ...     r.render("city.glb", "a.png", camera=(0, 60, 1))
    ...     r.render("city.glb", "b.png", color_by="kind")
    """

    def __init__(
        self, chromium: str | None = None, *, timeout: float = 60.0, engine: str = "chromium"
    ) -> None:
        if engine not in ENGINES:
            raise ValueError(f"engine must be one of {ENGINES}, not {engine!r}")
        exe = chromium or find_chromium()
        if exe is None:
            raise ViewerError(
                "no Chromium found: install it (Debian: apt-get install -y chromium) "
                "or set PGCAD_CHROMIUM to its path"
            )
        self.timeout = timeout
        self.engine = engine
        self._pw: Any = None
        self._browser: Any = None
        self._cdp: HeadlessChromium | None = None
        self._count = 0
        if engine == "chromium":
            self._cdp = HeadlessChromium(exe, CHROMIUM_ARGS, timeout=timeout)
            return
        try:
            from playwright.sync_api import sync_playwright
        except ImportError as exc:
            raise ViewerError(
                "the playwright engine needs Playwright for Python: pip install playwright "
                "(do not run `playwright install`; the system Chromium is used), "
                "or use the default engine"
            ) from exc
        self._pw = sync_playwright().start()
        try:
            self._browser = self._pw.chromium.launch(
                executable_path=exe,
                headless=True,
                args=list(CHROMIUM_ARGS),
                timeout=timeout * 1000,
            )
        except Exception as exc:
            self._pw.stop()
            raise ViewerError(f"could not start {exe}: {exc}") from exc

    @property
    def browser(self) -> Any:
        """The Playwright ``Browser`` (``engine="playwright"`` only; for tests and tools)."""
        if self._browser is None:
            raise ViewerError("Renderer.browser needs engine='playwright'")
        return self._browser

    def open(self, url: str, size: tuple[int, int] = (1024, 768)) -> Any:
        """Open ``url`` in a new page of ``size`` and wait until the model is drawn
        (``engine="playwright"`` only).

        Returns
        -------
        playwright.sync_api.Page
            The page; the caller closes it.

        Examples
        --------
        >>> import importlib.util, tempfile, pgcad, pgcad.io
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
        ...                           closed=True))
        >>> f.add_label(Kind="roof")
        >>> glb = pgcad.io.write(Path(tempfile.mkdtemp()) / "tri.glb", pgcad.ShapeList([f]))
        >>> if find_chromium() and importlib.util.find_spec("playwright"):
        ...     with ViewerServer(glb) as s, Renderer(engine="playwright") as r:
        ...         page = r.open(s.url, (320, 240))
        ...         assert page.evaluate("pgcadViewer.labelKeys()") == ["Kind"]
        ...         page.close()
        """
        w, h = (int(v) for v in size)
        page = self.browser.new_page(viewport={"width": w, "height": h}, device_scale_factor=1)
        try:
            page.goto(url, wait_until="load", timeout=self.timeout * 1000)
            page.wait_for_function(_DONE, timeout=self.timeout * 1000)
            error = page.evaluate("window.pgcadError")
        except Exception as exc:
            page.close()
            raise ViewerError(
                f"the viewer did not draw {url} within {self.timeout} s: {exc}"
            ) from exc
        except BaseException:
            page.close()
            raise
        if error:
            page.close()
            raise ViewerError(f"the viewer could not show the model: {error}")
        return page

    def _snapshot_cdp(self, url: str, size: tuple[int, int], color_by: str | None) -> Any:
        """Load the viewer page in the pipe-driven browser; return the snapshot data URL."""
        assert self._cdp is not None
        self._count += 1
        token = f"pgcadRender={self._count}"
        url = f"{url}&{token}"
        b = self._cdp
        b.resize(size)
        b.navigate(url)
        try:
            b.wait_for(f"location.href.endsWith({token!r}) && {_DONE}", self.timeout)
        except ViewerError as exc:
            raise ViewerError(f"the viewer did not draw {url} within {self.timeout} s") from exc
        error = b.evaluate("window.pgcadError || null")
        if error:
            raise ViewerError(f"the viewer could not show the model: {error}")
        if color_by is not None:
            _check_key(color_by, b.evaluate("pgcadViewer.labelKeys()"))
        return b.evaluate("pgcadViewer.snapshot()")

    def render(
        self,
        path: str | os.PathLike[str],
        out_png: str | os.PathLike[str],
        size: tuple[int, int] = (1024, 768),
        camera: Sequence[float] | dict[str, float] | None = None,
        color_by: str | None = None,
        *,
        background: str | None = None,
    ) -> Path:
        """Render ``path`` to ``out_png``; see :func:`render`.

        Examples
        --------
        >>> import tempfile, pgcad, pgcad.io
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
        ...                           closed=True))
        >>> d = Path(tempfile.mkdtemp())
        >>> glb = pgcad.io.write(d / "tri.glb", pgcad.ShapeList([f]))
        >>> if find_chromium():  # one browser, many pictures
        ...     with Renderer() as r:
        ...         for az in (0, 90):
        ...             out = r.render(glb, d / f"{az}.png", size=(160, 120), camera=(az, 60, 1))
        ...             assert out.read_bytes()[1:4] == b"PNG"
        """
        w, h = (int(v) for v in size)
        if w <= 0 or h <= 0 or w > 8192 or h > 8192:
            raise ValueError(f"size must be between 1 and 8192 pixels, not {size}")
        query: dict[str, str] = {"ui": "0"}
        cam = camera_config(camera)
        if cam is not None:
            query["camera"] = f"{cam['azimuth']},{cam['elevation']},{cam['distance']}"
        if background:
            query["background"] = background
        if color_by and color_by != "material":
            query["colorBy"] = color_by
        key = query.get("colorBy")
        with ViewerServer(path) as server:
            page_url = server.url + "?" + urllib.parse.urlencode(query)
            if self._cdp is not None:
                url = self._snapshot_cdp(page_url, (w, h), key)
            else:
                page = self.open(page_url, (w, h))
                try:
                    if key is not None:
                        _check_key(key, page.evaluate("pgcadViewer.labelKeys()"))
                    url = page.evaluate("pgcadViewer.snapshot()")
                finally:
                    page.close()
        prefix = "data:image/png;base64,"
        if not isinstance(url, str) or not url.startswith(prefix):
            raise ViewerError("the viewer returned no PNG snapshot")
        out = Path(out_png)
        _write_atomic(base64.b64decode(url[len(prefix) :]), out)
        return out

    def close(self) -> None:
        """Close the browser.

        Examples
        --------
        >>> if find_chromium():
        ...     r = Renderer()
        ...     r.close()  # the browser process ends; `with Renderer() as r:` does it
        ...     r.close()  # closing again does nothing
        """
        if self._cdp is not None:
            self._cdp.close()
            return
        try:
            self._browser.close()
        finally:
            self._pw.stop()

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _check_key(key: str, keys: list[str]) -> None:
    if key not in keys:
        raise ViewerError(
            f"no label key {key!r} in the model; keys: {', '.join(keys)}"
            if keys
            else f"no label key {key!r}: the model has no labels"
        )


def _render(*args: Any, **kwargs: Any) -> Path:
    chromium = kwargs.pop("chromium", None)
    timeout = kwargs.pop("timeout", 60.0)
    engine = kwargs.pop("engine", "chromium")
    with Renderer(chromium, timeout=timeout, engine=engine) as r:
        return r.render(*args, **kwargs)


def render(
    path: str | os.PathLike[str],
    out_png: str | os.PathLike[str],
    size: tuple[int, int] = (1024, 768),
    camera: Sequence[float] | dict[str, float] | None = None,
    color_by: str | None = None,
    *,
    background: str | None = None,
    chromium: str | None = None,
    timeout: float = 60.0,
    engine: str = "chromium",
) -> Path:
    """Render a model to a PNG picture with the viewer in headless Chromium.

    This is ``pgcad render``. For many pictures, use one :class:`Renderer`.

    Parameters
    ----------
    path : str or PathLike
        A ``.glb``/``.gltf`` file, or any file :func:`pgcad.io.read` reads.
    out_png : str or PathLike
        The picture to write (atomically: a temporary file, then :func:`os.replace`).
    size : (int, int)
        Width and height in pixels.
    camera : (azimuth, elevation, distance-factor) or dict, optional
        Degrees around the vertical axis (0 looks from glTF +Z, 90 from +X),
        degrees above the horizon, and a factor of the distance that frames the
        whole model. Default ``(45, 30, 1)``.
    color_by : str, optional
        Colour the shapes by their value of this label key (categorical palette).
    background : str, optional
        CSS colour of the background.
    chromium : str, optional
        The browser executable (default :func:`find_chromium`).
    timeout : float
        Seconds to wait for the browser and the model.
    engine : {"chromium", "playwright"}
        How to drive the browser (see :class:`Renderer`); the default needs no package.

    Returns
    -------
    Path
        ``out_png``.

    Raises
    ------
    ViewerError
        If Chromium (or Playwright, for that engine) is missing, the model cannot be loaded, or
        ``color_by`` is not a label key of the model.

    Examples
    --------
    >>> import tempfile, pgcad, pgcad.io
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
    ...                           closed=True))
    >>> d = Path(tempfile.mkdtemp())
    >>> glb = pgcad.io.write(d / "tri.glb", pgcad.ShapeList([f]))
    >>> if find_chromium():  # the example runs where a Chromium is installed
    ...     out = render(glb, d / "tri.png", size=(160, 120), camera=(0, 90, 1))
    ...     assert out == d / "tri.png" and out.read_bytes()[1:4] == b"PNG"
    """
    if not Path(path).is_file():
        raise ViewerError(f"no such model file: {path}")
    kwargs: dict[str, Any] = {
        "size": size,
        "camera": camera,
        "color_by": color_by,
        "background": background,
        "chromium": chromium,
        "timeout": timeout,
        "engine": engine,
    }
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return _render(path, out_png, **kwargs)
    # Playwright's sync API refuses to run inside an asyncio loop (e.g. Jupyter); the
    # pipe engine blocks: both run in a worker thread there.
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        return pool.submit(_render, path, out_png, **kwargs).result()
