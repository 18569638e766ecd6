"""The collector's bulk phase: thresholds raised inside, restored after, nesting is one."""

from __future__ import annotations

import gc

import pytest

from pgcad.heap import BULK_THRESHOLDS, bulk_phase


def test_nested_phases_are_one_and_errors_restore() -> None:
    before = gc.get_threshold()
    with bulk_phase():
        with bulk_phase():
            assert gc.get_threshold() == BULK_THRESHOLDS
        assert gc.get_threshold() == BULK_THRESHOLDS  # the inner exit keeps the phase
    assert gc.get_threshold() == before
    with pytest.raises(RuntimeError), bulk_phase():
        raise RuntimeError("boom")
    assert gc.get_threshold() == before
    assert gc.isenabled()


def test_cycles_made_inside_are_still_collected() -> None:
    class Node:
        pass

    with bulk_phase():
        gc.collect()
        for _ in range(50_000):  # young cycles: freed by the young collections
            a, b = Node(), Node()
            a.other, b.other = b, a  # type: ignore[attr-defined]
            del a, b
        alive = sum(isinstance(o, Node) for o in gc.get_objects())
    assert alive < 25_000


def test_phases_overlapping_in_threads_restore_once_all_end() -> None:
    import threading

    before = gc.get_threshold()
    inside, leave = threading.Event(), threading.Event()

    def task() -> None:
        with bulk_phase():
            inside.set()
            leave.wait(10)

    t = threading.Thread(target=task)
    with bulk_phase():
        t.start()
        inside.wait(10)
    assert gc.get_threshold() == BULK_THRESHOLDS  # the thread's phase still runs
    leave.set()
    t.join(10)
    assert gc.get_threshold() == before
