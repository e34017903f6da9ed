"""``/v1/scene``: a robot in a scene as a viewer draws it (read-only, no token).

Link shapes come from the URDF's ``<visual>`` elements, their world poses from Pinocchio's
forward kinematics at the given joint values (e.g. a trajectory ``/v1/execute`` recorded).
"""

from __future__ import annotations

from typing import Any

import anyio
from fastapi import APIRouter, Response

from ..pipeline import encode
from ..problem_models import problem_responses
from ..runtime import Runtime
from ..view_models import ScenePosesRequest, SceneViewOut
from ..viewer_runtime import LimiterDep, RuntimeDep

router = APIRouter(prefix="/v1/scene", tags=["scene"])


async def _view(
    runtime: Runtime, limiter: anyio.CapacityLimiter, robot: str | None, scene: Any, q: Any
) -> Response:
    def work() -> bytes:
        from ..scene_view import scene_view  # Pinocchio: not at import time

        view = scene_view(runtime.robot(robot), runtime.scene(scene), q)
        return encode(SceneViewOut.wire_of(view))

    answer = await anyio.to_thread.run_sync(work, limiter=limiter)
    return Response(answer, media_type="application/json")


@router.get(
    "",
    response_model=SceneViewOut,
    responses=problem_responses(422),
    summary="The bundled robot and scene at the start configuration",
)
async def bundled_scene(runtime: RuntimeDep, limiter: LimiterDep) -> Response:
    """Link shapes and their world poses at the scene's start configuration, and the scene's
    objects (world poses, shapes) — what a viewer needs to draw the bundled set-up."""
    return await _view(runtime, limiter, None, None, None)


@router.post(
    "/poses",
    response_model=SceneViewOut,
    responses=problem_responses(400, 413, 415, 422),
    summary="Link poses of a robot in a scene for given joint values",
)
async def scene_poses(
    body: ScenePosesRequest, runtime: RuntimeDep, limiter: LimiterDep
) -> Response:
    """World poses of every link shape for each row of `q` (Pinocchio forward kinematics),
    with the shapes and the scene's objects. Nothing is stored or changed."""
    return await _view(runtime, limiter, body.robot, body.scene, body.q)
