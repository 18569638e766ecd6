"""The default city recipe: buildings from their OSM tags, roofs, materials, roads, blocks.

A recipe is an ordinary Python file with a function ``recipe(shapes, city)``: it gets the
imported shapes (faces labelled ``Kind=Building/BuildingPart/Road/Block`` with every OSM
tag) and a :class:`pgcad.city.City` to register what it builds, and uses the same
operations as any pgcad script. Copy this file to start your own
(``pgcad city INPUT -o OUT --recipe my_recipe.py``).
"""

from __future__ import annotations

import numpy as np

import pgcad
from pgcad import (
    F,
    FaceExtrusion,
    MaterialApplication,
    PerShape,
    Projection,
    ShapeList,
    ShapeType,
    StreetContext,
    TextureMapping,
    Transform,
    Transformation,
)
from pgcad._arrays import missing_mask
from pgcad.city.recipe import City
from pgcad.io.osm.semantics import BuildingParameters, building_parameters
from pgcad.labels import values_codes
from pgcad.textures import material

#: Wall material by OSM ``building:material`` (else by building type, else plaster).
WALL_MATERIALS = {
    "brick": "brick",
    "concrete": "concrete",
    "glass": "glass",
    "stone": "concrete",
    "plaster": "plaster",
    "wood": "plaster",
    "metal": "concrete",
}
ROOF_MATERIALS = {
    "roof_tiles": "roof_tiles",
    "tile": "roof_tiles",
    "glass": "glass",
    "metal": "concrete",
    "concrete": "concrete",
}
BRICK_TYPES = {"church", "cathedral", "school", "university", "public", "civic"}
#: Roof shape when ``roof:shape`` is not tagged, by ``building`` type (else flat).
DEFAULT_ROOFS = {
    "house": "gabled",
    "detached": "gabled",
    "semidetached_house": "gabled",
    "farm": "gabled",
    "cabin": "gabled",
    "hut": "gabled",
    "barn": "gabled",
    "shed": "skillion",
    "church": "gabled",
    "chapel": "gabled",
    "terrace": "hipped",
    "bungalow": "hipped",
    "kiosk": "pyramidal",
}


#: How far (m) the recipe looks from one building at another
#: (:func:`~pgcad.city.recipe.building_context`): the roofs' orientation reads the
#: neighbours whose walls lie within :data:`pgcad.roofs.context.SHARED_TOLERANCE`
#: (0.5 m) of a footprint's; 10 m leaves a margin.
BUILDING_CONTEXT = 10.0

#: The names of the recipe's steps, in order (:meth:`pgcad.city.City.plan`).
STEPS = ("footprints", "parameters", "walls", "roofs", "materials", "streets", "surfaces")


def recipe(shapes: ShapeList, city: City) -> None:
    """Build the city from imported shapes (see the module docstring).

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> with pgcad.Model() as m:
    ...     fp = faces_from_polygons([shapely.box(0, 0, 10, 8)], labels=[
    ...         {"Kind": "Building", "Id": "way/1", "building": "house"}])
    ...     city = City(m)
    ...     recipe(fp, city)
    >>> city.group_by, list(city.groups), len(city.timings) == len(city.steps)
    ('BuildingId', ['buildings', 'roofs'], True)
    """
    city.plan(*STEPS, group_by="BuildingId")  # one exported feature per building
    footprints = select_footprints(shapes)
    reserve_room(shapes, footprints)
    city.step("footprints")
    label_parameters(footprints, city)
    city.step("parameters")
    wall_shells = extrude_walls(footprints)
    city.add("buildings", wall_shells)
    city.step("walls")
    roofs = roof_buildings(wall_shells, city)
    city.step("roofs")

    # 5. Materials and texture coordinates: facades by building material or type.
    faces = wall_shells.unfold(ShapeType.FACE)
    sides = faces.labeled(Location="Side")
    for name, group in wall_groups(sides).items():
        MaterialApplication("WallMaterial", group).set_value(material(name)).apply()
    TextureMapping("Facade", sides).set_value(Projection("planar", tile_size=4.0)).apply()
    flat = faces.labeled(Location="Top") | faces.labeled(Location="Bottom")
    MaterialApplication("RoofMaterial", flat).set_value(material("concrete")).apply()
    if len(roofs):
        roof_faces = roofs.unfold(ShapeType.FACE)
        MaterialApplication("RoofMaterial", roof_faces).set_value(material("roof_tiles")).apply()
        TextureMapping("RoofUV", roof_faces).set_value(Projection("planar", tile_size=2.0)).apply()
    city.step("materials")

    # 6. Street context: every wall learns whether it faces a street (Street=Front/Side/Back).
    roads = shapes.labeled(Kind="Road").of_type(ShapeType.FACE)
    if len(roads) and len(sides):
        StreetContext("Street", sides).set_value(roads).apply()
    city.step("streets")

    surfaces(shapes, city)
    city.step("surfaces")


