"""The rope (a string in d = 1, 2 or 3, the linear bar of Ex. 2.5): thesis Ex. 4.23-4.28."""

from __future__ import annotations

from collections.abc import Sequence

from flexible.models.laws import BUILTIN_LAWS, law_factory, law_names, make_law
from ffcontrol.keys import CARRIER_LIMITS, ROPE_LIMITS, Key, trajectory_keys
from ffcontrol.errors import SceneError
from ffcontrol.kinds import continuum, register

#: the rope's keys the cooperative transport and the pendulum take for their ropes
SHARED = ("rope.law", "rope.law_parameters", "rope.EA", "rope.rhoA", "rope.L", "rope.elements", "rope.carrier.mass")


class _LawNames(Sequence):
    """The choices of ``rope.law``: the laws known when a scene is read, a plugin's included."""

    documented = tuple(BUILTIN_LAWS)

    def __getitem__(self, index):
        return law_names()[index]

    def __len__(self):
        return len(law_names())

    def __contains__(self, value):
        # a built-in law is known without reading the installed packages' entry points
        return value in self.documented or value in law_names()


def check_law(scene):
    """Make the rope's law once, so that a bad parameter or a broken plugin is refused with the scene.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        A scene with a rope (``rope.law``, ``rope.law_parameters``, ``rope.EA``).

    Raises
    ------
    ffcontrol.scene.SceneError
        An unknown law or a plugin that cannot be loaded (under ``rope.law``),
        or a law that cannot be made with these parameters (under
        ``rope.law_parameters``, or ``rope.law`` without parameters).
    """
    try:
        law_factory(scene["rope.law"])
    except ValueError as exc:
        raise SceneError(f"rope.law: {exc}") from None
    try:
        make_law(scene["rope.law"], scene["rope.EA"], **scene["rope.law_parameters"])
    except ValueError as exc:
        raise SceneError(f"{'rope.law_parameters' if scene['rope.law_parameters'] else 'rope.law'}: {exc}") from None


KEYS = [
    Key("rope.name", "str", "rope", "Name of the rope in result keys (`<name>.x`, `<name>.fx`).", identifier=True),
    Key(
        "rope.law",
        "choice",
        "hyperelastic",
        "Constitutive law: (2.7) hyperelastic, (2.8) linear, or a law an installed plugin adds (docs/extending.md).",
        choices=_LawNames(),
    ),
    Key(
        "rope.law_parameters",
        "table",
        {},
        "The law's own parameters by name: a table of numbers (`c = 2.0` "
        "under `[rope.law_parameters]`, or `--set rope.law_parameters.c=2.0`); the built-in laws have none.",
    ),
    Key("rope.EA", "float", None, "Axial stiffness.", "N", required=True, positive=True),
    Key("rope.rhoA", "float", None, "Mass per unit reference length.", "kg/m", required=True, positive=True),
    Key("rope.L", "float", None, "Reference (unstretched) length.", "m", required=True, positive=True),
    Key(
        "rope.elements",
        "int",
        None,
        "Space-time elements along s (n_s); for a pendulum the segments of its point-mass chain.",
        required=True,
        minimum=1,
    ),
    Key(
        "rope.anchor",
        "vector",
        None,
        "Position of the actuated end s = 0 at t = time.start (origin = equilibrium); default the origin.",
        "m",
    ),
    Key(
        "rope.direction",
        "vector",
        None,
        "Direction of the unstretched rope that starts the "
        "equilibrium iteration; default along the resultant load, else +x.",
        "",
    ),
    Key(
        "rope.end.kind",
        "choice",
        "free",
        "Condition at s = L: `free`, point `mass` (2.13) or prescribed `force` (Rem. 2.3).",
        choices=("free", "mass", "force"),
    ),
    Key(
        "rope.end.mass",
        "float",
        None,
        "Point mass at s = L.",
        "kg",
        required=True,
        positive=True,
        when={"rope.end.kind": ("mass",)},
    ),
    *trajectory_keys("rope.end.force", "N", force=True),
    Key(
        "rope.carrier.mass",
        "float",
        None,
        "Mass of the carrier (crane trolley, winch carriage, drone) that moves the rope's top (in a "
        "transport, each rope's): the result adds its path, velocity, acceleration and drive force "
        "`<rope>.carrier.x`, `.v`, `.a`, `.f` (docs/usage.md); 0 for a massless one.",
        "kg",
        nonnegative=True,
    ),
]


def attach_carrier(rope_plan, scene):
    """Give a rope plan the carrier of ``rope.carrier.mass`` (:mod:`ffcontrol.carrier`), if the scene has one.

    Parameters
    ----------
    rope_plan : ffcontrol.planner.ContinuumPlan
        A rope's plan (of a rope scene, or one of a transport's); its ``carrier`` is set.
    scene : ffcontrol.scene.Scene
    """
    mass = scene.get("rope.carrier.mass")
    if mass is not None:
        from ffcontrol.carrier import Carrier

        rope_plan.carrier = Carrier.of(rope_plan, mass, scene["gravity"])


# the force keys of the end only apply to a force end
for _k in KEYS:
    if _k.path.startswith("rope.end.force."):
        _k.when = {"rope.end.kind": ("force",), **_k.when}


