"""The paper's six claims (Liu et al. 2023, Sec. 5) as numbers with
confidence intervals and a verdict computed by the rule each one prints,
and the tables that collect them."""

from __future__ import annotations

import dataclasses
import math
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from roledrake.config import AllocatorKind
from roledrake.experiments.analysis import (curves, episode_values,
                                            equal_weight_oes,
                                            mean_series, phase_means,
                                            window_mean, window_text,
                                            windows)
from roledrake.experiments.oracle import OracleResult, schedule_text
from roledrake.experiments.plan import (AMENDED_NAME, STUDIED, Cell, RunSpec,
                                        Study)
from roledrake.experiments.presets import FIXED_ROLES, TASK_NAMES
from roledrake.experiments.stats import (Estimate, bootstrap_ci, mean_ci,
                                         paired_difference, pearson, plateau_test,
                                         ratio_ci, run_slopes, slope_ci)
from roledrake.task import APPROACH_DISTANCE, START_PHASE

# Claim 1 levels off when the slope's CI lies within +-2 % per episode.
PLATEAU_TOLERANCE = 0.02
# File name (without .png or .csv) of each claim's figure.
FIGURES = {1: "fig08_oes", 2: "fig09_completion_time", 3: "fig10_alpha",
           4: "fig11_force", 5: "fig12_fixed_vs_learned", 6: "fig13_weights"}


@dataclasses.dataclass
class ClaimRow:
    """One row of the claims table (``claim`` "oracle" for the room-to-win
    reference, :func:`amended_label` for the amended learner's rows, which
    no figure draws: ``figure`` empty)."""

    claim: Union[int, str]
    figure: str
    task: str
    allocator: str
    statement: str
    measured: str
    verdict: str
    n: int


STATEMENTS = {
    1: "OES falls over 30 installations and levels off after about 25",
    2: "completion time falls over the installations",
    3: "mean alpha_1 (last 5) rises at the start, drops in the "
       "low-restricted area, rises approaching/inside the high-restricted "
       "area",
    4: "human force over time follows the same pattern as alpha_1",
    5: "learned adaptive role gives a lower OES than every fixed role "
       "alpha_1 in {0.1, ..., 1}",
    6: "as w1 grows THF falls and TJerk rises; overall performance best "
       "at w1 = 0.5",
    "oracle": "(not a claim) room to win: the best phase schedule against "
              "the best fixed role, on held-out seeds",
}

HOLDS, REFUTED, INCONCLUSIVE = "holds", "refuted", "inconclusive"


def sign_test(estimate: Estimate, threshold: float = 0.0,
              above: bool = True) -> str:
    """holds when the whole 95 % interval lies on the claimed side of
    ``threshold``, refuted when it lies on the other side, inconclusive
    when it straddles the threshold (or has no interval)."""
    if estimate.above(threshold):
        return HOLDS if above else REFUTED
    if estimate.below(threshold):
        return REFUTED if above else HOLDS
    return INCONCLUSIVE


def equivalence_test(estimate: Estimate, tolerance: float) -> str:
    """holds when the interval lies within +-``tolerance``, refuted when it
    lies wholly outside it, inconclusive when it straddles a bound."""
    if -tolerance < estimate.low and estimate.high < tolerance:
        return HOLDS
    if estimate.high < -tolerance or estimate.low > tolerance:
        return REFUTED
    return INCONCLUSIVE


def overall(outcomes) -> str:
    """holds when every outcome holds, refuted when any is, else
    inconclusive."""
    outcomes = set(outcomes)
    return (HOLDS if outcomes == {HOLDS} else
            REFUTED if REFUTED in outcomes else INCONCLUSIVE)


def combined(parts: Dict[str, str]) -> str:
    """A claim of several parts (:func:`overall`), followed by each
    part's outcome when there is more than one."""
    verdict = overall(parts.values())
    if len(parts) == 1:
        return verdict
    return f"{verdict} ({'; '.join(f'{n}: {o}' for n, o in parts.items())})"


