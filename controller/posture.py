"""A posture task: soft rows that pull chosen joints towards a comfortable posture.

With the posture ``q_p`` [rad], per-joint weights ``s_i`` (0 = the joint is free), gain
``K`` [1/s] and row weight ``μ``, joint ``i`` with ``s_i > 0`` adds one row to the lowest
priority level of a step::

    μ s_i q̇_i = μ s_i K (q_p,i − q_i)

so the level solves ``min ‖W (J q̇ − ẏ)‖² + μ² ‖S (q̇ − K (q_p − q))‖² (+ λ² ‖q̇‖²)``. Unlike a
term projected into the null space (Eq. 4, Eq. 5), these rows also act on the directions the
task's rows span only weakly (singular values below about ``μ``): at a singular wrist, where a
redundant arm chooses which way to bend (a choice a null-space term cannot influence, because
the task fixes it), they decide it. Where the task is well conditioned they trade at most a
task error of order ``μ² K |q_p − q|`` against the posture; the dead zone (Eq. 2b) and the
completion tolerance absorb that. Used in both modes (:mod:`.dls_cycle`,
:mod:`.step_controller`'s QP cycle), the same rows. ``μ = 0`` or all ``s_i = 0``: no rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ControllerError
from .solver import TaskLevel


@dataclass(frozen=True)
class Posture:
    """The posture task's parameters.

    * ``target`` q_p [rad] per joint (None = that joint is free);
    * ``gain`` K [1/s]: how fast the rows ask the joints back to ``target``;
    * ``weight`` μ: the rows' weight against the task's (whose weights are at most 1).
    """

    target: tuple[float | None, ...]
    gain: float = 1.0
    weight: float = 0.1

    def __post_init__(self) -> None:
        if not isinstance(self.target, tuple) or not self.target:
            raise ControllerError(
                f"posture target must be a non-empty tuple of angles [rad] or None, "
                f"got {self.target!r}"
            )
        for index, value in enumerate(self.target):
            if value is not None and not (isinstance(value, int | float) and math.isfinite(value)):
                raise ControllerError(
                    f"posture target[{index}] must be a finite angle [rad] or None, got {value!r}"
                )
        for name in ("gain", "weight"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ControllerError(f"posture {name} must be a finite number >= 0, got {value!r}")

    @property
    def joints(self) -> np.ndarray:
        """The indices of the joints the posture holds."""
        return np.array([i for i, v in enumerate(self.target) if v is not None], dtype=int)


class PostureRows:
    """The posture's rows for a robot of ``nq`` joints, built once per step."""

    def __init__(self, posture: Posture, nq: int) -> None:
        if len(posture.target) != nq:
            raise ControllerError(
                f"posture target has {len(posture.target)} values, the robot has {nq} joints"
            )
        self.joints = joints = posture.joints
        self._target = np.array([posture.target[i] for i in joints.tolist()], dtype=float)
        self._weight, self._gain = posture.weight, posture.gain
        self._unit = np.zeros((joints.size, nq))
        self._unit[np.arange(joints.size), joints] = 1.0
        #: no rows at all (weight 0 or no joint held)
        self.empty = joints.size == 0 or posture.weight == 0

    def velocity(self, q: np.ndarray) -> np.ndarray:
        """The rows' desired joint velocities ``K (q_p − q)`` [rad/s] at ``q`` [rad]."""
        return self._gain * (self._target - q[self.joints])

    def level(self, level: TaskLevel, q: np.ndarray) -> TaskLevel:
        """``level`` (Jacobian, ẏ, weights) with the posture's rows below its own."""
        weight = self._weight
        return TaskLevel(
            np.vstack((level.jacobian, self._unit)),
            np.concatenate((level.velocity, self.velocity(q))),
            np.concatenate((level.weights, np.full(self.joints.size, weight))),
        )

    def append(
        self, matrix: np.ndarray, target: np.ndarray, q: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """A level's weighted rows ``A = W J`` and targets ``b = W ẏ`` with the posture's rows
        ``μ S`` and ``μ S K (q_p − q)`` below them."""
        weight = self._weight
        return (
            np.vstack((matrix, weight * self._unit)),
            np.concatenate((target, weight * self.velocity(q))),
        )


def posture_rows(posture: Posture | None, nq: int) -> PostureRows | None:
    """The rows of ``posture`` for ``nq`` joints, or None when there are none to add."""
    if posture is None:
        return None
    rows = PostureRows(posture, nq)
    return None if rows.empty else rows
