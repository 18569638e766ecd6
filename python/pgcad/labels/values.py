"""Label values and the :class:`Label` value type: what one label holds.

A label is a read-only mapping of ``str`` to ``str``, ``int``, ``float`` or ``bool``. Values
compare by kind as well as value (``1`` is not ``True``, ``1`` equals ``1.0``).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any, TypeAlias

import numpy as np

__all__ = ["Label", "LabelValue", "check_key", "normalize_value", "same_value", "value_kind"]

LabelValue: TypeAlias = str | int | float | bool


def normalize_value(value: Any, key: str = "?") -> LabelValue:
    """Turn numpy scalars into Python ones and reject unsupported types.

    Examples
    --------
    >>> normalize_value(np.int32(3))
    3
    >>> normalize_value([1], "Key")
    Traceback (most recent call last):
    ...
    TypeError: label value of 'Key' must be str, int, float or bool, not list
    """
    t = type(value)
    if t is str or t is float or t is int or t is bool:
        return value  # type: ignore[no-any-return]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool | int | float | str):
        return value
    raise TypeError(
        f"label value of {key!r} must be str, int, float or bool, not {type(value).__name__}"
    )


def value_kind(value: LabelValue) -> str:
    """The kind of a label value: ``"b"`` (bool), ``"s"`` (str) or ``"n"`` (number).

    Examples
    --------
    >>> value_kind(True), value_kind("x"), value_kind(2.5)
    ('b', 's', 'n')
    """
    if isinstance(value, bool):
        return "b"
    if isinstance(value, str):
        return "s"
    return "n"


def same_value(a: Any, b: Any) -> bool:
    """Whether a stored value ``a`` equals a user value ``b`` (same kind and value).

    Examples
    --------
    >>> same_value(1, 1.0), same_value(1, True), same_value("a", np.str_("a"))
    (True, False, True)
    """
    b = normalize_value(b)
    return value_kind(a) == value_kind(b) and a == b


def check_key(key: Any) -> str:
    """A label key, checked: a non-empty ``str``.

    Examples
    --------
    >>> check_key("Level")
    'Level'
    >>> check_key(3)
    Traceback (most recent call last):
    ...
    TypeError: label keys must be non-empty strings, not 3
    """
    if not isinstance(key, str) or not key:
        raise TypeError(f"label keys must be non-empty strings, not {key!r}")
    return key


class Label(Mapping[str, LabelValue]):
    """A read-only key-value set; a missing key reads as ``None``.

    Examples
    --------
    >>> lab = Label({"Operation": "Extr1", "RingNumber": 0})
    >>> lab["RingNumber"], lab["Missing"]
    (0, None)
    >>> dict(lab)
    {'Operation': 'Extr1', 'RingNumber': 0}
    """

    __slots__ = ("_d",)

    def __init__(self, data: Mapping[str, LabelValue]) -> None:
        self._d = dict(data)

    @classmethod
    def wrap(cls, data: dict[str, LabelValue]) -> Label:
        """A label over ``data`` without copying it (the caller hands the dict over).

        Examples
        --------
        >>> Label.wrap({"K": 1})["K"]
        1
        """
        out = cls.__new__(cls)
        out._d = data
        return out

    def __getitem__(self, key: str) -> LabelValue | None:  # type: ignore[override]
        return self._d.get(key)

    def __contains__(self, key: object) -> bool:
        return key in self._d

    def __iter__(self) -> Iterator[str]:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Label):
            return self._d == other._d
        if isinstance(other, Mapping):
            return self._d == dict(other)
        return NotImplemented

    def __hash__(self) -> int:
        return hash(tuple(sorted(self._d.items(), key=lambda kv: kv[0])))

    def to_dict(self) -> dict[str, LabelValue]:
        """A plain dict copy.

        Examples
        --------
        >>> d = Label({"K": 1}).to_dict()
        >>> d["J"] = 2
        >>> d
        {'K': 1, 'J': 2}
        """
        return dict(self._d)

    def __repr__(self) -> str:
        return f"Label({self._d!r})"
