"""The sequential baselines on a bar scene (docs/why_spacetime.md): shared by ``ffcontrol baseline``,
``ffcontrol bench --methods all`` and the tests."""

from __future__ import annotations

import numpy as np

from ffcontrol.planner import prepare
from ffcontrol.scene import SceneError
from flexible.analytic import bar_actuation


def bar_problem(scene):
    """What the baselines need of a linear bar scene.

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
    if scene["scene.kind"] != "rope" or scene.dim != 1 or scene["rope.law"] != "linear":
        raise SceneError("scene.kind: the baselines solve the linear bar (a rope scene with d = 1 and "
                         "rope.law = 'linear', like examples/ex4_23_bar.toml)")
    prep = prepare(scene)
    servo, model, t = prep["servo"], prep["model"], prep["mesh"].t
    x0 = servo.position(t[:1])[0, 0]

    def displacement(times):
        p, v, a = servo.evaluate(np.atleast_1d(times))
        return p[:, 0] - x0, v[:, 0], a[:, 0]

    exact = -bar_actuation(model.EA, model.rhoA, model.length, lambda tt: servo.velocity(tt)[:, 0], t).ravel()
    return model, t, displacement, exact


def run(scene, method, discretisation="consistent"):
    """One baseline on a bar scene at its mesh: ``method`` is ``"sequential"`` or ``"ocp"``.

    Returns
    -------
    u : ndarray (N,)
        Applied actuation at the time nodes (NaN where a sequential run did not get).
    exact : ndarray (N,)
    info : dict
        From :func:`flexible.sequential.sequential_bar` or :func:`flexible.optimal_control.ocp_bar`.
    """
    model, t, displacement, exact = bar_problem(scene)
    p = scene["rope.elements"]
    if method == "sequential":
        from flexible.sequential import sequential_bar
        if discretisation == "trigonometric":
            p = max(p, 2)
        u, info = sequential_bar(p, discretisation, displacement, t, model.EA, model.rhoA, model.length)
    elif method == "ocp":
        from flexible.optimal_control import ocp_bar
        u, info = ocp_bar(p, discretisation, displacement, t, model.EA, model.rhoA, model.length)
    else:
        raise ValueError(f"method must be 'sequential' or 'ocp' (got {method!r})")
    return u, exact, info