def verdict_rules(episodes: int, initial_role: float,
                  series_episodes: int) -> Dict[Union[int, str], str]:
    """Each claim's rule, with the windows and thresholds of a study of
    ``episodes`` installations (the claims' code uses the same values)."""
    first, last, plateau = windows(episodes)
    return {
        "all": "each part: holds = its 95 % CI lies on the claimed side of "
               "the threshold, refuted = on the other side, inconclusive = "
               "the CI contains the threshold (or there is none); a claim "
               "holds when every part holds, is refuted when any part is, "
               "else inconclusive",
        1: f"falls: OES(installations {window_text(first)}) - "
           f"OES({window_text(last)}) > 0; levels off: the per-run OES "
           f"slope over installations {window_text(plateau)}, as a "
           f"fraction of its window mean, within "
           f"+-{PLATEAU_TOLERANCE:.0%} per installation (refuted when the "
           f"whole CI lies outside)",
        2: "the per-run slope of completion time over installations "
           f"1-{episodes} < 0 (s per installation)",
        3: f"across runs, last {series_episodes} installations; phases: "
           f"start = first {START_PHASE:g} s, low = until within "
           f"{APPROACH_DISTANCE:g} m of the entrance, high = after: "
           f"alpha(start) - {initial_role:g} (the initial role) > 0, "
           "alpha(start) - alpha(low) > 0, alpha(high) - alpha(low) > 0",
        4: "same phases and installations as claim 3: |f_h|(start) - "
           "|f_h|(low) > 0, |f_h|(high) - |f_h|(low) > 0 and the per-run "
           "correlation of the mean alpha_1(t) and |f_h|(t) > 0",
        5: "for each fixed role in {" + ", ".join(
            f"{r:g}" for r in FIXED_ROLES) + "}: the paired ratio "
           "OES(fixed) / OES(learned, greedy on the final Q-table) > 1 "
           "(geometric mean, t interval of the log ratios)",
        6: f"installations {window_text(last)} of each w1's run: the OLS "
           "slopes over runs of THF(w1) < 0 and TJerk(w1) > 0; best at "
           "0.5: every other w1's paired equal-weight OES - OES(w1 = 0.5) "
           "> 0 (inconclusive without an interval, i.e. one seed)",
        "amended": f"claims 3 and 5 of the amended learner ({AMENDED_NAME}"
                   "; the bench's ablation of the paper's method, its last "
                   "entry, chosen because it carries every change, not by "
                   "its score): the rules of claims 3 and 5 on the crisp "
                   "table's operators and seeds, claim 5 against the same "
                   "fixed-role runs as the literal row (step role "
                   "transitions)",
        "oracle": "(not a claim) a reference that is told the task phase "
                  f"(transport; approach = within {APPROACH_DISTANCE:g} m "
                  "of the entrance; insertion = inside the opening; phases "
                  "only advance, evaluated every learning period): the "
                  "best fixed role and the best schedule of one alpha_1 "
                  "per phase are chosen by mean OES on training seeds and "
                  "scored on held-out seeds. room to win = 95 % CI of the "
                  "paired OES(oracle) / OES(best fixed) (geometric mean, t "
                  "interval of the log ratios) < 1; no room shown = the CI "
                  "contains 1; oracle worse = the CI > 1",
    }


def claim_1(study: Study, specs: Sequence[RunSpec]) -> Tuple[str, str, dict]:
    """OES falls and levels off (Fig. 8)."""
    values = curves(study, specs, "oes")
    first, last, plateau_window = windows(values.shape[1])
    drop = paired_difference(window_mean(values, first),
                             window_mean(values, last))
    relative = mean_ci(1 - window_mean(values, last)
                       / window_mean(values, first))
    plateau = plateau_test(values, plateau_window, PLATEAU_TOLERANCE)
    measured = (f"OES first {bootstrap_ci(window_mean(values, first)).text()} "
                f"→ last {bootstrap_ci(window_mean(values, last)).text()}; "
                f"drop {relative.text(2)} of first; slope "
                f"{plateau_window.start}-{plateau_window.stop - 1} "
                f"{plateau.slope.text(2)} of mean per episode")
    verdict = combined({"falls": sign_test(drop),
                        "levels off": equivalence_test(plateau.slope,
                                                       PLATEAU_TOLERANCE)})
    return measured, verdict, {"drop": drop, "plateau": plateau}


def claim_2(study: Study, specs: Sequence[RunSpec]) -> Tuple[str, str, dict]:
    """Completion time falls (Fig. 9)."""
    values = curves(study, specs, "completion_time")
    episodes = range(1, values.shape[1] + 1)
    trend = mean_ci(run_slopes(values, episodes))
    first, last, _ = windows(values.shape[1])
    measured = (f"time first {bootstrap_ci(window_mean(values, first)).text()} s"
                f" → last {bootstrap_ci(window_mean(values, last)).text()} s; "
                f"slope {trend.text(2)} s/installation")
    return measured, sign_test(trend, above=False), {"slope": trend}


def _pattern(study: Study, specs: Sequence[RunSpec], name: str
             ) -> np.ndarray:
    """Phase means per run, shape (runs, 3)."""
    return np.array([phase_means(study[spec], spec.scenario, name)
                     for spec in specs])


