"""The zone bandit by hand: its zone is the position set of the largest
membership; a zone holds the role chosen on entering it; the cost accrued
in a zone is that role's outcome there, folded into the zone's mean when
an installation ends; least-tried roles first while learning, the lowest
mean after and when frozen; and it learns on the 1-DOF loop."""

import numpy as np
import pytest

from roledrake.config import (FEATURE_NAMES, FuzzyConfig, LearningConfig,
                              ZoneBanditConfig, load_scenario)
from roledrake.runner import EpisodeRunner
from roledrake.systems.contract import LearningAllocator
from roledrake.systems.zone_bandit import ZoneBandit

from conftest import step_discrete

ZONES = 3
ROLES = (0.1, 0.2, 0.4, 0.6, 0.8, 1.0)
POSITION = FEATURE_NAMES.index("position")


def _bandit(frozen=False, tries=1):
    bandit = ZoneBandit(ZoneBanditConfig(tries=tries),
                        LearningConfig(frozen=frozen, initial_role=0.4),
                        FuzzyConfig(sets_per_signal=ZONES))
    return bandit, bandit.CreateDefaultContext()


def _feed(bandit, context, zone: int, cost: float) -> float:
    """One learning step with the panel in ``zone`` and the episode's cost
    so far ``cost``; the role alpha_1 after it."""
    memberships = np.zeros(len(FEATURE_NAMES) * ZONES)
    memberships[POSITION * ZONES + zone] = 0.7
    memberships[POSITION * ZONES + (zone + 1) % ZONES] = 0.3
    memberships[0] = 1.0    # another signal's sets are not the zone
    bandit.GetInputPort("memberships").FixValue(context, memberships)
    bandit.GetInputPort("cost").FixValue(context, [cost])
    step_discrete(bandit, context)
    return bandit.GetOutputPort("alpha").Eval(context)[0]


def _episode(bandit, context, visits):
    """Runs ``visits`` [(zone, cost so far)], returns the roles, and the
    learned state as the runner reads it when the installation ends."""
    roles = [_feed(bandit, context, zone, cost) for zone, cost in visits]
    learned = bandit.get_learned_state(context)
    context.SetTimeStateAndParametersFrom(bandit.CreateDefaultContext())
    bandit.set_learned_state(context, learned)
    return roles, learned


def test_it_is_a_learning_allocator_with_a_table_per_zone():
    bandit, context = _bandit()
    assert isinstance(bandit, LearningAllocator)
    assert bandit.get_learned_state(context).shape == (2 * ZONES, 6)
    with pytest.raises(ValueError, match="shape"):
        bandit.set_learned_state(context, np.zeros((ZONES, 6)))
    with pytest.raises(ValueError, match="negative counts"):
        table = np.zeros((2 * ZONES, 6))
        table[ZONES, 0] = -1
        bandit.set_learned_state(context, table)


def test_a_zone_holds_its_role_and_is_charged_the_cost_accrued_in_it():
    bandit, context = _bandit()
    # Zone 0 tries its first role (0.1), zone 1 starts its order at action
    # 2 (0.4), zone 2 at action 4 (0.8).
    roles, learned = _episode(bandit, context, [
        (0, 0.0), (0, 1.0), (1, 3.0), (1, 3.5), (0, 4.0), (2, 10.0)])
    assert roles == [0.1, 0.1, 0.4, 0.4, 0.1, 0.8]
    means, counts = learned[:ZONES], learned[ZONES:]
    # Zone 0: 0 -> 1 -> 3 (left at 3), back 4 -> 10: 3 + 6 = 9.
    # Zone 1: 3 -> 3.5 -> 4: 1. Zone 2: entered at 10, nothing after.
    assert means[0, 0] == 9.0 and means[1, 2] == 1.0 and means[2, 4] == 0.0
    assert counts.sum() == 3 and counts[0, 0] == counts[1, 2] == 1


def test_least_tried_first_then_the_lowest_mean():
    bandit, context = _bandit(tries=1)
    tried = []
    for cost in (5.0, 2.0, 7.0, 1.0, 9.0, 3.0):
        roles, _ = _episode(bandit, context, [(0, 0.0), (0, cost)])
        tried.append(roles[0])
    assert tried == list(ROLES)                  # each role once
    roles, learned = _episode(bandit, context, [(0, 0.0), (0, 2.0)])
    assert roles[0] == 0.6                       # mean 1, the lowest
    # Its mean goes on: (1 + 2) / 2.
    assert learned[0, 3] == 1.5 and learned[ZONES, 3] == 2


def test_frozen_it_plays_the_lowest_mean_and_learns_nothing():
    bandit, context = _bandit(frozen=True)
    table = np.zeros((2 * ZONES, 6))
    table[0] = [4, 3, 2, 9, 9, 9]
    table[ZONES] = [1, 1, 1, 0, 0, 0]            # roles 0.6-1 untried
    bandit.set_learned_state(context, table)
    roles, learned = _episode(bandit, context, [(0, 0.0), (0, 5.0),
                                                (1, 6.0)])
    assert roles == [0.4, 0.4, 0.4]   # zone 1: nothing tried, initial role
    np.testing.assert_array_equal(learned, table)


@pytest.mark.slow
def test_on_the_one_dof_loop_it_tries_every_role_then_settles():
    scenario = load_scenario(task="one_dof", overrides=[
        "allocator.kind=zone_bandit", "zone_bandit.tries=1",
        "visualization.record=false", "task.time_limit=3.0"])
    runner = EpisodeRunner(scenario)
    for episode in range(7):
        runner.run_episode(episode)
    counts = runner.q_table[scenario.fuzzy.sets_per_signal:]
    # The start's zone (the last set: the whole path ahead) is entered in
    # every installation: all six roles once, then the best once more.
    start = counts[-1]
    assert start.sum() == 7 and start.min() == 1
    # A zone entered fewer than seven times never tried a role twice.
    for row in counts[counts.sum(axis=1) < 7]:
        assert row.max() <= 1
