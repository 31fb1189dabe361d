import dataclasses

import numpy as np
import pytest

from pydrake.symbolic import Variable
from pydrake.systems.analysis import Simulator

from roledrake.config import (OPERATOR_VARIANTS, AdmittanceConfig,
                              OneDofTaskConfig, OperatorConfig)

from roledrake.systems import HumanForceModel
from roledrake.systems.human import (MIN_JERK_PEAK_ACCELERATION,
                                     MIN_JERK_PEAK_SPEED, PLAN_PERIOD,
                                     comfortable_pace, felt_admittance,
                                     minimum_jerk, resolve_variant)
from roledrake.task import TaskGeometry
from roledrake.testing.reference_human import plain_comfortable_pace


def test_minimum_jerk_profile():
    p_a, p_b = np.array([0.0]), np.array([1.2])
    p, v = minimum_jerk(p_a, p_b, 1.5, 3.0)
    assert p[0] == pytest.approx(0.6)
    assert v[0] == pytest.approx(1.875 * 1.2 / 3.0)   # peak = 1.875 x mean
    p, v = minimum_jerk(p_a, p_b, 4.0, 3.0)
    assert p[0] == pytest.approx(1.2) and v[0] == 0.0


def test_variants_scale_the_nominal_operator():
    hesitant = resolve_variant(OperatorConfig(variant="hesitant"))
    factors = OPERATOR_VARIANTS["hesitant"]
    assert hesitant.transport_speed == pytest.approx(
        OperatorConfig().transport_speed * factors["transport_speed"])
    assert resolve_variant(OperatorConfig()) == OperatorConfig()


# The previous reading: white noise per tick through a first-order muscle
# lag, no impedance adaptation, a fixed pace.
PREVIOUS = dict(noise_model="white_per_tick", impedance_adaptation=False,
                pace_adaptation=False)


def _human(**changes):
    operator = dataclasses.replace(OperatorConfig(), **{**PREVIOUS,
                                                         **changes})
    geometry = TaskGeometry(OneDofTaskConfig())
    human = HumanForceModel(operator, geometry, 0.001,
                            admittance=AdmittanceConfig())
    return human, human.CreateDefaultContext(), geometry


def step_discrete(human, context, times=1):
    """Advances the operator alone by ``times`` ticks of 1 ms."""
    simulator = Simulator(human, context)
    simulator.AdvanceTo(context.get_time() + times * 0.001)


def _fix(human, context, position, velocity=0.0, noise=(0.0, 0.0)):
    human.GetInputPort("panel_state").FixValue(context, [position, velocity])
    human.GetInputPort("noise").FixValue(context, list(noise))


def _force(human, context):
    return human.GetOutputPort("f_h").Eval(context)[0]


def test_pushes_towards_the_entrance_and_lags_the_command():
    human, context, geometry = _human(noise_floor=0.0)
    _fix(human, context, geometry.start[0])
    step_discrete(human, context, times=500)
    # The panel is held at the start while the plan moves on: at 0.5 s the
    # minimum-jerk reference is 1.2 (10 s^3 - 15 s^4 + 6 s^5) ahead.
    s = 0.5 / 3.0
    reference = 1.2 * (10 * s**3 - 15 * s**4 + 6 * s**5)
    command = 300.0 * (reference + 0.05 * 1.2 * 30 * s**2 * (1 - s)**2 / 3.0)
    force = _force(human, context)
    assert 0.0 < force < command   # first-order muscle lag, no overshoot
    assert force == pytest.approx(command, rel=0.2)


def test_force_saturates():
    human, context, geometry = _human(noise_floor=0.0, max_force=20.0)
    _fix(human, context, geometry.start[0] - 1.0)   # far behind the plan
    step_discrete(human, context, times=1500)
    assert _force(human, context) == pytest.approx(20.0)


@pytest.mark.slow
def test_signal_dependent_noise_has_the_stated_spread():
    human, context, geometry = _human(noise_coefficient=0.1, noise_floor=0.0,
                                      stiffness_transport=100.0)
    rng = np.random.default_rng(1)
    # Hold the panel 0.3 m behind a finished plan: command 100 * 0.3 = 30 N
    # (plus damping of the zero reference velocity).
    plan = human.plan(context)
    plan[:2] = geometry.entrance[0]
    plan[3] = 1e6   # the plan lasts; no replanning during the test
    human.set_plan(context, plan)
    forces = []
    for _ in range(6000):
        _fix(human, context, geometry.entrance[0] - 0.3,
             noise=(rng.standard_normal(), 0.0))
        step_discrete(human, context)
        forces.append(_force(human, context))
    settled = np.array(forces[1000:])
    assert settled.mean() == pytest.approx(30.0, rel=0.02)
    assert settled.std() == pytest.approx(3.0, rel=0.15)


def test_precision_phase_after_alignment():
    human, context, geometry = _human(noise_floor=0.0)
    _fix(human, context, geometry.entrance[0])   # already at the entrance
    assert human.GetOutputPort("phase").Eval(context)[0] == 0.0
    step_discrete(human, context, times=3100)    # transport plan has ended
    assert human.GetOutputPort("phase").Eval(context)[0] == 1.0


