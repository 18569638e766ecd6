"""Import reports: what an importer read, skipped and repaired, and why.

Importers never fail on bad features: they skip or repair them and record the
reason in an :class:`ImportReport` (passed in by the caller or created), which
they attach to the model as ``model.meta["import_report"]``.
"""

from __future__ import annotations

import os
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any, Literal

from pgcad.errors import FormatError, PgcadError

__all__ = ["Action", "ImportReport", "ReportEntry", "guarded"]

Action = Literal["skipped", "repaired", "invalid", "note"]
_ACTIONS: tuple[Action, ...] = ("skipped", "repaired", "invalid", "note")


@dataclass(frozen=True)
class ReportEntry:
    """One reported event.

    Attributes
    ----------
    action : {"skipped", "repaired", "invalid", "note"}
        ``skipped``: the feature was left out; ``repaired``: it was fixed and kept;
        ``invalid``: an attribute value could not be parsed and was defaulted
        (the feature was kept); ``note``: information.
    reason : str
        A short, stable reason (the grouping key of the summary), e.g.
        ``"self-intersection"`` or ``"invalid roof:shape"``.
    id : str or None
        The feature (e.g. ``"way/123"``), if any.
    detail : str
        Free text (the bad value, GEOS's message, ...).

    Examples
    --------
    >>> print(ReportEntry("skipped", "incomplete", "way/7", "1 of 2 nodes missing"))
    skipped way/7: incomplete (1 of 2 nodes missing)
    """

    action: Action
    reason: str
    id: str | None = None
    detail: str = ""

    def __str__(self) -> str:
        who = f"{self.id}: " if self.id else ""
        more = f" ({self.detail})" if self.detail else ""
        return f"{self.action} {who}{self.reason}{more}"


