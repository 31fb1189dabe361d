"""The bench's PPO entry (roledrake.experiments.ppo): trained on the
learners' installations, scored on the board's units; skipped in one line
without the rl extra, refused in one line when asked for."""

import dataclasses
import math

import numpy as np
import pytest

from roledrake.app.cli import main
from roledrake.config import dump_scenario, load_scenario
from roledrake.experiments import bench_command, ppo
from roledrake.experiments.bench import (BENCH_PRESETS, PPO_ENTRY,
                                         bench_run, common_overrides,
                                         fixed_entry, planned_installations,
                                         run_bench, scoring_installations,
                                         training_installations,
                                         training_links)

TINY = BENCH_PRESETS["tiny"]
ROLE = 0.4


def _fixed_episodes(preset, operator, seed, episodes):
    """The figures of fixed ``ROLE`` on one unit, run as the bench runs
    it."""
    scenario = load_scenario(task=preset.task, overrides=[
        *common_overrides(preset, ()), *fixed_entry(ROLE).overrides,
        *operator.overrides(), f"seed={seed}", f"episodes={episodes}"])
    return bench_run(dump_scenario(scenario), None, True).episodes


def _index(preset) -> int:
    actions = load_scenario(task=preset.task).learning.actions
    return list(actions).index(ROLE)


def test_a_policy_is_scored_on_the_units_of_every_entry():
    preset = dataclasses.replace(TINY, eval_episodes=2)
    index = _index(preset)
    units = ppo.score(lambda observation: index, preset)
    held_out = [(operator, seed) for operator in preset.held_out_population()
                for seed in preset.eval_seeds]
    assert len(units) == len(held_out) == 2
    for (operator, seed), episodes in zip(held_out, units):
        expected = _fixed_episodes(preset, operator, seed, 2)
        for key in ("oes", "thf_integral", "tjerk_integral", "peak_force"):
            assert [episode[key] for episode in episodes] == pytest.approx(
                [episode[key] for episode in expected], rel=1e-9), key
        # The second installation is not the first again.
        assert episodes[0]["oes"] != episodes[1]["oes"]


def test_the_training_chain_is_the_learners_budget_in_their_order():
    preset = dataclasses.replace(TINY, strata=("nominal", "noisy"),
                                 train_episodes=2)
    chain = ppo.TrainingChain(preset)
    assert len(chain.installations) == training_installations(preset) == 4
    index, costs = _index(preset), []
    for _ in chain.installations:
        chain.reset()
        rewards, done = [], False
        while not done:
            _, reward, terminated, truncated, _ = chain.step(index)
            rewards.append(reward)
            done = terminated or truncated
        costs.append(-math.fsum(rewards))
    expected = [episode["oes"] for operator, seed in training_links(preset)
                for episode in _fixed_episodes(preset, operator, seed, 2)]
    assert costs == pytest.approx(expected, rel=1e-9)


def _missing(monkeypatch, package):
    monkeypatch.setattr(ppo, "missing", lambda: package)


def test_without_the_rl_extra_the_default_board_skips_ppo_in_one_line(
        monkeypatch, capsys):
    default = BENCH_PRESETS["default"]
    _missing(monkeypatch, "torch")
    preset = bench_command.with_optional(default, [])
    assert preset.allocators == default.allocators
    assert planned_installations(preset) == planned_installations(default)
    [line] = capsys.readouterr().out.splitlines()
    assert line == ppo.skipped_line("torch")
    assert "ppo row is skipped" in line and '".[rl]"' in line
    _missing(monkeypatch, None)
    preset = bench_command.with_optional(default, [])
    assert preset.allocators == (*default.allocators, PPO_ENTRY)
    assert capsys.readouterr().out == ""
    assert planned_installations(preset) == (
        planned_installations(default) + training_installations(default)
        + len(default.held_out_population()) * len(default.eval_seeds)
        * default.eval_episodes)


def _refused(tmp_path, capsys) -> str:
    status = main(["bench", "--preset", "tiny", "--allocator", PPO_ENTRY,
                   "--out", str(tmp_path / "bench")])
    assert status == 2
    assert not (tmp_path / "bench" / "runs.csv").exists()
    [line] = capsys.readouterr().err.strip().splitlines()
    return line


