"""The Gymnasium environment is roledrake's own diagram: a fixed role
through it scores what the runner scores, reset reproduces and reuses the
diagram, and gymnasium's checker accepts it."""

import functools
import os

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from roledrake.config import load_scenario
from roledrake.gym import ENV_ID, RoleAllocationEnv
from roledrake.runner import EpisodeRunner

from conftest import record_watch_times

SHORT = ["task.time_limit=1.0"]


def _episode(env, action, seed):
    env.reset(seed=seed)
    rewards, done = [], False
    while not done:
        _, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        done = terminated or truncated
    return rewards, info


@pytest.mark.slow
@pytest.mark.parametrize("space, action", [
    ("continuous", np.array([0.6])), ("discrete", 3)])  # actions[3] = 0.6
def test_a_fixed_role_through_the_env_scores_as_the_runner(space, action):
    env = gymnasium.make(ENV_ID, task="one_dof", overrides=SHORT,
                         action_space=space)
    rewards, info = _episode(env, action, seed=5)
    runner = EpisodeRunner(load_scenario(task="one_dof", overrides=[
        *SHORT, "allocator.kind=fixed", "learning.fixed_role=0.6", "seed=5",
        "visualization.record=false"]))
    expected = runner.run_episode(0)
    assert info["status"] == expected.status
    assert -sum(rewards) == pytest.approx(expected.oes, rel=1e-9)
    # info names THF and TJerk as episodes.csv does, the integrals.
    assert info["thf_N_s"] == pytest.approx(expected.thf_integral, rel=1e-9)
    assert info["overshoot_m"] == expected.overshoot
    assert info["time_outside_s"] == expected.time_outside
    assert info["tjerk_m_s2"] == pytest.approx(expected.tjerk_integral,
                                               rel=1e-9)
    assert len(rewards) == round(1.0 / 0.01)   # one step per period


def test_reset_with_a_seed_reproduces_and_without_moves_on():
    env = RoleAllocationEnv("one_dof", ["task.time_limit=0.2"])
    first, _ = _episode(env, np.array([0.4]), seed=7)
    again, _ = _episode(env, np.array([0.4]), seed=7)
    assert first == again
    env.reset(seed=7)
    env.reset()                      # the next episode of seed 7
    other = [env.step(np.array([0.4]))[1] for _ in range(20)]
    assert other != first


def test_resets_reuse_the_diagram():
    env = RoleAllocationEnv("one_dof", ["task.time_limit=0.05"])
    diagram = env.runner.system.diagram
    page = os.sysconf("SC_PAGE_SIZE")

    def rss():
        with open("/proc/self/statm") as stream:
            return int(stream.read().split()[1]) * page

    env.reset(seed=0)
    before = rss()
    for _ in range(1000):
        env.reset()
    assert env.runner.system.diagram is diagram
    assert rss() - before < 20e6


def test_gymnasium_accepts_the_env():
    check_env(RoleAllocationEnv("one_dof", SHORT), skip_render_check=True)
    env = RoleAllocationEnv("one_dof", SHORT, action_space="discrete")
    check_env(env, skip_render_check=True)
    observation, _ = env.reset(seed=1)
    assert observation.shape == (5,) and observation[4] == np.float32(0.4)


@pytest.mark.slow
def test_two_workers_under_async_vector_env_step_as_one_env():
    # "spawn": each worker imports pydrake afresh (forking a process that
    # holds Drake's diagrams is not something Drake supports).
    make = functools.partial(RoleAllocationEnv, "one_dof",
                             ["task.time_limit=0.2"])
    envs = gymnasium.vector.AsyncVectorEnv([make, make], context="spawn")
    try:
        envs.reset(seed=[3, 4])
        rewards = [envs.step(np.full((2, 1), 0.6))[1] for _ in range(10)]
    finally:
        envs.close()
    assert rewards[-1][0] != rewards[-1][1]     # two seeds, two episodes
    for column, seed in enumerate((3, 4)):
        single = make()
        single.reset(seed=seed)
        expected = [single.step(np.array([0.6]))[1] for _ in range(10)]
        assert [row[column] for row in rewards] == expected


def test_the_watch_stays_on_the_learning_period_when_stepped():
    """Each step is one ``advance_to`` call, which checks once more at its
    start; the non-finite watch (and the admittance's divergence stop it
    reads) still runs once per learning period, at its multiples (t = 0
    at the first step), as in a run of whole episodes (before, a step
    counter drifted by one tick per call)."""
    env = RoleAllocationEnv("one_dof")
    env.reset(seed=0)
    runner = env.runner
    watched = record_watch_times(runner)
    for _ in range(20):
        env.step(np.array([1.0]))
    period = env.scenario.learning.period
    assert watched == pytest.approx([k * period for k in range(21)],
                                    abs=1e-12)


# Issue 26: step checks its action against the action space.

@pytest.mark.parametrize("space, action, shown", [
    ("continuous", np.array(0.4), "array(0.4)"),          # shape ()
    ("continuous", np.array([0.4, 0.5]), "array([0.4, 0.5])"),  # (2,)
    ("continuous", np.array([np.nan]), "array([nan])"),
    ("continuous", np.array([1.5]), "array([1.5])"),       # above 1
    ("continuous", np.array([0.05]), "array([0.05])"),     # below 0.1
    ("continuous", "0.4", "'0.4'"),
    ("continuous", np.array([True]), "array([ True])"),
    ("discrete", -1, "-1"),
    ("discrete", 6, "6"),
    ("discrete", "2", "'2'"),
    ("discrete", 2.0, "2.0"),
    ("discrete", True, "True"),
    ("discrete", np.array([2]), "array([2])"),
])
def test_step_refuses_an_action_outside_its_space(space, action, shown):
    env = RoleAllocationEnv("one_dof", ["task.time_limit=0.05"],
                            action_space=space)
    env.reset(seed=0)
    time = env.runner.simulator.get_context().get_time()
    with pytest.raises(ValueError, match="is not in the action space") as e:
        env.step(action)
    assert str(e.value).startswith(f"action {shown} (")
    # Refused before anything ran: the episode is where it was.
    assert env.runner.simulator.get_context().get_time() == time


@pytest.mark.parametrize("space, action", [
    ("continuous", np.array([0.4])), ("continuous", np.array([1.0])),
    ("continuous", np.array([0.1], dtype=np.float32)),
    ("continuous", [0.4]), ("discrete", 2), ("discrete", np.int64(5)),
    ("discrete", np.array(0))])
def test_step_takes_every_action_in_its_space(space, action):
    env = RoleAllocationEnv("one_dof", ["task.time_limit=0.05"],
                            action_space=space)
    env.reset(seed=0)
    assert env.action_space.contains(
        np.asarray(action, dtype=env.action_space.dtype))
    env.step(action)


@pytest.mark.parametrize("task", ["one_dof", "arm"])
def test_rgb_array_frames_show_the_installation(task):
    env = gymnasium.make("roledrake/RoleAllocation-v0", task=task,
                         render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for _ in range(50):
        env.step(np.array([0.4], np.float32))
    later = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3
    assert first.shape[2] == 3 and first.shape == later.shape
    assert (first != later).any()      # the panel moved, the clock ran
    env.close()
    plain = gymnasium.make("roledrake/RoleAllocation-v0", task=task)
    plain.reset(seed=0)
    assert plain.render() is None
    plain.close()
    with pytest.raises(ValueError, match="render_mode"):
        RoleAllocationEnv(task=task, render_mode="human")
