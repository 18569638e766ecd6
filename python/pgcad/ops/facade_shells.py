"""The geometry behind :class:`pgcad.ops.facade.Facade`: pieces' rings with the corners of
their wall inserted, walls matched with the faces beside them, shells rebuilt once.

Helpers of :mod:`pgcad.ops.facade` (no public API): corners are grouped by line, (wall,
y) for horizontal edges and (wall, x) for vertical ones, quantized to 0.01 mm and sorted
once, so that a piece's edge finds the corners strictly inside it with two binary
searches.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import csr_gather, offsets_from_lengths
from pgcad.errors import GeometryError
from pgcad.geometry import face_corners, quantized_ids, ring_next, shells_closed
from pgcad.ops.pieces import trusted_faces
from pgcad.ops.rebuild import rebuild_shells, set_face_roots
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__: list[str] = []

_Q = 1e5  # quantization of scope coordinates (0.01 mm) when matching corners on lines


@dataclass
class Rects:
    """Axis-aligned rectangles in their walls' frames, with what each is."""

    wall: NDArray[np.int64]
    x0: NDArray[np.float64]
    y0: NDArray[np.float64]
    x1: NDArray[np.float64]
    y1: NDArray[np.float64]
    floor: NDArray[np.int64]  # floor row
    tile: NDArray[np.int64]  # tile row (-1 on blank floors)
    part: NDArray[np.int64]  # code in PARTS


def line_points(
    wall: NDArray[np.int64], c: NDArray[np.float64], t: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], Any]:
    """Distinct points on lines ``(wall, c)`` sorted by ``t``; returns their sort keys,
    ``c`` and ``t``, and a function mapping query lines to line ids (-1 unknown)."""
    ulines, key, first = _core.line_points(  # one sort of (line, t) in the Rust core
        np.ascontiguousarray(wall, dtype=np.int64),
        np.ascontiguousarray(c, dtype=np.float64),
        np.ascontiguousarray(t, dtype=np.float64),
        _Q,
    )

    def line_of(w: NDArray[np.int64], cc: NDArray[np.float64]) -> NDArray[np.int64]:
        q = (w.astype(np.int64) << 32) + np.round(cc * _Q).astype(np.int64)
        i = np.minimum(np.searchsorted(ulines, q), len(ulines) - 1)
        return np.where(ulines[i] == q, i, -1)

    return key, c[first], t[first], line_of


