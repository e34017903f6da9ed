"""The command line against bad input: a catalogue.

Every bad input exits 2 (or the documented code: 1 for an incompatible step or an inconsistent
ontology, 0 with the instruction reported as ignored for an unknown name) with a message of one
paragraph on stderr that names the problem and the file — never a traceback. Most cases call
``symbolink.cli.main.main`` in-process; a few run the installed command as a subprocess.

What the text layer makes of NaN-like words: ``nan``, ``NaN`` and ``inf`` are *symbols* (a number
starts with a digit, a sign or a point), so ``(x nan)`` is an ordinary property the translation
ignores and ``(object nan)`` names an unknown object; ``-inf`` and ``+inf`` are syntax errors;
``1e999`` (too large for a float) is a located "number ... is too large" error.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
import rdflib
from symbolink.cli.main import main
from symbolink.controller import bundled_scene_path
from symbolink.kb import bundled_ontology_path

SL = rdflib.Namespace("http://symbolink.dev/ontology/symbolink.owl#")
LIFT = "('lift', 'spatula')\n"


def cli(capsys, *argv: str) -> tuple[int, str, str]:
    """Run ``symbolink ARGV`` in-process: (exit code, stdout, stderr)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exit_:  # argparse usage errors
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_paragraph(err: str, *needles: str) -> None:
    """stderr is one ``symbolink: ...`` paragraph (a caret excerpt may follow) naming it all."""
    assert "Traceback" not in err
    assert err.startswith("symbolink: "), err
    assert "\n\n" not in err.strip(), err
    for needle in needles:
        assert needle in err, f"{needle!r} not in {err!r}"


def write(tmp_path: Path, name: str, content: str | bytes) -> Path:
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


# -- plan files ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "content", ["", "  \n\t\r\n  ", "; only a comment\n\n; and another\n"], ids=["empty", "ws", "c"]
)
def test_a_file_without_instructions(tmp_path, capsys, content):
    path = write(tmp_path, "nothing.plan", content)
    code, out, err = cli(capsys, "translate", path)
    assert code == 2 and out == ""
    assert_one_paragraph(err, str(path), "holds no instructions", "(perform (an action ...))")


def test_invalid_utf8_names_the_line_and_column_of_the_byte(tmp_path, capsys):
    path = write(tmp_path, "latin1.plan", b"('lift', 'spatula')\n  ('move under', 'sp\xe4tula')\n")
    code, _, err = cli(capsys, "translate", path)
    assert code == 2
    assert_one_paragraph(err, f"{path}:2:21", "not valid UTF-8", "0xe4", "save the file as UTF-8")


def test_a_ten_megabyte_file_is_refused_by_size(tmp_path, capsys):
    path = write(tmp_path, "big.plan", LIFT + ";" + "x" * (10 * 1024 * 1024) + "\n")
    code, _, err = cli(capsys, "translate", path)
    assert code == 2
    assert_one_paragraph(err, str(path), f"input is {path.stat().st_size} bytes", "the limit is")


def test_an_endless_stream_is_refused_before_it_is_read(capsys):
    """A device is not a regular file: refused without reading (was: read up to the limit)."""
    code, _, err = cli(capsys, "translate", "/dev/zero")
    assert code == 2
    assert_one_paragraph(err, "/dev/zero", "not a regular file")
    assert "input is 0 bytes" not in err


def test_ten_thousand_nested_lists_are_refused_at_the_first_too_deep(tmp_path, capsys):
    path = write(tmp_path, "deep.plan", "(" * 10_000 + ")" * 10_000)
    code, _, err = cli(capsys, "translate", path)
    assert code == 2
    assert_one_paragraph(err, f"{path}:1:65", "nested deeper than 64")


def test_a_plan_file_that_is_a_directory_or_missing(tmp_path, capsys):
    code, _, err = cli(capsys, "translate", tmp_path)
    assert code == 2
    assert_one_paragraph(err, "is a directory")
    code, _, err = cli(capsys, "translate", tmp_path / "nope.plan")
    assert code == 2
    assert_one_paragraph(err, "no such file", "nope.plan")


def test_nan_words_are_symbols(tmp_path, capsys):
    """``(x nan)`` is a property the translation ignores; the lift itself translates."""
    path = write(tmp_path, "nan.plan", "(perform (an action (type lift) (object spatula) (x nan)))")
    code, out, _ = cli(capsys, "translate", path, "--json")
    assert code == 0
    wire = json.loads(out)
    (chain,) = wire["steps"][0]["chains"]
    assert chain["object"] == "world" and wire["ignored"] == []


