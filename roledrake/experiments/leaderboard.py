"""The leaderboard of a bench (docs/guide/bench.md): per allocator, each
quantity's mean with a 95 % bootstrap interval over (held-out operator,
seed) units, and the paired OES ratios, on a log scale, to the best fixed
role (chosen on training units), to the best fixed role in hindsight and
to the oracle phase schedule; the tidy CSVs; the headline, its family of
comparisons Holm-corrected."""

from __future__ import annotations

import csv
import dataclasses
import io
import math
from typing import Dict, List, Sequence, Tuple

import numpy as np

from roledrake.experiments.bench import ORACLE, BenchRun
from roledrake.output.results import column
from roledrake.experiments.stats import Estimate, bootstrap_ci, holm, ratio_ci

# Columns of the board, from the episodes' figures: (field, label); THF
# and TJerk are the time integrals. The CSVs name each by its unit-carrying
# name (roledrake.output.results.column: thf_N_s, ...).
METRICS = (("oes", "OES"), ("thf_integral", "THF (N s)"),
           ("tjerk_integral", "TJerk (m/s^2)"),
           ("overshoot", "overshoot (m)"), ("time_outside", "time outside (s)"),
           ("settling_time", "settling time (s)"),
           ("completion_time", "time (s)"), ("violations", "violations"),
           ("oscillation_index", "oscillation index"),
           ("peak_force", "peak force (N)"))
RATIOS = (("ratio_to_best_fixed", "OES / best fixed"),
          ("ratio_to_hindsight_fixed", "OES / best fixed in hindsight"),
          ("ratio_to_oracle", "OES / oracle"))
# Family-wise level of the headline's comparisons.
ALPHA = 0.05
Unit = Tuple[str, int]   # (operator name, seed)


def runs_csv(runs: Sequence[BenchRun]) -> str:
    """Tidy: one row per scored run and episode (1-based), with the
    operator's stratum, draw and sampled parameters."""
    fields = list(runs[0].operator.values) if runs else []
    stream = io.StringIO()
    writer = csv.writer(stream)
    writer.writerow(("allocator", "operator", "stratum", "draw", "seed",
                     "episode", *(column(name) for name, _ in METRICS),
                     "reached",
                     "status", *(f"operator.{name}" for name in fields)))
    for run in runs:
        for number, episode in enumerate(run.episodes, 1):
            writer.writerow([
                run.allocator, run.operator.name, run.operator.stratum,
                run.operator.draw, run.seed, number,
                *(repr(float(episode[name])) for name, _ in METRICS),
                int(episode["reached"]), episode["status"],
                *(repr(run.operator.values[name]) for name in fields)])
    return stream.getvalue()


def unit_means(runs: Sequence[BenchRun], name: str
               ) -> Dict[str, Dict[Unit, float]]:
    """allocator -> unit -> mean of ``name`` over the unit's finite
    episodes (NaN if none: e.g. no installation reached the target)."""
    means: Dict[str, Dict[Unit, float]] = {}
    for run in runs:
        values = np.array([e[name] for e in run.episodes], dtype=float)
        finite = values[np.isfinite(values)]
        means.setdefault(run.allocator, {})[(run.operator.name, run.seed)] = (
            float(finite.mean()) if finite.size else float("nan"))
    return means


@dataclasses.dataclass
class Leaderboard:
    """Per allocator, each quantity of :data:`METRICS` as a mean with its
    95 % BCa bootstrap CI over units, and each of :data:`RATIOS` as the
    geometric mean of the paired per-unit OES ratios with the 95 % t
    interval of their logarithms, back-transformed.

    Attributes:
        best_fixed: the fixed entry chosen on training units (the
            reference of ``ratio_to_best_fixed``).
        hindsight_fixed: the fixed entry of the lowest mean OES on the
            scored units themselves (``ratio_to_hindsight_fixed``).
        estimates: allocator -> quantity -> estimate.
        strata: allocator -> stratum -> ratio to the best fixed role.
        holm_p: contender -> Holm-adjusted p value of its ratio to the
            best fixed role (the family: every contender on the board).
    """

    best_fixed: str
    hindsight_fixed: str
    estimates: Dict[str, Dict[str, Estimate]]
    strata: Dict[str, Dict[str, Estimate]]
    holm_p: Dict[str, float]

    def reference(self, ratio: str) -> str:
        """The entry a quantity of :data:`RATIOS` divides by."""
        return {"ratio_to_best_fixed": self.best_fixed,
                "ratio_to_hindsight_fixed": self.hindsight_fixed,
                "ratio_to_oracle": ORACLE}[ratio]

    def order(self) -> List[str]:
        """Allocators by mean OES, best first."""
        return sorted(self.estimates,
                      key=lambda name: self.estimates[name]["oes"].mean)

    def contenders(self) -> List[str]:
        """The allocators proper: neither a fixed role nor the oracle
        (which is told the phase)."""
        return [name for name in self.order()
                if not name.startswith("fixed ") and name != ORACLE]

    def _significant(self, name: str) -> bool:
        return bool(self.holm_p.get(name, math.nan) < ALPHA)

    def winners(self) -> List[str]:
        """Contenders with a ratio to the best fixed role below 1 that
        holds at family-wise level 5 % (Holm): their 95 % CI lies wholly
        below 1, and stays so after the correction."""
        return [name for name in self.contenders()
                if self.estimates[name]["ratio_to_best_fixed"].mean < 1.0
                and self._significant(name)]

    def losers(self) -> List[str]:
        """Contenders worse than the best fixed role, likewise."""
        return [name for name in self.contenders()
                if self.estimates[name]["ratio_to_best_fixed"].mean > 1.0
                and self._significant(name)]


