"""Figures of a cooperative transport plan: a rigid body carried by four ropes.

A transport (thesis Sec. 5.1, Ex. 5.3) gets five figures: the forces
applied at the four rope tops, the contact forces of the ropes on the
body, the rope tensions at both ends with the least marked, the internal
stress Λ of the body, and the body as a wireframe box with the four ropes
in space.  Every rope keeps its colour across the figures of a transport.

A transport plan is read through ``scene_name``, ``t``, ``pose`` (nt+1,
12: centre x̄ and directors d1, d2, d3), ``contact`` (nt+1, 4, 3),
``stress`` (nt+1, 6: Λ11, Λ22, Λ33, Λ12, Λ13, Λ23), ``body`` (its
``attachments`` and ``box``) and ``ropes``, four spatial rope plans on
the transport's time grid as described in
:mod:`ffcontrol.viz.continuum_figures`.

Each figure has a builder returning the :class:`~matplotlib.figure.Figure`
(:func:`transport_actuation_figure`, :func:`contact_figure`,
:func:`tensions_figure`, :func:`stress_figure` and
:func:`transport_snapshots_figure`); :func:`transport_figures` lists them
in the order written.
"""

import numpy as np
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.lines import Line2D

from ffcontrol.viz.continuum_figures import continuum_arrays
from ffcontrol.viz.figure_tools import (
    AXES,
    TIME_CMAP,
    draw_ropes_3d,
    end_marker_legend,
    equal_box_3d,
    finite_range,
    new_figure,
    phases,
    shade_phases,
    snapshot_indices,
    upright_axis,
    zero_line,
)

__all__ = [
    "FIGURE_SIZES",
    "contact_figure",
    "figure_size",
    "stress_figure",
    "tensions_figure",
    "transport_actuation_figure",
    "transport_figures",
    "transport_snapshots_figure",
]

#: Size (width, height) [in] of each figure of a transport: three panels
#: for the force components, two for the tensions (top and body end) and
#: the stress (normal and shear); the ropes are long next to the body, so
#: the 3-D view is upright.
FIGURE_SIZES = {
    "actuation": (8.0, 7.5),
    "contact": (8.0, 7.5),
    "tensions": (8.0, 5.5),
    "stress": (8.0, 5.5),
    "snapshots": (6.5, 8.5),
}

# Number of ropes, their line colours (the same in every figure, so a rope
# is recognised across them) and the components of the internal stress Λ
# in the order of ``plan.stress``.
_ROPES = 4
_ROPE_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red")
# Symmetric attachments give ropes (and stress components) equal curves;
# drawn ever thinner, a later curve on top of an earlier one leaves the
# earlier one visible as a border.
_ROPE_WIDTHS = (3.0, 2.1, 1.4, 0.8)
_STRESS = ("11", "22", "33", "12", "13", "23")


def figure_size(kind, dim):
    """Size of a figure of a transport in inches.

    Parameters
    ----------
    kind : {"actuation", "contact", "tensions", "stress", "snapshots"}
        Which figure.
    dim : int
        Spatial dimension d of the plan; a transport is spatial (3).

    Returns
    -------
    tuple of float
        (width, height) in inches; times
        :data:`~ffcontrol.viz.figure_tools.DPI` gives the pixel size of the
        written PNG.

    Raises
    ------
    ValueError
        If `kind` is unknown or `dim` is not 3.
    """
    if dim not in (1, 2, 3):
        raise ValueError(f"dimension must be 1, 2 or 3, got {dim!r}")
    if dim != 3:
        raise ValueError(f"a transport plan is spatial (d = 3), got {dim!r}")
    if kind not in FIGURE_SIZES:
        raise ValueError(f"unknown figure kind {kind!r} for a transport plan")
    return FIGURE_SIZES[kind]


# ----------------------------------------------------------------- figures


