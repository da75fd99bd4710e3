"""The inverse problem of the plane-stress membrane (thesis Ex. 4.31) as a typed object.

The membrane's planner (:mod:`ffcontrol.membrane`) solves a :class:`MembraneProblem`: the law, the
reference rectangle and its mesh, the time window, the displacement of the prescribed edge and the
:class:`~ffcontrol.problem.SolverOptions`.  A scene becomes one through :func:`from_scene`, the only
place that reads a membrane scene's keys for planning; a problem can as well be written in Python.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ffcontrol.problem import SolverOptions, as_trajectory, build_trajectory

#: the membrane's Newton marches in space line by line, or keeps one sparse LU across its steps (the chord
#: method) where the traction is coarser than the mesh and the lines do not decouple
SOLVER = SolverOptions(linear_solver="march")


@dataclass(frozen=True)
class MembraneProblem:
    """The inverse dynamics of a plane-stress membrane: what :func:`ffcontrol.membrane.plan_membrane` solves.

    The reference domain is the rectangle ``origin + [0, size_1] x [0, size_2]``; the edge
    ``s_1 = origin_1`` is actuated by a traction, the edge ``s_1 = origin_1 + size_1`` translates by
    :attr:`trajectory` and stays straight, the edges ``s_2 = const`` are free.

    Parameters
    ----------
    scene_name : str
        The name of the plan (``summary.json``'s ``scene``).
    model : flexible.models.membrane.Membrane
        The plane-stress law, its density and thickness (E [Pa], rho [kg/m^3], thickness [m]).
    origin : tuple of float
        Reference position of the corner with the smallest ``s_1`` and ``s_2`` [m].
    size : tuple of float
        Edge lengths ``(a_1, a_2)`` of the reference rectangle [m].
    elements : tuple of int
        Space elements ``(n_1, n_2)`` along ``s_1`` and ``s_2``.
    traction_elements : int
        Linear pieces of the traction along the actuated edge (at most ``n_2``).
    t_start, t_end : float
        The time window [s]; the membrane is at rest in its reference configuration at ``t_start``.
    time_elements : int
        Space-time elements along t.
    trajectory : ffcontrol.trajectories.Trajectory
        Displacement of the prescribed edge from its reference position [m], two components, zero
        and at rest at ``t_start``.
    solver : ffcontrol.problem.SolverOptions
        Newton's ``tolerance`` and ``max_iterations``; ``linear_solver`` ``"march"`` (block forward
        substitution line by line from the prescribed edge, the default; ``"chord"`` by itself unless
        the traction has one piece per element of the edge), ``"chord"`` (one sparse LU kept while Newton
        converges fast) or ``"direct"`` (a new LU every step); ``check_causality`` and ``check_mesh``.
        ``method`` and ``time_quadrature`` do not apply.
    """

    scene_name: str
    model: object
    origin: tuple
    size: tuple
    elements: tuple
    traction_elements: int
    t_start: float
    t_end: float
    time_elements: int
    trajectory: object
    solver: SolverOptions = SOLVER


def from_scene(scene, trajectory=None, linear_solver=None):
    """The inverse problem of a membrane scene.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        ``scene.kind = "membrane"``.
    trajectory : Trajectory or (casadi.SX, casadi.SX), optional
        Displacement of the prescribed edge (2 components) instead of the scene's trajectory table.
    linear_solver : {"march", "chord", "direct"}, optional
        Replaces ``solver.linear_solver``.

    Returns
    -------
    MembraneProblem

    Raises
    ------
    ValueError
        A ``trajectory`` that is not one, or has another number of components.
    """
    from flexible.models.membrane import Membrane

    model = Membrane(scene["membrane.E"], scene["membrane.nu"], scene["membrane.rho"], scene["membrane.thickness"])
    if trajectory is not None:
        traj = as_trajectory(trajectory, 2)
    else:
        traj = build_trajectory(scene, "trajectory", [0.0, 0.0], [0.0, 0.0])
    return MembraneProblem(
        scene_name=scene["scene.name"],
        model=model,
        origin=tuple(scene["membrane.origin"]),
        size=tuple(scene["membrane.size"]),
        elements=tuple(scene["membrane.elements"]),
        traction_elements=scene["membrane.traction_elements"],
        t_start=scene["time.start"],
        t_end=scene["time.end"],
        time_elements=scene["time.elements"],
        trajectory=traj,
        solver=replace(
            SOLVER,
            tolerance=scene["solver.tolerance"],
            max_iterations=scene["solver.max_iterations"],
            linear_solver=linear_solver or scene["solver.linear_solver"],
            check_causality=scene["checks.causality"],
            check_mesh=scene["checks.mesh"],
        ),
    )
