"""Operations that use spatial awareness: ConnectNeighbors and StreetContext."""

from __future__ import annotations

from typing import Any

import numpy as np

from pgcad.errors import PgcadError
from pgcad.labels.codes import values_codes
from pgcad.labels.columns import CodedColumn, column_from_array
from pgcad.ops.base import ConstantValue, Operation
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType
from pgcad.spatial import geometries, nearest_face_in_plan, nearest_in_plan, pairs_within

__all__ = ["ConnectNeighbors", "StreetContext"]


class ConnectNeighbors(Operation):
    """Connect every selected vertex with each selected vertex within a distance.

    The value is the distance (constant). Creates one labelled edge per pair
    (``Operation=<tag>``, ``Distance``); returns the vertices, then the edges.

    Examples
    --------
    >>> import pgcad
    >>> vs = [pgcad.Vertex(x, 0) for x in range(4)]
    >>> out = ConnectNeighbors("Link", vs).set_value(1.5).apply()
    >>> len(out.of_type(pgcad.ShapeType.EDGE)), out.last.labels[0]["Distance"]
    (3, 1.0)
    """

    acts_on = (ShapeType.VERTEX,)

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        if not isinstance(values, ConstantValue):
            raise PgcadError("ConnectNeighbors needs one constant distance")
        m = selected.model
        i, j = pairs_within(selected, float(values.value))
        a, b = selected.indices[i], selected.indices[j]
        pos = m.pos.view()
        d = np.linalg.norm(pos[a] - pos[b], axis=1)
        e0 = m.add_edges(np.stack([a, b], axis=1))
        m.labels.add_batch(int(ShapeType.EDGE), range(e0, e0 + len(a)), self.label(Distance=d))
        return ShapeList.of_type_range(m, int(ShapeType.EDGE), e0, e0 + len(a))


