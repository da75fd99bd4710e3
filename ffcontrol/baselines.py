"""The sequential baselines (docs/why_spacetime.md): shared by ``ffcontrol baseline``,
``ffcontrol bench --methods all`` and the tests.

Two kinds of rope problem (:class:`ffcontrol.problem.ContinuumProblem`) have them: the linear bar
(``d = 1``, the linear law), measured against the analytic actuation (2.22), and the geometrically
exact string (any other rope), measured against the space-time plan on the same mesh, for there is no
analytic solution.  A rope scene becomes such a problem through :func:`ffcontrol.problem.from_scene`.
"""

from __future__ import annotations

import numpy as np

from ffcontrol.planner import prepare_problem
from ffcontrol.errors import SceneError
from flexible.analytic import bar_actuation


def rope_problem(scene):
    """The inverse problem of a rope scene, the only kind the baselines are written for.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene

    Returns
    -------
    ffcontrol.problem.ContinuumProblem

    Raises
    ------
    SceneError
        The scene is not a rope scene.
    """
    from ffcontrol import kinds, problem
    from ffcontrol.kinds.rope import KIND as ROPE

    if kinds.get(scene["scene.kind"]) is not ROPE:
        raise SceneError(
            f"scene.kind: the baselines solve a rope scene, a linear bar or a string (got {scene['scene.kind']!r})"
        )
    return problem.from_scene(scene)


def bar_problem(problem):
    """What the baselines need of a linear bar.

    Parameters
    ----------
    problem : ffcontrol.problem.ContinuumProblem
        A rope with d = 1 and the linear law.

    Returns
    -------
    model : flexible.models.string.String
    times : ndarray
        The problem's time nodes.
    displacement : callable
        ``displacement(times) -> (u, u', u'')`` of ``s = L`` from its rest position (exact, by AD).
    exact : ndarray
        The applied actuation of the analytic solution (2.22) at ``times``.

    Raises
    ------
    SceneError
        The problem is not a linear bar.
    """
    if not _is_rope(problem) or not _linear_bar(problem):
        raise SceneError(
            "scene.kind: the baselines solve the linear bar (a rope scene with d = 1 and "
            "rope.law = 'linear', like examples/ex4_23_bar.toml)"
        )
    prep = prepare_problem(problem)
    servo, model, t = prep["servo"], prep["model"], prep["mesh"].t
    x0 = servo.position(t[:1])[0, 0]

    def displacement(times):
        p, v, a = servo.evaluate(np.atleast_1d(times))
        return p[:, 0] - x0, v[:, 0], a[:, 0]

    exact = -bar_actuation(model.EA, model.rhoA, model.length, lambda tt: servo.velocity(tt)[:, 0], t).ravel()
    return model, t, displacement, exact


def _is_rope(problem):
    """Whether the problem is of the rope kind, the only one the sequential baselines are written for."""
    from ffcontrol import kinds
    from ffcontrol.kinds.rope import KIND as ROPE

    return kinds.get(problem.kind) is ROPE


def _linear_bar(problem):
    return problem.model.n_fields == 1 and problem.model.law == "linear"


def is_bar(problem):
    """Whether a rope problem is the linear bar or a string.

    Parameters
    ----------
    problem : ffcontrol.problem.ContinuumProblem
        A rope.

    Returns
    -------
    bool
        True for the linear bar (d = 1, ``rope.law = "linear"``), False for a string.

    Raises
    ------
    SceneError
        The problem is not a rope.
    """
    if not _is_rope(problem):
        raise SceneError(
            f"scene.kind: the baselines solve a rope scene, a linear bar or a string (got {problem.kind!r})"
        )
    return _linear_bar(problem)


def string_problem(problem):
    """What the baselines need of a string.

    Parameters
    ----------
    problem : ffcontrol.problem.ContinuumProblem
        A rope other than the linear bar.

    Returns
    -------
    prep : dict
        :func:`ffcontrol.planner.prepare_problem` of it (``model``, ``servo``, ``mesh``, ``X0``, ...).
    reference : ffcontrol.planner.ContinuumPlan
        Its space-time plan, on its mesh: the reference, for a string has no analytic actuation.

    Raises
    ------
    SceneError
        The scene is not a rope, or it is the linear bar (:func:`bar_problem`).
    """
    from ffcontrol.planner import plan_problem

    if is_bar(problem):
        raise SceneError("scene.kind: a linear bar's baselines are measured against (2.22): use bar_problem")
    return prepare_problem(problem), plan_problem(problem)


