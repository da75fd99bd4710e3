"""Plots of a membrane plan (:mod:`ffcontrol.membrane`, thesis Ex. 4.31).

* ``membrane_snapshots.png``: the deformed mesh at several times of the
  motion window, colour-coded by time, with the target of the prescribed
  edge (reference edge + gamma) dashed (thesis Fig. 4.50);
* ``traction.png``: the traction components t_x, t_y on the actuated edge
  over time at every knot (thesis Fig. 4.49) and, below, as colour maps
  over (t, s_2), linear in s_2 between the knots;
* ``edge_deviation.png``: how far the prescribed edge is from its target
  over time, the largest nodal distance and the distance of its mean;
* ``tracking_error.png`` (verified plans): the forward check's error.

Drawn with :class:`matplotlib.figure.Figure` on an Agg canvas, no ``pyplot``.
"""

from __future__ import annotations

import pathlib

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from ffcontrol.viz.membrane_animation import checked_membrane, edge_traction, resample, target_edge
from ffcontrol.viz.figure_tools import DPI, new_axes, save_figure

_KNOT_COLOURS = matplotlib.colormaps["tab10"]


def _shade_window(ax, window, label=None):
    ax.axvspan(*window, color="0.9", zorder=0, label=label)


def snapshots_figure(plan, snapshots=9, data=None):
    """The deformed mesh at several times of the motion window, coloured by time (thesis Fig. 4.50).

    Parameters
    ----------
    plan : ffcontrol.membrane.MembranePlan
        A membrane plan.
    snapshots : int, optional
        Number of configurations, evenly spaced over the motion window.
    data : dict, optional
        :func:`~ffcontrol.viz.membrane_animation.checked_membrane` of the plan, if at hand.

    Returns
    -------
    matplotlib.figure.Figure
    """
    d = data or checked_membrane(plan)
    t0, tf = d["window"]
    times = np.linspace(t0, tf, max(int(snapshots), 1))
    # the fields at exactly these times (linear in time, as the space-time elements)
    x = resample(d["t"], d["x"], times)
    target = resample(d["t"], target_edge(d), times)
    cmap = matplotlib.colormaps["viridis"]
    norm = Normalize(times[0], times[-1] if times.size > 1 else times[0] + 1.0)
    fig, axes = new_axes(1, size=(8.0, 6.5))
    ax = axes[0]
    # reference configuration
    ref = np.array(
        [
            [d["s1"][0], d["s2"][0]],
            [d["s1"][-1], d["s2"][0]],
            [d["s1"][-1], d["s2"][-1]],
            [d["s1"][0], d["s2"][-1]],
            [d["s1"][0], d["s2"][0]],
        ]
    )
    ax.plot(ref[:, 0], ref[:, 1], color="0.55", lw=1.0, ls=":", label="reference configuration")
    for n, ti in enumerate(times):
        c = cmap(norm(ti))
        xi = x[n]
        for a in range(xi.shape[0]):  # lines s1 = const
            ax.plot(xi[a, :, 0], xi[a, :, 1], color=c, lw=0.7)
        for b in range(xi.shape[1]):  # lines s2 = const
            ax.plot(xi[:, b, 0], xi[:, b, 1], color=c, lw=0.7)
        ax.plot(xi[0, :, 0], xi[0, :, 1], color=c, lw=2.2, solid_capstyle="round")
        ax.plot(xi[-1, :, 0], xi[-1, :, 1], "o", color=c, ms=2.5, zorder=6)
        ax.plot(target[n, :, 0], target[n, :, 1], color="k", lw=1.2, ls=(0, (4, 3)), zorder=5)
    # legend entries in a neutral colour: the colour is the time
    ax.plot([], [], color="0.3", lw=0.7, label="deformed mesh (colour: time)")
    ax.plot([], [], color="0.3", lw=2.2, label=f"actuated edge s1 = {d['s1'][0]:g} m")
    ax.plot([], [], "o", color="0.3", ms=2.5, label=f"prescribed edge s1 = {d['s1'][-1]:g} m (nodes)")
    ax.plot([], [], color="k", lw=1.2, ls=(0, (4, 3)), label="its target: reference + gamma")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.25)
    sm = ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax, label="t [s]", shrink=0.85)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(f"{d['scene_name']}: deformed mesh at {times.size} times in [{times[0]:g}, {times[-1]:g}] s")
    return fig


