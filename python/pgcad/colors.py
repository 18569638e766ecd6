"""Colour parsing (CSS names as used by OSM ``building:colour``, and hex)."""

from __future__ import annotations

__all__ = ["parse_color"]

_NAMES = {
    "black": "#000000",
    "white": "#ffffff",
    "red": "#ff0000",
    "green": "#008000",
    "blue": "#0000ff",
    "yellow": "#ffff00",
    "gray": "#808080",
    "grey": "#808080",
    "silver": "#c0c0c0",
    "maroon": "#800000",
    "brown": "#a52a2a",
    "orange": "#ffa500",
    "beige": "#f5f5dc",
    "tan": "#d2b48c",
    "pink": "#ffc0cb",
    "purple": "#800080",
    "olive": "#808000",
    "navy": "#000080",
    "teal": "#008080",
    "lightgrey": "#d3d3d3",
    "lightgray": "#d3d3d3",
    "darkgrey": "#a9a9a9",
    "darkgray": "#a9a9a9",
    "ivory": "#fffff0",
    "khaki": "#f0e68c",
    "salmon": "#fa8072",
    "wheat": "#f5deb3",
    "cream": "#fffdd0",
    "gold": "#ffd700",
    "lightyellow": "#ffffe0",
    "darkred": "#8b0000",
    "lightblue": "#add8e6",
    "darkgreen": "#006400",
    "sienna": "#a0522d",
    "peru": "#cd853f",
    "linen": "#faf0e6",
    "chocolate": "#d2691e",
    "firebrick": "#b22222",
    "coral": "#ff7f50",
}


def parse_color(text: str) -> tuple[float, float, float, float]:
    """Parse ``#rgb``, ``#rrggbb``, ``#rrggbbaa`` or a CSS colour name into RGBA in [0, 1].

    Examples
    --------
    >>> parse_color("#ff8000")
    (1.0, 0.5019607843137255, 0.0, 1.0)
    >>> parse_color("Grey")[:3]
    (0.5019607843137255, 0.5019607843137255, 0.5019607843137255)
    """
    s = text.strip().lower().replace(" ", "").replace("_", "")
    s = _NAMES.get(s, s)
    if s.startswith("#"):
        h = s[1:]
        if len(h) == 3:
            h = "".join(c * 2 for c in h)
        if len(h) in (6, 8):
            try:
                vals = [int(h[i : i + 2], 16) / 255.0 for i in range(0, len(h), 2)]
            except ValueError:
                pass
            else:
                return (vals[0], vals[1], vals[2], vals[3] if len(vals) == 4 else 1.0)
    raise ValueError(f"unknown colour {text!r}")
