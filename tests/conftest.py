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


def record_watch_times(runner):
    """The simulated times (s) at which ``runner``'s non-finite watch runs
    from now on (a list that grows as the runner advances)."""
    times = []
    is_finite = runner.watch.is_finite
    runner.watch.is_finite = lambda: (
        times.append(runner.simulator.get_context().get_time())
        or is_finite())
    return times


@pytest.fixture
def rng():
    return np.random.default_rng(0)


@pytest.fixture(autouse=True, scope="session")
def _oracle_result_files(tmp_path_factory):
    """Oracle searches keep their result files in a folder of the test
    session's own (never the user's cache), for subprocesses too."""
    import os
    os.environ["ROLEDRAKE_CACHE"] = str(tmp_path_factory.mktemp("cache"))
    yield