def traction_figure(plan, data=None, resolution=200):
    """The traction at the knots over time and as colour maps over ``(t, s_2)`` (thesis Fig. 4.49).

    Parameters
    ----------
    plan : ffcontrol.membrane.MembranePlan
        A membrane plan.
    data : dict, optional
        :func:`~ffcontrol.viz.membrane_animation.checked_membrane` of the plan, if at hand.
    resolution : int, optional
        Points along ``s_2`` of the colour maps.

    Returns
    -------
    matplotlib.figure.Figure
    """
    d = data or checked_membrane(plan)
    t, F, knots = d["t"], d["traction"], d["traction_s2"]
    fig = Figure(figsize=(10.0, 7.0), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 2, sharex=True)
    names = ("t_x", "t_y")
    for c in range(2):
        ax = axes[0, c]
        _shade_window(ax, d["window"], label="motion of the prescribed edge")
        for k, s in enumerate(knots):
            ax.plot(t, F[:, k, c], color=_KNOT_COLOURS(k % 10), lw=1.4, label=f"s2 = {s:g} m")
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_ylabel(f"${names[c]}$ [N/m]")
        ax.set_title(f"traction ${names[c]}$ at the knots")
        ax.grid(alpha=0.3)
    fig.legend(
        *axes[0, 0].get_legend_handles_labels(),
        loc="outside lower center",
        ncol=len(knots) + 1,
        fontsize=8,
        frameon=False,
    )
    # colour maps over (t, s2), linear in s2 between the knots
    s = np.linspace(d["s2"][0], d["s2"][-1], resolution)
    field = edge_traction(F, knots, s)  # (N, resolution, 2)
    for c in range(2):
        ax = axes[1, c]
        vmax = float(np.abs(field[..., c]).max()) or 1.0
        mesh = ax.pcolormesh(
            t, s, field[..., c].T, cmap="RdBu_r", vmin=-vmax, vmax=vmax, shading="gouraud", rasterized=True
        )
        for k in knots:
            ax.axhline(k, color="0.3", lw=0.5, ls=":")
        for w in d["window"]:
            ax.axvline(w, color="0.3", lw=0.6, ls="--")
        fig.colorbar(mesh, ax=ax, label=f"${names[c]}$ [N/m]")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("s2 [m]")
        ax.set_title(f"${names[c]}(t, s_2)$ on the actuated edge")
    fig.suptitle(
        f"{d['scene_name']}: traction applied on the edge s1 = {d['s1'][0]:g} m (force per unit reference length)"
    )
    return fig


def edge_deviation(data):
    """Max over the prescribed edge's nodes and |mean| of ``x - (reference + gamma)``.

    Parameters
    ----------
    data : dict
        :func:`~ffcontrol.viz.membrane_animation.checked_membrane` of a plan.

    Returns
    -------
    worst, mean : ndarray (N,)
        Largest nodal distance and distance of the mean at each time node [m].
    """
    dev = data["x"][:, -1] - target_edge(data)
    return np.linalg.norm(dev, axis=-1).max(axis=1), np.linalg.norm(dev.mean(axis=1), axis=-1)


def edge_deviation_figure(plan, data=None):
    """How far the prescribed edge is from its target over time (:func:`edge_deviation`).

    Parameters
    ----------
    plan : ffcontrol.membrane.MembranePlan
        A membrane plan.
    data : dict, optional
        :func:`~ffcontrol.viz.membrane_animation.checked_membrane` of the plan, if at hand.

    Returns
    -------
    matplotlib.figure.Figure
    """
    d = data or checked_membrane(plan)
    worst, mean = edge_deviation(d)
    fig, axes = new_axes(1, size=(8.0, 3.5))
    ax = axes[0]
    _shade_window(ax, d["window"], label="motion of the prescribed edge")
    ax.plot(d["t"], worst, color="C3", lw=1.5, label="max over the edge's nodes of |x - (reference + gamma)|")
    ax.plot(d["t"], mean, color="C0", lw=1.2, ls="--", label="|mean over the edge of x - (reference + gamma)|")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("deviation [m]")
    # head room for the legend above the curves
    ax.set_ylim(0.0, 1.45 * max(float(worst.max()), 1e-300))
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    size = max(d["s1"][-1] - d["s1"][0], d["s2"][-1] - d["s2"][0])
    ax.set_title(
        f"prescribed edge s1 = {d['s1'][-1]:g} m against its target: max {worst.max():.3g} m\n"
        f"({100 * worst.max() / size:.2g} % of the membrane's size)",
        fontsize=10,
    )
    return fig


def tracking_figure(plan):
    """The tracking error of the forward check over time.

    Parameters
    ----------
    plan : ffcontrol.membrane.MembranePlan
        A verified plan (its ``verification`` is set).

    Returns
    -------
    matplotlib.figure.Figure
    """
    ver = plan.verification
    fig, axes = new_axes(1)
    ax = axes[0]
    ax.plot(ver.t, ver.error)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tracking error [m]")
    settings = getattr(ver, "settings", None) or {}
    model = settings.get("model")
    ax.set_title(f"forward check{': ' + str(model) if model else ''}, max error {float(np.max(ver.error)):.3g} m")
    ax.grid(alpha=0.3)
    return fig


def write_membrane_plots(plan, directory, snapshots=9):
    """Write the PNGs of a membrane plan into ``directory``; returns their paths.

    Parameters
    ----------
    plan : ffcontrol.membrane.MembranePlan
        A membrane plan.
    directory : str or os.PathLike
        Existing folder the files go into.
    snapshots : int, optional
        Configurations in ``membrane_snapshots.png``.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    ValueError
        If an array of the plan is missing, non-finite or of the wrong shape
        (see :func:`ffcontrol.viz.membrane_animation.checked_membrane`).
    """
    directory = pathlib.Path(directory)
    data = checked_membrane(plan)
    out = [
        save_figure(snapshots_figure(plan, snapshots, data), directory / "membrane_snapshots.png"),
        save_figure(traction_figure(plan, data), directory / "traction.png"),
        save_figure(edge_deviation_figure(plan, data), directory / "edge_deviation.png"),
    ]
    if getattr(plan, "verification", None) is not None:
        out.append(save_figure(tracking_figure(plan), directory / "tracking_error.png"))
    return out
