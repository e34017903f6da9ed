"""The HTTP service: ``create_app(settings)`` builds a FastAPI app; nothing happens at import.

The knowledge base is loaded in the app's lifespan, in a worker thread, so the server answers
``/healthz`` at once and ``/readyz`` turns 200 when the snapshot serves (503 before). Tests and
embedders may pass an already loaded snapshot (``knowledge=``). The robot and scene are loaded
on first use by /v1/execute or a /v1/check rank test (or at start-up with
``SYMBOLINK_PRELOAD_ROBOT``). ``symbolink serve`` runs it under uvicorn, with
:func:`create_app_from_env` as the factory of each worker.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import anyio
from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from symbolink import __version__

from .api_docs import install_api_docs
from .body_guard import BodyGuard
from .cache import AnswerCache
from .errors import OntologyRejected
from .executions import ExecutionPool
from .metrics import Metrics, MetricsMiddleware
from .problem_models import problem_schema
from .problems import install_problem_handlers
from .routers import check, execute, health, kb, problems, translate
from .services import Services
from .settings import Settings, get_settings
from .state import KnowledgeState
from .watch import watch_ontology
from .work_pool import WorkPool

if TYPE_CHECKING:
    from symbolink.kb import KnowledgeBase

log = logging.getLogger("symbolink.service")

DESCRIPTION = """\
Turns symbolic action descriptions (CRAM designators, the paper's action–object–object
triples, plans of steps) into constraint sets on a virtual linkage, checks them for conflicts,
and executes them on a simulated robot. Errors are RFC 9457 problem details
(`application/problem+json`); see `/problems` for their types.
"""


def _loader(settings: Settings):
    def load() -> KnowledgeBase:
        from symbolink.kb import load_knowledge

        return load_knowledge(
            settings.ontology, cache_dir=settings.cache_dir, use_cache=settings.use_cache
        )

    return load


def _watched_path(settings: Settings, state: KnowledgeState):
    def path() -> Path | None:
        if settings.ontology is not None:
            return Path(settings.ontology)
        snapshot = state.current
        return Path(snapshot.kb.source_path) if snapshot is not None else None

    return path


def _document_problems(app: FastAPI) -> None:
    """Put the problem-document schema the routes' error answers refer to into the OpenAPI
    document (``problem_responses`` refers to it; no route returns it as a model)."""
    build = app.openapi

    def openapi() -> dict[str, Any]:
        document = build()  # built once, then cached by FastAPI
        schemas = document.setdefault("components", {}).setdefault("schemas", {})
        schemas.setdefault("ProblemOut", problem_schema())
        return document

    app.openapi = openapi  # type: ignore[method-assign]


def create_app(
    settings: Settings | None = None, *, knowledge: KnowledgeBase | None = None
) -> FastAPI:
    """The service app. ``knowledge``: serve this snapshot instead of loading one at start-up
    (reloads still read ``settings.ontology``)."""
    settings = settings if settings is not None else get_settings()
    metrics = Metrics()
    state = KnowledgeState(_loader(settings), metrics, freeze_gc=settings.freeze_gc)
    services = Services(
        settings=settings,
        state=state,
        metrics=metrics,
        cache=AnswerCache(settings.translate_cache_size),
        work=WorkPool(settings.worker_threads, settings.max_queued),
        executions=ExecutionPool(settings),
    )
    app = FastAPI(
        title="symbolink",
        version=__version__,
        description=DESCRIPTION,
        lifespan=_lifespan(services, knowledge),
        docs_url=None,  # served offline by install_api_docs
        redoc_url=None,  # not served: ReDoc fetches its logo from a CDN (api_docs.py)
        # FastAPI's native OpenTelemetry hooks are off: the service's metrics are Prometheus
        # (metrics.py), and the hooks asked the global providers on every request.
        telemetry={"tracing": False, "metrics": False, "logs": False},
    )
    app.state.services = services
    _install_routes_and_middleware(app, settings, metrics)
    return app


def _lifespan(services: Services, knowledge: KnowledgeBase | None):
    """The app's lifespan: the first load of the knowledge base (or ``knowledge``), the robot's
    preload and the ontology watcher while it serves; the pools closed when it stops."""
    settings, state = services.settings, services.state

    async def initial_load() -> None:
        # A failure is logged and kept by the state; /readyz answers 503 with the reason.
        with contextlib.suppress(OntologyRejected):
            await anyio.to_thread.run_sync(state.reload, "startup", abandon_on_cancel=True)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        async with anyio.create_task_group() as tasks:
            if knowledge is not None:
                state.install(knowledge, "startup")
            else:
                tasks.start_soon(initial_load)
            if settings.preload_robot:
                tasks.start_soon(services.runtime_preload)
            if settings.watch:
                tasks.start_soon(
                    watch_ontology, state, _watched_path(settings, state), settings.watch_interval
                )
            try:
                yield
            finally:
                tasks.cancel_scope.cancel()
                services.work.close()
                await services.executions.close()

    return lifespan


def _install_routes_and_middleware(app: FastAPI, settings: Settings, metrics: Metrics) -> None:
    """The routers, the problem handlers, the offline API docs and the middleware stack."""
    routers = [m.router for m in (translate, check, execute, kb, health, problems)]
    from .routers.viewers import VIEWER_ROUTERS  # the studio's read-only routers

    routers += VIEWER_ROUTERS
    for router in routers:
        app.include_router(router)
    install_problem_handlers(app)
    _document_problems(app)
    install_api_docs(app)

    # Outermost last: metrics see everything, CORS wraps the guard's refusals too.
    app.add_middleware(BodyGuard, max_bytes=settings.max_body_bytes)
    if settings.cors_origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=settings.cors_origins,
            allow_methods=["GET", "POST"],
            allow_headers=["Authorization", "Content-Type"],
        )
    app.add_middleware(
        MetricsMiddleware,
        metrics=metrics,
        routes=[route.path for router in routers for route in router.routes],
    )


def create_app_from_env() -> FastAPI:
    """The app with settings from ``SYMBOLINK_*`` environment variables (uvicorn factory)."""
    return create_app(get_settings())
