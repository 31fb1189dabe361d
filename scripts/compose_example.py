"""Composing roledrake's systems into one's own Drake diagram.

Here the "robot" is ideal: the panel follows the admittance command exactly
(its desired motion is fed back as the measured panel state), the human's
role is fixed at 0.4 and the metrics run beside. Replace any piece with your
own system: the ports are plain vectors with units in the docstrings.

Run: python scripts/compose_example.py
"""

from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, RandomSource

from roledrake.config import (AdmittanceConfig, MetricsConfig,
                              OneDofTaskConfig, OperatorConfig)
from roledrake.systems import (AdmittanceController, CooperationMetrics,
                               HumanForceModel, PhysiologicalForce)
from roledrake.systems.metrics import TOTAL_NAMES
from roledrake.task import TaskGeometry


def build(time_step: float = 0.001):
    geometry = TaskGeometry(OneDofTaskConfig())
    builder = DiagramBuilder()
    human = builder.AddNamedSystem(
        "human", HumanForceModel(OperatorConfig(), geometry, time_step))
    noise = builder.AddNamedSystem("noise", RandomSource(
        RandomDistribution.kGaussian, human.GetInputPort("noise").size(),
        time_step))
    # The arm's muscle dynamics, signal-dependent noise and tremor.
    arm = builder.AddNamedSystem("arm", PhysiologicalForce(
        OperatorConfig(), geometry.dim, time_step))
    admittance = builder.AddNamedSystem("admittance", AdmittanceController(
        AdmittanceConfig(mass=20.0, damping=100.0), geometry.start,
        time_step))
    role = builder.AddNamedSystem("role", ConstantVectorSource([0.4]))
    metrics = builder.AddNamedSystem("metrics", CooperationMetrics(
        MetricsConfig(), geometry, time_step))

    builder.Connect(noise.get_output_port(), human.GetInputPort("noise"))
    builder.Connect(human.GetOutputPort("command"), arm.GetInputPort("command"))
    builder.Connect(arm.GetOutputPort("muscle_force"),
                    human.GetInputPort("muscle_force"))
    builder.Connect(human.GetOutputPort("f_h"), admittance.GetInputPort("f_h"))
    builder.Connect(role.get_output_port(), admittance.GetInputPort("alpha"))
    # Ideal robot: the panel is where the admittance law puts it.
    builder.Connect(admittance.GetOutputPort("desired_motion"),
                    human.GetInputPort("panel_state"))
    builder.Connect(human.GetOutputPort("f_h"), metrics.GetInputPort("f_h"))
    builder.Connect(admittance.GetOutputPort("jerk"),
                    metrics.GetInputPort("jerk"))
    builder.Connect(admittance.GetOutputPort("desired_motion"),
                    metrics.GetInputPort("panel_state"))
    return builder.Build(), metrics


def main(duration: float = 8.0, seed: int = 0) -> None:
    diagram, metrics = build()
    simulator = Simulator(diagram)
    # Seed every random source: unseeded, a RandomSource's seed depends on
    # how many were made before it in the process.
    diagram.SetRandomContext(simulator.get_mutable_context(),
                             RandomGenerator(seed))
    simulator.AdvanceTo(duration)
    totals = metrics.GetOutputPort("totals").Eval(
        metrics.GetMyContextFromRoot(simulator.get_context()))
    figures = dict(zip(TOTAL_NAMES, totals))
    print(f"after {duration} s: THF {figures['thf_integral']:.1f} N s, "
          f"TJerk {figures['tjerk_integral']:.1f} m/s^2, "
          f"OES {figures['oes']:.1f}, "
          f"violations {figures['violations']:.0f}, "
          f"reached {bool(figures['reached'])}")


if __name__ == "__main__":
    main()
