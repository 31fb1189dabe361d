"""Short learning runs on the 1-DOF model and on the arm."""

import json
import subprocess
import sys

import numpy as np
import pytest

from roledrake.config import load_scenario
from roledrake.runner import EpisodeRunner

# Whole learning runs, on the arm too.
pytestmark = pytest.mark.slow

# The arm's panel follows the admittance command within this (m), with the
# previous operator (white noise per tick, fixed impedance).
ARM_TRACKING_TOLERANCE = 0.005
# With the default, physiological and adapting operator, whose coupled
# oscillation makes the command faster: 8.3 mm measured (issue 10).
ARM_TRACKING_TOLERANCE_ADAPTING = 0.01


def _run(task, episodes, *overrides):
    scenario = load_scenario(task=task, overrides=[f"episodes={episodes}",
                                                   *overrides])
    runner = EpisodeRunner(scenario)
    return runner, runner.run()


def test_one_dof_learning_run_carries_the_q_table():
    runner, results = _run("one_dof", 3)
    assert all(r.reached for r in results)
    assert all(np.isfinite(r.oes) and r.oes > 0 for r in results)
    assert all(0.1 <= r.mean_alpha <= 1.0 for r in results)
    runner2 = EpisodeRunner(runner.scenario)
    runner2.run_episode(0)
    q_after_one = runner2.q_table.copy()
    visited = q_after_one != 0
    assert visited.sum() > 10
    # A second episode starts from the first one's table and adds to it.
    runner2.run_episode(1)
    assert (runner2.q_table != 0).sum() >= visited.sum()
    kept = visited & (runner2.q_table == q_after_one)
    assert kept.sum() > 0   # entries not revisited keep their values
    # The allocator's actions are the paper's roles only.
    alphas = np.unique(np.concatenate([r.series["alpha"] for r in results]))
    assert set(np.round(alphas, 6)) <= {0.1, 0.2, 0.4, 0.6, 0.8, 1.0}


def test_same_seed_same_results_and_seeds_differ():
    _, first = _run("one_dof", 2, "seed=3")
    _, again = _run("one_dof", 2, "seed=3")
    _, other = _run("one_dof", 2, "seed=4")
    assert [r.oes for r in first] == [r.oes for r in again]
    np.testing.assert_array_equal(first[1].series["f_h"],
                                  again[1].series["f_h"])
    assert [r.oes for r in first] != [r.oes for r in other]


def test_fixed_role_baseline_holds_alpha():
    _, results = _run("one_dof", 1, "allocator.kind=fixed",
                      "learning.fixed_role=0.8")
    np.testing.assert_array_equal(results[0].series["alpha"], 0.8)


@pytest.mark.slow
@pytest.mark.parametrize("operator, tolerance", [
    (("operator.noise_model=white_per_tick",
      "operator.impedance_adaptation=false"), ARM_TRACKING_TOLERANCE),
    ((), ARM_TRACKING_TOLERANCE_ADAPTING)])
def test_arm_learning_run_tracks_the_admittance_command(operator, tolerance):
    runner, results = _run("arm", 2, *operator)
    for result in results:
        assert result.reached, result.summary()
        series = result.series
        error = np.linalg.norm(series["position"] - series["desired_position"],
                               axis=1)
        assert result.max_tracking_error == error.max()
        # Up to the arrival: at the target a learner's alpha_1 can make
        # the loop oscillate, faster than the arm follows (docs/reference/arm.md).
        moving = series["time"] <= result.completion_time
        assert error[moving].max() < tolerance, error[moving].max()
        start = np.array(runner.scenario.task.start)
        np.testing.assert_allclose(series["position"][0], start, atol=1e-3)
    assert (runner.q_table != 0).any()


def test_cli_run_writes_results(tmp_path):
    out = tmp_path / "out"
    completed = subprocess.run(
        [sys.executable, "-m", "roledrake", "run", "--task", "one_dof",
         "--episodes", "2", "--no-record", "--quiet", "--out", str(out)],
        capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stderr
    for name in ("episodes.csv", "last_episode.csv", "summary.json",
                 "scenario.yaml", "learning_curve.png", "last_episode.png"):
        assert (out / name).stat().st_size > 0, name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["episodes"] == 2
    assert "OES" in completed.stdout
    rows = (out / "episodes.csv").read_text().strip().splitlines()
    assert len(rows) == 3 and rows[0].startswith(
        "episode,thf_N_s,tjerk_m_s2,oes,overshoot_m,time_outside_s,"
        "settling_time_s,completion_time_s")
    assert "THF (N s)" in completed.stdout and "TJerk (m/s^2)" in (
        completed.stdout)
    assert "THF (N)" not in completed.stdout


def test_cli_run_records_html(tmp_path):
    out = tmp_path / "out"
    completed = subprocess.run(
        [sys.executable, "-m", "roledrake", "run", "--task", "one_dof",
         "--episodes", "1", "--set", "task.time_limit=1.0", "--quiet",
         "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stderr
    html = (out / "recording.html").read_text()
    assert html.startswith("<!DOCTYPE html>") or "<html" in html[:200]
    assert "MeshCat.Viewer" in html
    assert len(html) > 1_000_000    # the viewer, the scene and the animation
    assert "roledrake-overlay" in html
    # Drake's INFO line about Meshcat only with --verbose.
    assert "Meshcat listening" not in completed.stderr


def test_measured_jerk_is_close_to_commanded_on_the_one_dof_model():
    runs = {signal: _run("one_dof", 1, "allocator.kind=fixed",
                         f"metrics.jerk_signal={signal}")[1][0]
            for signal in ("commanded", "measured")}
    # The signal is only measured, so the motion is the same ...
    assert runs["measured"].thf == runs["commanded"].thf
    # ... and the 1-DOF panel tracks its command closely, so the two jerks
    # agree to within a few percent (6 % with the defaults).
    assert runs["measured"].tjerk == pytest.approx(runs["commanded"].tjerk,
                                                   rel=0.15)
    assert runs["measured"].tjerk != runs["commanded"].tjerk
