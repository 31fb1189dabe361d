"""admittance.role_transition: how the alpha_1 the admittance law divides
by follows the allocator's (``step``, ``rate_limit``, ``first_order``).

A rate-limited alpha_1 never moves faster than its limit, a first-order
one follows the exponential, ``step`` passes the input as given, each
starts an episode at the allocator's first alpha_1 (so a fixed role gives
the same episodes.csv byte for byte under every setting), and the runner's
reset between episodes leaves no stale role behind.
"""

import dataclasses

import numpy as np
import pytest

from roledrake.app.cli import main
from roledrake.config import (AdmittanceConfig, ConfigError, RoleTransition,
                              load_scenario)
from roledrake.output.results import episodes_csv
from roledrake.runner import EpisodeRunner
from roledrake.systems import AdmittanceController

from conftest import step_discrete

H = 0.001


def _controller(n=1, alpha_size=1, **changes):
    config = dataclasses.replace(AdmittanceConfig(), **changes)
    controller = AdmittanceController(config, np.zeros(n), H,
                                      alpha_size=alpha_size)
    context = controller.CreateDefaultContext()
    controller.GetInputPort("f_h").FixValue(context, np.full(n, 5.0))
    return controller, context


def _roles(controller, context, alphas):
    """The alpha_1 in effect at each tick while the input follows
    ``alphas`` (ticks x alpha_size)."""
    roles = []
    for alpha in alphas:
        controller.GetInputPort("alpha").FixValue(context,
                                                  np.atleast_1d(alpha))
        roles.append(controller.GetOutputPort("role").Eval(context).copy())
        step_discrete(controller, context)
    return np.array(roles)


