"""Reprojection of real-world data into a local metric frame.

Importers put geometry into *local* coordinates, metres, near the origin (so
float64 keeps millimetres and the kernel's tolerances work), and remember
how to get back: ``world = local + origin`` in the CRS ``model.crs``.

By default the world CRS is a projected CRS with an EPSG code, so that every
writer can state the frame (CityJSON ``referenceSystem``, 3D Tiles, glTF
extras): the UTM zone of the data's centre on WGS 84 (``EPSG:326xx`` north,
``EPSG:327xx`` south, with the Norway and Svalbard exceptions; the polar
stereographic ``EPSG:5041``/``EPSG:5042`` beyond 84 N / 80 S), see
:func:`utm_crs`. UTM's scale is 0.9996 on the central meridian and at most
about 1.001 at the edge of a zone, so lengths are true to 0.1 %. Readers whose
source already has a projected metric CRS keep it instead. A caller may name
any projected metric CRS (``"EPSG:3067"``, ...) or a custom PROJ frame (e.g.
:func:`tmerc_crs`, scale 1 at the data's centre); writers that cannot express a
frame without an EPSG code say so.

In every case ``local = world - origin``, the origin being the data's bounding
box centre in the world CRS rounded to whole metres (z = 0), so that float64
keeps sub-millimetre precision and the kernel's tolerances work.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pyproj
import shapely
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "WGS84",
    "Frame",
    "crs_string",
    "grid_north",
    "is_projected_metric",
    "local_frame",
    "metric_crs",
    "tmerc_crs",
    "transformer",
    "utm_crs",
]

WGS84 = "EPSG:4326"


@functools.lru_cache(maxsize=64)
def _crs(text: str) -> pyproj.CRS:
    return pyproj.CRS.from_user_input(text)


@functools.lru_cache(maxsize=64)
def transformer(src: str, dst: str) -> pyproj.Transformer:
    """A cached ``always_xy`` transformer between two CRS given as strings.

    Examples
    --------
    >>> t = transformer("EPSG:4326", "EPSG:3857")
    >>> [round(v) for v in t.transform(0.0, 0.0)]
    [0, 0]
    """
    return pyproj.Transformer.from_crs(_crs(src), _crs(dst), always_xy=True)


def crs_string(crs: Any) -> str:
    """The canonical string of a CRS: ``"EPSG:xxxx"`` when it has a code, else a PROJ string
    (or WKT when PROJ cannot express it).

    Examples
    --------
    >>> crs_string("epsg:3067"), crs_string(pyproj.CRS.from_epsg(32635))
    ('EPSG:3067', 'EPSG:32635')
    >>> crs_string("+proj=tmerc +lat_0=60 +lon_0=25 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m")
    '+proj=tmerc +lat_0=60 +lon_0=25 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m'
    """
    if isinstance(crs, str):
        return _crs_string_of_text(crs)
    return _crs_string(crs, None)


@functools.lru_cache(maxsize=128)
def _crs_string_of_text(text: str) -> str:
    return _crs_string(_crs(text), text)


def _crs_string(c: pyproj.CRS, text: str | None) -> str:
    code = c.to_epsg(min_confidence=90)
    if code is not None:
        return f"EPSG:{code}"
    if text is not None and text.lstrip().startswith("+proj="):
        return " ".join(text.split())
    return str(c.to_wkt())


def tmerc_crs(lon: float, lat: float) -> str:
    """The PROJ string of a transverse Mercator centred at (lon, lat) (rounded to 1e-6 deg).

    Examples
    --------
    >>> tmerc_crs(24.9384, 60.1699)
    '+proj=tmerc +lat_0=60.1699 +lon_0=24.9384 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m'
    """
    return (
        f"+proj=tmerc +lat_0={_num(lat)} +lon_0={_num(lon)} +k=1 +x_0=0 +y_0=0 +ellps=WGS84 "
        "+units=m"
    )


def utm_crs(lon: float, lat: float) -> str:
    """The EPSG code of the WGS 84 UTM zone of a point, as ``"EPSG:326xx"`` / ``"EPSG:327xx"``.

    Zones follow the standard grid, with its exceptions (zone 32V widened over south-west
    Norway, zones 31X-37X over Svalbard); beyond UTM's latitude range (84 N, 80 S) the
    universal polar stereographic CRS ``EPSG:5041`` (north) / ``EPSG:5042`` (south).

    Parameters
    ----------
    lon, lat : float
        WGS 84 degrees.

    Raises
    ------
    ValueError
        If the point is not finite or outside [-180, 180] x [-90, 90].

    Examples
    --------
    >>> utm_crs(24.94, 60.17), utm_crs(-122.27, 37.80), utm_crs(151.2, -33.9)
    ('EPSG:32635', 'EPSG:32610', 'EPSG:32756')
    >>> utm_crs(5.3, 60.4), utm_crs(15.6, 78.2), utm_crs(0.0, 89.0)
    ('EPSG:32632', 'EPSG:32633', 'EPSG:5041')
    """
    lon, lat = float(lon), float(lat)
    if not (np.isfinite(lon) and np.isfinite(lat)) or abs(lat) > 90 or abs(lon) > 180:
        raise ValueError(f"no UTM zone for lon {lon}, lat {lat}: not a WGS 84 position")
    if lat >= 84.0:
        return "EPSG:5041"
    if lat < -80.0:
        return "EPSG:5042"
    zone = min(int((lon + 180.0) // 6.0) + 1, 60)
    if 56.0 <= lat < 64.0 and 3.0 <= lon < 12.0:
        zone = 32
    elif 72.0 <= lat < 84.0 and 0.0 <= lon < 42.0:
        zone = 31 if lon < 9.0 else 33 if lon < 21.0 else 35 if lon < 33.0 else 37
    return f"EPSG:{(32600 if lat >= 0 else 32700) + zone}"


def grid_north(crs: Any, origin: ArrayLike = (0.0, 0.0)) -> float:
    """The direction of true north at ``origin`` in a projected CRS: degrees clockwise from
    the grid's +y axis (the meridian convergence; 0 on a UTM zone's central meridian).

    A compass bearing ``b`` (clockwise from true north, e.g. OSM ``roof:direction``) is the
    grid bearing ``b + grid_north(crs, origin)``.

    Parameters
    ----------
    crs : str or pyproj.CRS
        A projected CRS (``model.crs``).
    origin : (2,) or (3,) float
        World coordinates of the point (``model.origin``).

    Examples
    --------
    >>> t = transformer(WGS84, "EPSG:32635")
    >>> round(grid_north("EPSG:32635", t.transform(27.0, 60.0)), 6)
    0.0
    >>> round(grid_north("EPSG:32635", t.transform(24.94, 60.17)), 2)  # west of 27 E
    1.79
    """
    o = np.asarray(origin, dtype=np.float64).ravel()
    c = crs_string(crs)
    lon, lat = transformer(c, WGS84).transform(o[0], o[1])
    step = 1e-4 if lat < 89.0 else -1e-4
    x1, y1 = transformer(WGS84, c).transform(lon, lat + step)
    dx, dy = (x1 - o[0]) * np.sign(step), (y1 - o[1]) * np.sign(step)
    return float(np.degrees(np.arctan2(dx, dy)))


def _num(v: float) -> str:
    s = f"{round(float(v), 6):.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _bbox(points_or_bbox: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(points_or_bbox, dtype=np.float64)
    if a.ndim == 1 and a.shape == (4,):
        return a
    a = a.reshape(-1, a.shape[-1])[:, :2]
    a = a[np.isfinite(a).all(axis=1)]
    if len(a) == 0:
        raise ValueError("cannot place a local frame: no finite coordinates")
    return np.array([a[:, 0].min(), a[:, 1].min(), a[:, 0].max(), a[:, 1].max()])


#: From this many points on, :meth:`Frame.to_local` projects each distinct point once.
_DISTINCT_FROM = 64


@dataclass(frozen=True)
class Frame:
    """A local metric frame: source coordinates -> local metres, and back.

    Attributes
    ----------
    crs : str
        The CRS of world coordinates (``model.crs``): ``"EPSG:xxxx"`` or a PROJ string.
    origin : (3,) float64
        World coordinates of the local origin: ``world = local + origin``.
    source_crs : str
        The CRS of the input coordinates (WGS84 lon/lat for OSM).

    Examples
    --------
    >>> f = local_frame([24.93, 60.16, 24.95, 60.18], tmerc_crs(24.94, 60.17), origin=(0, 0))
    >>> f.crs
    '+proj=tmerc +lat_0=60.17 +lon_0=24.94 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m'
    >>> xy = f.to_local([24.94, 24.95], [60.17, 60.17])
    >>> xy.round(1).tolist()
    [[0.0, 0.0], [555.1, 0.0]]
    >>> lon, lat = f.to_lonlat(xy[:, 0], xy[:, 1])
    >>> bool(np.abs(lon - [24.94, 24.95]).max() < 1e-9)
    True
    """

    crs: str
    origin: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    source_crs: str = WGS84

    @property
    def identity(self) -> bool:
        """Whether source coordinates are already world coordinates (only the origin moves)."""
        return self.source_crs == self.crs

    def to_local(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """Source coordinates -> local metres.

        Parameters
        ----------
        x, y : array_like, shape (n,)
            Source coordinates (lon, lat degrees for OSM).

        Returns
        -------
        ndarray, shape (n, 2)
            Local x, y in metres.

        Examples
        --------
        >>> f = local_frame([24.93, 60.16, 24.95, 60.18], tmerc_crs(24.94, 60.17), origin=(0, 0))
        >>> f.to_local([24.94], [60.17])
        array([[0., 0.]])
        """
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        if self.identity:
            wx, wy = x, y
        elif x.ndim == 1 and x.shape == y.shape and len(x) >= _DISTINCT_FROM:
            return self._to_local_distinct(x, y)
        else:
            wx, wy = transformer(self.source_crs, self.crs).transform(x, y)
        return np.column_stack([np.asarray(wx) - self.origin[0], np.asarray(wy) - self.origin[1]])

    def _to_local_distinct(self, x: NDArray[np.float64], y: NDArray[np.float64]) -> Any:
        """:meth:`to_local` of many points, each distinct point projected once (the
        nodes shared by ways, the closing points of rings): the same values, as PROJ
        projects every point on its own."""
        from pgcad import _core

        xy = np.empty((len(x), 2))
        xy[:, 0], xy[:, 1] = x, y
        first, inv = _core.distinct_points(xy.reshape(-1))
        every = len(first) > 0.9 * len(x)  # (few repeats: not worth the gathers)
        t = transformer(self.source_crs, self.crs)
        wx, wy = t.transform(x, y) if every else t.transform(x[first], y[first])
        local = np.empty((len(wx), 2))
        local[:, 0] = np.asarray(wx) - self.origin[0]
        local[:, 1] = np.asarray(wy) - self.origin[1]
        return local if every else local[inv]

    def to_world(self, local: ArrayLike) -> NDArray[np.float64]:
        """Local ``(n, 2)`` or ``(n, 3)`` -> world coordinates (same shape): ``local + origin``.

        Examples
        --------
        >>> f = Frame("EPSG:32635", origin=np.array([385944.0, 6672301.0, 0.0]))
        >>> f.to_world([[0.0, 0.0], [10.0, 5.0]])
        array([[ 385944., 6672301.],
               [ 385954., 6672306.]])
        """
        a = np.asarray(local, dtype=np.float64)
        return a + self.origin[: a.shape[-1]]

    def to_source(self, x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        """Local ``(n,)``, ``(n,)`` -> source coordinates ``(x, y)``.

        Examples
        --------
        >>> f = local_frame([24.93, 60.16, 24.95, 60.18], tmerc_crs(24.94, 60.17), origin=(0, 0))
        >>> x, y = f.to_source([0.0], [0.0])
        >>> x.round(9).tolist(), y.round(9).tolist()
        ([24.94], [60.17])
        """
        wx = np.asarray(x, dtype=np.float64) + self.origin[0]
        wy = np.asarray(y, dtype=np.float64) + self.origin[1]
        if self.identity:
            return wx, wy
        sx, sy = transformer(self.crs, self.source_crs).transform(wx, wy)
        return np.asarray(sx), np.asarray(sy)

    def to_lonlat(self, x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        """Local ``(n,)``, ``(n,)`` -> WGS84 ``(lon, lat)`` degrees.

        Examples
        --------
        >>> f = local_frame([24.93, 60.16, 24.95, 60.18], tmerc_crs(24.94, 60.17), origin=(0, 0))
        >>> lon, lat = f.to_lonlat([0.0], [0.0])
        >>> lon.round(9).tolist(), lat.round(9).tolist()
        ([24.94], [60.17])
        """
        wx = np.asarray(x, dtype=np.float64) + self.origin[0]
        wy = np.asarray(y, dtype=np.float64) + self.origin[1]
        lo, la = transformer(self.crs, WGS84).transform(wx, wy)
        return np.asarray(lo), np.asarray(la)

    def transform_geometries(self, geoms: ArrayLike) -> NDArray[np.object_]:
        """Shapely geometries ``(n,)`` in source coordinates -> local metres (z dropped).

        Examples
        --------
        >>> import shapely
        >>> f = local_frame([24.93, 60.16, 24.95, 60.18], tmerc_crs(24.94, 60.17), origin=(0, 0))
        >>> (g,) = f.transform_geometries([shapely.Point(24.94, 60.17)])
        >>> g.x, g.y
        (0.0, 0.0)
        """
        g = np.asarray(geoms, dtype=object)
        if len(g) == 0:
            return g
        return shapely.transform(g, lambda c: self.to_local(c[:, 0], c[:, 1]))

    def apply_to(self, model: Any) -> None:
        """Set ``model.crs`` and ``model.origin``.

        Examples
        --------
        >>> import pgcad
        >>> m = pgcad.Model()
        >>> Frame("EPSG:32635", origin=np.array([385944.0, 6672301.0, 0.0])).apply_to(m)
        >>> m.crs, m.origin.tolist()
        ('EPSG:32635', [385944.0, 6672301.0, 0.0])
        """
        model.crs = self.crs
        model.origin = np.array(self.origin, dtype=np.float64)


def metric_crs(crs: Any) -> str:
    """The canonical string of a projected CRS in metres; refuse any other.

    Parameters
    ----------
    crs : str or pyproj.CRS
        ``"EPSG:XXXX"``, a PROJ string, WKT, or a CRS object.

    Returns
    -------
    str
        As :func:`crs_string`.

    Raises
    ------
    ValueError
        If the CRS is unknown, geographic (degrees), or its axes are not in metres.

    Examples
    --------
    >>> metric_crs("epsg:32635")
    'EPSG:32635'
    >>> metric_crs("EPSG:4326")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: CRS 'EPSG:4326' is geographic (degrees); a local frame needs a projected ...
    """
    try:
        text = crs_string(crs)
    except pyproj.exceptions.CRSError as e:
        raise ValueError(f"unknown CRS {crs!r}: {str(e).splitlines()[0]}") from e
    c = _crs(text)
    if c.is_geographic or not c.is_projected:
        kind = "geographic (degrees)" if c.is_geographic else "not projected"
        raise ValueError(
            f"CRS {text!r} is {kind}; a local frame needs a projected metric CRS, e.g. a UTM zone"
        )
    units = {(a.unit_name or "").lower() for a in c.axis_info[:2]}
    if not units <= {"metre", "meter", "m"}:
        raise ValueError(f"CRS {text!r} has axis units {sorted(units)}; a local frame needs metres")
    return text


def is_projected_metric(crs: Any) -> bool:
    """Whether ``crs`` is a projected CRS with metre axes (see :func:`metric_crs`).

    Examples
    --------
    >>> is_projected_metric("EPSG:3067"), is_projected_metric("EPSG:4326")
    (True, False)
    """
    try:
        metric_crs(crs)
    except ValueError:
        return False
    return True


def local_frame(
    points_or_bbox: ArrayLike,
    crs: Any = None,
    *,
    origin: ArrayLike | None = None,
    source_crs: Any = WGS84,
) -> Frame:
    """Choose the local metric frame for data.

    Parameters
    ----------
    points_or_bbox : (4,) or (n, 2) float
        The data's bounding box ``(xmin, ymin, xmax, ymax)`` or points, in ``source_crs``.
    crs : str or pyproj.CRS, optional
        The world CRS (projected, metres): an EPSG code or a custom PROJ frame such as
        :func:`tmerc_crs`. By default ``source_crs`` itself when it is projected,
        metric and true to scale at the data (within :data:`SCALE_TOLERANCE`; Web
        Mercator is not), else the UTM zone of the data's centre (:func:`utm_crs`).
    origin : (2,) or (3,) float, optional
        World coordinates of the local origin. Default: the data's bounding box centre
        in the world CRS, rounded to whole metres, z = 0.
    source_crs : str or pyproj.CRS
        CRS of the input coordinates (default WGS84 lon/lat).

    Returns
    -------
    Frame

    Raises
    ------
    ValueError
        If ``crs`` is geographic or not metric, or there are no finite coordinates.

    Examples
    --------
    >>> f = local_frame([[24.9, 60.1], [25.0, 60.2]])
    >>> f.crs, f.origin.tolist()
    ('EPSG:32635', [386182.0, 6669884.0, 0.0])
    >>> g = local_frame([[24.9, 60.1], [25.0, 60.2]], "EPSG:3067")  # Finland's TM35FIN
    >>> g.crs, g.origin.tolist()
    ('EPSG:3067', [386182.0, 6669884.0, 0.0])
    >>> np.round(g.to_local([24.95], [60.15]), 0).tolist()
    [[4.0, -1.0]]
    >>> local_frame([380000, 6670000, 390000, 6680000], source_crs="EPSG:3067").crs
    'EPSG:3067'
    """
    src = crs_string(source_crs)
    bb = _bbox(points_or_bbox)
    if crs is not None:
        dst = metric_crs(crs)
    else:
        if _crs(src).is_geographic:
            clon, clat = (bb[0] + bb[2]) / 2, (bb[1] + bb[3]) / 2
        else:
            lo, la = transformer(src, WGS84).transform(
                np.array([bb[0], bb[2], bb[0], bb[2]]), np.array([bb[1], bb[1], bb[3], bb[3]])
            )
            clon, clat = (np.min(lo) + np.max(lo)) / 2, (np.min(la) + np.max(la)) / 2
        dst = src if _true_scale(src, clon, clat) else utm_crs(clon, clat)
    if origin is not None:
        return Frame(dst, _origin3(origin), src)
    if dst == src:
        cx, cy = (bb[0] + bb[2]) / 2, (bb[1] + bb[3]) / 2
    else:
        # Densified box corners and edge midpoints, then the centre of their extent.
        xs = np.linspace(bb[0], bb[2], 5)
        ys = np.linspace(bb[1], bb[3], 5)
        gx, gy = np.meshgrid(xs, ys)
        px, py = transformer(src, dst).transform(gx.ravel(), gy.ravel())
        cx, cy = (np.min(px) + np.max(px)) / 2, (np.min(py) + np.max(py)) / 2
    if not (np.isfinite(cx) and np.isfinite(cy)):
        raise ValueError(f"cannot place a local frame in {dst}: the data is outside its area")
    return Frame(dst, np.array([np.round(cx), np.round(cy), 0.0]), src)


#: How far from 1 a source CRS's point scale may be for it to become the world frame.
SCALE_TOLERANCE = 0.005


def _true_scale(crs: str, lon: float, lat: float) -> bool:
    """Whether ``crs`` is projected, metric, and true to scale within
    :data:`SCALE_TOLERANCE` at (lon, lat) (Web Mercator is not: 2.0 at 60 N)."""
    if not is_projected_metric(crs):
        return False
    try:
        f = pyproj.Proj(_crs(crs)).get_factors(lon, lat)
    except (pyproj.exceptions.ProjError, pyproj.exceptions.CRSError):
        return False
    scales = np.array([f.meridional_scale, f.parallel_scale], dtype=np.float64)
    return bool(np.isfinite(scales).all() and np.abs(scales - 1.0).max() <= SCALE_TOLERANCE)


def _origin3(origin: ArrayLike) -> NDArray[np.float64]:
    o = np.asarray(origin, dtype=np.float64).ravel()
    if o.shape not in ((2,), (3,)) or not np.isfinite(o).all():
        raise ValueError(f"origin must be 2 or 3 finite numbers, not {origin!r}")
    return np.concatenate([o, np.zeros(3 - len(o))])
