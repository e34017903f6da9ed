"""The task-function controller on the virtual linkage (SPEC §5–§7): robot, scene, executor.

Sees only numbers and frames (``symbolink.core``), never symbols. Public names are imported
lazily so that ``import symbolink.controller`` loads neither Pinocchio nor pydantic.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_EXPORTS = {
    "ControllerError": "errors",
    "SceneError": "errors",
    "RobotModelError": "errors",
    "RobotModel": "robot_model",
    "load_robot": "robot_model",
    "load_panda": "robot_model",
    "bundled_urdf_path": "robot_model",
    "example_robot_data_urdf": "robot_model",
    "Pose": "pose",
    "Scene": "scene",
    "SceneObject": "scene",
    "Shape": "scene",
    "ContactSurface": "scene",
    "load_scene": "scene_file",
    "scene_from_dict": "scene_file",
    "scene_from_text": "scene_file",
    "bundled_scene_path": "scene_file",
    "SpringContact": "contact",
    "StepMonitor": "monitoring",
    "MonitorEvent": "monitoring",
    "ConstraintRecord": "monitoring",
    "ExecutionOptions": "options",
    "DamperParameters": "parameters",
    "StepController": "step_controller",
    "warm_up": "warm",
    "execute": "run",
    "execute_step": "run",
    "start_configuration": "run",
    "PairDistance": "report",
    "PenetrationReport": "report",
    "ExecutionReport": "report",
    "StepReport": "report",
    "ChainReport": "report",
    "AxisReport": "report",
    "RankFinding": "report",
    "Trajectory": "report",
    "FailureReason": "report",
}

__all__ = [
    "AxisReport",
    "ChainReport",
    "ConstraintRecord",
    "ContactSurface",
    "ControllerError",
    "DamperParameters",
    "ExecutionOptions",
    "ExecutionReport",
    "FailureReason",
    "MonitorEvent",
    "PairDistance",
    "PenetrationReport",
    "Pose",
    "RankFinding",
    "RobotModel",
    "RobotModelError",
    "Scene",
    "SceneError",
    "SceneObject",
    "Shape",
    "SpringContact",
    "StepController",
    "StepMonitor",
    "StepReport",
    "Trajectory",
    "bundled_scene_path",
    "bundled_urdf_path",
    "example_robot_data_urdf",
    "execute",
    "execute_step",
    "load_panda",
    "load_robot",
    "load_scene",
    "scene_from_dict",
    "scene_from_text",
    "start_configuration",
    "warm_up",
]

if TYPE_CHECKING:  # pragma: no cover
    from .contact import SpringContact
    from .errors import ControllerError, RobotModelError, SceneError
    from .monitoring import ConstraintRecord, MonitorEvent, StepMonitor
    from .options import ExecutionOptions
    from .parameters import DamperParameters
    from .report import (
        AxisReport,
        ChainReport,
        ExecutionReport,
        FailureReason,
        PairDistance,
        PenetrationReport,
        RankFinding,
        StepReport,
        Trajectory,
    )
    from .robot_model import (
        RobotModel,
        bundled_urdf_path,
        example_robot_data_urdf,
        load_panda,
        load_robot,
    )
    from .run import execute, execute_step, start_configuration
    from .scene import ContactSurface, Pose, Scene, SceneObject, Shape
    from .scene_file import bundled_scene_path, load_scene, scene_from_dict, scene_from_text
    from .step_controller import StepController
    from .warm import warm_up


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'symbolink.controller' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
