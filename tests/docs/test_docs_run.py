"""Docs that run: every command and JSON example of README.md and docs/*.md, executed against
the real command line and a live server (rules: doc_blocks.py)."""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from doc_blocks import COMMAND_KINDS, ROOT, Block, blocks, commands, documents
from symbolink.cli.main import main
from symbolink.service.local_server import free_port, start_server, stop_server, wait_ready

#: Commands never run, by how they start, with the reason (shown when the test is verbose).
NOT_RUN = {
    "make ": "make targets run the whole suite, a server until stopped, benchmarks or every "
    "figure; CI runs `make test` itself",
    "docker ": "needs a Docker daemon; tests/service/test_service_docker.py checks the image's "
    "contents",
    ".venv/bin/pytest": "the test suite itself",
    ".venv/bin/python scripts/": "long runs that print figures (scripts/)",
    ".venv/bin/pip-audit": "asks the vulnerability database over the network",
}
#: Files the examples name that a clone does not have: made in the sandbox from the bundled ones.
SANDBOX_FILES = {
    "my.plan": "examples/pancake.plan",
    "my.owl": "ontologies/symbolink.owl",
    "edited.owl": "ontologies/symbolink.owl",
}
TOKEN = "doc-runner-token"
BIN = Path(sys.executable).parent
ADDRESS = re.compile(r"\b(?:localhost|127\.0\.0\.1):8000\b")


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory) -> Path:
    """The folder commands run in: the repository's examples/, ontologies/ and .venv/ linked,
    the files of :data:`SANDBOX_FILES`, an empty docs/figures/ for outputs."""
    folder = tmp_path_factory.mktemp("doc-sandbox")
    for name in ("examples", "ontologies", ".venv"):
        if (ROOT / name).exists():
            (folder / name).symlink_to(ROOT / name)
    for name, source in SANDBOX_FILES.items():
        shutil.copyfile(ROOT / source, folder / name)
    (folder / "docs" / "figures").mkdir(parents=True)
    return folder


@pytest.fixture(scope="module")
def server(sandbox) -> Iterator[str]:
    """``symbolink serve`` on a free loopback port: what the docs call localhost:8000."""
    port = free_port()
    process = start_server(port, env={"SYMBOLINK_RELOAD_TOKEN": TOKEN}, cwd=sandbox)
    address = f"127.0.0.1:{port}"
    try:
        wait_ready(f"http://{address}", process)
        yield address
    finally:
        assert stop_server(process) == 0


def all_blocks() -> list[Block]:
    return [block for path in documents() for block in blocks(path)]


#: Commands run shorter than documented, to keep the suite's time: the same code path on fewer
#: trials or samples (the documented figures come from `make figures` / `make evaluate`).
SHORTER = {
    "evaluate": ["--trials", "3", "--seeds", "1", "--no-progress"],
    "instances": ["--n", "6"],
}
ASSIGNMENT = re.compile(r"^(?:\w+=\S*\s+)+")


def not_run(command: str) -> str | None:
    if "--host 0.0.0.0" in command:
        return "binds every interface; tests serve on 127.0.0.1 only"
    bare = ASSIGNMENT.sub("", command)  # VAR=value before the command
    return next((why for start, why in NOT_RUN.items() if bare.startswith(start)), None)


def run_command(command: str, sandbox: Path, server: str) -> tuple[int, str]:
    """Run one documented command; ``(exit code, stdout)``."""
    argv = shlex.split(command, comments=True)
    plain = not any(token in ("|", ">", "<", "&&", ";") for token in argv)
    if plain and argv and Path(argv[0]).name == "symbolink" and "=" not in argv[0]:
        if argv[1:2] == ["serve"]:
            return serve_briefly(argv[1:], sandbox), ""
        return run_in_process(argv[1:], sandbox)
    result = subprocess.run(
        ["bash", "-c", ADDRESS.sub(server, command)],
        cwd=sandbox,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "TOKEN": TOKEN, "PATH": f"{BIN}:{os.environ.get('PATH', '')}"},
        check=False,
    )
    return result.returncode, result.stdout + result.stderr[-2000:] * (result.returncode != 0)


def run_in_process(argv: list[str], sandbox: Path) -> tuple[int, str]:
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(sandbox)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
            try:
                code = main([*argv, *SHORTER.get(argv[0], [])] if argv else argv)
            except SystemExit as exit_:  # argparse's --version and --help
                code = exit_.code if isinstance(exit_.code, int) else 1
    finally:
        os.chdir(cwd)
    return code, out.getvalue()


