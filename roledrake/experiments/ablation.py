"""The paper's method, ablated: the table of docs/guide/allocators.md from a
bench's output (``scripts/ablation_table.py``).

Each variant of :data:`~roledrake.experiments.bench.PAPER_ABLATION` adds
one change to the row before it (the first is the literal ``q_learning``).
Per row: the mean OES with its 95 % BCa bootstrap interval and the geometric-mean
ratio to the best fixed role, both read from ``leaderboard.csv``, and the
ratio to the previous row, paired per held-out unit (operator, seed: the
mean OES of its installations) from ``runs.csv``
(:func:`roledrake.experiments.stats.ratio_ci`).
"""

from __future__ import annotations

import csv
import io
import math
from collections import defaultdict
from typing import Dict, List, Sequence, Tuple

from roledrake.experiments.bench import PAPER_ABLATION
from roledrake.experiments.stats import ratio_ci

# The rows, in order: the literal learner, then each cumulative variant.
ROWS = ("q_learning", *(name for name, _ in PAPER_ABLATION))
# What each row adds to the one before it.
CHANGES = {
    "q_learning": "the literal learner (`admittance.role_transition: step`)",
    "q_learning + smooth": "alpha_1 low-pass filtered, tau = 0.5 s",
    "q_learning + smooth + 1 s horizon":
        "`learning.discount` 0.99 per 10 ms period (1 s horizon)",
    "q_learning + smooth + 1 s horizon + delta":
        "`learning.action_form: delta`",
}
BEGIN = "<!-- ablation table: begin (scripts/ablation_table.py) -->"
END = "<!-- ablation table: end -->"
Unit = Tuple[str, str]   # (operator, seed)


def unit_oes(runs_text: str) -> Dict[str, Dict[Unit, float]]:
    """allocator -> (operator, seed) -> mean OES of its installations,
    from the text of a bench's runs.csv."""
    values: Dict[str, Dict[Unit, List[float]]] = defaultdict(
        lambda: defaultdict(list))
    for row in csv.DictReader(io.StringIO(runs_text)):
        values[row["allocator"]][(row["operator"], row["seed"])].append(
            float(row["oes"]))
    return {name: {unit: sum(oes) / len(oes) for unit, oes in units.items()}
            for name, units in values.items()}


def board_estimates(leaderboard_text: str
                    ) -> Dict[str, Dict[str, Tuple[float, float, float]]]:
    """allocator -> quantity -> (mean, ci_low, ci_high), from the text of
    a bench's leaderboard.csv."""
    found: Dict[str, Dict[str, Tuple[float, float, float]]] = defaultdict(
        dict)
    for row in csv.DictReader(io.StringIO(leaderboard_text)):
        found[row["allocator"]][row["quantity"]] = (
            float(row["mean"]), float(row["ci_low"]), float(row["ci_high"]))
    return dict(found)


def best_fixed(board: Dict[str, Dict[str, Tuple[float, float, float]]]
               ) -> str:
    """The fixed role the board's ratios divide by (its ratio is 1)."""
    for name, quantities in board.items():
        if (name.startswith("fixed ")
                and quantities.get("ratio_to_best_fixed") == (1.0, 1.0, 1.0)):
            return name
    raise ValueError("leaderboard.csv: no fixed role with "
                     "ratio_to_best_fixed 1 (not a bench's board?)")


def _interval(estimate: Tuple[float, float, float]) -> str:
    mean, low, high = estimate
    if not (math.isfinite(low) and math.isfinite(high)):
        return f"{mean:.2f}"
    return f"{mean:.2f} [{low:.2f}, {high:.2f}]"


def ablation_table(runs_text: str, leaderboard_text: str,
                   rows: Sequence[str] = ROWS) -> str:
    """The markdown table (with the line above it naming the reference);
    a row missing from the board is refused (ValueError)."""
    board = board_estimates(leaderboard_text)
    units = unit_oes(runs_text)
    missing = [name for name in rows if name not in board or name not in
               units]
    if missing:
        raise ValueError(f"not on this bench's board: {missing} (run the "
                         f"default preset)")
    reference = best_fixed(board)
    n = len(units[rows[0]])
    lines = [
        f"OES is dimensionless; intervals are 95 %; {n} held-out units "
        f"(operator, seed); the best fixed role, chosen on training "
        f"units, is {reference}.",
        "",
        "| variant | adds | OES | OES / best fixed | OES / previous row |",
        "|---|---|---|---|---|",
    ]
    previous = None
    for name in rows:
        if previous is None:
            step = "-"
        else:
            shared = sorted(set(units[name]) & set(units[previous]))
            ratio = ratio_ci([units[name][unit] for unit in shared],
                             [units[previous][unit] for unit in shared])
            step = _interval((ratio.mean, ratio.low, ratio.high))
        lines.append(f"| {name} | {CHANGES.get(name, '')} | "
                     f"{_interval(board[name]['oes'])} | "
                     f"{_interval(board[name]['ratio_to_best_fixed'])} | "
                     f"{step} |")
        previous = name
    return "\n".join(lines) + "\n"


def replace_section(document: str, table: str) -> str:
    """``document`` with the text between :data:`BEGIN` and :data:`END`
    replaced by ``table``; ValueError if the markers are missing."""
    start, end = document.find(BEGIN), document.find(END)
    if start < 0 or end < start:
        raise ValueError(f"the markers {BEGIN!r} ... {END!r} are missing")
    return (document[:start + len(BEGIN)] + "\n" + table
            + document[end:])
