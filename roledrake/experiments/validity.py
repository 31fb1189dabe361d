"""Is the bench valid? Time-step invariance, noise share and visitation.

The figures of ``scripts/bench_validity.py`` (``docs/report.md``):

* :func:`time_step_table`: integral THF (N s) and TJerk (m/s^2) at several
  control periods h, for fixed roles and a learning run;
* :func:`noise_table`: TJerk with every force-noise source on and off;
  :func:`noise_share` the ratio of all on to all off over many
  installations, with its interval;
* :func:`visitation`: how the learner's fuzzy state is visited;
* :func:`loop_lag`: ticks from a step of the panel's position to the first
  change of each stage of the loop;
* :func:`paired_spread`: the time-step comparison of one fixed role over
  many episodes, paired by episode seed, with confidence intervals;
  :func:`paired_learning_spread` the same for learning runs, paired by
  run seed;
* :func:`coupled_growth_rate`: the growth rate of the operator-admittance
  loop in a linear, continuous model, with an added lag.

Each runs under the current readings or, with ``PREVIOUS_READINGS``, the
readings before issue 10.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable, Dict, List, Sequence

import numpy as np

from roledrake.config import (FEATURE_NAMES, FilterKind, Scenario,
                              load_scenario)
from roledrake.output.results import EpisodeResult
from roledrake.runner import EpisodeRunner
from roledrake.sweep import worker_pool
from roledrake.experiments.stats import (Estimate, bootstrap_ci, mean_ci,
                                         ratio_of_means_ci)
from roledrake.systems.fuzzy import FuzzyStateEncoder
from roledrake.systems.human import felt_admittance
from roledrake.systems.sensing import filter_denominator

TIME_STEPS = (0.0005, 0.001, 0.002)  # s
FIXED_ROLES = (0.2, 0.4, 1.0)
# Every source of force noise in the loop; the operator's endpoint scatter
# (operator.aim_error) is part of its plan and stays on.
NOISE_OFF = ("operator.noise_coefficient=0.0", "operator.noise_floor=0.0",
             "operator.tremor_rms=0.0", "sensing.noise_psd=0.0")
# The operator's own noise, and the sensor's.
OPERATOR_NOISE_OFF, SENSOR_NOISE_OFF = NOISE_OFF[:3], NOISE_OFF[3:]
FILTER_OFF = ("sensing.filter=none",)
# Percentiles of each feature in the visitation report.
PERCENTILES = (1, 2.5, 50, 97.5, 99)


def scenario_for(task: str, readings: Sequence[str], extra: Sequence[str] = (),
                 seed: int = 0) -> Scenario:
    """The task's default scenario under ``readings`` and ``extra``
    overrides, without recording."""
    return load_scenario(task=task, overrides=[
        *readings, *extra, f"seed={seed}", "visualization.record=false"])


def run(scenario: Scenario, episodes: int,
        signals: List[np.ndarray] = None) -> List[EpisodeResult]:
    """``episodes`` installations of ``scenario``; ``signals``, when given,
    receives each episode's fuzzy features at every learning step
    (steps x 4, from the diagram's ``signals`` log)."""
    runner = EpisodeRunner(scenario)
    results = []
    for episode in range(episodes):
        results.append(runner.run_episode(episode))
        if signals is not None:
            log = runner.system.logs["signals"].FindLog(
                runner.simulator.get_context())
            signals.append(log.data().T.copy())
    return results


def fixed(role: float) -> List[str]:
    """Overrides that hold alpha_1 at ``role``."""
    return ["allocator.kind=fixed", f"learning.fixed_role={role}"]


def means(results: Sequence[EpisodeResult]) -> Dict[str, float]:
    """Mean integral THF (N s) and TJerk (m/s^2) over ``results``."""
    return {name: float(np.mean([getattr(r, name) for r in results]))
            for name in ("thf_integral", "tjerk_integral")}


@dataclasses.dataclass
class TimeStepRow:
    """Integral THF/TJerk of one policy at each time step."""

    policy: str
    thf: Dict[float, float]
    tjerk: Dict[float, float]

    def spread(self, name: str) -> float:
        """Largest relative deviation (%) from the 1 ms value."""
        values = getattr(self, name)
        reference = values[0.001]
        return 100.0 * max(abs(v - reference) / reference
                           for v in values.values())


def _time_step_run(task: str, readings: Sequence[str],
                   overrides: Sequence[str], episodes: int, seed: int,
                   log_features: bool):
    """Mean figures (:func:`means`) of one run, and its fuzzy features
    when ``log_features`` (else None): one unit of
    :func:`time_step_table`, run in a worker."""
    signals = [] if log_features else None
    results = run(scenario_for(task, readings, overrides, seed), episodes,
                  signals)
    return means(results), signals


def time_step_table(task: str, readings: Sequence[str], fixed_episodes: int,
                    learning_episodes: int, seed: int = 0,
                    keep: Dict[float, List[np.ndarray]] = None,
                    extra: Sequence[str] = (),
                    learning_seeds: Sequence[int] = (),
                    workers: int = 2) -> List[TimeStepRow]:
    """One row per fixed role and one for a learning run, under
    ``readings`` and ``extra``; the learning row is the mean over the
    runs of ``learning_seeds`` (default: ``seed`` alone), since a
    learner's choices, discontinuous in its inputs, part ways between
    time steps within one run. ``keep``, when given, receives the first
    learning run's fuzzy features (:func:`run`) by time step. The runs
    are independent and go to a pool of ``workers`` processes."""
    policies = [(f"fixed {role}", fixed(role), fixed_episodes)
                for role in FIXED_ROLES]
    policies.append((f"learning ({learning_episodes} ep.)", [],
                     learning_episodes))
    with worker_pool(workers) as pool:
        # Per policy and time step, the runs of its seeds; only the first
        # learning run logs its features, and only when they are kept.
        runs = {(name, h): [
            pool.submit(_time_step_run, task, readings,
                        [*extra, *overrides, f"time_step={h}"], episodes,
                        run_seed, keep is not None and not overrides
                        and index == 0)
            for index, run_seed in enumerate(
                (learning_seeds or (seed,)) if not overrides else (seed,))]
            for name, overrides, episodes in policies for h in TIME_STEPS}
        done = {unit: [future.result() for future in futures]
                for unit, futures in runs.items()}
    rows = []
    for name, overrides, _ in policies:
        thf, tjerk = {}, {}
        for h in TIME_STEPS:
            figures = [figures for figures, _ in done[name, h]]
            thf[h], tjerk[h] = (
                float(np.mean([f[key] for f in figures]))
                for key in ("thf_integral", "tjerk_integral"))
            if keep is not None and not overrides:
                keep[h] = done[name, h][0][1]
        rows.append(TimeStepRow(name, thf, tjerk))
    return rows


def tjerk(task: str, readings: Sequence[str], episodes: int,
          extra: Sequence[str] = (), role: float = 0.4, seed: int = 0
          ) -> float:
    """Mean integral TJerk (m/s^2) of a fixed role."""
    return float(np.mean(tjerk_values(task, readings, episodes, extra, role,
                                      seed)))


def tjerk_values(task: str, readings: Sequence[str], episodes: int,
                 extra: Sequence[str] = (), role: float = 0.4, seed: int = 0
                 ) -> List[float]:
    """Integral TJerk (m/s^2) of each of ``episodes`` installations of a
    fixed role."""
    return [result.tjerk_integral for result in run(scenario_for(
        task, readings, [*extra, *fixed(role)], seed), episodes)]


@dataclasses.dataclass
class NoiseShare:
    """TJerk (integral, m/s^2) per installation with every force noise on
    and with it off (the same installations: the same episode seeds), and
    the ratio of their means with its 95 % bootstrap interval over the
    installations."""

    on: List[float]
    off: List[float]
    ratio: Estimate


def noise_share(task: str, readings: Sequence[str], episodes: int,
                extra: Sequence[str] = (), role: float = 0.4, seed: int = 0
                ) -> NoiseShare:
    """How much the force noise multiplies TJerk, over ``episodes``
    installations of a fixed role (``extra``: further overrides, e.g.
    :data:`FILTER_OFF`). The two sets of runs go to two processes."""
    with worker_pool(2) as pool:
        on, off = (pool.submit(tjerk_values, task, readings, episodes,
                               overrides, role, seed)
                   for overrides in (extra, [*extra, *NOISE_OFF]))
        on, off = on.result(), off.result()
    return NoiseShare(on, off, ratio_of_means_ci(on, off))


def noise_table(task: str, readings: Sequence[str], episodes: int,
                role: float = 0.4, seed: int = 0
                ) -> Dict[str, Dict[str, float]]:
    """TJerk (integral, m/s^2) of a fixed role with the force noise on,
    only the operator's, only the sensor's, and off; with the readings'
    filter and, if it has one, with the filter off."""
    scenario = scenario_for(task, readings)
    variants = {"readings' filter": ()}
    if scenario.sensing.filter != "none":
        variants["filter off"] = FILTER_OFF
    operator_off, sensor_off = OPERATOR_NOISE_OFF, SENSOR_NOISE_OFF
    table = {}
    for label, extra in variants.items():
        row = {name: tjerk(task, readings, episodes, [*extra, *noise], role,
                           seed)
               for name, noise in (("noise on", ()),
                                   ("operator noise only", sensor_off),
                                   ("sensor noise only", operator_off),
                                   ("noise off", NOISE_OFF))}
        row["ratio"] = row["noise on"] / row["noise off"]
        table[label] = row
    return table


def visitation(signals: Sequence[np.ndarray], scenario: Scenario
               ) -> Dict[str, object]:
    """How a run's learning steps visited the fuzzy state, from each
    episode's features (:func:`run`).

    Returns states visited, the fewest states that hold 90 % of the steps,
    and per feature: the share of samples outside its range, the share of
    steps at which its strongest set changed, and the PERCENTILES
    percentiles of the signal; plus the share of steps at which the crisp
    state changed.
    """
    fuzzy = scenario.fuzzy
    ranges = [fuzzy.force_range, fuzzy.force_rate_range,
              fuzzy.position_range, fuzzy.acceleration_range]
    encoder = FuzzyStateEncoder(ranges, fuzzy.sets_per_signal)
    sets = [np.argmax(np.array([encoder.memberships(s) for s in run_]),
                      axis=2) for run_ in signals]
    states = [np.array([encoder.state_index(s) for s in run_])
              for run_ in signals]
    every = np.concatenate(signals)
    visits = np.bincount(np.concatenate(states), minlength=encoder.num_states)
    ordered = np.sort(visits)[::-1]
    held = int(np.searchsorted(np.cumsum(ordered), 0.9 * visits.sum()) + 1)
    steps = sum(s.size - 1 for s in states)
    report = {
        "steps": int(visits.sum()),
        "states_visited": int((visits > 0).sum()),
        "states_holding_90_percent": held,
        "state_change_rate": float(sum(
            np.count_nonzero(np.diff(s)) for s in states) / steps),
        "features": {},
    }
    for index, name in enumerate(FEATURE_NAMES):
        low, high = ranges[index]
        values = every[:, index]
        report["features"][name] = {
            "out_of_range": float(np.mean((values < low) | (values > high))),
            "set_change_rate": float(sum(
                np.count_nonzero(np.diff(s[:, index])) for s in sets)
                / steps),
            "percentiles": [float(v) for v in
                            np.percentile(values, PERCENTILES)],
        }
    return report


# The loop's stages, in order, by (system name, output port) in the diagram.
LAG_STAGES = (("command", "human", "command"),
              ("muscle force", "human_arm", "muscle_force"),
              ("sensed force f_h", "human", "f_h"),
              ("controller's force", "force_sensing", "f"),
              ("desired motion", "admittance", "desired_motion"))


def loop_lag(task: str, time_step: float, at: float = 1.0,
             step: float = 1e-3, ticks: int = 12) -> Dict[str, int]:
    """Ticks from a ``step`` (m or rad) of the plant's first position at
    ``at`` s to the first change of each stage of :data:`LAG_STAGES` that
    the default loop has (noise off, alpha_1 fixed at 0.2, the sensor's
    quantisation off so that the step is not rounded away); None if a
    stage has not changed within ``ticks``."""
    scenario = scenario_for(task, (), [*NOISE_OFF, *fixed(0.2),
                                       "sensing.resolution=0.0",
                                       f"time_step={time_step}"])
    traces = []
    for bump in (0.0, step):
        runner = EpisodeRunner(scenario)
        runner.start_episode(0)
        runner.advance_to(at)
        context = runner.simulator.get_context()
        plant = runner.system.station.plant
        plant_context = plant.GetMyMutableContextFromRoot(context)
        q = plant.GetPositions(plant_context).copy()
        q[0] += bump
        plant.SetPositions(plant_context, q)
        diagram = runner.system.diagram
        ports = {label: diagram.GetSubsystemByName(system)
                 .GetOutputPort(port)
                 for label, system, port in LAG_STAGES
                 if diagram.HasSubsystemNamed(system)
                 and diagram.GetSubsystemByName(system).HasOutputPort(port)}
        trace = []
        for tick in range(ticks):
            trace.append({label: port.Eval(port.get_system()
                                           .GetMyContextFromRoot(context))
                          .copy() for label, port in ports.items()})
            runner.simulator.AdvanceTo(at + (tick + 1) * time_step)
        traces.append(trace)
    base, bumped = traces
    return {label: next((tick for tick in range(ticks)
                         if not np.array_equal(base[tick][label],
                                               bumped[tick][label])), None)
            for label in base[0]}


@dataclasses.dataclass
class PairedSpread:
    """Integral THF and TJerk at each h, one value per pair (an episode of
    one fixed role, or a learning run's mean)."""

    values: Dict[str, Dict[float, np.ndarray]]  # metric -> h -> pairs

    def mean(self, name: str, h: float) -> Estimate:
        """Mean over the pairs with its 95 % BCa bootstrap interval (of a
        positive quantity: never below zero)."""
        return bootstrap_ci(self.values[name][h])

    def ratio(self, name: str, h: float) -> Estimate:
        """Geometric mean over the pairs of value(h) / value(1 ms), minus
        1, with its 95 % t interval (a pair shares its seed)."""
        logs = mean_ci(np.log(self.values[name][h]
                              / self.values[name][0.001]))
        return Estimate(*(math.expm1(v) for v in (logs.mean, logs.low,
                                                  logs.high)), logs.n)


def _paired(pairs: Callable[[float], List[Dict[str, float]]]
            ) -> PairedSpread:
    """PairedSpread of ``pairs(h)``, each pair's :func:`means`, at each of
    TIME_STEPS."""
    values = {"thf": {}, "tjerk": {}}
    for h in TIME_STEPS:
        figures = pairs(h)
        for name in values:
            values[name][h] = np.array([f[f"{name}_integral"]
                                        for f in figures])
    return PairedSpread(values)


def paired_spread(task: str, role: float, episodes: int, seed: int = 0
                  ) -> PairedSpread:
    """``episodes`` installations at fixed ``role`` at each of
    TIME_STEPS, the defaults otherwise; one pair per installation."""
    return _paired(lambda h: [means([result]) for result in run(
        scenario_for(task, (), [*fixed(role), f"time_step={h}"], seed),
        episodes)])


def paired_learning_spread(task: str, runs: int, episodes: int,
                           seed: int = 0) -> PairedSpread:
    """``runs`` default learning runs (seeds ``seed`` ... ``seed + runs -
    1``) of ``episodes`` installations each at each of TIME_STEPS; one
    pair per run, its mean over the installations. A learner's choices
    are discontinuous in its inputs, so the runs of one seed part ways
    across h: only their distribution can agree."""
    return _paired(lambda h: [means(run(scenario_for(
        task, (), [f"time_step={h}"], seed + k), episodes))
        for k in range(runs)])


def coupled_growth_rate(scenario: Scenario, alpha: float, stiffness: float,
                        lag: float) -> tuple:
    """(largest real part of the closed-loop poles (1/s), its frequency
    (Hz)) of one axis of the operator-admittance loop, continuous and
    linear: the panel follows the admittance law exactly, the operator's
    force is H_m(s) (K + D s) (x_ref - x) - m s^2 x through the
    configured low-pass filter, with a pure lag of ``lag`` s (first-order
    Pade) for the loop's ticks. Positive: the loop is unstable."""
    op, sensing = scenario.operator, scenario.sensing
    mass, damping = felt_admittance(scenario.admittance, alpha, 0.0)
    poly = np.polynomial.polynomial
    admittance = [scenario.admittance.stiffness * mass
                  / scenario.admittance.mass, damping, mass]
    muscle = poly.polymul([1.0, op.muscle_time_constant],
                          [1.0, op.contraction_time_constant])
    low_pass = (np.array([1.0]) if FilterKind.parse(
        sensing.filter, "sensing.filter") == FilterKind.NONE
        else filter_denominator(sensing)[::-1])
    gain = low_pass[0]  # unit DC gain: numerator a_N
    arm = poly.polyadd([stiffness, op.damping_to_stiffness * stiffness],
                       poly.polymul([0.0, 0.0, op.hand_mass], muscle))
    left = poly.polymul(poly.polymul(poly.polymul(admittance, low_pass),
                                     muscle), [1.0, lag / 2.0])
    right = poly.polymul(gain * arm, [1.0, -lag / 2.0])
    roots = poly.polyroots(poly.polyadd(left, right))
    top = roots[np.argmax(roots.real)]
    return float(top.real), float(abs(top.imag) / (2.0 * math.pi))
