"""Scene keys: what one dotted key of a scene file is, how its value is checked, and the keys every
kind shares (the scene itself, gravity, time, the trajectory, the solver, the checks, verification and
output).  Each kind of system adds its own keys (:mod:`ffcontrol.kinds`); :mod:`ffcontrol.scene` puts
them together into the schema.
"""

from __future__ import annotations

import math

import numpy as np
import re
from dataclasses import dataclass, field

from ffcontrol.errors import SceneError


@dataclass
class Key:
    """One scene key: its type, default, unit and meaning.

    Attributes
    ----------
    path : str
        The dotted key (``"rope.EA"``).
    kind : str
        Type of the value, as :func:`check_value` checks it: ``float``, ``int``, ``bool``, ``str``,
        ``choice``, ``names`` (distinct names from ``choices``), ``vector`` (a position-sized list;
        three components for an ``.axis``), ``vector2``, ``vector6``, ``int2``, ``points`` (four
        points in 3-D), ``pair`` (a number or two), ``triple`` (a number or three) or ``inertia`` (a
        number or a 3 x 3 tensor).
    default : object
        Value of an absent key that is not required (None: no value).
    doc : str
        One-paragraph meaning, for ``ffcontrol keys`` and the reference.
    unit : str
        SI unit of the value, empty if it has none.
    required : bool
        The key must be given whenever it applies.
    choices : tuple of str
        The values of a ``choice`` or ``names`` key.
    positive, nonnegative : bool
        A number must be ``> 0`` (and at least :data:`SMALLEST` for a float), or ``>= 0``.
    minimum, maximum : float or None
        Bounds of a number.
    when : dict
        The key applies only when each named key has one of the listed values.
    identifier : bool
        A string must be an identifier (it names result keys).
    check : callable or None
        A further check ``check(value, path)`` that raises :class:`ffcontrol.errors.SceneError`.
    """

    path: str
    kind: str  # float, int, bool, str, choice, vector, vector3, table (of floats)
    default: object = None
    doc: str = ""
    unit: str = ""
    required: bool = False
    choices: tuple = ()
    positive: bool = False
    nonnegative: bool = False
    minimum: float | None = None
    maximum: float | None = None
    when: dict = field(default_factory=dict)  # other key -> allowed values
    identifier: bool = False  # a name used in result keys: letters, digits, _
    check: object = None  # a further check of the value: check(value, path) raises SceneError


# Numbers are SI; a magnitude beyond LARGEST, or a positive quantity (a stiffness, a length, a mass ...)
# below SMALLEST, is a typo or a unit slip, and would only overflow or divide by zero further on.
LARGEST, SMALLEST = 1e12, 1e-12
# a polynomial profile of degree 2k + 1; beyond, it is all but a step
MAX_SMOOTHNESS = 20


