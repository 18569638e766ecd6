"""OSM building semantics (Simple 3D Buildings): tags -> numbers a generator can use.

OSM tag values are free text: ``height=9 m``, ``height=30'``, ``height=9,5``,
``roof:shape=hip``, ``roof:direction=NNE``. :func:`building_parameters` parses
them for many buildings at once (each distinct value is parsed once), reports
what it could not parse to an :class:`~pgcad.io.report.ImportReport` and
defaults it, never failing.

Rules (https://wiki.openstreetmap.org/wiki/Simple_3D_Buildings):

* ``height`` is the total height including the roof; ``min_height`` the height of
  the bottom (a part on stilts, a bridge's upper storeys).
* Without ``height``: ``building:levels * storey_height + roof_height``; without
  levels a default number of levels by building type (:data:`DEFAULT_LEVELS`, else
  :data:`DEFAULT_LEVELS_OTHER`).
* Without ``min_height``: ``building:min_level * storey_height``, else 0.
* ``roof_height`` from ``roof:height``, else ``roof:levels * storey_height``, else 0
  for a flat roof and one storey for other shapes (at most half the building's
  height above ``min_height``).
* Lengths accept ``m``, ``ft``/``feet``/``'`` and ``ft'in"``; a decimal comma is
  accepted and reported.
* Implausible values are reported and defaulted like unparseable ones: heights above
  :data:`MAX_HEIGHT` (the tallest building is 828 m), levels above :data:`MAX_LEVELS`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import missing_mask, none_mask
from pgcad.colors import parse_color
from pgcad.io.report import ImportReport

if TYPE_CHECKING:
    from pgcad.shapelist import ShapeList

__all__ = [
    "DEFAULT_LEVELS",
    "DEFAULT_LEVELS_OTHER",
    "MAX_HEIGHT",
    "MAX_LEVELS",
    "ROOF_SHAPES",
    "STOREY_HEIGHT",
    "BuildingParameters",
    "building_parameters",
    "parse_building",
    "parse_direction",
    "parse_length",
    "parse_levels",
    "parse_roof_shape",
]

#: Height of one storey (m), used with ``building:levels`` and friends.
STOREY_HEIGHT = 3.0
#: ``height``, ``min_height`` and ``roof:height`` above this (m) are implausible:
#: reported and defaulted (the tallest building, Burj Khalifa, is 828 m).
MAX_HEIGHT = 1000.0
#: ``building:levels``, ``building:min_level`` and ``roof:levels`` above this are
#: implausible: reported and defaulted (the most storeys of any building are 163).
MAX_LEVELS = 200.0

#: The roof shapes of Simple 3D Buildings that generators are expected to know.
ROOF_SHAPES = (
    "flat", "skillion", "gabled", "half-hipped", "hipped", "pyramidal", "gambrel",
    "mansard", "dome", "onion", "round", "saltbox",
)  # fmt: skip

_ROOF_ALIASES = {
    "half_hipped": "half-hipped", "halfhipped": "half-hipped", "half-hip": "half-hipped",
    "hip": "hipped", "gable": "gabled", "pyramid": "pyramidal", "pitched": "gabled",
    "shed": "skillion", "lean_to": "skillion", "lean-to": "skillion", "mono-pitched": "skillion",
    "monopitch": "skillion", "domed": "dome", "cupola": "dome", "rounded": "round",
    "barrel": "round", "mansard_roof": "mansard", "flat_roof": "flat",
}  # fmt: skip

#: Default ``building:levels`` by ``building`` (or ``building:part``) value.
DEFAULT_LEVELS: dict[str, float] = {
    **dict.fromkeys(
        ["garage", "garages", "shed", "hut", "cabin", "carport", "kiosk", "roof", "toilets",
         "service", "bunker", "greenhouse", "bungalow", "static_caravan", "barn", "stable",
         "transformer_tower", "gazebo", "pavilion"], 1.0),
    **dict.fromkeys(
        ["house", "detached", "semidetached_house", "terrace", "farm", "farm_auxiliary",
         "retail", "industrial", "warehouse", "supermarket", "manufacture", "storage_tank",
         "sports_hall", "garden_house"], 2.0),
    **dict.fromkeys(
        ["apartments", "office", "commercial", "hotel", "hospital", "university",
         "dormitory", "civic", "public", "government", "college"], 4.0),
}  # fmt: skip
#: Default levels for every other building type (``building=yes``, ``school``, ...).
DEFAULT_LEVELS_OTHER = 3.0

_COMPASS = {
    d: 22.5 * i for i, d in enumerate("N NNE NE ENE E ESE SE SSE S SSW SW WSW W WNW NW NNW".split())
}

_NUM = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)"
_RE_M = re.compile(rf"^({_NUM})\s*(m|meters?|metres?)?$", re.I)
_RE_FT = re.compile(rf"^({_NUM})\s*(ft|feet|foot|')$", re.I)
_RE_FTIN = re.compile(rf"^({_NUM})\s*(?:ft|feet|')\s*({_NUM})\s*(?:in|inch|inches|\"|'')$", re.I)
_RE_DEG = re.compile(rf"^({_NUM})\s*(°|deg|degrees?)?$", re.I)


def parse_length(text: Any) -> tuple[float | None, str | None]:
    """Parse an OSM length (metres by default).

    Returns
    -------
    value : float or None
        Metres (``None`` when unparseable or absent).
    problem : str or None
        Why the value is not clean (``"decimal comma"``, ``"several values"``,
        ``"unparseable"``, ``"negative"``), also when it was still parsed.

    Examples
    --------
    >>> parse_length("9 m"), parse_length("12"), parse_length("30'"), parse_length("10'6\\"")
    ((9.0, None), (12.0, None), (9.144, None), (3.2004, None))
    >>> parse_length("9,5"), parse_length("tall"), parse_length("12;15")
    ((9.5, 'decimal comma'), (None, 'unparseable'), (12.0, 'several values'))
    """
    if text is None or (isinstance(text, float) and math.isnan(text)):
        return None, None
    if isinstance(text, bool):
        return None, "unparseable"
    if isinstance(text, int | float):
        return (float(text), None) if text >= 0 else (None, "negative")
    s = str(text).strip()
    if not s:
        return None, None
    problem = None
    if ";" in s:
        s, problem = s.split(";")[0].strip(), "several values"
    if re.fullmatch(r"[+-]?\d+,\d+\s*[a-zA-Z']*", s):
        s, problem = s.replace(",", "."), problem or "decimal comma"
    v: float | None = None
    if mt := _RE_M.match(s):
        v = float(mt.group(1))
    elif mt := _RE_FT.match(s):
        v = float(mt.group(1)) * 0.3048
    elif mt := _RE_FTIN.match(s):
        v = float(mt.group(1)) * 0.3048 + float(mt.group(2)) * 0.0254
    if v is None or not math.isfinite(v):
        return None, "unparseable"
    if v < 0:
        return None, "negative"
    return round(v, 6), problem


def _at_most(parser: Any, limit: float, unit: str) -> Any:
    """``parser`` refusing values above ``limit`` (problem ``"implausible"``)."""

    def parse(text: Any) -> tuple[Any, str | None]:
        v, problem = parser(text)
        if v is not None and v > limit:
            return None, f"implausible (above {limit:g}{unit})"
        return v, problem

    return parse


def parse_levels(text: Any) -> tuple[float | None, str | None]:
    """Parse a number of levels (``building:levels``, ``roof:levels``, ``building:min_level``).

    Examples
    --------
    >>> parse_levels("5"), parse_levels("2.5"), parse_levels("3;4"), parse_levels("many")
    ((5.0, None), (2.5, None), (3.0, 'several values'), (None, 'unparseable'))
    """
    v, problem = parse_length(text)
    if v is not None and isinstance(text, str) and re.search(r"[a-zA-Z']", text):
        return None, "unparseable"
    return v, problem


def parse_direction(text: Any) -> tuple[float | None, str | None]:
    """Parse ``roof:direction``: degrees (clockwise from north) or a compass point.

    Examples
    --------
    >>> parse_direction("45"), parse_direction("NNE"), parse_direction("-90"), parse_direction("up")
    ((45.0, None), (22.5, None), (270.0, None), (None, 'unparseable'))
    """
    if text is None:
        return None, None
    s = str(text).strip()
    if s.upper() in _COMPASS:
        return _COMPASS[s.upper()], None
    problem = None
    if re.fullmatch(r"[+-]?\d+,\d+", s):
        s, problem = s.replace(",", "."), "decimal comma"
    mt = _RE_DEG.match(s)
    if not mt:
        return None, "unparseable"
    return float(mt.group(1)) % 360.0, problem


def parse_roof_shape(text: Any) -> tuple[str | None, str | None]:
    """Normalise ``roof:shape`` to one of :data:`ROOF_SHAPES`.

    Examples
    --------
    >>> parse_roof_shape("Gabled"), parse_roof_shape("half_hipped"), parse_roof_shape("hip")
    (('gabled', None), ('half-hipped', None), ('hipped', 'alias'))
    >>> parse_roof_shape("9.0")
    (None, 'unknown shape')
    """
    if text is None:
        return None, None
    s = str(text).strip().lower().replace(" ", "_")
    if s in ROOF_SHAPES:
        return s, None
    t = s.replace("_", "-")
    if t in ROOF_SHAPES:
        return t, None
    if s in _ROOF_ALIASES:
        return _ROOF_ALIASES[s], "alias"
    return None, "unknown shape"


def _parse_colour(text: Any) -> tuple[tuple[float, ...] | None, str | None]:
    if text is None:
        return None, None
    try:
        return parse_color(str(text)), None
    except ValueError:
        return None, "unknown colour"


def _parse_orientation(text: Any) -> tuple[str | None, str | None]:
    if text is None:
        return None, None
    s = str(text).strip().lower()
    return (s, None) if s in ("along", "across") else (None, "unknown orientation")


def _parse_material(text: Any) -> tuple[str | None, str | None]:
    if text is None:
        return None, None
    s = str(text).strip().lower()
    return (s or None), None


@dataclass
class BuildingParameters:
    """Parsed Simple-3D-Buildings parameters of ``n`` buildings (arrays, one row each).

    Made by :func:`building_parameters`.

    Attributes
    ----------
    height, min_height, roof_height : (n,) float64
        Metres, always finite (defaulted where unknown): total height incl. roof, bottom,
        and roof height (``min_height + roof_height <= height``).
    levels, min_level, roof_levels : (n,) float64
        As tagged (NaN absent or invalid); ``levels`` falls back to the default by type.
    height_source : (n,) object
        ``"height"``, ``"levels"`` or ``"default"``: where ``height`` came from.
    roof_shape : (n,) object
        One of :data:`ROOF_SHAPES`; ``"flat"`` when untagged, ``None`` when invalid.
    roof_direction : (n,) float64
        Degrees clockwise from north, NaN when absent.
    roof_orientation : (n,) object
        ``"along"``, ``"across"`` or ``None``.
    building_colour, roof_colour : (n, 4) float64
        RGBA in [0, 1]; NaN rows when absent or unknown.
    building_material, roof_material : (n,) object
        Lower-case strings or ``None``.
    report : ImportReport
        Every value that was not clean.

    Examples
    --------
    >>> p = building_parameters([{"building": "yes", "height": "12"}, {"building": "house"}])
    >>> len(p), p.height.tolist()[0], p.height_source.tolist(), p.roof_colour.shape
    (2, 12.0, ['height', 'default'], (2, 4))
    """

    height: NDArray[np.float64]
    min_height: NDArray[np.float64]
    roof_height: NDArray[np.float64]
    levels: NDArray[np.float64]
    min_level: NDArray[np.float64]
    roof_levels: NDArray[np.float64]
    height_source: NDArray[np.object_]
    roof_shape: NDArray[np.object_]
    roof_direction: NDArray[np.float64]
    roof_orientation: NDArray[np.object_]
    building_colour: NDArray[np.float64]
    roof_colour: NDArray[np.float64]
    building_material: NDArray[np.object_]
    roof_material: NDArray[np.object_]
    report: ImportReport = field(default_factory=ImportReport)

    def __len__(self) -> int:
        return len(self.height)

    def row(self, i: int) -> dict[str, Any]:
        """The parameters of building ``i`` as a dict of Python values (NaN -> ``None``).

        Examples
        --------
        >>> p = building_parameters([{"building": "yes", "height": "12", "roof:colour": "red"}])
        >>> r = p.row(0)
        >>> r["height"], r["roof_direction"], r["roof_colour"]
        (12.0, None, (1.0, 0.0, 0.0, 1.0))
        """
        out: dict[str, Any] = {}
        for k, v in vars(self).items():
            if k == "report":
                continue
            x = v[i]
            if isinstance(x, np.ndarray):
                out[k] = None if np.isnan(x).any() else tuple(float(c) for c in x)
            elif isinstance(x, np.floating):
                out[k] = None if np.isnan(x) else float(x)
            else:
                out[k] = x
        return out


_KEYS = (
    "building", "building:part", "height", "min_height", "building:levels",
    "building:min_level", "roof:shape", "roof:height", "roof:levels", "roof:direction",
    "roof:orientation", "building:colour", "roof:colour", "building:material", "roof:material",
)  # fmt: skip


def _columns(
    buildings: ShapeList | Sequence[Mapping[str, Any]], keys: Sequence[str]
) -> tuple[dict[str, NDArray[np.object_]], list[Any]]:
    """Object columns (None = absent) of the tag keys, and the ids, from shapes or mappings."""
    from pgcad.shapelist import ShapeList as _ShapeList

    cols: dict[str, NDArray[np.object_]] = {}
    if isinstance(buildings, _ShapeList):
        n = len(buildings)
        # the label batches located once for every key (one store query, not one a key)
        got = buildings.label_values_many([*keys, "Id"]) if n else {}
        for k in (*keys, "Id"):
            v = np.asarray(got[k], dtype=object) if n else np.zeros(0, object)
            if v.dtype != object or n:
                v = v.astype(object)
                v[missing_mask(v)] = None  # absent: None or NaN
            cols[k] = v
        ids = [x if x is not None else i for i, x in enumerate(cols.pop("Id").tolist())]
        return cols, ids
    rows = list(buildings)
    for k in keys:
        a = np.empty(len(rows), dtype=object)
        a[:] = [r.get(k) for r in rows]
        cols[k] = a
    ids = [r.get("Id", i) for i, r in enumerate(rows)]
    return cols, ids


def _parse_column(
    values: NDArray[np.object_],
    parser: Any,
    key: str,
    ids: list[Any],
    report: ImportReport,
) -> list[Any]:
    """Parse every distinct value once; report each building whose value was not clean."""
    out: list[Any] = [None] * len(values)
    present = np.flatnonzero(~none_mask(values))
    if not len(present):
        return out
    vals = values[present].tolist()
    parsed = {v: parser(v) for v in set(vals)}
    got = list(map(parsed.__getitem__, vals))
    arr = np.empty(len(values), dtype=object)
    arr[:] = None
    arr[present] = [r[0] for r in got]
    bad = {v for v, r in parsed.items() if r[1] is not None}
    if bad:
        for j, v in enumerate(vals):
            if v not in bad:
                continue
            i, r = int(present[j]), parsed[v]
            if r[0] is None:
                report.invalid(str(ids[i]), key, v, f"{r[1]}; default used")
            else:
                report.repair(str(ids[i]), f"{key}: {r[1]}", f"{v!r} read as {r[0]!r}")
    return arr.tolist()  # type: ignore[no-any-return]


def _floats(values: list[Any]) -> NDArray[np.float64]:
    return np.array([np.nan if v is None else v for v in values], dtype=np.float64)


def _rgba(values: list[Any]) -> NDArray[np.float64]:
    out = np.full((len(values), 4), np.nan)
    for i, v in enumerate(values):
        if v is not None:
            out[i] = v
    return out


def building_parameters(
    buildings: ShapeList | Sequence[Mapping[str, Any]],
    *,
    storey_height: float = STOREY_HEIGHT,
    report: ImportReport | None = None,
) -> BuildingParameters:
    """Parse the Simple-3D-Buildings tags of many buildings at once.

    Parameters
    ----------
    buildings : ShapeList or sequence of mappings
        Shapes whose labels carry the OSM tags (as made by :func:`pgcad.io.osm.read`;
        ``Id`` names them in the report), or one tag mapping per building.
    storey_height : float
        Metres per level (default :data:`STOREY_HEIGHT`).
    report : ImportReport, optional
        Receives one entry per value that was not clean (default: a new report).

    Returns
    -------
    BuildingParameters
        ``(n,)`` arrays (``(n, 4)`` for colours).

    Examples
    --------
    >>> p = building_parameters([
    ...     {"building": "yes", "height": "12 m", "roof:shape": "gabled", "roof:height": "3"},
    ...     {"building": "apartments", "building:levels": "5", "roof:colour": "red"},
    ...     {"building:part": "yes", "height": "tall", "min_height": "9,5", "roof:shape": "9.0"},
    ...     {"building": "house", "roof:shape": "hipped", "roof:direction": "NE"}])
    >>> p.height.tolist(), p.height_source.tolist()
    ([12.0, 15.0, 18.5, 9.0], ['height', 'levels', 'default', 'default'])
    >>> p.min_height.tolist(), p.roof_height.tolist()
    ([0.0, 0.0, 9.5, 0.0], [3.0, 0.0, 0.0, 3.0])
    >>> p.roof_shape.tolist(), p.roof_direction.tolist()[3], p.roof_colour[1].tolist()
    (['gabled', 'flat', None, 'hipped'], 45.0, [1.0, 0.0, 0.0, 1.0])
    >>> sorted(p.report.reasons("invalid")), p.report.n_repaired
    (['invalid height', 'invalid roof:shape'], 1)
    >>> q = building_parameters([{"building": "yes", "height": "1000000000"},
    ...                          {"building": "yes", "building:levels": "100000"}])
    >>> q.height.tolist()
    [9.0, 9.0]
    >>> for e in q.report:
    ...     print(e)
    invalid 0: invalid height ('1000000000'; implausible (above 1000 m); default used)
    invalid 1: invalid building:levels ('100000'; implausible (above 200 levels); default used)
    """
    rep = report if report is not None else ImportReport()
    cols, ids = _columns(buildings, _KEYS)
    n = len(ids)

    def col(key: str, parser: Any) -> list[Any]:
        return _parse_column(cols[key], parser, key, ids, rep)

    length = _at_most(parse_length, MAX_HEIGHT, " m")
    count = _at_most(parse_levels, MAX_LEVELS, " levels")
    height = _floats(col("height", length))
    min_h = _floats(col("min_height", length))
    levels = _floats(col("building:levels", count))
    min_level = _floats(col("building:min_level", count))
    roof_levels = _floats(col("roof:levels", count))
    roof_h = _floats(col("roof:height", length))
    shape_raw = col("roof:shape", parse_roof_shape)
    roof_dir = _floats(col("roof:direction", parse_direction))
    orient = np.array(col("roof:orientation", _parse_orientation) or [], dtype=object)
    bcol = _rgba(col("building:colour", _parse_colour))
    rcol = _rgba(col("roof:colour", _parse_colour))
    bmat = np.array(col("building:material", _parse_material) or [], dtype=object)
    rmat = np.array(col("roof:material", _parse_material) or [], dtype=object)

    shape = np.empty(n, dtype=object)
    shape[:] = shape_raw
    untagged = np.array([v is None for v in cols["roof:shape"].tolist()], dtype=bool)
    shape[untagged] = "flat"
    flat = np.array([s in (None, "flat") for s in shape.tolist()], dtype=bool)

    # Default levels by type (building:part value for parts without a building value).
    btype = [
        b if b is not None else p
        for b, p in zip(cols["building"].tolist(), cols["building:part"].tolist(), strict=True)
    ]
    dlev = np.array(
        [
            DEFAULT_LEVELS.get(str(t).lower(), DEFAULT_LEVELS_OTHER) if t else DEFAULT_LEVELS_OTHER
            for t in btype
        ],
        dtype=np.float64,
    )

    min_height = np.where(
        np.isfinite(min_h), min_h, np.where(np.isfinite(min_level), min_level * storey_height, 0.0)
    )
    # Roof height: tagged, from roof levels, else 0 (flat) or one storey.
    rh = np.where(
        np.isfinite(roof_h),
        roof_h,
        np.where(np.isfinite(roof_levels), roof_levels * storey_height, np.nan),
    )
    rh_default = np.where(flat, 0.0, storey_height)
    has_h = np.isfinite(height)
    has_lev = np.isfinite(levels)
    src = np.where(has_h, "height", np.where(has_lev, "levels", "default")).astype(object)
    lev = np.where(has_lev, levels, dlev)
    rh_est = np.where(np.isfinite(rh), rh, rh_default)
    # Tagged levels count from the ground; default levels stand on min_height.
    h = np.where(
        has_h,
        height,
        np.where(has_lev, lev * storey_height + rh_est, min_height + lev * storey_height + rh_est),
    )
    # With a tagged height, an untagged roof takes at most half the wall-and-roof height.
    body = np.maximum(h - min_height, 0.0)
    rh_final = np.where(
        np.isfinite(rh), rh, np.where(has_h, np.minimum(rh_default, body / 2), rh_default)
    )
    bad_min = min_height >= h
    for i in np.flatnonzero(bad_min):
        rep.invalid(
            str(ids[i]), "min_height", float(min_height[i]), f"not below height {h[i]:g}; set to 0"
        )
    min_height = np.where(bad_min, 0.0, min_height)
    body = h - min_height
    too_tall = rh_final > body
    for i in np.flatnonzero(too_tall & np.isfinite(rh)):
        rep.invalid(
            str(ids[i]),
            "roof:height",
            float(rh_final[i]),
            f"more than the building's {body[i]:g} m; clamped",
        )
    rh_final = np.minimum(rh_final, body)
    return BuildingParameters(
        height=h.astype(np.float64),
        min_height=min_height.astype(np.float64),
        roof_height=rh_final.astype(np.float64),
        levels=lev.astype(np.float64),
        min_level=min_level,
        roof_levels=roof_levels,
        height_source=src,
        roof_shape=shape,
        roof_direction=roof_dir,
        roof_orientation=orient if len(orient) == n else np.full(n, None, object),
        building_colour=bcol,
        roof_colour=rcol,
        building_material=bmat if len(bmat) == n else np.full(n, None, object),
        roof_material=rmat if len(rmat) == n else np.full(n, None, object),
        report=rep,
    )


def parse_building(
    tags: Mapping[str, Any],
    *,
    storey_height: float = STOREY_HEIGHT,
    report: ImportReport | None = None,
) -> dict[str, Any]:
    """The parameters of one building (see :func:`building_parameters`) as a dict.

    Examples
    --------
    >>> p = parse_building({"building": "yes", "building:levels": "4", "roof:shape": "gabled"})
    >>> p["height"], p["roof_height"], p["roof_shape"], p["roof_colour"]
    (15.0, 3.0, 'gabled', None)
    """
    return building_parameters([tags], storey_height=storey_height, report=report).row(0)
