"""What every family of plan figures shares.

Figures are built with :class:`matplotlib.figure.Figure` on an Agg canvas
(:func:`new_figure`, :func:`new_axes`), so nothing touches the global state
of ``pyplot``; they work on headless machines and in threads that plot
concurrently.  Besides the canvas and the PNG writer, this module holds the
pieces more than one family draws with: data ranges that never collapse to
zero width, the choice of the time nodes drawn as configurations, titles
and component labels, the shading of the pre- and post-actuation phases
(thesis Rem. 4.9), and the equally scaled, upright 3-D view of ropes.
"""

import pathlib

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

__all__ = [
    "AXES",
    "DPI",
    "TIME_CMAP",
    "component_label",
    "draw_ropes_3d",
    "end_marker_legend",
    "equal_box_3d",
    "finite_range",
    "new_axes",
    "new_figure",
    "phases",
    "progress_indices",
    "save_figure",
    "shade_phases",
    "snapshot_indices",
    "title",
    "upright_axis",
    "zero_line",
]

#: Resolution of every written PNG [dots per inch].
DPI = 120

#: Names of the spatial axes, in the order of the components.
AXES = "xyz"

#: Colour map of the time in every figure of configurations.
TIME_CMAP = "viridis"


# ------------------------------------------------------------------ canvas


