"""The animation page of a rotational arm (two rigid links and a flexible beam, thesis Sec. 5.2).

The page shows:

* the beam, from the clamp C to the tool P, drawn as a beam plan is, with
  the tool path and orientation prescribed at P; the force and torque
  the hub applies to the beam are internal to the arm and left out;
* the rigid links A-B and B-C as thicker cylinders between the joints,
  the fixed joint A as a cube, B and C as spheres;
* the path of C as a line;
* the three motor torques m_A, m_B, m_C as torque rings (see
  :mod:`ffcontrol.viz.primitives`) around A, B and C on one common scale,
  each with its gap along the body the motor drives (link 1, link 2, the
  beam at its clamp); a motor torque is the one applied to that distal
  body, counter-clockwise positive.

The page family offers :func:`checked`, :func:`scene`, :func:`subtitle`
and :func:`legend`, as the rope and transport pages do.
"""

from __future__ import annotations

import html

import numpy as np

from ffcontrol.viz import continuum_page
from ffcontrol.viz.geometry import embed, scene_size, translation
from ffcontrol.viz.page import finish, key, playback
from ffcontrol.viz.plan_arrays import plan_array, plan_times, resample
from ffcontrol.viz.primitives import (
    DIRECTOR_COLOR,
    PATH_COLOR,
    ROOT,
    ROPE_COLOR,
    TARGET_COLOR,
    TORQUE_COLOR,
    TORQUE_RADIUS,
    Commands,
    add_rope,
    add_torque_ring,
)

# Joints A, B, C (one motor each) and the sizes of the rigid links and
# joints relative to the scene size, links twice as thick as the beam so
# rigid and flexible parts tell apart.
_ARM_JOINTS = 3
_LINK_RADIUS = 0.018
_JOINT_RADIUS = 0.026

_LINK_COLOR = 0xA3A8AD  # neutral grey: rigid, apart from the orange beam and the blue sky
_JOINT_COLOR = 0x455A64  # dark slate: apart from the light links and the tool body
_C_PATH_COLOR = 0x4DD0E1  # cyan: apart from the white tool path


def checked(plan):
    """Arrays of a rotational arm plan after checking their shapes and values.

    Parameters
    ----------
    plan : object
        The plan, see :func:`ffcontrol.viz.animation.animation_html`.

    Returns
    -------
    dict
        ``t``, ``u``, ``q``, ``joints``, ``beam`` (checked as by
        :func:`ffcontrol.viz.continuum_page.checked`), ``kind``, ``name``,
        ``scene_name`` and ``u_names``.

    Raises
    ------
    ValueError
        If an array or the beam is missing, has the wrong shape or holds
        non-finite values, or the beam is not a planar beam plan on the
        arm's time grid.
    """
    t = plan_times(plan)
    out = dict(t=t)
    for name, shape in (("u", (_ARM_JOINTS,)), ("q", (_ARM_JOINTS,)), ("joints", (_ARM_JOINTS, 2))):
        a = plan_array(plan, name, 1 + len(shape))
        if a.shape != (t.size,) + shape:
            raise ValueError(f"plan.{name} must have shape {(t.size,) + shape}, got {a.shape}")
        out[name] = a
    beam = getattr(plan, "beam", None)
    if beam is None:
        raise ValueError("plan has no attribute 'beam'")
    beam = continuum_page.checked(beam)
    if not continuum_page.is_planar_beam(beam):
        raise ValueError("plan.beam must be a planar beam plan")
    if beam["t"].shape != t.shape or not np.allclose(beam["t"], t):
        raise ValueError("plan.beam is not on the time grid of the arm plan")
    out.update(
        beam=beam,
        kind="arm",
        name=str(getattr(plan, "name", "arm")),
        scene_name=str(getattr(plan, "scene_name", "")),
        u_names=[str(n) for n in (getattr(plan, "u_names", None) or [])],
    )
    return out


