"""Physiological force of the operator's arm: muscle dynamics, signal-dependent
noise and tremor, as a chain of Drake C++ primitives (docs/reference/operator.md).

    u = f_cmd + (c |f_cmd| + floor) sigma_m w_m        (SymbolicVectorSystem)
    f_muscle = H_m(u) + sigma_t H_t(w_t)               (one LinearSystem)

``H_m`` is a second-order muscle filter ``1 / ((tau_1 s + 1)(tau_2 s + 1))``
(activation and contraction) and ``H_t`` a second-order band-pass with unit
peak gain at the tremor frequency. ``w_m`` and ``w_t`` are continuous white
noises, each defined by its two-sided power spectral density: the PSD of
``w_m`` makes the filtered noise's SD equal ``c |f| + floor`` (Harris &
Wolpert 1998) and that of ``w_t`` makes the tremor's RMS ``tremor_rms``.
Sampled every ``T`` seconds and held, a white noise of PSD S has SD
``sqrt(S / T)``, so what leaves the filters does not depend on h; the draws
are made on the 1 ms noise grid (:mod:`roledrake.systems.white_noise`), so
one seed gives the same noise at every h.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.symbolic import MakeVectorVariable, sqrt
from pydrake.systems.analysis import DiscreteTimeApproximation
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (LinearSystem, Multiplexer,
                                        SymbolicVectorSystem)

from roledrake.config import OperatorConfig
from roledrake.systems.white_noise import add_white_noise


def stationary_variance(A: np.ndarray, B: np.ndarray, C: np.ndarray,
                        psd: float = 1.0) -> float:
    """Output variance of the single-input, single-output continuous system
    (A, B, C) driven by white noise of two-sided PSD ``psd`` (per Hz):
    ``C P C^T`` with ``A P + P A^T + psd B B^T = 0``."""
    n = A.shape[0]
    lyapunov = np.kron(np.eye(n), A) + np.kron(A, np.eye(n))
    P = np.linalg.solve(lyapunov, -psd * (B @ B.T).reshape(-1))
    return float((C @ P.reshape(n, n) @ C.T)[0, 0])


def muscle_filter(tau_1: float, tau_2: float):
    """(A, B, C) of 1 / ((tau_1 s + 1)(tau_2 s + 1)) (input a force, N)."""
    A = np.array([[-1.0 / tau_1, 0.0], [1.0 / tau_2, -1.0 / tau_2]])
    B = np.array([[1.0 / tau_1], [0.0]])
    C = np.array([[0.0, 1.0]])
    return A, B, C


def tremor_filter(frequency: float, bandwidth: float):
    """(A, B, C) of the band-pass (w0/Q) s / (s^2 + (w0/Q) s + w0^2), unit
    gain at ``frequency`` (Hz), half-power ``bandwidth`` (Hz)."""
    w0 = 2.0 * math.pi * frequency
    b = 2.0 * math.pi * bandwidth  # w0 / Q
    A = np.array([[0.0, 1.0], [-w0 * w0, -b]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[0.0, b]])
    return A, B, C


def white_sd(A: np.ndarray, B: np.ndarray, C: np.ndarray, target_sd: float,
             held: float) -> float:
    """SD per sample, each held ``held`` seconds, of a sampled white
    source whose PSD makes the filter's output SD ``target_sd``:
    sqrt(PSD / held)."""
    psd = target_sd ** 2 / stationary_variance(A, B, C)
    return math.sqrt(psd / held)


class PhysiologicalForce(Diagram):
    """The arm's muscle force from its impedance command, with noise.

    Input ports:
        command: the impedance command f_cmd (n) N.

    Output ports:
        muscle_force: H_m(command + motor noise) + tremor (n) N.

    Inside: ``noise`` (2n standard normals on the 1 ms noise grid), a
    Multiplexer, ``signal_dependent_noise`` (SymbolicVectorSystem) and
    ``muscle_and_tremor`` (a discrete LinearSystem, 4n states, no direct
    feedthrough).

    Args:
        operator: time constants, noise coefficient and floor, tremor.
        dim: number of axes n.
        time_step: control period h (s).
    """

    def __init__(self, operator: OperatorConfig, dim: int, time_step: float):
        super().__init__()
        n = dim
        builder = DiagramBuilder()
        A_m, B_m, C_m = muscle_filter(operator.muscle_time_constant,
                                      operator.contraction_time_constant)
        A_t, B_t, C_t = tremor_filter(operator.tremor_frequency,
                                      operator.tremor_bandwidth)
        noise, held = add_white_noise(builder, "noise", 2 * n, time_step)
        # SD per sample of the unit-SD motor noise and of the tremor source.
        motor_sd = white_sd(A_m, B_m, C_m, 1.0, held)
        tremor_sd = white_sd(A_t, B_t, C_t, operator.tremor_rms, held)
        self.motor_sd, self.tremor_sd = motor_sd, tremor_sd

        mux = builder.AddNamedSystem("command_and_noise",
                                     Multiplexer([n, 2 * n]))
        x = MakeVectorVariable(3 * n, "x")
        command, w_m, w_t = x[:n], x[n:2 * n], x[2 * n:]
        magnitude = sqrt(sum(c * c for c in command))
        spread = (operator.noise_coefficient * magnitude
                  + operator.noise_floor) * motor_sd
        outputs = ([command[i] + spread * w_m[i] for i in range(n)]
                   + [tremor_sd * w_t[i] for i in range(n)])
        shaping = builder.AddNamedSystem(
            "signal_dependent_noise", SymbolicVectorSystem(
                state=[], input=x, output=outputs))

        # Block-diagonal continuous filters, summed at the output.
        blocks = [(A_m, B_m, C_m)] * n + [(A_t, B_t, C_t)] * n
        A = np.zeros((4 * n, 4 * n))
        B = np.zeros((4 * n, 2 * n))
        C = np.zeros((n, 4 * n))
        for k, (A_k, B_k, C_k) in enumerate(blocks):
            A[2 * k:2 * k + 2, 2 * k:2 * k + 2] = A_k
            B[2 * k:2 * k + 2, k] = B_k[:, 0]
            C[k % n, 2 * k:2 * k + 2] = C_k[0]
        continuous = LinearSystem(A, B, C, np.zeros((n, 2 * n)))
        filters = builder.AddNamedSystem(
            "muscle_and_tremor",
            DiscreteTimeApproximation(continuous, time_step))

        builder.Connect(noise, mux.get_input_port(1))
        builder.Connect(mux.get_output_port(), shaping.get_input_port())
        builder.Connect(shaping.get_output_port(), filters.get_input_port())
        builder.ExportInput(mux.get_input_port(0), "command")
        builder.ExportOutput(filters.get_output_port(), "muscle_force")
        builder.BuildInto(self)
