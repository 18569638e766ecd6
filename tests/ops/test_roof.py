"""RoofConstruction over the Helsinki extract, the nasty-case corpus and random footprints.

For every kind: every roof is a closed shell with positive volume and planar faces,
extrusion + roof fuse into a closed shell with additive volume, and the only statuses
are documented fallbacks (counted, see ``ALLOWED``).
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import shapely
import shapely.affinity

import pgcad
from pgcad import FaceExtrusion, ShapeType
from pgcad.build import faces_from_polygons
from pgcad.geometry import face_corners, shell_volumes
from pgcad.geometry import shells_closed as kernel_shells_closed
from pgcad.ops.fuse import fuse_shells
from pgcad.ops.roof import KINDS, Roof, RoofConstruction, gable_edges, skeleton_available
from pgcad.testing import lshape, tshape, ushape

CORPUS = Path(__file__).resolve().parents[1] / "corpus" / "roofs"
DATA = Path(pgcad.__file__).resolve().parent / "data" / "helsinki_center.osm.pbf"
SHARED = Path(__file__).resolve().parents[3] / "shared" / "data" / "osm" / "helsinki_center.osm.pbf"

needs_skeleton = pytest.mark.skipif(
    not skeleton_available(), reason="pgcad._core.skeleton_batch missing"
)
SKELETON_KINDS = {
    "gabled",
    "half-hipped",
    "hipped",
    "gambrel",
    "mansard",
    "dome",
    "onion",
    "round",
    "pyramidal",
    "saltbox",
}

#: Documented statuses per kind (see pgcad.ops.roof): anything else is a failure.
ALLOWED = {
    "NoGableEnd",  # gabled family: no wing end found -> the family's hipped member
    "NotStarShaped",  # pyramidal -> hipped
    "HasHole",  # pyramidal -> hipped
    "Perturbed",  # skeleton solved after a tiny perturbation (same kind)
    "OverhangDropped",  # mitred overhang self-intersects
    "MergedCorners",  # consecutive corners closer than the weld radius, merged
}

#: ``Invalid``: the result did not validate, the next simpler kind was used (documented);
#: bounded per kind (fraction of the corpus; currently 0).
MAX_INVALID: dict[str, float] = {}
MAX_INVALID_DEFAULT = 0.002


def corpus_polygons() -> dict[str, shapely.Polygon]:
    out = {}
    for p in sorted(CORPUS.glob("*.json")):
        d = json.loads(p.read_text())
        rings = d["rings"]
        out[d["name"]] = shapely.Polygon(rings[0], rings[1:])
    return out


def random_footprints(n: int = 1000, seed: int = 12345) -> list[shapely.Polygon]:
    """Random rectilinear unions, L, T and U shapes, randomly scaled, rotated, moved."""
    rng = np.random.default_rng(seed)
    polys: list[shapely.Polygon] = []
    while len(polys) < n:
        kind = rng.integers(4)
        if kind == 0:
            ring = lshape(*rng.uniform([6, 6, 2, 2], [30, 30, 5, 5]))
        elif kind == 1:
            w, h = rng.uniform(8, 30), rng.uniform(8, 25)
            ring = tshape(w, h, rng.uniform(2, w * 0.6), rng.uniform(2, h * 0.6))
        elif kind == 2:
            w, h = rng.uniform(9, 30), rng.uniform(8, 25)
            ring = ushape(w, h, rng.uniform(2, w * 0.3), rng.uniform(2, h * 0.6))
        else:
            k = rng.integers(1, 5)
            x0 = rng.integers(0, 6, k) * 3.0
            y0 = rng.integers(0, 6, k) * 3.0
            boxes = [
                shapely.box(x, y, x + rng.integers(1, 5) * 3.0, y + rng.integers(1, 5) * 3.0)
                for x, y in zip(x0, y0, strict=True)
            ]
            u = shapely.unary_union(boxes)
            if u.geom_type != "Polygon":
                continue
            poly = shapely.simplify(u, 0.0)
        if kind != 3:
            poly = shapely.Polygon(ring)
        a = rng.uniform(0, 2 * np.pi)
        c, s = np.cos(a), np.sin(a)
        poly = shapely.affinity.affine_transform(poly, [c, -s, s, c, *rng.uniform(-500, 500, 2)])
        if poly.is_valid:
            polys.append(poly)
    return polys


def osm_polygons() -> list[shapely.Polygon]:
    path = DATA if DATA.exists() else SHARED
    if not path.exists():
        return []
    import pgcad.io.osm as osm

    m = pgcad.Model()
    faces = osm.read(path, kinds=["building"], model=m).of_type(ShapeType.FACE)
    verts, L, ring_face, _ = face_corners(m, faces.indices)
    pos = m.pos.view()[verts][:, :2]
    starts = np.cumsum(L) - L
    rings_of: dict[int, list[np.ndarray]] = {}
    for r, (s0, n) in enumerate(zip(starts, L, strict=True)):
        rings_of.setdefault(int(ring_face[r]), []).append(pos[s0 : s0 + n])
    return [shapely.Polygon(rs[0], rs[1:]) for _, rs in sorted(rings_of.items())]


@pytest.fixture(scope="module")
def city():
    """One model: every footprint extruded by 6 m; returns (model, bodies, tops, names)."""
    named = {k: v for k, v in corpus_polygons().items() if k != "far_from_origin"}
    polys = list(named.values()) + osm_polygons() + random_footprints()
    names = list(named) + ["osm"] * (len(polys) - len(named) - 1000) + ["random"] * 1000
    m = pgcad.Model()
    faces = faces_from_polygons(polys, model=m)
    bodies = FaceExtrusion("Body", faces).set_value(6.0).apply().of_type(ShapeType.SHELL)
    tops = bodies.unfold(ShapeType.FACE).labeled(Location="Top")
    assert len(tops) == len(polys)
    return m, bodies, tops, np.array(names)


def shells_closed(m, shells_idx: np.ndarray) -> np.ndarray:
    """:func:`pgcad.geometry.shells_closed` (same quantization, same rule: every edge,
    matched by end positions, used exactly twice) with 1-D integer keys: much faster on
    10^5+ faces."""
    from pgcad._arrays import csr_gather
    from pgcad.geometry import ring_next

    faces, owner = csr_gather(m.s_foff.view(), m.s_f.view(), shells_idx)
    verts, L, ring_face, _ = face_corners(m, faces)
    pts = m.pos.view()[verts]
    scale = max(float(np.abs(pts).max()), 1.0)
    q = np.round(pts / (scale * 1e-9)).astype(np.int64)
    order = np.lexsort((q[:, 2], q[:, 1], q[:, 0]))
    new = np.ones(len(q), dtype=bool)
    new[1:] = (q[order][1:] != q[order][:-1]).any(axis=1)
    ids = np.empty(len(q), dtype=np.int64)
    ids[order] = np.cumsum(new) - 1
    a, b = ids, ids[ring_next(L)]
    shell = owner[np.repeat(ring_face, L)]
    n = int(ids.max()) + 1
    key = (shell * n + np.minimum(a, b)) * n + np.maximum(a, b)
    uk, cnt = np.unique(key[a != b], return_counts=True)
    bad = np.zeros(len(shells_idx), dtype=bool)
    bad[uk[cnt != 2] // (n * n)] = True
    return ~bad


def test_fast_closedness_matches_the_kernel():
    m = pgcad.Model()
    faces = faces_from_polygons([shapely.box(0, 0, 2, 1), shapely.box(5, 0, 6, 3)], model=m)
    bodies = FaceExtrusion("E", faces).set_value(1.0).apply().of_type(ShapeType.SHELL)
    open_shell = pgcad.Shell(list(bodies[0].faces)[:-1])
    idx = np.array([*bodies.indices, open_shell.index])
    assert (
        shells_closed(m, idx).tolist()
        == kernel_shells_closed(m, idx).tolist()
        == [True, True, False]
    )


def _planarity(m, shells) -> float:
    """Largest distance of a face corner from its face's plane, relative to the size."""
    faces = shells.unfold(ShapeType.FACE)
    verts, L, ring_face, _ = face_corners(m, faces.indices)
    corner_face = np.repeat(ring_face, L)
    p = m.pos.view()[verts]
    n = m.f_normal.view()[faces.indices][corner_face]
    c = m.f_centroid.view()[faces.indices][corner_face]
    dev = np.abs(np.einsum("ij,ij->i", p - c, n))
    # faces of ~zero area (collinear slivers) are planar trivially, their normal is noise
    tiny = m.f_area.view()[faces.indices][corner_face] < 1e-9
    return float(dev[~tiny].max())


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_over_the_corpus(city, kind):
    if kind in SKELETON_KINDS and not skeleton_available():
        pytest.skip("pgcad._core.skeleton_batch missing")
    m, bodies, tops, names = city
    out = RoofConstruction("Roofs", tops).set_value(Roof(kind)).apply()
    roofs = out.of_type(ShapeType.SHELL)
    assert len(roofs) == len(tops)
    closed = shells_closed(m, roofs.indices)
    vol = shell_volumes(m, roofs.indices)
    bad = np.flatnonzero(~closed | (vol <= 0))
    assert len(bad) == 0, f"{kind}: not closed / no volume: {Counter(names[bad])}"
    assert _planarity(m, roofs) < 1e-6
    fused = fuse_shells(bodies, roofs)
    fclosed = shells_closed(m, fused.indices)
    assert fclosed.all(), f"{kind}: fused not closed: {Counter(names[~fclosed])}"
    fvol = shell_volumes(m, fused.indices)
    bvol = shell_volumes(m, bodies.indices)
    np.testing.assert_allclose(fvol, bvol + vol, rtol=1e-9, atol=1e-9)
    # one face fewer on each side: the top and the roof's bottom were dropped
    nf = np.diff(m.s_foff.view())
    assert (nf[fused.indices] == nf[bodies.indices] + nf[roofs.indices] - 2).all()
    status = np.array([str(s) for s in roofs.label_values("RoofStatus")], dtype=object)
    counts = Counter(s for s in status if s not in ("None", "nan"))
    unexpected = {s: c for s, c in counts.items() if s not in ALLOWED | {"Invalid"}}
    assert not unexpected, f"{kind}: undocumented fallbacks {unexpected}"
    assert counts["Invalid"] <= MAX_INVALID.get(kind, MAX_INVALID_DEFAULT) * len(roofs), counts
    kinds = roofs.label_values("RoofKind")
    assert set(kinds.tolist()) == {kind}
    print(f"\n{kind}: {len(roofs)} roofs, statuses {dict(counts)}")


