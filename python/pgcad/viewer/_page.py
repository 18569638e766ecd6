"""The HTML page of the viewer, for the local server and for inline embedding."""

from __future__ import annotations

import html
import json
from typing import Any

__all__ = ["camera_config", "page_html", "script_safe"]


def script_safe(text: str) -> str:
    """Make ``text`` safe inside an HTML ``<script>`` element (no early ``</script>``).

    Examples
    --------
    >>> print(script_safe('var s = "</script><!-- x";'))
    var s = "<\\/script><\\!-- x";
    """
    return text.replace("</", "<\\/").replace("<!--", "<\\!--")


def camera_config(camera: Any) -> dict[str, float] | None:
    """Normalise a camera given as ``(azimuth, elevation, distance)`` or a mapping.

    Examples
    --------
    >>> camera_config((30, 20, 1.5))
    {'azimuth': 30.0, 'elevation': 20.0, 'distance': 1.5}
    >>> camera_config(None) is None
    True
    """
    if camera is None:
        return None
    if isinstance(camera, dict):
        keys = ("azimuth", "elevation", "distance")
        defaults = {"azimuth": 45.0, "elevation": 30.0, "distance": 1.0}
        unknown = set(camera) - set(keys)
        if unknown:
            raise ValueError(f"unknown camera keys {sorted(unknown)}; use {list(keys)}")
        return {k: float(camera.get(k, defaults[k])) for k in keys}
    values = [float(v) for v in camera]
    if len(values) != 3:
        raise ValueError("camera must be (azimuth, elevation, distance-factor)")
    if values[2] <= 0:
        raise ValueError("the camera distance factor must be positive")
    return {"azimuth": values[0], "elevation": values[1], "distance": values[2]}


def page_html(
    config: dict[str, Any],
    *,
    script_src: str | None = None,
    script_text: str | None = None,
    title: str = "pgcad viewer",
) -> str:
    """Return the viewer page: the configuration, then the bundled viewer script.

    Parameters
    ----------
    config : dict
        ``window.PGCAD_CONFIG`` (``modelUrl`` or ``modelBase64``, ``camera``,
        ``colorBy``, ``ui``, ``background``).
    script_src : str, optional
        URL of ``viewer.js`` (the local server).
    script_text : str, optional
        The viewer script itself, inlined (offline embedding).
    title : str
        The page title.

    Examples
    --------
    >>> page = page_html({"modelUrl": "model.glb"}, script_src="viewer.js", title="demo")
    >>> '<script src="viewer.js"></script>' in page, '"modelUrl":"model.glb"' in page
    (True, True)
    >>> "<title>demo</title>" in page_html({}, script_text="console.log(1)", title="demo")
    True
    """
    if (script_src is None) == (script_text is None):
        raise ValueError("give exactly one of script_src and script_text")
    cfg = script_safe(json.dumps(config, separators=(",", ":")))
    if script_src is not None:
        script = f'<script src="{html.escape(script_src)}"></script>'
    else:
        script = f"<script>{script_safe(script_text or '')}</script>"
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{html.escape(title)}</title></head>\n"
        f'<body><div id="pgcad-root"></div>\n<script>window.PGCAD_CONFIG = {cfg};</script>\n'
        f"{script}\n</body></html>\n"
    )
