"""Scene files: the whole problem in one TOML file, validated key by key.

A scene is flattened into dotted keys (``rope.EA``, ``time.end`` ...).  The
schema below is the single source of truth for keys, types, units,
defaults and which keys apply to which kinds; ``docs/scenes.md`` lists it
(:func:`schema_markdown` generates its table).  Every error is a
:class:`SceneError` whose one-line message starts with the offending key.
"""

from __future__ import annotations

import difflib
import ipaddress
import json
import math
import re
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ffcontrol.errors import InputError
from flexible.models.laws import BUILTIN_LAWS, law_factory, law_names, make_law


class SceneError(InputError):
    """A scene file or override is invalid; the message names the key."""


@dataclass
class Key:
    """One scene key: its type, default, unit and meaning."""

    path: str
    kind: str                    # float, int, bool, str, choice, vector, vector3, table (of floats)
    default: object = None
    doc: str = ""
    unit: str = ""
    required: bool = False
    choices: tuple = ()
    positive: bool = False
    nonnegative: bool = False
    minimum: float | None = None
    maximum: float | None = None
    when: dict = field(default_factory=dict)   # other key -> allowed values


class _LawNames(Sequence):
    """The choices of ``rope.law``: the laws known when a scene is read, a plugin's included."""

    documented = tuple(BUILTIN_LAWS)

    def __getitem__(self, index):
        return law_names()[index]

    def __len__(self):
        return len(law_names())


# Numbers are SI; a magnitude beyond LARGEST, or a positive quantity (a stiffness, a length, a mass ...)
# below SMALLEST, is a typo or a unit slip, and would only overflow or divide by zero further on.
LARGEST, SMALLEST = 1e12, 1e-12
# a polynomial profile of degree 2k + 1; beyond, it is all but a step
MAX_SMOOTHNESS = 20


def _trajectory_keys(prefix, unit, force=False):
    what = "force" if force else "trajectory"
    kinds = ("constant", "line") if force else ("constant", "line", "helix", "arc")
    keys = [
        Key(f"{prefix}.kind", "choice", "constant", f"Shape of the {what}; `constant` stays at rest "
            "(a plan given a trajectory in Python needs no table).",
            choices=kinds),
        Key(f"{prefix}.profile", "choice", "smooth_step",
            "Time profile y(t) from 0 to 1: `smooth_step` (4.101, C1), `composite_step` "
            "(4.105, C3), `polynomial` (rest-to-rest polynomial, C^smoothness).",
            choices=("smooth_step", "composite_step", "polynomial"),
            when={f"{prefix}.kind": ("line", "helix", "arc")}),
        Key(f"{prefix}.t0", "float", None, "Start of the motion.", "s", required=True,
            when={f"{prefix}.kind": ("line", "helix", "arc")}),
        Key(f"{prefix}.tf", "float", None, "End of the motion.", "s", required=True,
            when={f"{prefix}.kind": ("line", "helix", "arc")}),
        Key(f"{prefix}.smoothness", "int", 3, "Vanishing derivatives at both ends (polynomial).",
            minimum=1, maximum=MAX_SMOOTHNESS, when={f"{prefix}.profile": ("polynomial",)}),
        Key(f"{prefix}.displacement", "vector", None, f"Change of the {what} from start to end (line).",
            unit, required=True, when={f"{prefix}.kind": ("line",)}),
    ]
    if force:
        keys.insert(1, Key(f"{prefix}.start", "vector", None, "Force at the start (and all along for constant).",
                           unit, required=True))
        return keys
    keys += [
        Key(f"{prefix}.origin", "choice", "equilibrium",
            "`equilibrium`: the path starts at the equilibrium position of the tracked end (the rope "
            "hangs from `rope.anchor`); `absolute`: it starts at `trajectory.start` and the rope hangs above it.",
            choices=("equilibrium", "absolute")),
        Key(f"{prefix}.start", "vector", None, "Start point of the path (origin = absolute only).", unit,
            required=True, when={f"{prefix}.origin": ("absolute",)}),
        Key(f"{prefix}.radius", "float", 1.0, "Helix radius (4.103).", unit, positive=True,
            when={f"{prefix}.kind": ("helix",)}),
        Key(f"{prefix}.turns", "float", 1.0, "Helix turns.", positive=True, when={f"{prefix}.kind": ("helix",)}),
        Key(f"{prefix}.height", "float", 5.0, "Rise of the helix along its axis (z_f of (4.103)).", unit,
            when={f"{prefix}.kind": ("helix",)}),
        Key(f"{prefix}.axis", "vector", None, "Helix axis; default against gravity.",
            when={f"{prefix}.kind": ("helix",)}),
        Key(f"{prefix}.center", "vector2", None, "Centre of the arc (planar scenes; the end moves on the "
            "circle through its start, a beam end turns with it, (4.104)).", unit, required=True,
            when={f"{prefix}.kind": ("arc",)}),
        Key(f"{prefix}.sweep", "float", None, "Angle the arc turns through, counter-clockwise.", "rad",
            required=True, when={f"{prefix}.kind": ("arc",)}),
        Key(f"{prefix}.noise.amplitude", "float", 0.0,
            "Seeded random perturbation of the path inside [t0, tf] (Rem. 4.28); 0 = none.", unit,
            nonnegative=True),
        Key(f"{prefix}.noise.seed", "int", 0, "Seed of the perturbation (of numpy's random generator).",
            nonnegative=True),
        Key(f"{prefix}.noise.spacing", "float", 0.5, "Knot spacing of the perturbation spline.", "s",
            positive=True),
    ]
    return keys


