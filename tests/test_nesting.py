"""A user's diagram nests the built CooperationDiagram and reads its
exported ports; what it logs is what the runner's own logs hold."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from roledrake.config import load_scenario
from roledrake.diagram import LOG_PERIOD, make_diagram
from roledrake.systems.metrics import TOTAL_NAMES


def test_a_users_diagram_nests_the_cooperation_diagram():
    scenario = load_scenario(task="one_dof", overrides=[
        "visualization.record=false"])
    system = make_diagram(scenario)
    names = [system.diagram.get_output_port(index).get_name()
             for index in range(system.diagram.num_output_ports())]
    assert names == ["alpha", "f_h", "panel_state", "totals"]
    builder = DiagramBuilder()
    inner = builder.AddSystem(system.diagram)
    alpha = LogVectorOutput(inner.GetOutputPort("alpha"), builder,
                            LOG_PERIOD)
    totals = LogVectorOutput(inner.GetOutputPort("totals"), builder,
                             LOG_PERIOD)
    outer = builder.Build()
    simulator = Simulator(outer)
    context = simulator.get_mutable_context()
    # The station finds its systems from any root that holds them.
    system.station.set_initial_conditions(context)
    simulator.AdvanceTo(0.5)
    inner_context = outer.GetSubsystemContext(inner, context)
    own = system.logs["alpha"].FindLog(context)  # from the root
    logged = alpha.FindLog(context)
    assert logged.num_samples() == own.num_samples() > 10
    np.testing.assert_array_equal(logged.data(), own.data())
    ticks = totals.FindLog(context).data()[TOTAL_NAMES.index("ticks"), -1]
    assert ticks == round(0.5 / scenario.time_step)
    assert system.diagram.GetOutputPort("f_h").Eval(inner_context).shape \
        == (1,)
