"""Roof parameters: the kinds, their defaults, the fallback tables and :class:`Roof`.

Everything here is data: the kinds (OSM ``roof:shape``), the default pitches, the kind
tried next when a roof fails, the hipped member of each gabled kind, the face part
codes, the ``RoofStatus`` values, and the frozen value type :class:`Roof`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ALIASES",
    "DEFAULT_PITCH",
    "FLAT_HEIGHT",
    "GABLE_FAMILY",
    "KINDS",
    "MIN_HEIGHT",
    "NEXT_KIND",
    "NO_GABLE",
    "PART_NAMES",
    "P_BOTTOM",
    "P_FLAT",
    "P_GABLE",
    "P_SLOPE",
    "P_WALL",
    "STATUSES",
    "Roof",
    "as_roof",
    "public_kind",
]

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
B = NDArray[np.bool_]

#: The supported roof kinds (OSM ``roof:shape`` values).
KINDS: tuple[str, ...] = (
    "flat",
    "skillion",
    "gabled",
    "half-hipped",
    "hipped",
    "pyramidal",
    "gambrel",
    "mansard",
    "dome",
    "onion",
    "round",
    "saltbox",
)
#: Other spellings accepted by :class:`Roof`.
ALIASES = {
    "half_hipped": "half-hipped",
    "halfhipped": "half-hipped",
    "gable": "gabled",
    "hip": "hipped",
    "pyramid": "pyramidal",
    "shed": "skillion",
    "lean_to": "skillion",
}
#: Default pitch (degrees) of the kinds that do not use 30.
DEFAULT_PITCH = {"skillion": 15.0, "mansard": 70.0, "gambrel": 60.0}
#: Slab thickness of a ``flat`` roof without ``height``.
FLAT_HEIGHT = 0.3
#: Heights at most this fraction of the footprint's size are zero (``RoofStatus=ZeroHeight``).
MIN_HEIGHT = 1e-6
#: The kind tried next when a roof fails (skeleton failure or invalid result). Internal
#: kinds: ``onion~`` is the onion profile on the hipped skeleton, ``flat0`` the flat roof
#: of zero thickness (always closed: its top face shares the bottom face's points).
NEXT_KIND: dict[str, str | None] = {
    "half-hipped": "gabled",
    "gambrel": "gabled",
    "round": "gabled",
    "saltbox": "gabled",
    "gabled": "hipped",
    "mansard": "hipped",
    "dome": "hipped",
    "onion": "hipped",
    "onion~": "hipped",
    "pyramidal": "hipped",
    "hipped": "flat",
    "skillion": "flat",
    "flat": "flat0",
    "flat0": None,
}
#: Kinds built on the gabled skeleton (gable ends get weight 0).
GABLE_FAMILY = frozenset({"gabled", "half-hipped", "saltbox", "gambrel", "round"})
#: The hipped member of each gabled kind (used when a footprint has no gable end).
NO_GABLE = {
    "gabled": "hipped",
    "saltbox": "hipped",
    "half-hipped": "hipped",
    "gambrel": "mansard",
    "round": "dome",
}
#: ``RoofStatus`` values (why the roof is not simply the requested kind).
STATUSES: dict[str, str] = {
    "NoGableEnd": "gabled family without any wing end: the family's hipped member",
    "NotStarShaped": "pyramidal impossible with one apex: hipped",
    "HasHole": "pyramidal over a footprint with holes: hipped",
    "Perturbed": "the skeleton was solved after a tiny deterministic perturbation",
    "SkeletonFailed": "the skeleton failed: the next simpler kind",
    "Invalid": "the result did not validate: the next simpler kind",
    "OverhangDropped": "the mitred overhang self-intersects: no overhang",
    "MergedCorners": "consecutive footprint corners closer than 1e-7 of its size were merged",
    "ZeroHeight": "height is zero (at most 1e-6 of the footprint's size, or below the "
    "coordinate resolution there): a flat roof of zero thickness",
}

# Face part codes.
P_BOTTOM, P_SLOPE, P_GABLE, P_FLAT, P_WALL = 0, 1, 2, 3, 4
PART_NAMES = np.array(["Bottom", "Slope", "Gable", "Flat", "Wall"], dtype=object)


def public_kind(kind: str) -> str:
    """The public name of a kind (internal kinds ``onion~`` and ``flat0`` included).

    Examples
    --------
    >>> public_kind("flat0"), public_kind("onion~"), public_kind("gabled")
    ('flat', 'onion', 'gabled')
    """
    return {"flat0": "flat", "onion~": "onion"}.get(kind, kind)


@dataclass(frozen=True)
class Roof:
    """Parameters of one roof (the value of a :class:`~pgcad.RoofConstruction`).

    Parameters
    ----------
    kind : str
        One of :data:`KINDS` (OSM ``roof:shape``).
    pitch : float, optional
        Slope in degrees (0 < pitch < 90; default 30, skillion 15, mansard 70 and gambrel
        60 for the lower part). Ignored by ``flat``, ``dome``, ``round``, ``onion``; with
        ``height`` given it only shapes the roof (e.g. the half-hip's break), the height
        scales it.
    height : float, optional
        Height of the highest roof point above the face, for every kind (overrides
        ``pitch``); the slab thickness of a ``flat`` roof (default 0.3). ``0`` (or at most
        1e-6 of the footprint's size) gives a flat roof of zero thickness
        (``RoofStatus=ZeroHeight``).
    overhang : float
        Horizontal offset of the eaves beyond the face's boundary (mitred).
    direction : float or "auto", optional
        OSM ``roof:direction``: compass degrees (0 north = +y, 90 east = +x) that the
        slope faces. Skillion: the downhill direction; saltbox: the long slope's;
        gabled-family quadrilaterals: slopes face it (the ridge runs across it).
        ``"auto"``: chosen from context (see ``orientation="auto"``).
    orientation : {"along", "across", "auto"}, optional
        OSM ``roof:orientation``: the ridge along (default) or across the longest side of
        a quadrilateral; skillion: the slope across (default) or along the longest side.
        ``"auto"`` (with no numeric ``direction``): the ridge, or a skillion's downhill
        direction, from context (:mod:`pgcad.roofs.context`): gable ends on walls
        shared with neighbours, else the ridge parallel to the street front, else the
        rule above; a skillion's high side against its tallest neighbour. Labelled
        ``RoofOrientationReason`` (``SharedWalls``, ``Street``, ``Footprint``),
        ``RoofOrientation`` / ``RoofDirection``.

    Raises
    ------
    ValueError
        For an unknown kind, a pitch outside (0, 90), a negative or non-finite height or
        overhang, an unknown orientation.

    Examples
    --------
    >>> Roof("gabled", pitch=40).pitch_or_default()
    40.0
    >>> Roof("half_hipped").kind
    'half-hipped'
    >>> Roof("skillion", height=0.0).height
    0.0
    >>> Roof("gabled", orientation="auto").is_auto, Roof("gabled").is_auto
    (True, False)
    """

    kind: str = "gabled"
    pitch: float | None = None
    height: float | None = None
    overhang: float = 0.0
    direction: float | str | None = None
    orientation: str | None = None

    def __post_init__(self) -> None:
        k = str(self.kind).strip().lower()
        k = ALIASES.get(k, k)
        if k not in KINDS:
            raise ValueError(f"unknown roof kind {self.kind!r}; expected one of {KINDS}")
        object.__setattr__(self, "kind", k)
        if self.pitch is not None and not (0.0 < float(self.pitch) < 90.0):
            raise ValueError(f"roof pitch must be in (0, 90) degrees, not {self.pitch}")
        if self.height is not None and not (
            float(self.height) >= 0.0 and math.isfinite(self.height)
        ):
            raise ValueError(f"roof height must be finite and >= 0, not {self.height}")
        if not (float(self.overhang) >= 0.0 and math.isfinite(self.overhang)):
            raise ValueError(f"roof overhang must be >= 0, not {self.overhang}")
        if self.orientation not in (None, "along", "across", "auto"):
            raise ValueError(
                f"roof orientation is 'along', 'across' or 'auto', not {self.orientation!r}"
            )
        if isinstance(self.direction, str):
            if self.direction != "auto":
                raise ValueError(
                    f"roof direction is compass degrees or 'auto', not {self.direction!r}"
                )

    @property
    def is_auto(self) -> bool:
        """Whether the ridge / downhill direction is chosen from context: ``direction``
        is ``"auto"``, or ``orientation`` is ``"auto"`` without a numeric direction.

        >>> Roof("skillion", direction="auto").is_auto
        True
        >>> Roof(orientation="auto", direction=90).is_auto
        False
        """
        if self.direction == "auto":
            return True
        return self.orientation == "auto" and self.direction is None

    def pitch_or_default(self) -> float:
        """The pitch in degrees (the kind's default when not given).

        Examples
        --------
        >>> Roof("mansard").pitch_or_default()
        70.0
        """
        return float(self.pitch) if self.pitch is not None else DEFAULT_PITCH.get(self.kind, 30.0)


def as_roof(v: Any) -> Roof:
    """A :class:`Roof` from a Roof, a kind string, a dict of its fields, or None/NaN
    (no ``roof:shape``: flat, as in OSM).

    Examples
    --------
    >>> as_roof("hip").kind, as_roof(None).kind, as_roof({"kind": "dome"}).kind
    ('hipped', 'flat', 'dome')
    """
    if isinstance(v, Roof):
        return v
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return Roof("flat")  # OSM: no roof:shape means flat
    if isinstance(v, str):
        return Roof(v)
    if isinstance(v, dict):
        return Roof(**v)
    raise TypeError(f"a roof value is a Roof, a kind string or a dict, not {type(v).__name__}")
