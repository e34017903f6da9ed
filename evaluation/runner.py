"""Run the workspace evaluation: both controllers over random oven poses (SPEC §9, Table I).

Protocol (docs/evaluation.md):
* oven displacements drawn uniformly in a :class:`~.protocol.Box` around the scene's nominal
  oven pose; the pancake and the ``world`` reference lie on the oven and move with it;
* constraint-based: the plan's four steps in sequence, up to ``constraint_timeout`` simulated
  seconds each; the robot is reset to the scene's start configuration only between trials;
* pose-based: for each step, the oven–tool pose reached at the end of that step in one
  constraint-based trial at the nominal pose, all six axes pinned; a step succeeds when every
  axis is within ``pose_tolerance`` (m or rad) of its target, up to ``pose_timeout`` s;
* every step is attempted even when an earlier one failed (as the paper's per-step counts imply),
  starting from wherever the robot is.

Deterministic for a given seed whatever ``jobs`` is: each trial's oven pose is drawn up front
and each trial seeds its own rank test.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from symbolink.controller import (
    ExecutionOptions,
    Pose,
    RobotModel,
    Scene,
    start_configuration,
)
from symbolink.controller.executor import execute_step
from symbolink.core import ConstraintSet, Linkage, Translation

from .baseline import pinned_step, relative_values
from .protocol import PAPER_BOX, PAPER_RESULTS, STEP_NAMES, Box, EvaluationError


@dataclass(frozen=True)
class EvaluationConfig:
    """Parameters of one evaluation run. Times in simulated seconds [s], tolerance in m/rad."""

    trials: int = 30
    seed: int = 0
    box: Box = PAPER_BOX
    jobs: int = 1
    constraint_timeout: float = 60.0
    pose_timeout: float = 20.0
    pose_tolerance: float = 0.01
    reference: str = "oven"

    def __post_init__(self) -> None:
        if self.trials < 1:
            raise EvaluationError(f"trials must be >= 1, got {self.trials}")
        if self.jobs < 1:
            raise EvaluationError(
                f"jobs must be >= 1 (on the command line 0 means all cores), got {self.jobs}"
            )


@dataclass(frozen=True)
class TrialResult:
    """One oven pose: success and time [s] of every step under both controllers."""

    index: int
    offset: tuple[float, float, float]
    constraint: dict[str, bool]
    pose: dict[str, bool]
    constraint_time: dict[str, float] = field(default_factory=dict)
    pose_time: dict[str, float] = field(default_factory=dict)

    def to_wire(self) -> dict[str, object]:
        return {
            "index": self.index,
            "offset": [round(v, 6) for v in self.offset],
            "constraint": self.constraint,
            "pose": self.pose,
            "constraint_time": {k: round(v, 3) for k, v in self.constraint_time.items()},
            "pose_time": {k: round(v, 3) for k, v in self.pose_time.items()},
        }


@dataclass(frozen=True)
class Evaluation:
    """All trials of one run, with the pose-based targets they used."""

    config: EvaluationConfig
    steps: tuple[str, ...]
    trials: tuple[TrialResult, ...]
    pose_targets: dict[str, list[float]]
    linkage: Linkage
    tool: str

    def counts(self, controller: str) -> dict[str, int]:
        """Successes per step and in total for ``controller`` ('constraint' or 'pose')."""
        counts = {s: sum(getattr(t, controller)[s] for t in self.trials) for s in self.steps}
        counts["total"] = sum(counts[s] for s in self.steps)
        return counts

    def to_wire(self) -> dict[str, object]:
        return {
            "trials": self.config.trials,
            "seed": self.config.seed,
            "box": list(self.config.box.size),
            "box_offset": list(self.config.box.offset),
            "results": {"constraint": self.counts("constraint"), "pose": self.counts("pose")},
            "paper": PAPER_RESULTS,
            "protocol": {
                "constraint_timeout_s": self.config.constraint_timeout,
                "pose_timeout_s": self.config.pose_timeout,
                "pose_tolerance": self.config.pose_tolerance,
                "reference": self.config.reference,
                "tool": self.tool,
                "linkage": self.linkage.value,
                "pose_targets": self.pose_targets,
            },
            "per_trial": [t.to_wire() for t in self.trials],
        }


@dataclass(frozen=True)
class _Setup:
    """What every trial needs; built once, shared with worker processes by fork."""

    steps: tuple[ConstraintSet, ...]
    robot: RobotModel
    scene: Scene
    config: EvaluationConfig
    offsets: np.ndarray
    pose_steps: tuple[ConstraintSet, ...]


_SETUP: _Setup | None = None


def _check_plan(translation: Translation, reference: str) -> tuple[str, Linkage]:
    names = tuple(s.name for s in translation.steps)
    if not names:
        raise EvaluationError("the plan has no steps to evaluate")
    incompatible = [s.name for s in translation.steps if not s.compatible]
    if incompatible:
        raise EvaluationError(f"the plan's steps {incompatible} are incompatible")
    tools = {c.tool for s in translation.steps for c in s.chains}
    if len(tools) != 1:
        raise EvaluationError(f"the evaluation needs one tool in every step, got {sorted(tools)}")
    linkages = {c.linkage for s in translation.steps for c in s.chains if c.object == reference}
    if len(linkages) != 1:
        raise EvaluationError(
            f"no step of the plan relates the tool to {reference!r}, so the pose-based baseline "
            "has no reference frame"
        )
    return tools.pop(), linkages.pop()


def _moved(scene: Scene, reference: str, offset: np.ndarray) -> Scene:
    nominal = scene.object_pose(reference)
    return scene.with_object_pose(
        reference, Pose.of(nominal.rotation, nominal.translation + offset)
    )


def _run_steps(
    steps: Sequence[ConstraintSet], robot: RobotModel, scene: Scene, options: ExecutionOptions
) -> tuple[dict[str, bool], dict[str, float], list[np.ndarray]]:
    q = start_configuration(robot, scene)
    reached, times, ends = {}, {}, []
    for index, step in enumerate(steps):
        report = execute_step(step, robot, scene, q, options, index)
        reached[step.name] = report.reached
        times[step.name] = report.time
        q = report.q_end
        ends.append(q)
    return reached, times, ends


def _trial(index: int) -> TrialResult:
    setup = _SETUP
    assert setup is not None, "the evaluation setup is built before trials run"
    config = setup.config
    offset = setup.offsets[index]
    scene = _moved(setup.scene, config.reference, offset)
    seed = config.seed * 1_000_003 + index
    # the paper's protocol is kinematic: no collision geometry (collisions=False)
    constraint_options = ExecutionOptions(
        step_timeout=config.constraint_timeout, seed=seed, collisions=False
    )
    pose_options = ExecutionOptions(
        collisions=False,
        step_timeout=config.pose_timeout,
        completion_linear=config.pose_tolerance,
        completion_angular=config.pose_tolerance,
        seed=seed,
        rank_samples=0,
    )
    c_reached, c_time, _ = _run_steps(setup.steps, setup.robot, scene, constraint_options)
    p_reached, p_time, _ = _run_steps(setup.pose_steps, setup.robot, scene, pose_options)
    return TrialResult(index, tuple(float(v) for v in offset), c_reached, p_reached, c_time, p_time)


def run_evaluation(
    translation: Translation,
    robot: RobotModel,
    scene: Scene,
    config: EvaluationConfig,
    progress: Callable[[int, int], None] | None = None,
) -> Evaluation:
    """Run every trial (in ``config.jobs`` processes); ``progress(done, total)`` after each."""
    global _SETUP
    tool, linkage = _check_plan(translation, config.reference)
    steps = translation.steps
    step_names = tuple(s.name for s in steps)
    missing = [s for s in STEP_NAMES if s not in step_names]
    if missing:
        raise EvaluationError(
            f"the plan lacks the pancake steps {missing}; it has {list(step_names)}"
        )

    # The pose-based targets: one constraint-based trial at the nominal pose.
    nominal_options = ExecutionOptions(
        step_timeout=config.constraint_timeout, seed=config.seed, collisions=False
    )
    _, _, ends = _run_steps(steps, robot, scene, nominal_options)
    targets = {
        step.name: relative_values(q, robot, scene, linkage, tool, config.reference)
        for step, q in zip(steps, ends, strict=True)
    }
    pose_steps = tuple(
        pinned_step(name, linkage, tool, config.reference, values)
        for name, values in targets.items()
    )
    offsets = config.box.sample(config.trials, config.seed)
    _SETUP = _Setup(steps, robot, scene, config, offsets, pose_steps)
    try:
        results: list[TrialResult] = []
        if config.jobs == 1:
            for i in range(config.trials):
                results.append(_trial(i))
                if progress:
                    progress(len(results), config.trials)
        else:
            context = multiprocessing.get_context("fork")
            with context.Pool(config.jobs) as pool:
                for result in pool.imap(_trial, range(config.trials)):
                    results.append(result)
                    if progress:
                        progress(len(results), config.trials)
    finally:
        _SETUP = None
    return Evaluation(
        replace(config),
        step_names,
        tuple(results),
        {k: [round(float(v), 6) for v in values] for k, values in targets.items()},
        linkage,
        tool,
    )
