"""What an evaluation measured: per-trial outcomes and the Table I cells with Wilson intervals.

Runs are named by controller: ``dls`` / ``qp`` (constraint-based modes) and ``pose`` (the
pose-based baseline); ``constraint`` names the best constraint-based mode of the evaluation
(the most steps reached in total; the first listed on a tie).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from symbolink.core import Linkage

from .protocol import PAPER_RESULTS, EvaluationConfig
from .reach_relaxation import relaxation_seeds
from .statistics import wilson_interval


@dataclass(frozen=True)
class TrialResult:
    """One oven pose of one seed: per run, success and time [s] of every step, and the steps
    that failed by penetration."""

    seed: int
    index: int
    offset: tuple[float, float, float]
    reached: dict[str, dict[str, bool]]
    times: dict[str, dict[str, float]] = field(default_factory=dict)
    penetrated: dict[str, tuple[str, ...]] = field(default_factory=dict)
    #: MuJoCo replay of the first constraint-based mode's motion (``--physics``, trials that
    #: reached all steps): ``{"flipped", "normal_z", "on_oven"}``; None when not replayed.
    physics: dict[str, object] | None = None

    @property
    def constraint(self) -> dict[str, bool]:
        """The first constraint-based mode's steps."""
        return next(v for k, v in self.reached.items() if k != "pose")

    @property
    def pose(self) -> dict[str, bool]:
        return self.reached["pose"]

    def to_wire(self) -> dict[str, object]:
        # The evaluation's result file (`symbolink evaluate --json`), not a service answer: no
        # pydantic model describes it (the service never sends it).
        return {
            "seed": self.seed,
            "index": self.index,
            "offset": [round(v, 6) for v in self.offset],
            "constraint": self.constraint,
            "pose": self.pose,
            "runs": self.reached,
            "times": {r: {k: round(v, 3) for k, v in t.items()} for r, t in self.times.items()},
            "penetrated": {r: list(steps) for r, steps in self.penetrated.items()},
            "physics": self.physics,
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

    @property
    def seeds(self) -> tuple[int, ...]:
        return tuple(self.config.seed + k for k in range(self.config.seeds))

    @property
    def controller(self) -> str:
        """``dls``, ``qp`` or ``both`` (as asked)."""
        modes = self.config.controllers
        return modes[0] if len(modes) == 1 else "both"

    @property
    def best(self) -> str:
        """The constraint-based mode with the most steps reached (first on a tie)."""
        modes = self.config.controllers
        return max(modes, key=lambda m: (self._total(m), -modes.index(m)))

    def _total(self, run: str) -> int:
        return sum(sum(t.reached[run].values()) for t in self.trials)

    def counts(self, run: str) -> dict[str, int]:
        """Successes per step and in total of ``run``: dls, qp, pose or constraint (best)."""
        run = self.best if run == "constraint" else run
        counts = {s: sum(t.reached[run][s] for t in self.trials) for s in self.steps}
        counts["total"] = sum(counts[s] for s in self.steps)
        return counts

    def intervals(self, run: str) -> dict[str, list[float]]:
        """Wilson 95 % interval of the success rate of every cell, as fractions [lo, hi]."""
        counts = self.counts(run)
        n = len(self.trials)
        sizes = {s: n for s in self.steps} | {"total": n * len(self.steps)}
        return {
            cell: [round(v, 4) for v in wilson_interval(counts[cell], sizes[cell])]
            for cell in counts
        }

    def penetrations(self, run: str) -> int | None:
        """Steps of ``run`` failed by penetration (None when collisions were not checked)."""
        if not self.config.collisions:
            return None
        run = self.best if run == "constraint" else run
        return sum(len(t.penetrated.get(run, ())) for t in self.trials)

    def summary(self, run: str) -> dict[str, object]:
        return {
            **self.counts(run),
            "penetrations": self.penetrations(run),
            "ci": self.intervals(run),
        }

    def physics_summary(self) -> dict[str, object]:
        """Of the trials whose (first) constraint-based run reached all steps, how many flipped
        the pancake in the MuJoCo replay (evaluation/physics.py)."""
        from .physics import PhysicsParameters

        replayed = [t.physics for t in self.trials if t.physics is not None]
        return {
            "controller": self.config.controllers[0],
            "trials_all_steps": len(replayed),
            "flipped": sum(bool(p["flipped"]) for p in replayed),
            "parameters": dataclasses.asdict(PhysicsParameters()),
        }

    def to_wire(self) -> dict[str, object]:
        # The result file of `symbolink evaluate --json` (docs/evaluation.md), not a service
        # answer; kept as a dict for the CLI.
        config, targets = self.config, self.pose_targets
        results = {"constraint": self.summary("constraint")}
        results |= {mode: self.summary(mode) for mode in config.controllers}
        results["pose"] = self.summary("pose")
        return {
            "trials": config.trials,
            "seed": config.seed,
            "seeds": list(self.seeds),
            "scene": self.scene,
            "tool_mount": self.tool_mount,
            "controller": self.controller,
            "best_controller": self.best,
            "box": list(config.box.size),
            "box_offset": list(config.box.offset),
            "results": results,
            "paper": PAPER_RESULTS,
            "protocol": {
                "constraint_timeout_s": config.constraint_timeout,
                "pose_timeout_s": config.pose_timeout,
                "pose_tolerance": config.pose_tolerance,
                "reference": config.reference,
                "collisions": config.collisions,
                "penetration_limit_m": config.penetration_limit,
                "posture": None if config.posture is None else dataclasses.asdict(config.posture),
                "lookahead": _lookahead_wire(config.lookahead),
                "tool": self.tool,
                "linkage": self.linkage.value,
                "pose_targets": targets[config.seed],
                "pose_targets_per_seed": {str(k): v for k, v in targets.items()},
            },
            **({"physics": self.physics_summary()} if config.physics else {}),
            "per_trial": [t.to_wire() for t in self.trials],
        }


def _lookahead_wire(lookahead) -> dict | None:
    """The look-ahead's parameters as run (seeds by name: ``with_relaxation`` adds them)."""
    if lookahead is None:
        return None
    wire = {f.name: getattr(lookahead, f.name) for f in dataclasses.fields(lookahead)}
    seeds = wire["seeds"] or relaxation_seeds
    wire["seeds"] = f"{seeds.__module__}.{seeds.__qualname__}"
    return wire
