"""The animation page of a spatial geometrically exact beam (nodal fields x, y, z and the rotation vector psi).

The cross-section at a node turns by ``R = exp(psi x)``, whose columns are the directors ``d1`` (along the
beam's axis), ``d2`` and ``d3`` (in the cross-section).  The page shows:

* the centre line, drawn as a rope is (one animated cylinder per element);
* the cross-section frames at up to :data:`MAX_SECTIONS` nodes (both ends always): a bar along ``d2`` and one
  along ``d3`` in two colours, each from the node outwards, so that bending shows as the frames tilting
  against the centre line and torsion as them turning about it;
* the prescribed path of the tip ``s = L`` as a static line, and the prescribed tip frame at time t (the
  target) as a marker with longer, thinner bars along its ``d2`` and ``d3``: where the tip follows, its own
  bars lie along them;
* the end body, if ``end_mass > 0``, as a cube turning with the tip's frame;
* the force and the moment the actuator applies at ``s = 0`` (world frame) as two arrows, each scaled by its
  own peak; the moment's arrow, along the moment vector (right-hand rule), has a second head.  One that is
  only round-off against the other (the force of a pure twist) is left out rather than drawn at full length.

The page family offers :func:`checked`, :func:`scene`, :func:`subtitle` and :func:`legend`, as the other
pages do.
"""

from __future__ import annotations

import html

import numpy as np

from ffcontrol.viz.geometry import scene_size, translation
from ffcontrol.viz.page import finish, key, playback
from ffcontrol.viz.plan_arrays import kind_fields, plan_array, plan_end_mass, plan_times, resample, stats_entry
from ffcontrol.viz.primitives import (
    ARROW_LENGTH,
    DIRECTOR_COLOR,
    FORCE_COLOR,
    HEAD_LENGTH,
    HEAD_RADIUS,
    PATH_COLOR,
    ROOT,
    ROPE_COLOR,
    TARGET_COLOR,
    TORQUE_COLOR,
    Commands,
    add_arrow,
    add_rope,
    force_material,
    rope_material,
)

#: Nodal fields per node: the position of the axis and the rotation vector of the cross-section.
FIELDS = 6
#: The actuated components at s = 0 a plan without statistics stands for.
ACTUATION = ("fx", "fy", "fz", "mx", "my", "mz")
#: At most this many cross-section frames are drawn; more would crowd the view of a fine mesh.
MAX_SECTIONS = 12
#: A force (times the scene size) or moment below this fraction of the other is round-off and not drawn.
_NEGLIGIBLE = 1e-9

# Sizes relative to the scene size S (diagonal of the box the motion spans).
_BEAM_RADIUS = 0.009
_FRAME_LENGTH = 0.07  # a director bar, from its node outwards
_FRAME_WIDTH = 0.006
_MASS_RADIUS = 0.03
_TARGET_RADIUS = 0.012

D3_COLOR = 0x40C4FF  # light blue: apart from the yellow d2 and the blue backdrop
_MASS_COLOR = 0xC8C8C8


# ---------------------------------------------------------------- inputs


def checked(plan):
    """Arrays of a spatial beam plan after checking their shapes and values.

    Parameters
    ----------
    plan : object
        The plan (e.g. :class:`ffcontrol.planner.ContinuumPlan`): ``t`` (n_t + 1,), ``x`` (n_t + 1, n_s + 1,
        6) nodal fields (x, y, z, psi_x, psi_y, psi_z), ``u`` (n_t + 1, 6) force and moment applied at
        ``s = 0`` in the world frame, ``gamma`` (n_t + 1, 6) the prescribed tip fields, and optionally
        ``end_mass``, ``name``, ``scene_name``, ``kind``, ``field_names`` and ``stats`` (``servo``,
        ``actuation``).

    Returns
    -------
    dict
        ``t``, ``x``, ``u``, ``gamma``, ``end_mass``, ``kind``, ``servo``, ``actuation``, ``name`` and
        ``scene_name``.

    Raises
    ------
    ValueError
        If an array is missing, has the wrong shape or holds non-finite values, or the plan's nodal fields
        are not the six of a spatial beam.
    """
    kind = getattr(plan, "kind", None) or "beam3d"
    t = plan_times(plan)
    x = plan_array(plan, "x", 3)
    u = plan_array(plan, "u", 2)
    gamma = plan_array(plan, "gamma", 2)
    n_t1, n_s1, d = x.shape
    names = getattr(plan, "field_names", None) or kind_fields(kind)
    if d != FIELDS or (names is not None and len(names) != FIELDS):
        raise ValueError(f"plan.x of a spatial beam must hold (x, y, z, psi_x, psi_y, psi_z) per node, got {d}")
    if n_t1 != t.size:
        raise ValueError(f"plan.x has {n_t1} time levels but plan.t has {t.size}")
    if n_s1 < 2:
        raise ValueError(f"plan.x needs at least two nodes along the beam, got {n_s1}")
    for name, a in (("u", u), ("gamma", gamma)):
        if a.shape != (t.size, FIELDS):
            raise ValueError(f"plan.{name} must have shape {(t.size, FIELDS)}, got {a.shape}")
    end_mass = plan_end_mass(plan)
    return dict(
        t=t,
        x=x,
        u=u,
        gamma=gamma,
        end_mass=end_mass,
        kind=kind,
        servo=stats_entry(plan, "servo", names or ()),
        actuation=stats_entry(plan, "actuation", ACTUATION),
        name=str(getattr(plan, "name", "beam")),
        scene_name=str(getattr(plan, "scene_name", "")),
    )


