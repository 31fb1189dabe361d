"""Standard-normal white noise on a fixed 1 ms grid, the same sample path at
every time step (common random numbers; docs/reference/sensing.md, "The noise grid").

A ``RandomSource`` sampled every tick h draws its own sequence at each h,
so runs at h = 0.5, 1 and 2 ms of one seed differ in their noise as much as
two seeds do, and a comparison across time steps measures the noise's
realisation as much as the discretisation. Here the draws are made every
``NOISE_GRID`` = 1 ms whatever h is:

* h = 1 ms: one draw per tick (the source is the plain per-tick source);
* h = 1 ms / k: each draw is held over its k ticks;
* h = k ms: each tick reads the sum of the k draws of its ms, divided by
  sqrt(k) (the Brownian increment of the 1 ms path over the tick), from a
  moving-sum ``LinearSystem`` run on the grid;
* any other h: one draw per tick of h (no common path).

Each output sample is standard normal, held for ``period`` seconds (the
returned figure): a consumer that wants a white noise of two-sided PSD S
scales it by sqrt(S / period), as with a per-tick source.
"""

from __future__ import annotations

from typing import Tuple

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import LinearSystem, RandomSource

NOISE_GRID = 1e-3  # s, the period of the draws


def _whole(ratio: float) -> int:
    """``ratio`` as a whole number >= 1, or 0 if it is not one."""
    k = round(ratio)
    return k if k >= 1 and abs(ratio - k) < 1e-9 * ratio else 0


def add_white_noise(builder: DiagramBuilder, name: str, size: int,
                    time_step: float) -> Tuple[OutputPort, float]:
    """Adds ``size`` standard normals on the noise grid to ``builder``.

    Args:
        name: the RandomSource's name (the moving sum is ``name + "_sum"``).
        size: number of channels.
        time_step: the consumers' tick h (s).

    Returns:
        (the output port, the period (s) over which each sample is held:
        the grid when h divides it, h otherwise).
    """
    finer = _whole(NOISE_GRID / time_step)
    coarser = _whole(time_step / NOISE_GRID)
    period = NOISE_GRID if finer or coarser else time_step
    source = builder.AddNamedSystem(name, RandomSource(
        RandomDistribution.kGaussian, size, period))
    if coarser <= 1:
        return source.get_output_port(), period
    # State: the last k draws per channel, a shift register run on the grid
    # (a RandomSource's unrestricted update comes before the register's
    # discrete update at each grid time, so the register takes each draw
    # once); output: their sum / sqrt(k), no feedthrough.
    k = coarser
    shift = np.zeros((k, k))
    shift[1:, :-1] = np.eye(k - 1)
    entry = np.zeros((k, 1))
    entry[0, 0] = 1.0
    eye = np.eye(size)
    moving_sum = builder.AddNamedSystem(name + "_sum", LinearSystem(
        np.kron(eye, shift), np.kron(eye, entry),
        np.kron(eye, np.ones((1, k))) / np.sqrt(k),
        np.zeros((size, size)), NOISE_GRID))
    builder.Connect(source.get_output_port(), moving_sum.get_input_port())
    return moving_sum.get_output_port(), time_step
