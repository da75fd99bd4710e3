"""The planar geometrically exact beam (Simo-Reissner, thesis Ex. 2.11): Ex. 4.29 and 4.30."""

from __future__ import annotations

from ffcontrol.errors import SceneError
from ffcontrol.keys import BEAM_LIMITS, Key
from ffcontrol.kinds import continuum, register

KEYS = [
    Key("beam.name", "str", "beam", "Name of the beam in result keys (`<name>.x`, `<name>.m`).", identifier=True),
    Key("beam.EA", "float", None, "Axial stiffness (2.57).", "N", required=True, positive=True),
    Key(
        "beam.GA",
        "pair",
        None,
        "Shear stiffness; a spatial beam takes one per cross-section axis (y, z) or one for both.",
        "N",
        required=True,
        positive=True,
    ),
    Key(
        "beam.EI",
        "pair",
        None,
        "Bending stiffness; a spatial beam takes one about each cross-section axis (y, z) or one for both.",
        "N m^2",
        required=True,
        positive=True,
    ),
    Key("beam.rhoA", "float", None, "Mass per unit reference length.", "kg/m", required=True, positive=True),
    Key(
        "beam.rhoI",
        "pair",
        None,
        "Rotary inertia of the cross-section per unit reference length; a spatial beam takes one about each "
        "cross-section axis (y, z) or one for both.",
        "kg m",
        required=True,
        positive=True,
    ),
    Key(
        "beam.L",
        "float",
        None,
        "Reference length of the straight, stress-free beam.",
        "m",
        required=True,
        positive=True,
    ),
    Key("beam.elements", "int", None, "Space-time elements along s (n_s).", required=True, minimum=1),
    Key(
        "beam.anchor",
        "vector",
        [0.0, 0.0, 0.0],
        "Pose (x, y, theta) of the actuated end s = 0 at t = time.start (origin = equilibrium).",
        "m, m, rad",
    ),
    Key(
        "beam.servo",
        "names",
        ["x", "y", "theta"],
        "Fields of s = L that follow the trajectory; the others are free.",
        choices=("x", "y", "theta"),
    ),
    Key(
        "beam.actuation",
        "names",
        ["fx", "fy", "m"],
        "Actuated components at s = 0, as many as servo fields; the others carry no load there.",
        choices=("fx", "fy", "m"),
    ),
    Key("beam.end.mass", "float", 0.0, "Mass of a rigid body at s = L.", "kg", nonnegative=True),
    Key(
        "beam.end.inertia",
        "inertia",
        0.0,
        "Rotational inertia of that body about the beam end; a spatial beam takes the 3 x 3 tensor in the "
        "frame of the beam's end cross-section (axis first), or one number for an isotropic body.",
        "kg m^2",
    ),
]
#: the components of the actuation at s = 0: the force (fx, fy) and the torque m on the beam
ACTUATION = ("fx", "fy", "m")
#: the beam's keys the arm takes for its flexible link (it is clamped and servo-constrained whole)
SHARED = tuple(k.path for k in KEYS if k.path not in ("beam.anchor", "beam.servo", "beam.actuation"))


