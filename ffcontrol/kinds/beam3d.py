"""The spatial geometrically exact beam (Simo-Reissner, thesis Sec. 2.2): its tip on a prescribed pose in space.

A scene with a ``[beam]`` table and a gravity vector of three components is a spatial beam. It shares the
planar beam's keys (``beam.EA``, ``beam.GA``, ... where ``GA``, ``EI`` and ``rhoI`` may give one value per
cross-section axis) and adds the torsion (``beam.GJ``, ``beam.rhoJ``). The tip follows the ``[pose]`` table
(:mod:`ffcontrol.rigid_motion`), its position and its orientation; the actuator at ``s = 0`` applies a
force and a moment, six components in the world frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffcontrol.errors import SceneError
from ffcontrol.keys import BEAM_LIMITS, CONTINUUM_1D, GRAVITY, PLANNED, POSE, SPACE_TIME, Key
from ffcontrol.kinds import beam, continuum, register

KEYS = [
    Key("beam.GJ", "float", None, "Torsional stiffness of a spatial beam.", "N m^2", required=True, positive=True),
    Key(
        "beam.rhoJ",
        "float",
        None,
        "Polar rotary inertia of a spatial beam's cross-section per unit reference length.",
        "kg m",
        required=True,
        positive=True,
    ),
]
#: the six components the actuator applies at s = 0, in the world frame: force (N) and moment (N m)
ACTUATION = ("fx", "fy", "fz", "mx", "my", "mz")
#: the planar beam's keys a spatial beam takes (it has no partial servo: its tip pose is prescribed whole)
TAKEN = tuple(k.path for k in beam.KEYS if k.path not in ("beam.servo", "beam.actuation"))


@dataclass(frozen=True)
class TipPose:
    """The tip's prescribed pose as a path of the beam's fields: the ``[pose]`` motion from where the tip rests.

    Parameters
    ----------
    motion : ffcontrol.problem.PosePath
        The ``[pose]`` table in rotation-vector form.
    """

    motion: object

    def __call__(self, start):
        """The trajectory ``(x, psi)`` of ``s = L`` that starts at rest at the fields ``start``.

        Parameters
        ----------
        start : array_like, shape (6,)
            The tip's position [m] and rotation vector at ``time.start``.

        Returns
        -------
        ffcontrol.trajectories.Trajectory
        """
        from flexible.models.beam3d import rotation_matrix

        start = np.asarray(start, float)
        return self.motion(start[:3], rotation_matrix(start[3:]))


class Beam3D(continuum.Continuum):
    """The spatial geometrically exact beam: fields x, y, z and the rotation vector of the cross-section,
    planned in space-time with its tip pose prescribed.

    Registered as ``scene.kind = "beam3d"``; the methods are those of
    :class:`~ffcontrol.kinds.continuum.Continuum`.
    """

    name = "beam3d"
    summary = "a spatial `beam3d` (geometrically exact, Sec. 2.2), its tip pose prescribed"
    uses = GRAVITY + PLANNED + SPACE_TIME + CONTINUUM_1D + POSE + TAKEN + BEAM_LIMITS
    motion_keys = ("pose.t0", "pose.tf")
    perturbable = beam.Beam.perturbable + ("beam.GJ", "beam.rhoJ")

    def limit_measures(self, plan):
        from ffcontrol.limits import end_load_measures

        return end_load_measures(plan, forces=3)

    verify_unit = "beam elements"
    tables = ("beam",)
    verify_modules = ("exudyn", "ffcontrol.verify.beam3d")
    infer_rank = 45  # before the planar beam, which claims the [beam] table too
    tolerance = 0.06  # about three times the worst example's 2.0 % (beam3d_planar, docs/beam3d.md)
    nodal_fields = ("x", "y", "z", "psi_x", "psi_y", "psi_z")
    page_family = "ffcontrol.viz.beam3d_page"

    @property
    def table(self):
        """Its keys are the planar beam's table, ``[beam]``."""
        return "beam"

    def keys(self):
        return KEYS

    def claims(self, data, flat):
        g = flat.get("gravity")
        return "beam" in data and isinstance(g, list) and len(g) == 3

    def fields(self, flat):
        return 6  # the position and the rotation vector of the cross-section

    def validate(self, scene):
        if len(scene["gravity"]) != 3:
            raise SceneError(f"gravity: a spatial beam needs 3 components (got {len(scene['gravity'])})")
        if not scene["pose.tf"] > scene["pose.t0"]:
            raise SceneError(f"pose.tf: must be greater than pose.t0 (got {scene['pose.tf']!r})")
        if scene["solver.method"] == "moc":
            raise SceneError("solver.method: the method of characteristics has no spatial beam; use stfem-recursive")

    # -- the continuum's part of the planner ----------------------------------------------------
    def model(self, scene, end_force=None):
        """The model of a spatial beam scene.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        end_force : Trajectory, optional
            Not used: a beam's end carries no prescribed force.

        Returns
        -------
        flexible.models.beam3d.SpatialBeam
        """
        from flexible.models.beam3d import SpatialBeam

        J = scene["beam.end.inertia"]
        return SpatialBeam(
            scene["beam.EA"],
            scene["beam.GA"],
            scene["beam.EI"],
            scene["beam.GJ"],
            scene["beam.rhoA"],
            scene["beam.rhoI"],
            scene["beam.rhoJ"],
            scene["beam.L"],
            gravity=scene["gravity"],
            end_mass=scene["beam.end.mass"],
            end_inertia=np.asarray(J, float) if isinstance(J, list) else float(J) * np.eye(3),
        )

    def servo_path(self, scene, model, trajectory=None):
        """The tip's pose: the ``[pose]`` motion from where the equilibrium holds the tip.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        model : flexible.models.beam3d.SpatialBeam
            Its model.
        trajectory : Trajectory, optional
            The tip's fields ``(x, psi)`` over time instead, absolute.

        Returns
        -------
        path : callable
        start : tuple of float or None
        """
        from ffcontrol.problem import GivenPath, PosePath, as_trajectory

        if trajectory is not None:
            traj = as_trajectory(trajectory, model.n_fields)
            return GivenPath(traj), tuple(traj.position(np.array([scene["time.start"]]))[0])
        return TipPose(PosePath.from_scene(scene, form="rotation_vector")), None

    def components(self, scene):
        """All six fields are prescribed at ``s = L`` and all six components actuated at ``s = 0``.

        Parameters
        ----------
        scene : Scene
            The loaded scene.

        Returns
        -------
        servo, actuated : list of int
        """
        return list(range(6)), list(range(6))

    def equilibrium_options(self, scene, actuated):
        """The equilibrium holds the anchor pose of ``s = 0``.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        actuated : list of int
            The actuated components.

        Returns
        -------
        dict
            Keyword arguments of the model's static equilibrium.
        """
        # the shared key's default is the planar (x, y, theta) = 0: here the origin, unturned
        anchor = np.zeros(6)
        anchor[: len(scene["beam.anchor"])] = scene["beam.anchor"]
        return {"anchor": anchor.tolist(), "held": actuated}

    def component_stats(self, servo, actuated):
        """The names of the servo fields and of the actuated components, for the plan's statistics.

        Parameters
        ----------
        servo, actuated : list of int
            Their indices.

        Returns
        -------
        dict
        """
        from flexible.models.beam3d import COMPONENTS

        return {"servo": [COMPONENTS[c] for c in servo], "actuation": [ACTUATION[c] for c in actuated]}

    def actuation_names(self, model):
        """The names of the six actuation components at ``s = 0``.

        Parameters
        ----------
        model : flexible.models.beam3d.SpatialBeam

        Returns
        -------
        list of str
        """
        return list(ACTUATION)

    def positions(self, model):
        """Three of the six nodal fields are positions.

        Parameters
        ----------
        model : flexible.models.beam3d.SpatialBeam

        Returns
        -------
        int
        """
        return 3

    def end_mass(self, model):
        """The mass of the rigid body at ``s = L`` [kg].

        Parameters
        ----------
        model : flexible.models.beam3d.SpatialBeam

        Returns
        -------
        float
        """
        return model.end_mass

    def model_line(self, prep):
        """The check's line about the model of a prepared spatial beam.

        Parameters
        ----------
        prep : dict
            The prepared problem (:func:`ffcontrol.planner.prepare_problem`).

        Returns
        -------
        str
        """
        m = prep["model"]
        return (
            f"  beam '{prep['name']}': spatial, EA {m.EA:g}, GA {m.GA2:g}/{m.GA3:g}, EI {m.EI2:g}/{m.EI3:g}, "
            f"GJ {m.GJ:g}, end mass {m.end_mass:g}; the tip pose prescribed, force and moment actuated; "
            f"axial stretch {prep['stretch0'].min():.4g} .. {prep['stretch0'].max():.4g}"
        )

    def verify(self, plan, options):
        from ffcontrol.verify.beam3d import verify_beam3d

        return verify_beam3d(plan, options)

    def write_figures(self, plan, directory, snapshots=9):
        from ffcontrol.viz.beam3d_figures import write_beam3d_plots

        return write_beam3d_plots(plan, directory, snapshots=snapshots)

    def footprint(self, scene, sizes, parallel=None):
        from flexible.models.beam3d import SpatialBeam

        return continuum.footprint(scene, sizes, "beam.elements", 6, True, SpatialBeam.space_quadrature, 6)


KIND = register(Beam3D())
