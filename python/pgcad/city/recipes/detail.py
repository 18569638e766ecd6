"""The LoD3 city recipe: the default massing plus facades (``pgcad city ... --lod 3``).

On top of the default recipe's footprints, parameters, walls and roofs
(:mod:`pgcad.city.recipes.default`), every building gets

1. street context (``Street=Front/Side/Back`` on its walls) and shared walls
   (:class:`~pgcad.SharedWalls`: ``Wall="Shared"`` pieces stay blank; of the walls of
   buildings drawn inside one another that lie on one plane facing the same way, only
   the highest ranked building's shows and gets openings (:func:`building_rank`: the
   taller walls' top, then the larger footprint, then the smaller id); the others'
   ``Wall="Coincident"`` pieces stay blank, pushed back behind its recesses
   (:func:`recess_coincident`));
2. materials from ``building:material`` / ``roof:material`` tinted by
   ``building:colour`` / ``roof:colour`` (CSS names, ``#rgb``, ``#rrggbb``, ``rgb()``),
   set before the facade so that its pieces inherit them;
3. one :class:`~pgcad.Facade` pass over its exposed walls: ``building:levels`` storeys
   (else height / 3 m) over a ground floor 1.25 times as tall (``roof:levels`` go into
   the roof), window tiles (``Repeat([Floating(1), 1.2, Floating(1)])``), a shop-window
   row on the ground floor of ``shop=*`` / ``amenity=*`` buildings, one door on the
   widest street-front wall reaching the ground (none on lifted parts), windows and the
   door recessed (the building stays one
   closed shell: its volume is the mass volume minus the recesses); each wall stays
   one face with its windows as holes (``Facade(holes=True)``);
4. a window-frame :class:`~pgcad.Insert` on each window, glass, wooden doors and
   texture coordinates;
5. CityJSON semantics: ``SemanticType`` = ``WallSurface`` (walls, reveals),
   ``RoofSurface``, ``GroundSurface``, ``Window`` and ``Door`` (the recess backs).

Each step is one function; the grammar operations run once per step over all
buildings, so each step rebuilds every touched shell once (the facade, the costly part,
is one bulk operation; the same rule with the generic ``Split`` / ``Opening`` chain is
in ``benchmarks/grammar.py``).
"""

from __future__ import annotations

import dataclasses
import functools
import re
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad import (
    F,
    Facade,
    FacadeLayout,
    Insert,
    MaterialApplication,
    Projection,
    ShapeList,
    ShapeType,
    SharedWalls,
    StreetContext,
    TextureMapping,
)
from pgcad._arrays import factorize_strings, missing_mask
from pgcad.assets import window_frame
from pgcad.city.recipe import City
from pgcad.city.recipes.coincident import push_back, recess_fits
from pgcad.city.recipes.default import (
    ROOF_MATERIALS,
    extrude_walls,
    label_parameters,
    roof_buildings,
    select_footprints,
    surfaces,
    wall_materials,
)
from pgcad.colors import parse_color
from pgcad.geometry import face_corners, ring_next
from pgcad.io.osm.semantics import BuildingParameters
from pgcad.labels.columns import CodedColumn, const_column
from pgcad.material import Material
from pgcad.textures import TILE_SIZE, material

T = ShapeType

#: How far (m) the recipe looks from one building at another
#: (:func:`~pgcad.city.recipe.building_context`): shared and coincident walls within
#: :data:`SHARED_TOLERANCE`, the roofs' neighbours within 0.5 m; 10 m leaves a margin.
BUILDING_CONTEXT = 10.0

#: The names of the recipe's steps, in order (:meth:`pgcad.city.City.plan`).
STEPS = (
    "footprints", "parameters", "walls", "roofs", "streets", "shared walls", "materials",
    "facade", "frames", "textures", "surfaces",
)  # fmt: skip

#: Facade sizes in metres: window tile, window, sill, door, shop window, recess depths.
WINDOW_WIDTH = 1.2
WINDOW_HEIGHT = 1.4
SILL = 0.9
TILE_MARGIN = 1.0
DOOR_WIDTH = 1.2
DOOR_HEIGHT = 2.2
SHOP_WIDTH = 3.0
SHOP_SILL = 0.4
WINDOW_DEPTH = 0.2
DOOR_DEPTH = 0.3
GROUND_FACTOR = 1.25
SHARED_TOLERANCE = 0.3
#: Coincident pieces are pushed this far back (behind the deepest opening of the wall
#: that shows, whose plane may lie up to the tolerance behind), inside a frame this wide.
COINCIDENT_DEPTH = SHARED_TOLERANCE + DOOR_DEPTH + 0.1
COINCIDENT_FRAME = 0.05
#: Walls shorter (along x) than this get no tiles.
MIN_WALL = TILE_MARGIN + WINDOW_WIDTH


