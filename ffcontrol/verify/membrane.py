"""Forward verification of a membrane plan by an independent semi-discrete model (no Exudyn element fits).

Exudyn has no nonlinear two-dimensional continuum element for a plane-stress
membrane driven by an edge traction, so the check is
:func:`~ffcontrol.verify.membrane_simulation.simulate_membrane`:
a model written for this purpose from scratch (numpy/scipy only, no code
shared with the space-time planner) — its own Q4 mesh (twice as fine as the
plan's in each direction), a hand-written St. Venant–Kirchhoff plane-stress
force, lumped masses and explicit central differences.
:func:`verify_membrane` drives it by the plan's traction (piecewise linear
along the edge, linear in time) and compares its prescribed (right) edge with
the prescription.

The free membrane has no stiffness against rigid rotation, so whatever
angular momentum the two discretisations disagree on at the end of the
motion turns into a slow rotation that the check sees growing after ``t_f``
(about 1e-4 kg m^2/s on Ex. 4.31, a few millimetres at the end of the
window); ``max_tracking_error_during_motion_m`` is the error up to ``t_f``.
"""

from __future__ import annotations

import time

import numpy as np

from ffcontrol.verify.membrane_simulation import simulate_membrane
from ffcontrol.verify.result import Verification

REFINE = 2


def verify_membrane(result, options=None, refine=REFINE):
    """Simulate the membrane forward with the planned traction; the error of its prescribed edge.

    Parameters
    ----------
    result : ffcontrol.membrane.MembranePlan
        The plan: its time nodes, traction and prescribed edge motion; its problem's law, rectangle
        and mesh are simulated.
    options : ffcontrol.verify.options.VerifyOptions, optional
        The least number of time steps (default four per time element of the plan; stability may
        ask for more).  ``elements`` does not apply: the forward mesh is set by ``refine``.
    refine : int
        Elements of the forward model per element of the plan, in each direction.

    Returns
    -------
    ffcontrol.verify.Verification
        ``prescribed`` and ``simulated`` hold the mean position of the
        prescribed edge; ``error`` is the largest distance of an edge node
        from its target at each output time.
    """
    from ffcontrol.verify.options import VerifyOptions

    options = options or VerifyOptions()
    t_wall = time.perf_counter()
    problem = result.problem
    model = problem.model
    n1, n2 = problem.elements
    o, a = problem.origin, problem.size
    run = simulate_membrane(
        model.E,
        model.nu,
        model.rho,
        model.thickness,
        o,
        a,
        refine * n1,
        refine * n2,
        result.t,
        result.traction_s2,
        result.traction,
        steps=options.steps_or(4 * (len(result.t) - 1)),
    )
    if not np.all(np.isfinite(run.right)):
        raise RuntimeError("the forward simulation of the membrane returned non-finite positions")
    s2 = o[1] + np.linspace(0.0, a[1], refine * n2 + 1)
    ref = np.stack([np.full_like(s2, o[0] + a[0]), s2], axis=1)
    target = ref[None] + result.gamma[:, None, :]
    gap = np.linalg.norm(run.right - target, axis=2)
    prescribed, simulated = target.mean(axis=1), run.right.mean(axis=1)
    info = run.info
    t0, tf = result.trajectory.t0, result.trajectory.tf
    during = (result.t >= (result.t[0] if t0 is None else t0)) & (result.t <= (result.t[-1] if tf is None else tf))
    return Verification(
        t=result.t.copy(),
        prescribed=prescribed,
        simulated=simulated,
        error=gap.max(axis=1),
        distance=float(np.sum(np.linalg.norm(np.diff(result.gamma, axis=0), axis=1))),
        runtime_s=time.perf_counter() - t_wall,
        size=float(a[0]),
        settings={
            "model": f"independent Q4 membrane, {refine * n1} x {refine * n2} elements, lumped mass, "
            f"central differences",
            "elements": refine * n1 * refine * n2,
            "steps": int(info["steps"]),
            "time_step_s": float(info["dt"]),
            "integrator": info["scheme"],
            "energy_balance_relative": _energy_balance(run),
            "max_edge_shape_error_m": float((gap - gap.mean(axis=1, keepdims=True)).max()),
            "max_tracking_error_during_motion_m": float(gap.max(axis=1)[during].max()),
        },
        extra={"right_edge": run.right, "right_target": target},
    )


def _energy_balance(run):
    e = run.energy - run.work
    scale = max(np.abs(run.work).max(), np.abs(run.energy).max(), 1e-300)
    return float(np.abs(e - e[0]).max() / scale)
