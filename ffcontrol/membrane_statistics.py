"""What a membrane's plan reports about its solve and its checks, as typed records.

:class:`MembraneStats` is the ``stats`` of a :class:`ffcontrol.membrane.MembranePlan`;
:meth:`MembraneStats.to_dict` is its part of ``summary.json``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from ffcontrol.statistics import NewtonStats


@dataclass
class MembraneNewtonStats(NewtonStats):
    """The Newton iteration of a membrane plan, solved with a kept factorisation.

    Parameters
    ----------
    iterations : int
        Newton iterations.
    residual : float
        Final residual relative to the residual of the reference configuration at rest.
    residual_abs : float
        Final absolute residual.
    history : list of float
        Relative residual after each iteration.
    per_slab, total_iterations : None
        Not used: the membrane is solved in one space-time system.
    time_s : float
        Wall time of the Newton iteration [s].
    factorisations : int
        Factorisations of the tangent the chord method needed.
    """

    time_s: float = field(kw_only=True)
    factorisations: int = field(kw_only=True)

    def to_dict(self):
        """The record as ``summary.json`` holds it (the history last).

        Returns
        -------
        dict
        """
        out = super().to_dict()
        out["history"] = out.pop("history")
        return out


@dataclass
class MembraneMeshStats:
    """The space-time mesh of a membrane plan.

    Parameters
    ----------
    n1, n2 : int
        Space elements along s_1 and s_2.
    n_t : int
        Time elements.
    """

    n1: int
    n2: int
    n_t: int


@dataclass
class MembraneWaveSpeeds:
    """The wave speeds of the membrane's linearised law (Ex. 4.7).

    Parameters
    ----------
    plane_stress, plane_strain : tuple of float
        ``(c_L, c_T)``, longitudinal and transversal [m/s].
    """

    plane_stress: tuple
    plane_strain: tuple


@dataclass
class MembraneStats:
    """The solve and the checks of a membrane plan.

    Parameters
    ----------
    unknowns : int
        Unknowns of the space-time system.
    mesh : MembraneMeshStats
    jacobian_nonzeros : int
        Nonzeros of its Jacobian.
    newton : MembraneNewtonStats
    traction_elements : int
        Linear pieces of the traction along the actuated edge.
    wave_speeds : MembraneWaveSpeeds
    travel_time_s : float
        Time the slowest wave takes to cross the membrane [s].
    max_green_strain : float
        Largest absolute principal Green strain at the quadrature points.
    least_acoustic_eigenvalue : float
        Least eigenvalue of the acoustic tensor at the quadrature points [m^2/s^2].
    edge_deviation_max_m : float
        Largest deviation of the prescribed edge's nodes from their target [m].
    momentum_balance_max_N : float
        Largest difference between the applied force and the rate of the total momentum at the
        inner time nodes [N].
    peak_traction_N_per_m : float
        Largest traction component [N/m].
    law : str
        The material law.
    runtime_s : float
        Wall time of the whole plan [s].
    linear_solver : str
        The linear solver of Newton's steps that ran: ``"march"``, ``"chord"`` or ``"direct"``
        (``"chord"`` when ``"march"`` was asked for and the system has no line ordering).
    """

    unknowns: int
    mesh: MembraneMeshStats
    jacobian_nonzeros: int
    newton: MembraneNewtonStats
    traction_elements: int
    wave_speeds: MembraneWaveSpeeds
    travel_time_s: float
    max_green_strain: float
    least_acoustic_eigenvalue: float
    edge_deviation_max_m: float
    momentum_balance_max_N: float
    peak_traction_N_per_m: float
    law: str
    runtime_s: float
    linear_solver: str = "chord"

    def to_dict(self):
        """The record as ``summary.json`` holds it.

        Returns
        -------
        dict
        """
        out = asdict(self)
        out["newton"] = self.newton.to_dict()
        return out
