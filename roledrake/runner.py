"""Repeated installations on one built diagram (decision 6).

An episode is one installation from the start pose to the target, ending
at the target when the panel reference point has stayed within tolerance
of it for ``task.settle_time`` (it has settled) or ``task.max_dwell``
after it first arrived there, else at the time limit. The diagram is
built once; between episodes the context is reset and the allocator's
learned state (the Q-table of the tabular allocators;
:mod:`roledrake.systems.contract`) carried over (rebuilding would leak memory
in drake 1.51 and cost time).

An episode also ends early, with a ``status`` that says why, when a signal
stops being finite or the admittance loop diverges (``docs/guide/reliability.md``):
the runner checks the diagram's discrete state once per learning period
(every signal of the loop is state or computed from it within the tick, so
a bad value is found within one period), the admittance and the allocator
refuse bad inputs themselves (the admittance also a role alpha_1 outside
[0.1, 1], read by the runner once per learning period), Drake's own
refusals (a NaN in the plant's actuation, a non-finite desired pose) become
a status naming the station, and the learned state carried over is always
the last finite one.

The runner advances a learning period at a time and checks in between, so
no Python runs per tick: an episode that ends at the target in a period
runs on to its end, where the runner cuts it back to the tick after the
one it ended on (the metrics' totals hold from there on, no allocator
or planner acts in between; the logs are cut back), the episode it would
have been stopped at, bit for bit. A recording episode is checked after
every tick instead (a Simulator monitor), so that nothing past its end is
drawn.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable, Dict, List, Optional

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import (InitializeParams, Simulator,
                                      SimulatorStatus)
from pydrake.systems.framework import Context, EventStatus

from roledrake.config import ConfigError, Scenario, allocator_kind
from roledrake.diagram import (LOG_PERIOD, CooperationDiagram,
                               DiagramSystems, log_sinks, make_diagram)
from roledrake.oscillation import oscillation_index
from roledrake.output.results import EpisodeResult
from roledrake.systems.intent import LiveInput
from roledrake.systems.contract import LearningAllocator, role_problem
from roledrake.systems.metrics import REACHED, TICKS, TOTAL_NAMES
from roledrake.watch import NonFiniteWatch


def episode_seed(seed: int, episode: int) -> int:
    """Seed of one episode's random sources, derived from the run seed."""
    return int(np.random.SeedSequence([seed, episode]).generate_state(1)[0])


STATUS_REACHED = "reached"
STATUS_TIME_LIMIT = "time limit"
_TARGET_REACHED = "target reached"
_DID_NOTHING = EventStatus.DidNothing()


def _station_non_finite(error: BaseException) -> Optional[str]:
    """"non-finite: station (...)" if ``error`` is the plant's own check of
    a NaN (in its actuation or state), else None."""
    first = str(error).strip().splitlines()[0] if str(error).strip() else ""
    if "NaN" not in first:
        return None
    return f"non-finite: station ({first[:120]})"


def _stop_message(status) -> Optional[str]:
    """Why the simulator stopped, if a monitor or an event stopped it."""
    if status.reason() == (
            SimulatorStatus.ReturnReason.kReachedTerminationCondition):
        return status.message()
    return None


@dataclasses.dataclass
class PausedEpisode:
    """An episode stopped between two ticks, to go on from later in the
    same episode (:meth:`EpisodeRunner.pause`, :meth:`EpisodeRunner.resume`).

    Attributes:
        state: time, state and parameters of the whole diagram (a context).
        log_sizes: samples in each log sink at the pause, by its name.
        episode: the episode's index.
        watched_tick: the tick of the last non-finite watch.
        start: which start of an episode on the runner it belongs to.
    """

    state: Context
    log_sizes: Dict[str, int]
    episode: int
    watched_tick: int
    start: int


def _truncate(log, size: int) -> None:
    """Keeps the first ``size`` samples of a VectorLog."""
    if log.num_samples() == size:
        return
    times = log.sample_times()[:size].copy()
    data = log.data()[:, :size].copy()
    log.Clear()
    for time, sample in zip(times, data.T):
        log.AddData(time, sample)