class Rope(continuum.Continuum):
    """A string in d = 1, 2 or 3, or the linear bar: a one-dimensional continuum planned in space-time.

    Registered as ``scene.kind = "rope"``; the methods are those of :class:`~ffcontrol.kinds.continuum.Continuum`.
    """

    name = "rope"
    summary = "a `rope` (a string in d = 1, 2 or 3; the bar of Ex. 2.5)"
    tables = ("rope",)
    infer_rank = 1000  # what a scene is when no other kind claims it
    tolerance = 0.03
    nodal_fields = ("x", "y", "z")  # the first d of them, for a plan that does not name its fields
    uses = continuum.Continuum.uses + ROPE_LIMITS + CARRIER_LIMITS
    perturbable = ("rope.EA", "rope.rhoA", "rope.L", "rope.end.mass")

    def plan(self, scene, workers=None, executor=None, **options):
        result = super().plan(scene, workers=workers, executor=executor, **options)
        attach_carrier(result, scene)
        return result

    def limit_measures(self, plan):
        from ffcontrol.limits import rope_measures

        return rope_measures(plan)

    def keys(self):
        return KEYS

    def claims(self, data, flat):
        return True

    def validate(self, scene):
        if scene.get("trajectory.origin") == "absolute" and scene.get("rope.anchor") is not None:
            raise SceneError(
                "rope.anchor: does not apply when trajectory.origin = 'absolute' "
                "(the rope hangs above trajectory.start)"
            )
        if scene.get("trajectory.kind") == "arc" and scene.dim != 2:
            raise SceneError(f"trajectory.kind: an arc needs a planar scene (gravity has {scene.dim} components)")
        check_law(scene)

    # -- the continuum's part of the planner (ffcontrol.planner) --------------------------------
    def model(self, scene, end_force=None):
        """The model of a rope scene.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        end_force : Trajectory, optional
            The prescribed force at s = L of a ``force`` end, in place of the scene's ``rope.end.force`` table.

        Returns
        -------
        flexible.models.string.String
        """
        from ffcontrol.problem import build_trajectory
        from flexible.models.base import EndCondition
        from flexible.models.string import String

        kind = scene["rope.end.kind"]
        force = None
        if kind == "force":
            force = (
                end_force
                if end_force is not None
                else build_trajectory(scene, "rope.end.force", scene["rope.end.force.start"], scene["gravity"])
            )
        end = EndCondition(kind, mass=scene.get("rope.end.mass") or 0.0, force=force)
        return String(
            scene["rope.EA"],
            scene["rope.rhoA"],
            scene["rope.L"],
            scene["gravity"],
            law=scene["rope.law"],
            end=end,
            law_parameters=scene["rope.law_parameters"],
        )

    def components(self, scene):
        """Every field is servo-constrained at s = L and actuated at s = 0.

        Parameters
        ----------
        scene : Scene
            The loaded scene.

        Returns
        -------
        servo, actuated : list of int
            The indices of the servo-constrained fields at s = L and of the actuated components at s = 0.
        """
        return list(range(scene.dim)), list(range(scene.dim))

    def equilibrium_options(self, scene, actuated):
        """How the static equilibrium starts: at the anchor, along the given direction.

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
        return {"anchor": scene["rope.anchor"], "direction": scene["rope.direction"]}

    def component_stats(self, servo, actuated):
        """A rope adds nothing to the plan's statistics.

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
        return {}

    def actuation_names(self, model):
        """The names of the actuation components: the force on s = 0 along each axis.

        Parameters
        ----------
        model : flexible.models.string.String
            The model of the scene (:meth:`model`).

        Returns
        -------
        list of str
            ``fx``, ``fy``, ``fz`` up to the dimension.
        """
        return [f"f{c}" for c in "xyz"[: model.n_fields]]

    def positions(self, model):
        """How many of the nodal fields are positions: all of them.

        Parameters
        ----------
        model : flexible.models.string.String
            The model of the scene (:meth:`model`).

        Returns
        -------
        int
        """
        return model.n_fields

    def end_mass(self, model):
        """The point mass at s = L.

        Parameters
        ----------
        model : flexible.models.string.String
            The model of the scene (:meth:`model`).

        Returns
        -------
        float
            In kg; 0 unless the end is a ``mass`` end.
        """
        return model.end.mass

    def model_line(self, prep):
        """The check's line about the model of a prepared rope.

        Parameters
        ----------
        prep : dict
            The prepared scene (:func:`ffcontrol.planner.prepare`).

        Returns
        -------
        str
        """
        model, m = prep["model"], prep["model"].n_fields
        return (
            f"  rope '{prep['name']}': d = {m}, law {model.law}, end {model.end.kind}, "
            f"equilibrium length {prep['length0']:.4f} m, stretch {prep['stretch0'].min():.4g} .. "
            f"{prep['stretch0'].max():.4g}"
        )

    def footprint(self, scene, sizes, parallel=None):
        from flexible.models.string import String

        m = scene.dim
        return continuum.footprint(scene, sizes, "rope.elements", m, False, String.space_quadrature, m)

    def verify(self, plan, options):
        from ffcontrol.verify.rope import verify_rope

        return verify_rope(plan, options)


KIND = register(Rope())
