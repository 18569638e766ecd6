"""Points written in place: pgcad._core.copies_in_frames_into against copies_in_frames,
and Column.append_room rows dropped by a rewind (a failed operation)."""

from __future__ import annotations

import numpy as np
import pytest

from pgcad import _core
from pgcad._arrays import Column


def test_copies_written_in_place_are_the_copies() -> None:
    rng = np.random.default_rng(3)
    pts, frames = rng.normal(size=(7, 3)), rng.normal(size=(5, 12))
    want = _core.copies_in_frames(pts.reshape(-1), frames.reshape(-1))
    col = Column(np.float64, 3)
    col.extend(np.zeros((2, 3)))
    start, rows = col.append_room(35)
    _core.copies_in_frames_into(pts.reshape(-1), frames.reshape(-1), rows.reshape(-1))
    assert start == 2 and col.view()[2:].tobytes() == want.tobytes()
    with pytest.raises(ValueError, match=r"^out"):
        _core.copies_in_frames_into(pts.reshape(-1), frames.reshape(-1), np.zeros(3))
    with pytest.raises(ValueError, match=r"^out"):
        _core.copies_in_frames_into(pts.reshape(-1), frames.reshape(-1), np.zeros(210)[::2])


def test_room_appended_in_a_guard_is_rewound() -> None:
    col = Column(np.int64)
    col.extend([1, 2])
    mark = col.guard()
    _start, rows = col.append_room(3)
    rows[:] = 9
    assert col.view().tolist() == [1, 2, 9, 9, 9]
    col.rewind(mark)
    col.release(mark)
    assert col.view().tolist() == [1, 2]
