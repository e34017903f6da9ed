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
from dataclasses import dataclass, replace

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
from .protocol import STEP_NAMES, EvaluationConfig, EvaluationError
from .reach_relaxation import with_relaxation
from .results import Evaluation, TrialResult

__all__ = ["Evaluation", "EvaluationConfig", "LocalPool", "TrialEngine", "TrialResult"]


@dataclass(frozen=True)
class _Setup:
    """What every trial needs; built once, shared with worker processes by fork."""

    steps: tuple[ConstraintSet, ...]
    robot: RobotModel
    scene: Scene
    config: EvaluationConfig
    offsets: dict[int, np.ndarray]
    pose_steps: dict[int, tuple[ConstraintSet, ...]]


_SETUP: _Setup | None = None


def _check_plan(translation: Translation, reference: str) -> tuple[str, Linkage]:
    names = tuple(s.name for s in translation.steps)
    if not names:
        raise EvaluationError("the plan has no steps to evaluate")
    incompatible = [s.name for s in translation.steps if not s.compatible]
    if incompatible:
        raise EvaluationError(f"the plan's steps {incompatible} are incompatible")
    # the pose-based baseline pins the pose of the tool the plan relates to the reference
    # (a plan may move other frames of that tool, e.g. its grip, relative to other objects)
    tools = {c.tool for s in translation.steps for c in s.chains if c.object == reference}
    if len(tools) > 1:
        raise EvaluationError(
            f"the evaluation needs one tool related to {reference!r}, got {sorted(tools)}"
        )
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


def _options(config: EvaluationConfig, mode: str, seed: int, **extra) -> ExecutionOptions:
    return ExecutionOptions(
        mode=mode,
        collisions=config.collisions,
        seed=seed,
        posture=config.posture,
        lookahead=with_relaxation(config.lookahead),
        **extra,
    )


def _run_steps(
    steps: Sequence[ConstraintSet],
    robot: RobotModel,
    scene: Scene,
    options: ExecutionOptions,
    samples: list[tuple[np.ndarray, np.ndarray]] | None = None,
    penetration_limit: float = 0.001,
) -> tuple[dict[str, bool], dict[str, float], list[np.ndarray], tuple[str, ...]]:
    """Run ``steps`` in sequence from the start configuration. A step succeeds when it reached
    its ranges and no shape was inside another by more than ``penetration_limit`` [m]; returns
    (success, time [s], end configuration per step, steps failed by penetration). With
    ``options.record_every`` set, each step's ``(times [s] from the first step's start, q)`` is
    appended to ``samples``."""
    q = start_configuration(robot, scene)
    reached, times, ends, penetrated = {}, {}, [], []
    elapsed = 0.0
    for index, step in enumerate(steps):
        report = execute_step(step, robot, scene, q, options, index)
        deep = any(p.depth > penetration_limit for p in report.penetrations)
        reached[step.name] = report.reached and not deep
        times[step.name] = report.time
        if deep:
            penetrated.append(step.name)
        q = report.q_end
        ends.append(q)
        if samples is not None and report.trajectory is not None:
            samples.append((report.trajectory.times + elapsed, report.trajectory.q))
            elapsed += report.time + options.dt
    return reached, times, ends, tuple(penetrated)


def _physics(setup: _Setup, scene: Scene, samples: list[tuple[np.ndarray, np.ndarray]]):
    from .physics import replay

    times = np.concatenate([t for t, _ in samples])
    q = np.concatenate([q for _, q in samples])
    result = replay(setup.robot, scene, times, q)
    return {
        "flipped": result.flipped,
        "normal_z": round(result.normal_z, 4),
        "on_oven": result.on_oven,
    }


def run_trial(setup: _Setup, task: tuple[int, int]) -> TrialResult:
    """Trial ``index`` of ``seed`` (``task``): every constraint-based mode and the pose-based
    baseline at that trial's oven pose (collisions measured the same way for all)."""
    seed, index = task
    config = setup.config
    scene = _moved(setup.scene, config.reference, setup.offsets[seed][index])
    rank_seed = seed * 1_000_003 + index
    limit = config.penetration_limit
    reached, times, penetrated = {}, {}, {}
    physics = None
    for k, mode in enumerate(config.controllers):
        record = 0.01 if config.physics and k == 0 else None
        options = _options(
            config, mode, rank_seed, step_timeout=config.constraint_timeout, record_every=record
        )
        samples: list[tuple[np.ndarray, np.ndarray]] = []
        reached[mode], times[mode], _, penetrated[mode] = _run_steps(
            setup.steps, setup.robot, scene, options, samples, limit
        )
        if record and all(reached[mode].values()):
            physics = _physics(setup, scene, samples)
    pose_options = _options(
        config,
        "dls",
        rank_seed,
        step_timeout=config.pose_timeout,
        completion_linear=config.pose_tolerance,
        completion_angular=config.pose_tolerance,
        rank_samples=0,
    )
    reached["pose"], times["pose"], _, penetrated["pose"] = _run_steps(
        setup.pose_steps[seed], setup.robot, scene, pose_options, None, limit
    )
    offset = tuple(float(v) for v in setup.offsets[seed][index])
    return TrialResult(seed, index, offset, reached, times, penetrated, physics)  # type: ignore[arg-type]


