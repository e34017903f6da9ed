"""Which blade motion flips the pancake in the physics check's MuJoCo model? (issue 10)

The blade follows a scripted pose (no arm, no controller) in exactly the model of
``evaluation/physics.py`` (same MJCF, parameters and flipped criterion), at the paper scene's
nominal pose: slide horizontally along world +x, the blade's centre from 0.14 m before the
pancake's axis until its tip is ``reach`` [m] past the axis, in ``slide`` [s] (or, with
``gain``, converging as the controller's Eq. 2a does: speed = gain x remaining distance), the
blade's centre ``height`` [m] above the oven's top (the blade is 3 mm thick: 0.0015 = lying on
the oven); lift 0.2 m in 1 s; turn about the blade's long axis by ``angle`` [rad] in ``turn``
[s] (with ``gain``: converging at that rate); hold; settle 1.5 s.

    .venv/bin/python scripts/physics_motions.py [N]   # the first N motions (default all, ~1 min)
    .venv/bin/python scripts/physics_motions.py --figure F.png   # frames of the flipping slide

prints one line per motion: the pancake's final normal z, whether it is on the oven, flipped,
and where it was at the end of the slide and of the lift (z > 0.9 m: it was on the blade).
Figures: docs/evaluation.md (Results, "Physics").
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

BLADE = (0.10, 0.08, 0.003)
HALF_LENGTH = BLADE[0] / 2  # the blade frame is at its centre


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def simulate(scene, command, duration, moments=(), frames=None, params=None):
    """Drive the replay's blade along ``command(t) -> (position [m], rotation)`` for
    ``duration`` [s] in the MuJoCo model of ``evaluation/physics.py`` (nominal pose, no arm);
    returns the pancake's final normal z, whether it rests on the oven, and its position [m] at
    each of ``moments`` ((name, time [s]) pairs). ``frames`` (a list) gets a snapshot every
    0.1 s for a figure."""
    import mujoco
    from symbolink.evaluation.physics import (
        PhysicsParameters,
        _mjcf,
        _quaternion_wxyz,
        resting_on_oven,
        snapshot_frame,
    )

    params = params or PhysicsParameters()
    model = mujoco.MjModel.from_xml_string(_mjcf(scene, BLADE, params))
    data = mujoco.MjData(model)
    blade = model.body("blade").id
    address = model.jnt_qposadr[model.body_jntadr[blade]]
    body = model.body("pancake").id
    position, rotation = command(0.0)
    data.mocap_pos[0], data.mocap_quat[0] = position, _quaternion_wxyz(rotation)
    data.qpos[address : address + 3] = position
    data.qpos[address + 3 : address + 7] = data.mocap_quat[0]
    mujoco.mj_forward(model, data)
    seen = {}
    next_frame = 0.0
    while data.time < duration:
        position, rotation = command(data.time)
        data.mocap_pos[0], data.mocap_quat[0] = position, _quaternion_wxyz(rotation)
        mujoco.mj_step(model, data)
        for name, moment in moments:
            if name not in seen and data.time >= moment:
                seen[name] = data.xpos[body].round(3).tolist()
        if frames is not None and next_frame <= data.time <= duration - params.settle + 0.6:
            next_frame += 0.1
            frames.append(snapshot_frame(data, blade, body))
    normal_z = float(data.xmat[body][8])
    return normal_z, resting_on_oven(scene, data.xpos[body], params), seen


def run(
    scene,
    height=0.0015,
    reach=0.05,
    slide=0.15,
    angle=np.pi,
    turn=0.5,
    lift=0.2,
    gain=None,
    frames=None,
):
    """The motion of the module docstring; returns :func:`simulate`'s triple."""
    from symbolink.evaluation.physics import PhysicsParameters

    oven = scene.object_pose("oven").translation
    top = oven[2] + scene.objects["oven"].shape.height / 2
    pancake = scene.object_pose("pancake").translation
    start = pancake[0] - 0.14  # the blade centre where the approach leaves it
    end = pancake[0] + reach - HALF_LENGTH
    z = top + height

    def command(t: float) -> tuple[np.ndarray, np.ndarray]:
        x, up, a = end, lift, angle
        if t < slide and gain is not None:  # as the controller's Eq. 2a: speed = gain x error
            x, up, a = end + (start - end) * np.exp(-gain * t), 0.0, 0.0
        elif t < slide:
            x, up, a = start + (end - start) * t / slide, 0.0, 0.0
        elif t < slide + 1.0:
            up, a = lift * (t - slide), 0.0
        elif t < slide + 1.0 + turn and gain is not None:
            a = angle * (1.0 - np.exp(-gain * (t - slide - 1.0)))
        elif t < slide + 1.0 + turn:
            a = angle * (t - slide - 1.0) / turn
        return np.array([x, pancake[1], z + up]), _rx(a)

    moments = (("after slide", slide), ("after lift", slide + 1.0))
    duration = slide + 1.0 + turn + PhysicsParameters().settle
    return simulate(scene, command, duration, moments, frames)


