"""The animation page of a rope or a planar beam: checked arrays, scene, caption.

A rope is shown moving through the planned motion with the end mass (if
any), the prescribed path ``gamma`` of the end ``s = L`` with a marker at
its current point, and the force the actuator applies at ``s = 0``,
``u = -n(0, t)``, as an arrow.

A planar geometrically exact beam (nodal fields x, y, theta; actuation
fx, fy, m) is drawn the same way along its centre line, plus:

* the cross-section director ``d1 = (-sin theta, cos theta)`` of every
  node (every k-th of a fine mesh, both ends always) as a thin bar turning
  with theta, so bending and shear are visible;
* the end body, if ``end_mass > 0``, as a cube turning with the end;
* the prescribed orientation of ``s = L`` (if theta is enforced) as a
  longer, thinner green bar at the target, along the prescribed ``d1``;
* the applied torque ``m = -m(0, t)`` as a torque ring (see
  :mod:`ffcontrol.viz.primitives`) around ``s = 0`` whose gap faces along
  the beam, ``d3`` at ``s = 0``.

The page family offers :func:`checked`, :func:`scene`, :func:`subtitle`
and :func:`legend`, as the transport and arm pages do.
"""

from __future__ import annotations

import html

import numpy as np

from ffcontrol.viz.geometry import embed, quaternion_theta, scene_size
from ffcontrol.viz.page import finish, key, playback
from ffcontrol.viz.plan_arrays import kind_fields, plan_array, plan_end_mass, plan_times, resample, stats_entry
from ffcontrol.viz.primitives import (
    ARROW_LENGTH,
    DIRECTOR_COLOR,
    FORCE_COLOR,
    PATH_COLOR,
    ROOT,
    ROPE_COLOR,
    ROPE_RADIUS,
    TARGET_COLOR,
    TORQUE_COLOR,
    TORQUE_RADIUS,
    Commands,
    add_arrow,
    add_rope,
    add_torque_ring,
    force_material,
    rope_material,
)

# Planar beam: nodal fields (x, y, theta) and actuated components.
BEAM_FIELDS = ("x", "y", "theta")
BEAM_ACTUATION = ("fx", "fy", "m")


# Sizes relative to the scene size S (diagonal of the box the motion spans).
_BEAM_RADIUS = 0.009
_DIRECTOR_LENGTH = 0.08  # cross-section bar of a beam
_DIRECTOR_WIDTH = 0.006
_MASS_RADIUS = 0.03
_TARGET_RADIUS = 0.012

_MASS_COLOR = 0xC8C8C8

# A beam is drawn with at most this many cross-section directors; more
# would merge into a band on a fine mesh.
_MAX_DIRECTORS = 41


# ---------------------------------------------------------------- inputs


def _field_names(plan, kind, d):
    """Nodal field names of a plan: its own ``field_names``, else those its kind implies."""
    names = getattr(plan, "field_names", None)
    if names is None:
        implied = kind_fields(kind)
        # a rope's fields are its positions, as many as it has coordinates; a beam's are fixed
        names = implied if BEAM_FIELDS[-1] in implied else implied[:d]
    return tuple(str(n) for n in names)


def is_planar_beam(data):
    """Whether checked plan data are those of a planar beam.

    Parameters
    ----------
    data : dict
        Output of :func:`checked`.

    Returns
    -------
    bool
        True if the nodal fields are x, y and theta (actuation fx, fy, m),
        False for a rope, whose fields are positions only.
    """
    return data["fields"] == BEAM_FIELDS


