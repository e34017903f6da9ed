"""``POST /v1/instances``: allowed tool poses of a step, with and without one constraint.

The paper's figures 5 and 6 as data: random tool poses are projected into the step's allowed
set by :func:`symbolink.evaluation.instances.sample_with_budget` (the controller's own law on a
free-floating tool). Read-only; runs in a thread of this process under the viewer's limiter (one
at a time), its work bounded by :data:`MAX_INSTANCE_WORK` chain evaluations per group.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import anyio
from fastapi import APIRouter, Response
from starlette.concurrency import run_in_threadpool
from symbolink.core import ConstraintError, UnknownNameError

from ..pipeline import encode
from ..problem_models import problem_responses
from ..services import ServicesDep
from ..view_models import InstancesOut, InstancesRequest
from ..viewer_runtime import LimiterDep, RuntimeDep

router = APIRouter(prefix="/v1", tags=["plans"])

#: Most chain evaluations (projection iterations × chains) one group may spend: a step no pose
#: satisfies would otherwise take 4 n × 600 × chains (minutes for six chains and n = 40), in
#: this process, unstoppable; the bundled plans' steps need far fewer.
MAX_INSTANCE_WORK = 20_000


def _plan(body: InstancesRequest, settings: Any) -> Any:
    """The request's plan, with the service's own plan caps where the service has them."""
    from symbolink.grammar import parse_text

    from .. import pipeline

    build = getattr(pipeline, "build_plan", None)  # the caps of the hardened service
    if build is not None:
        return build(body, settings)
    return body.to_plan(parse_text, max_depth=settings.max_plan_depth)


def _groups(body: InstancesRequest, kb: Any, settings: Any) -> list[tuple[str, Any, list[str]]]:
    """(label, constraint set, constraint names) of the step, and of the step without one."""
    from symbolink.kb import Context, translate_plan

    plan = _plan(body, settings)
    tool = body.tool_in_hand()
    context = Context(tool_in_hand=tool) if tool is not None else None
    names = [s.name for s in plan.steps]
    if body.step not in names:
        raise UnknownNameError("step", body.step, names)
    step = plan.steps[names.index(body.step)]
    members = [i.name or i.text for i in step.instructions]
    variants = [(body.step, step.instructions)]
    if body.without is not None:
        if body.without not in members:
            raise UnknownNameError(f"constraint of step {body.step!r}", body.without, members)
        kept = tuple(i for i in step.instructions if (i.name or i.text) != body.without)
        variants.append((f"{body.step} without {body.without}", kept))
    groups = []
    for label, instructions in variants:
        reduced = dataclasses.replace(
            plan, steps=(dataclasses.replace(step, instructions=instructions),)
        )
        constraint_set = translate_plan(reduced, kb, context).steps[0]
        if not constraint_set.chains:
            raise ConstraintError(
                f"{label}: no constraint of this step could be translated, so no pose is "
                "constrained; translate the plan to see why"
            )
        groups.append((label, constraint_set, [i.name or i.text for i in instructions]))
    return groups


@router.post(
    "/instances",
    response_model=InstancesOut,
    responses=problem_responses(400, 413, 415, 422, 503),
    summary="Sample allowed tool poses of a step (figures 5 and 6)",
)
async def instances(
    body: InstancesRequest, services: ServicesDep, runtime: RuntimeDep, limiter: LimiterDep
) -> Response:
    """Up to `n` tool poses that satisfy every chain of `step` (bundled scene and robot), and,
    with `without`, as many for the same step without that constraint: what the constraint
    rules out. Deterministic in `seed`. Nothing is stored or changed."""
    from symbolink.evaluation.instances import sample_with_budget

    from ..scene_view import pose_wire, tool_shapes, visual_model  # Pinocchio: not at import

    kb = services.state.require()
    groups = await run_in_threadpool(_groups, body, kb, services.settings)

    def run() -> dict[str, Any]:
        robot = runtime.robot(None)
        scene = runtime.scene(None)
        tool = groups[0][1].chains[0].tool
        frame = scene.robot_frame(tool)
        answer_groups = []
        for label, constraint_set, members in groups:
            found, tries = sample_with_budget(
                constraint_set, scene, body.n, body.seed, max_work=MAX_INSTANCE_WORK
            )
            answer_groups.append(
                {
                    "label": label,
                    "constraints": members,
                    "poses": [pose_wire(i.rotation, i.position) for i in found],
                    "tries": tries,
                }
            )
        return {
            "step": body.step,
            "tool": tool,
            "tool_frame": frame,
            "tool_shapes": tool_shapes(robot, visual_model(robot), frame),
            "groups": answer_groups,
        }

    answer = await anyio.to_thread.run_sync(run, limiter=limiter)
    return Response(encode(InstancesOut.wire_of(answer)), media_type="application/json")
