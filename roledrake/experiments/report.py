"""The reproduction's outputs: the six figures (Figs. 8-13) with their
numbers as CSV, the claims, mechanism and sensitivity tables as markdown,
and the text printed with them."""

from __future__ import annotations

import hashlib
import sys
import time
import warnings
from pathlib import Path
from typing import Dict, List, Sequence

import numpy as np

from roledrake.config import (TASKS, AllocatorKind,
                              default_scenario, scenario_fields)
from roledrake.experiments.analysis import (curves, episode_values,
                                            estimate_columns, mean_series,
                                            window_mean)
from roledrake.experiments.claims import (FIGURES, ClaimRow,
                                          claims_table, fixed_vs_learned,
                                          sensitivity_numbers,
                                          sensitivity_table,
                                          verdict_rules, weight_sweep)
from roledrake.experiments.mechanism import SWITCH_WINDOW_STEPS
from roledrake.experiments.plan import (SERIES_EPISODES, STUDIED, Plan, Study,
                                        run_study, study_cost)
from roledrake.experiments.presets import TASK_NAMES, Preset
from roledrake.experiments.why import greedy_table, learning_table
from roledrake.output.io import ResultSet, atomic_write_text, write_csv
from roledrake.partial import PARTIAL, PartialStore
from roledrake.output.plots import Panel, plot_panels
from roledrake.output.results import column
from roledrake.output.progress import Progress
from roledrake.experiments.stats import bootstrap_ci
from roledrake.sweep import worker_pool

ALLOCATOR_LABELS = {AllocatorKind.Q_LEARNING: "crisp table",
                    AllocatorKind.FUZZY_Q: "fuzzy rules"}
# Samples (100 Hz) per bin of the time-series figures.
BIN_SAMPLES = 10


def markdown_table(rows: List[Dict[str, object]]) -> str:
    """Rows of equal keys as a markdown table."""
    keys = list(rows[0])
    lines = ["| " + " | ".join(keys) + " |",
             "|" + " --- |" * len(keys)]
    lines += ["| " + " | ".join(str(row[k]) for k in keys) + " |"
              for row in rows]
    return "\n".join(lines) + "\n"


def _groups(study: Study):
    """(task, allocator, learning specs) of the main study."""
    plan = study.plan
    return [(task, allocator, [plan.learn(cell, allocator)
                               for cell in plan.cells(task, allocator)])
            for allocator, task in plan.main_groups()]


def _label(task: str, allocator: str, n: int) -> str:
    return f"{TASK_NAMES[task]}, {ALLOCATOR_LABELS[allocator]} (n={n})"


BAND_NOTE = "95 % bootstrap interval over runs (none with one run)"


def _best_fixed_role(study: Study, task: str, name: str):
    """(role, mean of the per-episode figure ``name``, runs) of the fixed
    role with the lowest mean OES on the crisp cells of ``task``."""
    cells = study.plan.cells(task)
    _, fixed = fixed_vs_learned(study, cells, AllocatorKind.Q_LEARNING)
    role = min(fixed, key=lambda r: np.mean(fixed[r]))
    values = [window_mean(episode_values(study[study.plan.fixed(cell, role)],
                                         name),
                          range(1, study.plan.preset.eval_episodes + 1))
              for cell in cells]
    return role, float(np.mean(values)), len(cells)


def episode_figure(study: Study, out: Path, name: str, stem: str,
                   ylabel: str, title: str, empty: str = "no data",
                   reference: bool = False) -> None:
    """Per-episode figure (Figs. 8, 9): one panel per task; ``empty`` is
    the note of a panel without values; with ``reference`` the best fixed
    role's mean is drawn as a dashed line."""
    rows, panels = [], {}
    for task, allocator, specs in _groups(study):
        values = curves(study, specs, name)
        mean, low, high = estimate_columns(values)
        episodes = np.arange(1, values.shape[1] + 1)
        if task not in panels and reference:
            role, level, n = _best_fixed_role(study, task, name)
            lines = {f"best fixed role, alpha_1 = {role:g} (n={n})": level}
        else:
            lines = {}
        panel = panels.setdefault(task, Panel(
            TASK_NAMES[task], "installation (episode)", ylabel,
            lines=lines, empty=empty, integer_x=True))
        panel.bands[_label(task, allocator, len(specs))] = (
            episodes, mean, low, high)
        rows += [{"task": task, "allocator": STUDIED[allocator], "episode": e,
                  "mean": m, "ci_low": lo, "ci_high": hi, "n": len(specs)}
                 for e, m, lo, hi in zip(episodes, mean, low, high)]
    plot_panels(list(panels.values()), out / f"{stem}.png", title,
                f"mean over runs (seeds x operator variants); {BAND_NOTE}")
    write_csv(out / f"{stem}.csv", rows)


