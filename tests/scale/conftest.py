"""Fixtures of the scale tests."""

from tests.io.test_tiles3d import tiles_validator  # noqa: F401  (the 3D Tiles validator)
