"""Flips within the arm's reach of speed, and a slide the handle's dampers allow? (issue 10)

``scripts/physics_motions.py`` found that the physics check's pancake flips only when the blade
turns it at 4-6 rad/s, which the arm's joint velocity limits do not allow with the authors' tool
mount (2.2-2.5 rad/s), after a slide at ~1 m/s that the handle's collision dampers do not allow.
This script tries, in the same MuJoCo model and with the same scripted blade (no arm), what a
slower arm could do instead (docs/evaluation.md, "Physics"):

* ``wedge``: the slide with the blade tilted ``tilt`` [rad] (default 15°) tip down (its tip's
  lower edge ``gap`` [m] above the oven; the handle then passes higher over the oven's rim and
  the pancake), at ``speed`` [m/s] until the tip is 5 cm past the pancake's axis, then a 0.2 m
  lift in 1 s that levels the blade (after the lift z > 0.9 m: the pancake is on the blade);
* ``tilt_off``: the flipping slide of ``physics_motions.py`` (blade on the oven, 1.3 m/s), a
  lift of ``lift`` [m] in 1 s, then a tilt by ``angle`` [rad] in ``turn`` [s] (smooth: the peak
  rate is pi/2 times the mean) about the blade's long axis (``axis`` "x") or its cross axis
  ("y", tip down), held: the pancake slides off the low edge and tumbles;
* ``lever``: no toss: the blade slid (1 m/s) until its tip is ``reach`` [m] past the pancake's
  axis (negative: under the near rim only), then turned tip down by ``angle`` [rad] (default
  110°) in ``turn`` [s] about the line on the oven's surface ``pivot`` [m] past the axis (the
  far rim), so that it lifts the near rim and the pancake stands up on its far rim and falls
  over it; then the blade withdraws back and up.

    .venv/bin/python scripts/physics_slow_flips.py          # one line per motion, ~5 s
    .venv/bin/python scripts/physics_slow_flips.py --grid   # tipping off the tip: a grid
    .venv/bin/python scripts/physics_slow_flips.py --figure docs/figures/physics_lever_flip.png

Each line: the pancake's final normal z, whether it rests on the oven (the replay's test),
flipped, and its centre [m, world] at named moments ("end": the last step), beside the oven's
axis.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from physics_motions import BLADE, HALF_LENGTH, _rx, simulate

HALF_THICKNESS = BLADE[2] / 2


def _ry(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])  # a > 0 turns the blade's tip down


def _smooth(f: float) -> float:
    f = min(max(f, 0.0), 1.0)
    return (1.0 - np.cos(np.pi * f)) / 2.0


def _geometry(scene):
    """The oven's top surface height and the pancake's centre [m, world]."""
    oven = scene.object_pose("oven").translation
    top = oven[2] + scene.objects["oven"].shape.height / 2
    return top, scene.object_pose("pancake").translation


def wedge(scene, tilt=0.26, speed=0.5, gap=0.001):
    top, pancake = _geometry(scene)
    tilted = _ry(tilt)
    corner = tilted @ np.array([HALF_LENGTH, 0.0, -HALF_THICKNESS])  # the tip's lower edge
    z = top + gap - corner[2]
    start, end = pancake[0] - 0.14, pancake[0] + 0.05 - corner[0]
    slide = (end - start) / speed

    def command(t):
        if t < slide:
            return np.array([start + (end - start) * t / slide, pancake[1], z]), tilted
        s = _smooth(t - slide)
        return np.array([end, pancake[1], z + 0.2 * s]), _ry(tilt * (1.0 - s))

    moments = (("after slide", slide), ("after lift", slide + 1.0))
    return simulate(scene, command, slide + 1.0, moments)


def tilt_off(scene, lift=0.1, axis="x", angle=0.8, turn=0.6):
    top, pancake = _geometry(scene)
    start, end, slide = pancake[0] - 0.14, pancake[0], 0.15
    z = top + HALF_THICKNESS
    turn_about = _rx if axis == "x" else _ry

    def command(t):
        if t < slide:
            return np.array([start + (end - start) * t / slide, pancake[1], z]), np.eye(3)
        up = lift * _smooth(t - slide)
        return np.array([end, pancake[1], z + up]), turn_about(
            angle * _smooth((t - slide - 1) / turn)
        )

    duration = slide + 2.0 + turn + 1.5
    moments = (("after slide", slide), ("after lift", slide + 1.0), ("end", duration - 0.01))
    return simulate(scene, command, duration, moments)


def lever(scene, reach=-0.035, angle=1.92, turn=2.0, pivot=0.07, frames=None):
    top, pancake = _geometry(scene)
    z = top + HALF_THICKNESS + 0.0005
    start, end = pancake[0] - 0.14, pancake[0] + reach - HALF_LENGTH
    slide = (end - start) / 1.0
    hinge = np.array([pancake[0] + pivot, pancake[1], top])
    lying = np.array([end, pancake[1], z])

    def command(t):
        if t < slide:
            return np.array([start + (end - start) * t / slide, pancake[1], z]), np.eye(3)
        turned = _ry(angle * _smooth((t - slide) / turn))
        away = _smooth((t - slide - turn) / 0.5) * np.array([-0.1, 0.0, 0.1])
        return hinge + turned @ (lying - hinge) + away, turned

    duration = slide + turn + 0.5 + 1.5
    moments = (("after slide", slide), ("standing", slide + turn * 0.8), ("end", duration - 0.01))
    return simulate(scene, command, duration, moments, frames)


MOTIONS = (
    (wedge, {"tilt": 0.0, "speed": 0.5}),  # lying flat: pushed
    (wedge, {"tilt": 0.0, "speed": 0.7}),
    (wedge, {"tilt": np.radians(10), "speed": 0.5}),
    (wedge, {"tilt": np.radians(15), "speed": 0.5}),
    (wedge, {"tilt": np.radians(15), "speed": 0.5, "gap": 0.002}),
    (wedge, {"tilt": np.radians(20), "speed": 0.5}),
    (wedge, {"tilt": np.radians(20), "speed": 0.7}),
    (wedge, {"tilt": np.radians(25), "speed": 0.7}),
    (wedge, {"tilt": np.radians(25), "speed": 1.0}),
    (tilt_off, {"axis": "x", "lift": 0.05, "angle": 0.8}),
    (tilt_off, {"axis": "x", "lift": 0.1, "angle": 0.8}),
    (tilt_off, {"axis": "x", "lift": 0.2, "angle": 1.2}),
    (tilt_off, {"axis": "y", "lift": 0.1, "angle": 0.8}),
    (tilt_off, {"axis": "y", "lift": 0.2, "angle": 1.2, "turn": 0.6}),  # 2 rad/s on average
    (tilt_off, {"axis": "y", "lift": 0.2, "angle": 1.2, "turn": 0.3}),  # 4 rad/s: flips
    (lever, {}),
    (lever, {"angle": np.radians(92)}),
    (lever, {"angle": np.radians(88)}),
    (lever, {"reach": -0.03, "pivot": 0.072, "angle": np.radians(92)}),
    (lever, {"reach": 0.05, "pivot": 0.08, "angle": np.radians(100)}),
)


def _grid(scene) -> None:
    """Tipping off the tip (``tilt_off`` about "y") over heights, angles and times: one line
    per height and angle; F = flipped on the oven, - = right side up on it, off = off it."""
    for lift in (0.1, 0.15, 0.2, 0.3):
        for angle in (0.8, 1.0, 1.2, 1.4):
            cells = []
            for turn in (0.3, 0.4, 0.5, 0.6, 0.8):
                normal_z, on_oven, _ = tilt_off(scene, lift=lift, axis="y", angle=angle, turn=turn)
                verdict = "off" if not on_oven else ("F" if normal_z < 0 else "-")
                cells.append(f"{angle / turn:.1f} rad/s {verdict}")
            print(f"lift {lift} m, angle {angle} rad: " + ", ".join(cells), flush=True)


def draw_motion(scene, path: str, motion, title: str) -> None:
    """Draw ``motion(frames)`` (a scripted motion that fills ``frames`` and returns
    :func:`simulate`'s triple with an "end" position) frame by frame to ``path``."""
    from pathlib import Path

    from symbolink.evaluation.physics import PhysicsResult
    from symbolink.evaluation.physics_figure import physics_frames_figure

    frames: list = []
    normal_z, on_oven, seen = motion(frames)
    result = PhysicsResult(normal_z < 0 and on_oven, normal_z, tuple(seen["end"]), on_oven)
    physics_frames_figure(Path(path), replace(result, frames=tuple(frames)), scene, title)


def _lever_figure(scene, path: str) -> None:
    """The default lever flip frame by frame (docs/figures/physics_lever_flip.png)."""
    title = (
        "scripted lever flip: blade 3.5 cm under the near rim, turned tip down 110 deg in 2 s "
        "about the far rim; the pancake stands up, falls over the rim and off the oven"
    )
    draw_motion(scene, path, lambda frames: lever(scene, frames=frames), title)


def main() -> None:
    import argparse

    from symbolink.controller import load_robot
    from symbolink.evaluation.scenes import choose_scene, load_choice

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--grid", action="store_true", help="the tip-off grid (~15 s)")
    parser.add_argument("--figure", metavar="F.png", help="frames of the default lever flip")
    args = parser.parse_args()
    _, scene = load_choice(choose_scene(None, None), load_robot(None))
    if args.grid:
        _grid(scene)
        return
    if args.figure:
        _lever_figure(scene, args.figure)
        return
    oven = scene.object_pose("oven").translation
    for motion, arguments in MOTIONS:
        normal_z, on_oven, seen = motion(scene, **arguments)
        shown = {
            k: (float(round(v, 3)) if isinstance(v, float) else v) for k, v in arguments.items()
        }
        print(
            f"{motion.__name__} {shown}: normal_z={normal_z:+.2f} on_oven={on_oven} "
            f"flipped={normal_z < 0 and on_oven} {seen} (oven axis at {oven.round(3).tolist()})",
            flush=True,
        )


if __name__ == "__main__":
    main()
