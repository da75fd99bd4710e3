"""The Galerkin methods in time on the semi-discrete bar and string of the sequential baselines.

The sequential route integrates the servo-constrained DAE of a semi-discrete continuum forward in
time (:mod:`flexible.sequential.dae`).  The continuous (Rem. 4.21) and discontinuous (Rem. 4.22)
Galerkin methods solve the same DAE on the whole time grid at once; here the DAE is written as the
residual ``R(t, q, q', q'', w)`` they take, with the servo constraint at ``s = L`` and the actuation
``w`` at ``s = 0`` (the project's sign: the force the actuator applies).
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from flexible.sequential.dae import SequentialError, consistent_mass

#: the Galerkin routes: name -> what it is
ROUTES = {"cg": "continuous Galerkin in time (Rem. 4.21)", "dg": "discontinuous Galerkin in time (Rem. 4.22)"}


def _of_time(traj, t):
    """A trajectory's CasADi expression at the symbol ``t``."""
    return ca.substitute(traj.expr, traj.t, t)


def bar_residual(p, servo, t_start, EA=1.0, rhoA=1.0, L=1.0):
    """The semi-discrete linear bar with consistent masses as ``R(t, q, q', q'', w)``.

    Parameters
    ----------
    p : int
        Linear elements.
    servo : ffcontrol.trajectories.Trajectory
        Prescribed position of ``s = L`` (one component).
    t_start : float
        Where the bar rests: ``q`` is the displacement from the servo's position then.
    EA, rhoA, L : float
        Axial stiffness [N], mass per unit length [kg/m] and length [m].

    Returns
    -------
    R : casadi.Function
    n_q : int
        ``p + 1`` nodal displacements.
    """
    from flexible.sequential.diagnostics import bar_matrices

    M, K, B, H = bar_matrices(p, "consistent", EA, rhoA, L)
    n = M.shape[0]
    t, q, v, a, w = (ca.SX.sym(s, k) for s, k in (("t", 1), ("q", n), ("v", n), ("a", n), ("w", 1)))
    start = float(servo.position(np.array([float(t_start)]))[0, 0])
    gamma = _of_time(servo, t)[0] - start
    R = ca.Function(
        "bar", [t, q, v, a, w], [ca.vertcat(ca.DM(M) @ a + ca.DM(K) @ q - ca.DM(B.T) @ w, ca.DM(H) @ q - gamma)]
    )
    return R, n


def string_residual(model, n_elements, servo):
    """The semi-discrete string (consistent masses, linear elements) as ``R(t, q, q', q'', w)``.

    Parameters
    ----------
    model : flexible.models.string.String
        Its law, gravity and end condition; a prescribed end force must be a trajectory (a CasADi
        expression of time).
    n_elements : int
        Linear elements along ``s``.
    servo : ffcontrol.trajectories.Trajectory
        Prescribed position of ``s = L``.

    Returns
    -------
    R : casadi.Function
    n_q : int
        ``(n_elements + 1) d`` nodal coordinates, node after node.

    Raises
    ------
    SequentialError
        A prescribed end force that is a plain function of time, which the residual cannot hold.
    """
    d, h = model.n_fields, model.length / n_elements
    n = (n_elements + 1) * d
    t, q, v, a, w = (ca.SX.sym(s, k) for s, k in (("t", 1), ("q", n), ("v", n), ("a", n), ("w", d)))
    X = ca.reshape(q, d, n_elements + 1)  # column i: node i
    slope = ca.SX.sym("slope", d)
    # the stress resultant of an element: dW/dr' at its (constant) slope; a string's energy has no x
    resultant = ca.Function("n", [slope], [ca.gradient(model.energy(ca.SX.zeros(d), slope), slope)])
    N = resultant.map(n_elements)((X[:, 1:] - X[:, :-1]) / h)  # (d, n_elements)
    F_int = ca.horzcat(-N[:, :1], N[:, :-1] - N[:, 1:], N[:, -1:])
    weights = np.full(n_elements + 1, h)
    weights[[0, -1]] = h / 2
    F_ext = ca.DM(np.outer(np.asarray(model.body_force, float), weights))
    force = model.end.force_expression(t, d)
    if force is None:
        raise SequentialError("rope.end.force: the Galerkin routes need a prescribed end force given as a trajectory")
    end = ca.DM(model.end.mass * np.asarray(model.gravity, float)) + force
    F_ext = ca.horzcat(F_ext[:, :-1], F_ext[:, -1] + end)
    M = ca.DM(consistent_mass(model, n_elements))
    B = np.zeros((d, n))
    B[:, :d] = np.eye(d)
    motion = M @ a + ca.vec(F_int - F_ext) - ca.DM(B.T) @ w
    R = ca.Function("string", [t, q, v, a, w], [ca.vertcat(motion, q[n - d :] - _of_time(servo, t))])
    return R, n


def galerkin_route(R, n_q, n_w, times, q0, w0, method, degree=None, backward_flux=True):
    """Run the continuous (``"cg"``) or discontinuous (``"dg"``) Galerkin method on a semi-discrete DAE.

    Parameters
    ----------
    R : casadi.Function
        From :func:`bar_residual` or :func:`string_residual`.
    n_q, n_w : int
        Differential and algebraic unknowns (the actuation's components).
    times : ndarray
        The uniform time grid, starting at rest.
    q0 : ndarray (n_q,)
        The rest state.
    w0 : ndarray (n_w,)
        The actuation at rest.
    method : {"cg", "dg"}
    degree : int, optional
        Of the discontinuous method (default 3, the index of the semi-discrete DAE: order 2).
    backward_flux : bool
        Whether the discontinuous method has the backward servo flux (4.100).

    Returns
    -------
    u : ndarray (N, n_w)
        The actuation at the time nodes (NaN when the method failed).
    info : dict
        ``runtime_s``, ``iterations``, ``failed`` (why it failed, or None), ``degree``, and
        ``blew_up_at`` (None: a global method does not run away in time).
    """
    from flexible.sequential.bdf import DAEError
    from flexible.sequential.continuous_galerkin import continuous_galerkin
    from flexible.sequential.discontinuous_galerkin import discontinuous_galerkin

    if method not in ROUTES:
        raise ValueError(f"method must be one of {', '.join(ROUTES)} (got {method!r})")
    t_wall = time.perf_counter()
    if method == "dg":
        extra = {"degree": 3 if degree is None else int(degree), "backward_flux": bool(backward_flux)}
    else:
        extra = {"points": 3}
    info = {"degree": extra.get("degree"), "blew_up_at": None, "failed": None, "iterations": None}
    try:
        if method == "cg":
            _, w, run = continuous_galerkin(R, n_q, n_w, times, q0, w0=w0, **extra)
        else:
            _, w, run = discontinuous_galerkin(R, n_q, n_w, times, q0, w0=w0, **extra)
        info["iterations"] = run["iterations"]
    except DAEError as exc:
        w = np.full((len(times), n_w), np.nan)
        info["failed"] = str(exc)
    info["runtime_s"] = time.perf_counter() - t_wall
    return w, info
