"""Scene and robot files whose numbers or names would be lost or misread: a scene file naming an
object twice, with a 5,000-digit number or NaN; more shaped objects than the collision model
can be built for; a NaN in a URDF's collision origin (urdfdom drops that shape), a joint limit
of 1e400; and the instance sampler's work bound (the studio's /v1/instances)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from symbolink.controller import load_robot
from symbolink.controller.errors import RobotModelError, SceneError
from symbolink.controller.robot_model import bundled_urdf_path
from symbolink.controller.scene import MAX_SHAPED_OBJECTS
from symbolink.controller.scene_file import bundled_scene_path, scene_from_dict, scene_from_text

SCENE = bundled_scene_path().read_text(encoding="utf-8")


def _with_object_twice() -> str:
    """The bundled scene with a second ``"pancake"`` member in ``objects``."""
    head, tail = SCENE.split('"pancake": {', 1)
    return head + '"pancake": {"position": [0, 0, 0.3]},\n    "pancake": {' + tail


@pytest.mark.parametrize(
    ("text", "needles"),
    [
        (_with_object_twice(), ["gives the member 'pancake' twice", "two objects of one name?"]),
        (SCENE.replace("0.055", "1" * 5000, 1), ["an integer of 5000 digits", "at line"]),
        (SCENE.replace("0.055", "NaN", 1), ["has NaN at line", "give a finite number"]),
    ],
    ids=["object-twice", "5000-digits", "nan"],
)
def test_a_scene_file_that_json_would_misread_is_refused_with_where(text, needles):
    with pytest.raises(SceneError) as info:
        scene_from_text(text, source="s.json")
    message = str(info.value)
    assert message.startswith("scene file 's.json' ")
    for needle in needles:
        assert needle in message, message


def _spheres(count: int) -> dict:
    data = json.loads(SCENE)
    for i in range(count):
        data["objects"][f"ball{i}"] = {
            "position": [2.0 + 0.01 * i, 2.0, 0.0],
            "quaternion": [0, 0, 0, 1],
            "shape": {"kind": "sphere", "radius": 0.001},
        }
    return data


def test_more_shaped_objects_than_the_collision_model_takes_are_refused():
    shaped_now = sum(1 for o in json.loads(SCENE)["objects"].values() if "shape" in o)
    scene = scene_from_dict(_spheres(MAX_SHAPED_OBJECTS - shaped_now))  # at the limit: accepted
    assert sum(o.shape is not None for o in scene.objects.values()) == MAX_SHAPED_OBJECTS
    with pytest.raises(SceneError, match=f"at most {MAX_SHAPED_OBJECTS} are supported"):
        scene_from_dict(_spheres(MAX_SHAPED_OBJECTS - shaped_now + 1))


@pytest.mark.parametrize(
    ("old", "new", "needle"),
    [
        (
            '<collision>\n      <origin xyz="0 0 0.10"',
            '<collision>\n      <origin xyz="0 0 nan"',
            "link 'lwr_link_1': <origin xyz='0 0 nan'> must be 3 finite numbers",
        ),
        (
            'velocity="',
            'velocity="1e400" x="',
            "<limit velocity='1e400'> must be one finite number",
        ),
        ('<origin xyz="0 0 0.10"', '<origin xyz="0 0"', "must be 3 finite numbers"),
    ],
    ids=["nan-collision-origin", "huge-limit", "two-numbers"],
)
def test_a_urdf_number_urdfdom_would_drop_or_misread_is_refused_naming_it(
    tmp_path, old, new, needle
):
    text = bundled_urdf_path().read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "robot.urdf"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    with pytest.raises(RobotModelError) as info:
        load_robot(path, allowed_dir=tmp_path)
    assert needle in str(info.value)


def test_the_bundled_robot_keeps_every_collision_shape():
    """The new check lets the bundled URDF through, and none of its <collision> elements is
    dropped on the way (urdfdom drops one it cannot parse, silently)."""
    import xml.etree.ElementTree as ElementTree

    declared = len(ElementTree.parse(bundled_urdf_path()).getroot().findall("link/collision"))
    robot = load_robot()
    assert declared > 0 and robot.geometry.ngeoms == declared
    assert "lwr_link_1_0" in {g.name for g in robot.geometry.geometryObjects}


def _height_chain(obj: str, low: float, high: float):
    from symbolink.core import (
        ConstraintSource,
        Linkage,
        LinkageConstraint,
        Mode,
        SymbolicConstraint,
    )

    linkage = Linkage.CYLINDRICAL
    positions = np.tile([-np.inf, np.inf], (6, 1))
    weights = np.zeros(6)
    positions[linkage.axes.index("height")] = (low, high)
    weights[linkage.axes.index("height")] = 1
    source = ConstraintSource(SymbolicConstraint("over", "spatula", obj, Mode.MOVE), ())
    free = np.tile([-np.inf, np.inf], (6, 1))
    return LinkageConstraint(linkage, "spatula", obj, positions, free, weights, (source,))


def test_the_instance_sampler_stops_at_its_work_bound(monkeypatch):
    """A step no pose satisfies (0.5 m over the oven and 0.2 m under the pancake on it) would
    take 4 n starts × 600 iterations of every chain; with a bound, the iterations spent
    (counted) stay within it, and it says how many starts it projected."""
    from symbolink.controller import load_scene
    from symbolink.core import ConstraintSet
    from symbolink.evaluation import instances as sampler

    step = ConstraintSet.build(
        "impossible", [_height_chain("oven", 0.5, 0.6), _height_chain("pancake", -0.3, -0.2)]
    )
    assert step.compatible  # two chains: nothing to merge, no conflict on one chain
    spent: list[int] = []
    real = sampler._project

    def counted(*args, **kwargs):
        found, used = real(*args, **kwargs)
        spent.append(used + 1)
        return found, used

    monkeypatch.setattr(sampler, "_project", counted)
    found, tries = sampler.sample_with_budget(step, load_scene(), n=40, max_work=3000)
    assert found == [] and tries == len(spent) < 4 * 40
    assert sum(spent) * len(step.chains) <= 3000 + len(step.chains)
