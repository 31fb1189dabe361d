"""The bench's protocol and arithmetic: the leaderboard from hand-made
runs, the operator population, the cost model, and the tiny preset end to
end."""

import csv
import io
import re

import numpy as np
import pytest

from roledrake.config import load_scenario
from roledrake.experiments import leaderboard as leaderboard_module
from roledrake.experiments.bench import (BENCH_PRESETS, HELD_OUT_DRAW,
                                         ORACLE, BenchRun, JobTime, entries,
                                         planned_installations, run_bench)
from roledrake.experiments.bench_cost import Timing, estimate, fit_timing
from roledrake.experiments.oracle import oracle_installations
from roledrake.experiments.leaderboard import (headline, leaderboard,
                                               leaderboard_csv,
                                               leaderboard_markdown,
                                               runs_csv)
from roledrake.experiments.presets import OracleSearch, OracleSize
from roledrake.experiments.population import (PARAMETERS, Operator,
                                              draw_values, population)
from roledrake.experiments.stats import holm


def _run(allocator, operator, *oes, stratum="nominal"):
    person = Operator(stratum, operator, {"feedback_delay": 0.15})
    return BenchRun(allocator, person, 100, [
        {"oes": value, "thf": 1.0, "tjerk": 2.0, "thf_integral": 0.001,
         "tjerk_integral": 0.002, "completion_time": 5.0, "overshoot": 0.004,
         "time_outside": 0.0, "settling_time": 0.1,
         "violations": 0, "oscillation_index": 0.1, "peak_force": 30.0,
         "reached": True, "status": "reached"} for value in oes])


def test_the_leaderboard_by_hand():
    runs = [_run("fixed 0.4", 1, 10.0, 12.0),   # unit mean 11
            _run("fixed 0.4", 2, 20.0),
            _run("fixed 0.8", 1, 30.0),
            _run("fixed 0.8", 2, 30.0),
            _run(ORACLE, 1, 11.0),
            _run(ORACLE, 2, 10.0),
            _run("mine", 1, 5.5),
            _run("mine", 2, 9.0)]
    board = leaderboard(runs, "fixed 0.4")
    assert board.best_fixed == board.hindsight_fixed == "fixed 0.4"
    ratio = board.estimates["mine"]["ratio_to_best_fixed"]
    # Paired ratios 5.5 / 11 = 0.5 and 9 / 20 = 0.45: their geometric
    # mean, and the t interval (one degree of freedom) of their logs.
    logs = np.log([0.5, 0.45])
    half = 12.7062047 * logs.std(ddof=1) / 2 ** 0.5
    assert ratio.mean == pytest.approx(0.45 ** 0.5 * 0.5 ** 0.5)
    assert (ratio.low, ratio.high) == pytest.approx(
        tuple(np.exp(logs.mean() + [-half, half])), rel=1e-6)
    # To the oracle: 5.5 / 11 = 0.5 and 9 / 10 = 0.9.
    assert board.estimates["mine"]["ratio_to_oracle"].mean == \
        pytest.approx((0.5 * 0.9) ** 0.5)
    assert board.estimates["mine"]["peak_force"].mean == 30.0
    assert board.order() == ["mine", ORACLE, "fixed 0.4", "fixed 0.8"]
    assert board.contenders() == ["mine"]
    # t = -14.2 on 1 degree of freedom: p = 0.045, alone in its family.
    assert board.holm_p["mine"] == pytest.approx(ratio.p_value)
    assert ratio.p_value == pytest.approx(0.0449, abs=1e-3)
    assert board.winners() == ["mine"]
    rows = list(csv.DictReader(io.StringIO(leaderboard_csv(board))))
    assert {"allocator": "mine", "quantity": "oes"}.items() <= rows[0].items()
    # THF on the board is the integral, named with its unit.
    assert {"allocator": "mine", "quantity": "thf_N_s",
            "mean": "0.001"}.items() <= rows[1].items()
    assert "| THF (N s) | TJerk (m/s^2) |" in leaderboard_markdown(
        board, "oracle")
    assert runs_csv(runs).splitlines()[0].startswith(
        "allocator,operator,stratum,draw,seed,episode,oes,thf_N_s,"
        "tjerk_m_s2,overshoot_m,time_outside_s,settling_time_s,"
        "completion_time_s,violations,oscillation_index,peak_force_N,")
    assert headline(board).startswith(
        "Yes: mine beats the best fixed role (fixed 0.4, chosen on "
        "training units)")
    assert "Holm-corrected over the 1 allocators" in headline(board)
    assert "| oracle (0.4, 0.6, 0.8) |" in leaderboard_markdown(
        board, "oracle (0.4, 0.6, 0.8)")


