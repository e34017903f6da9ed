"""The answer of ``/v1/check``: the checked constraint sets and, when asked, the rank tests.

Built on the constraint-set answers of ``answers.py`` (a checked step is a translated step with
its rank tests), serialised the same way (:func:`.answers.write_json`).
"""

from __future__ import annotations

from typing import Any

from pydantic import MISSING, ConfigDict, Field

from . import examples
from .answers import MappedOut, Out, StepOut


class RankOut(MappedOut):
    """The rank test of two chains on different reference objects over ``samples`` robot
    configurations: ``conflict`` (put them in a hierarchy), ``orthogonal`` (never interfere)."""

    chains: list[str] = Field(description="Labels of the two chains (their constraints).")
    conflict: bool
    conflict_fraction: float
    orthogonal: bool
    samples: int

    @classmethod
    def mapped(cls, value: Any) -> dict[str, Any]:
        return {
            "chains": [value.first, value.second],
            "conflict": value.conflict,
            "conflict_fraction": value.conflict_fraction,
            "orthogonal": value.orthogonal,
            "samples": value.samples,
        }


class CheckStepOut(StepOut):
    """A checked step; ``rank_tests`` only when the rank test was asked for (null: skipped,
    see ``rank_test_skipped``)."""

    rank_tests: list[RankOut] | MISSING | None = MISSING  # type: ignore[valid-type]
    rank_test_skipped: str | None = None


class CheckOut(Out):
    """The checked steps; ``robot`` and ``scene`` name the rank test's set-up when it ran."""

    model_config = ConfigDict(json_schema_extra={"examples": [examples.CHECK_ANSWER]})

    steps: list[CheckStepOut]
    compatible: bool
    robot: str | None = None
    scene: str | None = None


#: Why an incompatible step has no rank test.
RANK_TEST_SKIPPED = "the step is incompatible (Eq. 6 conflicts)"


def check_answer(
    steps: list[Any], rank_tests: list[Any] | None, robot: str | None, scene: str | None
) -> CheckOut:
    """The ``/v1/check`` answer of the constraint sets ``steps``; ``rank_tests`` (one list of
    :class:`RankFinding` per step, None for a step not tested) when the rank test ran."""
    checked = []
    for i, step in enumerate(steps):
        out = CheckStepOut.model_validate(step)
        if rank_tests is not None:
            tests = rank_tests[i]
            update: dict[str, Any] = {
                "rank_tests": None if tests is None else [RankOut.model_validate(t) for t in tests]
            }
            if tests is None:
                update["rank_test_skipped"] = RANK_TEST_SKIPPED
            out = out.model_copy(update=update)
        checked.append(out)
    return CheckOut(
        steps=checked, compatible=all(s.compatible for s in steps), robot=robot, scene=scene
    )
