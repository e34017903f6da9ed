"""The command line against bad input: a catalogue.

Every bad input exits 2 (or the documented code: 1 for an incompatible step or an inconsistent
ontology, 0 with the instruction reported as ignored for an unknown name) with a message of one
paragraph on stderr that names the problem and the file — never a traceback. Most cases call
``symbolink.cli.main.main`` in-process; a few run the installed command as a subprocess.
Ontology, scene and robot files: ``test_cli_bad_resources.py``.

What the text layer makes of NaN-like words: ``nan``, ``NaN`` and ``inf`` are *symbols* (a number
starts with a digit, a sign or a point), so ``(x nan)`` is an ordinary property the translation
ignores and ``(object nan)`` names an unknown object; ``-inf`` and ``+inf`` are syntax errors;
``1e999`` (too large for a float) is a located "number ... is too large" error.
"""

from __future__ import annotations

import json

import pytest
from cli_helpers import assert_one_paragraph, cli, write

LIFT = "('lift', 'spatula')\n"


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
