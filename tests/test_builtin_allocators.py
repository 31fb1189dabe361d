"""The fixed role, force adaptation, the oscillation guard and roledrake's
own learner, checked against numbers worked out by hand from their laws
(docs/guide/allocators.md)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from roledrake.config import (ForceAdaptationConfig, FuzzyConfig,
                              LearningConfig, OscillationGuardConfig,
                              RoleLearnerConfig)
from roledrake.systems.allocator import QLearningRoleAllocator
from roledrake.systems.contract import LearningAllocator
from roledrake.systems.fixed_role import FixedRole
from roledrake.systems.force_adaptation import ForceAdaptationAllocator
from roledrake.systems.oscillation_guard import OscillationGuard
from roledrake.systems.role_learner import RoleLearner

from conftest import step_discrete

H = 0.001  # s


def _alpha_after(system, force: float, time: float) -> float:
    """alpha_1 after ``time`` s of a constant force (N) on input f_h."""
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("f_h").FixValue(context, [force])
    simulator.AdvanceTo(time)
    return system.GetOutputPort("alpha").Eval(context)[0]


def test_the_fixed_role_holds_its_value():
    role = FixedRole(0.6)
    assert role.GetOutputPort("alpha").Eval(
        role.CreateDefaultContext())[0] == 0.6
    assert role.num_input_ports() == 0
    assert not isinstance(role, LearningAllocator)


def test_force_adaptation_two_ticks_by_hand():
    config = ForceAdaptationConfig(force_low=5.0, force_high=40.0,
                                   time_constant=0.5, cutoff=100.0)
    system = ForceAdaptationAllocator(config, 0.4, 0.1, 1.0, 1, H)
    # Tick 1 sees the filter's zero state: target = low = 0.1.
    gain = H / 0.5
    alpha_1 = 0.4 + gain * (0.1 - 0.4)                     # 0.3994
    # The filter after one tick: (1 - exp(-2 pi 100 h)) 30 N = 13.9954 N.
    filtered = (1 - math.exp(-2 * math.pi * 100 * H)) * 30.0
    target = 0.1 + 0.9 * (filtered - 5.0) / 35.0            # 0.33130
    alpha_2 = alpha_1 + gain * (target - alpha_1)          # 0.399264
    assert alpha_2 == pytest.approx(0.399264, abs=1e-6)
    assert _alpha_after(system, 30.0, 2 * H) == pytest.approx(alpha_2,
                                                             rel=1e-12)


def test_force_adaptation_settles_on_its_target():
    config = ForceAdaptationConfig()   # 5..40 N, tau 0.5 s
    system = ForceAdaptationAllocator(config, 0.4, 0.1, 1.0, 1, H)
    # 30 N: 0.1 + 0.9 x 25 / 35 = 0.742857; after 10 tau within e^-10.
    assert _alpha_after(system, 30.0, 5.0) == pytest.approx(0.742857,
                                                            abs=1e-4)
    # Below force_low the human's share sinks to the lowest role.
    assert _alpha_after(system, 2.0, 5.0) == pytest.approx(0.1, abs=1e-4)


def _guard(inner):
    config = OscillationGuardConfig(enabled=True, band_cutoff=2.0,
                                    window=0.05, threshold=2.0,
                                    raised_role=1.0)
    return OscillationGuard(inner, config, 1, H)


def test_the_guard_raises_alpha_on_a_force_step_then_lets_go():
    guard = _guard(FixedRole(0.4))
    # Tick 1: the band holds the whole 30 N step (the filter starts at 0):
    # mean square (h / window) 30^2 = 18 N^2 > 2^2, so alpha_1 = 1.
    assert _alpha_after(guard, 30.0, H) == 1.0
    # A steady push is not an oscillation: the band decays (2 Hz filter,
    # 0.05 s window), and the inner role comes back.
    assert _alpha_after(guard, 30.0, 3.0) == 0.4


def test_the_guard_passes_the_inner_learned_state():
    inner = QLearningRoleAllocator(LearningConfig(), 4)
    guard = _guard(inner)
    assert isinstance(guard, LearningAllocator)
    context = guard.CreateDefaultContext()
    table = np.arange(24.0).reshape(4, 6)
    guard.set_learned_state(context, table)
    np.testing.assert_array_equal(guard.get_learned_state(context), table)
    assert {guard.get_input_port(i).get_name() for i in range(
        guard.num_input_ports())} == {"f_h", "fuzzy_state", "cost",
                                      "uniform"}
    fixed = _guard(FixedRole(0.4))
    assert fixed.get_learned_state(fixed.CreateDefaultContext()).size == 0


def _learner():
    learner = RoleLearner(RoleLearnerConfig(), LearningConfig(),
                          FuzzyConfig())
    return learner, learner.CreateDefaultContext()


def _feed(learner, context, cost, force=0.0, uniform=(0.5, 0.9)):
    learner.GetInputPort("signals").FixValue(context, [force, 0, 0, 0])
    learner.GetInputPort("cost").FixValue(context, [cost])
    learner.GetInputPort("uniform").FixValue(context, list(uniform))
    step_discrete(learner, context)
    return learner.GetOutputPort("alpha").Eval(context)[0]


def test_the_role_learner_by_hand():
    learner, context = _learner()
    # Features 0: force set 0, rate set 1 (of 3 on [-200, 200]), position
    # and acceleration set 0: fuzzy state ((0 x 3 + 1) x 3 + 0) x 3 + 0
    # = 9; role 0.4 is index 2 of the six sorted roles: s = 9 x 6 + 2.
    s = 56
    q = learner.get_learned_state(context)
    assert q.shape == (81 * 6, 3) and list(q[s]) == [0.0, 0.5, 0.0]
    gamma = 0.5 ** 0.01                       # discount per 10 ms step
    assert _feed(learner, context, 10.0) == 0.4   # s0 seen, role kept
    # keep (the prior 0.5) again; Q(s, keep) += 0.2 (-6 + gamma 0.5 - 0.5)
    assert _feed(learner, context, 16.0) == 0.4
    keep = 0.5 + 0.2 * (-6 + gamma * 0.5 - 0.5)
    assert learner.get_learned_state(context)[s, 1] == pytest.approx(
        keep, rel=1e-12)
    # Q(s) = [0, -0.70, 0]: a tie of down and up, the pick 0.9 takes up;
    # the target bootstraps on Q(s, up) = 0: keep += 0.2 (-4 - keep).
    assert _feed(learner, context, 20.0) == 0.6
    keep += 0.2 * (-4 - keep)
    assert learner.get_learned_state(context)[s, 1] == pytest.approx(keep)
    # In s + 1 (role 0.6) keep; the step up paid 1 for the cost and 1
    # for the switch: Q(s, up) = 0.2 (-2 + gamma 0.5).
    assert _feed(learner, context, 21.0) == 0.6
    up = learner.get_learned_state(context)[s, 2]
    assert up == pytest.approx(0.2 * (-2 + gamma * 0.5), rel=1e-12)


def test_the_role_learner_reads_filtered_features():
    learner, context = _learner()
    _feed(learner, context, 0.0, force=0.0)
    # 60 N filtered over 10 ms with 0.1 s: 60 (1 - e^-0.1) = 5.7 N, still
    # force set 0; unfiltered it would be set 2 (fuzzy state 63, s = 380).
    _feed(learner, context, 1.0, force=60.0)
    _feed(learner, context, 2.0, force=60.0)
    q = learner.get_learned_state(context)
    assert q[56, 1] != 0.5 and list(q[380]) == [0.0, 0.5, 0.0]