def recipe(shapes: ShapeList, city: City) -> None:
    """Build a detailed (LoD3) city from imported shapes (see the module docstring).

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> with pgcad.Model() as m:
    ...     fp = faces_from_polygons([shapely.box(0, 0, 10, 8)], labels=[{"Kind": "Building",
    ...         "Id": "way/1", "building": "yes", "building:levels": "3"}])
    ...     city = City(m)
    ...     recipe(fp, city)
    ...     house = city.groups["buildings"].first
    ...     windows = house.faces.labeled(SemanticType="Window")
    >>> house.is_closed, len(windows), len(city.timings) == len(city.steps)
    (True, 30, True)
    """
    city.plan(*STEPS, group_by="BuildingId")
    footprints = select_footprints(shapes)
    city.step("footprints")
    p = label_parameters(footprints, city)
    label_floors(footprints, p)
    rank = building_rank(footprints)
    reserve_room(footprints)
    city.step("parameters")
    walls = extrude_walls(footprints)
    city.add("buildings", walls)
    city.step("walls")
    roofs = roof_buildings(walls, city)
    city.step("roofs")
    buildings = city.groups["buildings"].of_type(T.SHELL)
    buildings = buildings.where(F.label("BuildingId").exists())
    sides = buildings.unfold(T.FACE).labeled(Location="Side")
    street_context(sides, shapes)
    city.step("streets")
    exposed, hidden, buildings = shared_walls(sides, buildings, rank)
    buildings = recess_coincident(hidden, buildings, footprints)
    city.step("shared walls")
    kinds = apply_materials(buildings, roofs)
    city.step("materials")
    windows, doors, buildings, window_ids = facade(exposed, buildings, footprints)
    city.step("facade")
    frames = frame_windows(windows, window_ids)
    city.step("frames")
    city.groups["buildings"] = newest(city.groups["buildings"], buildings)
    texture(buildings, roofs, windows, doors, kinds)
    if len(frames):
        city.add("frames", frames)
    city.step("textures")
    surfaces(shapes, city)
    city.step("surfaces")


def newest(shells: ShapeList, rebuilt: ShapeList) -> ShapeList:
    """``shells`` with each shell replaced by the rebuilt shell of the same
    ``BuildingId`` (the last one wins); shells without a rebuilt version are kept.

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> fp = faces_from_polygons([shapely.box(0, 0, 2, 2), shapely.box(5, 0, 7, 2)],
    ...                          labels=[{"BuildingId": "a"}, {"BuildingId": "b"}])
    >>> s = pgcad.FaceExtrusion("E", fp).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> newest(s, s[1:]).label_values("BuildingId").tolist()
    ['a', 'b']
    """
    if not len(rebuilt):
        return shells
    old = np.asarray(shells.label_values("BuildingId"), dtype=object)
    new = np.asarray(rebuilt.label_values("BuildingId"), dtype=object)
    replaced = np.isin(old.astype(str), new.astype(str)) & (shells.types == int(T.SHELL))
    ids = new.astype(str)
    last = len(ids) - 1 - np.unique(ids[::-1], return_index=True)[1]
    return shells[np.flatnonzero(~replaced)] + rebuilt[np.sort(last)]


def latest(shapes: ShapeList, **pairs: Any) -> ShapeList:
    """The shapes whose most recent value of every label key equals the given value
    (unlike :meth:`~pgcad.ShapeList.labeled`, an older label of a piece's parent does not
    count).

    Examples
    --------
    >>> import pgcad
    >>> v = pgcad.Vertex(0, 0); v.add_label(Operation="A"); v.add_label(Operation="B")
    >>> len(latest(ShapeList([v]), Operation="A")), len(latest(ShapeList([v]), Operation="B"))
    (0, 1)
    """
    keep = np.ones(len(shapes), dtype=bool)
    for k, v in pairs.items():
        keep &= np.asarray(shapes.label_values(k), dtype=object) == v
    return shapes[np.flatnonzero(keep)]


