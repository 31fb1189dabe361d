"""Trains a Stable-Baselines3 PPO agent on ``roledrake/RoleAllocation-v0``
and scores the frozen policy with the bench's metrics (docs/guide/rl.md).

Needs the ``rl`` extra (``pip install torch==2.13.0`` first, then
``pip install -e ".[rl]"``). Training: one environment per training
operator of the bench's preset (its training population: every stratum,
the training draws; docs/guide/bench.md), discrete actions
(``learning.actions``). Scoring: the frozen, deterministic policy on every
held-out operator and seed of that preset (1 installation each), beside
the preset's fixed roles and oracle on the same units, through
``roledrake.experiments.leaderboard`` (means, 95 % t intervals and the
paired OES ratios to the best fixed role and to the oracle).

Usage: python scripts/train_sb3.py [--timesteps N] [--preset default|tiny]
           [--out DIR] [--figure PNG] [--workers 2]
"""

import argparse
import csv
import dataclasses
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from roledrake.experiments.bench import (BENCH_PRESETS, BenchRun,
                                         oracle_label, peak_force, run_bench)
from roledrake.experiments.leaderboard import (leaderboard, leaderboard_csv,
                                               leaderboard_markdown, runs_csv)
from roledrake.gym import RoleAllocationEnv
from roledrake.output.io import atomic_write_text
from roledrake.output.plots import plt

# The bench presets' operators and held-out seeds, one installation per
# unit (the machine is shared; docs/guide/rl.md); "tiny" is a smoke run.
PRESETS = {name: dataclasses.replace(BENCH_PRESETS[name], eval_episodes=1)
           for name in ("default", "tiny")}
ENTRY = "PPO (SB3)"


class EpisodeLog(BaseCallback):
    """Records (timestep, operator, OES, status) at each training episode's
    end."""

    def __init__(self, names):
        super().__init__()
        self.names, self.rows = names, []

    def _on_step(self) -> bool:
        for index, done in enumerate(self.locals["dones"]):
            if done:
                info = self.locals["infos"][index]
                self.rows.append((self.num_timesteps, self.names[index],
                                  info["oes"], info["status"]))
        return True


def environment(preset, operator) -> RoleAllocationEnv:
    """The environment of one operator of ``preset`` (discrete roles)."""
    limit = ([f"task.time_limit={preset.time_limit!r}"]
             if preset.time_limit is not None else [])
    return RoleAllocationEnv(preset.task, [*operator.overrides(), *limit],
                             action_space="discrete")


def train(preset, people, timesteps: int, seed: int):
    """PPO on one environment per training operator; returns the model,
    the observation normaliser and the episode log."""
    names = [operator.name for operator in people]
    envs = DummyVecEnv([(lambda operator=operator: environment(preset,
                                                              operator))
                        for operator in people])
    envs.seed(seed)  # environment i starts at training seed seed + i
    normalised = VecNormalize(envs, gamma=0.99)
    model = PPO("MlpPolicy", normalised, n_steps=128, batch_size=256,
                ent_coef=0.01, gamma=0.99, seed=seed, device="cpu",
                verbose=0)
    log = EpisodeLog(names)
    model.learn(total_timesteps=timesteps, callback=log)
    normalised.training = False
    return model, normalised, log.rows


def score(model, normaliser, preset, people):
    """The frozen policy on the held-out units of ``preset``."""
    runs = []
    for operator in people:
        env = environment(preset, operator)
        for seed in preset.eval_seeds:
            episodes = []
            for number in range(preset.eval_episodes):
                observation, _ = (env.reset(seed=seed) if number == 0
                                  else env.reset())
                done = False
                while not done:
                    action, _ = model.predict(
                        normaliser.normalize_obs(observation),
                        deterministic=True)
                    observation, _, terminated, truncated, _ = env.step(
                        int(action))
                    done = terminated or truncated
                result = env.episode_result()
                episodes.append({**result.summary(),
                                 "peak_force": peak_force(result.series)})
            runs.append(BenchRun(ENTRY, operator, seed, episodes))
    return runs


def curve_figure(rows, board, path: Path) -> None:
    """Training OES per episode against timesteps, its running mean, and
    the held-out means of the frozen policy and the best fixed role."""
    steps = np.array([row[0] for row in rows], float)
    oes = np.array([row[2] for row in rows], float)
    figure, ax = plt.subplots(figsize=(7, 4))
    ax.plot(steps, oes, ".", ms=3, alpha=0.35, label="training episode")
    window = 30
    if oes.size >= window:
        ax.plot(steps[window - 1:],
                np.convolve(oes, np.ones(window) / window, "valid"),
                label=f"running mean of {window}")
    for name, style in ((ENTRY, "-."), (board.best_fixed, "--")):
        ax.axhline(board.estimates[name]["oes"].mean, ls=style, color="k"
                   if name == ENTRY else "tab:red",
                   label=f"{name}, held-out mean")
    ax.set(xlabel="environment steps (10 ms each)",
           ylabel="OES (lower is better)",
           title=f"PPO on RoleAllocation-v0 ({len(set(r[1] for r in rows))}"
                 f" operators)")
    ax.legend(fontsize=8)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=120)
    plt.close(figure)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=36_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--preset", choices=sorted(PRESETS),
                        default="default")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("runs/rl-ppo"))
    parser.add_argument("--figure", type=Path,
                        default=Path("docs/images/rl_ppo_curve.png"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    preset = PRESETS[args.preset]
    started = time.perf_counter()
    # The fixed roles are scored (in worker processes) while PPO trains.
    fixed = ThreadPoolExecutor(1).submit(
        run_bench, dataclasses.replace(preset, allocators=()),
        workers=args.workers)
    model, normaliser, rows = train(preset, preset.training_population(),
                                   args.timesteps, args.seed)
    trained = time.perf_counter()
    args.out.mkdir(parents=True, exist_ok=True)
    model.save(args.out / "model.zip")
    normaliser.save(str(args.out / "vecnormalize.pkl"))
    with open(args.out / "training.csv", "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(("timestep", "operator", "oes", "status"))
        writer.writerows(rows)
    runs = score(model, normaliser, preset, preset.held_out_population())
    references = fixed.result()
    runs += references.runs
    board = leaderboard(runs, references.best_fixed)
    table = leaderboard_markdown(board,
                                 oracle_label(references.oracle_schedule))
    for name, text in (("runs.csv", runs_csv(runs)),
                       ("leaderboard.csv", leaderboard_csv(board)),
                       ("leaderboard.md", table)):
        atomic_write_text(args.out / name, text)
    curve_figure(rows, board, args.figure)
    faults = sum(status not in ("reached", "time limit")
                 for *_, status in rows)
    print(table)
    print(f"{len(rows)} training episodes ({faults} ended on a fault), "
          f"{args.timesteps} steps; training {trained - started:.0f} s, "
          f"then scoring {time.perf_counter() - trained:.0f} s (wall; the "
          f"fixed roles ran beside the training)")


if __name__ == "__main__":
    main()
