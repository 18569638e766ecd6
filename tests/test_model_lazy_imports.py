"""``import pgcad`` gives every documented subpackage, imported on first use."""

from __future__ import annotations

import subprocess
import sys

import pytest

SUBPACKAGES = ["io", "build", "city", "viewer", "crs", "mesh", "spatial", "textures", "copying"]
#: not paid for by ``import pgcad``
HEAVY = {"io", "build", "city", "viewer"}


@pytest.mark.parametrize("name", SUBPACKAGES)
def test_subpackage_after_plain_import(name):
    eager = f"assert 'pgcad.{name}' not in sys.modules, 'imported eagerly'\n"
    code = (
        "import sys, pgcad\n"
        f"{eager if name in HEAVY else ''}"
        f"mod = pgcad.{name}\n"
        f"assert mod is sys.modules['pgcad.{name}']\n"
        f"assert '{name}' in dir(pgcad)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_unknown_attribute_still_raises():
    import pgcad

    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        pgcad.nope  # noqa: B018
    assert isinstance(pgcad.__version__, str)