SCHEMA = [
    Key("scene.name", "str", None, "Name used in plots and the summary; default the file name."),
    Key("scene.description", "str", "", "Free text."),
    Key("scene.kind", "choice", None, "What is planned: a `rope` (string, bar), a planar `beam`, the "
        "cooperative `transport` of a rigid body by four ropes, or the rotational `arm` of Sec. 5.2 (two rigid "
        "links and a beam); the discrete examples of Ch. 3, the overhead `crane` (Ex. 3.11, 3.17, 3.22) and "
        "the oscillator on a `carriage` (Ex. 3.15); or what is simulated forward without actuation: the "
        "`pendulum` of Ex. 5.2 (`ffcontrol simulate`); the plane-stress `membrane` of Ex. 4.31; default from the "
        "tables present.",
        choices=("rope", "beam", "transport", "arm", "membrane", "crane", "carriage", "pendulum")),
    Key("gravity", "vector", [0.0, -9.81],
        "Gravitational acceleration; its length (1, 2 or 3) is the spatial dimension d.", "m/s^2"),
    Key("time.start", "float", 0.0, "Start of the time window.", "s"),
    Key("time.end", "float", None, "End of the time window.", "s", required=True),
    Key("time.elements", "int", None, "Space-time elements along t (n_t).", required=True, minimum=1),
    Key("rope.name", "str", "rope", "Name of the rope in result keys (`<name>.x`, `<name>.fx`)."),
    Key("rope.law", "choice", "hyperelastic", "Constitutive law: (2.7) hyperelastic, (2.8) linear, or a law "
        "an installed plugin adds (docs/extending.md).", choices=_LawNames()),
    Key("rope.law_parameters", "table", {}, "The law's own parameters by name: a table of numbers (`c = 2.0` "
        "under `[rope.law_parameters]`, or `--set rope.law_parameters.c=2.0`); the built-in laws have none."),
    Key("rope.EA", "float", None, "Axial stiffness.", "N", required=True, positive=True),
    Key("rope.rhoA", "float", None, "Mass per unit reference length.", "kg/m", required=True, positive=True),
    Key("rope.L", "float", None, "Reference (unstretched) length.", "m", required=True, positive=True),
    Key("rope.elements", "int", None, "Space-time elements along s (n_s); for a pendulum the segments of "
        "its point-mass chain.", required=True, minimum=1),
    Key("rope.anchor", "vector", None, "Position of the actuated end s = 0 at t = time.start "
        "(origin = equilibrium); default the origin.", "m"),
    Key("rope.direction", "vector", None, "Direction of the unstretched rope that starts the "
        "equilibrium iteration; default along the resultant load, else +x.", ""),
    Key("rope.end.kind", "choice", "free", "Condition at s = L: `free`, point `mass` (2.13) or "
        "prescribed `force` (Rem. 2.3).", choices=("free", "mass", "force")),
    Key("rope.end.mass", "float", None, "Point mass at s = L.", "kg", required=True, positive=True,
        when={"rope.end.kind": ("mass",)}),
    *_trajectory_keys("rope.end.force", "N", force=True),
    Key("beam.name", "str", "beam", "Name of the beam in result keys (`<name>.x`, `<name>.m`)."),
    Key("beam.EA", "float", None, "Axial stiffness (2.57).", "N", required=True, positive=True),
    Key("beam.GA", "float", None, "Shear stiffness.", "N", required=True, positive=True),
    Key("beam.EI", "float", None, "Bending stiffness.", "N m^2", required=True, positive=True),
    Key("beam.rhoA", "float", None, "Mass per unit reference length.", "kg/m", required=True, positive=True),
    Key("beam.rhoI", "float", None, "Rotary inertia per unit reference length.", "kg m", required=True,
        positive=True),
    Key("beam.L", "float", None, "Reference length of the straight, stress-free beam.", "m", required=True,
        positive=True),
    Key("beam.elements", "int", None, "Space-time elements along s (n_s).", required=True, minimum=1),
    Key("beam.anchor", "vector", [0.0, 0.0, 0.0], "Pose (x, y, theta) of the actuated end s = 0 at "
        "t = time.start (origin = equilibrium).", "m, m, rad"),
    Key("beam.servo", "names", ["x", "y", "theta"], "Fields of s = L that follow the trajectory; the "
        "others are free.", choices=("x", "y", "theta")),
    Key("beam.actuation", "names", ["fx", "fy", "m"], "Actuated components at s = 0, as many as servo "
        "fields; the others carry no load there.", choices=("fx", "fy", "m")),
    Key("beam.end.mass", "float", 0.0, "Mass of a rigid body at s = L.", "kg", nonnegative=True),
    Key("beam.end.inertia", "float", 0.0, "Rotational inertia of that body about the beam end.", "kg m^2",
        nonnegative=True),
    Key("arm.base", "vector2", [0.0, 0.0], "Position of joint A, the fixed end of link 1.", "m"),
    *[k for i in (1, 2) for k in (
        Key(f"arm.link{i}.length", "float", None, f"Distance from joint {'AB'[i - 1]} to joint {'BC'[i - 1]}.",
            "m", required=True, positive=True),
        Key(f"arm.link{i}.mass", "float", None, f"Mass of link {i}.", "kg", required=True, positive=True),
        Key(f"arm.link{i}.com", "float", None, f"Centre of mass of link {i} on its axis, from joint "
            f"{'AB'[i - 1]}; default the middle.", "m"),
        Key(f"arm.link{i}.inertia", "float", None, f"Moment of inertia of link {i} about its centre of mass; "
            "default a slender uniform rod, m l^2 / 12.", "kg m^2", nonnegative=True))],
    Key("arm.hub.mass", "float", 0.0, "Mass of the hub at C that clamps the beam (carried by link 2).", "kg",
        nonnegative=True),
    Key("arm.hub.inertia", "float", 0.0, "Moment of inertia of the hub about C (turns with the beam's clamp).",
        "kg m^2", nonnegative=True),
    Key("arm.elbow", "choice", "up", "Branch of the inverse kinematics (5.15): `up` puts joint B on the left "
        "of the line from A to C (above it when C lies to the right of A), q2 < 0; `down` on the right.",
        choices=("up", "down")),
    Key("arm.singular_margin", "float", 0.05, "Least admissible |sin q2| along the path: closer to a "
        "stretched or folded arm the plan is refused as singular.", positive=True, maximum=1.0),
    Key("membrane.E", "float", None, "Young's modulus of the plane-stress St. Venant-Kirchhoff law.", "Pa",
        required=True, positive=True),
    Key("membrane.nu", "float", None, "Poisson's ratio.", "", required=True, minimum=0.0, maximum=0.499),
    Key("membrane.rho", "float", None, "Mass density.", "kg/m^3", required=True, positive=True),
    Key("membrane.thickness", "float", 1.0, "Thickness: tractions are per unit reference edge length, masses "
        "per unit reference area.", "m", positive=True),
    Key("membrane.size", "vector2", None, "Edge lengths (s_1, s_2) of the rectangular reference domain.", "m",
        required=True),
    Key("membrane.origin", "vector2", [0.0, 0.0], "Reference position of the corner with the smallest s_1 and "
        "s_2; the edge s_1 = origin_1 is actuated, the edge s_1 = origin_1 + size_1 follows the trajectory, the "
        "other two are free.", "m"),
    Key("membrane.elements", "int2", None, "Space elements (n_1, n_2) along s_1 and s_2 (trilinear space-time "
        "hexahedra with time.elements along t).", required=True),
    Key("membrane.traction_elements", "int", 1, "Linear pieces along the actuated edge that interpolate the "
        "traction; the servo constraint is tested with the same functions.  1 (linear) keeps the edge straight "
        "in the weak sense and is well posed; up to membrane.elements[1] (the thesis's nodal traction) the "
        "discrete problem grows ill-conditioned exponentially with it (docs/membrane.md).", minimum=1),
    Key("crane.trolley_mass", "float", 1.0, "Mass of the trolley on the rail (m_1 of Ex. 3.11).", "kg",
        positive=True),
    Key("crane.load_mass", "float", 1.0, "Mass of the load on the rope (m_2).", "kg", positive=True),
    Key("crane.pulley_inertia", "float", 1.0, "Moment of inertia J of the pulley that winds the rope.",
        "kg m^2", positive=True),
    Key("crane.pulley_radius", "float", 1.0, "Radius r of the pulley; the torque on it is M = r times the "
        "rope force it takes up.", "m", positive=True),
    Key("carriage.angle", "float", None, "Inclination phi of the spring against the rail (Ex. 3.15): 0 "
        "horizontal, pi/2 vertical.", "rad", required=True, minimum=0.0, maximum=math.pi / 2),
    Key("carriage.mass", "float", 1.0, "Mass of the carriage (m_1), driven by the horizontal force F.", "kg",
        positive=True),
    Key("carriage.oscillator_mass", "float", 1.0, "Mass on the spring (m_2), whose horizontal position "
        "follows the trajectory.", "kg", positive=True),
    Key("carriage.stiffness", "float", 1.0, "Spring stiffness k.", "N/m", positive=True),
    *_trajectory_keys("trajectory", "m"),
    Key("body.mass", "float", None, "Mass of the rigid body.", "kg", required=True, positive=True),
    Key("body.box", "vector", None, "Side lengths of a homogeneous box (gives the inertia).", "m"),
    Key("body.inertia", "vector", None, "Principal moments of inertia about the centre of mass, body axes "
        "(instead of body.box).", "kg m^2"),
    Key("body.attachments", "points", None, "Four rope attachment points in body coordinates, relative to "
        "the centre of mass; they must span a tetrahedron.", "m", required=True),
    Key("body.start", "vector", [0.0, 0.0, 0.0], "Centre of mass at time.start.", "m"),
    Key("pendulum.velocity", "vector", [0.0, 0.0, 0.0], "Velocity given to the body (and the rope mass "
        "joined to it) at time.start, out of the static equilibrium; the rope is otherwise at rest.", "m/s"),
    Key("pendulum.attachment", "vector", None, "Point of the body the rope is joined to (spherical joint), "
        "body coordinates relative to the centre of mass; default the middle of the top face (0, 0, a_z/2) "
        "of body.box, required with body.inertia.", "m"),
    Key("pendulum.top", "vector", [0.0, 0.0, 0.0], "Fixed position of the rope's top.", "m"),
    Key("pose.displacement", "vector", [0.0, 0.0, 0.0], "Translation of the centre of mass.", "m"),
    Key("pose.axis", "vector", [0.0, 0.0, 1.0], "World axis of the rotation."),
    Key("pose.angle", "float", 0.0, "Rotation about pose.axis.", "rad"),
    Key("pose.profile", "choice", "composite_step", "Time profile of the rotation (and of the translation "
        "unless pose.translation_profile is set).",
        choices=("smooth_step", "composite_step", "polynomial", "double_composite_step")),
    Key("pose.translation_profile", "choice", None, "Time profile of the translation; Ex. 5.3 (5.11) uses "
        "`double_composite_step` = (1 - cos(pi y))/2, y the composite step.",
        choices=("smooth_step", "composite_step", "polynomial", "double_composite_step")),
    Key("pose.smoothness", "int", 3, "Vanishing derivatives of a polynomial profile.", minimum=1,
        maximum=MAX_SMOOTHNESS),
    Key("pose.t0", "float", None, "Start of the maneuver.", "s", required=True),
    Key("pose.tf", "float", None, "End of the maneuver.", "s", required=True),
    Key("stress.kind", "choice", "prescribed", "Internal stress Lambda of the body (Rem. 5.1): `prescribed` "
        "constant components, or `optimal`: chosen on the time grid to keep every rope taut with small "
        "forces and a smooth Lambda(t).", choices=("prescribed", "optimal")),
    Key("stress.lambda", "vector6", [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], "Components (11, 22, 33, 12, 13, 23) of "
        "the prescribed Lambda; Ex. 5.3 (5.12) uses (0, 0, M g, 0, 0, 0).", "N m"),
    Key("stress.margin", "float", 0.5, "Least pull of every rope on the body along 'up' (optimal stress).",
        "N", nonnegative=True),
    Key("stress.cone", "float", None, "Half angle of a cone about 'up' that every rope force must stay in "
        "(optimal stress; none if not given).", "deg", positive=True),
    Key("stress.smoothing", "float", 1.0, "Weight of the smoothness of Lambda(t) against small contact "
        "forces (optimal stress).", nonnegative=True),
    Key("solver.workers", "int", 2, "Parallel rope solves (transport); 1 solves them in this process.", minimum=1),
    Key("solver.executor", "str", "process", "`process` (a process pool of solver.workers), `serial`, or a "
        "dask.distributed scheduler: `dask://HOST:PORT` (a host name or IP address, an IPv6 one in brackets, "
        "and a port 1..65535) or the path of an existing scheduler file (JSON with the scheduler's `address`, "
        "relative to the working directory); anything else is refused when the scene is read."),
    Key("solver.executor_timeout", "float", 10.0, "Seconds to wait for the dask scheduler of solver.executor "
        "to answer; a scheduler that does not is refused (exit code 2).", "s", positive=True, maximum=3600.0),
    Key("solver.method", "choice", "stfem-recursive",
        "`stfem-recursive`: space-time FEM solved by space stepping, slab by slab from s = L (Tab. 4.1), each "
        "slab a small banded Newton solve (the default: the fastest, same solution); `stfem`: Newton on all "
        "unknowns at once (solver.linear_solver chooses its linear solver; used by itself when only some "
        "fields are prescribed at s = L); `moc`: method of characteristics (ropes and bars).",
        choices=("stfem-recursive", "stfem", "moc")),
    Key("solver.tolerance", "float", 1e-10, "Newton stops at this relative residual.", positive=True),
    Key("solver.max_iterations", "int", 25, "Newton iterations before giving up.", minimum=1, maximum=1000),
    Key("solver.linear_solver", "choice", "march",
        "`march`: block forward substitution from s = L to s = 0 (O(n_s n_t)); `direct`: sparse LU "
        "of the whole system (for checks; fills badly on large meshes).", choices=("march", "direct")),
    Key("solver.time_quadrature", "int", 2, "Gauss points per element along t.", minimum=1, maximum=10),
    Key("checks.causality", "bool", True, "Refuse a time window shorter than the motion plus the wave "
        "travel time at both ends (Rem. 4.9)."),
    Key("checks.mesh", "bool", True, "Refuse a mesh whose time elements are so short against the space "
        "elements that the discrete problem amplifies high temporal frequencies along s (keep "
        "c h_t / h_s >= 1/2; see docs/theory.md)."),
    Key("verify.elements", "int", None, "Point masses - 1 of the Exudyn chain that verifies the plan; "
        "default 2 x rope.elements.", minimum=1),
    Key("verify.steps", "int", None, "Time steps of the forward simulation; default 4 x time.elements "
        "(pendulum: 200 per second of the time window).", minimum=1),
    Key("verify.tolerance", "float", None, "Largest admissible tracking error of the forward check, relative "
        "to the distance the tracked point travels (to the system's length if it does not move); above it, or if "
        "the forward motion diverges, `plan --verify` exits with code 4.  The default depends on the kind "
        "(`ffcontrol.verify.DEFAULT_TOLERANCE`, tabulated in docs/verification.md).",
        positive=True),
    Key("verify.spectral_radius", "float", 1.0, "Spectral radius of the generalised-alpha integrator; "
        "1 = no numerical damping.", minimum=0.0, maximum=1.0),
    Key("output.plots", "bool", False, "Write PNG plots (same as --plots)."),
    Key("output.snapshots", "int", 9, "Rope configurations in the snapshot plot.", minimum=2, maximum=100),
    Key("output.verify", "bool", False, "Verify the plan by forward simulation (same as --verify)."),
    Key("output.animate", "bool", False, "Write animation.html (same as --animate)."),
]
# rope keys apply to rope scenes (the rope parameters also to transport and pendulum scenes), beam
# keys to beam scenes, body/pose/stress keys to transport scenes (mass and inertia of the body also
# to pendulum scenes), the trajectory of one end to ropes and beams
_SHARED_ROPE = {"rope.law", "rope.law_parameters", "rope.EA", "rope.rhoA", "rope.L", "rope.elements"}
_SHARED_BODY = {"body.mass", "body.box", "body.inertia"}
# a pendulum is integrated forward from its equilibrium, so the space-time mesh, the planner's
# solver and checks, the verifier's own chain and the plan's outputs mean nothing for it
_BEAM_ONLY = {"beam.anchor", "beam.servo", "beam.actuation"}
_NOT_PENDULUM = {"time.elements", "verify.elements", "solver.method", "solver.tolerance", "solver.max_iterations",
                 "solver.linear_solver", "solver.time_quadrature", "checks.causality", "checks.mesh",
                 "output.plots", "output.snapshots", "output.verify", "output.animate"}
