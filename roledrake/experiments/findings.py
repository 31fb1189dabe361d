"""The bench against published human-subject findings (docs/reference/validation.md).

Each ``row_*`` function runs the 1-DOF task (row (iv): the operator's arm
alone, isometric) under the protocol of one published finding and returns
the numbers and a verdict computed by the rule it states;
:func:`validation_table` runs them all. Nothing here changes an operator
parameter to make a row agree: the protocols select conditions (a fixed
role, a stiff operator) that the studies themselves set.
"""

from __future__ import annotations

import dataclasses
from typing import Dict, List, Sequence

import numpy as np

from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from roledrake.config import load_scenario
from roledrake.output.results import EpisodeResult
from roledrake.runner import EpisodeRunner
from roledrake.experiments.stats import bootstrap_ci, geometric_mean_ci
from roledrake.systems.operator_noise import PhysiologicalForce
from roledrake.trajectories import minimum_jerk_profile

# Installations (noise realisations) per condition; seed of the runs.
EPISODES = 3
SEED = 0
FIXED_ROLES = (0.2, 0.4, 0.6, 1.0)
VARIABLE_DAMPING_GAINS = (0.01, 0.03, 0.1)
# Row (ii): the roles swept and the stiff operator (the top of the
# stiffness range of docs/reference/operator.md, Selen et al. 2009, in both phases).
OSCILLATION_ROLES = (1.0, 0.6, 0.4, 0.2, 0.1)
STIFF_OPERATOR = ("operator.stiffness_transport=1600",
                  "operator.stiffness_precision=1600")
# Row (ii): an index above this means oscillation dominates the force.
ONSET_INDEX = 0.5
# Row (iii): velocity threshold (share of peak) marking movement onset and
# end, as in kinematic studies of reaching.
ONSET_THRESHOLD = 0.05
# Interaction forces of human dyads, 10-30 N (Sawers et al. 2017).
DYAD_FORCE_RANGE = (10.0, 30.0)


@dataclasses.dataclass
class Row:
    """One line of the validation table."""

    finding: str
    source: str
    measured: str
    agrees: str
    numbers: Dict[str, object]


def _run(overrides: Sequence[str], episodes: int = EPISODES
         ) -> List[EpisodeResult]:
    scenario = load_scenario(task="one_dof", overrides=[
        f"seed={SEED}", f"episodes={episodes}", "visualization.record=false",
        *overrides])
    return EpisodeRunner(scenario).run()


def _rms_force(result: EpisodeResult) -> float:
    return float(np.sqrt(np.mean(np.sum(result.series["f_h"] ** 2, axis=1))))


def _effort(results: Sequence[EpisodeResult]) -> Dict[str, float]:
    return {
        "rms_force": float(np.mean([_rms_force(r) for r in results])),
        "thf": float(np.mean([r.thf for r in results])),
        "time": float(np.nanmean([r.completion_time for r in results])),
        "reached": int(sum(r.reached for r in results)),
        "oscillation": float(np.nanmean([r.oscillation_index
                                         for r in results])),
    }


def _change(value: float, reference: float) -> float:
    return 100.0 * (value - reference) / reference


