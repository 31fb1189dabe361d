"""roledrake's systems, each usable on its own in any Drake diagram."""

from roledrake.systems.admittance import AdmittanceController
from roledrake.systems.allocator import QLearningRoleAllocator
from roledrake.systems.external_role import ExternalRole
from roledrake.systems.fixed_role import FixedRole
from roledrake.systems.force_adaptation import ForceAdaptationAllocator
from roledrake.systems.fuzzy import CooperationFeatures, FuzzyStateEncoder
from roledrake.systems.fuzzy_allocator import FuzzyQLearningRoleAllocator
from roledrake.systems.human import HumanForceModel
from roledrake.systems.metrics import CooperationMetrics
from roledrake.systems.operator_noise import PhysiologicalForce
from roledrake.systems.oscillation_guard import OscillationGuard
from roledrake.systems.phase_schedule import PhaseScheduledRoleAllocator
from roledrake.systems.role_learner import RoleLearner
from roledrake.systems.variable_damping import VariableDampingAllocator
from roledrake.systems.zone_bandit import ZoneBandit

__all__ = [
    "AdmittanceController",
    "CooperationFeatures",
    "CooperationMetrics",
    "ExternalRole",
    "FixedRole",
    "ForceAdaptationAllocator",
    "FuzzyQLearningRoleAllocator",
    "FuzzyStateEncoder",
    "HumanForceModel",
    "OscillationGuard",
    "PhysiologicalForce",
    "PhaseScheduledRoleAllocator",
    "QLearningRoleAllocator",
    "RoleLearner",
    "VariableDampingAllocator",
    "ZoneBandit",
]
