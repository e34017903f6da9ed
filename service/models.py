"""The service's request models for plans and executions, where they become core types.

Request models are strict: unknown fields are refused, JSON types are not coerced (``"1"`` is
not a number, ``true`` is not ``1``, ``1`` is not ``true``; a JSON integer is a valid number),
numbers must be finite (JSON has no NaN or Infinity; an unbounded range end is ``null``).
``/v1/check``'s constraint sets in the wire format are in ``check_models.py``, the problem
document of error answers in ``problem_models.py``. The answers of ``/v1/translate``,
``/v1/check`` and ``/v1/execute`` are the models of ``answers.py`` and ``report_answers.py``,
which serialise them.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StringConstraints,
    model_validator,
)
from symbolink.core import (
    MAX_PRIORITY,
    Linkage,
)
from symbolink.core.designator import NamedInstruction, Plan, Step, Triple

from . import examples

Name = Annotated[str, StringConstraints(strip_whitespace=True, min_length=1, max_length=200)]
Bound = float | None
RangeWire = Annotated[
    list[Bound], Field(min_length=2, max_length=2, description="[lo, hi]; null = unbounded")
]
SixRanges = Annotated[list[RangeWire], Field(min_length=6, max_length=6)]
#: Six optional numbers >= 0 (null: the controller's default), one per axis.
SixOptional = Annotated[
    list[Annotated[float, Field(ge=0)] | None], Field(min_length=6, max_length=6)
]

#: The linkage kinds, from the core enum (one place: a new kind needs no edit here).
LinkageName = Literal[tuple(kind.value for kind in Linkage)]  # type: ignore[valid-type]

#: The step a plan of bare triples (no ``steps``) is put in, as for text without ``(plan ...)``.
DEFAULT_STEP = "main"


class _Strict(BaseModel):
    # strict: no coercion between JSON types; strict mode still takes a JSON integer for a float.
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True, strict=True)


def _not_a_boolean(value: Any) -> Any:
    # Literal[0, 1] matches True and False even in strict mode (True == 1 in Python).
    if isinstance(value, bool):
        raise ValueError("a weight is the integer 0 or 1, not a boolean")
    return value


Weight = Annotated[Literal[0, 1], BeforeValidator(_not_a_boolean)]


# -- plans: text or triples ---------------------------------------------------------------------
class ContextIn(_Strict):
    """What the planner knows beyond the text: the tool the robot holds."""

    tool_in_hand: Name | None = Field(
        default=None, description="Completes instructions that name no tool."
    )


class StepMember(_Strict):
    """One triple of a step, by index into ``triples``, with its hierarchy level."""

    constraint: int = Field(ge=0, description="Index into `triples` (0-based).")
    priority: int = Field(
        default=0, ge=0, le=MAX_PRIORITY, description="0 = highest; higher runs in the null space."
    )
    hard: bool = Field(
        default=False, description="Its position ranges are hard inequalities in QP mode."
    )


class StepIn(_Strict):
    """A named set of triples executed together."""

    name: Name
    constraints: list[Annotated[int, Field(ge=0)] | StepMember] = Field(
        min_length=1, max_length=256, description="Indices into `triples` (or members)."
    )


Triple3 = Annotated[
    list[str | None],
    Field(
        min_length=1,
        max_length=3,
        description="[action, tool?, object?]; a missing or empty object is `world`, a "
        "missing tool is completed from context.",
    ),
]


class PlanIn(_Strict):
    """A plan as designator/plan text, or as the paper's triples (exactly one of the two)."""

    text: str | None = Field(
        default=None,
        description="Designator, triple or plan text.",
    )
    triples: list[Triple3] | None = Field(default=None, min_length=1, max_length=1024)
    steps: list[StepIn] | None = Field(
        default=None,
        min_length=1,
        max_length=256,
        description="Only with `triples`: the steps; without it every triple is in step "
        f"`{DEFAULT_STEP}`.",
    )
    context: ContextIn | None = None

    @model_validator(mode="after")
    def _one_form(self) -> PlanIn:
        if (self.text is None) == (self.triples is None):
            raise ValueError("give exactly one of `text` and `triples`")
        if self.steps is not None and self.triples is None:
            raise ValueError("`steps` needs `triples` (text plans name their steps in the text)")
        if self.triples is not None:
            for i, triple in enumerate(self.triples):
                action = triple[0]
                if action is None or not action.strip():
                    raise ValueError(f"triples[{i}]: the action must be a non-empty string")
            seen: set[str] = set()
            for step in self.steps or ():
                if step.name in seen:
                    raise ValueError(f"step name {step.name!r} is used twice")
                seen.add(step.name)
                for member in step.constraints:
                    index = member if isinstance(member, int) else member.constraint
                    if not 0 <= index < len(self.triples):
                        raise ValueError(
                            f"step {step.name!r}: constraint index {index} is out of range; "
                            f"there are {len(self.triples)} triples (0..{len(self.triples) - 1})"
                        )
        return self

    # -- conversion -------------------------------------------------------------------------
    def to_plan(self, parse_text: Any, *, max_depth: int = 64) -> Plan:
        """The core :class:`Plan`: ``parse_text`` reads ``text``; triples become Triple nodes."""
        if self.text is not None:
            return parse_text(self.text, source="<request>", max_depth=max_depth)
        assert self.triples is not None
        instructions = [_instruction(triple) for triple in self.triples]
        if self.steps is None:
            steps = (Step(DEFAULT_STEP, tuple(instructions)),)
        else:
            steps = tuple(
                Step(
                    step.name,
                    tuple(
                        _at_priority(instructions[m], 0)
                        if isinstance(m, int)
                        else _at_priority(instructions[m.constraint], m.priority, m.hard)
                        for m in step.constraints
                    ),
                )
                for step in self.steps
            )
        return Plan("request", steps)

    def tool_in_hand(self) -> str | None:
        return self.context.tool_in_hand if self.context is not None else None