def leaderboard(runs: Sequence[BenchRun], best_fixed: str) -> Leaderboard:
    """The board of ``runs`` (which must hold the fixed entry
    ``best_fixed``, chosen on training units, and the oracle)."""
    per_metric = {name: unit_means(runs, name) for name, _ in METRICS}
    oes = per_metric["oes"]
    if best_fixed not in oes:
        raise ValueError(f"best_fixed: {best_fixed!r} is not on the board")
    fixed = [name for name in oes if name.startswith("fixed ")]
    hindsight = min(fixed,
                    key=lambda name: np.nanmean(list(oes[name].values())))
    references = {"ratio_to_best_fixed": best_fixed,
                  "ratio_to_hindsight_fixed": hindsight,
                  "ratio_to_oracle": ORACLE}
    strata = {run.operator.name: run.operator.stratum for run in runs}
    estimates, by_stratum = {}, {}
    for name in oes:
        units = sorted(oes[name])
        estimates[name] = {metric: bootstrap_ci([per_metric[metric][name][unit]
                                                 for unit in units])
                           for metric, _ in METRICS}
        for ratio, reference in references.items():
            estimates[name][ratio] = ratio_ci(
                [oes[name][unit] for unit in units],
                [oes[reference][unit] for unit in units])
        by_stratum[name] = {
            stratum: ratio_ci(*zip(*[(oes[name][unit], oes[best_fixed][unit])
                                     for unit in units
                                     if strata[unit[0]] == stratum]))
            for stratum in dict.fromkeys(strata.values())}
    board = Leaderboard(best_fixed, hindsight, estimates, by_stratum, {})
    contenders = board.contenders()
    adjusted = holm([estimates[name]["ratio_to_best_fixed"].p_value
                     for name in contenders])
    board.holm_p.update(zip(contenders, (float(p) for p in adjusted)))
    return board


def leaderboard_csv(board: Leaderboard) -> str:
    """Tidy: one row per allocator and quantity (by its unit-carrying
    name, :func:`roledrake.output.results.column`), mean, CI and n."""
    stream = io.StringIO()
    writer = csv.writer(stream)
    writer.writerow(("allocator", "quantity", "mean", "ci_low", "ci_high",
                     "n"))
    for name in board.order():
        for quantity, estimate in board.estimates[name].items():
            writer.writerow([name, column(quantity), repr(estimate.mean),
                             repr(estimate.low), repr(estimate.high),
                             estimate.n])
    return stream.getvalue()


def _p_text(p: float) -> str:
    return "" if not math.isfinite(p) else (f"{p:.2g}" if p >= 1e-3
                                            else "<0.001")


def headline(board: Leaderboard) -> str:
    """Does any allocator beat the best fixed role (chosen on training
    units) on held-out operators, its OES ratio below 1 at family-wise
    level 5 % over every contender (Holm)? And the room to win: the
    oracle's ratio."""
    ratio = {name: board.estimates[name]["ratio_to_best_fixed"]
             for name in board.contenders()}
    listed = "; ".join(f"{name} {ratio[name].text()}" for name in ratio)
    winners = board.winners()
    family = (f"Holm-corrected over the {len(ratio)} allocators at "
              f"family-wise level 5 %")
    if winners:
        verdict = (f"Yes: {', '.join(winners)} beat"
                   f"{'s' * (len(winners) == 1)} the best fixed role "
                   f"({board.best_fixed}, chosen on training units) on "
                   f"held-out operators, the OES ratio below 1 ({family}).")
    else:
        verdict = (f"No: no allocator beats the best fixed role "
                   f"({board.best_fixed}, chosen on training units) on "
                   f"held-out operators with an OES ratio below 1 "
                   f"({family}).")
    losers = board.losers()
    worse = (f" Worse than it: {', '.join(losers)}." if losers else "")
    oracle = board.estimates[ORACLE]["ratio_to_best_fixed"]
    room = ("room to win" if oracle.below(1.0) else
            "no room shown" if not oracle.above(1.0) else "oracle worse")
    return (f"{verdict}{worse} OES / best fixed (geometric mean [95 % CI]): "
            f"{listed}. Room to win: the oracle schedule (told the phase) "
            f"/ best fixed {oracle.text()} over {oracle.n} held-out units "
            f"({room}).")


def leaderboard_markdown(board: Leaderboard, oracle_label: str) -> str:
    """The board as a markdown table, best mean OES first, the ratio by
    stratum, and the headline."""
    columns = [("oes", "OES"), RATIOS[0]]
    after = [*RATIOS[1:], *METRICS[1:]]
    header = ([label for _, label in columns] + ["Holm p"]
              + [label for _, label in after])
    lines = ["| allocator | " + " | ".join(header) + " |",
             "|" + "---|" * (len(header) + 1)]
    for name in board.order():
        row = board.estimates[name]
        label = oracle_label if name == ORACLE else name
        cells = ([row[quantity].text() for quantity, _ in columns]
                 + [_p_text(board.holm_p.get(name, math.nan))]
                 + [row[quantity].text() for quantity, _ in after])
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    strata = list(next(iter(board.strata.values())))
    lines += ["", f"OES / best fixed role ({board.best_fixed}) by stratum "
              f"(geometric mean [95 % CI] over its units):", "",
              "| allocator | " + " | ".join(strata) + " |",
              "|" + "---|" * (len(strata) + 1)]
    for name in board.order():
        label = oracle_label if name == ORACLE else name
        lines.append(f"| {label} | " + " | ".join(
            board.strata[name][stratum].text() for stratum in strata)
            + " |")
    return "\n".join(lines) + "\n\n**Headline.** " + headline(board) + "\n"
