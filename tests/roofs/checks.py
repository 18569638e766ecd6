"""Checks shared by the roof tests: the height rule and closedness on coordinates."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

import pgcad
from pgcad._arrays import csr_gather
from pgcad.geometry import face_corners, ring_next, shell_volumes

#: Relative tolerance of the height rule (of the height).
REL = 1e-9


def find_data(name: str) -> Path | None:
    """A data file in the package's data folder or a ``shared/data/osm`` folder above."""
    here = Path(__file__).resolve()
    for p in [here.parents[2] / "python" / "pgcad" / "data", *here.parents]:
        for cand in (p / name, p / "shared" / "data" / "osm" / name):
            if cand.exists():
                return cand
    return None


def roof_tops(m: pgcad.Model, faces: np.ndarray, shells: np.ndarray) -> np.ndarray:
    """Per roof ``(k,)``: its highest corner above its operated face's plane."""
    f, owner = csr_gather(m.s_foff.view(), m.s_f.view(), shells)
    verts, L, ring_face, _ = face_corners(m, f)
    corner_shell = owner[np.repeat(ring_face, L)]
    n = m.f_normal.view()[faces][corner_shell]
    c = m.f_centroid.view()[faces][corner_shell]
    z = np.einsum("ij,ij->i", m.pos.view()[verts] - c, n)
    top = np.full(len(shells), -np.inf)
    np.maximum.at(top, corner_shell, z)
    return top


def oriented_closed(m: pgcad.Model, shells: np.ndarray) -> np.ndarray:
    """Per shell ``(k,)``, on coordinates (quantized at 1e-9 of the shell's own extent),
    not on the shell's flag: every directed edge used exactly once and its reverse
    exactly once (consistently oriented, no edge used more than twice)."""
    out = np.zeros(len(shells), dtype=bool)
    f, owner = csr_gather(m.s_foff.view(), m.s_f.view(), shells)
    verts, L, ring_face, _ = face_corners(m, f)
    corner_shell = owner[np.repeat(ring_face, L)]
    pos = m.pos.view()[verts]
    nxt = ring_next(L)
    for i in range(len(shells)):
        sel = np.flatnonzero(corner_shell == i)
        p = pos[sel]
        scale = max(float(np.abs(p).max()), 1.0)
        q = np.round(p / (scale * 1e-9)).astype(np.int64)
        _, ids = np.unique(q, axis=0, return_inverse=True)
        idmap = np.full(len(pos), -1)
        idmap[sel] = ids.reshape(-1)
        a, b = idmap[sel], idmap[nxt[sel]]
        keep = a != b
        d = Counter(zip(a[keep].tolist(), b[keep].tolist(), strict=True))
        out[i] = bool(d) and all(c == 1 and d.get((y, x)) == 1 for (x, y), c in d.items())
    return out


def _where(mask, *cols):  # type: ignore[no-untyped-def]
    return list(zip(*(c[mask] for c in cols), strict=True))


def check_roofs(m, faces, roofs, heights, *, zero_ok=False) -> None:  # type: ignore[no-untyped-def]
    """``heights (k,)`` per roof (``inf``: not given): no roof above its height, every
    roof above its face unless ``ZeroHeight``; every shell closed and consistently
    oriented on coordinates, with a positive volume (0 for ``ZeroHeight``)."""
    top = roof_tops(m, faces.indices, roofs.indices)
    h = np.asarray(heights, dtype=float)
    status = roofs.label_values("RoofStatus")
    kinds = roofs.label_values("RoofKind")
    over = top > h * (1 + REL) + 1e-12
    assert not over.any(), f"roofs above their height: {_where(over, kinds, h, top, status)}"
    zero = np.array([s == "ZeroHeight" for s in status], dtype=bool)
    assert (top[~zero] > 0).all(), f"roofs not above the face: {_where(top <= 0, kinds)}"
    if not zero_ok:
        assert not zero.any(), f"unexpected ZeroHeight: {_where(zero, kinds, h)}"
    closed = oriented_closed(m, roofs.indices)
    assert closed.all(), f"not closed/oriented: {_where(~closed, kinds, status)}"
    assert roofs.mask(lambda s: s.is_closed).all()
    vol = shell_volumes(m, roofs.indices)
    assert (vol[~zero] > 0).all(), f"no volume: {_where(~zero & (vol <= 0), kinds, status)}"
    np.testing.assert_allclose(vol[zero], 0.0, atol=1e-9)
