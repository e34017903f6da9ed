"""Table I as text: ours beside the paper's, in the paper's layout."""

from __future__ import annotations

from .protocol import PAPER_RESULTS, PAPER_TRIALS
from .runner import Evaluation


def format_table(evaluation: Evaluation) -> str:
    steps = evaluation.steps
    config = evaluation.config
    size = " x ".join(f"{v:g}" for v in config.box.size)
    offset = ", ".join(f"{v:g}" for v in config.box.offset)
    header = f"{'':<26}" + "".join(f"{s:>10}" for s in steps) + f"{'total':>10}"
    rows = [
        ("constraint-based (ours)", evaluation.counts("constraint")),
        ("pose-based (ours)", evaluation.counts("pose")),
        ("constraint-based (paper)", PAPER_RESULTS["constraint"]),
        ("pose-based (paper)", PAPER_RESULTS["pose"]),
    ]
    lines = [
        f"Workspace evaluation: {config.trials} trials (paper: {PAPER_TRIALS}), seed "
        f"{config.seed}, oven box {size} m, offset ({offset}) m",
        header,
    ]
    for label, counts in rows:
        lines.append(
            f"{label:<26}" + "".join(f"{counts[s]:>10}" for s in steps) + f"{counts['total']:>10}"
        )
    return "\n".join(lines) + "\n"