class Beam(continuum.Continuum):
    """The planar geometrically exact beam: a one-dimensional continuum with fields x, y and theta,
    planned in space-time.

    Registered as ``scene.kind = "beam"``; the methods are those of :class:`~ffcontrol.kinds.continuum.Continuum`.
    """

    name = "beam"
    summary = "a planar `beam` (geometrically exact, Ex. 2.11)"
    verify_unit = "beam elements"
    tables = ("beam",)
    infer_rank = 50
    tolerance = 0.05
    uses = continuum.Continuum.uses + BEAM_LIMITS
    perturbable = ("beam.EA", "beam.GA", "beam.EI", "beam.rhoA", "beam.rhoI", "beam.L", "beam.end.mass")

    def limit_measures(self, plan):
        from ffcontrol.limits import end_load_measures

        return end_load_measures(plan, forces=2)

    nodal_fields = ("x", "y", "theta")  # the cross-section angle tells a beam from a rope

    def keys(self):
        return KEYS

    def fields(self, flat):
        return 3  # x, y and the angle of the cross-section

    def validate(self, scene):
        if len(scene["gravity"]) != 2:
            raise SceneError(
                f"gravity: a planar beam needs 2 components (got {len(scene['gravity'])}; three select the "
                f"spatial beam, scene.kind = 'beam3d')"
            )
        for key, what in (
            ("beam.GA", "shear stiffness"),
            ("beam.EI", "bending stiffness"),
            ("beam.rhoI", "rotary inertia"),
        ):
            if isinstance(scene[key], list):
                raise SceneError(f"{key}: a planar beam has one {what} (got {scene[key]!r})")
        if isinstance(scene["beam.end.inertia"], list):
            raise SceneError("beam.end.inertia: a planar beam's end body has one moment of inertia (got a tensor)")
        if len(scene["beam.servo"]) != len(scene["beam.actuation"]):
            raise SceneError(
                f"beam.actuation: {len(scene['beam.servo'])} servo fields need as many actuated "
                f"components (got {len(scene['beam.actuation'])})"
            )
        if scene.get("trajectory.kind") == "helix":
            raise SceneError("trajectory.kind: a helix needs a 3-D rope scene")

    # -- the continuum's part of the planner (ffcontrol.planner) --------------------------------
    def model(self, scene, end_force=None):
        """The model of a beam scene.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        end_force : Trajectory, optional
            Not used: a beam's end carries no prescribed force.

        Returns
        -------
        flexible.models.beam.PlanarBeam
        """
        from flexible.models.beam import PlanarBeam

        return PlanarBeam(
            scene["beam.EA"],
            scene["beam.GA"],
            scene["beam.EI"],
            scene["beam.rhoA"],
            scene["beam.rhoI"],
            scene["beam.L"],
            gravity=scene["gravity"],
            end_mass=scene["beam.end.mass"],
            end_inertia=scene["beam.end.inertia"],
        )

    def components(self, scene):
        """The fields ``beam.servo`` constrains at s = L and the components ``beam.actuation`` drives at s = 0.

        Parameters
        ----------
        scene : Scene
            The loaded scene.

        Returns
        -------
        servo, actuated : list of int
            The indices of the servo-constrained fields at s = L and of the actuated components at s = 0.
        """
        from flexible.models.beam import COMPONENTS

        servo = sorted(COMPONENTS.index(c) for c in scene["beam.servo"])
        actuated = sorted(ACTUATION.index(c) for c in scene["beam.actuation"])
        return servo, actuated

    def equilibrium_options(self, scene, actuated):
        """The equilibrium holds the anchor pose in the actuated components.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        actuated : list of int
            The indices of the actuated components at s = 0.

        Returns
        -------
        dict
            Keyword arguments of the model's static equilibrium.
        """
        return {"anchor": scene["beam.anchor"], "held": actuated}

    def component_stats(self, servo, actuated):
        """The names of the servo fields and of the actuated components, for the plan's statistics.

        Parameters
        ----------
        servo : list of int
            The indices of the servo-constrained fields at s = L.
        actuated : list of int
            The indices of the actuated components at s = 0.

        Returns
        -------
        dict
            Entries added to the plan's statistics.
        """
        from flexible.models.beam import COMPONENTS

        return {"servo": [COMPONENTS[c] for c in servo], "actuation": [ACTUATION[c] for c in actuated]}

    def actuation_names(self, model):
        """The names of the actuation components at s = 0.

        Parameters
        ----------
        model : flexible.models.beam.PlanarBeam
            The model of the scene (:meth:`model`).

        Returns
        -------
        list of str
            ``fx``, ``fy`` (N) and ``m`` (N m).
        """
        return list(ACTUATION)

    def positions(self, model):
        """How many of the nodal fields are positions: x and y of x, y, theta.

        Parameters
        ----------
        model : flexible.models.beam.PlanarBeam
            The model of the scene (:meth:`model`).

        Returns
        -------
        int
        """
        return 2

    def end_mass(self, model):
        """The mass of the rigid body at s = L.

        Parameters
        ----------
        model : flexible.models.beam.PlanarBeam
            The model of the scene (:meth:`model`).

        Returns
        -------
        float
            In kg.
        """
        return model.end_mass

    def model_line(self, prep):
        """The check's line about the model of a prepared beam.

        Parameters
        ----------
        prep : dict
            The prepared scene (:func:`ffcontrol.planner.prepare`).

        Returns
        -------
        str
        """
        from flexible.models.beam import COMPONENTS

        model = prep["model"]
        return (
            f"  beam '{prep['name']}': planar, EA {model.EA:g}, GA {model.GA:g}, EI {model.EI:g}, end mass "
            f"{model.end_mass:g}; servo {[COMPONENTS[c] for c in prep['servo_components']]}, actuation "
            f"{[ACTUATION[c] for c in prep['actuated_components']]}; axial stretch "
            f"{prep['stretch0'].min():.4g} .. {prep['stretch0'].max():.4g}"
        )

    def footprint(self, scene, sizes, parallel=None):
        from flexible.models.beam import PlanarBeam

        return continuum.footprint(
            scene, sizes, "beam.elements", 3, True, PlanarBeam.space_quadrature, len(scene["beam.servo"])
        )

    def verify(self, plan, options):
        from ffcontrol.verify.beam import verify_beam

        return verify_beam(plan, options)


KIND = register(Beam())
