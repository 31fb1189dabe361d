"""The role allocator's sections of a scenario: ``learning``,
``allocator`` and the parameters of the built-in allocators
(docs/guide/allocators.md)."""

import dataclasses
import re
from typing import Dict, List

from roledrake.config.base import PAPER_ACTIONS, Choice, _list


class UpdateRule(Choice):
    """``learning.update_rule``: the bootstrap of the TD target."""

    # On a' = pi(s'), as Algorithm 1 prints it.
    SARSA = "sarsa"
    # On max_a Q(s', a).
    Q_LEARNING = "q_learning"


class Exploration(Choice):
    """``learning.exploration``: how the allocator picks an action."""

    # The paper's: the best action, ties broken at random.
    GREEDY = "greedy"
    # A uniformly random action with probability ``epsilon``.
    EPSILON_GREEDY = "epsilon_greedy"


class ActionForm(Choice):
    """``learning.action_form``: what an action of the paper's learner
    (``allocator.kind: q_learning``) sets."""

    # The paper's: action a sets alpha_1 = learning.actions[a].
    ABSOLUTE = "absolute"
    # Delta-alpha: one step down the sorted learning.actions, keep, one
    # step up, with the current role folded into the state (states x
    # roles rows), so alpha_1 cannot jump.
    DELTA = "delta"


@dataclasses.dataclass
class LearningConfig:
    """Role allocator (Algorithm 1) at ``period`` (k = period / time_step)."""

    actions: List[float] = dataclasses.field(
        default_factory=lambda: list(PAPER_ACTIONS))
    initial_role: float = 0.4
    learning_rate: float = 0.95
    discount: float = 0.9
    period: float = 0.01  # s
    update_rule: str = UpdateRule.SARSA.value
    exploration: str = Exploration.GREEDY.value
    epsilon: float = 0.1
    # A learning allocator acts greedily on its Q and does not update it.
    frozen: bool = False
    # alpha_1 of ``allocator.kind: fixed``.
    fixed_role: float = 0.4
    # alpha_1 per task phase (TASK_PHASES order) of ``allocator.kind:
    # schedule``.
    schedule: List[float] = _list(0.4, 0.4, 0.4)
    # What an action of the paper's learner (q_learning) sets.
    action_form: str = ActionForm.ABSOLUTE.value


class AllocatorKind(Choice):
    """``allocator.kind``: the built-in role allocators (docs/guide/allocators.md);
    any other allocator is named ``"package.module:factory"``."""

    # Tabular Q-learning or SARSA on the crisp fuzzy state (the paper's).
    Q_LEARNING = "q_learning"
    # Fuzzy Q-learning over every firing rule (Glorennec & Jouffe 1997).
    FUZZY_Q = "fuzzy_q"
    # alpha_1 = learning.fixed_role throughout.
    FIXED = "fixed"
    # alpha_1 from f . df/dt (Duchaine & Gosselin 2007).
    VARIABLE_DAMPING = "variable_damping"
    # alpha_1 follows the interaction force (after Li et al. 2015).
    FORCE_ADAPTATION = "force_adaptation"
    # roledrake's own learner: role steps, a switching cost, filtered
    # features, a discount per second (role_learner.*).
    ROLE_LEARNER = "role_learner"
    # One role per task phase, told the phase (learning.schedule): the
    # reference of the oracle, not a method.
    SCHEDULE = "schedule"
    # roledrake's zone bandit: one role per fuzzy position zone, learned
    # from the cost accrued in the zone (zone_bandit.*).
    ZONE_BANDIT = "zone_bandit"


# The built-in kinds that give one role per axis with allocator.per_axis.
PER_AXIS_KINDS = (AllocatorKind.FIXED, AllocatorKind.VARIABLE_DAMPING,
                  AllocatorKind.FORCE_ADAPTATION)

# ``allocator.kind`` of a user's allocator: an importable module and the
# name of its factory in it.
FACTORY_PATTERN = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")


@dataclasses.dataclass
class OscillationGuardConfig:
    """A safety layer around any allocator, after Dimeas & Aspragathos
    (2016): while the force oscillates, alpha_1 is raised to at least
    ``raised_role`` (the felt damping alpha_1 D_d rises with it).

    The force above ``band_cutoff`` (a first-order high-pass) is squared and
    averaged with time constant ``window``; the force oscillates while that
    mean square exceeds ``threshold`` squared.
    """

    enabled: bool = False
    band_cutoff: float = 2.0  # Hz
    window: float = 0.25  # s
    threshold: float = 2.0  # N RMS
    raised_role: float = 1.0


