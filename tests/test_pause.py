"""An episode advanced in any steps, or paused and resumed, or run on past
its end to the end of a learning period, is the episode run in one go and
stopped on its last tick, bit for bit; a pause is refused on a tick and a
resume after another episode started."""

import numpy as np
import pytest
from pydrake.systems.analysis import SimulatorStatus

from roledrake.config import load_scenario
from roledrake.runner import EpisodeRunner


def _scenario(*overrides):
    # The default 1-DOF learner: Q-learning with its random tie-breaks,
    # the operator's and the sensor's noise.
    return load_scenario(task="one_dof", overrides=[
        "seed=4", "episodes=1", "visualization.record=false", *overrides])


def _assert_same(a, b):
    np.testing.assert_equal(a.summary(), b.summary())   # NaN == NaN here
    assert a.series.keys() == b.series.keys()
    for name in a.series:
        np.testing.assert_array_equal(a.series[name], b.series[name])


@pytest.mark.slow
def test_stepping_between_every_two_ticks_changes_nothing():
    """A caller's (or the visualizer's) steps off the tick grid must not
    end the episode there: it ends on the tick it ends on in one go."""
    scenario = _scenario()
    whole = EpisodeRunner(scenario).run_episode(0)
    runner = EpisodeRunner(scenario)
    runner.start_episode(0)
    tick = 0
    while not runner.advance_to((tick + 0.5) * scenario.time_step):
        tick += 1
    stepped = runner.finish_episode()
    assert stepped.reached
    _assert_same(whole, stepped)


@pytest.mark.slow
def test_a_paused_episode_resumes_bit_for_bit_after_going_on():
    scenario = _scenario()
    whole_runner = EpisodeRunner(scenario)
    whole = whole_runner.run_episode(0)
    runner = EpisodeRunner(scenario)
    runner.start_episode(0)
    runner.advance_to(1.2345)
    paused = runner.pause()
    runner.advance_to(3.0)                 # goes on, then back
    runner.resume(paused)
    runner.advance_to(2.0005)
    paused = runner.pause(into=paused)     # reuses the copy
    runner.advance_to(scenario.task.time_limit)
    runner.resume(paused)
    runner.advance_to(scenario.task.time_limit)
    _assert_same(whole, runner.finish_episode())
    np.testing.assert_array_equal(runner.q_table, whole_runner.q_table)


def test_pause_is_refused_on_a_tick_and_resume_after_a_new_start():
    runner = EpisodeRunner(_scenario("task.time_limit=0.5"))
    runner.start_episode(0)
    runner.advance_to(0.2)
    with pytest.raises(ValueError, match="on a tick"):
        runner.pause()
    runner.advance_to(0.2005)
    paused = runner.pause()
    runner.start_episode(0)
    with pytest.raises(ValueError, match="resume"):
        runner.resume(paused)
    runner.advance_to(0.5)
    with pytest.raises(ValueError, match="no episode runs"):
        runner.pause()


@pytest.mark.slow
def test_an_episode_run_on_past_its_end_is_cut_back_to_it():
    """Unrecorded, the runner checks once per learning period, so this
    episode (reached at a tick inside a period) runs on to the period's
    end; recorded, a monitor stops it on its last tick. Both give the same
    episode, bit for bit."""
    from roledrake.output.visualization import start_meshcat

    scenario = _scenario()
    runner = EpisodeRunner(scenario)
    unrecorded = runner.run_episode(0)
    ran_to = runner.simulator.get_context().get_time()
    assert unrecorded.reached and ran_to > _end(unrecorded, scenario)
    recording = EpisodeRunner(scenario, start_meshcat())
    recorded = recording.run_episode(0, record=True)
    assert recording.simulator.get_context().get_time() == pytest.approx(
        _end(recorded, scenario), abs=1e-9)
    _assert_same(unrecorded, recorded)


def _end(result, scenario):
    """When the episode ended (s): its ticks (the panel settled, or
    dwelled, after its arrival at ``completion_time``)."""
    return result.ticks * scenario.time_step


class _StoppedBySystem:
    """The simulator, as if a system's own event stopped it at the end of
    every step that reaches ``after`` (s) or later."""

    class Stop:
        def reason(self):
            return SimulatorStatus.ReturnReason.kReachedTerminationCondition

        def message(self):
            return "stopped by a system"

    def __init__(self, simulator, after):
        self._simulator, self._after = simulator, after
        self.get_context = simulator.get_context

    def AdvanceTo(self, time):
        status = self._simulator.AdvanceTo(time)
        return self.Stop() if time >= self._after else status


@pytest.mark.slow
@pytest.mark.parametrize("before_end, status", [
    (0.0, "reached"),                # it stops the period run on past the end
    (0.5, "stopped by a system"),    # it stops the episode itself
])
def test_a_systems_own_stop_after_the_end_leaves_the_episode_reached(
        monkeypatch, before_end, status):
    scenario = _scenario()
    whole = EpisodeRunner(scenario).run_episode(0)
    runner = EpisodeRunner(scenario)
    runner.start_episode(0)
    monkeypatch.setattr(runner, "simulator", _StoppedBySystem(
        runner.simulator, _end(whole, scenario) - before_end))
    runner.advance_to(scenario.task.time_limit)
    assert runner.status == status
    if status == "reached":
        _assert_same(whole, runner.finish_episode())
