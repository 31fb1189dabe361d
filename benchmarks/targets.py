"""The speed targets, what they leave room for, and whether each is met
(see ``benchmarks/run.py``)."""

from __future__ import annotations

from collections import defaultdict
from typing import Dict, List

from roledrake.config import Scenario, load_scenario
from roledrake.runner import EpisodeRunner

from overhead import cpu_tick_us

# (b)/(a) targets per task.
RATIO_TARGETS = {"arm": 1.7, "one_dof": 5.0}
# Wall-time target of the default arm learning run (s) of that many
# episodes.
LEARNING_RUN_TARGET = 110.0
LEARNING_RUN_EPISODES = 30
# The learning period's Python, per learning step of every built-in
# allocator (µs).
LEARNING_STEP_TARGET = 100.0
# Memory growth (MB) over that many consecutive episodes.
MEMORY_GROWTH_TARGET = 50.0
MEMORY_EPISODES = 1000
# Parts of (b) measured by switching them off: (row label, the overrides
# that do it).
ABLATIONS = {
    "learner": ("the learner (allocator, features, fuzzy encoder at the "
                "learning period): (b) less (b) with the role fixed",
                ("allocator.kind=fixed",)),
    "sensing": ("the force-sensing chain (F/T sensor model, low-pass): (b) "
                "less (b) with an ideal sensor and no filter",
                ("sensing.sensor=ideal", "sensing.filter=none")),
}


def bounds(task: str, scenario: Scenario, ticks: int, repeat: int,
           costs: Dict[str, float], checks: float) -> List[tuple]:
    """Rows (figure, µs per tick) of what the (b)/(a) target leaves
    for roledrake's 1 kHz systems once the learner and the runner's
    ``checks`` (the overhead table's) are paid; ``costs`` are the first
    table's (a) and (b).

    Each part is (b) less (b) with that part switched off (ABLATIONS),
    CPU time over the first ``ticks`` ticks of episode 0, best of
    ``repeat`` runs taken in turn; the role held fixed at
    ``learning.fixed_role`` (the learner's initial role) and the ideal
    sensor change the trajectory a little, not the work per tick.
    """
    duration = ticks * scenario.time_step
    runners = {None: EpisodeRunner(scenario)}
    for part, (_, overrides) in ABLATIONS.items():
        runners[part] = EpisodeRunner(load_scenario(overrides=overrides,
                                                    base=scenario))
    times = defaultdict(list)
    for _ in range(repeat):
        for part, runner in runners.items():
            times[part].append(cpu_tick_us(runner, duration))
    best = {part: min(values) for part, values in times.items()}
    shares = {part: best[None] - best[part] for part in ABLATIONS}
    ratio = RATIO_TARGETS[task]
    allowed = (ratio - 1.0) * costs["bare"]
    learner = shares["learner"]
    return [("(a) bare station (first table)", costs["bare"]),
            ("what roledrake adds now: (b) - (a) (first table)",
             costs["full"] - costs["bare"]),
            (f"what the target lets it add: ({ratio:g} - 1) x (a)", allowed),
            *((label, shares[part])
              for part, (label, _) in ABLATIONS.items()),
            ("the runner's checks (overhead table)", checks),
            ("left for every 1 kHz system (operator, sensing chain, "
             "admittance, metrics, loggers, noise sources): allowed - "
             "learner - checks", allowed - learner - checks)]




def _verdict(value: float, limit: float, strict: bool = False) -> str:
    met = value < limit if strict else value <= limit
    return "pass" if met else "FAIL"


def target_rows(ratios: Dict[str, float], learning_steps: List[tuple],
                run: Dict[str, float], memory_growth: float,
                soak_episodes: int) -> List[tuple]:
    """Rows (target, measured, pass or FAIL): ``ratios`` (b)/(a) per task,
    ``learning_steps`` (allocator, task, µs) of
    :func:`micro.learning_step_rows`, ``run`` the arm learning run of
    :func:`learning_runs.learning_run`, ``memory_growth`` (MB) over
    ``soak_episodes``."""
    rows = [(f"{task} (b)/(a) ≤ {RATIO_TARGETS[task]:g}", f"{ratio:.2f}",
             _verdict(ratio, RATIO_TARGETS[task]))
            for task, ratio in ratios.items()]
    worst = max(learning_steps, key=lambda row: row[2])
    passed = sum(us <= LEARNING_STEP_TARGET for _, _, us in learning_steps)
    rows.append((f"learning-period Python ≤ {LEARNING_STEP_TARGET:g} µs "
                 f"per learning step, every built-in allocator",
                 f"{passed} of {len(learning_steps)} (allocator, task) "
                 f"pass; the most {worst[2]:.1f} µs ({worst[0]}, "
                 f"{worst[1]})",
                 "pass" if passed == len(learning_steps) else "FAIL"))
    # The whole-run targets hold for their own sizes only.
    rows.append((f"arm learning run of {LEARNING_RUN_EPISODES} episodes ≤ "
                 f"{LEARNING_RUN_TARGET:g} s", f"{run['wall']:.1f} s "
                 f"({run['episodes']} episodes)",
                 _verdict(run["wall"], LEARNING_RUN_TARGET)
                 if run["episodes"] == LEARNING_RUN_EPISODES
                 else "– (a shorter run)"))
    rows.append((f"memory growth over {MEMORY_EPISODES} episodes < "
                 f"{MEMORY_GROWTH_TARGET:g} MB",
                 f"{memory_growth:+.1f} MB ({soak_episodes} episodes)",
                 _verdict(memory_growth, MEMORY_GROWTH_TARGET, strict=True)
                 if soak_episodes >= MEMORY_EPISODES
                 else "– (fewer episodes)"))
    return rows
