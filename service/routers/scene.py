"""``/v1/scene``: a robot in a scene as a viewer draws it (read-only, no token).

Link shapes come from the URDF's ``<visual>`` elements, their world poses from Pinocchio's
forward kinematics at the given joint values (e.g. a trajectory ``/v1/execute`` recorded).
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response
from starlette.concurrency import run_in_threadpool

from ..models import problem_responses
from ..pipeline import encode
from ..services import Services, ServicesDep
from ..view_models import ScenePosesRequest, SceneViewOut

router = APIRouter(prefix="/v1/scene", tags=["scene"])


def _view(services: Services, robot: str | None, scene: dict | None, q: Any) -> bytes:
    from ..scene_view import scene_view  # Pinocchio: not at import time

    model = services.runtime.robot(robot)
    world = services.runtime.scene(scene)
    return encode(scene_view(model, world, q))


@router.get(
    "",
    response_model=SceneViewOut,
    responses=problem_responses(422),
    summary="The bundled robot and scene at the start configuration",
)
async def bundled_scene(services: ServicesDep) -> Response:
    """Link shapes and their world poses at the scene's start configuration, and the scene's
    objects (world poses, shapes) — what a viewer needs to draw the bundled set-up."""
    answer = await run_in_threadpool(_view, services, None, None, None)
    return Response(answer, media_type="application/json")


@router.post(
    "/poses",
    response_model=SceneViewOut,
    responses=problem_responses(400, 413, 415, 422),
    summary="Link poses of a robot in a scene for given joint values",
)
async def scene_poses(body: ScenePosesRequest, services: ServicesDep) -> Response:
    """World poses of every link shape for each row of `q` (Pinocchio forward kinematics),
    with the shapes and the scene's objects. Nothing is stored or changed."""
    answer = await run_in_threadpool(_view, services, body.robot, body.scene, body.q)
    return Response(answer, media_type="application/json")
