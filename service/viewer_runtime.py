"""What the viewing endpoints (``/v1/scene``, ``/v1/instances``) run on, one per app.

They load the robot and scene in the server process (forward kinematics and instance sampling
are short and bounded), through a :class:`~symbolink.service.runtime.Runtime` of their own kept
on ``app.state`` and a capacity limiter of ``max_concurrent_executions`` worker threads. Nothing
else of the service is touched, so the executions' own pool is not shared or changed.
"""

from __future__ import annotations

from typing import Annotated

import anyio
from fastapi import Depends, Request

from .runtime import Runtime


def viewer_runtime(request: Request) -> Runtime:
    """The app's viewer runtime (made on first use; robots and the bundled scene are kept)."""
    state = request.app.state
    runtime = getattr(state, "viewer_runtime", None)
    if runtime is None:
        runtime = state.viewer_runtime = Runtime(state.services.settings)
    return runtime


def viewer_limiter(request: Request) -> anyio.CapacityLimiter:
    """Bounds the viewing computations running at once (made inside the event loop)."""
    state = request.app.state
    limiter = getattr(state, "viewer_limiter", None)
    if limiter is None:
        limiter = state.viewer_limiter = anyio.CapacityLimiter(
            state.services.settings.max_concurrent_executions
        )
    return limiter


RuntimeDep = Annotated[Runtime, Depends(viewer_runtime)]
LimiterDep = Annotated[anyio.CapacityLimiter, Depends(viewer_limiter)]
