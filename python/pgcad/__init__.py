"""pgcad: a procedural geometry modeling kernel."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("pgcad")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"
