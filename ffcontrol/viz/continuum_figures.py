"""Figures of a rope or planar beam plan: actuation, snapshots and stretch.

The figures follow the types used in the thesis (Ströhle 2023, Ch. 4):
actuation components over time (Fig. 4.21/4.28/4.32/4.38), configurations
of the rope in the x-y plane or in space (Fig. 4.29/4.33/4.41) and the
stretch over space-time (Fig. 4.31/4.35).  A planar geometrically exact
beam, a plan whose nodal fields are x, y and the cross-section angle theta
(:func:`has_angle_field`), gets the same three figures: force and torque
over time, the centre line with the cross-section directors, and the axial
stretch γ3.

The plotted actuation ``u`` is the force the actuator applies to the rope,
``u = -n(0, t)``, i.e. the negative of the thesis's ``f``; for a beam also
the applied torque ``m = -m(0, t)``.  Every figure of the actuation states
this convention in its title.

A plan is duck-typed; the attributes read are ``name``, ``scene_name``,
``t``, ``s``, ``x``, ``u``, ``u_names``, ``gamma``, ``stretch`` and, if
present, ``kind`` (``"rope"`` if missing), ``field_names`` (those of the
plan's kind if missing: x, y, theta for a beam), ``u_analytic``,
``motion_window``, ``travel_time`` and ``stats`` (its ``"servo"`` and
``"actuation"`` lists name the enforced and actuated components of a
beam; all of them if missing).

Each figure has a builder returning the :class:`~matplotlib.figure.Figure`
(:func:`actuation_figure`, :func:`snapshots_figure`,
:func:`stretch_figure`); :func:`plot_stretch` writes the stretch figure as
PNG, and :func:`continuum_figures` lists the figures a plan gets.
"""

import numpy as np
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.lines import Line2D

from ffcontrol.viz.continuum_snapshots import draw_snapshots
from ffcontrol.viz.plan_arrays import kind_fields, stats_entry
from ffcontrol.viz.figure_tools import (
    AXES,
    TIME_CMAP,
    component_label,
    finite_range,
    new_figure,
    phases,
    save_figure,
    shade_phases,
    snapshot_indices,
    title,
)

__all__ = [
    "BEAM_ACTUATION",
    "BEAM_FIELDS",
    "actuation_figure",
    "continuum_arrays",
    "continuum_figures",
    "field_names",
    "figure_size",
    "has_angle_field",
    "plot_stretch",
    "snapshots_figure",
    "stretch_figure",
]

#: Nodal fields of a planar beam, in order; the last is the cross-section
#: angle that tells a beam from a rope.
BEAM_FIELDS = ("x", "y", "theta")
#: Actuated components of a planar beam, in order: force x, y and torque.
BEAM_ACTUATION = ("fx", "fy", "m")


_STRETCH_CMAP = "cividis"
# Markers on every node of a 2000-step plan would merge into a thick line
# and hide the analytic curve they are meant to be compared with.
_MAX_MARKERS = 60


# ------------------------------------------------------------------ fields


def field_names(plan):
    """Names of the nodal fields of a rope or beam plan.

    Parameters
    ----------
    plan : object
        Plan, optionally with ``kind`` (``"rope"`` if missing) and
        ``field_names``.

    Returns
    -------
    tuple of str
        ``plan.field_names``; for a plan without them, those of its kind
        (x, y, theta for a beam, the positions x, y, z for a rope).

    Raises
    ------
    ValueError
        If the plan's kind is neither a rope nor a beam.
    """
    kind = getattr(plan, "kind", None) or "rope"
    implied = kind_fields(kind)
    if implied is None:
        raise ValueError(f"plan.kind must be 'rope' or 'beam', got {kind!r}")
    names = getattr(plan, "field_names", None)
    return tuple(implied if names is None else names)


def has_angle_field(plan):
    """Whether a plan is a planar beam: its nodal fields hold an angle.

    Parameters
    ----------
    plan : object
        Rope or beam plan, as for :func:`field_names`.

    Returns
    -------
    bool
        True if the cross-section angle theta is among the plan's nodal
        fields (x, y, theta); False for a rope, whose fields are positions.

    Raises
    ------
    ValueError
        If the plan's kind is neither a rope nor a beam.
    """
    return BEAM_FIELDS[-1] in field_names(plan)


