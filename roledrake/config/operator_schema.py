"""The ``operator`` section of a scenario: the simulated operator and its
variants (sources in docs/reference/operator.md)."""

import dataclasses
from typing import Dict

from roledrake.config.base import Choice

class OperatorVariant(Choice):
    """``operator.variant``: which factors scale the nominal operator."""

    NOMINAL = "nominal"
    HESITANT = "hesitant"
    AGGRESSIVE = "aggressive"
    NOISY = "noisy"


# Multiplicative factors applied to the nominal operator by each variant.
OPERATOR_VARIANTS: Dict[OperatorVariant, Dict[str, float]] = {
    OperatorVariant.NOMINAL: {},
    OperatorVariant.HESITANT: {
        "transport_speed": 0.6, "insertion_speed": 0.7,
        "stiffness_transport": 0.8, "stiffness_precision": 0.8,
        "feedback_delay": 1.3},
    OperatorVariant.AGGRESSIVE: {
        "transport_speed": 1.4, "insertion_speed": 1.3,
        "stiffness_transport": 1.3, "stiffness_precision": 1.3,
        "aim_error": 1.3},
    OperatorVariant.NOISY: {
        "noise_coefficient": 2.0, "noise_floor": 2.0, "aim_error": 1.5},
}


class NoiseModel(Choice):
    """``operator.noise_model``: how the operator's force gets its noise."""

    # The command and its signal-dependent noise pass a second-order muscle
    # filter, plus 8-12 Hz tremor, each noise defined by its power spectral
    # density (docs/reference/operator.md).
    PHYSIOLOGICAL = "physiological"
    # The previous reading: white noise per tick through a first-order lag.
    WHITE_PER_TICK = "white_per_tick"


@dataclasses.dataclass
class OperatorConfig:
    """The simulated operator (see ``docs/reference/operator.md`` for the sources).

    ``variant`` scales the values below: ``nominal`` leaves them as given;
    ``hesitant``, ``aggressive`` and ``noisy`` apply the factors listed in
    :data:`OPERATOR_VARIANTS`.
    """

    variant: str = OperatorVariant.NOMINAL.value
    # Arm stiffness (N/m) while transporting and in the precision phase.
    stiffness_transport: float = 300.0
    stiffness_precision: float = 800.0
    # Arm damping as a fraction of stiffness (s): D = ratio * K.
    damping_to_stiffness: float = 0.05
    # Mass of the hand and forearm moving with the panel (kg).
    hand_mass: float = 1.8
    # Delay of voluntary corrections: the operator plans on the panel
    # position as it was this long ago (s).
    feedback_delay: float = 0.15
    noise_model: str = NoiseModel.PHYSIOLOGICAL.value
    # Muscle activation time constant (s): force lags the command.
    muscle_time_constant: float = 0.04
    # Second (contraction) time constant of the muscle filter (s); only
    # with noise_model "physiological".
    contraction_time_constant: float = 0.04
    # Signal-dependent noise: SD of the force is this fraction of |f| ...
    noise_coefficient: float = 0.1
    # ... plus this floor (N).
    noise_floor: float = 0.3
    # Physiological tremor: RMS force (N), centre frequency and half-power
    # bandwidth (Hz) of a second-order band-pass; "physiological" only.
    tremor_rms: float = 0.12
    tremor_frequency: float = 10.0
    tremor_bandwidth: float = 4.0
    # Impedance adaptation (Franklin et al. 2008; Burdet et al. 2001): the
    # stiffness rises with the unexpected tracking error, by
    # stiffness_error_gain (N/m per m), towards at most max_stiffness
    # (N/m; a phase stiffness above it is kept, without adaptation), and
    # relaxes to the phase's stiffness with time constant
    # stiffness_adaptation_time (s).
    impedance_adaptation: bool = False
    stiffness_error_gain: float = 20000.0
    max_stiffness: float = 1600.0
    stiffness_adaptation_time: float = 0.15
    # Pace from the felt admittance: the planned motion slows so that its
    # peak force against the felt mass and damping stays within
    # comfortable_force (N).
    pace_adaptation: bool = False
    comfortable_force: float = 20.0
    # The operator cannot push harder than this (N).
    max_force: float = 150.0
    # Mean speeds (m/s) of the planned transport and insertion movements.
    transport_speed: float = 0.4
    insertion_speed: float = 0.1
    # Endpoint scatter of a planned movement, SD as a fraction of its length.
    aim_error: float = 0.03
    # Accepted error (m) before the operator starts the insertion.
    alignment_tolerance: float = 0.01
    # Fitts' law for corrective sub-movements: T = a + b log2(2 D / W) (s).
    fitts_intercept: float = 0.2
    fitts_slope: float = 0.15
