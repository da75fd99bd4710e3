"""The plan's arrays as the animation pages read them: checked for shape and finiteness, and
resampled at the frames."""

from __future__ import annotations

import math

import numpy as np


def plan_end_mass(plan):
    """The plan's ``end_mass`` (0 if it has none) as a finite, non-negative number [kg].

    Parameters
    ----------
    plan : object
        The plan.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If it is not a number, not finite or negative.
    """
    try:
        end_mass = float(getattr(plan, "end_mass", 0.0))
    except (TypeError, ValueError):
        raise ValueError("plan.end_mass must be a number") from None
    if not (math.isfinite(end_mass) and end_mass >= 0.0):
        raise ValueError(f"plan.end_mass must be finite and >= 0, got {end_mass}")
    return end_mass


def plan_array(plan, name, ndim):
    """Attribute ``name`` of the plan as a finite float array of ``ndim`` dimensions.

    Parameters
    ----------
    plan : object
        The plan.
    name : str
        Name of the attribute.
    ndim : int
        Number of dimensions it must have.

    Returns
    -------
    ndarray
        The attribute as floats.

    Raises
    ------
    ValueError
        If the plan has no such attribute, or it is not numeric, has another
        number of dimensions or holds non-finite values.
    """
    try:
        value = getattr(plan, name)
    except AttributeError:
        raise ValueError(f"plan has no attribute {name!r}") from None
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"plan.{name} is not a numeric array: {exc}") from None
    if a.ndim != ndim:
        raise ValueError(f"plan.{name} must have {ndim} dimensions, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"plan.{name} contains non-finite values")
    return a


def plan_times(plan):
    """``plan.t``, checked: at least two nodes, strictly increasing.

    Parameters
    ----------
    plan : object
        The plan.

    Returns
    -------
    ndarray (n_t + 1,)
        The time nodes.

    Raises
    ------
    ValueError
        As :func:`plan_array`, or if there are fewer than two nodes or they
        do not increase.
    """
    t = plan_array(plan, "t", 1)
    if t.size < 2:
        raise ValueError(f"plan.t needs at least two time nodes, got {t.size}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("plan.t must be strictly increasing")
    return t


def resample(t, values, times):
    """Linear interpolation in time of an array whose first axis is time.

    Parameters
    ----------
    t : ndarray (n,)
        Strictly increasing times of the rows of ``values``.
    values : ndarray (n, ...)
        The values.
    times : ndarray (m,)
        Times to interpolate at, within ``t[0], t[-1]``.

    Returns
    -------
    ndarray (m, ...)
        The values at ``times``.
    """
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, t.size - 2)
    w = ((times - t[i]) / (t[i + 1] - t[i])).reshape((-1,) + (1,) * (values.ndim - 1))
    return (1.0 - w) * values[i] + w * values[i + 1]


def stats_entry(plan, name, default):
    """Entry ``name`` of a plan's statistics as a tuple, ``default`` if it has none.

    Parameters
    ----------
    plan : object
        A plan; its ``stats`` a typed record or (a duck-typed plan's) a dict.
    name : str
        The entry, e.g. ``"servo"``.
    default : sequence
        What a plan without the entry stands for.

    Returns
    -------
    tuple
    """
    stats = getattr(plan, "stats", None)
    value = stats.get(name) if isinstance(stats, dict) else getattr(stats, name, None)
    return tuple(default if value is None else value)


def kind_fields(name):
    """The nodal fields a continuum kind implies for a plan that names its kind but not its fields.

    Parameters
    ----------
    name : str
        The plan's kind.

    Returns
    -------
    tuple of str or None
        The kind's ``nodal_fields``; None if no continuum kind is registered under ``name``.
    """
    from ffcontrol import kinds

    if not isinstance(name, str) or name not in kinds.names():
        return None
    return getattr(kinds.get(name), "nodal_fields", None)
