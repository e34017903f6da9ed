"""``symbolink`` command line: one module per subcommand, each with ``register(subparsers)``.

Exit codes: 0 success, 1 the work ran but found a problem (an incompatible or unreached step;
``kb check`` finding the ontology inconsistent), 2 bad input (syntax error, unknown name,
unreadable file, an unusable ontology). Errors are printed without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from symbolink import __version__
from symbolink.core import SymbolinkError

#: Subcommand modules under ``symbolink.cli``; each defines ``register(subparsers)`` which adds
#: its parser and sets ``func`` (``args -> int`` exit code) as the parser's default.
SUBCOMMANDS = ("translate", "kb", "run", "evaluate", "instances", "figures", "serve")

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="symbolink",
        description="Turn symbolic action designators into constraint sets and execute them.",
    )
    parser.add_argument("--version", action="version", version=f"symbolink {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"symbolink.cli.{name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    # A terminal that cannot show a character of a name (a cp1252 console, PYTHONIOENCODING=
    # ascii) gets an escape instead of a UnicodeEncodeError.
    if hasattr(sys.stdout, "reconfigure"):
        sys.stdout.reconfigure(errors="backslashreplace")
    try:
        code = int(args.func(args))
        sys.stdout.flush()  # a write error of buffered output surfaces here, not at exit
        return code
    except SymbolinkError as error:
        from .files import printable

        print(f"symbolink: {printable(str(error))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        # The reader went away (``| head``): nothing more can be shown; keep the interpreter's
        # final flush from raising again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, as a shell reports a command killed by it
    except OSError as error:  # writing the output: a full disk, a closed or read-only stream
        from .files import printable

        print(f"symbolink: cannot write the output: {printable(str(error))}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