def _transport_arrays(plan):
    """Read and check the arrays of a cooperative transport plan.

    Returns
    -------
    dict
        ``t`` (nt+1,), ``pose`` (nt+1, 12), ``contact`` (nt+1, 4, 3),
        ``stress`` (nt+1, 6), ``ropes`` (the four rope plans), ``x``
        (4, nt+1, ns+1, 3) and ``u`` (4, nt+1, 3) of the ropes, and
        ``names`` of the ropes.

    Raises
    ------
    ValueError
        If an array has the wrong shape or the ropes are not four spatial
        ropes on the plan's time grid.
    """
    t = np.asarray(plan.t, dtype=float).ravel()
    nt1 = t.size
    out = {"t": t}
    for label, shape in (("pose", (12,)), ("contact", (_ROPES, 3)), ("stress", (len(_STRESS),))):
        arr = np.asarray(getattr(plan, label), dtype=float)
        if arr.shape != (nt1,) + shape:
            raise ValueError(f"plan.{label} must have shape {(nt1,) + shape}, got {arr.shape}")
        out[label] = arr
    ropes = list(plan.ropes)
    if len(ropes) != _ROPES:
        raise ValueError(f"plan.ropes must hold {_ROPES} rope plans, got {len(ropes)}")
    xs, us = [], []
    for k, rope in enumerate(ropes):
        data = continuum_arrays(rope)
        if data["angle"] or data["dim"] != 3:
            raise ValueError(f"plan.ropes[{k}] must be a spatial rope plan")
        if data["t"].shape != t.shape or not np.allclose(data["t"], t):
            raise ValueError(f"plan.ropes[{k}] is not on the time grid of the transport plan")
        xs.append(data["x"])
        us.append(data["u"])
    # Ropes of a transport share one mesh (the scene's rope data), so their
    # positions stack into one array.
    out.update(
        ropes=ropes,
        x=np.stack(xs),
        u=np.stack(us),
        names=[str(getattr(r, "name", f"rope{k + 1}")) for k, r in enumerate(ropes)],
    )
    return out


def _transport_title(plan, what):
    return f"{plan.scene_name}: {what}"


def _per_rope_panels(plan, kind, data, values, ylabel, what):
    """Three panels (x, y, z) of a vector per rope over time.

    Parameters
    ----------
    plan : object
        Transport plan (for the title).
    kind : {"actuation", "contact"}
        Which figure, for its size.
    data : dict
        Output of :func:`_transport_arrays`.
    values : ndarray (4, nt+1, 3)
        The vector of each rope over time.
    ylabel : str
        Format of the value axis label with ``{c}`` for the component.
    what : str
        What the figure shows, for the title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.
    """
    t, names = data["t"], data["names"]
    # The pre- and post-actuation phases are those of the ropes: their
    # tops move while the body still rests.
    intervals = phases(data["ropes"][0], t)
    fig = new_figure(FIGURE_SIZES[kind])
    axes = fig.subplots(3, 1, sharex=True)
    for c, ax in enumerate(axes):
        shade_phases(ax, intervals, c == 0)
        for k, name in enumerate(names):
            ax.plot(t, values[k, :, c], color=_ROPE_COLOURS[k], lw=_ROPE_WIDTHS[k], label=name)
        zero_line(ax, values[:, :, c])
        ax.set_ylabel(ylabel.format(c=AXES[c]))
        ax.grid(True, alpha=0.3)
    # One legend for all panels, which show the same ropes; below them,
    # since an outside legend on top collides with the title.
    fig.legend(
        *axes[0].get_legend_handles_labels(),
        loc="outside lower center",
        ncol=len(names) + len(intervals),
        fontsize="small",
        frameon=False,
    )
    axes[-1].set_xlabel("time t [s]")
    axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(_transport_title(plan, what))
    return fig


def transport_actuation_figure(plan):
    """Figure of the forces applied at the four rope tops over time.

    Three panels (components x, y, z) on a shared time axis with one line
    per rope.  Pre- and post-actuation phases of the ropes are shaded as
    in :func:`~ffcontrol.viz.continuum_figures.actuation_figure`.

    Parameters
    ----------
    plan : object
        Transport plan with ``t``, ``pose``, ``contact``, ``stress``,
        ``scene_name`` and ``ropes``, four spatial rope plans on the same
        time grid.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    data = _transport_arrays(plan)
    return _per_rope_panels(
        plan,
        "actuation",
        data,
        data["u"],
        "applied force $u^k_{c}$ [N]",
        "applied forces u$^k$ = −n$^k$(0,t) at the rope tops",
    )


def contact_figure(plan):
    """Figure of the contact forces on the body over time.

    Three panels (components x, y, z) of the force n^k each rope applies
    to the body at its attachment point, one line per rope.

    Parameters
    ----------
    plan : object
        Transport plan as for :func:`transport_actuation_figure`.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    data = _transport_arrays(plan)
    return _per_rope_panels(
        plan,
        "contact",
        data,
        data["contact"].transpose(1, 0, 2),
        "contact force $n^k_{c}$ [N]",
        "contact forces n$^k$ of the ropes on the body",
    )


def _mark_least(ax, t, values, names):
    """Mark the least value of all ropes over time and say whose it is."""
    k, j = np.unravel_index(np.nanargmin(values), values.shape)
    least = float(values[k, j])
    ax.plot(
        t[j],
        least,
        ls="none",
        marker="v",
        ms=9,
        color="k",
        mfc=_ROPE_COLOURS[k],
        zorder=4,
        label=f"least: {least:.3g} N ({names[k]}, t = {t[j]:.3g} s)",
    )


