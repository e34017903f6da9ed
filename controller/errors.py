"""Errors the controller raises on purpose; all are :class:`symbolink.core.SymbolinkError`."""

from __future__ import annotations

from symbolink.core import SymbolinkError


class ControllerError(SymbolinkError):
    """Something the controller was asked cannot be executed (bad step, options or state)."""

    title = "controller error"


class SceneError(ControllerError):
    """A scene file or scene query is invalid: says which object or field, and what is valid."""

    title = "invalid scene"


class RobotModelError(ControllerError):
    """A robot model cannot be loaded or queried: says which file, joint or frame."""

    title = "invalid robot model"
