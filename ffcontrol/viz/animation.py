"""Self-contained HTML animation of a feedforward plan (meshcat viewer).

The page shows the rope moving through the planned motion, the end mass
(if any), the prescribed path ``gamma`` of the end ``s = L`` with a marker
at its current point, and the force the actuator applies at ``s = 0``,
``u = -n(0, t)``, as an arrow.  Play, pause and a time scrubber come from
meshcat's animation controls.

A planar geometrically exact beam (``plan.kind == "beam"``, nodal fields
x, y, theta) is drawn the same way along its centre line, plus:

* the cross-section director ``d1 = (-sin theta, cos theta)`` of every
  node (every k-th of a fine mesh, both ends always) as a thin bar turning
  with theta, so bending and shear are visible;
* the end body, if ``end_mass > 0``, as a cube turning with the end;
* the prescribed orientation of ``s = L`` (if theta is enforced) as a
  longer, thinner green bar at the target, along the prescribed ``d1``;
* the applied torque ``m = -m(0, t)`` as a three-quarter ring with an
  arrow head around ``s = 0``.  The ring's radius is proportional to
  ``|m|`` (it shrinks to nothing when the torque vanishes), the head shows
  the sense (counter-clockwise in the viewer, i.e. from +x towards +y, for
  ``m > 0``), and the gap of the ring faces along the beam, ``d3`` at
  ``s = 0``, so the ring does not cover the beam.  A negative torque is
  drawn as the ring turned half a turn about ``d3``, which mirrors its
  sense.

A cooperative transport (``plan.kind == "transport"``: a rigid body carried
by four ropes, thesis Sec. 5.1) shows:

* the body as a translucent box with its edges (the body's side lengths,
  or the box around the attachment points), moved with its centre and
  turned so that its axes lie along the directors ``d1, d2, d3``;
* the four ropes, drawn as a single rope is;
* the prescribed path of the body's centre as a line;
* the force applied at each rope's top, ``u^k = -n^k(0, t)``, as an arrow,
  and (unless switched off) the contact force ``n^k`` each rope applies to
  the body as a thicker arrow at its attachment point, both on one scale.

The caption lists the ropes with the range of their tension at the top
and at the body.

A rotational arm (``plan.kind == "arm"``: two rigid links and a flexible
beam, thesis Sec. 5.2) shows:

* the beam, from the clamp C to the tool P, drawn as a beam plan is, with
  the tool path and orientation prescribed at P; the force and torque
  the hub applies to the beam are internal to the arm and left out;
* the rigid links A-B and B-C as thicker cylinders between the joints,
  the fixed joint A as a cube, B and C as spheres;
* the path of C as a line;
* the three motor torques m_A, m_B, m_C as torque rings (as the beam's
  torque above) around A, B and C on one common scale, each with its gap
  along the body the motor drives (link 1, link 2, the beam at its
  clamp); a motor torque is the one applied to that distal body,
  counter-clockwise positive.

The page is built in-process: the scene is described with meshcat's
geometry, animation and command classes, each lowered command is packed
with ``umsgpack`` and embedded as base64 next to the inlined viewer script
``main.min.js``.  No meshcat server is started and the page loads nothing
from the network, so the file can be archived with the results and opened
offline.

How the rope moves: meshcat animates properties of scene objects
(transforms, visibility) but not the vertices of a geometry.  Every
element of the rope is therefore a cylinder of unit height whose position
(element midpoint), rotation (cylinder axis onto the element) and scale
along its axis (element length) are animated.  The keyframe tracks are
written as packed ``Float32Array`` s (times and values), which three.js
reads directly; the default meshcat lowering (one small map per key) would
make the file about three times larger.

Coordinates: meshcat's up axis is z.  A planar plan (``d = 2``, gravity
along -y, and the centre line of a beam) is embedded as
``(x, y) -> (x, 0, y)`` and a bar (``d = 1``) as ``x -> (x, 0, 0)``;
spatial plans (``d = 3``, gravity along -z) are drawn as they are.  A
rotation by theta in the x-y plane is then a rotation by -theta about
meshcat's y axis.

For automated checks the page records script errors (``window.onerror``,
unhandled promise rejections and ``console.error``) as a JSON list in
``document.body.dataset.errors``, sets ``document.body.dataset.ready`` to
``"1"`` once the viewer exists and every command is handled, and counts
animation frames in ``document.body.dataset.frames``.

meshcat is imported inside the functions, so importing :mod:`ffcontrol`
does not load it.
"""

from __future__ import annotations

import base64
import functools
import html
import json
import math
import os
import pathlib
import tempfile
import warnings

import numpy as np

__all__ = ["animation_html", "write_animation"]

# Largest number of animation frames a page may hold; beyond it the file
# grows past what a browser loads comfortably.
MAX_FRAMES = 10_000

# Sizes relative to the scene size S (diagonal of the box the motion spans).
_ROPE_RADIUS = 0.006
_BEAM_RADIUS = 0.009
_DIRECTOR_LENGTH = 0.08     # cross-section bar of a beam
_DIRECTOR_WIDTH = 0.006
_TORQUE_RADIUS = 0.09       # ring at the largest |m|
_TORQUE_TUBE = 0.009
_TORQUE_HEAD = 0.05
_MASS_RADIUS = 0.03
_TARGET_RADIUS = 0.012
_ARROW_LENGTH = 0.25        # longest arrow (largest |u|)
_SHAFT_RADIUS = 0.006
_HEAD_RADIUS = 0.016
_HEAD_LENGTH = 0.05

_ROPE_COLOR = 0xFF6A00      # orange: stands out on the blue backdrop
_MASS_COLOR = 0xC8C8C8
_PATH_COLOR = 0xFFFFFF
_TARGET_COLOR = 0x33DD66
_FORCE_COLOR = 0xE0201B
_DIRECTOR_COLOR = 0xFFE14D  # pale yellow: apart from the orange beam
_TORQUE_COLOR = 0xE040FB    # magenta: apart from the red force arrow
_BODY_COLOR = 0x2FD67B      # green: apart from the blue sky and the orange ropes
_BODY_EDGE_COLOR = 0xD9FFE8
_CONTACT_COLOR = 0xE040FB   # magenta: apart from the red applied forces
_LINK_COLOR = 0xA3A8AD      # neutral grey: rigid, apart from the orange beam and the blue sky
_JOINT_COLOR = 0x455A64     # dark slate: apart from the light links and the tool body
_C_PATH_COLOR = 0x4DD0E1    # cyan: apart from the white tool path

# Cooperative transport: number of ropes, see of the body through its
# faces (the ropes run to attachment points inside or behind it), and
# contact arrows a little thicker than the ropes they lie along.
_ROPES = 4
_BODY_OPACITY = 0.7
_CONTACT_THICKNESS = 1.6

# Rotational arm: joints A, B, C (one motor each) and the sizes of its
# rigid links and joints relative to the scene size, links twice as thick
# as the beam so rigid and flexible parts tell apart.
_ARM_JOINTS = 3
_LINK_RADIUS = 0.018
_JOINT_RADIUS = 0.026

# Arc of the torque ring [rad] and its start, measured from d3 at s = 0;
# the remaining quarter is the gap around the beam.
_TORQUE_ARC = 1.5 * math.pi
_TORQUE_START = 0.25 * math.pi

# A beam is drawn with at most this many cross-section directors; more
# would merge into a band on a fine mesh.
_MAX_DIRECTORS = 41

# Planar beam: nodal fields (x, y, theta) and actuated components.
_BEAM_FIELDS = ("x", "y", "theta")
_BEAM_ACTUATION = ("fx", "fy", "m")

# meshcat's default perspective camera (vertical field of view [deg]).
_CAMERA_FOV = 75.0
# Width/height the view is fitted for: below the usual landscape window,
# because the opened control panel covers the right quarter of the page.
_FIT_ASPECT = 1.0
_FIT_MARGIN = 1.2
# Upward shift of the motion in the view (fraction of the view's height),
# clearing the caption at the bottom of the page.
_FIT_LIFT = 0.06

# Scene-tree group holding everything drawn from the plan.
_ROOT = "plan"


# ---------------------------------------------------------------- inputs