def serve_briefly(argv: list[str], sandbox: Path) -> int:
    """A documented ``symbolink serve ...``: start it on a free port, wait until ready, stop."""
    port = free_port()
    process = start_server(port, *argv[1:], cwd=sandbox)
    try:
        wait_ready(f"http://127.0.0.1:{port}", process)
    finally:
        code = stop_server(process)
    return code


def answer_matches(expected: str, actual: str) -> None:
    """The JSON block equals the command's answer, or (with ``...``) is an excerpt of it."""
    answer = json.loads(actual)
    if "..." not in expected and "…" not in expected:
        assert json.loads(expected) == answer
        return
    compact = json.dumps(answer, separators=(",", ":"), ensure_ascii=False)
    strings = re.findall(r'"((?:[^"\\]|\\.)*)"', expected)
    for fragment in (f for s in strings for f in re.split(r"\s*(?:\.\.\.|…)\s*", s)):
        fragment = " ".join(fragment.split())
        if fragment:
            assert fragment in " ".join(compact.split()), fragment
    numbers = re.findall(r"(?<![\w.\"])-?\d+\.\d+(?:e-?\d+)?(?![\w.])", _without_strings(expected))
    for number in numbers:
        assert re.search(rf"(?<![\d.]){re.escape(number)}(?![\d])", compact), number


def _without_strings(text: str) -> str:
    return re.sub(r'"(?:[^"\\]|\\.)*"', '""', text)


def python_names() -> dict:
    import symbolink
    import symbolink.controller as controller

    names = {name: getattr(controller, name) for name in controller.__all__}
    translation = symbolink.translate(ROOT / "examples" / "pancake.plan")
    return {**names, "translation": translation, "steps": translation.steps}


#: Block kinds the runner runs or checks; other blocks (output listings, tables) are shown only.
RUNNABLE = (*COMMAND_KINDS, "json", "lisp", "plan", "python")
EVERY_BLOCK = all_blocks()
BLOCKS = [block for block in EVERY_BLOCK if block.info in RUNNABLE]


def test_the_runner_sees_every_document():
    paths = {block.path.name for block in BLOCKS}
    assert {"README.md", "service.md", "plans.md"} <= paths
    assert sum(block.info in COMMAND_KINDS for block in BLOCKS) >= 5
    for block in EVERY_BLOCK:
        if block.directive is not None:
            assert block.directive == "skip", f"{block.where}: unknown directive"
            assert block.reason, f"{block.where}: a skipped block must say why"


def test_the_readme_points_at_nothing_a_clone_lacks():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    for link in re.findall(r"`((?:\.\./|docs/|ontologies/|examples/)[\w./-]+)`", text):
        assert (ROOT / link).resolve().is_relative_to(ROOT) and (ROOT / link).exists(), link


@pytest.mark.parametrize("block", BLOCKS, ids=[b.where for b in BLOCKS])
def test_every_documented_example_runs(block, sandbox, server):
    if block.directive == "skip":
        pytest.skip(f"marked in the doc: {block.reason}")
    if block.info in COMMAND_KINDS:
        last = None
        for command in commands(block.text):
            if not_run(command) is not None:
                continue
            code, out = run_command(command, sandbox, server)
            assert code == 0, f"{block.where}: `{command}` exited {code}\n{out[-2000:]}"
            last = out
        ANSWERS[block.where] = last
    elif block.info == "json":
        index = EVERY_BLOCK.index(block)
        previous = EVERY_BLOCK[index - 1] if index > 0 else None
        if block.follows and previous is not None and previous.info in COMMAND_KINDS:
            actual = ANSWERS.get(previous.where)
            assert actual is not None, f"{previous.where} ran no command whose answer to compare"
            answer_matches(block.text, actual)
        else:
            json.loads(block.text)
    elif block.info in ("lisp", "plan"):
        from symbolink.grammar import parse_text

        parse_text(block.text, source=block.where)
    else:
        assert block.info == "python"
        source = ADDRESS.sub(server, block.text)  # localhost:8000 is the live server
        exec(compile(source, block.where, "exec"), python_names())


#: The output of each command block's last command, by block (blocks run in document order).
ANSWERS: dict[str, str | None] = {}
