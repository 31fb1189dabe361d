"""One typed configuration for a roledrake experiment.

:mod:`~roledrake.config.schema` holds the dataclasses a user reads as the
YAML format and the choices of its string fields, :mod:`~roledrake.config.load`
reads and writes them (strict: unknown keys, wrong types and values out of
range are refused, naming the field), :mod:`~roledrake.config.document`
checks the YAML text before that, :mod:`~roledrake.config.validation`
checks ranges and consistency and :mod:`~roledrake.config.arm_model` loads
and checks the arm model a task names.
"""

from roledrake.config.load import (dump_scenario, load_scenario,
                                   load_scenario_text)
from roledrake.config.schema import (ARM_IK_METHODS, ARM_MODEL_URL,
                                     FEATURE_NAMES, MAX_FILTER_ORDER,
                                     MIN_HUMAN_ROLE, OPERATOR_VARIANTS,
                                     PAPER_ACTIONS, TASK_PHASES, TASKS,
                                     ActionForm, AdmittanceConfig,
                                     AllocatorConfig, AllocatorKind,
                                     ArmIkMethod, ArmTaskConfig, Choice,
                                     ConfigError, Exploration, FilterKind,
                                     ForceAdaptationConfig, FuzzyConfig,
                                     JerkSignal, LearningConfig,
                                     LiteralRobotForce, MetricForm,
                                     MetricsConfig, NoiseModel,
                                     OneDofTaskConfig, OperatorConfig,
                                     OperatorVariant, OscillationGuardConfig,
                                     PositionFeature, RoleLaw,
                                     RoleLearnerConfig, RoleTransition,
                                     Scenario, SensingConfig, SensorModel,
                                     TaskConfig, UpdateRule,
                                     VariableDampingConfig,
                                     VisualizationConfig, ZoneBanditConfig,
                                     allocator_kind, q_table_shape,
                                     default_scenario, scenario_fields)
from roledrake.config.validation import (MAX_FEEDBACK_DELAY,
                                         MAX_SETS_PER_SIGNAL, MAX_TIME_LIMIT,
                                         MAX_TIME_STEP, MIN_TIME_STEP, validate)

__all__ = [
    "ARM_IK_METHODS", "ARM_MODEL_URL", "FEATURE_NAMES", "MAX_FEEDBACK_DELAY",
    "MAX_FILTER_ORDER", "MAX_SETS_PER_SIGNAL", "MAX_TIME_LIMIT",
    "MAX_TIME_STEP", "MIN_HUMAN_ROLE", "MIN_TIME_STEP", "OPERATOR_VARIANTS",
    "PAPER_ACTIONS", "TASK_PHASES", "TASKS", "ActionForm",
    "AdmittanceConfig",
    "AllocatorConfig", "AllocatorKind", "ArmIkMethod",
    "ArmTaskConfig", "Choice", "ConfigError", "Exploration", "FilterKind",
    "ForceAdaptationConfig", "FuzzyConfig", "JerkSignal",
    "LearningConfig", "LiteralRobotForce", "MetricForm",
    "MetricsConfig", "NoiseModel", "OneDofTaskConfig", "OperatorConfig",
    "OperatorVariant", "OscillationGuardConfig", "PositionFeature",
    "RoleLaw", "RoleLearnerConfig", "RoleTransition", "Scenario",
    "SensingConfig", "SensorModel", "TaskConfig", "UpdateRule",
    "VariableDampingConfig", "VisualizationConfig", "ZoneBanditConfig",
    "allocator_kind", "default_scenario", "dump_scenario", "load_scenario",
    "q_table_shape",
    "scenario_fields",
    "load_scenario_text", "validate",
]
