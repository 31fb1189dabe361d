"""Which allocator a scenario runs: the built-ins by name, any other from
``"package.module:factory"`` (docs/guide/allocators.md).

Workers of a sweep rebuild the allocator from the scenario's YAML, so a
user's factory only needs to be importable there.
"""

from __future__ import annotations

import importlib
import inspect
from typing import Callable, Dict

from pydrake.systems.framework import System

from roledrake.config import (FEATURE_NAMES, AllocatorKind, ConfigError,
                              Scenario, allocator_kind)
from roledrake.guard import Terminated
from roledrake.systems.allocator import QLearningRoleAllocator
from roledrake.systems.contract import LOOP_SIGNALS
from roledrake.systems.fixed_role import FixedRole
from roledrake.systems.force_adaptation import ForceAdaptationAllocator
from roledrake.systems.fuzzy_allocator import FuzzyQLearningRoleAllocator
from roledrake.systems.oscillation_guard import OscillationGuard
from roledrake.systems.phase_schedule import PhaseScheduledRoleAllocator
from roledrake.systems.role_learner import RoleLearner
from roledrake.systems.variable_damping import VariableDampingAllocator
from roledrake.systems.zone_bandit import ZoneBandit
from roledrake.task import TaskGeometry


def _q_learning(scenario: Scenario) -> System:
    return QLearningRoleAllocator(
        scenario.learning,
        scenario.fuzzy.sets_per_signal ** len(FEATURE_NAMES))


def _fuzzy_q(scenario: Scenario) -> System:
    return FuzzyQLearningRoleAllocator(scenario.learning, len(FEATURE_NAMES),
                                       scenario.fuzzy.sets_per_signal)


def _fixed(scenario: Scenario) -> System:
    allocator = scenario.allocator
    if allocator.per_axis:
        return FixedRole(allocator.axis_roles or [
            scenario.learning.fixed_role] * scenario.task.dim)
    return FixedRole(scenario.learning.fixed_role)


def _force_adaptation(scenario: Scenario) -> System:
    actions = scenario.learning.actions
    return ForceAdaptationAllocator(
        scenario.force_adaptation, scenario.learning.initial_role,
        min(actions), max(actions), scenario.task.dim, scenario.time_step,
        scenario.allocator.per_axis)


def _role_learner(scenario: Scenario) -> System:
    return RoleLearner(scenario.role_learner, scenario.learning,
                       scenario.fuzzy)


def _zone_bandit(scenario: Scenario) -> System:
    return ZoneBandit(scenario.zone_bandit, scenario.learning,
                      scenario.fuzzy)


def _schedule(scenario: Scenario) -> System:
    return PhaseScheduledRoleAllocator(
        scenario.learning,
        scenario.fuzzy.sets_per_signal ** len(FEATURE_NAMES),
        TaskGeometry(scenario.task))


def _variable_damping(scenario: Scenario) -> System:
    actions = scenario.learning.actions
    return VariableDampingAllocator(
        scenario.variable_damping, scenario.admittance.damping, min(actions),
        max(actions), scenario.task.dim, scenario.time_step,
        scenario.allocator.per_axis)


BUILT_IN: Dict[AllocatorKind, Callable[[Scenario], System]] = {
    AllocatorKind.Q_LEARNING: _q_learning,
    AllocatorKind.FUZZY_Q: _fuzzy_q,
    AllocatorKind.FIXED: _fixed,
    AllocatorKind.VARIABLE_DAMPING: _variable_damping,
    AllocatorKind.FORCE_ADAPTATION: _force_adaptation,
    AllocatorKind.ROLE_LEARNER: _role_learner,
    AllocatorKind.SCHEDULE: _schedule,
    AllocatorKind.ZONE_BANDIT: _zone_bandit,
}


# What a user's module or factory may raise that is reported as its fault:
# anything but the signals (Ctrl-C, SIGTERM), which stop the command.
_SIGNALS = (KeyboardInterrupt, Terminated)