def scene(data, frames, fps, contact=True):
    """Lowered meshcat commands of a rotational arm and facts for the page.

    The beam is drawn as a beam plan is (centre line, directors, tool path
    and orientation, tool body), without the hub's force and torque on it,
    which are internal to the arm; the two links are cylinders between the
    joints, A a fixed cube, B and C spheres, the path of C a line, and the
    three motor torques rings at their joints on one common scale.

    Parameters
    ----------
    data : dict
        Output of :func:`checked`.
    frames : int
        Number of animation frames.
    fps : float
        Frames per second.
    contact : bool, optional
        Unused: an arm has no contact forces to draw.

    Returns
    -------
    lowered : list of dict
        The commands, see :func:`ffcontrol.viz.page.finish`.
    facts : dict
        Playback timing, ``frames``, ``size``, the torque scale, the peak
        motor torques and the link lengths for the caption.
    """
    import meshcat.geometry as g
    from meshcat.commands import SetObject, SetTransform
    from meshcat.path import Path

    t = data["t"]
    times = np.linspace(t[0], t[-1], frames)
    beam = data["beam"]
    s = continuum_page.sampled(beam, times)
    joints = embed(resample(t, data["joints"], times))  # (frames, 3, 3)
    joint_nodes = embed(data["joints"])  # (n_t + 1, 3, 3)
    size, lo, hi = scene_size(np.concatenate([s["x"].reshape(-1, 3), s["gamma_nodes"], joint_nodes.reshape(-1, 3)]))
    out = Commands(frames, fps)
    extent = [hi, lo] + continuum_page.add_body(out, beam, s, times, size)

    link_material = g.MeshPhongMaterial(color=_LINK_COLOR, emissive=0x1A2530, shininess=40)
    add_rope(out, (ROOT, "links"), joints, _LINK_RADIUS * size, link_material, [1.0, 0.0, 0.0])
    joint_material = g.MeshPhongMaterial(color=_JOINT_COLOR, emissive=0x303030)
    r_joint = _JOINT_RADIUS * size
    # A is fixed to the ground: a cube that does not move
    out.append(SetObject(g.Box([2.0 * r_joint] * 3), joint_material, path=Path((ROOT, "joints", "A"))))
    out.append(SetTransform(translation(joint_nodes[0, 0]), Path((ROOT, "joints", "A"))))
    for k, name in enumerate("ABC"[1:], start=1):
        path = Path((ROOT, "joints", name))
        out.append(SetObject(g.Sphere(r_joint), joint_material, path=path))
        out.clip(path, position=("vector3", joints[:, k]))
    out.append(
        SetObject(
            g.Line(g.PointsGeometry(joint_nodes[:, 2].T.astype(np.float32)), g.LineBasicMaterial(color=_C_PATH_COLOR)),
            path=Path((ROOT, "path_C")),
        )
    )

    # the torque of each motor acts on the distal body: its ring's gap
    # faces along that body (link 1, link 2, the beam's clamp)
    m = resample(t, data["u"], times)  # (frames, 3)
    angle = np.cumsum(resample(t, data["q"], times), axis=1)
    m_max = float(np.abs(m).max())
    if m_max > 0:
        for k, name in enumerate("ABC"):
            reach = add_torque_ring(out, (ROOT, "torques", name), joints[:, k], angle[:, k], m[:, k], m_max, size)
        extent += [joints.max(axis=(0, 1)) + reach, joints.min(axis=(0, 1)) - reach]
    extent += [joints.max(axis=(0, 1)) + r_joint, joints.min(axis=(0, 1)) - r_joint]

    lowered = finish(out, extent, 2, size)
    lengths = np.linalg.norm(np.diff(data["joints"][0], axis=0), axis=1)
    facts = dict(
        playback(t, frames, fps),
        frames=frames,
        size=size,
        m_max=m_max,
        torque_radius=TORQUE_RADIUS * size if m_max > 0 else 0.0,
        peaks=np.abs(data["u"]).max(axis=0),
        lengths=lengths,
    )
    return lowered, facts


def subtitle(data, facts):
    """Caption line describing the arm (HTML).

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
    beam = data["beam"]
    a, b = facts["lengths"]
    base = data["joints"][0, 0]
    mass = f"{beam['end_mass']:g} kg" if beam["end_mass"] > 0 else "none"
    return (
        f"rotational arm: rigid links A&ndash;B {a:.3g} m and B&ndash;C {b:.3g} m from "
        f"A = ({base[0]:.3g}, {base[1]:.3g}) m, flexible beam "
        f"&lsquo;{html.escape(beam['name'])}&rsquo; C&ndash;P of {beam['x'].shape[1] - 1} "
        f"elements; tool body at P {mass}"
    )


def legend(data, facts):
    """Caption lines explaining the colours and the torque rings (HTML).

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
        f"{key(_LINK_COLOR)}rigid links &nbsp; {key(_JOINT_COLOR)}joints "
        f"(A fixed: cube) &nbsp; {key(ROPE_COLOR)}beam centre line &nbsp; "
        f"{key(DIRECTOR_COLOR)}cross-section directors d1 &nbsp; "
        f"{key(PATH_COLOR)}prescribed tool path &gamma; of P &nbsp; "
        f"{key(TARGET_COLOR)}prescribed orientation of P (long bar) &nbsp; "
        f"{key(_C_PATH_COLOR)}path of C"
    )
    names = data["u_names"] if len(data["u_names"]) == _ARM_JOINTS else [f"m_{j}" for j in "ABC"]
    peaks = ", ".join(f"{html.escape(n)} {p:.3g}" for n, p in zip(names, facts["peaks"]))
    if facts["m_max"] > 0:
        torque = (
            f"{key(TORQUE_COLOR)}<b>motor torques</b> m<sub>A</sub>, m<sub>B</sub>, "
            "m<sub>C</sub>, each applied to the distal body: rings around A, B, C, radius "
            f"&prop; |m| ({facts['torque_radius']:.3g} m at |m| = {facts['m_max']:.3g} N m), "
            "the arrow head gives the sense (counter-clockwise: m &gt; 0)"
        )
    else:
        torque = "<b>motor torques</b>: zero"
    return f"<div>{shapes}</div>\n<div>{torque}</div>\n<div>peak |m| [N m]: {peaks}</div>"