@needs_skeleton
def test_mixed_kinds_and_overhangs_in_one_operation(city):
    """Per-face kinds (fallbacks re-queue footprints out of order) and overhangs."""
    m, _bodies, tops, _names = city
    rng = np.random.default_rng(3)
    kinds = rng.choice(KINDS, len(tops))
    over = np.where(rng.random(len(tops)) < 0.3, 0.4, 0.0)
    value = {
        int(f): Roof(str(k), overhang=float(o))
        for f, k, o in zip(tops.indices, kinds, over, strict=True)
    }
    roofs = (
        RoofConstruction("Mixed", tops)
        .set_value(lambda f: value[f.index])
        .apply()
        .of_type(ShapeType.SHELL)
    )
    assert roofs.label_values("RoofKind").tolist() == kinds.tolist()
    assert shells_closed(m, roofs.indices).all()
    assert (shell_volumes(m, roofs.indices) > 0).all()
    status = Counter(str(s) for s in roofs.label_values("RoofStatus"))
    assert set(status) <= ALLOWED | {"None", "Invalid"}, status
    assert status["Invalid"] <= 0.002 * len(roofs)


@needs_skeleton
@pytest.mark.parametrize("kind", KINDS)
def test_far_from_origin(kind):
    ring = json.loads((CORPUS / "far_from_origin.json").read_text())["rings"][0]
    sh = _one(ring, kind)
    assert sh.is_closed and sh.volume > 0
    # the kernel merges points closer than 1e-9 of the coordinates (~7 mm here), so fine
    # profile bands may collapse: a documented fallback, still closed
    assert sh.labels[-1]["RoofStatus"] in (None, "Perturbed", "NotStarShaped", "Invalid")


