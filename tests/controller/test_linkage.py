"""Virtual-linkage values and Jacobian: convention, round trips, finite differences, the flip."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from symbolink.controller.angles import ControllerInputError, wrap_angle
from symbolink.controller.linkage import (
    DISTANCE_EPSILON,
    linkage_forces,
    linkage_jacobian,
    linkage_pose,
    linkage_values,
    linkage_values_and_jacobian,
)
from symbolink.core import Linkage, SymbolinkError

RNG_SEED = 20240611


def random_values(rng: np.random.Generator, linkage: Linkage) -> np.ndarray:
    """Six values away from the singularities (distance >= 0.1 m, |roll| <= 1.3 rad)."""
    values = np.empty(6)
    if linkage is Linkage.CARTESIAN:
        values[:2] = rng.uniform(-1.0, 1.0, 2)
    else:  # cylindrical, spherical: an angle about z, then a distance
        values[0] = rng.uniform(-math.pi, math.pi)
        values[1] = rng.uniform(0.1, 1.0)
    if linkage is Linkage.SPHERICAL:  # elevation, away from the poles
        values[2] = rng.uniform(-1.3, 1.3)
    else:
        values[2] = rng.uniform(-1.0, 1.0)
    values[3] = rng.uniform(-1.3, 1.3)
    values[4:] = rng.uniform(-math.pi, math.pi, 2)
    return values


def numeric_jacobian(linkage: Linkage, rotation, translation, step=1e-6) -> np.ndarray:
    """Central differences with R <- exp([δω]x) R, p <- p + δv (twist in O)."""
    jac = np.zeros((6, 6))
    for i in range(6):
        delta = np.zeros(6)
        delta[i] = step
        plus = linkage_values(linkage, pin.exp3(delta[3:]) @ rotation, translation + delta[:3])
        minus = linkage_values(linkage, pin.exp3(-delta[3:]) @ rotation, translation - delta[:3])
        difference = plus - minus
        difference = (difference + math.pi) % (2 * math.pi) - math.pi  # angles across ±π
        jac[:, i] = difference / (2 * step)
    return jac


@pytest.mark.parametrize("linkage", list(Linkage))
def test_jacobian_matches_finite_differences_at_random_poses(linkage):
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(100):
        rotation, translation = linkage_pose(linkage, random_values(rng, linkage))
        analytic = linkage_jacobian(linkage, rotation, translation)
        numeric = numeric_jacobian(linkage, rotation, translation)
        np.testing.assert_allclose(analytic, numeric, atol=1e-6, rtol=1e-6)


@pytest.mark.parametrize("linkage", list(Linkage))
def test_values_and_pose_round_trip(linkage):
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(100):
        values = random_values(rng, linkage)
        rotation, translation = linkage_pose(linkage, values)
        assert np.allclose(rotation.T @ rotation, np.eye(3))
        assert np.isclose(np.linalg.det(rotation), 1.0)
        np.testing.assert_allclose(linkage_values(linkage, rotation, translation), values)
        # and pose -> values -> pose from an arbitrary rotation
        rotation = pin.exp3(rng.normal(size=3))
        translation = rng.normal(size=3)
        back_r, back_p = linkage_pose(linkage, linkage_values(linkage, rotation, translation))
        np.testing.assert_allclose(back_r, rotation, atol=1e-12)
        np.testing.assert_allclose(back_p, translation, atol=1e-12)


def tool_frame(pointing, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """A rotation whose x axis is ``pointing`` and whose z axis is as close to ``up`` as can be."""
    x = np.asarray(pointing, dtype=float)
    x /= np.linalg.norm(x)
    z = np.asarray(up, dtype=float)
    z = z - x * (x @ z)
    z /= np.linalg.norm(z)
    return np.column_stack((x, np.cross(z, x), z))


def test_convention_tool_pointing_horizontally_at_the_axis_is_all_zero():
    translation = np.array([0.5, 0.2, 0.1])
    inward = -np.array([0.5, 0.2, 0.0])
    values = linkage_values(Linkage.CYLINDRICAL, tool_frame(inward), translation)
    angle, distance, height, roll, pitch, yaw = values
    assert angle == pytest.approx(math.atan2(0.2, 0.5))
    assert distance == pytest.approx(math.hypot(0.5, 0.2))
    assert height == pytest.approx(0.1)
    assert (roll, pitch, yaw) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


def test_convention_heading_tilt_and_turn():
    translation = np.array([0.0, -0.4, 0.0])  # angle −π/2; the axis is in +y from the tool
    inward = np.array([0.0, 1.0, 0.0])
    # heading 0.3 rad to the left of the axis (about +z)
    heading = pin.exp3(np.array([0.0, 0.0, 0.3])) @ tool_frame(inward)
    assert linkage_values(Linkage.CYLINDRICAL, heading, translation)[3:] == pytest.approx(
        [0.0, 0.3, 0.0]
    )
    # pointing inward and 0.2 rad downwards, blade not turned: positive roll
    down = tool_frame(inward * math.cos(0.2) + np.array([0, 0, -math.sin(0.2)]))
    assert linkage_values(Linkage.CYLINDRICAL, down, translation)[3:] == pytest.approx(
        [0.2, 0.0, 0.0]
    )
    # turned about its own pointing axis by 0.6π (the flip)
    flipped = tool_frame(inward) @ pin.exp3(np.array([0.6 * math.pi, 0.0, 0.0]))
    assert linkage_values(Linkage.CYLINDRICAL, flipped, translation)[3:] == pytest.approx(
        [0.0, 0.0, 0.6 * math.pi]
    )


def test_cartesian_identity_pose_and_translation():
    values = linkage_values(Linkage.CARTESIAN, np.eye(3), np.array([0.1, -0.2, 0.3]))
    np.testing.assert_allclose(values, [0.1, -0.2, 0.3, 0.0, 0.0, 0.0], atol=1e-15)


def test_angles_are_wrapped_to_minus_pi_exclusive_pi_inclusive():
    # atan2(-0.0, -1) is -π: it must come out as +π
    values = linkage_values(Linkage.CYLINDRICAL, np.eye(3), np.array([-1.0, -0.0, 0.0]))
    assert values[0] == pytest.approx(math.pi)
    samples = np.linspace(-10, 10, 1001)
    wrapped = wrap_angle(samples)
    assert ((wrapped > -math.pi) & (wrapped <= math.pi)).all()
    np.testing.assert_allclose(np.cos(wrapped), np.cos(samples), atol=1e-12)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)


def test_jacobian_stays_bounded_on_the_objects_axis():
    rotation = tool_frame([1.0, 0.0, 0.0])
    for distance in (1e-2, 1e-4, 1e-8, 0.0):
        jac = linkage_jacobian(Linkage.CYLINDRICAL, rotation, np.array([distance, 0.0, 0.2]))
        assert np.isfinite(jac).all()
        assert np.abs(jac).max() <= 1.0 / min(max(distance, DISTANCE_EPSILON), 1.0) + 1e-9
    # far from the axis the regularisation is inactive: angle row = 1/distance
    jac = linkage_jacobian(Linkage.CYLINDRICAL, rotation, np.array([0.5, 0.0, 0.0]))
    assert jac[0, 1] == pytest.approx(2.0)


def test_values_and_jacobian_in_one_pass_agree():
    rng = np.random.default_rng(RNG_SEED + 2)
    rotation, translation = linkage_pose(
        Linkage.CYLINDRICAL, random_values(rng, Linkage.CYLINDRICAL)
    )
    values, jac = linkage_values_and_jacobian("cylindrical", rotation, translation)
    np.testing.assert_array_equal(values, linkage_values("cylindrical", rotation, translation))
    np.testing.assert_array_equal(jac, linkage_jacobian("cylindrical", rotation, translation))


def test_forces_are_dual_to_the_jacobian():
    rng = np.random.default_rng(RNG_SEED + 3)
    for linkage in Linkage:
        rotation, translation = linkage_pose(linkage, random_values(rng, linkage))
        wrench, twist = rng.normal(size=6), rng.normal(size=6)
        forces = linkage_forces(linkage, rotation, translation, wrench)
        rates = linkage_jacobian(linkage, rotation, translation) @ twist
        assert forces @ rates == pytest.approx(wrench @ twist)
    # a pure push along O's z is a force on the height axis only
    rotation, translation = linkage_pose(Linkage.CYLINDRICAL, [0.3, 0.4, 0.1, 0.0, 0.0, 0.0])
    forces = linkage_forces(Linkage.CYLINDRICAL, rotation, translation, [0, 0, -5.0, 0, 0, 0])
    np.testing.assert_allclose(forces, [0, 0, -5.0, 0, 0, 0], atol=1e-12)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: linkage_values("conical", np.eye(3), np.zeros(3)), "no kernel for linkage"),
        (lambda: linkage_pose(Linkage.SPHERICAL, [0, -1, 0, 0, 0, 0]), "distance"),
        (lambda: linkage_values(Linkage.CARTESIAN, np.eye(4), np.zeros(3)), r"\(3, 3\)"),
        (lambda: linkage_jacobian(Linkage.CARTESIAN, np.eye(3), np.zeros(2)), r"\(3,\)"),
        (lambda: linkage_pose(Linkage.CYLINDRICAL, np.zeros(5)), r"\(6,\)"),
        (lambda: linkage_pose(Linkage.CYLINDRICAL, [0, -1, 0, 0, 0, 0]), "distance"),
    ],
)
def test_bad_input_raises_a_symbolink_error(call, message):
    with pytest.raises(ControllerInputError, match=message) as caught:
        call()
    assert isinstance(caught.value, SymbolinkError)


# -- the flip: our Z-Y-X order against a paper-like RPY order ----------------------------------
#
# Paper-like: the common fixed-axis RPY convention R = Rz(γ) Ry(β) Rx(α) (URDF/KDL) applied to a
# tool frame whose *y* axis is the tool's pointing axis, T' = T · Rz(π/2) — turning the tool
# about its pointing axis then turns the middle angle β, and the flip to 0.6π crosses β = ±π/2.


def rate_matrix(angles_to_rotation, angles) -> np.ndarray:
    """E (3, 3): angle rates -> angular velocity (in the parent frame), by finite differences."""
    step = 1e-7
    rotation = angles_to_rotation(angles)
    columns = []
    for i in range(3):
        shifted = np.array(angles, dtype=float)
        shifted[i] += step
        columns.append(pin.log3(angles_to_rotation(shifted) @ rotation.T) / step)
    return np.column_stack(columns)


def exp3(rotation_vector) -> np.ndarray:
    return pin.exp3(np.asarray(rotation_vector, dtype=float))


def ours(angles):
    pitch, roll, yaw = angles
    return exp3([0, 0, pitch]) @ exp3([0, roll, 0]) @ exp3([yaw, 0, 0])


def paper_like(angles):
    alpha, beta, gamma = angles  # rotation of T' = T Rz(π/2)
    return exp3([0, 0, gamma]) @ exp3([0, beta, 0]) @ exp3([alpha, 0, 0])


def paper_like_angles(rotation_b_t) -> np.ndarray:
    m = rotation_b_t @ exp3([0, 0, math.pi / 2])
    return np.array(
        [
            math.atan2(m[2, 1], m[2, 2]),
            math.atan2(-m[2, 0], math.hypot(m[0, 0], m[1, 0])),
            math.atan2(m[1, 0], m[0, 0]),
        ]
    )


def test_flip_stays_well_conditioned_where_the_paper_like_order_is_singular():
    distance = 0.3
    ours_sigma, ours_condition, paper_sigma = [], [], []
    for yaw in np.linspace(0.0, 0.6 * math.pi, 61):  # includes yaw = π/2 exactly
        values = np.array([0.4, distance, 0.1, 0.0, 0.0, yaw])
        rotation, translation = linkage_pose(Linkage.CYLINDRICAL, values)
        jac = linkage_jacobian(Linkage.CYLINDRICAL, rotation, translation)
        singular = np.linalg.svd(jac, compute_uv=False)
        ours_condition.append(singular[0] / singular[-1])
        # orientation block = inverse of our rate matrix, independently differentiated
        rotation_b_t = ours(values[[4, 3, 5]])
        rotation_o_b = exp3([0.0, 0.0, values[0] + math.pi])
        np.testing.assert_allclose(
            jac[3:, 3:] @ rotation_o_b @ rate_matrix(ours, values[[4, 3, 5]]),
            np.eye(3)[[1, 0, 2]],  # (pitch, roll, yaw) rates -> (roll, pitch, yaw) rows
            atol=1e-5,
        )
        ours_sigma.append(np.linalg.svd(rate_matrix(ours, values[[4, 3, 5]]))[1][-1])
        # the same physical rotation in the paper-like angles
        angles = paper_like_angles(rotation_b_t)
        np.testing.assert_allclose(
            paper_like(angles), rotation_b_t @ exp3([0, 0, math.pi / 2]), atol=1e-12
        )
        paper_sigma.append(np.linalg.svd(rate_matrix(paper_like, angles))[1][-1])
    assert min(ours_sigma) > 0.99  # our orientation rates stay orthonormal along the flip
    # the whole Jacobian's conditioning (set by the 1/distance angle row) does not change at all
    assert max(ours_condition) < 10.0
    assert max(ours_condition) - min(ours_condition) < 1e-6
    assert min(paper_sigma) < 1e-6  # the paper-like order loses a rank at yaw = π/2
    assert paper_sigma[0] > 0.99  # ... though it starts as well conditioned as ours


def test_every_linkage_kind_has_a_kernel_and_a_missing_one_is_an_error(monkeypatch):
    from symbolink.controller import linkages

    assert set(linkages.KERNELS) == set(Linkage)
    monkeypatch.delitem(linkages.KERNELS, Linkage.SPHERICAL)
    with pytest.raises(ControllerInputError, match="no kernel for linkage 'spherical'"):
        linkage_values(Linkage.SPHERICAL, np.eye(3), np.array([0.3, 0.0, 0.1]))


def test_spherical_values_are_distance_azimuth_elevation():
    values = linkage_values(Linkage.SPHERICAL, np.eye(3), np.array([0.0, 0.3, 0.4]))
    assert values[:3] == pytest.approx([math.pi / 2, 0.5, math.atan2(0.4, 0.3)])