def test_the_best_fixed_role_is_the_one_chosen_on_training_units():
    runs = [_run("fixed 0.4", op, 10.0) for op in (1, 2, 3)] + [
        _run("fixed 0.8", op, 20.0) for op in (1, 2, 3)] + [
        _run(ORACLE, op, 9.0) for op in (1, 2, 3)] + [
        _run("mine", op, 15.0 + op / 10) for op in (1, 2, 3)]
    board = leaderboard(runs, "fixed 0.8")
    assert (board.best_fixed, board.hindsight_fixed) == ("fixed 0.8",
                                                        "fixed 0.4")
    mine = board.estimates["mine"]
    assert mine["ratio_to_best_fixed"].below(1.0)
    assert mine["ratio_to_hindsight_fixed"].above(1.0)
    with pytest.raises(ValueError, match="best_fixed"):
        leaderboard(runs, "fixed 0.6")


def test_the_headline_family_is_holm_corrected():
    # Two allocators, each below 1 on its own (p 0.029 and 0.037), neither
    # once Holm has adjusted the family (0.059 both).
    fixed = [_run("fixed 0.4", op, 10.0) for op in range(1, 5)]
    oracle = [_run(ORACLE, op, 5.0) for op in range(1, 5)]
    a = [_run("a", op, value) for op, value in
         zip(range(1, 5), (8.5, 8.8, 9.7, 8.6))]
    b = [_run("b", op, value) for op, value in
         zip(range(1, 5), (9.4, 7.6, 8.4, 8.8))]
    board = leaderboard(fixed + oracle + a + b, "fixed 0.4")
    raw = [board.estimates[name]["ratio_to_best_fixed"].p_value
           for name in ("a", "b")]
    assert raw == pytest.approx([0.0294, 0.0375], abs=1e-3)
    assert all(board.estimates[n]["ratio_to_best_fixed"].below(1.0)
               for n in ("a", "b"))
    np.testing.assert_allclose([board.holm_p[n] for n in ("a", "b")],
                               holm(raw))
    assert board.winners() == []
    assert headline(board).startswith("No: no allocator beats")
    assert "Holm-corrected over the 2 allocators" in headline(board)


@pytest.mark.parametrize("seed", range(5))
def test_no_printed_interval_of_a_positive_quantity_goes_below_zero(seed):
    rng = np.random.default_rng(seed)
    names = ["fixed 0.4", "fixed 0.8", ORACLE, "mine"]
    runs = []
    for op in range(6):
        for name in names:
            run = _run(name, op, *np.exp(rng.normal(1.0, 1.5, size=2)))
            for episode in run.episodes:
                for field in ("thf_integral", "tjerk_integral",
                              "completion_time",
                              "peak_force", "oscillation_index"):
                    episode[field] = float(np.exp(rng.normal(0, 2)))
                episode["violations"] = int(rng.integers(0, 3))
            runs.append(run)
    board = leaderboard(runs, "fixed 0.4")
    page = leaderboard_markdown(board, "oracle (0.4, 0.6, 0.8)")
    bounds = re.findall(r"\[(-?[0-9.e+-]+), (-?[0-9.e+-]+)\]", page)
    assert len(bounds) > 40
    assert all(float(low) >= 0 for low, _ in bounds)
    for quantities in board.estimates.values():
        for estimate in quantities.values():
            assert estimate.low >= 0 and estimate.low <= estimate.high


