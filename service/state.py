"""The serving knowledge-base snapshot and its atomic replacement.

Requests read :attr:`KnowledgeState.current` once and use that snapshot to the end (it is
immutable). A reload builds a whole new snapshot off to the side and swaps one reference; if the
new ontology cannot be loaded or is inconsistent the old snapshot keeps serving and the failure is
kept for ``/readyz`` and ``/metrics``. Reloads are serialised by a lock; readers never wait.
"""

from __future__ import annotations

import gc
import logging
import re
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import PurePath
from typing import TYPE_CHECKING, Any

from symbolink.core import SymbolinkError

from .errors import KnowledgeNotReady, OntologyRejected

if TYPE_CHECKING:
    from symbolink.kb import KnowledgeBase

    from .metrics import Metrics

log = logging.getLogger("symbolink.service")

#: Builds a fresh snapshot (loads, reasons, compiles); raises a SymbolinkError when it cannot.
Loader = Callable[[], "KnowledgeBase"]


@dataclass(frozen=True)
class Snapshot:
    """A serving knowledge base, when (unix time [s]) and why it was loaded."""

    kb: KnowledgeBase
    loaded_at: float
    trigger: str


@dataclass(frozen=True)
class LoadAttempt:
    """One load attempt: ``ok``, and when it failed, the error's title, message and details."""

    at: float
    trigger: str
    ok: bool
    digest: str | None = None
    error: str | None = None
    title: str | None = None
    details: dict[str, Any] = field(default_factory=dict)


class KnowledgeState:
    """Holds the serving snapshot; ``loader`` builds new ones, ``metrics`` counts attempts."""

    def __init__(
        self, loader: Loader, metrics: Metrics | None = None, *, freeze_gc: bool = False
    ) -> None:
        self._loader = loader
        self._metrics = metrics
        self._freeze_gc = freeze_gc
        self._lock = threading.Lock()
        self._current: Snapshot | None = None
        self._last_attempt: LoadAttempt | None = None
        self._last_failure: LoadAttempt | None = None

    # -- reading ----------------------------------------------------------------------------
    @property
    def current(self) -> Snapshot | None:
        return self._current

    @property
    def last_attempt(self) -> LoadAttempt | None:
        return self._last_attempt

    @property
    def last_failure(self) -> LoadAttempt | None:
        return self._last_failure

    @property
    def ready(self) -> bool:
        return self._current is not None

    def require(self) -> KnowledgeBase:
        """The serving knowledge base; :class:`KnowledgeNotReady` (503) before the first load.

        The refusal goes to any client: it gives the reason of a failed load without the
        server's paths (the ontology by its file name); ``/readyz`` has the operator's view.
        """
        snapshot = self._current
        if snapshot is None:
            failure = self._last_failure
            why = ""
            if failure is not None:
                why = f"; the last load failed: {_without_paths(failure)}"
            raise KnowledgeNotReady(f"the knowledge base is not loaded yet{why} (see /readyz)")
        return snapshot.kb

    # -- replacing --------------------------------------------------------------------------
    def install(self, kb: KnowledgeBase, trigger: str) -> Snapshot:
        """Serve ``kb`` (an already built snapshot) from now on."""
        with self._lock:
            return self._swap(kb, trigger)

    def reload(self, trigger: str) -> tuple[Snapshot | None, Snapshot]:
        """Build a new snapshot and serve it; return ``(previous, new)``.

        Raises :class:`OntologyRejected` (with the reasons) when the loader fails; the previous
        snapshot, if any, keeps serving.
        """
        with self._lock:
            previous = self._current
            try:
                kb = self._loader()
            except Exception as error:
                self._record_failure(trigger, error, previous)
                if isinstance(error, SymbolinkError):
                    message = error.message
                    details = dict(error.details)
                else:  # a loader bug or a library error it did not wrap: still not a 500
                    log.exception("unexpected error while loading the knowledge base")
                    message = f"{type(error).__name__}: {error}"
                    details = {}
                serving = previous.kb.digest if previous is not None else None
                keeps = (
                    f"; the previous knowledge base ({serving}) keeps serving"
                    if serving
                    else "; no knowledge base is serving"
                )
                raise OntologyRejected(
                    f"the ontology was not loaded: {message}{keeps}",
                    reason=message,
                    error=getattr(error, "title", type(error).__name__),
                    serving_digest=serving,
                    **{k: v for k, v in details.items() if k not in {"reason", "serving_digest"}},
                ) from error
            return previous, self._swap(kb, trigger)

    def _swap(self, kb: KnowledgeBase, trigger: str) -> Snapshot:
        now = time.time()
        snapshot = Snapshot(kb, now, trigger)
        self._current = snapshot  # one reference assignment: readers see old or new, whole
        self._last_attempt = LoadAttempt(now, trigger, True, digest=kb.digest)
        if self._metrics is not None:
            self._metrics.record_reload(trigger, True, kb.digest, now)
        log.info("knowledge base %s serving (%s)", kb.digest, trigger)
        if self._freeze_gc:
            # Everything alive now (modules, the snapshot) is long-lived: keep it out of the
            # cyclic collector's full passes, whose pauses otherwise dominate tail latency.
            gc.collect()
            gc.freeze()
        return snapshot

    def _record_failure(self, trigger: str, error: Exception, previous: Snapshot | None) -> None:
        now = time.time()
        attempt = LoadAttempt(
            now,
            trigger,
            False,
            error=getattr(error, "message", None) or f"{type(error).__name__}: {error}",
            title=getattr(error, "title", type(error).__name__),
            details=_jsonable(getattr(error, "details", {})),
        )
        self._last_attempt = self._last_failure = attempt
        if self._metrics is not None:
            self._metrics.record_reload(trigger, False, None, now)
        log.error(
            "knowledge base load (%s) failed: %s%s",
            trigger,
            attempt.error,
            f"; {previous.kb.digest} keeps serving" if previous is not None else "",
        )


#: An absolute file path (two or more components) that is not part of a URL or an IRI.
_ABSOLUTE_PATH = re.compile(r"(?<![\w.:/~-])/(?:[^\s/'\"`:;,()]+/)+([^\s/'\"`:;,()]+)")


def _without_paths(failure: LoadAttempt) -> str:
    """The failure's message with every absolute path shortened to its file name."""
    message = failure.error or failure.title or "unknown error"
    path = failure.details.get("path")
    if isinstance(path, str) and path:
        message = message.replace(path, PurePath(path).name)
    message = message.replace("file:///", "/")  # a file URL is a path too
    return _ABSOLUTE_PATH.sub(lambda m: m.group(1), message)


def _jsonable(details: object) -> dict[str, Any]:
    from fastapi.encoders import jsonable_encoder

    if not isinstance(details, dict):
        return {}
    try:
        return jsonable_encoder(details)
    except (TypeError, ValueError):
        return {key: str(value) for key, value in details.items()}