def label_values(shapes: ShapeList, *keys: str) -> list[NDArray[Any]]:
    """:meth:`~pgcad.ShapeList.label_values` of several keys, in order, the shapes'
    label batches located once (:meth:`pgcad.labels.LabelStore.values_many`).

    Examples
    --------
    >>> import pgcad
    >>> v = pgcad.Vertex(0, 0); v.add_label(Kind="post", Level=2)
    >>> [a.tolist() for a in label_values(ShapeList([v]), "Level", "Kind", "Gone")]
    [[2.0], ['post'], [nan]]
    """
    got = shapes.model.labels.values_many(shapes.types, shapes.indices, keys)
    return [got[k] for k in keys]


def label_floors(footprints: ShapeList, p: BuildingParameters) -> None:
    """Label each footprint with its facade storeys: ``Levels`` (``building:levels``,
    else height / 3 m), ``GroundHeight`` (``GROUND_FACTOR`` times an upper storey),
    ``StoreyHeight``, and ``Shop`` (tagged ``shop=*`` or ``amenity=*``). ``roof:levels``
    are in the roof (its height), not on the walls."""
    wall_h, shops, amenities = label_values(footprints, "WallHeight", "shop", "amenity")
    wall_h = np.asarray(wall_h, dtype=float)
    levels = np.maximum(np.round(np.nan_to_num(p.levels, nan=1.0)), 1.0)
    levels = np.minimum(levels, np.maximum(np.floor(wall_h / 2.2), 1.0))  # >= 2.2 m storeys
    storey = wall_h / (levels + GROUND_FACTOR - 1.0)
    ground = np.where(levels > 1, GROUND_FACTOR * storey, wall_h)
    shop = np.array(
        [isinstance(a, str) or isinstance(b, str) for a, b in zip(
            shops.tolist(), amenities.tolist(), strict=True)],
        dtype=bool,
    )  # fmt: skip
    footprints.add_label(
        {"Levels": levels, "GroundHeight": ground, "StoreyHeight": storey, "Shop": shop}
    )


def building_rank(footprints: ShapeList) -> dict[str, tuple[float, float]]:
    """What ranks each building's walls against another building's walls lying on the
    same plane (a building drawn inside another; :class:`~pgcad.SharedWalls`' ``rank``):
    by ``BuildingId``, the height of its walls' top (``MinHeight + WallHeight``, to the
    mm) then its footprint area (m^2, to 0.01 m^2), functions of the building alone (the
    same in every tile of a tiled run).

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> fp = faces_from_polygons([shapely.box(0, 0, 4, 3)], labels=[{"BuildingId": "a",
    ...                          "MinHeight": 2.0, "WallHeight": 7.5}])
    >>> building_rank(fp)
    {'a': (9.5, 12.0)}
    """
    bids, floor, height = label_values(footprints, "BuildingId", "MinHeight", "WallHeight")
    ids = np.asarray(bids, dtype=object).astype(str)
    base = np.nan_to_num(np.asarray(floor, dtype=float))
    wall_h = np.nan_to_num(np.asarray(height, dtype=float))
    top = np.round(base + wall_h, 3).tolist()
    area = np.round(footprints.areas, 2).tolist()
    return {b: (t, a) for b, t, a in zip(ids.tolist(), top, area, strict=True)}


def reserve_room(footprints: ShapeList) -> None:
    """Reserve the model's columns for the facades and frames about to be made (about a
    window per 9.6 m^2 of wall: a 3.2 m tile of a 3 m storey), so that they fill the
    columns without moving them (:meth:`pgcad.Model.reserve`; room never written costs
    no memory)."""
    if not len(footprints):
        return
    m = footprints.model
    verts, ring_len, ring_face, _rn = face_corners(m, footprints.indices)
    P = m.pos.view()[verts]
    edge = np.linalg.norm(P[ring_next(ring_len)] - P, axis=1)
    perimeter = np.bincount(np.repeat(ring_face, ring_len), weights=edge, minlength=len(footprints))
    height = np.nan_to_num(np.asarray(footprints.label_values("WallHeight"), dtype=float))
    windows = float(np.sum(perimeter * height)) / 9.6
    n = len(footprints)
    # per window: wall pieces, reveals, back and a 16-face frame; per building: walls,
    # roof, the shells rebuilt by each step
    m.reserve(corners=int(110 * windows + 200 * n), faces=int(26 * windows + 60 * n),
              shells=int(2 * windows + 5 * n))  # fmt: skip


