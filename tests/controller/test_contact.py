"""The simulated spring contact and the force control it enables (Eq. 3)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from symbolink.controller import ExecutionOptions, StepController, execute
from symbolink.controller.contact import SpringContact, chain_forces, tool_force
from symbolink.controller.scene import ContactSurface, Pose
from symbolink.core import ConstraintSet, Linkage, Mode


@pytest.fixture(scope="module")
def scene(scene):
    """The pancake scene without the pancake's shape: these tests press the blade onto the
    bare oven top (the spring contact), where the pancake would be in the way."""
    objects = dict(scene.objects)
    objects["pancake"] = replace(objects["pancake"], shape=None)
    return replace(scene, objects=objects)


CYL = Linkage.CYLINDRICAL


def _surface(**kw) -> ContactSurface:
    defaults = dict(
        name="top",
        object="oven",
        point=np.array([0.0, 0.0, 0.05]),
        normal=np.array([0.0, 0.0, 1.0]),
        radius=0.15,
        depth=0.05,
        stiffness=None,
    )
    defaults.update(kw)
    return ContactSurface(**defaults)


def test_spring_force_is_stiffness_times_penetration():
    pose = Pose.from_rpy([1.0, 0.0, 0.9], [0, 0, 0])
    contact = SpringContact.from_surface(_surface(), pose, default_stiffness=2000.0)
    assert contact.stiffness == 2000.0
    top = 0.9 + 0.05
    assert contact.penetration(np.array([1.0, 0.0, top + 0.01])) == 0.0  # above
    assert contact.penetration(np.array([1.0, 0.0, top - 0.004])) == pytest.approx(0.004)
    np.testing.assert_allclose(
        contact.force_on_tool(np.array([1.05, 0.02, top - 0.004])), [0, 0, 8.0], atol=1e-9
    )
    # outside the patch radius, or deeper than the contact depth: no contact
    assert contact.penetration(np.array([1.2, 0.0, top - 0.004])) == 0.0
    assert contact.penetration(np.array([1.0, 0.0, top - 0.06])) == 0.0
    # the reaction, what the tool exerts on the surface, points into it
    np.testing.assert_allclose(
        tool_force([contact], np.array([1.0, 0.0, top - 0.004])), [0, 0, -8.0], atol=1e-9
    )


def test_surface_stiffness_overrides_the_default_and_tilts_with_the_object():
    pose = Pose.from_rpy([0, 0, 0], [0.5, 0, 0])
    contact = SpringContact.from_surface(_surface(stiffness=500.0), pose, 2000.0)
    assert contact.stiffness == 500.0
    np.testing.assert_allclose(contact.normal, pose.rotation @ [0, 0, 1], atol=1e-12)


def test_pressing_down_is_a_negative_height_force():
    # tool at the oven's axis distance 0.1, blade horizontal; force 8 N straight down
    rotation = np.eye(3)
    position = np.array([0.1, 0.0, 0.045])
    forces = chain_forces(CYL, rotation, position, np.eye(3), np.array([0.0, 0.0, -8.0]))
    assert forces[2] == pytest.approx(-8.0)  # height
    np.testing.assert_allclose(forces[[0, 1]], 0.0, atol=1e-9)  # no angle/distance force


def _press_step(chain, position_range=(0.02, 0.09), force_range=(-12.0, -8.0)):
    press = chain(
        CYL,
        "oven",
        {"height": position_range, "distance": (0.0, 0.14)},
        forces={"height": force_range},
        action="press",
    )
    level = chain(CYL, "world", {"roll": (-0.05, 0.05), "yaw": (-0.05, 0.05)}, mode=Mode.KEEP)
    return ConstraintSet.build("press", [press, level])


def _start_above_the_oven(chain, robot, scene, height=(0.06, 0.07), tolerance=0.015):
    """A configuration with the blade horizontal at ``height`` [m] (± ``tolerance``) over the
    oven's centre (its top surface is at 0.05 m)."""
    above = chain(
        CYL,
        "oven",
        {"height": height, "distance": (0.08, 0.12)},
    )
    level = chain(CYL, "world", {"roll": (-0.02, 0.02), "yaw": (-0.02, 0.02)})
    # the blade 1-2 cm over the oven puts the straight handle's underside (radius 12 mm) within
    # the 10 mm safety distance of the collision dampers: this set-up runs without them
    options = ExecutionOptions(completion_linear=tolerance, collisions=False)
    report = execute([ConstraintSet.build("above", [above, level])], robot, scene, options)
    assert report.reached
    return report.q_final


