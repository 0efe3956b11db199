"""chute.core.records: the JSON form of result records and frozen_record's rule for arrays."""

import dataclasses

import numpy as np
import pytest

from chute.core.records import frozen_record, json_fields


@frozen_record
class _Curve:
    label: str
    t: np.ndarray
    y: "np.ndarray"
    peak: float
    mask: np.ndarray | None
    flag: "np.ndarray | None"
    extra: np.ndarray = dataclasses.field(default=None)
    notes: tuple = ()


def test_frozen_record_leaves_the_arrays_out_of_the_repr_and_the_json():
    c = _Curve("a", np.arange(3.0), np.ones(3), 2.5, None, None, notes=("n",))
    # the annotated arrays (a type or its text; or None) are fields, but not in the repr nor
    # the JSON
    names = ["label", "t", "y", "peak", "mask", "flag", "extra", "notes"]
    assert [f.name for f in dataclasses.fields(c)] == names
    assert repr(c) == "_Curve(label='a', peak=2.5, extra=None, notes=('n',))"
    assert json_fields(c) == {"label": "a", "peak": 2.5, "extra": None, "notes": ["n"]}
    assert np.array_equal(c.t, [0.0, 1.0, 2.0])
    # an array given its own field(...) keeps it (here: shown, with a default)
    assert next(f for f in dataclasses.fields(c) if f.name == "extra").repr


def test_frozen_record_is_frozen():
    c = _Curve("a", np.zeros(1), np.zeros(1), 0.0, None, None)
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.peak = 1.0  # type: ignore[misc]


def test_a_scalar_or_a_union_with_an_array_stays_in_the_repr():
    @frozen_record
    class _Mixed:
        n: int
        either: np.ndarray | float
        text: "list[np.ndarray]"

    assert all(f.repr for f in dataclasses.fields(_Mixed))
