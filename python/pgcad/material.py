"""Materials: how a shape looks (classic Phong terms and PBR terms)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["Material"]


def _rgba(value: Any) -> tuple[float, float, float, float]:
    if isinstance(value, str):
        from pgcad.colors import parse_color

        return parse_color(value)
    t = tuple(float(c) for c in value)
    if len(t) == 3:
        t = (*t, 1.0)
    if len(t) != 4 or not all(0.0 <= c <= 1.0 for c in t):
        raise ValueError(f"a colour needs 3 or 4 components in [0, 1], got {value!r}")
    return t  # type: ignore[return-value]


@dataclass(frozen=True)
class Material:
    """A material value.

    Parameters
    ----------
    name : str
        Name (used by exporters).
    base_color : (4,) float or str
        RGBA in [0, 1], or a CSS colour name / ``#rrggbb``.
    ambient, diffuse, specular : float
        Phong coefficients.
    shininess : float
        Phong exponent.
    texture : str or bytes, optional
        Image path or encoded PNG/JPEG bytes of the base-colour texture.
    metallic, roughness : float
        PBR terms (glTF).

    Examples
    --------
    >>> Material("brick", base_color=(0.6, 0.3, 0.2)).base_color
    (0.6, 0.3, 0.2, 1.0)
    """

    name: str = "default"
    base_color: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 1.0)
    ambient: float = 0.2
    diffuse: float = 0.8
    specular: float = 0.1
    shininess: float = 16.0
    texture: str | bytes | None = field(default=None, repr=False)
    metallic: float = 0.0
    roughness: float = 0.9

    def __post_init__(self) -> None:
        object.__setattr__(self, "base_color", _rgba(self.base_color))
        for name in ("ambient", "diffuse", "specular", "metallic", "roughness"):
            v = getattr(self, name)
            if not 0.0 <= float(v) <= 1.0:
                raise ValueError(f"Material.{name} must be in [0, 1], got {v!r}")
