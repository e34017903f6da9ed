"""The baselines of ``bench/controller.py``: one Pink step and one mink step (update +
``solve_ik`` with daqp) towards the blade's pose, on the same robot model (mink on MuJoCo's
import of the same URDF). The leading underscore keeps ``bench/collect.py`` from running it.
"""

from __future__ import annotations

import re
from pathlib import Path

#: the task frame of every series: the spatula's blade
TOOL = "spatula.blade"
#: Pink's Tikhonov damping. Its default (1e-12) leaves daqp without a solution at about one
#: configuration in ten (the Hessian of a 6-row task on 7 joints is singular); 1e-6 never fails.
PINK_DAMPING = 1e-6


def pink_step(robot, final, dt):
    """One Pink step (update + solve_ik) towards the blade's pose at ``final``, and a counter
    of the configurations where daqp found no solution."""
    import pink
    from pink.exceptions import NoSolutionFound
    from pink.tasks import FrameTask

    configuration = pink.Configuration(robot.model, robot.model.createData(), final)
    task = FrameTask(TOOL, position_cost=1.0, orientation_cost=1.0)
    task.set_target(configuration.get_transform_frame_to_world(TOOL).copy())
    failures = [0]

    def solve(q):
        try:
            return pink.solve_ik(
                configuration, [task], dt, solver="daqp", damping=PINK_DAMPING, safety_break=False
            )
        except NoSolutionFound:  # daqp gives up at some configurations on a joint limit
            failures[0] += 1
            return None

    def step(q):
        configuration.update(q)
        return solve(q)

    def solve_at_final(q):
        return solve(q)

    return step, solve_at_final, configuration, failures


def mujoco_arm(robot):
    """The bundled arm as a MuJoCo model: MuJoCo's URDF importer on the same URDF file."""
    import mujoco

    text = Path(robot.source).read_text()
    options = '<mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>'
    text = re.sub(r"(<robot[^>]*>)", r"\1" + options, text, count=1)
    return mujoco.MjModel.from_xml_string(text)


def mink_step(robot, final, dt):
    """One mink step (update + solve_ik) towards the blade's pose at ``final``; failures."""
    import mink

    model = mujoco_arm(robot)
    configuration = mink.Configuration(model)
    configuration.update(final)
    task = mink.FrameTask(TOOL, "body", position_cost=1.0, orientation_cost=1.0)
    task.set_target(configuration.get_transform_frame_to_world(TOOL, "body"))
    names = [model.joint(i).name for i in range(model.njnt)]
    velocity = dict(zip(names, robot.velocity_limit.tolist(), strict=True))
    limits = [mink.ConfigurationLimit(model), mink.VelocityLimit(model, velocity)]
    failures = [0]

    def step(q):
        configuration.update(q)
        try:
            return mink.solve_ik(
                configuration, [task], dt, "daqp", damping=PINK_DAMPING, limits=limits
            )
        except mink.NoSolutionFound:
            failures[0] += 1
            return None

    return step, failures