def tensions_figure(plan):
    """Figure of the rope tensions at both ends over time.

    Upper panel: the tension |u^k| at the top of each rope, where the
    actuator pulls; lower panel: the tension |n^k| at the lower end, where
    the rope pulls the body.  One colour per rope; in each panel the least
    tension over all ropes and times is marked, since a rope can only
    pull and goes slack where its tension reaches zero.

    Parameters
    ----------
    plan : object
        Transport plan as for :func:`transport_actuation_figure`.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    data = _transport_arrays(plan)
    t, names = data["t"], data["names"]
    intervals = phases(data["ropes"][0], t)
    ends = (
        ("tension at the top $|u^k|$ [N]", np.linalg.norm(data["u"], axis=-1)),
        ("tension at the body $|n^k|$ [N]", np.linalg.norm(data["contact"], axis=-1).T),
    )
    fig = new_figure(FIGURE_SIZES["tensions"])
    axes = fig.subplots(2, 1, sharex=True)
    for ax, (ylabel, values) in zip(axes, ends):
        shade_phases(ax, intervals, ax is axes[0])
        for k, name in enumerate(names):
            ax.plot(t, values[k], color=_ROPE_COLOURS[k], lw=_ROPE_WIDTHS[k], label=name)
        _mark_least(ax, t, values, names)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        # Only the marker of the least tension goes into each panel's
        # legend; the ropes and phases are named once below the panels.
        handles, labels = ax.get_legend_handles_labels()
        ax.legend(handles[-1:], labels[-1:], loc="best", fontsize="small", framealpha=0.85)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(
        handles[:-1], labels[:-1], loc="outside lower center", ncol=len(handles) - 1, fontsize="small", frameon=False
    )
    axes[-1].set_xlabel("time t [s]")
    axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(_transport_title(plan, "rope tensions N = |n| at both ends"))
    return fig


def stress_figure(plan):
    """Figure of the internal stress of the body over time.

    The six independent components of the symmetric internal stress Λ,
    the normal ones (11, 22, 33) in the upper panel and the shear ones
    (12, 13, 23) in the lower.  Pre- and post-actuation phases of the
    ropes are shaded as in :func:`transport_actuation_figure`; the body
    moves between them.

    Parameters
    ----------
    plan : object
        Transport plan as for :func:`transport_actuation_figure`.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    data = _transport_arrays(plan)
    t, stress = data["t"], data["stress"]
    intervals = phases(data["ropes"][0], t)
    fig = new_figure(FIGURE_SIZES["stress"])
    axes = fig.subplots(2, 1, sharex=True)
    groups = (("normal", range(3)), ("shear", range(3, 6)))
    for ax, (kind, components) in zip(axes, groups):
        shade_phases(ax, intervals, ax is axes[0])
        for j, c in enumerate(components):
            ax.plot(t, stress[:, c], color=f"C{j}", lw=_ROPE_WIDTHS[j], label=f"Λ$_{{{_STRESS[c]}}}$")
        # A prescribed stress is constant, often zero: without a floor on
        # the range the axis would be scaled to rounding noise.
        lo, hi = finite_range(stress[:, list(components)])
        pad = max(0.05 * (hi - lo), 0.05 * max(abs(lo), abs(hi), 1.0))
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_ylabel(f"{kind} components [N m]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small", framealpha=0.85)
    axes[-1].set_xlabel("time t [s]")
    axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(_transport_title(plan, "internal stress Λ of the body"))
    return fig


def _box_geometry(body):
    """Centre and side lengths of the drawn box in body coordinates.

    The body's own box if it has one; else the smallest box around the
    attachment points, which then sit on its corners or faces.
    """
    box = getattr(body, "box", None)
    if box is not None:
        return np.zeros(3), np.asarray(box, dtype=float)
    points = np.asarray(body.attachments, dtype=float)
    lo, hi = points.min(axis=0), points.max(axis=0)
    # Attachment points in one plane would give a flat box, drawn as a
    # rectangle whose turning cannot be seen.
    sides = np.maximum(hi - lo, 0.1 * float(np.max(hi - lo)))
    return 0.5 * (lo + hi), sides


def _box_edges(pose, centre, sides):
    """The twelve edges of the body's box in world coordinates.

    Parameters
    ----------
    pose : ndarray (N, 12)
        Poses (x̄, d1, d2, d3) of the body.
    centre : ndarray (3,)
        Centre of the box in body coordinates.
    sides : ndarray (3,)
        Side lengths of the box along d1, d2, d3.

    Returns
    -------
    ndarray (N, 12, 2, 3)
        Start and end point of every edge of every pose.
    """
    pose = np.asarray(pose, dtype=float).reshape(-1, 12)
    directors = pose[:, 3:].reshape(-1, 3, 3)  # rows d1, d2, d3
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float)
    local = centre + 0.5 * signs * sides  # (8, 3)
    corners = pose[:, None, :3] + local @ directors  # (N, 8, 3)
    # Corners joined by an edge differ in the sign along one director.
    pairs = [(a, b) for a in range(8) for b in range(a + 1, 8) if np.count_nonzero(signs[a] != signs[b]) == 1]
    return np.stack([corners[:, [a for a, _ in pairs]], corners[:, [b for _, b in pairs]]], axis=2)


