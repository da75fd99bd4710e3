"""The sequential inverse of a semi-discrete bar: space first, then a DAE in time (thesis Sec. 3.2).

The baseline that the space-time methods are measured against.  The bar is
discretised by :func:`flexible.diagnostics.bar_matrices`; the servo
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
  (:mod:`flexible.diagnostics`): the forward integration grows like
  ``exp(z t)`` with ``z`` increasing with the mesh, so refining makes it
  worse.
* With a lumped mass matrix ``M_RF`` is singular: the DAE has index
  ``2 p + 3`` and no ODE remains; its inverse needs ``2 p + 2`` derivatives
  of ``gamma`` (Ex. 3.16), which is refused here with that reason.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import null_space

from flexible.diagnostics import bar_matrices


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
    n = len(M)
    c = int(np.flatnonzero(H[0])[0])             # the prescribed coordinate
    free = [j for j in range(n) if j != c]
    # the equations without the actuation: the complement of B_f (rows 1.. for the nodal bars, the
    # difference of the first two rows for the trigonometric basis)
    N_B = null_space(B).T                        # (n - 1, n)
    M_RF, K_RF = (N_B @ M)[:, free], (N_B @ K)[:, free]
    M_Rc, K_Rc = (N_B @ M)[:, c], (N_B @ K)[:, c]
    cond = np.linalg.cond(M_RF)
    if not np.isfinite(cond) or cond > 1e12:
        raise SequentialError(
            f"the {discretisation} bar of {p} elements gives a servo-constrained DAE whose reduced system is not "
            f"an ODE (index 2p + 3 = {2 * p + 3}): its inverse needs {2 * p + 2} derivatives of the prescribed "
            f"motion (Ex. 3.16)")
    times = np.asarray(times, float)
    g, _, _ = displacement(times)
    scale = max(np.abs(g).max(), 1e-300)
    A_inv = np.linalg.inv(M_RF)

    def rhs(t, y):
        q, v = y[: n - 1], y[n - 1:]
        gg, _, ga = (np.ravel(z)[0] for z in displacement(np.array([t])))
        acc = A_inv @ (-(K_RF @ q) - M_Rc * ga - K_Rc * gg)
        return np.concatenate([v, acc])

    def runaway(t, y):
        return blowup * scale - np.max(np.abs(y[: n - 1]))
    runaway.terminal = True

    sol = solve_ivp(rhs, (times[0], times[-1]), np.zeros(2 * (n - 1)), method="Radau", t_eval=times,
                    rtol=1e-10, atol=1e-12 * scale, events=runaway)
    k = sol.y.shape[1]
    q, v = sol.y[: n - 1].T, sol.y[n - 1:].T
    gg, _, ga = displacement(times[:k])
    acc = (A_inv @ (-(K_RF @ q.T) - np.outer(M_Rc, ga) - np.outer(K_Rc, gg))).T
    # along B_f: B (M q'' + K q) = (B B^T) u
    bM, bK = (B @ M)[0], (B @ K)[0]
    u = np.full(len(times), np.nan)
    u[:k] = (acc @ bM[free] + bM[c] * ga + q @ bK[free] + bK[c] * gg) / float((B @ B.T)[0, 0])
    blew = float(sol.t_events[0][0]) if len(sol.t_events[0]) else None
    if blew is None and k < len(times):     # the integrator itself gave up (step size underflow)
        blew = float(sol.t[-1]) if len(sol.t) else float(times[0])
    return u, {"runtime_s": time.perf_counter() - t_wall, "blew_up_at": blew, "internal_dynamics_size": n - 1,
               "integrator": sol.message}