def _one(ring, kind, **kw):
    with pgcad.Model():
        f = pgcad.Face(pgcad.Wire([pgcad.Vertex(x, y) for x, y in ring], closed=True))
        out = RoofConstruction("R", [f]).set_value(Roof(kind, **kw)).apply()
        return out.of_type(ShapeType.SHELL).first


RECT = np.array([[0, 0], [8, 0], [8, 4], [0, 4]], float)


@needs_skeleton
def test_gabled_rectangle_volume_and_labels():
    sh = _one(RECT, "gabled", pitch=45)
    assert sh.is_closed
    assert sh.volume == pytest.approx(0.5 * 4 * 2 * 8)
    faces = sh.faces
    assert len(faces.labeled(RoofPart="Gable")) == 2
    assert len(faces.labeled(RoofPart="Slope")) == 2
    assert len(faces.labeled(Location="Bottom")) == 1
    # the gables are on the short sides (SideIndex 1 and 3)
    assert sorted(faces.labeled(RoofPart="Gable").label_values("SideIndex").tolist()) == [1, 3]
    e = sh.edges
    assert len(e.labeled(RoofEdge="Ridge")) == 1
    assert len(e.labeled(RoofEdge="Eave")) == 2
    assert len(e.labeled(RoofEdge="Rake")) == 6
    assert all(lab["Operation"] == "R" for s in [sh, *faces, *e] for lab in s.labels[-1:])
    ridge = e.labeled(RoofEdge="Ridge").first
    assert ridge.vertices.positions[:, 2] == pytest.approx([2.0, 2.0])