# ------------------------------------------------------------- rotations


def quaternion_of_rotation_vector(psi):
    """Unit quaternions (x, y, z, w) of the rotations ``exp(psi x)``.

    The quaternion is ``(sin(phi / 2) psi / phi, cos(phi / 2))`` with ``phi = |psi|``, a smooth function of
    ``psi``: a rotation vector that moves continuously gives quaternions that do, without the sign flips a
    conversion from the rotation matrix would need to undo.  The rotation takes the local axes x, y, z onto
    the directors d1, d2, d3.

    Parameters
    ----------
    psi : array_like (..., 3)
        Rotation vectors [rad].

    Returns
    -------
    ndarray (..., 4)
        The quaternions.
    """
    psi = np.asarray(psi, dtype=float)
    phi = np.linalg.norm(psi, axis=-1, keepdims=True)
    # sin(phi / 2) / phi without the division by zero: np.sinc(y) = sin(pi y) / (pi y)
    half_sinc = 0.5 * np.sinc(phi / (2.0 * np.pi))
    return np.concatenate([half_sinc * psi, np.cos(0.5 * phi)], axis=-1)


def frame_nodes(n_nodes):
    """The nodes whose cross-section frames are drawn: at most :data:`MAX_SECTIONS`, evenly spread, both ends.

    Parameters
    ----------
    n_nodes : int
        Nodes along the beam (n_s + 1).

    Returns
    -------
    ndarray of int
        Their indices, increasing.
    """
    return np.unique(np.linspace(0, n_nodes - 1, min(n_nodes, MAX_SECTIONS)).round().astype(int))


# ---------------------------------------------------------------- scene


def _add_frame(out, group, position, quaternion, length, width, materials):
    """A cross-section frame: a group at ``position`` turned by ``quaternion`` holding a bar along its local
    y (``d2``) and one along its local z (``d3``), each of ``length`` from the group's origin outwards."""
    import meshcat.geometry as g
    from meshcat.commands import SetObject, SetTransform
    from meshcat.path import Path

    group = tuple(group)
    for name, axis, material in (("d2", 1, materials[0]), ("d3", 2, materials[1])):
        sides = [width] * 3
        sides[axis] = length
        shift = np.zeros(3)
        shift[axis] = 0.5 * length
        path = Path(group + (name,))
        out.append(SetObject(g.Box(sides), material, path=path))
        out.append(SetTransform(translation(shift), path))
    out.clip(Path(group), position=("vector3", position), quaternion=("quaternion", quaternion))


def _add_second_head(out, group, vec, scale, size, material):
    """A second head just behind the head of the arrow :func:`~ffcontrol.viz.primitives.add_arrow` drew at
    ``group``: a double-headed arrow, the usual sign of a moment vector."""
    import meshcat.geometry as g
    from meshcat.commands import SetObject
    from meshcat.path import Path

    arrow = scale * np.linalg.norm(vec, axis=-1)
    head = np.minimum(HEAD_LENGTH * size, 0.5 * arrow)  # as add_arrow sizes its head
    shaft = np.maximum(arrow - head, 1e-9 * size)
    zeros = np.zeros(arrow.size)
    path = Path(tuple(group) + ("head2",))
    out.append(
        SetObject(g.Cylinder(HEAD_LENGTH * size, radiusTop=0.0, radiusBottom=HEAD_RADIUS * size), material, path=path)
    )
    # its tip two thirds up the first head: the two cones overlap, so they read as one double head
    out.clip(
        path,
        position=("vector3", np.stack([zeros, shaft + (2.0 / 3.0 - 0.5) * head, zeros], axis=-1)),
        scale=("vector3", np.repeat(np.maximum(head / (HEAD_LENGTH * size), 1e-9)[:, None], 3, axis=1)),
    )


