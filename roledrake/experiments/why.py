"""The "Why" tables of the reproduction: what the learned policies do
that the best fixed role does not, from the study's runs, the traces of
its own learning runs and its replays
(:mod:`roledrake.experiments.mechanism`)."""

from __future__ import annotations

from typing import Dict, List

import numpy as np

from roledrake.config import AllocatorKind
from roledrake.experiments.analysis import (episode_values, jerk_share,
                                            window_mean, window_text,
                                            windows)
from roledrake.experiments.claims import fixed_vs_learned
from roledrake.experiments.mechanism import SWITCH_WINDOW_STEPS
from roledrake.experiments.plan import STUDIED, Study
from roledrake.experiments.presets import TASK_NAMES
from roledrake.experiments.stats import bootstrap_ci, geometric_mean_ci
from roledrake.systems.metrics import scored_columns


def _text(values, digits: int = 3, ratio: bool = False) -> str:
    """mean [95 % BCa bootstrap CI] of the finite values (all of this
    module's are positive: rates, shares, TJerk, OES), or their geometric
    mean [95 % log-t CI] for a ``ratio``; "–" when there are none."""
    estimate = (geometric_mean_ci if ratio else bootstrap_ci)(values)
    return "–" if estimate.n == 0 else estimate.text(digits)


def greedy_table(study: Study) -> List[Dict[str, str]]:
    """Per task and allocator, over the claim-5 cells: the greedy
    policy's first installation replayed with its own roles and with
    alpha_1 held at its mean, beside the best fixed role."""
    plan = study.plan
    period_ms = 1000 * plan.learn(plan.cells(plan.tasks()[0])[0]
                                  ).scenario.learning.period
    window_ms = SWITCH_WINDOW_STEPS * period_ms
    rows = []
    for allocator, task in plan.main_groups():
        cells = plan.cells(task, allocator)
        replays = [study.replays[allocator, cell] for cell in cells
                   if (allocator, cell) in study.replays]
        if not replays:
            continue
        _, fixed = fixed_vs_learned(study, cells, allocator)
        best = min(fixed, key=lambda role: np.mean(fixed[role]))
        frozen = [plan.frozen(cell, allocator) for cell in cells]
        best_fixed = [plan.fixed(cell, best) for cell in cells]
        greedy_oes = [episode_values(study[s], "oes")[0] for s in frozen]

        def figure(name):
            return [r[name] for r in replays]

        def fixed_figure(specs, name):
            return [float(np.mean(episode_values(study[s], name)))
                    for s in specs]

        _, tjerk_name = scored_columns(frozen[0].scenario.metrics)
        rows.append({
            "task": TASK_NAMES[task], "allocator": STUDIED[allocator],
            "runs": str(len(replays)),
            "role switches per learning step": _text(figure("switch_rate")),
            "crisp state changes per learning step":
                _text(figure("state_change_rate")),
            "steps in a state with an untried action":
                _text(figure("untried_share")),
            f"TJerk share within {window_ms:g} ms of a switch":
                _text(figure("after_switch_tjerk_share")),
            f"time share within {window_ms:g} ms of a switch":
                _text(figure("after_switch_time_share")),
            "mean alpha_1 held": _text(figure("held_role")),
            "TJerk replayed / held at mean alpha_1":
                f"{_text(figure('tjerk_replayed'))} / "
                f"{_text(figure('tjerk_held'))}",
            "TJerk share the switches cause (1 - held / replayed)":
                _text(figure("switch_tjerk_share")),
            "OES replayed / held": f"{_text(figure('oes_replayed'))} / "
                                   f"{_text(figure('oes_held'))}",
            "replay / greedy run OES": _text(
                np.array(figure("oes_replayed")) / np.array(greedy_oes),
                ratio=True),
            "best fixed alpha_1": f"{best:g}",
            f"TJerk best fixed ({tjerk_name})":
                _text(fixed_figure(best_fixed, tjerk_name)),
            "OES best fixed": _text(fixed_figure(best_fixed, "oes")),
            "jerk share of OES, greedy / best fixed":
                f"{_text([jerk_share(study[s], s.scenario) for s in frozen])}"
                " / " + _text([jerk_share(study[s], s.scenario)
                               for s in best_fixed]),
        })
    return rows


def learning_table(study: Study) -> List[Dict[str, str]]:
    """Per traced learning run of the study (crisp table): the
    state-change, switch and untried-action rates per learning step in the
    first and last comparison windows."""
    plan = study.plan
    rows = []
    for cell, trace in study.traces.items():
        first, last, _ = windows(plan.preset.episodes)
        row = {"task": TASK_NAMES[cell.task],
               "allocator": STUDIED[AllocatorKind.Q_LEARNING],
               "operator, seed": f"{cell.variant}, {cell.seed}"}
        for label, values in (
                ("crisp state changes per step", trace.state_change_rate),
                ("role switches per step", trace.switch_rate),
                ("steps in a state with an untried action",
                 trace.untried_share)):
            row[f"{label}, installations {window_text(first)} / "
                f"{window_text(last)}"] = (
                f"{float(window_mean(values, first)):.3f} / "
                f"{float(window_mean(values, last)):.3f}")
        rows.append(row)
    return rows