@needs_skeleton
def test_orientation_and_direction_choose_the_gables():
    across = _one(RECT, "gabled", orientation="across").faces.labeled(RoofPart="Gable")
    assert sorted(across.label_values("SideIndex").tolist()) == [0, 2]
    # slopes facing east/west: the ridge runs north-south, gables on the long (x) sides
    d = _one(RECT, "gabled", direction=90).faces.labeled(RoofPart="Gable")
    assert sorted(d.label_values("SideIndex").tolist()) == [0, 2]


@needs_skeleton
def test_hipped_rectangle():
    sh = _one(RECT, "hipped", height=2.0)
    # hipped 8 x 4 of height 2: prism 4 long minus nothing = (8 - 4) * 4 * 2 / 2 + pyramid
    assert sh.volume == pytest.approx(4 * 4 * 2 / 2 + 4 * 4 * 2 / 3)
    assert len(sh.edges.labeled(RoofEdge="Hip")) == 4
    assert len(sh.edges.labeled(RoofEdge="Ridge")) == 1


def test_pyramid_and_flat_and_skillion():
    sq = np.array([[0, 0], [6, 0], [6, 6], [0, 6]], float)
    assert _one(sq, "pyramidal", height=3).volume == pytest.approx(36.0)
    assert _one(sq, "flat", height=0.5).volume == pytest.approx(18.0)
    sk = _one(RECT, "skillion", height=2.0)
    # across the longest side: a wedge 8 long, 4 deep, 2 high
    assert sk.volume == pytest.approx(8 * 4 * 2 / 2)
    assert len(sk.faces.labeled(RoofPart="Wall")) == 3
    # downhill towards the east
    sk = _one(RECT, "skillion", height=2.0, direction=90)
    top = sk.faces.labeled(RoofPart="Slope").first
    assert top.normal[0] > 0


@needs_skeleton
def test_lshape_gets_cross_gables_and_a_valley():
    sh = _one(lshape(), "gabled")
    assert sh.is_closed
    g = sh.faces.labeled(RoofPart="Gable")
    assert sorted(g.label_values("SideIndex").tolist()) == [1, 4]
    assert len(sh.edges.labeled(RoofEdge="Valley")) == 1
    assert sh.labels[-1]["RoofStatus"] is None


def test_gable_rule_on_shapes():
    def gables(ring, holes=()):
        rings = [np.asarray(ring, float), *[np.asarray(h, float) for h in holes]]
        return (
            gable_edges(np.vstack(rings), np.array([len(r) for r in rings]), np.array([len(rings)]))
            .nonzero()[0]
            .tolist()
        )

    assert gables(tshape()) == [0, 3, 5]
    assert gables(ushape()) == [2, 6]
    plus = json.loads((CORPUS / "plus.json").read_text())["rings"][0]
    assert gables(plus) == [0, 3, 6, 9]
    court = json.loads((CORPUS / "courtyard.json").read_text())["rings"]
    assert gables(court[0], court[1:]) == []
    circle = json.loads((CORPUS / "circle_200.json").read_text())["rings"][0]
    assert gables(circle) == []


