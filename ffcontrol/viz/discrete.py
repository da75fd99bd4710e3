"""Plots of a crane or carriage plan (:mod:`ffcontrol.discrete`).

* ``actuation.png``: the exact actuation (flat or normal-form inverse) and
  the sequential BDF2 routes over time;
* ``coordinates.png``: the coordinates of the plan;
* ``crane_snapshots.png`` (crane): rail, trolley, rope and load at several times;
* ``tracking_error.png`` (verified plans): forward simulation against the path.
"""

from __future__ import annotations

import pathlib

import numpy as np

from ffcontrol.viz.figure_tools import new_axes, save_figure

_LABELS = {
    "crane.F": "force on the trolley F [N]",
    "crane.M": "torque on the pulley M [N m]",
    "carriage.F": "force on the carriage F [N]",
}
_ROUTES = {
    "bdf2_minimal_extension": "BDF2, minimal extension (index 3)",
    "bdf2_index5": "BDF2 on (3.64) (index 5)",
    "bdf2": "BDF2 on the DAE",
    "cg_index5": "continuous Galerkin on (3.64) (index 5)",
    "cg": "continuous Galerkin in time",
    "dg_minimal_extension": "discontinuous Galerkin, minimal extension",
    "dg": "discontinuous Galerkin in time",
    "exact": "exact inverse (AD)",
}


def actuation_figure(plan, exact, realisation):
    """The exact actuation (by the inverse named ``exact``) against the sequential routes'.

    Parameters
    ----------
    plan : ffcontrol.discrete.DiscretePlan
        A crane or carriage plan.
    exact : str
        Name of the exact inverse, for the legend.
    realisation : str
        Class of the servo constraint's realisation (Tab. 3.1), for the title.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per actuation component.
    """
    fig, axes = new_axes(len(plan.u_names))
    for k, (ax, name) in enumerate(zip(axes, plan.u_names)):
        ax.plot(plan.t, plan.u[:, k], lw=2.0, color="k", label=exact)
        for route, u in plan.u_sequential.items():
            ax.plot(plan.t, u[:, k], lw=1.0, ls="--", label=_ROUTES.get(route, route))
        ax.set_ylabel(_LABELS.get(name, name))
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{plan.scene_name}: {realisation} realisation, index {plan.stats.index}")
    return fig


def coordinates_figure(plan):
    """The plan's coordinates ``q`` over time, in one panel.

    Parameters
    ----------
    plan : ffcontrol.discrete.DiscretePlan
        A crane or carriage plan.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_axes(1, size=(8.0, 3.5))
    ax = axes[0]
    for k, name in enumerate(plan.q_names):
        ax.plot(plan.t, plan.q[:, k], label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("coordinate [m, rad]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


def crane_snapshots_figure(plan, count=7):
    """Rail, trolley, rope and load at instants spread over the motion, and the load's path.

    Parameters
    ----------
    plan : ffcontrol.discrete.DiscretePlan
        A crane plan (``q = (s, l, phi, x, y)``).
    count : int, optional
        Number of snapshots, evenly spaced over the motion window.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_axes(1, size=(8.0, 4.5))
    ax = axes[0]
    s, x, y = plan.q[:, 0], plan.q[:, 3], plan.q[:, 4]
    ax.axhline(0.0, color="0.4", lw=2)
    ax.plot(x, y, color="C0", lw=1, label="load path")
    t0, tf = plan.trajectory.t0, plan.trajectory.tf
    t0 = plan.t[0] if t0 is None else max(t0, plan.t[0])
    tf = plan.t[-1] if tf is None else min(tf, plan.t[-1])
    picks = np.searchsorted(plan.t, np.linspace(t0, tf, count)).clip(0, len(plan.t) - 1)
    for j, i in enumerate(picks):
        c = (0.75 * j / max(count - 1, 1),) * 3
        ax.plot([s[i], x[i]], [0.0, y[i]], color=c, lw=1)
        ax.plot(s[i], 0.0, "s", color=c, ms=8)
        ax.plot(x[i], y[i], "o", color=c, ms=6)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("trolley, rope and load during the motion (dark: early, light: late)")
    ax.legend(loc="best", fontsize=8)
    return fig


def tracking_figure(plan):
    """The tracking error of the forward check over time.

    Parameters
    ----------
    plan : ffcontrol.discrete.DiscretePlan
        A verified plan (its ``verification`` is set).

    Returns
    -------
    matplotlib.figure.Figure
    """
    ver = plan.verification
    fig, axes = new_axes(1)
    axes[0].plot(ver.t, ver.error)
    axes[0].set_xlabel("t [s]")
    axes[0].set_ylabel("tracking error [m]")
    axes[0].set_title(f"forward check: {ver.settings['model']}")
    axes[0].grid(alpha=0.3)
    return fig


def write_discrete_plots(plan, directory, exact, realisation, extra=()):
    """Write the PNGs of a crane or carriage plan into ``directory``; returns their paths.

    Parameters
    ----------
    plan : ffcontrol.discrete.DiscretePlan
        A crane or carriage plan.
    directory : str or os.PathLike
        Existing folder the files go into.
    exact : str
        Name of the exact inverse the plan's actuation comes from.
    realisation : str
        Class of the servo constraint's realisation (Tab. 3.1), for the title.
    extra : sequence of (str, callable)
        Further figures of the kind: file stem and a function of the plan returning the figure.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    directory = pathlib.Path(directory)
    out = [
        save_figure(actuation_figure(plan, exact, realisation), directory / "actuation.png"),
        save_figure(coordinates_figure(plan), directory / "coordinates.png"),
    ]
    out += [save_figure(build(plan), directory / f"{stem}.png") for stem, build in extra]
    if plan.verification is not None:
        out.append(save_figure(tracking_figure(plan), directory / "tracking_error.png"))
    return out