# a crane or a carriage is a small discrete system: a time grid, plots and a forward check, nothing else
_DISCRETE = {"time.elements", "output.plots", "output.verify", "verify.tolerance"}
# a membrane is planned by the simultaneous Newton of the product assembly
_MEMBRANE = {"solver.tolerance", "solver.max_iterations", "checks.causality", "checks.mesh", "output.animate",
             "output.snapshots"}
for _k in SCHEMA:
    if _k.path in _SHARED_ROPE:
        _k.when = {"scene.kind": ("rope", "transport", "pendulum"), **_k.when}
    elif _k.path in _SHARED_BODY:
        _k.when = {"scene.kind": ("transport", "pendulum"), **_k.when}
    elif _k.path.startswith("pendulum."):
        _k.when = {"scene.kind": ("pendulum",), **_k.when}
    elif _k.path in _MEMBRANE:
        _k.when = {"scene.kind": ("rope", "beam", "transport", "arm", "membrane"), **_k.when}
    elif _k.path in _DISCRETE:
        _k.when = {"scene.kind": ("rope", "beam", "transport", "arm", "membrane", "crane", "carriage"), **_k.when}
    elif _k.path in _NOT_PENDULUM:
        _k.when = {"scene.kind": ("rope", "beam", "transport", "arm"), **_k.when}
    elif _k.path.startswith(("crane.", "carriage.", "membrane.")):
        _k.when = {"scene.kind": (_k.path.split(".")[0],), **_k.when}
    elif _k.path == "verify.spectral_radius":
        _k.when = {"scene.kind": ("rope", "beam", "transport", "arm", "pendulum"), **_k.when}
    elif _k.path == "gravity":
        # the carriage (Ex. 3.15) and the membrane (Ex. 4.31) move in a horizontal plane
        _k.when = {"scene.kind": ("rope", "beam", "transport", "arm", "crane", "pendulum"), **_k.when}
    elif _k.path.startswith("rope."):
        _k.when = {"scene.kind": ("rope",), **_k.when}
    elif _k.path in _BEAM_ONLY:
        _k.when = {"scene.kind": ("beam",), **_k.when}
    elif _k.path.startswith("beam."):
        # the flexible arm of an arm scene is a beam clamped at C and servo-constrained at P
        _k.when = {"scene.kind": ("beam", "arm"), **_k.when}
    elif _k.path.startswith("arm."):
        _k.when = {"scene.kind": ("arm",), **_k.when}
    elif _k.path.split(".")[0] in ("body", "pose", "stress") or _k.path.startswith(("solver.workers",
                                                                                         "solver.executor")):
        _k.when = {"scene.kind": ("transport",), **_k.when}
    elif _k.path.startswith("trajectory."):
        _k.when = {"scene.kind": ("rope", "beam", "arm", "membrane", "crane", "carriage"), **_k.when}