def row_variable_damping(extra: Sequence[str] = ()) -> Row:
    """(i) Variable against fixed damping: effort (RMS interaction force)
    and completion time of the variable-damping law at each gain against
    the best fixed role (lowest RMS force), same operator and seeds; the
    change against the fixed role equal to the law's rest role is
    reported too.

    Agrees when some gain lowers the RMS force below the best fixed role's
    without a longer completion time (the direction the studies report).
    """
    fixed = {role: _effort(_run(["allocator.kind=fixed",
                                 f"learning.fixed_role={role}", *extra]))
             for role in FIXED_ROLES}
    variable = {gain: _effort(_run(["allocator.kind=variable_damping",
                                    f"variable_damping.gain={gain}",
                                    *extra]))
                for gain in VARIABLE_DAMPING_GAINS}
    best_role = min(fixed, key=lambda role: fixed[role]["rms_force"])
    rest_role = load_scenario(task="one_dof").variable_damping.rest_role
    changes = {gain: {
        f"{name}_{against}": _change(v[key], fixed[role][key])
        for name, key in (("rms_force", "rms_force"), ("time", "time"))
        for against, role in (("best", best_role), ("rest", rest_role))}
        for gain, v in variable.items()}
    agrees = any(c["rms_force_best"] < 0.0 and c["time_best"] <= 0.0
                 for c in changes.values())
    best = fixed[best_role]
    measured = "; ".join(
        f"gain {gain}: RMS force {c['rms_force_best']:+.1f} %, time "
        f"{c['time_best']:+.1f} % (against fixed {rest_role}: "
        f"{c['rms_force_rest']:+.1f} %, {c['time_rest']:+.1f} %)"
        for gain, c in changes.items())
    return Row(
        finding="variable damping lowers effort against the best fixed "
                "damping (RMS force >= 20.3 % lower, rise time 22.4 % "
                "shorter)",
        source="variable-damping study, ICRA 2020 (abstract); Duchaine & "
               "Gosselin 2007 (direction only)",
        measured=f"best fixed role {best_role} (RMS force "
                 f"{best['rms_force']:.2f} N, time {best['time']:.2f} s); "
                 + measured,
        agrees="yes" if agrees else "no",
        numbers={"fixed": fixed, "variable": variable,
                 "best_role": best_role, "changes": changes})


def _onset(index: Dict[float, float]) -> float:
    """The heaviest role whose oscillation index exceeds ONSET_INDEX (0 if
    none does)."""
    above = [role for role, value in index.items() if value > ONSET_INDEX]
    return max(above) if above else 0.0


def row_oscillation_onset() -> Row:
    """(ii) Oscillation onset: the oscillation index as the rendered mass
    and damping (alpha_1 M_d, alpha_1 D_d) fall, for the nominal and a
    stiff operator.

    The onset is the heaviest role at which more than half the force's
    power lies in 2-10 Hz. Agrees when the stiff operator's onset comes at
    a heavier role (a higher mass/damping bound) than the nominal one's.
    """
    index = {}
    for name, extra in (("nominal", ()), ("stiff", STIFF_OPERATOR)):
        index[name] = {role: _effort(_run([
            "allocator.kind=fixed", f"learning.fixed_role={role}",
            *extra]))["oscillation"] for role in OSCILLATION_ROLES}
    onset = {name: _onset(values) for name, values in index.items()}
    agrees = onset["stiff"] > onset["nominal"]
    measured = "; ".join(
        f"{name}: " + ", ".join(f"alpha {role} -> {value:.3f}"
                                for role, value in values.items())
        + f" (onset at alpha {onset[name]})"
        for name, values in index.items())
    return Row(
        finding="a stiff operator on a light admittance oscillates: "
                "oscillation appears once virtual mass/damping drop below "
                "a bound that rises with arm stiffness",
        source="Dimeas & Aspragathos 2016; Ferraguti et al. 2019 (bounds "
               "not checked)",
        measured="oscillation index (share of force power in 2-10 Hz, "
                 "pooled over 1 s windows) " + measured,
        agrees="yes" if agrees else "no",
        numbers={"index": index, "onset": onset})


def _profile_shape(time: np.ndarray, speed: np.ndarray):
    """(peak / mean speed, time of peak as a share of the movement) of the
    movement between the first and last sample above ONSET_THRESHOLD of
    the peak."""
    above = np.flatnonzero(speed >= ONSET_THRESHOLD * speed.max())
    start, end = above[0], above[-1]
    moving = speed[start:end + 1]
    duration = time[end] - time[start]
    peak_at = (time[start + int(np.argmax(moving))] - time[start]) / duration
    return float(moving.max() / moving.mean()), float(peak_at)


