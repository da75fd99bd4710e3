"""Configurations of a rope or planar beam drawn at several times.

The drawing inside the snapshot figure of a continuum plan
(:func:`ffcontrol.viz.continuum_figures.snapshots_figure`): the position
of a bar (d = 1) over arc length next to its elastic deformation, a rope
in the x-y plane (d = 2) or in an equally scaled 3-D view (d = 3), and a
planar beam as its centre line with the cross-section directors and the
prescribed orientation of its end.
"""

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.lines import Line2D

from ffcontrol.viz.figure_tools import draw_ropes_3d, end_marker_legend, equal_box_3d, progress_indices, upright_axis

__all__ = ["draw_snapshots"]

# Length of a drawn cross-section director and of a prescribed-orientation
# arrow, relative to the diagonal of the drawn region.
_DIRECTOR_FRACTION = 0.06
_ORIENTATION_FRACTION = 0.12
# More directors per configuration than this turn the snapshots into a
# hatched band; denser meshes get every k-th node.
_MAX_DIRECTORS = 21
# Prescribed-orientation arrows; more would hide the end of the beam.
_MAX_ORIENTATIONS = 5


def draw_snapshots(fig, data, idx, cmap, norm):
    """Draw the configurations of a continuum plan into an empty figure.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Empty figure to draw into.
    data : dict
        Arrays of the plan as read by
        :func:`ffcontrol.viz.continuum_figures.continuum_arrays`; a beam
        (``data["angle"]``) is drawn with its directors and the enforced
        components ``data["servo"]`` of its prescribed motion, a rope by
        its dimension.
    idx : ndarray of int
        Time indices of the drawn configurations.
    cmap : matplotlib.colors.Colormap
        Colour map of the time.
    norm : matplotlib.colors.Normalize
        Normalisation of the time to the colour map.

    Returns
    -------
    list of matplotlib.axes.Axes
        The axes drawn into, for the colorbar.
    """
    if data["angle"]:
        draw = _snapshots_beam
    else:
        draw = {1: _snapshots_1d, 2: _snapshots_2d, 3: _snapshots_3d}[data["dim"]]
    return draw(fig, data, idx, cmap, norm)


def _snapshots_1d(fig, data, idx, cmap, norm):
    s, x, gamma = data["s"], data["x"][:, :, 0], data["gamma"][:, 0]
    t = data["t"]
    ax_pos, ax_def = fig.subplots(1, 2)
    # Positions of a stiff bar are dominated by the rigid motion and lie
    # almost on top of each other; measured from the actuator end and from
    # the initial shape, only the elastic deformation (the wave) remains.
    rel = x - x[:, :1]
    deform = rel - rel[0]
    end_ref = gamma - x[:, 0] - rel[0, -1]
    for k in idx:
        c = cmap(norm(t[k]))
        for ax, vals, ref in ((ax_pos, x[k], gamma[k]), (ax_def, deform[k], end_ref[k])):
            ax.plot(s, vals, color=c, lw=1.3)
            ax.plot(s[0], vals[0], ls="none", marker="s", color=c, mec="k", ms=5)
            ax.plot(s[-1], vals[-1], ls="none", marker="o", color=c, mec="k", ms=5)
            ax.plot(s[-1], ref, ls="none", marker="D", mfc="none", mec="k", ms=8)
    handles = end_marker_legend() + [
        Line2D([], [], ls="none", marker="D", mfc="none", mec="k", label="prescribed γ(t)")
    ]
    ax_pos.set(xlabel="arc length s [m]", ylabel="position x [m]", title="position x(s,t)")
    ax_def.set(
        xlabel="arc length s [m]",
        ylabel="deformation [m]",
        title=("x(s,t) − x(0,t) − (x(s,t$_{start}$) − x(0,t$_{start}$))"),
    )
    for ax in (ax_pos, ax_def):
        ax.grid(True, alpha=0.3)
    ax_def.legend(handles=handles, loc="best", fontsize="small")
    return [ax_pos, ax_def]


def _snapshots_2d(fig, data, idx, cmap, norm):
    x, gamma, t = data["x"], data["gamma"], data["t"]
    ax = fig.subplots()
    ax.plot(gamma[:, 0], gamma[:, 1], "k--", lw=1.2, label="prescribed path γ")
    ax.plot(x[:, 0, 0], x[:, 0, 1], ":", color="0.45", lw=1.2, label="actuator path x(0,t)")
    for k in idx:
        c = cmap(norm(t[k]))
        ax.plot(x[k, :, 0], x[k, :, 1], color=c, lw=1.5)
        ax.plot(x[k, 0, 0], x[k, 0, 1], ls="none", marker="s", color=c, mec="k", ms=5)
        ax.plot(x[k, -1, 0], x[k, -1, 1], ls="none", marker="o", color=c, mec="k", ms=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(xlabel="x [m]", ylabel="y [m]")
    ax.grid(True, alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + end_marker_legend(), loc="best", fontsize="small", framealpha=0.85)
    return [ax]


def _snapshots_3d(fig, data, idx, cmap, norm):
    x, gamma, t = data["x"], data["gamma"], data["t"]
    ax = fig.add_subplot(projection="3d")
    ax.plot(gamma[:, 0], gamma[:, 1], gamma[:, 2], "k--", lw=1.2, label="prescribed path γ")
    draw_ropes_3d(ax, x, t, idx, cmap, norm, "actuator path x(0,t)")
    vertical = upright_axis(ax, x[idx, 0] - x[idx, -1])
    equal_box_3d(ax, np.concatenate([x[idx].reshape(-1, 3), gamma, x[:, 0]]), vertical)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + end_marker_legend(), loc="upper left", fontsize="small", framealpha=0.85)
    return [ax]