# the force keys of the end only apply to a force end
for _k in SCHEMA:
    if _k.path.startswith("rope.end.force."):
        _k.when = {"rope.end.kind": ("force",), **_k.when}
KEYS = {k.path: k for k in SCHEMA}
TABLES = {p.rsplit(".", 1)[0] for p in KEYS if "." in p} | {
    ".".join(p.split(".")[:i]) for p in KEYS for i in range(1, p.count(".") + 1)}


def _flatten(table, prefix=""):
    out = {}
    for name, value in table.items():
        path = f"{prefix}{name}"
        if isinstance(value, dict) and not (path in KEYS and KEYS[path].kind == "table"):
            if path not in TABLES:
                raise SceneError(_unknown(path, "table"))
            out.update(_flatten(value, path + "."))
        else:
            out[path] = value
    return out


def _unknown(path, what="key"):
    close = difflib.get_close_matches(path, list(KEYS) + sorted(TABLES), n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return f"{path}: unknown {what}{hint}"


_LABEL = r"[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?"
_HOSTNAME = re.compile(rf"(?=.{{1,253}}$){_LABEL}(?:\.{_LABEL})*")
EXECUTORS = "serial, process, dask://HOST:PORT or the path of an existing dask scheduler file"


def _executor_problem(value):
    """Why ``value`` is not an executor (see ``solver.executor``), or None if it is one."""
    if not isinstance(value, str):
        return f"must be {EXECUTORS} (got {value!r})"
    if value in ("serial", "process"):
        return None
    if value.startswith("dask://"):
        host, colon, port = value[len("dask://"):].rpartition(":")
        if not colon:
            return f"must be dask://HOST:PORT with a port (got {value!r})"
        if host.startswith("[") and host.endswith("]"):
            try:
                ipaddress.IPv6Address(host[1:-1])
            except ValueError:
                return f"{host} is not an IPv6 address (got {value!r})"
        elif re.fullmatch(r"[0-9.]+", host):
            try:
                ipaddress.IPv4Address(host)
            except ValueError:
                return f"{host!r} is not an IPv4 address (got {value!r})"
        elif not _HOSTNAME.fullmatch(host):
            return f"{host!r} is not a host name (got {value!r})"
        if not (port.isascii() and port.isdigit() and len(port) <= 5) or not 1 <= int(port) <= 65535:
            return f"the port must be an integer 1..65535 (got {value!r})"
        return None
    path = Path(value)
    try:
        found = "" if path.is_file() else ": a folder" if path.is_dir() else ": no such file"
    except (OSError, ValueError):       # a name too long, a NUL character
        found = ": not a file name"
    if not value or found:
        return f"must be {EXECUTORS} (got {value!r}{found if value else ''})"
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        return f"{value} is not a dask scheduler file (cannot read it as JSON: {str(exc).splitlines()[0]})"
    if not isinstance(data, dict) or not isinstance(data.get("address"), str) or "://" not in data["address"]:
        return f"{value} is not a dask scheduler file (no \"address\" such as \"tcp://HOST:PORT\" in it)"
    return None


def check_executor(value, key="solver.executor"):
    """Refuse anything but an executor ``solver.executor`` accepts; returns ``value``.

    Parameters
    ----------
    value : str
        ``serial``, ``process``, ``dask://HOST:PORT`` (host name, IPv4 address or bracketed IPv6
        address; port 1..65535) or the path of an existing scheduler file (a JSON object with an
        ``address``).
    key : str
        The key or option the value came from, for the message.

    Raises
    ------
    SceneError
        Naming ``key``.
    """
    problem = _executor_problem(value)
    if problem is not None:
        raise SceneError(f"{key}: {problem}")
    return value


def parse_value(text):
    """Value of ``--set KEY=VALUE``: a TOML value, else the plain string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def _check(key, value, dim):
    p = key.path

    def number(v, what="a number"):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise SceneError(f"{p}: must be {what} (got {v!r})")
        if not math.isfinite(v):
            raise SceneError(f"{p}: must be finite (got {v!r})")
        if abs(v) > LARGEST:
            raise SceneError(f"{p}: must be at most {LARGEST:g} in magnitude, in SI units (got {v!r})")
        return float(v)

    if key.kind == "float":
        value = number(value)
    elif key.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise SceneError(f"{p}: must be an integer (got {value!r})")
    elif key.kind == "bool":
        if not isinstance(value, bool):
            raise SceneError(f"{p}: must be true or false (got {value!r})")
    elif key.kind == "str":
        if not isinstance(value, str):
            raise SceneError(f"{p}: must be a string (got {value!r})")
        if p in ("rope.name", "beam.name") and not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", value):
            raise SceneError(f"{p}: must be an identifier (letters, digits, _) (got {value!r})")
        if p == "solver.executor":
            check_executor(value, p)
    elif key.kind == "table":
        if not isinstance(value, dict):
            raise SceneError(f"{p}: must be a table of numbers such as {{ c = 2.0 }} (got {value!r})")
        table = {}
        for name, v in value.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or abs(v) > LARGEST:
                raise SceneError(f"{p}: {name} must be a finite number of at most {LARGEST:g} in magnitude "
                                 f"(got {v!r})")
            table[name] = float(v)
        value = table
    elif key.kind == "choice":
        if value not in key.choices:
            raise SceneError(f"{p}: must be one of {', '.join(key.choices)} (got {value!r})")
    elif key.kind == "names":
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise SceneError(f"{p}: must be a list of names from {', '.join(key.choices)} (got {value!r})")
        bad = [v for v in value if v not in key.choices]
        if bad or len(set(value)) != len(value) or not value:
            raise SceneError(f"{p}: must be distinct names from {', '.join(key.choices)} (got {value!r})")
    elif key.kind == "points":
        if (not isinstance(value, list) or len(value) != 4
                or not all(isinstance(r, list) and len(r) == 3 for r in value)):
            raise SceneError(f"{p}: must be four points [x, y, z] (got {value!r})")
        value = [[number(v, "a list of four points") for v in r] for r in value]
    elif key.kind == "vector6":
        if not isinstance(value, list) or len(value) != 6:
            raise SceneError(f"{p}: must be a list of 6 numbers (got {value!r})")
        value = [number(v, "a list of numbers") for v in value]
    elif key.kind == "int2":
        if (not isinstance(value, list) or len(value) != 2 or
                not all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in value)):
            raise SceneError(f"{p}: must be two integers >= 1 (got {value!r})")
    elif key.kind == "vector2":
        if not isinstance(value, list) or len(value) != 2:
            raise SceneError(f"{p}: must be a list of 2 numbers (got {value!r})")
        value = [number(v, "a list of numbers") for v in value]
    elif key.kind == "vector":
        if not isinstance(value, list):
            raise SceneError(f"{p}: must be a list of numbers (got {value!r})")
        value = [number(v, "a list of numbers") for v in value]
        n = 3 if p.endswith(".axis") else dim
        if p == "gravity":
            if len(value) not in (1, 2, 3):
                raise SceneError(f"{p}: must have 1, 2 or 3 components (got {len(value)})")
        elif len(value) != n:
            raise SceneError(f"{p}: must have {n} components like gravity (got {len(value)})")
    if key.kind in ("float", "int"):
        if key.positive and not value > 0:
            raise SceneError(f"{p}: must be > 0 (got {value!r})")
        if key.positive and key.kind == "float" and value < SMALLEST:
            raise SceneError(f"{p}: must be at least {SMALLEST:g}, in SI units (got {value!r})")
        if key.nonnegative and not value >= 0:
            raise SceneError(f"{p}: must be >= 0 (got {value!r})")
        if key.minimum is not None and value < key.minimum:
            raise SceneError(f"{p}: must be >= {key.minimum:g} (got {value!r})")
        if key.maximum is not None and value > key.maximum:
            raise SceneError(f"{p}: must be <= {key.maximum:g} (got {value!r})")
    return value


class Scene(dict):
    """Validated scene: a dict of every applicable dotted key to its value.

    Use :func:`load_scene` or :func:`scene_from_dict` to build one.
    """

    @property
    def dim(self):
        """Fields per node: the spatial dimension of a rope, 3 for a planar beam."""
        if self["scene.kind"] == "carriage":
            return 1
        if self["scene.kind"] == "membrane":
            return 2
        return 3 if self["scene.kind"] in ("beam", "transport", "arm", "pendulum") else len(self["gravity"])

    def get(self, key, default=None):
        return super().get(key, default)


def scene_from_dict(data, overrides=(), name=None):
    """Validate a nested dict (a parsed TOML document) and apply overrides.

    Parameters
    ----------
    data : dict
        Nested tables as read from TOML.
    overrides : iterable of str
        ``KEY=VALUE`` items; ``KEY`` is a dotted key, ``VALUE`` a TOML value.
    name : str, optional
        Default for ``scene.name``.

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
    """
    flat = _flatten(data)
    for item in overrides:
        if "=" not in item:
            raise SceneError(f"{item}: an override must look like KEY=VALUE")
        k, v = item.split("=", 1)
        k = k.strip()
        table, _, entry = k.rpartition(".")
        if k not in KEYS and table in KEYS and KEYS[table].kind == "table" and entry:
            # one entry of a table: --set rope.law_parameters.c=2.0
            current = flat.get(table)
            flat[table] = {**(current if isinstance(current, dict) else {}), entry: parse_value(v.strip())}
            continue
        if k not in KEYS:
            raise SceneError(_unknown(k))
        flat[k] = parse_value(v.strip())
    for k in flat:
        if k not in KEYS:
            raise SceneError(_unknown(k))
    if "scene.kind" not in flat:
        # a pendulum has a [body] table too, so its own table decides first; all its keys have
        # defaults, so an empty [pendulum] table counts
        pendulum = "pendulum" in data or any(k.startswith("pendulum.") for k in flat)
        flat["scene.kind"] = ("arm" if "arm" in data or any(k.startswith("arm.") for k in flat) else
                              "crane" if "crane" in data or any(k.startswith("crane.") for k in flat) else
                              "membrane" if any(k.startswith("membrane.") for k in flat) else
                              "carriage" if any(k.startswith("carriage.") for k in flat) else
                              "beam" if any(k.startswith("beam.") for k in flat) else
                              "pendulum" if pendulum else
                              "transport" if any(k.startswith("body.") for k in flat) else "rope")
    # vectors have one component per field: the spatial dimension for a rope, (x, y, theta) for a beam
    dim = 3 if flat["scene.kind"] in ("beam", "transport", "arm", "pendulum") else 1 if (
        flat["scene.kind"] == "carriage") else 2 if flat["scene.kind"] == "membrane" else (len(flat["gravity"]) if isinstance(flat.get("gravity"), list) else 2)
    scene = Scene()
    # keys in schema order so that `when` conditions see their controlling key first
    for key in SCHEMA:
        applies = all(scene.get(ctrl) in allowed for ctrl, allowed in key.when.items())
        if key.path in flat:
            if not applies:
                ctrl = ", ".join(f"{c} = {scene.get(c)!r}" for c in key.when)
                raise SceneError(f"{key.path}: does not apply when {ctrl}")
            scene[key.path] = _check(key, flat[key.path], dim)
        elif applies:
            if key.required:
                raise SceneError(f"{key.path}: missing (required{', ' + key.unit if key.unit else ''})")
            scene[key.path] = key.default
    if scene["scene.name"] is None:
        scene["scene.name"] = name or "scene"
    _cross_checks(scene)
    return scene


def _check_law(scene):
    """Make the rope's law once, so that a bad parameter or a broken plugin is refused with the scene."""
    try:
        law_factory(scene["rope.law"])
    except ValueError as exc:
        raise SceneError(f"rope.law: {exc}") from None
    try:
        make_law(scene["rope.law"], scene["rope.EA"], **scene["rope.law_parameters"])
    except ValueError as exc:
        raise SceneError(f"{'rope.law_parameters' if scene['rope.law_parameters'] else 'rope.law'}: {exc}") from None


def _cross_checks(scene):
    if not scene["time.end"] > scene["time.start"]:
        raise SceneError(f"time.end: must be greater than time.start (got {scene['time.end']!r} <= "
                         f"{scene['time.start']!r})")
    if scene.get("time.elements") is not None:
        # a time step must be representable: not below SMALLEST, nor below the resolution of the times
        h = (scene["time.end"] - scene["time.start"]) / scene["time.elements"]
        least = max(SMALLEST, 1e-9 * max(abs(scene["time.start"]), abs(scene["time.end"])))
        if not h >= least:
            raise SceneError(f"time.elements: a time step (time.end - time.start) / time.elements = {h:.3g} s is "
                             f"below {least:.3g} s, too short to compute with; use fewer elements or a longer "
                             f"window (got {scene['time.elements']})")
    for prefix in ("trajectory", "rope.end.force"):
        if scene.get(f"{prefix}.kind") in ("line", "helix", "arc") and scene.get(f"{prefix}.tf") is not None:
            if not scene[f"{prefix}.tf"] > scene[f"{prefix}.t0"]:
                raise SceneError(f"{prefix}.tf: must be greater than {prefix}.t0 (got {scene[prefix + '.tf']!r})")
    if scene.get("trajectory.noise.amplitude", 0) > 0 and scene.get("time.elements") is not None:
        t0, tf = scene.get("trajectory.t0"), scene.get("trajectory.tf")
        if t0 is not None and not scene["time.start"] <= t0 < tf <= scene["time.end"]:
            raise SceneError(f"trajectory.noise.amplitude: the perturbed motion [trajectory.t0, trajectory.tf] = "
                             f"[{t0:g}, {tf:g}] s must lie in the time window [{scene['time.start']:g}, "
                             f"{scene['time.end']:g}] s")
        h = (scene["time.end"] - scene["time.start"]) / scene["time.elements"]
        if scene["trajectory.noise.spacing"] < h:
            raise SceneError(f"trajectory.noise.spacing: must be at least the time step (time.end - time.start) / "
                             f"time.elements = {h:.4g} s, finer noise is not resolved (got "
                             f"{scene['trajectory.noise.spacing']!r})")
    # directions are normalised further on: a zero one (or one whose square underflows) has no direction
    for k in ("rope.direction", "trajectory.axis", "pose.axis"):
        if scene.get(k) is not None and not sum(x * x for x in scene[k]) > 0:
            raise SceneError(f"{k}: must not be zero (got {scene[k]!r})")
    if (scene.get("trajectory.kind") == "arc" and scene.get("trajectory.origin") == "absolute"
            and scene["trajectory.start"][:2] == scene["trajectory.center"]):
        raise SceneError(f"trajectory.center: must differ from the start point of the arc (got "
                         f"{scene['trajectory.center']!r})")
    if scene.get("trajectory.origin") == "absolute" and scene.get("rope.anchor") is not None:
        raise SceneError("rope.anchor: does not apply when trajectory.origin = 'absolute' "
                         "(the rope hangs above trajectory.start)")
    if scene.get("trajectory.noise.amplitude", 0) > 0 and scene.get("trajectory.kind") == "constant":
        raise SceneError("trajectory.noise.amplitude: needs a moving trajectory (kind line or helix)")
    if scene["scene.kind"] == "transport":
        if len(scene["gravity"]) != 3:
            raise SceneError(f"gravity: a transport scene is 3-D (got {len(scene['gravity'])} components)")
        if (scene["body.box"] is None) == (scene["body.inertia"] is None):
            raise SceneError("body.box: give either body.box or body.inertia")
        if not scene["pose.tf"] > scene["pose.t0"]:
            raise SceneError(f"pose.tf: must be greater than pose.t0 (got {scene['pose.tf']!r})")
        if scene["stress.kind"] == "optimal" and scene["time.elements"] < 3:
            raise SceneError(f"time.elements: an optimal stress is a cubic spline through at least 4 time nodes, "
                             f"so at least 3 time elements (got {scene['time.elements']})")
        if not sum(g * g for g in scene["gravity"]) > 0:
            raise SceneError("gravity: a transport scene needs gravity: the ropes pull the body 'up', against it "
                             f"(got {scene['gravity']!r})")
    if scene["scene.kind"] == "pendulum":
        if len(scene["gravity"]) != 3:
            raise SceneError(f"gravity: a pendulum scene is 3-D (got {len(scene['gravity'])} components)")
        if (scene["body.box"] is None) == (scene["body.inertia"] is None):
            raise SceneError("body.box: give either body.box or body.inertia")
    if scene["scene.kind"] in ("transport", "pendulum"):
        for k in ("body.box", "body.inertia"):
            if scene[k] is not None and not min(scene[k]) >= SMALLEST:
                raise SceneError(f"{k}: must be three positive numbers, at least {SMALLEST:g} (got {scene[k]!r})")
        J = scene["body.inertia"]
        if J is not None and any(J[i] > J[(i + 1) % 3] + J[(i + 2) % 3] for i in range(3)):
            raise SceneError(f"body.inertia: the principal moments of a body satisfy J1 <= J2 + J3 (and so on "
                             f"cyclically) (got {J!r})")
        if scene["scene.kind"] == "pendulum" and scene["pendulum.attachment"] is None and scene["body.box"] is None:
            raise SceneError("pendulum.attachment: missing (required with body.inertia, m)")
    if scene["scene.kind"] == "arm":
        for i in (1, 2):
            com, length = scene[f"arm.link{i}.com"], scene[f"arm.link{i}.length"]
            if com is not None and not 0 <= com <= length:
                raise SceneError(f"arm.link{i}.com: must lie on the link, in [0, arm.link{i}.length = {length:g}] m "
                                 f"(got {com!r})")
        if len(scene["gravity"]) != 2:
            raise SceneError(f"gravity: an arm scene is planar, 2 components (got {len(scene['gravity'])})")
        if scene["trajectory.origin"] != "absolute":
            raise SceneError("trajectory.origin: an arm scene gives the tool path in world coordinates; set "
                             "'absolute' and trajectory.start = [x, y, theta] of P")
        if scene["trajectory.kind"] == "helix":
            raise SceneError("trajectory.kind: a helix needs a 3-D rope scene")
    if scene["scene.kind"] == "crane":
        g = scene["gravity"]
        if len(g) != 2 or g[0] != 0 or not g[1] < 0:
            raise SceneError(f"gravity: a crane scene is planar with the rail along x and gravity along -y, "
                             f"[0, -g] (got {g!r})")
        if scene["trajectory.origin"] != "absolute":
            raise SceneError("trajectory.origin: a crane scene gives the load's path in world coordinates; set "
                             "'absolute' and trajectory.start = [x, y] of the load, below the rail (y < 0)")
        if scene["trajectory.kind"] == "helix":
            raise SceneError("trajectory.kind: a helix needs a 3-D rope scene")
    if scene["scene.kind"] == "membrane":
        if scene["trajectory.kind"] not in ("constant", "line"):
            raise SceneError(f"trajectory.kind: the membrane's edge translates; use 'line' (got "
                             f"{scene['trajectory.kind']!r})")
        if scene["trajectory.origin"] != "equilibrium":
            raise SceneError("trajectory.origin: the membrane's trajectory is the displacement of its prescribed "
                             "edge from the reference configuration; leave it 'equilibrium'")
        n = scene["membrane.elements"]
        if scene["membrane.traction_elements"] > n[1]:
            raise SceneError(f"membrane.traction_elements: at most membrane.elements[1] = {n[1]} (got "
                             f"{scene['membrane.traction_elements']})")
        if not min(scene["membrane.size"]) >= SMALLEST:
            raise SceneError(f"membrane.size: must be two positive lengths, at least {SMALLEST:g} m (got "
                             f"{scene['membrane.size']!r})")
    if scene["scene.kind"] == "carriage" and scene["trajectory.kind"] not in ("constant", "line"):
        raise SceneError(f"trajectory.kind: the carriage's mass moves along x only; use 'line' "
                         f"(got {scene['trajectory.kind']!r})")
    if scene["scene.kind"] == "beam":
        if len(scene["gravity"]) != 2:
            raise SceneError(f"gravity: a planar beam needs 2 components (got {len(scene['gravity'])})")
        if len(scene["beam.servo"]) != len(scene["beam.actuation"]):
            raise SceneError(f"beam.actuation: {len(scene['beam.servo'])} servo fields need as many actuated "
                             f"components (got {len(scene['beam.actuation'])})")
        if scene.get("trajectory.kind") == "helix":
            raise SceneError("trajectory.kind: a helix needs a 3-D rope scene")
    if scene.get("trajectory.kind") == "arc" and scene["scene.kind"] == "rope" and scene.dim != 2:
        raise SceneError(f"trajectory.kind: an arc needs a planar scene (gravity has {scene.dim} components)")
    if scene.get("trajectory.kind") == "helix" and scene.dim != 3:
        raise SceneError(f"trajectory.kind: helix needs a 3-D scene (gravity has {scene.dim} components)")
    if scene.get("rope.law") is not None:
        _check_law(scene)


def examples_dir():
    """Folder of the shipped example scenes.

    An installed ffcontrol carries them as the package ``ffcontrol.examples``
    (the top-level ``examples/`` folder); a source tree used without
    installing has them next to the package.
    """
    try:
        import ffcontrol.examples as ex
        return Path(ex.__file__).parent
    except ModuleNotFoundError:
        import ffcontrol
        return Path(ffcontrol.__file__).resolve().parents[1] / "examples"


def load_scene(path, overrides=()):
    """Read, validate and return the scene in ``path`` (TOML)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise SceneError(f"{path}: cannot read scene file ({exc.strerror})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: not valid TOML ({exc})") from None
    return scene_from_dict(data, overrides, name=path.stem)


def _toml(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def _range(key):
    """The values a number key accepts, for the reference table: ``[low, high]``, ``≥ low``."""
    if key.kind not in ("float", "int"):
        return ""
    low = (SMALLEST if key.kind == "float" else 1) if key.positive else 0 if key.nonnegative else key.minimum
    high = key.maximum
    if key.kind == "float":
        low, high = -LARGEST if low is None else low, LARGEST if high is None else high
    if low is None:
        return "" if high is None else f"≤ {high:.4g}"
    return f"≥ {low:.4g}" if high is None else f"[{low:.4g}, {high:.4g}]"


def schema_markdown():
    """The key reference as a Markdown table (used for docs/scenes.md)."""
    rows = ["| key | type | unit | default | range | applies when | meaning |", "|---|---|---|---|---|---|---|"]
    for k in SCHEMA:
        # choices read from a registry show the built-in ones: the table must not depend on what is installed
        documented = getattr(k.choices, "documented", None)
        kind = k.kind if k.kind != "choice" else " \\| ".join(
            [f"`{c}`" for c in documented or k.choices] + (["a plugin's law"] if documented else []))
        default = "required" if k.required else ("—" if k.default is None else f"`{_toml(k.default)}`")
        when = "; ".join(f"`{c}` ∈ {{{', '.join(v)}}}" for c, v in k.when.items()) or "always"
        rows.append(f"| `{k.path}` | {kind} | {k.unit} | {default} | {_range(k)} | {when} | {k.doc} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(schema_markdown())
