"""Procedural default textures: tileable PNG images made by code (numpy + zlib), no downloads.

``texture(name, size)`` gives the encoded PNG bytes (deterministic, cached);
``material(name)`` a :class:`~pgcad.Material` carrying the texture; ``TILE_SIZE[name]``
the real-world size (metres) of one repeat, for ``Projection(kind, TILE_SIZE[name])``.

Every pattern is defined on the unit torus with integer frequencies, so each image tiles
seamlessly at any size. The PNG encoder is built in (no Pillow needed at run time).

Examples
--------
>>> import pgcad
>>> from pgcad import textures
>>> png = textures.texture("brick", size=64)
>>> png[:8] == b"\\x89PNG\\r\\n\\x1a\\n", png == textures.texture("brick", size=64)
(True, True)
>>> m = textures.material("brick")
>>> m.name, m.texture == textures.texture("brick"), textures.TILE_SIZE["brick"]
('brick', True, 0.86)
"""

from __future__ import annotations

import functools
import hashlib
import os
import struct
import tempfile
import zlib
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pgcad.material import Material

__all__ = ["NAMES", "TILE_SIZE", "encode_png", "image", "material", "mean_color", "texture"]

_Img = NDArray[np.float64]


# ----------------------------------------------------------------------------- helpers
def _coords(size: int) -> tuple[_Img, _Img]:
    """Pixel centres on the unit torus: ``x`` varies along columns, ``y`` along rows (down)."""
    t = (np.arange(size, dtype=np.float64) + 0.5) / size
    return t[None, :], t[:, None]


def _noise(rng: np.random.Generator, size: int, cells: int, octaves: int = 4) -> _Img:
    """Periodic value noise in [0, 1], ``(size, size)``; ``cells`` lattice cells per tile."""
    out = np.zeros((size, size))
    amp, total = 1.0, 0.0
    for o in range(octaves):
        c = cells * 2**o
        lattice = rng.random((c, c))
        t = (np.arange(size, dtype=np.float64) + 0.5) * c / size
        i0 = np.floor(t).astype(np.int64) % c
        i1 = (i0 + 1) % c
        f = t - np.floor(t)
        f = f * f * (3 - 2 * f)
        fx, fy = f[None, :], f[:, None]
        a = lattice[i0[:, None], i0[None, :]]
        b = lattice[i0[:, None], i1[None, :]]
        cc = lattice[i1[:, None], i0[None, :]]
        d = lattice[i1[:, None], i1[None, :]]
        out += amp * ((1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * cc + fx * d))
        total += amp
        amp *= 0.5
    return out / total


def _rgb(color: tuple[float, float, float], shade: _Img) -> _Img:
    return shade[..., None] * np.asarray(color)[None, None, :]


def _mix(a: _Img, b: _Img, t: _Img) -> _Img:
    return a * (1 - t[..., None]) + b * t[..., None]


def _smooth_edge(d: _Img, width: float) -> _Img:
    """1 well inside a region (distance ``d`` to its border, in tile units), 0 on the border."""
    return np.clip(d / max(width, 1e-9), 0.0, 1.0)


def _courses(
    size: int, rows: int, cols: int, offset: float = 0.5
) -> tuple[_Img, _Img, NDArray[np.int64], NDArray[np.int64]]:
    """Running-bond layout: in-cell coords ``(u, v)`` in [0, 1) and cell ids ``(row, col)``."""
    x, y = _coords(size)
    ry = y * rows
    row = np.floor(ry).astype(np.int64)
    v = ry - row
    rx = x * cols + offset * (row % 2)
    col = np.floor(rx).astype(np.int64) % cols
    u = rx - np.floor(rx)
    shape = (size, size)
    b = np.broadcast_to
    return b(u, shape), b(v, shape), b(row % rows, shape), b(col, shape)


# ----------------------------------------------------------------------------- patterns
def _brick(size: int, rng: np.random.Generator) -> _Img:
    rows, cols = 12, 4
    u, v, row, col = _courses(size, rows, cols)
    tint = rng.normal(0.0, 1.0, (rows, cols, 3)) * [0.05, 0.03, 0.02]
    base = np.array([0.58, 0.27, 0.19]) + tint[row, col]
    grain = _noise(rng, size, 16, 3)
    brick = base * (0.82 + 0.3 * grain)[..., None]
    mortar = _rgb((0.74, 0.71, 0.66), 0.9 + 0.15 * _noise(rng, size, 32, 2))
    # Mortar joints: distance to the cell border in tile units (x: 1/cols, y: 1/rows).
    d = np.minimum(np.minimum(u, 1 - u) / cols, np.minimum(v, 1 - v) / rows)
    inside = _smooth_edge(d - 0.006, 0.004)
    return _mix(mortar, brick, inside)


