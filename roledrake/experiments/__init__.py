"""The paper's six claims (Liu et al. 2023, Sec. 5), their studies and tests.

``presets`` sizes a reproduction, ``oracle`` finds the best phase
schedule beside the best fixed role (room to win), ``plan`` turns a preset
into runs and runs them, ``analysis`` reads figures off the runs,
``claims`` decides each claim and ``report`` writes the figures, CSVs and
tables (it imports matplotlib, so it is not imported here); ``bench`` puts
role allocators on one bench (``roledrake bench``, docs/guide/bench.md).
The names below are the ones ``roledrake.experiments`` had as a single
module.
"""

from roledrake.experiments.analysis import (APPROACH_DISTANCE, START_PHASE,
                                            curves, episode_values,
                                            equal_weight_oes,
                                            estimate_columns, jerk_share,
                                            mean_series, phase_means,
                                            window_text, windows)
from roledrake.experiments.claims import (PLATEAU_TOLERANCE, STATEMENTS,
                                          ClaimRow, claim_1, claim_2,
                                          claim_3, claim_4, claim_5,
                                          claim_6, claims_table,
                                          fixed_vs_learned, oracle_claim,
                                          sensitivity_numbers,
                                          sensitivity_table, verdict_rules,
                                          weight_sweep)
from roledrake.experiments.oracle import (OracleResult, oracle_table,
                                          run_oracle, schedule_overrides)
from roledrake.experiments.plan import (EPISODE_COST, SERIES_EPISODES, Cell,
                                        Plan, RunSpec, Study, run_study)
from roledrake.experiments.presets import (ALL_SENSITIVITY, ALL_VARIANTS,
                                           FIXED_ROLES, ORACLE, PAPER_W1,
                                           PRESETS, SENSITIVITY, TASK_NAMES,
                                           OracleSearch, OracleSize, Preset)

__all__ = [
    "ALL_SENSITIVITY", "ALL_VARIANTS", "APPROACH_DISTANCE", "EPISODE_COST",
    "FIXED_ROLES", "ORACLE", "PAPER_W1", "PLATEAU_TOLERANCE", "PRESETS",
    "SENSITIVITY", "SERIES_EPISODES", "START_PHASE", "STATEMENTS",
    "TASK_NAMES", "Cell", "ClaimRow", "OracleResult", "OracleSearch",
    "OracleSize", "Plan", "Preset", "RunSpec", "Study",
    "claim_1", "claim_2", "claim_3", "claim_4", "claim_5", "claim_6",
    "claims_table", "curves", "episode_values", "equal_weight_oes",
    "estimate_columns", "fixed_vs_learned", "jerk_share", "mean_series",
    "oracle_claim", "oracle_table", "phase_means",
    "run_oracle", "run_study", "schedule_overrides",
    "sensitivity_numbers", "sensitivity_table", "verdict_rules",
    "weight_sweep", "window_text", "windows",
]
