"""What the routes share, built by ``create_app`` and reached through :func:`get_services`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated

import anyio
from fastapi import Depends, Request

from .cache import AnswerCache
from .metrics import Metrics
from .runtime import Runtime
from .settings import Settings
from .state import KnowledgeState


@dataclass
class Services:
    """The app's settings, KB snapshot holder, metrics, answer cache and robot runtime."""

    settings: Settings
    state: KnowledgeState
    metrics: Metrics
    cache: AnswerCache
    runtime: Runtime
    _limiter: anyio.CapacityLimiter | None = field(default=None, repr=False)

    async def runtime_preload(self) -> None:
        """Load the bundled robot and scene in a worker thread."""
        await anyio.to_thread.run_sync(self.runtime.preload, abandon_on_cancel=True)

    def execution_limiter(self) -> anyio.CapacityLimiter:
        """Bounds the executions (and rank tests) running at once; made inside the loop."""
        if self._limiter is None:
            self._limiter = anyio.CapacityLimiter(self.settings.max_concurrent_executions)
        return self._limiter


async def get_services(request: Request) -> Services:
    """The app's services (``async``: FastAPI would run a plain ``def`` in a worker thread)."""
    return request.app.state.services


ServicesDep = Annotated[Services, Depends(get_services)]