def claim_3(study: Study, specs: Sequence[RunSpec]) -> Tuple[str, str, dict]:
    """alpha_1 over time: rise, drop, rise (Fig. 10)."""
    phases = _pattern(study, specs, "alpha")
    initial = specs[0].scenario.learning.initial_role
    rise = mean_ci(phases[:, 0] - initial)
    drop = paired_difference(phases[:, 0], phases[:, 1])
    rise_again = paired_difference(phases[:, 2], phases[:, 1])
    measured = (f"alpha start/low/high "
                f"{' / '.join(bootstrap_ci(p).text(2) for p in phases.T)}; "
                f"start − {initial:g}: {rise.text(2)}, start − low: "
                f"{drop.text(2)}, high − low: {rise_again.text(2)}")
    verdict = combined({"rises at start": sign_test(rise),
                        "drops in low area": sign_test(drop),
                        "rises near/in high area": sign_test(rise_again)})
    return measured, verdict, {}


def claim_4(study: Study, specs: Sequence[RunSpec]) -> Tuple[str, str, dict]:
    """|f_h| over time follows alpha_1 (Fig. 11)."""
    phases = _pattern(study, specs, "f_h")
    drop = paired_difference(phases[:, 0], phases[:, 1])
    rise_again = paired_difference(phases[:, 2], phases[:, 1])
    correlation = mean_ci([
        pearson(mean_series(study[spec], "alpha"),
                mean_series(study[spec], "f_h")) for spec in specs])
    measured = (f"|f_h| start/low/high (N) "
                f"{' / '.join(bootstrap_ci(p).text(3) for p in phases.T)}; "
                f"corr(alpha, |f_h|) {correlation.text(2)}")
    verdict = combined({"start > low": sign_test(drop),
                        "high > low": sign_test(rise_again),
                        "correlates with alpha_1": sign_test(correlation)})
    return measured, verdict, {}


def fixed_vs_learned(study: Study, cells: Sequence[Cell], allocator: str,
                     learned_cells: Optional[Sequence[Cell]] = None
                     ) -> Tuple[np.ndarray, Dict[float, np.ndarray]]:
    """Mean OES per cell of the frozen learned policy and of each fixed
    role, over the evaluation episodes; the learned policies are those of
    ``learned_cells`` when given (paired with ``cells`` in order, e.g. the
    amended learner's cells against the literal cells' fixed roles)."""
    plan = study.plan
    learned = np.array([np.mean(episode_values(
        study[plan.frozen(cell, allocator)], "oes"))
        for cell in (cells if learned_cells is None else learned_cells)])
    fixed = {role: np.array([np.mean(episode_values(
        study[plan.fixed(cell, role)], "oes")) for cell in cells])
        for role in FIXED_ROLES}
    return learned, fixed


def claim_5(study: Study, cells: Sequence[Cell], allocator: str,
            learned_cells: Optional[Sequence[Cell]] = None
            ) -> Tuple[str, str, dict]:
    """Learned role beats every fixed role (Fig. 12): per fixed role the
    paired OES ratio fixed / learned (geometric mean, t interval of the
    log ratios, as on the bench's board), and the learned policy's ratio
    to the best fixed role as the task's oracle chose it on training
    units (in hindsight when the study has no oracle on the task); the
    learned policies of ``learned_cells`` when given
    (:func:`fixed_vs_learned`)."""
    learned, fixed = fixed_vs_learned(study, cells, allocator,
                                      learned_cells)
    ratios = {role: ratio_ci(values, learned)
              for role, values in fixed.items()}
    oracle = next((o for o in study.oracles if o.task == cells[0].task),
                  None)
    if oracle is not None and oracle.best_fixed in fixed:
        best, chosen = oracle.best_fixed, "chosen on the oracle's training units"
    else:
        best = min(fixed, key=lambda role: np.mean(fixed[role]))
        chosen = "in hindsight"
    ratio = ratio_ci(learned, fixed[best])
    measured = (f"learned {bootstrap_ci(learned).text()}; best fixed "
                f"alpha_1={best:g} ({chosen}): "
                f"{bootstrap_ci(fixed[best]).text()}; learned/best "
                f"{ratio.text(2)}; fixed / learned: " +
                ", ".join(f"{role:g}: {r.text(2)}"
                          for role, r in ratios.items()))
    outcomes = {role: sign_test(r, 1.0) for role, r in ratios.items()}
    verdict = overall(outcomes.values())
    groups = {name: [f"{role:g}" for role, o in outcomes.items() if o == kind]
              for name, kind in (("fixed better", REFUTED),
                                 ("no difference shown", INCONCLUSIVE))}
    details = "; ".join(f"{name}: alpha_1 in {{{', '.join(roles)}}}"
                        for name, roles in groups.items() if roles)
    verdict += f" ({details})" if details else ""
    return measured, verdict, {"learned": learned, "fixed": fixed,
                               "best": best, "ratio": ratio}


