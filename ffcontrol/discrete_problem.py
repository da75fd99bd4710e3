"""The inverse problems of the discrete examples of Ch. 3 as typed objects: the crane and the carriage.

The planners of :mod:`ffcontrol.discrete` solve a :class:`CraneProblem` or a :class:`CarriageProblem`:
the system's parameters, the prescribed path of the tracked point in world coordinates and the time
window.  A scene becomes one through their ``from_scene``, the only place that reads a crane or
carriage scene's keys for planning; a problem can as well be written in Python, without a scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffcontrol.keys import DISCRETE_METHODS as METHODS
from ffcontrol.problem import build_trajectory


class _TimeWindow:
    """The uniform time grid of a problem with ``t_start``, ``t_end`` and ``time_elements``, and the
    method its actuation comes from (``method``, ``degree``)."""

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method: must be one of {', '.join(METHODS)} (got {self.method!r})")
        if self.degree is not None and self.method != "dg":
            raise ValueError(f"degree: only the method 'dg' has a degree (method {self.method!r})")

    def grid(self):
        """The time nodes [s]: ``time_elements + 1`` uniform points on the window.

        Returns
        -------
        ndarray (time_elements + 1,)
        """
        return np.linspace(self.t_start, self.t_end, self.time_elements + 1)


@dataclass(frozen=True)
class CraneProblem(_TimeWindow):
    """The overhead crane of Ex. 3.17: move its load along a prescribed path.

    Parameters
    ----------
    parameters : multibody.crane.CraneParameters
        Trolley and load masses [kg], pulley inertia [kg m^2] and radius [m], gravity [m/s^2] (its
        magnitude, pointing along ``-y`` of the world frame).
    trajectory : ffcontrol.trajectories.Trajectory
        The load's path ``(x, y)`` [m] in the world frame: the rail is the x axis, y points up, the
        load hangs below the rail (y < 0).
    t_start, t_end : float
        The time window [s]; the crane is at rest at ``t_start``.
    time_elements : int
        Time steps of the uniform grid on the window.
    scene_name : str, optional
        The name of the scene it stands for (the plan's ``scene_name``).
    method : {"exact", "bdf2", "cg", "dg"}, optional
        Where the plan's actuation comes from: the exact inverse by AD (default), BDF2 on the DAE, the
        continuous Galerkin method in time (Rem. 4.21) or the discontinuous one (Rem. 4.22); the exact
        inverse is the reference the others are measured against.
    degree : int, optional
        The discontinuous Galerkin method's polynomial degree (default: the index of its equations).
    """

    parameters: object
    trajectory: object
    t_start: float
    t_end: float
    time_elements: int
    scene_name: str = "python"
    method: str = "exact"
    degree: int | None = None

    @classmethod
    def from_scene(cls, scene, trajectory=None):
        """The problem of a crane scene (``crane.*``, ``gravity``, ``time.*``, ``[trajectory]``).

        Parameters
        ----------
        scene : ffcontrol.scene.Scene
            ``scene.kind = "crane"``.
        trajectory : ffcontrol.trajectories.Trajectory, optional
            The load's path in world coordinates instead of the scene's trajectory table.

        Returns
        -------
        CraneProblem

        Raises
        ------
        SceneError
            A trajectory table that describes no path (an arc about its own start point).
        """
        from multibody.crane import CraneParameters

        parameters = CraneParameters(
            trolley_mass=scene["crane.trolley_mass"],
            load_mass=scene["crane.load_mass"],
            pulley_inertia=scene["crane.pulley_inertia"],
            pulley_radius=scene["crane.pulley_radius"],
            gravity=-scene["gravity"][1],
        )
        if trajectory is None:
            trajectory = build_trajectory(scene, "trajectory", scene["trajectory.start"], scene["gravity"])
        return cls(
            parameters=parameters,
            trajectory=trajectory,
            t_start=scene["time.start"],
            t_end=scene["time.end"],
            time_elements=scene["time.elements"],
            scene_name=scene["scene.name"],
            method=scene["solver.method"],
            degree=scene["solver.degree"],
        )


@dataclass(frozen=True)
class CarriageParameters:
    """The oscillator on a carriage of Ex. 3.15 (the thesis: all masses and the stiffness 1).

    Parameters
    ----------
    angle : float
        Inclination phi of the spring against the rail [rad]: 0 horizontal, pi/2 vertical.
    carriage_mass : float, optional
        Mass m_1 of the carriage, driven by the horizontal force [kg].
    oscillator_mass : float, optional
        Mass m_2 on the spring, whose horizontal position is prescribed [kg].
    stiffness : float, optional
        Spring stiffness k [N/m].
    """

    angle: float
    carriage_mass: float = 1.0
    oscillator_mass: float = 1.0
    stiffness: float = 1.0

    def matrices(self):
        """Mass, stiffness, actuation and servo matrices, (3.55)-(3.57).

        Returns
        -------
        M, K, B, H : ndarray
            As :func:`multibody.carriage.carriage_matrices`, in ``q = (x_1, s)``.
        """
        from multibody.carriage import carriage_matrices

        return carriage_matrices(self.angle, self.carriage_mass, self.oscillator_mass, self.stiffness)


@dataclass(frozen=True)
class CarriageProblem(_TimeWindow):
    """The oscillator on a carriage of Ex. 3.15: move the mass on the spring along a horizontal path.

    Parameters
    ----------
    parameters : CarriageParameters
        The spring's angle [rad], the masses [kg] and the stiffness [N/m].
    trajectory : ffcontrol.trajectories.Trajectory
        The horizontal position x_2 [m] of the mass on the spring (one component), in the world frame;
        the carriage rests, the spring unstretched, where it puts the mass at ``t_start``.
    t_start, t_end : float
        The time window [s]; the system is at rest at ``t_start``.
    time_elements : int
        Time steps of the uniform grid on the window.
    scene_name : str, optional
        The name of the scene it stands for (the plan's ``scene_name``).
    method : {"exact", "bdf2", "cg", "dg"}, optional
        Where the plan's actuation comes from: the exact inverse by AD (default), BDF2 on the DAE, the
        continuous Galerkin method in time (Rem. 4.21) or the discontinuous one (Rem. 4.22); the exact
        inverse is the reference the others are measured against.
    degree : int, optional
        The discontinuous Galerkin method's polynomial degree (default: the index of its equations).
    """

    parameters: CarriageParameters
    trajectory: object
    t_start: float
    t_end: float
    time_elements: int
    scene_name: str = "python"
    method: str = "exact"
    degree: int | None = None

    @classmethod
    def from_scene(cls, scene, trajectory=None):
        """The problem of a carriage scene (``carriage.*``, ``time.*``, ``[trajectory]``).

        Parameters
        ----------
        scene : ffcontrol.scene.Scene
            ``scene.kind = "carriage"``; with ``trajectory.origin = "equilibrium"`` the path starts at 0.
        trajectory : ffcontrol.trajectories.Trajectory, optional
            The mass's horizontal path (one component, world frame) instead of the scene's trajectory
            table.

        Returns
        -------
        CarriageProblem
        """
        if trajectory is None:
            start = [0.0] if scene["trajectory.origin"] == "equilibrium" else scene["trajectory.start"]
            trajectory = build_trajectory(scene, "trajectory", start, [0.0])
        return cls(
            parameters=CarriageParameters(
                angle=scene["carriage.angle"],
                carriage_mass=scene["carriage.mass"],
                oscillator_mass=scene["carriage.oscillator_mass"],
                stiffness=scene["carriage.stiffness"],
            ),
            trajectory=trajectory,
            t_start=scene["time.start"],
            t_end=scene["time.end"],
            time_elements=scene["time.elements"],
            scene_name=scene["scene.name"],
            method=scene["solver.method"],
            degree=scene["solver.degree"],
        )