def transport_snapshots_figure(plan, count=9):
    """Figure of the body and the four ropes in space at several times.

    The body is drawn as a wireframe box (its side lengths, or the box
    around the attachment points) turned with its directors, the four
    ropes as in the 3-D rope snapshots (ends marked, paths of the tops
    dotted), all coloured by time; the prescribed path of the body's
    centre is dashed.  Axes are scaled equally, the hanging direction of
    the ropes upright.

    Parameters
    ----------
    plan : object
        Transport plan as for :func:`transport_actuation_figure`, plus
        ``body`` with ``attachments`` (4, 3) and ``box`` (3,) or None.
    count : int, optional
        Number of time nodes drawn; the first and last are always
        included, and fewer are drawn if the plan has fewer time nodes.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    data = _transport_arrays(plan)
    t, x, pose = data["t"], data["x"], data["pose"]
    idx = snapshot_indices(t.size, count)
    cmap = colormaps[TIME_CMAP]
    norm = Normalize(*finite_range(t))
    fig = new_figure(FIGURE_SIZES["snapshots"])
    ax = fig.add_subplot(projection="3d")
    ax.plot(pose[:, 0], pose[:, 1], pose[:, 2], "k--", lw=1.2, label="prescribed path of the centre x̄")
    for k in range(_ROPES):
        draw_ropes_3d(ax, x[k], t, idx, cmap, norm, "paths of the rope tops x$^k$(0,t)" if k == 0 else None)
    edges = _box_edges(pose[idx], *_box_geometry(plan.body))
    ax.add_collection3d(
        Line3DCollection(edges.reshape(-1, 2, 3), colors=np.repeat(cmap(norm(t[idx])), 12, axis=0), linewidths=1.3)
    )
    vertical = upright_axis(ax, x[:, idx, 0] - x[:, idx, -1])
    equal_box_3d(
        ax,
        np.concatenate([x[:, idx].reshape(-1, 3), x[:, :, 0].reshape(-1, 3), pose[:, :3], edges.reshape(-1, 3)]),
        vertical,
    )
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], color="0.4", lw=1.3, label="body (box)"))
    # Below the axes: the ropes are long next to the body, so the view is
    # a narrow upright box whose corner an inset legend would cover.
    fig.legend(
        handles=handles + end_marker_legend(), loc="outside lower center", ncol=2, fontsize="small", frameon=False
    )
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=[ax], label="time t [s]", shrink=0.75)
    fig.suptitle(_transport_title(plan, f"body and {_ROPES} ropes, {idx.size} configurations"))
    return fig


def transport_figures(plan, snapshots):
    """Name and builder of every figure of a transport, in the order written.

    Parameters
    ----------
    plan : object
        Transport plan as described in the module docstring.
    snapshots : int
        Number of configurations in the snapshot figure.

    Returns
    -------
    list of (str, callable)
        File stem and a function of no arguments returning the figure.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together; checked
        here, so a bad plan fails before any file is written rather than
        after the first figures.
    """
    _transport_arrays(plan)
    return [
        ("actuation", lambda: transport_actuation_figure(plan)),
        ("contact", lambda: contact_figure(plan)),
        ("tensions", lambda: tensions_figure(plan)),
        ("stress", lambda: stress_figure(plan)),
        ("snapshots", lambda: transport_snapshots_figure(plan, snapshots)),
    ]


# the family's interface (see :func:`ffcontrol.viz.plots.figure_builders`)
figures, actuation, snapshots = transport_figures, transport_actuation_figure, transport_snapshots_figure


def size(kind, dim, body=None):
    """Figure size (w, h) [in] of a figure ``kind`` for a transport (``dim`` must be 3).

    The size every figure family offers by this name; it is :func:`figure_size`.

    Parameters
    ----------
    kind : {"actuation", "contact", "tensions", "stress", "snapshots"}
        Which figure.
    dim : int
        Spatial dimension d of the plan; a transport is spatial (3).
    body : str, optional
        Not used: every plan of this family has the same sizes.

    Returns
    -------
    tuple of float
        (width, height) in inches.

    Raises
    ------
    ValueError
        If ``kind`` is unknown or ``dim`` is not 3.
    """
    return figure_size(kind, dim)
