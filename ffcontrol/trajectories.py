"""Prescribed trajectories of a point as symbolic functions of time.

A trajectory gamma(t) is a CasADi ``SX`` expression of a scalar symbol
``t``.  Velocity and acceleration come from automatic differentiation, so
they are exact rather than finite differences of samples; sampling is
vectorised with ``casadi.Function.map``.  Profiles and paths follow the
thesis: smooth step (4.101), composite step (4.105), line (4.102), helix
(4.103) and the perturbed data of Rem. 4.28.

This module is the public entry point: it re-exports the trajectory class
(:mod:`ffcontrol.trajectory`), the time profiles (:mod:`ffcontrol.time_profiles`)
and the trajectories built on them (:mod:`ffcontrol.paths`).
"""

from ffcontrol.paths import arc, constant, helix, line, pose, with_noise
from ffcontrol.time_profiles import (
    PROFILES,
    composite_step,
    double_composite_step,
    polynomial_step,
    profile_smoothness,
    smooth_step,
)
from ffcontrol.trajectory import Trajectory

__all__ = [
    "Trajectory",
    "smooth_step",
    "composite_step",
    "polynomial_step",
    "PROFILES",
    "profile_smoothness",
    "line",
    "helix",
    "arc",
    "pose",
    "constant",
    "double_composite_step",
    "with_noise",
]
