import subprocess
import sys

import pytest

from roledrake.config import (ArmTaskConfig, ConfigError, OneDofTaskConfig,
                              dump_scenario, load_scenario)


def test_defaults_are_the_papers():
    scenario = load_scenario()
    assert isinstance(scenario.task, ArmTaskConfig)
    assert scenario.learning.actions == [0.1, 0.2, 0.4, 0.6, 0.8, 1.0]
    assert scenario.learning.initial_role == 0.4
    assert scenario.learning.learning_rate == 0.95
    assert scenario.learning.discount == 0.9
    assert scenario.learning.period / scenario.time_step == pytest.approx(10)
    assert scenario.episodes == 30
    assert scenario.fuzzy.sets_per_signal == 5


def test_yaml_file_and_overrides(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("task: !OneDofTaskConfig\n  time_limit: 12.0\n"
                    "learning:\n  discount: 0.5\n")
    scenario = load_scenario(path, ["task.target_tolerance=0.02",
                                    "learning.actions=[0.2, 1.0]",
                                    "learning.initial_role=0.2"])
    assert isinstance(scenario.task, OneDofTaskConfig)
    assert scenario.task.time_limit == 12.0
    assert scenario.task.target_tolerance == 0.02
    assert scenario.learning.discount == 0.5
    assert scenario.learning.actions == [0.2, 1.0]


@pytest.mark.parametrize("task, kind", [("one_dof", OneDofTaskConfig),
                                        ("arm", ArmTaskConfig)])
def test_an_untagged_task_section_keeps_the_chosen_task(tmp_path, task,
                                                        kind):
    path = tmp_path / "partial.yaml"
    path.write_text("task:\n  settle_time: 0.25\n")
    scenario = load_scenario(path, task=task)
    assert isinstance(scenario.task, kind)
    assert scenario.task.settle_time == 0.25
    defaults = load_scenario(task=task)
    defaults.task.settle_time = 0.25
    assert dump_scenario(scenario) == dump_scenario(defaults)


def test_dump_round_trips(tmp_path):
    scenario = load_scenario(task="one_dof", overrides=["seed=7"])
    path = tmp_path / "dump.yaml"
    path.write_text(dump_scenario(scenario))
    assert load_scenario(path) == scenario


@pytest.mark.parametrize("override, field", [
    ("metrics.w1=0.7", "metrics.w1"),                       # w1 + w2 != 1
    ("learning.actions=[0.0, 0.5]", "learning.actions[0]"),  # an action of 0
    ("admittance.mass=-2.0", "admittance.mass"),             # negative mass
    ("task.panel_mass=-5.0", "task.panel_mass"),
    ("learning.nonsense=1", "nonsense"),                     # unknown key
    ("learning.period=0.0105", "learning.period"),           # not k ticks
    ("fuzzy.force_range=[60.0, 0.0]", "fuzzy.force_range"),  # unordered
    ("learning.initial_role=0.3", "learning.initial_role"),
    ("learning.frozen=sometimes", "learning.frozen"),
    ("episodes=0", "episodes"),
    ("task.start=[1.0, 2.0]", "task.start"),
    ("operator.feedback_delay=-0.1", "operator.feedback_delay"),
    ("learning.schedule=[0.4, 0.4]", "learning.schedule"),   # not 3 phases
    ("learning.schedule=[0.4, 0.05, 0.4]", "learning.schedule[1]"),
])
def test_bad_values_are_refused_naming_the_field(override, field):
    with pytest.raises(ConfigError, match=field.replace("[", r"\[")):
        load_scenario(overrides=[override])


def test_a_schedule_role_outside_the_actions_range_is_refused():
    with pytest.raises(ConfigError, match=r"learning\.schedule\[2\]: the "
                       r"insertion role .* \[0\.2, 0\.6\] \(got 0\.8\)"):
        load_scenario(task="one_dof", overrides=[
            "learning.actions=[0.2, 0.4, 0.6]", "learning.initial_role=0.4",
            "allocator.kind=schedule", "learning.schedule=[0.2, 0.6, 0.8]"])


def test_unknown_key_in_a_file(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("admittance:\n  mas: 3.0\n")
    with pytest.raises(ConfigError, match="mas"):
        load_scenario(path)


@pytest.mark.parametrize("key, value, new", [
    ("mode", "fixed", "allocator.kind"), ("algorithm", "fuzzy", "fuzzy_q")])
def test_a_removed_learning_field_is_refused_naming_its_successor(
        tmp_path, key, value, new):
    path = tmp_path / "old.yaml"
    path.write_text(f"learning:\n  {key}: {value}\n")
    for source in (["--config", str(path)],
                   ["--set", f"learning.{key}={value}"]):
        result = subprocess.run(
            [sys.executable, "-m", "roledrake", "run", *source,
             "--out", str(tmp_path / "out")], capture_output=True, text=True)
        assert result.returncode == 2
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1, result.stderr
        assert f"learning.{key}: removed; choose the allocator with " \
            "allocator.kind" in lines[0] and new in lines[0]
        assert not (tmp_path / "out").exists()


def test_cli_prints_one_line_and_no_traceback(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "roledrake", "run", "--set",
         "metrics.w2=0.9", "--out", str(tmp_path / "out")],
        capture_output=True, text=True)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "metrics.w1" in lines[0]
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()   # refused before anything ran