def figure_size(kind, dim, body="rope"):
    """Size of a figure of a rope or beam in inches.

    Parameters
    ----------
    kind : {"actuation", "snapshots", "stretch"}
        Which figure.
    dim : int
        Spatial dimension d of the plan (1, 2 or 3); 2 for a planar beam.
    body : {"rope", "beam"}, optional
        Kind of the plan (``plan.kind``).  A beam has three actuation
        panels (force x, y and torque).

    Returns
    -------
    tuple of float
        (width, height) in inches; times
        :data:`~ffcontrol.viz.figure_tools.DPI` gives the pixel size of the
        written PNG.

    Raises
    ------
    ValueError
        If `kind`, `dim` or `body` is unknown, or a beam is not planar.
    """
    if dim not in (1, 2, 3):
        raise ValueError(f"dimension must be 1, 2 or 3, got {dim!r}")
    implied = kind_fields(body)
    if implied is None:
        raise ValueError(f"unknown plan kind {body!r}")
    angle = BEAM_FIELDS[-1] in implied
    if angle and dim != 2:
        raise ValueError(f"a {body} plan is planar (d = 2), got {dim!r}")
    return _size(kind, dim, angle)


def _size(kind, dim, angle):
    """Size of figure `kind` [in]; `angle` for a beam (see :func:`figure_size`)."""
    if kind == "actuation":
        # One panel per component; a fixed height per panel keeps the
        # tick labels of stacked panels from colliding.
        panels = len(BEAM_ACTUATION) if angle else dim
        return (8.0, 1.0 + 2.0 * panels)
    if kind == "snapshots":
        return {1: (11.0, 4.5), 2: (7.5, 6.5), 3: (8.0, 7.0)}[dim]
    if kind == "stretch":
        return (12.0, 5.5)
    raise ValueError(f"unknown figure kind {kind!r}")


def continuum_arrays(plan):
    """Read and check the array attributes of a rope or beam plan.

    Parameters
    ----------
    plan : object
        Plan as described in the module docstring.

    Returns
    -------
    dict
        ``t``, ``s``, ``x``, ``u``, ``gamma``, ``stretch`` as float arrays
        with ``x`` of shape (nt+1, ns+1, d) and the others at least 2-D
        where a component axis is expected, plus ``dim`` and ``angle``
        (whether the plan is a beam, :func:`has_angle_field`).  For a
        beam, ``x`` is the centre line (d = 2), ``theta`` (nt+1, ns+1) the
        cross-section angle, ``u`` and ``gamma`` keep all three components
        (fx, fy, m and x, y, theta), and ``servo`` and ``actuated`` name
        the enforced and actuated components.

    Raises
    ------
    ValueError
        If the plan is neither a rope nor a beam, or the shapes of its
        arrays do not fit together.
    """
    angle = has_angle_field(plan)
    t = np.asarray(plan.t, dtype=float).ravel()
    s = np.asarray(plan.s, dtype=float).ravel()
    x = np.asarray(plan.x, dtype=float)
    nt1, ns1 = t.size, s.size
    if x.ndim == 2:
        x = x[:, :, None]
    if x.ndim != 3 or x.shape[:2] != (nt1, ns1):
        raise ValueError(f"plan.x must have shape ({nt1}, {ns1}, d), got {np.shape(plan.x)}")
    fields = x.shape[2]
    if angle and fields != len(BEAM_FIELDS):
        raise ValueError(f"plan.x of a beam must hold (x, y, theta), got {fields} components")
    if fields not in (1, 2, 3):
        raise ValueError(f"plan.x has {fields} components, expected 1, 2 or 3")

    def per_time(value, label):
        arr = np.asarray(value, dtype=float)
        if arr.ndim == 1:
            arr = arr[:, None]
        if arr.shape != (nt1, fields):
            raise ValueError(f"plan.{label} must have shape ({nt1}, {fields}), got {np.shape(value)}")
        return arr

    stretch = np.asarray(plan.stretch, dtype=float)
    if stretch.shape != (nt1, ns1 - 1):
        raise ValueError(f"plan.stretch must have shape ({nt1}, {ns1 - 1}), got {stretch.shape}")
    out = {
        "t": t,
        "s": s,
        "x": x,
        "dim": fields,
        "angle": angle,
        "u": per_time(plan.u, "u"),
        "gamma": per_time(plan.gamma, "gamma"),
        "stretch": stretch,
    }
    if angle:
        out.update(
            x=x[..., :2],
            theta=x[..., 2],
            dim=2,
            servo=stats_entry(plan, "servo", BEAM_FIELDS),
            actuated=stats_entry(plan, "actuation", BEAM_ACTUATION),
        )
    return out