def between(
    key: NDArray[np.int64],
    line: NDArray[np.int64],
    ta: NDArray[np.float64],
    tb: NDArray[np.float64],
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Index range ``[lo, hi)`` of sorted point ``key`` strictly inside ``(ta, tb)`` on
    ``line`` (``ta < tb``)."""
    base = line.astype(np.int64) << 32
    lo = np.searchsorted(key, base + np.round(ta * _Q).astype(np.int64), side="right")
    hi = np.searchsorted(key, base + np.round(tb * _Q).astype(np.int64), side="left")
    bad = line < 0
    lo[bad] = 0
    hi[bad] = 0
    return lo, np.maximum(hi, lo)


def piece_rings(r: Rects, hp: Any, vp: Any) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Every rectangle's ring in scope coordinates with the points of its wall lying
    inside its edges inserted; ``(c, 2)`` corners and ``(p,)`` ring lengths."""
    hkey, _hc, ht, hline = hp
    vkey, _vc, vt, vline = vp
    n = len(r.wall)
    # edges: bottom (+x), right (+y), top (-x), left (-y)
    lo_b, hi_b = between(hkey, hline(r.wall, r.y0), r.x0, r.x1)
    lo_r, hi_r = between(vkey, vline(r.wall, r.x1), r.y0, r.y1)
    lo_t, hi_t = between(hkey, hline(r.wall, r.y1), r.x0, r.x1)
    lo_l, hi_l = between(vkey, vline(r.wall, r.x0), r.y0, r.y1)
    lo = np.stack([lo_b, lo_r, lo_t, lo_l], 1).ravel()
    hi = np.stack([hi_b, hi_r, hi_t, hi_l], 1).ravel()
    cnt = hi - lo
    seg = 1 + cnt
    off = offsets_from_lengths(seg)
    e = np.repeat(np.arange(4 * n), seg)
    j = np.arange(int(off[-1])) - off[:-1][e]
    side = e % 4
    p = e // 4
    cu = np.stack([r.x0, r.x1, r.x1, r.x0], 1).ravel()[e]
    cv = np.stack([r.y0, r.y0, r.y1, r.y1], 1).ravel()[e]
    ins = j > 0
    k = np.where(side < 2, lo[e] + j - 1, hi[e] - j)[ins]
    horiz = (side[ins] % 2) == 0
    u = cu.copy()
    v = cv.copy()
    ui, vi = u[ins], v[ins]
    ui[horiz] = ht[k[horiz]]
    vi[~horiz] = vt[k[~horiz]]
    u[ins], v[ins] = ui, vi
    ring_len = np.bincount(p, minlength=n).astype(np.int64)
    return np.stack([u, v], 1), ring_len


def to_world(frame: NDArray[np.float64], wall: NDArray[np.int64], uv: NDArray[np.float64]) -> Any:
    """World points of scope coordinates ``uv (n, 2)`` of walls ``wall (n,)`` (one Rust
    pass: ``origin + u x + v y`` of each point's wall frame)."""
    local = np.zeros((len(uv), 3))
    local[:, :2] = uv
    return _core.frame_points(
        local.reshape(-1),
        np.ascontiguousarray(wall, dtype=np.int64),
        np.ascontiguousarray(frame, dtype=np.float64).reshape(-1),
    ).reshape(-1, 3)


def match_twins(
    m: Any,
    walls: NDArray[np.int64],
    target: Any,
    side: NDArray[np.int64],
    W: NDArray[np.float64],
    H: NDArray[np.float64],
    hp: Any,
    vp: Any,
    frame: NDArray[np.float64],
) -> dict[str, Any]:
    """Match every wall ring edge with the opposite edge of its shell; returns the
    points to inject into operated twin walls and the insertion list of kept faces."""
    _chosen, faces, owner, at = target
    k = len(walls)
    # the wall's instance in its shell must be the wall itself (not a conformed copy)
    inst = np.full(k, -1, dtype=np.int64)
    rep = np.flatnonzero(at >= 0)
    inst[at[rep]] = faces[rep]
    wall_shell = np.full(k, -1, dtype=np.int64)
    wall_shell[at[rep]] = owner[rep]
    fast_wall = inst == walls
    verts, ring_len, ring_face, _rn = face_corners(m, faces)
    ids = quantized_ids(m.pos.view()[verts])
    nxt = ring_next(ring_len)
    cown = owner[np.repeat(ring_face, ring_len)]
    # directed edges (shell, a, b) as one int64 each (ids are dense): one integer sort and
    # integer searches; rows searched lexicographically when they do not fit
    n_id = int(ids.max()) + 1 if len(ids) else 1
    packed = (int(cown.max()) + 1 if len(cown) else 1) * n_id * n_id < 2**62
    if packed:
        pk = (cown * n_id + ids) * n_id + ids[nxt]
        order = np.argsort(pk, kind="stable")
        sk = pk[order]
    else:
        ekey = np.stack([cown, ids, ids[nxt]], 1)
        order = np.lexsort((ekey[:, 2], ekey[:, 1], ekey[:, 0]))
        sk = ekey[order]
    # wall edges a -> b (the wall's own corners among the shell's corners)
    fpos = np.full(m.count(ShapeType.FACE), -1, dtype=np.int64)
    fpos[faces] = np.arange(len(faces))
    corner_start = offsets_from_lengths(
        np.bincount(ring_face, weights=ring_len, minlength=len(faces)).astype(np.int64)
    )
    wf = np.flatnonzero(fast_wall & (wall_shell >= 0))
    wc = corner_start[fpos[walls[wf]]][:, None] + np.arange(4)  # (n, 4) corner rows
    a_ids, b_ids = ids[wc], ids[nxt[wc]]
    q = np.stack([np.repeat(wall_shell[wf], 4), b_ids.ravel(), a_ids.ravel()], 1)
    if packed:
        sk_v, q_v = sk, (q[:, 0] * n_id + q[:, 1]) * n_id + q[:, 2]
    else:  # search q among sk (lexicographic): a structured view
        sk_v = np.ascontiguousarray(sk).view([("s", "i8"), ("a", "i8"), ("b", "i8")]).ravel()
        q_v = np.ascontiguousarray(q).view([("s", "i8"), ("a", "i8"), ("b", "i8")]).ravel()
    i = np.minimum(np.searchsorted(sk_v, q_v), len(sk_v) - 1)
    found = sk_v[i] == q_v
    twin_corner = np.where(found, order[i], -1).reshape(-1, 4)
    twin_face = np.where(
        twin_corner >= 0, np.repeat(ring_face, ring_len)[np.maximum(twin_corner, 0)], -1
    )
    ok_wall = np.asarray((twin_corner >= 0).all(axis=1), dtype=bool)
    # boundary points of each wall edge (own points strictly inside), by side
    ew = np.repeat(wf, 4)
    es = side[wf].ravel()
    hkey, _hc, ht, hline = hp
    vkey, _vc, vt, vline = vp
    c = np.choose(es, [0.0, W[ew], H[ew], 0.0])
    horiz = es % 2 == 0
    span = np.where(horiz, W[ew], H[ew])
    lo = np.zeros(len(ew), np.int64)
    hi = np.zeros(len(ew), np.int64)
    lh, hh = between(hkey, hline(ew[horiz], c[horiz]), np.zeros(horiz.sum()), span[horiz])
    lv, hv = between(vkey, vline(ew[~horiz], c[~horiz]), np.zeros((~horiz).sum()), span[~horiz])
    lo[horiz], hi[horiz], lo[~horiz], hi[~horiz] = lh, hh, lv, hv
    cnt = hi - lo
    e = np.repeat(np.arange(len(ew)), cnt)
    j = np.arange(int(cnt.sum())) - np.repeat(offsets_from_lengths(cnt)[:-1], cnt)
    idx = lo[e] + j
    pu = c[e].copy()
    pv = c[e].copy()
    he = horiz[e]
    pu[he] = ht[idx[he]]
    pv[~he] = vt[idx[~he]]
    # parameter along the edge's direction (a -> b)
    tpar = np.choose(es[e], [pu, pv, W[ew[e]] - pu, H[ew[e]] - pv])
    world = to_world(frame, ew[e], np.stack([pu, pv], 1))
    tf = twin_face.ravel()[e]
    tcorner = twin_corner.ravel()[e]
    ok = ok_wall[np.searchsorted(wf, ew[e])]
    # operated twins get the points in their own frame, snapped onto their edge
    tw_wall = np.full(len(faces), -1, dtype=np.int64)
    tw_wall[fpos[walls[wf]]] = wf
    tw = np.where(tf >= 0, tw_wall[np.maximum(tf, 0)], -1)
    op_twin = ok & (tw >= 0)
    inject = None
    if op_twin.any():
        t_w = tw[op_twin]
        rel = world[op_twin] - frame[t_w, 0]
        iu = np.einsum("ij,ij->i", rel, frame[t_w, 1])
        iv = np.einsum("ij,ij->i", rel, frame[t_w, 2])
        t_corner_in_wall = tcorner[op_twin] - corner_start[fpos[walls[t_w]]]
        ts = side[t_w, t_corner_in_wall]
        iu = np.where(ts == 3, 0.0, np.where(ts == 1, W[t_w], iu))
        iv = np.where(ts == 0, 0.0, np.where(ts == 2, H[t_w], iv))
        inject = (t_w, iu, iv)
    kept_twin = ok & (tw < 0)
    return {
        "ok_wall": ok_wall,
        "wf": wf,
        "fast_wall": fast_wall,
        "wall_shell": wall_shell,
        "inject": inject,
        "ins_face": tf[kept_twin],
        "ins_corner": tcorner[kept_twin],
        "ins_t": tpar[kept_twin],
        "ins_pos": world[kept_twin],
        "twin_corner": twin_corner,
        "twin_face": twin_face,
        "side": side,
        "corner_start": corner_start,
        "fpos": fpos,
        "verts": verts,
        "ring_len": ring_len,
        "ring_face": ring_face,
    }


def rebuild_walls(
    m: Any,
    walls: NDArray[np.int64],
    target: Any,
    tw: dict[str, Any],
    r: Rects,
    pieces: ShapeList,
    rv_pane: NDArray[np.int64],
    reveals: ShapeList,
    backs: ShapeList,
    panes: Rects,
    door_bottom: NDArray[np.bool_],
    P: NDArray[np.float64],
    Q: NDArray[np.float64],
    label: dict[str, Any],
    verify: bool,
) -> ShapeList:
    """Rebuild every target shell once: walls replaced by their pieces, reveals and
    backs; faces beside them rebuilt with the new corners (and door notches)."""
    chosen, faces, owner, at = target
    k = len(walls)
    wf, ok_wall = tw["wf"], tw["ok_wall"]
    fast = np.zeros(k, dtype=bool)
    fast[wf[ok_wall]] = True
    shell_fast = np.ones(len(chosen), dtype=bool)
    rep = at >= 0
    bad_shell = np.unique(owner[rep][~fast[at[rep]]])
    shell_fast[bad_shell] = False
    # replacement faces of each wall: pieces, reveals, back
    fw = np.concatenate([r.wall, panes.wall[rv_pane], panes.wall])
    ff = np.concatenate([pieces.indices, reveals.indices, backs.indices])
    o = np.argsort(fw, kind="stable")
    rep_off = offsets_from_lengths(np.bincount(fw, minlength=k))
    rep_flat = ff[o]
    out: list[ShapeList] = []
    if not shell_fast.all():
        # shells holding a wall the fast path cannot take: the generic rebuild (the door's
        # bottom reveal is added so that its overlap with the ground cancels)
        slow_walls = np.zeros(k, dtype=bool)
        slow_walls[at[rep & ~shell_fast[owner]]] = True
        extra = np.flatnonzero(door_bottom & slow_walls[panes.wall])
        ef = np.zeros(0, np.int64)
        if len(extra):
            bottom = trusted_faces(
                m,
                np.stack([P[extra, 0], P[extra, 1], Q[extra, 1], Q[extra, 0]], 1).reshape(-1, 3),
                np.full(len(extra), 4),
                np.ones(len(extra), np.int64),
            )
            m.labels.copy_labels(int(ShapeType.FACE), walls[panes.wall[extra]], bottom.indices)
            ef = bottom.indices
        fw2 = np.concatenate([fw, panes.wall[extra]])
        ff2 = np.concatenate([ff, ef])
        sel = slow_walls[fw2]
        o2 = np.argsort(fw2[sel], kind="stable")
        off2 = offsets_from_lengths(np.bincount(fw2[sel], minlength=k))
        out.append(rebuild_shells(m, walls, off2, ff2[sel][o2], label))
    if not shell_fast.any():
        return ShapeList.concat(out, model=m)
    keep_face = shell_fast[owner]
    kept = keep_face & ~rep
    # kept faces with insertions: rebuilt with the points after their twin corners
    ins_face = tw["ins_face"]
    ok_ins = shell_fast[owner[ins_face]] if len(ins_face) else np.zeros(0, bool)
    ins_face = ins_face[ok_ins]
    ins_corner, ins_t, ins_pos = (
        tw["ins_corner"][ok_ins],
        tw["ins_t"][ok_ins],
        tw["ins_pos"][ok_ins],
    )
    sub = np.zeros(len(ins_face))
    # door notches: after the corner of the wall's bottom edge, in the twin's direction
    # (decreasing t): P1, Q1 at t = x1, then Q0, P0 at t = x0
    db = np.flatnonzero(
        door_bottom & fast[panes.wall] & shell_fast[np.maximum(tw["wall_shell"][panes.wall], 0)]
    )
    if len(db):
        wall_of = panes.wall[db]
        row = np.searchsorted(wf, wall_of)
        j = np.argmax(tw["side"][wall_of] == 0, axis=1)
        tc = tw["twin_corner"][row, j]
        tfc = tw["twin_face"][row, j]
        add_face = np.repeat(tfc, 2)
        add_corner = np.repeat(tc, 2)
        add_t = np.stack([panes.x1[db], panes.x0[db]], 1).ravel()
        add_pos = np.stack([Q[db, 1], Q[db, 0]], 1).reshape(-1, 3)
        add_sub = np.tile([1.0, -1.0], len(db))
        ins_face = np.concatenate([ins_face, add_face])
        ins_corner = np.concatenate([ins_corner, add_corner])
        ins_t = np.concatenate([ins_t, add_t])
        ins_pos = np.concatenate([ins_pos, add_pos])
        sub = np.concatenate([sub, add_sub])
    new_of = faces.copy()
    if len(ins_face):
        touched = np.unique(ins_face)
        verts, ring_len, ring_face = tw["verts"], tw["ring_len"], tw["ring_face"]
        cface = np.repeat(ring_face, ring_len)
        is_t = np.zeros(len(faces), dtype=bool)
        is_t[touched] = True
        cidx = np.flatnonzero(is_t[cface])
        pos = m.pos.view()
        # order: corner, then its insertions by decreasing t (door notch order by sub)
        keys_c = np.stack([cidx, np.zeros(len(cidx)), np.zeros(len(cidx))], 1)
        keys_i = np.stack([ins_corner, np.ones(len(ins_corner)), -ins_t * 1e6 + sub * 1e-3], 1)
        keys = np.concatenate([keys_c, keys_i])
        pts = np.concatenate([pos[verts[cidx]], ins_pos])
        oo = np.lexsort((keys[:, 2], keys[:, 1], keys[:, 0]))
        pts = pts[oo]
        cring = np.repeat(np.arange(len(ring_len)), ring_len)
        rings_sel = np.flatnonzero(is_t[ring_face])
        add = np.bincount(cring[ins_corner], minlength=len(ring_len))
        new_len = ring_len[rings_sel] + add[rings_sel]
        rpf = np.bincount(ring_face[rings_sel], minlength=len(faces))[touched]
        rebuilt = trusted_faces(m, pts, new_len, rpf)
        old = faces[touched]
        FACE = int(ShapeType.FACE)
        m.labels.copy_labels(FACE, old, rebuilt.indices)
        mids = m.material_ids(FACE)
        mids[rebuilt.indices] = mids[old]
        set_face_roots(m, rebuilt.indices, old)
        new_of[touched] = rebuilt.indices
    # assemble: kept faces (rebuilt where touched), then each wall's replacements
    sh = np.flatnonzero(shell_fast)
    remap = np.full(len(chosen), -1, dtype=np.int64)
    remap[sh] = np.arange(len(sh))
    kf, ko = new_of[kept], remap[owner[kept]]
    rw = np.flatnonzero(rep & keep_face)
    wall_pos = at[rw]
    rc, ro = csr_gather(rep_off, rep_flat, wall_pos)
    all_f = np.concatenate([kf, rc])
    all_o = np.concatenate([ko, remap[owner[rw]][ro]])
    order = np.argsort(all_o, kind="stable")
    all_f, all_o = all_f[order], all_o[order]
    # closed by construction (each wall's pieces tile it, every new corner is inserted
    # into the faces beside it); ``verify`` re-checks every edge
    s0 = m.add_shells(np.bincount(all_o, minlength=len(sh)), all_f, closed=None if verify else True)
    new = np.arange(s0, s0 + len(sh))
    SHELL = int(ShapeType.SHELL)
    m.labels.copy_labels(SHELL, chosen[sh], new)
    m.labels.add_batch(SHELL, range(s0, s0 + len(sh)), label)
    closed = shells_closed(m, new)
    if not closed.all():
        bad = int(chosen[sh][np.flatnonzero(~closed)[0]])
        raise GeometryError(
            f"{label.get('Operation', '?')}: Shell#{bad} rebuilt by the facade is not closed"
        )
    out.append(ShapeList.of_type_range(m, SHELL, s0, s0 + len(sh)))
    return ShapeList.concat(out, model=m)
