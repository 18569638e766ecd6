"""Semantic labels: key-value sets attached to shapes, stored column-wise.

A label is a read-only mapping of ``str`` to ``str``, ``int``, ``float`` or ``bool``.
Every shape carries a sequence of labels (oldest first). Operations label the
shapes they create in bulk: one :class:`LabelBatch` per operation and shape
type holds the owners (often just an index range) and one column per key, so
a million labelled edges cost a few arrays, not a million dicts. Labels added one
shape at a time are kept per shape and read back in O(1).

The modules, bottom to top:

- :mod:`~pgcad.labels.values`: label values and the :class:`Label` value type;
- :mod:`~pgcad.labels.jsontext`: JSON tokens of values (cached per batch for exporters);
- :mod:`~pgcad.labels.columns`: the column kinds and their constructors;
- :mod:`~pgcad.labels.entries`: the long form (one entry per value) exporters write;
- :mod:`~pgcad.labels.batch`: :class:`LabelBatch`, owners plus columns;
- :mod:`~pgcad.labels.shape_index`: per-shape labels and the owner index (O(1) reads);
- :mod:`~pgcad.labels.store`: :class:`LabelStore`, every label of one model;
- :mod:`~pgcad.labels.views`: :class:`Labels`, the handle ``shape.labels`` returns;
- :mod:`~pgcad.labels.codes`: the latest values of many shapes as codes (a decision per
  distinct value, not per shape).
"""

from pgcad.labels.batch import LabelBatch
from pgcad.labels.codes import latest_codes, values_codes
from pgcad.labels.columns import (
    ArrayColumn,
    CodedColumn,
    ConstColumn,
    LabelColumn,
    array_column,
    const_column,
    sparse_columns,
    take_columns,
)
from pgcad.labels.entries import LabelEntries, ShapeLabelEntries
from pgcad.labels.jsontext import json_strings, json_tokens
from pgcad.labels.store import LabelSnapshot, LabelStore
from pgcad.labels.values import Label, LabelValue, normalize_value
from pgcad.labels.views import Labels

__all__ = [
    "ArrayColumn",
    "CodedColumn",
    "ConstColumn",
    "Label",
    "LabelBatch",
    "LabelColumn",
    "LabelEntries",
    "LabelSnapshot",
    "LabelStore",
    "LabelValue",
    "Labels",
    "ShapeLabelEntries",
    "array_column",
    "const_column",
    "json_strings",
    "json_tokens",
    "latest_codes",
    "normalize_value",
    "sparse_columns",
    "take_columns",
    "values_codes",
]
