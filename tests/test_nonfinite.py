"""A NaN or inf reaching any roledrake system stops the episode within one
learning period (the runner's watch reads the state once per period),
naming the input, with the learning so far kept."""

import numpy as np
import pytest
from pydrake.systems.framework import PortDataType

from roledrake.config import load_scenario
from roledrake.runner import EpisodeRunner

from conftest import record_watch_times

FAULT_TIME = 0.1  # s
TIME_LIMIT = 0.3  # s
LITERAL = "admittance.role_law=literal"


def _scenario(*overrides):
    return load_scenario(task="one_dof", overrides=[
        "episodes=2", f"task.time_limit={TIME_LIMIT}",
        "visualization.record=false", *overrides])


def _roledrake_inputs():
    """(system name, port name, detection bound in s) of every vector input
    of the roledrake systems in the loop (with the literal role law, which
    adds the admittance's f_r): one learning period for every one."""
    runner = EpisodeRunner(_scenario(LITERAL))
    period = runner.scenario.learning.period
    inputs = []
    for system in runner.watch.watched:
        for index in range(system.num_input_ports()):
            port = system.get_input_port(index)
            if port.get_data_type() == PortDataType.kVectorValued:
                inputs.append((system.get_name(), port.get_name(), period))
    return inputs


INPUTS = _roledrake_inputs()


def _fix(runner, system_name, port_name, value):
    system = runner.system.diagram.GetSubsystemByName(system_name)
    port = system.GetInputPort(port_name)
    context = system.GetMyMutableContextFromRoot(
        runner.simulator.get_mutable_context())
    port.FixValue(context, np.full(port.size(), value))


def test_every_roledrake_input_is_covered():
    names = {(system, port) for system, port, _ in INPUTS}
    assert len(names) == 16
    assert ("human", "muscle_force") in names
    assert ("admittance", "f_h") in names
    assert ("role_allocator", "fuzzy_state") in names


@pytest.mark.parametrize("system_name, port_name, every", INPUTS,
                         ids=[f"{s}.{p}" for s, p, _ in INPUTS])
def test_nan_then_inf_on_an_input_stops_the_episode(system_name, port_name,
                                                    every):
    # The physiological operator reads its noise input (the aim samples)
    # only when it plans a movement (see the test below); the previous
    # operator reads it every tick.
    aim_only = (system_name, port_name) == ("human", "noise")
    runner = EpisodeRunner(_scenario(
        *[LITERAL] * (port_name == "f_r"),
        *["operator.noise_model=white_per_tick"] * aim_only))
    runner.start_episode(0)
    assert not runner.advance_to(FAULT_TIME)
    _fix(runner, system_name, port_name, np.nan)
    assert runner.advance_to(TIME_LIMIT)
    stopped = runner.simulator.get_context().get_time()
    result = runner.finish_episode()
    name = f"{system_name}.{port_name}"
    assert result.status.startswith("non-finite: "), result.status
    assert name in result.status
    # Caught at the first watch after the first read of the bad value.
    assert stopped <= FAULT_TIME + every + 1e-9, (stopped, result.status)
    # The learning of the 0.1 s before the fault is kept, and finite.
    assert np.isfinite(runner.q_table).all()
    assert (runner.q_table != 0).any()
    learned = runner.q_table.copy()

    _fix(runner, system_name, port_name, np.inf)
    result = runner.run_episode(1)
    assert result.status.startswith("non-finite: ") and name in result.status
    assert result.ticks <= round(every / runner.scenario.time_step) + 1
    assert np.isfinite(runner.q_table).all()
    # What the second episode learned before its fault, if anything, adds
    # to the first's; nothing learned is lost.
    unchanged = runner.q_table == learned
    assert unchanged.sum() >= learned.size - result.ticks


def _second_episode_with(inject):
    """Runs episode 0, then episode 1 with ``inject(runner)`` called at
    FAULT_TIME; returns (runner, Q after episode 0, episode 1's result)."""
    runner = EpisodeRunner(_scenario())
    runner.run_episode(0)
    learned = runner.q_table.copy()
    runner.start_episode(1)
    runner.advance_to(FAULT_TIME)
    inject(runner)
    runner.advance_to(TIME_LIMIT)
    return runner, learned, runner.finish_episode()