def plan_array(plan, name, ndim):
    """Attribute ``name`` of the plan as a finite float array of ``ndim`` dimensions."""
    try:
        value = getattr(plan, name)
    except AttributeError:
        raise ValueError(f"plan has no attribute {name!r}") from None
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"plan.{name} is not a numeric array: {exc}") from None
    if a.ndim != ndim:
        raise ValueError(f"plan.{name} must have {ndim} dimensions, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"plan.{name} contains non-finite values")
    return a


def _listed(plan, key, default):
    """Entry ``key`` of ``plan.stats`` as a tuple, ``default`` if absent."""
    stats = getattr(plan, "stats", None)
    value = stats.get(key) if isinstance(stats, dict) else None
    return tuple(default if value is None else value)


def _times(plan):
    """``plan.t``, checked: at least two nodes, strictly increasing."""
    t = plan_array(plan, "t", 1)
    if t.size < 2:
        raise ValueError(f"plan.t needs at least two time nodes, got {t.size}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("plan.t must be strictly increasing")
    return t


def _checked_plan(plan):
    """Arrays of a plan after checking their shapes and values."""
    kind = getattr(plan, "kind", None) or "rope"
    if kind not in ("rope", "beam"):
        raise ValueError(f"plan.kind must be 'rope' or 'beam', got {kind!r}")
    t = _times(plan)
    x = plan_array(plan, "x", 3)
    u = plan_array(plan, "u", 2)
    gamma = plan_array(plan, "gamma", 2)
    n_t1, n_s1, d = x.shape
    if d not in (1, 2, 3):
        raise ValueError(f"plan.x must have 1, 2 or 3 coordinates per node, got {d}")
    if n_t1 != t.size:
        raise ValueError(f"plan.x has {n_t1} time levels but plan.t has {t.size}")
    if kind == "beam" and d != len(_BEAM_FIELDS):
        raise ValueError(f"plan.x of a beam must hold (x, y, theta) per node, got {d} fields")
    if n_s1 < 2:
        raise ValueError(f"plan.x needs at least two nodes along the {kind}, got {n_s1}")
    for name, a in (("u", u), ("gamma", gamma)):
        if a.shape != (t.size, d):
            raise ValueError(f"plan.{name} must have shape {(t.size, d)}, got {a.shape}")
    try:
        end_mass = float(getattr(plan, "end_mass", 0.0))
    except (TypeError, ValueError):
        raise ValueError("plan.end_mass must be a number") from None
    if not (math.isfinite(end_mass) and end_mass >= 0.0):
        raise ValueError(f"plan.end_mass must be finite and >= 0, got {end_mass}")
    return dict(t=t, x=x, u=u, gamma=gamma, end_mass=end_mass, kind=kind,
                servo=_listed(plan, "servo", _BEAM_FIELDS),
                actuation=_listed(plan, "actuation", _BEAM_ACTUATION),
                name=str(getattr(plan, "name", kind)),
                scene_name=str(getattr(plan, "scene_name", "")))


def _frame_count(span, fps, duration):
    """Number of animation frames for a plan of ``span`` seconds, checking the options."""
    if isinstance(fps, bool) or not isinstance(fps, (int, float, np.integer, np.floating)):
        raise ValueError(f"fps must be a number, got {fps!r}")
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be finite and > 0, got {fps}")
    if duration is None:
        duration = span
    elif isinstance(duration, bool) or not isinstance(
            duration, (int, float, np.integer, np.floating)):
        raise ValueError(f"duration must be a number or None, got {duration!r}")
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be finite and > 0, got {duration}")
    frames = max(2, int(round(duration * fps)) + 1)
    if frames > MAX_FRAMES:
        raise ValueError(f"fps * duration gives {frames} frames, more than {MAX_FRAMES}; "
                         "lower fps or duration")
    return frames


# ------------------------------------------------------------- geometry

def _embed(a):
    """Map d-dimensional points (last axis) to meshcat's z-up space."""
    d = a.shape[-1]
    out = np.zeros(a.shape[:-1] + (3,))
    if d == 3:
        out[...] = a
    else:
        # planar: y (gravity along -y) becomes meshcat's up axis z; a bar
        # keeps its axis x.  Both lie in the x-z plane the camera faces.
        out[..., 0] = a[..., 0]
        if d == 2:
            out[..., 2] = a[..., 1]
    return out


def _resample(t, values, times):
    """Linear interpolation in time of an array whose first axis is time."""
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, t.size - 2)
    w = ((times - t[i]) / (t[i + 1] - t[i])).reshape((-1,) + (1,) * (values.ndim - 1))
    return (1.0 - w) * values[i] + w * values[i + 1]


def _unit_or_previous(vec, fallback):
    """Unit vectors along the first axis; zero vectors keep the last direction.

    The direction of a vanishing force or element is undefined; holding the
    previous one avoids a spinning arrow when |u| passes through zero.
    """
    n = np.linalg.norm(vec, axis=-1, keepdims=True)
    tiny = 1e-12 * max(float(n.max()), 1.0)
    out = np.empty_like(vec)
    last = np.broadcast_to(np.asarray(fallback, float), vec.shape[1:]).copy()
    for k in range(vec.shape[0]):
        ok = n[k, ..., 0] > tiny
        last = np.where(ok[..., None], vec[k] / np.where(ok[..., None], n[k], 1.0), last)
        out[k] = last
    return out


def _quaternion_y_to(direction):
    """Quaternions (x, y, z, w) turning the +y axis onto unit ``direction``.

    three.js cylinders stand along +y, so this is the rotation that lays a
    cylinder onto an element or force.  The shortest arc is used; it is
    undefined for the exactly opposite direction, where a half turn about x
    is taken instead.
    """
    dx, dy, dz = direction[..., 0], direction[..., 1], direction[..., 2]
    q = np.stack([dz, np.zeros_like(dy), -dx, 1.0 + dy], axis=-1)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    flip = n < 1e-9
    return np.where(flip, [1.0, 0.0, 0.0, 0.0], q / np.where(flip, 1.0, n))


def _quaternion_theta(theta):
    """Quaternions (x, y, z, w) of a rotation by ``theta`` in the plan's x-y plane.

    The x-y plane is the viewer's x-z plane, where a turn from +x towards
    +z is one by ``-theta`` about +y.  Local +x then points along the axis
    director d3 and local +z along the cross-section director d1.
    """
    half = 0.5 * np.asarray(theta, dtype=float)
    zeros = np.zeros_like(half)
    return np.stack([zeros, -np.sin(half), zeros, np.cos(half)], axis=-1)


def _quaternion_product(a, b):
    """Hamilton product ``a * b`` of quaternions (x, y, z, w), i.e. ``b`` first."""
    av, aw = a[..., :3], a[..., 3:]
    bv, bw = b[..., :3], b[..., 3:]
    vec = aw * bv + bw * av + np.cross(av, bv)
    w = aw * bw - np.sum(av * bv, axis=-1, keepdims=True)
    return np.concatenate([vec, w], axis=-1)


def _matrix(quaternion, position):
    """Homogeneous 4 x 4 transform of a unit quaternion (x, y, z, w) and a shift."""
    qx, qy, qz, qw = quaternion
    m = np.eye(4)
    m[:3, :3] = [
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ]
    m[:3, 3] = position
    return m


def _director_nodes(n_nodes):
    """Nodes of a beam that get a drawn director, both ends included."""
    stride = max(1, -(-n_nodes // _MAX_DIRECTORS))
    return np.unique(np.append(np.arange(0, n_nodes, stride), n_nodes - 1))


def _camera_distance(corners, center, view, vfov_deg, aspect, margin):
    """Distance from ``center`` along unit ``view`` that frames ``corners``."""
    forward = -view
    right = np.cross(forward, [0.0, 0.0, 1.0])
    if np.linalg.norm(right) < 1e-9:
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    tan_v = math.tan(math.radians(vfov_deg) / 2.0)
    tan_h = aspect * tan_v
    q = corners - center
    lateral = np.maximum(np.abs(q @ right) / tan_h, np.abs(q @ up) / tan_v)
    return float(np.max(q @ view + margin * lateral))


# -------------------------------------------------------------- meshcat

def _import_meshcat():
    """The meshcat package, imported without its server's deprecation warning."""
    with warnings.catch_warnings():
        # the package imports meshcat's zmq server module, which warns about
        # a deprecated pyzmq event loop; the page never uses that server
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat
    return meshcat


@functools.lru_cache(maxsize=None)
def _array_track_class():
    """A meshcat animation track lowered as packed Float32Arrays.

    three.js accepts a keyframe track either as a list of ``{time, value}``
    keys (meshcat's lowering) or as flat ``times`` and ``values`` arrays; the
    viewer's msgpack decoder turns meshcat's Float32Array extension type into
    a typed array, so the flat form costs four bytes per number.
    """
    import umsgpack
    from meshcat.animation import AnimationTrack
    from meshcat.geometry import threejs_type

    _, float32_ext = threejs_type(np.dtype(np.float32))

    class ArrayTrack(AnimationTrack):
        __slots__ = ()

        def lower(self):
            return {
                "name": "." + self.name,
                "type": self.jstype,
                "times": umsgpack.Ext(float32_ext, np.asarray(self.frames, np.float32).tobytes()),
                "values": umsgpack.Ext(float32_ext, np.asarray(self.values, np.float32).tobytes()),
            }

    return ArrayTrack


def _read_viewer_js():
    """meshcat's bundled viewer script, safe to inline in a ``<script>`` element."""
    meshcat = _import_meshcat()
    root = pathlib.Path(meshcat.__file__).resolve().parent / "viewer" / "dist"
    js = (root / "main.min.js").read_text(encoding="utf-8")
    # a literal "</script" inside the inlined code would end the element
    return js.replace("</script", "<\\/script").replace("</SCRIPT", "<\\/SCRIPT")


@functools.lru_cache(maxsize=None)
def _torus_class():
    """A meshcat geometry lowered as three.js's ``TorusGeometry`` (a ring or an arc of it).

    meshcat 0.3.2 has no torus of its own, but the viewer's three.js object
    loader builds one from its parameters, which keeps the ring a few bytes
    instead of a triangle mesh.
    """
    from meshcat.geometry import Geometry

    class Torus(Geometry):
        def __init__(self, radius, tube, arc=2.0 * math.pi, radial_segments=12,
                     tubular_segments=64):
            super().__init__()
            self.radius, self.tube, self.arc = float(radius), float(tube), float(arc)
            self.radial_segments = int(radial_segments)
            self.tubular_segments = int(tubular_segments)

        def lower(self, object_data):
            return {"uuid": self.uuid, "type": "TorusGeometry", "radius": self.radius,
                    "tube": self.tube, "radialSegments": self.radial_segments,
                    "tubularSegments": self.tubular_segments, "arc": self.arc}

    return Torus


class _Commands:
    """meshcat commands and animation clips of a page under construction.

    Parameters
    ----------
    frames : int
        Number of animation frames.
    fps : float
        Frames per second; clip time of frame ``k`` is ``k / fps``.
    """

    def __init__(self, frames, fps):
        self.frames = frames
        self.fps = fps
        self.keys = np.arange(frames, dtype=float)
        self.commands = []
        self.clips = {}

    def append(self, command):
        """Add one meshcat command object."""
        self.commands.append(command)

    def clip(self, path, **tracks):
        """Animate properties of the scene node at ``path``.

        Parameters
        ----------
        path : meshcat.path.Path
            Node whose properties are animated.
        **tracks
            ``property=(jstype, values)`` with ``values`` of one row per
            frame, e.g. ``position=("vector3", array (frames, 3))``.
        """
        from meshcat.animation import AnimationClip

        track = _array_track_class()
        clip = AnimationClip(fps=self.fps)
        for prop, (jstype, values) in tracks.items():
            clip.tracks[prop] = track(prop, jstype, self.keys, np.asarray(values).reshape(-1))
        self.clips[path] = clip


def _add_rope(out, group, x, radius, material, fallback):
    """Draw a rope (or a beam's centre line) as animated unit cylinders.

    One cylinder per element, see the module docstring, at the paths
    ``group + ("e000",)``, ``group + ("e001",)``, ...

    Parameters
    ----------
    out : _Commands
        Commands and clips to add to.
    group : tuple of str
        Path of the scene group holding the elements.
    x : ndarray (frames, n_s + 1, 3)
        Nodal positions (embedded coordinates) at the frames.
    radius : float
        Radius of the cylinders [m].
    material : meshcat.geometry.Material
        Their material.
    fallback : array_like (3,)
        Direction of an element that has zero length from the start.
    """
    import meshcat.geometry as g
    from meshcat.commands import SetObject
    from meshcat.path import Path

    a, b = x[:, :-1], x[:, 1:]
    length = np.linalg.norm(b - a, axis=-1)
    quat = _quaternion_y_to(_unit_or_previous(b - a, fallback))
    mid = 0.5 * (a + b)
    scale = np.ones_like(mid)
    # a zero scale would make the cylinder's transform singular
    scale[..., 1] = np.maximum(length, 1e-9 * radius)
    for j in range(mid.shape[1]):
        path = Path(tuple(group) + (f"e{j:03d}",))
        out.append(SetObject(g.Cylinder(1.0, radius), material, path=path))
        out.clip(path, position=("vector3", mid[:, j]), quaternion=("quaternion", quat[:, j]),
                 scale=("vector3", scale[:, j]))


def _add_arrow(out, group, base, vec, scale, size, material, thickness=1.0):
    """Draw a force as an animated arrow.

    A group at ``base`` turned onto ``vec`` holds a shaft scaled along its
    axis (path ``group + ("shaft",)``) and a head at the shaft's tip
    (``group + ("head",)``); a short arrow gets a head of half its length.

    Parameters
    ----------
    out : _Commands
        Commands and clips to add to.
    group : tuple of str
        Path of the arrow's group.
    base : ndarray (frames, 3)
        Where the arrow starts (embedded coordinates).
    vec : ndarray (frames, 3)
        The force (embedded components) [N].
    scale : float
        Arrow length per force [m/N].
    size : float
        Scene size [m]; the shaft and head are sized relative to it.
    material : meshcat.geometry.Material
        Material of shaft and head.
    thickness : float, optional
        Factor on the radii of shaft and head.

    Returns
    -------
    ndarray (frames, 3)
        Tips of the arrow, for the view to take in.
    """
    import meshcat.geometry as g
    from meshcat.commands import SetObject
    from meshcat.path import Path

    frames = base.shape[0]
    arrow = scale * np.linalg.norm(vec, axis=-1)
    head = np.minimum(_HEAD_LENGTH * size, 0.5 * arrow)
    shaft = np.maximum(arrow - head, 1e-9 * size)
    zeros = np.zeros(frames)
    group = tuple(group)
    out.append(SetObject(g.Cylinder(1.0, thickness * _SHAFT_RADIUS * size), material,
                         path=Path(group + ("shaft",))))
    out.append(SetObject(g.Cylinder(_HEAD_LENGTH * size, radiusTop=0.0,
                                    radiusBottom=thickness * _HEAD_RADIUS * size),
                         material, path=Path(group + ("head",))))
    out.clip(Path(group), position=("vector3", base),
             quaternion=("quaternion", _quaternion_y_to(_unit_or_previous(vec, [0, 0, 1]))))
    out.clip(Path(group + ("shaft",)),
             position=("vector3", np.stack([zeros, 0.5 * shaft, zeros], axis=-1)),
             scale=("vector3", np.stack([np.ones(frames), shaft, np.ones(frames)], axis=-1)))
    head_scale = np.maximum(head / (_HEAD_LENGTH * size), 1e-9)
    out.clip(Path(group + ("head",)),
             position=("vector3", np.stack([zeros, shaft + 0.5 * head, zeros], axis=-1)),
             scale=("vector3", np.repeat(head_scale[:, None], 3, axis=1)))
    return base + scale * vec


def _sampled(data, times):
    """The motion of a rope or beam plan at the frame times.

    Returns
    -------
    dict
        ``n_pos`` (coordinates of a position: 2 for a beam, whose angles
        are drawn apart), ``x`` (frames, n_s + 1, 3) embedded nodal
        positions, ``theta`` (frames, n_s + 1) cross-section angles of a
        beam (None for a rope), ``gamma_nodes`` (n_t + 1, 3) and
        ``gamma`` (frames, 3) the embedded prescribed path, and
        ``show_path``, whether that path is enforced and worth drawing.
    """
    t = data["t"]
    beam = data["kind"] == "beam"
    n_pos = 2 if beam else data["x"].shape[-1]
    servo = data["servo"]
    return dict(
        n_pos=n_pos,
        x=_embed(_resample(t, data["x"][..., :n_pos], times)),
        theta=_resample(t, data["x"][..., 2], times) if beam else None,
        gamma_nodes=_embed(data["gamma"][:, :n_pos]),
        gamma=_embed(_resample(t, data["gamma"][:, :n_pos], times)),
        # only enforced components of gamma are a prescription worth drawing
        show_path=not beam or ("x" in servo and "y" in servo))


def _scene_size(points):
    """Size S of a scene (diagonal of the box around ``points``) and that box."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    size = float(np.linalg.norm(hi - lo))
    return (size if size > 1e-9 else 1.0), lo, hi


def _add_body(out, data, s, times, size):
    """Draw a rope or beam, the prescribed motion of its end and its end mass.

    Parameters
    ----------
    out : _Commands
        Commands and clips to add to.
    data : dict
        Output of :func:`_checked_plan`.
    s : dict
        Output of :func:`_sampled`.
    times : ndarray (frames,)
        Plan times of the frames.
    size : float
        Scene size [m].

    Returns
    -------
    list of ndarray (3,)
        Points beyond the nodes (directors, end body) the view must take in.
    """
    import meshcat.geometry as g
    from meshcat.commands import SetObject
    from meshcat.path import Path

    t = data["t"]
    beam = data["kind"] == "beam"
    x, theta, gamma = s["x"], s["theta"], s["gamma"]
    commands, add_clip = out.commands, out.clip
    r_rope = (_BEAM_RADIUS if beam else _ROPE_RADIUS) * size
    _add_rope(out, (_ROOT, data["kind"]), x, r_rope, _rope_material(),
              [1.0, 0.0, 0.0] if beam else [0.0, 0.0, -1.0])

    extent = []
    bar = _DIRECTOR_LENGTH * size
    width = _DIRECTOR_WIDTH * size
    if beam:
        # cross-section directors: bars along local z, i.e. along d1
        # once turned by theta (see _quaternion_theta)
        director_material = g.MeshPhongMaterial(color=_DIRECTOR_COLOR, emissive=0x4A3A00)
        for j in _director_nodes(x.shape[1]):
            path = Path((_ROOT, "directors", f"n{j:03d}"))
            commands.append(SetObject(g.Box([width, width, bar]), director_material, path=path))
            add_clip(path, position=("vector3", x[:, j]),
                     quaternion=("quaternion", _quaternion_theta(theta[:, j])))
        extent += [x.max(axis=(0, 1)) + 0.5 * bar, x.min(axis=(0, 1)) - 0.5 * bar]

    # prescribed path of s = L (static) and the point on it at time t
    if s["show_path"]:
        line = g.PointsGeometry(s["gamma_nodes"].T.astype(np.float32))
        commands.append(SetObject(g.Line(line, g.LineBasicMaterial(color=_PATH_COLOR)),
                                  path=Path((_ROOT, "gamma", "path"))))
        commands.append(SetObject(g.Sphere(_TARGET_RADIUS * size),
                                  g.MeshPhongMaterial(color=_TARGET_COLOR, emissive=0x0B4A1F),
                                  path=Path((_ROOT, "gamma", "target"))))
        add_clip(Path((_ROOT, "gamma", "target")), position=("vector3", gamma))
    if beam and "theta" in data["servo"]:
        # longer and thinner than the end's own director: its ends stick
        # out on both sides while the end follows, and any lag of the
        # orientation shows as an angle between the two
        gamma_theta = _resample(t, data["gamma"][:, 2], times)
        path = Path((_ROOT, "gamma", "orientation"))
        commands.append(SetObject(g.Box([0.6 * width, 0.6 * width, 1.6 * bar]),
                                  g.MeshPhongMaterial(color=_TARGET_COLOR, emissive=0x0B4A1F),
                                  path=path))
        add_clip(path, position=("vector3", gamma if s["show_path"] else x[:, -1]),
                 quaternion=("quaternion", _quaternion_theta(gamma_theta)))

    if data["end_mass"] > 0:
        r_mass = _MASS_RADIUS * size
        mass_material = g.MeshPhongMaterial(color=_MASS_COLOR, emissive=0x303030)
        if beam:
            # a cube, so the rigid end body is seen to turn with the end
            commands.append(SetObject(g.Box([1.6 * r_mass] * 3), mass_material,
                                      path=Path((_ROOT, "end_mass"))))
            add_clip(Path((_ROOT, "end_mass")), position=("vector3", x[:, -1]),
                     quaternion=("quaternion", _quaternion_theta(theta[:, -1])))
        else:
            commands.append(SetObject(g.Sphere(r_mass), mass_material,
                                      path=Path((_ROOT, "end_mass"))))
            add_clip(Path((_ROOT, "end_mass")), position=("vector3", x[:, -1]))
        extent += [x[:, -1].max(axis=0) + r_mass, x[:, -1].min(axis=0) - r_mass]
    return extent


def _add_torque_ring(out, group, position, angle, m, m_max, size):
    """Draw an applied torque as the animated ring of the module docstring.

    The ring is built in its group's x-z plane with the gap around +x; the
    group is placed at ``position``, turned by ``angle`` (gap along the
    direction of that angle in the plan's plane), mirrored for ``m < 0``
    and scaled with ``|m| / m_max``.

    Parameters
    ----------
    out : _Commands
        Commands and clips to add to.
    group : tuple of str
        Path of the ring's group; the ring and its head are its children
        ``"ring"`` and ``"head"``.
    position : ndarray (frames, 3)
        Centre of the ring (embedded coordinates).
    angle : ndarray (frames,)
        Angle in the plan's x-y plane the gap faces [rad].
    m : ndarray (frames,)
        The torque [N m].
    m_max : float
        Torque drawn at the full radius (> 0) [N m].
    size : float
        Scene size [m].

    Returns
    -------
    float
        Largest reach of ring and head from the centre [m].
    """
    import meshcat.geometry as g
    from meshcat.commands import SetObject, SetTransform
    from meshcat.path import Path

    group = tuple(group)
    radius = _TORQUE_RADIUS * size
    torque_material = g.MeshPhongMaterial(color=_TORQUE_COLOR, emissive=0x4A0060)
    tube = _TORQUE_TUBE * size
    cone = _TORQUE_HEAD * size
    # three.js's torus lies in its x-y plane and starts at +x: turn it
    # by the start angle there, then lay that plane onto x-z (y -> z)
    ring_rotation = _quaternion_product(
        np.array([math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)]),
        np.array([0.0, 0.0, math.sin(_TORQUE_START / 2), math.cos(_TORQUE_START / 2)]))
    ring = Path(group + ("ring",))
    out.append(SetObject(_torus_class()(radius, tube, _TORQUE_ARC), torque_material, path=ring))
    out.append(SetTransform(_matrix(ring_rotation, np.zeros(3)), ring))
    # the head's base sits on the end of the arc, pointing along the
    # direction of increasing angle (counter-clockwise in the view)
    end = _TORQUE_START + _TORQUE_ARC
    tangent = np.array([-math.sin(end), 0.0, math.cos(end)])
    base = radius * np.array([math.cos(end), 0.0, math.sin(end)])
    head_path = Path(group + ("head",))
    out.append(SetObject(g.Cylinder(cone, radiusTop=0.0, radiusBottom=2.2 * tube),
                         torque_material, path=head_path))
    out.append(SetTransform(_matrix(_quaternion_y_to(tangent), base + 0.5 * cone * tangent),
                            head_path))
    flip = np.where((m < 0)[:, None], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    turn = _quaternion_product(_quaternion_theta(angle), flip)
    size_m = np.maximum(np.abs(m) / m_max, 1e-9)
    out.clip(Path(group), position=("vector3", position), quaternion=("quaternion", turn),
             scale=("vector3", np.repeat(size_m[:, None], 3, axis=1)))
    return radius + tube + cone


def _add_actuation(out, data, s, times, size):
    """Draw the force (an arrow) and, for a beam, the torque (a ring) applied at s = 0.

    Parameters are those of :func:`_add_body`.

    Returns
    -------
    extent : list of ndarray (3,)
        Points of the arrow and the ring the view must take in.
    facts : dict
        ``u_max``, ``force_scale``, ``m_max`` and ``torque_radius`` for
        the caption.
    """
    t = data["t"]
    x = s["x"]
    extent = []
    u = _embed(_resample(t, data["u"][:, :s["n_pos"]], times))      # (frames, 3)
    u_max = float(np.linalg.norm(u, axis=-1).max())
    force_scale = _ARROW_LENGTH * size / u_max if u_max > 0 else 0.0
    if u_max > 0:
        tips = _add_arrow(out, (_ROOT, "force"), x[:, 0], u, force_scale, size,
                          _force_material())
        extent += [tips.max(axis=0), tips.min(axis=0)]

    # the ring's gap faces along d3 at s = 0, so it does not cover the beam
    m = _resample(t, data["u"][:, 2], times) if data["kind"] == "beam" else np.zeros(times.size)
    m_max = float(np.abs(m).max())
    torque_radius = _TORQUE_RADIUS * size if m_max > 0 else 0.0
    if m_max > 0:
        reach = _add_torque_ring(out, (_ROOT, "torque"), x[:, 0], s["theta"][:, 0], m, m_max,
                                 size)
        extent += [x[:, 0].max(axis=0) + reach, x[:, 0].min(axis=0) - reach]
    return extent, dict(u_max=u_max, force_scale=force_scale, m_max=m_max,
                        torque_radius=torque_radius)


def _finish(out, extent, d, size):
    """Place the camera, start the looping animation and lower the commands."""
    from meshcat.animation import Animation
    from meshcat.commands import SetAnimation

    out.commands += _view_commands(np.array(extent), d, size)
    # loop forever: a one-shot clip would stop and jump back to t = 0
    out.append(SetAnimation(Animation(clips=out.clips), play=True, repetitions=math.inf))
    return [c.lower() for c in out.commands]


def _playback(t, frames, fps):
    """Start time of the plan and plan seconds per second of playback."""
    return dict(t0=float(t[0]), rate=float((t[-1] - t[0]) / ((frames - 1) / fps)))


def _scene(data, frames, fps):
    """Lowered meshcat commands of the animated scene and facts for the page."""
    t = data["t"]
    times = np.linspace(t[0], t[-1], frames)
    s = _sampled(data, times)
    pts = np.concatenate([s["x"].reshape(-1, 3)] + ([s["gamma_nodes"]] if s["show_path"] else []))
    size, lo, hi = _scene_size(pts)

    out = _Commands(frames, fps)
    extent = [hi, lo] + _add_body(out, data, s, times, size)     # what the camera must take in
    more, facts = _add_actuation(out, data, s, times, size)
    lowered = _finish(out, extent + more, s["n_pos"], size)
    facts.update(_playback(t, frames, fps), frames=frames, size=size)
    return lowered, facts


def _checked_arm(plan):
    """Arrays of a rotational arm plan after checking their shapes and values."""
    t = _times(plan)
    out = dict(t=t)
    for name, shape in (("u", (_ARM_JOINTS,)), ("q", (_ARM_JOINTS,)),
                        ("joints", (_ARM_JOINTS, 2))):
        a = plan_array(plan, name, 1 + len(shape))
        if a.shape != (t.size,) + shape:
            raise ValueError(f"plan.{name} must have shape {(t.size,) + shape}, got {a.shape}")
        out[name] = a
    beam = getattr(plan, "beam", None)
    if beam is None:
        raise ValueError("plan has no attribute 'beam'")
    beam = _checked_plan(beam)
    if beam["kind"] != "beam":
        raise ValueError("plan.beam must be a planar beam plan")
    if beam["t"].shape != t.shape or not np.allclose(beam["t"], t):
        raise ValueError("plan.beam is not on the time grid of the arm plan")
    out.update(beam=beam, kind="arm", name=str(getattr(plan, "name", "arm")),
               scene_name=str(getattr(plan, "scene_name", "")),
               u_names=[str(n) for n in (getattr(plan, "u_names", None) or [])])
    return out


def _arm_scene(data, frames, fps):
    """Lowered meshcat commands of a rotational arm and facts for the page.

    The beam is drawn as a beam plan is (centre line, directors, tool path
    and orientation, tool body), without the hub's force and torque on it,
    which are internal to the arm; the two links are cylinders between the
    joints, A a fixed cube, B and C spheres, the path of C a line, and the
    three motor torques rings at their joints on one common scale.
    """
    import meshcat.geometry as g
    from meshcat.commands import SetObject, SetTransform
    from meshcat.path import Path

    t = data["t"]
    times = np.linspace(t[0], t[-1], frames)
    beam = data["beam"]
    s = _sampled(beam, times)
    joints = _embed(_resample(t, data["joints"], times))           # (frames, 3, 3)
    joint_nodes = _embed(data["joints"])                            # (n_t + 1, 3, 3)
    size, lo, hi = _scene_size(np.concatenate([s["x"].reshape(-1, 3), s["gamma_nodes"],
                                               joint_nodes.reshape(-1, 3)]))
    out = _Commands(frames, fps)
    extent = [hi, lo] + _add_body(out, beam, s, times, size)

    link_material = g.MeshPhongMaterial(color=_LINK_COLOR, emissive=0x1A2530, shininess=40)
    _add_rope(out, (_ROOT, "links"), joints, _LINK_RADIUS * size, link_material, [1.0, 0.0, 0.0])
    joint_material = g.MeshPhongMaterial(color=_JOINT_COLOR, emissive=0x303030)
    r_joint = _JOINT_RADIUS * size
    # A is fixed to the ground: a cube that does not move
    out.append(SetObject(g.Box([2.0 * r_joint] * 3), joint_material, path=Path((_ROOT, "joints", "A"))))
    out.append(SetTransform(_translation(joint_nodes[0, 0]), Path((_ROOT, "joints", "A"))))
    for k, name in enumerate("ABC"[1:], start=1):
        path = Path((_ROOT, "joints", name))
        out.append(SetObject(g.Sphere(r_joint), joint_material, path=path))
        out.clip(path, position=("vector3", joints[:, k]))
    out.append(SetObject(g.Line(g.PointsGeometry(joint_nodes[:, 2].T.astype(np.float32)),
                                g.LineBasicMaterial(color=_C_PATH_COLOR)),
                         path=Path((_ROOT, "path_C"))))

    # the torque of each motor acts on the distal body: its ring's gap
    # faces along that body (link 1, link 2, the beam's clamp)
    m = _resample(t, data["u"], times)                              # (frames, 3)
    angle = np.cumsum(_resample(t, data["q"], times), axis=1)
    m_max = float(np.abs(m).max())
    if m_max > 0:
        for k, name in enumerate("ABC"):
            reach = _add_torque_ring(out, (_ROOT, "torques", name), joints[:, k], angle[:, k],
                                     m[:, k], m_max, size)
        extent += [joints.max(axis=(0, 1)) + reach, joints.min(axis=(0, 1)) - reach]
    extent += [joints.max(axis=(0, 1)) + r_joint, joints.min(axis=(0, 1)) - r_joint]

    lowered = _finish(out, extent, 2, size)
    lengths = np.linalg.norm(np.diff(data["joints"][0], axis=0), axis=1)
    facts = dict(_playback(t, frames, fps), frames=frames, size=size, m_max=m_max,
                 torque_radius=_TORQUE_RADIUS * size if m_max > 0 else 0.0,
                 peaks=np.abs(data["u"]).max(axis=0), lengths=lengths)
    return lowered, facts


def _quaternion_of_directors(pose):
    """Quaternions (x, y, z, w) of body poses ``(x, d1, d2, d3)``.

    The rotation takes the body's axes onto its directors, i.e. its matrix
    has the columns d1, d2, d3.  Of the two quaternions of a rotation the
    one closer to the previous pose's is taken, so interpolating between
    poses turns the short way.

    Parameters
    ----------
    pose : ndarray (N, 12)
        Poses of the body.

    Returns
    -------
    ndarray (N, 4)
        Unit quaternions.
    """
    r = np.asarray(pose, dtype=float)[:, 3:].reshape(-1, 3, 3).transpose(0, 2, 1)
    trace = np.trace(r, axis1=1, axis2=2)
    # 4 x^2, 4 y^2, 4 z^2 and 4 w^2; computing from the largest of them
    # keeps the division below well away from zero (Shepperd's method)
    big = np.stack([1.0 + 2.0 * r[:, 0, 0] - trace, 1.0 + 2.0 * r[:, 1, 1] - trace,
                    1.0 + 2.0 * r[:, 2, 2] - trace, 1.0 + trace], axis=1)
    pick = np.argmax(big, axis=1)
    root = 0.5 * np.sqrt(np.maximum(big[np.arange(len(pick)), pick], 1e-300))
    sums = {(0, 1): r[:, 0, 1] + r[:, 1, 0], (0, 2): r[:, 0, 2] + r[:, 2, 0],
            (1, 2): r[:, 1, 2] + r[:, 2, 1]}
    # 4 w x, 4 w y, 4 w z
    diffs = (r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1])
    q = np.empty((len(pick), 4))
    for c in range(4):
        rows = pick == c
        s = root[rows]
        if c == 3:
            q[rows] = np.stack([diffs[i][rows] / (4 * s) for i in range(3)] + [s], axis=1)
            continue
        q[rows, c] = s
        q[rows, 3] = diffs[c][rows] / (4 * s)
        for i in range(3):
            if i != c:
                q[rows, i] = sums[tuple(sorted((c, i)))][rows] / (4 * s)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    flips = np.sign(np.sum(q[1:] * q[:-1], axis=1))
    flips[flips == 0] = 1.0
    return q * np.concatenate([[1.0], np.cumprod(flips)])[:, None]


def _box_geometry(body):
    """Centre and side lengths of the drawn body in body coordinates.

    The body's own box if it has one; else the smallest box around the
    attachment points, thickened if they lie in a plane, since a flat box
    would not show how the body turns.
    """
    box = getattr(body, "box", None)
    if box is not None:
        sides = np.asarray(box, dtype=float).reshape(3)
        if not np.all(np.isfinite(sides) & (sides > 0)):
            raise ValueError(f"plan.body.box must be three positive lengths, got {box!r}")
        return np.zeros(3), sides
    points = np.asarray(body.attachments, dtype=float)
    if points.shape != (_ROPES, 3) or not np.all(np.isfinite(points)):
        raise ValueError(f"plan.body.attachments must be {_ROPES} finite points, got shape "
                         f"{points.shape}")
    lo, hi = points.min(axis=0), points.max(axis=0)
    sides = np.maximum(hi - lo, 0.1 * max(float(np.max(hi - lo)), 1e-9))
    return 0.5 * (lo + hi), sides


def _checked_transport(plan):
    """Arrays of a transport plan after checking their shapes and values."""
    t = _times(plan)
    pose = plan_array(plan, "pose", 2)
    contact = plan_array(plan, "contact", 3)
    if pose.shape != (t.size, 12):
        raise ValueError(f"plan.pose must have shape {(t.size, 12)}, got {pose.shape}")
    if contact.shape != (t.size, _ROPES, 3):
        raise ValueError(f"plan.contact must have shape {(t.size, _ROPES, 3)}, got {contact.shape}")
    ropes = list(getattr(plan, "ropes", None) or [])
    if len(ropes) != _ROPES:
        raise ValueError(f"plan.ropes must hold {_ROPES} rope plans, got {len(ropes)}")
    checked = []
    for k, rope in enumerate(ropes):
        data = _checked_plan(rope)
        if data["kind"] != "rope" or data["x"].shape[-1] != 3:
            raise ValueError(f"plan.ropes[{k}] must be a spatial rope plan")
        if data["t"].shape != t.shape or not np.allclose(data["t"], t):
            raise ValueError(f"plan.ropes[{k}] is not on the time grid of the transport plan")
        checked.append(data)
    body = getattr(plan, "body", None)
    if body is None:
        raise ValueError("plan has no attribute 'body'")
    centre, sides = _box_geometry(body)
    mass = getattr(body, "mass", None)
    return dict(t=t, pose=pose, contact=contact, ropes=checked, centre=centre, sides=sides,
                has_box=getattr(body, "box", None) is not None,
                mass=None if mass is None else float(mass), kind="transport",
                name=str(getattr(plan, "name", "body")),
                scene_name=str(getattr(plan, "scene_name", "")))


def _box_corners(pose, centre, sides):
    """World positions (N, 8, 3) of the corners of the body's box."""
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    local = centre + 0.5 * signs * sides
    return pose[:, None, :3] + local @ pose[:, 3:].reshape(-1, 3, 3)


def _box_edge_points(sides):
    """End points (3, 24) of the twelve edges of a box centred on the origin."""
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    # corners joined by an edge differ in the sign along one axis
    pairs = [(a, b) for a in range(8) for b in range(a + 1, 8)
             if np.count_nonzero(signs[a] != signs[b]) == 1]
    return (0.5 * signs[np.ravel(pairs)] * sides).T


def _transport_scene(data, frames, fps, contact):
    """Lowered meshcat commands of a transport scene and facts for the page."""
    import meshcat.geometry as g
    from meshcat.commands import SetObject, SetTransform
    from meshcat.path import Path

    t = data["t"]
    times = np.linspace(t[0], t[-1], frames)
    x = np.stack([_resample(t, r["x"], times) for r in data["ropes"]])     # (4, frames, n_s + 1, 3)
    u = np.stack([_resample(t, r["u"], times) for r in data["ropes"]])     # (4, frames, 3)
    n = _resample(t, data["contact"], times).transpose(1, 0, 2)           # (4, frames, 3)
    centre_path = data["pose"][:, :3]
    position = _resample(t, centre_path, times)
    # nlerp between the plan's poses; three.js slerps between the frames
    quaternion = _resample(t, _quaternion_of_directors(data["pose"]), times)
    quaternion /= np.linalg.norm(quaternion, axis=1, keepdims=True)
    corners = _box_corners(data["pose"], data["centre"], data["sides"])

    pts = np.concatenate([x.reshape(-1, 3), centre_path, corners.reshape(-1, 3)])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    size = float(np.linalg.norm(hi - lo))
    if size <= 1e-9:
        size = 1.0
    out = _Commands(frames, fps)
    extent = [hi, lo]

    rope_material = _rope_material()
    for k in range(_ROPES):
        _add_rope(out, (_ROOT, f"rope{k + 1}"), x[k], _ROPE_RADIUS * size, rope_material,
                  [0.0, 0.0, -1.0])

    # the body: a group following the pose, holding the translucent box
    # and its edges, shifted to the box's centre in body coordinates
    body = Path((_ROOT, "body"))
    box = Path((_ROOT, "body", "box"))
    out.append(SetObject(g.Box(data["sides"].tolist()),
                         g.MeshPhongMaterial(color=_BODY_COLOR, emissive=0x0B3A1F,
                                             opacity=_BODY_OPACITY),
                         path=Path((_ROOT, "body", "box", "solid"))))
    out.append(SetObject(g.LineSegments(g.PointsGeometry(_box_edge_points(data["sides"])
                                                         .astype(np.float32)),
                                        g.LineBasicMaterial(color=_BODY_EDGE_COLOR)),
                         path=Path((_ROOT, "body", "box", "edges"))))
    out.append(SetTransform(_translation(data["centre"]), box))
    out.clip(body, position=("vector3", position), quaternion=("quaternion", quaternion))

    # prescribed path of the centre (static)
    out.append(SetObject(g.Line(g.PointsGeometry(centre_path.T.astype(np.float32)),
                                g.LineBasicMaterial(color=_PATH_COLOR)),
                         path=Path((_ROOT, "path"))))

    # one force scale for the applied and the contact forces, so their
    # arrows compare
    u_max = float(np.linalg.norm(u, axis=-1).max())
    n_max = float(np.linalg.norm(n, axis=-1).max())
    f_max = max(u_max, n_max)
    force_scale = _ARROW_LENGTH * size / f_max if f_max > 0 else 0.0
    force_material = _force_material()
    contact_material = g.MeshPhongMaterial(color=_CONTACT_COLOR, emissive=0x4A0060)
    for k in range(_ROPES):
        if u_max > 0:
            tips = _add_arrow(out, (_ROOT, "force", f"rope{k + 1}"), x[k, :, 0], u[k],
                              force_scale, size, force_material)
            extent += [tips.max(axis=0), tips.min(axis=0)]
        if contact and n_max > 0:
            tips = _add_arrow(out, (_ROOT, "contact", f"rope{k + 1}"), x[k, :, -1], n[k],
                              force_scale, size, contact_material, _CONTACT_THICKNESS)
            extent += [tips.max(axis=0), tips.min(axis=0)]

    lowered = _finish(out, extent, 3, size)

    tension = [dict(name=r["name"], top=np.linalg.norm(r["u"], axis=-1),
                    end=np.linalg.norm(data["contact"][:, k], axis=-1))
               for k, r in enumerate(data["ropes"])]
    facts = dict(_playback(t, frames, fps),
                 u_max=u_max, n_max=n_max, force_scale=force_scale, frames=frames, size=size,
                 contact=bool(contact and n_max > 0), tension=tension)
    return lowered, facts


def _rope_material():
    """Material of a rope or beam centre line."""
    import meshcat.geometry as g
    return g.MeshPhongMaterial(color=_ROPE_COLOR, emissive=0x3A1500, shininess=20)


def _force_material():
    """Material of an applied-force arrow."""
    import meshcat.geometry as g
    return g.MeshPhongMaterial(color=_FORCE_COLOR, emissive=0x500000)


def _view_commands(extent, d, size):
    """Commands placing the camera and the floor grid around ``extent``.

    Parameters
    ----------
    extent : ndarray (n, 3)
        Points (embedded coordinates) that must be in view.
    d : int
        Dimension of the plan (a planar plan is viewed from the front).
    size : float
        Scene size [m].

    Returns
    -------
    list
        meshcat command objects.
    """
    from meshcat.commands import SetProperty, SetTransform
    from meshcat.path import Path

    # meshcat 0.3.2's orbit controls always aim at the origin (a transform of
    # /Cameras/default moves the camera but not its target), so the plan's
    # root group is shifted to put the middle of the motion there
    lo, hi = extent.min(axis=0), extent.max(axis=0)
    center = 0.5 * (lo + hi)
    corners = np.array([[cx, cy, cz] for cx in (lo[0], hi[0])
                        for cy in (lo[1], hi[1]) for cz in (lo[2], hi[2])])
    # a planar plan lies in the x-z plane: look at it from the front, a bit
    # from above so the floor reads as a floor; a spatial one obliquely
    view = np.array([0.0, -1.0, 0.18]) if d < 3 else np.array([0.9, -1.5, 0.55])
    view /= np.linalg.norm(view)
    dist = max(_camera_distance(corners, center, view, _CAMERA_FOV, _FIT_ASPECT, _FIT_MARGIN),
               0.05 * size)
    offset = dist * view
    center = center - [0.0, 0.0, _FIT_LIFT * 2.0 * dist * math.tan(math.radians(_CAMERA_FOV) / 2)]
    camera = Path(("Cameras", "default", "rotated", "<object>"))
    # the camera's frame is meshcat's turned back to three.js's y-up
    # convention, so a world offset (ox, oy, oz) reads (ox, oz, -oy) there
    commands = [
        SetTransform(_translation(-center), Path((_ROOT,))),
        SetProperty("position", [float(offset[0]), float(offset[2]), float(-offset[1])], camera),
        SetProperty("near", 1e-3 * dist, camera),
        SetProperty("far", 100.0 * (dist + size), camera),
    ]

    # the floor grid (0.5 m cells, 20 m wide) goes just below the motion,
    # shifted like the plan so its lines stay at round coordinates, and is
    # rescaled by powers of ten for scenes much larger or smaller than it
    grid_scale = 10.0 ** math.floor(math.log10(size / 2.0))
    grid = _translation([-center[0], -center[1], lo[2] - 0.03 * size - center[2]])
    grid[:3, :3] *= grid_scale
    commands += [SetTransform(grid, Path(("Grid",))),
                 SetProperty("visible", False, Path(("Axes",)))]
    if d == 1:
        # a bar has no gravity and no floor; seen edge-on the grid is clutter
        commands.append(SetProperty("visible", False, Path(("Grid",))))
    return commands


def _translation(p):
    """Homogeneous 4 x 4 translation by ``p``."""
    m = np.eye(4)
    m[:3, 3] = p
    return m


# ----------------------------------------------------------------- page

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
html, body {{ margin: 0; height: 100%; overflow: hidden; background: #191970; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#ffc-title {{ position: absolute; left: 0; bottom: 0; padding: 5px 10px; color: #fff;
  background: rgba(0, 0, 0, 0.45); font: 13px/1.4 sans-serif; pointer-events: none; }}
#ffc-title h1 {{ font-size: 15px; margin: 0; }}
#ffc-title .key {{ display: inline-block; width: 18px; height: 4px; margin: 0 5px 3px 0;
  vertical-align: middle; }}
</style>
</head>
<body>
<script>
(function () {{
  // errors land in the DOM so a headless browser run can check the page
  var errors = [];
  function record(message) {{
    errors.push(String(message));
    document.body.dataset.errors = JSON.stringify(errors);
  }}
  window.onerror = function (message, source, line, column) {{
    record(message + " (line " + line + ":" + column + ")");
  }};
  window.addEventListener("unhandledrejection", function (event) {{
    var r = event.reason;
    record("unhandled rejection: " + (r && r.message ? r.message : r));
  }});
  var consoleError = console.error;
  console.error = function () {{
    record("console.error: " + Array.prototype.join.call(arguments, " "));
    return consoleError.apply(console, arguments);
  }};
}})();
</script>
<div id="meshcat-pane"></div>
<div id="ffc-title">
<h1>{heading}</h1>
<div>{subtitle} &nbsp; <span id="ffc-time">t = {t0:.3f} s</span></div>
{legend}
</div>
<script>
{viewer_js}
</script>
<script>
(function () {{
  var commands = {commands};
  var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  window.viewer = viewer;
  commands.forEach(function (b64) {{
    var text = atob(b64);
    var bytes = new Uint8Array(text.length);
    for (var i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    viewer.handle_command_bytearray(bytes);
  }});
  // show the animation controls (play, pause, time scrubber) at once; the
  // long scene tree stays folded.  Cosmetic only, so a change of dat.gui's
  // internals must not break the page.
  try {{
    viewer.gui.open();
    viewer.gui.__folders["Scene"].close();
  }} catch (e) {{}}
  document.body.dataset.ready = "1";
  var frames = 0, clock = document.getElementById("ffc-time");
  function tick() {{
    frames += 1;
    document.body.dataset.frames = String(frames);
    var t = {t0!r} + {rate!r} * viewer.animator.time;
    clock.textContent = "t = " + t.toFixed(3) + " s";
    requestAnimationFrame(tick);
  }}
  requestAnimationFrame(tick);
}})();
</script>
</body>
</html>
"""


def _key(color):
    """A colour swatch of the caption."""
    return f'<span class="key" style="background:#{color:06x}"></span>'


def _subtitle(data):
    """Caption line describing the rope or beam (HTML)."""
    name = html.escape(data["name"])
    elements = data["x"].shape[1] - 1
    mass = f"{data['end_mass']:g} kg" if data["end_mass"] > 0 else "none (free end)"
    if data["kind"] == "beam":
        return (f"planar beam &lsquo;{name}&rsquo;, {elements} elements; end body {mass}; "
                f"enforced at s = L: {html.escape(', '.join(data['servo']))}; "
                f"actuated: {html.escape(', '.join(data['actuation']))}")
    return f"rope &lsquo;{name}&rsquo;, d = {data['x'].shape[-1]}, {elements} elements; end mass {mass}"


def _legend(data, facts):
    """Caption lines explaining the colours and the arrow scales (HTML)."""
    force_note = (f" (arrow {facts['force_scale']:.3g} m/N, |u| &le; {facts['u_max']:.3g} N)"
                  if facts["u_max"] > 0 else " (zero)")
    if data["kind"] != "beam":
        return (f"<div>{_key(_ROPE_COLOR)}rope &nbsp;\n"
                f"{_key(_PATH_COLOR)}prescribed path &gamma; of s = L\n"
                f"&nbsp; {_key(_FORCE_COLOR)}\n"
                f"applied force u = &minus;n(0,t){force_note}</div>")
    servo = data["servo"]
    shapes = f"{_key(_ROPE_COLOR)}beam centre line &nbsp; {_key(_DIRECTOR_COLOR)}cross-section directors d1"
    if "x" in servo and "y" in servo:
        shapes += f" &nbsp; {_key(_PATH_COLOR)}prescribed path &gamma; of s = L"
    if "theta" in servo:
        shapes += f" &nbsp; {_key(_TARGET_COLOR)}prescribed orientation of s = L (long bar)"
    if facts["m_max"] > 0:
        torque = (f"{_key(_TORQUE_COLOR)}torque m = &minus;m(0,t): ring around s = 0, radius "
                  f"&prop; |m| ({facts['torque_radius']:.3g} m at |m| = {facts['m_max']:.3g} N m), "
                  "its arrow head gives the sense (counter-clockwise: m &gt; 0)")
    else:
        torque = "torque m = &minus;m(0,t): zero"
    return (f"<div>{shapes}</div>\n<div><b>applied force u and torque m</b>: "
            f"{_key(_FORCE_COLOR)}force u = &minus;n(0,t){force_note} &nbsp; {torque}</div>")


def _transport_subtitle(data):
    """Caption line describing the body and its ropes (HTML)."""
    name = html.escape(data["name"])
    if data["has_box"]:
        shape = "box " + " &times; ".join(f"{a:g}" for a in data["sides"]) + " m"
    else:
        shape = "drawn as the box around its attachment points"
    mass = f", {data['mass']:g} kg" if data["mass"] is not None else ""
    elements = data["ropes"][0]["x"].shape[1] - 1
    return (f"cooperative transport: body &lsquo;{name}&rsquo; ({shape}{mass}) on "
            f"{len(data['ropes'])} ropes of {elements} elements each")


def _transport_legend(data, facts):
    """Caption lines explaining colours, arrow scale and the ropes (HTML)."""
    shapes = (f"{_key(_BODY_COLOR)}body (box along its directors d1, d2, d3) &nbsp; "
              f"{_key(_ROPE_COLOR)}ropes &nbsp; "
              f"{_key(_PATH_COLOR)}prescribed path of the centre x&#772;")
    if facts["force_scale"] > 0:
        forces = (f"{_key(_FORCE_COLOR)}applied forces u<sup>k</sup> = &minus;n<sup>k</sup>(0,t) "
                  f"at the rope tops (|u| &le; {facts['u_max']:.3g} N)")
        if facts["contact"]:
            forces += (f" &nbsp; {_key(_CONTACT_COLOR)}contact forces n<sup>k</sup> on the body "
                       f"(|n| &le; {facts['n_max']:.3g} N)")
        forces += f"; arrows {facts['force_scale']:.3g} m/N"
    else:
        forces = "applied forces u<sup>k</sup> = &minus;n<sup>k</sup>(0,t): zero"
    # per rope the range of its tension at both ends: how far each is
    # from going slack, which the arrows alone do not tell
    ropes = " &nbsp;&middot;&nbsp; ".join(
        f"{html.escape(r['name'])} {r['top'].min():.3g}&ndash;{r['top'].max():.3g} / "
        f"{r['end'].min():.3g}&ndash;{r['end'].max():.3g}"
        for r in facts["tension"])
    return (f"<div>{shapes}</div>\n<div>{forces}</div>\n"
            f"<div>tension at top / body [N]: {ropes}</div>")


def _arm_subtitle(data, facts):
    """Caption line describing the arm (HTML)."""
    beam = data["beam"]
    a, b = facts["lengths"]
    base = data["joints"][0, 0]
    mass = f"{beam['end_mass']:g} kg" if beam["end_mass"] > 0 else "none"
    return (f"rotational arm: rigid links A&ndash;B {a:.3g} m and B&ndash;C {b:.3g} m from "
            f"A = ({base[0]:.3g}, {base[1]:.3g}) m, flexible beam "
            f"&lsquo;{html.escape(beam['name'])}&rsquo; C&ndash;P of {beam['x'].shape[1] - 1} "
            f"elements; tool body at P {mass}")


def _arm_legend(data, facts):
    """Caption lines explaining the colours and the torque rings (HTML)."""
    shapes = (f"{_key(_LINK_COLOR)}rigid links &nbsp; {_key(_JOINT_COLOR)}joints "
              f"(A fixed: cube) &nbsp; {_key(_ROPE_COLOR)}beam centre line &nbsp; "
              f"{_key(_DIRECTOR_COLOR)}cross-section directors d1 &nbsp; "
              f"{_key(_PATH_COLOR)}prescribed tool path &gamma; of P &nbsp; "
              f"{_key(_TARGET_COLOR)}prescribed orientation of P (long bar) &nbsp; "
              f"{_key(_C_PATH_COLOR)}path of C")
    names = data["u_names"] if len(data["u_names"]) == _ARM_JOINTS else [
        f"m_{j}" for j in "ABC"]
    peaks = ", ".join(f"{html.escape(n)} {p:.3g}" for n, p in zip(names, facts["peaks"]))
    if facts["m_max"] > 0:
        torque = (f"{_key(_TORQUE_COLOR)}<b>motor torques</b> m<sub>A</sub>, m<sub>B</sub>, "
                  "m<sub>C</sub>, each applied to the distal body: rings around A, B, C, radius "
                  f"&prop; |m| ({facts['torque_radius']:.3g} m at |m| = {facts['m_max']:.3g} N m), "
                  "the arrow head gives the sense (counter-clockwise: m &gt; 0)")
    else:
        torque = "<b>motor torques</b>: zero"
    return (f"<div>{shapes}</div>\n<div>{torque}</div>\n"
            f"<div>peak |m| [N m]: {peaks}</div>")


def animation_html(plan, fps=30, duration=None, title=None, contact=True):
    """Build a self-contained HTML page animating a plan in meshcat's viewer.

    Parameters
    ----------
    plan : object
        A rope or beam plan (e.g. :class:`ffcontrol.planner.Plan`) with the
        attributes ``t`` (n_t + 1,), ``x`` (n_t + 1, n_s + 1, d), ``u`` and
        ``gamma`` (n_t + 1, d), and optionally ``kind`` (``"rope"`` if
        missing; ``"beam"`` for a planar beam with d = 3 fields x, y,
        theta and actuation fx, fy, m), ``name``, ``scene_name``,
        ``end_mass`` (a sphere, for a beam a cube, is drawn at ``s = L``
        if it is positive) and ``stats`` (its ``"servo"`` and
        ``"actuation"`` lists say which components of a beam are enforced
        and actuated; all if missing).  Or a cooperative transport
        (``kind == "transport"``, e.g.
        :class:`ffcontrol.cascade.TransportPlan`) with ``t``, ``pose``
        (n_t + 1, 12), ``contact`` (n_t + 1, 4, 3), ``body`` (with
        ``attachments``, ``box`` and ``mass``) and ``ropes``, four spatial
        rope plans as above on the same time grid.  Or a rotational arm
        (``kind == "arm"``, e.g. :class:`ffcontrol.arm.ArmPlan`) with
        ``t``, ``u`` (n_t + 1, 3) motor torques, ``u_names``, ``q``
        (n_t + 1, 3) relative joint angles, ``joints`` (n_t + 1, 3, 2)
        positions of A, B, C and ``beam``, a beam plan as above on the
        same time grid.
    fps : float, optional
        Frames per second of the animation; the plan is resampled (linear
        interpolation in time) to this rate.
    duration : float, optional
        Playback length of the whole plan [s].  ``None`` plays it in real
        time, i.e. in ``t[-1] - t[0]`` seconds.
    title : str, optional
        Heading of the page; the scene name by default.
    contact : bool, optional
        Draw the contact forces of a transport's ropes on the body as
        arrows at the attachment points; ignored for other plans.

    Returns
    -------
    str
        The HTML page (about 1 MB, most of it the inlined viewer script).

    Raises
    ------
    ValueError
        If an array of the plan is missing, has the wrong shape or holds
        non-finite values, if ``kind`` is unknown, or if ``fps`` or
        ``duration`` are not positive numbers or ask for more than
        :data:`MAX_FRAMES` frames.
    """
    kind = getattr(plan, "kind", None)
    check = {"transport": _checked_transport, "arm": _checked_arm}.get(kind, _checked_plan)
    data = check(plan)
    _import_meshcat()
    import umsgpack

    frames = _frame_count(float(data["t"][-1] - data["t"][0]), fps, duration)
    fps = float(fps)
    if kind == "transport":
        lowered, facts = _transport_scene(data, frames, fps, contact)
        subtitle, legend = _transport_subtitle(data), _transport_legend(data, facts)
    elif kind == "arm":
        lowered, facts = _arm_scene(data, frames, fps)
        subtitle, legend = _arm_subtitle(data, facts), _arm_legend(data, facts)
    else:
        lowered, facts = _scene(data, frames, fps)
        subtitle, legend = _subtitle(data), _legend(data, facts)
    packed = [base64.b64encode(umsgpack.packb(c)).decode("ascii") for c in lowered]

    heading = str(title) if title is not None else (data["scene_name"] or data["name"])
    return _PAGE.format(
        title=html.escape(f"{heading} - animation"),
        heading=html.escape(heading),
        subtitle=subtitle,
        legend=legend,
        t0=facts["t0"], rate=facts["rate"],
        viewer_js=_read_viewer_js(),
        commands=json.dumps(packed),
    )


def write_animation(plan, path, **kw):
    """Write the animation page of a plan to one HTML file.

    The page goes into a temporary file next to ``path`` that then replaces
    ``path`` in one step, so readers never see a half-written file.

    Parameters
    ----------
    plan : object
        Plan as for :func:`animation_html`.
    path : str or os.PathLike
        File to write; its directory must exist.
    **kw
        ``fps``, ``duration``, ``title`` and ``contact`` of
        :func:`animation_html`.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        As :func:`animation_html`.
    """
    return write_page(animation_html(plan, **kw), path)


def write_page(page, path):
    """Write an HTML page into a temporary file next to ``path`` that then replaces it; returns the path."""
    path = pathlib.Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(page)
        # mkstemp makes the file private; the page is a result meant to be shared
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path
