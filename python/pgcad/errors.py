"""Exceptions raised by pgcad."""

from __future__ import annotations

import os

__all__ = ["FormatError", "GeometryError", "PgcadError"]


class PgcadError(Exception):
    """Base class of every error pgcad raises on purpose.

    Catch it to handle any pgcad failure at once; the subclasses say what kind.

    Examples
    --------
    >>> issubclass(GeometryError, PgcadError), issubclass(FormatError, PgcadError)
    (True, True)
    >>> try:
    ...     raise FormatError("no such format")
    ... except PgcadError as e:
    ...     print(e)
    no such format
    """


class GeometryError(PgcadError, ValueError):
    """Invalid geometry: the message says what is wrong and where.

    Examples
    --------
    >>> import pgcad
    >>> try:
    ...     pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0, 0), pgcad.Vertex(1, 0, 0)]))
    ... except pgcad.GeometryError as e:
    ...     print(type(e).__name__)
    GeometryError
    """


class FormatError(PgcadError, ValueError):
    """A file could not be read or written: unknown suffix, bad content, empty selection.

    A reader raises it for a file it cannot read at all (one bad feature is an entry of
    the import report instead). The message names the file, the place and the problem;
    the parts are also kept as attributes.

    Parameters
    ----------
    message : str
        The whole message, or (with ``path``) what was wrong.
    path : str or PathLike, optional
        The file.
    where : str, optional
        The place in the file: ``"byte 1234"``, a JSON pointer (``"/buffers/0/uri"``),
        an OSM id (``"relation/45"``).

    Attributes
    ----------
    path : str or None
    where : str or None
    what : str
        What was wrong (the message without file and place).

    Examples
    --------
    >>> e = FormatError("truncated blob header", path="x.osm.pbf", where="byte 1042")
    >>> print(e)
    cannot read 'x.osm.pbf' at byte 1042: truncated blob header
    >>> e.path, e.where, e.what
    ('x.osm.pbf', 'byte 1042', 'truncated blob header')
    >>> isinstance(e, ValueError)
    True
    """

    def __init__(
        self,
        message: str,
        *,
        path: str | os.PathLike[str] | None = None,
        where: str | None = None,
    ) -> None:
        self.path = None if path is None else os.fspath(path)
        self.where = where
        self.what = message
        if self.path is not None:
            at = f" at {where}" if where else ""
            message = f"cannot read {self.path!r}{at}: {message}"
        super().__init__(message)
