"""The physiological force chain: defined by PSDs, so its noise does not
depend on the time step; shaped by the muscle filter and the tremor band."""

import dataclasses

import numpy as np
import pytest
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from roledrake.config import OperatorConfig
from roledrake.systems.operator_noise import (PhysiologicalForce,
                                              muscle_filter,
                                              stationary_variance)


def _force_samples(operator, time_step, command=30.0, seconds=60.0, seed=3):
    builder = DiagramBuilder()
    force = builder.AddSystem(PhysiologicalForce(operator, 1, time_step))
    source = builder.AddSystem(ConstantVectorSource([command]))
    builder.Connect(source.get_output_port(), force.get_input_port())
    log = LogVectorOutput(force.get_output_port(), builder, time_step)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.SetRandomContext(context, RandomGenerator(seed))
    simulator.AdvanceTo(seconds)
    samples = log.FindLog(context).data()[0]
    return samples[int(round(1.0 / time_step)):]   # drop the first second


def test_lyapunov_variance_of_a_first_order_lag():
    # 1 / (tau s + 1) under white noise of two-sided PSD S: S / (2 tau).
    A, B, C = np.array([[-25.0]]), np.array([[25.0]]), np.array([[1.0]])
    assert stationary_variance(A, B, C, psd=2.0) == pytest.approx(25.0)
    A, B, C = muscle_filter(0.04, 0.03)
    assert stationary_variance(A, B, C) == pytest.approx(1 / (2 * 0.07))


@pytest.mark.slow
@pytest.mark.parametrize("noise", ["motor", "tremor"])
def test_force_noise_sd_and_spectrum_do_not_depend_on_the_time_step(noise):
    motor = noise == "motor"
    operator = dataclasses.replace(
        OperatorConfig(), noise_coefficient=0.1 if motor else 0.0,
        noise_floor=0.3 if motor else 0.0,
        tremor_rms=0.0 if motor else 0.12)
    expected = 0.1 * 30.0 + 0.3 if motor else 0.12
    band = (0.5, 5.0) if motor else (8.0, 12.0)
    sds, shares = [], []
    for time_step in (0.0005, 0.001, 0.002):
        samples = _force_samples(operator, time_step)
        residual = samples - samples.mean()
        sds.append(residual.std())
        power = np.abs(np.fft.rfft(residual)) ** 2
        frequency = np.fft.rfftfreq(residual.size, time_step)
        inside = (frequency >= band[0]) & (frequency <= band[1])
        shares.append(power[inside].sum() / power.sum())
    assert np.allclose(sds, expected, rtol=0.08), sds
    assert max(shares) - min(shares) < 0.05, shares
    # The mean passes the unit-gain muscle filter unchanged.
    assert samples.mean() == pytest.approx(30.0, abs=0.5)


def test_motor_noise_is_low_passed_not_white():
    operator = dataclasses.replace(OperatorConfig(), tremor_rms=0.0)
    residual = _force_samples(operator, 0.001, seconds=20.0)
    residual = residual - residual.mean()
    power = np.abs(np.fft.rfft(residual)) ** 2
    frequency = np.fft.rfftfreq(residual.size, 0.001)
    # Second-order roll-off: hardly any power above 50 Hz.
    assert power[frequency > 50.0].sum() / power.sum() < 0.01
