"""The Python interface of ffcontrol: a scene in, a plan out, proved and written.

``plan``, ``verify`` and ``write_results`` take any kind of scene; each asks the registry of
kinds (:mod:`ffcontrol.kinds`) what to do, so a kind registered by another package is planned
the same way as the built-in ones.
"""

from __future__ import annotations

from ffcontrol import kinds


def plan(scene, **options):
    """Solve the inverse dynamics of a scene of any kind.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        From :func:`ffcontrol.load_scene` or :func:`ffcontrol.scene_from_dict`.
    **options
        Passed to the kind's planner: for ropes and beams ``trajectory`` (a
        :class:`ffcontrol.trajectories.Trajectory` instead of the scene's table),
        ``linear_solver`` and ``end_force``; for the transport ``workers``,
        ``executor``, ``pose`` and ``stress``; for the arm ``trajectory`` and
        ``linear_solver``; for the crane and the carriage ``trajectory``.

    Returns
    -------
    Plan
        With the members of :class:`ffcontrol.plan_protocol.Plan` (``t``, ``u``, ``u_names``,
        ``stats``, ``arrays()``, ``summary()``, ``verification``) and ``limits``: how it meets the
        scene's ``[limits]`` (:class:`ffcontrol.limits.LimitReport`, None without limits).  A plan
        that violates a limit is returned all the same; ``plan.limits.passed`` says so.

    Raises
    ------
    ffcontrol.errors.SceneError
        A scene that is not planned (a pendulum) or an unknown kind.
    ffcontrol.errors.PlanError
        The problem cannot be solved as posed (causality, slack rope, memory, Newton).
    """
    kind = kinds.get(scene["scene.kind"])
    kind.refuse_plan(scene)
    from ffcontrol.memory import require_fits

    require_fits(
        scene,
        workers=options.get("workers"),
        executor=options.get("executor"),
        linear_solver=options.get("linear_solver"),
    )
    result = kind.plan(scene, **options)
    from ffcontrol.limits import judge

    result.limits = judge(kind, result, scene)
    return result


def verify(result, scene=None, elements=None, steps=None, options=None):
    """Prove a plan by its kind's forward simulation and judge it against its tolerance.

    Parameters
    ----------
    result : Plan
        A plan of any kind; its kind's verifier (:meth:`ffcontrol.kinds.Kind.verify`) simulates the
        problem the plan holds.
    scene : ffcontrol.scene.Scene, optional
        The scene it was planned from; supplies the verification settings (``verify.*``).
    elements, steps : int, optional
        Override the forward model's elements and steps.
    options : ffcontrol.verify.options.VerifyOptions, optional
        The settings in Python; without them and without a scene, the defaults.

    Returns
    -------
    ffcontrol.verify.Verification
        With ``tolerance`` set; ``passed`` says whether the plan tracked within it.

    See Also
    --------
    ffcontrol.verify.verify
    """
    from ffcontrol.verify import verify as _verify

    return _verify(result, scene, elements=elements, steps=steps, options=options)


def write_results(result, directory, plots=False, snapshots=9, animate=False):
    """Write a plan's result folder: ``result.npz``, ``summary.json`` and what is asked for.

    Parameters
    ----------
    result : Plan
        A plan of any kind.
    directory : str or pathlib.Path
        The result folder; it is replaced whole when everything is written.
    plots : bool, optional
        Also draw the kind's PNG figures.
    snapshots : int, optional
        Number of configurations in the snapshot figures.
    animate : bool, optional
        Also write ``animation.html``.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    ffcontrol.errors.PlanError
        A result array or the summary would hold a number that is not finite.
    ffcontrol.errors.InputError
        ``animate`` for a kind that has no animation, or a destination that cannot be written.

    See Also
    --------
    ffcontrol.results.write_results
    """
    from ffcontrol.results import write_results as _write

    return _write(result, directory, plots=plots, snapshots=snapshots, animate=animate)