def test_the_ratio_by_stratum_keeps_its_units_apart():
    runs = [_run("fixed 0.4", 1, 10.0), _run("fixed 0.4", 2, 10.0),
            _run("fixed 0.4", 1, 10.0, stratum="noisy"),
            _run(ORACLE, 1, 10.0), _run(ORACLE, 2, 10.0),
            _run(ORACLE, 1, 10.0, stratum="noisy"),
            _run("mine", 1, 5.0), _run("mine", 2, 7.0),
            _run("mine", 1, 30.0, stratum="noisy")]
    strata = leaderboard(runs, "fixed 0.4").strata["mine"]
    assert strata["nominal"].mean == pytest.approx((0.5 * 0.7) ** 0.5)
    assert strata["noisy"].mean == pytest.approx(3.0)


def test_operators_are_drawn_by_seed_inside_their_ranges():
    assert draw_values(3) == draw_values(3)
    assert draw_values(3) != draw_values(4)
    for draw in range(20):
        values = draw_values(draw)
        for parameter in PARAMETERS:
            for field, low, high in zip(parameter.fields, parameter.lows,
                                        parameter.highs):
                assert low <= values[field] <= high
            # One share moves a parameter's fields together.
            shares = [(values[f] - lo) / (hi - lo) for f, lo, hi in zip(
                parameter.fields, parameter.lows, parameter.highs)]
            if not parameter.log:
                assert shares == pytest.approx([shares[0]] * len(shares))
    # Every operator is a draw of its own, its variant on top.
    people = population(("nominal", "noisy"), 7, 2)
    assert [person.name for person in people] == [
        "nominal-7", "nominal-8", "noisy-9", "noisy-10"]
    assert people[0].values != people[2].values
    assert people[2].values == draw_values(9)
    scenario = load_scenario(task="one_dof", overrides=people[2].overrides())
    assert scenario.operator.variant == "noisy"
    assert scenario.operator.feedback_delay == people[2].values[
        "feedback_delay"]


def test_training_and_held_out_operators_never_meet():
    preset = BENCH_PRESETS["default"]
    training = {o.name for o in preset.training_population()}
    held_out = {o.name for o in preset.held_out_population()}
    assert not training & held_out
    assert len(held_out) == len(preset.strata) * preset.eval_operators
    assert all(o.draw >= HELD_OUT_DRAW for o in
               preset.held_out_population())
    assert not set(preset.train_seeds) & set(preset.eval_seeds)


def test_the_cost_model_by_hand(tmp_path, monkeypatch):
    monkeypatch.setenv("ROLEDRAKE_CACHE", str(tmp_path))   # no result file
    # CPU = 0.5 + 2 x installations (fixed), 0.5 + 3 x installations (q).
    times = [JobTime("fixed 0.4", "score", n, 99.0, 0.5 + 2 * n)
             for n in (1, 2)] + [JobTime("q_learning", "train", 3, 99.0,
                                         0.5 + 9.0),
                                 JobTime(ORACLE, "oracle", 10, 99.0)]
    timing = fit_timing(times)
    assert timing.build == pytest.approx(0.5)
    assert timing.per_installation == pytest.approx(
        {"fixed 0.4": 2.0, "q_learning": 3.0})
    assert timing.installation("mine") == pytest.approx(3.0)  # slowest
    preset = BENCH_PRESETS["tiny"]
    # tiny: fixed 0.4 and 0.8 and the oracle (2 s), q_learning (3 s);
    # 2 held-out operators x 1 seed x 1 installation each; q_learning
    # trains on 1 operator x 1 seed x 2 installations; the oracle's
    # exhaustive search: 2^3 schedules on 1 training unit (the board
    # scores it on the held-out operators).
    timing = Timing(0.5, {"fixed 0.4": 2.0, "fixed 0.8": 2.0,
                          ORACLE: 2.0, "q_learning": 3.0})
    assert oracle_installations(preset.oracle) == 8
    cpu = (8 * (0.5 + 2.0)                       # the oracle's runs
           + 3 * 2 * (0.5 + 2.0) + 2 * (0.5 + 3.0)   # scoring
           + (0.5 + 2 * 3.0))                    # training
    found = estimate(preset, timing, workers=2)
    assert found.cpu == pytest.approx(cpu)
    assert found.installations == planned_installations(preset) == 8 + 8 + 2
    # The oracle's search, then the rest on 2 workers (the chain, 6.5 +
    # 3.5 s, is shorter than half the rest).
    assert found.wall == pytest.approx(8 * 2.5 / 2 + (cpu - 20) / 2)


