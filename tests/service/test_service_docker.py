"""The Docker recipe, checked without a Docker engine: statically, and by running its install.

The slow test builds the project's wheel (as the Dockerfile's build stage does), installs it
with ``--no-deps`` into a fresh virtual environment whose dependencies come from ``.venv``, and
checks that the installed package serves: the app imports, the ontology, grammar, robot and scene
files are inside the installed package, and ``symbolink serve --help`` runs.
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCKER = ROOT / "docker"


def instructions(path: Path) -> list[tuple[str, str]]:
    """``(KEYWORD, arguments)`` of a Dockerfile, continuation lines joined, comments dropped."""
    result: list[tuple[str, str]] = []
    pending = ""
    for raw in path.read_text(encoding="utf-8").splitlines():
        line = raw.strip()
        if not line or (line.startswith("#") and not pending):
            continue
        if line.startswith("#"):
            continue  # a comment inside a continued instruction
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        full = (pending + line).strip()
        pending = ""
        keyword, _, arguments = full.partition(" ")
        result.append((keyword.upper(), arguments.strip()))
    assert not pending, "a continuation line ends the file"
    return result


def stages(path: Path) -> list[list[tuple[str, str]]]:
    """The instructions grouped by build stage (each starting with FROM)."""
    groups: list[list[tuple[str, str]]] = []
    for keyword, arguments in instructions(path):
        if keyword == "FROM":
            groups.append([])
        assert groups, f"{keyword} before the first FROM"
        groups[-1].append((keyword, arguments))
    return groups


def _exec_form(arguments: str) -> list[str]:
    import json

    return json.loads(arguments) if arguments.startswith("[") else shlex.split(arguments)


@pytest.fixture(scope="module")
def final_stage() -> list[tuple[str, str]]:
    return stages(DOCKER / "Dockerfile")[-1]


def _all(stage, keyword):
    return [arguments for k, arguments in stage if k == keyword]


def test_the_python_stages_are_slim_python_311_and_the_page_is_built_with_node():
    images = [stage[0][1].split()[0] for stage in stages(DOCKER / "Dockerfile")]
    # the studio page (npm ci from the lockfile), then the wheels and the runtime
    assert re.fullmatch(r"node:20-bookworm-slim", images[0]), images
    for image in images[1:]:
        assert re.fullmatch(r"python:3\.11-slim(-\w+)?", image), image


def test_the_wheel_is_built_with_the_studio_page():
    build = stages(DOCKER / "Dockerfile")[1]
    copies = _all(build, "COPY")
    assert "--from=studio /src/service/studio_static/ service/studio_static/" in copies


def test_the_service_does_not_run_as_root(final_stage):
    users = _all(final_stage, "USER")
    assert users, "no USER: the container would run as root"
    user = users[-1].split(":")[0]
    assert user not in ("root", "0")
    assert user.isdigit(), "a numeric UID lets Kubernetes' runAsNonRoot check it"
    keywords = [k for k, _ in final_stage]
    assert keywords.index("USER") < keywords.index("CMD")
    created = " ".join(_all(final_stage, "RUN"))
    assert f"--uid {user}" in created  # the user exists


def test_a_java_runtime_for_the_reasoner_is_installed(final_stage):
    assert any("default-jre-headless" in run for run in _all(final_stage, "RUN"))


def test_the_project_is_pip_installed_from_the_built_wheels():
    _, build, final = stages(DOCKER / "Dockerfile")  # studio, build, runtime
    assert any(re.search(r"pip wheel .*--wheel-dir /wheels \.$", r) for r in _all(build, "RUN"))
    installs = [r for r in _all(final, "RUN") if "pip install" in r]
    assert installs and "--no-index" in installs[0] and "symbolink-" in installs[0]
    assert "from=build" in installs[0]


def test_healthcheck_asks_readyz_with_python(final_stage):
    (check,) = _all(final_stage, "HEALTHCHECK")
    command = _exec_form(check.partition("CMD")[2].strip())
    assert command[:2] == ["python", "-c"]
    assert "/readyz" in command[2]
    assert "curl" not in check and "wget" not in check  # not in slim images
    compile(command[2], "<healthcheck>", "exec")  # the snippet is valid Python


def test_the_command_serves_on_all_interfaces_on_the_exposed_port(final_stage):
    (exposed,) = _all(final_stage, "EXPOSE")
    (cmd,) = _all(final_stage, "CMD")
    command = _exec_form(cmd)
    assert command[:2] == ["symbolink", "serve"]
    assert command[command.index("--host") + 1] == "0.0.0.0"
    port = command[command.index("--port") + 1] if "--port" in command else "8000"
    assert exposed.split("/")[0] == port
    health = _all(final_stage, "HEALTHCHECK")[0]
    assert f":{port}/readyz" in health


def test_the_build_context_leaves_out_local_state():
    ignored = (DOCKER / "Dockerfile.dockerignore").read_text(encoding="utf-8").split()
    for entry in (".git", ".venv", "tests"):
        assert entry in ignored


def test_compose_runs_replicas_behind_nginx():
    text = (DOCKER / "compose.yaml").read_text(encoding="utf-8")
    replicas = re.search(r"replicas:\s*(\d+)", text)
    assert replicas and int(replicas.group(1)) >= 2
    assert re.search(r"image:\s*nginx:[\d.]+", text)
    assert "dockerfile: docker/Dockerfile" in text and "context: .." in text
    assert "./nginx.conf:/etc/nginx/nginx.conf:ro" in text
    assert "condition: service_healthy" in text
    assert "\t" not in text  # YAML forbids tabs for indentation
    for mount in re.findall(r"-\s*(\.\.?/[^:\s]+):", text):
        assert (DOCKER / mount).exists(), mount


def test_nginx_balances_the_replicas():
    text = (DOCKER / "nginx.conf").read_text(encoding="utf-8")
    code = "\n".join(line.split("#", 1)[0] for line in text.splitlines())
    assert code.count("{") == code.count("}")
    upstream = re.search(r"upstream\s+(\w+)\s*{([^}]*)}", code)
    assert upstream and "server api:8000" in upstream.group(2)
    assert f"proxy_pass http://{upstream.group(1)};" in code
    size = re.search(r"client_max_body_size\s+(\d+)([km]?);", code)
    factor = {"": 1, "k": 1024, "m": 1024**2}[size.group(2)]
    assert int(size.group(1)) * factor > 256 * 1024  # the service answers 413 itself


def _built_wheel(tmp_path: Path) -> Path:
    """The project's wheel, built without isolation (nothing downloaded) from a copy of it."""
    source = tmp_path / "src"
    shutil.copytree(
        ROOT,
        source,
        ignore=shutil.ignore_patterns(
            ".git",
            ".venv",
            "build",
            "dist",
            "*.egg-info",
            "__pycache__",
            ".*_cache",
            ".hypothesis",
            "tests",
            "out",
        ),
    )
    wheels = tmp_path / "wheels"
    subprocess.run(
        [*_PIP, "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", wheels, source],
        check=True,
        timeout=300,
    )
    (wheel,) = wheels.glob("symbolink-*.whl")
    return wheel