@dataclass
class ImportReport:
    """Counts of read features per kind, and every skipped/repaired/invalid event.

    Parameters
    ----------
    source : str, optional
        What was imported (a file name); several imports may share one report.

    Attributes
    ----------
    read : Counter
        Shapes created per kind.
    counts : Counter
        Reader statistics (e.g. CityJSON's ``surfaces``, ``triangulated_surfaces``).
    entries : list of ReportEntry

    Examples
    --------
    >>> r = ImportReport("city.osm")
    >>> r.count_read("Building", 10)
    >>> r.skip("way/7", "self-intersection", "Ring Self-intersection[1 2]")
    >>> r.repair("way/8", "self-intersection", "2 parts kept")
    >>> r.invalid("way/9", "height", "tall")
    >>> r.n_read, r.n_skipped, r.n_repaired, r.n_invalid
    (10, 1, 1, 1)
    >>> print(r)  # doctest: +NORMALIZE_WHITESPACE
    Import report for city.osm: 10 shapes read (Building 10), 1 skipped, 1 repaired,
    1 invalid values
      skipped:
        1 x self-intersection  (e.g. way/7: Ring Self-intersection[1 2])
      repaired:
        1 x self-intersection  (e.g. way/8: 2 parts kept)
      invalid:
        1 x invalid height  (e.g. way/9: 'tall')
    """

    source: str | None = None
    read: Counter[str] = field(default_factory=Counter)
    entries: list[ReportEntry] = field(default_factory=list)
    counts: Counter[str] = field(default_factory=Counter)
    _seen: set[tuple[str, str, str | None, str]] = field(
        default_factory=set, repr=False, compare=False
    )

    # -- recording ---------------------------------------------------------------
    def count_read(self, kind: str, n: int = 1) -> None:
        """Count ``n`` shapes of ``kind`` created.

        Examples
        --------
        >>> r = ImportReport()
        >>> r.count_read("Road", 3); r.count_read("Road")
        >>> r.read["Road"], r.n_read
        (4, 4)
        """
        if n:
            self.read[kind] += int(n)

    def add(self, action: Action, reason: str, id: str | None = None, detail: str = "") -> None:
        """Record one event; the same event about the same feature is recorded once.

        Raises
        ------
        ValueError
            For an unknown ``action``.

        Examples
        --------
        >>> r = ImportReport()
        >>> r.add("skipped", "empty", "way/1"); r.add("skipped", "empty", "way/1")
        >>> len(r), r.n_skipped
        (1, 1)
        """
        if action not in _ACTIONS:
            raise ValueError(f"unknown report action {action!r} (known: {', '.join(_ACTIONS)})")
        key = (action, reason, id, detail)
        if id is not None and key in self._seen:
            return  # the same event about the same feature, met twice (import, recipe)
        self._seen.add(key)
        self.entries.append(ReportEntry(action, reason, id, detail))

    def skip(self, id: str | None, reason: str, detail: str = "") -> None:
        """Record a feature left out.

        Examples
        --------
        >>> r = ImportReport()
        >>> r.skip("way/4", "too small", "area 0.01 m2")
        >>> r.ids("skipped")
        ['way/4']
        """
        self.add("skipped", reason, id, detail)

    def repair(self, id: str | None, reason: str, detail: str = "") -> None:
        """Record a feature fixed and kept.

        Examples
        --------
        >>> r = ImportReport()
        >>> r.repair("way/5", "clipped at the extract boundary")
        >>> r.n_repaired, r.of("repaired")[0].reason
        (1, 'clipped at the extract boundary')
        """
        self.add("repaired", reason, id, detail)

    def invalid(self, id: str | None, key: str, value: object, detail: str = "") -> None:
        """Record an attribute value that could not be parsed (and was defaulted).

        Examples
        --------
        >>> r = ImportReport()
        >>> r.invalid("way/6", "height", "tall", "default used")
        >>> str(r.of("invalid")[0])
        "invalid way/6: invalid height ('tall'; default used)"
        """
        more = f"{value!r}" + (f"; {detail}" if detail else "")
        self.add("invalid", f"invalid {key}", id, more)

    def note(self, reason: str, detail: str = "") -> None:
        """Record information (e.g. the chosen CRS).

        Examples
        --------
        >>> r = ImportReport()
        >>> r.note("frame", "crs EPSG:32635")
        >>> r.reasons("note")
        Counter({'frame': 1})
        """
        self.add("note", reason, None, detail)

    def merge(self, other: ImportReport) -> None:
        """Add another report's counts and entries to this one.

        Examples
        --------
        >>> a, b = ImportReport("a.osm"), ImportReport("b.gpkg")
        >>> a.count_read("Building", 2); b.count_read("Building", 3); b.skip("f/1", "empty")
        >>> a.merge(b)
        >>> a.n_read, a.n_skipped
        (5, 1)
        """
        self.read.update(other.read)
        self.counts.update(other.counts)
        for e in other.entries:
            self.add(e.action, e.reason, e.id, e.detail)

    def checkpoint(self) -> tuple[int, Counter[str]]:
        """A mark to :meth:`rollback` to (entries and counts as they are now).

        Examples
        --------
        >>> r = ImportReport()
        >>> mark = r.checkpoint()
        >>> r.skip("o1", "bad surface"); r.counts["surfaces"] += 1
        >>> r.rollback(mark)
        >>> len(r), r.counts["surfaces"]
        (0, 0)
        """
        return len(self.entries), Counter(self.counts)

    def rollback(self, mark: tuple[int, Counter[str]]) -> None:
        """Forget the entries and counts recorded since :meth:`checkpoint`.

        Examples
        --------
        >>> r = ImportReport()
        >>> r.skip("way/1", "empty")
        >>> mark = r.checkpoint()
        >>> r.skip("way/2", "empty")
        >>> r.rollback(mark)
        >>> r.ids("skipped")
        ['way/1']
        """
        n, counts = mark
        for e in self.entries[n:]:
            self._seen.discard((e.action, e.reason, e.id, e.detail))
        del self.entries[n:]
        self.counts = Counter(counts)

    # -- reading -----------------------------------------------------------------
    def __iter__(self) -> Iterator[ReportEntry]:
        return iter(self.entries)

    def __len__(self) -> int:
        return len(self.entries)

    def __bool__(self) -> bool:  # a report without entries is still a report
        return True

    def of(self, action: Action) -> list[ReportEntry]:
        """The entries of one action.

        Examples
        --------
        >>> r = ImportReport()
        >>> r.skip("way/1", "empty"); r.repair("way/2", "clipped")
        >>> [e.id for e in r.of("repaired")]
        ['way/2']
        """
        return [e for e in self.entries if e.action == action]

    def reasons(self, action: Action) -> Counter[str]:
        """How many entries of ``action`` there are per reason.

        Examples
        --------
        >>> r = ImportReport()
        >>> r.skip("way/1", "empty"); r.skip("way/2", "empty"); r.skip("way/3", "incomplete")
        >>> r.reasons("skipped")
        Counter({'empty': 2, 'incomplete': 1})
        """
        return Counter(e.reason for e in self.entries if e.action == action)

    def ids(self, action: Action, reason: str | None = None) -> list[str]:
        """The feature ids of the entries of ``action`` (and ``reason``).

        Examples
        --------
        >>> r = ImportReport()
        >>> r.skip("way/1", "empty"); r.skip("way/2", "incomplete")
        >>> r.ids("skipped"), r.ids("skipped", "incomplete")
        (['way/1', 'way/2'], ['way/2'])
        """
        return [
            e.id
            for e in self.entries
            if e.action == action and e.id is not None and (reason is None or e.reason == reason)
        ]

    @property
    def n_read(self) -> int:
        """Shapes created."""
        return sum(self.read.values())

    @property
    def n_skipped(self) -> int:
        """Features left out."""
        return len(self.of("skipped"))

    @property
    def n_repaired(self) -> int:
        """Features fixed and kept."""
        return len(self.of("repaired"))

    @property
    def n_invalid(self) -> int:
        """Attribute values that could not be parsed."""
        return len(self.of("invalid"))

    def to_dict(self) -> dict[str, object]:
        """The report as plain data (for JSON).

        Examples
        --------
        >>> r = ImportReport("x.osm")
        >>> r.count_read("Road"); r.skip("way/1", "empty")
        >>> r.to_dict()
        {'source': 'x.osm', 'read': {'Road': 1}, 'counts': {},
         'entries': [{'action': 'skipped', 'reason': 'empty', 'id': 'way/1', 'detail': ''}]}
        """
        return {
            "source": self.source,
            "read": dict(self.read),
            "counts": dict(self.counts),
            "entries": [
                {"action": e.action, "reason": e.reason, "id": e.id, "detail": e.detail}
                for e in self.entries
            ],
        }

    def summary(self, examples: int = 1) -> str:
        """A readable summary: totals, then counts per reason with ``examples`` examples each.

        Examples
        --------
        >>> r = ImportReport("x.osm")
        >>> r.skip("way/1", "empty"); r.skip("way/2", "empty")
        >>> print(r.summary(examples=2))
        Import report for x.osm: 0 shapes read, 2 skipped, 0 repaired, 0 invalid values
          skipped:
            2 x empty  (e.g. way/1; way/2)
        """
        src = f" for {self.source}" if self.source else ""
        kinds = ", ".join(f"{k} {v}" for k, v in sorted(self.read.items()))
        head = (
            f"Import report{src}: {self.n_read} shapes read"
            + (f" ({kinds})" if kinds else "")
            + f", {self.n_skipped} skipped, {self.n_repaired} repaired, "
            f"{self.n_invalid} invalid values"
        )
        lines = [head]
        for action in _ACTIONS:
            ents = self.of(action)
            if not ents:
                continue
            lines.append(f"  {action}:")
            by: dict[str, list[ReportEntry]] = {}
            for e in ents:
                by.setdefault(e.reason, []).append(e)
            for reason, es in sorted(by.items(), key=lambda kv: (-len(kv[1]), kv[0])):
                ex = "; ".join(
                    (f"{e.id}: " if e.id else "") + e.detail if e.detail else (e.id or "")
                    for e in es[:examples]
                )
                ex = ex.strip("; ")
                lines.append(f"    {len(es)} x {reason}" + (f"  (e.g. {ex})" if ex else ""))
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def __repr__(self) -> str:
        return (
            f"ImportReport(source={self.source!r}, read={self.n_read}, skipped={self.n_skipped}, "
            f"repaired={self.n_repaired}, invalid={self.n_invalid})"
        )


