"""The fastest admissible maneuver: the shortest motion duration whose plan keeps every limit.

The start ``t0``, the path's shape and its time profile stay; the end ``tf = t0 + D`` moves, and the
time window moves with it so that the causal pre- and post-actuation keep their length
(``time.start`` stays, ``time.end = tf + (time.end - tf)`` of the scene), meshed with the scene's
time step.  A duration is admissible when the plan succeeds and every limit of ``[limits]`` holds
(:mod:`ffcontrol.limits`); a plan refused as posed (a window shorter than the causality bound, a
slack rope) is not admissible, and its reason is the binding one.  Nor is a maneuver shorter than
:data:`MIN_MOTION_ELEMENTS` time steps: its peaks would be those of the mesh, not of the motion, so
the time mesh binds there (``time.elements`` refines it).

:func:`fastest` brackets the shortest admissible duration by steps of a factor from the scene's
duration, then bisects the bracket until its width is at most ``rtol`` of the admissible end.
Shortening a maneuver raises the accelerations and with them every force, so admissibility is
taken to be monotone in the duration; the search returns the admissible end of a bracket whose
other end it has planned and found inadmissible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ffcontrol.errors import InputError, PlanError, TransportError

#: a maneuver shorter than this many time steps of the scene is not resolved by its time mesh
MIN_MOTION_ELEMENTS = 10
#: a maneuver this many times slower than the scene's that still violates a limit ends the search
MAX_SLOWDOWN = 20.0


@dataclass
class Trial:
    """One planned duration.

    Attributes
    ----------
    duration : float
        ``tf - t0`` [s].
    admissible : bool
    reason : str
        For an inadmissible one: the violated limit's key, or why it could not be planned.
    message : str
        The one-line explanation.
    plan : Plan or None
        The plan, if it was made.
    """

    duration: float
    admissible: bool
    reason: str = ""
    message: str = ""
    plan: object = None


@dataclass
class Fastest:
    """The result of :func:`fastest`.

    Attributes
    ----------
    duration : float
        The shortest admissible duration found [s].
    plan : Plan
        Its plan.
    binding : str
        What makes the next shorter duration inadmissible: a limit key (``"limits.force_max"``) or
        ``"plan refused: "`` and why (a causality bound, a slack rope).
    trials : list of Trial
        Every duration planned, in order.
    """

    duration: float
    plan: object
    binding: str
    trials: list = field(default_factory=list)

    def summary(self):
        """The ``"fastest"`` part of ``summary.json``."""
        return {
            "duration_s": self.duration,
            "binding": self.binding,
            "plans": len(self.trials),
            "trials": [{"duration_s": t.duration, "admissible": t.admissible, "reason": t.reason} for t in self.trials],
        }


def time_step(scene):
    """The scene's time step, which every trial keeps.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene

    Returns
    -------
    float
        ``(time.end - time.start) / time.elements`` [s].
    """
    return (scene["time.end"] - scene["time.start"]) / scene["time.elements"]


def window_overrides(scene, kind, duration):
    """The ``--set`` items that give ``scene`` the motion duration ``duration``.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
    kind : ffcontrol.kinds.Kind
        Names the keys of the motion's start and end (:attr:`~ffcontrol.kinds.Kind.motion_keys`).
    duration : float
        ``tf - t0`` [s].

    Returns
    -------
    list of str
    """
    t0_key, tf_key = kind.motion_keys
    t0, tf = scene[t0_key], scene[tf_key]
    start, end = scene["time.start"], scene["time.end"]
    h = time_step(scene)
    new_end = t0 + duration + (end - tf)
    elements = max(1, math.ceil((new_end - start) / h - 1e-9))
    return [f"{tf_key}={t0 + duration!r}", f"time.end={new_end!r}", f"time.elements={elements}"]


def fastest(plan_at, scene, kind, rtol=0.01, factor=1.5, max_plans=60, log=None):
    """The shortest motion duration at which every limit holds.

    Parameters
    ----------
    plan_at : callable
        ``plan_at(overrides) -> Plan`` with the scene's limits judged (``plan.limits``), raising
        :class:`~ffcontrol.errors.PlanError` for a plan that cannot be made.
    scene : ffcontrol.scene.Scene
        The scene as given: its duration starts the search.
    kind : ffcontrol.kinds.Kind
    rtol : float, optional
        Width of the final bracket relative to its admissible end.
    factor : float, optional
        Step of the bracketing search.
    max_plans : int, optional
        Plans before giving up.
    log : callable, optional
        Receives one line per plan.

    Returns
    -------
    Fastest

    Raises
    ------
    ffcontrol.errors.InputError
        The scene sets no limit.
    ffcontrol.errors.PlanError
        The scene cannot be planned at its own duration; no admissible duration up to
        :data:`MAX_SLOWDOWN` times the scene's, or a slower one cannot be planned; no bracket within
        ``max_plans`` plans.
    """
    from ffcontrol.limits import limits_of

    if not limits_of(scene):
        raise InputError("fastest: the scene sets no limit; add a [limits] table (docs/usage.md)")
    t0_key, tf_key = kind.motion_keys
    trials = []

    h = time_step(scene)

    def trial(duration):
        if len(trials) >= max_plans:
            raise PlanError(f"fastest: no bracket of the shortest admissible duration within {max_plans} plans")
        try:
            if duration < MIN_MOTION_ELEMENTS * h:
                raise PlanError(
                    f"time mesh: the maneuver would span fewer than {MIN_MOTION_ELEMENTS} time steps of {h:.4g} s "
                    "(refine time.elements)"
                )
            plan = plan_at(window_overrides(scene, kind, duration))
        except (PlanError, TransportError) as exc:
            t = Trial(duration, False, "plan", str(exc))
        else:
            report = plan.limits
            if report.passed:
                t = Trial(duration, True, "", f"holds; {report.binding()} used most", plan)
            else:
                worst = max((u for u in report.usages if not u.passed), key=lambda u: u.utilisation)
                t = Trial(duration, False, worst.measure.key, report.violation())
        trials.append(t)
        if log is not None:
            log(f"  duration {duration:.4g} s: {'admissible' if t.admissible else 'inadmissible'} ({t.message})")
        return t

    first = trial(scene[tf_key] - scene[t0_key])
    if first.reason == "plan":  # a limit can be met by slowing down; a scene that cannot be planned cannot
        raise PlanError(f"fastest: the scene cannot be planned at its own duration: {first.message}")
    good = bad = None
    if first.admissible:
        good = first
        while bad is None:
            t = trial(good.duration / factor)
            if t.admissible:
                good = t
            else:
                bad = t
    else:
        bad = first
        while good is None:
            if bad.duration * factor > MAX_SLOWDOWN * first.duration:
                raise PlanError(
                    f"fastest: no admissible duration up to {MAX_SLOWDOWN:g} times the scene's ({bad.message})"
                )
            t = trial(bad.duration * factor)
            if t.reason == "plan":
                raise PlanError(f"fastest: a slower maneuver cannot be planned: {t.message}")
            if t.admissible:
                good = t
            else:
                bad = t
    while good.duration - bad.duration > rtol * good.duration:
        t = trial(0.5 * (good.duration + bad.duration))
        if t.admissible:
            good = t
        else:
            bad = t
    binding = bad.reason if bad.reason != "plan" else f"plan refused: {bad.message}"
    return Fastest(good.duration, good.plan, binding, trials)
