"""Options and helpers several subcommands share."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from symbolink.core import SymbolinkError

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
        help="OWL file (RDF/XML) to use instead of the bundled one, e.g. one edited in Protégé",
    )


def add_json_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--json", action="store_true", help="print DESIGN.md's wire format instead of tables"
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


def bundled_plan() -> Path:
    """The bundled pancake plan (SPEC §8), installed with the package."""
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
    from symbolink.controller import load_robot, load_scene, scene_from_dict

    if args.robot is not None:
        check_regular(args.robot, "robot", MAX_ROBOT_BYTES)
    robot = load_robot(args.robot)
    if args.scene is None:
        return robot, load_scene()
    text = read_text(args.scene, "scene", MAX_SCENE_BYTES)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise SymbolinkError(
            f"scene {printable(str(args.scene))!r} is not JSON: {error.msg} at line "
            f"{error.lineno}, column {error.colno}"
        ) from None
    except RecursionError:
        raise SymbolinkError(f"scene {printable(str(args.scene))!r} nests too deeply") from None
    return robot, scene_from_dict(data, source=str(args.scene))


def parse_plan_file(path: Path):
    """The plan in the regular UTF-8 file ``path`` (at most :data:`~.files.MAX_PLAN_BYTES`;
    the grammar's reader says where a byte is not UTF-8)."""
    from symbolink.grammar import parse_file

    check_regular(path, "plan", MAX_PLAN_BYTES)
    return parse_file(path, max_bytes=MAX_PLAN_BYTES)


def translate_file(path: Path, args: argparse.Namespace):
    """Parse ``path`` and translate it with the knowledge base named by ``--ontology``."""
    from symbolink.kb import translate_plan

    return translate_plan(parse_plan_file(path), load_kb(args))
