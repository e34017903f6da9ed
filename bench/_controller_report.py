"""The printed table, the targets and the JSON figures of ``bench/controller.py``.

The leading underscore keeps ``bench/collect.py`` from running it as a benchmark of its own.
"""

from __future__ import annotations

import numpy as np
from _timing import percentiles


def _print_targets(
    counts: dict,
    samples: int,
    ours_stats: dict,
    same: dict,
    ratios: tuple[float, float],
    pairs: int,
) -> dict:
    """The baselines' failures, the four targets (``ratios``: ours / Pink, QP / Pink medians),
    ``same`` (ours on one configuration) and the thread CPU times; those percentiles."""
    ratio, ratio_qp = ratios
    print(
        f"pink / mink found no solution at {counts['pink_failures']} / "
        f"{counts['mink_failures']} of {samples} configurations (timed too)"
    )
    print(f"ratio ours/pink (median): {ratio:.2f}   (target <= 0.35)")
    print(f"ours p99/median: {ours_stats['p99'] / ours_stats['median']:.2f}   (target <= 2)")
    print(f"ours p99.9: {ours_stats['p999']:.1f} µs   (target <= 100)")
    print(
        f"the machine's share (identical work, interleaved): p99/median "
        f"{same['p99'] / same['median']:.2f}, p99.9 {same['p999']:.1f} µs at a median of "
        f"{same['median']:.1f}"
    )
    print(f"ratio qp/pink (median): {ratio_qp:.2f}   (target <= 1.0; {pairs} pairs)")
    cpu = {name: percentiles(values) for name, values in counts["cpu"].items()}
    print(
        "thread CPU time per call (time.thread_time_ns; not the targets' figure, which is wall "
        "time): "
        + ", ".join(
            f"{name} median {c['median']:.1f} p99 {c['p99']:.1f} p99.9 {c['p999']:.1f} µs"
            for name, c in cpu.items()
        )
    )
    return cpu


def report(series: dict, counts: dict, in_band: np.ndarray, samples: int, warmup: int) -> dict:
    """Print the table and the targets of ``series`` (per series, the per-call wall times [µs]);
    the JSON line's dict."""
    ours = series["dls"]
    stats = {
        "ours (StepController.command)": percentiles(ours),
        f"  no joint in a band ({(~in_band).mean():.0%})": percentiles(ours[~in_band]),
        f"  some joint in a band ({in_band.mean():.0%})": percentiles(ours[in_band]),
        "ours, QP mode (lexicographic, daqp)": percentiles(series["qp"]),
        "ours, no collision geometry": percentiles(series["dls_free"]),
        "ours, in a row (not interleaved)": percentiles(series["dls_in_a_row"]),
        "ours, one configuration repeated": percentiles(series["dls_same_configuration"]),
        "pink update + solve_ik (daqp)": percentiles(series["pink"]),
        "pink solve_ik only": percentiles(series["pink_solve_only"]),
        "mink update + solve_ik (daqp)": percentiles(series["mink"]),
    }
    print(
        f"controller cycle, {samples} samples after {warmup} warm-up, 7-DOF LWR4+, "
        "pancake approach (3 chains)"
    )
    print(f"{'':36} {'median µs':>10} {'p99 µs':>10} {'p99.9 µs':>10}")
    for name, figures in stats.items():
        print(f"{name:36} {figures['median']:10.1f} {figures['p99']:10.1f} {figures['p999']:10.1f}")
    ours_stats, pink_stats = (
        stats["ours (StepController.command)"],
        stats["pink update + solve_ik (daqp)"],
    )
    qp_stats = stats["ours, QP mode (lexicographic, daqp)"]
    ratio = ours_stats["median"] / pink_stats["median"]
    ratio_qp = qp_stats["median"] / pink_stats["median"]
    pairs = counts["collision_pairs"]
    same = stats["ours, one configuration repeated"]
    cpu = _print_targets(counts, samples, ours_stats, same, (ratio, ratio_qp), pairs)
    return {
        "name": "controller",
        "ours_us": ours_stats,
        "pink_us": pink_stats,
        "pink_solve_only_us": stats["pink solve_ik only"],
        "qp_us": qp_stats,
        "ours_no_collisions_us": stats["ours, no collision geometry"],
        "ours_in_a_row_us": stats["ours, in a row (not interleaved)"],
        "ours_same_configuration_us": stats["ours, one configuration repeated"],
        "mink_us": stats["mink update + solve_ik (daqp)"],
        "collision_pairs": pairs,
        "ratio_qp_pink": round(ratio_qp, 3),
        "ratio_median": round(ratio, 3),
        "pink_failures": counts["pink_failures"],
        "mink_failures": counts["mink_failures"],
        "joint_limit_band_fraction": round(float(in_band.mean()), 3),
        "baseline": "pink+daqp",
        # per-call CPU time of the calling thread (time.thread_time_ns) next to the wall times
        # above: it leaves out the time the thread was preempted; the targets are on wall time
        "cpu_us": {
            "ours": cpu["dls"],
            "qp": cpu["qp"],
            "ours_no_collisions": cpu["dls_free"],
            "pink": cpu["pink"],
            "mink": cpu["mink"],
        },
    }
