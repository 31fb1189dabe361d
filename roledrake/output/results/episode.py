"""The figures of one episode and of a run, and the summary of a run
(:class:`EpisodeResult`, the unit-carrying column names, the first-to-last
comparison)."""

from __future__ import annotations

import dataclasses
import math
from typing import Dict, List, Optional, Sequence

import numpy as np

from roledrake.config import Scenario


@dataclasses.dataclass
class EpisodeResult:
    """Figures of one installation and its time series (sampled at 100 Hz).

    ``thf_integral`` is THF, the time integral of |f_h| (N s), and
    ``tjerk_integral`` TJerk, the integral of |jerk| (m/s^2); ``thf`` and
    ``tjerk`` are the paper-literal sums of |f_h| and |jerk| over the
    episode's ``ticks`` control ticks (the sum form of ``metrics.form``),
    which grow as the tick shrinks and so carry no unit. OES is Eq. 5
    with the scenario's scales, of the form ``metrics.form`` names; the
    files name each figure with its unit (:data:`COLUMN_OF`).
    ``completion_time`` (s) is when the panel first arrived within the
    target tolerance (the tick after), NaN when the episode did not end
    at the target (``reached``: settled there, or stayed
    ``task.max_dwell`` after arriving) within the time limit;
    ``overshoot`` (m) is the furthest the panel went past the target
    along the opening's axis, ``time_outside`` (s) its time outside the
    allowed region and ``settling_time`` (s) the time from its first
    arrival to the start of the stay within the tolerance that settled
    it (NaN when it did not settle);
    ``max_tracking_error`` (m) is the largest distance between the panel
    and the admittance command over the 100 Hz samples.

    ``status`` says how the episode ended: "reached", "time limit",
    "non-finite: <system>.<input port> ..." or "diverged: ..." (and
    "unsafe: ..." / "invalid: ..." for a role or state index out of range).

    ``series`` holds ``time`` (s), ``alpha``, ``f_h`` (N), ``position`` (m),
    ``desired_position`` (m) and ``jerk`` (m/s^3), one row per sample.

    ``oscillation_index`` is the share of the force's power in 2-10 Hz,
    pooled over 1 s windows of the 100 Hz force series
    (:mod:`roledrake.oscillation`); NaN for an episode shorter than 1 s.
    """

    episode: int
    thf: float
    tjerk: float
    oes: float
    completion_time: float
    reached: bool
    violations: int
    mean_alpha: float
    ticks: int
    max_tracking_error: float
    status: str
    thf_integral: float
    tjerk_integral: float
    overshoot: float
    time_outside: float
    settling_time: float
    series: Dict[str, np.ndarray] = dataclasses.field(repr=False)
    oscillation_index: float = math.nan

    def summary(self) -> Dict[str, float]:
        """The per-episode figures without the time series."""
        return {field.name: getattr(self, field.name)
                for field in dataclasses.fields(self)
                if field.name != "series"}


@dataclasses.dataclass
class RunResult:
    """What one run returns: per-episode figures, the final Q-table, and
    the time series of the last ``keep_series`` episodes (see
    :class:`EpisodeResult`); ``wall_time`` (s) is the only field that
    depends on the machine.

    ``learning_log``, only when the run was asked for it, holds per
    episode ``signals`` (learning steps x 4: the fuzzy features at every
    learning step, the diagram's ``signals`` log) and ``alpha`` (the
    episode's 100 Hz alpha_1 series, the same instants); else None.
    """

    episodes: List[Dict[str, float]]
    q_table: np.ndarray
    series: List[Dict[str, np.ndarray]]
    wall_time: float
    learning_log: Optional[List[Dict[str, np.ndarray]]] = None

    @property
    def installations(self) -> int:
        """Episodes run."""
        return len(self.episodes)


# The name in the files (episodes.csv, summary.json, evaluation.csv, the
# bench's tables) of each EpisodeResult figure: the unit at the end of the
# name (N_s for N s, m_s2 for m/s^2, s, m, N); the paper-literal sums over
# control ticks are *_tick_sum, with no unit; the rest are pure numbers.
COLUMN_OF = {"episode": "episode", "thf_integral": "thf_N_s",
             "tjerk_integral": "tjerk_m_s2", "oes": "oes",
             "completion_time": "completion_time_s", "reached": "reached",
             "violations": "violations", "mean_alpha": "mean_alpha",
             "ticks": "ticks", "max_tracking_error": "max_tracking_error_m",
             "status": "status", "oscillation_index": "oscillation_index",
             "thf": "thf_tick_sum", "tjerk": "tjerk_tick_sum",
             "peak_force": "peak_force_N", "overshoot": "overshoot_m",
             "time_outside": "time_outside_s",
             "settling_time": "settling_time_s"}
