"""Robustness to model error: the nominal plan's actuation on a forward model with other parameters.

A plan is computed for the model the user believes in; the real system is stiffer, heavier or longer.
``--verify --perturb rope.EA=1.1`` keeps the plan of the nominal scene and drives a forward model
whose parameters are multiplied by the factors, from that model's own static equilibrium, and
reports its tracking error beside the nominal one.  A kind names the keys that it can perturb
(:attr:`ffcontrol.kinds.Kind.perturbable`) and puts the perturbed model under a plan
(:meth:`ffcontrol.kinds.Kind.perturbed`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ffcontrol.errors import InputError


def parse_factor(text, option="--perturb"):
    """``KEY=FACTOR`` as ``(key, factor)``.

    Parameters
    ----------
    text : str
    option : str, optional
        For the message.

    Returns
    -------
    key : str
    factor : float

    Raises
    ------
    InputError
        Not ``KEY=FACTOR`` with a finite factor > 0.
    """
    key, eq, value = text.partition("=")
    try:
        factor = float(value)
    except ValueError:
        factor = None
    if not eq or not key.strip() or factor is None or not math.isfinite(factor) or factor <= 0:
        raise InputError(f"{option}: expected KEY=FACTOR with a factor > 0 (got {text!r})")
    return key.strip(), factor


def perturbed_scene(scene_path, sets, factors):
    """The scene with each perturbed key multiplied by its factor.

    Parameters
    ----------
    scene_path : str or pathlib.Path
    sets : list of str
        The ``--set`` items of the nominal scene.
    factors : dict
        Factor per key.

    Returns
    -------
    ffcontrol.scene.Scene

    Raises
    ------
    InputError
        A key the scene's kind cannot perturb, or one without a value in the scene.
    """
    from ffcontrol import kinds
    from ffcontrol.scene import load_scene

    scene = load_scene(scene_path, sets)
    kind = kinds.get(scene["scene.kind"])
    extra = []
    for key, factor in factors.items():
        if key not in kind.perturbable:
            known = ", ".join(kind.perturbable) or "none"
            raise InputError(f"--perturb {key}: not a model parameter of a {kind.name} scene (these are: {known})")
        value = scene.get(key)
        if value is None:
            raise InputError(f"--perturb {key}: the scene gives it no value to perturb")
        extra.append(f"{key}={value * factor!r}")
    return load_scene(scene_path, list(sets) + extra)


@dataclass
class Perturbation:
    """A plan's forward check on a perturbed model.

    Attributes
    ----------
    factors : dict
        Factor per perturbed key.
    values : dict
        The perturbed values per key.
    verification : ffcontrol.verify.Verification
    """

    factors: dict
    values: dict
    verification: object

    def summary(self):
        """The ``"perturbed"`` part of ``summary.json``."""
        return {"factors": self.factors, "values": self.values, "verification": self.verification.summary()}

    def line(self):
        """One console line: the perturbation and the tracking error it gives."""
        what = ", ".join(f"{k} x {f:g}" for k, f in self.factors.items())
        ver = self.verification
        if ver.failure is not None:
            return f"  perturbed ({what}): the forward simulation could not finish: {ver.failure}"
        start = ver.settings.get("initial_offset")
        at_start = "" if start is None else f", {start:.3e} m of it at the start"
        return f"  perturbed ({what}): max tracking error {ver.max_error:.3e} m{at_start}"


def perturbed_verification(kind, plan, scene, perturbed):
    """The forward check of the nominal plan's actuation on the perturbed model.

    Parameters
    ----------
    kind : ffcontrol.kinds.Kind
    plan : Plan
        The nominal plan.
    scene : ffcontrol.scene.Scene
        The nominal scene (its ``verify.*`` settings apply).
    perturbed : ffcontrol.scene.Scene
        From :func:`perturbed_scene`.

    Returns
    -------
    ffcontrol.verify.Verification
        Judged against the same tolerance as the nominal check; a forward simulation that cannot
        finish is a failed verification with its reason.
    """
    from ffcontrol.verify import Verification, tolerance, verify

    moved = kind.perturbed(plan, perturbed)
    try:
        return verify(moved, scene)
    except RuntimeError as exc:
        return Verification.failed(exc).judge(tolerance(kind, scene))
