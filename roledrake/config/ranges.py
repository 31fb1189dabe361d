"""The bounds of a scenario's values: sizes that keep a run's memory and
time finite, and the physical range of every numeric field."""

import dataclasses

# Bounds that keep a run's memory and time finite: Q has
# sets_per_signal ** 4 rows and one column per action, at most
# MAX_Q_ENTRIES float64 values (8 MB); the operator keeps
# feedback_delay / time_step past positions; the logs keep time_limit * 100
# samples; the results keep one row per episode.
MAX_SETS_PER_SIGNAL = 10
MAX_ACTIONS = 100
MAX_Q_ENTRIES = 1_000_000
MAX_EPISODES = 100_000
MAX_FEEDBACK_DELAY = 1.0  # s
MAX_TIME_LIMIT = 600.0  # s
MIN_TIME_STEP = 1e-4  # s
MAX_TIME_STEP = 0.01  # s
#: Largest |coordinate| of a task point or a fuzzy range end.
MAX_COORDINATE = 100.0  # m
MAX_FUZZY_BOUND = 1e6  # N, N/s, m or m/s^2
MAX_PANEL_SIZE = 10.0  # m
#: Largest |coefficient| of a custom filter's denominator: omega^order
#: reaches 1e28 for an 8th-order filter near a 10 kHz Nyquist frequency.
MAX_FILTER_COEFFICIENT = 1e30


@dataclasses.dataclass(frozen=True)
class Range:
    """The physical range of a numeric field: ``low`` < value (``low``
    <= value if ``closed``) <= ``high``, in ``unit``. Every bound is far
    inside float64, so no product or square of two values overflows."""

    low: float
    high: float
    unit: str = ""
    closed: bool = False


# Every numeric scalar field but the roles, the seed, the counts and
# time_step (checked on their own below).
RANGES = {
    "task.opening_half_width": Range(0, 1.0, "m"),
    "task.overshoot_allowance": Range(0, 1.0, "m", closed=True),
    "task.target_tolerance": Range(0, 1.0, "m"),
    "task.settle_time": Range(0, 10.0, "s", closed=True),
    "task.max_dwell": Range(0, 30.0, "s", closed=True),
    "task.time_limit": Range(0, MAX_TIME_LIMIT, "s"),
    "task.panel_mass": Range(0, 1000.0, "kg"),
    "task.tracking_kp": Range(0, 1e9, "1/s^2"),
    "task.tracking_kd": Range(0, 1e6, "1/s", closed=True),
    "operator.stiffness_transport": Range(0, 1e5, "N/m"),
    "operator.stiffness_precision": Range(0, 1e5, "N/m"),
    "operator.damping_to_stiffness": Range(0, 1.0, "s", closed=True),
    "operator.hand_mass": Range(0, 50.0, "kg"),
    "operator.feedback_delay": Range(0, MAX_FEEDBACK_DELAY, "s",
                                     closed=True),
    "operator.muscle_time_constant": Range(0, 1.0, "s"),
    "operator.noise_coefficient": Range(0, 10.0, closed=True),
    "operator.noise_floor": Range(0, 1000.0, "N", closed=True),
    "operator.max_force": Range(0, 1e4, "N"),
    "operator.transport_speed": Range(0, 10.0, "m/s"),
    "operator.insertion_speed": Range(0, 10.0, "m/s"),
    "operator.aim_error": Range(0, 1.0, closed=True),
    "operator.alignment_tolerance": Range(0, 1.0, "m"),
    "operator.fitts_intercept": Range(0, 10.0, "s", closed=True),
    "operator.fitts_slope": Range(0, 10.0, "s", closed=True),
    "operator.contraction_time_constant": Range(0, 1.0, "s"),
    "operator.tremor_rms": Range(0, 100.0, "N", closed=True),
    "operator.tremor_frequency": Range(0, 100.0, "Hz"),
    "operator.tremor_bandwidth": Range(0, 100.0, "Hz"),
    "operator.stiffness_error_gain": Range(0, 1e7, "N/m per m",
                                           closed=True),
    "operator.max_stiffness": Range(0, 1e5, "N/m"),
    "operator.stiffness_adaptation_time": Range(0, 100.0, "s"),
    "operator.comfortable_force": Range(0, 1e4, "N"),
    "admittance.mass": Range(0, 1e4, "kg"),
    "admittance.damping": Range(0, 1e6, "N s/m"),
    "admittance.stiffness": Range(0, 1e6, "N/m", closed=True),
    "admittance.max_force": Range(0, 1e6, "N"),
    "admittance.max_acceleration": Range(0, 1e4, "m/s^2"),
    "admittance.max_speed": Range(0, 100.0, "m/s"),
    "admittance.max_saturation_time": Range(0, MAX_TIME_LIMIT, "s"),
    "admittance.role_rate_limit": Range(0, 1e6, "1/s"),
    "admittance.role_time_constant": Range(0, MAX_TIME_LIMIT, "s"),
    "learning.learning_rate": Range(0, 1.0),
    "learning.discount": Range(0, 1.0, closed=True),
    "learning.period": Range(0, MAX_TIME_LIMIT, "s"),
    "learning.epsilon": Range(0, 1.0, closed=True),
    "variable_damping.gain": Range(0, 1e3, "N s/m per N/s", closed=True),
    "variable_damping.cutoff": Range(0, 1e4, "Hz"),
    "variable_damping.force_deadband": Range(0, 1e4, "N"),
    "force_adaptation.force_low": Range(0, 1e4, "N", closed=True),
    "force_adaptation.force_high": Range(0, 1e4, "N"),
    "force_adaptation.time_constant": Range(0, MAX_TIME_LIMIT, "s"),
    "force_adaptation.cutoff": Range(0, 1e4, "Hz"),
    "role_learner.feature_time_constant": Range(0, MAX_TIME_LIMIT, "s"),
    "role_learner.switch_cost": Range(0, 1e6, closed=True),
    "role_learner.discount_per_second": Range(0, 1.0, closed=True),
    "role_learner.learning_rate": Range(0, 1.0),
    "role_learner.initial_value": Range(-1e6, 1e6, closed=True),
    "role_learner.keep_prior": Range(-1e6, 1e6, closed=True),
    "allocator.oscillation_guard.band_cutoff": Range(0, 1e4, "Hz"),
    "allocator.oscillation_guard.window": Range(0, MAX_TIME_LIMIT, "s"),
    "allocator.oscillation_guard.threshold": Range(0, 1e4, "N"),
    "metrics.w1": Range(0, 1.0, closed=True),
    "metrics.w2": Range(0, 1.0, closed=True),
    "metrics.force_scale": Range(1e-3, 1e6, "N", closed=True),
    "metrics.jerk_scale": Range(1e-3, 1e6, "m/s^3", closed=True),
    "metrics.precision_weight": Range(0, 1e6, closed=True),
    "sensing.noise_psd": Range(0, 1e3, "N^2/Hz", closed=True),
    "sensing.bias": Range(-1e4, 1e4, "N", closed=True),
    "sensing.resolution": Range(0, 100.0, "N", closed=True),
    "sensing.filter_cutoff": Range(0, 1e5, "Hz"),
    "sensing.delay": Range(0, 1.0, "s", closed=True),
    "visualization.frames_per_second": Range(1.0, 120.0, "1/s",
                                             closed=True),
}
