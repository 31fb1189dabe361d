"""A population of simulated operators, drawn by seed from the literature
ranges of docs/reference/operator.md ("A sampled population").

An operator of the population is a ``(stratum, draw)`` pair: the draw
seeds one value per sampled parameter (:data:`PARAMETERS`), and the
stratum is a named variant (``operator.variant``) whose factors then
scale those values as they scale the nominal operator's. Every operator
of a population has a draw of its own (strata are not paired), so each is
an independent person: the unit of replication of the bench.
Parameters not sampled keep their defaults.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Dict, List, Sequence, Tuple

import numpy as np


@dataclasses.dataclass(frozen=True)
class SampledParameter:
    """Operator fields drawn together, one share of their ranges.

    Attributes:
        fields: ``operator.*`` fields (one share moves them together: a
            stiffer person is stiffer in both phases).
        lows, highs: the range of each field, in its unit.
        log: draw uniformly in log space (a range spanning a decade or
            more, where the typical value is near the low end).
        source: where the range comes from (docs/reference/operator.md).
    """

    fields: Tuple[str, ...]
    lows: Tuple[float, ...]
    highs: Tuple[float, ...]
    log: bool
    source: str

    def values(self, share: float) -> Dict[str, float]:
        """The fields' values at ``share`` (0 low, 1 high) of the range."""
        found = {}
        for field, low, high in zip(self.fields, self.lows, self.highs):
            if self.log:
                value = math.exp(math.log(low) + share
                                 * (math.log(high) - math.log(low)))
            else:
                value = low + share * (high - low)
            found[field] = value
        return found


# The tremor RMS range: Wade et al.'s 0.0015-0.035 g peak acceleration,
# times the 1.8 kg hand and forearm, as a sinusoid's RMS (N).
_TREMOR_N_PER_G = 9.81 * 1.8 / math.sqrt(2.0)

PARAMETERS: Tuple[SampledParameter, ...] = (
    SampledParameter(("feedback_delay",), (0.10,), (0.20,), False,
                     "voluntary responses 100-200 ms (Franklin & Wolpert "
                     "2011)"),
    SampledParameter(("stiffness_transport", "stiffness_precision"),
                     (150.0, 400.0), (600.0, 1600.0), False,
                     "a few hundred to ~1000 N/m and more under "
                     "co-contraction (Selen et al. 2009)"),
    SampledParameter(("hand_mass",), (1.5,), (2.0,), False,
                     "effective arm mass 1.5-2 kg (Selen et al. 2009)"),
    SampledParameter(("noise_coefficient",), (0.05,), (0.2,), False,
                     "CV of a few % to ~10 % (Jones et al. 2002), doubled "
                     "for a tired or unskilled operator"),
    SampledParameter(("muscle_time_constant", "contraction_time_constant"),
                     (0.01, 0.01), (0.05, 0.05), False,
                     "activation and deactivation 10-50 ms (Zajac 1989)"),
    SampledParameter(("tremor_rms",), (0.0015 * _TREMOR_N_PER_G,),
                     (0.035 * _TREMOR_N_PER_G,), True,
                     "postural hand tremor 0.0015-0.035 g, 97 adults "
                     "(Wade, Gresty & Findley 1982)"),
    SampledParameter(("tremor_frequency",), (8.0,), (12.0,), False,
                     "the 8-12 Hz component of physiological tremor "
                     "(Novak & Newell 2017)"),
    SampledParameter(("transport_speed", "insertion_speed"), (0.2, 0.05),
                     (0.8, 0.2), False,
                     "a hesitant to a hurried operator (a modelling "
                     "choice, not a measured range)"),
)


@dataclasses.dataclass(frozen=True)
class Operator:
    """One operator of the population.

    Attributes:
        stratum: its named variant (``operator.variant``).
        draw: the seed of its parameters.
        values: the sampled ``operator.*`` values, before the variant's
            factors.
    """

    stratum: str
    draw: int
    values: Dict[str, float]

    @property
    def name(self) -> str:
        """``stratum-draw``, e.g. ``hesitant-1000``."""
        return f"{self.stratum}-{self.draw}"

    def overrides(self) -> List[str]:
        """The scenario overrides that make this operator."""
        return [f"operator.variant={self.stratum}", *(
            f"operator.{field}={value!r}"
            for field, value in self.values.items())]


def draw_values(draw: int) -> Dict[str, float]:
    """One value per field of :data:`PARAMETERS`, seeded by ``draw``
    alone: an independent uniform share per parameter."""
    rng = np.random.default_rng([draw, 11])
    values: Dict[str, float] = {}
    for parameter in PARAMETERS:
        values.update(parameter.values(float(rng.uniform())))
    return values


def population(strata: Sequence[str], first_draw: int, per_stratum: int
               ) -> List[Operator]:
    """``per_stratum`` operators in every stratum, stratum by stratum,
    each of its own draw: ``first_draw`` + stratum index x ``per_stratum``
    + its index in the stratum."""
    return [Operator(stratum, draw, draw_values(draw))
            for index, stratum in enumerate(strata)
            for draw in range(first_draw + index * per_stratum,
                              first_draw + (index + 1) * per_stratum)]
