"""meshcat building blocks shared by the animation pages: the commands of a page and its drawn
parts (ropes, arrows, torque rings), their sizes and colours.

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

meshcat is imported inside the functions, so importing this module does
not load it.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ffcontrol.viz.geometry import _quaternion_product, _quaternion_y_to, _unit_or_previous, matrix, quaternion_theta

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
