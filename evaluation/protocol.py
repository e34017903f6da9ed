"""The workspace evaluation's protocol: where the oven goes, and what the paper measured."""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
from symbolink.controller.posture import Posture
from symbolink.controller.reach_lookahead import Lookahead
from symbolink.core import SymbolinkError

#: The four steps of SPEC §8, in order.
STEP_NAMES = ("approach", "under", "lift", "flip")

#: Table I of the paper: successes per step out of 30 trials.
PAPER_RESULTS = {
    "constraint": {"approach": 30, "under": 30, "lift": 30, "flip": 15, "total": 115},
    "pose": {"approach": 21, "under": 23, "lift": 12, "flip": 0, "total": 56},
}
PAPER_TRIALS = 30


class EvaluationError(SymbolinkError):
    """Bad evaluation parameters (box, trial count, plan that lacks the pancake steps)."""

    title = "invalid evaluation parameters"


@dataclass(frozen=True)
class Box:
    """Where the oven's centre is drawn: uniform in ``size`` [m] centred on nominal + ``offset``.

    ``size`` and ``offset`` are (x, y, z) in the world frame (x forward from the robot, z up).
    """

    size: tuple[float, float, float]
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def sample(self, n: int, seed: int) -> np.ndarray:
        """``n`` oven displacements [m] (n, 3) from the nominal pose; deterministic in ``seed``."""
        rng = np.random.default_rng(seed)
        half = np.asarray(self.size) / 2.0
        return rng.uniform(-half, half, size=(n, 3)) + np.asarray(self.offset)


#: The paper's text: 30 random poses in a 0.3 × 0.3 × 0.4 m space.
PAPER_BOX = Box((0.3, 0.3, 0.4))
#: The authors' released script: 0.4 × 0.4 × 0.3 m, shifted 0.1 m forward and 0.15 m up.
RELEASED_BOX = Box((0.4, 0.4, 0.3), (0.1, 0.0, 0.15))
NAMED_BOXES = {"paper": PAPER_BOX, "released": RELEASED_BOX}

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_TRIPLE = rf"({_NUMBER}),({_NUMBER}),({_NUMBER})"
_BOX = re.compile(rf"^{_TRIPLE}(?:@{_TRIPLE})?$")


def parse_box(text: str) -> Box:
    """``paper``, ``released``, ``X,Y,Z`` or ``X,Y,Z@OX,OY,OZ`` (sizes and offset in metres)."""
    cleaned = text.replace(" ", "").lower()
    if cleaned in NAMED_BOXES:
        return NAMED_BOXES[cleaned]
    match = _BOX.match(cleaned)
    if not match:
        raise EvaluationError(
            f"cannot read box {text!r}; expected 'paper', 'released', 'X,Y,Z' or "
            "'X,Y,Z@OX,OY,OZ' in metres, e.g. '0.4,0.4,0.3@0.1,0,0.15'"
        )
    values = [float(v) for v in match.groups() if v is not None]
    size = tuple(values[:3])
    if any(s < 0 for s in size):
        raise EvaluationError(f"box sizes must be >= 0 m, got {size}")
    offset = tuple(values[3:]) if len(values) == 6 else (0.0, 0.0, 0.0)
    return Box(size, offset)  # type: ignore[arg-type]


#: Constraint-based controller modes (the executor's ``ExecutionOptions.mode``).
CONTROLLERS = ("dls", "qp")


@dataclass(frozen=True)
class EvaluationConfig:
    """Parameters of one evaluation run. Times in simulated seconds [s], tolerance in m/rad.

    ``controllers``: the constraint-based modes to run (``dls``, ``qp``); ``collisions``: check
    the robot's and the scene's shapes (both controllers and the baseline alike); a step fails
    when any shape is inside another by more than ``penetration_limit`` [m] at any cycle.
    ``posture``: the controller's posture task (:mod:`symbolink.controller.posture`), the same
    for every constraint-based mode and the pose-based baseline; None = none. ``lookahead``: the
    controller's reach look-ahead (:mod:`symbolink.controller.reach_lookahead`), likewise the
    same for all; None = none.
    """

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
    controllers: tuple[str, ...] = ("dls",)
    collisions: bool = True
    penetration_limit: float = 0.001
    posture: Posture | None = None
    lookahead: Lookahead | None = None

    def __post_init__(self) -> None:
        if self.trials < 1:
            raise EvaluationError(f"trials must be >= 1, got {self.trials}")
        if self.seeds < 1:
            raise EvaluationError(f"seeds must be >= 1, got {self.seeds}")
        unknown = [c for c in self.controllers if c not in CONTROLLERS]
        if unknown or not self.controllers:
            raise EvaluationError(
                f"controllers must be some of {', '.join(CONTROLLERS)}, "
                f"got {list(self.controllers)}"
            )
        if self.jobs < 1:
            raise EvaluationError(
                f"jobs must be >= 1 (on the command line 0 means all cores), got {self.jobs}"
            )