def run(problem, method, discretisation="consistent", prepared=None, degree=None, backward_flux=True):
    """One baseline on a bar or string at its mesh: ``method`` is ``"sequential"``, ``"ocp"``, or a
    Galerkin method in time on the same semi-discrete DAE, ``"cg"`` (Rem. 4.21) or ``"dg"`` (Rem. 4.22).

    Parameters
    ----------
    problem : ffcontrol.problem.ContinuumProblem
        A rope: the linear bar (``d = 1``, the linear law) or a string.
    method : {"sequential", "ocp", "cg", "dg"}
    discretisation : {"consistent", "trigonometric", "lumped"}
        Of the bar; a string, and the Galerkin methods, have consistent masses only.
    prepared : tuple, optional
        :func:`string_problem` of it, if already at hand (a string only; it saves the space-time
        solve).
    degree : int, optional
        The discontinuous Galerkin method's degree (default 3, the index of the semi-discrete DAE).
    backward_flux : bool
        Whether it has the backward servo flux (4.100).

    Returns
    -------
    u : ndarray (N,) for the bar, (N, d) for a string
        Applied actuation at the time nodes (NaN where a sequential run did not get).
    reference : ndarray, same shape
        The analytic actuation (2.22) of the bar; the space-time plan's actuation of a string.
    info : dict
        From :func:`flexible.sequential.dae.sequential_bar`, :func:`flexible.sequential.optimal_control.ocp_bar`,
        :func:`flexible.sequential.dae.sequential_string`,
        :func:`flexible.sequential.optimal_control.ocp_string` or
        :func:`flexible.sequential.galerkin_routes.galerkin_route`.
    """
    if method not in ("sequential", "ocp", "cg", "dg"):
        raise ValueError(f"method must be 'sequential', 'ocp', 'cg' or 'dg' (got {method!r})")
    if method in ("cg", "dg") and discretisation != "consistent":
        raise ValueError(f"the Galerkin baselines have consistent masses only (got {discretisation!r})")
    if not is_bar(problem):
        if discretisation != "consistent":
            raise ValueError(f"the string baselines have consistent masses only (got {discretisation!r})")
        prep, ref = prepared if prepared is not None else string_problem(problem)
        if method in ("cg", "dg"):
            from flexible.sequential.galerkin_routes import galerkin_route, string_residual

            R, n = string_residual(prep["model"], problem.elements, prep["servo"])
            t = prep["mesh"].t
            u, info = galerkin_route(
                R, n, ref.u.shape[1], t, prep["X0"].ravel(), ref.u[0], method, degree, backward_flux
            )
            return u, ref.u, info
        args = (prep["model"], problem.elements, prep["servo"], prep["mesh"].t, prep["X0"])
        if method == "sequential":
            from flexible.sequential.dae import sequential_string

            u, info = sequential_string(*args)
        else:
            from flexible.sequential.optimal_control import ocp_string

            u, info = ocp_string(*args)
        return u, ref.u, info
    model, t, displacement, exact = bar_problem(problem)
    p = problem.elements
    if method in ("cg", "dg"):
        from flexible.sequential.galerkin_routes import bar_residual, galerkin_route

        R, n = bar_residual(p, prepare_problem(problem)["servo"], t[0], model.EA, model.rhoA, model.length)
        u, info = galerkin_route(R, n, 1, t, np.zeros(n), np.zeros(1), method, degree, backward_flux)
        return u[:, 0], exact, info
    if method == "sequential":
        from flexible.sequential.dae import sequential_bar

        if discretisation == "trigonometric":
            p = max(p, 2)
        u, info = sequential_bar(p, discretisation, displacement, t, model.EA, model.rhoA, model.length)
    elif method == "ocp":
        from flexible.sequential.optimal_control import ocp_bar

        u, info = ocp_bar(p, discretisation, displacement, t, model.EA, model.rhoA, model.length)
    return u, exact, info
