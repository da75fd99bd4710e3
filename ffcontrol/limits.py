"""Actuator and rope limits: how close a plan comes to each limit of the scene's ``[limits]`` table.

A kind says what its limits bound (:meth:`ffcontrol.kinds.Kind.limit_measures`): for each limit key,
one or more :class:`Measure` — the applied force of each rope, the tension of each rope over its
elements, the torque of each joint.  :func:`judge` finds each measure's peak (or least value), its
time and place, and the utilisation: the peak over the limit for an upper limit, the limit over the
least value for a lower one, so that a utilisation above 1 is a violated limit either way.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ffcontrol.errors import PlanError


class LimitError(PlanError):
    """A plan exceeds a limit of the scene: the message names the limit, the peak, where and when."""


@dataclass(frozen=True)
class Measure:
    """One quantity that a limit bounds, at the plan's time nodes.

    Attributes
    ----------
    key : str
        The limit (``"limits.force_max"``).
    what : str
        What it is, for messages (``"the applied force of rope1"``).
    unit : str
    t : ndarray (n_t + 1,)
        Time nodes [s].
    values : ndarray (n_t + 1,) or (n_t + 1, k)
        The quantity; ``k`` places (elements of a rope) in the second axis.
    places : ndarray (k,), optional
        Where each column is (arc length [m]), None for a single column.
    component : int, optional
        For a limit with one value per component (the arm's three joints), the entry that applies.
    lower : bool
        A lower limit (the least value counts); else an upper one (the largest counts).
    """

    key: str
    what: str
    unit: str
    t: np.ndarray
    values: np.ndarray
    places: np.ndarray | None = None
    component: int | None = None
    lower: bool = False


@dataclass
class Usage:
    """How one measure meets its limit.

    Attributes
    ----------
    measure : Measure
    limit : float
    extreme : float
        The largest value (upper limit) or the least (lower limit).
    t : float
        When it occurs [s].
    place : float or None
        Where it occurs (arc length [m]), for measures over places.
    utilisation : float
        ``extreme / limit`` (upper) or ``limit / extreme`` (lower; infinite when the extreme is not
        positive and the limit is): above 1 the limit is violated.
    passed : bool
    """

    measure: Measure
    limit: float
    extreme: float
    t: float
    place: float | None
    utilisation: float
    passed: bool

    def where(self):
        """``"at t = 1.2 s"`` or ``"at s = 3.4 m, t = 1.2 s"``."""
        at = f"t = {self.t:.4g} s"
        return f"at s = {self.place:.4g} m, {at}" if self.place is not None else f"at {at}"

    def line(self):
        """One line for the console: the limit, its use, the extreme, where and when."""
        m = self.measure
        word = "least" if m.lower else "peak"
        share = "inf" if not np.isfinite(self.utilisation) else f"{100 * self.utilisation:.1f} %"
        return (
            f"{m.key.split('.', 1)[1]} {share}: {m.what}, {word} {self.extreme:.4g} {m.unit} {self.where()} "
            f"(limit {self.limit:.4g} {m.unit}){'' if self.passed else ' VIOLATED'}"
        )

    def violation(self):
        """The one-line reason of a violated limit."""
        m = self.measure
        verb = "falls to" if m.lower else "reaches"
        side = "below" if m.lower else "above"
        return f"{m.key}: {m.what} {verb} {self.extreme:.4g} {m.unit} {self.where()}, {side} the limit of {self.limit:.4g} {m.unit}"

    def to_dict(self):
        """Its entry in ``summary.json``: what, the limit, the peak or least value, when, where, the verdict."""
        out = {
            "what": self.measure.what,
            "limit": self.limit,
            "least" if self.measure.lower else "peak": self.extreme,
            "t": self.t,
            "utilisation": self.utilisation if np.isfinite(self.utilisation) else None,
            "passed": self.passed,
        }
        if self.place is not None:
            out["s"] = self.place
        return out


@dataclass
class LimitReport:
    """Every limit of a scene against a plan.

    Attributes
    ----------
    usages : list of Usage
        One per measure, in the order of the limits.
    """

    usages: list = field(default_factory=list)

    @property
    def passed(self):
        """True if no limit is violated."""
        return all(u.passed for u in self.usages)

    def worst(self, key):
        """The usage of a limit closest to (or furthest beyond) it.

        Parameters
        ----------
        key : str
            The limit (``"limits.force_max"``).

        Returns
        -------
        Usage
        """
        return max((u for u in self.usages if u.measure.key == key), key=lambda u: u.utilisation)

    def keys(self):
        """The limit keys judged, in order."""
        return list(dict.fromkeys(u.measure.key for u in self.usages))

    def binding(self):
        """The limit key with the highest utilisation, or None without limits."""
        if not self.usages:
            return None
        return max(self.usages, key=lambda u: u.utilisation).measure.key

    def lines(self):
        """Console lines: the worst use of every limit."""
        return ["  limits: " + ("all held" if self.passed else "VIOLATED")] + [
            "    " + self.worst(k).line() for k in self.keys()
        ]

    def violation(self):
        """The one-line reason of the worst violated limit (and how many more are violated)."""
        bad = sorted((u for u in self.usages if not u.passed), key=lambda u: -u.utilisation)
        if not bad:
            return None
        more = len({u.measure.key for u in bad[1:]} - {bad[0].measure.key})
        return bad[0].violation() + (f" (and {more} more limit{'s' if more > 1 else ''} violated)" if more else "")

    def summary(self):
        """The ``"limits"`` part of ``summary.json``."""
        out = {"passed": self.passed, "binding": self.binding()}
        for k in self.keys():
            worst = self.worst(k)
            out[k] = {**worst.to_dict(), "each": [u.to_dict() for u in self.usages if u.measure.key == k]}
        return out


def limits_of(scene):
    """The limits a scene sets.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene

    Returns
    -------
    dict
        ``{key: value}`` for every ``limits.*`` key with a value.
    """
    return {k: v for k, v in scene.items() if k.startswith("limits.") and v is not None}


def usage(measure, limit):
    """How ``measure`` meets ``limit`` (a number; for a per-component limit its entry).

    Parameters
    ----------
    measure : Measure
    limit : float or list of float

    Returns
    -------
    Usage
    """
    if isinstance(limit, (list, tuple)):
        limit = limit[measure.component or 0] if len(limit) > 1 else limit[0]
    limit = float(limit)
    v = np.asarray(measure.values, dtype=float)
    flat = v.reshape(len(measure.t), -1)
    index = np.argmin(flat) if measure.lower else np.argmax(flat)
    i, j = np.unravel_index(index, flat.shape)
    extreme = float(flat[i, j])
    if measure.lower:
        passed = extreme >= limit
        ratio = 0.0 if limit == 0 and extreme >= 0 else (limit / extreme if extreme > 0 else np.inf)
    else:
        passed = extreme <= limit
        ratio = extreme / limit
    place = None if measure.places is None else float(np.asarray(measure.places)[j])
    return Usage(measure, limit, extreme, float(measure.t[i]), place, float(ratio), bool(passed))


def judge(kind, plan, scene):
    """Every limit of the scene against the plan, or None if the scene sets none.

    Parameters
    ----------
    kind : ffcontrol.kinds.Kind
        The plan's kind, which says what each limit bounds.
    plan : Plan
    scene : ffcontrol.scene.Scene

    Returns
    -------
    LimitReport or None
    """
    limits = limits_of(scene)
    if not limits:
        return None
    measures = kind.limit_measures(plan)
    report = LimitReport([usage(m, limits[m.key]) for m in measures if m.key in limits])
    return report


def rope_measures(rope, label=None):
    """The limit measures of one rope plan: its applied force, its tension over its elements and its
    carrier's speed and acceleration.

    Parameters
    ----------
    rope : ffcontrol.planner.ContinuumPlan
        A rope (its ``problem.model`` gives the tension of a stretch).
    label : str, optional
        Its name in messages (default the plan's name).

    Returns
    -------
    list of Measure
    """
    from ffcontrol.carrier import Carrier

    name = label or rope.name
    tension = rope.problem.model.tension(rope.stretch)
    middle = 0.5 * (rope.s[1:] + rope.s[:-1])
    force = np.linalg.norm(rope.u, axis=1)
    # the carrier's path is the top's, whatever its mass
    carrier = rope.carrier if rope.carrier is not None else Carrier.of(rope, 0.0, np.zeros(rope.u.shape[1]))
    return [
        Measure("limits.force_max", f"the applied force of {name}", "N", rope.t, force),
        Measure("limits.tension_min", f"the tension of {name}", "N", rope.t, tension, middle, lower=True),
        Measure("limits.tension_max", f"the tension of {name}", "N", rope.t, tension, middle),
        *carrier_measures(carrier, name),
    ]


def carrier_measures(carrier, name):
    """The limit measures of a rope's carrier: the magnitudes of its speed and acceleration.

    Parameters
    ----------
    carrier : ffcontrol.carrier.Carrier
    name : str
        The rope's name, for messages.

    Returns
    -------
    list of Measure
    """
    speed, accel = np.linalg.norm(carrier.v, axis=1), np.linalg.norm(carrier.a, axis=1)
    return [
        Measure("limits.carrier_speed_max", f"the speed of {name}'s carrier", "m/s", carrier.t, speed),
        Measure("limits.carrier_accel_max", f"the acceleration of {name}'s carrier", "m/s^2", carrier.t, accel),
    ]


def end_load_measures(plan, forces):
    """The limit measures of a beam's actuated end: the magnitudes of its force and of its moment.

    Parameters
    ----------
    plan : Plan
        Its ``u`` holds the force components first, then the moment's.
    forces : int
        How many of the columns of ``u`` are force components (2 in the plane, 3 in space).

    Returns
    -------
    list of Measure
    """
    name = plan.name
    return [
        Measure(
            "limits.force_max", f"the force applied to {name}", "N", plan.t, np.linalg.norm(plan.u[:, :forces], axis=1)
        ),
        Measure(
            "limits.moment_max",
            f"the moment applied to {name}",
            "N m",
            plan.t,
            np.linalg.norm(plan.u[:, forces:], axis=1),
        ),
    ]
