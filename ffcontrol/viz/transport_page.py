"""The animation page of a cooperative transport (a rigid body on four ropes, thesis Sec. 5.1).

The page shows:

* the body as a translucent box with its edges (the body's side lengths,
  or the box around the attachment points), moved with its centre and
  turned so that its axes lie along the directors ``d1, d2, d3``;
* the four ropes, drawn as a single rope is;
* the prescribed path of the body's centre as a line;
* the force applied at each rope's top, ``u^k = -n^k(0, t)``, as an arrow,
  and (unless switched off) the contact force ``n^k`` each rope applies to
  the body as a thicker arrow at its attachment point, both on one scale.

The caption lists the ropes with the range of their tension at the top
and at the body.  The page family offers :func:`checked`, :func:`scene`,
:func:`subtitle` and :func:`legend`, as the rope and arm pages do.
"""

from __future__ import annotations

import html

import numpy as np

from ffcontrol.viz import continuum_page
from ffcontrol.viz.geometry import scene_size, translation
from ffcontrol.viz.page import finish, key, playback
from ffcontrol.viz.plan_arrays import plan_array, plan_times, resample
from ffcontrol.viz.primitives import (
    ARROW_LENGTH,
    FORCE_COLOR,
    PATH_COLOR,
    ROOT,
    ROPE_COLOR,
    ROPE_RADIUS,
    Commands,
    add_arrow,
    add_rope,
    force_material,
    rope_material,
)

# Number of ropes, see of the body through its faces (the ropes run to
# attachment points inside or behind it), and contact arrows a little
# thicker than the ropes they lie along.
_ROPES = 4
_BODY_OPACITY = 0.7
_CONTACT_THICKNESS = 1.6

_BODY_COLOR = 0x2FD67B  # green: apart from the blue sky and the orange ropes
_BODY_EDGE_COLOR = 0xD9FFE8
_CONTACT_COLOR = 0xE040FB  # magenta: apart from the red applied forces


# ---------------------------------------------------------------- inputs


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
        raise ValueError(f"plan.body.attachments must be {_ROPES} finite points, got shape {points.shape}")
    lo, hi = points.min(axis=0), points.max(axis=0)
    sides = np.maximum(hi - lo, 0.1 * max(float(np.max(hi - lo)), 1e-9))
    return 0.5 * (lo + hi), sides


def checked(plan):
    """Arrays of a transport plan after checking their shapes and values.

    Parameters
    ----------
    plan : object
        The plan, see :func:`ffcontrol.viz.animation.animation_html`.

    Returns
    -------
    dict
        ``t``, ``pose``, ``contact``, ``ropes`` (each checked as by
        :func:`ffcontrol.viz.continuum_page.checked`), ``centre`` and
        ``sides`` of the drawn box, ``has_box``, ``mass``, ``kind``,
        ``name`` and ``scene_name``.

    Raises
    ------
    ValueError
        If an array, rope or the body is missing, has the wrong shape or
        holds non-finite values, or a rope is not a spatial rope plan on the
        transport's time grid.
    """
    t = plan_times(plan)
    pose = plan_array(plan, "pose", 2)
    contact = plan_array(plan, "contact", 3)
    if pose.shape != (t.size, 12):
        raise ValueError(f"plan.pose must have shape {(t.size, 12)}, got {pose.shape}")
    if contact.shape != (t.size, _ROPES, 3):
        raise ValueError(f"plan.contact must have shape {(t.size, _ROPES, 3)}, got {contact.shape}")
    ropes = list(getattr(plan, "ropes", None) or [])
    if len(ropes) != _ROPES:
        raise ValueError(f"plan.ropes must hold {_ROPES} rope plans, got {len(ropes)}")
    checked_ropes = []
    for k, rope in enumerate(ropes):
        data = continuum_page.checked(rope)
        if continuum_page.is_planar_beam(data) or data["x"].shape[-1] != 3:
            raise ValueError(f"plan.ropes[{k}] must be a spatial rope plan")
        if data["t"].shape != t.shape or not np.allclose(data["t"], t):
            raise ValueError(f"plan.ropes[{k}] is not on the time grid of the transport plan")
        checked_ropes.append(data)
    body = getattr(plan, "body", None)
    if body is None:
        raise ValueError("plan has no attribute 'body'")
    centre, sides = _box_geometry(body)
    mass = getattr(body, "mass", None)
    return dict(
        t=t,
        pose=pose,
        contact=contact,
        ropes=checked_ropes,
        centre=centre,
        sides=sides,
        has_box=getattr(body, "box", None) is not None,
        mass=None if mass is None else float(mass),
        kind="transport",
        name=str(getattr(plan, "name", "body")),
        scene_name=str(getattr(plan, "scene_name", "")),
    )