# EpisodeResult fields in the order of the columns of episodes.csv.
EPISODE_FIELDS = ("episode", "thf_integral", "tjerk_integral", "oes",
                  "overshoot", "time_outside", "settling_time",
                  "completion_time", "reached", "violations", "mean_alpha",
                  "ticks", "max_tracking_error", "status",
                  "oscillation_index", "thf", "tjerk")
EPISODE_COLUMNS = tuple(COLUMN_OF[name] for name in EPISODE_FIELDS)
# The figures the summary compares between the first and last windows.
SUMMARY_FIELDS = ("oes", "thf_integral", "tjerk_integral", "completion_time",
                  "overshoot", "mean_alpha")


def column(field: str) -> str:
    """The name in the files of the figure ``field`` (itself when it has
    none in :data:`COLUMN_OF`)."""
    return COLUMN_OF.get(field, field)


def comparison_window(episodes: int, window: int = 5) -> int:
    """Episodes in each of the first and last windows compared: ``window``,
    shrunk to half the run (at least 1) when the run is shorter than two
    windows."""
    return max(1, min(window, episodes // 2))


def learning_summary(results: Sequence[EpisodeResult],
                     window: int = 5) -> Dict[str, object]:
    """Did OES fall from the first ``window`` episodes to the last?

    Gives the mean OES, THF (N s), TJerk (m/s^2), completion time (s,
    reached episodes only) and mean alpha_1 over the first and the last
    ``window`` episodes, keyed by their names in the files
    (``thf_N_s_first_mean``, ...); with fewer than 2 * window episodes the
    window shrinks to half the run.
    """
    window = comparison_window(len(results), window)
    summary: Dict[str, object] = {"episodes": len(results), "window": window}
    for field in SUMMARY_FIELDS:
        values = np.array([getattr(r, field) for r in results], dtype=float)
        summary[f"{column(field)}_first_mean"] = _nanmean(values[:window])
        summary[f"{column(field)}_last_mean"] = _nanmean(values[-window:])
    first, last = summary["oes_first_mean"], summary["oes_last_mean"]
    summary["oes_change_percent"] = (100.0 * (last - first) / first
                                     if first else math.nan)
    summary["oes_fell"] = bool(last < first)
    summary["reached"] = int(sum(r.reached for r in results))
    summary["violations_total"] = int(sum(r.violations for r in results))
    summary["max_tracking_error_m"] = float(max(
        r.max_tracking_error for r in results))
    return summary


def _nanmean(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(finite.mean()) if finite.size else math.nan


def run_summary(scenario: Scenario, results: Sequence[EpisodeResult],
                partial: bool = False) -> Dict[str, object]:
    """:func:`learning_summary` with whether the run was interrupted
    (``partial``) and the episodes it planned."""
    return {**learning_summary(results), "partial": partial,
            "episodes_planned": scenario.episodes}


def summary_lines(summary: Dict[str, object]) -> List[str]:
    """The summary as the lines ``roledrake run`` and ``show`` print
    (missing figures, null in the JSON, as "n/a")."""
    def number(value, spec: str) -> str:
        if value is None or (isinstance(value, float)
                             and not math.isfinite(value)):
            return "n/a"
        return format(value, spec)

    total, window = summary["episodes"], summary["window"]
    verdict = "fell" if summary["oes_fell"] else "did not fall"
    lines = [
        f"OES {verdict}: mean {number(summary['oes_first_mean'], '.1f')} "
        f"over episodes 1-{window} -> "
        f"{number(summary['oes_last_mean'], '.1f')} over episodes "
        f"{total - window + 1}-{total} "
        f"({number(summary['oes_change_percent'], '+.1f')} %); "
        f"{summary['reached']}/{total} reached the target, "
        f"{summary['violations_total']} boundary violations",
        "  first -> last episodes: " + ", ".join(
            f"{label} {number(summary[f'{name}_first_mean'], fmt)} -> "
            f"{number(summary[f'{name}_last_mean'], fmt)}"
            for name, label, fmt in (
                ("thf_N_s", "THF (N s)", ".1f"),
                ("tjerk_m_s2", "TJerk (m/s^2)", ".1f"),
                ("completion_time_s", "time (s)", ".2f"),
                ("overshoot_m", "overshoot (m)", ".3f"),
                ("mean_alpha", "mean alpha", ".2f")))]
    if summary.get("partial"):
        lines.append(f"  PARTIAL: interrupted after {total} of "
                     f"{summary.get('episodes_planned', '?')} episodes")
    return lines