def _pool_trial(task: tuple[int, int]) -> TrialResult:
    assert _SETUP is not None, "the evaluation setup is built before trials run"
    return run_trial(_SETUP, task)


def _pose_steps(
    translation: Translation,
    robot: RobotModel,
    scene: Scene,
    config: EvaluationConfig,
    seed: int,
    tool: str,
    linkage: Linkage,
) -> tuple[dict[str, list[float]], tuple[ConstraintSet, ...]]:
    """The pose-based targets of ``seed``: one constraint-based trial at the nominal pose."""
    nominal_options = _options(
        config, config.controllers[0], seed, step_timeout=config.constraint_timeout
    )
    _, _, ends, _ = _run_steps(translation.steps, robot, scene, nominal_options)
    targets = {
        step.name: relative_values(q, robot, scene, linkage, tool, config.reference)
        for step, q in zip(translation.steps, ends, strict=True)
    }
    steps = tuple(
        pinned_step(name, linkage, tool, config.reference, values)
        for name, values in targets.items()
    )
    return {k: [round(float(v), 6) for v in values] for k, values in targets.items()}, steps


def run_evaluation(
    translation: Translation,
    robot: RobotModel,
    scene: Scene,
    config: EvaluationConfig,
    progress: Callable[[int, int], None] | None = None,
    *,
    scene_name: str = "pancake",
    tool_mount: dict[str, object] | None = None,
    engine: TrialEngine | None = None,
) -> Evaluation:
    """Run every trial of every seed on ``engine`` (default: the local pool of ``config.jobs``
    processes); ``progress(done, total)`` after each."""
    global _SETUP
    tool, linkage = _check_plan(translation, config.reference)
    step_names = tuple(s.name for s in translation.steps)
    missing = [s for s in STEP_NAMES if s not in step_names]
    if missing:
        raise EvaluationError(
            f"the plan lacks the pancake steps {missing}; it has {list(step_names)}"
        )
    seeds = tuple(config.seed + k for k in range(config.seeds))
    targets, pose_steps, offsets = {}, {}, {}
    for seed in seeds:
        targets[seed], pose_steps[seed] = _pose_steps(
            translation, robot, scene, config, seed, tool, linkage
        )
        offsets[seed] = config.box.sample(config.trials, seed)
    setup = _Setup(translation.steps, robot, scene, config, offsets, pose_steps)
    tasks = [(seed, i) for seed in seeds for i in range(config.trials)]
    engine = engine or LocalPool(config.jobs)
    _SETUP = setup
    try:
        results = engine.run(setup, tasks, progress)
    finally:
        _SETUP = None
    return Evaluation(
        replace(config),
        step_names,
        tuple(results),
        targets,
        linkage,
        tool,
        scene_name,
        tool_mount,
    )


class TrialEngine:
    """Where trials run: :meth:`run` returns one :class:`TrialResult` per task, in task order."""

    def run(
        self,
        setup: _Setup,
        tasks: Sequence[tuple[int, int]],
        progress: Callable[[int, int], None] | None,
    ) -> list[TrialResult]:
        raise NotImplementedError


@dataclass(frozen=True)
class LocalPool(TrialEngine):
    """The default: this process (``jobs`` = 1) or a fork-based process pool."""

    jobs: int = 1

    def run(self, setup, tasks, progress):
        results: list[TrialResult] = []
        if self.jobs == 1:
            iterator = (run_trial(setup, task) for task in tasks)
            pool = None
        else:
            pool = multiprocessing.get_context("fork").Pool(self.jobs)
            iterator = pool.imap(_pool_trial, tasks)
        try:
            for result in iterator:
                results.append(result)
                if progress:
                    progress(len(results), len(tasks))
        finally:
            if pool is not None:
                pool.close()
                pool.join()
        return results