def test_nan_as_an_object_is_an_unknown_object(tmp_path, capsys):
    path = write(tmp_path, "nan.plan", "(perform (an action (type lift) (object nan)))")
    code, out, _ = cli(capsys, "translate", path, "--json")
    assert code == 0
    (ignored,) = json.loads(out)["ignored"]
    assert "unknown object 'nan'" in ignored["reason"]


@pytest.mark.parametrize(
    ("value", "message", "column"),
    [("-inf", "unexpected character '-'", 53), ("1e999", "number 1e999 is too large", 53)],
)
def test_non_finite_numbers_are_located_errors(tmp_path, capsys, value, message, column):
    path = write(
        tmp_path, "inf.plan", f"(perform (an action (type lift) (object spatula) (x {value})))"
    )
    code, _, err = cli(capsys, "translate", path)
    assert code == 2
    assert_one_paragraph(err, f"{path}:1:{column}", message)


def test_a_huge_integer_is_a_located_error_not_a_traceback(tmp_path, capsys):
    """BUG (grammar/designator.py ``_number``): a 400-digit integer escapes as OverflowError
    (and a 5000-digit one as ValueError), so the CLI dies with a traceback instead of exit 2."""
    path = write(tmp_path, "huge.plan", "(perform (an action (type lift) (x " + "9" * 400 + ")))")
    code, _, err = cli(capsys, "translate", path)
    assert code == 2
    assert_one_paragraph(err, f"{path}:1:36", "too large")


# -- instructions the knowledge base cannot use ----------------------------------------------------
def ignored_reason(capsys, tmp_path, text: str) -> str:
    path = write(tmp_path, "one.plan", text)
    code, out, err = cli(capsys, "translate", path, "--json")
    assert code == 0 and err == ""
    wire = json.loads(out)
    assert wire["steps"][0]["chains"] == []
    (ignored,) = wire["ignored"]
    assert ignored["line"] == 1
    return ignored["reason"]


def test_unknown_action_is_ignored_with_close_matches(tmp_path, capsys):
    reason = ignored_reason(capsys, tmp_path, "('liftt', 'spatula')\n")
    assert "unknown action 'liftt'" in reason and "did you mean 'lift' or 'lifting'?" in reason
    reason = ignored_reason(capsys, tmp_path, "('move unde', 'spatula', 'pancake')\n")
    assert "did you mean 'move under'" in reason


def test_unknown_action_without_close_matches_lists_the_known_ones(tmp_path, capsys):
    reason = ignored_reason(capsys, tmp_path, "('dance', 'spatula')\n")
    assert "unknown action 'dance'" in reason and "did you mean" not in reason
    assert "'aim at'" in reason and "'lift'" in reason and "more)" in reason


def test_unknown_action_is_shown_in_the_table_too(tmp_path, capsys):
    path = write(tmp_path, "dance.plan", "('dance', 'spatula')\n")
    code, out, _ = cli(capsys, "translate", path)
    assert code == 0
    assert "ignored instructions:" in out and "line 1: ('dance', 'spatula')" in out


def test_unknown_object_is_ignored_with_close_matches(tmp_path, capsys):
    reason = ignored_reason(capsys, tmp_path, "('point towards', 'spatula', 'pancak')\n")
    assert "unknown object 'pancak'" in reason and "did you mean 'pancake'" in reason
    reason = ignored_reason(capsys, tmp_path, "('move under', 'spatula', 'toaster')\n")
    assert "unknown object 'toaster'" in reason and "'oven'" in reason


def test_a_two_object_action_without_its_second_object(tmp_path, capsys):
    reason = ignored_reason(capsys, tmp_path, "('move under', 'spatula')\n")
    assert "relates two objects" in reason and "name the second object" in reason


def test_conflicting_constraints_exit_1_and_name_the_axis(tmp_path, capsys):
    path = write(
        tmp_path,
        "clash.plan",
        "('move under', 'spatula', 'pancake')\n('move over', 'spatula', 'pancake')\n",
    )
    code, out, err = cli(capsys, "translate", path)
    assert code == 1 and err == ""
    assert "INCOMPATIBLE" in out and "conflict: position of axis 'height'" in out
    code, out, _ = cli(capsys, "translate", path, "--json")
    assert code == 1
    step = json.loads(out)["steps"][0]
    assert step["compatible"] is False
    assert "height" in json.dumps(step["conflicts"])
    code, out, _ = cli(capsys, "run", path, "--timeout", "0.1")
    assert code == 1
    assert "NOT reached (incompatible)" in out and "axis 'height'" in out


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


