"""The answers of ``/v1/translate``: pydantic models that ARE the serialisers.

The wire format (docs/wire-format.md) is defined here once (``check_answers.py`` builds
``/v1/check``'s answer on these models). Each model is validated from the
attributes of its core type (``from_attributes``; where the JSON's shape differs from the
type's, a ``before`` validator on the model is the one mapping of that type) and written by
:func:`write_json` (pydantic-core, with Python's spelling of numbers kept); :meth:`Out.wire_of`
gives the same as JSON-able data (the CLI's ``--json``). The routes declare these models as
``response_model``, so the OpenAPI schema is the schema of the bytes.

A member that has a default is left out of the answer when it has that value (``priority`` 0,
a position rule's ``kind``, a source without a name or line, ...): :meth:`Out.wire_of` dumps
with ``exclude_defaults`` (in pydantic-core, no Python call per member).
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Any, Literal

from pydantic import (
    AliasPath,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    model_validator,
)
from pydantic_core import PydanticSerializationError
from symbolink.core.ranges import wire_number

from . import examples
from .models import LinkageName
from .pipeline import encode

#: Where pydantic-core's JSON and Python's ``json`` spell a value differently: pydantic writes
#: 1e-7 <= |x| < 1e-4 as a decimal (``0.00001``; Python ``1e-05``) and a one-digit negative
#: exponent as ``1.5e-7`` (Python ``1.5e-07``); strings are escaped alike (every code point but
#: lone surrogates, which pydantic refuses). A match, in a number or in a string, sends the
#: answer to ``json.dumps`` (tests/service/test_service_answer_writer.py checks this).
_SPELLED_OTHERWISE = re.compile(rb"0\.0000|e-\d(?!\d)")


def write_json(model: BaseModel) -> bytes:
    """``model`` as the bytes of the wire format (members at their default left out): written
    by pydantic-core, or by :func:`~symbolink.service.pipeline.encode` where the two would
    spell something differently, so the bytes never depend on the writer."""
    try:
        text = model.__pydantic_serializer__.to_json(model, exclude_defaults=True)
    except PydanticSerializationError:  # a lone surrogate: UTF-8 cannot carry it raw
        text = None
    if text is None or _SPELLED_OTHERWISE.search(text) is not None:
        return encode(model.model_dump(exclude_defaults=True))
    return text


class Out(BaseModel):
    """An answer model: validated from a core object's attributes (or a dict), then dumped."""

    model_config = ConfigDict(
        from_attributes=True, frozen=True, extra="forbid", validate_by_name=True
    )

    @classmethod
    def wire_of(cls, obj: Any) -> Any:
        """``obj`` (a core object, or a dict of this shape) as JSON-able data in this format;
        members at their default left out."""
        return cls.model_validate(obj).model_dump(exclude_defaults=True)

    @classmethod
    def wire_bytes(cls, obj: Any) -> bytes:
        """``obj`` as the bytes of the answer (:func:`write_json`)."""
        return write_json(cls.model_validate(obj))


class MappedOut(Out):
    """An answer model whose JSON differs in shape from its core object's attributes: the
    object is turned into this model's dict by :meth:`mapped` (one mapping per type); a dict
    passes as it is."""

    @model_validator(mode="before")
    @classmethod
    def _from_core_object(cls, value: Any) -> Any:
        return value if isinstance(value, dict) else cls.mapped(value)

    @classmethod
    def mapped(cls, value: Any) -> dict[str, Any]:
        """``value`` (a core object) as this model's members."""
        raise NotImplementedError(f"{cls.__name__} names no mapping of {type(value).__name__}")


_INF = math.inf


def _bound(value: float) -> float | None:
    return None if math.isinf(value) else wire_number(value)


def range_wire(value: Any) -> Any:
    """A :class:`~symbolink.core.Range` as ``[lo, hi]``: an unbounded end ``None``, bounds
    rounded by :func:`~symbolink.core.ranges.wire_number`; a list is taken as it is."""
    if isinstance(value, list | tuple):
        return value
    return [_bound(value.lo), _bound(value.hi)]


def _six_ranges(value: Any) -> Any:
    """A (6, 2) array of ``[lo, hi]`` (±inf unbounded) as six wire ranges (as
    :func:`range_wire`, written out: this runs for every chain of every answer)."""
    if isinstance(value, list):
        return value
    return [
        [None if lo == -_INF else round(lo, 12), None if hi == _INF else round(hi, 12)]
        for lo, hi in value.tolist()
    ]


def _weights(value: Any) -> Any:
    return value if isinstance(value, list) else [int(w) for w in value.tolist()]


def _hard_flags(value: Any) -> Any:
    """Per axis 1 where the range is hard; None (left out) when no axis is."""
    if value is None or isinstance(value, list):
        return value
    flags = value.tolist()  # six floats: Python's any() costs less than numpy's .any()
    return [int(h) for h in flags] if any(flags) else None


def _optional_numbers(value: Any) -> Any:
    """Per axis a stated number or null (NaN = not stated); None (left out) when none is."""
    if value is None or isinstance(value, list):
        return value
    if all(math.isnan(v) for v in value.tolist()):
        return None
    return [None if math.isnan(v) else wire_number(v) for v in value.tolist()]


