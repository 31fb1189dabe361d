"""Sizes of a reproduction: presets of seeds, operator variants, episodes,
weights and the one-at-a-time sensitivity settings."""

from __future__ import annotations

import dataclasses
from typing import Dict, Optional, Tuple

from roledrake.config import PAPER_ACTIONS, Choice, OperatorVariant

# The fixed roles of Fig. 12 and the weights of Fig. 13.
FIXED_ROLES = tuple(PAPER_ACTIONS)
PAPER_W1 = (0.0, 0.1, 0.2, 0.4, 0.5, 0.6, 0.8, 1.0)
TASK_NAMES = {"arm": "arm", "one_dof": "1-DOF"}
# One-at-a-time sensitivity settings: name -> (low, high) overrides, around
# the defaults (docs/reference/operator.md for the operator's, docs/reference/readings.md for
# the controller's).
SENSITIVITY: Dict[str, Tuple[Tuple[str, ...], Tuple[str, ...]]] = {
    "feedback_delay": (("operator.feedback_delay=0.1",),
                       ("operator.feedback_delay=0.2",)),
    "stiffness": (("operator.stiffness_transport=150",
                   "operator.stiffness_precision=400"),
                  ("operator.stiffness_transport=600",
                   "operator.stiffness_precision=1600")),
    "noise": (("operator.noise_coefficient=0.05",),
              ("operator.noise_coefficient=0.2",)),
    "speed": (("operator.transport_speed=0.2",
               "operator.insertion_speed=0.05"),
              ("operator.transport_speed=0.8",
               "operator.insertion_speed=0.2")),
    "hand_mass": (("operator.hand_mass=0.01",),
                  ("operator.hand_mass=3.6",)),
    "M_d": (("admittance.mass=10",), ("admittance.mass=40",)),
    "D_d": (("admittance.damping=50",), ("admittance.damping=200",)),
    "force_scale": (("metrics.force_scale=5",), ("metrics.force_scale=20",)),
    "jerk_scale": (("metrics.jerk_scale=15",), ("metrics.jerk_scale=60",)),
}


class OracleSearch(Choice):
    """How the oracle searches the schedules."""

    EXHAUSTIVE = "exhaustive"
    COORDINATE = "coordinate"


Overrides = Tuple[str, ...]
# The scenario's own operator (the nominal one unless overridden).
NOMINAL: Tuple[Overrides, ...] = ((),)


@dataclasses.dataclass(frozen=True)
class OracleSize:
    """Size of the oracle on one task (:mod:`roledrake.experiments.oracle`).

    Its training units are every operator of ``operators`` on every seed
    of ``train_seeds``, its held-out units every operator of
    ``test_operators`` on every seed of ``test_seeds`` (none: the bench
    scores the oracle on its board instead).

    Attributes:
        search: an :class:`OracleSearch` value.
        train_seeds: seeds the schedule and the fixed role are chosen on.
        test_seeds: held-out seeds they are scored on.
        episodes: installations per unit (operator and seed).
        actions: the roles a phase may hold (the paper's six).
        operators: training operators, as scenario overrides each
            (``Operator.overrides()``; the empty tuple: the scenario's own).
        test_operators: held-out operators, likewise.
    """

    search: str
    train_seeds: Tuple[int, ...]
    test_seeds: Tuple[int, ...]
    episodes: int = 1
    actions: Tuple[float, ...] = tuple(PAPER_ACTIONS)
    operators: Tuple[Overrides, ...] = NOMINAL
    test_operators: Tuple[Overrides, ...] = NOMINAL

    def __post_init__(self):
        OracleSearch.parse(self.search, "oracle.search")
        shared = set(self.operators) & set(self.test_operators)
        if shared and set(self.train_seeds) & set(self.test_seeds):
            raise ValueError(f"oracle.test_seeds: held-out seeds must not be "
                             f"training seeds (got {self.test_seeds} and "
                             f"{self.train_seeds})")
        if not self.train_seeds or not self.operators:
            raise ValueError("oracle: needs a training seed and a training "
                             "operator")
        if len(self.test_units()) == 1:
            raise ValueError("oracle: needs no held-out unit or at least two "
                             "(for a confidence interval)")

    def train_units(self) -> Tuple[Tuple[Overrides, int], ...]:
        """(operator overrides, seed) of every training unit."""
        return tuple((operator, seed) for operator in self.operators
                     for seed in self.train_seeds)

    def test_units(self) -> Tuple[Tuple[Overrides, int], ...]:
        """(operator overrides, seed) of every held-out unit."""
        return tuple((operator, seed) for operator in self.test_operators
                     for seed in self.test_seeds)


