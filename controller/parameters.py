"""The controller's default numbers, one copy each: gains, margins, completion tolerances and
collision distances. :class:`~symbolink.controller.options.ExecutionOptions` (the frozen object
a run is configured with) takes its defaults from here, and so do the lower-level functions.

The *completion tolerance* is how far outside its range an axis may be and still count as
reached (a step is complete when every important axis is); it is not the ontology's range
``tolerance`` of a relation→axis rule (which widens the range itself).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ControllerError

#: K_p [1/s] of Eq. 2a.
GAIN = 4.0
#: Margins of Eq. 2a/2b: [m] on linear axes, [rad] on angular ones.
MARGIN_LINEAR = 0.01
MARGIN_ANGULAR = 0.05
#: Completion tolerances: [m], [rad], and [N] / [N m] for force axes.
COMPLETION_LINEAR = 0.015
COMPLETION_ANGULAR = 0.05
COMPLETION_FORCE = 1.0
#: [N] / [N m] how far inside a force range Eq. 3 aims (at most half its width).
FORCE_MARGIN = 1.0
#: d [rad] and h [rad/s] of Eq. 4.
JOINT_LIMIT_DISTANCE = math.radians(10.0)
JOINT_LIMIT_VELOCITY = 0.5


@dataclass(frozen=True, slots=True)
class DamperParameters:
    """Distances [m] and gain [m/s] of the collision velocity dampers.

    * ``influence_distance`` d_i: a pair's damper acts when its distance is below it;
    * ``safety_distance`` d_s: the smallest distance a pair keeps;
    * ``contact_distance``: d_s of a pair a step intends to touch (a chain's tool on its object);
    * ``gain`` ξ: the approach speed allowed at d_i.
    """

    influence_distance: float = 0.05
    safety_distance: float = 0.01
    contact_distance: float = 0.001
    gain: float = 0.5

    def __post_init__(self) -> None:
        for name in ("influence_distance", "safety_distance", "contact_distance", "gain"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ControllerError(f"damper {name} must be a finite number > 0, got {value!r}")
        if not max(self.safety_distance, self.contact_distance) < self.influence_distance:
            raise ControllerError(
                "damper safety and contact distances must be below the influence distance, got "
                f"{self.safety_distance}, {self.contact_distance} and {self.influence_distance} m"
            )
