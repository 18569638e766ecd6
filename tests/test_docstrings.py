"""Every public name of pgcad has a numpydoc docstring with an ``Examples`` section.

The public names are those in the ``__all__`` of every module of the package (the
compiled ``pgcad._core`` excepted: its typed stub is ``_core.pyi``) that are classes or
functions defined in pgcad, and the public methods (functions, class and static methods)
of those classes. They need a docstring with an ``Examples`` section (doctested by the
suite's ``--doctest-modules``). Public properties need a docstring; their examples are
those of their class. Data (constants, tables) is documented by ``#:`` comments and not
checked here. ``scripts/docs.sh`` renders the same names into the API reference.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from collections.abc import Iterator
from typing import Any

import pgcad

#: Names still missing a docstring or an ``Examples`` section, as ``module.qualname``:
#: none. The set stays empty: a new public name comes with its docstring and example (the
#: test fails on an entry that is documented or gone, so the set never hides a fixed name).
MISSING_DOCS: set[str] = set()

_EXAMPLES = re.compile(r"^Examples\n-{3,}\n", re.MULTILINE)


def _modules() -> Iterator[Any]:
    yield pgcad
    for info in pkgutil.walk_packages(pgcad.__path__, "pgcad."):
        if info.name == "pgcad._core":
            continue
        yield importlib.import_module(info.name)


def _own_doc(obj: Any) -> str:
    """The object's own docstring (not one inherited from a base class), dedented."""
    doc = vars(obj).get("__doc__") if inspect.isclass(obj) else obj.__doc__
    return inspect.cleandoc(doc) if isinstance(doc, str) else ""


def public_names() -> dict[str, tuple[Any, bool]]:
    """``module.qualname`` -> (object, whether it needs an ``Examples`` section).

    Examples
    --------
    >>> names = public_names()
    >>> names["pgcad.topology.face.Face"][1], names["pgcad.topology.face.Face.area"][1]
    (True, False)
    """
    names: dict[str, tuple[Any, bool]] = {}
    for module in _modules():
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name, None)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            if not getattr(obj, "__module__", "").startswith("pgcad"):
                continue
            key = f"{obj.__module__}.{obj.__qualname__}"
            names[key] = (obj, True)
            if not inspect.isclass(obj):
                continue
            for attr, member in vars(obj).items():
                if attr.startswith("_"):
                    continue
                if isinstance(member, staticmethod | classmethod):
                    member = member.__func__
                if inspect.isfunction(member):
                    names[f"{key}.{attr}"] = (member, True)
                elif isinstance(member, property):
                    names[f"{key}.{attr}"] = (member, False)
    return names


def missing_docs() -> dict[str, str]:
    """``module.qualname`` -> what is missing (``"docstring"`` or ``"Examples"``).

    Examples
    --------
    >>> set(missing_docs().values()) <= {"docstring", "Examples"}
    True
    """
    missing: dict[str, str] = {}
    for key, (obj, needs_examples) in public_names().items():
        doc = _own_doc(obj)
        if not doc:
            missing[key] = "docstring"
        elif needs_examples and not _EXAMPLES.search(doc):
            missing[key] = "Examples"
    return missing


def test_public_names_are_found() -> None:
    names = public_names()
    assert len(names) > 400
    for key in ("pgcad.shapelist.ShapeList", "pgcad.io.write", "pgcad.ops.split.Split"):
        assert key in names


def test_every_public_name_has_a_docstring_with_an_example() -> None:
    missing = missing_docs()
    new = {k: v for k, v in missing.items() if k not in MISSING_DOCS}
    report = "\n".join(f"  {k}: no {v}" for k, v in sorted(new.items()))
    assert not new, f"{len(new)} public names lack documentation:\n{report}"


def test_the_allowlist_only_shrinks() -> None:
    stale = sorted(MISSING_DOCS - set(missing_docs()))
    assert not stale, (
        "documented (or gone) but still in MISSING_DOCS; delete them there:\n  "
        + "\n  ".join(stale)
    )
