"""Joint-limit avoidance (Eq. 4 errata): zero in the middle, h at the limit, continuous."""

from __future__ import annotations

import math

import numpy as np
import pytest
from symbolink.controller.angles import ControllerInputError
from symbolink.controller.joint_limits import JointLimitAvoidance, joint_limit_velocity

LOWER, UPPER, D, H = -1.0, 2.0, 0.2, 0.5


def velocity(q: float, lower=LOWER, upper=UPPER, d=D, h=H) -> float:
    return float(joint_limit_velocity([q], [lower], [upper], d, h)[0])


def test_zero_away_from_the_limits():
    for q in np.linspace(LOWER + D, UPPER - D, 50)[1:-1]:
        assert velocity(q) == 0.0


def test_maximum_h_at_the_limit_and_repelling():
    assert velocity(LOWER) == pytest.approx(H)
    assert velocity(UPPER) == pytest.approx(-H)
    # half-way into the band: h/d² (d/2)² = h/4
    assert velocity(LOWER + D / 2) == pytest.approx(H / 4)
    assert velocity(UPPER - D / 2) == pytest.approx(-H / 4)
    # beyond the limit it does not grow without bound
    assert velocity(LOWER - 1.0) == pytest.approx(H)
    assert velocity(UPPER + 1.0) == pytest.approx(-H)


def test_continuous_and_differentiable_at_the_activation_distance():
    step = 1e-6
    for edge in (LOWER + D, UPPER - D):
        assert abs(velocity(edge - step) - velocity(edge + step)) < 1e-10
        left = (velocity(edge) - velocity(edge - step)) / step
        right = (velocity(edge + step) - velocity(edge)) / step
        assert abs(left) < 1e-4 and abs(right) < 1e-4  # slope 0 on both sides (2h/d = 5 at q_lim)
    qs = np.linspace(LOWER - 0.1, UPPER + 0.1, 20001)
    values = joint_limit_velocity(qs, np.full_like(qs, LOWER), np.full_like(qs, UPPER), D, H)
    # Lipschitz with the largest slope 2h/d (at the limit)
    assert np.abs(np.diff(values)).max() <= 2 * H / D * (qs[1] - qs[0]) + 1e-12


def test_vector_form_with_per_joint_parameters_and_unlimited_joints():
    q = np.array([0.05, 0.0, 100.0])
    lower = np.array([0.0, -1.0, -math.inf])
    upper = np.array([1.0, 1.0, math.inf])
    result = joint_limit_velocity(q, lower, upper, np.array([0.1, 0.5, 0.1]), [1.0, 2.0, 3.0])
    np.testing.assert_allclose(result, [1.0 / 0.01 * 0.05**2, 0.0, 0.0])


def test_wide_activation_bands_cancel_in_the_middle():
    assert velocity(0.5, lower=0.0, upper=1.0, d=0.8) == pytest.approx(0.0)
    assert velocity(0.3, lower=0.0, upper=1.0, d=0.8) > 0.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"d": 0.0}, "activation_distance"),
        ({"h": -1.0}, "max_velocity"),
        ({"lower": 3.0}, "q_lower"),
    ],
)
def test_bad_parameters_are_reported(kwargs, message):
    with pytest.raises(ControllerInputError, match=message):
        velocity(0.0, **kwargs)


def test_shape_mismatch_is_reported():
    with pytest.raises(ControllerInputError, match=r"\(2,\)"):
        joint_limit_velocity([0.0, 0.0], [0.0], [1.0, 1.0], 0.1, 0.1)


def test_precompiled_avoidance_equals_the_function():
    rng = np.random.default_rng(0)
    lower, upper = -rng.uniform(1, 3, 7), rng.uniform(1, 3, 7)
    d, h = rng.uniform(0.05, 0.5, 7), rng.uniform(0.1, 1.0, 7)
    avoid = JointLimitAvoidance(lower, upper, d, h)
    for _ in range(50):
        q = rng.uniform(lower - 0.2, upper + 0.2)
        np.testing.assert_allclose(avoid(q), joint_limit_velocity(q, lower, upper, d, h))
    with pytest.raises(ControllerInputError, match="activation_distance"):
        JointLimitAvoidance(lower, upper, 0.0, h)
    with pytest.raises(ControllerInputError, match="shape"):
        avoid(np.zeros(6))
