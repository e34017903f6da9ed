"""Bad inline scenes and robots over HTTP: a non-normalised quaternion is a 422 naming the
object and its norm; a robot path outside the robots folder (or with a NUL byte) is refused, and
the known robots are only the ones that would be accepted.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from robot_folders import robots_folder
from service_fixtures import (
    assert_problem,
    bundled_scene_document,
    chain_body,
    client_for,
    small_settings,
)


@pytest.mark.parametrize(
    ("where", "edit", "what", "norm"),
    [
        (
            "pancake",
            lambda s: s["objects"]["pancake"].update(quaternion=[0, 0, 0, 2]),
            "pancake",
            2,
        ),
        (
            "robot base",
            lambda s: s["robot"].update(
                base={"position": [0, 0, 1], "quaternion": [0.6, 0, 0, 0.6]}
            ),
            "robot base",
            0.848528,
        ),
        ("oven", lambda s: s["objects"]["oven"].update(quaternion=[0, 0, 0, 0]), "oven", 0),
    ],
    ids=["object", "robot-base", "zero"],
)
@pytest.mark.parametrize("path", ["/v1/execute", "/v1/check"])
def test_a_non_normalised_quaternion_is_422_naming_the_object_and_the_norm(
    client, where, edit, what, norm, path
):
    scene = bundled_scene_document()
    edit(scene)
    if path == "/v1/execute":
        body: dict[str, Any] = {"triples": [["lift", "spatula"]], "scene": scene}
    else:
        body = {"steps": [{"name": "s", "chains": [chain_body()]}], "scene": scene, "samples": 2}
    problem = assert_problem(client.post(path, json=body), 422, "invalid-scene")
    assert what in problem["detail"]
    assert problem["norm"] == pytest.approx(norm, abs=1e-5)
    assert "unit quaternion" in problem["detail"]  # what would be valid


@pytest.fixture(scope="module")
def robots(tmp_path_factory) -> Path:
    """A robots folder with one URDF, a symlink to a URDF outside it and a symlinked folder."""
    root = tmp_path_factory.mktemp("robots-dirs")
    inside, outside = robots_folder(root)
    (inside / "elsewhere").symlink_to(outside, target_is_directory=True)
    return root


ESCAPES = [
    "../../etc/passwd",
    "/etc/passwd",
    "../outside/secret.urdf",
    "escape.urdf",
    "elsewhere/secret.urdf",
    "arm.urdf/../../outside/secret.urdf",
    "ARM.URDF/../arm.urdf",
    "nothing-here.urdf",
    "ABSOLUTE",
]


def _robot_body(path: str, robot: str) -> dict[str, Any]:
    if path == "/v1/execute":
        return {"triples": [["lift", "spatula"]], "robot": robot}
    return {"steps": [{"name": "s", "chains": [chain_body()]}], "robot": robot, "samples": 2}


@pytest.fixture(scope="module")
def robots_client(robots) -> Iterator[Any]:
    with client_for(small_settings(robots_dir=robots / "robots")) as test_client:
        yield test_client


@pytest.mark.parametrize("robot", ESCAPES)
@pytest.mark.parametrize("path", ["/v1/execute", "/v1/check"])
def test_a_robot_outside_the_robots_folder_is_refused(robots, robots_client, robot, path):
    if robot == "ABSOLUTE":  # the absolute path of a file that *is* inside: still refused
        robot = str(robots / "robots" / "arm.urdf")
    response = robots_client.post(path, json=_robot_body(path, robot))
    problem = assert_problem(response, 422, "robot-not-allowed")
    assert problem["robot"] == robot
    assert "arm.urdf" in problem["known"]  # what would be valid
    ok = robots_client.post(path, json=_robot_body(path, "arm.urdf"))
    assert ok.status_code == 200, ok.text


@pytest.mark.parametrize("path", ["/v1/execute", "/v1/check"])
def test_a_robot_name_with_a_nul_byte_is_refused_not_a_500(robots_client, path):
    response = robots_client.post(path, json=_robot_body(path, "arm.urdf\x00.txt"))
    problem = assert_problem(response, 422)
    assert problem["type"] in ("/problems/robot-not-allowed", "/problems/invalid-request")


def test_the_known_robots_are_only_the_ones_that_would_be_accepted(robots_client):
    """`known` must not advertise `escape.urdf`, a symlink out of the folder that is refused."""
    problem = robots_client.post("/v1/execute", json=_robot_body("/v1/execute", "x.urdf")).json()
    refused = [
        name
        for name in problem["known"]
        if robots_client.post("/v1/execute", json=_robot_body("/v1/execute", name)).status_code
        != 200
    ]
    assert refused == [], f"listed as known but refused: {refused}"
    assert problem["known"] == ["arm.urdf"]
