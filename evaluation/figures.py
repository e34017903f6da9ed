"""The paper's figures 3 and 4, drawn from the controller's own functions, and the result chart.

Matplotlib runs headless (Agg); every function writes one PNG and returns its path.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from symbolink.controller.joint_limits import joint_limit_velocity
from symbolink.controller.range_control import range_velocity, range_weight

from .protocol import EvaluationError


def pyplot():
    """matplotlib's pyplot on the Agg back end; :class:`EvaluationError` saying how to install it
    where matplotlib (an optional dependency) is missing."""
    try:
        import matplotlib
    except ImportError:
        raise EvaluationError(
            "drawing figures needs matplotlib, an optional dependency of symbolink: "
            "pip install 'symbolink[plots]'"
        ) from None

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def range_controller_figure(
    path: Path, lo: float = -0.5, hi: float = 0.5, margin: float = 0.15, gain: float = 1.0
) -> Path:
    """Figure 3: desired velocity ẏ (Eq. 2a) and weight w (Eq. 2b) over y, range [lo, hi]."""
    plt = pyplot()
    y = np.linspace(lo - 0.6, hi + 0.6, 801)
    n = y.size
    v = range_velocity(y, np.full(n, lo), np.full(n, hi), margin, gain)
    w = range_weight(y, np.full(n, lo), np.full(n, hi), margin)
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(y, v, label="desired velocity $\\dot y_p$ (Eq. 2a), $K_p = 1$ 1/s")
    ax.plot(y, w, label="weight $w$ (Eq. 2b)")
    ax.axvspan(lo, hi, color="tab:green", alpha=0.12, label="allowed range")
    ax.axvspan(lo + margin, hi - margin, color="tab:green", alpha=0.18, label="dead zone")
    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.set_xlabel("task value y")
    ax.set_title(f"Range controller: range [{lo}, {hi}], margin m = {margin}")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def joint_limit_figure(
    path: Path,
    q_lower: float = -2.97,
    q_upper: float = 2.97,
    distance: float = 0.35,
    max_velocity: float = 0.5,
) -> Path:
    """Figure 4: joint-limit avoidance velocity q̇_a (Eq. 4) over q [rad]."""
    plt = pyplot()
    q = np.linspace(q_lower, q_upper, 1201)
    v = joint_limit_velocity(
        q, np.full(q.size, q_lower), np.full(q.size, q_upper), distance, max_velocity
    )
    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    ax.plot(q, v)
    for edge in (q_lower + distance, q_upper - distance):
        ax.axvline(edge, color="grey", linestyle=":", linewidth=0.8)
    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.set_xlabel("joint position q [rad]")
    ax.set_ylabel("$\\dot q_a$ [rad/s]")
    ax.set_title(f"Joint-limit avoidance: d = {distance:.3g} rad, h = {max_velocity:.3g} rad/s")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def results_chart(
    path: Path,
    results: Mapping[str, Mapping[str, int]],
    paper: Mapping[str, Mapping[str, int]],
    trials: int,
    steps: tuple[str, ...],
    title: str = "Workspace evaluation (Table I)",
    intervals: Mapping[str, Mapping[str, Sequence[float]]] | None = None,
) -> Path:
    """Bar chart: success rate per step for both controllers (ours of ``trials``, with Wilson
    95 % intervals when given), beside the paper's Table I (of 30)."""
    plt = pyplot()
    series = [
        ("constraint-based (ours)", "constraint", results["constraint"], trials, "tab:blue", None),
        ("constraint-based (paper)", None, paper["constraint"], 30, "tab:blue", "//"),
        ("pose-based (ours)", "pose", results["pose"], trials, "tab:orange", None),
        ("pose-based (paper)", None, paper["pose"], 30, "tab:orange", "//"),
    ]
    x = np.arange(len(steps))
    width = 0.2
    fig, ax = plt.subplots(figsize=(7.0, 4.0))
    for k, (label, key, counts, n, color, hatch) in enumerate(series):
        heights = np.array([100.0 * counts[s] / n for s in steps])
        errors = None
        if key is not None and intervals is not None:
            lo = np.array([100.0 * intervals[key][s][0] for s in steps])
            hi = np.array([100.0 * intervals[key][s][1] for s in steps])
            errors = np.vstack((heights - lo, hi - heights))
        ax.bar(
            x + (k - 1.5) * width,
            heights,
            width,
            yerr=errors,
            capsize=2,
            label=label,
            color=color,
            alpha=0.45 if hatch else 0.9,
            hatch=hatch,
            edgecolor="black",
            linewidth=0.4,
        )
    ax.set_xticks(x, steps)
    ax.set_ylabel(f"success rate [%] (ours of {trials}, paper of 30)")
    ax.set_ylim(0, 105)
    ax.set_title(title, fontsize=8)
    ax.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.1), frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def trajectory_figure(path: Path, translation, report) -> Path:
    """Every weighted axis of every step over time, with its allowed band (``symbolink run``).

    One row per step, one panel per weighted chain axis; needs a report recorded with
    ``ExecutionOptions(record_every=...)``.
    """
    from symbolink.core import LINEAR_AXES

    plt = pyplot()
    panels = []
    for step_set, step in zip(translation.steps, report.steps, strict=False):
        if step.trajectory is None:
            continue
        rows = []
        for k, chain in enumerate(step_set.chains):
            if k >= len(step.trajectory.values):
                break
            for i, axis in enumerate(chain.axes):
                if chain.weights[i]:
                    rows.append((chain, k, i, axis))
        panels.append((step, rows))
    if not panels:
        raise ValueError("the report has no recorded trajectory")
    columns = max(1, max(len(rows) for _, rows in panels))
    fig, axes = plt.subplots(
        len(panels), columns, figsize=(2.6 * columns, 2.0 * len(panels)), squeeze=False
    )
    for r, (step, rows) in enumerate(panels):
        t = step.trajectory.times
        for c in range(columns):
            ax = axes[r][c]
            if c >= len(rows):
                ax.axis("off")
                continue
            chain, k, i, axis = rows[c]
            values = step.trajectory.values[k][:, i]
            rng = chain.position_range(i)
            lo = rng.lo if np.isfinite(rng.lo) else min(values.min(), rng.hi) - 0.1
            hi = rng.hi if np.isfinite(rng.hi) else max(values.max(), rng.lo) + 0.1
            ax.axhspan(lo, hi, color="tab:green", alpha=0.2)
            ax.plot(t, values, color="tab:blue", linewidth=1.0)
            unit = "m" if axis in LINEAR_AXES else "rad"
            ax.set_title(f"{step.name}: {chain.object} {axis} [{unit}]", fontsize=7)
            ax.tick_params(labelsize=6)
            if r == len(panels) - 1:
                ax.set_xlabel("t [s]", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _draw_cylinder(ax, centre: np.ndarray, radius: float, height: float, color: str) -> None:
    theta = np.linspace(0, 2 * np.pi, 48)
    for z in (centre[2] - height / 2, centre[2] + height / 2):
        ax.plot(
            centre[0] + radius * np.cos(theta), centre[1] + radius * np.sin(theta), z, color=color
        )
    for t in theta[::8]:
        x, y = centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)
        ax.plot(
            [x, x], [y, y], [centre[2] - height / 2, centre[2] + height / 2], color=color, lw=0.5
        )


