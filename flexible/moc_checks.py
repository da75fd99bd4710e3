"""Refusals of the method of characteristics: its error, a slack string and an inverted bar.

With the contact force as the unknown a slack or compressed string shows
as the force turning against the direction ``x_s`` had; a bar is refused
where its stretch is not positive (see :mod:`flexible.characteristics`).
"""

from __future__ import annotations

import numpy as np


class CharacteristicsError(ValueError):
    """The MOC cannot solve the problem as posed (slack string, Newton failure)."""


def _directions(model, n, acc, fallback=None):
    """Unit direction of ``x_s`` from the contact force; where it vanishes, the end limit or ``fallback``."""
    if model.n_fields == 1:
        return np.ones_like(n)
    N = np.linalg.norm(n, axis=-1)
    small = N <= 1e-14 * max(np.max(N), 1e-300)
    with np.errstate(invalid="ignore", divide="ignore"):
        e = n / N[:, None]
    if np.any(small):
        if acc is not None:
            limit = model.gravity[None, :] - acc
            e[small] = (limit / np.linalg.norm(limit, axis=1)[:, None])[small]
        elif fallback is not None:
            e[small] = fallback[small]
    return e


def _slack_error(model, s_k, t_j, signed):
    """One-line refusal; ``signed`` is the tension along the previous direction of ``x_s`` (<= 0)."""
    stretch = float(model.stretch_for_tension(signed)) if np.isfinite(signed) else 1.0
    return CharacteristicsError(
        f"characteristics: the string goes slack at s = {s_k:.4g} m, t = {t_j:.4g} s (stretch {stretch:.4g} <= 1; "
        f"a string carries tension only, the problem is no longer hyperbolic, Ex. 4.2)"
    )


def _check_slack(model, s_k, t, n_line, tangent=None):
    """Refuse a line whose tension reverses against the known line or between time nodes.

    In ``z = (v, n)`` the tension is ``|n| >= 0`` by construction, and
    ``p = V(|n|) n / |n|`` always has a stretch ``>= 1``; a slack or
    compressed string shows instead as ``n`` turning against the direction
    ``x_s`` had one space step (``tangent``, the known line) or one time step
    before: the signed tension has gone through zero.
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        N = np.linalg.norm(n_line, axis=1)
        before = n_line[:-1] / N[:-1, None]
        along_time = np.concatenate([[np.inf], np.einsum("ja,ja->j", n_line[1:], before)])
        along_time[1:][~(N[:-1] > 0)] = 0.0  # no direction a time step before: slack there already
        along_space = np.full(len(N), np.inf) if tangent is None else np.einsum("ja,ja->j", n_line, tangent)
    signed = np.minimum(along_time, along_space)
    bad = ~(signed > 0) | ~(N > 0)
    if np.any(bad):
        j = int(np.argmax(bad))
        raise _slack_error(model, s_k, t[j], min(signed[j], 0.0))


def _check_inversion(model, s_k, t, n_line):
    """A bar (``d = 1``) is hyperbolic for every stretch ``> 0`` only."""
    v = model.stretch_for_tension(n_line[:, 0])
    if np.any(~(v > 0)):
        j = int(np.argmax(~(v > 0)))
        raise CharacteristicsError(
            f"characteristics: the bar is inverted at s = {s_k:.4g} m, t = {t[j]:.4g} s (stretch {v[j]:.4g} <= 0)"
        )
