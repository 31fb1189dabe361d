"""Broken role allocators, one per way to break the allocator contract
(docs/guide/allocators.md); the tests name them as
``broken_allocators:<factory>``."""

import math

from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Adder, ConstantVectorSource, Sine


def raises(config, time_step):
    raise RuntimeError("no gain given")


def not_a_system(config, time_step):
    return 0.4


def no_alpha(config, time_step):
    return ConstantVectorSource([0.4])


def unknown_input(config, time_step):
    system = LeafSystem()
    system.DeclareVectorInputPort("force", 1)
    system.DeclareVectorOutputPort(
        "alpha", 1, lambda context, output: output.SetAtIndex(0, 0.4))
    return system


def wanders(config, time_step):
    # 0.5 + 0.6 sin(2 pi t): above 1 from t = asin(5 / 6) / 2 pi
    # = 0.157 s.
    builder = DiagramBuilder()
    wave = builder.AddSystem(Sine(0.6, 2 * math.pi, 0.0, 1))
    offset = builder.AddSystem(ConstantVectorSource([0.5]))
    total = builder.AddSystem(Adder(2, 1))
    builder.Connect(wave.get_output_port(0), total.get_input_port(0))
    builder.Connect(offset.get_output_port(), total.get_input_port(1))
    builder.ExportOutput(total.get_output_port(), "alpha")
    return builder.Build()


def too_firm(config, time_step):
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource([1.5]))
    builder.ExportOutput(source.get_output_port(), "alpha")
    return builder.Build()