def select_footprints(shapes: ShapeList) -> ShapeList:
    """Step 1: the footprints that make buildings: outlines without parts, and the parts."""
    outlines = shapes.labeled(Kind="Building")
    outlines = outlines.where(~(F.label("HasParts") == True))  # noqa: E712 (an F expression)
    return outlines | shapes.labeled(Kind="BuildingPart")


def reserve_room(shapes: ShapeList, footprints: ShapeList) -> None:
    """Size the model's columns once for about what the recipe adds (a hint, see
    :meth:`pgcad.Model.reserve`): walls (six wire corners per footprint corner, each
    corner a side face), roofs in their place, the roads' copies and every textured
    face's UVs; then no step moves the model's columns as it grows (the room costs no
    memory until it is written)."""
    FACE = int(ShapeType.FACE)
    # the other faces (roads, blocks: copied or textured) without a label lookup: all
    # the imported faces but the footprints (an over-estimate where some are neither)
    c_fp = _corners(footprints)
    c_other = max(_corners(shapes) - c_fp, 0)
    n_fp = int(np.count_nonzero(footprints.types == FACE))
    n_other = max(int(np.count_nonzero(shapes.types == FACE)) - n_fp, 0)
    shapes.model.reserve(
        corners=(6 * c_fp + c_other) * 6 // 5,
        faces=(c_fp + 2 * n_fp + n_other) * 6 // 5,
        shells=n_fp * 6 // 5,
    )


def _corners(shapes: ShapeList) -> int:
    """The number of ring corners of the faces among ``shapes``."""
    m = shapes.model
    faces = shapes.indices[shapes.types == int(ShapeType.FACE)]
    woff, voff = m.f_woff.view(), m.w_voff.view()
    wires = m.f_w.view()[woff[faces]]  # outer rings (holes: a few more corners, no matter)
    return int((voff[wires + 1] - voff[wires]).sum())


def label_parameters(footprints: ShapeList, city: City) -> BuildingParameters:
    """Step 2: parse the Simple-3D-Buildings tags of every footprint at once and label
    the footprints with ``BuildingId``, ``WallHeight``, ``RoofHeight``, ``RoofShape``,
    ``MinHeight``; returns the parsed parameters."""
    p = building_parameters(footprints, report=city.report)
    tags = footprints.label_values_many(["roof:shape", "Id"])
    tagged = np.asarray(tags["roof:shape"], dtype=object)
    # the default roof by building type, looked up once per distinct type
    codes, btypes = values_codes(
        footprints.model.labels, footprints.types, footprints.indices, ["building"]
    )["building"]
    defaults = np.empty(len(btypes) + 1, dtype=object)
    # (a type that is not a string has no default roof of its own)
    defaults[:-1] = [DEFAULT_ROOFS.get(b, "flat") if isinstance(b, str) else "flat" for b in btypes]
    defaults[-1] = "flat"  # (code -1: no building type)
    default = defaults[codes]
    # (an untagged roof: None, or NaN where no footprint of this model has the tag at all)
    untagged = missing_mask(tagged) | (p.roof_shape == None)  # noqa: E711
    roof = np.where(untagged, default, p.roof_shape)
    roof_h = np.where(
        (roof != "flat") & (p.roof_height <= 0), np.minimum(3.0, 0.4 * p.height), p.roof_height
    )
    wall_h = np.maximum(p.height - p.min_height - roof_h, 0.5)
    footprints.add_label(
        {
            "BuildingId": np.array(tags["Id"], dtype=object),
            "WallHeight": wall_h,
            "RoofHeight": p.roof_height,
            "RoofShape": roof,
            "MinHeight": p.min_height,
        }
    )
    return p


