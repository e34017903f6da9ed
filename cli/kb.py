"""``symbolink kb check``: load and reason over the ontology, print what it holds."""

from __future__ import annotations

import argparse
import time

from symbolink.core import SymbolinkError

from .common import add_json_option, add_ontology_option, print_json


def register(subparsers) -> None:
    parser = subparsers.add_parser("kb", help="inspect the knowledge base")
    commands = parser.add_subparsers(dest="kb_command", required=True, metavar="KB_COMMAND")
    check = commands.add_parser(
        "check",
        help="load, reason (HermiT) and report consistency and counts",
        description="Load the ontology into a private world, run HermiT, and print whether it "
        "is consistent and how many actions, synonyms, objects and rules it holds. "
        "Exit 1 when it is inconsistent, 2 when it cannot be read.",
    )
    add_ontology_option(check)
    add_json_option(check)
    check.add_argument(
        "--no-cache", action="store_true", help="ignore the compiled-snapshot cache (reason anew)"
    )
    check.set_defaults(func=run_check)


def run_check(args: argparse.Namespace) -> int:
    from symbolink.kb import InconsistentOntologyError, load_knowledge
    from symbolink.kb.loader import cached_knowledge

    started = time.perf_counter()
    kb = None if args.no_cache else cached_knowledge(args.ontology)
    reasoned = "cache"
    try:
        if kb is None:
            kb = load_knowledge(args.ontology, use_cache=not args.no_cache)
            reasoned = "hermit"
    except InconsistentOntologyError as error:
        if args.json:
            print_json({"consistent": False, "error": str(error), **_jsonable(error)})
        else:
            print(f"INCONSISTENT: {error}")
        return 1
    except SymbolinkError:
        raise
    elapsed = time.perf_counter() - started
    stats = kb.stats()
    if args.json:
        print_json(
            {
                "consistent": True,
                "reasoned": reasoned,
                "source": str(kb.source_path),
                "digest": kb.digest,
                **stats,
            }
        )
        return 0
    print(f"{'ontology':<14} {kb.source_path}")
    print(f"{'digest':<14} {kb.digest[:16]}")
    how = (
        "HermiT ran now"
        if reasoned == "hermit"
        else "from the snapshot cache: HermiT found it consistent when the entry was made"
    )
    print(f"{'consistent':<14} yes ({how}), loaded in {elapsed:.2f} s")
    for key, value in stats.items():
        print(f"{key:<14} {value}")
    return 0


def _jsonable(error: SymbolinkError) -> dict[str, object]:
    return {k: v for k, v in error.details.items() if isinstance(v, (str, int, float, list))}
