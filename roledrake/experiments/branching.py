"""Phase schedules that begin alike, run once up to where they part.

Two phase schedules (:mod:`roledrake.systems.phase_schedule`) that hold
the same roles in the phases an episode has been through so far run the
same episode, tick for tick, until it enters a phase where they differ:
the phase depends on the panel alone and only advances. So
:func:`run_schedules` runs such a shared beginning once, pausing between
two ticks every learning period (:meth:`EpisodeRunner.pause`); when the
episode enters a new phase, each group of schedules with the same role
there goes on from the pause before that learning instant. Every
schedule's episode is bit for bit the one a run of its own gives
(``tests/test_branching.py``); the exhaustive oracle then simulates each
transport once per role instead of once per schedule.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Dict, List, Optional, Sequence, Tuple

from roledrake.config import AllocatorKind, load_scenario_text
from roledrake.output.results import EpisodeResult
from roledrake.runner import EpisodeRunner, PausedEpisode
from roledrake.task import TaskGeometry

Schedule = Tuple[float, ...]  # alpha_1 per phase, TASK_PHASES order


@dataclasses.dataclass
class ScheduleRuns:
    """What :func:`run_schedules` returns.

    Attributes:
        episodes: per schedule, the figures of each episode (as
            ``RunResult.episodes``).
        wall_time: of the whole call, build included (s).
        simulated: simulated time run (s), shared beginnings once.
    """

    episodes: Dict[Schedule, List[Dict[str, float]]]
    wall_time: float
    simulated: float

    @property
    def installations(self) -> int:
        """Episodes run, over every schedule."""
        return sum(len(runs) for runs in self.episodes.values())


def schedule_allocator(schedule: Schedule) -> Tuple[str, str]:
    """The overrides that run ``schedule`` (alpha_1 per phase) as a phase
    schedule."""
    roles = ",".join(f"{role:g}" for role in schedule)
    return (f"allocator.kind={AllocatorKind.SCHEDULE}",
            f"learning.schedule=[{roles}]")


def run_schedules(scenario_yaml: str,
                  schedules: Sequence[Schedule]) -> ScheduleRuns:
    """Runs the scenario's episodes under every schedule in this process.

    Args:
        scenario_yaml: a scenario with ``allocator.kind: schedule``
            (``dump_scenario``); its own schedule is replaced by each of
            ``schedules``, and must hold their role for the phase the
            panel starts in, as they all must.
        schedules: alpha_1 per phase, each.

    Raises:
        ValueError: the scenario's allocator is not the schedule, or a schedule
            holds another role for the starting phase.
    """
    started = time.perf_counter()
    scenario = load_scenario_text(scenario_yaml)
    if scenario.allocator.kind != AllocatorKind.SCHEDULE:
        raise ValueError(f"allocator.kind: run_schedules runs schedules "
                         f"(got {scenario.allocator.kind!r})")
    geometry = TaskGeometry(scenario.task)
    first = geometry.phase(geometry.start)
    schedules = [tuple(float(role) for role in s) for s in schedules]
    own = tuple(float(role) for role in scenario.learning.schedule)
    other = [s for s in schedules if s[first] != own[first]]
    if other:
        raise ValueError(f"learning.schedule: every schedule must hold "
                         f"{own[first]:g} in the starting phase, as the "
                         f"scenario's {own} does (got {other[0]})")
    tree = _Tree(EpisodeRunner(scenario))
    episodes: Dict[Schedule, List[Dict[str, float]]] = {
        s: [] for s in schedules}
    unique = list(dict.fromkeys(schedules))
    for episode in range(scenario.episodes):
        for schedule, result in tree.run(episode, unique, None,
                                         first).items():
            episodes[schedule].append(result.summary())
    return ScheduleRuns(episodes=episodes,
                        wall_time=time.perf_counter() - started,
                        simulated=tree.simulated)


class _Tree:
    """Runs one episode's schedules from shared beginnings."""

    def __init__(self, runner: EpisodeRunner):
        self._runner = runner
        scenario = runner.scenario
        self._period = scenario.learning.period
        self._half_tick = 0.5 * scenario.time_step
        allocator = runner.system.allocator
        self._allocator = allocator
        self._context = allocator.GetMyMutableContextFromRoot(
            runner.simulator.get_mutable_context())
        self.simulated = 0.0

    def _now(self) -> float:
        return self._runner.simulator.get_context().get_time()

    def run(self, episode: int, group: List[Schedule],
            paused: Optional[PausedEpisode],
            phase: int) -> Dict[Schedule, EpisodeResult]:
        """The episode under each schedule of ``group``, which agree up to
        ``phase``: from its start (``paused`` None) or from ``paused``,
        the instant before the learning instant that enters ``phase``."""
        runner = self._runner
        if paused is None:
            runner.start_episode(episode)
        else:
            runner.resume(paused)
        self._allocator.set_schedule(self._context, group[0])
        begun = self._now()
        if all(s[phase:] == group[0][phase:] for s in group):
            runner.advance_to(runner.scenario.task.time_limit)
            return self._finish(group, begun)
        # Pauses of this branch, two in turn: the last one and a spare.
        pauses: List[Optional[PausedEpisode]] = [None, None]
        latest = 0
        before = paused
        instant = 0 if paused is None else round(begun / self._period) + 1
        while True:
            ended = runner.advance_to(instant * self._period
                                      + self._half_tick)
            entered = self._allocator.phase(self._context)
            if entered != phase:
                self.simulated += self._now() - begun
                results: Dict[Schedule, EpisodeResult] = {}
                for role in dict.fromkeys(s[entered] for s in group):
                    results.update(self.run(
                        episode, [s for s in group if s[entered] == role],
                        before, entered))
                return results
            if ended:
                return self._finish(group, begun)
            latest = 1 - latest
            before = pauses[latest] = runner.pause(into=pauses[latest])
            instant += 1

    def _finish(self, group: List[Schedule],
                begun: float) -> Dict[Schedule, EpisodeResult]:
        self.simulated += self._now() - begun
        result = self._runner.finish_episode()
        return {schedule: result for schedule in group}
