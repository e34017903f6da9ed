"""Range control (Eq. 2a/2b errata): dead zone, inward push, weight ramp, angular wrap."""

from __future__ import annotations

import math

import numpy as np
import pytest
from symbolink.controller.angles import ControllerInputError
from symbolink.controller.range_control import axis_satisfied, range_velocity, range_weight

INF = math.inf
LO = np.array([0.0, -INF, 0.1, -INF])
HI = np.array([1.0, 0.5, INF, INF])
MARGIN = 0.1
GAIN = 2.0


def test_no_motion_and_no_weight_inside_the_dead_zone():
    for y in (np.array([0.15, 0.35, 0.2, 7.0]), np.array([0.9, -3.0, 50.0, -7.0])):
        np.testing.assert_array_equal(range_velocity(y, LO, HI, MARGIN, GAIN), np.zeros(4))
        np.testing.assert_array_equal(range_weight(y, LO, HI, MARGIN), np.zeros(4))


def test_pushes_inward_from_both_sides_with_the_expected_magnitude():
    lo, hi = np.array([0.0]), np.array([1.0])
    # above: ẏ = K (hi − m − y)
    assert range_velocity([1.3], lo, hi, 0.1, 2.0)[0] == pytest.approx(2.0 * (0.9 - 1.3))
    assert range_velocity([0.95], lo, hi, 0.1, 2.0)[0] == pytest.approx(2.0 * (0.9 - 0.95))
    # below: ẏ = K (lo + m − y)
    assert range_velocity([-0.5], lo, hi, 0.1, 2.0)[0] == pytest.approx(2.0 * (0.1 + 0.5))
    assert range_velocity([0.02], lo, hi, 0.1, 2.0)[0] == pytest.approx(2.0 * (0.1 - 0.02))
    # one-sided ranges push only from their bounded side
    y = np.array([2.0, 0.7, 0.0, 0.0])
    velocity = range_velocity(y, LO, HI, MARGIN, [1.0, 3.0, 4.0, 5.0])
    np.testing.assert_allclose(velocity, [1.0 * (0.9 - 2.0), 3.0 * (0.4 - 0.7), 4.0 * 0.2, 0.0])


def test_narrow_range_targets_its_midpoint():
    lo, hi = np.array([0.0]), np.array([0.1])  # narrower than 2 m = 0.2
    assert range_velocity([0.08], lo, hi, 0.1, 1.0)[0] == pytest.approx(0.05 - 0.08)
    assert range_velocity([0.01], lo, hi, 0.1, 1.0)[0] == pytest.approx(0.05 - 0.01)
    assert range_velocity([0.05], lo, hi, 0.1, 1.0)[0] == 0.0
    # the weight ramps from 0 at the midpoint to 1 at the border
    assert range_weight([0.05], lo, hi, 0.1)[0] == pytest.approx(0.0)
    assert range_weight([0.075], lo, hi, 0.1)[0] == pytest.approx(0.5)
    assert range_weight([0.1], lo, hi, 0.1)[0] == pytest.approx(1.0)
    # a point range (tolerance 0) is always fully weighted and pulls to the point
    point = np.array([0.03])
    assert range_weight([0.03], point, point, 0.1)[0] == 1.0
    assert range_velocity([0.0], point, point, 0.1, 2.0)[0] == pytest.approx(0.06)


def test_weight_ramps_continuously_from_zero_to_one():
    lo, hi = np.array([0.0]), np.array([1.0])
    ys = np.linspace(-0.5, 1.5, 4001)
    weights = np.array([range_weight([y], lo, hi, 0.1)[0] for y in ys])
    assert np.abs(np.diff(weights)).max() <= (ys[1] - ys[0]) / 0.1 + 1e-12  # Lipschitz 1/m
    assert weights[(ys > 0.1) & (ys < 0.9)].max() == 0.0
    assert weights[(ys < 0.0) | (ys > 1.0)].min() == 1.0
    assert range_weight([1.0], lo, hi, 0.1)[0] == pytest.approx(1.0)
    assert range_weight([0.05], lo, hi, 0.1)[0] == pytest.approx(0.5)
    assert range_weight([0.97], lo, hi, 0.1)[0] == pytest.approx(0.7)


