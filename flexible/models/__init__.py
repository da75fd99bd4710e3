"""Continuum models: each defines an energy density, an inertia and its fields."""

from flexible.models.base import Continuum1D
from flexible.models.string import String, EndCondition
from flexible.models.beam import PlanarBeam

__all__ = ["Continuum1D", "String", "EndCondition", "PlanarBeam"]
