"""Self-contained HTML animation of a feedforward plan (meshcat viewer).

One page family draws each kind of plan: a rope or a planar beam
(:mod:`ffcontrol.viz.continuum_page`), a spatial beam
(:mod:`ffcontrol.viz.beam3d_page`), a cooperative transport
(:mod:`ffcontrol.viz.transport_page`) and a rotational arm
(:mod:`ffcontrol.viz.arm_page`).  Each checks the plan's arrays, builds the
animated scene from the parts in :mod:`ffcontrol.viz.primitives` and writes
the caption; :mod:`ffcontrol.viz.page` turns that into one HTML file that
plays offline.

meshcat is imported inside the functions, so importing :mod:`ffcontrol`
does not load it.
"""

from __future__ import annotations

import importlib

from ffcontrol.viz.page import frame_count, import_meshcat, page_html, write_page

__all__ = ["animation_html", "write_animation"]


def _family(plan):
    """The page family drawing ``plan``: its kind's (:attr:`ffcontrol.kinds.Kind.page_family`).

    Parameters
    ----------
    plan : object
        The plan; its ``kind`` picks the family, a rope's if it has none or one no kind is
        registered under (whose page then refuses it with the reason).

    Returns
    -------
    module
        The family's page module, with ``checked``, ``scene``, ``subtitle`` and ``legend``.
    """
    from ffcontrol import kinds

    kind = kinds.of(plan, fallback="rope")
    return importlib.import_module(kind.page_family)


def animation_html(plan, fps=30, duration=None, title=None, contact=True):
    """Build a self-contained HTML page animating a plan in meshcat's viewer.

    Parameters
    ----------
    plan : object
        A rope or beam plan (e.g. :class:`ffcontrol.planner.ContinuumPlan`) with the
        attributes ``t`` (n_t + 1,), ``x`` (n_t + 1, n_s + 1, d), ``u`` and
        ``gamma`` (n_t + 1, d), and optionally ``kind`` (``"rope"`` if
        missing; ``"beam"`` for a planar beam with d = 3 fields x, y,
        theta and actuation fx, fy, m), ``field_names`` (the nodal fields;
        those the kind implies if missing), ``name``, ``scene_name``,
        ``end_mass`` (a sphere, for a beam a cube, is drawn at ``s = L``
        if it is positive) and ``stats`` (its ``"servo"`` and
        ``"actuation"`` lists say which components of a beam are enforced
        and actuated; all if missing).  Or a spatial beam (kind
        ``"beam3d"``) with ``x`` (n_t + 1, n_s + 1, 6) the nodal fields
        x, y, z, psi_x, psi_y, psi_z, ``u`` (n_t + 1, 6) the force and
        moment at ``s = 0`` in the world frame and ``gamma`` (n_t + 1, 6)
        the prescribed tip fields.  Or a cooperative transport
        (kind ``"transport"``, e.g.
        :class:`ffcontrol.cascade.TransportPlan`) with ``t``, ``pose``
        (n_t + 1, 12), ``contact`` (n_t + 1, 4, 3), ``body`` (with
        ``attachments``, ``box`` and ``mass``) and ``ropes``, four spatial
        rope plans as above on the same time grid.  Or a rotational arm
        (kind ``"arm"``, e.g. :class:`ffcontrol.arm.ArmPlan`) with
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
        :data:`~ffcontrol.viz.page.MAX_FRAMES` frames.
    """
    family = _family(plan)
    data = family.checked(plan)
    import_meshcat()

    frames = frame_count(float(data["t"][-1] - data["t"][0]), fps, duration)
    lowered, facts = family.scene(data, frames, float(fps), contact)
    heading = str(title) if title is not None else (data["scene_name"] or data["name"])
    return page_html(lowered, facts, heading, family.subtitle(data, facts), family.legend(data, facts))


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