def street_context(sides: ShapeList, shapes: ShapeList) -> None:
    """Label the walls ``Street=Front/Side/Back`` from the roads among ``shapes``."""
    roads = shapes.labeled(Kind="Road").of_type(T.FACE)
    if len(roads) and len(sides):
        StreetContext("Street", sides).set_value(roads).apply()


def shared_walls(
    sides: ShapeList, buildings: ShapeList, rank: dict[str, tuple[float, float]] | None = None
) -> tuple[ShapeList, ShapeList, ShapeList]:
    """Split the walls into shared, coincident (lying on a higher ranked building's
    wall, by ``rank``: :func:`building_rank`) and exposed pieces; returns the exposed
    and the coincident walls of the (rebuilt) buildings, and the buildings."""
    if not len(sides):
        return sides, sides, buildings
    op = SharedWalls("Party", sides, by="BuildingId", rank=rank or {})
    out = op.set_value(SHARED_TOLERANCE).apply()
    buildings = newest(buildings, out.of_type(T.SHELL).labeled(Operation="Party"))
    faces = buildings.unfold(T.FACE).labeled(Location="Side")
    wall = np.asarray(faces.label_values("Wall"), dtype=object)
    hidden = wall == "Coincident"
    exposed = faces[np.flatnonzero((wall != "Shared") & ~hidden)]
    return exposed, faces[np.flatnonzero(hidden)], buildings


def recess_coincident(hidden: ShapeList, buildings: ShapeList, footprints: ShapeList) -> ShapeList:
    """Push the rectangular ``Wall="Coincident"`` pieces ``hidden`` (on the plane of a
    higher ranked building's wall, which shows there) ``COINCIDENT_DEPTH`` back into
    their building (:func:`~pgcad.city.recipes.coincident.push_back`), so that they hide
    neither that wall nor its window and door recesses: inside a frame
    ``COINCIDENT_FRAME`` wide at the top and bottom and the depth plus the frame at the
    ends (the recesses of two pieces meeting at a corner stay apart), where the recess
    lies within the building's footprint and meets no other recess. The recess faces
    are walls (``SemanticType=WallSurface``); the buildings stay closed, less the
    recesses' volume. Returns the buildings."""
    if not len(hidden):
        return buildings
    w, h, rect = _rectangular(hidden)
    side = COINCIDENT_DEPTH + COINCIDENT_FRAME
    one_ring = np.bincount(face_corners(hidden.model, hidden.indices)[2], minlength=len(hidden))
    ok = rect & (one_ring == 1) & (w > 2 * side + 0.1) & (h > 2 * COINCIDENT_FRAME + 0.1)
    sel = np.flatnonzero(ok)
    sel = sel[recess_fits(hidden[sel], footprints, COINCIDENT_DEPTH, side)]
    if not len(sel):
        return buildings
    out = push_back(hidden[sel], COINCIDENT_DEPTH, COINCIDENT_FRAME, side, "CoincidentBack")
    return newest(buildings, out)


