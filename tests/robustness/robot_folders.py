"""A robots folder for the file-access tests: ``robots/arm.urdf`` inside, ``outside/secret.urdf``
beside it, and ``robots/escape.urdf`` a symlink out to the secret one."""

from __future__ import annotations

import shutil
from pathlib import Path

from symbolink.controller.robot_model import bundled_urdf_path


def robots_folder(root: Path) -> tuple[Path, Path]:
    """``(root / "robots", root / "outside")``, made as the module docstring says."""
    inside, outside = root / "robots", root / "outside"
    inside.mkdir()
    outside.mkdir()
    shutil.copyfile(bundled_urdf_path(), inside / "arm.urdf")
    shutil.copyfile(bundled_urdf_path(), outside / "secret.urdf")
    (inside / "escape.urdf").symlink_to(outside / "secret.urdf")
    return inside, outside
