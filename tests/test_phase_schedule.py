"""The phase-scheduled role (allocator.kind: schedule): the task phases at
hand-checked points, the role it holds per phase, phases that only advance,
and its identity with a fixed role when constant."""

import subprocess
import sys

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from roledrake.config import (ArmTaskConfig, LearningConfig,
                              OneDofTaskConfig, load_scenario)
from roledrake.runner import EpisodeRunner
from roledrake.systems import PhaseScheduledRoleAllocator
from roledrake.task import APPROACH, INSERTION, TRANSPORT, TaskGeometry
from tests.conftest import step_discrete


@pytest.mark.parametrize("position, phase", [
    (0.0, TRANSPORT),     # the start
    (1.04, TRANSPORT),    # 0.16 m before the entrance (1.2 m)
    (1.06, APPROACH),     # 0.14 m before it: within 0.15 m
    (1.199, APPROACH),
    (1.2, INSERTION),     # the entrance: the opening begins
    (1.5, INSERTION),     # the target
    (1.52, INSERTION),    # the overshoot allowance ends at 1.52 m
    (1.53, TRANSPORT),    # past the back stop and 0.33 m from the entrance
])
def test_one_dof_phases(position, phase):
    assert TaskGeometry(OneDofTaskConfig()).phase([position]) == phase


@pytest.mark.parametrize("position, phase", [
    ((1.45, -0.95, 1.2), TRANSPORT),   # the start
    ((1.46, 0.0, 1.2), TRANSPORT),     # past the entrance in x, 0.25 m off
    ((1.45, 0.12, 1.2), APPROACH),     # 0.13 m before the entrance in y
    ((1.44, 0.25, 1.2), APPROACH),     # at the entrance, 1 cm short in x
    ((1.46, 0.25, 1.22), INSERTION),   # inside, 2 cm off the axis
    ((1.46, 0.25, 1.24), APPROACH),    # 4 cm off: outside the 3 cm opening
])
def test_arm_phases(position, phase):
    assert TaskGeometry(ArmTaskConfig()).phase(position) == phase


def _allocator(schedule):
    config = LearningConfig(schedule=list(schedule))
    system = PhaseScheduledRoleAllocator(config, 4,
                                         TaskGeometry(OneDofTaskConfig()))
    return system, system.CreateDefaultContext()


def _after_step(system, context, position):
    system.GetInputPort("panel_state").FixValue(context, [position, 0.0])
    step_discrete(system, context)
    return (system.GetOutputPort("alpha").Eval(context)[0],
            system.GetOutputPort("phase").Eval(context)[0])


def test_it_holds_each_phases_role_and_phases_only_advance():
    system, context = _allocator([0.2, 0.6, 1.0])
    # The role is the start's phase's before the first step.
    assert system.GetOutputPort("alpha").Eval(context)[0] == 0.2
    assert (system.GetUniquePeriodicDiscreteUpdateAttribute().period_sec()
            == LearningConfig().period)
    assert _after_step(system, context, 0.5) == (0.2, TRANSPORT)
    assert _after_step(system, context, 1.1) == (0.6, APPROACH)
    assert _after_step(system, context, 0.9) == (0.6, APPROACH)  # stays
    assert _after_step(system, context, 1.3) == (1.0, INSERTION)
    assert _after_step(system, context, 1.1) == (1.0, INSERTION)


def test_it_can_skip_a_phase():
    system, context = _allocator([0.2, 0.6, 1.0])
    assert _after_step(system, context, 1.25) == (1.0, INSERTION)


def test_a_non_finite_panel_state_stops_the_episode():
    system, _ = _allocator([0.2, 0.6, 1.0])
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("panel_state").FixValue(context, [np.nan, 0.0])
    status = simulator.AdvanceTo(0.05)
    assert "non-finite: role_allocator.panel_state" in status.message()
    assert system.GetOutputPort("alpha").Eval(context)[0] == 0.2


def _episode(task, overrides, time_limit):
    scenario = load_scenario(task=task, overrides=[
        *overrides, "episodes=1", "visualization.record=false",
        f"task.time_limit={time_limit}"])
    return EpisodeRunner(scenario).run_episode(0)


def test_a_constant_schedule_is_the_fixed_role_bit_for_bit():
    fixed = _episode("one_dof", ["allocator.kind=fixed",
                                 "learning.fixed_role=0.6"], 3.0)
    constant = _episode("one_dof", ["allocator.kind=schedule",
                                    "learning.schedule=[0.6, 0.6, 0.6]"],
                        3.0)
    # repr round-trips floats exactly (and NaN, the unreached completion
    # time, equals itself there).
    assert repr(constant.summary()) == repr(fixed.summary())
    assert np.array_equal(constant.series["f_h"], fixed.series["f_h"])


@pytest.mark.slow
def test_an_episode_switches_at_the_phase_boundaries():
    result = _episode("one_dof", ["allocator.kind=schedule",
                                  "learning.schedule=[0.2, 0.6, 0.4]"], 30.0)
    assert result.reached
    alpha, position = result.series["alpha"], result.series["position"][:, 0]
    switches = np.flatnonzero(np.diff(alpha)) + 1
    assert alpha[0] == 0.2
    assert list(alpha[switches]) == [0.6, 0.4]
    # Logged every 10 ms, the learning period: the role switches at most one
    # period after the first logged position past each boundary (0.15 m
    # before the entrance at 1.2 m, then the entrance).
    for switch, boundary in zip(switches, (1.2 - 0.15, 1.2)):
        crossed = int(np.argmax(position >= boundary))
        assert switch - crossed in (0, 1)


def test_cli_refuses_a_bad_schedule_in_one_line(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "roledrake", "run", "--task", "one_dof",
         "--set", "allocator.kind=schedule", "--set",
         "learning.schedule=[0.4, 0.4, 1.5]", "--out", str(tmp_path / "o")],
        capture_output=True, text=True)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "learning.schedule[2]" in lines[0]
