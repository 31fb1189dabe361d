"""The bench's protocol and arithmetic: the leaderboard from hand-made
runs, the operator population, the cost model, and the tiny preset end to
end."""

import csv
import io

import numpy as np
import pytest

from roledrake.config import load_scenario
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
from roledrake.population import PARAMETERS, Operator, draw_values, population


def _run(allocator, operator, *oes, stratum="nominal"):
    person = Operator(stratum, operator, {"feedback_delay": 0.15})
    return BenchRun(allocator, person, 100, [
        {"oes": value, "thf": 1.0, "tjerk": 2.0, "completion_time": 5.0,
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
    board = leaderboard(runs)
    assert board.best_fixed == "fixed 0.4"           # mean 15.5 < 30
    ratio = board.estimates["mine"]["ratio_to_best_fixed"]
    # Paired ratios 5.5 / 11 = 0.5 and 9 / 20 = 0.45: mean 0.475; the t
    # interval with one degree of freedom: 12.706 x 0.0354 / sqrt 2.
    assert ratio.mean == pytest.approx(0.475)
    half = 12.7062047 * 0.0353553 / 2 ** 0.5
    assert (ratio.low, ratio.high) == pytest.approx(
        (0.475 - half, 0.475 + half), rel=1e-5)
    # To the oracle: 5.5 / 11 = 0.5 and 9 / 10 = 0.9.
    assert board.estimates["mine"]["ratio_to_oracle"].mean == \
        pytest.approx(0.7)
    assert board.estimates["mine"]["peak_force"].mean == 30.0
    assert board.order() == ["mine", ORACLE, "fixed 0.4", "fixed 0.8"]
    assert board.contenders() == ["mine"]
    assert board.winners() == ["mine"]   # [0.157, 0.793], below 1
    rows = list(csv.DictReader(io.StringIO(leaderboard_csv(board))))
    assert {"allocator": "mine", "quantity": "oes"}.items() <= rows[0].items()
    assert headline(board).startswith(
        "Yes: mine beats the best fixed role (fixed 0.4)")
    assert "| oracle (0.4, 0.6, 0.8) |" in leaderboard_markdown(
        board, "oracle (0.4, 0.6, 0.8)")


def test_a_winner_needs_its_whole_interval_below_one():
    # Ratios 0.5, 1.4, 0.9: mean 0.93, but the interval reaches past 1;
    # the oracle, below 1 throughout, is a reference, not a winner.
    runs = [_run("fixed 0.4", op, 10.0) for op in (1, 2, 3)] + [
        _run(ORACLE, op, 5.0 + op / 10) for op in (1, 2, 3)] + [
        _run("mine", 1, 5.0), _run("mine", 2, 14.0), _run("mine", 3, 9.0)]
    board = leaderboard(runs)
    assert board.estimates["mine"]["ratio_to_best_fixed"].mean == \
        pytest.approx(0.9333333)
    assert board.winners() == [] and board.losers() == []
    assert headline(board).startswith(
        "No: no allocator beats the best fixed role (fixed 0.4)")


def test_the_ratio_by_stratum_keeps_its_units_apart():
    runs = [_run("fixed 0.4", 1, 10.0), _run("fixed 0.4", 2, 10.0),
            _run("fixed 0.4", 1, 10.0, stratum="noisy"),
            _run(ORACLE, 1, 10.0), _run(ORACLE, 2, 10.0),
            _run(ORACLE, 1, 10.0, stratum="noisy"),
            _run("mine", 1, 5.0), _run("mine", 2, 7.0),
            _run("mine", 1, 30.0, stratum="noisy")]
    strata = leaderboard(runs).strata["mine"]
    assert strata["nominal"].mean == pytest.approx(0.6)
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
    # A draw is the same person in every stratum, its variant on top.
    people = population(("nominal", "noisy"), (7,))
    assert people[0].values == people[1].values
    scenario = load_scenario(task="one_dof", overrides=people[1].overrides())
    assert scenario.operator.variant == "noisy"
    assert scenario.operator.feedback_delay == people[1].values[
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


def test_the_cost_model_by_hand():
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
    # exhaustive search: 2^3 schedules on 1 seed, then 2 x 2 held-out.
    timing = Timing(0.5, {"fixed 0.4": 2.0, "fixed 0.8": 2.0,
                          ORACLE: 2.0, "q_learning": 3.0})
    assert oracle_installations(preset.oracle) == 8 + 4
    cpu = (12 * (0.5 + 2.0)                      # the oracle's runs
           + 3 * 2 * (0.5 + 2.0) + 2 * (0.5 + 3.0)   # scoring
           + (0.5 + 2 * 3.0))                    # training
    found = estimate(preset, timing, workers=2)
    assert found.cpu == pytest.approx(cpu)
    assert found.installations == planned_installations(preset) == 12 + 8 + 2
    # The oracle's search, then the rest on 2 workers (the chain, 6.5 +
    # 3.5 s, is shorter than half the rest).
    assert found.wall == pytest.approx(12 * 2.5 / 2 + (cpu - 30) / 2)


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


def test_the_tiny_preset_trains_then_scores_every_entry():
    preset = BENCH_PRESETS["tiny"]
    counted = []
    result = run_bench(preset, workers=2, on_done=counted.append)
    runs = result.runs
    names = {"fixed 0.4", "fixed 0.8", "q_learning", ORACLE}
    assert {run.allocator for run in runs} == names
    assert len(runs) == len(names) * 2   # 2 held-out operators x 1 seed
    assert {run.seed for run in runs} == set(preset.eval_seeds)
    assert {run.operator.name for run in runs} == {
        f"nominal-{HELD_OUT_DRAW}", f"nominal-{HELD_OUT_DRAW + 1}"}
    assert set(result.oracle_schedule) <= set(preset.oracle.actions)
    # Every run's installations are counted once (the exhaustive oracle's
    # count is exact, less the held-out runs of an oracle that is the
    # best fixed role, which run once).
    repeated = (len(set(result.oracle_schedule)) == 1) * len(
        preset.oracle.test_seeds)
    assert sum(counted) == planned_installations(preset) - repeated
    rows = list(csv.DictReader(io.StringIO(runs_csv(runs))))
    assert len(rows) == len(runs) * preset.eval_episodes
    assert all(float(row["peak_force"]) > 0 for row in rows)
    assert "operator.feedback_delay" in rows[0]
    phases = {(time.allocator, time.phase) for time in result.times}
    assert ("q_learning", "train") in phases and ("fixed 0.4", "train") \
        not in phases
    assert all(time.cpu_time > 0 for time in result.times
               if time.phase != "oracle")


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
            "score": Job(scenario("seed=100", "learning.mode=frozen"), True,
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
