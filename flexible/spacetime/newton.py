"""Newton's method with the exact tangent, as a free function."""

from __future__ import annotations

import time

import numpy as np


class NewtonError(RuntimeError):
    """Newton's method did not reach the tolerance.

    ``z`` holds the last iterate (or ``None``), so that a caller can say why:
    a rope that goes slack makes the problem non-hyperbolic and Newton stalls.

    Parameters
    ----------
    message : str
        What failed.
    z : ndarray, optional
        The last iterate.
    """

    def __init__(self, message, z=None):
        super().__init__(message)
        self.z = z


class SingularBlockError(RuntimeError):
    """A diagonal block of the block forward substitution could not be factorised."""


def newton(jacobian, residual, z0, linear_solver, tol=1e-10, max_iterations=25, backtrack=8, atol=0.0, scale=None):
    """Solve ``R(z) = 0`` by Newton's method with backtracking.

    Parameters
    ----------
    jacobian : callable
        ``jacobian(z) -> (J, R)``: tangent and residual at ``z``.
    residual : callable
        ``residual(z) -> R`` (used by the line search only).
    z0 : ndarray
        Starting guess.
    linear_solver : object
        Has ``factor(J)`` (returning an object with ``solve(rhs)``).
    tol : float
        Stop when ``||R||_inf <= tol * ||R(z0)||_inf`` (relative residual).
    max_iterations : int
        Newton steps before giving up.
    backtrack : int
        Maximal halvings of a step that does not decrease ``||R||``.
    atol : float
        Also stop when ``||R||_inf <= atol``: a starting guess that is
        already a solution has a residual at round-off level, which no
        step can reduce by ``tol``.
    scale : float, optional
        Reference of the relative residual; default ``||R(z0)||_inf``.  A
        caller that improves its starting guess passes the residual of a
        fixed reference guess, so that a better start does not tighten the
        tolerance.

    Returns
    -------
    z : ndarray
    info : dict
        ``iterations``, ``residual`` (relative), ``residual_abs``,
        ``history`` (relative residual per iteration), ``time_s``.

    Raises
    ------
    NewtonError
        If the tolerance is not met, or a residual is not finite.
    """
    t_start = time.perf_counter()
    z = np.array(z0, float)
    J, R = jacobian(z)
    r0 = np.max(np.abs(R))
    if not np.isfinite(r0):
        raise NewtonError("the residual at the starting guess is not finite")
    if scale is None:
        scale = r0
    scale = scale if scale > 0 else 1.0
    history = [r0 / scale]
    rel = history[-1]
    it = 0

    def done(rel):
        return rel <= tol or rel * scale <= atol

    while not done(rel):
        if it >= max_iterations:
            raise NewtonError(
                f"Newton did not converge: relative residual {rel:.3e} after {it} iterations (tolerance {tol:.1e})", z
            )
        it += 1
        dz = linear_solver.factor(J).solve(-R)
        if not np.all(np.isfinite(dz)):
            raise NewtonError(f"Newton step {it} is not finite (singular tangent)")
        norm_old = np.max(np.abs(R))
        step = 1.0
        for _ in range(backtrack + 1):
            R_new = residual(z + step * dz)
            norm_new = np.max(np.abs(R_new))
            if np.isfinite(norm_new) and (norm_new < norm_old or done(norm_new / scale)):
                break
            step *= 0.5
        else:
            raise NewtonError(
                f"Newton step {it} found no decrease of the residual (relative residual {norm_old / scale:.3e})", z
            )
        z = z + step * dz
        rel = norm_new / scale
        history.append(rel)
        # the last residual suffices once converged; otherwise the next tangent is needed
        if not done(rel):
            J, R = jacobian(z)
        else:
            R = R_new
    return z, {
        "iterations": it,
        "residual": float(rel),
        "residual_abs": float(np.max(np.abs(R))),
        "history": [float(h) for h in history],
        "time_s": time.perf_counter() - t_start,
    }
