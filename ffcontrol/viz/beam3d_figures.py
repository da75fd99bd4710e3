"""Figures of a spatial beam's plan (:mod:`ffcontrol.kinds.beam3d`).

* ``actuation.png``: the force and the moment the actuator applies at ``s = 0`` (world frame);
* ``tip.png``: the tip's prescribed and planned position and rotation vector over time;
* ``snapshots.png``: the centre line at several times with the cross-section frames (d2, d3) along it;
* ``tracking_error.png`` (verified plans): the forward simulation's tip error over time.
"""

from __future__ import annotations

import pathlib

import numpy as np

from ffcontrol.viz.figure_tools import (
    TIME_CMAP,
    equal_box_3d,
    new_axes,
    new_figure,
    save_figure,
    shade_phases,
    phases,
    snapshot_indices,
    title,
)

_FRAME_COLOURS = ("tab:red", "tab:green", "tab:blue")


def actuation_figure(plan):
    """The force (top) and the moment (bottom) applied at ``s = 0``, three world components each.

    Parameters
    ----------
    plan : ffcontrol.planner.ContinuumPlan
        A spatial beam's plan.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (force, moment) = new_axes(2)
    for ax, cols, unit in ((force, range(3), "N"), (moment, range(3, 6), "N m")):
        for k, colour in zip(cols, _FRAME_COLOURS):
            ax.plot(plan.t, plan.u[:, k], color=colour, lw=1.6, label=plan.u_names[k])
        shade_phases(ax, phases(plan, plan.t), legend=ax is force)
        ax.set_ylabel(f"[{unit}]")
        ax.legend(loc="upper right", fontsize=8, ncol=3)
    moment.set_xlabel("t [s]")
    force.set_title(title(plan, "force and moment applied at s = 0 (world frame)"))
    return fig


def tip_figure(plan):
    """The tip's position (top) and rotation vector (bottom): prescribed (dashed) and planned.

    Parameters
    ----------
    plan : ffcontrol.planner.ContinuumPlan

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (pos, rot) = new_axes(2)
    for ax, cols, unit in ((pos, range(3), "m"), (rot, range(3, 6), "rad")):
        for k, colour in zip(cols, _FRAME_COLOURS):
            name = plan.field_names[k]
            ax.plot(plan.t, plan.x[:, -1, k], color=colour, lw=1.6, label=f"{name} (plan)")
            ax.plot(plan.t, plan.gamma[:, k], color="k", lw=0.9, ls="--")
        ax.set_ylabel(f"[{unit}]")
        ax.legend(loc="upper right", fontsize=8, ncol=3)
    rot.set_xlabel("t [s]")
    pos.set_title(title(plan, "tip s = L: position and rotation vector (dashed: prescribed)"))
    return fig


def snapshots_figure(plan, count=9, frames=5):
    """The centre line at ``count`` times, coloured by time, with cross-section frames at ``frames`` nodes.

    Parameters
    ----------
    plan : ffcontrol.planner.ContinuumPlan
    count : int, optional
        Configurations drawn.
    frames : int, optional
        Nodes per configuration whose directors d2 (green) and d3 (blue) are drawn.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib import cm, colormaps
    from matplotlib.colors import Normalize

    from flexible.models.beam3d import rotation_matrix

    fig = new_figure((7.0, 6.0))
    ax = fig.add_subplot(projection="3d")
    idx = snapshot_indices(len(plan.t), count)
    cmap = colormaps[TIME_CMAP]
    norm = Normalize(plan.t[0], plan.t[-1])
    x = plan.x[..., :3]
    scale = 0.12 * float(plan.s[-1])
    nodes = np.unique(np.linspace(0, x.shape[1] - 1, frames).round().astype(int))
    for j in idx:
        c = cmap(norm(plan.t[j]))
        ax.plot(*x[j].T, color=c, lw=1.8)
        R = rotation_matrix(plan.x[j, nodes, 3:])
        for a in (1, 2):
            d = R[:, :, a] * scale
            for p, q in zip(x[j, nodes], d):
                ax.plot(*np.stack([p, p + q]).T, color=_FRAME_COLOURS[a], lw=0.8)
    ax.plot(*plan.gamma[:, :3].T, color="k", lw=0.9, ls="--", label="prescribed tip path")
    equal_box_3d(ax, x.reshape(-1, 3), 2)
    ax.legend(loc="upper left", fontsize=8)
    fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.6, pad=0.12, label="t [s]")
    ax.set_title(title(plan, "centre line, cross-sections d2 (green), d3 (blue)"), fontsize=10)
    return fig


def tracking_figure(plan):
    """The forward simulation's tip position error over time, and its orientation error if recorded.

    Parameters
    ----------
    plan : ffcontrol.planner.ContinuumPlan
        A verified plan.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ver = plan.verification
    fig, (ax,) = new_axes(1)
    ax.plot(ver.t, ver.error, color="k", lw=1.4, label="|x(L, t) - gamma(t)| [m]")
    angle = ver.extra.get("orientation_error") if ver.extra else None
    if angle is not None:
        ax.plot(ver.t, angle, color="tab:purple", lw=1.2, label="orientation error [rad]")
    ax.set_xlabel("t [s]")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(title(plan, f"forward check ({ver.settings.get('model', '')})"))
    return fig


def write_beam3d_plots(plan, directory, snapshots=9):
    """Write the PNGs of a spatial beam's plan into ``directory``; returns their paths.

    Parameters
    ----------
    plan : ffcontrol.planner.ContinuumPlan
        A spatial beam's plan.
    directory : str or os.PathLike
        Existing folder the files go into.
    snapshots : int, optional
        Configurations in ``snapshots.png``.

    Returns
    -------
    list of pathlib.Path
    """
    directory = pathlib.Path(directory)
    out = [
        save_figure(actuation_figure(plan), directory / "actuation.png"),
        save_figure(tip_figure(plan), directory / "tip.png"),
        save_figure(snapshots_figure(plan, snapshots), directory / "snapshots.png"),
    ]
    if plan.verification is not None:
        out.append(save_figure(tracking_figure(plan), directory / "tracking_error.png"))
    return out
