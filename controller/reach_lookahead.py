"""The reach look-ahead: when the step's law, run ahead on the controller's own model, does not
complete the step, search for a configuration that does and lead the arm there first.

The law (Eq. 2a/2b solved per cycle) is a local descent: from a singular start (the wrist's
A6 = 0) it picks one bend of the redundant arm and, where the step's ranges are reachable only
on the other bend, stops at a joint limit with the task's error unchanged (docs/evaluation.md,
"Why the approach and the under step fail"). With :class:`Lookahead` set
(``ExecutionOptions.lookahead``) a step starts like this, all on the controller's own model:

1. **Look ahead**: the law runs from ``q_start`` for ``horizon`` [s] (a copy of the step's
   controller, nothing is commanded). If the step completes, the step runs as without
   the look-ahead.
2. **Goal search**: bounded least squares (joint limits as bounds) on the step's own rows: each
   important axis' range widened by ``inside`` × the completion tolerance, and each checked
   collision pair at least its damper's safety distance (less 0.5 mm). Starts: ``q_start``, the
   look-ahead's end, then ``starts`` uniform random configurations seeded by the options' seed
   and the step's index; after their goals (if no lead of theirs completes the step) the
   configurations of ``seeds(step, robot, scene, q_start)`` if set (a guess an application
   may know, e.g. from a reach relaxation of its arm; their goals within ``seed_inside``
   instead of ``inside``), each source giving at most ``leads`` goals. A start whose largest
   residual ends below ``(1 − inside) / 2`` × the linear completion tolerance (so the goal is
   within 3/4 of the tolerance) gives a goal ``q_g``.
3. **Lead**: for each goal in turn (at most ``leads``), a look-ahead runs the :class:`JointLead`
   (a straight joint-space move from ``q_start`` to ``q_g``, each joint at most ``speed`` × its
   velocity limit, filtered by the joint bounds and collision dampers like every command; then
   the law) for the move's duration plus ``horizon``. The first that completes the step is how
   the step is run; if none does (or no goal is found), it runs as without the look-ahead.

The step's completion test is checked at every cycle, so a lead that passes through the ranges
completes the step there. Cost: one look-ahead of up to ``horizon`` per step, and the search
and the leads' look-aheads only on steps the first did not complete.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares
from symbolink.core import ConstraintSet

from .errors import ControllerError
from .robot_model import RobotModel
from .scene import Scene

#: the control loop of :mod:`.run`: ``(controller, name, q, options, observe) → (cycles,
#: reached, q_end)``
Loop = Callable[..., tuple[int, bool, np.ndarray]]
_ARRIVED = 1e-3  # [rad]: the lead's move has reached the goal
_STALL = 20  # cycles without progress (a damper blocks the move): the law takes over


@dataclass(frozen=True)
class Lookahead:
    """The reach look-ahead's parameters (module docstring).

    * ``horizon`` [s]: how long the law is run ahead (and after the lead's move);
    * ``starts``: random starts of the goal search (after ``q_start`` and the look-ahead's end);
    * ``inside``: the goal's ranges are widened by this fraction (0–1) of the completion
      tolerance (smaller = further inside the ranges);
    * ``speed``: the lead's joint speeds as a fraction (0–1] of the velocity limits;
    * ``evaluations``: at most this many residual evaluations per start;
    * ``leads``: at most this many goals are tried (each by a look-ahead of its lead);
    * ``seeds``: None, or a function ``(step, robot, scene, q_start) → configurations [rad]``
      whose results are the goal search's last starts (a module-level function, so that the
      options can be sent to worker processes);
    * ``seed_inside``: as ``inside``, for the goals from ``seeds`` (a goal the lead reaches to
      within 1e-3 rad per joint completes the step if it is inside the full tolerance by more
      than that; the relaxation's witnesses of the paper scene's unders use most of it).
    """

    horizon: float = 2.0
    starts: int = 8
    inside: float = 0.5
    speed: float = 0.3
    evaluations: int = 300
    leads: int = 3
    seeds: Callable[..., list[np.ndarray]] | None = None
    seed_inside: float = 0.9

    def __post_init__(self) -> None:
        checks = {
            "horizon": (self.horizon, 0, math.inf),
            "inside": (self.inside, 0, 1),
            "seed_inside": (self.seed_inside, 0, 1),
            "speed": (self.speed, 0, 1),
        }
        for name, (value, lo, hi) in checks.items():
            if not (isinstance(value, int | float) and math.isfinite(value) and lo < value <= hi):
                raise ControllerError(f"lookahead {name} must be in ({lo}, {hi}], got {value!r}")
        for name in ("starts", "evaluations", "leads"):
            value = getattr(self, name)
            least = 0 if name == "starts" else 1
            if not isinstance(value, int) or value < least:
                raise ControllerError(
                    f"lookahead {name} must be an integer >= {least}, got {value!r}"
                )
        if self.seeds is not None and not callable(self.seeds):
            raise ControllerError(f"lookahead seeds must be callable or None, got {self.seeds!r}")


def goal_residual(controller, robot: RobotModel, widen: tuple[float, float]):
    """The residual ``r(q)`` of the step of ``controller`` (a :class:`~.step_controller.
    StepController`): per important axis how far [m]/[rad] its value is outside its range widened
    by ``widen`` = (linear [m], angular [rad]), and 3 × how far each checked pair is below its
    safety distance less 0.5 mm [m]. ``r(q) = 0``: the step's ranges hold at ``q``."""
    dampers = controller.safety.dampers
    data = robot.model.createData()

    def residual(q: np.ndarray) -> np.ndarray:
        parts = []
        for chain, state in zip(controller.chains, controller.evaluate(q), strict=True):
            spec = chain.task.spec
            lo_finite, hi_finite = np.isfinite(spec.lo), np.isfinite(spec.hi)
            middle = np.where(lo_finite, spec.lo, np.where(hi_finite, spec.hi, 0.0))
            both = lo_finite & hi_finite
            middle[both] = (spec.lo[both] + spec.hi[both]) / 2
            values = np.where(  # angles unwrapped to within π of the range's middle
                spec.angular,
                middle + (state.values - middle + np.pi) % (2 * np.pi) - np.pi,
                state.values,
            )
            slack = np.where(spec.angular, widen[1], widen[0])
            outside = np.maximum(spec.lo - slack - values, 0) + np.maximum(
                values - spec.hi - slack, 0
            )
            parts.append(np.where(chain.task.importance > 0, outside, 0.0))
        if dampers is not None:
            pin.forwardKinematics(robot.model, data, q)
            distances = dampers.measure(data)
            parts.append(3 * np.maximum(dampers.collisions.safety - 0.0005 - distances, 0))
        return np.concatenate(parts)

    return residual


def search_goals(
    residual: Callable[[np.ndarray], np.ndarray],
    robot: RobotModel,
    starts: list[np.ndarray],
    evaluations: int,
    found: float = 1e-3,
) -> Iterator[np.ndarray]:
    """The local minima [rad] from ``starts``, in order, whose largest residual is below
    ``found`` (bounded least squares within the joint limits, computed lazily)."""
    lower, upper = robot.q_lower, robot.q_upper
    for q0 in starts:
        result = least_squares(
            residual,
            np.clip(q0, lower, upper),
            bounds=(lower, upper),
            max_nfev=evaluations,
            diff_step=1e-4,
        )
        if not result.fun.size or float(np.abs(result.fun).max()) < found:
            yield np.clip(result.x, lower, upper)


class JointLead:
    """A step controller that first moves the joints straight to ``goal`` [rad] (each at most
    ``speed`` × its velocity limit, through the controller's joint bounds and collision dampers),
    then runs the step's law. Used in place of the controller by the control loop."""

    def __init__(self, controller, goal: np.ndarray, speed: float) -> None:
        self.controller = controller
        self.robot = controller.robot
        self.goal = np.asarray(goal, dtype=float)
        self._v_max = speed * controller.robot.velocity_limit
        self._inverse_dt = 1.0 / controller.options.dt
        self.moving = True
        self._best = math.inf
        self._since_best = 0

    @property
    def complete(self) -> bool:
        """The step's completion test at the configuration last commanded from."""
        return self.controller.complete

    def command(self, q: np.ndarray) -> np.ndarray:
        """One cycle: the move's joint velocity [rad/s] while moving, else the law's."""
        if self.moving:
            remaining = self.goal - q
            distance = float(np.abs(remaining).max())
            if distance < self._best - 1e-6:
                self._best, self._since_best = distance, 0
            else:
                self._since_best += 1
            self.moving = distance > _ARRIVED and self._since_best < _STALL
        if not self.moving:
            return self.controller.command(q)
        controller = self.controller
        controller.evaluate(q)  # the completion test and the kinematics at q
        scale = min(
            self._inverse_dt, float(np.min(self._v_max / np.maximum(np.abs(remaining), 1e-12)))
        )
        return controller.safety.filter(q, remaining * scale, controller.data)


def lead_goal(
    step: ConstraintSet,
    robot: RobotModel,
    scene: Scene,
    q_start: np.ndarray,
    options,
    index: int,
    loop: Loop,
    make: Callable[..., object],
) -> np.ndarray | None:
    """The goal [rad] the step should be led to first, or None to run the law alone.

    ``options`` the step's :class:`~.options.ExecutionOptions` (with ``lookahead`` set), ``make``
    builds a step controller ``make(step, robot, scene, options)``, ``loop`` runs one."""
    settings: Lookahead = options.lookahead
    ahead = replace(
        options, lookahead=None, record_every=None, rank_samples=0, step_timeout=settings.horizon
    )

    def quiet(time: float, q: np.ndarray, cycle: int) -> None:
        return None

    _, reached, q_end = loop(make(step, robot, scene, ahead), step.name, q_start, ahead, quiet)
    if reached:
        return None
    searcher = make(step, robot, scene, ahead)
    widen = (
        settings.inside * options.completion_linear,
        settings.inside * options.completion_angular,
    )
    rng = np.random.default_rng((options.seed, index, 7))
    starts = [q_start, q_end] + [
        rng.uniform(robot.q_lower, robot.q_upper) for _ in range(settings.starts)
    ]
    found = (1 - settings.inside) / 2 * options.completion_linear
    residual = goal_residual(searcher, robot, widen)
    context = (step, robot, scene, q_start)
    for goals in (
        search_goals(residual, robot, starts, settings.evaluations, found),
        _seeded_goals(searcher, robot, settings, options, context),
    ):
        for led_count, goal in enumerate(goals):
            if led_count == settings.leads:
                break
            move = float(np.max(np.abs(goal - q_start) / (settings.speed * robot.velocity_limit)))
            led = replace(ahead, step_timeout=move + settings.horizon)
            lead = JointLead(make(step, robot, scene, led), goal, settings.speed)
            if loop(lead, step.name, q_start, led, quiet)[1]:
                return goal
    return None


def _seeded_goals(searcher, robot: RobotModel, settings: Lookahead, options, context):
    """The goals from the starts ``settings.seeds(*context)`` (none without it), lazily, each
    within ``seed_inside`` (and half the rest) of the completion tolerance."""
    if settings.seeds is None:
        return
    seeded = [np.asarray(q, dtype=float) for q in settings.seeds(*context)]
    inside = settings.seed_inside
    widen = (inside * options.completion_linear, inside * options.completion_angular)
    found = (1 - inside) / 2 * options.completion_linear
    residual = goal_residual(searcher, robot, widen)
    yield from search_goals(residual, robot, seeded, settings.evaluations, found)
