"""roledrake: dynamic role allocation for physical human-robot cooperation.

Drake systems for the method of Liu et al. (2023): a simulated operator, an
admittance controller with the human's role alpha_1, a fuzzy state encoder,
a Q-learning role allocator and cooperation metrics, wired to a
MultibodyPlant arm carrying a curtain-wall panel.
"""

import importlib

__all__ = [
    "ArmTaskConfig",
    "ConfigError",
    "OneDofTaskConfig",
    "RunOutcome",
    "Scenario",
    "default_scenario",
    "load_scenario",
    "run",
]
# The module of each name that is not in roledrake.config.
_MODULE = {"run": "roledrake.app.run", "RunOutcome": "roledrake.app.run"}


def __getattr__(name: str):
    """The names above, imported on first use: ``import roledrake.guard``
    (the program's entry point) must not load Drake before its guard."""
    if name in __all__:
        return getattr(importlib.import_module(
            _MODULE.get(name, "roledrake.config")), name)
    raise AttributeError(f"module 'roledrake' has no attribute {name!r}")
