"""Continuous role adaptation from the interaction force, after Li, Tee,
Chan, Yan, Chua & Limbu, "Continuous role adaptation for human-robot shared
control", IEEE Trans. Robotics 31(3), 2015.

Li et al. let the robot's weight in a shared cost fall as the human's
interaction force grows, so that a human who pushes harder leads more. In
roledrake's terms the human leads with a larger alpha_1 (alpha_1 = 1: the
robot only follows). The law here is roledrake's reading of that principle
(the paper's own game-theoretic law is not reproduced; the reference is
quoted from memory, see docs/guide/allocators.md):

    target = low + (high - low) clip((|f| - f_low) / (f_high - f_low), 0, 1)
    alpha_1[k+1] = alpha_1[k] + (h / tau) (target - alpha_1[k])

on the force after a first-order filter, per tick in Drake C++ primitives.
Per axis (``per_axis``), axis i has its own role, driven by |f_i| alone:
the human who pushes hard along the transport leads there, and not in
the insertion direction unless they push along it too.
"""

from __future__ import annotations

from pydrake.symbolic import MakeVectorVariable, max as sym_max, min as sym_min
from pydrake.symbolic import sqrt
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import SymbolicVectorSystem

from roledrake.config import ForceAdaptationConfig
from roledrake.systems.force_filter import force_filter


class ForceAdaptationAllocator(Diagram):
    """alpha_1 rising with the human's interaction force.

    Input ports:
        f_h: sensed human force (n) N.

    Output ports:
        alpha: the human's role alpha_1 in [low, high] (1; n per axis).

    Inside: ``force_filter`` (a discrete LinearSystem) and ``adaptation``, a
    SymbolicVectorSystem whose state is alpha_1 - ``initial_role`` (one
    entry per axis with ``per_axis``).

    Args:
        config: force range (N), time constant (s), filter cutoff (Hz).
        initial_role: alpha_1 at the start of an episode.
        low, high: the range of alpha_1.
        dim: number of axes n.
        time_step: control period h (s).
        per_axis: one role per axis, each from its own axis's force.
    """

    def __init__(self, config: ForceAdaptationConfig, initial_role: float,
                 low: float, high: float, dim: int, time_step: float,
                 per_axis: bool = False):
        super().__init__()
        builder = DiagramBuilder()
        filtered = builder.AddNamedSystem(
            "force_filter", force_filter(dim, config.cutoff, time_step))
        x = MakeVectorVariable(2 * dim, "x")
        groups = ([(f,) for f in x[:dim]] if per_axis else [x[:dim]])
        # The state is the offset from the initial role, so that the
        # default (zero) state starts every episode there.
        z = MakeVectorVariable(len(groups), "z")
        gain = time_step / config.time_constant
        dynamics, roles = [], []
        for offset, forces in zip(z, groups):
            magnitude = sqrt(sum(f * f for f in forces))
            share = (magnitude - config.force_low) / (config.force_high
                                                     - config.force_low)
            target = low + (high - low) * sym_min(sym_max(share, 0.0), 1.0)
            role = offset + initial_role
            dynamics.append(offset + gain * (target - role))
            roles.append(role)
        law = builder.AddNamedSystem("adaptation", SymbolicVectorSystem(
            state=z, input=x, dynamics=dynamics, output=roles,
            time_period=time_step))
        builder.Connect(filtered.get_output_port(), law.get_input_port())
        builder.ExportInput(filtered.get_input_port(), "f_h")
        builder.ExportOutput(law.get_output_port(), "alpha")
        builder.BuildInto(self)