def _optional_number(value: Any) -> Any:
    return None if value is None else wire_number(value)


Bound = float | None
RangeOut = Annotated[
    list[Bound],
    BeforeValidator(range_wire),
    Field(min_length=2, max_length=2, description="[lo, hi]; null = unbounded"),
]
SixRanges = Annotated[
    list[Annotated[list[Bound], Field(min_length=2, max_length=2)]],
    BeforeValidator(_six_ranges),
    Field(min_length=6, max_length=6, description="[lo, hi] per axis; null = unbounded"),
]

Kind = Literal["position", "force"]
ModeName = Literal["move", "keep"]


# -- constraint sets ----------------------------------------------------------------------------
class AxisRuleOut(Out):
    """A compiled rule ``(axis, relation, offset, tolerance)``, offset evaluated (the unit of
    the axis: [m], [rad]; [N] or [N m] for force rules)."""

    axis: str
    relation: Literal["<", ">", "="]
    offset: Annotated[float, BeforeValidator(wire_number)]
    tolerance: Annotated[float, BeforeValidator(wire_number)]
    kind: Kind = "position"
    completion_precision: Annotated[float | None, BeforeValidator(_optional_number)] = Field(
        default=None,
        description="How far outside its range [m] or [rad] the axis may end and the step "
        "still count as complete (left out: the controller's default).",
    )
    control_gain: Annotated[float | None, BeforeValidator(_optional_number)] = Field(
        default=None,
        description="The rule's proportional gain K_p [1/s] (left out: the controller's default).",
    )


class SourceOut(Out):
    """A symbolic constraint behind a chain: action, frames, move/keep, plan name and line."""

    action: str = Field(validation_alias=AliasPath("constraint", "action"))
    tool: str = Field(validation_alias=AliasPath("constraint", "tool"))
    object: str = Field(validation_alias=AliasPath("constraint", "object"))
    mode: ModeName = Field(validation_alias=AliasPath("constraint", "mode"))
    rules: list[AxisRuleOut]
    name: str | None = Field(default=None, validation_alias=AliasPath("constraint", "name"))
    line: int = Field(
        default=0,
        validation_alias=AliasPath("constraint", "span", "line"),
        description="1-based line in the plan text; left out when unknown (0).",
    )


class ChainOut(Out):
    """The low-level constraint of one tool/object chain: per axis of the linkage a position
    range [m] or [rad], a force range [N] or [N m] (null = unbounded) and a weight (0 = free)."""

    linkage: LinkageName
    tool: str
    object: str
    axes: list[str]
    positions: SixRanges
    forces: SixRanges
    weights: Annotated[
        list[Literal[0, 1]], BeforeValidator(_weights), Field(min_length=6, max_length=6)
    ]
    sources: list[SourceOut]
    priority: int = Field(default=0, description="Hierarchy level, 0 = highest (left out).")
    hard: Annotated[list[Literal[0, 1]] | None, BeforeValidator(_hard_flags)] = Field(
        default=None,
        description="Per axis 1 where the position range is a hard inequality in QP mode "
        "(the plan's (hard ...)); left out when no axis is hard.",
    )
    completion_precisions: Annotated[
        list[float | None] | None, BeforeValidator(_optional_numbers)
    ] = Field(
        default=None,
        description="Per axis the rules' completion precision [m] or [rad] (null: the "
        "controller's default); left out when no rule states one.",
    )
    control_gains: Annotated[list[float | None] | None, BeforeValidator(_optional_numbers)] = Field(
        default=None,
        description="Per axis the rules' gain K_p [1/s] (null: the controller's default); "
        "left out when no rule states one.",
    )


class ConflictOut(MappedOut):
    """Two constraints of one chain both weight ``axis`` and their ranges do not meet."""

    axis: str
    kind: Kind
    ranges: list[RangeOut] = Field(min_length=2, max_length=2)
    constraints: list[list[str]] = Field(description="The labels behind each of the two ranges.")
    message: str

    @classmethod
    def mapped(cls, value: Any) -> dict[str, Any]:
        return {
            "axis": value.axis,
            "kind": value.what,
            "ranges": [value.first, value.second],
            "constraints": [
                [s.label for s in value.first_sources],
                [s.label for s in value.second_sources],
            ],
            "message": str(value),
        }


class StepOut(Out):
    """A step: its merged chains, whether they are compatible, the conflicts."""

    name: str
    chains: list[ChainOut]
    compatible: bool
    conflicts: list[ConflictOut] = Field(description="The first conflicts (at most 100).")
    conflict_count: int = Field(description="All conflicts of the step, listed or not.")


class IgnoredOut(Out):
    """An instruction left out, with the reason, its step and where it is in the text."""

    text: str
    reason: str
    step: str | None = None
    line: int = Field(default=0, validation_alias=AliasPath("span", "line"))
    column: int = Field(default=0, validation_alias=AliasPath("span", "column"))


class TranslationOut(Out):
    """Constraint sets per step and chain, and the ignored instructions with their reasons
    (the wire format: docs/wire-format.md)."""

    model_config = ConfigDict(json_schema_extra={"examples": [examples.TRANSLATION]})

    steps: list[StepOut]
    ignored: list[IgnoredOut]