def trajectory_keys(prefix, unit, force=False):
    """The keys of a path table (``trajectory``) or of a force table (an end force).

    Parameters
    ----------
    prefix : str
        The table's dotted name (``"trajectory"``, ``"rope.end.force"``).
    unit : str
        Unit of its start point, displacement and radius (``"m"``, ``"N"``).
    force : bool, optional
        A force table: constant or line only, a required start, no origin, helix, arc or noise.

    Returns
    -------
    list of Key
    """
    what = "force" if force else "trajectory"
    kinds = ("constant", "line") if force else ("constant", "line", "helix", "arc")
    keys = [
        Key(
            f"{prefix}.kind",
            "choice",
            "constant",
            f"Shape of the {what}; `constant` stays at rest (a plan given a trajectory in Python needs no table).",
            choices=kinds,
        ),
        Key(
            f"{prefix}.profile",
            "choice",
            "smooth_step",
            "Time profile y(t) from 0 to 1: `smooth_step` (4.101, C1), `composite_step` "
            "(4.105, C3), `polynomial` (rest-to-rest polynomial, C^smoothness).",
            choices=("smooth_step", "composite_step", "polynomial"),
            when={f"{prefix}.kind": ("line", "helix", "arc")},
        ),
        Key(
            f"{prefix}.t0",
            "float",
            None,
            "Start of the motion.",
            "s",
            required=True,
            when={f"{prefix}.kind": ("line", "helix", "arc")},
        ),
        Key(
            f"{prefix}.tf",
            "float",
            None,
            "End of the motion.",
            "s",
            required=True,
            when={f"{prefix}.kind": ("line", "helix", "arc")},
        ),
        Key(
            f"{prefix}.smoothness",
            "int",
            3,
            "Vanishing derivatives at both ends (polynomial).",
            minimum=1,
            maximum=MAX_SMOOTHNESS,
            when={f"{prefix}.profile": ("polynomial",)},
        ),
        Key(
            f"{prefix}.displacement",
            "vector",
            None,
            f"Change of the {what} from start to end (line).",
            unit,
            required=True,
            when={f"{prefix}.kind": ("line",)},
        ),
    ]
    if force:
        keys.insert(
            1,
            Key(
                f"{prefix}.start",
                "vector",
                None,
                "Force at the start (and all along for constant).",
                unit,
                required=True,
            ),
        )
        return keys
    keys += [
        Key(
            f"{prefix}.origin",
            "choice",
            "equilibrium",
            "`equilibrium`: the path starts at the equilibrium position of the tracked end (the rope "
            "hangs from `rope.anchor`); `absolute`: it starts at `trajectory.start` and the rope hangs above it.",
            choices=("equilibrium", "absolute"),
        ),
        Key(
            f"{prefix}.start",
            "vector",
            None,
            "Start point of the path (origin = absolute only).",
            unit,
            required=True,
            when={f"{prefix}.origin": ("absolute",)},
        ),
        Key(
            f"{prefix}.radius",
            "float",
            1.0,
            "Helix radius (4.103).",
            unit,
            positive=True,
            when={f"{prefix}.kind": ("helix",)},
        ),
        Key(f"{prefix}.turns", "float", 1.0, "Helix turns.", positive=True, when={f"{prefix}.kind": ("helix",)}),
        Key(
            f"{prefix}.height",
            "float",
            5.0,
            "Rise of the helix along its axis (z_f of (4.103)).",
            unit,
            when={f"{prefix}.kind": ("helix",)},
        ),
        Key(
            f"{prefix}.axis",
            "vector",
            None,
            "Helix axis; default against gravity.",
            when={f"{prefix}.kind": ("helix",)},
        ),
        Key(
            f"{prefix}.center",
            "vector2",
            None,
            "Centre of the arc (planar scenes; the end moves on the "
            "circle through its start, a beam end turns with it, (4.104)).",
            unit,
            required=True,
            when={f"{prefix}.kind": ("arc",)},
        ),
        Key(
            f"{prefix}.sweep",
            "float",
            None,
            "Angle the arc turns through, counter-clockwise.",
            "rad",
            required=True,
            when={f"{prefix}.kind": ("arc",)},
        ),
        Key(
            f"{prefix}.noise.amplitude",
            "float",
            0.0,
            "Seeded random perturbation of the path inside [t0, tf] (Rem. 4.28); 0 = none.",
            unit,
            nonnegative=True,
        ),
        Key(
            f"{prefix}.noise.seed",
            "int",
            0,
            "Seed of the perturbation (of numpy's random generator).",
            nonnegative=True,
        ),
        Key(f"{prefix}.noise.spacing", "float", 0.5, "Knot spacing of the perturbation spline.", "s", positive=True),
    ]
    return keys


