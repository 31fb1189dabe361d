"""The optimised 1 kHz path computes the same trajectory as a plain build.

The reference is the same diagram (``make_diagram``) built with
``systems=REFERENCE_SYSTEMS``: the four systems whose 1 kHz path was
optimised for speed (the operator, the admittance law, the metrics and the
arm's panel sensor) replaced by the straightforward numpy versions of
:mod:`roledrake.testing.reference_systems`. Both diagrams run the same
short episode with the same seed; the trajectories (panel position and
velocity, f_h, alpha, the admittance command and its jerk at 100 Hz) and
the episode totals (THF, TJerk, OES, violations, ticks) must agree:

* 1-DOF: to rtol 1e-12 (the operator's tick is a SymbolicVectorSystem, and
  Drake's expression rewriting merges s * s into pow(s, 2) in the
  minimum-jerk profile, so the two differ in the last bit, about 3e-15
  relative; the admittance law is staged so that it stays bit-identical);
* arm: to rtol 1e-9 (3-vector norms, P's velocity and the OES weights are
  computed in another order, so the two differ in the last bits and the
  closed loop carries that on; a real change of the model shows up at
  1e-4 or more, as a 0.01 % change of the hand mass does).
"""

import numpy as np
import pytest
from pydrake.symbolic import MakeVectorVariable

from roledrake.config import load_scenario
from roledrake.runner import EpisodeRunner
from roledrake.station import PanelPointState
from roledrake.systems import (AdmittanceController, CooperationMetrics,
                               HumanForceModel)
from roledrake.task import TaskGeometry
from roledrake.testing import (REFERENCE_SYSTEMS, ReferenceAdmittance,
                               ReferenceHuman, ReferenceMetrics,
                               ReferencePanelState)


def _episode(scenario, systems):
    runner = EpisodeRunner(scenario, systems=systems)
    result = runner.run_episode(0)
    context = runner.simulator.get_context()
    logs = {name: log.FindLog(context).data().copy()
            for name, log in runner.system.logs.items()}
    return runner.system, result, logs


def _built_classes(system):
    """(human, admittance, metrics, panel sensor or None) classes of a
    built diagram."""
    name = "station_panel_state"
    sensor = (type(system.diagram.GetSubsystemByName(name))
              if system.diagram.HasSubsystemNamed(name) else None)
    return (type(system.human), type(system.admittance),
            type(system.metrics), sensor)


# The 1-DOF case stays in the fast tier: the plain reference systems are
# checked there too.
@pytest.mark.parametrize("task, time_limit, rtol", [
    ("one_dof", 1.5, 1e-12),
    pytest.param("arm", 0.6, 1e-9, marks=pytest.mark.slow)])
def test_optimised_diagram_matches_plain_reference(task, time_limit, rtol):
    scenario = load_scenario(task=task, overrides=[
        f"task.time_limit={time_limit}", "visualization.record=false"])
    system, optimised, optimised_logs = _episode(scenario, None)
    reference_system, reference, reference_logs = _episode(
        scenario, REFERENCE_SYSTEMS)
    # Two different implementations of every optimised system are compared.
    arm = task == "arm"
    assert _built_classes(system) == (
        HumanForceModel, AdmittanceController, CooperationMetrics,
        PanelPointState if arm else None)
    assert _built_classes(reference_system) == (
        ReferenceHuman, ReferenceAdmittance, ReferenceMetrics,
        ReferencePanelState if arm else None)
    assert optimised.ticks == reference.ticks == round(time_limit * 1000)
    for name in ("alpha", "f_h", "panel_state", "desired_motion", "jerk"):
        np.testing.assert_allclose(optimised_logs[name],
                                   reference_logs[name], rtol=rtol,
                                   atol=rtol * np.abs(
                                       reference_logs[name]).max(),
                                   err_msg=name)
    for name in ("thf", "tjerk", "oes"):
        np.testing.assert_allclose(getattr(optimised, name),
                                   getattr(reference, name), rtol=rtol)
    assert optimised.violations == reference.violations
    # The run is long enough to exercise the role switching.
    assert np.ptp(optimised_logs["alpha"]) > 0