def new_figure(size):
    """A constrained-layout figure on an Agg canvas.

    Parameters
    ----------
    size : tuple of float
        (width, height) in inches; times :data:`DPI` gives the pixel size
        of the written PNG.

    Returns
    -------
    matplotlib.figure.Figure
        The empty figure.
    """
    fig = Figure(figsize=size, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def new_axes(rows, cols=1, size=(8.0, 3.0)):
    """A constrained-layout figure of ``rows x cols`` axes.

    Parameters
    ----------
    rows, cols : int, optional
        Number of rows and columns of axes.
    size : tuple of float, optional
        Width of the figure and height of one row [in].

    Returns
    -------
    fig : matplotlib.figure.Figure
        The figure, on an Agg canvas.
    axes : list of matplotlib.axes.Axes
        The axes, row by row.
    """
    fig = Figure(figsize=(size[0], size[1] * rows), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, [fig.add_subplot(rows, cols, k + 1) for k in range(rows * cols)]


def save_figure(fig, path):
    """Write a figure as PNG and free its artists.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Figure to write; it is cleared afterwards, also if writing fails.
    path : str or os.PathLike
        PNG file to write.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    path = pathlib.Path(path)
    try:
        fig.savefig(path, dpi=DPI)
    finally:
        # Figures outside pyplot are freed by garbage collection, but a
        # large plan keeps big artists alive until then; drop them now.
        fig.clear()
    return path


# ------------------------------------------------------------ data helpers


def finite_range(values):
    """Data range of finite values, widened where it is degenerate.

    A constant field (a rope at rest, or a rigid translation along one
    axis) would otherwise give a zero-width colour scale or axis box.

    Parameters
    ----------
    values : ndarray
        Values of any shape; non-finite ones are ignored.

    Returns
    -------
    tuple of float
        (low, high), (0, 1) if no value is finite.
    """
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return 0.0, 1.0
    lo, hi = float(finite.min()), float(finite.max())
    if hi - lo <= 1e-12 * max(1.0, abs(lo), abs(hi)):
        pad = 1e-3 * max(1.0, abs(lo))
        lo, hi = lo - pad, hi + pad
    return lo, hi


def snapshot_indices(nt1, count):
    """Equally spaced time nodes, the first and last included.

    Parameters
    ----------
    nt1 : int
        Number of time nodes.
    count : int
        Number of indices wanted; fewer if there are fewer time nodes.

    Returns
    -------
    ndarray of int
        Increasing time indices.
    """
    count = max(1, min(int(count), nt1))
    return np.unique(np.rint(np.linspace(0, nt1 - 1, count)).astype(int))


def progress_indices(step, count, tol=1e-9):
    """Time nodes at equal steps of progress along a motion.

    Parameters
    ----------
    step : ndarray (nt,)
        Progress made between consecutive time nodes (non-negative).
    count : int
        Largest number of indices.
    tol : float, optional
        Fraction of a level below it at which the level counts as met, so
        the last index is not postponed by creep after the motion.

    Returns
    -------
    ndarray of int
        At most `count` increasing time indices, the first node included
        and the last where the motion ends; a single one if nothing moves.
    """
    progress = np.concatenate([[0.0], np.cumsum(np.nan_to_num(step))])
    if progress[-1] <= 0.0:
        return np.array([0])
    levels = np.linspace(0.0, progress[-1], max(1, int(count)))
    # A level is met at the first node reaching it, so the last index
    # sits where the motion arrives, not at the end of the horizon; a hair
    # below the level, so rounding noise in the resting pose after the
    # motion cannot postpone it.
    idx = np.searchsorted(progress, levels * (1.0 - tol), side="left")
    return np.unique(np.minimum(idx, progress.size - 1))


# ------------------------------------------------------------------ labels


def title(plan, what):
    """Title of a figure: the scene, what is shown and the plan's name.

    Parameters
    ----------
    plan : object
        Plan with ``scene_name`` and ``name``.
    what : str
        What the figure shows.

    Returns
    -------
    str
        The title.
    """
    return f"{plan.scene_name}: {what} ({plan.name})"


def component_label(plan, k):
    """Name of actuation component `k` of a plan.

    Parameters
    ----------
    plan : object
        Plan, optionally with ``u_names``.
    k : int
        Index of the component.

    Returns
    -------
    str
        ``plan.u_names[k]``, or ``u[k]`` if the plan names fewer.
    """
    names = list(getattr(plan, "u_names", None) or [])
    return names[k] if k < len(names) else f"u[{k}]"


# ------------------------------------------------------------------ phases


def phases(plan, t):
    """Pre- and post-actuation intervals clipped to the time grid.

    Parameters
    ----------
    plan : object
        Plan, optionally with ``motion_window`` (start, end) and
        ``travel_time`` [s].
    t : ndarray
        Time nodes of the figure.

    Returns
    -------
    list of (float, float, str)
        Intervals with their label; empty if the plan has no motion window
        or travel time, or the phases lie outside the computed horizon.
    """
    window = getattr(plan, "motion_window", None)
    travel = getattr(plan, "travel_time", None)
    if window is None or travel is None or not np.isfinite(travel):
        return []
    t0, tf = (float(v) for v in window)
    lo, hi = float(np.nanmin(t)), float(np.nanmax(t))
    out = []
    for a, b, label in ((t0 - travel, t0, "pre-actuation"), (tf, tf + travel, "post-actuation")):
        a, b = max(a, lo), min(b, hi)
        if b > a:
            out.append((a, b, label))
    return out


def shade_phases(ax, intervals, legend):
    """Shade pre- and post-actuation intervals.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes with time on the horizontal axis.
    intervals : list of (float, float, str)
        Output of :func:`phases`.
    legend : bool
        Whether the shadings get legend labels (once per figure).
    """
    for a, b, label in intervals:
        colour = "tab:orange" if label.startswith("pre") else "tab:green"
        ax.axvspan(a, b, color=colour, alpha=0.12, lw=0, label=label if legend else None)


def zero_line(ax, values):
    """Draw the zero line if it lies within the range of `values`.

    The vertical force of a hanging rope stays far from zero; a zero line
    there would stretch the axis and flatten the curve to a line.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes to draw into.
    values : ndarray
        The values drawn in the axes.
    """
    lo, hi = finite_range(values)
    if lo <= 0.0 <= hi:
        ax.axhline(0.0, color="0.6", lw=0.6, zorder=0)


# ---------------------------------------------------------- configurations


def end_marker_legend():
    """Legend entries of the markers at the two ends of a rope or beam.

    Returns
    -------
    list of matplotlib.lines.Line2D
        Square at the actuator s = 0, circle at the end s = L.
    """
    return [
        Line2D([], [], ls="none", marker="s", color="0.4", mec="k", label="s = 0 (actuator)"),
        Line2D([], [], ls="none", marker="o", color="0.4", mec="k", label="s = L (end)"),
    ]


def draw_ropes_3d(ax, x, t, idx, cmap, norm, path_label):
    """Draw a rope's configurations in a 3-D axes, coloured by time.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
        Axes to draw into.
    x : ndarray (nt+1, ns+1, 3)
        Nodal positions of the rope.
    t : ndarray (nt+1,)
        Time nodes.
    idx : ndarray of int
        Time indices of the drawn configurations.
    cmap : matplotlib.colors.Colormap
        Colour map of the time.
    norm : matplotlib.colors.Normalize
        Normalisation of the time to the colour map.
    path_label : str or None
        Legend label of the dotted path of the actuator end s = 0; ``None``
        leaves it out of the legend, so several ropes share one entry.
    """
    ax.plot(x[:, 0, 0], x[:, 0, 1], x[:, 0, 2], ":", color="0.45", lw=1.2, label=path_label)
    for k in idx:
        c = cmap(norm(t[k]))
        ax.plot(x[k, :, 0], x[k, :, 1], x[k, :, 2], color=c, lw=1.5)
        ax.scatter(*x[k, 0], marker="s", color=c, edgecolors="k", s=20, depthshade=False)
        ax.scatter(*x[k, -1], marker="o", color=c, edgecolors="k", s=20, depthshade=False)


def upright_axis(ax, hang):
    """Turn a 3-D view so that the hanging direction of ropes is upright.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
        Axes to turn.
    hang : ndarray (..., 3)
        Vectors from the lower to the upper end of the drawn ropes.

    Returns
    -------
    int
        Index of the upright axis (2, z, if `hang` gives no direction).
    """
    # Whichever axis the scene's gravity points along.  Called before the
    # box aspect is set, which mplot3d stores relative to the current
    # vertical axis.
    hang = np.nanmean(np.reshape(hang, (-1, 3)), axis=0)
    if not (np.all(np.isfinite(hang)) and np.any(hang != 0)):
        return 2
    vertical = int(np.argmax(np.abs(hang)))
    ax.view_init(vertical_axis=AXES[vertical])
    return vertical


def equal_box_3d(ax, pts, vertical):
    """Scale a 3-D axes equally on all axes around points and label it.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
        Axes to scale.
    pts : ndarray (n, 3)
        Points that must lie in the box; non-finite rows are ignored.
    vertical : int
        Index of the upright axis (see :func:`upright_axis`).
    """
    # A box proportional to the data ranges and limits of exactly those
    # ranges.  Ranges get a floor so a rope moving in a plane does not
    # collapse the box to zero thickness.
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if pts.size:
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        span = hi - lo
        floor = max(0.15 * float(span.max()), 1e-6)
        span = np.maximum(span, floor) * 1.05
        mid = 0.5 * (lo + hi)
        ax.set_xlim(mid[0] - span[0] / 2, mid[0] + span[0] / 2)
        ax.set_ylim(mid[1] - span[1] / 2, mid[1] + span[1] / 2)
        ax.set_zlim(mid[2] - span[2] / 2, mid[2] + span[2] / 2)
        # Zoomed out a little: constrained layout ignores the 3-D axis
        # labels, which would otherwise be clipped at the figure edge.
        ax.set_box_aspect(tuple(span / span.max()), zoom=0.9)
        # The default tick count crowds the labels of a short box edge.
        for axis, rel in zip((ax.xaxis, ax.yaxis, ax.zaxis), span / span.max()):
            axis.set_major_locator(MaxNLocator(nbins=max(3, round(7 * rel)), steps=[1, 2, 2.5, 5, 10]))
    # With the default pad the label of the upright axis runs into its
    # tick labels.
    for k, setter in enumerate((ax.set_xlabel, ax.set_ylabel, ax.set_zlabel)):
        setter(f"{AXES[k]} [m]", labelpad=12 if k == vertical else 6)
    # ... and its tick marks cover the minus signs of its tick labels.
    ax.tick_params(axis=AXES[vertical], pad=6)
