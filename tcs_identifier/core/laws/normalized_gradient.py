# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The normalised gradient law: the paper's law (21), (22) with its gain divided by m^2.

    thetahat' = -Gamma sum_o e_o phi_o / m^2,

with m^2 = (1 + sum_i sum_o phi_o,i^2 / P_i) / (1 + n) (``normalization: power``, the
default: P_i the running power of regressor i, so m^2 is scale-free and about 1 on
average, and the same gamma adapts about as fast as the gradient law) or
m^2 = 1 + sum_o phi_o^T phi_o (``normalization: unit``, the textbook form; not
scale-free, slower by about 1 + |phi|^2).  The normalisation bounds the adaptation
rate when a regressor bursts far above its usual level (a start-up, a step, an
outlier), where the plain law takes a large step on a large, possibly noisy error.
Everything else (observer, power-scaled gains, warm-up, Heun step, robust
modifications) is the gradient law's (:mod:`.gradient`): the same step function with
the normalisation switched on.
"""

from .base import choice, Option, register
from .gradient import GradientLaw

NORMALIZATIONS = {'power': 1, 'unit': 2}


@register
class NormalizedGradientLaw(GradientLaw):
    """The gradient law normalised by (1 + phi^T P^-1 phi) / (1 + n), or by 1 + phi^T phi."""

    name = 'normalized-gradient'
    options = GradientLaw.options + (
        Option('normalization', 'power', choice(*NORMALIZATIONS),
               "m^2 = 1 + sum phi_i^2 / P_i ('power', scale-free) or 1 + phi^T phi "
               "('unit').", str, choices=tuple(NORMALIZATIONS)),
    )

    @property
    def normalisation(self) -> int:
        """Return 1 (by the regressor power) or 2 (by 1 + phi^T phi)."""
        return NORMALIZATIONS[self.opts['normalization']]