def sampled(data, times):
    """The motion of a spatial beam plan at the frame times.

    Parameters
    ----------
    data : dict
        Output of :func:`checked`.
    times : ndarray (frames,)
        Plan times of the frames.

    Returns
    -------
    dict
        ``x`` (frames, n_s + 1, 3) centre line, ``q`` (frames, n_s + 1, 4) quaternions of the cross-sections,
        ``gamma`` (frames, 3) and ``gamma_q`` (frames, 4) the prescribed tip pose, ``gamma_nodes``
        (n_t + 1, 3) the prescribed tip path and ``u`` (frames, 6) the actuation.  Fields and actuation are
        interpolated linearly in time; the frames turn by the interpolated rotation vectors.
    """
    t = data["t"]
    x = resample(t, data["x"], times)
    gamma = resample(t, data["gamma"], times)
    return dict(
        x=x[..., :3],
        q=quaternion_of_rotation_vector(x[..., 3:]),
        gamma=gamma[:, :3],
        gamma_q=quaternion_of_rotation_vector(gamma[:, 3:]),
        gamma_nodes=data["gamma"][:, :3],
        u=resample(t, data["u"], times),
    )


def scene(data, frames, fps, contact=True):
    """Lowered meshcat commands of the animated spatial beam and facts for the page.

    Parameters
    ----------
    data : dict
        Output of :func:`checked`.
    frames : int
        Number of animation frames.
    fps : float
        Frames per second.
    contact : bool, optional
        Unused: a beam has no contact forces to draw.

    Returns
    -------
    lowered : list of dict
        The commands, see :func:`ffcontrol.viz.page.finish`.
    facts : dict
        Playback timing, ``frames``, ``size``, the drawn ``frame_nodes``, the peaks ``f_max`` [N] and
        ``m_max`` [N m] and the arrow scales ``force_scale`` [m/N] and ``moment_scale`` [m/(N m)], zero for
        an arrow not drawn (zero, or below :data:`_NEGLIGIBLE` of the other as a moment over the scene size).
    """
    import meshcat.geometry as g
    from meshcat.commands import SetObject
    from meshcat.path import Path

    t = data["t"]
    times = np.linspace(t[0], t[-1], frames)
    s = sampled(data, times)
    x, q = s["x"], s["q"]
    size, lo, hi = scene_size(np.concatenate([x.reshape(-1, 3), s["gamma_nodes"]]))
    out = Commands(frames, fps)
    extent = [hi, lo]

    # the beam's local x (its axis d1) is the fallback of an element of no length
    add_rope(out, (ROOT, "beam"), x, _BEAM_RADIUS * size, rope_material(), [1.0, 0.0, 0.0])

    bar, width = _FRAME_LENGTH * size, _FRAME_WIDTH * size
    materials = (
        g.MeshPhongMaterial(color=DIRECTOR_COLOR, emissive=0x4A3A00),
        g.MeshPhongMaterial(color=D3_COLOR, emissive=0x003A4A),
    )
    nodes = frame_nodes(x.shape[1])
    for j in nodes:
        _add_frame(out, (ROOT, "frames", f"n{j:03d}"), x[:, j], q[:, j], bar, width, materials)
    extent += [x.max(axis=(0, 1)) + bar, x.min(axis=(0, 1)) - bar]

    # the prescribed tip path (static) and the prescribed tip frame at time t: longer and thinner bars than
    # the tip's own, so that both show where the tip follows and any lag shows as an angle between them
    out.append(
        SetObject(
            g.Line(g.PointsGeometry(s["gamma_nodes"].T.astype(np.float32)), g.LineBasicMaterial(color=PATH_COLOR)),
            path=Path((ROOT, "gamma", "path")),
        )
    )
    target_material = g.MeshPhongMaterial(color=TARGET_COLOR, emissive=0x0B4A1F)
    target = (ROOT, "gamma", "target")
    _add_frame(out, target, s["gamma"], s["gamma_q"], 1.6 * bar, 0.6 * width, (target_material, target_material))
    out.append(SetObject(g.Sphere(_TARGET_RADIUS * size), target_material, path=Path(target + ("marker",))))
    extent += [s["gamma"].max(axis=0) + 1.6 * bar, s["gamma"].min(axis=0) - 1.6 * bar]

    if data["end_mass"] > 0:
        # a cube, so the rigid end body is seen to turn with the tip
        r_mass = _MASS_RADIUS * size
        mass_material = g.MeshPhongMaterial(color=_MASS_COLOR, emissive=0x303030)
        out.append(SetObject(g.Box([1.6 * r_mass] * 3), mass_material, path=Path((ROOT, "end_mass"))))
        out.clip(Path((ROOT, "end_mass")), position=("vector3", x[:, -1]), quaternion=("quaternion", q[:, -1]))
        extent += [x[:, -1].max(axis=0) + r_mass, x[:, -1].min(axis=0) - r_mass]

    # force and moment at s = 0, each on its own scale: their units differ.  One that is only round-off
    # (the force of a pure twist) would be blown up to full length on its own scale, pointing anywhere:
    # it is left out below a tiny fraction of the other, compared as moments over the scene size
    force, moment = s["u"][:, :3], s["u"][:, 3:]
    f_max, m_max = (float(np.linalg.norm(v, axis=-1).max()) for v in (force, moment))
    floor = _NEGLIGIBLE * max(f_max * size, m_max)
    facts = dict(frame_nodes=nodes, f_max=f_max, m_max=m_max)
    for name, vec, peak, as_moment, material, double in (
        ("force", force, f_max, f_max * size, force_material(), False),
        ("moment", moment, m_max, m_max, g.MeshPhongMaterial(color=TORQUE_COLOR, emissive=0x4A0060), True),
    ):
        drawn = as_moment > floor
        scale = ARROW_LENGTH * size / peak if drawn else 0.0
        if drawn:
            tips = add_arrow(out, (ROOT, name), x[:, 0], vec, scale, size, material)
            if double:
                _add_second_head(out, (ROOT, name), vec, scale, size, material)
            extent += [tips.max(axis=0), tips.min(axis=0)]
        facts[f"{name}_scale"] = scale

    lowered = finish(out, extent, 3, size)
    facts.update(playback(t, frames, fps), frames=frames, size=size)
    return lowered, facts