def checked(plan):
    """Arrays of a rope or beam plan after checking their shapes and values.

    Parameters
    ----------
    plan : object
        The plan, see :func:`ffcontrol.viz.animation.animation_html`.

    Returns
    -------
    dict
        ``t``, ``x``, ``u``, ``gamma``, ``end_mass``, ``kind``, ``fields``
        (nodal field names), ``servo``, ``actuation``, ``name`` and
        ``scene_name``.

    Raises
    ------
    ValueError
        If ``kind`` is not one this page draws, or an array is missing, has
        the wrong shape or holds non-finite values.
    """
    kind = getattr(plan, "kind", None) or "rope"
    if kind_fields(kind) is None:
        raise ValueError(f"plan.kind must be 'rope' or 'beam', got {kind!r}")
    t = plan_times(plan)
    x = plan_array(plan, "x", 3)
    u = plan_array(plan, "u", 2)
    gamma = plan_array(plan, "gamma", 2)
    n_t1, n_s1, d = x.shape
    if d not in (1, 2, 3):
        raise ValueError(f"plan.x must have 1, 2 or 3 coordinates per node, got {d}")
    if n_t1 != t.size:
        raise ValueError(f"plan.x has {n_t1} time levels but plan.t has {t.size}")
    fields = _field_names(plan, kind, d)
    if fields == BEAM_FIELDS and d != len(BEAM_FIELDS):
        raise ValueError(f"plan.x of a beam must hold (x, y, theta) per node, got {d} fields")
    if n_s1 < 2:
        raise ValueError(f"plan.x needs at least two nodes along the {kind}, got {n_s1}")
    for name, a in (("u", u), ("gamma", gamma)):
        if a.shape != (t.size, d):
            raise ValueError(f"plan.{name} must have shape {(t.size, d)}, got {a.shape}")
    end_mass = plan_end_mass(plan)
    return dict(
        t=t,
        x=x,
        u=u,
        gamma=gamma,
        end_mass=end_mass,
        kind=kind,
        fields=fields,
        servo=stats_entry(plan, "servo", BEAM_FIELDS),
        actuation=stats_entry(plan, "actuation", BEAM_ACTUATION),
        name=str(getattr(plan, "name", kind)),
        scene_name=str(getattr(plan, "scene_name", "")),
    )


# ---------------------------------------------------------------- scene