def series_figure(study: Study, out: Path, name: str, stem: str,
                  ylabel: str, title: str, ylim=None) -> None:
    """Mean over the last five installations against time (Figs. 10, 11);
    the curve stops where fewer than half the runs are still going."""
    rows, panels = [], {}
    for task, allocator, specs in _groups(study):
        per_run = [mean_series(study[spec], name) for spec in specs]
        length = max(row.size for row in per_run)
        matrix = np.full((len(per_run), length), np.nan)
        for index, row in enumerate(per_run):
            matrix[index, :row.size] = row
        # 0.1 s bins of the 100 Hz samples (the role switches every 10 ms).
        bins = length // BIN_SAMPLES
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            matrix = np.nanmean(matrix[:, :bins * BIN_SAMPLES].reshape(
                len(per_run), bins, BIN_SAMPLES), axis=2)
        running = np.isfinite(matrix).sum(axis=0) >= max(1,
                                                          len(specs) / 2)
        mean, low, high = (c[running] for c in estimate_columns(matrix))
        time_axis = (np.flatnonzero(running) + 0.5) * BIN_SAMPLES * 0.01
        panel = panels.setdefault(task, Panel(
            TASK_NAMES[task], "time (s)", ylabel, ylim=ylim))
        panel.bands[_label(task, allocator, len(specs))] = (
            time_axis, mean, low, high)
        rows += [{"task": task, "allocator": STUDIED[allocator],
                  "time_s": f"{t:.2f}", "mean": m, "ci_low": lo, "ci_high": hi}
                 for t, m, lo, hi in zip(time_axis, mean, low, high)]
    plot_panels(list(panels.values()), out / f"{stem}.png", title,
                "last 5 installations averaged per run, in 0.1 s bins; mean "
                f"over runs; {BAND_NOTE}")
    write_csv(out / f"{stem}.csv", rows)


def fixed_figure(study: Study, out: Path) -> None:
    """Fig. 12: OES of each fixed role and of the learned policies."""
    rows, panels = [], {}
    plan = study.plan
    for allocator, task in plan.main_groups():
        cells = plan.cells(task, allocator)
        learned, fixed = fixed_vs_learned(study, cells, allocator)
        panel = panels.setdefault(task, Panel(
            TASK_NAMES[task], "role", "OES per installation (lower is "
            "better)"))
        entries = {f"fixed {role:g}": values
                   for role, values in fixed.items()}
        entries[f"learned ({ALLOCATOR_LABELS[allocator]})"] = learned
        for label, values in entries.items():
            estimate = bootstrap_ci(values)
            panel.bars[label] = (estimate.mean, estimate.low,
                                 estimate.high)
            rows.append({"task": task, "cells": STUDIED[allocator],
                         "role": label, "mean": estimate.mean,
                         "ci_low": estimate.low,
                         "ci_high": estimate.high, "n": estimate.n})
    runs = sorted({row["n"] for row in rows})
    plot_panels(list(panels.values()), out / f"{FIGURES[5]}.png",
                "Fixed roles against the learned policy (greedy, final "
                "Q-table)", "same operators and seeds; mean OES over "
                f"{plan.preset.eval_episodes} installations; n = "
                f"{'/'.join(map(str, runs))} runs per bar; {BAND_NOTE}")
    write_csv(out / f"{FIGURES[5]}.csv", rows)


def weights_figure(study: Study, out: Path) -> None:
    """Fig. 13: THF, TJerk and equal-weight OES against w1."""
    sweep = weight_sweep(study)
    w1 = np.array(list(sweep))
    rows = [{"w1": w} for w in w1]
    panels = []
    seeds = len(study.plan.preset.w1_seeds)
    for key, name, ylabel in (
            ("thf", "Total human force", "THF (N s)"),
            ("tjerk", "Total jerk", "TJerk (m/s$^2$)"),
            ("oes_equal", "OES, equal weights", "OES with w1 = w2 = 0.5")):
        estimates = [bootstrap_ci(sweep[w][key]) for w in w1]
        band = tuple(np.array([getattr(e, f) for e in estimates])
                     for f in ("mean", "low", "high"))
        panels.append(Panel(name, "w1 (weight of the human force)", ylabel,
                            bands={f"learned, last 5 installations "
                                   f"(n={seeds} seed"
                                   f"{'s' if seeds > 1 else ''})":
                                   (w1, *band)},
                            markers=True))
        for row, estimate in zip(rows, estimates):
            row.update({f"{key}_mean": estimate.mean,
                        f"{key}_ci_low": estimate.low,
                        f"{key}_ci_high": estimate.high, "n": estimate.n})
    task = TASK_NAMES[study.plan.preset.w1_task]
    plot_panels(panels, out / f"{FIGURES[6]}.png",
                f"Effect of the weight w1 ({task}, nominal operator)",
                "each w1 learned separately; 95 % bootstrap interval over "
                "seeds" if seeds > 1 else "each w1 learned separately; one "
                "seed, so no interval")
    write_csv(out / f"{FIGURES[6]}.csv", rows)


