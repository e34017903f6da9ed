"""A slow flip that lands upside down on the oven: rake the pancake back, then lever it (issue 10).

``scripts/physics_slow_flips.py`` found that a lever (the blade under the near rim, turned tip
down about the far rim) turns the pancake over at any speed, but drops it off the oven: a rigid
pancake turned over its rim lands with its centre one diameter (0.14 m) further, and from the
oven's centre that is the oven's 0.15 m edge. So first move it back by about a radius. A blade
cannot pull a pancake by friction (the same 0.4 on every contact), but it can *rake* it: set
down tip down beyond the far rim and drawn back, its underside presses the rim down and back.
Same MuJoCo model and scripted blade (no arm) as the other two scripts. Positions are along the
line the blade comes from (world +x at the paper scene's nominal pose; oven and pancake are
round, so the geometry is the same for any oven pose), relative to the pancake's *original*
centre, which is all the controller knows (its pancake does not move):

1. rake: the blade tilted ``tilt`` [rad] tip down, its tip's lower edge 1 mm above the oven and
   ``beyond`` [m] past the far rim (lowered 5 cm in 0.5 s), drawn back ``back`` [m] at
   ``speed`` [m/s]; this moves the pancake back by about ``back`` − 0.015 m (measured);
2. hop: lifted 8 cm and put down flat on the oven with its tip 3 mm before the raked pancake's
   near rim ``rim`` [m] (1.5 s), then slid ``under`` [m] under it at ``insert`` [m/s];
3. lever: turned tip down by ``angle`` [rad] about the line on the oven ``pivot`` [m] past the
   original centre (the raked pancake's far rim), in ``turn`` [s] along the arc; or, with
   ``waypoints`` N, along N straight chords between points of that arc, each approached as
   Eq. 2a does (speed = ``gain`` × remaining error, 1 s each: one controller step per chord);
4. ``push`` [m] forward in 0.5 s (a lever stopped short of 90° stands the pancake up; the push
   tips it over), withdraw 0.1 m back and up in 0.5 s, settle 1.5 s.

    .venv/bin/python scripts/physics_rake_lever.py          # one line per motion, ~15 s
    .venv/bin/python scripts/physics_rake_lever.py --figure docs/figures/physics_rake_lever.png

Each line: the pancake's final normal z, on the oven (the replay's test), flipped, its centre's
distance [m] from the oven's axis at the end (the oven's radius is 0.15 m), and where it was
after the rake and the insertion (x [m, world]; the original centre is at the oven's axis).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from physics_motions import BLADE, HALF_LENGTH, simulate
from physics_slow_flips import _geometry, _ry, _smooth, draw_motion

HALF_THICKNESS = BLADE[2] / 2
RAKE_SHORTFALL = 0.015  # [m] the rake moves the pancake back by ``back`` minus this (measured)


@dataclass(frozen=True)
class RakeLever:
    """The motion of the module docstring; lengths [m], angles [rad], times [s], speeds
    [m/s]; ``rim`` and ``pivot`` default to where the rake leaves the near and far rim."""

    tilt: float = 0.5
    beyond: float = 0.01
    back: float = 0.065
    speed: float = 0.1
    rim: float | None = None
    under: float = 0.035
    insert: float = 0.3
    pivot: float | None = None
    angle: float = np.radians(110)
    turn: float = 2.0
    waypoints: int = 0
    gain: float = 4.0
    push: float = 0.0

    def rims(self, radius: float) -> tuple[float, float]:
        """The raked pancake's near and far rim [m] from its original centre."""
        moved = self.back - RAKE_SHORTFALL
        near = -(radius + moved) if self.rim is None else self.rim
        far = radius - moved if self.pivot is None else self.pivot
        return near, far


def _blade_at(tilt: float, tip_x: float, top: float) -> tuple[float, float]:
    """The blade centre's x and z [m] for its tip's lower edge at ``tip_x``, 1 mm above
    ``top``, tilted ``tilt`` [rad] tip down."""
    corner = _ry(tilt) @ np.array([HALF_LENGTH, 0.0, -HALF_THICKNESS])
    return tip_x - corner[0], top + 0.001 - corner[2]


def _lever_pose(m: RakeLever, lying, hinge, t: float) -> tuple[np.ndarray, float]:
    """The blade centre [m] and its tilt [rad] ``t`` [s] into the lever."""
    if not m.waypoints:
        a = m.angle * _smooth(t / m.turn)
        return hinge + _ry(a) @ (lying - hinge), a
    k = min(int(t), m.waypoints - 1)
    f = 1.0 - np.exp(-m.gain * (t - k))
    a0, a1 = m.angle * k / m.waypoints, m.angle * (k + 1) / m.waypoints
    p0, p1 = (hinge + _ry(a) @ (lying - hinge) for a in (a0, a1))
    return p0 + (p1 - p0) * f, a0 + (a1 - a0) * f