def _poison_plant(runner):
    plant = runner.system.station.plant
    plant.GetMyMutableContextFromRoot(runner.simulator.get_mutable_context(
        )).get_mutable_discrete_state(0).SetAtIndex(1, np.inf)


def _poison_q_table(runner):
    allocator = runner.system.allocator
    context = allocator.GetMyMutableContextFromRoot(
        runner.simulator.get_mutable_context())
    poisoned = allocator.get_learned_state(context)
    poisoned[0, 0] = np.nan
    allocator.set_learned_state(context, poisoned)


def test_a_diverging_plant_is_caught_and_q_is_not_poisoned():
    runner, learned, result = _second_episode_with(_poison_plant)
    assert result.status.startswith("non-finite: ")
    assert "plant state" in result.status
    assert result.ticks <= round((FAULT_TIME + 0.01) / 0.001) + 1
    assert np.isfinite(runner.q_table).all()
    assert (runner.q_table != learned).any()   # learning of episode 1 kept


def test_a_non_finite_q_table_is_not_carried_over():
    runner, learned, result = _second_episode_with(_poison_q_table)
    assert result.status == "non-finite: role_allocator learned state"
    np.testing.assert_array_equal(runner.q_table, learned)


def test_nan_aim_sample_stops_the_episode_at_the_next_plan():
    """The physiological operator reads its aim samples when the transport
    movement ends and it plans the next one (3 s): that read stops it."""
    runner = EpisodeRunner(load_scenario(task="one_dof", overrides=[
        "task.time_limit=4.0", "visualization.record=false"]))
    runner.start_episode(0)
    assert not runner.advance_to(FAULT_TIME)
    _fix(runner, "human", "noise", np.nan)
    assert runner.advance_to(4.0)
    stopped = runner.simulator.get_context().get_time()
    result = runner.finish_episode()
    assert result.status.startswith("non-finite: ") and (
        "human.noise" in result.status), result.status
    scenario = runner.scenario
    assert 3.0 <= stopped <= (3.0 + scenario.learning.period
                              + 2 * scenario.time_step), stopped


def test_drakes_nan_actuation_error_becomes_a_status_naming_the_station():
    """A NaN made inside the station (its tracking law) reaches the plant's
    actuation before the watch runs; the plant's refusal is a status."""
    def poison_tracking_law(runner):
        law = runner.system.station.tracking_law
        law.GetMyMutableContextFromRoot(
            runner.simulator.get_mutable_context()).SetDiscreteState(
                np.array([np.nan]))
    runner, learned, result = _second_episode_with(poison_tracking_law)
    assert result.status.startswith(
        "non-finite: station (Detected NaN in the actuation input port"), (
            result.status)
    assert "station_tracking_law state" in result.status
    assert result.ticks <= round(FAULT_TIME / 0.001) + 1
    assert np.isfinite(runner.q_table).all()


def test_the_plants_own_nan_check_ends_the_episode_naming_the_station(
        monkeypatch):
    runner = EpisodeRunner(_scenario())

    class Refusing:
        """The simulator, raising what MultibodyPlant raises on a NaN
        actuation."""

        def __init__(self, simulator):
            self.get_context = simulator.get_context

        def AdvanceTo(self, time):
            raise RuntimeError("Detected NaN in the actuation input port.\n"
                               "more detail")

    runner.start_episode(0)
    monkeypatch.setattr(runner, "simulator", Refusing(runner.simulator))
    assert runner.advance_to(0.05)
    assert runner.status.startswith(
        "non-finite: station (Detected NaN in the actuation input port.)")


def test_the_watch_runs_at_the_learning_period_with_a_visualizer():
    """The visualizer's publishes (32 per s, off the 1 ms grid) add
    simulator steps; the watch still runs at every multiple of the
    learning period and nowhere else, as without a visualizer."""
    from roledrake.output.visualization import start_meshcat

    scenario = load_scenario(task="one_dof", overrides=[
        "episodes=1", f"task.time_limit={TIME_LIMIT}"])
    runner = EpisodeRunner(scenario, start_meshcat())
    watched = record_watch_times(runner)
    runner.start_episode(0)
    runner.advance_to(0.1)
    period = scenario.learning.period
    assert watched == pytest.approx([k * period for k in range(11)],
                                    abs=1e-12)