def extrude_walls(footprints: ShapeList) -> ShapeList:
    """Step 3: lift parts that start above ground, extrude to ``WallHeight``; the closed
    wall shells."""
    lifted = footprints.where(F.label("MinHeight") > 0)
    # one translation matrix per part, (n, 4, 4): Transform.translation((0, 0, h)) each
    lift = np.tile(np.eye(4), (len(lifted), 1, 1))
    lift[:, 2, 3] = np.asarray(lifted.label_values("MinHeight"), dtype=float)
    raised = Transformation("Lift", lifted).set_value(PerShape(lift)).apply()
    bases = (footprints - lifted) + raised
    walls = FaceExtrusion("Walls", bases).set_value(F.label("WallHeight")).apply()
    return walls.of_type(ShapeType.SHELL)


def roof_buildings(wall_shells: ShapeList, city: City) -> ShapeList:
    """Step 4: roofs on the top faces from ``RoofShape`` (flat roofs keep the top face);
    each roof is fused with its walls into one closed shell where both fit exactly (the
    ``buildings`` group is updated). Returns the roof shells."""
    tops = wall_shells.unfold(ShapeType.FACE).labeled(Operation="Walls", Location="Top")
    roofs = city.roofs(tops)
    if len(roofs):
        city.groups["buildings"] = fuse_roofs(wall_shells, roofs)
    return roofs


def surfaces(shapes: ShapeList, city: City) -> None:
    """Step 7: roads and blocks as surfaces (groups ``roads``, ``blocks``), slightly
    above the ground to avoid z-fighting."""
    roads = shapes.labeled(Kind="Road").of_type(ShapeType.FACE)
    blocks = shapes.labeled(Kind="Block").of_type(ShapeType.FACE)
    if len(roads):
        roads = (
            Transformation("RoadLevel", roads)
            .set_value(Transform.translation((0, 0, 0.05)))
            .apply()
        )
        MaterialApplication("RoadMaterial", roads).set_value(material("asphalt")).apply()
        TextureMapping("RoadUV", roads).set_value(Projection("planar", tile_size=6.0)).apply()
        city.add("roads", roads)
    if len(blocks):
        MaterialApplication("BlockMaterial", blocks).set_value(material("grass")).apply()
        TextureMapping("BlockUV", blocks).set_value(Projection("planar", tile_size=8.0)).apply()
        city.add("blocks", blocks)


def fuse_roofs(walls: ShapeList, roofs: ShapeList) -> ShapeList:
    """Walls with their roof fused in (by BuildingId); unfused where the result would leak."""
    pair = building_pairs(walls, roofs)
    ok = pair >= 0
    fused = pgcad.fuse_shells(walls[pair[ok]], roofs[ok], tag="Building")
    closed = pgcad.geometry.shells_closed(fused.model, fused.indices)
    replaced = walls[pair[ok][closed]]
    return (walls - replaced) + fused[closed] + roofs[ok][~closed] + roofs[~ok]


