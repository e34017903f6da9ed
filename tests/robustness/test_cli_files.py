"""The CLI reads regular files only, with a size cap; a FIFO never hangs it; undecodable scenes
are clear errors; control characters from a file are escaped before they reach a terminal."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from symbolink.cli.files import printable
from symbolink.cli.main import main

LIFT = "('lift', 'spatula')\n"


def cli(capsys, *argv: object) -> tuple[int, str, str]:
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exit_:
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def fifo(tmp_path: Path) -> Path:
    path = tmp_path / "pipe"
    os.mkfifo(path)  # nobody ever writes: opening it for reading blocks, unless non-blocking
    return path


def test_a_fifo_as_plan_ontology_or_scene_is_refused_without_waiting(tmp_path, fifo, capsys):
    plan = tmp_path / "lift.plan"
    plan.write_text(LIFT)
    for argv in (
        ["translate", fifo],
        ["translate", plan, "--ontology", fifo],
        ["run", plan, "--scene", fifo],
        ["run", plan, "--robot", fifo],
    ):
        code, _, err = cli(capsys, *argv)
        assert code == 2, argv
        assert "not a regular file" in err and "Traceback" not in err


def test_a_scene_that_is_not_utf8_says_where(tmp_path, capsys):
    plan = tmp_path / "lift.plan"
    plan.write_text(LIFT)
    scene = tmp_path / "scene.json"
    scene.write_bytes(b'{"name": "caf\xe9"}')
    code, _, err = cli(capsys, "run", plan, "--scene", scene)
    assert code == 2
    assert "is not UTF-8" in err and "line 1, column 14" in err


def test_an_oversized_scene_is_refused_by_size(tmp_path, capsys):
    plan = tmp_path / "lift.plan"
    plan.write_text(LIFT)
    scene = tmp_path / "scene.json"
    scene.write_bytes(b" " * (1_048_576 + 1))
    code, _, err = cli(capsys, "run", plan, "--scene", scene)
    assert code == 2 and "the limit is 1048576" in err


def test_terminal_escapes_in_a_plan_are_shown_escaped(tmp_path, capsys):
    plan = tmp_path / "evil.plan"
    plan.write_text("('dance\x1b[2J\x07', 'spatula')\n('lift', 'spatula')\n")
    code, out, err = cli(capsys, "translate", plan)
    assert code == 0
    assert "\x1b" not in out and "\x07" not in out
    assert "\\x1b[2J" in out
    bad = tmp_path / "bad.plan"
    bad.write_text("('lift' \x1b[31m")
    code, _, err = cli(capsys, "translate", bad)
    assert code == 2 and "\x1b" not in err


def test_printable_keeps_text_and_escapes_controls():
    assert printable("a\tb\nc é") == "a\tb\nc é"
    assert printable("\x1b[0m\x9b\x00") == "\\x1b[0m\\x9b\\x00"