def _snapshots_beam(fig, data, idx, cmap, norm):
    x, theta, gamma, t = data["x"], data["theta"], data["gamma"], data["t"]
    servo = data["servo"]
    path = "x" in servo and "y" in servo
    ax = fig.subplots()
    # Directors and arrows are sized by the drawn region, so they keep
    # their size on the page whatever the scale of the scene.
    pts = [x[idx].reshape(-1, 2), x[:, 0]] + ([gamma[:, :2]] if path else [])
    pts = np.concatenate(pts)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    size = float(np.hypot(*np.ptp(pts, axis=0))) if pts.size else 1.0
    size = size if size > 0 else 1.0
    if path:
        ax.plot(gamma[:, 0], gamma[:, 1], "k--", lw=1.2, label="prescribed path γ of s = L")
    ax.plot(x[:, 0, 0], x[:, 0, 1], ":", color="0.45", lw=1.2, label="actuator path x(0,t)")
    nodes = _director_nodes(x.shape[1])
    half = 0.5 * _DIRECTOR_FRACTION * size
    segments, colours = [], []
    for k in idx:
        c = cmap(norm(t[k]))
        ax.plot(x[k, :, 0], x[k, :, 1], color=c, lw=1.6)
        ax.plot(x[k, 0, 0], x[k, 0, 1], ls="none", marker="s", color=c, mec="k", ms=5, zorder=3)
        ax.plot(x[k, -1, 0], x[k, -1, 1], ls="none", marker="o", color=c, mec="k", ms=5, zorder=3)
        # d1 = (-sin θ, cos θ) lies along the cross-section; centred on
        # the axis, so shear shows as directors that are not normal to
        # the centre line.
        d1 = np.stack([-np.sin(theta[k, nodes]), np.cos(theta[k, nodes])], axis=-1)
        centre = x[k, nodes]
        segments.append(np.stack([centre - half * d1, centre + half * d1], axis=1))
        colours += [c] * nodes.size
    # One collection for all directors: hundreds of Line2D artists would
    # cost more than the rest of the figure.
    ax.add_collection(LineCollection(np.concatenate(segments), colors=colours, linewidths=1.1))
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], color="0.4", lw=1.1, label="cross-section director d1"))
    if "theta" in servo:
        # Prescribed orientation of the end: the axis director
        # d3 = (cos θ, sin θ) of γ, i.e. where the beam is to point at
        # s = L.  Along d3, not d1, so it does not cover the end director.
        length = _ORIENTATION_FRACTION * size
        pick = _orientation_indices(gamma, length if path else 0.0, length)
        base = gamma[pick, :2] if path else x[pick, -1]
        d3 = np.stack([np.cos(gamma[pick, 2]), np.sin(gamma[pick, 2])], axis=-1)
        ax.quiver(
            base[:, 0],
            base[:, 1],
            length * d3[:, 0],
            length * d3[:, 1],
            color=cmap(norm(t[pick])),
            angles="xy",
            scale_units="xy",
            scale=1.0,
            width=0.006,
            edgecolor="k",
            linewidth=0.6,
            zorder=4,
        )
        # quiver leaves the arrow tips out of the data limits.
        ax.update_datalim(base + length * d3)
        handles.append(
            Line2D(
                [], [], ls="none", marker=r"$\rightarrow$", ms=14, color="0.3", label="prescribed orientation d3(θ$_γ$)"
            )
        )
    ax.update_datalim(np.concatenate(segments).reshape(-1, 2))
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(xlabel="x [m]", ylabel="y [m]")
    ax.grid(True, alpha=0.3)
    # Below the axes: the beam sweeps the whole plane, and an inset
    # legend would hide part of some configuration or arrow.
    fig.legend(
        handles=handles + end_marker_legend(), loc="outside lower center", ncol=3, fontsize="small", frameon=False
    )
    return [ax]


def _director_nodes(ns1):
    """Nodes that get a drawn cross-section director, both ends included."""
    stride = max(1, -(-ns1 // _MAX_DIRECTORS))
    return np.unique(np.append(np.arange(0, ns1, stride), ns1 - 1))


def _orientation_indices(gamma, position_weight, angle_weight):
    """Time nodes spread evenly along the prescribed motion of the end.

    Before and after the motion the prescribed pose rests, so arrows at
    equally spaced times would pile up at the start and the end; spaced by
    the progress of the pose (distance moved plus turned angle, both
    weighted), they spread along the path.

    Parameters
    ----------
    gamma : ndarray (nt+1, 3)
        Prescribed (x, y, theta) of s = L.
    position_weight, angle_weight : float
        Weights of a unit distance and of a unit angle in the progress.

    Returns
    -------
    ndarray of int
        At most ``_MAX_ORIENTATIONS`` increasing time indices, the first
        node included; a single one if the pose never changes.
    """
    step = np.hypot(position_weight * np.hypot(*np.diff(gamma[:, :2], axis=0).T), angle_weight * np.diff(gamma[:, 2]))
    return progress_indices(step, _MAX_ORIENTATIONS)