def _rectangular(faces: ShapeList) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Scope width, height and whether each face fills its scope rectangle."""
    from pgcad.scope import scopes

    if not len(faces):
        z = np.zeros(0)
        return z, z, np.zeros(0, dtype=bool)
    size = scopes(faces)[2]
    w, h = size[:, 0], size[:, 1]
    return w, h, np.abs(faces.areas - w * h) <= 1e-3 * np.maximum(w * h, 1e-9)


def facade(
    walls: ShapeList, buildings: ShapeList, footprints: ShapeList | None = None
) -> tuple[ShapeList, ShapeList, ShapeList, CodedColumn]:
    """Floors, window tiles, shop windows, the door and the recesses of every exposed
    wall in one :class:`~pgcad.Facade` pass (each building rebuilt once): a
    ``GroundHeight`` ground floor then ``StoreyHeight`` storeys (on a wall standing on a
    lower neighbour, its building's storeys: :func:`storey_frame`); a shop-window row on
    the ground floor of ``Shop`` buildings; one door per building on its widest
    street-front wall that stands on the ground (:func:`grounded`, given the
    ``footprints``; else any street-front wall). The backs get
    ``SemanticType=Window/Door``, the reveals ``WallSurface``. Returns the window backs,
    the door backs, the buildings and the window backs' ``BuildingId`` (their walls',
    read once per wall, as a label column of a row per window)."""
    empty = walls[:0]
    if not len(walls):
        return empty, empty, buildings, CodedColumn.from_strings([])
    w, h, rect = _rectangular(walls)
    keys = ("GroundHeight", "StoreyHeight", "Shop", "BuildingId", "Street", "MinHeight",
            "WallHeight")  # fmt: skip
    lv = dict(zip(keys, label_values(walls, *keys), strict=True))
    ground = np.asarray(lv["GroundHeight"], dtype=float)
    storey = np.asarray(lv["StoreyHeight"], dtype=float)
    shop = np.asarray(lv["Shop"], dtype=object) == True  # noqa: E712
    wall_bid = np.asarray(lv["BuildingId"], dtype=object)
    width = np.where(rect & (h >= 2.0), w, 0.0)
    door = _door_walls(walls, width, footprints, wall_bid, lv["Street"], lv["MinHeight"])
    base, span = storey_frame(walls, lv["MinHeight"], lv["WallHeight"])
    layout = FacadeLayout(
        ground=ground, storey=storey, base=base, span=span, window_width=WINDOW_WIDTH,
        window_height=WINDOW_HEIGHT, sill=SILL, margin=TILE_MARGIN, depth=WINDOW_DEPTH,
        door=door, door_width=DOOR_WIDTH, door_height=DOOR_HEIGHT, door_depth=DOOR_DEPTH,
        shop=shop, shop_width=SHOP_WIDTH, shop_sill=SHOP_SILL,
    )  # fmt: skip
    op = Facade("Facade", walls, holes=True).set_value(layout)
    op.apply()
    buildings = newest(buildings, op.rebuilt)
    backs = op.backs
    is_door = np.asarray(backs.label_values("Opening"), dtype=object) == "Door"
    label_strings(backs, "SemanticType", is_door.astype(np.int64), ["Window", "Door"])
    op.reveals.add_label({"SemanticType": "WallSurface"})
    # a back inherits its wall's labels (and gets no BuildingId of its own)
    order = np.argsort(walls.indices)
    at = order[np.searchsorted(walls.indices[order], op.back_walls)]
    win = np.flatnonzero(~is_door)
    wall_code, wall_names = factorize_strings(wall_bid.tolist())
    window_ids = CodedColumn.from_string_codes(wall_code[at[win]], wall_names)
    return backs[win], backs[np.flatnonzero(is_door)], buildings, window_ids


def label_strings(
    shapes: ShapeList, key: str, codes: np.ndarray, strings: list[str], **consts: Any
) -> None:
    """``shapes.add_label({key: strings[codes], **consts})`` (``codes (n,)`` into
    ``strings``, -1 for none) without making the ``n`` strings: the same label column,
    coded from the codes, for more than 64 shapes of one type in index order.

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> fs = faces_from_polygons([shapely.box(i, 0, i + 1, 1) for i in range(70)])
    >>> label_strings(fs, "Kind", np.arange(70) % 2, ["even", "odd"], Op="x")
    >>> fs.label_values("Kind")[:3].tolist(), fs.label_values("Op")[0]
    (['even', 'odd', 'even'], 'x')
    """
    t, idx = shapes.types, shapes.indices
    if len(idx) <= 64 or (t != t[0]).any() or (idx[1:] <= idx[:-1]).any():
        values = np.array([*strings, None], dtype=object)[np.where(codes >= 0, codes, -1)]
        shapes.add_label({key: values, **consts})
        return
    cols: dict[str, Any] = {key: CodedColumn.from_string_codes(codes, strings)}
    cols.update({k: const_column(v) for k, v in consts.items()})
    shapes.model.labels.add_columns(int(t[0]), idx, cols)


def storey_frame(
    walls: ShapeList, min_height: np.ndarray | None = None, wall_height: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """``(base, span)``, ``(n,) float`` each, of :class:`~pgcad.FacadeLayout`: how far
    each wall's bottom lies above its footprint (``MinHeight``), and, where that is more
    than 1 cm (a wall piece above a lower neighbour), the footprint's ``WallHeight``
    that its storeys fill (NaN for the others: their own height), so that the piece's
    windows line up with the rest of its building's. ``min_height``, ``wall_height``:
    the walls' ``MinHeight`` and ``WallHeight`` labels when read already.

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> fp = faces_from_polygons([shapely.box(0, 0, 4, 3)], labels=[{"WallHeight": 9.0}])
    >>> box = pgcad.FaceExtrusion("E", fp).set_value(9.0).apply().of_type(T.SHELL)
    >>> walls = box.unfold(T.FACE).labeled(Location="Side")
    >>> up = pgcad.Split("S", walls[:1], axis="y").set_value([3.0, 6.0]).apply()
    >>> base, span = storey_frame(up.where(pgcad.F.label("SplitIndex").exists()))
    >>> base.tolist(), span.tolist()
    ([0.0, 3.0], [nan, 9.0])
    """
    if not len(walls):
        return np.zeros(0), np.zeros(0)
    if min_height is None or wall_height is None:
        min_height, wall_height = label_values(walls, "MinHeight", "WallHeight")
    floor = np.nan_to_num(np.asarray(min_height, dtype=float))
    base = np.maximum(_lowest(walls.model, walls.indices) - floor, 0.0)
    lifted = base > 0.01
    span = np.asarray(wall_height, dtype=float)
    lifted &= np.isfinite(span)
    return np.where(lifted, base, 0.0), np.where(lifted, span, np.nan)


def grounded(
    walls: ShapeList, footprints: ShapeList, labels: tuple[Any, Any] | None = None
) -> np.ndarray:
    """``(n,) bool``: the walls that reach down to the ground: to their building's
    footprint (``BuildingId``; walls of other buildings never), of a building not
    lifted (``MinHeight`` 0). Not a building part floating on another, nor a wall piece
    above a lower neighbour. ``labels``: the walls' ``BuildingId`` and ``MinHeight``
    when read already.

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> fp = faces_from_polygons([shapely.box(0, 0, 4, 3)], labels=[{"BuildingId": "a"}])
    >>> box = pgcad.FaceExtrusion("E", fp).set_value(6.0).apply().of_type(T.SHELL)
    >>> walls = box.unfold(T.FACE).labeled(Location="Side")
    >>> up = pgcad.Split("S", walls[:1], axis="y").set_value([3.0, 3.0]).apply()
    >>> halves = up.where(pgcad.F.label("SplitIndex").exists())
    >>> grounded(walls[1:] + halves, fp).tolist()  # 3 walls, the lower and upper half
    [True, True, True, True, False]
    """
    m = walls.model
    if not len(walls):
        return np.zeros(0, dtype=bool)
    ids = np.asarray(footprints.label_values("BuildingId"), dtype=object).astype(str)
    base: dict[str, float] = {}
    for b, z in zip(ids.tolist(), _lowest(m, footprints.indices).tolist(), strict=True):
        base[b] = min(z, base.get(b, np.inf))
    bids, min_height = labels if labels is not None else label_values(walls, "BuildingId",
                                                                      "MinHeight")  # fmt: skip
    bid = np.asarray(bids, dtype=object).astype(str)
    floor = np.array([base.get(b, -np.inf) for b in bid.tolist()])
    lifted = np.nan_to_num(np.asarray(min_height, dtype=float)) > 0
    return ~lifted & (_lowest(m, walls.indices) <= floor + 0.01)


def _lowest(model: Any, faces: np.ndarray) -> np.ndarray:
    """``(n,)`` the lowest z of each face's corners."""
    verts, ring_len, ring_face, _rn = face_corners(model, np.asarray(faces, dtype=np.int64))
    out = np.full(len(faces), np.inf)
    np.minimum.at(out, np.repeat(ring_face, ring_len), model.pos.view()[verts, 2])
    return out


