"""Continuum models: each defines an energy density, an inertia and its fields."""

from flexible.models.base import Continuum1D
from flexible.models.laws import StringLaw, law_names, make_law, register_law
from flexible.models.string import String, EndCondition
from flexible.models.beam import PlanarBeam

__all__ = ["Continuum1D", "String", "EndCondition", "PlanarBeam", "StringLaw", "law_names", "make_law", "register_law"]
