"""The physics check: replay a trial's commanded motion in MuJoCo with a real (rigid) pancake.

The kinematic evaluation only says the blade reached its ranges. Here the blade follows the
commanded joint trajectory (its pose from the arm's forward kinematics at every physics step,
joints interpolated linearly between the controller's samples) and the pancake is a free body
resting on the oven; the pancake counts as *flipped* when, after the motion and
``settle`` seconds, it lies upside down (its normal's world z < 0) on the oven (centre within
the oven's radius, at most ``on_oven_height`` above its top).

Model (``PhysicsParameters``; docs/evaluation.md): the oven a static cylinder; the pancake a
flattened ellipsoid (semi-axes radius, radius, height/2: a thin, rounded edge a blade can slide
under, as a real pancake's), mass ``pancake_mass`` [kg]; the blade a 3-mm box welded (soft
weld, time constant ``weld_time`` [s]) to a mocap target that carries the commanded pose, so
the blade has real velocities in contacts. Only the blade is simulated, not the arm's links
(the kinematic check already reports whether they collide). Sliding friction ``friction`` on
every contact pair; MuJoCo's default soft contacts; time step ``timestep`` [s].
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from symbolink.controller import RobotModel, Scene


@dataclass(frozen=True)
class PhysicsParameters:
    """Units: kg, m, s. Friction is MuJoCo's sliding coefficient (dimensionless)."""

    pancake_mass: float = 0.08
    friction: float = 0.4
    blade_mass: float = 0.1
    timestep: float = 0.002
    weld_time: float = 0.01
    settle: float = 1.5
    on_oven_height: float = 0.03


@dataclass(frozen=True)
class PhysicsResult:
    """Outcome of one replay: ``flipped``, the pancake's final normal z and centre [m], and
    (when asked) frames of the blade and pancake poses for a figure."""

    flipped: bool
    normal_z: float
    centre: tuple[float, float, float]
    on_oven: bool
    frames: tuple[dict[str, np.ndarray], ...] = ()


def _mjcf(scene: Scene, blade_frame_size: Sequence[float], params: PhysicsParameters) -> str:
    oven = scene.object_pose("oven").translation
    oven_shape = scene.objects["oven"].shape
    pancake_shape = scene.objects["pancake"].shape
    pancake = scene.object_pose("pancake").translation
    top = oven[2] + oven_shape.height / 2
    r, h = pancake_shape.radius, pancake_shape.height
    bx, by, bz = (v / 2 for v in blade_frame_size)
    mu = f"{params.friction} 0.005 0.0001"
    return f"""
<mujoco model="pancake-check">
  <option timestep="{params.timestep}" gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="oven" type="cylinder" size="{oven_shape.radius} {oven_shape.height / 2}"
          pos="{oven[0]} {oven[1]} {oven[2]}" friction="{mu}"/>
    <body name="pancake" pos="{pancake[0]} {pancake[1]} {top + h / 2}">
      <freejoint/>
      <geom name="pancake" type="ellipsoid" size="{r} {r} {h / 2}" mass="{params.pancake_mass}"
            friction="{mu}"/>
    </body>
    <body name="target" mocap="true"/>
    <body name="blade">
      <freejoint/>
      <geom name="blade" type="box" size="{bx} {by} {bz}" mass="{params.blade_mass}"
            friction="{mu}"/>
    </body>
  </worldbody>
  <equality>
    <weld body1="target" body2="blade" solref="{params.weld_time} 1"/>
  </equality>
</mujoco>
"""


def _quaternion_wxyz(rotation: np.ndarray) -> np.ndarray:
    import mujoco

    out = np.empty(4)
    mujoco.mju_mat2Quat(out, np.ascontiguousarray(rotation, dtype=float).ravel())
    return out


def replay(
    robot: RobotModel,
    scene: Scene,
    times: np.ndarray,
    q: np.ndarray,
    *,
    blade_frame: str = "spatula.blade",
    blade_size: Sequence[float] = (0.10, 0.08, 0.003),
    params: PhysicsParameters = PhysicsParameters(),
    frame_every: float | None = None,
) -> PhysicsResult:
    """Replay joint samples ``q`` (n, nq) [rad] at ``times`` (n,) [s] (increasing) with the
    robot mounted as in ``scene``; ``frame_every`` [s] keeps poses for a figure."""
    import mujoco

    times = np.asarray(times, dtype=float)
    q = np.asarray(q, dtype=float)
    mounted = robot.with_base(scene.base.rotation, scene.base.translation)
    model = mujoco.MjModel.from_xml_string(_mjcf(scene, blade_size, params))
    data = mujoco.MjData(model)
    blade_body = model.body("blade").id
    blade_qpos = model.jnt_qposadr[model.body_jntadr[blade_body]]
    pancake_body = model.body("pancake").id

    def command(t: float) -> tuple[np.ndarray, np.ndarray]:
        qt = np.array([np.interp(t, times, q[:, j]) for j in range(q.shape[1])])
        rotation, position = mounted.frame_pose(qt, blade_frame)
        return position, _quaternion_wxyz(rotation)

    position, quaternion = command(times[0])
    data.mocap_pos[0], data.mocap_quat[0] = position, quaternion
    data.qpos[blade_qpos : blade_qpos + 3] = position
    data.qpos[blade_qpos + 3 : blade_qpos + 7] = quaternion
    mujoco.mj_forward(model, data)
    end = times[-1] + params.settle
    frames: list[dict[str, np.ndarray]] = []
    next_frame = 0.0
    while data.time < end:
        data.mocap_pos[0], data.mocap_quat[0] = command(min(data.time, times[-1]))
        mujoco.mj_step(model, data)
        if frame_every is not None and data.time >= next_frame:
            frames.append(snapshot_frame(data, blade_body, pancake_body))
            next_frame += frame_every
    rotation = data.xmat[pancake_body].reshape(3, 3)
    centre = data.xpos[pancake_body].copy()
    on_oven = resting_on_oven(scene, centre, params)
    normal_z = float(rotation[2, 2])
    return PhysicsResult(
        normal_z < 0 and on_oven,
        normal_z,
        tuple(float(v) for v in centre),  # type: ignore[arg-type]
        on_oven,
        tuple(frames),
    )


def resting_on_oven(scene: Scene, centre: np.ndarray, params: PhysicsParameters) -> bool:
    """Whether a pancake centred at ``centre`` [m, world] lies on the oven: within the oven's
    radius of its axis and between 5 mm below and ``params.on_oven_height`` above its top."""
    oven = scene.object_pose("oven").translation
    shape = scene.objects["oven"].shape
    top = oven[2] + shape.height / 2
    return bool(
        np.hypot(*(centre[:2] - oven[:2])) <= shape.radius
        and top - 0.005 <= centre[2] <= top + params.on_oven_height
    )


def snapshot_frame(data, blade_body: int, pancake_body: int) -> dict[str, np.ndarray]:
    """One frame of a replay: simulated time [s], blade and pancake positions [m] and
    rotation matrices in the world frame (what the frame-by-frame figure draws)."""
    return {
        "time": np.array(data.time),
        "blade_pos": data.xpos[blade_body].copy(),
        "blade_mat": data.xmat[blade_body].reshape(3, 3).copy(),
        "pancake_pos": data.xpos[pancake_body].copy(),
        "pancake_mat": data.xmat[pancake_body].reshape(3, 3).copy(),
    }
