"""Shared helpers for roledrake's tests."""

import numpy as np
import pytest


def step_discrete(system, context, times=1):
    """Applies the system's unique periodic discrete update ``times`` times,
    advancing the context's time by the update period each time."""
    period = system.GetUniquePeriodicDiscreteUpdateAttribute().period_sec()
    for _ in range(times):
        update = system.EvalUniquePeriodicDiscreteUpdate(context)
        context.SetDiscreteState(update)
        context.SetTime(context.get_time() + period)


@pytest.fixture
def rng():
    return np.random.default_rng(0)