# --------------------------------------------------------------- actuation


def _axis_label(angle, k):
    """Label of the value axis of actuation component ``k``; `angle` for a beam."""
    if angle and BEAM_ACTUATION[k] == "m":
        return "applied torque $m$ [N m]"
    return f"applied force $u_{AXES[k]}$ [N]"


def actuation_figure(plan):
    """Figure of the applied actuation components over time.

    One panel per component on a shared time axis: the force components
    of a rope, or force u_x, u_y and torque m of a planar beam (components
    the beam's actuator does not drive are zero and marked "not actuated"
    in the legend).  If the plan carries an analytic actuation (the linear
    bar, thesis (2.22)) it is drawn as a solid line with the numerical
    values as markers, as in thesis Fig. 4.21, and the maximum relative
    error of each component is given in its legend.  Pre- and
    post-actuation phases (thesis Rem. 4.9) of one wave travel time
    before and after the motion window are shaded.

    Parameters
    ----------
    plan : object
        Plan with ``t``, ``u``, ``u_names``, ``name``, ``scene_name`` and
        optionally ``kind``, ``field_names``, ``u_analytic``,
        ``motion_window``, ``travel_time`` and ``stats``.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the plan is neither a rope nor a beam, or the shapes of its
        arrays do not fit together.

    Notes
    -----
    The relative error of a component is ``max|u - u_a| / max|u_a|``
    over all components of ``u_a``, so a component whose analytic value is
    nearly zero is not reported as a huge relative error.
    """
    data = continuum_arrays(plan)
    t, u, dim, angle = data["t"], data["u"], data["dim"], data["angle"]
    analytic = getattr(plan, "u_analytic", None)
    if analytic is not None:
        analytic = np.asarray(analytic, dtype=float).reshape(u.shape)
        scale = float(np.nanmax(np.abs(analytic))) if analytic.size else 0.0
    actuated = data.get("actuated")
    intervals = phases(plan, t)
    fig = new_figure(_size("actuation", dim, angle))
    axes = fig.subplots(u.shape[1], 1, sharex=True, squeeze=False)[:, 0]
    errors = []
    for k, ax in enumerate(axes):
        shade_phases(ax, intervals, k == 0)
        name = component_label(plan, k)
        if actuated is not None and BEAM_ACTUATION[k] not in actuated:
            name += " (not actuated)"
        if analytic is None:
            ax.plot(t, u[:, k], color="tab:blue", lw=1.4, label=name)
        else:
            err = float(np.nanmax(np.abs(u[:, k] - analytic[:, k]))) / scale if scale > 0 else float("nan")
            errors.append(err)
            ax.plot(t, analytic[:, k], color="black", lw=1.2, label="analytic (2.22)")
            ax.plot(
                t,
                u[:, k],
                ls="none",
                marker="o",
                ms=3.5,
                mfc="none",
                color="tab:red",
                markevery=max(1, t.size // _MAX_MARKERS),
                label=f"{name}, max rel. err. {err:.2e}",
            )
        ax.axhline(0.0, color="0.6", lw=0.6, zorder=0)
        ax.set_ylabel(_axis_label(angle, k))
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small", framealpha=0.85)
    axes[-1].set_xlabel("time t [s]")
    axes[-1].set_xlim(t[0], t[-1])
    what = "applied actuation u = −n(0,t)"
    if angle:
        what += ", m = −m(0,t)"
    heading = title(plan, what)
    if errors and np.all(np.isfinite(errors)):
        heading += f"\nmax rel. error vs analytic: {max(errors):.2e}"
    fig.suptitle(heading)
    return fig


# --------------------------------------------------------------- snapshots


def snapshots_figure(plan, count=9):
    """Figure of configurations at equally spaced time nodes.

    The configurations are coloured by time (with a colorbar), the ends
    are marked (square: actuator at s = 0, circle: end s = L) and the
    prescribed path of the end is drawn dashed.  For d = 2 the x-y plane
    is shown at equal aspect, for d = 3 a 3-D view with equally scaled
    axes, the axis along which the rope hangs drawn upright.  For d = 1
    the position x(s) is plotted over s, next to the elastic deformation
    (position relative to the actuator end minus its initial value), with
    the prescribed end position as diamonds at s = L.

    A planar beam is drawn in the x-y plane as its centre line with short
    segments along the cross-section director d1 = (−sin θ, cos θ),
    centred on the axis, at every node (every k-th node of a fine mesh,
    both ends always).  If the orientation of the end is prescribed,
    arrows along d3 = (cos θ_γ, sin θ_γ), coloured by their time, show
    where the beam is to point at s = L at a few times spread evenly
    along the prescribed motion.  Only enforced components
    (``stats.servo``) of the prescribed motion are drawn.

    Parameters
    ----------
    plan : object
        Plan with ``t``, ``s``, ``x``, ``gamma``, ``name``, ``scene_name``
        and optionally ``kind``, ``field_names`` and ``stats``.
    count : int, optional
        Number of configurations; the first and last time node are always
        included, and fewer are drawn if the plan has fewer time nodes.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the plan is neither a rope nor a beam, or the shapes of its
        arrays do not fit together.
    """
    data = continuum_arrays(plan)
    t, dim = data["t"], data["dim"]
    idx = snapshot_indices(t.size, count)
    cmap = colormaps[TIME_CMAP]
    norm = Normalize(*finite_range(t))
    fig = new_figure(_size("snapshots", dim, data["angle"]))
    axes = draw_snapshots(fig, data, idx, cmap, norm)
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=axes, label="time t [s]", shrink=0.75 if dim == 3 else 1.0)
    fig.suptitle(title(plan, f"{idx.size} configurations"))
    if data["angle"]:
        # The equal aspect moves the data limits at draw time, after the
        # layout pass; a first draw fixes the tick labels the layout must
        # make room for, or wider labels are clipped at the figure edge.
        fig.draw_without_rendering()
    return fig