def _clean(value: str | None) -> str | None:
    if value is None:
        return None
    value = value.strip()
    return value or None


def _instruction(triple: list[str | None]) -> NamedInstruction:
    action = (triple[0] or "").strip()
    tool = _clean(triple[1]) if len(triple) > 1 else None
    obj = _clean(triple[2]) if len(triple) > 2 else None
    text = "(" + ", ".join(repr(part) for part in (action, tool or "", obj or "")[: len(triple)])
    return NamedInstruction(Triple(action, tool, obj), text=text + ")")


def _at_priority(
    instruction: NamedInstruction, priority: int, hard: bool = False
) -> NamedInstruction:
    return NamedInstruction(instruction.instruction, None, priority, instruction.text, hard=hard)


class TranslateRequest(PlanIn):
    """A plan to translate into constraint sets."""

    model_config = ConfigDict(json_schema_extra={"examples": examples.TRANSLATE_REQUESTS})


# -- execution ----------------------------------------------------------------------------------
class ExecuteOptionsIn(_Strict):
    """Simulation options; each is bounded by the server's settings (else 422)."""

    dt: float | None = Field(default=None, gt=0, description="[s] control period.")
    step_timeout: float | None = Field(
        default=None, gt=0, description="[s] simulated time a step may take before it fails."
    )
    record_every: float | None = Field(
        default=None,
        ge=0.01,
        description="[s] trajectory sampling period (default: no trajectory in the report).",
    )
    rank_samples: int | None = Field(
        default=None, ge=0, description="Configurations of each step's rank test (0 = off)."
    )
    seed: int | None = Field(default=None, ge=0, description="Seed of the rank test.")
    mode: Literal["dls", "qp"] = Field(
        default="dls",
        description="The controller: 'dls', the paper's dead-zone damped least squares "
        "(default), or 'qp', a lexicographic QP with hard joint-limit and collision "
        "inequalities (docs/controller.md).",
    )
    collisions: bool = Field(
        default=True,
        description="Check the robot's and the scene's shapes and keep their distances "
        "(false: the paper's kinematic set-up, where a tool may pass through an object).",
    )


def _finite_numbers(value: Any, where: str = "scene") -> Any:
    """Refuse a number JSON can spell but a float cannot hold (``1e999`` reads as infinity)."""
    stack = [(where, value)]
    while stack:
        path, item = stack.pop()
        if isinstance(item, float) and not math.isfinite(item):
            raise ValueError(f"{path}: {item} is not a finite number")
        if isinstance(item, dict):
            stack.extend((f"{path}.{key}", child) for key, child in item.items())
        elif isinstance(item, list):
            stack.extend((f"{path}[{i}]", child) for i, child in enumerate(item))
    return value


InlineScene = Annotated[dict[str, Any], AfterValidator(_finite_numbers)]


class ExecuteRequest(PlanIn):
    """A plan to translate and execute on a robot in a scene (simulated)."""

    model_config = ConfigDict(json_schema_extra={"examples": examples.EXECUTE_REQUESTS})

    scene: InlineScene | None = Field(
        default=None, description="An inline scene (docs/scene.md); default: the bundled one."
    )
    robot: Name | None = Field(
        default=None,
        description="A URDF file name inside the server's robots folder; default: bundled.",
    )
    options: ExecuteOptionsIn | None = None