def rake_lever(scene, m: RakeLever = RakeLever(), frames=None):
    """Simulate ``m``; returns :func:`simulate`'s (normal z, on the oven, positions seen)."""
    top, pancake = _geometry(scene)
    radius = scene.objects["pancake"].shape.radius
    near, far = m.rims(radius)
    y = pancake[1]
    rake_x, rake_z = _blade_at(m.tilt, pancake[0] + radius + m.beyond, top)
    start = np.array([*_blade_at(0.0, pancake[0] + near - 0.003, top)])
    start = np.array([start[0], y, start[1]])
    lying = start + np.array([m.under + 0.003, 0.0, 0.0])
    hinge = np.array([pancake[0] + far, y, top])
    raked = np.array([rake_x - m.back, y, rake_z])
    times = np.cumsum([0.5, m.back / m.speed, 1.5, (m.under + 0.003) / m.insert])
    turn = m.waypoints or m.turn

    def command(t: float):
        if t < times[0]:
            return np.array([rake_x, y, rake_z + 0.05 * (1 - _smooth(t / times[0]))]), _ry(m.tilt)
        if t < times[1]:
            s = _smooth((t - times[0]) / (times[1] - times[0]))
            return np.array([rake_x - m.back * s, y, rake_z]), _ry(m.tilt)
        if t < times[2]:
            g = _smooth(1.25 * (t - times[1]) / 1.5)
            hop = 0.08 * np.sin(np.pi * min(1.25 * (t - times[1]) / 1.5, 1.0))
            return raked + (start - raked) * g + [0, 0, hop], _ry(m.tilt * (1 - g))
        if t < times[3]:
            return start + (lying - start) * (t - times[2]) / (times[3] - times[2]), np.eye(3)
        position, tilt = _lever_pose(m, lying, hinge, min(t - times[3], turn))
        after = t - times[3] - turn
        position = position + _smooth(after / 0.5) * np.array([m.push, 0.0, 0.0])
        position = position + _smooth((after - 0.5) / 0.5) * np.array([-0.1, 0.0, 0.1])
        return position, _ry(tilt)

    duration = times[3] + turn + 1.0 + 1.5
    moments = (("raked", times[1]), ("inserted", times[3]), ("end", duration - 0.01))
    return simulate(scene, command, duration, moments, frames)


MOTIONS = (
    RakeLever(),  # the default: 110° along the arc in 2 s
    RakeLever(back=0.055),
    RakeLever(back=0.075),
    RakeLever(back=0.055, pivot=0.01),  # the pivot 1.5 cm inside the raked pancake's far rim
    RakeLever(pivot=0.01),
    RakeLever(pivot=0.03),
    RakeLever(back=0.075, pivot=0.03),
    RakeLever(speed=0.05),
    RakeLever(tilt=0.3),
    RakeLever(tilt=0.8),
    RakeLever(insert=1.0),
    RakeLever(insert=0.1),
    RakeLever(angle=np.radians(95)),
    RakeLever(angle=np.radians(135)),
    RakeLever(turn=1.0),
    RakeLever(turn=4.0),
    RakeLever(angle=np.radians(80), push=0.04),  # stays below 90°: the push tips it over
    RakeLever(angle=np.radians(85), push=0.03),
    RakeLever(waypoints=1),  # one straight chord (one controller step)
    RakeLever(waypoints=2),
    RakeLever(waypoints=3),
    RakeLever(waypoints=4),
    RakeLever(waypoints=6),
    RakeLever(waypoints=3, angle=np.radians(80), push=0.04),
    RakeLever(waypoints=4, angle=np.radians(80), push=0.04),
    RakeLever(waypoints=4, back=0.075),
)


def outcome(scene, m: RakeLever) -> tuple[float, bool, bool, float, dict]:
    """(normal z, on the oven, flipped, the centre's distance [m] from the oven's axis at the
    end, positions seen) of motion ``m``."""
    normal_z, on_oven, seen = rake_lever(scene, m)
    axis = scene.object_pose("oven").translation
    off_axis = float(np.hypot(seen["end"][0] - axis[0], seen["end"][1] - axis[1]))
    return normal_z, on_oven, normal_z < 0 and on_oven, off_axis, seen


def _changed(m: RakeLever) -> dict:
    default = RakeLever()
    return {k: round(float(v), 3) for k, v in vars(m).items() if v != getattr(default, k)}


def _figure(scene, path: str) -> None:
    """The default motion frame by frame (docs/figures/physics_rake_lever.png)."""
    title = (
        "scripted rake + lever: tip down beyond the far rim, drawn back 6.5 cm at 0.1 m/s; 3.5 cm "
        "under the near rim; turned 110 deg in 2 s about the far rim: upside down on the oven"
    )
    draw_motion(scene, path, lambda frames: rake_lever(scene, RakeLever(), frames), title)


def main() -> None:
    import argparse

    from symbolink.controller import load_robot
    from symbolink.evaluation.scenes import choose_scene, load_choice

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--figure", metavar="F.png", help="frames of the default motion")
    args = parser.parse_args()
    _, scene = load_choice(choose_scene(None, None), load_robot(None))
    if args.figure:
        _figure(scene, args.figure)
        return
    flipped = 0
    for m in MOTIONS:
        normal_z, on_oven, flip, off_axis, seen = outcome(scene, m)
        flipped += flip
        print(
            f"{_changed(m) or 'default'}: normal_z={normal_z:+.2f} on_oven={on_oven} "
            f"flipped={flip} off_axis={off_axis:.3f} m raked_x={seen['raked'][0]} "
            f"inserted_x={seen['inserted'][0]}",
            flush=True,
        )
    print(f"flipped on the oven: {flipped} of {len(MOTIONS)}")


if __name__ == "__main__":
    main()
