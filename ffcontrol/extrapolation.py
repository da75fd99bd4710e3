"""Richardson extrapolation of a continuum's plan in the mesh size (``solver.extrapolate``).

The bilinear space-time elements are of order 2 and symmetric in time, so on a smooth path the
error of the actuation at a node expands in even powers of the mesh size, ``u_h = u + C h^2 +
O(h^4)`` with ``h_s / h_t`` fixed.  A second plan on the mesh refined twice in ``s`` and in ``t``
(the same Courant number: the same mesh check) removes the ``h^2`` term at the common nodes,

    u_R = (4 u_{h/2} - u_h) / 3,

which is of order 4 (measured in ``tests/test_extrapolation.py``) for about five times the solve of
the scene's mesh.  The difference ``u_{h/2} - u_h`` is Richardson's estimate of the refined plan's
error (``/ 3``).  On a path that is only C^1 (``smooth_step``) the expansion does not hold and the
extrapolation gains nothing; ``docs/solvers.md`` shows both.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ffcontrol.errors import PlanError
from ffcontrol.statistics import Extrapolation


def _combine(fine, coarse, axes=2):
    """``(4 fine - coarse) / 3`` at the coarse nodes; fine has twice the intervals on its first ``axes``
    axes (time, and space for the fields)."""
    if fine is None or coarse is None:
        return None
    return (4.0 * np.asarray(fine)[(slice(None, None, 2),) * axes] - np.asarray(coarse)) / 3.0


def extrapolated(problem, plan, reuse=None):
    """The Richardson extrapolation of a continuum's plan from its mesh and the mesh refined twice.

    Parameters
    ----------
    problem : ffcontrol.problem.ContinuumProblem
        With ``solver.extrapolate``; its mesh is the plan's.
    plan : callable
        ``plan(problem, reuse) -> ContinuumPlan``, the planner of one mesh.
    reuse : dict, optional
        The planner's reuse of the scene's mesh; the refined mesh keeps its own inside.

    Returns
    -------
    ffcontrol.planner.ContinuumPlan
        On the scene's mesh: actuation, positions, rates and contact forces extrapolated, the other
        entries those of the scene's mesh, and ``stats.extrapolation``.

    Raises
    ------
    PlanError
        The method of characteristics (its nodes are not those of a refined mesh), or either plan's
        own failure.
    """
    t_wall = time.perf_counter()
    if problem.solver.method == "moc":
        raise PlanError(
            "solver.extrapolate: extrapolates the space-time FEM; the method of characteristics has no refined mesh"
        )
    own = dataclasses.replace(problem, solver=dataclasses.replace(problem.solver, extrapolate=False))
    refined = dataclasses.replace(own, elements=2 * own.elements, time_elements=2 * own.time_elements)
    coarse = plan(own, reuse)
    t_fine = time.perf_counter()
    fine = plan(refined, None if reuse is None else reuse.setdefault("refined", {}))
    fine_runtime = time.perf_counter() - t_fine
    u = _combine(fine.u, coarse.u, axes=1)
    scale = max(float(np.abs(u).max()), 1e-300)
    difference = float(np.abs(np.asarray(fine.u)[::2] - coarse.u).max()) / scale
    error = coarse.stats.analytic_relative_error_max
    if coarse.u_analytic is not None and error is not None:
        error = float(np.abs(u - coarse.u_analytic).max() / np.abs(coarse.u_analytic).max())
    stats = dataclasses.replace(
        coarse.stats,
        runtime_s=time.perf_counter() - t_wall,
        solve_s=coarse.stats.solve_s + fine.stats.solve_s,
        analytic_relative_error_max=error,
        servo_error_max=max(coarse.stats.servo_error_max, fine.stats.servo_error_max),
        extrapolation=Extrapolation(
            fine_mesh=[refined.elements, refined.time_elements],
            fine_unknowns=int(fine.stats.unknowns),
            fine_runtime_s=fine_runtime,
            difference=difference,
            fine_error_estimate=difference / 3.0,
        ),
    )
    return dataclasses.replace(
        coarse,
        u=u,
        x=_combine(fine.x, coarse.x),
        v=_combine(fine.v, coarse.v),
        contact=_combine(fine.contact, coarse.contact),
        stats=stats,
    )