# -- options of evaluate, instances and run --------------------------------------------------------
@pytest.mark.parametrize("trials", ["0", "-3"])
def test_evaluate_with_no_trials(capsys, trials):
    code, out, err = cli(capsys, "evaluate", "--trials", trials, "--no-progress")
    assert code == 2 and out == ""
    assert_one_paragraph(err, f"trials must be >= 1, got {trials}")


@pytest.mark.parametrize("box", ["nonsense", "1,2", "nan,1,1", "0.3,0.3,0.4@1,2"])
def test_evaluate_with_a_box_it_cannot_read(capsys, box):
    code, out, err = cli(capsys, "evaluate", "--box", box, "--trials", "1", "--no-progress")
    assert code == 2 and out == ""
    assert_one_paragraph(err, f"cannot read box {box!r}", "'paper', 'released', 'X,Y,Z'")


def test_evaluate_with_a_negative_box(capsys):
    code, _, err = cli(capsys, "evaluate", "--box=-1,1,1", "--trials", "1", "--no-progress")
    assert code == 2
    assert_one_paragraph(err, "box sizes must be >= 0 m")


def test_instances_of_a_step_the_plan_does_not_have(capsys):
    code, out, err = cli(capsys, "instances", "--step", "nosuchstep", "--no-reach")
    assert code == 2 and out == ""
    assert_one_paragraph(err, "unknown step 'nosuchstep'", "'approach', 'flip', 'lift', 'under'")
    code, _, err = cli(capsys, "instances", "--step", "aproach", "--no-reach")
    assert code == 2
    assert_one_paragraph(err, "did you mean 'approach'?")


def test_instances_with_a_negative_count_is_bad_input(capsys):
    """BUG (cli/instances.py): ``--n -1`` prints "0 allowed poses sampled" and exits 0; a
    negative count is bad input (exit 2, "n must be >= 1"), as ``evaluate --trials`` is."""
    code, _, err = cli(capsys, "instances", "--step", "approach", "--n", "-1", "--no-reach")
    assert code == 2
    assert_one_paragraph(err, "-1")


@pytest.mark.parametrize("timeout", ["0", "-1", "nan", "inf"])
def test_run_with_a_timeout_that_is_not_a_positive_time(tmp_path, capsys, timeout):
    plan = write(tmp_path, "lift.plan", LIFT)
    code, _, err = cli(capsys, "run", plan, "--timeout", timeout)
    assert code == 2
    assert_one_paragraph(err, "step_timeout must be a finite number > 0")


@pytest.mark.parametrize("timeout", ["1e308", "3601"])
def test_run_with_a_timeout_beyond_an_hour_is_refused(tmp_path, capsys, timeout):
    plan = write(tmp_path, "lift.plan", LIFT)
    code, _, err = cli(capsys, "run", plan, "--timeout", timeout)
    assert code == 2
    assert_one_paragraph(err, "at most 3600 s")


@pytest.mark.parametrize(
    "argv",
    [["evaluate", "--trials", "many"], ["run", "--timeout"], ["translate"], ["instances"]],
)
def test_usage_errors_exit_2(capsys, argv):
    code, _, err = cli(capsys, *argv)
    assert code == 2 and "usage:" in err and "Traceback" not in err


# -- the installed command -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("content", "needle"),
    [
        (b"", "holds no instructions"),
        (b"('lift',\n 'sp\xff')", "not valid UTF-8"),
        (b"(" * 10_000, "nested deeper than 64"),
    ],
    ids=["empty", "utf8", "deep"],
)
def test_the_installed_command_exits_2_without_a_traceback(
    tmp_path, run_symbolink, content, needle
):
    path = write(tmp_path, "bad.plan", content)
    result = run_symbolink("translate", str(path))
    assert result.returncode == 2 and result.stdout == ""
    assert_one_paragraph(result.stderr, str(path), needle)


def test_the_installed_command_refuses_a_ten_megabyte_plan_quickly(tmp_path, run_symbolink):
    path = write(tmp_path, "big.plan", b"(" + b" " * (10 * 1024 * 1024) + b")")
    result = run_symbolink("translate", str(path), timeout=60)
    assert result.returncode == 2
    assert_one_paragraph(result.stderr, "the limit is 262144")


def test_the_installed_command_with_an_unknown_step(run_symbolink):
    result = run_symbolink("instances", "--step", "nosuchstep", "--no-reach")
    assert result.returncode == 2
    assert_one_paragraph(result.stderr, "unknown step 'nosuchstep'")
