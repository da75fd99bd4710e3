"""The inverse problem of one continuum (a rope or a planar beam) as typed objects.

The planner (:mod:`ffcontrol.planner`) solves a :class:`ContinuumProblem`: a model, a mesh size,
the prescribed motion of the end ``s = L``, the components that are prescribed and actuated, how
the static equilibrium starts, and the :class:`SolverOptions`.  A scene becomes one through
:func:`from_scene`; the cascade planners build theirs directly (one per rope of a transport, the
beam of an arm), without a scene of their own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ffcontrol import trajectories as tr
from ffcontrol.errors import SceneError


@dataclass(frozen=True)
class SolverOptions:
    """How a continuum's inverse problem is solved and checked.

    Parameters
    ----------
    method : {"stfem-recursive", "stfem", "moc"}
        Space stepping, the simultaneous Newton, or the method of characteristics.
    tolerance : float
        Relative residual at which Newton stops.
    max_iterations : int
        Newton iterations before giving up.
    linear_solver : {"march", "direct"}
        Linear solver of the simultaneous Newton.
    time_quadrature : int
        Gauss points per element along t.
    check_causality, check_mesh : bool
        Refuse a window shorter than motion plus travel time (Rem. 4.9), and a mesh whose march
        amplifies high temporal frequencies.
    extrapolate : bool
        Plan also on the mesh refined twice in ``s`` and ``t`` and combine the two by Richardson
        extrapolation (:func:`ffcontrol.planner.plan_problem`).
    """

    method: str = "stfem-recursive"
    tolerance: float = 1e-10
    max_iterations: int = 25
    linear_solver: str = "march"
    time_quadrature: int = 2
    check_causality: bool = True
    check_mesh: bool = True
    extrapolate: bool = False

    @classmethod
    def from_scene(cls, scene, **changes):
        """The options of a scene's ``solver.*`` and ``checks.*`` keys, with ``changes`` applied.

        Parameters
        ----------
        scene : ffcontrol.scene.Scene
        **changes
            Fields that replace the scene's.

        Returns
        -------
        SolverOptions
        """
        options = {
            "method": scene.get("solver.method", cls.method),
            "tolerance": scene["solver.tolerance"],
            "max_iterations": scene["solver.max_iterations"],
            "linear_solver": scene["solver.linear_solver"],
            "time_quadrature": scene["solver.time_quadrature"],
            "check_causality": scene["checks.causality"],
            "check_mesh": scene["checks.mesh"],
            "extrapolate": scene.get("solver.extrapolate", False),
        }
        options.update(changes)
        return cls(**options)


@dataclass(frozen=True)
class TablePath:
    """A path described by a scene's trajectory table, built once its start point is known.

    Parameters
    ----------
    table : dict
        The table's keys (``trajectory.kind``, ``trajectory.profile``, ...).
    prefix : str
        The table's name (``trajectory`` or ``rope.end.force``).
    gravity : tuple of float
        Gravitational acceleration (a helix's default axis points against it).
    """

    table: dict
    prefix: str
    gravity: tuple

    @classmethod
    def from_scene(cls, scene, prefix="trajectory"):
        """The path of the table ``prefix`` of a scene.

        Parameters
        ----------
        scene : ffcontrol.scene.Scene
        prefix : str, optional

        Returns
        -------
        TablePath
        """
        return cls({k: v for k, v in scene.items() if k.startswith(prefix + ".")}, prefix, tuple(scene["gravity"]))

    def __call__(self, start):
        """The trajectory starting at ``start`` (a point of the tracked end)."""
        return build_trajectory(self.table, self.prefix, start, self.gravity)


@dataclass(frozen=True)
class PosePath:
    """A frame's rest-to-rest motion described by a scene's ``[pose]`` table (:mod:`ffcontrol.rigid_motion`).

    Parameters
    ----------
    table : dict
        The table's keys (``pose.displacement``, ``pose.axis``, ``pose.angle``, ``pose.center``, ...).
    form : {"directors", "rotation_vector"}
        The orientation as directors (12 components with the point) or as rotation vector (6).
    """

    table: dict
    form: str = "directors"

    @classmethod
    def from_scene(cls, scene, form="directors"):
        """The motion of a scene's ``[pose]`` table.

        Parameters
        ----------
        scene : ffcontrol.scene.Scene
        form : {"directors", "rotation_vector"}, optional

        Returns
        -------
        PosePath
        """
        return cls({k: v for k, v in scene.items() if k.startswith("pose.")}, form)

    def __call__(self, start, orientation=None):
        """The motion of a frame at rest at ``start`` with ``orientation`` before it moves.

        Parameters
        ----------
        start : array_like, shape (3,)
            The frame's point [m].
        orientation : array_like, shape (3, 3), optional
            Its rotation matrix; default identity.

        Returns
        -------
        ffcontrol.trajectories.Trajectory

        Raises
        ------
        SceneError
            A turn the rotation vector cannot follow (near a full turn from identity).
        """
        from ffcontrol.rigid_motion import frame_motion

        p = self.table
        try:
            return frame_motion(
                start,
                p["pose.displacement"],
                axis=p["pose.axis"],
                angle=p["pose.angle"],
                center=p["pose.center"],
                orientation=orientation,
                profile=p["pose.profile"],
                translation_profile=p["pose.translation_profile"],
                t0=p["pose.t0"],
                tf=p["pose.tf"],
                smoothness=p["pose.smoothness"],
                form=self.form,
                name=f"pose/{p['pose.profile']}",
            )
        except ValueError as exc:
            # the motion names its argument; in a scene it is the key of the [pose] table
            text = str(exc)
            raise SceneError(f"pose.{text}" if text.startswith(("angle:", "axis")) else text) from None


@dataclass(frozen=True)
class GivenPath:
    """A trajectory given in Python: absolute, or relative to the start point it is given.

    Parameters
    ----------
    trajectory : ffcontrol.trajectories.Trajectory
    relative : bool
        Whether the trajectory is a displacement from the start point.
    """

    trajectory: object
    relative: bool = False

    def __call__(self, start):
        """The trajectory of the tracked end, which is at ``start`` at the start of the window."""
        return self.trajectory.shifted(start) if self.relative else self.trajectory


@dataclass(frozen=True)
class ContinuumProblem:
    """The inverse dynamics of one rope or beam: what the planner solves.

    Parameters
    ----------
    kind : str
        The continuum kind whose planner parts apply (``"rope"`` or ``"beam"``, see
        :mod:`ffcontrol.kinds`).
    name, scene_name : str
        The continuum's name (in result keys) and the scene's.
    model : flexible.models.string.String or flexible.models.beam.PlanarBeam
    elements : int
        Space-time elements along s.
    t_start, t_end : float
        The time window [s].
    time_elements : int
        Space-time elements along t.
    path : callable
        ``path(start)`` is the prescribed trajectory of ``s = L`` when it starts at ``start``
        (:class:`TablePath` or :class:`GivenPath`).
    start : tuple of float or None
        Where ``s = L`` is at ``t_start``; None: where the static equilibrium puts it.
    servo_components, actuated_components : tuple of int
        The fields prescribed at ``s = L`` and the components actuated at ``s = 0``.
    equilibrium : dict
        Keyword arguments of :func:`flexible.semidiscrete.static_equilibrium` (anchor, direction or
        the held components).
    solver : SolverOptions
    """

    kind: str
    name: str
    scene_name: str
    model: object
    elements: int
    t_start: float
    t_end: float
    time_elements: int
    path: object
    start: tuple | None = None
    servo_components: tuple = ()
    actuated_components: tuple = ()
    equilibrium: dict = field(default_factory=dict)
    solver: SolverOptions = SolverOptions()


def from_scene(scene, trajectory=None, end_force=None):
    """The inverse problem of a rope or beam scene.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        A scene of a continuum kind (one with ``model`` and ``components``, such as a rope or beam).
    trajectory : Trajectory or (casadi.SX, casadi.SX), optional
        Replaces the scene's path of ``s = L`` (see the kind's ``servo_path``).
    end_force : Trajectory, optional
        Replaces the table of a rope's prescribed end force.

    Returns
    -------
    ContinuumProblem
    """
    from ffcontrol import kinds

    continuum = kinds.get(scene["scene.kind"])
    model = continuum.model(scene, end_force)
    servo, actuated = continuum.components(scene)
    path, start = continuum.servo_path(scene, model, trajectory)
    table = continuum.table
    return ContinuumProblem(
        kind=continuum.name,
        name=scene[f"{table}.name"],
        scene_name=scene["scene.name"],
        model=model,
        elements=scene[f"{table}.elements"],
        t_start=scene["time.start"],
        t_end=scene["time.end"],
        time_elements=scene["time.elements"],
        path=path,
        start=start,
        servo_components=tuple(servo),
        actuated_components=tuple(actuated),
        equilibrium=continuum.equilibrium_options(scene, actuated),
        solver=SolverOptions.from_scene(scene),
    )


def table_path(scene, model, trajectory=None):
    """The path of ``s = L`` of a scene's ``[trajectory]`` table, or of a trajectory given in Python.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
    model : flexible.models.base.Continuum1D
        The continuum (its number of fields).
    trajectory : Trajectory or (casadi.SX, casadi.SX), optional
        Replaces the table; absolute or relative to the equilibrium position of ``s = L`` as
        ``trajectory.origin`` says.

    Returns
    -------
    path : TablePath or GivenPath
    start : tuple of float or None
        Where ``s = L`` is at ``time.start`` for an absolute path; None: where the equilibrium puts it.
    """
    absolute = scene["trajectory.origin"] == "absolute"
    if trajectory is not None:
        traj = as_trajectory(trajectory, model.n_fields)
        start = tuple(traj.position(np.array([scene["time.start"]]))[0]) if absolute else None
        return GivenPath(traj, relative=not absolute), start
    return TablePath.from_scene(scene), tuple(scene["trajectory.start"]) if absolute else None


def build_trajectory(scene, prefix, start, gravity):
    """Trajectory of a scene table (``trajectory`` or ``rope.end.force``).

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        The loaded scene.
    prefix : str
        The table: ``"trajectory"`` or ``"rope.end.force"``.
    start : array_like (d,)
        Value of the trajectory at its start (a position [m] or a force [N]).
    gravity : array_like (d,)
        Gravity [m/s^2]; a helix without ``axis`` winds about its opposite (about z without gravity).

    Returns
    -------
    ffcontrol.trajectories.Trajectory
        Constant, line, arc or helix as ``<prefix>.kind`` says, with noise if
        ``<prefix>.noise.amplitude`` is set.

    Raises
    ------
    SceneError
        An arc whose centre is its start point.
    """
    kind = scene[f"{prefix}.kind"]
    if kind == "constant":
        traj = tr.constant(start)
    else:
        common = dict(
            profile=scene[f"{prefix}.profile"],
            t0=scene[f"{prefix}.t0"],
            tf=scene[f"{prefix}.tf"],
            smoothness=scene.get(f"{prefix}.smoothness") or 3,
        )
        if kind == "line":
            traj = tr.line(start, scene[f"{prefix}.displacement"], **common)
        elif kind == "arc":
            if not np.hypot(*(np.asarray(start[:2], float) - scene[f"{prefix}.center"])) > 0:
                raise SceneError(
                    f"{prefix}.center: must differ from the start point of the arc, "
                    f"{np.round(np.asarray(start, float), 6).tolist()}"
                )
            traj = tr.arc(start, scene[f"{prefix}.center"], scene[f"{prefix}.sweep"], **common)
        else:
            axis = scene[f"{prefix}.axis"]
            if axis is None:
                axis = -np.asarray(gravity) if np.linalg.norm(gravity) > 0 else [0.0, 0.0, 1.0]
            traj = tr.helix(
                start,
                radius=scene[f"{prefix}.radius"],
                turns=scene[f"{prefix}.turns"],
                height=scene[f"{prefix}.height"],
                axis=axis,
                **common,
            )
    amp = scene.get(f"{prefix}.noise.amplitude", 0.0)
    if amp:
        traj = tr.with_noise(traj, amp, seed=scene[f"{prefix}.noise.seed"], spacing=scene[f"{prefix}.noise.spacing"])
    return traj


def as_trajectory(trajectory, dim):
    """A trajectory given in Python as a :class:`~ffcontrol.trajectories.Trajectory` with ``dim`` components.

    Parameters
    ----------
    trajectory : Trajectory or (casadi.SX, casadi.SX)
        A trajectory, or a CasADi expression of time with its time symbol.
    dim : int
        Components the tracked end has.

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        Neither form, or another number of components.
    """
    if isinstance(trajectory, tr.Trajectory):
        traj = trajectory
    elif isinstance(trajectory, tuple) and len(trajectory) == 2:
        traj = tr.Trajectory(trajectory[0], trajectory[1], name="user trajectory")
    else:
        raise ValueError("trajectory must be a Trajectory or a tuple (casadi expression, time symbol)")
    if traj.dim != dim:
        raise ValueError(f"trajectory has {traj.dim} components, the scene has d = {dim}")
    return traj