class EpisodeRunner:
    """Runs installations of a scenario on one diagram.

    Args:
        scenario: a validated scenario.
        meshcat: optional Meshcat to draw and record into.
        q_table: optional learned state to start from (the Q-table of the
            tabular allocators, shape (states, actions); for example a
            learned one, evaluated with ``learning.frozen: true``).
            Allocators that learn nothing take only an empty array.
        systems: optional classes of the 1 kHz systems (see
            :func:`~roledrake.diagram.make_diagram`).
        live: a person's input in place of the operator's plan (see
            :func:`~roledrake.diagram.make_diagram`).
    """

    def __init__(self, scenario: Scenario, meshcat: Optional[Meshcat] = None,
                 q_table: Optional[np.ndarray] = None,
                 systems: Optional[DiagramSystems] = None,
                 live: Optional[LiveInput] = None):
        self.scenario = scenario
        self.meshcat = meshcat
        self._live = live is not None
        self.system: CooperationDiagram = make_diagram(
            scenario, meshcat, systems,
            **({} if live is None else {"live": live}))
        self.simulator = Simulator(self.system.diagram)
        root = self.simulator.get_mutable_context()
        self._metrics_context = self.system.metrics.GetMyContextFromRoot(root)
        allocator = self.system.allocator
        self._allocator_context = allocator.GetMyMutableContextFromRoot(root)
        self._alpha = allocator.GetOutputPort("alpha")
        self._learns = isinstance(allocator, LearningAllocator)
        self.q_table = (allocator.get_learned_state(self._allocator_context)
                        if self._learns else np.zeros((0, 0)))
        if q_table is not None:
            self._set_learned_state(q_table)
            self.q_table = np.array(q_table, dtype=float)
        problem = next(filter(None, map(role_problem, self._alpha.Eval(
            self._allocator_context))), None)
        if problem:
            raise ConfigError(f"allocator.kind: {allocator_kind(scenario)!r}"
                              f" gives {problem} at t = 0")
        # An allocator that names the state group of what it learns guards
        # it itself; the runner checks it per episode.
        index = getattr(allocator, "learned_state_index", None)
        self.watch = NonFiniteWatch(self.system, root, skip=(
            {(allocator, int(index))} if index is not None else set()))
        self._time_step = scenario.time_step
        self._period_ticks = round(scenario.learning.period
                                   / scenario.time_step)
        self._totals = self.system.metrics.totals_view(self._metrics_context)
        # The admittance's own stop (unsafe role, divergence), if it has
        # one to report (the plain one stops the simulator itself); the
        # optimised one's from a live view of its state.
        admittance = self.system.admittance
        watch = getattr(admittance, "stop_watch", None)
        reason = getattr(admittance, "stop_reason", None)
        admittance_context = admittance.GetMyContextFromRoot(root)
        self._admittance_stop = (
            watch(admittance_context) if watch is not None
            else (lambda: reason(admittance_context)) if reason is not None
            else (lambda: None))
        self._sinks = log_sinks(self.system.logs)
        self._episode: Optional[int] = None
        self._status: Optional[str] = None
        self._recording = False
        self._watched_tick = -1  # the tick of the last non-finite watch
        self._starts = 0  # episodes started, for resume's check

    def _set_learned_state(self, value: np.ndarray) -> None:
        if self._learns:
            self.system.allocator.set_learned_state(self._allocator_context,
                                                    value)
        elif np.size(value):
            raise ValueError(f"allocator {allocator_kind(self.scenario)!r} "
                             f"learns nothing; got a learned state of shape "
                             f"{np.shape(value)}")

    def _checks(self, time: float) -> Optional[str]:
        """What ends the episode at simulated ``time`` (s), else None: on
        the tick grid only; at every multiple of the learning period (at
        initialization too) the non-finite watch and the admittance's stop,
        then the target test. It goes by time, not by counting steps, and
        finds nothing between two ticks: the visualizer's publishes (32
        per s) and a caller's ``advance_to`` add steps there, which must
        not end an episode off the tick grid or watch ahead of the
        period."""
        tick = self._tick_at(time)
        if tick is None:
            return None
        if tick % self._period_ticks == 0 and tick != self._watched_tick:
            self._watched_tick = tick
            if not self.watch.is_finite():
                return f"{self.watch.describe()} at t = {time:.3f} s"
            stopped = self._admittance_stop()
            if stopped is not None:
                return stopped
        if self._totals[REACHED] > 0.5:
            return _TARGET_REACHED
        return None

    def _tick_at(self, time: float) -> Optional[int]:
        """The tick at simulated ``time`` (s), None between two ticks."""
        ticks = time / self._time_step
        tick = round(ticks)
        return tick if abs(ticks - tick) <= 0.25 else None

    def _monitor(self, root_context):
        """After every simulator step (while recording): :meth:`_checks`."""
        found = self._checks(root_context.get_time())
        return (_DID_NOTHING if found is None else
                EventStatus.ReachedTermination(self.system.diagram, found))

    def _end_time(self) -> Optional[float]:
        """When the episode ended by reaching the target (s): the tick
        after the tick that reached it, where the metrics' totals hold
        from; None while not reached."""
        if self._totals[REACHED] > 0.5:
            return self._totals[TICKS] * self._time_step
        return None

    def _advance_by_periods(self, end: float) -> Optional[str]:
        """Advances to ``end`` (s) one learning period at a time, with
        :meth:`_checks` after each; what ended the episode, else None."""
        context = self.simulator.get_context()
        step = self._time_step
        quarter = 0.25 * step
        while True:
            now = context.get_time()
            ended = self._end_time()
            if ended is not None and ended < now - quarter:
                return _TARGET_REACHED  # ran on past the end
            found = self._checks(now)
            if found is not None or now >= end:
                return found
            # The next learning instant, as the tick times are: k h.
            tick = math.floor(now / step + 0.25)
            instant = (tick // self._period_ticks + 1) * self._period_ticks
            stopped = _stop_message(self.simulator.AdvanceTo(
                min(instant * step, end)))
            if stopped is not None:
                # A system's own stop (an event at a tick), unless the
                # episode had ended by that tick: the checks at a tick
                # come before its events.
                ended = self._end_time()
                return (_TARGET_REACHED if ended is not None and ended
                        < context.get_time() + quarter else stopped)

    def _reset(self, episode: int, seed: Optional[int]) -> None:
        context = self.simulator.get_mutable_context()
        context.SetTime(0.0)
        seed = self.scenario.seed if seed is None else seed
        self.system.diagram.SetRandomContext(
            context, RandomGenerator(episode_seed(seed, episode)))
        self.system.station.set_initial_conditions(context)
        self._set_learned_state(self.q_table)
        for sink in self._sinks:
            sink.FindMutableLog(context).Clear()

    def run_episode(self, episode: int, record: bool = False) -> EpisodeResult:
        """Runs one installation; what it learned is kept for the next.

        Args:
            episode: index of the episode (selects its random seed).
            record: record this episode into the Meshcat animation.
        """
        self.start_episode(episode, record)
        self.advance_to(self.scenario.task.time_limit)
        return self.finish_episode()

    def start_episode(self, episode: int, record: bool = False,
                      seed: Optional[int] = None) -> None:
        """Resets the diagram for ``episode`` of the run seed (or of
        ``seed``); then :meth:`advance_to` and :meth:`finish_episode`
        (what :meth:`run_episode` does in one)."""
        self._reset(episode, seed)
        visualizer = self.system.visualizer
        if record:
            if visualizer is None:
                raise ValueError("record=True needs a runner with meshcat")
            visualizer.start_recording(**(
                {"live": True} if self._live else {}))
        self._episode, self._status, self._recording = episode, None, record
        self._starts += 1
        self._watched_tick = -1  # the checks also run at initialization
        if record:
            self.simulator.set_monitor(self._monitor)
        else:
            self.simulator.clear_monitor()
        self.simulator.Initialize()

    def advance_to(self, time: float) -> bool:
        """Simulates the episode up to ``time`` (s, at most the time
        limit); True once the episode has ended (see ``status``).

        Unless it records, it advances a learning period at a time and
        runs the checks in between (no Python runs per tick): an episode
        that reaches the target then runs on to the end of that period,
        and :meth:`finish_episode` cuts it back to the tick it ended on
        (the metrics' totals hold from there; no allocator or planner
        acts before the period ends). A recording episode is checked
        after every tick, so that nothing past its end is drawn.
        """
        if self._status is not None:
            return True
        limit = self.scenario.task.time_limit
        end = min(time, limit)
        try:
            if self._recording:
                found = _stop_message(self.simulator.AdvanceTo(end))
            else:
                found = self._advance_by_periods(end)
        except (Exception, SystemExit) as error:  # drake's checks exit
            if self._end_time() is not None:
                # Past the end (the same step reaching the target cannot
                # also raise: a raising update applies nothing).
                self._status = STATUS_REACHED
                return True
            # A system raised on a bad value before the watch saw it (the
            # fuzzy encoder cannot index a NaN, the plant refuses a NaN
            # actuation or a non-finite state): name it (the station first
            # if it refused), or re-raise.
            culprit = self.watch.describe()
            station = _station_non_finite(error)
            if station is not None and culprit is not None:
                culprit = f"{station}, {culprit[len('non-finite: '):]}"
            culprit = culprit or station
            if culprit is None:
                raise
            self._status = (f"{culprit} at t = "
                            f"{self.simulator.get_context().get_time():.3f}"
                            f" s")
            return True
        if found is not None:
            self._status = (STATUS_REACHED if found == _TARGET_REACHED
                            else found)
        elif self.simulator.get_context().get_time() >= limit:
            self._status = STATUS_TIME_LIMIT
        return self._status is not None

    def pause(self, into: Optional[PausedEpisode] = None) -> PausedEpisode:
        """The running episode as it is now, to :meth:`resume` from after
        it went on (in the same episode: no ``start_episode`` between).

        Only between two ticks (after ``advance_to`` a time off the tick
        grid): at a tick the publishes due there (the logs' samples) have
        run and would run again on resuming. ``into`` (an earlier pause
        of this runner) is overwritten instead of copying the context
        anew, which costs a learning period's simulation.
        """
        if self._status is not None or self._episode is None:
            raise ValueError(f"pause: no episode runs ({self._status})")
        if self._recording:
            raise ValueError("pause: not while recording")
        context = self.simulator.get_context()
        if self._tick_at(context.get_time()) is not None:
            raise ValueError(f"pause: t = {context.get_time()} s is on a "
                             f"tick; pause between two ticks")
        if into is None:
            into = PausedEpisode(context.Clone(), {}, 0, 0, 0)
        else:
            into.state.SetTimeStateAndParametersFrom(context)
        into.log_sizes = {sink.get_name():
                          sink.FindLog(context).num_samples()
                          for sink in self._sinks}
        into.episode, into.watched_tick = self._episode, self._watched_tick
        into.start = self._starts
        return into

    def resume(self, paused: PausedEpisode) -> None:
        """Goes on from ``paused``: the episode then runs as it would have
        from there, bit for bit (then :meth:`advance_to`)."""
        if paused.start != self._starts:
            raise ValueError("resume: an episode has started since the "
                             "pause; resume only within the paused episode")
        context = self.simulator.get_mutable_context()
        context.SetTimeStateAndParametersFrom(paused.state)
        # The logs are cache entries, which that does not copy; the
        # episode's logs still begin with the paused samples.
        for sink in self._sinks:
            _truncate(sink.FindMutableLog(context),
                      paused.log_sizes[sink.get_name()])
        self._episode, self._status = paused.episode, None
        self._watched_tick = paused.watched_tick
        # Recomputes the next events from the restored time; none is due
        # at it (between two ticks), so nothing runs twice.
        self.simulator.Initialize(InitializeParams(
            suppress_initialization_events=True))

    @property
    def status(self) -> Optional[str]:
        """How the current episode ended; None while it runs."""
        return self._status

    def finish_episode(self) -> EpisodeResult:
        """The figures of the episode started last; keeps its learned
        state for the next one if it is finite (else the last finite one
        stays)."""
        if self._recording:
            self.system.visualizer.stop_recording()
            self._recording = False
        context = self.simulator.get_context()
        status = self._status or "stopped early"
        if self._learns:
            learned = self.system.allocator.get_learned_state(
                self._allocator_context)
            if np.isfinite(learned).all():
                self.q_table = learned
            elif not status.startswith("non-finite"):
                status = "non-finite: role_allocator learned state"
        totals = dict(zip(TOTAL_NAMES, self.system.metrics.GetOutputPort(
            "totals").Eval(self._metrics_context)))
        # The tick the episode ended on (the one after the tick that
        # reached the target); the logs lose what came after it.
        completion = self._end_time()
        reached = completion is not None
        if reached and context.get_time() > completion:
            for sink in self._sinks:
                _truncate(sink.FindMutableLog(context), int(np.searchsorted(
                    sink.FindLog(context).sample_times(),
                    completion + 0.25 * self._time_step)))
        series = self._series(context)
        samples = series["time"].size
        return EpisodeResult(
            episode=self._episode, thf=float(totals["thf"]),
            tjerk=float(totals["tjerk"]), oes=float(totals["oes"]),
            # The tick after the one the panel arrived on.
            completion_time=(float(totals["arrival_time"])
                             + self._time_step if reached else math.nan),
            reached=reached, violations=int(totals["violations"]),
            mean_alpha=(float(np.mean(series["alpha"])) if samples
                        else math.nan),
            ticks=int(totals["ticks"]),
            max_tracking_error=(float(np.max(np.linalg.norm(
                series["position"] - series["desired_position"], axis=1)))
                if samples else math.nan),
            status=status, thf_integral=float(totals["thf_integral"]),
            tjerk_integral=float(totals["tjerk_integral"]),
            overshoot=float(totals["overshoot"]),
            time_outside=float(totals["time_outside"]),
            settling_time=(float(totals["settling_time"])
                           if totals["settled"] > 0.5 else math.nan),
            series=series,
            oscillation_index=oscillation_index(series["f_h"], LOG_PERIOD))

    def _series(self, context) -> Dict[str, np.ndarray]:
        n = self.system.station.dim
        data = {name: log.FindLog(context).data().T
                for name, log in self.system.logs.items()
                if name != "signals"}
        time = self.system.logs["alpha"].FindLog(context).sample_times()
        return {
            "time": time.copy(),
            "alpha": data["alpha"][:, 0].copy(),
            "f_h": data["f_h"].copy(),
            "position": data["panel_state"][:, :n].copy(),
            "desired_position": data["desired_motion"][:, :n].copy(),
            "jerk": data["jerk"].copy(),
        }

    def run(self, episodes: Optional[int] = None,
            progress: Optional[Callable[[EpisodeResult], None]] = None,
            start: int = 0) -> List[EpisodeResult]:
        """Runs installations ``start`` .. ``episodes`` - 1 (default: all
        of the scenario's); ``start`` > 0 resumes a run whose learned
        state the runner was given.

        The episode chosen by ``visualization.record_episode`` is recorded
        when the runner has a Meshcat and recording is enabled.
        """
        count = self.scenario.episodes if episodes is None else episodes
        recorded = self.scenario.visualization.record_episode % count
        record = (self.meshcat is not None
                  and self.scenario.visualization.record)
        results = []
        for episode in range(start, count):
            result = self.run_episode(episode,
                                      record=record and episode == recorded)
            results.append(result)
            if progress is not None:
                progress(result)
        return results
