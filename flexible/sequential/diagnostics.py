"""Why the sequential route fails: diagnostics of semi-discrete servo-constraint problems (thesis Ch. 3).

Discretise the bar in space first and the inverse problem becomes the
servo-constrained system (3.51)/(3.58)

    M q'' + K q = B_f^T f,      H q = gamma(t),

an index-``nu`` DAE for the unknowns ``q(t)`` and the actuation ``f(t)``.
Its properties depend on the discretisation, not on the physics:

* the **realisation class** of Tab. 3.1 from ``n = rank(H M^-1 B_f^T)``:
  orthogonal (``n = m``), mixed (``0 < n < m``) or tangential (``n = 0``);
* the **relative degree** ``r`` (Def. 3.14) of the input-output system
  ``f -> gamma``: the first Markov parameter ``C A^(r-1) b`` that does not
  vanish; the **differentiation index** of the DAE is ``nu = r + 1``
  (``2 p + 3`` for a lumped bar of ``p`` elements, Ex. 3.16);
* the **transmission zeros** (python-control, with slycot's ``ab08nd``):
  the poles of the internal dynamics ((3.89), Ex. 3.28); a zero with
  positive real part makes them unstable, and the DAE cannot be integrated
  forward in time (non-minimum phase);
* the **flat output** ((3.90)-(3.92)): the last row of the inverse of
  Kalman's controllability matrix, an output with relative degree equal to
  the state dimension, i.e. without internal dynamics.

Three discretisations of the linear bar (Ex. 2.5, Ex. 3.1) are built:
``lumped`` (diagonal mass matrix), ``consistent`` (linear Lagrange
elements), and ``trigonometric`` (the global basis of Rem. 3.27).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DISCRETISATIONS = ("lumped", "consistent", "trigonometric")


def _trig_basis(p, L):
    """The global basis of Rem. 3.27: values and slopes as functions of s.

    ``L_1 = 1``, ``L_2 = (1 - s/L)^2`` and, for ``j = 1 .. p - 2``,
    ``L_{j+2} = sin(j pi s / L) - (-1)^j j pi / L^2 (s^2 - s L)``; all but the
    first two vanish at both ends, so ``B_f = (1, 1, 0, ...)`` and
    ``H = (1, 0, ...)``.  (The thesis prints ``sin(j pi / L)``; the matrices
    of its Ex. 3.28/3.29 are those of ``sin(j pi s / L)``.)
    """

    def values(s):
        out = [np.ones_like(s), (1 - s / L) ** 2]
        for j in range(1, p - 1):
            out.append(np.sin(j * np.pi * s / L) - (-1) ** j * j * np.pi / L**2 * (s**2 - s * L))
        return np.stack(out[:p])

    def slopes(s):
        out = [np.zeros_like(s), -2 * (1 - s / L) / L]
        for j in range(1, p - 1):
            out.append(j * np.pi / L * np.cos(j * np.pi * s / L) - (-1) ** j * j * np.pi / L**2 * (2 * s - L))
        return np.stack(out[:p])

    return values, slopes


def bar_matrices(p, discretisation="lumped", EA=1.0, rhoA=1.0, L=1.0):
    """Semi-discrete linear bar, actuated at ``s = 0`` and servo-constrained at ``s = L``.

    Parameters
    ----------
    p : int
        Elements (``lumped``, ``consistent``) or basis functions
        (``trigonometric``, ``p >= 2``).
    discretisation : {"lumped", "consistent", "trigonometric"}
        Linear elements with lumped or consistent masses, or a sine basis.
    EA, rhoA, L : float
        Axial stiffness, mass per length, length.

    Returns
    -------
    M, K : ndarray (n, n)
        Mass and stiffness matrices (3.4).
    B : ndarray (1, n)
        ``B_f``: where the actuation acts (the node or the basis values at ``s = 0``).
    H : ndarray (1, n)
        Output: the displacement at ``s = L``.
    """
    if discretisation not in DISCRETISATIONS:
        raise ValueError(f"discretisation must be one of {', '.join(DISCRETISATIONS)} (got {discretisation!r})")
    if not (isinstance(p, (int, np.integer)) and p >= (2 if discretisation == "trigonometric" else 1)):
        raise ValueError(f"p must be an integer >= {2 if discretisation == 'trigonometric' else 1} (got {p!r})")
    if discretisation == "trigonometric":
        values, slopes = _trig_basis(p, L)
        x, w = np.polynomial.legendre.leggauss(64)
        s, w = 0.5 * L * (x + 1), 0.5 * L * w
        V, D = values(s), slopes(s)
        M = rhoA * (V * w) @ V.T
        K = EA * (D * w) @ D.T
        B = values(np.array([0.0])).T
        H = values(np.array([L])).T
        return M, K, np.round(B, 14), np.round(H, 14)
    n, h = p + 1, L / p
    K = np.zeros((n, n))
    M = np.zeros((n, n))
    for e in range(p):
        K[e : e + 2, e : e + 2] += EA / h * np.array([[1.0, -1.0], [-1.0, 1.0]])
        if discretisation == "consistent":
            M[e : e + 2, e : e + 2] += rhoA * h / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
        else:
            M[e : e + 2, e : e + 2] += rhoA * h / 2 * np.eye(2)
    B = np.zeros((1, n))
    B[0, 0] = 1.0
    H = np.zeros((1, n))
    H[0, -1] = 1.0
    return M, K, B, H


def state_space(M, K, B, H):
    """First-order form (3.90): ``x = (q, q')``, ``x' = A x + b f``, ``gamma = c x``.

    Parameters
    ----------
    M, K : ndarray (n, n)
        Mass and stiffness matrices.
    B : ndarray (m, n)
        Actuation matrix ``B_f``.
    H : ndarray (m, n)
        Servo constraint matrix.

    Returns
    -------
    A : ndarray (2 n, 2 n)
    b : ndarray (2 n, m)
    c : ndarray (m, 2 n)
    """
    n = len(M)
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, np.zeros((n, n))]])
    b = np.vstack([np.zeros((n, B.shape[0])), Mi @ B.T])
    c = np.hstack([H, np.zeros((H.shape[0], n))])
    return A, b, c


@dataclass
class Diagnosis:
    """What a semi-discrete servo-constraint problem is like (see the module docstring).

    Attributes
    ----------
    P : ndarray
        ``H M^-1 B_f^T``.
    rank : int
        ``n`` of Tab. 3.1.
    realisation : str
        ``orthogonal``, ``mixed`` or ``tangential``.
    relative_degree : int or None
        ``None`` if the output never sees the input.
    index : int or None
        Differentiation index ``r + 1`` of the servo-constrained DAE.
    zeros : ndarray
        Transmission zeros (the poles of the internal dynamics).
    internal_dynamics : str
        ``none`` (flat), ``stable``, ``marginal`` or ``unstable``.
    flat_output : ndarray or None
        Row vector ``c_F`` over the state ``(q, q')`` with ``y_F = c_F x`` flat
        (relative degree ``2 n``), normalised to unit largest entry.
    controllable : bool or None
        ``None`` when Kalman's matrix is too ill-conditioned (condition number
        above 1e12, e.g. the lumped bar from about 6 elements) to decide.
    kalman_condition : float or None
        Condition number of Kalman's controllability matrix (single input only).
    """

    P: np.ndarray
    rank: int
    realisation: str
    relative_degree: int | None
    index: int | None
    zeros: np.ndarray
    internal_dynamics: str
    flat_output: np.ndarray | None
    controllable: bool | None
    kalman_condition: float | None = None

    def summary(self):
        """The diagnosis as plain JSON-ready values (zeros as complex numbers)."""
        z = self.zeros
        return {
            "norm_P": float(np.linalg.norm(self.P)),
            "rank": self.rank,
            "realisation": self.realisation,
            "relative_degree": self.relative_degree,
            "index": self.index,
            "zeros": [complex(v) for v in z],
            "max_real_zero": float(np.max(z.real)) if len(z) else None,
            "internal_dynamics": self.internal_dynamics,
            "controllable": self.controllable,
            "kalman_condition": self.kalman_condition,
            "flat_output": None if self.flat_output is None else self.flat_output.tolist(),
        }


def diagnose(M, K, B, H, tol=1e-9):
    """Realisation class, relative degree, index, zeros and flat output of ``M q'' + K q = B^T f, H q = gamma``.

    Parameters
    ----------
    M, K : ndarray (n, n)
        Mass and stiffness matrices.
    B : ndarray (m, n)
        Actuation matrix ``B_f``.
    H : ndarray (m, n)
        Servo constraint matrix.
    tol : float
        Relative tolerance of the rank and of vanishing Markov parameters.

    Returns
    -------
    Diagnosis

    Notes
    -----
    The relative degree is read from the Markov parameters ``c A^k b``
    (Def. 3.14 for linear systems); zeros come from python-control's
    ``StateSpace.zeros`` (slycot's ``ab08nd`` when installed).  Zeros are
    classified with the tolerance ``1e-7`` times the largest pole magnitude,
    since a conservative system has zeros in pairs ``+-z``.
    """
    import control as ct

    M, K, B, H = (np.atleast_2d(np.asarray(a, float)) for a in (M, K, B, H))
    m = B.shape[0]
    P = H @ np.linalg.solve(M, B.T)
    scale = np.linalg.norm(H) * np.linalg.norm(B) / np.linalg.norm(M, 2)
    sv = np.linalg.svd(P, compute_uv=False)
    rank = int(np.sum(sv > tol * max(scale, 1e-300)))
    realisation = "orthogonal" if rank == m else ("tangential" if rank == 0 else "mixed")
    A, b, c = state_space(M, K, B, H)
    N = len(A)
    r = None
    Ak_b = b.copy()
    for k in range(1, N + 1):
        # a Markov parameter c A^(k-1) b vanishes when the output does not see the vector it projects
        markov = c @ Ak_b
        if np.linalg.norm(markov) > tol * np.linalg.norm(c) * np.linalg.norm(Ak_b):
            r = k
            break
        Ak_b = A @ Ak_b
    sys = ct.ss(A, b, c, np.zeros((m, m)))
    zeros = np.asarray(sys.zeros(), complex)
    poles = np.asarray(sys.poles(), complex)
    ztol = 1e-7 * max(1.0, np.max(np.abs(poles)))
    if len(zeros) == 0:
        internal = "none"
    elif np.max(zeros.real) > ztol:
        internal = "unstable"
    elif np.max(zeros.real) > -ztol:
        internal = "marginal"
    else:
        internal = "stable"
    flat, controllable, cond = None, None, None
    if m == 1:
        ctrb = np.column_stack([np.linalg.matrix_power(A, k) @ b[:, 0] for k in range(N)])
        cond = float(np.linalg.cond(ctrb))
        # Kalman's matrix grows like |A|^N: beyond about 1e12 its rank and inverse are round-off
        if cond < 1e12:
            controllable = bool(np.linalg.matrix_rank(ctrb, tol=1e-10 * np.linalg.norm(ctrb)) == N)
            if controllable:
                row = np.linalg.inv(ctrb)[-1]  # last row of T, (3.91)
                flat = row / np.max(np.abs(row))
    return Diagnosis(
        P=P,
        rank=rank,
        realisation=realisation,
        relative_degree=r,
        index=None if r is None else r + 1,
        zeros=zeros,
        internal_dynamics=internal,
        flat_output=flat,
        controllable=controllable,
        kalman_condition=cond,
    )


def diagnose_bar(p, discretisation="lumped", EA=1.0, rhoA=1.0, L=1.0):
    """:func:`diagnose` of :func:`bar_matrices`.

    Parameters
    ----------
    p : int
        Elements or basis functions.
    discretisation : {"lumped", "consistent", "trigonometric"}
        As :func:`bar_matrices`.
    EA, rhoA, L : float
        Axial stiffness, mass per length, length.

    Returns
    -------
    Diagnosis
    """
    return diagnose(*bar_matrices(p, discretisation, EA, rhoA, L))
