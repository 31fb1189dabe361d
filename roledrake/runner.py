"""Repeated installations on one built diagram (decision 6).

An episode is one installation from the start pose to the target, ending
when the panel reference point is within tolerance of the target or at the
time limit. The diagram is built once; between episodes the context is reset
and the allocator's Q-table carried over (rebuilding would leak memory in
drake 1.51 and cost time).
"""

from __future__ import annotations

import dataclasses
from typing import Callable, Dict, List, Optional

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from roledrake.config import Scenario
from roledrake.diagram import CooperationDiagram, make_diagram
from roledrake.systems.metrics import TOTAL_NAMES


@dataclasses.dataclass
class EpisodeResult:
    """Figures of one installation and its time series (sampled at 100 Hz).

    THF (N) and TJerk (m/s^3) are sums over the episode's ``ticks`` control
    ticks; OES is Eq. 5 with the scenario's scales; ``completion_time`` (s)
    is NaN when the target was not reached within the time limit;
    ``max_tracking_error`` (m) is the largest distance between the panel
    and the admittance command over the 100 Hz samples.

    ``series`` holds ``time`` (s), ``alpha``, ``f_h`` (N), ``position`` (m),
    ``desired_position`` (m) and ``jerk`` (m/s^3), one row per sample.
    """

    episode: int
    thf: float
    tjerk: float
    oes: float
    completion_time: float
    reached: bool
    violations: int
    mean_alpha: float
    ticks: int
    max_tracking_error: float
    series: Dict[str, np.ndarray] = dataclasses.field(repr=False)

    def summary(self) -> Dict[str, float]:
        """The per-episode figures without the time series."""
        return {field.name: getattr(self, field.name)
                for field in dataclasses.fields(self)
                if field.name != "series"}


def episode_seed(seed: int, episode: int) -> int:
    """Seed of one episode's random sources, derived from the run seed."""
    return int(np.random.SeedSequence([seed, episode]).generate_state(1)[0])


class EpisodeRunner:
    """Runs installations of a scenario on one diagram.

    Args:
        scenario: a validated scenario.
        meshcat: optional Meshcat to draw and record into.
        q_table: optional Q-table to start from, shape (states, actions)
            (for example a learned one, evaluated with ``mode: frozen``).
    """

    def __init__(self, scenario: Scenario, meshcat: Optional[Meshcat] = None,
                 q_table: Optional[np.ndarray] = None):
        self.scenario = scenario
        self.meshcat = meshcat
        self.system: CooperationDiagram = make_diagram(scenario, meshcat)
        self.simulator = Simulator(self.system.diagram)
        root = self.simulator.get_mutable_context()
        self._metrics_context = self.system.metrics.GetMyContextFromRoot(root)
        self._allocator_context = (
            self.system.allocator.GetMyMutableContextFromRoot(root))
        self.q_table = self.system.allocator.get_q_table(
            self._allocator_context)
        if q_table is not None:
            self.system.allocator.set_q_table(self._allocator_context,
                                              q_table)
            self.q_table = np.array(q_table, dtype=float)
        self.simulator.set_monitor(self._monitor)

    def _monitor(self, root_context):
        if self.system.metrics.reached(self._metrics_context):
            return EventStatus.ReachedTermination(self.system.diagram,
                                                  "target reached")
        return EventStatus.DidNothing()

    def _reset(self, episode: int) -> None:
        context = self.simulator.get_mutable_context()
        context.SetTime(0.0)
        self.system.diagram.SetRandomContext(
            context, RandomGenerator(episode_seed(self.scenario.seed,
                                                  episode)))
        self.system.station.set_initial_conditions(context)
        self.system.allocator.set_q_table(self._allocator_context,
                                          self.q_table)
        for log in self.system.logs.values():
            log.FindMutableLog(context).Clear()

    def run_episode(self, episode: int, record: bool = False) -> EpisodeResult:
        """Runs one installation; the Q-table learned is kept for the next.

        Args:
            episode: index of the episode (selects its random seed).
            record: record this episode into the Meshcat animation.
        """
        self._reset(episode)
        visualizer = self.system.visualizer
        if record:
            if visualizer is None:
                raise ValueError("record=True needs a runner with meshcat")
            visualizer.start_recording()
        self.simulator.Initialize()
        self.simulator.AdvanceTo(self.scenario.task.time_limit)
        if record:
            visualizer.stop_recording()
        context = self.simulator.get_context()
        self.q_table = self.system.allocator.get_q_table(
            self._allocator_context)
        totals = dict(zip(TOTAL_NAMES, self.system.metrics.GetOutputPort(
            "totals").Eval(self._metrics_context)))
        series = self._series(context)
        reached = bool(totals["reached"] > 0.5)
        return EpisodeResult(
            episode=episode, thf=float(totals["thf"]),
            tjerk=float(totals["tjerk"]), oes=float(totals["oes"]),
            completion_time=(float(context.get_time()) if reached
                             else float("nan")),
            reached=reached, violations=int(totals["violations"]),
            mean_alpha=float(np.mean(series["alpha"])),
            ticks=int(totals["ticks"]),
            max_tracking_error=float(np.max(np.linalg.norm(
                series["position"] - series["desired_position"], axis=1))),
            series=series)

    def _series(self, context) -> Dict[str, np.ndarray]:
        n = self.system.station.dim
        data = {name: log.FindLog(context).data().T
                for name, log in self.system.logs.items()}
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
            progress: Optional[Callable[[EpisodeResult], None]] = None
            ) -> List[EpisodeResult]:
        """Runs ``episodes`` installations (default: the scenario's).

        The episode chosen by ``visualization.record_episode`` is recorded
        when the runner has a Meshcat and recording is enabled.
        """
        count = self.scenario.episodes if episodes is None else episodes
        recorded = self.scenario.visualization.record_episode % count
        record = (self.meshcat is not None
                  and self.scenario.visualization.record)
        results = []
        for episode in range(count):
            result = self.run_episode(episode,
                                      record=record and episode == recorded)
            results.append(result)
            if progress is not None:
                progress(result)
        return results
