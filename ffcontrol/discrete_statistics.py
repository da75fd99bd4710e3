"""What a crane's or a carriage's plan reports about its inverse and its sequential routes, as typed records.

:class:`CraneStats` and :class:`CarriageStats` are the ``stats`` of a :class:`ffcontrol.discrete.DiscretePlan`;
their ``to_dict`` is the plan's part of ``summary.json``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass
class Realisation:
    """How the servo constraint is realised (Tab. 3.1) in one set of coordinates.

    Parameters
    ----------
    rank : int
        Rank of ``H M^-1 B^T``.
    of : int
        The largest it can be: the number of servo constraints.
    class_ : str
        The realisation class, ``tangential``, ``orthogonal`` or ``mixed`` (``class`` in ``summary.json``).
    norm_P : float or None
        Largest entry of ``|H M^-1 B^T|`` (the carriage's; None for the crane).
    """

    rank: int
    of: int
    class_: str
    norm_P: float | None = None

    def to_dict(self):
        """The record as ``summary.json`` holds it (``norm_P`` only where it is given).

        Returns
        -------
        dict
        """
        out = {"rank": self.rank, "of": self.of, "class": self.class_}
        if self.norm_P is not None:
            out["norm_P"] = self.norm_P
        return out


@dataclass
class CraneRealisation:
    """The crane's realisation class in both of its coordinate sets.

    Parameters
    ----------
    redundant : Realisation
        In the redundant coordinates of the flat inverse.
    generalised : Realisation
        In the generalised coordinates ``(s, l, phi)``.
    """

    redundant: Realisation
    generalised: Realisation

    def to_dict(self):
        """The record as ``summary.json`` holds it.

        Returns
        -------
        dict
        """
        return {"redundant": self.redundant.to_dict(), "generalised": self.generalised.to_dict()}


@dataclass
class SequentialRoute:
    """One sequential route, BDF2 on a servo-constrained DAE, against the exact actuation.

    Parameters
    ----------
    index : int
        Index of the DAE it integrates.
    max_relative_difference : list of float or None
        Largest difference of each actuation component to the exact one, relative to the exact one's
        largest magnitude (None when the route failed).
    step_condition : float or None
        Largest condition number of a BDF2 step matrix.
    newton_iterations : int or None
        Newton iterations of the integration.
    runtime_s : float or None
        Wall time of the route [s].
    failed : str or None
        Why the route failed; None when it ran.
    degree : int or None
        The polynomial degree in time of the discontinuous Galerkin route (None for the others).
    """

    index: int
    max_relative_difference: list | None = None
    step_condition: float | None = None
    newton_iterations: int | None = None
    runtime_s: float | None = None
    failed: str | None = None
    degree: int | None = None

    def to_dict(self):
        """The record as ``summary.json`` holds it: the results of the route, or only why it failed.

        Returns
        -------
        dict
        """
        if self.failed is not None:
            return {"failed": self.failed, "index": self.index}
        out = {
            "max_relative_difference": self.max_relative_difference,
            "step_condition": self.step_condition,
            "newton_iterations": self.newton_iterations,
            "runtime_s": self.runtime_s,
            "index": self.index,
        }
        if self.degree is not None:
            out["degree"] = self.degree
        return out


@dataclass
class TimedValue:
    """A value of a quantity over time and when it is taken.

    Parameters
    ----------
    value : float
        In the quantity's units.
    t : float
        Time [s].
    """

    value: float
    t: float


def _routes(sequential):
    return {name: route.to_dict() for name, route in sequential.items()}


@dataclass
class CraneStats:
    """The inverse and the sequential routes of a crane plan.

    Parameters
    ----------
    realisation : CraneRealisation
        The servo constraint's realisation class in redundant and generalised coordinates.
    index : int
        Index of the DAE in redundant coordinates.
    derivatives_of_path : int
        Highest derivative of the load's path the actuation needs.
    reduced_index : int
        Index after the minimal extension (Ex. 3.22).
    sequential : dict of str to SequentialRoute
        The routes that ran (``minimal_extension``, ``index5``, ``cg_index5``, and with ``method = "dg"``
        ``dg_minimal_extension``).
    method : str
        Where the plan's actuation comes from (``exact``, ``bdf2``, ``cg``, ``dg``).
    time_steps : int
        Time steps of the grid.
    rope_tension_min_N : TimedValue
        The least rope tension [N].
    peak_force_N : float
        Largest magnitude of the force on the trolley [N].
    peak_torque_Nm : float
        Largest magnitude of the torque on the pulley [N m].
    parameters : multibody.crane.CraneParameters
        The crane's masses [kg], inertia [kg m^2], pulley radius [m] and gravity [m/s^2].
    runtime_s : float
        Wall time of the plan [s].
    """

    realisation: CraneRealisation
    index: int
    derivatives_of_path: int
    reduced_index: int
    sequential: dict
    method: str
    time_steps: int
    rope_tension_min_N: TimedValue
    peak_force_N: float
    peak_torque_Nm: float
    parameters: object
    runtime_s: float

    def to_dict(self):
        """The record as ``summary.json`` holds it.

        Returns
        -------
        dict
        """
        out = asdict(self)
        out["realisation"] = self.realisation.to_dict()
        out["sequential"] = _routes(self.sequential)
        return out


@dataclass
class CarriageStats:
    """The inverse and the sequential route of a carriage plan.

    Parameters
    ----------
    realisation : Realisation
        The servo constraint's realisation class.
    index : int
        Index of the servo-constrained DAE.
    relative_degree : int
        Relative degree of the tracked mass's position to the force.
    internal_dynamics : str
        Stability of the internal dynamics (``none``, ``stable``, ``marginal``, ``unstable``).
    internal_dynamics_size : int
        Their number of states.
    zeros : list of [float, float]
        Real and imaginary part of each transmission zero [rad/s].
    derivatives_of_path : int
        Highest derivative of the path the actuation needs.
    sequential : dict of str to SequentialRoute
        The routes that ran (``bdf2``, ``cg``, and with ``method = "dg"`` ``dg``).
    method : str
        Where the plan's actuation comes from (``exact``, ``bdf2``, ``cg``, ``dg``).
    time_steps : int
        Time steps of the grid.
    peak_force_N : float
        Largest magnitude of the force on the carriage [N].
    angle_rad : float
        Inclination of the spring against the rail [rad].
    runtime_s : float
        Wall time of the plan [s].
    """

    realisation: Realisation
    index: int
    relative_degree: int
    internal_dynamics: str
    internal_dynamics_size: int
    zeros: list
    derivatives_of_path: int
    sequential: dict
    method: str
    time_steps: int
    peak_force_N: float
    angle_rad: float
    runtime_s: float

    def to_dict(self):
        """The record as ``summary.json`` holds it.

        Returns
        -------
        dict
        """
        out = asdict(self)
        out["realisation"] = self.realisation.to_dict()
        out["sequential"] = _routes(self.sequential)
        return out
