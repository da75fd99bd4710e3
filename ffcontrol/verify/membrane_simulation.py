"""Explicit time integration of the semi-discrete membrane
(:class:`~ffcontrol.verify.membrane_model.MembraneFE`) under a left-edge traction, from rest.

* Time integration: **explicit central differences** in velocity-Verlet form
  (symplectic, non-dissipative, second order) with a step below the
  stability limit ``2 / omega_max`` of the linearised system at the initial
  state (``omega_max`` from the lumped-mass eigenproblem, times ``cfl``).
  Every interval between ``t_nodes`` is cut into a whole number of equal
  substeps, so the states at ``t_nodes`` are computed, not interpolated.
* Stability limit: ``omega_max`` is only a valid bound while the stiffness
  stays near that of the initial state (small strains, any rotation).  Large
  strain changes during a run are not re-checked; a blow-up raises.

Discrete energy balance: the work of the traction is accumulated as
``sum (f_n + f_{n+1}) / 2 . (x_{n+1} - x_n)``; ``E_kin + E_el - work`` is then
constant up to ``O(dt^2)``.  Linear momentum changes by exactly the
trapezoidal impulse of the (piecewise linear in time) traction because the
internal forces sum to zero.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from ffcontrol.verify.membrane_model import MembraneFE


class MembraneRun(NamedTuple):
    """Result of :func:`simulate_membrane` (unpacks as a 6-tuple).

    Attributes
    ----------
    t : ndarray (N_t,)
        The output times, ``t_nodes`` [s].
    X : ndarray (N_t, n1+1, n2+1, 2)
        Nodal positions [m].
    right : ndarray (N_t, n2+1, 2)
        Positions of the right edge [m].
    energy : ndarray (N_t,)
        Kinetic plus elastic energy [J].
    work : ndarray (N_t,)
        Work done by the traction since ``t_nodes[0]`` [J].
    info : dict
        Scheme, steps and diagnostics (see :func:`simulate_membrane`).
    """

    t: np.ndarray  # (N_t,) the t_nodes
    X: np.ndarray  # (N_t, n1+1, n2+1, 2) nodal positions
    right: np.ndarray  # (N_t, n2+1, 2) right-edge positions
    energy: np.ndarray  # (N_t,) kinetic + elastic
    work: np.ndarray  # (N_t,) work done by the traction since t_nodes[0]
    info: dict


def simulate_membrane(
    E, nu, rho, thickness, origin, size, n1, n2, t_nodes, traction_knots_s2, traction, steps, x0=None, cfl=0.8
):
    """Forward simulation of the membrane under a left-edge traction, from rest.

    Parameters
    ----------
    E, nu, rho, thickness : float
        Young's modulus, Poisson's ratio, density (per volume), thickness.
    origin, size : (2,)
        Reference rectangle ``origin + [0, size_1] x [0, size_2]``.
    n1, n2 : int
        Elements along ``s_1`` and ``s_2``.
    t_nodes : (N_t,)
        Strictly increasing times of the traction values (and of the output).
    traction_knots_s2 : (n_knots,)
        Absolute ``s_2`` coordinates of the traction knots; must cover the edge.
    traction : (N_t, n_knots, 2)
        Traction (force per unit reference edge length applied to the body),
        linear in time between ``t_nodes``, piecewise linear in ``s_2``.
    steps : int
        Minimum number of time steps over ``[t_nodes[0], t_nodes[-1]]``; more
        are taken if stability needs them.
    x0 : (n1+1, n2+1, 2) or (n_nodes, 2), optional
        Initial positions (at rest); default the reference nodes.
    cfl : float
        Step as a fraction of the stability limit ``2 / omega_max``.

    Returns
    -------
    MembraneRun
        ``(t, X, right, energy, work, info)``; ``info`` holds ``scheme``,
        ``mass``, ``dt`` (largest step), ``dt_min``, ``dt_stable`` (``2 /
        omega_max``), ``omega_max``, ``steps``, ``steps_requested``,
        ``stability_limited``, ``runtime_s``, ``velocities`` (N_t, n1+1, n2+1, 2),
        ``momentum`` (N_t, 2), ``elastic``/``kinetic`` (N_t,).

    Raises
    ------
    RuntimeError
        If the state becomes non-finite.
    """
    t0_wall = time.perf_counter()
    fe = MembraneFE(E, nu, rho, thickness, origin, size, n1, n2)
    t_nodes = np.asarray(t_nodes, float)
    if t_nodes.ndim != 1 or len(t_nodes) < 2 or np.any(np.diff(t_nodes) <= 0) or not np.all(np.isfinite(t_nodes)):
        raise ValueError("t_nodes must be finite, strictly increasing, at least two")
    traction = np.asarray(traction, float)
    knots = np.asarray(traction_knots_s2, float)
    if traction.shape != (len(t_nodes), len(knots), 2):
        raise ValueError(f"traction must have shape {(len(t_nodes), len(knots), 2)} (got {traction.shape})")
    if int(steps) < 1:
        raise ValueError(f"steps must be >= 1 (got {steps!r})")
    L = fe.edge_load_matrix(knots)
    G = np.einsum("jk,tkm->tjm", L, traction)  # left-edge nodal loads at t_nodes (N_t, n2+1, 2)

    X = fe.ref.reshape(-1, 2).copy() if x0 is None else fe._flat(x0).copy()
    V = np.zeros_like(X)
    minv = 1.0 / fe.mass[:, None]
    left = fe.left

    omega = fe.omega_max(X)
    T = t_nodes[-1] - t_nodes[0]
    dt_stable = 2.0 / omega if omega > 0 else np.inf
    dt_target = min(cfl * dt_stable, T / int(steps))
    n_sub = np.maximum(1, np.ceil(np.diff(t_nodes) / dt_target * (1 - 1e-12)).astype(int))

    n_t = len(t_nodes)
    X_out = np.empty((n_t,) + X.shape)
    V_out = np.empty_like(X_out)
    e_el, e_kin, work = np.empty(n_t), np.empty(n_t), np.zeros(n_t)
    X_out[0], V_out[0] = X, V
    e_el[0], e_kin[0] = fe.elastic_energy(X), fe.kinetic_energy(V)

    fext = np.zeros_like(X)
    fext[left] = G[0]
    acc = minv * (fext - fe.internal_force(X))
    W = 0.0
    with np.errstate(over="ignore", invalid="ignore"):  # a blow-up ends in the RuntimeError below
        for k in range(n_t - 1):
            m = int(n_sub[k])
            dt = (t_nodes[k + 1] - t_nodes[k]) / m
            for n in range(1, m + 1):
                V += 0.5 * dt * acc
                dX = dt * V
                X += dX
                lam = n / m
                f_new = (1 - lam) * G[k] + lam * G[k + 1]
                W += 0.5 * float(np.sum((fext[left] + f_new) * dX[left]))
                fext[left] = f_new
                acc = minv * (fext - fe.internal_force(X))
                V += 0.5 * dt * acc
                if not np.isfinite(X).all() or not np.isfinite(V).all():
                    t_bad = t_nodes[k] + n * dt
                    raise RuntimeError(
                        f"simulate_membrane: non-finite state at t = {t_bad:.6g} s "
                        f"(dt = {dt:.3g} s, stability limit 2/omega_max = {dt_stable:.3g} s)"
                    )
            X_out[k + 1], V_out[k + 1] = X, V
            e_el[k + 1], e_kin[k + 1], work[k + 1] = fe.elastic_energy(X), fe.kinetic_energy(V), W

    shape = (n_t, fe.n1 + 1, fe.n2 + 1, 2)
    X_out, V_out = X_out.reshape(shape), V_out.reshape(shape)
    dts = np.diff(t_nodes) / n_sub
    info = {
        "scheme": "explicit central differences (velocity Verlet), lumped mass",
        "mass": "lumped (row sums of the consistent Q4 mass)",
        "dt": float(dts.max()),
        "dt_min": float(dts.min()),
        "dt_stable": float(dt_stable),
        "omega_max": omega,
        "cfl": float(cfl),
        "steps": int(n_sub.sum()),
        "steps_requested": int(steps),
        "stability_limited": bool(cfl * dt_stable < T / int(steps)),
        "runtime_s": time.perf_counter() - t0_wall,
        "velocities": V_out,
        "momentum": np.einsum("a,tam->tm", fe.mass, V_out.reshape(n_t, -1, 2)),
        "elastic": e_el,
        "kinetic": e_kin,
    }
    return MembraneRun(t_nodes.copy(), X_out, X_out[:, -1].copy(), e_el + e_kin, work, info)
