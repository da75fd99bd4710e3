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
        ``stats``, ``arrays()``, ``summary()``, ``verification``).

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
    require_fits(scene, workers=options.get("workers"), executor=options.get("executor"),
                 linear_solver=options.get("linear_solver"))
    return kind.plan(scene, **options)


def verify(result, scene, elements=None, steps=None):
    """Prove a plan by its kind's forward simulation and judge it against ``verify.tolerance``.

    See :func:`ffcontrol.verify.verify`.
    """
    from ffcontrol.verify import verify as _verify
    return _verify(result, scene, elements=elements, steps=steps)


def write_results(result, directory, plots=False, snapshots=9, animate=False):
    """Write a plan's result folder; see :func:`ffcontrol.results.write_results`."""
    from ffcontrol.results import write_results as _write
    return _write(result, directory, plots=plots, snapshots=snapshots, animate=animate)
