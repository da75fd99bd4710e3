"""What a continuum's plan reports about its solve and its checks, as typed records.

:class:`ContinuumStats` is the ``stats`` of a rope or beam plan; :meth:`ContinuumStats.to_dict` is its
part of ``summary.json``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field


@dataclass
class NewtonStats:
    """The Newton iteration of a plan.

    Parameters
    ----------
    iterations : int
        Iterations (for space stepping the most any slab needed).
    residual : float
        Final residual relative to the residual of the resting initial line.
    residual_abs : float or None
        Final absolute residual (None for the method of characteristics).
    history : list of float
        Relative residual after each iteration of the simultaneous Newton.
    per_slab : list of int or None
        Iterations of each slab (space stepping, characteristics).
    total_iterations : int or None
        Iterations over all slabs.
    """

    iterations: int
    residual: float
    residual_abs: float | None = None
    history: list = field(default_factory=list)
    per_slab: list | None = None
    total_iterations: int | None = None

    def to_dict(self):
        """The record as ``summary.json`` holds it (slab counts only where there are slabs).

        Returns
        -------
        dict
        """
        out = asdict(self)
        for key in ("per_slab", "total_iterations"):
            if out[key] is None:
                del out[key]
        return out


@dataclass
class MeshStats:
    """The space-time mesh of a plan.

    Parameters
    ----------
    n_s, n_t : int
        Elements along s and t.
    h_s, h_t : float
        Their sizes [m], [s].
    t_start, t_end : float
        The time window [s].
    """

    n_s: int
    n_t: int
    h_s: float
    h_t: float
    t_start: float
    t_end: float


@dataclass
class EquilibriumStats:
    """The static equilibrium the plan starts from.

    Parameters
    ----------
    length : float
        Length of the equilibrium configuration [m].
    u0 : list of float
        The actuation that holds it.
    load_steps, iterations : int
        Load steps and Newton iterations of the equilibrium solve.
    min_stretch, max_stretch : float
        Extremes of the strain measure along it.
    """

    length: float
    u0: list
    load_steps: int
    iterations: int
    min_stretch: float
    max_stretch: float


@dataclass
class Extremum:
    """Where and when a field of the solution is least (or largest).

    Parameters
    ----------
    value : float
    s : float
        Arc length [m].
    t : float
        Time [s].
    """

    value: float
    s: float
    t: float


@dataclass
class SpeedRange:
    """The least and the largest wave speed along a configuration.

    Parameters
    ----------
    min, max : float
        [m/s of s].
    """

    min: float
    max: float


@dataclass
class Amplification:
    """The march's growth of the fastest temporal modes from s = L to s = 0 (docs/theory.md).

    Parameters
    ----------
    initial : float
        Along the initial configuration.
    max_over_solution : float
        The largest over the time lines of the solution.
    limit : float
        The largest a plan may have.
    """

    initial: float
    max_over_solution: float
    limit: float


@dataclass
class Extrapolation:
    """Richardson extrapolation of a plan from its mesh and the mesh refined twice in s and t.

    Parameters
    ----------
    fine_mesh : list of int
        Elements ``[n_s, n_t]`` of the refined plan.
    fine_unknowns : int
        Its unknowns.
    fine_runtime_s : float
        Its wall time [s].
    difference : float
        Largest difference of the two plans' actuations at the common time nodes, relative to the
        largest actuation.
    fine_error_estimate : float
        Richardson's estimate of the refined plan's own error, ``difference / 3`` (relative); the
        extrapolated actuation is of higher order.
    """

    fine_mesh: list
    fine_unknowns: int
    fine_runtime_s: float
    difference: float
    fine_error_estimate: float


@dataclass
class ContinuumStats:
    """The solve and the checks of a rope or beam plan.

    Parameters
    ----------
    runtime_s, setup_s, solve_s : float
        Wall time of the whole plan, of everything before the solve, and of the solve [s].
    unknowns : int
        Unknowns of the space-time system.
    nonzeros : int or None
        Nonzeros of its Jacobian (None where no whole Jacobian is built).
    method : str
        The solver that ran (``stfem-recursive``, ``stfem`` or ``moc``).
    iteration_matrix : dict
        Sizes of the simultaneous and the slab iteration matrices (Rem. 4.20).
    mesh : MeshStats
    newton : NewtonStats
    linear_solver : str
        The linear solver of the Newton iteration.
    equilibrium : EquilibriumStats
    wave_speeds : SpeedRange
        Along the initial configuration.
    travel_time_s : float
        Wave travel time between the ends [s].
    motion_window : tuple of float or None
        Start and end of the prescribed motion [s].
    march_amplification : Amplification
    min_stretch : Extremum
        The least strain measure of the solution.
    max_stretch : float
        Its largest.
    servo_error_max : float
        Largest deviation of ``s = L`` from its prescribed motion at the time nodes [m].
    measure : str
        Name of the strain measure (``stretch``, ``axial stretch``).
    servo, actuation : list of str or None
        A beam's prescribed fields at ``s = L`` and actuated components at ``s = 0``.
    analytic_relative_error_max : float or None
        Largest error against the analytic bar solution (2.22), where it applies.
    extrapolation : Extrapolation or None
        With ``solver.extrapolate``: the refined plan and the estimate; the plan's other entries
        are those of the scene's own mesh.
    """

    runtime_s: float
    setup_s: float
    solve_s: float
    unknowns: int
    nonzeros: int | None
    method: str
    iteration_matrix: dict
    mesh: MeshStats
    newton: NewtonStats
    linear_solver: str
    equilibrium: EquilibriumStats
    wave_speeds: SpeedRange
    travel_time_s: float
    motion_window: tuple | None
    march_amplification: Amplification
    min_stretch: Extremum
    max_stretch: float
    servo_error_max: float
    measure: str
    servo: list | None = None
    actuation: list | None = None
    analytic_relative_error_max: float | None = None
    extrapolation: Extrapolation | None = None

    def to_dict(self):
        """The record as ``summary.json`` holds it (the optional entries only where they apply).

        Returns
        -------
        dict
        """
        out = asdict(self)
        out["newton"] = self.newton.to_dict()
        for key in ("servo", "actuation", "analytic_relative_error_max", "extrapolation"):
            if out[key] is None:
                del out[key]
        return out
