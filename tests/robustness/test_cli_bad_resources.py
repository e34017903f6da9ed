"""The command line against bad ontology, scene and robot files (the catalogue of
``test_cli_bad_inputs.py`` continued): exit 2 (1 for an inconsistent ontology) with one
paragraph on stderr naming the problem and the file, never a traceback.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
import rdflib
from cli_helpers import assert_one_paragraph, cli, write
from symbolink.controller import bundled_scene_path
from symbolink.kb import bundled_ontology_path

SL = rdflib.Namespace("http://symbolink.dev/ontology/symbolink.owl#")
LIFT = "('lift', 'spatula')\n"


# -- ontologies ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def inconsistent_owl(tmp_path_factory) -> Path:
    """The bundled ontology plus one contradiction: pancake's class has rotational symmetry,
    hasSymmetry is functional, and the file says pancake hasSymmetry noSymmetry."""
    path = tmp_path_factory.mktemp("owl") / "inconsistent.owl"
    graph = rdflib.Graph()
    graph.parse(bundled_ontology_path(), format="xml")
    graph.add((SL.pancake, SL.hasSymmetry, SL.noSymmetry))
    graph.serialize(destination=path, format="xml")
    return path


def test_ontology_that_does_not_exist(tmp_path, capsys):
    plan = write(tmp_path, "lift.plan", LIFT)
    for command in (["translate", plan], ["kb", "check"]):
        code, _, err = cli(capsys, *command, "--ontology", tmp_path / "missing.owl")
        assert code == 2
        assert_one_paragraph(err, "cannot load ontology", "missing.owl", "no such file")


def test_a_directory_as_ontology(tmp_path, capsys):
    code, _, err = cli(capsys, "kb", "check", "--ontology", tmp_path)
    assert code == 2
    assert_one_paragraph(err, str(tmp_path), "is a directory")


def test_a_truncated_ontology(tmp_path, capsys):
    data = bundled_ontology_path().read_bytes()
    path = write(tmp_path, "truncated.owl", data[: len(data) // 3])
    code, _, err = cli(capsys, "kb", "check", "--ontology", path)
    assert code == 2
    assert_one_paragraph(err, str(path), "not well-formed RDF/XML at line", "truncated")


def test_an_ontology_that_is_not_symbolinks(tmp_path, capsys):
    path = write(tmp_path, "notes.owl", "Prefix: : <http://example.org/>\nClass: Pancake\n")
    code, _, err = cli(capsys, "kb", "check", "--ontology", path)  # Manchester syntax: read
    assert code == 2
    assert_one_paragraph(err, str(path), "not a symbolink ontology")


def test_an_ontology_in_no_syntax(tmp_path, capsys):
    path = write(tmp_path, "notes.owl", "these are my notes: pancake ( spatula\n")
    code, _, err = cli(capsys, "kb", "check", "--ontology", path)
    assert code == 2
    assert_one_paragraph(err, str(path), "not well-formed Turtle: at line 1", "RDF/XML")


def test_kb_check_on_an_inconsistent_ontology_exits_1_with_the_explanation(
    inconsistent_owl, capsys
):
    code, out, err = cli(capsys, "kb", "check", "--ontology", inconsistent_owl, "--no-cache")
    assert code == 1 and "Traceback" not in err
    assert out.startswith("INCONSISTENT:")
    assert "pancake hasSymmetry noSymmetry" in out and "Functional hasSymmetry" in out
    code, out, _ = cli(capsys, "kb", "check", "--ontology", inconsistent_owl, "--json")
    assert code == 1
    wire = json.loads(out)
    assert wire["consistent"] is False and "hasSymmetry" in wire["explanation"]


def test_translate_with_an_inconsistent_ontology_exits_with_the_documented_code(
    inconsistent_owl, tmp_path, capsys
):
    """README ("Exit codes"): an ontology that cannot be used is bad input to ``translate``
    (exit 2, with the reasoner's explanation); only ``kb check``, whose job is to judge the
    ontology, reports an inconsistent one as its finding (exit 1)."""
    plan = write(tmp_path, "lift.plan", LIFT)
    code, _, err = cli(capsys, "translate", plan, "--ontology", inconsistent_owl)
    assert "Traceback" not in err and "is inconsistent" in err
    assert "pancake hasSymmetry noSymmetry" in err
    assert code == 2
    code, out, _ = cli(capsys, "kb", "check", "--ontology", inconsistent_owl)
    assert code == 1 and "INCONSISTENT" in out


# -- scenes ----------------------------------------------------------------------------------------
def bundled_scene() -> dict:
    return json.loads(bundled_scene_path().read_text(encoding="utf-8"))


def scene_file(tmp_path: Path, edit) -> Path:
    data = copy.deepcopy(bundled_scene())
    edit(data)
    return write(tmp_path, "scene.json", json.dumps(data))


def run_with_scene(capsys, tmp_path, scene: Path, plan: str = LIFT) -> tuple[int, str, str]:
    plan_path = write(tmp_path, "run.plan", plan)
    return cli(capsys, "run", plan_path, "--scene", scene, "--timeout", "0.05")


def test_scene_with_a_quaternion_that_is_not_normalised(tmp_path, capsys):
    scene = scene_file(tmp_path, lambda d: d["objects"]["oven"].update(quaternion=[0, 0, 0.5, 1]))
    code, out, err = run_with_scene(capsys, tmp_path, scene)
    assert code == 2 and out == ""
    assert_one_paragraph(err, str(scene), "object 'oven'", "not normalised", "unit quaternion")


def test_scene_missing_an_object_the_plan_uses(tmp_path, capsys):
    def drop_oven(data):
        del data["objects"]["oven"]
        data["objects"]["pancake"].pop("on")
        data["objects"]["world"].pop("on")
        data["contacts"] = []

    scene = scene_file(tmp_path, drop_oven)
    code, _, err = run_with_scene(capsys, tmp_path, scene, "('point towards', 'spatula', 'oven')")
    assert code == 2
    assert_one_paragraph(err, "unknown scene object 'oven'", "'pancake'")


@pytest.mark.parametrize(
    ("edit", "needles"),
    [
        (lambda d: d["objects"]["pancake"].update(on="table"), ("on 'table'", "not in the scene")),
        (lambda d: d["contacts"][0].update(object="table"), ("unknown scene object 'table'",)),
        (lambda d: d["robot"].pop("tool_frames"), ("robot.tool_frames", "Field required")),
        (lambda d: d["objects"]["oven"].pop("position"), ("objects.oven.position", "required")),
        (lambda d: d["objects"]["oven"].update(position="here"), ("objects.oven.position",)),
        (lambda d: d["robot"].update(q_start=[0, 0, "x", 0, 0, 0, 0]), ("robot.q_start.2",)),
        (lambda d: d["objects"]["oven"].update(colour="red"), ("objects.oven.colour",)),
        (lambda d: d["objects"]["oven"]["shape"].update(radius=-1), ("radius > 0",)),
    ],
    ids=[
        "unknown-parent",
        "contact-on-unknown",
        "missing-tool-frames",
        "missing-position",
        "position-string",
        "q-start-string",
        "unknown-field",
        "negative-radius",
    ],
)
def test_scene_with_unknown_objects_missing_fields_or_wrong_types(tmp_path, capsys, edit, needles):
    scene = scene_file(tmp_path, edit)
    code, _, err = run_with_scene(capsys, tmp_path, scene)
    assert code == 2
    assert_one_paragraph(err, f"invalid scene {str(scene)!r}", *needles)


@pytest.mark.parametrize(
    ("q_start", "needle"),
    [([0.0, 0.0, 0.0], "has 3 values"), ([0, 0, 0, -1.57, 0, 0, 99], "lwr_a7 = 99")],
)
def test_scene_start_configuration_that_does_not_fit_the_robot(tmp_path, capsys, q_start, needle):
    scene = scene_file(tmp_path, lambda d: d["robot"].update(q_start=q_start))
    code, _, err = run_with_scene(capsys, tmp_path, scene)
    assert code == 2
    assert_one_paragraph(err, "start configuration", needle)


def test_scene_that_is_not_json_or_missing(tmp_path, capsys):
    scene = write(tmp_path, "scene.json", '{"name": "x",\n "robot": }')
    code, _, err = run_with_scene(capsys, tmp_path, scene)
    assert code == 2
    assert_one_paragraph(err, str(scene), "is not JSON", "line 2, column 11")
    code, _, err = run_with_scene(capsys, tmp_path, tmp_path / "nope.json")
    assert code == 2
    assert_one_paragraph(err, "cannot read scene file", "nope.json")


# -- robots ----------------------------------------------------------------------------------------
def test_robot_urdf_that_does_not_exist(tmp_path, capsys):
    plan = write(tmp_path, "lift.plan", LIFT)
    code, _, err = cli(capsys, "run", plan, "--robot", tmp_path / "nope.urdf")
    assert code == 2
    assert_one_paragraph(err, "nope.urdf", "does not exist")


def test_robot_urdf_that_is_a_directory_says_so(tmp_path, capsys):
    """BUG (controller/robot_model.py ``load_robot``): a directory passed as the URDF is
    reported as "robot file '...' does not exist" (``not path.is_file()``); it exists — the
    message should say it is a directory, as the plan, scene and ontology loaders do."""
    plan = write(tmp_path, "lift.plan", LIFT)
    code, _, err = cli(capsys, "run", plan, "--robot", tmp_path)
    assert code == 2
    assert_one_paragraph(err, str(tmp_path), "directory")
    assert "does not exist" not in err


def test_robot_urdf_that_is_not_xml_exits_2_with_one_message(tmp_path, run_symbolink):
    """As a subprocess, so that what the C++ URDF parser writes to file descriptor 2 is seen.
    BUG (controller/robot_model.py ``load_robot``): urdfdom prints
    ``Error: Error=XML_ERROR_PARSING_TEXT ... at line 103 in .../model.cpp`` to stderr before
    symbolink's own message; the message should be the only output."""
    plan = write(tmp_path, "lift.plan", LIFT)
    urdf = write(tmp_path, "robot.urdf", "this is not XML\n")
    result = run_symbolink("run", str(plan), "--robot", str(urdf))
    assert result.returncode == 2
    assert "cannot read robot file" in result.stderr and str(urdf) in result.stderr
    assert_one_paragraph(result.stderr, str(urdf))
    assert "model.cpp" not in result.stderr


def test_robot_urdf_without_a_movable_joint(tmp_path, capsys):
    plan = write(tmp_path, "lift.plan", LIFT)
    urdf = write(tmp_path, "tiny.urdf", '<robot name="tiny"><link name="base"/></robot>')
    code, _, err = cli(capsys, "run", plan, "--robot", urdf)
    assert code == 2
    assert_one_paragraph(err, str(urdf), "no movable joint")
