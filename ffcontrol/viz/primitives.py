"""meshcat building blocks shared by the animation pages: checked plan arrays, geometry, drawn parts.

How a rope moves: meshcat animates properties of scene objects
(transforms, visibility) but not the vertices of a geometry.  Every
element of a rope is therefore a cylinder of unit height whose position
(element midpoint), rotation (cylinder axis onto the element) and scale
along its axis (element length) are animated.  The keyframe tracks are
written as packed ``Float32Array`` s (times and values), which three.js
reads directly; the default meshcat lowering (one small map per key) would
make the file about three times larger.

An applied torque is drawn as a three-quarter ring with an arrow head
around the point it acts at.  The ring's radius is proportional to ``|m|``
(it shrinks to nothing when the torque vanishes), the head shows the sense
(counter-clockwise in the viewer, i.e. from +x towards +y, for ``m > 0``),
and the gap of the ring faces along a given direction, e.g. along the beam,
so the ring does not cover it.  A negative torque is drawn as the ring
turned half a turn about that direction, which mirrors its sense.

Coordinates: meshcat's up axis is z.  A planar plan (``d = 2``, gravity
along -y, and the centre line of a beam) is embedded as
``(x, y) -> (x, 0, y)`` and a bar (``d = 1``) as ``x -> (x, 0, 0)``;
spatial plans (``d = 3``, gravity along -z) are drawn as they are.  A
rotation by theta in the x-y plane is then a rotation by -theta about
meshcat's y axis.

meshcat is imported inside the functions, so importing this module does
not load it.
"""

from __future__ import annotations

import functools
import math

import numpy as np

# Sizes relative to the scene size S (diagonal of the box the motion spans).
ROPE_RADIUS = 0.006
TORQUE_RADIUS = 0.09  # ring at the largest |m|
TORQUE_TUBE = 0.009
TORQUE_HEAD = 0.05
ARROW_LENGTH = 0.25  # longest arrow (largest |u|)
SHAFT_RADIUS = 0.006
HEAD_RADIUS = 0.016
HEAD_LENGTH = 0.05

ROPE_COLOR = 0xFF6A00  # orange: stands out on the blue backdrop
PATH_COLOR = 0xFFFFFF
TARGET_COLOR = 0x33DD66
FORCE_COLOR = 0xE0201B
DIRECTOR_COLOR = 0xFFE14D  # pale yellow: apart from the orange beam
TORQUE_COLOR = 0xE040FB  # magenta: apart from the red force arrow

# Arc of the torque ring [rad] and its start, measured from the direction
# its gap faces; the remaining quarter is the gap.
TORQUE_ARC = 1.5 * math.pi
TORQUE_START = 0.25 * math.pi

# Scene-tree group holding everything drawn from the plan.
ROOT = "plan"


# ---------------------------------------------------------------- inputs


def plan_array(plan, name, ndim):
    """Attribute ``name`` of the plan as a finite float array of ``ndim`` dimensions.

    Parameters
    ----------
    plan : object
        The plan.
    name : str
        Name of the attribute.
    ndim : int
        Number of dimensions it must have.

    Returns
    -------
    ndarray
        The attribute as floats.

    Raises
    ------
    ValueError
        If the plan has no such attribute, or it is not numeric, has another
        number of dimensions or holds non-finite values.
    """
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


def plan_times(plan):
    """``plan.t``, checked: at least two nodes, strictly increasing.

    Parameters
    ----------
    plan : object
        The plan.

    Returns
    -------
    ndarray (n_t + 1,)
        The time nodes.

    Raises
    ------
    ValueError
        As :func:`plan_array`, or if there are fewer than two nodes or they
        do not increase.
    """
    t = plan_array(plan, "t", 1)
    if t.size < 2:
        raise ValueError(f"plan.t needs at least two time nodes, got {t.size}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("plan.t must be strictly increasing")
    return t


# ------------------------------------------------------------- geometry


def embed(a):
    """Map d-dimensional points (last axis) to meshcat's z-up space.

    Parameters
    ----------
    a : ndarray (..., d)
        Points with d = 1, 2 or 3 coordinates.

    Returns
    -------
    ndarray (..., 3)
        The embedded points, see the module docstring.
    """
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


def resample(t, values, times):
    """Linear interpolation in time of an array whose first axis is time.

    Parameters
    ----------
    t : ndarray (n,)
        Strictly increasing times of the rows of ``values``.
    values : ndarray (n, ...)
        The values.
    times : ndarray (m,)
        Times to interpolate at, within ``t[0], t[-1]``.

    Returns
    -------
    ndarray (m, ...)
        The values at ``times``.
    """
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, t.size - 2)
    w = ((times - t[i]) / (t[i + 1] - t[i])).reshape((-1,) + (1,) * (values.ndim - 1))
    return (1.0 - w) * values[i] + w * values[i + 1]