def test_velocity_is_continuous_at_the_dead_zone_border():
    lo, hi = np.array([0.0]), np.array([1.0])
    for border in (0.1, 0.9):
        below = range_velocity([border - 1e-9], lo, hi, 0.1, 5.0)[0]
        above = range_velocity([border + 1e-9], lo, hi, 0.1, 5.0)[0]
        assert abs(below - above) < 1e-7


def test_angular_axes_go_the_short_way_round():
    lo = np.array([0.5 * math.pi - 0.1])
    hi = np.array([0.5 * math.pi + 0.1])
    angular = np.array([True])
    # −3.1 rad is 4.67 rad below the range's centre going up, but 1.61 rad above it going down
    # through ±π (−3.1 ≡ 3.18): the push must be downwards, by the short way.
    velocity = range_velocity([-3.1], lo, hi, 0.05, 1.0, angular=angular)[0]
    assert velocity == pytest.approx((0.5 * math.pi + 0.05) - (-3.1 + 2 * math.pi))
    assert velocity < 0
    direct = range_velocity([-3.1], lo, hi, 0.05, 1.0)[0]  # the same axis taken as linear
    assert direct == pytest.approx((0.5 * math.pi - 0.05) + 3.1)  # the long way, upwards
    assert range_weight([-3.1], lo, hi, 0.05, angular=angular)[0] == 1.0
    # a value just across ±π from a range near π must come back the short way
    lo, hi = np.array([0.9 * math.pi]), np.array([math.pi])
    velocity = range_velocity([-0.95 * math.pi], lo, hi, 0.05, 1.0, angular=angular)[0]
    assert velocity < 0  # from −0.95π (= 1.05π) down to π − 0.05, not +1.9π up
    assert velocity == pytest.approx((math.pi - 0.05) - 1.05 * math.pi)
    assert range_velocity([-0.95 * math.pi], lo, hi, 0.05, 1.0)[0] > 5.0  # linear: long way
    # a range straddling ±π: −3.1 is inside [0.9π, 1.1π]
    lo, hi = np.array([0.9 * math.pi]), np.array([1.1 * math.pi])
    assert range_velocity([-3.1], lo, hi, 0.05, 1.0, angular=angular)[0] == 0.0
    assert range_weight([-3.1], lo, hi, 0.05, angular=angular)[0] == 0.0
    assert axis_satisfied([-3.1], lo, hi, angular=angular)[0]


def test_angular_wrap_for_the_flip_range():
    # flip: yaw 0.6π ± 0.1; a yaw of −2.5 rad is 1.07 rad short of the range going down through
    # −π, but 4.2 rad going up: the command must take the short way (negative).
    lo, hi = np.array([0.6 * math.pi - 0.1]), np.array([0.6 * math.pi + 0.1])
    velocity = range_velocity([-2.5], lo, hi, 0.05, 1.0, angular=[True])[0]
    short = (0.6 * math.pi + 0.05) - (-2.5 + 2 * math.pi)
    assert velocity == pytest.approx(short)
    assert velocity < 0


def test_axis_satisfied_uses_the_tolerance_of_each_kind():
    lo = np.array([0.0, 0.0])
    hi = np.array([1.0, 1.0])
    angular = np.array([False, True])
    assert axis_satisfied([1.01, 1.04], lo, hi, angular=angular).tolist() == [True, True]
    assert axis_satisfied([1.02, 1.04], lo, hi, angular=angular).tolist() == [False, True]
    assert axis_satisfied([-0.01, -0.06], lo, hi, angular=angular).tolist() == [True, False]
    assert axis_satisfied([0.5, 0.5], lo, hi, 0.0, 0.0, angular=angular).all()


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: range_velocity([0.0], [1.0], [0.0], 0.1, 1.0), "empty range"),
        (lambda: range_velocity([0.0, 1.0], [0.0], [1.0], 0.1, 1.0), r"\(1,\)"),
        (lambda: range_weight([0.0], [0.0], [1.0], -0.1), "margin"),
        (lambda: range_velocity([math.nan], [0.0], [1.0], 0.1, 1.0), "NaN"),
        (lambda: range_weight([0.0], [0.0], [1.0], 0.1, angular=[True, False]), "mask"),
        (lambda: axis_satisfied([0.0], [0.0], [1.0], linear_tolerance=-1), "tolerances"),
    ],
)
def test_bad_input_is_reported(call, message):
    with pytest.raises(ControllerInputError, match=message):
        call()
