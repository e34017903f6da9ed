"""Robots and scenes for /v1/execute and /v1/check, loaded lazily and kept.

The bundled robot and scene are loaded on first use (or at start-up with
``SYMBOLINK_PRELOAD_ROBOT=true``) and kept for the life of the process. A named robot is read
only from the configured robots folder (a relative file name; anything resolving outside the
folder, including through symlinks, is refused). Inline scenes are built per request.
:class:`~symbolink.controller.robot_model.RobotModel` keeps a scratch buffer, so each request
works on its own ``copy()``.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .errors import RobotNotAllowed
from .settings import Settings

if TYPE_CHECKING:
    from symbolink.controller.robot_model import RobotModel
    from symbolink.controller.scene import Scene


def bundled_robots_dir() -> Path:
    """The folder of the robots shipped with the controller."""
    from symbolink.controller.robot_model import bundled_urdf_path

    return bundled_urdf_path().parent


class Runtime:
    """Loads and keeps robot models (by file) and the bundled scene."""

    #: Most distinct robot files kept in memory.
    MAX_ROBOTS = 8

    def __init__(self, settings: Settings) -> None:
        self._settings = settings
        self._lock = threading.Lock()
        self._robots: dict[str, RobotModel] = {}
        self._scene: Scene | None = None

    @property
    def robots_dir(self) -> Path:
        folder = self._settings.robots_dir
        return (folder if folder is not None else bundled_robots_dir()).resolve()

    #: Most files :meth:`known_robots` looks at (a huge folder costs no more).
    MAX_LISTED = 1000

    def known_robots(self) -> list[str]:
        """The URDF files of the robots folder that :meth:`resolve_robot` accepts (relative
        names, sorted, at most :attr:`MAX_LISTED` looked at): a symlink out of the folder, a
        symlink loop or an unreadable entry is not listed."""
        try:
            folder = self.robots_dir
            if not folder.is_dir():
                return []
            names = []
            for index, path in enumerate(folder.rglob("*.urdf")):
                if index >= self.MAX_LISTED:
                    break
                names.append(str(path.relative_to(folder)))
        except (OSError, RuntimeError, ValueError):  # RuntimeError: a symlink loop (3.11)
            return []
        return sorted(name for name in names if self._inside(folder, name) is not None)

    @staticmethod
    def _inside(folder: Path, name: str) -> Path | None:
        """The resolved URDF file ``name`` names inside ``folder``; None when it names none (an
        absolute path, ``..``, a NUL byte, a symlink out of the folder, not a ``.urdf`` file)."""
        if not name or "\x00" in name:
            return None
        candidate = Path(name)
        if candidate.is_absolute() or ".." in candidate.parts:
            return None
        try:
            resolved = (folder / candidate).resolve()
            inside = resolved.is_relative_to(folder) and resolved.is_file()
        except (OSError, RuntimeError, ValueError):  # unreadable, a symlink loop, a bad name
            return None
        return resolved if inside and resolved.suffix.lower() == ".urdf" else None

    def resolve_robot(self, name: str) -> Path:
        """The URDF file ``name`` inside the robots folder, or :class:`RobotNotAllowed`."""
        try:
            folder = self.robots_dir
        except (OSError, RuntimeError) as error:  # the folder itself is a symlink loop
            raise RobotNotAllowed(
                f"the robots folder cannot be read ({type(error).__name__}); ask the operator",
                robot=name,
                known=[],
            ) from None
        resolved = self._inside(folder, name)
        if resolved is None:
            known = self.known_robots()
            raise RobotNotAllowed(
                f"robot {name!r} is not a URDF file in the robots folder; known: "
                + (", ".join(repr(k) for k in known) or "none"),
                robot=name,
                known=known,
            )
        return resolved

    def robot(self, name: str | None) -> RobotModel:
        """A private copy of robot ``name`` (None: the bundled one), loaded once."""
        from symbolink.controller.errors import RobotModelError
        from symbolink.controller.robot_model import load_robot

        key = "" if name is None else str(self.resolve_robot(name))
        with self._lock:
            model = self._robots.get(key)
            if model is None:
                try:
                    if name is None:
                        model = load_robot()
                    else:
                        model = load_robot(key, allowed_dir=self.robots_dir)
                except RobotModelError as error:
                    raise self._as_client_sees_it(error, key, name) from None
                if len(self._robots) >= self.MAX_ROBOTS:
                    self._robots.pop(next(iter(self._robots)))
                self._robots[key] = model
        return model.copy()

    def _as_client_sees_it(self, error: Any, path: str, name: str | None) -> Any:
        """``error`` (a RobotModelError) with the server's paths replaced: the robot file by the
        name the client sent (the bundled one by its file name), the robots folder by words."""
        from symbolink.controller.robot_model import bundled_urdf_path

        if name is None:
            path, name = str(bundled_urdf_path()), bundled_urdf_path().name
        folder = str(self.robots_dir)
        replacements = [(path, name), (folder, "the robots folder")]

        def scrub(value: Any) -> Any:
            if isinstance(value, str):
                for server, client in replacements:
                    value = value.replace(server, client)
                return value
            if isinstance(value, list | tuple):
                return [scrub(item) for item in value]
            return value

        details = {key: scrub(value) for key, value in error.details.items()}
        if "path" in details:
            details["path"] = name
        details.pop("allowed_dir", None)
        return type(error)(scrub(error.message), **details)

    def scene(self, inline: dict[str, Any] | None) -> Scene:
        """The inline scene, or the bundled one (loaded once)."""
        from symbolink.controller.scene_file import load_scene, scene_from_dict

        if inline is not None:
            return scene_from_dict(inline, source="<request>")
        with self._lock:
            if self._scene is None:
                self._scene = load_scene()
            return self._scene

    def preload(self) -> None:
        """Load the bundled robot and scene now, and compile (or load from numba's disk cache)
        the control cycle's kernels, so that no job's wall time pays for the compiler
        (``controller.warm_up``: about 0.4 s from the cache, 15-30 s on a cold one)."""
        from symbolink.controller import warm_up

        self.robot(None)
        self.scene(None)
        warm_up()