def building_pairs(walls: ShapeList, roofs: ShapeList) -> np.ndarray:
    """``(len(roofs),) int64``: per roof, the position among ``walls`` of the last wall
    with its ``BuildingId`` (a roof without one: the last wall without one), -1 where
    there is none; the ids read as codes when they are all strings (else the values)."""
    both = walls + roofs
    codes, ids = values_codes(both.model.labels, both.types, both.indices, ["BuildingId"])[
        "BuildingId"
    ]
    if not all(isinstance(v, str) for v in ids):  # numbers: NaN (absent) matches nothing
        position = {b: i for i, b in enumerate(walls.label_values("BuildingId").tolist())}
        got = [position.get(b, -1) for b in roofs.label_values("BuildingId").tolist()]
        return np.array(got, dtype=np.int64)
    # strings: codes (absent: 0) name equal ids; the last wall of each code
    code = codes + 1
    wc, rc = code[: len(walls)], code[len(walls) :]
    last = np.full(len(ids) + 1, -1, dtype=np.int64)
    u, first_rev = np.unique(wc[::-1], return_index=True)
    last[u] = len(wc) - 1 - first_rev
    return last[rc]


def wall_materials(building: np.ndarray, tagged: np.ndarray) -> np.ndarray:
    """``(n,)`` object: the facade material of each wall, from its ``building:material``
    tag (when known), else ``brick`` for the building types in ``BRICK_TYPES``, else
    ``plaster`` (two dict lookups a wall, no object-array comparisons)."""
    by_type = dict.fromkeys(BRICK_TYPES, "brick")
    out = np.empty(len(building), dtype=object)
    try:
        out[:] = [
            WALL_MATERIALS.get(t) or by_type.get(b, "plaster")
            for b, t in zip(building.tolist(), tagged.tolist(), strict=True)
        ]
    except TypeError:  # a value that cannot be a key: elementwise comparisons instead
        out[:] = "plaster"
        for t in BRICK_TYPES:
            out[np.equal(building, t)] = "brick"
        for tag, name in WALL_MATERIALS.items():
            out[np.equal(tagged, tag)] = name
    return out


def wall_groups(sides: ShapeList) -> dict[str, ShapeList]:
    """The walls by facade material, :func:`wall_materials` of their ``building`` and
    ``building:material`` tags: ``groups_by(sides, wall_materials(...))``, the materials
    decided once per distinct pair of tags (the tags read as codes, no value per wall)."""
    tags = values_codes(
        sides.model.labels, sides.types, sides.indices, ["building", "building:material"]
    )
    (cb, vb), (ct, vt) = tags["building"], tags["building:material"]
    # absent (-1) as value 0, the distinct values after it
    bvals = np.empty(len(vb) + 1, dtype=object)
    bvals[1:] = vb
    tvals = np.empty(len(vt) + 1, dtype=object)
    tvals[1:] = vt
    width = len(vt) + 1
    pair, first, inv = np.unique(
        (cb + 1) * width + (ct + 1), return_index=True, return_inverse=True
    )
    kinds = wall_materials(bvals[pair // width], tvals[pair % width]).tolist()
    # the materials in order of first appearance over the walls
    firsts: dict[str, int] = {}
    for k, f in zip(kinds, first.tolist(), strict=True):
        firsts[k] = min(firsts.get(k, f), f)
    names = sorted(firsts, key=firsts.__getitem__)
    code_of = {k: j for j, k in enumerate(names)}
    wall_code = np.array([code_of[k] for k in kinds], dtype=np.int64)[inv.reshape(-1)]
    return {k: sides[np.flatnonzero(wall_code == j)] for j, k in enumerate(names)}


def groups_by(shapes: ShapeList, keys: np.ndarray) -> dict[str, ShapeList]:
    """The shapes grouped by their key (as a string), in order of first appearance."""
    values = keys.tolist()
    try:
        firsts = dict.fromkeys(values)  # distinct keys, in order of first appearance
    except TypeError:
        firsts = {}
    names = [str(k) for k in firsts]
    if not firsts or len(set(names)) != len(names):
        u, first, inv = np.unique(keys.astype(str), return_index=True, return_inverse=True)
        inv = inv.reshape(-1)
        return {str(u[j]): shapes[np.flatnonzero(inv == j)] for j in np.argsort(first).tolist()}
    code = dict(zip(firsts, range(len(names)), strict=True))
    codes = np.fromiter(map(code.__getitem__, values), np.int64, len(values))
    return {name: shapes[np.flatnonzero(codes == j)] for j, name in enumerate(names)}