def row_minimum_jerk(role: float = 0.4) -> Row:
    """(iii) The transport's velocity profile against a minimum-jerk one
    (Flash & Hogan 1985) and the interaction force against human dyads.

    The transport is the motion until the operator's plan ends (its
    planned duration plus the feedback delay); its speed profile, sampled
    at 100 Hz, is compared with an ideal minimum-jerk profile sampled and
    measured the same way: peak / mean speed, time of peak, and R^2 of the
    normalised profile. Agrees when R^2 >= 0.9 and the mean |f_h| of the
    transport lies in the dyads' 10-30 N.
    """
    scenario = load_scenario(task="one_dof")
    operator = scenario.operator
    distance = abs(scenario.task.entrance[0] - scenario.task.start[0])
    duration = distance / operator.transport_speed
    results = _run(["allocator.kind=fixed", f"learning.fixed_role={role}"])
    shapes, r_squared, forces = [], [], []
    for result in results:
        time = result.series["time"]
        inside = time <= duration + operator.feedback_delay
        speed = np.abs(np.gradient(result.series["position"][inside, 0],
                                   time[inside]))
        shapes.append(_profile_shape(time[inside], speed))
        ideal = np.array([distance * minimum_jerk_profile(t, duration)[1]
                          for t in time[inside]])
        # Best time shift of the ideal profile (the delays of the loop).
        lags = range(0, int(0.3 / (time[1] - time[0])))
        fits = [1.0 - np.sum((speed[lag:] - ideal[:ideal.size - lag]) ** 2)
                / np.sum((speed[lag:] - speed[lag:].mean()) ** 2)
                for lag in lags]
        r_squared.append(max(fits))
        forces.append(float(np.mean(np.linalg.norm(
            result.series["f_h"][inside], axis=1))))
    grid = np.arange(0.0, duration + operator.feedback_delay, 0.01)
    ideal_shape = _profile_shape(grid, np.array(
        [minimum_jerk_profile(t, duration)[1] for t in grid]))
    ratio = geometric_mean_ci([s[0] for s in shapes])
    peak = bootstrap_ci([s[1] for s in shapes])
    fit = bootstrap_ci(r_squared)
    force = bootstrap_ci(forces)
    agrees = (fit.mean >= 0.9
              and DYAD_FORCE_RANGE[0] <= force.mean <= DYAD_FORCE_RANGE[1])
    return Row(
        finding="free reaching follows a minimum-jerk, bell-shaped speed "
                "profile (peak/mean 1.875, peak at mid-movement); dyads "
                "carrying an object exchange 10-30 N",
        source="Flash & Hogan 1985; Mielke et al. 2017 (minimum-jerk in "
               "dyad carrying, force figures not checked); Sawers et al. "
               "2017 (10-30 N)",
        measured=f"alpha_1 {role}: peak/mean {ratio.mean:.3f} (ideal "
                 f"{ideal_shape[0]:.3f} by the same measure), peak at "
                 f"{peak.mean:.3f} of the movement (ideal "
                 f"{ideal_shape[1]:.3f}), R^2 {fit.mean:.3f}; mean |f_h| "
                 f"{force.mean:.2f} N",
        agrees="yes" if agrees else "no",
        numbers={"peak_to_mean": ratio, "peak_at": peak, "r_squared": fit,
                 "mean_force": force, "ideal": ideal_shape})


# Row (iv): isometric hand forces (N) in 8 planar directions, within the
# task's range of |f_h| (the studies used 10-40 % of each subject's MVC,
# which the simulated operator has no value for), held for 25 s as in Xu
# et al.; the first second (the muscle filter's transient) is dropped.
ISOMETRIC_FORCES = (5.0, 10.0, 20.0, 40.0)
ISOMETRIC_DIRECTIONS = 8
ISOMETRIC_DURATION = 25.0
ISOMETRIC_SETTLE = 1.0
ISOMETRIC_TICK = 0.001  # s
# Row (iv): the variance counts as elongated along the force when SD
# along / SD across exceeds this.
ELONGATED = 1.2


def _isometric_force(operator, level: float, angle: float,
                     seed: int) -> np.ndarray:
    """The operator's muscle force (samples x 2, N) for a constant planar
    command of ``level`` N at ``angle`` rad, at 1 kHz."""
    builder = DiagramBuilder()
    command = builder.AddSystem(ConstantVectorSource(
        level * np.array([np.cos(angle), np.sin(angle)])))
    arm = builder.AddSystem(PhysiologicalForce(operator, 2, ISOMETRIC_TICK))
    builder.Connect(command.get_output_port(), arm.get_input_port())
    log = LogVectorOutput(arm.get_output_port(), builder, ISOMETRIC_TICK)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    diagram.SetRandomContext(simulator.get_mutable_context(),
                             RandomGenerator(seed))
    simulator.AdvanceTo(ISOMETRIC_DURATION)
    data = log.FindLog(simulator.get_context())
    return data.data().T[data.sample_times() >= ISOMETRIC_SETTLE]


