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

import dataclasses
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
from .statistics import wilson_interval


@dataclass(frozen=True)
class EvaluationConfig:
    """Parameters of one evaluation run. Times in simulated seconds [s], tolerance in m/rad."""

    trials: int = 30
    seed: int = 0
    seeds: int = 1
    box: Box = PAPER_BOX
    jobs: int = 1
    constraint_timeout: float = 60.0
    pose_timeout: float = 20.0
    pose_tolerance: float = 0.01
    reference: str = "oven"
    physics: bool = False

    def __post_init__(self) -> None:
        if self.trials < 1:
            raise EvaluationError(f"trials must be >= 1, got {self.trials}")
        if self.seeds < 1:
            raise EvaluationError(f"seeds must be >= 1, got {self.seeds}")
        if self.jobs < 1:
            raise EvaluationError(
                f"jobs must be >= 1 (on the command line 0 means all cores), got {self.jobs}"
            )


@dataclass(frozen=True)
class TrialResult:
    """One oven pose of one seed: success and time [s] of every step under both controllers."""

    seed: int
    index: int
    offset: tuple[float, float, float]
    constraint: dict[str, bool]
    pose: dict[str, bool]
    constraint_time: dict[str, float] = field(default_factory=dict)
    pose_time: dict[str, float] = field(default_factory=dict)
    #: MuJoCo replay of the constraint-based motion (``--physics``, trials reaching all steps):
    #: ``{"flipped": bool, "normal_z": float, "on_oven": bool}``; None when not replayed.
    physics: dict[str, object] | None = None

    def to_wire(self) -> dict[str, object]:
        return {
            "physics": self.physics,
            "seed": self.seed,
            "index": self.index,
            "offset": [round(v, 6) for v in self.offset],
            "constraint": self.constraint,
            "pose": self.pose,
            "constraint_time": {k: round(v, 3) for k, v in self.constraint_time.items()},
            "pose_time": {k: round(v, 3) for k, v in self.pose_time.items()},
        }