def _plaster(size: int, rng: np.random.Generator) -> _Img:
    blotch = _noise(rng, size, 4, 3)
    grain = _noise(rng, size, 64, 2)
    speck = rng.random((size, size))
    shade = 0.88 + 0.08 * blotch + 0.06 * grain + 0.03 * (speck - 0.5)
    return _rgb((0.93, 0.89, 0.81), shade)


def _roof_tiles(size: int, rng: np.random.Generator) -> _Img:
    rows, cols = 8, 8
    u, v, row, col = _courses(size, rows, cols)
    tint = rng.normal(0.0, 1.0, (rows, cols)) * 0.06
    # Pan tiles: rounded across (u), lit at the lower edge, shadowed under the course above.
    across = 0.75 + 0.25 * np.sin(np.pi * u)
    down = 0.55 + 0.45 * np.clip(v / 0.85, 0, 1) ** 0.7
    shadow = np.where(v > 0.92, 0.55, 1.0)
    grain = _noise(rng, size, 32, 3)
    shade = across * down * shadow * (0.9 + 0.2 * grain) * (1 + tint[row, col])
    return _rgb((0.70, 0.31, 0.20), shade)


def _asphalt(size: int, rng: np.random.Generator) -> _Img:
    low = _noise(rng, size, 8, 3)
    speck = rng.random((size, size))
    stones = (speck > 0.93) * 0.25 - (speck < 0.05) * 0.12
    shade = 0.85 + 0.2 * low + stones + 0.08 * (rng.random((size, size)) - 0.5)
    return _rgb((0.26, 0.26, 0.27), shade)


def _glass(size: int, rng: np.random.Generator) -> _Img:
    x, y = _coords(size)
    streak = 0.5 + 0.5 * np.sin(2 * np.pi * (x + 2 * y))
    sky = 0.88 + 0.1 * streak + 0.05 * _noise(rng, size, 4, 2)
    return _rgb((0.42, 0.56, 0.66), np.broadcast_to(sky, (size, size)))


def _concrete(size: int, rng: np.random.Generator) -> _Img:
    low = _noise(rng, size, 4, 4)
    grain = _noise(rng, size, 64, 2)
    pores = rng.random((size, size)) < 0.015
    shade = 0.82 + 0.14 * low + 0.08 * grain - 0.25 * pores
    return _rgb((0.66, 0.65, 0.62), shade)


def _grass(size: int, rng: np.random.Generator) -> _Img:
    low = _noise(rng, size, 4, 3)
    blades = _noise(rng, size, 64, 2)
    speck = rng.random((size, size))
    dry = np.clip((low - 0.6) * 3, 0, 1)
    green = _rgb((0.27, 0.47, 0.16), 0.75 + 0.35 * blades + 0.1 * (speck - 0.5))
    straw = _rgb((0.52, 0.50, 0.24), 0.8 + 0.3 * blades)
    return _mix(green, straw, dry * 0.6)


# name -> (pattern, seed, material terms, metres per repeat)
_SPECS: dict[
    str, tuple[Callable[[int, np.random.Generator], _Img], int, dict[str, float], float]
] = {
    "brick": (_brick, 11, {"roughness": 0.9, "specular": 0.05}, 0.86),
    "plaster": (_plaster, 12, {"roughness": 0.95, "specular": 0.05}, 2.0),
    "roof_tiles": (_roof_tiles, 13, {"roughness": 0.75, "specular": 0.15}, 2.4),
    "asphalt": (_asphalt, 14, {"roughness": 0.95, "specular": 0.05}, 2.0),
    "glass": (_glass, 15, {"roughness": 0.05, "metallic": 0.2, "specular": 0.9}, 2.0),
    "concrete": (_concrete, 16, {"roughness": 0.9, "specular": 0.08}, 2.0),
    "grass": (_grass, 17, {"roughness": 1.0, "specular": 0.02}, 2.0),
}

#: The names of the shipped textures.
NAMES: tuple[str, ...] = tuple(_SPECS)

#: Real-world size in metres of one texture repeat (use as a Projection's ``tile_size``).
TILE_SIZE: dict[str, float] = {k: v[3] for k, v in _SPECS.items()}

_ALPHA = {"glass": 0.55}
_SHININESS = {"glass": 96.0, "roof_tiles": 24.0}


def _check(name: str, size: int) -> None:
    if name not in _SPECS:
        raise KeyError(f"unknown texture {name!r} (known: {', '.join(NAMES)})")
    if not isinstance(size, int | np.integer) or not 8 <= int(size) <= 4096:
        raise ValueError(f"texture size must be an int in [8, 4096], got {size!r}")


@functools.lru_cache(maxsize=64)
def _image(name: str, size: int) -> NDArray[np.uint8]:
    fn, seed, _, _ = _SPECS[name]
    img = fn(size, np.random.default_rng(seed))
    out = np.clip(np.rint(img * 255.0), 0, 255).astype(np.uint8)
    out.flags.writeable = False
    return out


