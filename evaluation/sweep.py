"""Mount sweep: every tool mount × the three boxes (paper, released, 0.6 m cube), one table.

Same protocol as :func:`~.runner.run_evaluation` in every cell; only the tool mount (the blade's
pose on the flange, :data:`~.scenes.MOUNTS`) and the oven box change.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
from symbolink.controller import RobotModel, Scene
from symbolink.core import Translation

from .protocol import PAPER_BOX, RELEASED_BOX, Box
from .runner import EvaluationConfig, TrialEngine, run_evaluation
from .scenes import MOUNTS

#: The issue's three boxes: the paper's text, the released script, a 0.6 m cube.
SWEEP_BOXES = {"paper": PAPER_BOX, "released": RELEASED_BOX, "cube 0.6": Box((0.6, 0.6, 0.6))}


def run_sweep(
    translation: Translation,
    robot: RobotModel,
    scene: Scene,
    config: EvaluationConfig,
    mounts: Sequence[str] = tuple(MOUNTS),
    boxes: dict[str, Box] | None = None,
    engine_for: Callable[[], TrialEngine | None] = lambda: None,
    scene_name: str = "paper",
) -> list[dict[str, object]]:
    """One row per (mount, box): totals of both controllers of 4 × trials × seeds, with CIs."""
    rows = []
    for mount_name in mounts:
        mount = MOUNTS[mount_name]
        mounted = mount.apply(robot)
        for box_name, box in (boxes or SWEEP_BOXES).items():
            evaluation = run_evaluation(
                translation,
                mounted,
                scene,
                replace(config, box=box),
                scene_name=scene_name,
                tool_mount=mount.to_wire(mounted),
                engine=engine_for(),
            )
            rows.append(
                {
                    "mount": mount_name,
                    "box": box_name,
                    "cells": 4 * len(evaluation.trials),
                    "constraint": evaluation.summary("constraint"),
                    "pose": evaluation.summary("pose"),
                }
            )
    return rows


def format_sweep(rows: Sequence[dict[str, object]]) -> str:
    header = f"{'mount':<15}{'box':<10}{'constraint-based':>22}{'pose-based':>22}"
    lines = [header]
    for row in rows:
        cells = []
        for key in ("constraint", "pose"):
            summary = row[key]
            lo, hi = summary["ci"]["total"]
            cells.append(f"{summary['total']:>4}/{row['cells']} [{100 * lo:.0f}-{100 * hi:.0f}%]")
        lines.append(f"{row['mount']:<15}{row['box']:<10}{cells[0]:>22}{cells[1]:>22}")
    return "\n".join(lines) + "\n"


def sweep_chart(path: Path, rows: Sequence[dict[str, object]], title: str) -> Path:
    """Grouped bars: total success rate per mount, one group per box, both controllers."""
    from .figures import pyplot

    plt = pyplot()
    mounts = list(dict.fromkeys(r["mount"] for r in rows))
    boxes = list(dict.fromkeys(r["box"] for r in rows))
    fig, axes = plt.subplots(1, len(boxes), figsize=(3.2 * len(boxes), 3.4), sharey=True)
    for ax, box in zip(np.atleast_1d(axes), boxes, strict=True):
        x = np.arange(len(mounts))
        for k, (key, colour) in enumerate((("constraint", "tab:blue"), ("pose", "tab:orange"))):
            by_mount = {r["mount"]: r for r in rows if r["box"] == box}
            rates = np.array(
                [100 * by_mount[m][key]["total"] / by_mount[m]["cells"] for m in mounts]
            )
            lo = np.array([100 * by_mount[m][key]["ci"]["total"][0] for m in mounts])
            hi = np.array([100 * by_mount[m][key]["ci"]["total"][1] for m in mounts])
            ax.bar(
                x + (k - 0.5) * 0.38,
                rates,
                0.38,
                yerr=np.vstack((rates - lo, hi - rates)),
                capsize=2,
                color=colour,
                label=f"{key}-based",
            )
        ax.set_xticks(x, mounts, rotation=20, fontsize=7)
        ax.set_title(f"box: {box}", fontsize=8)
        ax.set_ylim(0, 105)
    np.atleast_1d(axes)[0].set_ylabel("steps reached [%] (Wilson 95 %)")
    np.atleast_1d(axes)[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