def _door_walls(
    walls: ShapeList, width: np.ndarray, footprints: ShapeList | None = None,
    building_ids: np.ndarray | None = None, street: np.ndarray | None = None,
    min_height: np.ndarray | None = None,
) -> np.ndarray:  # fmt: skip
    """``(n,) bool``: the one wall per building that gets the door: the widest
    rectangular street-front wall wide enough for it (and reaching the ground, given
    the ``footprints``); ``building_ids``, ``street``, ``min_height`` the walls'
    ``BuildingId``, ``Street`` and ``MinHeight`` when read already."""
    if building_ids is None:
        building_ids = walls.label_values("BuildingId")
    bid = np.asarray(building_ids, dtype=object).astype(str)
    if street is None:
        street = walls.label_values("Street")
    front = np.asarray(street, dtype=object) == "Front"
    cand = np.flatnonzero(front & (width >= DOOR_WIDTH + 2 * 0.3))
    if footprints is not None and len(cand):
        known = None
        if min_height is not None:
            known = (np.asarray(building_ids, dtype=object)[cand], np.asarray(min_height)[cand])
        cand = cand[grounded(walls[cand], footprints, known)]
    out = np.zeros(len(walls), dtype=bool)
    if len(cand):
        order = cand[np.lexsort((-width[cand], bid[cand]))]
        first = np.unique(bid[order], return_index=True)[1]
        out[order[first]] = True
    return out