def check_value(key, value, dim):
    """``value`` checked (and converted) against ``key``.

    Parameters
    ----------
    key : Key
        The key the value is given for.
    value : object
        The value as parsed from TOML (or an override).
    dim : int
        Length of a position vector in this scene (the spatial dimension).

    Returns
    -------
    object
        The value, numbers as ``float`` where the key holds floats.

    Raises
    ------
    ffcontrol.errors.SceneError
        Naming the key, with what the value must be.
    """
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
        if key.identifier and not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", value):
            raise SceneError(f"{p}: must be an identifier (letters, digits, _) (got {value!r})")
    elif key.kind == "table":
        if not isinstance(value, dict):
            raise SceneError(f"{p}: must be a table of numbers such as {{ c = 2.0 }} (got {value!r})")
        table = {}
        for name, v in value.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or abs(v) > LARGEST:
                raise SceneError(f"{p}: {name} must be a finite number of at most {LARGEST:g} in magnitude (got {v!r})")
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
        if (
            not isinstance(value, list)
            or len(value) != 4
            or not all(isinstance(r, list) and len(r) == 3 for r in value)
        ):
            raise SceneError(f"{p}: must be four points [x, y, z] (got {value!r})")
        value = [[number(v, "a list of four points") for v in r] for r in value]
    elif key.kind == "vector6":
        if not isinstance(value, list) or len(value) != 6:
            raise SceneError(f"{p}: must be a list of 6 numbers (got {value!r})")
        value = [number(v, "a list of numbers") for v in value]
    elif key.kind == "int2":
        if (
            not isinstance(value, list)
            or len(value) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in value)
        ):
            raise SceneError(f"{p}: must be two integers >= 1 (got {value!r})")
    elif key.kind in ("pair", "triple"):
        # one number, or one per cross-section axis of a spatial beam (pair) or per joint of the arm (triple)
        count, word = (2, "two") if key.kind == "pair" else (3, "three")
        items = value if isinstance(value, list) else [value]
        if len(items) not in (1, count):
            raise SceneError(f"{p}: must be a number or a list of {word} numbers (got {value!r})")
        items = [number(v, f"a number or a list of {word} numbers") for v in items]
        for v in items:
            if key.positive and not v > 0:
                raise SceneError(f"{p}: must be > 0 (got {value!r})")
            if key.positive and v < SMALLEST:
                raise SceneError(f"{p}: must be at least {SMALLEST:g}, in SI units (got {value!r})")
        value = items[0] if not isinstance(value, list) else items
    elif key.kind == "inertia":
        # a moment of inertia, or a 3 x 3 inertia tensor in a body's frame
        if isinstance(value, list):
            if len(value) != 3 or not all(isinstance(r, list) and len(r) == 3 for r in value):
                raise SceneError(f"{p}: must be a number or a 3 x 3 matrix [[..], [..], [..]] (got {value!r})")
            value = [[number(v, "a 3 x 3 matrix of numbers") for v in r] for r in value]
            J = np.array(value)
            if not np.allclose(J, J.T, rtol=1e-12, atol=0.0) or np.linalg.eigvalsh(0.5 * (J + J.T)).min() < 0:
                raise SceneError(f"{p}: an inertia tensor must be symmetric and positive semi-definite (got {value!r})")
        else:
            value = number(value)
            if not value >= 0:
                raise SceneError(f"{p}: must be >= 0 (got {value!r})")
    elif key.kind == "vector2":
        if not isinstance(value, list) or len(value) != 2:
            raise SceneError(f"{p}: must be a list of 2 numbers (got {value!r})")
        value = [number(v, "a list of numbers") for v in value]
    elif key.kind == "vector":
        if not isinstance(value, list):
            raise SceneError(f"{p}: must be a list of numbers (got {value!r})")
        value = [number(v, "a list of numbers") for v in value]
        # a frame's motion is in space, whatever the fields of the kind that moves it
        n = 3 if p.endswith(".axis") or p.startswith("pose.") else dim
        if p == "gravity":
            if len(value) not in (1, 2, 3):
                raise SceneError(f"{p}: must have 1, 2 or 3 components (got {len(value)})")
        elif len(value) != n:
            raise SceneError(f"{p}: must have {n} components, one per field of this scene (got {len(value)})")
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
    if key.check is not None:
        key.check(value, p)
    return value


# the keys before any kind's own (``scene.kind`` is added by the schema, which knows the kinds)
HEAD = [
    Key("scene.name", "str", None, "Name used in plots and the summary; default the file name."),
    Key("scene.description", "str", "", "Free text."),
    Key(
        "gravity",
        "vector",
        [0.0, -9.81],
        "Gravitational acceleration; its length (1, 2 or 3) is the spatial dimension d.",
        "m/s^2",
    ),
    Key("time.start", "float", 0.0, "Start of the time window.", "s"),
    Key("time.end", "float", None, "End of the time window.", "s", required=True),
    Key("time.elements", "int", None, "Space-time elements along t (n_t).", required=True, minimum=1),
]

