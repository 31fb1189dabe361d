import dataclasses

import numpy as np
import pytest

from roledrake.config import AdmittanceConfig
from roledrake.systems import AdmittanceController

from conftest import step_discrete

H = 0.001


def _controller(n=1, **changes):
    config = dataclasses.replace(AdmittanceConfig(), **changes)
    controller = AdmittanceController(config, np.zeros(n), H)
    return controller, controller.CreateDefaultContext()


def _fix(controller, context, f_h, alpha, f_r=None):
    controller.GetInputPort("f_h").FixValue(context, np.atleast_1d(f_h))
    controller.GetInputPort("alpha").FixValue(context, [alpha])
    if f_r is not None:
        controller.GetInputPort("f_r").FixValue(context, np.atleast_1d(f_r))


def test_step_response_matches_closed_form():
    # M xdd + D xd = f_h / alpha from rest: x(t) = (u/D)(t - tau(1-e^-t/tau))
    controller, context = _controller(mass=20.0, damping=100.0)
    _fix(controller, context, 20.0, 0.5)
    u, tau = 40.0, 20.0 / 100.0
    for k in range(1, 1001):
        step_discrete(controller, context)
        t = k * H
        x, v = controller.GetOutputPort("desired_motion").Eval(context)
        closed_form = u / 100.0 * (t - tau * (1 - np.exp(-t / tau)))
        assert x == pytest.approx(closed_form, rel=1e-9, abs=1e-12)
        assert v == pytest.approx(u / 100.0 * (1 - np.exp(-t / tau)),
                                  rel=1e-9)
    # Acceleration of the last tick: (u - D v) / M at t = 0.999 s.
    a = controller.GetOutputPort("acceleration").Eval(context)[0]
    assert a == pytest.approx(u / 20.0 * np.exp(-0.999 / tau), rel=1e-9)


def test_spring_settles_at_force_over_stiffness():
    controller, context = _controller(mass=20.0, damping=200.0,
                                      stiffness=400.0)
    _fix(controller, context, 10.0, 1.0)
    step_discrete(controller, context, times=10000)
    x, v = controller.GetOutputPort("desired_motion").Eval(context)
    assert x == pytest.approx(10.0 / 400.0, rel=1e-6)
    assert abs(v) < 1e-8


def test_jerk_is_the_difference_of_accelerations():
    controller, context = _controller(n=2)
    _fix(controller, context, [10.0, -5.0], 0.4)
    step_discrete(controller, context)
    a0 = controller.GetOutputPort("acceleration").Eval(context).copy()
    step_discrete(controller, context)
    a1 = controller.GetOutputPort("acceleration").Eval(context)
    jerk = controller.GetOutputPort("jerk").Eval(context)
    np.testing.assert_allclose(jerk, (a1 - a0) / H)
    # From rest, the first acceleration is u / M.
    np.testing.assert_allclose(a0, np.array([10.0, -5.0]) / 0.4 / 20.0)


def test_alpha_one_means_the_robot_only_follows():
    follower, context = _controller()
    _fix(follower, context, 12.0, 1.0)
    assert follower.GetOutputPort("robot_force").Eval(context)[0] == 0.0
    # The motion is that of the bare admittance M xdd + D xd = f_h.
    step_discrete(follower, context, times=300)
    t, tau = 0.3, 0.2
    x = follower.GetOutputPort("desired_motion").Eval(context)[0]
    closed_form = 12.0 / 100.0 * (t - tau * (1 - np.exp(-t / tau)))
    assert x == pytest.approx(closed_form, rel=1e-9)


@pytest.mark.parametrize("alpha", [0.1, 0.25, 0.6])
def test_role_sets_the_human_share(alpha):
    controller, context = _controller()
    _fix(controller, context, 12.0, alpha)
    f_r = controller.GetOutputPort("robot_force").Eval(context)[0]
    assert f_r == pytest.approx(12.0 * (1 - alpha) / alpha)
    # alpha_1 = f_h / (f_h + f_r), Eq. 2.
    assert 12.0 / (12.0 + f_r) == pytest.approx(alpha)


def test_literal_law_adds_the_named_robot_force():
    controller, context = _controller(role_law="literal")
    _fix(controller, context, 12.0, 0.4, f_r=12.0)
    assert controller.GetOutputPort("robot_force").Eval(
        context)[0] == pytest.approx(0.6 * 12.0)
    step_discrete(controller, context)
    a = controller.GetOutputPort("acceleration").Eval(context)[0]
    assert a == pytest.approx((12.0 + 0.6 * 12.0) / 20.0)
