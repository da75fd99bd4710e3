"""The inverse problem of the rotational arm (thesis Sec. 5.2) as typed objects.

The arm's planner (:func:`ffcontrol.arm.plan_arm`) solves an :class:`ArmProblem`: the two rigid
links as a :class:`multibody.chain.PlanarChain` with the hub's mass at their tip, the hub's rotary
inertia, the flexible beam's model and mesh, the tool's path, the time window and the
:class:`~ffcontrol.problem.SolverOptions` of the beam.  A scene becomes one through
:func:`from_scene`, the only place that reads an arm scene's keys for planning; the beam's own
:class:`~ffcontrol.problem.ContinuumProblem` is built from the arm's problem
(:func:`ffcontrol.arm.beam_problem`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffcontrol.problem import GivenPath, SolverOptions, TablePath, as_trajectory

#: the mesh sizes of an arm's plan, by the scene keys that set them (what a memory refusal names)
MESH_KEYS = ("beam.elements", "time.elements")


@dataclass(frozen=True)
class ArmProblem:
    """The inverse dynamics of a rotational arm: what :func:`ffcontrol.arm.plan_arm` solves.

    Parameters
    ----------
    scene_name : str
        The scene's name (in the plan and its summary).
    chain : multibody.chain.PlanarChain
        Links 1 (A -> B) and 2 (B -> C): lengths [m], masses [kg], centres of mass [m] and inertias
        about them [kg m^2], the base A [m] and gravity [m/s^2]; its tip mass [kg] is the hub's.
    hub_inertia : float
        Rotary inertia of the hub about C [kg m^2]; it turns with the beam's clamp.
    elbow : {"up", "down"}
        Branch of the inverse kinematics (5.15).
    singular_margin : float
        Least admissible ``|sin q2|`` along the path of C (dimensionless).
    beam : flexible.models.beam.PlanarBeam
        The flexible link C -> P with the tool at P; its gravity must be the chain's.
    beam_elements : int
        Space-time elements of the beam along s.
    beam_name : str
        The beam's name in result keys (``<name>.x``, ...).
    path : ffcontrol.problem.TablePath or ffcontrol.problem.GivenPath
        ``path(start)`` is the prescribed tool pose ``(x, y, theta)`` of P [m, m, rad] in world
        coordinates.
    start : tuple of 3 float
        The tool pose at ``t_start`` [m, m, rad].
    t_start, t_end : float
        The time window [s].
    time_elements : int
        Space-time elements along t.
    solver : ffcontrol.problem.SolverOptions
        How the beam's inverse problem is solved and checked.
    kinematics : multibody.inverse_kinematics.TwoLinkKinematics, optional
        The inverse kinematics of C; default the one of ``chain``'s two links.

    Raises
    ------
    ValueError
        A chain that does not have two links, kinematics of other links, or a beam under another
        gravity than the links.
    """

    scene_name: str
    chain: object
    hub_inertia: float
    elbow: str
    singular_margin: float
    beam: object
    beam_elements: int
    beam_name: str
    path: object
    start: tuple
    t_start: float
    t_end: float
    time_elements: int
    solver: SolverOptions = SolverOptions()
    kinematics: object = None

    def __post_init__(self):
        """Derive the inverse kinematics from the chain when none is given, and check that the parts agree."""
        from multibody.inverse_kinematics import TwoLinkKinematics

        if self.chain.n != 2:
            raise ValueError(f"an arm has two rigid links (the chain has {self.chain.n})")
        l1, l2 = self.chain.lengths
        if self.kinematics is None:
            object.__setattr__(self, "kinematics", TwoLinkKinematics(l1, l2, self.chain.base))
        kin = self.kinematics
        if (kin.l1, kin.l2) != (l1, l2) or not np.array_equal(kin.base, self.chain.base):
            raise ValueError("the arm's kinematics must be those of its chain (link lengths and base)")
        if not np.array_equal(self.beam.gravity, self.chain.gravity):
            raise ValueError(
                f"the beam's gravity {self.beam.gravity.tolist()} differs from the links' {self.chain.gravity.tolist()}"
            )

    @property
    def hub_mass(self):
        """Mass of the hub at C [kg], carried by link 2 (the chain's tip mass)."""
        return self.chain.tip_mass

    @property
    def mesh_sizes(self):
        """The mesh sizes by the scene keys that set them (:data:`MESH_KEYS`)."""
        return {"beam.elements": self.beam_elements, "time.elements": self.time_elements}


def from_scene(scene, trajectory=None, linear_solver=None):
    """The inverse problem of an arm scene.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        A scene of ``scene.kind = "arm"``.
    trajectory : Trajectory or (casadi.SX, casadi.SX), optional
        The tool pose ``(x, y, theta)`` of P in world coordinates instead of the scene's
        ``trajectory`` table.
    linear_solver : {"march", "direct"}, optional
        Replaces ``solver.linear_solver`` for the beam's Newton iteration.

    Returns
    -------
    ArmProblem
    """
    from multibody.chain import Link, PlanarChain

    from ffcontrol.kinds.beam import KIND as BEAM

    links = [
        Link(
            scene[f"arm.link{i}.length"],
            scene[f"arm.link{i}.mass"],
            scene[f"arm.link{i}.com"],
            scene[f"arm.link{i}.inertia"],
        )
        for i in (1, 2)
    ]
    chain = PlanarChain(links, base=scene["arm.base"], gravity=scene["gravity"], tip_mass=scene["arm.hub.mass"])
    if trajectory is None:
        path, start = TablePath.from_scene(scene), tuple(scene["trajectory.start"])
    else:
        traj = as_trajectory(trajectory, 3)
        path, start = GivenPath(traj), tuple(traj.position(np.array([scene["time.start"]]))[0])
    return ArmProblem(
        scene_name=scene["scene.name"],
        chain=chain,
        hub_inertia=scene["arm.hub.inertia"],
        elbow=scene["arm.elbow"],
        singular_margin=scene["arm.singular_margin"],
        beam=BEAM.model(scene),
        beam_elements=scene["beam.elements"],
        beam_name=scene["beam.name"],
        path=path,
        start=start,
        t_start=scene["time.start"],
        t_end=scene["time.end"],
        time_elements=scene["time.elements"],
        solver=SolverOptions.from_scene(scene, **({"linear_solver": linear_solver} if linear_solver else {})),
    )


def footprint(solver, sizes):
    """The memory estimate of an arm's plan: the beam's space-time solve sets it.

    It needs neither the links nor the beam's model, so a scene is estimated without building them.

    Parameters
    ----------
    solver : ffcontrol.problem.SolverOptions
        The beam's solver options.
    sizes : dict
        The mesh sizes by the keys of :data:`MESH_KEYS` (:attr:`ArmProblem.mesh_sizes`).

    Returns
    -------
    dict
        The estimate, see :mod:`ffcontrol.footprint`.
    """
    from flexible.models.beam import PlanarBeam

    from ffcontrol.footprint import estimate_1d

    return estimate_1d(
        n_s=sizes["beam.elements"],
        n_t=sizes["time.elements"],
        m=3,
        R=PlanarBeam.space_quadrature * solver.time_quadrature,
        fields=True,
        method=solver.method,
        linear_solver=solver.linear_solver,
        n_servo=3,  # the tool's whole pose is prescribed
    )