class StreetContext(Operation):
    """Label walls or footprint edges with the street they face (CityEngine's ``street.front``).

    The value is the road network: a ShapeList of road centre lines (wires, edges) or road
    surfaces (faces). For each selected *vertical* face (a wall), its outward normal and
    centroid are used; for each selected *horizontal* face (a footprint), each outer-ring
    edge is labelled instead (outward normal from the ring's orientation). Labels:
    ``Street`` = ``Front`` (facing the nearest road within ``max_front_distance``, i.e. the
    angle between the outward normal and the direction to the road < 60 degrees), ``Back``
    (facing away, > 120 degrees) or ``Side``; ``StreetDistance`` (metres, in plan);
    ``StreetName`` when the road has a ``name`` label; ``Street=Away`` when no road lies
    within ``max_distance`` (150 m). Returns the input shapes.

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> with pgcad.Model():
    ...     fp = faces_from_polygons([shapely.box(0, 0, 10, 10)])
    ...     road = pgcad.Wire([pgcad.Vertex(-50, -5), pgcad.Vertex(50, -5)])
    ...     _ = StreetContext("Street", fp).set_value(pgcad.ShapeList([road])).apply()
    ...     labels = [e.labels.get("Street") for e in fp.first.outer.edges]
    >>> labels
    ['Side', 'Back', 'Side', 'Front']
    """

    acts_on = (ShapeType.FACE,)
    returns_originals = True
    max_front_distance = 60.0
    #: Roads farther than this are not looked for (``Street=Away``); it keeps queries fast.
    max_distance = 150.0

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        if not isinstance(values, ConstantValue) or not isinstance(values.value, ShapeList):
            raise PgcadError("StreetContext needs a ShapeList of roads as its value")
        roads: ShapeList = values.value
        m = selected.model
        if not len(roads):
            return ShapeList.from_arrays(m, np.zeros(0, np.int8), np.zeros(0, np.int64))
        road_geoms = None  # (road faces not vertical: their rings are read directly)
        if not _plan_faces(roads):
            road_geoms = np.concatenate(
                [
                    geometries(roads.model, int(t), roads.indices[roads.types == t])
                    for t in np.unique(roads.types)
                ]
            )
        road_order = np.concatenate(
            [np.flatnonzero(roads.types == t) for t in np.unique(roads.types)]
        )
        normals = np.take(m.f_normal.view(), selected.indices, axis=0)  # (a fast row gather)
        vertical = np.abs(normals[:, 2]) < 0.3
        # Walls: one sample per face.
        walls = selected.indices[vertical]
        mid = [np.take(m.f_centroid.view(), walls, axis=0)[:, :2]]
        out_n = [np.compress(vertical, normals, axis=0)[:, :2]]
        owners = [(ShapeType.FACE, walls)]
        # Footprints: one sample per outer-ring edge.
        flat = selected.indices[~vertical]
        if len(flat):
            outer = m.f_w.view()[m.f_woff.view()[flat]]
            from pgcad._arrays import csr_gather

            edges, owner = csr_gather(m.w_eoff.view(), m.w_e.view(), outer)
            verts, _ = csr_gather(m.w_voff.view(), m.w_v.view(), outer)
            pos = m.pos.view()
            nxt = np.arange(1, len(verts) + 1)
            ends = np.searchsorted(owner, np.arange(len(outer)), side="right")
            starts = np.searchsorted(owner, np.arange(len(outer)))
            nxt[ends - 1] = starts
            a, b = pos[verts, :2], pos[verts[nxt], :2]
            d = b - a
            up = np.sign(normals[~vertical][owner, 2])[:, None]
            n2 = np.stack([d[:, 1], -d[:, 0]], axis=1) * up
            n2 /= np.maximum(np.linalg.norm(n2, axis=1, keepdims=True), 1e-300)
            mid.append((a + b) / 2)
            out_n.append(n2)
            owners.append((ShapeType.EDGE, edges))
        # one index over the road boundaries for every sample
        found = _nearest_road(roads, road_geoms, np.concatenate(mid), self.max_distance)
        cuts = np.cumsum([len(p) for p in mid])[:-1]
        parts = zip(*(np.split(f, cuts) for f in found), strict=True)
        name_codes = _name_codes(roads)  # (per road: its name's code, the names)
        for (t, owner_idx), p, n2, (road_of, dist_full, closest) in zip(
            owners, mid, out_n, parts, strict=True
        ):
            if not len(owner_idx):
                continue
            vec = np.where(road_of[:, None] >= 0, closest - p, 0.0)
            nv = np.linalg.norm(vec, axis=1)
            with np.errstate(invalid="ignore", divide="ignore"):
                cos = np.where(nv > 1e-9, np.einsum("ij,ij->i", vec, n2) / nv, 1.0)
            # codes into _STREET_KINDS: Front, Away, Back, Side
            kind = np.where(
                (cos > 0.5) & (dist_full <= self.max_front_distance),
                0,
                np.where(road_of < 0, 1, np.where(cos < -0.5, 2, 3)),
            )
            valid = road_of >= 0
            sorted_owners = len(owner_idx) < 2 or bool((owner_idx[1:] > owner_idx[:-1]).all())
            if name_codes is not None and sorted_owners:
                # the columns made from codes: no object array of a value per sample
                code, distinct = name_codes
                street_code = np.full(len(p), -1, dtype=np.int64)
                street_code[valid] = code[road_order[road_of[valid]]]
                cols = {
                    "Operation": column_from_array(self.tag, len(p)),
                    "Street": CodedColumn.from_string_codes(kind, _STREET_KINDS),
                    "StreetDistance": column_from_array(dist_full, len(p)),
                }
                if (street_code >= 0).any():  # None where the road has no name: absent
                    cols["StreetName"] = CodedColumn.from_string_codes(street_code, distinct)
                m.labels.add_columns(int(t), owner_idx, cols)
                continue
            street = np.empty(len(p), dtype=object)
            street[:] = None
            names = roads.label_values("name")
            street[valid] = names[road_order[road_of[valid]]]
            kinds = np.array(_STREET_KINDS, dtype=object)[kind]
            per_value: dict[str, Any] = self.label(Street=kinds, StreetDistance=dist_full)
            gap = [v is None or (isinstance(v, float) and v != v) for v in street.tolist()]
            if not all(gap):  # (a name of any type; NaN: a number column's gap)
                street[gap] = None
                per_value["StreetName"] = street  # None where the road has no name: absent
            m.labels.add_batch(int(t), owner_idx, per_value)
        return ShapeList.from_arrays(m, np.zeros(0, np.int8), np.zeros(0, np.int64))


#: The values of the ``Street`` label, in the order of their codes.
_STREET_KINDS = ["Front", "Away", "Back", "Side"]


def _name_codes(roads: ShapeList) -> tuple[np.ndarray, list[str]] | None:
    """``(codes (n,) int64, distinct)`` of the roads' ``name`` labels (-1: no name), read
    as codes (no object array of the names), or None when a name is not a string."""
    codes, names = values_codes(roads.model.labels, roads.types, roads.indices, ["name"])["name"]
    strings = [v for v in names if isinstance(v, str)]
    return (codes, strings) if len(strings) == len(names) else None


def _plan_faces(roads: ShapeList) -> bool:
    """Whether the roads are all faces, none vertical (their plan polygons are their rings)."""
    if not len(roads) or (roads.types != int(ShapeType.FACE)).any():
        return False
    nz = roads.model.f_normal.view()[roads.indices, 2]
    return bool((np.abs(nz) >= 1e-9).all())


def _nearest_road(
    roads: ShapeList, geoms: np.ndarray | None, points: np.ndarray, max_distance: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`~pgcad.spatial.nearest_in_plan` of the roads' plan geometries (``geoms``), or
    of the roads' faces' rings directly when ``geoms`` is None (the same answers)."""
    if geoms is None:
        return nearest_face_in_plan(roads.model, roads.indices, points, max_distance)
    return nearest_in_plan(geoms, points, max_distance)