def test_the_coordinate_oracle_is_counted_as_two_passes():
    size = OracleSize(OracleSearch.COORDINATE, (0,), (100, 101))
    assert oracle_installations(size) == 6 + 2 * 3 * 5 + 4


def test_per_axis_entries_run_beside_their_one_role_kind():
    board = entries(BENCH_PRESETS["arm"])
    scalar, split = board["force_adaptation"], board[
        "force_adaptation per axis"]
    assert scalar.overrides == ("allocator.kind=force_adaptation",)
    assert split.overrides == ("allocator.kind=force_adaptation",
                               "allocator.per_axis=true")
    assert not split.learns
    scenario = load_scenario(task="arm", overrides=list(split.overrides))
    assert scenario.allocator.per_axis
    assert "q_learning per axis" not in entries(BENCH_PRESETS["default"])


def test_the_guard_wraps_a_learner_that_still_trains():
    guarded = entries(BENCH_PRESETS["default"])["q_learning + guard"]
    assert guarded.overrides == ("allocator.kind=q_learning",
                                 "allocator.oscillation_guard.enabled=true")
    assert guarded.learns
    scenario = load_scenario(task="one_dof", overrides=list(
        guarded.overrides))
    assert scenario.allocator.oscillation_guard.enabled


@pytest.mark.slow
def test_the_tiny_preset_trains_then_scores_every_entry(tmp_path,
                                                       monkeypatch):
    monkeypatch.setenv("ROLEDRAKE_CACHE", str(tmp_path))
    preset = BENCH_PRESETS["tiny"]
    counted, reused = [], []
    planned = planned_installations(preset)
    result = run_bench(preset, workers=2, on_done=counted.append)
    runs = result.runs
    names = {"fixed 0.4", "fixed 0.8", "q_learning", ORACLE}
    assert {run.allocator for run in runs} == names
    assert result.best_fixed in names
    assert len(runs) == len(names) * 2   # 2 held-out operators x 1 seed
    assert {run.seed for run in runs} == set(preset.eval_seeds)
    assert {run.operator.name for run in runs} == {
        f"nominal-{HELD_OUT_DRAW}", f"nominal-{HELD_OUT_DRAW + 1}"}
    assert set(result.oracle_schedule) <= set(preset.oracle.actions)
    # Every run's installations are counted once (the exhaustive oracle's
    # count is exact).
    assert sum(counted) == planned
    # A second bench reads the oracle's search back.
    assert planned_installations(preset) == planned - 8
    again = run_bench(preset, workers=2, on_reused=reused.append)
    assert len(reused) == 1 and again.oracle.reused
    assert again.oracle_schedule == result.oracle_schedule
    assert "oracle" not in {time.phase for time in again.times}
    rows = list(csv.DictReader(io.StringIO(runs_csv(runs))))
    assert len(rows) == len(runs) * preset.eval_episodes
    assert all(float(row["peak_force_N"]) > 0 for row in rows)
    assert "operator.feedback_delay" in rows[0]
    phases = {(time.allocator, time.phase) for time in result.times}
    assert ("q_learning", "train") in phases and ("fixed 0.4", "train") \
        not in phases
    assert all(time.cpu_time > 0 for time in result.times
               if time.phase != "oracle")


