"""Tests of the procedural default textures (pgcad.textures)."""

from __future__ import annotations

import io

import numpy as np
import pytest

import pgcad
from pgcad import textures

PIL = pytest.importorskip("PIL.Image", reason="Pillow (dev extra) decodes the PNGs")


@pytest.mark.parametrize("name", textures.NAMES)
def test_png_decodes_with_right_size(name: str) -> None:
    png = textures.texture(name, 64)
    im = PIL.open(io.BytesIO(png))
    im.load()
    assert im.format == "PNG" and im.size == (64, 64) and im.mode == "RGB"
    assert np.array_equal(np.asarray(im), textures.image(name, 64))


@pytest.mark.parametrize("name", textures.NAMES)
def test_deterministic_and_cached(name: str) -> None:
    a = textures.texture(name, 32)
    assert textures.texture(name, 32) is a
    textures._texture.cache_clear()
    textures._image.cache_clear()
    b = textures.texture(name, 32)
    assert a == b and a is not b


@pytest.mark.parametrize("name", textures.NAMES)
def test_tileable(name: str) -> None:
    """Across the wrap-around seam pixels differ no more than between neighbours inside."""
    img = textures.image(name, 128).astype(float)
    inner = np.abs(np.diff(img, axis=1)).mean()
    seam = np.abs(img[:, 0] - img[:, -1]).mean()
    inner_v = np.abs(np.diff(img, axis=0)).mean()
    seam_v = np.abs(img[0] - img[-1]).mean()
    assert seam < 2.5 * inner + 1 and seam_v < 2.5 * inner_v + 1


def test_textures_differ_and_not_flat() -> None:
    imgs = [textures.image(n, 64) for n in textures.NAMES]
    means = {tuple(np.round(i.reshape(-1, 3).mean(0))) for i in imgs}
    assert len(means) == len(textures.NAMES)
    assert all(i.std() > 1.0 for i in imgs)


def test_sizes() -> None:
    assert textures.image("brick", 8).shape == (8, 8, 3)
    png = textures.texture("grass", 300)
    assert PIL.open(io.BytesIO(png)).size == (300, 300)
    with pytest.raises(ValueError):
        textures.texture("brick", 4)
    with pytest.raises(KeyError, match="unknown texture"):
        textures.texture("marble")


def test_materials() -> None:
    for n in textures.NAMES:
        m = textures.material(n)
        assert isinstance(m, pgcad.Material) and m.name == n
        assert m.texture == textures.texture(n)
        assert textures.material(n) is m
        assert 0 <= m.roughness <= 1 and 0 <= m.metallic <= 1
        assert n in textures.TILE_SIZE and textures.TILE_SIZE[n] > 0
    assert textures.material("brick").base_color == (1.0, 1.0, 1.0, 1.0)
    plain = textures.material("brick", textured=False)
    assert plain.texture is None and plain is not textures.material("brick")
    r, g, b, a = plain.base_color
    assert r > g > b > 0.1 and a == 1.0
    assert textures.material("grass", textured=False).base_color[1] > 0.3
    glass = textures.material("glass")
    assert glass.base_color[3] < 1 and glass.roughness < 0.2
    assert textures.material("glass", textured=False).base_color[3] == glass.base_color[3]


def test_material_on_shapes() -> None:
    with pgcad.Model() as m:
        v = pgcad.Vertex(0, 0, 0)
        pgcad.ShapeList([v]).set_material(textures.material("plaster"))
    assert v.material.texture[:4] == b"\x89PNG"
    assert len(m.materials) == 1


def test_encode_png_rgba_roundtrip() -> None:
    rng = np.random.default_rng(0)
    px = rng.integers(0, 256, (5, 7, 4), dtype=np.uint8)
    im = PIL.open(io.BytesIO(textures.encode_png(px)))
    assert im.mode == "RGBA" and np.array_equal(np.asarray(im), px)
    with pytest.raises(ValueError):
        textures.encode_png(np.zeros((2, 2), np.uint8))
