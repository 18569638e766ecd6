"""Model.transaction rolls back everything a failed operation wrote."""

from __future__ import annotations

import numpy as np
import pytest

import pgcad
from pgcad import Material, ShapeType
from pgcad.build import faces_from_rings

from .conftest import ring_wire


def _label_counts(snap) -> dict:
    """The label store's counts, types without labels left out."""
    return {
        "batches": {t: n for t, n in snap.batches.items() if n},
        "rows": {t: n for t, n in snap.rows.items() if n},
        "keys": snap.keys,
    }


def _state(m: pgcad.Model) -> dict:
    return {
        "counts": [m.count(t) for t in ShapeType],
        "columns": {name: c.view().copy() for name, c in vars(m).items() if hasattr(c, "view")},
        "materials": list(m.materials),
        "material_ids": {t: c.view().copy() for t, c in m._material_ids.items()},
        "labels": _label_counts(m.labels.snapshot()),
        "edges": dict(m.edge_lookup),
        "meta": set(m.meta) - {"_spatial"},
        "crs": m.crs,
        "origin": m.origin.copy(),
    }


def _same(a: dict, b: dict) -> None:
    assert a["counts"] == b["counts"]
    assert a["columns"].keys() == b["columns"].keys()
    for name in a["columns"]:
        np.testing.assert_array_equal(a["columns"][name], b["columns"][name], err_msg=name)
    assert a["materials"] == b["materials"]
    assert a["material_ids"].keys() == b["material_ids"].keys()
    for t in a["material_ids"]:
        np.testing.assert_array_equal(a["material_ids"][t], b["material_ids"][t])
    assert a["labels"] == b["labels"]
    assert a["edges"] == b["edges"]
    assert a["meta"] == b["meta"]
    assert a["crs"] == b["crs"]
    np.testing.assert_array_equal(a["origin"], b["origin"])


def test_failed_operation_leaves_no_trace(model):
    f = pgcad.Face(ring_wire([[0, 0], [4, 0], [4, 3], [0, 3]]))
    f.add_label(Kind="footprint")
    f.material = Material("brick")
    f.neighbors(1.0, ShapeType.FACE)  # builds a spatial index
    before = _state(model)
    with pytest.raises(RuntimeError, match="boom"), model.transaction():
        out = pgcad.FaceExtrusion("E", [f]).set_value(3.0).apply()
        out.add_label(Extra=1)
        f.material = Material("glass")  # rewrites an existing row
        out.unfold(ShapeType.FACE).first.material = Material("wood")
        model.material_ids(int(ShapeType.VERTEX))  # a new material id column
        model.uv_start.writable()[f.index] = 0  # rewrites a UV start in place
        pgcad.Face(ring_wire([[10, 0], [14, 0], [14, 3]]))  # interactive edges
        model.meta["import_report"] = {"x": 1}
        model.crs, model.origin = "EPSG:3067", np.array([1.0, 2.0, 3.0])
        raise RuntimeError("boom")
    _same(before, _state(model))
    assert f.material == Material("brick")
    assert [dict(lab) for lab in f.labels] == [{"Kind": "footprint"}]
    assert "_spatial" not in model.meta  # rebuilt on demand, over the surviving shapes
    assert len(f.neighbors(1.0, ShapeType.FACE)) == 0
    # the model keeps working: the edge lookup holds no stale edge
    g = pgcad.Face(ring_wire([[10, 0], [14, 0], [14, 3]]))
    assert g.area == pytest.approx(6.0) and len(g.edges) == 3


def test_failed_bulk_build_rolls_back(model):
    faces_from_rings(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), [3], [1])
    before = _state(model)
    with pytest.raises(ValueError, match="labels for"):
        faces_from_rings(
            np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), [3], [1], labels=[{}, {}]
        )
    _same(before, _state(model))


def test_nested_transactions(model):
    pgcad.Vertex(0, 0, 0)
    with model.transaction():
        pgcad.Vertex(1, 0, 0)
        with pytest.raises(KeyError), model.transaction():
            pgcad.Vertex(2, 0, 0)
            model.materials.append(Material("x"))
            raise KeyError("inner")
        assert model.count(ShapeType.VERTEX) == 2 and model.materials == []
    assert model.count(ShapeType.VERTEX) == 2


def test_rewrites_rolled_back_through_nested_marks(model):
    """Rewritable columns are marked, not copied: rows rewritten before, inside and
    after a nested transaction all come back, and a transaction that rewrites nothing
    copies nothing."""
    f = pgcad.Face(ring_wire([[0, 0], [4, 0], [4, 3], [0, 3]]))
    f.material = Material("brick")
    FACE = int(ShapeType.FACE)
    with model.transaction():  # rewrites nothing: the marks hold no copy
        pgcad.Vertex(9, 9, 9)
        assert all(mark[1] is None for mark in model.uv_start._guards)
    assert model.uv_start._guards == [] and model._material_ids[FACE]._guards == []
    before = _state(model)
    with pytest.raises(RuntimeError), model.transaction():
        pgcad.FaceExtrusion("E", [f]).set_value(2.0).apply()
        with pytest.raises(KeyError), model.transaction():
            model.uv_start.writable()[f.index] = 5
            raise KeyError("inner")
        assert model.uv_start.view()[f.index] == -1
        f.material = Material("glass")
        model.uv_start.writable()[f.index] = 7
        raise RuntimeError("outer")
    _same(before, _state(model))
    assert f.material == Material("brick") and model.uv_start.view()[f.index] == -1
    assert model.uv_start._guards == []


def test_no_dead_cache_attributes():
    m = pgcad.Model()
    assert not hasattr(m, "_cache") and not hasattr(m, "_generation")
