"""Prometheus metrics of one app, in the app's own registry (never the global one).

With ``--workers N`` every worker process has its own registry: a scrape sees the worker that
answered it. Scale out with one worker per container (see docs/service.md) and let Prometheus
scrape each replica.
"""

from __future__ import annotations

import time
from collections.abc import Collection
from typing import Any

from prometheus_client import (
    CONTENT_TYPE_LATEST,
    CollectorRegistry,
    Counter,
    Gauge,
    Histogram,
    generate_latest,
)

from .body_guard import ASGIApp, Message, Receive, Scope, Send

#: Latency buckets [s]: sub-millisecond translations up to minute-long executions.
LATENCY_BUCKETS = (0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0)
LATENCY_BUCKETS += (2.5, 5.0, 10.0, 30.0, 60.0, 120.0)


class Metrics:
    """The counters, histograms and gauges of one app, in ``registry``."""

    def __init__(self, registry: CollectorRegistry | None = None) -> None:
        self.registry = registry if registry is not None else CollectorRegistry()
        self._add_http_metrics(self.registry)
        self._add_kb_metrics(self.registry)
        self._add_work_metrics(self.registry)

    def _add_http_metrics(self, r: CollectorRegistry) -> None:
        self.requests = Counter(
            "symbolink_http_requests",
            "HTTP requests answered.",
            ("method", "route", "status"),
            registry=r,
        )
        self.latency = Histogram(
            "symbolink_http_request_duration_seconds",
            "Time to answer an HTTP request [s].",
            ("method", "route"),
            buckets=LATENCY_BUCKETS,
            registry=r,
        )

    def _add_kb_metrics(self, r: CollectorRegistry) -> None:
        self.reloads = Counter(
            "symbolink_kb_reloads",
            "Knowledge-base loads, by trigger (startup, api, watch) and result (ok, failed).",
            ("trigger", "result"),
            registry=r,
        )
        self.kb_loaded = Gauge(
            "symbolink_kb_loaded", "1 when a knowledge base is serving.", registry=r
        )
        self.kb_last_reload_failed = Gauge(
            "symbolink_kb_last_reload_failed",
            "1 when the latest load attempt failed (the previous KB serves on).",
            registry=r,
        )
        self.kb_loaded_timestamp = Gauge(
            "symbolink_kb_loaded_timestamp_seconds",
            "Unix time [s] the serving knowledge base was loaded.",
            registry=r,
        )
        self.kb_info = Gauge(
            "symbolink_kb_info",
            "The serving knowledge base (value 1), by digest.",
            ("digest",),
            registry=r,
        )

    def _add_work_metrics(self, r: CollectorRegistry) -> None:
        self.translation_errors = Counter(
            "symbolink_translation_errors",
            "Translations refused, by error title (syntax error, unknown name, ...).",
            ("error",),
            registry=r,
        )
        self.ignored = Counter(
            "symbolink_translation_ignored_instructions",
            "Instructions reported as ignored by translations.",
            registry=r,
        )
        self.cache = Counter(
            "symbolink_translate_cache_lookups",
            "Translation cache lookups, by result (hit, miss).",
            ("result",),
            registry=r,
        )
        self.executions = Counter(
            "symbolink_executions",
            "Executions, by result (reached: every step reached; unreached; timeout: stopped at "
            "the wall-time bound; cancelled: the client hung up).",
            ("result",),
            registry=r,
        )

    def record_reload(self, trigger: str, ok: bool, digest: str | None, at: float) -> None:
        """Count a load attempt; on success show ``digest`` as the serving KB."""
        self.reloads.labels(trigger=trigger, result="ok" if ok else "failed").inc()
        self.kb_last_reload_failed.set(0 if ok else 1)
        if ok and digest is not None:
            self.kb_info.clear()
            self.kb_info.labels(digest=digest).set(1)
            self.kb_loaded.set(1)
            self.kb_loaded_timestamp.set(at)

    def exposition(self) -> tuple[bytes, str]:
        """The text format of the registry and its content type."""
        return generate_latest(self.registry), CONTENT_TYPE_LATEST


class MetricsMiddleware:
    """Counts requests and times them, labelled by route template (bounded label values).

    ``routes`` are the app's path templates: a request answered before routing (413, 415 from
    the body guard) is labelled with its path when that is one of them, else ``unmatched``.
    """

    def __init__(self, app: ASGIApp, *, metrics: Metrics, routes: Collection[str]) -> None:
        self.app = app
        self.metrics = metrics
        self.routes = frozenset(routes)
        #: (method, route, status) → its counter and histogram children: ``labels()`` looks
        #: them up under a lock each time. As bounded as the registry's own label values.
        self._children: dict[tuple[str, str, str], tuple[Any, Any]] = {}

    def _record(self, method: str, route: str, status: str, seconds: float) -> None:
        children = self._children.get((method, route, status))
        if children is None:
            children = (
                self.metrics.requests.labels(method=method, route=route, status=status),
                self.metrics.latency.labels(method=method, route=route),
            )
            self._children[(method, route, status)] = children
        children[0].inc()
        children[1].observe(seconds)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        start = time.perf_counter()
        status = 500

        async def send_status(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = int(message["status"])
            await send(message)

        try:
            await self.app(scope, receive, send_status)
        finally:
            route = scope.get("route")
            label = getattr(route, "path", None)
            if label is None:
                path = scope.get("path", "")
                label = path if path in self.routes else "unmatched"
            self._record(scope.get("method", ""), label, str(status), time.perf_counter() - start)
