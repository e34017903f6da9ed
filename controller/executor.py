"""The executor's public names in one place (kept for callers of ``controller.executor``).

The executor is split by concept: :mod:`.options` (the frozen parameters object),
:mod:`.step_setup` (a step's chains, levels and joint-limit terms), :mod:`.step_controller`
(one control cycle), :mod:`.step_reports` (rank test and chain reports), :mod:`.run` (the run
loop and what it records), :mod:`.safe_command` (joint bounds and collision dampers, both modes).
"""

from __future__ import annotations

from .options import MODES, ExecutionOptions
from .run import execute, execute_step, start_configuration
from .step_controller import StepController

__all__ = [
    "MODES",
    "ExecutionOptions",
    "StepController",
    "execute",
    "execute_step",
    "start_configuration",
]
