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
