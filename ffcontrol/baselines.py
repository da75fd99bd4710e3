"""The sequential baselines (docs/why_spacetime.md): shared by ``ffcontrol baseline``,
``ffcontrol bench --methods all`` and the tests.

Two kinds of rope scene have them: the linear bar (``d = 1``, ``rope.law =
'linear'``), measured against the analytic actuation (2.22), and the
geometrically exact string (any other rope scene), measured against the
space-time plan on the same mesh, for there is no analytic solution.
"""

from __future__ import annotations

import numpy as np

from ffcontrol.planner import prepare
from ffcontrol.errors import SceneError
from flexible.analytic import bar_actuation


def bar_problem(scene):
    """What the baselines need of a linear bar scene.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        A rope scene with d = 1 and ``rope.law = "linear"``.

    Returns
    -------
    model : flexible.models.string.String
    times : ndarray
        The scene's time nodes.
    displacement : callable
        ``displacement(times) -> (u, u', u'')`` of ``s = L`` from its rest position (exact, by AD).
    exact : ndarray
        The applied actuation of the analytic solution (2.22) at ``times``.

    Raises
    ------
    SceneError
        The scene is not a linear bar.
    """
    if not _is_rope(scene) or scene.dim != 1 or scene["rope.law"] != "linear":
        raise SceneError(
            "scene.kind: the baselines solve the linear bar (a rope scene with d = 1 and "
            "rope.law = 'linear', like examples/ex4_23_bar.toml)"
        )
    prep = prepare(scene)
    servo, model, t = prep["servo"], prep["model"], prep["mesh"].t
    x0 = servo.position(t[:1])[0, 0]

    def displacement(times):
        p, v, a = servo.evaluate(np.atleast_1d(times))
        return p[:, 0] - x0, v[:, 0], a[:, 0]

    exact = -bar_actuation(model.EA, model.rhoA, model.length, lambda tt: servo.velocity(tt)[:, 0], t).ravel()
    return model, t, displacement, exact


def _is_rope(scene):
    """Whether the scene is of the rope kind, the only one the sequential baselines are written for."""
    from ffcontrol import kinds
    from ffcontrol.kinds.rope import KIND as ROPE

    return kinds.get(scene["scene.kind"]) is ROPE


def is_bar(scene):
    """Whether a rope scene is the linear bar or a string.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        A rope scene.

    Returns
    -------
    bool
        True for the linear bar (d = 1, ``rope.law = "linear"``), False for a string.

    Raises
    ------
    SceneError
        The scene is not a rope scene.
    """
    if not _is_rope(scene):
        raise SceneError(
            f"scene.kind: the baselines solve a rope scene, a linear bar or a string (got {scene['scene.kind']!r})"
        )
    return scene.dim == 1 and scene["rope.law"] == "linear"


def string_problem(scene):
    """What the baselines need of a string scene.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        A rope scene other than the linear bar.

    Returns
    -------
    prep : dict
        :func:`ffcontrol.planner.prepare` of the scene (``model``, ``servo``, ``mesh``, ``X0``, ...).
    reference : ffcontrol.planner.ContinuumPlan
        The space-time plan of the scene, on its mesh: the reference, for a string has no analytic
        actuation.

    Raises
    ------
    SceneError
        The scene is not a rope, or it is the linear bar (:func:`bar_problem`).
    """
    from ffcontrol.planner import plan

    if is_bar(scene):
        raise SceneError("scene.kind: a linear bar's baselines are measured against (2.22): use bar_problem")
    return prepare(scene), plan(scene)


def run(scene, method, discretisation="consistent", problem=None):
    """One baseline on a bar or string scene at its mesh: ``method`` is ``"sequential"`` or ``"ocp"``.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        A rope scene: the linear bar (``d = 1``, ``rope.law = 'linear'``) or a string.
    method : {"sequential", "ocp"}
    discretisation : {"consistent", "trigonometric", "lumped"}
        Of the bar; a string has consistent masses only.
    problem : tuple, optional
        :func:`string_problem` of the scene, if already at hand (a string scene only; it saves the
        space-time solve).

    Returns
    -------
    u : ndarray (N,) for the bar, (N, d) for a string
        Applied actuation at the time nodes (NaN where a sequential run did not get).
    reference : ndarray, same shape
        The analytic actuation (2.22) of the bar; the space-time plan's actuation of a string.
    info : dict
        From :func:`flexible.sequential.dae.sequential_bar`, :func:`flexible.sequential.optimal_control.ocp_bar`,
        :func:`flexible.sequential.dae.sequential_string` or
        :func:`flexible.sequential.optimal_control.ocp_string`.
    """
    if method not in ("sequential", "ocp"):
        raise ValueError(f"method must be 'sequential' or 'ocp' (got {method!r})")
    if not is_bar(scene):
        if discretisation != "consistent":
            raise ValueError(f"the string baselines have consistent masses only (got {discretisation!r})")
        prep, ref = problem if problem is not None else string_problem(scene)
        args = (prep["model"], scene["rope.elements"], prep["servo"], prep["mesh"].t, prep["X0"])
        if method == "sequential":
            from flexible.sequential.dae import sequential_string

            u, info = sequential_string(*args)
        else:
            from flexible.sequential.optimal_control import ocp_string

            u, info = ocp_string(*args)
        return u, ref.u, info
    model, t, displacement, exact = bar_problem(scene)
    p = scene["rope.elements"]
    if method == "sequential":
        from flexible.sequential.dae import sequential_bar

        if discretisation == "trigonometric":
            p = max(p, 2)
        u, info = sequential_bar(p, discretisation, displacement, t, model.EA, model.rhoA, model.length)
    elif method == "ocp":
        from flexible.sequential.optimal_control import ocp_bar

        u, info = ocp_bar(p, discretisation, displacement, t, model.EA, model.rhoA, model.length)
    return u, exact, info