# -------------------------------------------------------------- caption


def subtitle(data, facts):
    """Caption line describing the spatial beam (HTML).

    Parameters
    ----------
    data : dict
        Output of :func:`checked`.
    facts : dict
        Output of :func:`scene`.

    Returns
    -------
    str
        The line.
    """
    name = html.escape(data["name"])
    elements = data["x"].shape[1] - 1
    mass = f"{data['end_mass']:g} kg" if data["end_mass"] > 0 else "none (free end)"
    return (
        f"spatial beam &lsquo;{name}&rsquo;, {elements} elements, frames at {len(facts['frame_nodes'])} nodes; "
        f"end body {mass}; enforced at s = L: {html.escape(', '.join(data['servo']))}; "
        f"actuated at s = 0: {html.escape(', '.join(data['actuation']))}"
    )


def _not_drawn(what, peak, unit):
    """The caption of an arrow left out: zero, or negligible against the other arrow."""
    return f"{what}: zero" if peak == 0 else f"{what}: negligible, not drawn (|{what[-1]}| &le; {peak:.3g} {unit})"


def legend(data, facts):
    """Caption lines explaining the colours and the arrow scales (HTML).

    Parameters
    ----------
    data : dict
        Output of :func:`checked`.
    facts : dict
        Output of :func:`scene`.

    Returns
    -------
    str
        The lines.
    """
    shapes = (
        f"{key(ROPE_COLOR)}beam centre line &nbsp; {key(DIRECTOR_COLOR)}cross-section director d2 &nbsp; "
        f"{key(D3_COLOR)}director d3 &nbsp; {key(PATH_COLOR)}prescribed path &gamma; of s = L &nbsp; "
        f"{key(TARGET_COLOR)}prescribed frame of s = L (long bars d2, d3)"
    )
    if data["end_mass"] > 0:
        shapes += f" &nbsp; {key(_MASS_COLOR)}end body"
    if facts["force_scale"] > 0:
        force = f"{key(FORCE_COLOR)}force f (arrow {facts['force_scale']:.3g} m/N, |f| &le; {facts['f_max']:.3g} N)"
    else:
        force = _not_drawn("force f", facts["f_max"], "N")
    if facts["moment_scale"] > 0:
        moment = (
            f"{key(TORQUE_COLOR)}moment m, the double-headed arrow along its vector by the right-hand rule "
            f"({facts['moment_scale']:.3g} m/(N m), |m| &le; {facts['m_max']:.3g} N m)"
        )
    else:
        moment = _not_drawn("moment m", facts["m_max"], "N m")
    return f"<div>{shapes}</div>\n<div><b>applied at s = 0</b> (world frame): {force} &nbsp; {moment}</div>"