# the keys after the kinds' own: the trajectory of the tracked point, the solver, checks,
# verification and output
#: the rest-to-rest motion of a frame (ffcontrol.rigid_motion): a rigid body's pose, a beam's tip pose
POSE_KEYS = [
    Key(
        "pose.displacement",
        "vector",
        [0.0, 0.0, 0.0],
        "Translation of the moving frame's point: a body's centre of mass, a beam's tip.",
        "m",
    ),
    Key("pose.axis", "vector", [0.0, 0.0, 1.0], "World axis of the rotation."),
    Key("pose.angle", "float", 0.0, "Rotation about pose.axis.", "rad"),
    Key(
        "pose.profile",
        "choice",
        "composite_step",
        "Time profile of the rotation (and of the translation unless pose.translation_profile is set).",
        choices=("smooth_step", "composite_step", "polynomial", "double_composite_step"),
    ),
    Key(
        "pose.translation_profile",
        "choice",
        None,
        "Time profile of the translation; Ex. 5.3 (5.11) uses "
        "`double_composite_step` = (1 - cos(pi y))/2, y the composite step.",
        choices=("smooth_step", "composite_step", "polynomial", "double_composite_step"),
    ),
    Key(
        "pose.smoothness", "int", 3, "Vanishing derivatives of a polynomial profile.", minimum=1, maximum=MAX_SMOOTHNESS
    ),
    Key("pose.t0", "float", None, "Start of the maneuver.", "s", required=True),
    Key("pose.tf", "float", None, "End of the maneuver.", "s", required=True),
    Key(
        "pose.center",
        "vector",
        None,
        "A point of the rotation axis: the frame's point turns about it (an arc; with a displacement along the "
        "axis, a helix); default the frame's own point, which then only turns.",
        "m",
    ),
]

#: how a discrete system (crane, carriage) can be solved; the first is the default of ``solver.method``
DISCRETE_METHODS = ("exact", "bdf2", "cg", "dg")

TAIL = [
    *trajectory_keys("trajectory", "m"),
    *POSE_KEYS,
    Key(
        "solver.method",
        "choice",
        None,
        "How the inverse problem is solved (default: the kind's first). Continua: `stfem-recursive`: "
        "space-time FEM solved by space stepping, slab by slab from s = L (Tab. 4.1), each slab a small banded "
        "Newton solve (the fastest, same solution); `stfem`: Newton on all unknowns at once "
        "(solver.linear_solver chooses its linear solver; used by itself when only some fields are prescribed "
        "at s = L); `moc`: method of characteristics (ropes and bars). Crane and carriage: `exact`: the flat "
        "or normal-form inverse by AD; `bdf2`: BDF2 on the servo-constrained DAE (the crane's minimal "
        "extension); `cg`: continuous Galerkin in time (Rem. 4.21; the crane's (3.64) as it stands); `dg`: "
        "discontinuous Galerkin in time with the backward servo flux (Rem. 4.22; the crane's minimal "
        "extension), of degree solver.degree.",
        choices=("stfem-recursive", "stfem", "moc", "exact", "bdf2", "cg", "dg"),
    ),
    Key(
        "solver.degree",
        "int",
        None,
        'Polynomial degree in time of `solver.method = "dg"` (default: the index of its equations, the '
        "least degree of order 2; the actuation converges at order degree + 2 - index).",
        minimum=1,
        maximum=8,
    ),
    Key("solver.tolerance", "float", 1e-10, "Newton stops at this relative residual.", positive=True),
    Key("solver.max_iterations", "int", 25, "Newton iterations before giving up.", minimum=1, maximum=1000),
    Key(
        "solver.linear_solver",
        "choice",
        "march",
        "`march`: block forward substitution from s = L to s = 0 (O(n_s n_t)); a membrane marches line "
        "by line from its prescribed edge when membrane.traction_elements = membrane.elements[1], and uses "
        "`chord` otherwise; `direct`: sparse LU of the whole system (for checks; fills badly on large meshes); "
        "`chord` (membrane only): one sparse LU kept across Newton's steps.",
        choices=("march", "direct", "chord"),
    ),
    Key("solver.time_quadrature", "int", 2, "Gauss points per element along t.", minimum=1, maximum=10),
    Key(
        "solver.extrapolate",
        "bool",
        False,
        "Plan also on the mesh refined twice in s and t and combine the two by Richardson extrapolation, "
        "(4 u_{h/2} - u_h) / 3 at the scene's nodes: order 4 instead of 2 on smooth paths, for about five "
        "times the plan's solve; the console and summary.json give the difference of the two plans as an "
        "error estimate. Space-time FEM only.",
    ),
    Key(
        "checks.causality",
        "bool",
        True,
        "Refuse a time window shorter than the motion plus the wave travel time at both ends (Rem. 4.9).",
    ),
    Key(
        "checks.mesh",
        "bool",
        True,
        "Refuse a mesh whose time elements are so short against the space "
        "elements that the discrete problem amplifies high temporal frequencies along s (keep "
        "c h_t / h_s >= 1/2; see docs/theory.md).",
    ),
    Key(
        "verify.elements",
        "int",
        None,
        "Point masses - 1 of the Exudyn chain that verifies the plan; default 2 x rope.elements.",
        minimum=1,
    ),
    Key(
        "verify.steps",
        "int",
        None,
        "Time steps of the forward simulation; default 4 x time.elements "
        "(pendulum: 200 per second of the time window).",
        minimum=1,
    ),
    Key(
        "verify.tolerance",
        "float",
        None,
        "Largest admissible tracking error of the forward check, relative "
        "to the distance the tracked point travels (to the system's length if it does not move); above it, or if "
        "the forward motion diverges, `plan --verify` exits with code 4.  The default depends on the kind "
        "(`Kind.tolerance` of its kind, tabulated in docs/verification.md).",
        positive=True,
    ),
    Key(
        "verify.spectral_radius",
        "float",
        1.0,
        "Spectral radius of the generalised-alpha integrator; 1 = no numerical damping.",
        minimum=0.0,
        maximum=1.0,
    ),
    Key("output.plots", "bool", False, "Write PNG plots (same as --plots)."),
    Key("output.snapshots", "int", 9, "Rope configurations in the snapshot plot.", minimum=2, maximum=100),
    Key("output.verify", "bool", False, "Verify the plan by forward simulation (same as --verify)."),
    Key("output.animate", "bool", False, "Write animation.html (same as --animate)."),
    *[
        Key(path, kind, None, doc, unit, positive=kind != "float" or not path.endswith("_min"), nonnegative=True)
        for path, kind, unit, doc in (
            (
                "limits.force_max",
                "float",
                "N",
                "Largest magnitude of each applied force (each rope's top, a beam's end force); a larger "
                "peak refuses the plan (exit code 3; `--keep-infeasible` writes it).",
            ),
            (
                "limits.tension_min",
                "float",
                "N",
                "Least tension anywhere in each rope, at every time node; above 0 it keeps a margin against slack.",
            ),
            ("limits.tension_max", "float", "N", "Largest tension anywhere in each rope."),
            (
                "limits.pull_min",
                "float",
                "N",
                "Least pull of each rope on the body (the force at its attachment), at every time node.",
            ),
            ("limits.moment_max", "float", "N m", "Largest magnitude of the moment applied at a beam's end."),
            (
                "limits.torque_max",
                "triple",
                "N m",
                "Largest magnitude of each joint torque of the arm (A, B, C): one value for all, or three.",
            ),
            (
                "limits.carrier_speed_max",
                "float",
                "m/s",
                "Largest speed of each rope's top, the path its carrier must follow (`rope.carrier.mass`).",
            ),
            (
                "limits.carrier_accel_max",
                "float",
                "m/s^2",
                "Largest acceleration of each rope's top, the path its carrier must follow.",
            ),
            (
                "limits.joint_speed_max",
                "triple",
                "rad/s",
                "Largest magnitude of each joint speed of the arm (A, B, C): one value for all, or three.",
            ),
        )
    ],
]