def _square_wave(ticks, low, high, half_period, phase=0):
    return np.where(((np.arange(ticks) + phase) // half_period) % 2 == 0,
                    high, low)


@pytest.mark.slow
@pytest.mark.parametrize("limit", [1.0, 2.0, 5.0, 37.5])
def test_a_rate_limited_role_never_moves_faster_than_its_limit(limit):
    controller, context = _controller(role_transition="rate_limit",
                                      role_rate_limit=limit)
    # Steps of 0.9 every 0.3 s, and every 10 ms (a learner's period).
    alphas = np.concatenate([_square_wave(1500, 0.1, 1.0, 300),
                             _square_wave(500, 0.1, 1.0, 10),
                             np.full(1000, 0.4)])
    roles = _roles(controller, context, alphas)[:, 0]
    assert roles[0] == alphas[0]  # starts at the first input, as given
    rates = np.abs(np.diff(roles)) / H
    assert rates.max() <= limit * (1 + 1e-9)
    # It moves at the limit while it is behind, and arrives exactly.
    assert rates.max() >= limit * (1 - 1e-9)
    assert roles[-1] == 0.4
    assert np.all((roles >= 0.1) & (roles <= 1.0))


def test_a_rate_limited_role_per_axis_limits_each_axis():
    controller, context = _controller(n=2, alpha_size=2,
                                      role_transition="rate_limit",
                                      role_rate_limit=2.0)
    alphas = np.stack([_square_wave(2000, 0.1, 0.8, 250),
                       _square_wave(2000, 0.2, 1.0, 70, phase=30)], axis=1)
    roles = _roles(controller, context, alphas)
    np.testing.assert_array_equal(roles[0], alphas[0])
    assert (np.abs(np.diff(roles, axis=0)) / H).max() <= 2.0 * (1 + 1e-9)
    # Neither axis has time to arrive (0.7 takes 0.35 s at 2/s): each
    # moves towards its own input, at its own pace.
    towards = np.sign(np.diff(roles, axis=0)) * np.sign(
        alphas[1:] - roles[:-1])
    assert np.all(towards >= 0)


@pytest.mark.parametrize("tau", [0.1, 0.3])
def test_a_first_order_role_follows_the_exponential(tau):
    controller, context = _controller(role_transition="first_order",
                                      role_time_constant=tau)
    before, after, at = 0.4, 0.1, 50
    alphas = np.where(np.arange(1500) < at, before, after)
    roles = _roles(controller, context, alphas)[:, 0]
    np.testing.assert_array_equal(roles[:at], before)
    # The exact response of tau y' + y = alpha_1 with the input held over
    # each tick: the step's share 1 - e^(-(t - t_step + h) / tau).
    elapsed = (np.arange(at, 1500) - at + 1) * H
    expected = after + (before - after) * np.exp(-elapsed / tau)
    np.testing.assert_allclose(roles[at:], expected, rtol=1e-12)


def test_step_passes_the_role_as_given_with_no_state():
    controller, context = _controller(role_transition="step")
    alphas = _square_wave(100, 0.1, 1.0, 10)
    np.testing.assert_array_equal(_roles(controller, context, alphas)[:, 0],
                                  alphas)
    assert context.num_discrete_state_groups() == 1  # only the law's


@pytest.mark.parametrize("kind", RoleTransition.values())
def test_the_law_divides_by_the_role_in_effect(kind):
    controller, context = _controller(role_transition=kind)
    _roles(controller, context, [0.4] * 5 + [0.1] * 20)
    controller.GetInputPort("alpha").FixValue(context, [0.1])
    role = controller.GetOutputPort("role").Eval(context)[0]
    f_r = controller.GetOutputPort("robot_force").Eval(context)[0]
    assert f_r == pytest.approx(5.0 / role - 5.0, rel=1e-14)
    if kind != "step":
        assert role > 0.1


@pytest.mark.parametrize("kind", ["rate_limit", "first_order"])
def test_an_unsafe_role_stops_at_once_as_under_step(kind):
    # The transition would take the role in effect below 0.1 only after
    # a while, or (a one-tick spike) never: the allocator's own unsafe
    # alpha_1 stops the controller at its tick, as under step.
    for alphas, value in (([0.4] * 5 + [0.05] * 400, "0.05"),
                          ([0.4] * 5 + [1.5] + [0.4] * 20, "1.5")):
        controller, context = _controller(role_transition=kind)
        _roles(controller, context, alphas)
        assert controller.stop_reason(context) == (
            f"unsafe: admittance.alpha = {value} outside [0.1, 1] at "
            f"t = 0.005 s")
    # A NaN role stops it at once.
    controller, context = _controller(role_transition=kind)
    _roles(controller, context, [0.4] * 5 + [np.nan] * 2)
    assert controller.stop_reason(context).startswith(
        "non-finite: admittance.alpha at t = 0.005 s")


def _run(kind, *extra, episodes=2):
    scenario = load_scenario(task="one_dof", overrides=[
        f"episodes={episodes}", "task.time_limit=2.0",
        "visualization.record=false", f"admittance.role_transition={kind}",
        *extra])
    runner = EpisodeRunner(scenario)
    return runner, runner.run()


@pytest.mark.slow
@pytest.mark.parametrize("fixed", [
    ("allocator.kind=fixed", "learning.fixed_role=0.2"),
    ("allocator.kind=fixed", "learning.fixed_role=0.4",
     "learning.initial_role=0.1"),
])
def test_a_fixed_role_runs_byte_identical_under_every_setting(fixed):
    texts = {kind: episodes_csv(_run(kind, *fixed)[1])
             for kind in RoleTransition.values()}
    assert texts["rate_limit"].encode() == texts["step"].encode()
    assert texts["first_order"].encode() == texts["step"].encode()


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["rate_limit", "first_order"])
def test_each_episode_starts_from_the_allocators_first_role(kind):
    # A schedule switches roles (0.1 -> 0.2 -> 0.4) and learns nothing,
    # so episode 1 after episode 0 must be episode 1 run alone: the reset
    # between episodes leaves no role of episode 0's end behind.
    schedule = ("allocator.kind=schedule", "learning.schedule=[0.1,0.2,0.4]",
                "task.time_limit=6.0")
    runner, results = _run(kind, *schedule)
    context = runner.system.admittance.GetMyContextFromRoot(
        runner.simulator.get_context())
    role = runner.system.admittance.GetOutputPort("role").Eval(context)[0]
    assert role > 0.1  # episode 0 ended away from the first role
    alone = EpisodeRunner(runner.scenario).run_episode(1)
    assert episodes_csv([results[1]]) == episodes_csv([alone])
    for name in alone.series:
        np.testing.assert_array_equal(results[1].series[name],
                                      alone.series[name])