def weight_sweep(study: Study) -> Dict[float, Dict[str, np.ndarray]]:
    """Per w1: THF (N s) and TJerk (m/s^2), the time integrals
    (last-window means), and equal-weight OES per seed."""
    plan = study.plan
    sweep = {}
    for w1 in plan.preset.w1_values:
        specs = [plan.learn(cell) for cell in plan.w1_cells(w1)]
        _, last, _ = windows(plan.preset.episodes)
        sweep[w1] = {
            "thf": np.array([window_mean(episode_values(
                study[s], "thf_integral"), last) for s in specs]),
            "tjerk": np.array([window_mean(episode_values(
                study[s], "tjerk_integral"), last) for s in specs]),
            "oes_equal": np.array([equal_weight_oes(study[s], s.scenario,
                                                    last) for s in specs])}
    return sweep


def claim_6(study: Study) -> Tuple[str, str, dict]:
    """THF falls, TJerk rises with w1; best at 0.5 (Fig. 13)."""
    sweep = weight_sweep(study)
    w1 = np.concatenate([[w] * len(v["thf"]) for w, v in sweep.items()])
    thf_slope = slope_ci(w1, np.concatenate([v["thf"]
                                              for v in sweep.values()]))
    jerk_slope = slope_ci(w1, np.concatenate([v["tjerk"]
                                               for v in sweep.values()]))
    means = {w: float(np.mean(v["oes_equal"])) for w, v in sweep.items()}
    best = min(means, key=means.get)
    parts = {"THF falls": sign_test(thf_slope, above=False),
             "TJerk rises": sign_test(jerk_slope)}
    if 0.5 in sweep:
        parts["best at 0.5"] = overall(
            sign_test(paired_difference(v["oes_equal"],
                                        sweep[0.5]["oes_equal"]))
            for w, v in sweep.items() if w != 0.5)
    measured = (f"THF slope {thf_slope.text(3)} N s per unit w1; TJerk "
                f"slope {jerk_slope.text(3)} m/s^2 per unit w1; "
                f"equal-weight OES lowest at w1="
                f"{best:g} (" + ", ".join(f"{w:g}: {m:.3g}"
                                          for w, m in means.items()) + ")")
    return measured, combined(parts), {"sweep": sweep}


def oracle_claim(result: OracleResult) -> Tuple[str, str]:
    """(measured, verdict) of the room-to-win row: the held-out paired
    ratio OES(oracle) / OES(best fixed), as on the bench's board."""
    ratio = result.ratio
    measured = (f"best fixed alpha_1={result.best_fixed:g}: "
                f"{result.fixed.text()}; oracle "
                f"{schedule_text(result.oracle)}: {result.scheduled.text()};"
                f" oracle / best fixed {ratio.text(2)} (training "
                f"{result.training_room:.2f}); {result.size.search} search "
                f"over {len(result.train)} schedules on "
                f"{len(result.size.train_units())} training unit(s) x "
                f"{result.size.episodes} installation(s)")
    if ratio.below(1.0):
        verdict = "room to win"
    elif ratio.above(1.0):
        verdict = "oracle worse on held-out seeds"
    else:
        verdict = "no room shown"
    return measured, verdict


def amended_label(claim: int) -> str:
    """The claim column of the amended learner's row of ``claim``."""
    return f"{claim} (amended: {AMENDED_NAME})"


def amended_row(study: Study, claim: int, task: str) -> ClaimRow:
    """Claim 3 or 5 of the amended learner on ``task``, by the literal
    row's rule, on the crisp cells' operators and seeds; claim 5 against
    the literal cells' fixed-role runs."""
    plan = study.plan
    cells = plan.amended_cells(task)
    if claim == 3:
        result = claim_3(study, [plan.learn(cell) for cell in cells])
    elif claim == 5:
        result = claim_5(study, plan.cells(task), AllocatorKind.Q_LEARNING,
                         learned_cells=cells)
    else:
        raise ValueError(f"no amended row of claim {claim}")
    measured, verdict, _ = result
    return ClaimRow(amended_label(claim), "", TASK_NAMES[task],
                    STUDIED[AllocatorKind.Q_LEARNING], STATEMENTS[claim],
                    measured, verdict, len(cells))


