"""The read-only endpoints the studio page uses, in process: /v1/scene (link shapes and forward
kinematics), /v1/instances, /v1/kb/axes (the page and its assets: test_studio_assets.py)."""

from __future__ import annotations

import json
import warnings
from importlib import resources
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from studio_helpers import problem_of
from symbolink.controller import load_robot, load_scene
from symbolink.service.app import create_app
from symbolink.service.settings import Settings

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from fastapi.testclient import TestClient

ROOT = Path(__file__).resolve().parents[2]
PLAN = resources.files("symbolink.examples").joinpath("pancake.plan").read_text()


# -- the page --------------------------------------------------------------------------------


# -- /v1/scene ---------------------------------------------------------------------------------
def _se3(pose: list[float]) -> pin.SE3:
    x, y, z, qx, qy, qz, qw = pose
    return pin.SE3(pin.Quaternion(qw, qx, qy, qz).toRotationMatrix(), np.array([x, y, z]))


def test_scene_view_has_the_urdf_shapes_and_the_scene_objects(client):
    view = client.get("/v1/scene").json()
    assert view["robot"] == "lwr4_spatula" and view["scene"] == "pancake"
    shapes = {link["name"]: link["shape"] for link in view["links"]}
    assert shapes["spatula.blade_0"] == {"kind": "box", "size": [0.1, 0.08, 0.003]}
    assert shapes["lwr_link_6_0"] == {"kind": "sphere", "radius": 0.06}
    objects = {o["name"]: o for o in view["objects"]}
    assert objects["pancake"]["shape"] == {"kind": "cylinder", "radius": 0.07, "height": 0.01}
    assert objects["pancake"]["pose"][:3] == pytest.approx([0.75, -0.3, 0.905])
    assert objects["world"]["shape"] is None
    assert len(view["poses"]) == 1 and len(view["poses"][0]) == len(view["links"])


def test_link_poses_are_the_robots_forward_kinematics_in_the_scene(client):
    """The blade's pose from /v1/scene/poses is the controller's own frame pose of
    ``spatula.blade`` (robot mounted at the scene's base) at the same joint values."""
    robot, scene = load_robot(), load_scene()
    mounted = robot.with_base(scene.base.rotation, scene.base.translation)
    rng = np.random.default_rng(3)
    rows = [robot.random_configuration(rng) for _ in range(5)]
    answer = client.post("/v1/scene/poses", json={"q": [r.tolist() for r in rows]})
    assert answer.status_code == 200, answer.text
    view = answer.json()
    blade = [link["name"] for link in view["links"]].index("spatula.blade_0")
    for q, poses in zip(rows, view["poses"], strict=True):
        rotation, position = mounted.frame_pose(q, "spatula.blade")
        got = _se3(poses[blade])
        assert got.translation == pytest.approx(position, abs=1e-9)
        assert got.rotation == pytest.approx(rotation, abs=1e-9)


@pytest.mark.parametrize(
    ("q", "fragment"),
    [([[0.0] * 7, [0.0] * 6], "q[1] must have 7 joint values"), ([[0.0] * 8], "q[0]")],
)
def test_bad_configurations_are_422_with_the_row(client, q, fragment):
    body = problem_of(client.post("/v1/scene/poses", json={"q": q}), 422)
    assert fragment in body["detail"]


def test_too_many_rows_are_refused(client):
    from symbolink.service.view_models import MAX_POSE_ROWS

    body = problem_of(
        client.post("/v1/scene/poses", json={"q": [[0.0] * 7] * (MAX_POSE_ROWS + 1)}), 422
    )
    assert "q" in body["detail"]


# -- /v1/instances -----------------------------------------------------------------------------
def _satisfies(chain: dict, values: np.ndarray, units: dict[str, str]) -> bool:
    """Every weighted axis within its range, up to the controller's completion tolerance
    (an instance is a pose the range controller calls complete)."""
    from symbolink.controller import ExecutionOptions

    options = ExecutionOptions()
    # named completion_* once the controller issue lands, *_tolerance before
    linear = getattr(options, "completion_linear", None) or options.linear_tolerance
    angular = getattr(options, "completion_angular", None) or options.angular_tolerance
    for axis, (lo, hi), weight, value in zip(
        chain["axes"], chain["positions"], chain["weights"], values, strict=True
    ):
        slack = linear if units[axis] == "m" else angular
        if weight and (
            (lo is not None and value < lo - slack) or (hi is not None and value > hi + slack)
        ):
            return False
    return True