def scene_size(points):
    """Size S of a scene (diagonal of the box around ``points``) and that box.

    Parameters
    ----------
    points : ndarray (n, 3)
        Points the scene spans.

    Returns
    -------
    size : float
        The diagonal, 1 if the points (nearly) coincide.
    lo, hi : ndarray (3,)
        Corners of the box.
    """
    lo, hi = points.min(axis=0), points.max(axis=0)
    size = float(np.linalg.norm(hi - lo))
    return (size if size > 1e-9 else 1.0), lo, hi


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


def quaternion_theta(theta):
    """Quaternions (x, y, z, w) of a rotation by ``theta`` in the plan's x-y plane.

    The x-y plane is the viewer's x-z plane, where a turn from +x towards
    +z is one by ``-theta`` about +y.  Local +x then points along the axis
    director d3 and local +z along the cross-section director d1.

    Parameters
    ----------
    theta : array_like
        Angles [rad].

    Returns
    -------
    ndarray (..., 4)
        Unit quaternions, one per angle.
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


def matrix(quaternion, position):
    """Homogeneous 4 x 4 transform of a unit quaternion (x, y, z, w) and a shift.

    Parameters
    ----------
    quaternion : array_like (4,)
        The rotation.
    position : array_like (3,)
        The shift.

    Returns
    -------
    ndarray (4, 4)
        The transform.
    """
    qx, qy, qz, qw = quaternion
    m = np.eye(4)
    m[:3, :3] = [
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ]
    m[:3, 3] = position
    return m


def translation(p):
    """Homogeneous 4 x 4 translation by ``p``.

    Parameters
    ----------
    p : array_like (3,)
        The shift.

    Returns
    -------
    ndarray (4, 4)
        The transform.
    """
    m = np.eye(4)
    m[:3, 3] = p
    return m


# -------------------------------------------------------------- meshcat


@functools.cache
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


@functools.cache
def _torus_class():
    """A meshcat geometry lowered as three.js's ``TorusGeometry`` (a ring or an arc of it).

    meshcat 0.3.2 has no torus of its own, but the viewer's three.js object
    loader builds one from its parameters, which keeps the ring a few bytes
    instead of a triangle mesh.
    """
    from meshcat.geometry import Geometry

    class Torus(Geometry):
        def __init__(self, radius, tube, arc=2.0 * math.pi, radial_segments=12, tubular_segments=64):
            super().__init__()
            self.radius, self.tube, self.arc = float(radius), float(tube), float(arc)
            self.radial_segments = int(radial_segments)
            self.tubular_segments = int(tubular_segments)

        def lower(self, object_data):
            return {
                "uuid": self.uuid,
                "type": "TorusGeometry",
                "radius": self.radius,
                "tube": self.tube,
                "radialSegments": self.radial_segments,
                "tubularSegments": self.tubular_segments,
                "arc": self.arc,
            }

    return Torus


class Commands:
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
        """Add one meshcat command object.

        Parameters
        ----------
        command : meshcat.commands.SceneElement
            The command.
        """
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


def rope_material():
    """Material of a rope or beam centre line.

    Returns
    -------
    meshcat.geometry.MeshPhongMaterial
        Orange, a little glowing.
    """
    import meshcat.geometry as g

    return g.MeshPhongMaterial(color=ROPE_COLOR, emissive=0x3A1500, shininess=20)


def force_material():
    """Material of an applied-force arrow.

    Returns
    -------
    meshcat.geometry.MeshPhongMaterial
        Red.
    """
    import meshcat.geometry as g

    return g.MeshPhongMaterial(color=FORCE_COLOR, emissive=0x500000)


# ---------------------------------------------------------- drawn parts


def add_rope(out, group, x, radius, material, fallback):
    """Draw a rope (or a beam's centre line) as animated unit cylinders.

    One cylinder per element, see the module docstring, at the paths
    ``group + ("e000",)``, ``group + ("e001",)``, ...

    Parameters
    ----------
    out : Commands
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
        out.clip(
            path, position=("vector3", mid[:, j]), quaternion=("quaternion", quat[:, j]), scale=("vector3", scale[:, j])
        )


def add_arrow(out, group, base, vec, scale, size, material, thickness=1.0):
    """Draw a force as an animated arrow.

    A group at ``base`` turned onto ``vec`` holds a shaft scaled along its
    axis (path ``group + ("shaft",)``) and a head at the shaft's tip
    (``group + ("head",)``); a short arrow gets a head of half its length.

    Parameters
    ----------
    out : Commands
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
    head = np.minimum(HEAD_LENGTH * size, 0.5 * arrow)
    shaft = np.maximum(arrow - head, 1e-9 * size)
    zeros = np.zeros(frames)
    group = tuple(group)
    out.append(SetObject(g.Cylinder(1.0, thickness * SHAFT_RADIUS * size), material, path=Path(group + ("shaft",))))
    out.append(
        SetObject(
            g.Cylinder(HEAD_LENGTH * size, radiusTop=0.0, radiusBottom=thickness * HEAD_RADIUS * size),
            material,
            path=Path(group + ("head",)),
        )
    )
    out.clip(
        Path(group),
        position=("vector3", base),
        quaternion=("quaternion", _quaternion_y_to(_unit_or_previous(vec, [0, 0, 1]))),
    )
    out.clip(
        Path(group + ("shaft",)),
        position=("vector3", np.stack([zeros, 0.5 * shaft, zeros], axis=-1)),
        scale=("vector3", np.stack([np.ones(frames), shaft, np.ones(frames)], axis=-1)),
    )
    head_scale = np.maximum(head / (HEAD_LENGTH * size), 1e-9)
    out.clip(
        Path(group + ("head",)),
        position=("vector3", np.stack([zeros, shaft + 0.5 * head, zeros], axis=-1)),
        scale=("vector3", np.repeat(head_scale[:, None], 3, axis=1)),
    )
    return base + scale * vec


def add_torque_ring(out, group, position, angle, m, m_max, size):
    """Draw an applied torque as the animated ring of the module docstring.

    The ring is built in its group's x-z plane with the gap around +x; the
    group is placed at ``position``, turned by ``angle`` (gap along the
    direction of that angle in the plan's plane), mirrored for ``m < 0``
    and scaled with ``|m| / m_max``.

    Parameters
    ----------
    out : Commands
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
    radius = TORQUE_RADIUS * size
    torque_material = g.MeshPhongMaterial(color=TORQUE_COLOR, emissive=0x4A0060)
    tube = TORQUE_TUBE * size
    cone = TORQUE_HEAD * size
    # three.js's torus lies in its x-y plane and starts at +x: turn it
    # by the start angle there, then lay that plane onto x-z (y -> z)
    ring_rotation = _quaternion_product(
        np.array([math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)]),
        np.array([0.0, 0.0, math.sin(TORQUE_START / 2), math.cos(TORQUE_START / 2)]),
    )
    ring = Path(group + ("ring",))
    out.append(SetObject(_torus_class()(radius, tube, TORQUE_ARC), torque_material, path=ring))
    out.append(SetTransform(matrix(ring_rotation, np.zeros(3)), ring))
    # the head's base sits on the end of the arc, pointing along the
    # direction of increasing angle (counter-clockwise in the view)
    end = TORQUE_START + TORQUE_ARC
    tangent = np.array([-math.sin(end), 0.0, math.cos(end)])
    base = radius * np.array([math.cos(end), 0.0, math.sin(end)])
    head_path = Path(group + ("head",))
    out.append(SetObject(g.Cylinder(cone, radiusTop=0.0, radiusBottom=2.2 * tube), torque_material, path=head_path))
    out.append(SetTransform(matrix(_quaternion_y_to(tangent), base + 0.5 * cone * tangent), head_path))
    flip = np.where((m < 0)[:, None], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    turn = _quaternion_product(quaternion_theta(angle), flip)
    size_m = np.maximum(np.abs(m) / m_max, 1e-9)
    out.clip(
        Path(group),
        position=("vector3", position),
        quaternion=("quaternion", turn),
        scale=("vector3", np.repeat(size_m[:, None], 3, axis=1)),
    )
    return radius + tube + cone
