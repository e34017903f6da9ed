import math

import pytest
from symbolink.core import INF, ConstraintError, Range
from symbolink.service.answers import range_wire


def test_intersection_of_overlapping_ranges():
    assert Range(0.0, 2.0).intersect(Range(1.0, 3.0)) == Range(1.0, 2.0)


def test_disjoint_ranges_intersect_to_empty():
    assert Range(0.0, 1.0).intersect(Range(2.0, 3.0)).is_empty


def test_touching_ranges_are_not_empty():
    assert not Range(0.0, 1.0).intersect(Range(1.0, 3.0)).is_empty


def test_unbounded_ends_round_trip_through_the_wire_as_null():
    r = Range(-INF, 0.5)
    assert range_wire(r) == [None, 0.5]
    assert Range.from_wire([None, 0.5]) == r
    assert Range.from_wire([None, None]).is_unbounded


def test_nan_bound_is_refused():
    with pytest.raises(ConstraintError, match="NaN"):
        Range(math.nan, 1.0)


def test_around_refuses_negative_tolerance():
    with pytest.raises(ConstraintError, match="tolerance"):
        Range.around(0.0, -0.1)


def test_distance_to_is_zero_inside_and_positive_outside():
    r = Range(-1.0, 1.0)
    assert r.distance_to(0.3) == 0.0
    assert r.distance_to(1.5) == pytest.approx(0.5)
    assert r.distance_to(-3.0) == pytest.approx(2.0)


def test_wire_bounds_carry_no_float_noise():
    assert range_wire(Range(-(0.005 + 0.0015), 0.1 + 0.2)) == [-0.0065, 0.3]