# What a run of the study is, beside its seed and weights: the fields that
# differ from its task's defaults, other than these.
_RUN_FIELDS = ("seed", "episodes", "operator.variant", "allocator.kind",
               "learning.frozen", "learning.fixed_role", "metrics.w1",
               "metrics.w2", "task.time_limit", "visualization.record")


def runs_rows(study: Study) -> List[Dict[str, object]]:
    """Every episode of every run of the study, one row each (tidy; units
    in the column names; episodes 1-based)."""
    names = {config: name for name, config in TASKS.items()}
    rows = []
    for scenario, result in study.items():
        task = names[type(scenario.task)]
        defaults = scenario_fields(default_scenario(task))
        other = "; ".join(
            f"{field}={value}" for field, value in
            scenario_fields(scenario).items()
            if field not in _RUN_FIELDS and value != defaults.get(field))
        learning = scenario.learning
        kind = scenario.allocator.kind
        run = {"task": task, "allocator": kind, "frozen": learning.frozen,
               "fixed_role": (learning.fixed_role
                              if kind == AllocatorKind.FIXED else ""),
               "operator_variant": scenario.operator.variant,
               "seed": scenario.seed, "w1": scenario.metrics.w1,
               "other_settings": other}
        for number, episode in enumerate(result.episodes, start=1):
            rows.append({**run, "episode": number,
                         **{column(name): episode[name] for name in (
                             "thf_integral", "tjerk_integral", "oes",
                             "overshoot", "time_outside", "settling_time",
                             "completion_time")},
                         "reached": int(episode["reached"]),
                         "violations": episode["violations"],
                         "mean_alpha_1": episode["mean_alpha"],
                         "status": episode["status"]})
    rows.sort(key=lambda row: tuple(str(row[k]) for k in (
        "task", "allocator", "frozen", "operator_variant", "other_settings",
        "w1", "fixed_role", "seed")) + (row["episode"],))
    return rows


def claims_markdown(rows: Sequence[ClaimRow], preset: Preset,
                    command: str) -> str:
    """The claims table, its verdict rules and how it was made."""
    table = markdown_table([
        {"claim": f"{r.claim} ({r.figure})" if r.figure else str(r.claim),
         "task": r.task,
         "allocator": r.allocator, "runs": r.n, "paper": r.statement,
         "measured (mean [95 % CI])": r.measured, "verdict": r.verdict}
        for r in rows])
    rules = "\n".join(
        f"- {'claim ' if isinstance(claim, int) else ''}{claim}: {rule}"
        for claim, rule in verdict_rules(
            preset.episodes, default_scenario("one_dof").learning
            .initial_role, SERIES_EPISODES).items())
    return (f"Preset `{preset.name}`: {preset.episodes} learning "
            f"installations per run, {preset.eval_episodes} per fixed-role "
            f"and greedy evaluation; seeds {dict(preset.seeds)}, operator "
            f"variants {dict(preset.variants)}, fuzzy seeds "
            f"{dict(preset.fuzzy_seeds)}, w1 {list(preset.w1_values)} on "
            f"{preset.w1_task} with seeds {list(preset.w1_seeds)}.\n"
            f"Generated by `{command}`.\n\n{table}\nVerdict rules:\n\n"
            f"{rules}\n")


def why_markdown(study: Study) -> str:
    """The two "Why" tables with what they measure."""
    return (
        "\nWhy, greedy policies: the first greedy installation of each "
        "learned policy (final Q-table, same operator and seed) replayed "
        "through the Gymnasium environment with its own roles, and again "
        "with alpha_1 held at that installation's mean role; TJerk as OES "
        "scores it; the window after a switch is "
        f"{SWITCH_WINDOW_STEPS} learning steps; an untried action is a "
        "Q-table entry still at its initial value:\n\n"
        + markdown_table(greedy_table(study))
        + "\nWhy, while learning: the study's own crisp learning run of "
        "the first operator and seed of each task, its fuzzy state logged "
        "at every learning step (an untried action: never taken in that "
        "state before that step, counted from installation 1):\n\n"
        + markdown_table(learning_table(study)))


# The figures' file stems: Figs. 8-13 and the two terms of Fig. 8's OES.
FIGURE_STEMS = (FIGURES[1], "fig08_thf", "fig08_tjerk", *(
    FIGURES[number] for number in range(2, 7)))
