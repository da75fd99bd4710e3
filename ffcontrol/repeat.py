"""Many plans of one rope or beam for other paths: a parameter sweep, a duration search, a design loop.

A :class:`Planner` holds one :class:`~ffcontrol.problem.ContinuumProblem`.  Each of its plans keeps
the model object, so the model's CasADi functions, their maps and their compiled code
(:mod:`flexible.models.native`) are built once; what does not depend on the path — the static
equilibrium, its wave speeds and travel time, the mesh check — is computed at the first plan and
reused by every later one with the same mesh and window.  A plan of a :class:`Planner` is the plan
:func:`ffcontrol.plan` makes of the same problem (tested to round-off).
"""

from __future__ import annotations

import dataclasses

from ffcontrol.problem import ContinuumProblem, GivenPath


class Planner:
    """Plans of one continuum problem for other paths, windows or meshes, reusing what they share.

    Parameters
    ----------
    problem : ffcontrol.problem.ContinuumProblem
        The problem of the first plan (:meth:`from_scene` makes it from a rope or beam scene).

    Examples
    --------
    >>> planner = Planner.from_scene(ffcontrol.load_scene("examples/ex4_24_string_line.toml"))  # doctest: +SKIP
    >>> first = planner.plan()  # doctest: +SKIP
    >>> faster = planner.plan(changes={"t_end": 4.0})  # doctest: +SKIP
    >>> other = planner.plan(trajectory=my_trajectory, relative=True)  # doctest: +SKIP
    """

    def __init__(self, problem):
        if not isinstance(problem, ContinuumProblem):
            raise TypeError(f"a Planner plans a ContinuumProblem (got {type(problem).__name__})")
        self.problem = problem
        self._reuse = {}

    @classmethod
    def from_scene(cls, scene, trajectory=None):
        """The planner of a rope or beam scene's problem.

        Parameters
        ----------
        scene : ffcontrol.scene.Scene
        trajectory : Trajectory, optional
            Replaces the scene's path, as in :func:`ffcontrol.plan`.

        Returns
        -------
        Planner
        """
        from ffcontrol import problem

        return cls(problem.from_scene(scene, trajectory))

    def plan(self, path=None, trajectory=None, relative=False, changes=None, linear_solver=None):
        """Plan the problem, with another path or other fields if given.

        Parameters
        ----------
        path : callable, optional
            ``path(start)`` is the trajectory of ``s = L`` when it starts at ``start``
            (:class:`~ffcontrol.problem.TablePath`, :class:`~ffcontrol.problem.GivenPath`).
        trajectory : ffcontrol.trajectories.Trajectory, optional
            The path as one trajectory instead: absolute, or with ``relative`` a displacement from the
            start of ``s = L``.
        relative : bool, optional
            See ``trajectory``.
        changes : dict, optional
            Other fields of the problem to replace (``t_start``, ``t_end``, ``time_elements``,
            ``elements``, ``solver``, ...); a change of the mesh or window computes the path-free part
            anew.  Replacing ``model`` starts from scratch, with that model's functions.
        linear_solver : {"march", "direct"}, optional
            As in :func:`ffcontrol.planner.plan_problem`.

        Returns
        -------
        ffcontrol.planner.ContinuumPlan

        Raises
        ------
        ValueError
            Both ``path`` and ``trajectory`` given.
        ffcontrol.errors.PlanError
            As :func:`ffcontrol.plan`.
        """
        from ffcontrol.planner import plan_problem

        if path is not None and trajectory is not None:
            raise ValueError("give a path or a trajectory, not both")
        fields = dict(changes or {})
        if trajectory is not None:
            path = GivenPath(trajectory, relative=relative)
        if path is not None:
            fields["path"] = path
        prob = dataclasses.replace(self.problem, **fields) if fields else self.problem
        return plan_problem(prob, linear_solver, reuse=self._reuse)