def image(name: str, size: int = 256) -> NDArray[np.uint8]:
    """The pixels of a texture: ``(size, size, 3) uint8`` RGB, rows top to bottom (read-only).

    Examples
    --------
    >>> image("asphalt", 32).shape
    (32, 32, 3)
    """
    _check(name, size)
    return _image(name, int(size))


def encode_png(pixels: NDArray[np.uint8]) -> bytes:
    """Encode ``(h, w, 3)`` RGB or ``(h, w, 4)`` RGBA ``uint8`` pixels as PNG bytes.

    Deterministic: the same pixels give the same bytes.

    Examples
    --------
    >>> png = encode_png(np.zeros((2, 3, 3), np.uint8))
    >>> png[:8], int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    (b'\\x89PNG\\r\\n\\x1a\\n', 3, 2)
    """
    px = np.ascontiguousarray(pixels, dtype=np.uint8)
    if px.ndim != 3 or px.shape[2] not in (3, 4):
        raise ValueError(f"pixels must be (h, w, 3) or (h, w, 4), got {px.shape}")
    h, w, ch = px.shape
    rows = np.concatenate([np.zeros((h, 1), np.uint8), px.reshape(h, w * ch)], axis=1)

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2 if ch == 3 else 6, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6))
        + chunk(b"IEND", b"")
    )


@functools.lru_cache(maxsize=1)
def _cache_dir() -> Path:
    """Where encoded textures are kept between runs: ``$PGCAD_CACHE`` or
    ``$XDG_CACHE_HOME/pgcad`` (``~/.cache/pgcad``), one folder per version of this module."""
    root = os.environ.get("PGCAD_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "pgcad"
    )
    version = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:12]
    return Path(root) / "textures" / version


@functools.lru_cache(maxsize=64)
def _texture(name: str, size: int) -> bytes:
    """PNG bytes, from the disk cache when an earlier run made them (generation and
    compression take a few hundred milliseconds per set)."""
    path = _cache_dir() / f"{name}-{size}.png"
    try:
        return path.read_bytes()
    except OSError:
        pass
    png = encode_png(_image(name, size))
    try:  # a cache that cannot be written is only slower, never an error
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            f.write(png)
        os.replace(tmp, path)
    except OSError:
        pass
    return png


def texture(name: str, size: int = 256) -> bytes:
    """A shipped texture as PNG bytes (RGB, ``size`` x ``size``, tileable, deterministic, cached).

    Parameters
    ----------
    name : str
        One of :data:`NAMES`: ``brick``, ``plaster``, ``roof_tiles``, ``asphalt``,
        ``glass``, ``concrete``, ``grass``.
    size : int
        Width and height in pixels (8 to 4096).

    Returns
    -------
    bytes
        The encoded PNG.

    Raises
    ------
    KeyError
        For an unknown name.

    Examples
    --------
    >>> png = texture("roof_tiles", 16)
    >>> png[12:16], texture("roof_tiles", 16) is png
    (b'IHDR', True)
    """
    _check(name, size)
    return _texture(name, int(size))


def mean_color(name: str) -> tuple[float, float, float]:
    """The average RGB colour of a texture (in [0, 1]), e.g. for untextured renderings.

    Examples
    --------
    >>> r, g, b = mean_color("brick")
    >>> r > g > b
    True
    """
    _check(name, 64)
    mean = _image(name, 64).reshape(-1, 3).mean(axis=0) / 255.0
    r, g, b = (round(float(c), 4) for c in mean)
    return (r, g, b)


@functools.lru_cache(maxsize=64)
def _material(name: str, size: int, textured: bool) -> Material:
    _, _, terms, _ = _SPECS[name]
    alpha = _ALPHA.get(name, 1.0)
    color = (1.0, 1.0, 1.0, alpha) if textured else (*mean_color(name), alpha)
    return Material(
        name,
        base_color=color,
        texture=_texture(name, size) if textured else None,
        shininess=_SHININESS.get(name, 16.0),
        **terms,
    )


def material(name: str, size: int = 256, *, textured: bool = True) -> Material:
    """A :class:`~pgcad.Material` for a shipped texture (the same object on every call).

    Parameters
    ----------
    name : str
        One of :data:`NAMES`.
    size : int
        Texture size in pixels.
    textured : bool
        ``True``: the PNG as ``texture`` and a white ``base_color`` (glTF and MTL multiply
        the texture by the base colour, so white shows the texture as it is), alpha 0.55
        for glass. ``False``: no texture, ``base_color`` = the texture's
        :func:`mean_color` (for untextured exports).

    Examples
    --------
    >>> m = material("glass")
    >>> m.base_color, m.roughness, material("glass") is m
    ((1.0, 1.0, 1.0, 0.55), 0.05, True)
    >>> plain = material("brick", textured=False)
    >>> plain.texture is None, plain.base_color[:3] == mean_color("brick")
    (True, True)
    """
    _check(name, size)
    return _material(name, int(size), bool(textured))