SENSITIVITY_FILES = ("sensitivity.csv", "sensitivity.md")
# Every file write_report can write; a reproduction removes those of an
# earlier one in the same folder that it does not write itself.
REPORT_FILES = (*(f"{stem}.{kind}" for stem in FIGURE_STEMS
                  for kind in ("png", "csv")),
                "runs.csv", "claims.md", *SENSITIVITY_FILES)


def write_report(study: Study, out: Path, command: str) -> List[Path]:
    """Writes the six figures, their CSVs and the tables into ``out`` and
    prints the tables; ``command`` is the command line the claims table
    names as its origin. Returns the files written."""
    preset = study.plan.preset
    out.mkdir(parents=True, exist_ok=True)
    episode_figure(study, out, "oes", FIGURES[1], "OES per installation",
                   "Fig. 8: OES over the installations", reference=True)
    # The two terms OES weighs: THF rising while TJerk falls is the
    # finding OES alone hides.
    for name, term, label in (
            ("thf", "THF", "THF (N, summed per 1 ms tick)"),
            ("tjerk", "TJerk", "TJerk (m/s$^3$, summed per tick)")):
        episode_figure(study, out, name, f"fig08_{name}", label,
                       f"Fig. 8, the {term} term of OES over the "
                       "installations", reference=True)
    episode_figure(study, out, "completion_time", FIGURES[2],
                   "completion time (s)",
                   "Fig. 9: completion time over the installations",
                   empty="no data: no installation reached the target")
    series_figure(study, out, "alpha", FIGURES[3], r"human role $\alpha_1$",
                  "Fig. 10: alpha_1 over time, last 5 installations",
                  ylim=(0.0, 1.1))
    series_figure(study, out, "f_h", FIGURES[4], r"$|f_h|$ (N)",
                  "Fig. 11: human force over time, last 5 installations")
    fixed_figure(study, out)
    weights_figure(study, out)

    write_csv(out / "runs.csv", runs_rows(study))
    claims = claims_markdown(claims_table(study), preset, command)
    claims += why_markdown(study)
    atomic_write_text(out / "claims.md", claims)
    print(claims)
    if preset.sensitivity:
        write_csv(out / "sensitivity.csv", sensitivity_numbers(study))
        sensitivity = markdown_table(sensitivity_table(study))
        atomic_write_text(out / "sensitivity.md", sensitivity)
        print(f"Sensitivity ({preset.sensitivity_task}, seeds "
              f"{list(preset.sensitivity_seeds)}):\n\n{sensitivity}")
    return [out / name for name in REPORT_FILES
            if preset.sensitivity or name not in SENSITIVITY_FILES]


def reproduce(preset: Preset, workers: int, out: Path, command: str,
              resume: bool = False, argv: Sequence[str] = ()) -> int:
    """Runs the preset on ``workers`` processes, keeping each run in
    ``out/partial`` (:mod:`roledrake.partial`; ``resume`` continues it),
    writes its report into ``out`` (:func:`write_report`) and prints the
    compute and wall times (s); the exit status (2: interrupted, its runs
    kept; ``argv`` is the command line named to resume)."""
    store = PartialStore(out / PARTIAL, "reproduce", {
        "preset": preset.name, "preset sizes": hashlib.sha256(
            repr(preset).encode()).hexdigest()[:16]}, resume)
    return store.run(lambda: _reproduce(preset, workers, out, command,
                                        store), argv)


def _reproduce(preset: Preset, workers: int, out: Path, command: str,
               store: PartialStore) -> None:
    started = time.perf_counter()
    with worker_pool(workers) as pool, Progress(
            round(study_cost(Plan(preset)) / workers),
            f"reproduce {preset.name}", unit="s") as bar:
        study = run_study(preset, store.executor(pool),
                          lambda cost: bar.update(cost / workers))
    simulated = time.perf_counter() - started
    # The report goes to a staging folder and replaces the previous one
    # in ``out`` as one set (roledrake.output.io.ResultSet): an interrupt while
    # it is written leaves the previous report whole. Of the previous
    # set, only files its manifest lists are removed.
    result_set = ResultSet(out)
    with result_set as staging:
        write_report(study, staging, command)
    removed = result_set.removed
    if removed:
        print(f"removed from an earlier reproduction in {out}: "
              + ", ".join(path.name for path in removed))
    print("compute per group (s, summed over workers): " + ", ".join(
        f"{name} {seconds:.0f}" for name, seconds in
        sorted(study.compute_time().items())))
    total = time.perf_counter() - started
    print(f"{study.runs} runs; simulation {simulated:.0f} s, total "
          f"{total:.0f} s ({total / 60:.1f} min) with {workers} "
          f"workers; outputs in {out}/")
    sys.stdout.flush()
