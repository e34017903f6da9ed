"""The frozen parameters object of a run: :class:`ExecutionOptions` (defaults from
:mod:`.parameters`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import ControllerError
from .parameters import (
    COMPLETION_ANGULAR,
    COMPLETION_FORCE,
    COMPLETION_LINEAR,
    FORCE_MARGIN,
    GAIN,
    JOINT_LIMIT_DISTANCE,
    JOINT_LIMIT_VELOCITY,
    MARGIN_ANGULAR,
    MARGIN_LINEAR,
    DamperParameters,
)
from .posture import Posture
from .reach_lookahead import Lookahead

#: The controller modes: the paper's dead-zone DLS (default) and the lexicographic QP.
MODES = ("dls", "qp")


#: [s] the shortest control period: 1/dt must stay finite (the cycle multiplies by it)
SHORTEST_DT = 1e-6


@dataclass(frozen=True)
class ExecutionOptions:
    """Parameters of the simulation and the controller.

    * ``dt`` [s] control period (0.005 = the paper's 200 Hz); ``step_timeout`` [s] simulated.
    * ``gain`` K_p [1/s] of Eq. 2a; ``margin_linear`` [m], ``margin_angular`` [rad] of Eq. 2a/b.
    * ``gain_force_linear`` K_F [m/N], ``gain_force_angular`` [rad/(N m)] of Eq. 3.
    * ``damping`` λ of the damped least squares.
    * ``joint_limit_distance`` d [rad] and ``joint_limit_velocity`` h [rad/s] of Eq. 4.
    * ``completion_linear`` [m], ``completion_angular`` [rad], ``completion_force`` [N]/[N m]:
      the completion tolerances (of the completion test and of monitoring; not the
      ontology's range tolerance, see :mod:`.parameters`).
    * ``force_margin`` [N]/[N m]: how far inside a force range Eq. 3 aims (at most half its
      width), so the force enters the range instead of creeping up to its end.
    * ``contact_stiffness`` k [N/m] of contact surfaces that give none.
    * ``seed`` of the rank test's random configurations; ``rank_samples`` per step (0 = off);
      ``rank_tolerance`` its relative singular-value threshold.
    * ``record_every`` [s]: trajectory sampling period (None = no trajectory, 0 = every cycle).
    * ``mode``: ``"dls"`` (the paper's dead-zone damped least squares, default) or ``"qp"``
      (lexicographic QP with hard inequalities), see :mod:`.safe_command`.
    * ``collisions``: check the robot's and the scene's shapes and keep distances with the
      velocity dampers of ``dampers`` (:class:`~.collision.DamperParameters`).
    * ``posture``: a :class:`~.posture.Posture` (soft rows pulling chosen joints towards a
      posture, below the lowest level's rows, both modes) or None (default: none).
    * ``lookahead``: a :class:`~.reach_lookahead.Lookahead` (before each step, run the law ahead
      on the model and, if it does not complete the step, lead the arm to a configuration that
      does) or None (default: none).
    """

    dt: float = 0.005
    step_timeout: float = 60.0
    gain: float = GAIN
    margin_linear: float = MARGIN_LINEAR
    margin_angular: float = MARGIN_ANGULAR
    gain_force_linear: float = 5e-4
    gain_force_angular: float = 5e-3
    damping: float = 1e-3
    joint_limit_distance: float = JOINT_LIMIT_DISTANCE
    joint_limit_velocity: float = JOINT_LIMIT_VELOCITY
    completion_linear: float = COMPLETION_LINEAR
    completion_angular: float = COMPLETION_ANGULAR
    completion_force: float = COMPLETION_FORCE
    contact_stiffness: float = 2000.0
    seed: int = 0
    rank_samples: int = 5
    rank_tolerance: float = 1e-6
    record_every: float | None = None
    force_margin: float = FORCE_MARGIN
    mode: str = "dls"
    collisions: bool = True
    dampers: DamperParameters = field(default_factory=DamperParameters)
    posture: Posture | None = None
    lookahead: Lookahead | None = None

    def __post_init__(self) -> None:
        if self.lookahead is not None and not isinstance(self.lookahead, Lookahead):
            raise ControllerError(
                f"option lookahead must be a Lookahead or None, got {type(self.lookahead).__name__}"
            )
        if self.posture is not None and not isinstance(self.posture, Posture):
            raise ControllerError(
                f"option posture must be a Posture or None, got {type(self.posture).__name__}"
            )
        if not isinstance(self.dampers, DamperParameters):
            raise ControllerError(
                f"option dampers must be a DamperParameters, got {type(self.dampers).__name__}"
            )
        if self.mode not in MODES:
            raise ControllerError(
                f"option mode must be one of {', '.join(MODES)}, got {self.mode!r}",
                known=list(MODES),
            )
        positive = {
            "dt": self.dt,
            "step_timeout": self.step_timeout,
            "joint_limit_distance": self.joint_limit_distance,
            "contact_stiffness": self.contact_stiffness,
            "rank_tolerance": self.rank_tolerance,
        }
        non_negative = {
            "gain": self.gain,
            "margin_linear": self.margin_linear,
            "margin_angular": self.margin_angular,
            "gain_force_linear": self.gain_force_linear,
            "gain_force_angular": self.gain_force_angular,
            "damping": self.damping,
            "joint_limit_velocity": self.joint_limit_velocity,
            "completion_linear": self.completion_linear,
            "completion_angular": self.completion_angular,
            "completion_force": self.completion_force,
            "force_margin": self.force_margin,
        }
        for name, value in positive.items():
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ControllerError(f"option {name} must be a finite number > 0, got {value!r}")
        if self.dt < SHORTEST_DT:
            raise ControllerError(
                f"option dt must be >= {SHORTEST_DT} s (a control period of a microsecond or "
                f"more), got {self.dt!r}"
            )
        for name, value in non_negative.items():
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ControllerError(f"option {name} must be a finite number >= 0, got {value!r}")
        if not isinstance(self.rank_samples, int) or self.rank_samples < 0:
            raise ControllerError(
                f"option rank_samples must be an integer >= 0, got {self.rank_samples!r}"
            )
        if self.record_every is not None and not (
            math.isfinite(self.record_every) and self.record_every >= 0
        ):
            raise ControllerError(
                f"option record_every must be None or a number >= 0 [s], got {self.record_every!r}"
            )