@pytest.mark.slow
@pytest.mark.parametrize("transition", [
    ["admittance.role_transition=step"],
    ["admittance.role_transition=rate_limit", "admittance.role_rate_limit=2"],
    ["admittance.role_transition=first_order",
     "admittance.role_time_constant=0.1"],
])
def test_role_transitions_match_the_reference_on_one_dof(transition):
    """Each role transition, the learner switching roles, against the
    plain tick (its transition in numpy)."""
    scenario = load_scenario(task="one_dof", overrides=[
        "task.time_limit=1.5", "visualization.record=false", *transition])
    _, optimised, optimised_logs = _episode(scenario, None)
    _, reference, reference_logs = _episode(scenario, REFERENCE_SYSTEMS)
    for name in ("alpha", "f_h", "panel_state", "desired_motion", "jerk"):
        np.testing.assert_allclose(optimised_logs[name],
                                   reference_logs[name], rtol=1e-12,
                                   atol=1e-12 * np.abs(
                                       reference_logs[name]).max(),
                                   err_msg=name)
    for name in ("thf", "tjerk", "oes"):
        np.testing.assert_allclose(getattr(optimised, name),
                                   getattr(reference, name), rtol=1e-12)
    assert np.ptp(optimised_logs["alpha"]) > 0


@pytest.mark.slow
@pytest.mark.parametrize("operator", [
    ["operator.noise_model=white_per_tick",
     "operator.impedance_adaptation=false"],
    ["operator.pace_adaptation=true"],
])
def test_other_operators_match_the_reference_on_one_dof(operator):
    """The previous operator and the paced one, against the plain tick."""
    scenario = load_scenario(task="one_dof", overrides=[
        "task.time_limit=1.5", "visualization.record=false", *operator])
    _, optimised, optimised_logs = _episode(scenario, None)
    _, reference, reference_logs = _episode(scenario, REFERENCE_SYSTEMS)
    for name in ("alpha", "f_h", "panel_state", "desired_motion"):
        np.testing.assert_allclose(optimised_logs[name],
                                   reference_logs[name], rtol=1e-9,
                                   atol=1e-9 * np.abs(
                                       reference_logs[name]).max(),
                                   err_msg=name)
    assert optimised.thf == pytest.approx(reference.thf, rel=1e-9)


@pytest.mark.parametrize("task", ["arm", "one_dof"])
def test_symbolic_region_matches_float_checks(task):
    """The metrics' C++ region test is the float one, on points near and
    across every boundary."""
    geometry = TaskGeometry(load_scenario(task=task).task)
    p = MakeVectorVariable(geometry.dim, "p")
    allowed = geometry.allowed_formula(list(p))
    reached = geometry.reached_formula(list(p))
    rng = np.random.default_rng(0)
    corners = [geometry.start, geometry.entrance, geometry.target,
               geometry.low_min, geometry.low_max]
    points = [corner + rng.normal(0.0, scale, geometry.dim)
              for corner in corners for scale in (0.005, 0.05, 0.3)
              for _ in range(40)]
    kinds = set()
    for point in points:
        env = dict(zip(p, point))
        kinds.add((geometry.is_allowed(point), geometry.reached(point)))
        assert allowed.Evaluate(env) == geometry.is_allowed(point), point
        assert reached.Evaluate(env) == geometry.reached(point), point
    assert len(kinds) == 3  # outside, allowed, reached all sampled


@pytest.mark.slow
@pytest.mark.parametrize("task, time_limit, rtol, parameter", [
    ("one_dof", 1.5, 1e-12, "admittance.mass"),
    ("one_dof", 1.5, 1e-12, "operator.hand_mass"),
    ("arm", 0.6, 1e-9, "admittance.mass"),
    ("arm", 0.6, 1e-9, "operator.hand_mass")])
def test_a_tenth_of_a_permille_change_is_caught(task, time_limit, rtol,
                                                parameter):
    """The comparison above is sharp: the reference with one parameter
    changed by 0.01 % does not pass it."""
    overrides = [f"task.time_limit={time_limit}", "visualization.record=false"]
    scenario = load_scenario(task=task, overrides=overrides)
    section, name = parameter.split(".")
    value = getattr(getattr(scenario, section), name) * 1.0001
    changed = load_scenario(task=task, overrides=[*overrides,
                                                  f"{parameter}={value}"])
    _, _, optimised_logs = _episode(scenario, None)
    _, _, reference_logs = _episode(changed, REFERENCE_SYSTEMS)
    with pytest.raises(AssertionError):
        for name in ("f_h", "panel_state", "desired_motion"):
            np.testing.assert_allclose(
                optimised_logs[name], reference_logs[name], rtol=rtol,
                atol=rtol * np.abs(reference_logs[name]).max())