def frame_windows(windows: ShapeList, building_ids: CodedColumn | None = None) -> ShapeList:
    """A window-frame :class:`~pgcad.Insert` on every window pane (the back of its
    recess): the seated frame (``window_frame(seated=True)``: 9 faces; its back and
    outer sides would lie on the pane and the reveals of the ``WINDOW_DEPTH`` recess,
    deeper than the 0.1 m frame); the frames carry the pane's ``BuildingId`` (read from
    the panes unless ``building_ids``, a column of a row per pane, gives them)."""
    if not len(windows):
        return windows
    asset = seated_frame()
    op = Insert("Frame", windows, asset)
    frames = op.apply().of_type(T.SHELL)
    per = int(np.count_nonzero(asset.types == int(T.SHELL)))  # shells per copy
    placed = op.placed_on
    if len(frames) == per * len(placed) and np.array_equal(placed, windows.indices):
        pos = np.repeat(np.arange(len(windows)), per)  # copy i on window i: no label read
    else:
        on = np.asarray(frames.label_values("InsertFace"), dtype=np.int64)
        where = {int(f): i for i, f in enumerate(windows.indices.tolist())}
        pos = np.array([where[int(f)] for f in on.tolist()], dtype=np.int64)
    if building_ids is None:
        bid = np.asarray(windows.label_values("BuildingId"), dtype=object)
        frames.add_label({"BuildingId": bid[pos], "SemanticType": "Window"})
    else:
        codes = building_ids.codes.astype(np.int64)[pos]
        names = [str(c) for c in building_ids.cats]
        label_strings(frames, "BuildingId", codes, names, SemanticType="Window")
    return frames


@functools.cache
def seated_frame() -> ShapeList:
    """The frame asset of :func:`frame_windows` (``window_frame(seated=True)``), built
    once per process: :class:`~pgcad.Insert` imports it into each city's model and
    leaves its own model as it is.

    Examples
    --------
    >>> seated_frame() is seated_frame(), len(seated_frame().first.faces)
    (True, 9)
    """
    return window_frame(seated=True)


def tag_colour(values: Any) -> np.ndarray:
    """``(n, 4)`` RGBA of colour tags (CSS names, ``#rgb``, ``#rrggbb``, ``rgb(r, g, b)``);
    NaN rows where untagged or unknown.

    Examples
    --------
    >>> tag_colour(["red", "rgb(0, 128, 255)", None, "nonsense"]).round(2).tolist()[:2]
    [[1.0, 0.0, 0.0, 1.0], [0.0, 0.5, 1.0, 1.0]]
    """
    vals = [v if isinstance(v, str) else None for v in values]
    out = np.full((len(vals), 4), np.nan)
    inv, distinct = factorize_strings(vals)  # a dict lookup per value, no string sort
    if not distinct:
        return out
    table = np.full((len(distinct) + 1, 4), np.nan)  # the last row: untagged
    for i, v in enumerate(distinct):  # once per distinct tag value
        m = re.fullmatch(r"\s*rgba?\(\s*(\d+)\s*,\s*(\d+)\s*,\s*(\d+)\s*(?:,[^)]*)?\)\s*", v)
        try:
            table[i] = (*(min(int(c), 255) / 255 for c in m.groups()), 1.0) if m else parse_color(v)
        except ValueError:
            continue
    return table[inv]


def _tinted(name: str, rgba: np.ndarray) -> Material:
    """The shipped material ``name``, tinted by ``rgba`` (unchanged for a NaN colour)."""
    base = material(name)
    if np.isnan(rgba).any():
        return base
    hexa = "".join(f"{round(255 * c):02x}" for c in rgba[:3])
    return dataclasses.replace(base, name=f"{base.name}-{hexa}", base_color=tuple(rgba))


