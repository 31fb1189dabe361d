"""Plain stand-ins for the optimised systems, to check and time them against
(``tests/test_equivalence.py``, ``benchmarks/``)."""

from roledrake.testing.reference_human import ReferenceHuman
from roledrake.testing.reference_systems import (REFERENCE_SYSTEMS,
                                                 ReferenceAdmittance,
                                                 ReferenceMetrics,
                                                 ReferencePanelState)

__all__ = ["REFERENCE_SYSTEMS", "ReferenceAdmittance", "ReferenceHuman",
           "ReferenceMetrics", "ReferencePanelState"]
