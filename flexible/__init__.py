"""Continua for inverse dynamics: models, space-time FEM, statics, wave speeds.

The package is independent of :mod:`ffcontrol` (the user-facing layer) and of
:mod:`multibody`.  A model (``flexible.models``) is defined by its stored-energy
density and its inertia; every solver in ``flexible.spacetime`` works for any
such model.
"""

from flexible.models.base import Continuum1D
from flexible.models.string import String, EndCondition
from flexible.spacetime.mesh import SpaceTimeMesh

__all__ = ["Continuum1D", "String", "EndCondition", "SpaceTimeMesh"]