def sampled(data, times):
    """The motion of a rope or beam plan at the frame times.

    Parameters
    ----------
    data : dict
        Output of :func:`checked`.
    times : ndarray (frames,)
        Plan times of the frames.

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
    beam = is_planar_beam(data)
    n_pos = 2 if beam else data["x"].shape[-1]
    servo = data["servo"]
    return dict(
        n_pos=n_pos,
        x=embed(resample(t, data["x"][..., :n_pos], times)),
        theta=resample(t, data["x"][..., 2], times) if beam else None,
        gamma_nodes=embed(data["gamma"][:, :n_pos]),
        gamma=embed(resample(t, data["gamma"][:, :n_pos], times)),
        # only enforced components of gamma are a prescription worth drawing
        show_path=not beam or ("x" in servo and "y" in servo),
    )


def _director_nodes(n_nodes):
    """Nodes of a beam that get a drawn director, both ends included."""
    stride = max(1, -(-n_nodes // _MAX_DIRECTORS))
    return np.unique(np.append(np.arange(0, n_nodes, stride), n_nodes - 1))


def add_body(out, data, s, times, size):
    """Draw a rope or beam, the prescribed motion of its end and its end mass.

    Parameters
    ----------
    out : ffcontrol.viz.primitives.Commands
        Commands and clips to add to.
    data : dict
        Output of :func:`checked`.
    s : dict
        Output of :func:`sampled`.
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
    beam = is_planar_beam(data)
    x, theta, gamma = s["x"], s["theta"], s["gamma"]
    commands, add_clip = out.commands, out.clip
    r_rope = (_BEAM_RADIUS if beam else ROPE_RADIUS) * size
    add_rope(out, (ROOT, data["kind"]), x, r_rope, rope_material(), [1.0, 0.0, 0.0] if beam else [0.0, 0.0, -1.0])

    extent = []
    bar = _DIRECTOR_LENGTH * size
    width = _DIRECTOR_WIDTH * size
    if beam:
        # cross-section directors: bars along local z, i.e. along d1
        # once turned by theta (see quaternion_theta)
        director_material = g.MeshPhongMaterial(color=DIRECTOR_COLOR, emissive=0x4A3A00)
        for j in _director_nodes(x.shape[1]):
            path = Path((ROOT, "directors", f"n{j:03d}"))
            commands.append(SetObject(g.Box([width, width, bar]), director_material, path=path))
            add_clip(path, position=("vector3", x[:, j]), quaternion=("quaternion", quaternion_theta(theta[:, j])))
        extent += [x.max(axis=(0, 1)) + 0.5 * bar, x.min(axis=(0, 1)) - 0.5 * bar]

    # prescribed path of s = L (static) and the point on it at time t
    if s["show_path"]:
        line = g.PointsGeometry(s["gamma_nodes"].T.astype(np.float32))
        commands.append(
            SetObject(g.Line(line, g.LineBasicMaterial(color=PATH_COLOR)), path=Path((ROOT, "gamma", "path")))
        )
        commands.append(
            SetObject(
                g.Sphere(_TARGET_RADIUS * size),
                g.MeshPhongMaterial(color=TARGET_COLOR, emissive=0x0B4A1F),
                path=Path((ROOT, "gamma", "target")),
            )
        )
        add_clip(Path((ROOT, "gamma", "target")), position=("vector3", gamma))
    if beam and "theta" in data["servo"]:
        # longer and thinner than the end's own director: its ends stick
        # out on both sides while the end follows, and any lag of the
        # orientation shows as an angle between the two
        gamma_theta = resample(t, data["gamma"][:, 2], times)
        path = Path((ROOT, "gamma", "orientation"))
        commands.append(
            SetObject(
                g.Box([0.6 * width, 0.6 * width, 1.6 * bar]),
                g.MeshPhongMaterial(color=TARGET_COLOR, emissive=0x0B4A1F),
                path=path,
            )
        )
        add_clip(
            path,
            position=("vector3", gamma if s["show_path"] else x[:, -1]),
            quaternion=("quaternion", quaternion_theta(gamma_theta)),
        )

    if data["end_mass"] > 0:
        r_mass = _MASS_RADIUS * size
        mass_material = g.MeshPhongMaterial(color=_MASS_COLOR, emissive=0x303030)
        if beam:
            # a cube, so the rigid end body is seen to turn with the end
            commands.append(SetObject(g.Box([1.6 * r_mass] * 3), mass_material, path=Path((ROOT, "end_mass"))))
            add_clip(
                Path((ROOT, "end_mass")),
                position=("vector3", x[:, -1]),
                quaternion=("quaternion", quaternion_theta(theta[:, -1])),
            )
        else:
            commands.append(SetObject(g.Sphere(r_mass), mass_material, path=Path((ROOT, "end_mass"))))
            add_clip(Path((ROOT, "end_mass")), position=("vector3", x[:, -1]))
        extent += [x[:, -1].max(axis=0) + r_mass, x[:, -1].min(axis=0) - r_mass]
    return extent


