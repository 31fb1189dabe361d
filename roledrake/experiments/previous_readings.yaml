# The readings roledrake made before its current defaults, as a partial
# scenario: the fields it omits keep their defaults. Run with
#   roledrake run --task one_dof --config roledrake/experiments/previous_readings.yaml
# The bench-validity tables print these readings as "before"
# (docs/reference/readings.md, decisions 3, 5, 7 and 9).

# The signal path: the controller reads the true force unfiltered, OES and
# the reward use the per-tick sums, the position feature is the distance
# from the start, and the features' ranges are the old ones.
sensing:
  sensor: ideal
  filter: none
metrics:
  form: sum
fuzzy:
  position_feature: distance_from_start
  position_range: [0.0, 1.5]
  force_range: [0.0, 60.0]
  force_rate_range: [-200.0, 200.0]
  acceleration_range: [0.0, 1.5]

# The operator: white force noise per tick, no impedance adaptation, a
# fixed pace (docs/reference/operator.md).
operator:
  noise_model: white_per_tick
  impedance_adaptation: false
  pace_adaptation: false

# The episode ended on the panel's arrival at the target, not once it had
# settled there.
task:
  settle_time: 0
