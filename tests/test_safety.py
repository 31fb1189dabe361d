"""The commanded motion stays within the admittance limits, a diverging loop
is stopped, and alpha_1 never leaves [0.1, 1]."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain

from roledrake.config import (AdmittanceConfig, LearningConfig,
                              load_scenario)
from roledrake.config.validation import RANGES
from roledrake.runner import EpisodeRunner
from roledrake.systems import AdmittanceController, QLearningRoleAllocator

H = 0.001
LIMITS = dict(max_force=500.0, max_acceleration=5.0, max_speed=0.5,
              max_saturation_time=0.2)


def _simulate(f_h_gain=None, f_h=None, alpha=0.5, until=2.0):
    """An admittance alone, its force constant or a gain on [x_d, xd_d].

    Returns:
        (simulator status, the state after each tick).
    """
    builder = DiagramBuilder()
    admittance = builder.AddNamedSystem("admittance", AdmittanceController(
        dataclasses.replace(AdmittanceConfig(), **LIMITS), [0.1], H))
    if f_h_gain is not None:
        feedback = builder.AddSystem(MatrixGain(np.array([f_h_gain])))
        builder.Connect(admittance.GetOutputPort("desired_motion"),
                        feedback.get_input_port())
        source = feedback.get_output_port()
    else:
        source = builder.AddSystem(ConstantVectorSource([f_h])
                                   ).get_output_port()
    builder.Connect(source, admittance.GetInputPort("f_h"))
    role = builder.AddSystem(ConstantVectorSource([alpha]))
    builder.Connect(role.get_output_port(), admittance.GetInputPort("alpha"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    states = []
    context = admittance.GetMyContextFromRoot(simulator.get_context())

    def monitor(root):
        # What the runner does once per learning period, here every tick.
        states.append(admittance.state(context))
        reason = admittance.stop_reason(context)
        return (EventStatus.ReachedTermination(admittance, reason)
                if reason else EventStatus.DidNothing())

    simulator.set_monitor(monitor)
    status = simulator.AdvanceTo(until)
    return status, np.array(states)


def _assert_within_limits(states):
    x, v, a = states[:, 0], states[:, 1], states[:, 2]
    assert np.all(np.isfinite(states))
    assert np.abs(v).max() <= LIMITS["max_speed"] * (1 + 1e-12)
    assert np.abs(a).max() <= LIMITS["max_acceleration"] * (1 + 1e-12)
    return x


def test_a_pushing_force_is_held_to_the_limits_then_stopped():
    # 1000 N / alpha 0.5 = 2000 N asks for 100 m/s^2; the limits hold it.
    status, states = _simulate(f_h=1000.0)
    _assert_within_limits(states)
    assert status.message().startswith("diverged: admittance at its limits")
    # Saturated from the first tick: stopped once 0.2 s have built up.
    assert status.return_time() == pytest.approx(0.2, abs=1.5 * H)


def test_a_diverging_loop_is_stopped_with_its_state_bounded():
    # Positive feedback f_h = 2000 x: unbounded exponential growth without
    # the limits.
    status, states = _simulate(f_h_gain=[2000.0, 0.0])
    _assert_within_limits(states)
    assert status.message().startswith("diverged")
    assert status.return_time() < 2.0


def test_a_force_within_the_limits_is_not_touched():
    status, states = _simulate(f_h=20.0, until=0.5)
    v = states[-1, 1]
    assert not status.message()
    # M xdd + D xd = 40 N from rest (see test_admittance): the closed form.
    t, tau = 0.5, 20.0 / 100.0
    assert v == pytest.approx(0.4 * (1 - np.exp(-t / tau)), rel=1e-9)
    assert states[:, 4].max() == 0.0   # never saturated


@pytest.mark.parametrize("alpha", [0.05, 1.5, np.nan])
def test_alpha_outside_its_set_stops_the_admittance(alpha):
    status, states = _simulate(f_h=20.0, alpha=alpha)
    expected = ("non-finite: admittance.alpha" if np.isnan(alpha) else
                f"unsafe: admittance.alpha = {alpha} outside [0.1, 1]")
    assert status.message() == f"{expected} at t = 0.000 s"
    np.testing.assert_array_equal(states[-1], [0.1, 0, 0, 0, 0])


def test_the_allocator_refuses_roles_below_a_tenth():
    with pytest.raises(ValueError, match="learning.actions"):
        QLearningRoleAllocator(dataclasses.replace(
            LearningConfig(), actions=[0.05, 0.4], initial_role=0.4), 625)


@pytest.mark.slow
def test_default_limits_do_not_bind_in_a_default_episode():
    def run(*overrides):
        scenario = load_scenario(task="one_dof", overrides=[
            "episodes=1", "task.time_limit=3.0",
            "visualization.record=false", *overrides])
        return EpisodeRunner(scenario).run_episode(0)

    default = run()
    # The largest limits the config accepts: far above any default signal.
    unlimited = run(*(f"admittance.{name}={RANGES['admittance.' + name].high}"
                      for name in ("max_force", "max_acceleration",
                                   "max_speed")))
    assert default.oes == unlimited.oes
    np.testing.assert_array_equal(default.series["desired_position"],
                                  unlimited.series["desired_position"])