MOTIONS = (
    # constant speed along the slide, a constant-rate turn over ``turn`` seconds
    {"height": 0.005, "reach": 0.05, "slide": 0.15},  # blade at the pancake's centre plane
    {"height": 0.0015, "reach": 0.01, "slide": 1.0},  # on the oven, slow, tip just past axis
    {"height": 0.0015, "reach": 0.05, "slide": 0.6},
    {"height": 0.0015, "reach": 0.05, "slide": 0.3},
    {"height": 0.0015, "reach": 0.05, "slide": 0.25},
    {"height": 0.0015, "reach": 0.05, "slide": 0.2},
    {"height": 0.0015, "reach": 0.05, "slide": 0.15},  # 0.19 m in 0.15 s: flips
    {"height": 0.0015, "reach": 0.03, "slide": 0.15},
    {"height": 0.0015, "reach": 0.0, "slide": 0.08},
    {"height": 0.0025, "reach": 0.05, "slide": 0.15},
    {"height": 0.0035, "reach": 0.05, "slide": 0.15},
    {"height": 0.0015, "reach": 0.05, "slide": 0.15, "angle": 0.6 * np.pi},  # the paper's angle
    {"height": 0.0015, "reach": 0.05, "slide": 0.15, "turn": 0.8},
    {"height": 0.0015, "reach": 0.05, "slide": 0.15, "angle": 0.6 * np.pi, "turn": 0.25},
    # as the controller's Eq. 2a: slide and turn converge at rate ``gain`` [1/s]
    {"height": 0.0015, "reach": 0.05, "slide": 1.5, "gain": 4.0, "angle": 0.6 * np.pi},
    {"height": 0.0015, "reach": 0.05, "slide": 1.5, "gain": 4.0},
    {"height": 0.0015, "reach": 0.15, "slide": 1.5, "gain": 4.0},
    {"height": 0.0015, "reach": 0.05, "slide": 1.0, "gain": 8.0},
    {"height": 0.0015, "reach": 0.05, "slide": 1.0, "gain": 12.0},
    {"height": 0.0015, "reach": 0.05, "slide": 1.0, "gain": 12.0, "angle": 0.6 * np.pi},
)


def _arguments():
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "n", nargs="?", type=int, default=len(MOTIONS), help="run the first N motions"
    )
    parser.add_argument("--figure", metavar="F.png", help="frames of the flipping slide")
    args = parser.parse_args()
    if not 0 < args.n <= len(MOTIONS):
        parser.error(f"N must be 1 to {len(MOTIONS)}, got {args.n}")
    return args


def main() -> None:
    args = _arguments()
    from symbolink.controller import load_robot
    from symbolink.evaluation.scenes import choose_scene, load_choice

    _, scene = load_choice(choose_scene(None, None), load_robot(None))
    if args.figure:
        from pathlib import Path

        from symbolink.evaluation.physics import PhysicsResult
        from symbolink.evaluation.physics_figure import physics_frames_figure

        frames: list[dict[str, np.ndarray]] = []
        normal_z, on_oven, _ = run(scene, frames=frames)
        result = PhysicsResult(normal_z < 0 and on_oven, normal_z, (0.0, 0.0, 0.0), on_oven)
        title = (
            "scripted: blade on the oven, 0.19 m in 0.15 s to 5 cm past the axis; "
            "lift 0.2 m; turn pi in 0.5 s"
        )
        physics_frames_figure(
            Path(args.figure), replace(result, frames=tuple(frames)), scene, title
        )
        return
    chosen = MOTIONS[: args.n]
    for motion in chosen:
        normal_z, on_oven, seen = run(scene, **motion)
        flipped = normal_z < 0 and on_oven
        print(f"{motion}: normal_z={normal_z:+.3f} on_oven={on_oven} flipped={flipped} {seen}")


if __name__ == "__main__":
    main()
