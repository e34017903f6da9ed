"""The command line's outputs: a reader that goes away, a full disk, a plot or results file
that cannot be written (refused before any work), a terminal that cannot show a character."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from cli_helpers import assert_one_paragraph, cli, write

ROOT = Path(__file__).resolve().parents[2]
PLAN = ROOT / "examples" / "pancake.plan"
CLI = [sys.executable, "-m", "symbolink.cli.main"]


def _no_work(monkeypatch) -> None:
    """Make any plan read or translation fail the test: a refused output must come before any
    work (patched where the commands look them up, after they are imported)."""
    import importlib

    from symbolink.cli.main import build_parser

    build_parser()  # imports every command's module

    def refuse(*_args, **_kwargs):
        raise AssertionError("the command worked before it checked its output")

    for name in ("run", "instances", "evaluate"):
        module = importlib.import_module(f"symbolink.cli.{name}")
        for function in ("translate_file", "parse_plan_file"):
            if hasattr(module, function):
                monkeypatch.setattr(module, function, refuse)


def test_a_reader_that_goes_away_ends_the_command_quietly():
    with subprocess.Popen(
        [*CLI, "translate", PLAN, "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    ) as process:
        process.stdout.close()  # `| head -c 0`: nobody reads what it writes
        err = process.stderr.read().decode()
        code = process.wait(timeout=120)
    assert code == 141, err  # 128 + SIGPIPE, as a shell shows a command a pipe ended
    assert "Traceback" not in err and "Exception ignored" not in err, err


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (Linux)")
@pytest.mark.parametrize("extra", [[], ["--json"]])
def test_a_full_disk_is_one_line_not_a_traceback(extra):
    with open("/dev/full", "w") as full:
        result = subprocess.run(
            [*CLI, "translate", PLAN, *extra],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
        )
    assert result.returncode == 2, result.stderr
    assert_one_paragraph(result.stderr, "cannot write the output", "No space left on device")


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["run", PLAN, "--plot", "{tmp}/missing/plot.png"], "does not exist"),
        (["run", PLAN, "--plot", "{tmp}/plot.foo"], "unknown image format '.foo'"),
        (["run", PLAN, "--plot", "{tmp}"], "is a directory"),
        (["instances", "--step", "approach", "--plot", "{tmp}/x.bmpx"], "unknown image format"),
        (["instances", "--step", "approach", "--seed", "-1"], "--seed must be a whole number"),
        (["evaluate", "--trials", "1", "--json", "{tmp}"], "is a directory"),
        (["evaluate", "--trials", "1", "--json", "{tmp}/no/such/a.json"], "does not exist"),
        (["evaluate", "--trials", "1", "--plot", "{tmp}/a"], "unknown image format '(no suffix)'"),
        (["evaluate", "--trials", "1", "--physics-plot", "{tmp}/a.txt"], "unknown image format"),
    ],
)
def test_an_output_that_cannot_be_written_is_refused_before_any_work(
    argv, needle, tmp_path, capsys, monkeypatch
):
    _no_work(monkeypatch)
    code, out, err = cli(capsys, *(str(a).format(tmp=tmp_path) for a in argv))
    assert code == 2, err
    assert_one_paragraph(err, needle)
    assert out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # nothing left behind


def test_an_unwritable_folder_is_refused_before_any_work(tmp_path, capsys, monkeypatch):
    if os.geteuid() == 0:  # root writes anywhere: check the refusal through os.access instead
        monkeypatch.setattr(os, "access", lambda *_args, **_kwargs: False)
    else:
        tmp_path.chmod(0o500)
    _no_work(monkeypatch)
    try:
        code, _, err = cli(capsys, "run", PLAN, "--plot", tmp_path / "plot.png")
    finally:
        tmp_path.chmod(0o700)
    assert code == 2
    assert_one_paragraph(err, "--plot", "the folder is not writable")


def test_results_that_cannot_be_renamed_into_place_leave_no_temporary_file(tmp_path):
    from symbolink.cli.files import write_atomically
    from symbolink.core import SymbolinkError

    target = tmp_path / "results.json"
    target.mkdir()  # os.replace cannot put a file over a folder
    with pytest.raises(SymbolinkError, match="cannot write"):
        write_atomically(target, "{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.json"]


def test_figures_into_a_file_is_refused(tmp_path, capsys):
    afile = write(tmp_path, "afile", "x")
    code, _, err = cli(capsys, "figures", afile)
    assert code == 2
    assert_one_paragraph(err, "exists and is not a directory")
    code, _, err = cli(capsys, "figures", afile / "sub")
    assert code == 2
    assert_one_paragraph(err, "cannot create the directory")


def test_a_terminal_that_cannot_show_a_name_gets_an_escape(tmp_path):
    plan = write(tmp_path, "umlaut.plan", "('lift', 'spätula')\n")
    result = subprocess.run(
        [*CLI, "translate", plan],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONIOENCODING": "ascii"},
    )
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    assert "sp\\xe4tula" in result.stdout  # the ignored instruction's name, escaped


def test_stdin_that_is_not_utf8_says_the_line_and_column(capsys, monkeypatch):
    import io

    data = b"('keep horizontal', 'spatula')\n('lift', 'sp\xffatula')\n"
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"))
    code, _, err = cli(capsys, "translate", "-")
    assert code == 2
    assert_one_paragraph(err, "<stdin>:2:13", "not valid UTF-8", "0xff", "send UTF-8 text")
