"""roledrake: dynamic role allocation for physical human-robot cooperation.

Drake systems for the method of Liu et al. (2023): a simulated operator, an
admittance controller with the human's role alpha_1, a fuzzy state encoder,
a Q-learning role allocator and cooperation metrics, wired to a
MultibodyPlant arm carrying a curtain-wall panel.
"""

from roledrake.config import (ArmTaskConfig, ConfigError, OneDofTaskConfig,
                              Scenario, default_scenario, load_scenario)

__all__ = [
    "ArmTaskConfig",
    "ConfigError",
    "OneDofTaskConfig",
    "Scenario",
    "default_scenario",
    "load_scenario",
]
