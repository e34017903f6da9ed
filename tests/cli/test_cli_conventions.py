"""The command line's conventions: --version, ``-`` for stdin, --strict, the judged range in
``run``, where ``kb check``'s answer came from; and the ``import symbolink`` facade."""

from __future__ import annotations

import io
import json
import sys

import pytest
import symbolink
from symbolink.cli.main import main

LIFT = "('keep horizontal', 'spatula')\n('lift', 'spatula')\n"
UNKNOWN = "('frobnicate', 'spatula')\n"


@pytest.fixture
def stdin(monkeypatch):
    def feed(text: str | bytes) -> None:
        data = text.encode() if isinstance(text, str) else text
        monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"))

    return feed


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"symbolink {symbolink.__version__}"


def test_a_dash_reads_the_plan_from_stdin(stdin, capsys):
    stdin(LIFT)
    assert main(["translate", "-", "--json"]) == 0
    wire = json.loads(capsys.readouterr().out)
    assert wire["ignored"] == [] and wire["steps"][0]["chains"]


def test_stdin_that_is_not_utf8_is_refused_with_the_byte(stdin, capsys):
    stdin(b"('lift', '\xff')\n")
    assert main(["translate", "-"]) == 2
    err = capsys.readouterr().err
    assert "<stdin>" in err and "not valid UTF-8" in err and "Traceback" not in err


@pytest.mark.parametrize("command", ["translate", "run"])
def test_strict_fails_when_every_instruction_is_ignored(command, stdin, capsys):
    stdin(UNKNOWN)
    assert main([command, "-"]) == 0  # without --strict an ignored instruction is no failure
    capsys.readouterr()
    stdin(UNKNOWN)
    assert main([command, "-", "--strict"]) == 1
    err = capsys.readouterr().err
    assert "--strict: 1 instruction(s) ignored; nothing was translated" in err


def test_strict_passes_a_plan_that_is_read_whole(stdin):
    stdin(LIFT)
    assert main(["translate", "-", "--strict"]) == 0


def test_run_shows_the_completion_tolerance_each_axis_is_judged_with(stdin, capsys):
    stdin(LIFT)
    assert main(["run", "-", "--timeout", "20"]) == 0
    out = capsys.readouterr().out
    assert "ok when its value is in its range ± the completion tolerance (0.015 m, 0.05 rad" in out
    assert "in [0.2015, +inf] ± 0.015 m  ok" in out
    assert "in [-0.05, 0.05] ± 0.05 rad  ok" in out


def test_kb_check_says_whether_hermit_ran_or_the_cache_answered(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("SYMBOLINK_CACHE_DIR", str(tmp_path / "cache"))
    assert main(["kb", "check"]) == 0
    assert "yes (HermiT ran now)" in capsys.readouterr().out
    assert main(["kb", "check"]) == 0
    assert "yes (from the snapshot cache" in capsys.readouterr().out
    assert main(["kb", "check", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["reasoned"] == "cache"


def test_the_facade_loads_translates_executes_and_evaluates():
    kb = symbolink.load_kb()
    translation = symbolink.translate(LIFT, kb)
    assert translation.ignored == () or list(translation.ignored) == []
    assert translation.steps[0].chains
    report = symbolink.execute(translation, step_timeout=20.0)
    assert report.reached
    evaluation = symbolink.evaluate(trials=1, seed=3)
    counts = evaluation.counts("constraint")
    assert set(counts) == {"approach", "under", "lift", "flip", "total"}
    assert counts["total"] == sum(v for k, v in counts.items() if k != "total")
