"""Names the writers give: file stems and sidecar names, unique element names.

Shared by the mesh exporters (glTF, OBJ) and the CityJSON writer, so that every format
derives ``<stem>.bin``, ``<stem>.mtl`` or ``<stem>_<material>.png`` the same way.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from pathlib import Path

__all__ = ["output_name", "output_names", "output_stem", "unique_name"]


def output_stem(path: Path, suffixes: Iterable[str] | None = None) -> str:
    """The file name of ``path`` without its format suffix (the base of sidecar names).

    Parameters
    ----------
    path : Path
        The output file.
    suffixes : iterable of str, optional
        The format's suffixes, longest first (matched case-insensitively); the first that
        ends the name is removed. Default: the last suffix (``Path.suffix``).

    Returns
    -------
    str
        The stem; the whole name when no suffix matches.

    Examples
    --------
    >>> output_stem(Path("out/town.city.json"), (".city.json", ".json"))
    'town'
    >>> output_stem(Path("town.GLTF"), (".gltf",)), output_stem(Path("town.obj"))
    ('town', 'town')
    >>> output_stem(Path("README"))
    'README'
    """
    name = path.name
    if suffixes is None:
        return name[: -len(path.suffix)] if path.suffix else name
    low = name.lower()
    for suf in suffixes:
        if low.endswith(suf.lower()):
            return name[: -len(suf)]
    return name


def unique_name(base: str, taken: set[str], *, sep: str = "_", start: int = 1) -> str:
    """``base``, else ``base<sep><k>`` for the first free ``k >= start``; added to ``taken``.

    Parameters
    ----------
    base : str
        The wanted name.
    taken : set of str
        The names given so far (updated in place).
    sep : str
        Between the name and its number.
    start : int
        The first number tried.

    Returns
    -------
    str

    Examples
    --------
    >>> t = set(); unique_name("a", t), unique_name("a", t), unique_name("a", t, sep="-", start=2)
    ('a', 'a_1', 'a-2')
    """
    out, k = base, start
    while out in taken:
        out = f"{base}{sep}{k}"
        k += 1
    taken.add(out)
    return out


def output_name(name: str, taken: set[str]) -> str:
    """A name without whitespace or ``#`` (OBJ/MTL syntax), unique among ``taken``.

    Parameters
    ----------
    name : str
        The wanted name.
    taken : set of str
        The names given so far (updated in place).

    Returns
    -------
    str

    Examples
    --------
    >>> t = set(); output_name("Shell#1", t), output_name("Shell 1", t)
    ('Shell_1', 'Shell_1_1')
    """
    return unique_name(re.sub(r"[\s#]", "_", name) or "_", taken)


def output_names(names: list[str]) -> list[str]:
    """:func:`output_name` of many names (fast when they are already unique once cleaned).

    Parameters
    ----------
    names : list of str
        The wanted names, in order.

    Returns
    -------
    list of str
        ``len(names)`` unique names.

    Examples
    --------
    >>> output_names(["Shell#1", "Shell#2", "a b", "a_b"])
    ['Shell_1', 'Shell_2', 'a_b', 'a_b_1']
    """
    if not re.search(r"\s", "".join(names)):
        out = [n.replace("#", "_") or "_" for n in names]
        if len(set(out)) == len(out):
            return out
    taken: set[str] = set()
    return [output_name(n, taken) for n in names]