def _pace(*arguments) -> float:
    """The operator's comfortable pace (a symbolic expression, as its tick
    system builds it) evaluated at numbers."""
    names = ("distance", "duration", "mass", "damping", "force")
    variables = [Variable(name) for name in names]
    return comfortable_pace(*variables).Evaluate(dict(zip(variables,
                                                          arguments)))


def test_comfortable_pace_keeps_the_peak_force_within_budget():
    # 1.2 m in 3 s against 8 kg and 40 N s/m needs 6.2 + 30 N at full pace.
    assert _pace(1.2, 3.0, 8.0, 40.0, 50.0) == 1.0
    assert _pace(0.0, 3.0, 8.0, 40.0, 20.0) == 1.0
    pace = _pace(1.2, 3.0, 8.0, 40.0, 20.0)
    peak = (8.0 * MIN_JERK_PEAK_ACCELERATION * 1.2 / 9.0 * pace ** 2
            + 40.0 * MIN_JERK_PEAK_SPEED * 1.2 / 3.0 * pace)
    assert 0.0 < pace < 1.0 and peak == pytest.approx(20.0)
    # The plain reference operator's version agrees.
    for arguments in ((1.2, 3.0, 8.0, 40.0, 20.0),
                      (0.5, 2.0, 3.0, 90.0, 9.0)):
        assert _pace(*arguments) == pytest.approx(
            plain_comfortable_pace(*arguments), rel=1e-12)
    mass, damping = felt_admittance(AdmittanceConfig(), 0.4, 1.8)
    assert (mass, damping) == pytest.approx((1.8 + 8.0, 40.0))


def _clock_after(alpha, seconds=1.0):
    operator = dataclasses.replace(OperatorConfig(), **{
        **PREVIOUS, "pace_adaptation": True})
    geometry = TaskGeometry(OneDofTaskConfig())
    human = HumanForceModel(operator, geometry, 0.001,
                            admittance=AdmittanceConfig())
    context = human.CreateDefaultContext()
    _fix(human, context, geometry.start[0])
    human.GetInputPort("alpha").FixValue(context, [alpha])
    step_discrete(human, context, times=int(seconds * 1000))
    return human.tick_state(context, "clock")[0]


def test_a_heavier_feel_slows_the_plan_clock():
    light, heavy = _clock_after(0.1), _clock_after(1.0)
    assert light == pytest.approx(1.0, abs=1e-6)   # 0.1: within budget
    assert heavy < 0.5 * light


def test_stiffness_rises_after_a_perturbation_and_relaxes():
    human, context, geometry = _human(noise_floor=0.0, noise_coefficient=0.0,
                                      impedance_adaptation=True)
    plan = human.plan(context)
    plan[:2] = geometry.start[0]   # a plan that holds the start
    plan[3] = 1e6
    human.set_plan(context, plan)
    _fix(human, context, geometry.start[0])
    step_discrete(human, context, times=200)
    assert human.tick_state(context, "stiffness")[0] == pytest.approx(300.0)
    _fix(human, context, geometry.start[0] + 0.02)   # pushed 2 cm away
    step_discrete(human, context, times=100)
    raised = human.tick_state(context, "stiffness")[0]
    assert raised > 400.0
    step_discrete(human, context, times=2000)   # the error is now expected
    assert human.tick_state(context, "stiffness")[0] < 310.0


def test_the_physiological_operator_acts_on_the_panel_now():
    """No tick of lag where the physics has none: the sensed force is the
    muscle force now, less the hand's mass times the panel's acceleration
    over the last tick; the impedance command reads the panel now."""
    human, context, geometry = _human(noise_model="physiological",
                                      noise_floor=0.0)
    human.GetInputPort("panel_state").FixValue(context, [0.0, 0.0])
    human.GetInputPort("noise").FixValue(context, [0.0])
    human.GetInputPort("muscle_force").FixValue(context, [12.5])
    assert _force(human, context) == 12.5
    command = human.GetOutputPort("command").Eval(context)[0]
    human.GetInputPort("panel_state").FixValue(context, [0.01, 0.0])
    assert human.GetOutputPort("command").Eval(context)[0] == pytest.approx(
        command - 300.0 * 0.01)
    human.GetInputPort("panel_state").FixValue(context, [0.0, 0.002])
    assert _force(human, context) == pytest.approx(12.5 - 1.8 * 2.0)
    human.GetInputPort("muscle_force").FixValue(context, [400.0])
    assert _force(human, context) == pytest.approx(150.0 - 1.8 * 2.0)


def test_a_new_movement_starts_at_the_next_planning_instant():
    """The plan is decided once per planning period: a movement that ends
    between two planning instants is followed at the next one."""
    human, context, geometry = _human(noise_floor=0.0)
    _fix(human, context, geometry.start[0])
    plan = human.plan(context)
    instant = 30 * PLAN_PERIOD
    plan[3] = instant + 0.35 * PLAN_PERIOD   # ends between two instants
    human.set_plan(context, plan)
    step_discrete(human, context, times=round(plan[3] * 1000) + 1)
    assert human.plan(context)[2] == 0.0   # still the first movement
    step_discrete(human, context, times=round(PLAN_PERIOD * 1000))
    assert human.plan(context)[2] == pytest.approx(instant + PLAN_PERIOD)