# ----------------------------------------------------------------- stretch


def _edges(nodes):
    """Cell edges around nodes, clipped to the first and last node."""
    mid = 0.5 * (nodes[:-1] + nodes[1:])
    return np.concatenate([[nodes[0]], mid, [nodes[-1]]])


def stretch_figure(plan):
    """Figure of the element stretch over space and time.

    Left, a colour map of the stretch v = |dx/ds| of a rope, or the axial
    stretch γ3 = ∂x/∂s · d3 of a beam, over arc length and time; right,
    its change from the initial configuration, since the static stretch
    under gravity often dwarfs the part caused by the maneuver.  A cell
    spans one element in s and reaches halfway to the neighbouring time
    nodes in t.  For a rope with d >= 2 (a string, which cannot carry
    compression) the contour v = 1, the slack limit, is drawn where it
    occurs; a beam carries compression, and only its limit γ3 = 0 (an
    element turned inside out) is drawn if it is reached.  The
    start and end of the motion window are marked.

    Parameters
    ----------
    plan : object
        Plan with ``t``, ``s``, ``x``, ``stretch``, ``name``,
        ``scene_name`` and optionally ``kind``, ``field_names`` and
        ``motion_window``.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the plan is neither a rope nor a beam, or the shapes of its
        arrays do not fit together.
    """
    data = continuum_arrays(plan)
    t, s, v, dim = data["t"], data["s"], data["stretch"], data["dim"]
    angle = data["angle"]
    if angle:
        sym, name, limit = "γ$_3$", "axial stretch γ$_3$", 0.0
        change_label = "change of axial stretch Δγ$_3$ [-]"
        limit_label = "γ$_3$ = 0 (limit γ$_3$ > 0)"
        heading = "axial stretch γ$_3$ = ∂x/∂s · d$_3$"
    else:
        sym, name, limit = "v", "stretch v", 1.0
        change_label = "change of stretch Δv [-]"
        limit_label = "v = 1 (slack limit)"
        heading = "stretch v = |∂x/∂s|"
    fig = new_figure(_size("stretch", dim, angle))
    ax, ax_dv = fig.subplots(1, 2, sharey=True)
    t_edges = _edges(t) if t.size > 1 else np.array([t[0], t[0] + 1.0])
    values = np.ma.masked_invalid(v)
    vmin, vmax = finite_range(v)
    # pcolorfast draws a rectilinear grid as one image, several times
    # faster than a QuadMesh of 2000 x 200 cells.
    mesh = ax.pcolorfast(s, t_edges, values, cmap=_STRETCH_CMAP, vmin=vmin, vmax=vmax)
    fig.colorbar(mesh, ax=ax, label=f"{name} [-]")
    change = values - values[0]
    # Symmetric limits so that white means "as at the start".
    finite = np.abs(change.compressed())
    lim = float(finite.max()) if finite.size else 0.0
    lim = lim if lim > 0 else 1e-12
    mesh = ax_dv.pcolorfast(s, t_edges, change, cmap="RdBu_r", vmin=-lim, vmax=lim)
    fig.colorbar(mesh, ax=ax_dv, label=change_label)
    handles = []
    # A bar (d = 1) may be compressed, so v = 1 is no limit for it.
    bounded = angle or dim >= 2
    if bounded and vmin < limit < vmax and t.size > 1 and s.size > 2:
        s_mid = 0.5 * (s[:-1] + s[1:])
        ax.contour(s_mid, t, values, levels=[limit], colors="tab:red", linewidths=1.2)
        handles.append(Line2D([], [], color="tab:red", lw=1.2, label=limit_label))
    window = getattr(plan, "motion_window", None)
    if window is not None:
        for tw in window:
            if t[0] <= tw <= t[-1]:
                ax.axhline(tw, color="white", ls="--", lw=0.9)
                ax_dv.axhline(tw, color="0.3", ls="--", lw=0.9)
        handles.append(Line2D([], [], color="white", ls="--", lw=0.9, label="motion window"))
    if handles:
        leg = ax.legend(handles=handles, loc="upper right", fontsize="small", framealpha=0.6)
        # Grey behind the white dashes, which vanish on a white frame.
        leg.get_frame().set_facecolor("0.5")
    ax.set(
        xlabel="arc length s [m]", ylabel="time t [s]", xlim=(s[0], s[-1]), ylim=(t_edges[0], t_edges[-1]), title=name
    )
    ax_dv.set(xlabel="arc length s [m]", xlim=(s[0], s[-1]), title=f"{sym}(s,t) − {sym}(s,t$_{{start}}$)")
    fig.suptitle(title(plan, heading))
    return fig