#: the keys of every kind
UNIVERSAL = ("scene", "time.start", "time.end", "verify.steps")
# Groups of the other shared keys, which a kind takes by naming them in its ``uses``; a pattern
# names a key or a whole table.
PLANNED = ("time.elements", "output.plots", "output.verify", "verify.tolerance")
SPACE_TIME = (
    "solver.tolerance",
    "solver.max_iterations",
    "checks.causality",
    "checks.mesh",
    "output.animate",
    "output.snapshots",
)
CONTINUUM_1D = (
    "verify.elements",
    "solver.method",
    "solver.linear_solver",
    "solver.time_quadrature",
    "solver.extrapolate",
    "verify.spectral_radius",
)
GRAVITY = ("gravity",)
# the limits a plan of a kind is judged against (ffcontrol.limits), by what its actuators and ropes do
ROPE_LIMITS = ("limits.force_max", "limits.tension_min", "limits.tension_max")
CARRIER_LIMITS = ("limits.carrier_speed_max", "limits.carrier_accel_max")
BEAM_LIMITS = ("limits.force_max", "limits.moment_max")
TRAJECTORY = ("trajectory",)
POSE = ("pose",)


def matches(path, pattern):
    """Whether the key ``path`` is ``pattern`` or lies in the table ``pattern``.

    Parameters
    ----------
    path : str
        A dotted key.
    pattern : str
        A dotted key or table name.

    Returns
    -------
    bool
    """
    return path == pattern or path.startswith(pattern + ".")