@needs_skeleton
@pytest.mark.parametrize("kind", ["hipped", "gabled", "flat", "dome"])
def test_overhang_gives_a_larger_closed_roof(kind):
    base = _one(RECT, kind, height=2.0)
    over = _one(RECT, kind, height=2.0, overhang=0.5)
    assert over.is_closed and over.volume > base.volume
    bottom = over.faces.labeled(Location="Bottom").first
    assert bottom.area == pytest.approx(9 * 5)


@needs_skeleton
def test_labels_are_inherited_and_side_indices_match_the_walls():
    with pgcad.Model():
        f = pgcad.Face(pgcad.Wire([pgcad.Vertex(x, y) for x, y in lshape()], closed=True))
        f.add_label({"Kind": "Building", "Id": "way/1"})
        body = FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(ShapeType.SHELL)
        top = body.unfold(ShapeType.FACE).labeled(Location="Top")
        roof = RoofConstruction("R", top).set_value("hipped").apply().of_type(ShapeType.SHELL).first
        assert roof.labels.exists(Kind="Building", Id="way/1")
        assert all(fc.labels.exists(Id="way/1") for fc in roof.faces)
        assert set(roof.faces.label_values("Location").tolist()) == {"Roof", "Bottom"}
        slopes = roof.faces.labeled(RoofPart="Slope")
        walls = body.unfold(ShapeType.FACE).labeled(Location="Side")
        for s in slopes:
            w = walls.labeled(SideIndex=s.labels.get("SideIndex")).first
            # the slope stands on the wall's top edge
            assert abs(np.dot(w.normal[:2], s.normal[:2]) - np.linalg.norm(s.normal[:2])) < 1e-9


def test_values_callables_strings_and_errors():
    with pgcad.Model():
        fs = [
            pgcad.Face(pgcad.Wire([pgcad.Vertex(x + 20 * i, y) for x, y in RECT], closed=True))
            for i in range(3)
        ]
        op = RoofConstruction("R", fs).set_value(
            lambda f: "flat" if f.centroid[0] < 10 else Roof("skillion", pitch=20)
        )
        roofs = op.apply().of_type(ShapeType.SHELL)
        assert roofs.label_values("RoofKind").tolist() == ["flat", "skillion", "skillion"]
    with pgcad.Model():
        fs = [
            pgcad.Face(pgcad.Wire([pgcad.Vertex(x + 20 * i, y) for x, y in RECT], closed=True))
            for i in range(2)
        ]
        fs[0].add_label({"roof:shape": "skillion"})
        op = RoofConstruction("R", fs).set_value(pgcad.F.label("roof:shape"))
        roofs = op.apply().of_type(ShapeType.SHELL)
        assert roofs.label_values("RoofKind").tolist() == ["skillion", "flat"]
    with pytest.raises(ValueError):
        Roof("igloo")
    with pytest.raises(ValueError):
        Roof("gabled", pitch=95)


@needs_skeleton
def test_shapes_every_kind_rect_and_l(kind=None):
    for kind in KINDS:
        for ring in (RECT, lshape()):
            sh = _one(ring, kind)
            assert sh.is_closed and sh.volume > 0, kind


@needs_skeleton
def test_pysfcgal_comparison():  # pragma: no cover - dev only, pysfcgal is GPL and optional
    """The hipped roof's interior edges have the length of SFCGAL's straight skeleton."""
    sfcgal = pytest.importorskip("pysfcgal.sfcgal")
    rings = [
        RECT,
        lshape(),
        tshape(),
        ushape(),
        np.asarray(json.loads((CORPUS / "plus.json").read_text())["rings"][0]),
    ]
    for ring in rings:
        poly = sfcgal.Polygon([tuple(map(float, p)) for p in ring])
        sk = getattr(poly, "straight_skeleton", None)
        if sk is None:
            pytest.skip("this pysfcgal has no straight_skeleton")
        skel = sk()
        wkt = skel.to_wkt(10) if hasattr(skel, "to_wkt") else skel.wkt
        ref = shapely.from_wkt(wkt)
        sh = _one(ring, "hipped")
        e = sh.edges.labeled(Location="Roof")
        ev = sh.model.ev.view()[e.indices]
        p = sh.model.pos.view()[ev][:, :, :2]
        ours = float(np.linalg.norm(p[:, 1] - p[:, 0], axis=1).sum())
        assert ours == pytest.approx(ref.length, rel=1e-6)
