"""Array files: named arrays mapped from one file, refused with one error when damaged."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from pgcad.errors import FormatError
from pgcad.io.arrayfile import map_arrays, write_arrays

DTYPES = st.sampled_from(["bool", "uint8", "int32", "uint32", "int64", "float32", "float64",
                          ">i4", ">f8"])  # fmt: skip


@settings(max_examples=60, deadline=None)
@given(st.dictionaries(
    st.text("abcdefgh_", min_size=1, max_size=6),
    DTYPES.flatmap(lambda d: hnp.arrays(d, hnp.array_shapes(min_dims=0, max_dims=3,
                                                            min_side=0, max_side=5))),
    max_size=5,
))  # fmt: skip
def test_arrays_read_back_as_written(tmp_path_factory, arrays):
    p = tmp_path_factory.mktemp("a") / "x.arrays"
    write_arrays(p, arrays)
    with map_arrays(p) as m:
        assert list(m) == list(arrays)
        for k, a in arrays.items():
            got = m[k]
            assert got.shape == a.shape and got.dtype == a.dtype.newbyteorder("<")
            assert np.array_equal(got, a, equal_nan=True) and not got.flags.writeable
            assert got.ctypes.data % 64 == 0 or got.size == 0  # aligned for any dtype


def test_views_are_maps_not_copies(tmp_path):
    p = tmp_path / "big.arrays"
    write_arrays(p, {"a": np.arange(1 << 20), "b": np.ones(3)})
    with map_arrays(p) as m:
        assert m["a"].base is not None and int(m["a"][-1]) == (1 << 20) - 1
    assert len(m) == 0  # closed: no views left behind


def test_objects_are_refused(tmp_path):
    with pytest.raises(ValueError, match="'names' has dtype object"):
        write_arrays(tmp_path / "o.arrays", {"names": np.array(["a", None], dtype=object)})
    assert not (tmp_path / "o.arrays").exists()  # (nothing half written)


@pytest.mark.parametrize(
    "damage, why",
    [
        (lambda b: b"", "no array file header"),
        (lambda b: b"NOTARRAY" + b[8:], "no array file header"),
        (lambda b: b[:12], "no array file header"),
        (lambda b: b[:8] + (10**9).to_bytes(8, "little") + b[16:], "a header of"),
        (lambda b: b[:16] + b"}" + b[17:], "JSONDecodeError"),
        (lambda b: b[: len(b) - 8], "runs past the end of the file"),
    ],
)
def test_damaged_files_are_refused_naming_the_file(tmp_path, damage, why):
    p = tmp_path / "d.arrays"
    write_arrays(p, {"a": np.arange(10), "b": np.arange(3.0)})
    p.write_bytes(damage(p.read_bytes()))
    with pytest.raises(FormatError, match=why) as e:
        map_arrays(p)
    assert str(p) in str(e.value)


def test_a_header_that_lies_about_dtype_or_offset_is_refused(tmp_path):
    import json

    p = tmp_path / "h.arrays"
    for meta in ({"dtype": "|O", "shape": [1], "offset": 0},
                 {"dtype": "<i8", "shape": [-1], "offset": 0},
                 {"dtype": "<i8", "shape": [1], "offset": -64},
                 {"shape": [1], "offset": 0}):  # fmt: skip
        text = json.dumps({"a": meta}).encode()
        p.write_bytes(b"PGCADARR" + len(text).to_bytes(8, "little") + text + b"\0" * 128)
        with pytest.raises(FormatError, match="not an array file"):
            map_arrays(p)