def plot_stretch(plan, path):
    """Write the figure of :func:`stretch_figure` as PNG.

    Parameters
    ----------
    plan : object
        Plan as for :func:`stretch_figure`.
    path : str or os.PathLike
        PNG file to write.

    Returns
    -------
    pathlib.Path
        The written file.

    Raises
    ------
    ValueError
        If the plan is neither a rope nor a beam, or the shapes of its
        arrays do not fit together.
    """
    return save_figure(stretch_figure(plan), path)


# -------------------------------------------------------------------- all


def continuum_figures(plan, snapshots):
    """Name and builder of every figure of a rope or beam, in the order written.

    Parameters
    ----------
    plan : object
        Plan as described in the module docstring.
    snapshots : int
        Number of configurations in the snapshot figure.

    Returns
    -------
    list of (str, callable)
        File stem (``actuation``, ``snapshots``, ``stretch``) and a
        function of no arguments returning the figure.
    """
    return [
        ("actuation", lambda: actuation_figure(plan)),
        ("snapshots", lambda: snapshots_figure(plan, snapshots)),
        ("stretch", lambda: stretch_figure(plan)),
    ]


# the family's interface (see :func:`ffcontrol.viz.plots.figure_builders`)
figures, actuation, snapshots, size = continuum_figures, actuation_figure, snapshots_figure, figure_size
