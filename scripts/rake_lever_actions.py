"""The ontology's rake-and-lever actions, computed from the geometry (issue 10, physics).

``ontologies/symbolink.owl`` holds these individuals (the actions of
``examples/pancake_lever.plan``, docs/evaluation.md "Physics"); this script is where their numbers
come from, so that they can be recomputed for another pancake, blade or rake:

* the rake: the blade tilted ``TILT`` [rad] tip down, its tip's lower edge 1.5 mm above the oven
  and 1 cm past the pancake's far rim, drawn back ``BACK`` [m]; rules on the grip frame
  (``spatula.grip``, 0.25 m behind the blade's centre along it), because the blade's own centre
  crosses the pancake's axis, where the cylindrical linkage's heading jumps by pi;
* the lever, about the line on the oven ``PIVOT_AHEAD`` [m] past the raked pancake's far rim
  (the rake moves it back ``MOVED`` [m], measured in the MuJoCo replay of the controller's
  motion): the blade lying with its tip 5 mm before the raked near rim, slid ``UNDER`` [m] under
  it, then turned tip down through 20°, 40° and 60° (the blade's centre) and 80° (the grip:
  the blade's centre is then 2 cm past the axis), pushed ``PUSH`` [m] further along the line
  (the blade's centre again, now on the far side, heading away from the axis) and lifted 10 cm.

    .venv/bin/python scripts/rake_lever_actions.py   # the rule values, as the ontology states them

(tests/kb/test_kb_rake_lever.py checks that the ontology states these values.)

Lengths [m] in the pancake's frame (origin at its centre, the blade coming from -x), angles [rad].
"""

from __future__ import annotations

import math

RADIUS, HALF_BLADE, HALF_THICKNESS, GRIP = 0.07, 0.05, 0.0015, 0.25  # [m]
TILT, BACK, MOVED, UNDER, PIVOT_AHEAD, PUSH = 0.5, 0.09, 0.051, 0.035, 0.03, 0.04
TOP = -0.005  # the oven's top surface [m] (the pancake is 10 mm thick)


def rake_grip() -> tuple[float, float]:
    """The grip's distance from the axis [m] at the start of the rake, and the blade centre's
    height [m] (tip's lower edge 1.5 mm above the oven, 1 cm past the far rim)."""
    c, s = math.cos(TILT), math.sin(TILT)
    tip = RADIUS + 0.01
    centre_x = tip - (HALF_BLADE * c - HALF_THICKNESS * s)
    centre_z = TOP + 0.0015 + HALF_BLADE * s + HALF_THICKNESS * c
    return -(centre_x - GRIP * c), centre_z


def lever_pose(degrees: float) -> dict[str, float]:
    """The blade's centre (distance, height) and the grip's, turned ``degrees`` tip down about
    the lever's line, from lying 1 mm above the oven slid under the raked near rim."""
    before = RADIUS + MOVED + 0.005 + HALF_BLADE  # the blade centre's distance, set down
    lying = (-(before - 0.005 - UNDER), TOP + 0.001 + HALF_THICKNESS)
    hinge = (RADIUS - MOVED + PIVOT_AHEAD, TOP)
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    rx, rz = lying[0] - hinge[0], lying[1] - hinge[1]
    x, z = hinge[0] + c * rx + s * rz, hinge[1] - s * rx + c * rz
    return {
        "roll": a,
        "distance": -x,
        "height": z,
        "grip distance": -(x - GRIP * c),
        "grip height": z + GRIP * s,
        "before": before,
        "under": before - 0.005 - UNDER,
    }


def rules() -> dict[str, dict[str, float]]:
    """Every action's rule values: ``{action: {axis: value}}``."""
    grip, height = rake_grip()
    out = {
        "reach beyond": {"distance": grip},
        "rake back": {"distance": grip + BACK},
        "tilt tip down": {"roll": TILT, "yaw": 0.0},
        "rake along": {"height": height},
        "before": {"distance": lever_pose(0)["before"]},
        "slide under the rim": {"distance": lever_pose(0)["under"]},
    }
    for name, degrees in (("lever up", 20), ("lever higher", 40), ("lever steeper", 60)):
        pose = lever_pose(degrees)
        out[name] = {k: pose[k] for k in ("distance", "height", "roll")}
    last = lever_pose(80)
    out["lever upright"] = {
        "distance": last["grip distance"],
        "height": last["grip height"],
        "roll": last["roll"],
    }
    # the blade's centre is past the axis now (-distance): pushed on along the line, then lifted
    pushed = round(-last["distance"], 4) + PUSH
    out["tip over"] = {"distance": pushed, "height": last["height"], "roll": last["roll"]}
    out["withdraw"] = {"distance": pushed, "height": last["height"] + 0.1}
    return out


def main() -> None:
    for action, values in rules().items():
        shown = ", ".join(f"{axis} = {value:.4f}" for axis, value in values.items())
        print(f"{action}: {shown}")


if __name__ == "__main__":
    main()