# ---------------------------------------------------------------- scene


def _box_corners(pose, centre, sides):
    """World positions (N, 8, 3) of the corners of the body's box."""
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    local = centre + 0.5 * signs * sides
    return pose[:, None, :3] + local @ pose[:, 3:].reshape(-1, 3, 3)


def _box_edge_points(sides):
    """End points (3, 24) of the twelve edges of a box centred on the origin."""
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    # corners joined by an edge differ in the sign along one axis
    pairs = [(a, b) for a in range(8) for b in range(a + 1, 8) if np.count_nonzero(signs[a] != signs[b]) == 1]
    return (0.5 * signs[np.ravel(pairs)] * sides).T


def quaternion_of_directors(pose):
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
    big = np.stack(
        [1.0 + 2.0 * r[:, 0, 0] - trace, 1.0 + 2.0 * r[:, 1, 1] - trace, 1.0 + 2.0 * r[:, 2, 2] - trace, 1.0 + trace],
        axis=1,
    )
    pick = np.argmax(big, axis=1)
    root = 0.5 * np.sqrt(np.maximum(big[np.arange(len(pick)), pick], 1e-300))
    sums = {(0, 1): r[:, 0, 1] + r[:, 1, 0], (0, 2): r[:, 0, 2] + r[:, 2, 0], (1, 2): r[:, 1, 2] + r[:, 2, 1]}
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


def scene(data, frames, fps, contact=True):
    """Lowered meshcat commands of a transport scene and facts for the page.

    Parameters
    ----------
    data : dict
        Output of :func:`checked`.
    frames : int
        Number of animation frames.
    fps : float
        Frames per second.
    contact : bool, optional
        Draw the contact forces of the ropes on the body.

    Returns
    -------
    lowered : list of dict
        The commands, see :func:`ffcontrol.viz.page.finish`.
    facts : dict
        Playback timing, ``frames``, ``size``, the force scale and peaks
        and the ropes' tensions for :func:`legend`.
    """
    import meshcat.geometry as g
    from meshcat.commands import SetObject, SetTransform
    from meshcat.path import Path

    t = data["t"]
    times = np.linspace(t[0], t[-1], frames)
    x = np.stack([resample(t, r["x"], times) for r in data["ropes"]])  # (4, frames, n_s + 1, 3)
    u = np.stack([resample(t, r["u"], times) for r in data["ropes"]])  # (4, frames, 3)
    n = resample(t, data["contact"], times).transpose(1, 0, 2)  # (4, frames, 3)
    centre_path = data["pose"][:, :3]
    position = resample(t, centre_path, times)
    # nlerp between the plan's poses; three.js slerps between the frames
    quaternion = resample(t, quaternion_of_directors(data["pose"]), times)
    quaternion /= np.linalg.norm(quaternion, axis=1, keepdims=True)
    corners = _box_corners(data["pose"], data["centre"], data["sides"])

    pts = np.concatenate([x.reshape(-1, 3), centre_path, corners.reshape(-1, 3)])
    size, lo, hi = scene_size(pts)
    out = Commands(frames, fps)
    extent = [hi, lo]

    material = rope_material()
    for k in range(_ROPES):
        add_rope(out, (ROOT, f"rope{k + 1}"), x[k], ROPE_RADIUS * size, material, [0.0, 0.0, -1.0])

    # the body: a group following the pose, holding the translucent box
    # and its edges, shifted to the box's centre in body coordinates
    body = Path((ROOT, "body"))
    box = Path((ROOT, "body", "box"))
    out.append(
        SetObject(
            g.Box(data["sides"].tolist()),
            g.MeshPhongMaterial(color=_BODY_COLOR, emissive=0x0B3A1F, opacity=_BODY_OPACITY),
            path=Path((ROOT, "body", "box", "solid")),
        )
    )
    out.append(
        SetObject(
            g.LineSegments(
                g.PointsGeometry(_box_edge_points(data["sides"]).astype(np.float32)),
                g.LineBasicMaterial(color=_BODY_EDGE_COLOR),
            ),
            path=Path((ROOT, "body", "box", "edges")),
        )
    )
    out.append(SetTransform(translation(data["centre"]), box))
    out.clip(body, position=("vector3", position), quaternion=("quaternion", quaternion))

    # prescribed path of the centre (static)
    out.append(
        SetObject(
            g.Line(g.PointsGeometry(centre_path.T.astype(np.float32)), g.LineBasicMaterial(color=PATH_COLOR)),
            path=Path((ROOT, "path")),
        )
    )

    # one force scale for the applied and the contact forces, so their
    # arrows compare
    u_max = float(np.linalg.norm(u, axis=-1).max())
    n_max = float(np.linalg.norm(n, axis=-1).max())
    f_max = max(u_max, n_max)
    force_scale = ARROW_LENGTH * size / f_max if f_max > 0 else 0.0
    applied_material = force_material()
    contact_material = g.MeshPhongMaterial(color=_CONTACT_COLOR, emissive=0x4A0060)
    for k in range(_ROPES):
        if u_max > 0:
            tips = add_arrow(
                out, (ROOT, "force", f"rope{k + 1}"), x[k, :, 0], u[k], force_scale, size, applied_material
            )
            extent += [tips.max(axis=0), tips.min(axis=0)]
        if contact and n_max > 0:
            tips = add_arrow(
                out,
                (ROOT, "contact", f"rope{k + 1}"),
                x[k, :, -1],
                n[k],
                force_scale,
                size,
                contact_material,
                _CONTACT_THICKNESS,
            )
            extent += [tips.max(axis=0), tips.min(axis=0)]

    lowered = finish(out, extent, 3, size)

    tension = [
        dict(name=r["name"], top=np.linalg.norm(r["u"], axis=-1), end=np.linalg.norm(data["contact"][:, k], axis=-1))
        for k, r in enumerate(data["ropes"])
    ]
    facts = dict(
        playback(t, frames, fps),
        u_max=u_max,
        n_max=n_max,
        force_scale=force_scale,
        frames=frames,
        size=size,
        contact=bool(contact and n_max > 0),
        tension=tension,
    )
    return lowered, facts