def _add_actuation(out, data, s, times, size):
    """Draw the force (an arrow) and, for a beam, the torque (a ring) applied at s = 0.

    Parameters are those of :func:`add_body`.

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
    u = embed(resample(t, data["u"][:, : s["n_pos"]], times))  # (frames, 3)
    u_max = float(np.linalg.norm(u, axis=-1).max())
    force_scale = ARROW_LENGTH * size / u_max if u_max > 0 else 0.0
    if u_max > 0:
        tips = add_arrow(out, (ROOT, "force"), x[:, 0], u, force_scale, size, force_material())
        extent += [tips.max(axis=0), tips.min(axis=0)]

    # the ring's gap faces along d3 at s = 0, so it does not cover the beam
    m = resample(t, data["u"][:, 2], times) if is_planar_beam(data) else np.zeros(times.size)
    m_max = float(np.abs(m).max())
    torque_radius = TORQUE_RADIUS * size if m_max > 0 else 0.0
    if m_max > 0:
        reach = add_torque_ring(out, (ROOT, "torque"), x[:, 0], s["theta"][:, 0], m, m_max, size)
        extent += [x[:, 0].max(axis=0) + reach, x[:, 0].min(axis=0) - reach]
    return extent, dict(u_max=u_max, force_scale=force_scale, m_max=m_max, torque_radius=torque_radius)


def scene(data, frames, fps, contact=True):
    """Lowered meshcat commands of the animated scene and facts for the page.

    Parameters
    ----------
    data : dict
        Output of :func:`checked`.
    frames : int
        Number of animation frames.
    fps : float
        Frames per second.
    contact : bool, optional
        Unused: a rope or beam has no contact forces to draw.

    Returns
    -------
    lowered : list of dict
        The commands, see :func:`ffcontrol.viz.page.finish`.
    facts : dict
        Playback timing, ``frames``, ``size`` and the scales of
        :func:`legend`.
    """
    t = data["t"]
    times = np.linspace(t[0], t[-1], frames)
    s = sampled(data, times)
    pts = np.concatenate([s["x"].reshape(-1, 3)] + ([s["gamma_nodes"]] if s["show_path"] else []))
    size, lo, hi = scene_size(pts)

    out = Commands(frames, fps)
    extent = [hi, lo] + add_body(out, data, s, times, size)  # what the camera must take in
    more, facts = _add_actuation(out, data, s, times, size)
    lowered = finish(out, extent + more, s["n_pos"], size)
    facts.update(playback(t, frames, fps), frames=frames, size=size)
    return lowered, facts


# -------------------------------------------------------------- caption


def subtitle(data, facts):
    """Caption line describing the rope or beam (HTML).

    Parameters
    ----------
    data : dict
        Output of :func:`checked`.
    facts : dict
        Output of :func:`scene` (unused).

    Returns
    -------
    str
        The line.
    """
    name = html.escape(data["name"])
    elements = data["x"].shape[1] - 1
    mass = f"{data['end_mass']:g} kg" if data["end_mass"] > 0 else "none (free end)"
    if is_planar_beam(data):
        return (
            f"planar beam &lsquo;{name}&rsquo;, {elements} elements; end body {mass}; "
            f"enforced at s = L: {html.escape(', '.join(data['servo']))}; "
            f"actuated: {html.escape(', '.join(data['actuation']))}"
        )
    return f"rope &lsquo;{name}&rsquo;, d = {data['x'].shape[-1]}, {elements} elements; end mass {mass}"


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
    force_note = (
        f" (arrow {facts['force_scale']:.3g} m/N, |u| &le; {facts['u_max']:.3g} N)" if facts["u_max"] > 0 else " (zero)"
    )
    if not is_planar_beam(data):
        return (
            f"<div>{key(ROPE_COLOR)}rope &nbsp;\n"
            f"{key(PATH_COLOR)}prescribed path &gamma; of s = L\n"
            f"&nbsp; {key(FORCE_COLOR)}\n"
            f"applied force u = &minus;n(0,t){force_note}</div>"
        )
    servo = data["servo"]
    shapes = f"{key(ROPE_COLOR)}beam centre line &nbsp; {key(DIRECTOR_COLOR)}cross-section directors d1"
    if "x" in servo and "y" in servo:
        shapes += f" &nbsp; {key(PATH_COLOR)}prescribed path &gamma; of s = L"
    if "theta" in servo:
        shapes += f" &nbsp; {key(TARGET_COLOR)}prescribed orientation of s = L (long bar)"
    if facts["m_max"] > 0:
        torque = (
            f"{key(TORQUE_COLOR)}torque m = &minus;m(0,t): ring around s = 0, radius "
            f"&prop; |m| ({facts['torque_radius']:.3g} m at |m| = {facts['m_max']:.3g} N m), "
            "its arrow head gives the sense (counter-clockwise: m &gt; 0)"
        )
    else:
        torque = "torque m = &minus;m(0,t): zero"
    return (
        f"<div>{shapes}</div>\n<div><b>applied force u and torque m</b>: "
        f"{key(FORCE_COLOR)}force u = &minus;n(0,t){force_note} &nbsp; {torque}</div>"
    )