@pytest.mark.parametrize("override, field", [
    ("admittance.role_transition=smooth", "admittance.role_transition"),
    ("admittance.role_rate_limit=0", "admittance.role_rate_limit"),
    ("admittance.role_rate_limit=-2", "admittance.role_rate_limit"),
    ("admittance.role_time_constant=0", "admittance.role_time_constant"),
    ("admittance.role_time_constant=nan", "admittance.role_time_constant"),
])
def test_bad_transition_settings_are_refused_naming_the_field(override,
                                                               field):
    with pytest.raises(ConfigError) as error:
        load_scenario(task="one_dof", overrides=[override])
    message = str(error.value)
    assert message.startswith(f"{field}: ") and "\n" not in message


def _realised_roles(kind, *extra):
    """(allocator's alpha_1, alpha_1 in effect) at every 1 ms tick of a
    1-DOF installation of the paper's learner, exploring (its roles step
    every 10 ms learning period), read by a monitor after each step."""
    scenario = load_scenario(task="one_dof", overrides=[
        "episodes=1", "task.time_limit=3.0", "visualization.record=false",
        "learning.epsilon=0.5", f"admittance.role_transition={kind}",
        *extra])
    runner = EpisodeRunner(scenario)
    root = runner.simulator.get_context()
    admittance = runner.system.admittance
    context = admittance.GetMyContextFromRoot(root)
    given, effect = admittance.GetInputPort("alpha"), admittance.GetOutputPort(
        "role")
    ticks = {}

    def monitor(_):
        tick = round(root.get_time() / scenario.time_step)
        ticks[tick] = (given.Eval(context)[0], effect.Eval(context)[0])

    runner.start_episode(0)
    runner.simulator.set_monitor(monitor)
    runner.advance_to(scenario.task.time_limit)
    assert runner.finish_episode().status == "time limit"
    assert sorted(ticks) == list(range(1, max(ticks) + 1))
    return np.array([ticks[k] for k in sorted(ticks)]).T


@pytest.mark.slow
@pytest.mark.parametrize("limit", [1.0, 5.0])
def test_in_a_simulation_the_role_in_effect_never_moves_faster_than_its_limit(
        limit):
    given, effect = _realised_roles("rate_limit",
                                    f"admittance.role_rate_limit={limit}")
    h = 0.001
    assert (np.abs(np.diff(given)) / h).max() >= 10 * limit  # it steps
    rates = np.abs(np.diff(effect)) / h
    assert rates.max() <= limit * (1 + 1e-9)
    assert rates.max() >= limit * (1 - 1e-9)  # and the limit binds
    # Tick by tick the rule: towards the allocator's, at most limit h.
    most = limit * h
    np.testing.assert_allclose(
        effect[1:], effect[:-1] + np.clip(given[1:] - effect[:-1], -most,
                                          most), rtol=0, atol=1e-15)


def test_in_a_simulation_a_first_order_role_is_the_low_pass_of_the_given():
    tau, h = 0.1, 0.001
    given, effect = _realised_roles("first_order",
                                    f"admittance.role_time_constant={tau}")
    gain = -np.expm1(-h / tau)
    np.testing.assert_allclose(
        effect[1:], effect[:-1] + gain * (given[1:] - effect[:-1]),
        rtol=0, atol=1e-15)
    assert np.abs(np.diff(effect)).max() < 0.1 * np.abs(np.diff(given)).max()


def test_in_a_simulation_step_is_the_allocators_role():
    given, effect = _realised_roles("step")
    np.testing.assert_array_equal(effect, given)
    assert np.ptp(given) > 0


@pytest.mark.parametrize("setting", [
    "admittance.role_transition=smooth", "admittance.role_rate_limit=0",
    "admittance.role_time_constant=-0.1"])
def test_a_bad_transition_on_the_command_line_is_one_line_and_exit_2(
        capsys, tmp_path, setting):
    assert main(["run", "--task", "one_dof", "--no-record", "--quiet",
                 "--out", str(tmp_path), "--set", setting]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [lines[0]]
    assert lines[0].startswith(
        f"roledrake: error: {setting.split('=')[0]}: ")
