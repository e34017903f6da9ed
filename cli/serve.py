"""``symbolink serve``: run the HTTP service under uvicorn.

Command-line options are handed to the app (and to every worker process) as ``SYMBOLINK_*``
environment variables; each worker builds its app with
``symbolink.service.app:create_app_from_env``. Other settings (reload token, limits, CORS) are
environment variables only — see docs/service.md.
"""

from __future__ import annotations

import argparse
import os

from symbolink.core import SymbolinkError

from .common import add_ontology_option
from .files import printable

FACTORY = "symbolink.service.app:create_app_from_env"
#: uvicorn's HTTP protocol with TCP_NODELAY (see that module: without it, N workers stall).
PROTOCOL = "symbolink.service.http_protocol:NoDelayHTTPProtocol"


def _port(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"port must be a number, got {text!r}") from None
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"port must be 0..65535, got {port}")
    return port


def _workers(text: str) -> int:
    try:
        workers = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"workers must be a number, got {text!r}") from None
    if workers < 1:
        raise argparse.ArgumentTypeError(f"workers must be >= 1, got {workers}")
    return workers


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "serve",
        help="run the HTTP service for planners",
        description="Serve /v1/translate, /v1/check, /v1/execute and /v1/kb over HTTP "
        "(OpenAPI at /docs). Settings not given here come from SYMBOLINK_* environment "
        "variables (docs/service.md).",
    )
    parser.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    parser.add_argument("--port", type=_port, default=8000, help="TCP port (default 8000)")
    parser.add_argument(
        "--workers",
        type=_workers,
        default=1,
        metavar="N",
        help="worker processes, each with its own KB snapshot (default 1)",
    )
    add_ontology_option(parser)
    parser.add_argument(
        "--watch",
        action="store_true",
        help="reload the knowledge base when the ontology file changes (e.g. a Protégé save)",
    )
    parser.add_argument(
        "--log-level",
        default="info",
        choices=("critical", "error", "warning", "info", "debug"),
        help="uvicorn's log level (default info)",
    )
    parser.set_defaults(func=run)


def log_config(level: str) -> dict:
    """uvicorn's logging configuration, with the service's own ``symbolink`` logger added
    (reloads, watch events, load failures) in the same format."""
    import copy

    from uvicorn.config import LOGGING_CONFIG

    config = copy.deepcopy(LOGGING_CONFIG)
    config["loggers"]["symbolink"] = {
        "handlers": ["default"],
        "level": level.upper(),
        "propagate": False,
    }
    return config


def run(args: argparse.Namespace) -> int:
    if args.ontology is not None:
        path = args.ontology.expanduser().resolve()
        if not path.is_file():
            shown = printable(str(args.ontology))
            problem = "is not a regular file" if path.exists() else "does not exist"
            raise SymbolinkError(f"ontology file {shown!r} {problem}")
        os.environ["SYMBOLINK_ONTOLOGY"] = str(path)
    if args.watch:
        os.environ["SYMBOLINK_WATCH"] = "true"

    from pydantic import ValidationError
    from symbolink.service.settings import get_settings

    get_settings.cache_clear()
    try:
        settings = get_settings()  # refuse bad SYMBOLINK_* values here, not in every worker
    except ValidationError as error:
        problems = "; ".join(
            f"SYMBOLINK_{'_'.join(str(p) for p in e['loc']).upper()}: {e['msg']}"
            for e in error.errors()
        )
        raise SymbolinkError(f"invalid settings: {problems}") from None

    import uvicorn

    uvicorn.run(
        FACTORY,
        factory=True,
        host=args.host,
        port=args.port,
        workers=args.workers,
        log_level=args.log_level,
        log_config=log_config(args.log_level),
        http=PROTOCOL,
        # SIGTERM: requests in flight get at most one execution's wall time, then are cancelled
        # (which stops their execution workers)
        timeout_graceful_shutdown=int(settings.execution_wall_timeout) + 5,
    )
    return 0
