"""The allocator contract: a user's allocator, named "module:factory" from
outside the package, runs through `roledrake run`, `run_sweep` and
`roledrake bench`; a bad one
is refused with one line naming allocator.kind; allocators without learned
state run, checkpoint and write their run folder."""

import os
import re
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from roledrake.app.checkpoint import decode, encode, run_state
from roledrake.config import ConfigError, load_scenario
from roledrake.output.results import EpisodeResult, load
from roledrake.runner import EpisodeRunner
from roledrake.sweep import run_sweep
from roledrake.systems.contract import LOOP_SIGNALS, LearningAllocator

GUIDE = Path(__file__).parents[1] / "docs" / "guide" / "allocators.md"
SHORT = ["task.time_limit=1.0", "visualization.record=false"]
THRESHOLD = ["allocator.kind=threshold_allocator:make",
             "allocator.params.limit=15", "allocator.params.low=0.4",
             "allocator.params.high=0.8"]
# Broken allocators, one per way to break the contract.
BROKEN = Path(__file__).parent / "data" / "allocators"


def _readme_allocator() -> str:
    section = GUIDE.read_text().split("## Bring your own allocator")[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


@pytest.fixture
def user_path(tmp_path, monkeypatch):
    """A folder outside the package holding the guide's allocator, and
    the broken ones' folder, on sys.path (for forked workers) and
    PYTHONPATH."""
    folder = tmp_path / "user"
    folder.mkdir()
    (folder / "threshold_allocator.py").write_text(_readme_allocator())
    for path in (BROKEN, folder):
        monkeypatch.syspath_prepend(str(path))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(
        [str(folder), str(BROKEN), os.environ.get("PYTHONPATH", "")]))
    return folder


def test_the_readme_allocator_is_under_twenty_lines():
    lines = [line for line in _readme_allocator().splitlines()
             if line.strip()]
    assert len(lines) < 20
    # No roledrake name at all, so none of its private ones.
    assert not any("roledrake" in line for line in lines)


@pytest.mark.slow
def test_a_user_allocator_runs_through_the_command_and_a_sweep(
        user_path, tmp_path):
    out = tmp_path / "run"
    subprocess.run(
        [sys.executable, "-m", "roledrake", "run", "--task", "one_dof",
         "--episodes", "2", "--seed", "3", "--quiet", "--out", str(out),
         *(arg for item in SHORT + THRESHOLD for arg in ("--set", item))],
        check=True, capture_output=True, cwd=tmp_path)
    saved = load(out)
    alphas = np.concatenate([result.series["alpha"]
                             for result in saved.episodes])
    # It switches between its two roles, and only those.
    assert set(np.round(alphas, 9)) == {0.4, 0.8}
    scenario = load_scenario(task="one_dof",
                             overrides=[*SHORT, *THRESHOLD, "episodes=2",
                                        "seed=3"])
    with ProcessPoolExecutor(1) as pool:
        [swept] = run_sweep([scenario], executor=pool)
    assert [e["oes"] for e in swept.episodes] == pytest.approx(
        [r.oes for r in saved.episodes], rel=1e-9)
    assert swept.q_table.size == 0   # it learns nothing


@pytest.mark.parametrize("factory, message", [
    ("nowhere:make", "cannot import 'nowhere'"),
    ("broken_allocators:missing", "has no callable 'missing'"),
    ("broken_allocators:raises", "raised RuntimeError: no gain given"),
    ("broken_allocators:not_a_system", "returned float, not a Drake System"),
    ("broken_allocators:no_alpha", "has no output port 'alpha'"),
    ("broken_allocators:unknown_input", "declares input 'force', not a loop "
                                        "signal; the loop has ["),
    ("broken_allocators:too_firm", "gives alpha = 1.5 outside [0.1, 1]"),
])
def test_a_broken_allocator_is_refused_in_one_line(user_path, factory,
                                                   message):
    scenario = load_scenario(task="one_dof", overrides=[
        *SHORT, f"allocator.kind={factory}"])
    with pytest.raises(ConfigError) as error:
        EpisodeRunner(scenario)
    text = str(error.value)
    assert text.startswith("allocator.kind: ") and message in text
    assert "\n" not in text


def test_an_alpha_leaving_the_range_stops_the_episode(user_path):
    scenario = load_scenario(task="one_dof", overrides=[
        *SHORT, "allocator.kind=broken_allocators:wanders"])
    result = EpisodeRunner(scenario).run_episode(0)
    # The admittance refuses it, the tick it happens.
    assert result.status.startswith("unsafe: admittance.alpha = 1.000")
    assert result.status.endswith("outside [0.1, 1] at t = 0.157 s")


