"""Options and helpers several subcommands share."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .files import (
    MAX_ONTOLOGY_BYTES,
    MAX_PLAN_BYTES,
    MAX_ROBOT_BYTES,
    MAX_SCENE_BYTES,
    check_regular,
    printable,
    read_text,
)


def add_ontology_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--ontology",
        type=Path,
        default=None,
        metavar="PATH",
        help="OWL file to use instead of the bundled one, e.g. one saved by Protégé (RDF/XML, "
        "OWL/XML, Turtle, Manchester, Functional, N-Triples, N3, TriG or JSON-LD)",
    )


def add_json_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--json",
        action="store_true",
        help="print the wire format (docs/wire-format.md) instead of tables",
    )


def print_json(data: object) -> None:
    json.dump(data, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def load_kb(args: argparse.Namespace):
    """The knowledge base named by ``--ontology`` (bundled by default; a regular file of at
    most :data:`~.files.MAX_ONTOLOGY_BYTES`)."""
    from symbolink.kb import load_knowledge

    if args.ontology is not None:
        check_regular(args.ontology, "ontology", MAX_ONTOLOGY_BYTES)
    return load_knowledge(args.ontology)


def add_strict_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--strict",
        action="store_true",
        help="exit 1 when an instruction is ignored (every one ignored included), "
        "naming each with its reason",
    )


def strictly_failed(args: argparse.Namespace, translation) -> bool:
    """Under ``--strict``: True (and a line on stderr) when an instruction was ignored; the
    tables or JSON on stdout give each one's reason."""
    if not getattr(args, "strict", False) or not translation.ignored:
        return False
    nothing_left = not any(step.chains for step in translation.steps)
    print(
        f"symbolink: --strict: {len(translation.ignored)} instruction(s) ignored"
        + ("; nothing was translated" if nothing_left else ""),
        file=sys.stderr,
    )
    return True


def read_plan(path: Path):
    """The plan in the file ``path``; ``-`` reads standard input (UTF-8, same size limit)."""
    from symbolink.grammar import GrammarError, parse_text
    from symbolink.grammar.reader import STDIN, decode_utf8

    if str(path) != "-":
        return parse_plan_file(path)
    data = sys.stdin.buffer.read(MAX_PLAN_BYTES + 1)
    if len(data) > MAX_PLAN_BYTES:
        raise GrammarError(
            f"input is more than {MAX_PLAN_BYTES} bytes; the limit is {MAX_PLAN_BYTES}",
            source=STDIN,
        )
    return parse_text(decode_utf8(data, STDIN), source=STDIN)


def bundled_plan() -> Path:
    """The bundled pancake plan (``examples/pancake.plan``), installed with the package."""
    from importlib import resources

    return Path(str(resources.files("symbolink.examples").joinpath("pancake.plan")))


def add_execution_options(parser: argparse.ArgumentParser) -> None:
    """--scene, --robot and --ontology, shared by the commands that execute a plan."""
    parser.add_argument(
        "--scene", type=Path, default=None, metavar="FILE", help="scene JSON (docs/scene.md)"
    )
    parser.add_argument(
        "--robot",
        type=Path,
        default=None,
        metavar="URDF",
        help="robot URDF (default: LWR4+spatula)",
    )
    add_ontology_option(parser)


def load_robot_and_scene(args: argparse.Namespace):
    """The robot and scene named by ``--robot`` and ``--scene`` (regular files, size-capped,
    the scene UTF-8 JSON), the bundled ones by default."""
    from symbolink.controller import load_robot, load_scene, scene_from_text

    if args.robot is not None:
        check_regular(args.robot, "robot", MAX_ROBOT_BYTES)
    robot = load_robot(args.robot)
    if args.scene is None:
        return robot, load_scene()
    text = read_text(args.scene, "scene", MAX_SCENE_BYTES)
    return robot, scene_from_text(text, source=printable(str(args.scene)))


def parse_plan_file(path: Path):
    """The plan in the regular UTF-8 file ``path`` (at most :data:`~.files.MAX_PLAN_BYTES`;
    the grammar's reader says where a byte is not UTF-8)."""
    from symbolink.grammar import parse_file

    check_regular(path, "plan", MAX_PLAN_BYTES)
    return parse_file(path, max_bytes=MAX_PLAN_BYTES)


def translate_file(path: Path, args: argparse.Namespace):
    """Parse ``path`` (``-``: stdin) and translate it with the knowledge base named by
    ``--ontology``."""
    from symbolink.kb import translate_plan

    return translate_plan(read_plan(path), load_kb(args))
