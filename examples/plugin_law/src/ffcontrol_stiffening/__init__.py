"""A stiffening constitutive law of the string for ffcontrol, given by its stored energy alone.

``W(v) = EA/2 (v - 1)^2 + EA3/4 (v - 1)^4`` per unit reference length, so
``N(v) = EA (v - 1) + EA3 (v - 1)^3``: the linear law (2.8) of the thesis
with a cubic term that stiffens the rope as it stretches.  ``EA3 = 0`` is the
linear law.  Everything else ffcontrol needs (tension, slope, inverse law,
wave speeds, the verifier's springs) it derives from the energy.
"""

import math

from flexible.models.laws import StringLaw

__all__ = ["StiffeningLaw"]


class StiffeningLaw(StringLaw):
    """``W(v) = EA/2 (v - 1)^2 + EA3/4 (v - 1)^4``.

    Parameters
    ----------
    EA : float
        Axial stiffness at the stress-free stretch [N].
    EA3 : float
        Cubic stiffness [N], at least 0.

    Raises
    ------
    ValueError
        ``EA3`` is negative or not finite (a negative one would soften the
        rope until it is no longer invertible).
    """

    def __init__(self, EA, EA3):
        super().__init__(EA)
        if not (math.isfinite(EA3) and EA3 >= 0):
            raise ValueError(f"EA3 must be a finite number >= 0 (got {EA3!r})")
        self.EA3 = float(EA3)

    def energy(self, v):
        return self.EA / 2 * (v - 1) ** 2 + self.EA3 / 4 * (v - 1) ** 4