# -------------------------------------------------------------- caption


def subtitle(data, facts):
    """Caption line describing the body and its ropes (HTML).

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
    if data["has_box"]:
        shape = "box " + " &times; ".join(f"{a:g}" for a in data["sides"]) + " m"
    else:
        shape = "drawn as the box around its attachment points"
    mass = f", {data['mass']:g} kg" if data["mass"] is not None else ""
    elements = data["ropes"][0]["x"].shape[1] - 1
    return (
        f"cooperative transport: body &lsquo;{name}&rsquo; ({shape}{mass}) on "
        f"{len(data['ropes'])} ropes of {elements} elements each"
    )


def legend(data, facts):
    """Caption lines explaining colours, arrow scale and the ropes (HTML).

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
        f"{key(_BODY_COLOR)}body (box along its directors d1, d2, d3) &nbsp; "
        f"{key(ROPE_COLOR)}ropes &nbsp; "
        f"{key(PATH_COLOR)}prescribed path of the centre x&#772;"
    )
    if facts["force_scale"] > 0:
        forces = (
            f"{key(FORCE_COLOR)}applied forces u<sup>k</sup> = &minus;n<sup>k</sup>(0,t) "
            f"at the rope tops (|u| &le; {facts['u_max']:.3g} N)"
        )
        if facts["contact"]:
            forces += (
                f" &nbsp; {key(_CONTACT_COLOR)}contact forces n<sup>k</sup> on the body "
                f"(|n| &le; {facts['n_max']:.3g} N)"
            )
        forces += f"; arrows {facts['force_scale']:.3g} m/N"
    else:
        forces = "applied forces u<sup>k</sup> = &minus;n<sup>k</sup>(0,t): zero"
    # per rope the range of its tension at both ends: how far each is
    # from going slack, which the arrows alone do not tell
    ropes = " &nbsp;&middot;&nbsp; ".join(
        f"{html.escape(r['name'])} {r['top'].min():.3g}&ndash;{r['top'].max():.3g} / "
        f"{r['end'].min():.3g}&ndash;{r['end'].max():.3g}"
        for r in facts["tension"]
    )
    return f"<div>{shapes}</div>\n<div>{forces}</div>\n<div>tension at top / body [N]: {ropes}</div>"