@dataclass(frozen=True)
class Evaluation:
    """All trials of one run (``config.seeds`` seeds × ``config.trials``), with the pose-based
    targets each seed used (``pose_targets[seed][step]``)."""

    config: EvaluationConfig
    steps: tuple[str, ...]
    trials: tuple[TrialResult, ...]
    pose_targets: dict[int, dict[str, list[float]]]
    linkage: Linkage
    tool: str
    scene: str = "pancake"
    tool_mount: dict[str, object] | None = None
    controller: str = "dls"

    @property
    def seeds(self) -> tuple[int, ...]:
        return tuple(self.config.seed + k for k in range(self.config.seeds))

    def counts(self, controller: str) -> dict[str, int]:
        """Successes per step and in total for ``controller`` ('constraint' or 'pose')."""
        counts = {s: sum(getattr(t, controller)[s] for t in self.trials) for s in self.steps}
        counts["total"] = sum(counts[s] for s in self.steps)
        return counts

    def intervals(self, controller: str) -> dict[str, list[float]]:
        """Wilson 95 % interval of the success rate of every cell, as fractions [lo, hi]."""
        counts = self.counts(controller)
        n = len(self.trials)
        sizes = {s: n for s in self.steps} | {"total": n * len(self.steps)}
        return {
            cell: [round(v, 4) for v in wilson_interval(counts[cell], sizes[cell])]
            for cell in counts
        }

    def summary(self, controller: str) -> dict[str, object]:
        """Counts, ``penetrations`` (None: not measured by this controller build) and ``ci``."""
        return {**self.counts(controller), "penetrations": None, "ci": self.intervals(controller)}

    def to_wire(self) -> dict[str, object]:
        targets = self.pose_targets
        return {
            "trials": self.config.trials,
            "seed": self.config.seed,
            "seeds": list(self.seeds),
            "scene": self.scene,
            "tool_mount": self.tool_mount,
            "controller": self.controller,
            "box": list(self.config.box.size),
            "box_offset": list(self.config.box.offset),
            "results": {
                "constraint": self.summary("constraint"),
                self.controller: self.summary("constraint"),
                "pose": self.summary("pose"),
            },
            "paper": PAPER_RESULTS,
            "protocol": {
                "constraint_timeout_s": self.config.constraint_timeout,
                "pose_timeout_s": self.config.pose_timeout,
                "pose_tolerance": self.config.pose_tolerance,
                "reference": self.config.reference,
                "tool": self.tool,
                "linkage": self.linkage.value,
                "pose_targets": targets[self.config.seed],
                "pose_targets_per_seed": {str(k): v for k, v in targets.items()},
            },
            **({"physics": self.physics_summary()} if self.config.physics else {}),
            "per_trial": [t.to_wire() for t in self.trials],
        }

    def physics_summary(self) -> dict[str, object]:
        """Of the trials whose constraint-based run reached all steps, how many flipped the
        pancake in the MuJoCo replay (evaluation/physics.py)."""
        from .physics import PhysicsParameters

        replayed = [t.physics for t in self.trials if t.physics is not None]
        return {
            "trials_all_steps": len(replayed),
            "flipped": sum(bool(p["flipped"]) for p in replayed),
            "parameters": dataclasses.asdict(PhysicsParameters()),
        }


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
    steps: Sequence[ConstraintSet],
    robot: RobotModel,
    scene: Scene,
    options: ExecutionOptions,
    samples: list[tuple[np.ndarray, np.ndarray]] | None = None,
) -> tuple[dict[str, bool], dict[str, float], list[np.ndarray]]:
    """Run ``steps`` in sequence from the start configuration; with ``options.record_every``
    set, append each step's ``(times [s] from the first step's start, q)`` to ``samples``."""
    q = start_configuration(robot, scene)
    reached, times, ends = {}, {}, []
    elapsed = 0.0
    for index, step in enumerate(steps):
        report = execute_step(step, robot, scene, q, options, index)
        reached[step.name] = report.reached
        times[step.name] = report.time
        q = report.q_end
        ends.append(q)
        if samples is not None and report.trajectory is not None:
            samples.append((report.trajectory.times + elapsed, report.trajectory.q))
            elapsed += report.time + options.dt
    return reached, times, ends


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
    """Trial ``index`` of ``seed`` (``task``): both controllers at that trial's oven pose."""
    seed, index = task
    config = setup.config
    offset = setup.offsets[seed][index]
    scene = _moved(setup.scene, config.reference, offset)
    rank_seed = seed * 1_000_003 + index
    constraint_options = ExecutionOptions(
        step_timeout=config.constraint_timeout,
        seed=rank_seed,
        record_every=0.01 if config.physics else None,
    )
    pose_options = ExecutionOptions(
        step_timeout=config.pose_timeout,
        linear_tolerance=config.pose_tolerance,
        angular_tolerance=config.pose_tolerance,
        seed=rank_seed,
        rank_samples=0,
    )
    samples: list[tuple[np.ndarray, np.ndarray]] = []
    c_reached, c_time, _ = _run_steps(setup.steps, setup.robot, scene, constraint_options, samples)
    p_reached, p_time, _ = _run_steps(setup.pose_steps[seed], setup.robot, scene, pose_options)
    physics = (
        _physics(setup, scene, samples) if config.physics and all(c_reached.values()) else None
    )
    offset_tuple = tuple(float(v) for v in offset)
    return TrialResult(
        seed,
        index,
        offset_tuple,
        c_reached,
        p_reached,
        c_time,
        p_time,
        physics,  # type: ignore[arg-type]
    )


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
    nominal_options = ExecutionOptions(step_timeout=config.constraint_timeout, seed=seed)
    _, _, ends = _run_steps(translation.steps, robot, scene, nominal_options)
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
