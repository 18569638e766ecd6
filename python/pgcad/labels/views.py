"""The per-shape handle on labels: :class:`Labels`, what ``shape.labels`` returns."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from pgcad.labels.values import Label, LabelValue, same_value

__all__ = ["Labels"]


class Labels(Sequence[Label]):
    """The labels of one shape, oldest first.

    Examples
    --------
    >>> import pgcad
    >>> v = pgcad.Vertex(0, 0, 0)
    >>> v.add_label({"Kind": "corner", "Level": 2})
    >>> v.labels.exists(Kind="corner"), v.labels.exists(Kind="corner", Level=3)
    (True, False)
    >>> v.labels.exists(lambda lab: lab["Level"] == 2), v.labels.get("Level")
    (True, 2)
    """

    __slots__ = ("_items",)

    def __init__(self, items: list[Label]) -> None:
        self._items = items

    def __getitem__(self, i):  # type: ignore[no-untyped-def]
        return self._items[i]

    def __len__(self) -> int:
        return len(self._items)

    def exists(self, predicate: Callable[[Label], bool] | None = None, **pairs: Any) -> bool:
        """Whether one label satisfies ``predicate`` and holds all ``pairs``.

        Examples
        --------
        >>> from pgcad.labels.values import Label
        >>> labs = Labels([Label({"Kind": "corner", "Level": 1}), Label({"Level": 2})])
        >>> labs.exists(Kind="corner", Level=1), labs.exists(Kind="corner", Level=2)
        (True, False)
        >>> labs.exists(lambda lab: lab["Level"] > 1)
        True
        """
        for lab in self._items:
            if predicate is not None and not predicate(lab):
                continue
            if all(k in lab and same_value(lab[k], v) for k, v in pairs.items()):
                return True
        return False

    def get(self, key: str, default: Any = None) -> Any:
        """The value of ``key`` in the most recent label that has it, else ``default``.

        Examples
        --------
        >>> from pgcad.labels.values import Label
        >>> labs = Labels([Label({"Kind": "corner", "Level": 1}), Label({"Level": 2})])
        >>> labs.get("Level"), labs.get("Kind"), labs.get("Color", "grey")
        (2, 'corner', 'grey')
        """
        for lab in reversed(self._items):
            if key in lab:
                return lab[key]
        return default

    def to_list(self) -> list[dict[str, LabelValue]]:
        """The labels as plain dicts (for JSON).

        Examples
        --------
        >>> from pgcad.labels.values import Label
        >>> labs = Labels([Label({"Kind": "corner", "Level": 1}), Label({"Level": 2})])
        >>> labs.to_list()
        [{'Kind': 'corner', 'Level': 1}, {'Level': 2}]
        """
        return [lab.to_dict() for lab in self._items]

    def __repr__(self) -> str:
        return f"Labels({self.to_list()!r})"
