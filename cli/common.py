"""Options and helpers several subcommands share."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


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
    """The knowledge base named by ``--ontology`` (bundled by default)."""
    from symbolink.kb import load_knowledge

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
    from symbolink.controller import load_robot, load_scene

    return load_robot(args.robot), load_scene(args.scene)


def translate_file(path: Path, args: argparse.Namespace):
    """Parse ``path`` and translate it with the knowledge base named by ``--ontology``."""
    from symbolink.grammar import parse_file
    from symbolink.kb import translate_plan

    plan = parse_file(path)
    return translate_plan(plan, load_kb(args))
