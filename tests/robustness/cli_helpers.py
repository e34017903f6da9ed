"""Helpers of the command-line catalogues (``test_cli_bad_inputs.py``,
``test_cli_bad_resources.py``): the CLI run in-process, the one-paragraph error check."""

from __future__ import annotations

from pathlib import Path

from symbolink.cli.main import main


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
