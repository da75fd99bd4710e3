"""The sequential inverse of a semi-discrete bar: space first, then a DAE in time (thesis Sec. 3.2).

The baseline that the space-time methods are measured against.  The bar is
discretised by :func:`flexible.sequential.diagnostics.bar_matrices`; the servo
constraint ``H q = gamma`` prescribes one coordinate (the end node, or the
first trigonometric coefficient), so the index reduction of Rem. 3.18 /
Ex. 3.21 (minimal extension) amounts to substituting it: with ``q = (q_F,
gamma)`` the rows of ``M q'' + K q = B_f^T u`` without actuation form

    M_RF q_F'' + K_RF q_F = -(M_Rc gamma'' + K_Rc gamma),

an ODE for the remaining coordinates whenever ``M_RF`` is invertible — the
internal dynamics (3.89) — and the actuated row then gives ``u``.  It is
integrated forward in time from rest (``scipy.integrate.solve_ivp``, Radau).

* With a consistent mass matrix or the trigonometric basis the index is 3
  and ``M_RF`` is invertible, but the internal dynamics are unstable
  (:mod:`flexible.sequential.diagnostics`): the forward integration grows like
  ``exp(z t)`` with ``z`` increasing with the mesh, so refining makes it
  worse.
* With a lumped mass matrix ``M_RF`` is singular: the DAE has index
  ``2 p + 3`` and no ODE remains; its inverse needs ``2 p + 2`` derivatives
  of ``gamma`` (Ex. 3.16), which is refused here with that reason.

:func:`sequential_string` takes the same route for the geometrically exact
string, on consistent masses (:func:`consistent_mass`) and the internal and
external forces of :mod:`flexible.semidiscrete`.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import null_space

from flexible.sequential.diagnostics import bar_matrices


class SequentialError(RuntimeError):
    """The sequential route cannot produce an actuation; the message says why."""


def sequential_bar(p, discretisation, displacement, times, EA=1.0, rhoA=1.0, L=1.0, blowup=1e6):
    """Actuation of the semi-discrete bar by the sequential (DAE) route.

    Parameters
    ----------
    p : int
        Elements or basis functions.
    discretisation : {"lumped", "consistent", "trigonometric"}
    displacement : callable
        ``displacement(times) -> (u, u', u'')``, each shape (N,): the
        prescribed displacement of ``s = L`` and its derivatives (exact, e.g.
        from a CasADi trajectory).
    times : ndarray
        Output times, starting at rest.
    EA, rhoA, L : float
        Axial stiffness [N], mass per unit length [kg/m] and length [m] of the bar.
    blowup : float
        The integration stops once a coordinate exceeds ``blowup`` times the
        largest prescribed displacement (the internal dynamics have run away).

    Returns
    -------
    u : ndarray (N,)
        Force applied at ``s = 0`` (the project's sign: what the actuator
        applies), NaN after a blow-up.
    info : dict
        ``runtime_s``, ``blew_up_at`` (the time the coordinates ran away or the
        integrator gave up, or None), ``internal_dynamics_size``, ``integrator``
        (its message).

    Raises
    ------
    SequentialError
        The reduced system is not an ODE (lumped mass: index ``2 p + 3``).
    """
    t_wall = time.perf_counter()
    M, K, B, H = bar_matrices(p, discretisation, EA, rhoA, L)
    c = [int(np.flatnonzero(H[0])[0])]  # the prescribed coordinate

    def prescribed(t):
        g, _, a = displacement(np.atleast_1d(t))
        return np.asarray(g, float)[:, None], np.asarray(a, float)[:, None]

    try:
        u, info = reduced_forward(M, B, c, lambda q: K @ q, prescribed, np.zeros(len(M)), times, blowup)
    except SequentialError:
        raise SequentialError(
            f"the {discretisation} bar of {p} elements gives a servo-constrained DAE whose reduced system is not "
            f"an ODE (index 2p + 3 = {2 * p + 3}): its inverse needs {2 * p + 2} derivatives of the prescribed "
            f"motion (Ex. 3.16)"
        ) from None
    info["runtime_s"] = time.perf_counter() - t_wall
    return u[:, 0], info


class _OutOfTime(Exception):
    pass


def reduced_forward(
    M, B, prescribed_coordinates, force, prescribed, q_rest, times, blowup=1e6, max_evaluations=400_000
):
    """Integrate the servo-constrained system ``M q'' + force(q) = B^T u``, ``q_c = gamma`` forward in time.

    The prescribed coordinates are substituted, the actuation is eliminated by
    the complement of ``B`` (``N_B^T B^T = 0``), and what remains,
    ``N_B^T (M q'' + force(q)) = 0`` for the free coordinates, is the internal
    dynamics (3.89), integrated by Radau from the rest state; then
    ``u = (B B^T)^-1 B (M q'' + force(q))``.

    Parameters
    ----------
    M : ndarray (n, n)
    B : ndarray (m, n)
    prescribed_coordinates : list of int (m,)
    force : callable
        ``force(q) -> (n,)``: internal minus external forces.
    prescribed : callable
        ``prescribed(times) -> (gamma (N, m), gamma'' (N, m))``.
    q_rest : ndarray (n,)
        Rest state at ``times[0]`` (its prescribed part equal to ``gamma``).
    times : ndarray
    blowup : float
        Stop once a free coordinate moves by more than ``blowup`` times the
        largest prescribed displacement from rest.
    max_evaluations : int
        Stop after this many evaluations of the right-hand side: near a run-away
        the stiff integrator creeps on with ever smaller steps, and a count (not
        the wall clock) makes where it stops the same on every machine.

    Returns
    -------
    u : ndarray (N, m)
        NaN after the run-away.
    info : dict
        ``failed`` (the run did not reach the end of the window), ``blew_up_at``
        (when the coordinates ran away or the integrator gave up, or None),
        ``internal_dynamics_size``, ``integrator`` (its message).

    Raises
    ------
    SequentialError
        No ODE remains (the reduced mass matrix is singular: a higher-index DAE).
    """
    n = len(M)
    c = list(prescribed_coordinates)
    free = [j for j in range(n) if j not in c]
    N_B = null_space(B).T  # (n - m, n): the rows without the actuation
    M_RF, M_Rc = (N_B @ M)[:, free], (N_B @ M)[:, c]
    cond = np.linalg.cond(M_RF)
    if not np.isfinite(cond) or cond > 1e12:
        raise SequentialError(
            f"the reduced system is numerically not an ODE: its mass matrix has condition {cond:.1e} "
            f"(singular for lumped masses, exponentially ill-conditioned with the number of "
            f"consistent elements)"
        )
    A_inv = np.linalg.inv(M_RF)
    times = np.asarray(times, float)
    g_all, _ = prescribed(times)
    scale = max(np.abs(g_all - g_all[0]).max(), 1e-300)
    q_rest = np.asarray(q_rest, float)
    nf = len(free)

    def full(qf, g):
        q = q_rest.copy()
        q[free], q[c] = qf, g
        return q

    def accel(t, qf):
        g, ga = (z[0] for z in prescribed(np.array([t])))
        return A_inv @ (-(N_B @ force(full(qf, g))) - M_Rc @ ga)

    reached = {"t": float(times[0]), "evaluations": 0}

    def rhs(t, y):
        reached["evaluations"] += 1
        if reached["evaluations"] > max_evaluations:
            raise _OutOfTime
        reached["t"] = max(reached["t"], float(t))
        return np.concatenate([y[nf:], accel(t, y[:nf])])

    def runaway(t, y):
        return blowup * scale - np.max(np.abs(y[:nf] - q_rest[free]))

    runaway.terminal = True

    try:
        sol = solve_ivp(
            rhs,
            (times[0], times[-1]),
            np.concatenate([q_rest[free], np.zeros(nf)]),
            method="Radau",
            t_eval=times,
            rtol=1e-10,
            atol=1e-12 * scale,
            events=runaway,
        )
    except _OutOfTime:
        sol = None
    if sol is None:  # crept on in ever smaller steps: the internal dynamics run away there
        u = np.full((len(times), B.shape[0]), np.nan)
        return u, {
            "blew_up_at": reached["t"],
            "failed": True,
            "internal_dynamics_size": nf,
            "integrator": f"stopped after {max_evaluations} evaluations, at t = {reached['t']:.4g} s, "
            f"before the end of the window",
            "evaluations": max_evaluations,
        }
    k = sol.y.shape[1]
    BBt_inv = np.linalg.inv(B @ B.T)
    u = np.full((len(times), B.shape[0]), np.nan)
    for j in range(k):  # the recovered actuation, one time node after the other (the ODE is the cost)
        qf = sol.y[:nf, j]
        acc = np.empty(n)
        acc[free] = accel(times[j], qf)
        acc[c] = prescribed(times[j : j + 1])[1][0]
        u[j] = BBt_inv @ (B @ (M @ acc + force(full(qf, g_all[j]))))
    blew = float(sol.t_events[0][0]) if len(sol.t_events[0]) else None
    if blew is None and k < len(times):  # the integrator itself gave up (step size underflow)
        blew = float(sol.t[-1]) if len(sol.t) else float(times[0])
    return u, {
        "blew_up_at": blew,
        "failed": blew is not None,
        "internal_dynamics_size": nf,
        "integrator": sol.message,
        "evaluations": reached["evaluations"],
    }


def consistent_mass(model, n_elements):
    """Consistent mass matrix of linear elements plus the end mass at ``s = L``, nodes major, fields minor.

    Parameters
    ----------
    model : flexible.models.string.String
        Supplies ``length``, ``rhoA``, ``n_fields`` and the end mass.
    n_elements : int
        Uniform elements along ``s``.

    Returns
    -------
    ndarray ((n_elements + 1) m, (n_elements + 1) m)
        With ``m = model.n_fields``.
    """
    from flexible.spacetime.elements import band_matrix, mass_bands

    h = model.length / n_elements
    Ms = band_matrix(mass_bands(h, n_elements, density=model.rhoA)).toarray()
    Ms[-1, -1] += model.end.mass
    return np.kron(Ms, np.eye(model.n_fields))


def sequential_string(model, n_elements, servo, times, X0, blowup=1e6):
    """The sequential route for a (geometrically exact) string: consistent masses, servo at ``s = L``.

    Parameters
    ----------
    model : flexible.models.string.String
        The string (its law, gravity and end condition).
    n_elements : int
        Linear elements along ``s``.
    servo : ffcontrol.trajectories.Trajectory
        Prescribed position of ``s = L``.
    times : ndarray
        Output times, starting at rest.
    X0 : ndarray (n_elements + 1, d)
        Static equilibrium (:func:`flexible.semidiscrete.static_equilibrium`), the rest state.
    blowup : float
        The integration stops once a coordinate exceeds ``blowup`` times the largest
        prescribed displacement (the internal dynamics have run away).

    Returns
    -------
    u : ndarray (N, d)
        Force applied at ``s = 0`` (NaN after a run-away).
    info : dict
        As :func:`reduced_forward`, plus ``runtime_s``.
    """
    from flexible.semidiscrete import external_force, internal_force

    t_wall = time.perf_counter()
    d = model.n_fields
    s = np.linspace(0.0, model.length, n_elements + 1)
    M = consistent_mass(model, n_elements)
    B = np.zeros((d, M.shape[0]))
    B[:, :d] = np.eye(d)
    c = list(range(n_elements * d, (n_elements + 1) * d))

    def force(q, t=None):
        # consistent body force, the end mass's weight and a prescribed end force at s = L
        return (internal_force(model, s, q.reshape(-1, d)) - external_force(model, s, 0.0 if t is None else t)).ravel()

    def prescribed(tt):
        position, _, acceleration = servo.evaluate(tt)  # one call for both
        return position, acceleration

    u, info = reduced_forward(M, B, c, force, prescribed, np.asarray(X0, float).ravel(), times, blowup)
    info["runtime_s"] = time.perf_counter() - t_wall
    return u, info