@pytest.mark.slow
def test_a_chained_job_starts_from_its_parent_on_any_executor():
    from concurrent.futures import ProcessPoolExecutor

    from distributed import Client, LocalCluster

    from roledrake.config import dump_scenario
    from roledrake.experiments.bench import (CountingExecutor, Job,
                                             bench_run, run_jobs)
    from roledrake.sweep import run_scenario

    def scenario(*extra):
        return load_scenario(task="one_dof", overrides=[
            "allocator.kind=q_learning", "task.time_limit=0.5",
            "visualization.record=false", "episodes=2", *extra])

    jobs = {"train": Job(scenario("seed=0"), False),
            "score": Job(scenario("seed=100", "learning.frozen=true"), True,
                         "train")}
    learned = run_scenario(dump_scenario(jobs["train"].scenario)).q_table
    expected = bench_run(dump_scenario(jobs["score"].scenario), learned,
                         True).episodes
    untrained = bench_run(dump_scenario(jobs["score"].scenario), None,
                          True).episodes
    # The learned state matters (NaN-free figures compared).
    assert [e["mean_alpha"] for e in expected] != [
        e["mean_alpha"] for e in untrained]
    counted = []
    with ProcessPoolExecutor(2) as pool:
        pooled = run_jobs(CountingExecutor(pool, counted.append), jobs)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, \
            Client(cluster) as client:
        on_dask = run_jobs(client.get_executor(), jobs)
    assert counted == [2, 2]
    for done in (pooled, on_dask):
        np.testing.assert_equal(done["score"].episodes, expected)


def test_the_times_file_reads_back(tmp_path):
    from roledrake.experiments.bench import BenchResult
    from roledrake.experiments.bench_command import (read_timing_table,
                                                     timing_table)
    times = [JobTime("fixed 0.4", "score", 2, 3.5, 1.25),
             JobTime(ORACLE, "oracle", 40, 99.0)]
    path = tmp_path / "times.csv"
    path.write_text(timing_table(BenchResult([], (0.4,) * 3, times)))
    back = read_timing_table(path)
    assert back[0] == times[0]
    assert back[1].episodes == 40 and np.isnan(back[1].cpu_time)


def test_a_column_all_zero_on_every_unit_is_named_for_skipping():
    # The choice the figures' writer makes, without drawing a figure.
    from roledrake.experiments.bench_figures import all_zero, figure_name
    runs = [_run(name, op, value) for name, value in
            (("fixed 0.4", 10.0), (ORACLE, 11.0), ("mine", 5.0))
            for op in (1, 2)]
    board = leaderboard(runs, "fixed 0.4")
    assert all_zero(runs, board, "violations")
    assert all_zero(runs, board, "time_outside")
    assert not all_zero(runs, board, "thf_integral")
    runs[-1].episodes[0]["violations"] = 1
    assert not all_zero(runs, board, "violations")
    assert figure_name("thf_integral") == "bench_thf_N_s.png"


@pytest.mark.slow
def test_bench_figures_skip_an_all_zero_column_and_keep_linear_axes(
        tmp_path, monkeypatch):
    from roledrake.experiments.bench_figures import plot_column, plot_columns
    runs = [_run(name, op, value * (1 + op))
            for name, value in (("fixed 0.4", 10.0), ("fixed 0.8", 30.0),
                                (ORACLE, 11.0), ("mine", 5.0))
            for op in (1, 2)]
    runs[0].episodes[0]["thf_integral"] = 100.0    # a 100x span
    board = leaderboard(runs, "fixed 0.4")
    written, skipped = plot_columns(runs, board, "oracle", tmp_path)
    # No violation and no time outside anywhere: no empty figure.
    assert skipped == ["time_outside", "violations"]
    assert not (tmp_path / "bench_violations.png").exists()
    assert (tmp_path / "bench_thf_N_s.png").is_file()
    assert set(written) == {name for name, _ in
                            (*leaderboard_module.METRICS,
                             *leaderboard_module.RATIOS)} - {
                                 "violations", "time_outside"}
    import matplotlib.pyplot as plt
    scales = {}
    close = plt.close

    def remember(figure):
        scales[figure.axes[0].get_title()] = figure.axes[0].get_xscale()
        close(figure)
    monkeypatch.setattr(plt, "close", remember)
    plot_column(runs, board, "thf_integral", "THF (N s)", "oracle",
                tmp_path / "thf.png")
    plot_column(runs, board, "ratio_to_best_fixed", "OES / best fixed",
                "oracle", tmp_path / "ratio.png")
    # Log axes for ratios only, however wide the values' span.
    assert scales == {"THF (N s), lower is better": "linear",
                      "OES / best fixed, lower is better": "log"}