def _apply(tag: str, faces: ShapeList, names: np.ndarray, colour_tags: Any) -> None:
    """One MaterialApplication per distinct (material, colour tag) of the faces (grouped
    by codes; each distinct colour tag parsed once)."""
    if not len(faces):
        return
    name_code, _names = factorize_strings(names.tolist())
    tags = [v if isinstance(v, str) else None for v in colour_tags]
    colour_code, distinct = factorize_strings(tags)
    rgba = np.vstack([tag_colour(distinct), np.full((1, 4), np.nan)])  # -1: untagged
    key = (name_code + 1) * (len(distinct) + 2) + colour_code + 1
    order = np.argsort(key, kind="stable")
    bounds = np.flatnonzero(np.r_[True, key[order][1:] != key[order][:-1], True])
    for lo, hi in zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True):
        rows = np.sort(order[lo:hi])
        i = int(rows[0])
        mat = _tinted(str(names[i]), rgba[colour_code[i]])
        MaterialApplication(tag, faces[rows]).set_value(mat).apply()


def apply_materials(buildings: ShapeList, roofs: ShapeList) -> tuple[np.ndarray, np.ndarray]:
    """Materials, before the facade (its pieces inherit their wall's): walls by
    ``building:material`` (else type) tinted by ``building:colour``, roofs by
    ``roof:material`` tinted by ``roof:colour`` (flat tops concrete). Returns the
    material ids given to walls and to roofs."""
    faces = buildings.unfold(T.FACE)
    loc, rp = (np.asarray(a, dtype=object) for a in label_values(faces, "Location", "RoofPart"))
    is_roof = (loc == "Roof") | (loc == "Top") | (~missing_mask(rp) & (rp != "Gable"))
    walls = faces[np.flatnonzero(~is_roof & (loc != "Bottom"))]
    kind, mat, colour = label_values(walls, "building", "building:material", "building:colour")
    wall_kind = wall_materials(np.asarray(kind, dtype=object), np.asarray(mat, dtype=object))
    _apply("WallMaterial", walls, wall_kind, colour.tolist())
    tops = faces[np.flatnonzero(is_roof)]
    if len(roofs):
        tops = tops + roofs.unfold(T.FACE)
    tagged, top_loc, roof_colour = label_values(tops, "roof:material", "Location", "roof:colour")
    tagged = np.asarray(tagged, dtype=object)
    default = np.where(np.asarray(top_loc, dtype=object) == "Top", "concrete", "roof_tiles")
    roof_kind = default.astype(object)
    for t, name in ROOF_MATERIALS.items():
        roof_kind[np.equal(tagged, t)] = name
    _apply("RoofMaterial", tops, roof_kind, roof_colour.tolist())
    ids = walls.model.material_ids(int(T.FACE))
    return np.unique(ids[walls.indices]), np.unique(ids[tops.indices])


def texture(
    buildings: ShapeList, roofs: ShapeList, windows: ShapeList, doors: ShapeList,
    kinds: tuple[np.ndarray, np.ndarray],
) -> None:  # fmt: skip
    """After the facade: glass on the windows, wood on the doors, and planar texture
    coordinates on every wall and roof face, told apart by their material ids (``kinds``:
    the wall and the roof material ids of :func:`apply_materials`; a vertical face with
    a material of both is a wall), so no label is read per face."""
    if len(windows):
        MaterialApplication("Glass", windows).set_value(material("glass", textured=False)).apply()
    if len(doors):
        wood = Material("door", base_color=(0.42, 0.26, 0.15, 1.0))
        MaterialApplication("DoorMaterial", doors).set_value(wood).apply()
    faces = buildings.unfold(T.FACE)
    if len(roofs):
        faces = faces + roofs.unfold(T.FACE)
    m = faces.model
    mids = m.material_ids(int(T.FACE))[faces.indices]
    in_wall, in_roof = np.isin(mids, kinds[0]), np.isin(mids, kinds[1])
    vertical = np.abs(m.f_normal.view()[faces.indices, 2]) < 1e-6
    is_wall = in_wall & (~in_roof | vertical)
    walls = faces[np.flatnonzero(is_wall)]
    tops = faces[np.flatnonzero(in_roof & ~is_wall)]
    TextureMapping("Facade", walls).set_value(Projection("planar", tile_size=4.0)).apply()
    TextureMapping("RoofUV", tops).set_value(
        Projection("planar", tile_size=TILE_SIZE.get("roof_tiles", 2.0))
    ).apply()