def _reason(error: BaseException) -> str:
    """``error`` in a few words (which sys.exit call, for a SystemExit)."""
    if isinstance(error, SystemExit):
        return f"SystemExit: sys.exit({error.code!r}) was called"
    text = " ".join(str(error).split())
    text = text if len(text) <= 200 else text[:197] + "..."
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


def _import_factory(kind: str) -> Callable:
    module_name, _, name = kind.partition(":")
    try:
        module = importlib.import_module(module_name)
    except _SIGNALS:
        raise
    except BaseException as error:   # SystemExit too: one line, exit 2
        raise ConfigError(f"allocator.kind: cannot import {module_name!r} "
                          f"({_reason(error)})") from None
    factory = getattr(module, name, None)
    if not callable(factory):
        raise ConfigError(f"allocator.kind: {module_name!r} has no "
                          f"callable {name!r}")
    return factory


def _task_arguments(factory: Callable, scenario: Scenario) -> Dict:
    """The keyword arguments a user's factory declares (by name, or with
    ``**kwargs``) of ``period`` (s, the learning period) and ``axes`` (the
    task's translational axes: 1 or 3), so that one allocator fits both
    tasks; a factory of two arguments gets neither."""
    offered = {"period": scenario.learning.period,
               "axes": scenario.task.dim}
    try:
        parameters = inspect.signature(factory).parameters.values()
    except (TypeError, ValueError):   # a builtin without a signature
        return {}
    if any(p.kind is p.VAR_KEYWORD for p in parameters):
        return offered
    names = {p.name for p in parameters}
    return {name: value for name, value in offered.items() if name in names}


def make_allocator(scenario: Scenario) -> System:
    """The allocator ``scenario`` names, checked against the contract of
    :mod:`roledrake.systems.contract` (before it is wired), inside the
    oscillation guard when ``allocator.oscillation_guard.enabled``.

    Raises:
        ConfigError: one line naming ``allocator.kind``: the factory
            cannot be imported, raises (any exception, SystemExit
            included; Ctrl-C and SIGTERM pass through), or returns something that is not a
            System with an ``alpha`` output (1, or one per task axis) and
            loop-signal inputs.
    """
    kind = allocator_kind(scenario)
    if kind in AllocatorKind.values():
        system = BUILT_IN[AllocatorKind(kind)](scenario)
    else:
        factory = _import_factory(kind)
        try:
            system = factory(scenario.allocator, scenario.time_step,
                             **_task_arguments(factory, scenario))
        except _SIGNALS:
            raise
        except BaseException as error:
            raise ConfigError(f"allocator.kind: factory {kind!r} raised "
                              f"{_reason(error)}") from None
    if not isinstance(system, System):
        raise ConfigError(f"allocator.kind: factory {kind!r} returned "
                          f"{type(system).__name__}, not a Drake System")
    if not system.HasOutputPort("alpha"):
        raise ConfigError(f"allocator.kind: {kind!r} has no output port "
                          f"'alpha'")
    size, axes = system.GetOutputPort("alpha").size(), scenario.task.dim
    if size not in (1, axes):
        per_axis = f" or the task's {axes} axes" if axes > 1 else ""
        raise ConfigError(f"allocator.kind: {kind!r} output 'alpha' has "
                          f"size {size}, not 1{per_axis}")
    for index in range(system.num_input_ports()):
        name = system.get_input_port(index).get_name()
        if name not in LOOP_SIGNALS:
            raise ConfigError(f"allocator.kind: {kind!r} declares input "
                              f"{name!r}, not a loop signal; the loop has "
                              f"{sorted(LOOP_SIGNALS)}")
    guard = scenario.allocator.oscillation_guard
    if guard.enabled:
        return OscillationGuard(system, guard, scenario.task.dim,
                                scenario.time_step)
    return system
