"""The pendulum of Ex. 5.2 as a typed object: what :func:`ffcontrol.simulate.simulate_pendulum` integrates.

:meth:`PendulumProblem.from_scene` is the only place that reads a pendulum scene's keys; a problem can
as well be written in Python, without a scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PendulumProblem:
    """A rigid body hanging from one elastic rope whose top is fixed, released with a velocity.

    Parameters
    ----------
    rope : flexible.models.string.String
        The rope (stiffness, mass per length, length, law, gravity); its end mass is the body's.
    elements : int
        Segments of the point-mass chain.
    top : tuple of float
        The fixed top of the rope [m].
    mass : float
        The body's mass [kg].
    inertia : tuple of float
        Principal moments of inertia about its centre of mass [kg m^2].
    attachment : tuple of float
        Where the rope holds the body, in body coordinates from its centre of mass [m].
    velocity : tuple of float
        Initial velocity of the body (and of the rope's last mass) [m/s].
    t_start, t_end : float
        The time window [s].
    scene_name : str, optional
        The name of the scene it stands for.
    """

    rope: object
    elements: int
    top: tuple
    mass: float
    inertia: tuple
    attachment: tuple
    velocity: tuple
    t_start: float
    t_end: float
    scene_name: str = "python"

    @classmethod
    def from_scene(cls, scene):
        """The problem of a pendulum scene (``rope.*``, ``body.*``, ``pendulum.*``, ``gravity``, ``time.*``).

        Parameters
        ----------
        scene : ffcontrol.scene.Scene
            ``scene.kind = "pendulum"``.

        Returns
        -------
        PendulumProblem
        """
        from ffcontrol.simulate import box_inertia
        from flexible.models.base import EndCondition
        from flexible.models.string import String

        mass = float(scene["body.mass"])
        rope = String(
            scene["rope.EA"],
            scene["rope.rhoA"],
            scene["rope.L"],
            np.asarray(scene["gravity"], float),
            law=scene["rope.law"],
            end=EndCondition("mass", mass=mass),
            law_parameters=scene["rope.law_parameters"],
        )
        box = scene["body.box"]
        inertia = box_inertia(mass, box) if box is not None else np.asarray(scene["body.inertia"], float)
        # the default attachment is the middle of the box's top face
        attachment = scene["pendulum.attachment"]
        if attachment is None:
            attachment = [0.0, 0.0, 0.5 * box[2]]
        return cls(
            rope=rope,
            elements=int(scene["rope.elements"]),
            top=tuple(map(float, scene["pendulum.top"])),
            mass=mass,
            inertia=tuple(map(float, inertia)),
            attachment=tuple(map(float, attachment)),
            velocity=tuple(map(float, scene["pendulum.velocity"])),
            t_start=float(scene["time.start"]),
            t_end=float(scene["time.end"]),
            scene_name=scene["scene.name"],
        )