def test_asking_for_ppo_without_its_package_is_refused_in_one_line(
        monkeypatch, tmp_path, capsys):
    _missing(monkeypatch, "stable_baselines3")
    assert _refused(tmp_path, capsys) == (
        "roledrake: error: --allocator ppo: needs stable_baselines3, which "
        "is not installed (the rl extra: " + ppo.INSTALL + ")")


@pytest.mark.skipif(ppo.missing() is None,
                    reason="the rl extra is installed here")
def test_asking_for_ppo_here_without_the_rl_extra_is_refused(tmp_path,
                                                             capsys):
    line = _refused(tmp_path, capsys)
    assert line.startswith("roledrake: error: --allocator ppo: needs ")
    assert ppo.missing() in line


@pytest.mark.slow
def test_ppo_learns_from_exactly_the_training_installations():
    pytest.importorskip("stable_baselines3",
                        reason="needs the rl extra (torch, SB3)")
    small = {"n_steps": 32, "batch_size": 32}
    model, _, trained = ppo.train(TINY, settings=small)
    assert trained == training_installations(TINY) == 2
    # Rollouts of 32 steps in two 1 s installations: updates were made.
    assert model._n_updates > 0
    # The same seed trains the same policy.
    again, _, _ = ppo.train(TINY, settings=small)
    for name, value in model.policy.state_dict().items():
        assert (again.policy.state_dict()[name] == value).all(), name
    other, _, _ = ppo.train(TINY, seed=1, settings=small)
    assert any((other.policy.state_dict()[name] != value).any()
               for name, value in model.policy.state_dict().items())


@pytest.mark.slow
def test_the_tiny_bench_with_ppo_puts_a_finite_ppo_row_on_the_board(
        tmp_path, monkeypatch):
    pytest.importorskip("stable_baselines3",
                        reason="needs the rl extra (torch, SB3)")
    from roledrake.experiments.leaderboard import leaderboard
    monkeypatch.setenv("ROLEDRAKE_CACHE", str(tmp_path))
    preset = dataclasses.replace(TINY, allocators=(*TINY.allocators,
                                                   PPO_ENTRY))
    counted, planned = [], planned_installations(preset)
    # PPO's 2 training and 2 scored installations are counted too.
    assert planned == planned_installations(TINY) + 4
    result = run_bench(preset, workers=1, on_done=counted.append,
                       ppo_entry=ppo.bench_entry)
    assert sum(counted) == planned
    deep = [run for run in result.runs if run.allocator == PPO_ENTRY]
    fixed = [run for run in result.runs if run.allocator == "fixed 0.4"]
    assert [(run.operator, run.seed) for run in deep] == [
        (run.operator, run.seed) for run in fixed]
    board = leaderboard(result.runs, result.best_fixed)
    assert np.isfinite(board.estimates[PPO_ENTRY]["oes"].mean)
    # Finite wherever the fixed role's figure is (a 1 s installation
    # reaches no target: it has no settling or completion time).
    for quantity, estimate in board.estimates["fixed 0.4"].items():
        if np.isfinite(estimate.mean):
            assert np.isfinite(board.estimates[PPO_ENTRY][quantity].mean), \
                quantity
    phases = {(time.allocator, time.phase): time.episodes
              for time in result.times}
    assert phases[(PPO_ENTRY, "train")] == training_installations(TINY)
    assert phases[(PPO_ENTRY, "score")] == 2


def test_the_cost_estimate_counts_the_ppo_row_as_one_run():
    from roledrake.experiments.bench_cost import Timing, estimate
    default = BENCH_PRESETS["default"]
    timing = Timing(0.5, {"fixed 0.4": 1.0, PPO_ENTRY: 3.0})
    without = estimate(default, timing, 2)
    deep = estimate(dataclasses.replace(
        default, allocators=(*default.allocators, PPO_ENTRY)), timing, 2)
    installations = (training_installations(default)
                     + scoring_installations(default))
    assert deep.installations == without.installations + installations
    assert deep.runs == without.runs + 1
    assert deep.cpu == pytest.approx(without.cpu + 3.0 * installations)


def test_a_preset_with_ppo_needs_its_entry_handed_in():
    preset = dataclasses.replace(TINY, allocators=(*TINY.allocators,
                                                   PPO_ENTRY))
    with pytest.raises(ValueError, match="ppo_entry"):
        run_bench(preset, workers=1)