def row_force_direction() -> Row:
    """(iv) The direction of isometric force variability (Friedman et al.
    2011; Xu et al. 2012): the operator's muscle force for a constant
    command in each of 8 planar directions at each level of
    :data:`ISOMETRIC_FORCES`, split along and across the command.

    Agrees when (a) the SD across the force and (b) the SD along it both
    grow with the level (OLS slope over levels > 0), (c) the angular SD of
    the force does not grow with it (slope <= 0), and (d) in about half
    the directions (2 to 6 of 8) the variance is elongated along the force
    (SD along / across > :data:`ELONGATED`), as in Friedman et al.'s
    single-joint directions; "partly" when (a)-(c) hold but not (d).
    """
    operator = load_scenario(task="arm").operator
    along, across, angular, elongated = [], [], [], []
    for level_index, level in enumerate(ISOMETRIC_FORCES):
        rows = []
        for k in range(ISOMETRIC_DIRECTIONS):
            angle = 2.0 * np.pi * k / ISOMETRIC_DIRECTIONS
            force = _isometric_force(
                operator, level, angle,
                SEED + level_index * ISOMETRIC_DIRECTIONS + k)
            unit = np.array([np.cos(angle), np.sin(angle)])
            parallel = force @ unit
            perpendicular = force @ np.array([-unit[1], unit[0]])
            rows.append((np.std(parallel), np.std(perpendicular),
                         np.degrees(np.std(np.arctan2(perpendicular,
                                                      parallel)))))
        rows = np.array(rows)
        along.append(rows[:, 0].mean())
        across.append(rows[:, 1].mean())
        angular.append(rows[:, 2].mean())
        elongated.append(int(np.sum(rows[:, 0] / rows[:, 1] > ELONGATED)))
    slopes = {name: float(np.polyfit(ISOMETRIC_FORCES, values, 1)[0])
              for name, values in (("along", along), ("across", across),
                                   ("angular", angular))}
    scaling = (slopes["across"] > 0 and slopes["along"] > 0
               and slopes["angular"] <= 0)
    half = all(2 <= count <= 6 for count in elongated)
    levels = ", ".join(
        f"{level:g} N: {a:.2f} / {c:.2f} N, {g:.1f} deg, {e}/8"
        for level, a, c, g, e in zip(ISOMETRIC_FORCES, along, across,
                                     angular, elongated))
    return Row(
        finding="isometric hand force varies across its direction as well "
                "as along it: the SD across grows with force like the SD "
                "along, the angular SD does not grow; the variance is "
                "elongated along the force in about half the directions",
        source="Friedman, Latash & Zatsiorsky 2011; Xu et al. 2012 "
               "(abstracts)",
        measured=f"constant command, 8 directions, 25 s, SD along / "
                 f"across, angular SD, directions elongated: {levels}; "
                 f"slopes along {slopes['along']:.3f}, across "
                 f"{slopes['across']:.3f} N/N, angular "
                 f"{slopes['angular']:.3f} deg/N",
        agrees=("yes" if scaling and half else
                "partly (scaling: yes; elongated in about half the "
                "directions: no)" if scaling else "no"),
        numbers={"along": along, "across": across, "angular": angular,
                 "elongated": elongated, "slopes": slopes})


def validation_table() -> List[Row]:
    """Every row, the default operator; row (i) again with the pace
    adaptation on (its protocol lets subjects choose their pace)."""
    paced = row_variable_damping(["operator.pace_adaptation=true"])
    paced.finding += " [operator with pace adaptation]"
    return [row_variable_damping(), paced, row_oscillation_onset(),
            row_minimum_jerk(), row_force_direction()]


def markdown(rows: Sequence[Row]) -> str:
    """The table as Markdown."""
    lines = ["| published human-subject finding | source | roledrake under "
             "the same protocol | agrees? |", "| --- | --- | --- | --- |"]
    lines += [f"| {r.finding} | {r.source} | {r.measured} | {r.agrees} |"
              for r in rows]
    return "\n".join(lines)

