"""What the routes share, built by ``create_app`` and reached through :func:`get_services`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, Request

from .cache import AnswerCache
from .executions import ExecutionPool
from .metrics import Metrics
from .settings import Settings
from .state import KnowledgeState
from .work_pool import WorkPool


@dataclass
class Services:
    """The app's settings, KB snapshot holder, metrics, answer cache, worker threads
    and execution worker processes (which load robots and scenes)."""

    settings: Settings
    state: KnowledgeState
    metrics: Metrics
    cache: AnswerCache
    work: WorkPool
    executions: ExecutionPool

    async def runtime_preload(self) -> None:
        """Start an execution worker process and load the bundled robot and scene in it."""
        await self.executions.run(("preload",))


async def get_services(request: Request) -> Services:
    """The app's services (``async``: FastAPI would run a plain ``def`` in a worker thread)."""
    return request.app.state.services


ServicesDep = Annotated[Services, Depends(get_services)]