@dataclasses.dataclass(frozen=True)
class Preset:
    """Size of a reproduction.

    Attributes:
        name: the preset's name.
        episodes: learning installations per run (the paper's 30).
        eval_episodes: installations per fixed-role and frozen run.
        seeds: seeds per task ("arm", "one_dof"); a task without seeds is
            not run.
        variants: operator variants per task (docs/reference/operator.md).
        fuzzy_seeds: seeds per task for the fuzzy allocator (same variants).
        w1_task, w1_values, w1_seeds: the weight sweep of claim 6
            (nominal operator).
        sensitivity: (setting, level) pairs of :data:`SENSITIVITY`, level
            0 low, 1 high, run on ``sensitivity_task`` with the nominal
            operator and ``sensitivity_seeds``.
        time_limit: overrides ``task.time_limit`` (s) when set.
        oracle: the oracle's size per task (the room-to-win row of the
            claims table).
    """

    name: str
    episodes: int
    eval_episodes: int
    seeds: Dict[str, Tuple[int, ...]]
    variants: Dict[str, Tuple[str, ...]]
    fuzzy_seeds: Dict[str, Tuple[int, ...]]
    w1_task: str
    w1_values: Tuple[float, ...]
    w1_seeds: Tuple[int, ...]
    sensitivity: Tuple[Tuple[str, int], ...]
    sensitivity_task: str
    sensitivity_seeds: Tuple[int, ...]
    time_limit: Optional[float] = None
    oracle: Dict[str, OracleSize] = dataclasses.field(default_factory=dict)


# Held-out seeds of the oracle, apart from every training seed.
_HELD_OUT = tuple(range(100, 108))
# The oracle of ``roledrake oracle``, the default study and (without its
# held-out seeds, the board scoring it instead) the default bench, which
# share its result file: exhaustive on the 1-DOF model, coordinate descent
# on the arm, where all 216 schedules on three training seeds x two
# installations (~3 s each) would take ~33 min on 2 cores alone.
ORACLE = {
    "one_dof": OracleSize(OracleSearch.EXHAUSTIVE, (0, 1, 2), _HELD_OUT,
                          episodes=2),
    "arm": OracleSize(OracleSearch.COORDINATE, (0, 1, 2), _HELD_OUT,
                      episodes=2),
}
ALL_VARIANTS = OperatorVariant.values()
ALL_SENSITIVITY = tuple((name, level) for name in SENSITIVITY
                        for level in (0, 1))

PRESETS = {
    # A few minutes of the pipeline end to end, for tests.
    "tiny": Preset(
        name="tiny", episodes=3, eval_episodes=1,
        seeds={"one_dof": (0, 1)}, variants={"one_dof": ("nominal",)},
        fuzzy_seeds={"one_dof": (0,)}, w1_task="one_dof",
        w1_values=(0.0, 0.5, 1.0), w1_seeds=(0,),
        sensitivity=(("hand_mass", 0),), sensitivity_task="one_dof",
        sensitivity_seeds=(0, 1), time_limit=1.5,
        oracle={"one_dof": OracleSize(OracleSearch.EXHAUSTIVE, (0,),
                                      (100, 101), actions=(0.2, 0.4))}),
    # One installation per fixed-role and greedy run (claim 5 pairs them
    # with the learned policy's by operator, seed and installation); its
    # measured time: docs/report.md, "Time".
    "default": Preset(
        name="default", episodes=30, eval_episodes=1,
        seeds={"arm": (0, 1), "one_dof": (0, 1)},
        variants={"arm": ("nominal",), "one_dof": ALL_VARIANTS},
        fuzzy_seeds={"one_dof": (0,)}, w1_task="one_dof",
        w1_values=(0.0, 0.2, 0.5, 0.8, 1.0), w1_seeds=(0,),
        sensitivity=(), sensitivity_task="one_dof", sensitivity_seeds=(),
        oracle=dict(ORACLE)),
    # Paper scale: every variant, every weight, every sensitivity setting.
    "full": Preset(
        name="full", episodes=30, eval_episodes=3,
        seeds={"arm": (0, 1, 2), "one_dof": (0, 1, 2, 3, 4)},
        variants={"arm": ALL_VARIANTS, "one_dof": ALL_VARIANTS},
        fuzzy_seeds={"arm": (0,), "one_dof": (0, 1, 2, 3, 4)},
        w1_task="one_dof", w1_values=PAPER_W1, w1_seeds=(0, 1, 2, 3),
        sensitivity=ALL_SENSITIVITY, sensitivity_task="one_dof",
        sensitivity_seeds=(0, 1, 2),
        oracle={task: OracleSize(OracleSearch.EXHAUSTIVE, (0, 1, 2, 3, 4),
                                 tuple(range(100, 110)), episodes=2)
                for task in ("one_dof", "arm")}),
}


# The default study plus every sensitivity setting on two seeds (about
# 40 minutes on 2 idle cores).
PRESETS["sensitivity"] = dataclasses.replace(
    PRESETS["default"], name="sensitivity", sensitivity=ALL_SENSITIVITY,
    sensitivity_seeds=(0, 1))

