"""The readings roledrake made before issue 10, as config overrides.

``load_scenario(overrides=PREVIOUS_READINGS)``, or ``roledrake run`` with
each entry as a ``--set``, regenerates the results of the earlier bench
(``tests/test_behaviour_unchanged.py``):

* :data:`PREVIOUS_SIGNAL_PATH`: the controller reads the true force
  unfiltered, OES and the reward use the per-tick sums, the position
  feature is the distance from the start, and the features' ranges are the
  old ones (``docs/reference/readings.md``, decisions 3, 5 and 9);
* :data:`PREVIOUS_OPERATOR`: white force noise per tick, no impedance
  adaptation, a fixed pace (``docs/reference/operator.md``);
* :data:`PREVIOUS_END`: the episode ends on the panel's arrival at the
  target, not once it has settled there.
"""

PREVIOUS_SIGNAL_PATH = (
    "sensing.sensor=ideal",
    "sensing.filter=none",
    "metrics.form=sum",
    "fuzzy.position_feature=distance_from_start",
    "fuzzy.position_range=[0.0, 1.5]",
    "fuzzy.force_range=[0.0, 60.0]",
    "fuzzy.force_rate_range=[-200.0, 200.0]",
    "fuzzy.acceleration_range=[0.0, 1.5]",
)
PREVIOUS_OPERATOR = (
    "operator.noise_model=white_per_tick",
    "operator.impedance_adaptation=false",
    "operator.pace_adaptation=false",
)
# The episode ended on the panel's arrival at the target.
PREVIOUS_END = ("task.settle_time=0",)
PREVIOUS_READINGS = PREVIOUS_SIGNAL_PATH + PREVIOUS_OPERATOR + PREVIOUS_END
