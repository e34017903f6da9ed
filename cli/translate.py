"""``symbolink translate FILE``: designators, triples or a plan → constraint sets per step."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .common import (
    add_json_option,
    add_ontology_option,
    add_strict_option,
    print_json,
    strictly_failed,
    translate_file,
)
from .files import printable
from .tables import format_translation


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "translate",
        help="translate a designator/plan file into constraint sets",
        description="Read CRAM designators, triples or a plan and print the constraint set of "
        "every step (per chain: axes, ranges, weights and the constraints behind them). "
        "Exit 0 on success, 1 when a step is incompatible (or, with --strict, an instruction "
        "is ignored), 2 on bad input.",
    )
    parser.add_argument(
        "file", type=Path, help="designator or plan file (e.g. examples/pancake.plan; - = stdin)"
    )
    add_json_option(parser)
    add_strict_option(parser)
    add_ontology_option(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    translation = translate_file(args.file, args)
    if args.json:
        from symbolink.service.answers import TranslationOut  # the service's wire format

        print_json(TranslationOut.wire_of(translation))
    else:
        sys.stdout.write(printable(format_translation(translation)))
    failed = strictly_failed(args, translation)
    return 0 if translation.compatible and not failed else 1
