"""``orientation="auto"`` against real LoD2 roofs: the shared Den Haag subset.

Each building part's footprint (its ``GroundSurface``) gets the roof pgcad builds (the
data's roof type, eave and ridge heights) with ``orientation="auto"`` and with the
default; both are compared with the part's real ``RoofSurface`` faces by the normalised
RMSE of roof heights sampled on a 0.25 m grid inside the footprint (z of the real roof vs
z of pgcad's at the same xy, divided by the ridge-eave height). ``-s`` prints the figures.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import Roof, RoofConstruction, ShapeType
from pgcad.build import faces_from_polygons
from pgcad.spatial import geometries

DH = Path("/work/shared/data/cityjson/DH_01_subs.city.json")
#: AdV / CityGML roof type codes: the gabled ones (1030 Satteldach).
GABLED = {"1030": "gabled"}


def surface_z(m: pgcad.Model, faces: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """``(n,)`` the highest of the (non-vertical, planar) ``faces`` above each plan point
    ``pts (n, 2)`` (nan where none covers it)."""
    nrm = m.f_normal.view()[faces]
    keep = np.abs(nrm[:, 2]) > 1e-6
    faces, nrm = faces[keep], nrm[keep]
    cen = m.f_centroid.view()[faces]
    plan = geometries(m, int(ShapeType.FACE), faces)
    tree = shapely.STRtree(plan)
    pi, fi = tree.query(shapely.points(pts), predicate="intersects")
    d = pts[pi] - cen[fi, :2]
    z = cen[fi, 2] - (nrm[fi, 0] * d[:, 0] + nrm[fi, 1] * d[:, 1]) / nrm[fi, 2]
    out = np.full(len(pts), -np.inf)
    np.maximum.at(out, pi, z)
    return np.where(np.isfinite(out), out, np.nan)


def grid_inside(poly: shapely.Polygon, step: float = 0.25) -> np.ndarray:
    """Plan points ``(n, 2)`` on a grid inside ``poly`` shrunk by 0.1 m."""
    inner = poly.buffer(-0.1)
    x0, y0, x1, y1 = inner.bounds
    gx, gy = np.meshgrid(np.arange(x0, x1, step) + step / 2, np.arange(y0, y1, step) + step / 2)
    p = np.column_stack([gx.ravel(), gy.ravel()])
    return p[shapely.contains_xy(inner, p[:, 0], p[:, 1])]


def parts():
    """Per part with a roof type: id, roof type, footprint polygon, ground z, eave and
    ridge z, and the real roof's heights on the footprint's grid points."""
    shapes = pgcad.io.read(DH)
    m = shapes.model
    out = []
    for solid in shapes:
        lab = solid.labels[-1]
        faces = solid.faces
        sem = faces.label_values("SemanticType")
        ground = [f for f, t in zip(faces, sem, strict=True) if t == "GroundSurface"]
        roof = faces.indices[sem == "RoofSurface"]
        if len(ground) != 1 or not len(roof) or lab.get("roofType") is None:
            continue
        ring = np.array([v.position for v in ground[0].outer.vertices])
        poly = shapely.Polygon(ring[:, :2])
        poly = shapely.geometry.polygon.orient(poly, 1.0)
        gz = float(ring[:, 2].mean())
        eave = gz + float(lab["RelativeEavesHeight"])
        ridge = gz + float(lab["RelativeRidgeHeight"])
        pts = grid_inside(poly)
        out.append(
            {
                "id": lab["CityObjectId"],
                "type": str(lab["roofType"]),
                "poly": poly,
                "eave": eave,
                "ridge": ridge,
                "pts": pts,
                "real": surface_z(m, roof, pts),
            }
        )
    return out


def pgcad_z(ps: list[dict], orientation: str | None) -> list[np.ndarray]:
    """The heights of pgcad's roofs on every part's grid points: all parts are footprints
    (``Kind=BuildingPart``) at their eave height, the gabled ones get a gabled roof."""
    m = pgcad.Model()
    tops = faces_from_polygons(
        [p["poly"] for p in ps],
        [p["eave"] for p in ps],
        model=m,
        labels={"Kind": "BuildingPart"},
    )
    gab = np.array([p["type"] in GABLED for p in ps])
    values = [
        Roof(GABLED[p["type"]], height=p["ridge"] - p["eave"], orientation=orientation)
        for p in ps
        if p["type"] in GABLED
    ]
    op = RoofConstruction("R", tops[np.flatnonzero(gab)])
    shells = op.set_value(pgcad.PerShape(values)).apply().of_type(ShapeType.SHELL)
    res: list[np.ndarray] = [np.full(len(p["pts"]), np.nan) for p in ps]
    for i, s in zip(np.flatnonzero(gab).tolist(), shells, strict=True):
        f = s.faces
        part = f.label_values("RoofPart")
        roof = f.indices[np.isin(part.astype(str), ["Slope", "Flat"])]
        res[i] = surface_z(m, roof, ps[i]["pts"])
    return res


def nrmse(z: np.ndarray, real: np.ndarray, span: float) -> float:
    ok = np.isfinite(z) & np.isfinite(real)
    return float(np.sqrt(np.mean((z[ok] - real[ok]) ** 2)) / span)


@pytest.mark.skipif(not DH.exists(), reason=f"the shared Den Haag subset {DH} is absent")
def test_auto_orientation_matches_den_haag_roofs_better():
    ps = parts()
    gab = [i for i, p in enumerate(ps) if p["type"] in GABLED]
    assert len(gab) >= 2, "the subset has gabled parts"
    auto, default = pgcad_z(ps, "auto"), pgcad_z(ps, None)
    rows = []
    for i in gab:
        p = ps[i]
        span = p["ridge"] - p["eave"]
        assert np.isfinite(p["real"]).mean() > 0.95  # the real roof covers the footprint
        mid = np.full(len(p["pts"]), p["eave"] + span / 2)
        rows.append(
            (
                p["id"],
                nrmse(auto[i], p["real"], span),
                nrmse(default[i], p["real"], span),
                nrmse(mid, p["real"], span),
            )
        )
    a, d, f = (np.array([r[k] for r in rows]) for k in (1, 2, 3))
    print("\nDen Haag gabled parts: nRMSE of roof heights (auto / default / flat at mid-height)")
    for r in rows:
        print(f"  {r[0]}: {r[1]:.3f} / {r[2]:.3f} / {r[3]:.3f}")
    print(f"  median: {np.median(a):.3f} / {np.median(d):.3f} / {np.median(f):.3f}")
    assert (a <= d + 1e-9).all()
    assert np.median(a) < np.median(d)
    assert np.median(a) < np.median(f)