@dataclasses.dataclass
class AllocatorConfig:
    """The role allocator of the loop (docs/guide/allocators.md).

    ``kind`` is a built-in name (:class:`AllocatorKind`), the paper's
    ``q_learning`` by default, or ``"package.module:factory"``. A factory
    is called as ``factory(config, time_step)`` with this section and the
    control period (s) and returns a Drake System (see
    :mod:`roledrake.systems.contract`); ``params`` are its settings. The
    built-ins read their own sections (``variable_damping``,
    ``force_adaptation``, ``role_learner``, ``zone_bandit``).
    """

    kind: str = AllocatorKind.Q_LEARNING.value
    params: Dict[str, float] = dataclasses.field(default_factory=dict)
    # One alpha_1 per task axis (on the arm: insertion along x, transport
    # along y, z) for the built-ins in PER_AXIS_KINDS; a user factory may
    # read it too (docs/guide/allocators.md, "Per-axis roles").
    per_axis: bool = False
    # The roles per axis of ``fixed`` with ``per_axis`` (one per axis);
    # empty: learning.fixed_role on every axis.
    axis_roles: List[float] = dataclasses.field(default_factory=list)
    oscillation_guard: OscillationGuardConfig = dataclasses.field(
        default_factory=OscillationGuardConfig)


@dataclasses.dataclass
class VariableDampingConfig:
    """Variable damping after Duchaine & Gosselin (2007), as alpha_1.

    The rendered damping alpha_1 D_d falls while the human pushes harder
    along the motion (f . df/dt > 0, intent to accelerate) and rises while
    they let go (intent to decelerate):
    ``alpha_1 = clip(rest_role - gain * (f . df/dt) / max(|f|, deadband)
    / D_d, low, high)`` with ``low``, ``high`` the smallest and largest
    ``learning.actions``.
    """

    # alpha_1 when the force does not change.
    rest_role: float = 0.4
    # Damping change per N/s of force rate along the force (N s/m per N/s).
    gain: float = 0.3
    # Cutoff (Hz) of the first-order filter of the force and its rate.
    cutoff: float = 5.0
    # |f| counts as at least this (N) in the division, so that a small,
    # directionless force hardly moves alpha_1.
    force_deadband: float = 1.0


@dataclasses.dataclass
class ForceAdaptationConfig:
    """alpha_1 following the interaction force, after Li et al. (2015):
    the harder the human pushes, the more they lead (alpha_1 towards the
    largest ``learning.actions``).

    ``target = low + (high - low) clip((|f| - force_low) / (force_high -
    force_low), 0, 1)`` on the force filtered at ``cutoff``; alpha_1 moves
    to it with time constant ``time_constant``, from
    ``learning.initial_role``.
    """

    force_low: float = 5.0  # N
    force_high: float = 40.0  # N
    time_constant: float = 0.5  # s
    cutoff: float = 5.0  # Hz


@dataclasses.dataclass
class RoleLearnerConfig:
    """roledrake's own learner (docs/guide/allocators.md), against the measured
    causes of the paper learner's chattering.

    Its state is the crisp fuzzy state of the features filtered with
    ``feature_time_constant`` on ``sets_per_signal`` sets per signal
    (ranges ``fuzzy.*``), times the current role; its actions move the
    role one step down, keep it or one step up through the sorted
    ``learning.actions``. The reward is minus the cost of the step minus
    ``switch_cost`` per role step moved; the discount is
    ``discount_per_second`` to the power of ``learning.period``; Q starts
    at ``initial_value`` (0 is optimistic: every reward is negative) plus
    ``keep_prior`` on "keep". ``learning.frozen``, ``learning.update_rule``
    and ``learning.exploration`` / ``epsilon`` apply as to the paper's.
    """

    sets_per_signal: int = 3
    feature_time_constant: float = 0.1  # s
    switch_cost: float = 1.0  # cost units (OES) per role step
    discount_per_second: float = 0.5
    learning_rate: float = 0.2
    initial_value: float = 0.0
    keep_prior: float = 0.5


@dataclasses.dataclass
class ZoneBanditConfig:
    """roledrake's zone bandit (docs/guide/allocators.md): one role per zone of
    the position feature (its ``fuzzy.sets_per_signal`` sets), chosen by
    the mean cost (OES) the role accrued in that zone in earlier
    installations. While learning, every role is first tried ``tries``
    times in every zone. ``learning.actions``, ``initial_role`` (the role
    of a zone nothing was tried in), ``period`` and ``frozen`` apply."""

    tries: int = 2