def test_instances_satisfy_every_chain_of_their_step(client):
    from symbolink.controller.linkage import linkage_values
    from symbolink.core import Linkage

    answer = client.post(
        "/v1/instances", json={"text": PLAN, "step": "lift", "without": "co", "n": 8}
    )
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["tool"] == "spatula" and body["tool_frame"] == "spatula.blade"
    assert {s["name"] for s in body["tool_shapes"]} == {"spatula_0", "spatula.blade_0"}
    with_co, without_co = body["groups"]
    assert with_co["constraints"] == ["ch", "co", "cl"]
    assert without_co["constraints"] == ["ch", "cl"]
    assert without_co["label"] == "lift without co"
    translation = client.post("/v1/translate", json={"text": PLAN}).json()
    lift = next(s for s in translation["steps"] if s["name"] == "lift")
    units = {a["name"]: a["unit"] for a in client.get("/v1/kb/axes").json()}
    scene = load_scene()
    oven_chain = next(c for c in lift["chains"] if c["object"] == "oven")
    outside_oven = 0
    for group in (with_co, without_co):
        assert 0 < len(group["poses"]) <= 8
        for pose in group["poses"]:
            tool = _se3(pose)
            for chain in lift["chains"]:
                if chain["object"] == "oven" and group is without_co:
                    continue
                reference = scene.object_pose(chain["object"])
                values = linkage_values(
                    Linkage(chain["linkage"]),
                    reference.rotation.T @ tool.rotation,
                    reference.rotation.T @ (tool.translation - reference.translation),
                )
                assert _satisfies(chain, values, units), (group["label"], chain["object"], values)
            if group is without_co:
                reference = scene.object_pose("oven")
                values = linkage_values(
                    Linkage("cylindrical"),
                    reference.rotation.T @ tool.rotation,
                    reference.rotation.T @ (tool.translation - reference.translation),
                )
                outside_oven += not _satisfies(oven_chain, values, units)
    assert outside_oven > 0  # without `co`, some allowed poses are no longer over the oven


@pytest.mark.parametrize(
    ("body", "status", "fragment"),
    [
        ({"text": PLAN, "step": "lfit"}, 422, "did you mean 'lift'"),
        ({"text": PLAN, "step": "lift", "without": "cx"}, 422, "'ch', 'cl', 'co'"),
        ({"text": PLAN, "step": "lift", "n": 0}, 422, "n"),
        ({"text": PLAN, "step": "lift", "n": 1000}, 422, "n"),
        ({"text": "(perform (an action (type dance)))", "step": "main"}, 422, "no constraint"),
        ({"text": "(plan p (step a", "step": "a"}, 422, "line 1"),
    ],
)
def test_bad_instance_requests_are_clear_422s(client, body, status, fragment):
    problem = problem_of(client.post("/v1/instances", json=body), status)
    assert fragment in problem["detail"]


# -- /v1/kb/axes --------------------------------------------------------------------------------
def test_axes_say_which_sizes_count(client):
    answer = client.get("/v1/kb/axes")
    assert answer.status_code == 200 and answer.headers["etag"]
    axes = {a["name"]: a for a in answer.json()}
    assert axes["height"]["extent"] == "height" and axes["height"]["unit"] == "m"
    assert axes["pitch"]["extent"] is None and axes["pitch"]["unit"] == "rad"
    assert "z" in axes["height"]["counterparts"]
    assert (
        client.get("/v1/kb/axes", headers={"If-None-Match": answer.headers["etag"]}).status_code
        == 304
    )


def test_the_new_endpoints_are_documented_and_token_free(client):
    document = client.get("/openapi.json").json()
    for path, method in [
        ("/studio", "get"),
        ("/studio/assets/{name}", "get"),
        ("/v1/scene", "get"),
        ("/v1/scene/poses", "post"),
        ("/v1/instances", "post"),
        ("/v1/kb/axes", "get"),
    ]:
        operation = document["paths"][path][method]
        assert operation.get("summary") or operation.get("description")
        assert "security" not in operation  # no token


def test_a_robot_whose_visuals_cannot_be_read_is_a_422_without_server_paths(tmp_path, knowledge):
    """A URDF in the robots folder with a mesh that is nowhere: a clear 422, no 500, no path."""
    bundled = Path(str(resources.files("symbolink.controller.robots") / "lwr4_spatula.urdf"))
    text = bundled.read_text().replace(
        '<geometry><cylinder radius="0.07" length="0.11"/></geometry>',
        '<geometry><mesh filename="package://nowhere/base.stl"/></geometry>',
        1,
    )
    assert "nowhere" in text
    (tmp_path / "meshy.urdf").write_text(text)
    app = create_app(Settings(robots_dir=tmp_path), knowledge=knowledge)
    with TestClient(app, raise_server_exceptions=False) as client:
        answer = client.post("/v1/scene/poses", json={"q": [[0.0] * 7], "robot": "meshy.urdf"})
    body = problem_of(answer, 422)
    assert "<visual> elements" in body["detail"]
    assert str(tmp_path) not in answer.text


def test_building_the_app_loads_no_pinocchio():
    """The viewing routers import Pinocchio on first use, not when the app is built."""
    import subprocess
    import sys

    probe = (
        "import sys; from symbolink.service.app import create_app; create_app(); "
        "print('pinocchio' in sys.modules)"
    )
    result = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "False"


def test_an_inline_scene_places_its_objects(client):
    scene = json.loads(
        (resources.files("symbolink.controller.scenes") / "pancake.json").read_text()
    )
    scene["objects"]["oven"]["position"] = [0.7, -0.25, 0.8]
    answer = client.post("/v1/scene/poses", json={"q": [[0.0] * 7], "scene": scene})
    assert answer.status_code == 200, answer.text
    objects = {o["name"]: o for o in answer.json()["objects"]}
    assert objects["oven"]["pose"][:3] == pytest.approx([0.7, -0.25, 0.8])
    assert objects["pancake"]["pose"][:3] == pytest.approx([0.7, -0.25, 0.855])  # on the oven
    scene["objects"]["pancake"]["on"] = "nothing"
    assert (
        "nothing"
        in problem_of(client.post("/v1/scene/poses", json={"q": [[0.0] * 7], "scene": scene}), 422)[
            "detail"
        ]
    )
