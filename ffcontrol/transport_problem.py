"""The cooperative transport (thesis Sec. 5.1, Ex. 5.3) as a typed problem.

The cascade planner (:mod:`ffcontrol.cascade`) solves a :class:`TransportProblem`: a rigid body, the
prescribed path of its pose, the data of its four identical ropes (:class:`RopeData`), gravity, how
the internal stress is chosen (:class:`StressOptions`), the time window and its mesh, the
:class:`~ffcontrol.problem.SolverOptions` of every rope and where the rope solves run
(:class:`ExecutorOptions`).  :func:`from_scene` is the only place that reads a transport scene's
keys for planning; a problem written in Python needs no scene.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ffcontrol.errors import SceneError
from ffcontrol.problem import PosePath, SolverOptions
from multibody.cosserat import DegenerateAttachmentError, RigidBody

#: the rope solves of a transport: one per rope, so more workers than this only idle
ROPES = 4


@dataclass(frozen=True)
class RopeData:
    """The four (identical) ropes of a transport.

    Parameters
    ----------
    EA : float
        Axial stiffness [N].
    rhoA : float
        Mass per unit reference length [kg/m].
    L : float
        Reference (unstretched) length [m].
    law : str
        Constitutive law (``hyperelastic``, ``linear`` or a plugin's, :mod:`flexible.models.laws`).
    law_parameters : dict
        The law's own parameters by name.
    elements : int
        Space-time elements along s of every rope.
    name : str
        Stem of the ropes' names: they are ``<name>1`` .. ``<name>4`` in result keys.
    """

    EA: float
    rhoA: float
    L: float
    law: str = "hyperelastic"
    law_parameters: dict = field(default_factory=dict)
    elements: int = 10
    name: str = "rope"

    def model(self, gravity, end):
        """The string model of one rope.

        Parameters
        ----------
        gravity : array_like, shape (3,)
            Gravitational acceleration [m/s^2].
        end : flexible.models.base.EndCondition
            The condition at ``s = L`` (for a transport the force of the body on the rope).

        Returns
        -------
        flexible.models.string.String
        """
        from flexible.models.string import String

        return String(self.EA, self.rhoA, self.L, gravity, law=self.law, end=end, law_parameters=self.law_parameters)


@dataclass(frozen=True)
class StressOptions:
    """How the body's internal stress ``Lambda`` is chosen (Rem. 5.1).

    Parameters
    ----------
    kind : {"prescribed", "optimal"}
        ``prescribed``: the constant :attr:`components` (or :attr:`trajectory`, when given);
        ``optimal``: chosen on the time grid to keep every rope pulling (a convex QP).
    components : tuple of float
        The six components (11, 22, 33, 12, 13, 23) of a constant prescribed ``Lambda`` [N m].
    margin : float
        Least pull of every rope along 'up' of an optimal stress [N].
    cone : float or None
        Half angle of the cone about 'up' every contact force of an optimal stress stays in [deg];
        None: no cone.
    smoothing : float
        Weight of the smoothness of an optimal ``Lambda(t)`` against small contact forces [-].
    trajectory : ffcontrol.trajectories.Trajectory or None
        A prescribed ``Lambda(t)`` (6 components, an expression of its own time symbol) [N m]; when given
        it is the stress, with ``kind = "prescribed"``.
    """

    kind: str = "prescribed"
    components: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    margin: float = 0.5
    cone: float | None = None
    smoothing: float = 1.0
    trajectory: object = None


@dataclass(frozen=True)
class ExecutorOptions:
    """Where the four rope solves run.

    Parameters
    ----------
    spec : str or concurrent.futures.Executor
        ``"serial"``, ``"process"`` (a process pool), ``"dask://HOST:PORT"``, the path of a dask
        scheduler file, or an executor to use as it is.
    workers : int
        Rope solves at once (at most four are ever useful).
    timeout : float
        Seconds a dask scheduler has to answer [s].
    key : str
        Where :attr:`spec` came from (``solver.executor`` or ``--executor``), for the messages.
    """

    spec: object = "process"
    workers: int = 2
    timeout: float = 10.0
    key: str = "solver.executor"

    @classmethod
    def from_scene(cls, scene, workers=None, executor=None):
        """The options of a scene's ``solver.executor``, ``solver.workers`` and ``solver.executor_timeout``.

        Parameters
        ----------
        scene : ffcontrol.scene.Scene
            A transport scene.
        workers : int, optional
            Replaces ``solver.workers`` (the ``--workers`` option).
        executor : str or concurrent.futures.Executor, optional
            Replaces ``solver.executor`` (the ``--executor`` option); a string is checked as the key is.

        Returns
        -------
        ExecutorOptions

        Raises
        ------
        SceneError
            ``workers`` is no integer >= 1, or ``executor`` a string ``solver.executor`` refuses.
        """
        from ffcontrol.executors import check_executor

        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise SceneError(f"--workers: must be an integer >= 1 (got {workers!r})")
        if executor is None:
            spec, key = scene["solver.executor"], "solver.executor"
        else:
            spec, key = executor, "--executor"
            if isinstance(executor, str):
                check_executor(executor, key)
        return cls(spec, workers or scene["solver.workers"], scene["solver.executor_timeout"], key)

    @property
    def parallel(self):
        """How many rope solves run at once (an executor given as it is: all four)."""
        if not isinstance(self.spec, str):
            return ROPES
        return 1 if self.spec == "serial" or self.workers <= 1 else min(self.workers, ROPES)


@dataclass(frozen=True)
class TransportProblem:
    """The cooperative transport of a rigid body by four ropes: what the cascade planner solves.

    Parameters
    ----------
    scene_name : str
        Name of the plan (and stem of the ropes' scene names ``<scene_name>_rope1`` ...).
    body : multibody.cosserat.RigidBody
        The transported body: mass [kg], inertia [kg m^2], attachment points [m] in body coordinates.
    pose : ffcontrol.trajectories.Trajectory
        The prescribed pose ``(x, d1, d2, d3)`` of the body (12 components; centre [m], directors [-]).
    rope : RopeData
        The data of the four ropes.
    gravity : tuple of float
        Gravitational acceleration, three components [m/s^2]; the ropes pull against it.
    t_start, t_end : float
        The time window [s].
    time_elements : int
        Space-time elements along t (of every rope and of the body's time grid).
    stress : StressOptions
        How the internal stress is chosen.
    solver : ffcontrol.problem.SolverOptions
        How every rope's inverse problem is solved (its ``method`` included).
    executor : ExecutorOptions
        Where the rope solves run.
    """

    scene_name: str
    body: RigidBody
    pose: object
    rope: RopeData
    gravity: tuple
    t_start: float
    t_end: float
    time_elements: int
    stress: StressOptions = StressOptions()
    solver: SolverOptions = SolverOptions()
    executor: ExecutorOptions = ExecutorOptions()


def from_scene(scene, pose=None, stress=None, workers=None, executor=None):
    """The problem of a transport scene (``scene.kind = "transport"``).

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        A transport scene.
    pose : ffcontrol.trajectories.Trajectory, optional
        A pose path (12 components) instead of the scene's ``body.start`` and ``pose.*``.
    stress : ffcontrol.trajectories.Trajectory, optional
        A prescribed internal stress ``Lambda(t)`` (6 components) instead of ``stress.*``.
    workers, executor : optional
        Replace ``solver.workers`` and ``solver.executor`` (see :meth:`ExecutorOptions.from_scene`).

    Returns
    -------
    TransportProblem

    Raises
    ------
    SceneError
        The attachment points span no tetrahedron, or ``workers`` or ``executor`` is refused.
    """
    try:
        body = RigidBody(
            scene["body.mass"], scene["body.attachments"], inertia=scene["body.inertia"], box=scene["body.box"]
        )
    except DegenerateAttachmentError as exc:
        raise SceneError(f"body.attachments: {exc}") from None
    if pose is None:
        pose = PosePath.from_scene(scene)(scene["body.start"])
    return TransportProblem(
        scene_name=scene["scene.name"],
        body=body,
        pose=pose,
        rope=RopeData(
            EA=scene["rope.EA"],
            rhoA=scene["rope.rhoA"],
            L=scene["rope.L"],
            law=scene["rope.law"],
            law_parameters=dict(scene["rope.law_parameters"]),
            elements=scene["rope.elements"],
        ),
        gravity=tuple(float(g) for g in scene["gravity"]),
        t_start=scene["time.start"],
        t_end=scene["time.end"],
        time_elements=scene["time.elements"],
        stress=StressOptions(
            kind="prescribed" if stress is not None else scene["stress.kind"],
            components=tuple(float(c) for c in scene["stress.lambda"]),
            margin=scene["stress.margin"],
            cone=scene["stress.cone"],
            smoothing=scene["stress.smoothing"],
            trajectory=stress,
        ),
        solver=SolverOptions.from_scene(scene),
        executor=ExecutorOptions.from_scene(scene, workers, executor),
    )


def resized(problem, sizes):
    """The problem with other mesh sizes.

    Parameters
    ----------
    problem : ffcontrol.transport_problem.TransportProblem
    sizes : dict
        ``rope.elements`` and ``time.elements`` by key, in place of the problem's.

    Returns
    -------
    ffcontrol.transport_problem.TransportProblem
    """
    from dataclasses import replace

    if "rope.elements" in sizes:
        problem = replace(problem, rope=replace(problem.rope, elements=sizes["rope.elements"]))
    if "time.elements" in sizes:
        problem = replace(problem, time_elements=sizes["time.elements"])
    return problem


def footprint(problem, parallel=None):
    """The memory estimate of a transport's plan, from its mesh sizes and solver options (see
    :mod:`ffcontrol.footprint`).

    Parameters
    ----------
    problem : ffcontrol.transport_problem.TransportProblem
    parallel : int, optional
        Rope solves at once; default what the problem's executor runs.

    Returns
    -------
    dict
        The estimate: ``total``, ``items``, ``solver``, ``how``, ``lower``, ``lower_items``, ``unknowns``,
        ``nonzeros``, ``phase``, ``notes``.
    """
    from ffcontrol.footprint import F8, estimate_1d
    from flexible.models.string import String

    n_s, n_t, solver = problem.rope.elements, problem.time_elements, problem.solver
    one = estimate_1d(
        n_s=n_s,
        n_t=n_t,
        m=3,
        R=String.space_quadrature * solver.time_quadrature,
        fields=False,
        method=solver.method,
        linear_solver=solver.linear_solver,
        n_servo=3,
    )
    if parallel is None:
        parallel = problem.executor.parallel
    result = F8 * (n_s + 1) * (n_t + 1) * 3 * 3 + F8 * (n_t + 1) * n_s * 2
    items = {
        f"{parallel} rope solve{'s' if parallel > 1 else ''} at once ({one['phase']})": parallel * one["total"],
        "results of the four ropes (x, v, contact forces, stretch)": 4 * result,
        # pose and its acceleration (24 numbers per time node), contact forces (12), the internal stress
        # (6) and the rows of its quadratic programme (18)
        "body: pose, contact forces and internal stress on the time grid": F8 * (n_t + 1) * 60,
    }
    where = (
        f"each in its own worker process, {parallel} at once" if parallel > 1 else "one after the other in this process"
    )
    total = sum(items.values())
    return dict(
        total=total,
        items=items,
        solver=f"transport: four ropes, {one['solver']}",
        how=f"four rope problems of {one['unknowns']} unknowns, {where}; per rope: {one['how']}",
        lower=total - parallel * (one["total"] - one["lower"]),
        lower_items=items,
        unknowns=one["unknowns"],
        nonzeros=one["nonzeros"],
        phase=one["phase"],
        notes=one["notes"],
    )