def guarded(reader: Callable[..., Any], path: str | os.PathLike[str], **options: Any) -> Any:
    """Call ``reader(path, **options)``; every failure leaves as a :class:`FormatError`.

    A reader raises :class:`~pgcad.errors.FormatError` for what it knows to be wrong;
    anything else escaping it (a ``RecursionError`` from deep nesting, a numpy
    ``ValueError`` from a short buffer, a GEOS or PROJ error, a panic of the Rust core)
    is turned into one, naming the file and the original error (kept as ``__cause__``).
    Unknown options raise ``TypeError`` before the reader runs.

    Parameters
    ----------
    reader : callable
        ``reader(path, **options)``, e.g. :func:`pgcad.io.osm.read`.
    path : str or PathLike
    **options
        Passed on.

    Returns
    -------
    What ``reader`` returns.

    Examples
    --------
    >>> def bad(path):
    ...     return [1, 2][5]
    >>> guarded(bad, "x.glb")
    Traceback (most recent call last):
    ...
    pgcad.errors.FormatError: cannot read 'x.glb': unreadable (IndexError: list index out of range)
    """
    import inspect

    try:
        inspect.signature(reader).bind(path, **options)
    except TypeError as e:
        raise TypeError(f"{getattr(reader, '__module__', '')}.read: {e}") from None
    try:
        return reader(path, **options)
    except FormatError as e:
        if e.path is None and str(path) not in str(e):
            raise FormatError(str(e), path=path) from e
        raise
    except PgcadError as e:  # a GeometryError from a builder: the file's geometry
        raise FormatError(f"bad geometry ({e})", path=path) from e
    except (KeyboardInterrupt, SystemExit, GeneratorExit):
        raise
    except BaseException as e:  # anything else, Rust panics included
        msg = str(e).splitlines()[0][:300] if str(e) else ""
        raise FormatError(f"unreadable ({type(e).__name__}: {msg})", path=path) from e
