"""Figure of one MuJoCo replay, frame by frame: blade and pancake seen from the side."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from symbolink.controller import ExecutionOptions, RobotModel, Scene
from symbolink.core import Translation

from .physics import PhysicsResult, replay


def nominal_replay(
    translation: Translation,
    robot: RobotModel,
    scene: Scene,
    frame_every: float = 0.25,
    mode: str = "dls",
    collisions: bool = True,
) -> tuple[PhysicsResult, dict[str, bool]]:
    """The plan at the scene's nominal oven pose (controller ``mode``), replayed with frames
    every ``frame_every`` s."""
    from .runner import _run_steps

    samples: list[tuple[np.ndarray, np.ndarray]] = []
    options = ExecutionOptions(mode=mode, collisions=collisions, record_every=0.01)
    reached, _, _, _ = _run_steps(translation.steps, robot, scene, options, samples)
    times = np.concatenate([t for t, _ in samples])
    q = np.concatenate([q for _, q in samples])
    return replay(robot, scene, times, q, frame_every=frame_every), reached


def physics_frames_figure(path: Path, result: PhysicsResult, scene: Scene, title: str) -> None:
    """Side view (through the oven's centre, along the horizontal direction the blade moves
    most: world x for the paper plan, y for the lever plan's) of every frame: the blade as a
    line along its handle axis, the pancake as a line along its diameter, its top side marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    oven = scene.object_pose("oven").translation
    shape = scene.objects["oven"].shape
    radius = scene.objects["pancake"].shape.radius
    frames = result.frames
    side = _side_axis(np.array([f["blade_pos"][:2] for f in frames]))
    project = np.array([[side[0], 0.0], [side[1], 0.0], [0.0, 1.0]])  # world -> (along, z)
    oven = np.array([oven @ project[:, 0], oven[2]])
    columns = 6
    rows = int(np.ceil(len(frames) / columns))
    figure, axes = plt.subplots(rows, columns, figsize=(2.2 * columns, 2.0 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.set_axis_off()
    for ax, frame in zip(axes.ravel(), frames, strict=False):
        ax.set_axis_on()
        ax.add_patch(
            plt.Rectangle(
                (oven[0] - shape.radius, oven[1] - shape.height / 2),
                2 * shape.radius,
                shape.height,
                color="0.8",
            )
        )
        for what, half, colour in (("blade", 0.05, "tab:blue"), ("pancake", radius, "tab:orange")):
            centre, rotation = frame[f"{what}_pos"], frame[f"{what}_mat"]
            along = rotation[:, 0] if what == "blade" else _in_view(rotation[:, 2], side)
            ends = np.array([centre - half * along, centre + half * along])
            ends = ends @ project
            ax.plot(ends[:, 0], ends[:, 1], color=colour, linewidth=3 if what == "pancake" else 2)
        normal = frame["pancake_mat"][:, 2]
        top = frame["pancake_pos"] + 0.02 * normal
        ax.plot(*(np.array([frame["pancake_pos"], top]) @ project).T, color="tab:red")
        ax.set_title(f"t = {float(frame['time']):.1f} s, n_z = {normal[2]:+.2f}", fontsize=7)
        ax.set_xlim(oven[0] - 0.3, oven[0] + 0.3)
        ax.set_ylim(oven[1] - 0.1, oven[1] + 0.4)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=6)
    figure.suptitle(title, fontsize=9)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _side_axis(blade_xy: np.ndarray) -> np.ndarray:
    """The unit horizontal direction [world] along which the blade's positions ``blade_xy``
    (n, 2) [m] spread most, pointing the way its largest component is positive."""
    if len(blade_xy) < 2:
        return np.array([1.0, 0.0])
    _, vectors = np.linalg.eigh(np.cov((blade_xy - blade_xy.mean(axis=0)).T))
    axis = vectors[:, -1]
    return axis if axis[np.argmax(np.abs(axis))] > 0 else -axis


def _in_view(normal: np.ndarray, side: np.ndarray) -> np.ndarray:
    """The pancake's diameter that lies in the view's plane (spanned by ``side`` and world z),
    for its ``normal`` (unit, world)."""
    across = np.cross(normal, np.array([-side[1], side[0], 0.0]))
    length = np.linalg.norm(across)
    return across / length if length > 1e-9 else np.array([side[0], side[1], 0.0])