def _draw_spatula(ax, instance, color: str, alpha: float) -> None:
    """The blade as a 0.10 × 0.08 m rectangle in the tool's x-y plane, the handle behind it."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    r, p = instance.rotation, instance.position
    corners = [
        p + r @ np.array([x, y, 0.0])
        for x, y in ((-0.05, -0.04), (0.05, -0.04), (0.05, 0.04), (-0.05, 0.04))
    ]
    ax.add_collection3d(
        Poly3DCollection([corners], facecolor=color, edgecolor="black", linewidths=0.3, alpha=alpha)
    )
    handle = np.array([p + r @ np.array([-0.05, 0, 0]), p + r @ np.array([-0.30, 0, 0])])
    ax.plot(handle[:, 0], handle[:, 1], handle[:, 2], color=color, alpha=alpha, lw=1.0)


def instances_figure(path: Path, scene, groups, title: str) -> Path:
    """Draw instance groups around the scene's round objects.

    ``groups``: sequence of ``(label, instances, color)``; unreachable instances are drawn
    hatched-light (alpha 0.25), reachable ones solid.
    """
    plt = pyplot()
    fig = plt.figure(figsize=(6.4, 5.6))
    ax = fig.add_subplot(projection="3d")
    for name, obj in scene.objects.items():
        shape = getattr(obj, "shape", None)
        if shape is None or shape.kind != "cylinder":
            continue
        centre = scene.object_pose(name).translation
        _draw_cylinder(
            ax, centre, shape.radius, shape.height, "dimgrey" if name == "oven" else "peru"
        )
    points = []
    for label, instances, color in groups:
        reached = sum(1 for i in instances if i.reachable)
        ax.plot(
            [], [], color=color, lw=6, label=f"{label}: {len(instances)} poses, {reached} reachable"
        )
        for instance in instances:
            _draw_spatula(ax, instance, color, 0.9 if instance.reachable in (True, None) else 0.25)
            points.append(instance.position)
    if points:
        pts = np.array(points)
        mid = pts.mean(axis=0)
        span = max(0.35, float(np.ptp(pts, axis=0).max()) / 2 + 0.15)
        ax.set_xlim(mid[0] - span, mid[0] + span)
        ax.set_ylim(mid[1] - span, mid[1] + span)
        ax.set_zlim(mid[2] - span, mid[2] + span)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
