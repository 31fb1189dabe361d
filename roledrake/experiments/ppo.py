"""The bench's deep-RL entry, ``ppo``: Stable-Baselines3 PPO through
``roledrake/RoleAllocation-v0`` (docs/guide/rl.md).

Trained on the preset's training chain, the installations a tabular
learner trains on, in its order (every training operator on every
training seed, ``train_episodes`` each: the same budget in
installations), with discrete roles (``learning.actions``); then scored
frozen (normaliser fixed, deterministic actions) on every held-out
operator and seed, ``eval_episodes`` installations each: the units every
entry of the board is scored on. ``stable_baselines3`` and ``torch`` (the
``rl`` extra) are imported only when it runs.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import time
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import gymnasium
import numpy as np

from roledrake.config import ConfigError
from roledrake.experiments.bench import (PPO_ENTRY, BenchPreset,
                                         common_overrides, peak_force,
                                         training_links)
from roledrake.gym import RoleAllocationEnv

INSTALL = 'pip install torch==2.13.0, then pip install -e ".[rl]"'
# PPO's settings: SB3's defaults but these (2 x 64 tanh MlpPolicy); a
# rollout of 1024 steps (10.24 s of installation), gamma 0.99 per 10 ms
# step (a horizon of about 1 s).
SETTINGS = {"n_steps": 1024, "batch_size": 256, "ent_coef": 0.01,
            "gamma": 0.99}


def missing() -> Optional[str]:
    """The first of torch and stable_baselines3 that is not installed, or
    None when both are."""
    for name in ("torch", "stable_baselines3"):
        if importlib.util.find_spec(name) is None:
            return name
    return None


def skipped_line(package: str) -> str:
    """The line a bench prints when its optional ``ppo`` row is left out
    for want of ``package``."""
    return (f"bench: the {PPO_ENTRY} row is skipped: {package} is not "
            f"installed (the rl extra: {INSTALL})")


def refusal(package: str) -> ConfigError:
    """The error of a bench asked for ``ppo`` without ``package``."""
    return ConfigError(f"--allocator {PPO_ENTRY}: needs {package}, which "
                       f"is not installed (the rl extra: {INSTALL})")


def _environment(preset: BenchPreset, base: Sequence[str],
                 operator) -> RoleAllocationEnv:
    return RoleAllocationEnv(preset.task, [*common_overrides(preset, base),
                                           *operator.overrides()],
                             action_space="discrete")


class TrainingChain(gymnasium.Env):
    """The training installations of ``preset``, one per episode, in a
    learner's order (:func:`~roledrake.experiments.bench.training_links`,
    ``train_episodes`` of each seed); after the last, the first again."""

    def __init__(self, preset: BenchPreset, base: Sequence[str] = ()):
        links = training_links(preset)
        self._envs = {operator.name: _environment(preset, base, operator)
                      for operator in preset.training_population()}
        self.installations = [(operator.name, seed, number)
                              for operator, seed in links
                              for number in range(preset.train_episodes)]
        first = next(iter(self._envs.values()))
        self.action_space = first.action_space
        self.observation_space = first.observation_space
        scenario = first.scenario
        # Steps an installation can take at most (it is truncated at
        # task.time_limit).
        self.max_steps = math.ceil(scenario.task.time_limit
                                   / scenario.learning.period) + 1
        self._next, self._env = 0, first

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        name, unit_seed, number = self.installations[
            self._next % len(self.installations)]
        self._next += 1
        self._env = self._envs[name]
        return (self._env.reset(seed=unit_seed) if number == 0
                else self._env.reset())

    def step(self, action):
        return self._env.step(action)


def score(policy: Callable[[np.ndarray], int], preset: BenchPreset,
          base: Sequence[str] = ()) -> List[List[Dict[str, object]]]:
    """The episodes' figures of ``policy`` (observation -> action index)
    on each held-out unit of ``preset``, operator by operator, seed by
    seed: as a scored bench run's (``EpisodeResult.summary`` and
    ``peak_force``, N)."""
    units = []
    for operator in preset.held_out_population():
        env = _environment(preset, base, operator)
        for seed in preset.eval_seeds:
            episodes = []
            for number in range(preset.eval_episodes):
                observation, _ = (env.reset(seed=seed) if number == 0
                                  else env.reset())
                done = False
                while not done:
                    observation, _, terminated, truncated, _ = env.step(
                        policy(observation))
                    done = terminated or truncated
                result = env.episode_result()
                episodes.append({**result.summary(),
                                 "peak_force": peak_force(result.series)})
            units.append(episodes)
    return units


def train(preset: BenchPreset, base: Sequence[str] = (), seed: int = 0,
          settings: Optional[Dict[str, float]] = None):
    """PPO on :class:`TrainingChain` for exactly its installations, on
    one torch thread; ``settings`` replace some of :data:`SETTINGS`.

    Returns:
        (model, normaliser, installations trained); a last rollout cut
        short by the budget is not learned from.
    """
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    torch.set_num_threads(1)
    chain = TrainingChain(preset, base)
    budget = len(chain.installations)

    class Budget(BaseCallback):
        """Stops once ``budget`` installations have ended."""

        def __init__(self):
            super().__init__()
            self.ended = 0

        def _on_step(self) -> bool:
            self.ended += int(np.sum(self.locals["dones"]))
            return self.ended < budget

    parameters = {**SETTINGS, **(settings or {})}
    normaliser = VecNormalize(DummyVecEnv([lambda: chain]),
                              gamma=parameters["gamma"])
    model = PPO("MlpPolicy", normaliser, seed=seed, device="cpu",
                verbose=0, **parameters)
    stop = Budget()
    model.learn(total_timesteps=budget * chain.max_steps, callback=stop)
    normaliser.training = False
    return model, normaliser, stop.ended


@dataclasses.dataclass
class PPORun:
    """What :func:`bench_entry` returns: the episodes of each held-out
    unit (as :func:`score` orders them), the installations trained and
    scored, and the CPU and wall times (s) of training and scoring."""

    units: List[List[Dict[str, object]]]
    trained: int
    train_cpu: float
    train_wall: float
    score_cpu: float
    score_wall: float

    @property
    def installations(self) -> int:
        """Installations run, training and scoring."""
        return self.trained + sum(len(unit) for unit in self.units)


def bench_entry(preset: BenchPreset, base: Tuple[str, ...] = (),
                seed: int = 0) -> PPORun:
    """Trains PPO on ``preset``'s training chain and scores it frozen on
    its held-out units."""
    wall, cpu = time.perf_counter(), time.process_time()
    model, normaliser, trained = train(preset, base, seed)
    train_wall, train_cpu = (time.perf_counter() - wall,
                             time.process_time() - cpu)

    def policy(observation: np.ndarray) -> int:
        action, _ = model.predict(normaliser.normalize_obs(observation),
                                  deterministic=True)
        return int(action)

    units = score(policy, preset, base)
    return PPORun(units, trained, train_cpu, train_wall,
                  time.process_time() - cpu - train_cpu,
                  time.perf_counter() - wall - train_wall)