def claims_table(study: Study) -> List[ClaimRow]:
    """Every claim on every task and allocator the study ran, with the
    amended learner's claims 3 and 5 after the literal rows of each."""
    plan = study.plan
    rows = []

    def add(claim, task, allocator, result, n):
        measured, verdict, _ = result
        rows.append(ClaimRow(claim, f"{FIGURES[claim]}.png",
                             TASK_NAMES[task], STUDIED[allocator],
                             STATEMENTS[claim],
                             measured, verdict, n))

    for claim, function in ((1, claim_1), (2, claim_2), (3, claim_3),
                            (4, claim_4)):
        for allocator, task in plan.main_groups():
            specs = [plan.learn(cell, allocator)
                     for cell in plan.cells(task, allocator)]
            add(claim, task, allocator, function(study, specs), len(specs))
        if claim == 3:
            rows += [amended_row(study, 3, task) for task in plan.tasks()]
    for allocator, task in plan.main_groups():
        cells = plan.cells(task, allocator)
        add(5, task, allocator, claim_5(study, cells, allocator), len(cells))
    rows += [amended_row(study, 5, task) for task in plan.tasks()]
    add(6, plan.preset.w1_task, AllocatorKind.Q_LEARNING, claim_6(study),
        len(plan.preset.w1_seeds))
    for oracle in study.oracles:
        measured, verdict = oracle_claim(oracle)
        rows.append(ClaimRow("oracle", "reference", TASK_NAMES[oracle.task],
                             "phase schedule", STATEMENTS["oracle"],
                             measured, verdict,
                             len(oracle.size.test_units())))
    return rows


def _sensitivity_settings(study: Study):
    """(label, overrides, why refused or None, cells) of the baseline and
    each one-at-a-time setting."""
    plan = study.plan
    for setting in [None, *plan.preset.sensitivity]:
        cells = plan.sensitivity_cells(setting)
        label = ("baseline" if setting is None else
                 f"{setting[0]} {'low' if setting[1] == 0 else 'high'}")
        yield (label, ", ".join(cells[0].extra) or "(defaults)",
               None if setting is None else plan.refusal(setting), cells)


def sensitivity_table(study: Study) -> List[Dict[str, str]]:
    """Claims 1 and 5 (crisp) under each one-at-a-time setting, as text
    (the markdown table)."""
    rows = []
    for label, overrides, refused, cells in _sensitivity_settings(study):
        row = {"setting": label, "overrides": overrides}
        if refused is not None:
            not_run = f"not run: the config is refused ({refused})"
            row.update({"claim 1": not_run, "claim 1 numbers": "",
                        "claim 5": not_run, "claim 5 numbers": ""})
        else:
            specs = [study.plan.learn(cell) for cell in cells]
            measured_1, verdict_1, _ = claim_1(study, specs)
            measured_5, verdict_5, _ = claim_5(study, cells,
                                               AllocatorKind.Q_LEARNING)
            row.update({"claim 1": verdict_1, "claim 1 numbers": measured_1,
                        "claim 5": verdict_5, "claim 5 numbers": measured_5})
        rows.append(row)
    return rows


def sensitivity_numbers(study: Study) -> List[Dict[str, object]]:
    """The same as numbers, one row per setting, claim and statistic
    (tidy: the verdict, then the statistic's mean, 95 % t interval, n and
    unit; NaN for a setting the validator refuses)."""
    rows = []
    for label, overrides, refused, cells in _sensitivity_settings(study):
        base = {"setting": label, "overrides": overrides}
        if refused is not None:
            verdict = f"not run: the config is refused ({refused})"
            rows += [{**base, "claim": claim, "verdict": verdict,
                      "statistic": "", "unit": "", "mean": math.nan,
                      "ci_low": math.nan, "ci_high": math.nan, "n": 0}
                     for claim in (1, 5)]
            continue
        specs = [study.plan.learn(cell) for cell in cells]
        _, verdict_1, numbers_1 = claim_1(study, specs)
        _, verdict_5, numbers_5 = claim_5(study, cells,
                                          AllocatorKind.Q_LEARNING)
        for claim, verdict, statistic, unit, estimate in (
                (1, verdict_1, "OES drop, first to last window", "OES",
                 numbers_1["drop"]),
                (1, verdict_1, "slope over the plateau window",
                 "fraction of the mean per episode",
                 numbers_1["plateau"].slope),
                (5, verdict_5, "learned / best fixed role OES "
                 f"(alpha_1 = {numbers_5['best']:g})", "ratio",
                 numbers_5["ratio"])):
            rows.append({**base, "claim": claim, "verdict": verdict,
                         "statistic": statistic, "unit": unit,
                         "mean": estimate.mean, "ci_low": estimate.low,
                         "ci_high": estimate.high, "n": estimate.n})
    return rows