def test_force_control_reaches_the_desired_force_within_the_position_range(
    make_chain, robot, scene
):
    q = _start_above_the_oven(make_chain, robot, scene)
    options = ExecutionOptions(contact_stiffness=2000.0)
    controller = StepController(_press_step(make_chain), robot, scene, options)
    heights, forces = [], []
    for _ in range(800):  # 4 s
        qdot = controller.command(q)
        q = q + qdot * options.dt
        heights.append(controller.chain_values(0)[2])
        forces.append(controller.forces[0][2])
    assert controller.chains[0].constraint.object == "oven"
    heights, forces = np.array(heights), np.array(forces)
    # the spring is reached and the force settles at the range [-12, -8] N: like a position in
    # Eq. 2a it approaches the range's nearest end (-8 N) and stays there (well within the 1 N
    # completion tolerance) ...
    assert forces[0] == 0.0
    assert np.all((forces[-200:] >= -12.0) & (forces[-200:] <= -8.0 + 0.1))
    # ... while the height never leaves its position range [0.02, 0.09] m
    assert heights.min() >= 0.02 and heights.max() <= 0.09
    # and it is the spring that pushes back: penetration = force / k below the top (0.05 m)
    assert heights[-1] == pytest.approx(0.05 + forces[-1] / 2000.0, abs=1e-6)


def test_position_range_has_priority_over_the_force(make_chain, robot, scene):
    """A force that needs more penetration than the range allows is not reached."""
    q = _start_above_the_oven(make_chain, robot, scene)
    options = ExecutionOptions(contact_stiffness=2000.0, step_timeout=2.0)
    # 40 N would need 2 cm penetration; the range stops the tool 0.4 cm below the top
    step = _press_step(make_chain, position_range=(0.036, 0.09), force_range=(-45.0, -40.0))
    report = execute([step], robot, scene, options, q_start=q)
    press = report.steps[0]
    assert not press.reached
    height = next(a for a in press.chains[0].axes if a.axis == "height")
    assert height.value >= 0.036 - 1e-9
    assert height.force > -40.0  # not pressed as hard as asked


def test_force_is_reported_per_axis(make_chain, robot, scene):
    q = _start_above_the_oven(make_chain, robot, scene)
    report = execute([_press_step(make_chain)], robot, scene, q_start=q)
    step = report.steps[0]
    assert step.reached
    height = next(a for a in step.chains[0].axes if a.axis == "height")
    assert height.force_range is not None and height.force_range.lo == -12.0
    assert -13.0 <= height.force <= -7.0  # completion tolerance of 1 N
    distance = next(a for a in step.chains[0].axes if a.axis == "distance")
    assert distance.force_range is None


@pytest.mark.parametrize(
    "start",
    [(0.064, 0.066), (0.08, 0.085)],
    ids=["in the range's margin band", "above the position range"],
)
def test_pressing_down_onto_the_oven_reaches_the_force_range_from_outside_the_dead_zone(
    start, make_chain, robot, scene
):
    """Position range [0.04, 0.07] m (dead zone [0.05, 0.06]), the oven's top at 0.05 m: the
    force [-12, -8] N needs 4-6 mm of spring, below the dead zone but inside the range."""
    q = q_start = _start_above_the_oven(make_chain, robot, scene, height=start, tolerance=0.001)
    options = ExecutionOptions(contact_stiffness=2000.0)
    step = _press_step(make_chain, position_range=(0.04, 0.07), force_range=(-12.0, -8.0))
    controller = StepController(step, robot, scene, options)
    heights, forces = [], []
    for _ in range(600):  # 3 s
        qdot = controller.command(q)
        q = q + qdot * options.dt
        heights.append(controller.chain_values(0)[2])
        forces.append(controller.forces[0][2])
    heights, forces = np.array(heights), np.array(forces)
    assert heights[0] > 0.06 and forces[0] == 0.0  # above the surface, outside the dead zone
    assert (heights[0] <= 0.07) == (start[1] <= 0.07)  # in the band, or above the range
    inside = (forces >= -12.0) & (forces <= -8.0)
    first = int(np.argmax(inside))
    assert inside[first] and first * options.dt < 2.5  # reached within 2.5 s ...
    assert inside[first:].all()  # ... and kept
    # it aims 1 N (the force margin) inside the range and settles there
    assert forces[-1] == pytest.approx(-9.0, abs=0.2)
    # the position range is never left once entered (from the band it is never left at all)
    entered = int(np.argmax(heights <= 0.07))
    assert heights[entered:].min() >= 0.04 and heights[entered:].max() <= 0.07
    assert heights[-1] == pytest.approx(0.05 + forces[-1] / 2000.0, abs=1e-6)
    # the executor reports the step as reached
    report = execute([step], robot, scene, options, q_start=q_start)
    assert report.steps[0].reached and report.steps[0].time < 2.5
