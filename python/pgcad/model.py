"""The Model: an append-only arena of columnar arrays holding all topology.

Shapes are handles ``(model, type, index)`` into these arrays; nothing is
stored per shape as a Python object. Sub-shapes are shared by reference: a
face refers to wires, a wire to edges and vertices, by index.

Layout (every ``*_off`` is a CSR offset column starting with 0):

========  ===========================================================
vertices  ``pos`` (n, 3) float64
edges     ``ev`` (n, 2) int64 vertex pairs
wires     ``w_voff``/``w_v`` ordered vertices, ``w_eoff``/``w_e`` ordered
          edges, ``w_closed`` bool
faces     ``f_woff``/``f_w`` wires (outer first), ``f_normal`` (n, 3),
          ``f_area`` (n,), ``f_centroid`` (n, 3)
shells    ``s_foff``/``s_f`` faces
solids    ``so_soff``/``so_s`` shells (outer first)
compounds ``c_off``/``c_t``/``c_i`` member types and indices
========  ===========================================================
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad._arrays import Column
from pgcad.labels import LabelStore
from pgcad.shapetype import ShapeType

if TYPE_CHECKING:
    from pgcad.material import Material

__all__ = ["Model", "current_model"]

_CURRENT: contextvars.ContextVar[Model | None] = contextvars.ContextVar("pgcad_model", default=None)
_DEFAULT: list[Model] = []


def current_model() -> Model:
    """The model that module-level constructors add to.

    Inside ``with Model() as m:`` it is ``m``; elsewhere a default model.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     current_model() is m
    True
    """
    m = _CURRENT.get()
    if m is not None:
        return m
    if not _DEFAULT:
        _DEFAULT.append(Model())
    return _DEFAULT[0]


def _offsets() -> Column:
    c = Column(np.int64)
    c.extend([0])
    return c


class Model:
    """An arena of shapes. Use as a context manager to make it current.

    Attributes
    ----------
    crs : str or None
        The coordinate reference system of real-world coordinates (set by importers).
    origin : (3,) float64
        Real-world coordinates of the local origin: ``world = local + origin``.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     v = pgcad.Vertex(1, 2, 3)
    >>> m.count(pgcad.ShapeType.VERTEX), v.model is m
    (1, True)
    """

    def __init__(self) -> None:
        self.pos = Column(np.float64, 3)
        self.ev = Column(np.int64, 2)
        self.w_voff, self.w_v = _offsets(), Column(np.int64)
        self.w_eoff, self.w_e = _offsets(), Column(np.int64)
        self.w_closed = Column(np.bool_)
        self.f_woff, self.f_w = _offsets(), Column(np.int64)
        self.f_normal = Column(np.float64, 3)
        self.f_area = Column(np.float64)
        self.f_centroid = Column(np.float64, 3)
        self.s_foff, self.s_f = _offsets(), Column(np.int64)
        # Per shell, whether it is watertight, once known (shells never change): 0 not yet
        # known, 1 closed, 2 open. Operations that build closed shells say so.
        self.s_closed = Column(np.int8)
        self.so_soff, self.so_s = _offsets(), Column(np.int64)
        self.c_off, self.c_t, self.c_i = _offsets(), Column(np.int8), Column(np.int64)
        self.labels = LabelStore()
        self.materials: list[Material] = []
        self._material_ids: dict[int, Column] = {}
        # Per face corner UVs: face -> start row in uv_data (-1: none).
        self.uv_start = Column(np.int64)
        self.uv_data = Column(np.float64, 2)
        self.crs: str | None = None
        self.origin = np.zeros(3)
        self.meta: dict[str, Any] = {}
        #: Edges built one at a time, by their sorted vertex pair, so that interactively
        #: built wires share their edges (see :class:`pgcad.Edge`).
        self.edge_lookup: dict[tuple[int, int], int] = {}
        self._token: list[contextvars.Token] = []

    # -- context -----------------------------------------------------------------
    def __enter__(self) -> Model:
        self._token.append(_CURRENT.set(self))
        return self

    def __exit__(self, *exc: object) -> None:
        _CURRENT.reset(self._token.pop())

    def __repr__(self) -> str:
        names = ("vertices", "edges", "wires", "faces", "shells", "solids", "compounds")
        counts = ", ".join(f"{n}={self.count(t)}" for n, t in zip(names, ShapeType, strict=True))
        return f"Model({counts})"

    # -- sizes -------------------------------------------------------------------
    def count(self, shape_type: ShapeType | int) -> int:
        """Number of stored shapes of a type.

        Examples
        --------
        >>> m = Model()
        >>> _ = m.add_vertices(np.zeros((4, 3)))
        >>> m.count(ShapeType.VERTEX), m.count(ShapeType.FACE)
        (4, 0)
        """
        t = int(shape_type)
        if t == 0:
            return len(self.pos)
        if t == 1:
            return len(self.ev)
        if t == 2:
            return len(self.w_closed)
        if t == 3:
            return len(self.f_area)
        if t == 4:
            return len(self.s_foff) - 1
        if t == 5:
            return len(self.so_soff) - 1
        return len(self.c_off) - 1

    def _columns(self) -> list[Column]:
        return [v for v in vars(self).values() if isinstance(v, Column)]

    @contextlib.contextmanager
    def transaction(self) -> Iterator[None]:
        """Roll back everything the block wrote if it raises: nothing half-built stays.

        Restored on failure: every column (topology, geometry, UVs, material ids, both
        the rows appended and the rows rewritten in place), the label store, the
        material table, the interactive edge lookup, the spatial indexes, ``crs``,
        ``origin`` and the keys added to ``meta``.

        Examples
        --------
        >>> import pgcad
        >>> m = pgcad.Model()
        >>> try:
        ...     with m.transaction():
        ...         _ = m.add_vertices([[0.0, 0.0, 0.0]])
        ...         m.materials.append(pgcad.Material("brick"))
        ...         raise RuntimeError("the operation failed")
        ... except RuntimeError:
        ...     pass
        >>> m.count(pgcad.ShapeType.VERTEX), len(m.materials)
        (0, 0)
        """
        snap = self._snapshot()
        try:
            yield
        except BaseException:
            self._rollback(snap)
            raise
        finally:
            for col, mark in snap["guards"]:
                col.release(mark)

    def _snapshot(self) -> dict[str, Any]:
        # the columns rewritten in place: marked, copied only if rewritten (Column.guard)
        rewritable = {"uv_start": self.uv_start.guard()}
        mats = {t: (c, c.guard()) for t, c in self._material_ids.items()}
        guards = [(self.uv_start, rewritable["uv_start"]), *mats.values()]
        return {
            "guards": guards,
            "sizes": [(c, len(c)) for c in self._columns()],
            "labels": self.labels.snapshot(),
            "materials": list(self.materials),
            "material_ids": mats,
            "rewritable": rewritable,
            "edges": len(self.edge_lookup),
            "meta": dict(self.meta),
            "crs": self.crs,
            "origin": self.origin.copy(),
        }

    def _rollback(self, snap: dict[str, Any]) -> None:
        for c, n in snap["sizes"]:
            c.truncate(n)
        self.uv_start.rewind(snap["rewritable"]["uv_start"])
        self.labels.restore(snap["labels"])
        self.materials[:] = snap["materials"]
        self._material_ids = {}
        for t, (col, mark) in snap["material_ids"].items():
            col.rewind(mark)
            self._material_ids[t] = col
        while len(self.edge_lookup) > snap["edges"]:
            self.edge_lookup.popitem()
        self.meta.clear()
        self.meta.update(snap["meta"])
        self.meta.pop("_spatial", None)  # spatial indexes are rebuilt on demand
        self.crs = snap["crs"]
        self.origin = snap["origin"]

    # -- single appends (one shape at a time; callers validate) ---------------------
    def add_vertex(self, x: float, y: float, z: float) -> int:
        """Append one vertex; return its index (a list append, moved to numpy in bulk).

        Examples
        --------
        >>> m = Model()
        >>> m.add_vertex(1.0, 2.0, 3.0), m.add_vertex(4.0, 5.0, 6.0), m.count(ShapeType.VERTEX)
        (0, 1, 2)
        """
        return self.pos.append((x, y, z))

    def add_edge(self, a: int, b: int) -> int:
        """Append one edge between vertices ``a`` and ``b``; return its index.

        Examples
        --------
        >>> m = Model()
        >>> _ = m.add_vertices(np.array([[0.0, 0, 0], [1, 0, 0]]))
        >>> m.add_edge(0, 1), m.count(ShapeType.EDGE)
        (0, 1)
        """
        return self.ev.append((a, b))

    def add_wire(self, verts: list[int], edges: list[int], closed: bool) -> int:
        """Append one wire from its vertex and edge index lists; return its index.

        Examples
        --------
        >>> m = Model()
        >>> _ = m.add_vertices(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0]]))
        >>> _ = m.add_edges(np.array([[0, 1], [1, 2], [2, 0]]))
        >>> m.add_wire([0, 1, 2], [0, 1, 2], closed=True), m.wire_vertices(0)
        (0, [0, 1, 2])
        """
        self.w_voff.append(self.w_voff.last() + len(verts))
        self.w_v.append_many(verts)
        self.w_eoff.append(self.w_eoff.last() + len(edges))
        self.w_e.append_many(edges)
        return self.w_closed.append(bool(closed))

    def add_face(
        self,
        wires: list[int],
        normal: tuple[float, float, float],
        area: float,
        centroid: tuple[float, float, float],
    ) -> int:
        """Append one face (outer wire first) with its geometry; return its index.

        Examples
        --------
        >>> m = Model()
        >>> _ = m.add_vertices(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]))
        >>> _ = m.add_edges(np.array([[0, 1], [1, 2], [2, 0]]))
        >>> w = m.add_wire([0, 1, 2], [0, 1, 2], closed=True)
        >>> m.add_face([w], (0.0, 0.0, 1.0), 0.5, (1 / 3, 1 / 3, 0.0))
        0
        >>> from pgcad.shapelist import ShapeList
        >>> ShapeList.all(m, ShapeType.FACE).areas.tolist()
        [0.5]
        """
        self.f_woff.append(self.f_woff.last() + len(wires))
        self.f_w.append_many(wires)
        self.f_normal.append(normal)
        self.f_centroid.append(centroid)
        self.uv_start.append(-1)
        return self.f_area.append(area)

    def wire_vertices(self, wire: int) -> list[int]:
        """The vertex indices of a wire, in order (a Python list, no numpy call).

        Examples
        --------
        >>> m = Model()
        >>> _ = m.add_vertices(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0]]))
        >>> _ = m.add_edges(np.array([[1, 2], [2, 0], [0, 1]]))
        >>> _ = m.add_wire([1, 2, 0], [0, 1, 2], closed=True)
        >>> m.wire_vertices(0)
        [1, 2, 0]
        """
        a, b = self.w_voff.item(wire), self.w_voff.item(wire + 1)
        return self.w_v.items(a, b)  # type: ignore[no-any-return]

    def positions(self, verts: list[int]) -> list[Any]:
        """The coordinates of a few vertices as ``(x, y, z)`` sequences (no numpy call).

        Examples
        --------
        >>> m = Model()
        >>> _ = m.add_vertices(np.array([[0.0, 0, 0], [1, 2, 3]]))
        >>> [tuple(map(float, p)) for p in m.positions([1, 0])]
        [(1.0, 2.0, 3.0), (0.0, 0.0, 0.0)]
        """
        item = self.pos.item
        return [item(v) for v in verts]

    # -- bulk appends (callers validate) ------------------------------------------
    def reserve(self, corners: int = 0, faces: int = 0, shells: int = 0) -> None:
        """Make room for about ``corners`` more face corners (each a vertex, an edge and
        a wire entry, as the bulk builders make them), ``faces`` more faces (each with a
        wire) and ``shells`` more shells, so that a large operation's output moves none
        of the model's columns. A hint: more shapes than reserved still fit, and the room
        costs no memory until it is written.

        Examples
        --------
        >>> m = Model()
        >>> m.reserve(corners=4000, faces=1000)
        >>> m.add_vertices(np.zeros((4000, 3))), m.count(ShapeType.VERTEX)
        (0, 4000)
        """
        for col, rows in (
            (self.pos, corners), (self.ev, corners), (self.w_v, corners),
            (self.w_e, corners), (self.uv_data, corners), (self.w_voff, faces),
            (self.w_eoff, faces), (self.w_closed, faces), (self.f_woff, faces),
            (self.f_w, faces), (self.f_normal, faces), (self.f_area, faces),
            (self.f_centroid, faces), (self.uv_start, faces), (self.s_foff, shells),
            (self.s_f, faces), (self.s_closed, shells),
        ):  # fmt: skip
            col.reserve(rows)

    def add_vertices(self, pos: NDArray[np.float64]) -> int:
        """Append ``(n, 3)`` positions; return the first new index.

        Examples
        --------
        >>> m = Model()
        >>> m.add_vertices(np.array([[0.0, 0, 0], [1, 0, 0]])), m.add_vertices(np.zeros((3, 3)))
        (0, 2)
        >>> m.count(ShapeType.VERTEX)
        5
        """
        return self.pos.extend(np.asarray(pos, dtype=np.float64).reshape(-1, 3))

    def add_edges(
        self, pairs: NDArray[np.int64], vertex_offset: int = 0, copies: int = 1,
        vertex_step: int = 0,
    ) -> int:  # fmt: skip
        """Append ``(n, 2)`` vertex index pairs (plus ``vertex_offset``: pairs numbered
        from the first vertex of a batch just added); return the first new index.
        ``copies > 1`` appends the pairs that many times, copy ``i`` numbered
        ``i * vertex_step`` further on (the edges of copies of one pattern).

        Examples
        --------
        >>> m = Model()
        >>> _ = m.add_vertices(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0]]))
        >>> m.add_edges(np.array([[0, 1], [1, 2], [2, 0]])), m.count(ShapeType.EDGE)  # (n, 2) int64
        (0, 3)
        >>> m.add_edges(np.array([[0, 1]]), vertex_offset=1), m.ev.view()[-1].tolist()
        (3, [1, 2])
        >>> m.add_edges(np.array([[0, 1]]), copies=2, vertex_step=1), m.ev.view()[-2:].tolist()
        (4, [[0, 1], [1, 2]])
        """
        pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        if copies != 1:
            return self.ev.extend_copies(pairs, copies, vertex_step, vertex_offset)
        return self.ev.extend(pairs, offset=vertex_offset or None)

    def add_wires(
        self,
        vert_lengths: NDArray[np.int64],
        verts: NDArray[np.int64],
        edge_lengths: NDArray[np.int64],
        edges: NDArray[np.int64],
        closed: NDArray[np.bool_] | bool,
        vertex_offset: int = 0,
        edge_offset: int = 0,
        copies: int = 1,
        vertex_step: int = 0,
        edge_step: int = 0,
    ) -> int:
        """Append wires given per-wire vertex and edge counts and flat index lists (plus
        ``vertex_offset`` and ``edge_offset``: indices from the first vertex and edge of
        a batch just added). ``copies > 1`` appends the wires that many times, copy
        ``i``'s indices ``i * vertex_step`` and ``i * edge_step`` further on (the wires of
        copies of one pattern, written without tiling it).

        Examples
        --------
        >>> m = Model()
        >>> _ = m.add_vertices(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]))
        >>> _ = m.add_edges(np.array([[0, 1], [1, 2], [2, 0], [2, 3], [3, 0]]))
        >>> m.add_wires(np.array([3, 3]), np.array([0, 1, 2, 0, 2, 3]),  # two triangles
        ...             np.array([3, 3]), np.array([0, 1, 2, 2, 3, 4]), True)
        0
        >>> m.wire_vertices(1)
        [0, 2, 3]
        """
        n = len(vert_lengths)
        start = len(self.w_closed)
        vsum = np.cumsum(vert_lengths)
        esum = vsum if edge_lengths is vert_lengths else np.cumsum(edge_lengths)
        if copies != 1:
            vs, es = (int(x[-1]) if n else 0 for x in (vsum, esum))
            self.w_voff.extend_copies(vsum, copies, vs, self.w_voff.last())
            self.w_v.extend_copies(verts, copies, vertex_step, vertex_offset)
            self.w_eoff.extend_copies(esum, copies, es, self.w_eoff.last())
            self.w_e.extend_copies(edges, copies, edge_step, edge_offset)
            closed_n = np.broadcast_to(np.asarray(closed, dtype=bool), (n,))
            self.w_closed.extend_copies(closed_n, copies)
            return start
        self.w_voff.extend(vsum, offset=self.w_voff.last())
        self.w_v.extend(verts, offset=vertex_offset or None)
        self.w_eoff.extend(esum, offset=self.w_eoff.last())
        self.w_e.extend(edges, offset=edge_offset or None)
        self.w_closed.extend(np.broadcast_to(np.asarray(closed, dtype=bool), (n,)))
        return start

    def add_faces(
        self,
        wire_lengths: NDArray[np.int64],
        wires: NDArray[np.int64],
        normals: NDArray[np.float64],
        areas: NDArray[np.float64],
        centroids: NDArray[np.float64],
        copies: int = 1,
        wire_step: int = 0,
    ) -> int:
        """Append faces (first wire of each is the outer ring) with their geometry: unit
        normals ``(n, 3)``, areas ``(n,)`` and centroids ``(n, 3)``
        (:func:`pgcad.geometry.wire_geometry` computes them from the wires).
        ``copies > 1``: the wire lists of ``n`` faces appended that many times, copy
        ``i``'s wires ``i * wire_step`` further on, with the geometry of every face of
        every copy (``copies * n`` rows, copy after copy).

        Examples
        --------
        >>> from pgcad.geometry import wire_geometry
        >>> m = Model()
        >>> _ = m.add_vertices(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]))
        >>> _ = m.add_edges(np.array([[0, 1], [1, 2], [2, 3], [3, 0]]))
        >>> w = m.add_wire([0, 1, 2, 3], [0, 1, 2, 3], closed=True)
        >>> normals, areas, centroids = wire_geometry(m, np.array([1]), np.array([w]))
        >>> m.add_faces(np.array([1]), np.array([w]), normals, areas, centroids)
        0
        >>> m.count(ShapeType.FACE), areas.tolist()
        (1, [1.0])
        """
        n = len(wire_lengths)
        start = len(self.f_area)
        if copies != 1:
            wsum = np.cumsum(wire_lengths)
            self.f_woff.extend_copies(wsum, copies, int(wsum[-1]) if n else 0, self.f_woff.last())
            self.f_w.extend_copies(wires, copies, wire_step)
            n *= copies
        else:
            self.f_woff.extend(np.cumsum(wire_lengths), offset=self.f_woff.last())
            self.f_w.extend(wires)
        self.f_normal.extend(normals)
        self.f_area.extend(areas)
        self.f_centroid.extend(centroids)
        self.uv_start.extend_copies(np.array([-1]), n)
        return start

    def add_shells(
        self,
        face_lengths: NDArray[np.int64],
        faces: NDArray[np.int64],
        closed: bool | NDArray[np.bool_] | None = None,
    ) -> int:
        """Append shells from per-shell face counts and a flat face list.

        ``closed``: whether the new shells are known to be watertight (True: closed by
        construction; None: not known, found on demand by
        :func:`pgcad.geometry.shells_closed`).

        Examples
        --------
        >>> import pgcad
        >>> sq = [pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(1, 1), pgcad.Vertex(0, 1)]
        >>> out = pgcad.FaceExtrusion("E", [pgcad.Face(pgcad.Wire(sq, closed=True))]).set_value(1.0)
        >>> box = out.apply().of_type(ShapeType.SHELL).first
        >>> m = box.model
        >>> s = m.add_shells(np.array([6]), np.array([f.index for f in box.faces]), closed=True)
        >>> from pgcad.shapelist import ShapeList
        >>> ShapeList.of_type_range(m, int(ShapeType.SHELL), s, s + 1).volumes.tolist()
        [1.0]
        """
        start = self.count(ShapeType.SHELL)
        n = len(face_lengths)
        self.s_foff.extend(np.cumsum(face_lengths), offset=self.s_foff.last())
        self.s_f.extend(faces)
        flags = np.zeros(n, dtype=np.int8)
        if closed is not None:
            flags[np.broadcast_to(np.asarray(closed, dtype=bool), (n,))] = 1
        self.s_closed.extend(flags)
        return start

    def add_solids(self, shell_lengths: NDArray[np.int64], shells: NDArray[np.int64]) -> int:
        """Append solids from per-solid shell counts and a flat shell list (outer first).

        Examples
        --------
        >>> import pgcad
        >>> sq = [pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(1, 1), pgcad.Vertex(0, 1)]
        >>> out = pgcad.FaceExtrusion("E", [pgcad.Face(pgcad.Wire(sq, closed=True))]).set_value(1.0)
        >>> box = out.apply().of_type(ShapeType.SHELL).first
        >>> s = box.model.add_solids(np.array([1]), np.array([box.index]))
        >>> box.model.count(ShapeType.SOLID) == s + 1
        True
        """
        start = self.count(ShapeType.SOLID)
        self.so_soff.extend(np.cumsum(shell_lengths), offset=self.so_soff.last())
        self.so_s.extend(shells)
        return start

    def add_compounds(
        self, lengths: NDArray[np.int64], types: NDArray[np.int8], idx: NDArray[np.int64]
    ) -> int:
        """Append compounds from per-compound member counts and flat member types/indices.

        Examples
        --------
        >>> m = Model()
        >>> _ = m.add_vertices(np.array([[0.0, 0, 0], [1, 0, 0]]))
        >>> c = m.add_compounds(np.array([2]), np.zeros(2, np.int8), np.array([0, 1]))  # 2 vertices
        >>> c, m.count(ShapeType.COMPOUND)
        (0, 1)
        """
        start = self.count(ShapeType.COMPOUND)
        self.c_off.extend(np.cumsum(lengths), offset=self.c_off.last())
        self.c_t.extend(types)
        self.c_i.extend(idx)
        return start

    # -- per-shape properties stored beside the topology ----------------------------
    def material_ids(self, shape_type: int) -> NDArray[np.int32]:
        """Material id per stored shape of a type (-1: none), grown to the current count.

        Examples
        --------
        >>> from pgcad.material import Material
        >>> m = Model()
        >>> _ = m.add_vertices(np.zeros((3, 3)))
        >>> ids = m.material_ids(int(ShapeType.VERTEX))  # (n,) int32, -1: no material
        >>> ids[1] = m.material_index(Material("brick"))
        >>> m.material_ids(int(ShapeType.VERTEX)).tolist()
        [-1, 0, -1]
        """
        col = self._material_ids.get(shape_type)
        if col is None:
            col = self._material_ids[shape_type] = Column(np.int32)
        n = self.count(shape_type)
        if len(col) < n:
            col.extend(np.full(n - len(col), -1, dtype=np.int32))
        return col.writable()

    def has_materials(self, shape_type: int, rows: ArrayLike) -> bool:
        """Whether any of the stored shapes ``rows`` of a type has a material (read only:
        no column is grown or made writable, so a transaction saves no copy of it).

        Examples
        --------
        >>> from pgcad.material import Material
        >>> m = Model()
        >>> _ = m.add_vertices(np.zeros((3, 3)))
        >>> m.has_materials(int(ShapeType.VERTEX), [0, 1, 2])
        False
        >>> m.material_ids(int(ShapeType.VERTEX))[2] = m.material_index(Material("brick"))
        >>> m.has_materials(int(ShapeType.VERTEX), [0, 1]), m.has_materials(0, [2])
        (False, True)
        """
        col = self._material_ids.get(shape_type)
        if col is None:
            return False
        ids = col.view()
        r = np.asarray(rows, dtype=np.int64)
        return bool((ids[r[r < len(ids)]] >= 0).any())

    def material_index(self, material: Material) -> int:
        """The id of a material in this model's table (added on first use).

        Examples
        --------
        >>> from pgcad.material import Material
        >>> m = Model()
        >>> brick, glass = Material("brick"), Material("glass")
        >>> m.material_index(brick), m.material_index(glass), m.material_index(brick)
        (0, 1, 0)
        """
        for i, m in enumerate(self.materials):
            if m is material or m == material:
                return i
        self.materials.append(material)
        return len(self.materials) - 1