def _fresh_environment_with(wheel: Path, venv: Path) -> Path:
    """A new virtual environment at ``venv`` with only ``wheel`` installed and .venv's
    dependencies on its path; its python."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", venv], check=True, timeout=120)
    python = venv / "bin" / "python"
    subprocess.run(
        [*_PIP, "--python", python, "install", "-q", "--no-deps", "--no-index", wheel],
        check=True,
        timeout=300,
    )
    # Dependencies from .venv, as a plain path: its .pth files (the editable install's finder)
    # are not run, so `symbolink` can only come from the wheel.
    purelib = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
        timeout=60,
    ).stdout.strip()
    Path(purelib, "dependencies-from-dot-venv.pth").write_text(
        sysconfig.get_paths()["purelib"] + "\n", encoding="utf-8"
    )
    return python


_PIP = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--no-input"]


@pytest.mark.slow
def test_the_built_wheel_installs_and_serves_from_a_fresh_environment(tmp_path):
    from importlib.metadata import version

    setuptools = version("setuptools")
    assert int(setuptools.split(".")[0]) >= 77, (
        f".venv has setuptools {setuptools}; building without isolation (no download at test "
        "time) needs the build-system's setuptools>=77: install the dev extra"
    )
    venv = tmp_path / "venv"
    python = _fresh_environment_with(_built_wheel(tmp_path), venv)
    probe = """
import sys
from importlib import resources
import symbolink
from symbolink.service.app import create_app
from symbolink.service.settings import Settings
assert symbolink.__file__.startswith(sys.prefix), symbolink.__file__
create_app(Settings())
owl = resources.files("symbolink.ontologies") / "symbolink.owl"
assert owl.is_file() and owl.read_bytes().lstrip().startswith(b"<?xml"), owl
assert (resources.files("symbolink.grammar") / "designator.lark").is_file()
assert (resources.files("symbolink.controller.robots") / "lwr4_spatula.urdf").is_file()
assert (resources.files("symbolink.controller.scenes") / "pancake.json").is_file()
import symbolink.service.routers.translate
print("ok", symbolink.__file__)
"""
    result = subprocess.run([python, "-c", probe], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("ok " + str(venv))
    serve_help = subprocess.run(
        [venv / "bin" / "symbolink", "serve", "--help"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert serve_help.returncode == 0, serve_help.stderr
    assert "--workers" in serve_help.stdout