@pytest.mark.slow
def test_the_command_names_the_field_of_a_broken_allocator(user_path,
                                                           tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "roledrake", "run", "--task", "one_dof",
         "--quiet", "--out", str(tmp_path / "run"), "--set",
         "allocator.kind=broken_allocators:unknown_input"],
        capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 2
    [line] = done.stderr.strip().splitlines()
    assert line.startswith("roledrake: error: allocator.kind: ")
    assert all(name in line for name in LOOP_SIGNALS)


def test_an_unknown_built_in_kind_is_refused_before_building():
    with pytest.raises(ConfigError, match=r"^allocator.kind: must be one of"):
        load_scenario(task="one_dof", overrides=["allocator.kind=qlearn"])


def test_the_fixed_role_equals_a_q_table_of_one_action():
    """allocator.kind fixed builds a constant source without features,
    encoder or Q-table: same figures as the tabular allocator whose only
    action is that role."""
    role = ["learning.fixed_role=0.6", "episodes=2", "learning.actions=[0.6]",
            "learning.initial_role=0.6"]
    plain = EpisodeRunner(load_scenario(task="one_dof", overrides=[
        *SHORT, *role, "allocator.kind=fixed"]))
    tabular = EpisodeRunner(load_scenario(task="one_dof", overrides=[
        *SHORT, *role, "allocator.kind=q_learning"]))
    assert plain.system.encoder is None and plain.system.features is None
    assert not isinstance(plain.system.allocator, LearningAllocator)
    assert isinstance(tabular.system.allocator, LearningAllocator)
    for a, b in zip(plain.run(), tabular.run()):
        assert (a.oes, a.thf, a.tjerk) == (b.oes, b.thf, b.tjerk)


def test_an_allocator_without_learned_state_checkpoints_and_resumes():
    scenario = load_scenario(task="one_dof", overrides=[
        *SHORT, "allocator.kind=fixed", "episodes=2"])
    runner = EpisodeRunner(scenario)
    first = runner.run(episodes=1)
    state = decode(encode(run_state(scenario, first, runner.q_table)))
    assert state.q_table.size == 0
    resumed = EpisodeRunner(scenario, q_table=state.q_table)
    [second] = resumed.run(start=1)
    assert isinstance(second, EpisodeResult) and second.episode == 1
    with pytest.raises(ValueError, match="learns nothing"):
        EpisodeRunner(scenario, q_table=np.zeros((625, 6)))


@pytest.mark.slow
def test_a_user_allocator_goes_on_the_bench(user_path, tmp_path):
    params = [arg for item in THRESHOLD[1:] for arg in ("--set", item)]
    subprocess.run(
        [sys.executable, "-m", "roledrake", "bench", "--preset", "tiny",
         "--allocator", "threshold_allocator:make", *params, "--out",
         str(tmp_path / "bench")], check=True, capture_output=True,
        cwd=tmp_path)
    rows = (tmp_path / "bench" / "runs.csv").read_text().splitlines()
    mine = [row for row in rows if row.startswith("threshold_allocator:")]
    assert len(mine) == 2              # two operators, one held-out seed
    board = (tmp_path / "bench" / "leaderboard.md").read_text()
    assert "| threshold_allocator:make |" in board


@pytest.mark.parametrize("task, axes", [("one_dof", 1), ("arm", 3)])
def test_a_factory_that_declares_them_gets_the_period_and_the_axes(
        tmp_path, monkeypatch, task, axes):
    (tmp_path / "declaring.py").write_text(
        "from roledrake.systems.fixed_role import FixedRole\n"
        "seen = []\n"
        "def make(config, time_step, period, axes):\n"
        "    seen.append((time_step, period, axes))\n"
        "    return FixedRole([0.5] * axes)\n"
        "def plain(config, time_step):\n"
        "    return FixedRole(0.5)\n"
        "def keywords(config, time_step, **more):\n"
        "    seen.append(more)\n"
        "    return FixedRole(0.5)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    import declaring
    declaring.seen.clear()   # imported once for both cases
    from roledrake.systems.registry import make_allocator
    for name in ("make", "plain", "keywords"):
        scenario = load_scenario(task=task, overrides=[
            f"allocator.kind=declaring:{name}", "learning.period=0.02"])
        system = make_allocator(scenario)
        assert system.GetOutputPort("alpha").size() in (1, axes)
    assert declaring.seen == [(0.001, 0.02, axes),
                              {"period": 0.02, "axes": axes}]
