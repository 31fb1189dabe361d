"""Acceptance figures of issue 10 on the 1-DOF model (docs/report.md):
integral THF and TJerk agree within 10 % at h = 0.5, 1 and 2 ms, and with
the default sensing chain TJerk with all force noise on is at most 3x
TJerk with it off."""

import pytest

from roledrake.experiments import validity

# Every figure is a set of runs (minutes in all).
pytestmark = pytest.mark.slow

POLICIES = ["fixed 0.2", "fixed 0.4", "fixed 1.0", "learning (5 ep.)"]
# At alpha_1 0.2 the loop of the precision phase is unstable (stiff arm,
# light admittance: docs/report.md): its totals are those of a
# growing oscillation seeded by the noise, so they agree across time steps
# only because every h draws the same noise path (the 1 ms noise grid).
# The learning run is docs/report.md's, 5 installations, as the
# mean over seeds 0-2: a learner's choices are discontinuous in its
# inputs, so one run at different h parts ways (seed 0 differs by 13.5 %
# in TJerk at 2 ms, seed 1 by 11.1 % in THF; the means over seeds 0-3
# agree within 6.4 %).
CASES = [(policy, name) for policy in POLICIES for name in ("thf", "tjerk")]


@pytest.fixture(scope="module")
def default_rows():
    return {row.policy: row for row in validity.time_step_table(
        "one_dof", (), fixed_episodes=1, learning_episodes=5, extra=(),
        learning_seeds=(0, 1, 2))}


@pytest.mark.parametrize("policy, name", CASES)
def test_integral_metrics_do_not_depend_on_the_time_step(
        default_rows, policy, name):
    row = default_rows[policy]
    assert row.spread(name) <= 10.0, getattr(row, name)


# One installation does not measure the share: noise-off TJerk varies
# 3.6-fold between installations (5.6-20 m/s^2 over 40), and seed 0's
# first has the highest ratio of its first ten (3.47x; the others
# 1.86-3.37x). Over 10 the ratio of the means is 2.62x [2.28, 3.03], over
# 40 2.35x [2.14, 2.58] (scripts/noise_share.py, docs/report.md).
def test_force_noise_at_most_triples_tjerk_with_the_default_chain():
    share = validity.noise_share("one_dof", (), episodes=10)
    assert share.ratio.mean <= 3.0, share.ratio
