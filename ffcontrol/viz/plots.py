"""Figures of a feedforward plan: actuation, snapshots and stretch.

The figures follow the types used in the thesis (Ströhle 2023, Ch. 4):
actuation components over time (Fig. 4.21/4.28/4.32/4.38), configurations
of the rope in the x-y plane or in space (Fig. 4.29/4.33/4.41) and the
stretch over space-time (Fig. 4.31/4.35).  A planar geometrically exact
beam (``plan.kind == "beam"``, nodal fields x, y, theta) gets the same
three figures: force and torque over time, the centre line with the
cross-section directors, and the axial stretch γ3.

A cooperative transport (``plan.kind == "transport"``, a rigid body
carried by four ropes, thesis Sec. 5.1, Ex. 5.3) gets five figures
instead: the forces applied at the four rope tops, the contact forces of
the ropes on the body, the rope tensions at both ends with the least
marked, the internal stress Λ of the body, and the body as a wireframe
box with the four ropes in space.  Every rope keeps its colour across the
figures of a transport.

A rotational arm (``plan.kind == "arm"``, two rigid links and a flexible
beam, thesis Sec. 5.2) gets the motor torques m_A, m_B, m_C over time
(Fig. 5.8), the joint angles and rates, and the whole arm in the x-y
plane at several stages of its motion; its beam, a beam plan of its own,
adds the three beam figures, with file names prefixed ``beam_``.  A motor
torque is the one the motor applies to the distal body, counter-clockwise
positive, as the torque figure's title says.

All figures are built with :class:`matplotlib.figure.Figure` on an Agg
canvas, so nothing touches the global state of ``pyplot`` and the module
works on headless machines and in threads that plot concurrently.

The plotted actuation ``u`` is the force the actuator applies to the rope,
``u = -n(0, t)``, i.e. the negative of the thesis's ``f``; for a beam also
the applied torque ``m = -m(0, t)``.  Every figure of the actuation states
this convention in its title.

A plan is duck-typed; the attributes read are ``name``, ``scene_name``,
``t``, ``s``, ``x``, ``u``, ``u_names``, ``gamma``, ``stretch`` and, if
present, ``kind`` (``"rope"`` if missing), ``u_analytic``,
``motion_window``, ``travel_time`` and ``stats`` (its ``"servo"`` and
``"actuation"`` lists name the enforced and actuated components of a
beam; all of them if missing).

A transport plan is read through ``scene_name``, ``t``, ``pose`` (nt+1,
12: centre x̄ and directors d1, d2, d3), ``contact`` (nt+1, 4, 3),
``stress`` (nt+1, 6: Λ11, Λ22, Λ33, Λ12, Λ13, Λ23), ``body`` (its
``attachments`` and ``box``) and ``ropes``, four spatial rope plans on
the transport's time grid as described above.

An arm plan is read through ``name``, ``scene_name``, ``t``, ``u``
(nt+1, 3: m_A, m_B, m_C), ``u_names``, ``q`` and ``qd`` (nt+1, 3),
``joints`` (nt+1, 3, 2: A, B, C), ``gamma`` (nt+1, 3: the tool pose),
``beam`` (a beam plan as above on the arm's time grid, whose motion window
and travel time mark the torque figures) and ``verification`` (None, or
with ``simulated`` tool positions and their ``error`` [m], drawn into the
arm snapshots).

Each figure has a builder returning the :class:`~matplotlib.figure.Figure`
(:func:`actuation_figure`, :func:`snapshots_figure`,
:func:`stretch_figure`; for a transport also :func:`contact_figure`,
:func:`tensions_figure` and :func:`stress_figure`; for an arm
:func:`torques_figure`, :func:`joint_angles_figure` and
:func:`arm_snapshots_figure`, the first and last also reached through
:func:`actuation_figure` and :func:`snapshots_figure`) and, for the first
three, a ``plot_*`` function writing it as PNG.
"""

import pathlib

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

__all__ = ["DPI", "actuation_figure", "arm_snapshots_figure",
           "contact_figure", "figure_size", "joint_angles_figure",
           "plot_actuation", "plot_snapshots", "plot_stretch",
           "snapshots_figure", "stress_figure", "stretch_figure",
           "tensions_figure", "torques_figure",
           "transport_actuation_figure", "transport_snapshots_figure",
           "write_plots"]

#: Resolution of every written PNG [dots per inch].
DPI = 120

_AXES = "xyz"
_TIME_CMAP = "viridis"
_STRETCH_CMAP = "cividis"
# Markers on every node of a 2000-step plan would merge into a thick line
# and hide the analytic curve they are meant to be compared with.
_MAX_MARKERS = 60

# Planar beam: the three nodal fields and actuated components, in order.
_BEAM_FIELDS = ("x", "y", "theta")
_BEAM_ACTUATION = ("fx", "fy", "m")
# Length of a drawn cross-section director and of a prescribed-orientation
# arrow, relative to the diagonal of the drawn region.
_DIRECTOR_FRACTION = 0.06
_ORIENTATION_FRACTION = 0.12
# More directors per configuration than this turn the snapshots into a
# hatched band; denser meshes get every k-th node.
_MAX_DIRECTORS = 21
# Prescribed-orientation arrows; more would hide the end of the beam.
_MAX_ORIENTATIONS = 5

# Cooperative transport: number of ropes, their line colours (the same in
# every figure, so a rope is recognised across them) and the components
# of the internal stress Λ in the order of ``plan.stress``.
_ROPES = 4
_ROPE_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red")
# Symmetric attachments give ropes (and stress components) equal curves;
# drawn ever thinner, a later curve on top of an earlier one leaves the
# earlier one visible as a border.
_ROPE_WIDTHS = (3.0, 2.1, 1.4, 0.8)
_STRESS = ("11", "22", "33", "12", "13", "23")

# Rotational arm: the joints with the body each motor drives (the distal
# one), what each relative joint angle measures, one colour per joint in
# every figure, and the line width of a drawn rigid link [points].
_ARM_JOINTS = (("A", "link 1"), ("B", "link 2"),
               ("C", "the hub with the beam"))
_ARM_ANGLES = ("link 1 against the x axis", "link 2 against link 1",
               "beam clamp against link 2")
_ARM_COLOURS = ("tab:blue", "tab:orange", "tab:green")
_LINK_WIDTH = 5.0
# Fraction of the arm's whole motion below which it counts as at rest.
_ARM_CREEP = 1e-4


def figure_size(kind, dim, body="rope"):
    """Size of a figure in inches.

    Parameters
    ----------
    kind : {"actuation", "snapshots", "stretch", "contact", "tensions", \
"stress", "torques", "joint_angles"}
        Which figure; "contact", "tensions" and "stress", and no stretch,
        for a transport; "torques", "joint_angles" and "snapshots" for an
        arm.
    dim : int
        Spatial dimension d of the plan (1, 2 or 3); 2 for a planar beam
        and an arm, 3 for a transport.
    body : {"rope", "beam", "transport", "arm"}, optional
        Kind of the plan (``plan.kind``).  A beam has three actuation
        panels (force x, y and torque).

    Returns
    -------
    tuple of float
        (width, height) in inches; times :data:`DPI` gives the pixel size
        of the written PNG.

    Raises
    ------
    ValueError
        If `kind`, `dim` or `body` is unknown, a beam or an arm is not
        planar or a transport not spatial.
    """
    if dim not in (1, 2, 3):
        raise ValueError(f"dimension must be 1, 2 or 3, got {dim!r}")
    if body not in ("rope", "beam", "transport", "arm"):
        raise ValueError(f"unknown plan kind {body!r}")
    if body in ("beam", "arm") and dim != 2:
        raise ValueError(f"a {body} plan is planar (d = 2), got {dim!r}")
    if body == "arm":
        # One panel of torques; angles and rates; the arm with the tool
        # path fills a square about as wide as high, plus the legend
        # below it.
        sizes = {"torques": (8.0, 5.0), "joint_angles": (8.0, 6.5),
                 "snapshots": (7.5, 8.0)}
        if kind not in sizes:
            raise ValueError(f"unknown figure kind {kind!r} for an arm "
                             "plan")
        return sizes[kind]
    if body == "transport":
        if dim != 3:
            raise ValueError(f"a transport plan is spatial (d = 3), got "
                             f"{dim!r}")
        # Three panels for the force components, two for the tensions (top
        # and body end) and the stress (normal and shear); the ropes are
        # long next to the body, so the 3-D view is upright.
        sizes = {"actuation": (8.0, 7.5), "contact": (8.0, 7.5),
                 "tensions": (8.0, 5.5), "stress": (8.0, 5.5),
                 "snapshots": (6.5, 8.5)}
        if kind not in sizes:
            raise ValueError(f"unknown figure kind {kind!r} for a "
                             "transport plan")
        return sizes[kind]
    if kind == "actuation":
        # One panel per component; a fixed height per panel keeps the
        # tick labels of stacked panels from colliding.
        panels = len(_BEAM_ACTUATION) if body == "beam" else dim
        return (8.0, 1.0 + 2.0 * panels)
    if kind == "snapshots":
        return {1: (11.0, 4.5), 2: (7.5, 6.5), 3: (8.0, 7.0)}[dim]
    if kind == "stretch":
        return (12.0, 5.5)
    raise ValueError(f"unknown figure kind {kind!r}")


# ----------------------------------------------------------------- helpers

def _new_figure(kind, dim, body="rope"):
    fig = Figure(figsize=figure_size(kind, dim, body), dpi=DPI,
                 layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def new_axes(rows, cols=1, size=(8.0, 3.0)):
    """A constrained-layout figure of ``rows x cols`` axes, each ``size`` inches (width, height per row)."""
    fig = Figure(figsize=(size[0], size[1] * rows), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, [fig.add_subplot(rows, cols, k + 1) for k in range(rows * cols)]


def save_figure(fig, path):
    """Write ``fig`` as PNG and free its artists; returns the path."""
    path = pathlib.Path(path)
    try:
        fig.savefig(path, dpi=DPI)
    finally:
        # Figures outside pyplot are freed by garbage collection, but a
        # large plan keeps big artists alive until then; drop them now.
        fig.clear()
    return path


def _body(plan):
    """Kind of the plan, ``"rope"`` for plans without a ``kind``."""
    body = getattr(plan, "kind", None) or "rope"
    if body not in ("rope", "beam"):
        raise ValueError(f"plan.kind must be 'rope' or 'beam', got {body!r}")
    return body


def _listed(plan, key, default):
    """Entry ``key`` of ``plan.stats`` as a tuple, ``default`` if absent."""
    stats = getattr(plan, "stats", None)
    value = stats.get(key) if isinstance(stats, dict) else None
    return tuple(default if value is None else value)


def _arrays(plan):
    """Read and check the array attributes of a plan.

    Returns
    -------
    dict
        ``t``, ``s``, ``x``, ``u``, ``gamma``, ``stretch`` as float arrays
        with ``x`` of shape (nt+1, ns+1, d) and the others at least 2-D
        where a component axis is expected, plus ``dim`` and ``body``.
        For a beam, ``x`` is the centre line (d = 2), ``theta`` (nt+1,
        ns+1) the cross-section angle, and ``u`` and ``gamma`` keep all
        three components (fx, fy, m and x, y, theta).
    """
    body = _body(plan)
    t = np.asarray(plan.t, dtype=float).ravel()
    s = np.asarray(plan.s, dtype=float).ravel()
    x = np.asarray(plan.x, dtype=float)
    nt1, ns1 = t.size, s.size
    if x.ndim == 2:
        x = x[:, :, None]
    if x.ndim != 3 or x.shape[:2] != (nt1, ns1):
        raise ValueError(f"plan.x must have shape ({nt1}, {ns1}, d), "
                         f"got {np.shape(plan.x)}")
    fields = x.shape[2]
    if body == "beam" and fields != len(_BEAM_FIELDS):
        raise ValueError(f"plan.x of a beam must hold (x, y, theta), got "
                         f"{fields} components")
    if fields not in (1, 2, 3):
        raise ValueError(f"plan.x has {fields} components, expected 1, 2 "
                         "or 3")

    def per_time(value, label):
        arr = np.asarray(value, dtype=float)
        if arr.ndim == 1:
            arr = arr[:, None]
        if arr.shape != (nt1, fields):
            raise ValueError(f"plan.{label} must have shape ({nt1}, "
                             f"{fields}), got {np.shape(value)}")
        return arr

    stretch = np.asarray(plan.stretch, dtype=float)
    if stretch.shape != (nt1, ns1 - 1):
        raise ValueError(f"plan.stretch must have shape ({nt1}, {ns1 - 1}),"
                         f" got {stretch.shape}")
    out = {"t": t, "s": s, "x": x, "dim": fields, "body": body,
           "u": per_time(plan.u, "u"),
           "gamma": per_time(plan.gamma, "gamma"),
           "stretch": stretch}
    if body == "beam":
        out.update(x=x[..., :2], theta=x[..., 2], dim=2)
    return out


def _phases(plan, t):
    """Pre- and post-actuation intervals clipped to the time grid.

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
    phases = []
    for a, b, label in ((t0 - travel, t0, "pre-actuation"),
                        (tf, tf + travel, "post-actuation")):
        a, b = max(a, lo), min(b, hi)
        if b > a:
            phases.append((a, b, label))
    return phases


def _component_label(plan, k):
    names = list(getattr(plan, "u_names", None) or [])
    return names[k] if k < len(names) else f"u[{k}]"


def _finite_range(values):
    """Data range of finite values, widened where it is degenerate.

    A constant field (a rope at rest, or a rigid translation along one
    axis) would otherwise give a zero-width colour scale or axis box.
    """
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return 0.0, 1.0
    lo, hi = float(finite.min()), float(finite.max())
    if hi - lo <= 1e-12 * max(1.0, abs(lo), abs(hi)):
        pad = 1e-3 * max(1.0, abs(lo))
        lo, hi = lo - pad, hi + pad
    return lo, hi


def _snapshot_indices(nt1, count):
    count = max(1, min(int(count), nt1))
    return np.unique(np.rint(np.linspace(0, nt1 - 1, count)).astype(int))


def _title(plan, what):
    return f"{plan.scene_name}: {what} ({plan.name})"


# --------------------------------------------------------------- actuation

def _axis_label(body, k):
    """Label of the value axis of actuation component ``k``."""
    if body == "beam" and _BEAM_ACTUATION[k] == "m":
        return "applied torque $m$ [N m]"
    return f"applied force $u_{_AXES[k]}$ [N]"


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
        optionally ``kind``, ``u_analytic``, ``motion_window``,
        ``travel_time`` and ``stats``.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.

    Notes
    -----
    The relative error of a component is ``max|u - u_a| / max|u_a|``
    over all components of ``u_a``, so a component whose analytic value is
    nearly zero is not reported as a huge relative error.

    A transport plan (``plan.kind == "transport"``) gets
    :func:`transport_actuation_figure`, an arm plan (``plan.kind ==
    "arm"``) :func:`torques_figure`.
    """
    kind = getattr(plan, "kind", None)
    if kind == "transport":
        return transport_actuation_figure(plan)
    if kind == "arm":
        return torques_figure(plan)
    data = _arrays(plan)
    t, u, dim, body = data["t"], data["u"], data["dim"], data["body"]
    analytic = getattr(plan, "u_analytic", None)
    if analytic is not None:
        analytic = np.asarray(analytic, dtype=float).reshape(u.shape)
        scale = float(np.nanmax(np.abs(analytic))) if analytic.size else 0.0
    actuated = (_listed(plan, "actuation", _BEAM_ACTUATION)
                if body == "beam" else None)
    phases = _phases(plan, t)
    fig = _new_figure("actuation", dim, body)
    axes = fig.subplots(u.shape[1], 1, sharex=True, squeeze=False)[:, 0]
    errors = []
    for k, ax in enumerate(axes):
        for a, b, label in phases:
            colour = "tab:orange" if label.startswith("pre") else "tab:green"
            ax.axvspan(a, b, color=colour, alpha=0.12, lw=0,
                       label=label if k == 0 else None)
        name = _component_label(plan, k)
        if actuated is not None and _BEAM_ACTUATION[k] not in actuated:
            name += " (not actuated)"
        if analytic is None:
            ax.plot(t, u[:, k], color="tab:blue", lw=1.4, label=name)
        else:
            err = (float(np.nanmax(np.abs(u[:, k] - analytic[:, k])))
                   / scale if scale > 0 else float("nan"))
            errors.append(err)
            ax.plot(t, analytic[:, k], color="black", lw=1.2,
                    label="analytic (2.22)")
            ax.plot(t, u[:, k], ls="none", marker="o", ms=3.5, mfc="none",
                    color="tab:red",
                    markevery=max(1, t.size // _MAX_MARKERS),
                    label=f"{name}, max rel. err. {err:.2e}")
        ax.axhline(0.0, color="0.6", lw=0.6, zorder=0)
        ax.set_ylabel(_axis_label(body, k))
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small", framealpha=0.85)
    axes[-1].set_xlabel("time t [s]")
    axes[-1].set_xlim(t[0], t[-1])
    what = "applied actuation u = −n(0,t)"
    if body == "beam":
        what += ", m = −m(0,t)"
    title = _title(plan, what)
    if errors and np.all(np.isfinite(errors)):
        title += f"\nmax rel. error vs analytic: {max(errors):.2e}"
    fig.suptitle(title)
    return fig


def plot_actuation(plan, path):
    """Write the figure of :func:`actuation_figure` as PNG.

    Parameters
    ----------
    plan : object
        Plan as for :func:`actuation_figure`.
    path : str or os.PathLike
        PNG file to write.

    Returns
    -------
    pathlib.Path
        The written file.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    return save_figure(actuation_figure(plan), path)


# --------------------------------------------------------------- snapshots

def _end_marker_legend():
    return [Line2D([], [], ls="none", marker="s", color="0.4", mec="k",
                   label="s = 0 (actuator)"),
            Line2D([], [], ls="none", marker="o", color="0.4", mec="k",
                   label="s = L (end)")]


def _snapshots_1d(fig, plan, data, idx, cmap, norm):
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
        for ax, vals, ref in ((ax_pos, x[k], gamma[k]),
                              (ax_def, deform[k], end_ref[k])):
            ax.plot(s, vals, color=c, lw=1.3)
            ax.plot(s[0], vals[0], ls="none", marker="s", color=c, mec="k",
                    ms=5)
            ax.plot(s[-1], vals[-1], ls="none", marker="o", color=c,
                    mec="k", ms=5)
            ax.plot(s[-1], ref, ls="none", marker="D", mfc="none", mec="k",
                    ms=8)
    handles = _end_marker_legend() + [
        Line2D([], [], ls="none", marker="D", mfc="none", mec="k",
               label="prescribed γ(t)")]
    ax_pos.set(xlabel="arc length s [m]", ylabel="position x [m]",
               title="position x(s,t)")
    ax_def.set(xlabel="arc length s [m]", ylabel="deformation [m]",
               title=("x(s,t) − x(0,t) − "
                      "(x(s,t$_{start}$) − x(0,t$_{start}$))"))
    for ax in (ax_pos, ax_def):
        ax.grid(True, alpha=0.3)
    ax_def.legend(handles=handles, loc="best", fontsize="small")
    return [ax_pos, ax_def]


def _snapshots_2d(fig, plan, data, idx, cmap, norm):
    x, gamma, t = data["x"], data["gamma"], data["t"]
    ax = fig.subplots()
    ax.plot(gamma[:, 0], gamma[:, 1], "k--", lw=1.2,
            label="prescribed path γ")
    ax.plot(x[:, 0, 0], x[:, 0, 1], ":", color="0.45", lw=1.2,
            label="actuator path x(0,t)")
    for k in idx:
        c = cmap(norm(t[k]))
        ax.plot(x[k, :, 0], x[k, :, 1], color=c, lw=1.5)
        ax.plot(x[k, 0, 0], x[k, 0, 1], ls="none", marker="s", color=c,
                mec="k", ms=5)
        ax.plot(x[k, -1, 0], x[k, -1, 1], ls="none", marker="o", color=c,
                mec="k", ms=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(xlabel="x [m]", ylabel="y [m]")
    ax.grid(True, alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + _end_marker_legend(), loc="best",
              fontsize="small", framealpha=0.85)
    return [ax]


def _draw_ropes_3d(ax, x, t, idx, cmap, norm, path_label):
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
    ax.plot(x[:, 0, 0], x[:, 0, 1], x[:, 0, 2], ":", color="0.45", lw=1.2,
            label=path_label)
    for k in idx:
        c = cmap(norm(t[k]))
        ax.plot(x[k, :, 0], x[k, :, 1], x[k, :, 2], color=c, lw=1.5)
        ax.scatter(*x[k, 0], marker="s", color=c, edgecolors="k", s=20,
                   depthshade=False)
        ax.scatter(*x[k, -1], marker="o", color=c, edgecolors="k", s=20,
                   depthshade=False)


def _upright_axis(ax, hang):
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
    ax.view_init(vertical_axis=_AXES[vertical])
    return vertical


def _equal_box_3d(ax, pts, vertical):
    """Scale a 3-D axes equally on all axes around points and label it.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
        Axes to scale.
    pts : ndarray (n, 3)
        Points that must lie in the box; non-finite rows are ignored.
    vertical : int
        Index of the upright axis (see :func:`_upright_axis`).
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
        for axis, rel in zip((ax.xaxis, ax.yaxis, ax.zaxis),
                             span / span.max()):
            axis.set_major_locator(MaxNLocator(nbins=max(3, round(7 * rel)),
                                               steps=[1, 2, 2.5, 5, 10]))
    # With the default pad the label of the upright axis runs into its
    # tick labels.
    for k, setter in enumerate((ax.set_xlabel, ax.set_ylabel,
                                ax.set_zlabel)):
        setter(f"{_AXES[k]} [m]", labelpad=12 if k == vertical else 6)
    # ... and its tick marks cover the minus signs of its tick labels.
    ax.tick_params(axis=_AXES[vertical], pad=6)


def _snapshots_3d(fig, plan, data, idx, cmap, norm):
    x, gamma, t = data["x"], data["gamma"], data["t"]
    ax = fig.add_subplot(projection="3d")
    ax.plot(gamma[:, 0], gamma[:, 1], gamma[:, 2], "k--", lw=1.2,
            label="prescribed path γ")
    _draw_ropes_3d(ax, x, t, idx, cmap, norm, "actuator path x(0,t)")
    vertical = _upright_axis(ax, x[idx, 0] - x[idx, -1])
    _equal_box_3d(ax, np.concatenate([x[idx].reshape(-1, 3), gamma,
                                      x[:, 0]]), vertical)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + _end_marker_legend(), loc="upper left",
              fontsize="small", framealpha=0.85)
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
    step = np.hypot(position_weight * np.hypot(*np.diff(gamma[:, :2],
                                                        axis=0).T),
                    angle_weight * np.diff(gamma[:, 2]))
    return _progress_indices(step, _MAX_ORIENTATIONS)


def _progress_indices(step, count, tol=1e-9):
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


def _snapshots_beam(fig, plan, data, idx, cmap, norm):
    x, theta, gamma, t = data["x"], data["theta"], data["gamma"], data["t"]
    servo = _listed(plan, "servo", _BEAM_FIELDS)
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
        ax.plot(gamma[:, 0], gamma[:, 1], "k--", lw=1.2,
                label="prescribed path γ of s = L")
    ax.plot(x[:, 0, 0], x[:, 0, 1], ":", color="0.45", lw=1.2,
            label="actuator path x(0,t)")
    nodes = _director_nodes(x.shape[1])
    half = 0.5 * _DIRECTOR_FRACTION * size
    segments, colours = [], []
    for k in idx:
        c = cmap(norm(t[k]))
        ax.plot(x[k, :, 0], x[k, :, 1], color=c, lw=1.6)
        ax.plot(x[k, 0, 0], x[k, 0, 1], ls="none", marker="s", color=c,
                mec="k", ms=5, zorder=3)
        ax.plot(x[k, -1, 0], x[k, -1, 1], ls="none", marker="o", color=c,
                mec="k", ms=5, zorder=3)
        # d1 = (-sin θ, cos θ) lies along the cross-section; centred on
        # the axis, so shear shows as directors that are not normal to
        # the centre line.
        d1 = np.stack([-np.sin(theta[k, nodes]), np.cos(theta[k, nodes])],
                      axis=-1)
        centre = x[k, nodes]
        segments.append(np.stack([centre - half * d1, centre + half * d1],
                                 axis=1))
        colours += [c] * nodes.size
    # One collection for all directors: hundreds of Line2D artists would
    # cost more than the rest of the figure.
    ax.add_collection(LineCollection(np.concatenate(segments),
                                     colors=colours, linewidths=1.1))
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], color="0.4", lw=1.1,
                          label="cross-section director d1"))
    if "theta" in servo:
        # Prescribed orientation of the end: the axis director
        # d3 = (cos θ, sin θ) of γ, i.e. where the beam is to point at
        # s = L.  Along d3, not d1, so it does not cover the end director.
        length = _ORIENTATION_FRACTION * size
        pick = _orientation_indices(gamma, length if path else 0.0,
                                    length)
        base = gamma[pick, :2] if path else x[pick, -1]
        d3 = np.stack([np.cos(gamma[pick, 2]), np.sin(gamma[pick, 2])],
                      axis=-1)
        ax.quiver(base[:, 0], base[:, 1], length * d3[:, 0],
                  length * d3[:, 1], color=cmap(norm(t[pick])),
                  angles="xy", scale_units="xy", scale=1.0, width=0.006,
                  edgecolor="k", linewidth=0.6, zorder=4)
        # quiver leaves the arrow tips out of the data limits.
        ax.update_datalim(base + length * d3)
        handles.append(Line2D([], [], ls="none", marker=r"$\rightarrow$",
                              ms=14, color="0.3",
                              label="prescribed orientation d3(θ$_γ$)"))
    ax.update_datalim(np.concatenate(segments).reshape(-1, 2))
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(xlabel="x [m]", ylabel="y [m]")
    ax.grid(True, alpha=0.3)
    # Below the axes: the beam sweeps the whole plane, and an inset
    # legend would hide part of some configuration or arrow.
    fig.legend(handles=handles + _end_marker_legend(),
               loc="outside lower center", ncol=3, fontsize="small",
               frameon=False)
    return [ax]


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
    (``stats["servo"]``) of the prescribed motion are drawn.

    A transport plan (``plan.kind == "transport"``) gets
    :func:`transport_snapshots_figure`, an arm plan (``plan.kind ==
    "arm"``) :func:`arm_snapshots_figure`.

    Parameters
    ----------
    plan : object
        Plan with ``t``, ``s``, ``x``, ``gamma``, ``name``, ``scene_name``
        and optionally ``kind`` and ``stats``.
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
        If the shapes of the plan's arrays do not fit together.
    """
    kind = getattr(plan, "kind", None)
    if kind == "transport":
        return transport_snapshots_figure(plan, count)
    if kind == "arm":
        return arm_snapshots_figure(plan, count)
    data = _arrays(plan)
    t, dim, body = data["t"], data["dim"], data["body"]
    idx = _snapshot_indices(t.size, count)
    cmap = colormaps[_TIME_CMAP]
    norm = Normalize(*_finite_range(t))
    fig = _new_figure("snapshots", dim, body)
    if body == "beam":
        draw = _snapshots_beam
    else:
        draw = {1: _snapshots_1d, 2: _snapshots_2d, 3: _snapshots_3d}[dim]
    axes = draw(fig, plan, data, idx, cmap, norm)
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=axes,
                 label="time t [s]",
                 shrink=0.75 if dim == 3 else 1.0)
    fig.suptitle(_title(plan, f"{idx.size} configurations"))
    if body == "beam":
        # The equal aspect moves the data limits at draw time, after the
        # layout pass; a first draw fixes the tick labels the layout must
        # make room for, or wider labels are clipped at the figure edge.
        fig.draw_without_rendering()
    return fig


def plot_snapshots(plan, path, count=9):
    """Write the figure of :func:`snapshots_figure` as PNG.

    Parameters
    ----------
    plan : object
        Plan as for :func:`snapshots_figure`.
    path : str or os.PathLike
        PNG file to write.
    count : int, optional
        Number of configurations, see :func:`snapshots_figure`.

    Returns
    -------
    pathlib.Path
        The written file.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    return save_figure(snapshots_figure(plan, count), path)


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
        ``scene_name`` and optionally ``kind`` and ``motion_window``.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    data = _arrays(plan)
    t, s, v, dim = data["t"], data["s"], data["stretch"], data["dim"]
    body = data["body"]
    if body == "beam":
        sym, name, limit = "γ$_3$", "axial stretch γ$_3$", 0.0
        change_label = "change of axial stretch Δγ$_3$ [-]"
        limit_label = "γ$_3$ = 0 (limit γ$_3$ > 0)"
        heading = "axial stretch γ$_3$ = ∂x/∂s · d$_3$"
    else:
        sym, name, limit = "v", "stretch v", 1.0
        change_label = "change of stretch Δv [-]"
        limit_label = "v = 1 (slack limit)"
        heading = "stretch v = |∂x/∂s|"
    fig = _new_figure("stretch", dim, body)
    ax, ax_dv = fig.subplots(1, 2, sharey=True)
    t_edges = _edges(t) if t.size > 1 else np.array([t[0], t[0] + 1.0])
    values = np.ma.masked_invalid(v)
    vmin, vmax = _finite_range(v)
    # pcolorfast draws a rectilinear grid as one image, several times
    # faster than a QuadMesh of 2000 x 200 cells.
    mesh = ax.pcolorfast(s, t_edges, values, cmap=_STRETCH_CMAP,
                         vmin=vmin, vmax=vmax)
    fig.colorbar(mesh, ax=ax, label=f"{name} [-]")
    change = values - values[0]
    # Symmetric limits so that white means "as at the start".
    finite = np.abs(change.compressed())
    lim = float(finite.max()) if finite.size else 0.0
    lim = lim if lim > 0 else 1e-12
    mesh = ax_dv.pcolorfast(s, t_edges, change, cmap="RdBu_r", vmin=-lim,
                            vmax=lim)
    fig.colorbar(mesh, ax=ax_dv, label=change_label)
    handles = []
    # A bar (d = 1) may be compressed, so v = 1 is no limit for it.
    bounded = body == "beam" or dim >= 2
    if bounded and vmin < limit < vmax and t.size > 1 and s.size > 2:
        s_mid = 0.5 * (s[:-1] + s[1:])
        ax.contour(s_mid, t, values, levels=[limit], colors="tab:red",
                   linewidths=1.2)
        handles.append(Line2D([], [], color="tab:red", lw=1.2,
                              label=limit_label))
    window = getattr(plan, "motion_window", None)
    if window is not None:
        for tw in window:
            if t[0] <= tw <= t[-1]:
                ax.axhline(tw, color="white", ls="--", lw=0.9)
                ax_dv.axhline(tw, color="0.3", ls="--", lw=0.9)
        handles.append(Line2D([], [], color="white", ls="--", lw=0.9,
                              label="motion window"))
    if handles:
        leg = ax.legend(handles=handles, loc="upper right",
                        fontsize="small", framealpha=0.6)
        # Grey behind the white dashes, which vanish on a white frame.
        leg.get_frame().set_facecolor("0.5")
    ax.set(xlabel="arc length s [m]", ylabel="time t [s]",
           xlim=(s[0], s[-1]), ylim=(t_edges[0], t_edges[-1]),
           title=name)
    ax_dv.set(xlabel="arc length s [m]", xlim=(s[0], s[-1]),
              title=f"{sym}(s,t) − {sym}(s,t$_{{start}}$)")
    fig.suptitle(_title(plan, heading))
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
        If the shapes of the plan's arrays do not fit together.
    """
    return save_figure(stretch_figure(plan), path)


# --------------------------------------------------------------- transport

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
    for label, shape in (("pose", (12,)), ("contact", (_ROPES, 3)),
                         ("stress", (len(_STRESS),))):
        arr = np.asarray(getattr(plan, label), dtype=float)
        if arr.shape != (nt1,) + shape:
            raise ValueError(f"plan.{label} must have shape "
                             f"{(nt1,) + shape}, got {arr.shape}")
        out[label] = arr
    ropes = list(plan.ropes)
    if len(ropes) != _ROPES:
        raise ValueError(f"plan.ropes must hold {_ROPES} rope plans, got "
                         f"{len(ropes)}")
    xs, us = [], []
    for k, rope in enumerate(ropes):
        data = _arrays(rope)
        if data["body"] != "rope" or data["dim"] != 3:
            raise ValueError(f"plan.ropes[{k}] must be a spatial rope plan")
        if data["t"].shape != t.shape or not np.allclose(data["t"], t):
            raise ValueError(f"plan.ropes[{k}] is not on the time grid of "
                             "the transport plan")
        xs.append(data["x"])
        us.append(data["u"])
    # Ropes of a transport share one mesh (the scene's rope data), so their
    # positions stack into one array.
    out.update(ropes=ropes, x=np.stack(xs), u=np.stack(us),
               names=[str(getattr(r, "name", f"rope{k + 1}"))
                      for k, r in enumerate(ropes)])
    return out


def _transport_title(plan, what):
    return f"{plan.scene_name}: {what}"


def _shade_phases(ax, phases, legend):
    """Shade pre- and post-actuation intervals; label them if `legend`."""
    for a, b, label in phases:
        colour = "tab:orange" if label.startswith("pre") else "tab:green"
        ax.axvspan(a, b, color=colour, alpha=0.12, lw=0,
                   label=label if legend else None)


def _zero_line(ax, values):
    """Draw the zero line if it lies within the range of `values`.

    The vertical force of a hanging rope stays far from zero; a zero line
    there would stretch the axis and flatten the curve to a line.
    """
    lo, hi = _finite_range(values)
    if lo <= 0.0 <= hi:
        ax.axhline(0.0, color="0.6", lw=0.6, zorder=0)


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
    phases = _phases(data["ropes"][0], t)
    fig = _new_figure(kind, 3, "transport")
    axes = fig.subplots(3, 1, sharex=True)
    for c, ax in enumerate(axes):
        _shade_phases(ax, phases, c == 0)
        for k, name in enumerate(names):
            ax.plot(t, values[k, :, c], color=_ROPE_COLOURS[k],
                    lw=_ROPE_WIDTHS[k], label=name)
        _zero_line(ax, values[:, :, c])
        ax.set_ylabel(ylabel.format(c=_AXES[c]))
        ax.grid(True, alpha=0.3)
    # One legend for all panels, which show the same ropes; below them,
    # since an outside legend on top collides with the title.
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower "
               "center", ncol=len(names) + len(phases), fontsize="small",
               frameon=False)
    axes[-1].set_xlabel("time t [s]")
    axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(_transport_title(plan, what))
    return fig


def transport_actuation_figure(plan):
    """Figure of the forces applied at the four rope tops over time.

    Three panels (components x, y, z) on a shared time axis with one line
    per rope.  Pre- and post-actuation phases of the ropes are shaded as
    in :func:`actuation_figure`.

    Parameters
    ----------
    plan : object
        Transport plan (``plan.kind == "transport"``) with ``t``,
        ``pose``, ``contact``, ``stress``, ``scene_name`` and ``ropes``,
        four spatial rope plans on the same time grid.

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
        plan, "actuation", data, data["u"], "applied force $u^k_{c}$ [N]",
        "applied forces u$^k$ = −n$^k$(0,t) at the rope tops")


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
        plan, "contact", data, data["contact"].transpose(1, 0, 2),
        "contact force $n^k_{c}$ [N]",
        "contact forces n$^k$ of the ropes on the body")


def _mark_least(ax, t, values, names):
    """Mark the least value of all ropes over time and say whose it is."""
    k, j = np.unravel_index(np.nanargmin(values), values.shape)
    least = float(values[k, j])
    ax.plot(t[j], least, ls="none", marker="v", ms=9, color="k",
            mfc=_ROPE_COLOURS[k], zorder=4,
            label=f"least: {least:.3g} N ({names[k]}, t = {t[j]:.3g} s)")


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
    phases = _phases(data["ropes"][0], t)
    ends = (("tension at the top $|u^k|$ [N]",
             np.linalg.norm(data["u"], axis=-1)),
            ("tension at the body $|n^k|$ [N]",
             np.linalg.norm(data["contact"], axis=-1).T))
    fig = _new_figure("tensions", 3, "transport")
    axes = fig.subplots(2, 1, sharex=True)
    for ax, (ylabel, values) in zip(axes, ends):
        _shade_phases(ax, phases, ax is axes[0])
        for k, name in enumerate(names):
            ax.plot(t, values[k], color=_ROPE_COLOURS[k],
                    lw=_ROPE_WIDTHS[k], label=name)
        _mark_least(ax, t, values, names)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        # Only the marker of the least tension goes into each panel's
        # legend; the ropes and phases are named once below the panels.
        handles, labels = ax.get_legend_handles_labels()
        ax.legend(handles[-1:], labels[-1:], loc="best", fontsize="small",
                  framealpha=0.85)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles[:-1], labels[:-1], loc="outside lower center",
               ncol=len(handles) - 1, fontsize="small", frameon=False)
    axes[-1].set_xlabel("time t [s]")
    axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(_transport_title(plan, "rope tensions N = |n| at both "
                                        "ends"))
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
    phases = _phases(data["ropes"][0], t)
    fig = _new_figure("stress", 3, "transport")
    axes = fig.subplots(2, 1, sharex=True)
    groups = (("normal", range(3)), ("shear", range(3, 6)))
    for ax, (kind, components) in zip(axes, groups):
        _shade_phases(ax, phases, ax is axes[0])
        for j, c in enumerate(components):
            ax.plot(t, stress[:, c], color=f"C{j}", lw=_ROPE_WIDTHS[j],
                    label=f"Λ$_{{{_STRESS[c]}}}$")
        # A prescribed stress is constant, often zero: without a floor on
        # the range the axis would be scaled to rounding noise.
        lo, hi = _finite_range(stress[:, list(components)])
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
    directors = pose[:, 3:].reshape(-1, 3, 3)        # rows d1, d2, d3
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1)
                      for k in (-1, 1)], dtype=float)
    local = centre + 0.5 * signs * sides              # (8, 3)
    corners = pose[:, None, :3] + local @ directors   # (N, 8, 3)
    # Corners joined by an edge differ in the sign along one director.
    pairs = [(a, b) for a in range(8) for b in range(a + 1, 8)
             if np.count_nonzero(signs[a] != signs[b]) == 1]
    return np.stack([corners[:, [a for a, _ in pairs]],
                     corners[:, [b for _, b in pairs]]], axis=2)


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
    idx = _snapshot_indices(t.size, count)
    cmap = colormaps[_TIME_CMAP]
    norm = Normalize(*_finite_range(t))
    fig = _new_figure("snapshots", 3, "transport")
    ax = fig.add_subplot(projection="3d")
    ax.plot(pose[:, 0], pose[:, 1], pose[:, 2], "k--", lw=1.2,
            label="prescribed path of the centre x̄")
    for k in range(_ROPES):
        _draw_ropes_3d(ax, x[k], t, idx, cmap, norm,
                       "paths of the rope tops x$^k$(0,t)" if k == 0
                       else None)
    edges = _box_edges(pose[idx], *_box_geometry(plan.body))
    ax.add_collection3d(Line3DCollection(
        edges.reshape(-1, 2, 3), colors=np.repeat(cmap(norm(t[idx])), 12,
                                                  axis=0),
        linewidths=1.3))
    vertical = _upright_axis(ax, x[:, idx, 0] - x[:, idx, -1])
    _equal_box_3d(ax, np.concatenate([x[:, idx].reshape(-1, 3),
                                      x[:, :, 0].reshape(-1, 3),
                                      pose[:, :3],
                                      edges.reshape(-1, 3)]), vertical)
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], color="0.4", lw=1.3, label="body (box)"))
    # Below the axes: the ropes are long next to the body, so the view is
    # a narrow upright box whose corner an inset legend would cover.
    fig.legend(handles=handles + _end_marker_legend(),
               loc="outside lower center", ncol=2, fontsize="small",
               frameon=False)
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=[ax],
                 label="time t [s]", shrink=0.75)
    fig.suptitle(_transport_title(
        plan, f"body and {_ROPES} ropes, {idx.size} configurations"))
    return fig


# --------------------------------------------------------------------- arm

def _arm_arrays(plan):
    """Read and check the arrays of a rotational arm plan.

    Returns
    -------
    dict
        ``t`` (nt+1,), ``u`` (nt+1, 3) motor torques, ``q`` and ``qd``
        (nt+1, 3) joint angles and rates, ``joints`` (nt+1, 3, 2)
        positions of A, B, C, ``gamma`` (nt+1, 3) prescribed tool pose and
        ``beam`` (nt+1, ns+1, 2) the centre line of the beam.

    Raises
    ------
    ValueError
        If an array has the wrong shape or the beam is not a planar beam
        plan on the arm's time grid.
    """
    t = np.asarray(plan.t, dtype=float).ravel()
    nt1 = t.size
    out = {"t": t}
    for label, shape in (("u", (3,)), ("q", (3,)), ("qd", (3,)),
                         ("joints", (3, 2)), ("gamma", (3,))):
        arr = np.asarray(getattr(plan, label), dtype=float)
        if arr.shape != (nt1,) + shape:
            raise ValueError(f"plan.{label} must have shape "
                             f"{(nt1,) + shape}, got {arr.shape}")
        out[label] = arr
    beam = _arrays(plan.beam)
    if beam["body"] != "beam":
        raise ValueError("plan.beam must be a planar beam plan")
    if beam["t"].shape != t.shape or not np.allclose(beam["t"], t):
        raise ValueError("plan.beam is not on the time grid of the arm plan")
    out["beam"] = beam["x"]
    return out


def _mark_motion(ax, beam, t, legend):
    """Shade the beam's pre- and post-actuation, dash the motion window.

    The motion window is that of the tool P; the joints start to move one
    wave travel time along the beam earlier and come to rest as much
    later, which is what the shaded phases show.
    """
    _shade_phases(ax, _phases(beam, t), legend)
    window = getattr(beam, "motion_window", None)
    inside = [tw for tw in (window if window is not None else ())
              if t[0] <= tw <= t[-1]]
    for j, tw in enumerate(inside):
        ax.axvline(tw, color="0.3", ls="--", lw=0.9,
                   label="motion window of P" if legend and j == 0
                   else None)


def torques_figure(plan):
    """Figure of the three motor torques of an arm over time.

    The torques m_A, m_B and m_C at the joints A, B and C in one panel, as
    in thesis Fig. 5.8, each the torque its motor applies to the distal
    body (link 1, link 2, the hub clamping the beam), counter-clockwise
    positive; the reaction acts on the proximal body.  The motion window
    of the tool is dashed, the beam's pre- and post-actuation phases are
    shaded as in :func:`actuation_figure`.

    Parameters
    ----------
    plan : object
        Arm plan (``plan.kind == "arm"``) with ``t``, ``u``, ``u_names``,
        ``q``, ``qd``, ``joints``, ``gamma``, ``name``, ``scene_name`` and
        ``beam``, the beam's plan on the same time grid.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    data = _arm_arrays(plan)
    t, u = data["t"], data["u"]
    fig = _new_figure("torques", 2, "arm")
    ax = fig.subplots()
    for k, (joint, body) in enumerate(_ARM_JOINTS):
        peak = float(np.nanmax(np.abs(u[:, k])))
        ax.plot(t, u[:, k], color=_ARM_COLOURS[k], lw=1.6,
                label=f"{_component_label(plan, k)}: m$_{joint}$ at {joint} "
                      f"on {body} (peak |m$_{joint}$| = {peak:.3g} N m)")
    # After the curves, so the legend names the torques first.
    _mark_motion(ax, plan.beam, t, True)
    _zero_line(ax, u)
    ax.set(xlabel="time t [s]", ylabel="motor torque m [N m]",
           xlim=(t[0], t[-1]))
    ax.grid(True, alpha=0.3)
    # Below the panel: the three curves and the shading fill it.
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center",
               ncol=2, fontsize="small", frameon=False)
    fig.suptitle(_title(plan, "motor torques at the joints A, B, C")
                 + "\ntorque each motor applies to the distal body, "
                   "counter-clockwise positive")
    return fig


def joint_angles_figure(plan):
    """Figure of the joint angles and rates of an arm over time.

    Upper panel: the relative joint angles q1 (link 1 against the x axis),
    q2 (link 2 against link 1) and q3 (the clamp of the beam against
    link 2) in radians, with degrees on the right; lower panel: their
    rates.  The motion window and the beam's pre- and post-actuation
    phases are marked as in :func:`torques_figure`.

    Parameters
    ----------
    plan : object
        Arm plan as for :func:`torques_figure`.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    data = _arm_arrays(plan)
    t = data["t"]
    fig = _new_figure("joint_angles", 2, "arm")
    ax_q, ax_w = fig.subplots(2, 1, sharex=True)
    for ax, values in ((ax_q, data["q"]), (ax_w, data["qd"])):
        for k, what in enumerate(_ARM_ANGLES):
            ax.plot(t, values[:, k], color=_ARM_COLOURS[k], lw=1.6,
                    label=f"q$_{k + 1}$ at {_ARM_JOINTS[k][0]}: {what}")
        _mark_motion(ax, plan.beam, t, ax is ax_q)
        _zero_line(ax, values)
        ax.grid(True, alpha=0.3)
    ax_q.set_ylabel("joint angle q [rad]")
    ax_q.secondary_yaxis("right", functions=(np.degrees, np.radians)
                         ).set_ylabel("[deg]")
    ax_w.set_ylabel("joint rate dq/dt [rad/s]")
    ax_w.set(xlabel="time t [s]", xlim=(t[0], t[-1]))
    fig.legend(*ax_q.get_legend_handles_labels(), loc="outside lower "
               "center", ncol=2, fontsize="small", frameon=False)
    fig.suptitle(_title(plan, "relative joint angles and rates"))
    return fig


def _verification_path(ax, plan):
    """Draw the forward-simulated tool path of a verified plan, if any.

    Returns
    -------
    bool
        Whether a path was drawn.
    """
    ver = getattr(plan, "verification", None)
    simulated = getattr(ver, "simulated", None)
    if simulated is None:
        return False
    simulated = np.asarray(simulated, dtype=float)
    if simulated.ndim != 2 or simulated.shape[1] < 2:
        return False
    label = "simulated tool path (forward verification"
    error = np.asarray(getattr(ver, "error", []), dtype=float)
    if error.size and np.any(np.isfinite(error)):
        label += f", max error {np.nanmax(error):.2g} m"
    # On top of the dashed prescribed path, thin, so the dashes stay
    # visible where both agree.
    ax.plot(simulated[:, 0], simulated[:, 1], color="tab:red", lw=1.0,
            zorder=5, label=label + ")")
    return True


def _arm_snapshot_indices(joints, beam, count):
    """Time nodes of the drawn arm configurations.

    Spaced evenly along the distance moved by B, C and the tool P,
    starting at the last node at rest before the motion and ending where
    it arrives.

    Parameters
    ----------
    joints : ndarray (nt+1, 3, 2)
        Positions of A, B and C.
    beam : ndarray (nt+1, ns+1, 2)
        Centre line of the beam, the tool P at its end.
    count : int
        Largest number of configurations.

    Returns
    -------
    ndarray of int
        Increasing time indices.
    """
    moving = np.concatenate([joints[:, 1:], beam[:, -1:]], axis=1)
    step = np.nan_to_num(np.linalg.norm(np.diff(moving, axis=0),
                                        axis=-1).sum(axis=1))
    idx = _progress_indices(step, min(int(count), joints.shape[0]),
                            tol=_ARM_CREEP)
    moved = np.cumsum(step) > _ARM_CREEP * step.sum()
    if idx.size > 1 and moved.any():
        # The space-time solution creeps by ~1e-5 m while the arm rests;
        # the start pose is shown where the motion proper begins.
        idx[0] = min(int(np.argmax(moved)), idx[1] - 1)
    return idx


def _time_label(ax, centre_line, time, room):
    """Write the time next to the tool, beyond the end of the beam.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes to write into.
    centre_line : ndarray (ns+1, 2)
        The beam's centre line, the tool at its end.
    time : float
        Time of the configuration [s].
    room : float
        Distance beyond the tool kept inside the axes for the label [m].
    """
    d = centre_line[-1] - centre_line[-2]
    n = float(np.hypot(*d))
    d = d / n if n > 0 else np.array([1.0, 0.0])
    # Text is not part of the data limits; without this a label at the
    # edge of the motion runs over the axes frame.
    ax.update_datalim([centre_line[-1] + room * d])
    ha = "left" if d[0] > 0.4 else "right" if d[0] < -0.4 else "center"
    va = "bottom" if d[1] > 0.4 else "top" if d[1] < -0.4 else "center"
    ax.annotate(f"{time:.3g} s", xy=centre_line[-1],
                xytext=tuple(7.0 * d), textcoords="offset points",
                ha=ha, va=va, fontsize="x-small", color="0.2")


def _arm_legend():
    return [Line2D([], [], color="0.4", lw=_LINK_WIDTH,
                   solid_capstyle="round", label="rigid links A–B, B–C"),
            Line2D([], [], color="0.4", lw=1.8,
                   label="flexible beam C–P (centre line)"),
            Line2D([], [], ls="none", marker="^", color="k", ms=9,
                   label="joint A (fixed)"),
            Line2D([], [], ls="none", marker="o", mfc="white", mec="k",
                   ms=6, label="joints B, C"),
            Line2D([], [], ls="none", marker="D", color="0.4", mec="k",
                   ms=5, label="tool P")]


def arm_snapshots_figure(plan, count=9):
    """Figure of the whole arm in the x-y plane at several times.

    The rigid links are drawn as thick segments A–B–C with the joints
    marked, the flexible beam as its deformed centre line from C to the
    tool P, every configuration coloured by its time.  The configurations
    are spaced evenly along the motion (the distance moved by B, C and P),
    not in time, so the rest before and after the motion does not take up
    several of them.  The prescribed tool path is dashed, the path of the
    clamp C dotted and, for a verified plan, the simulated tool path drawn
    thin in red.  Axes are scaled equally.

    Parameters
    ----------
    plan : object
        Arm plan as for :func:`torques_figure`, optionally with
        ``verification`` (None, or an object with ``simulated`` (N, >= 2)
        tool positions and ``error`` (N,) [m]).
    count : int, optional
        Largest number of configurations; fewer are drawn if the arm
        reaches fewer distinct stages of its motion.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    data = _arm_arrays(plan)
    t, joints, beam, gamma = (data["t"], data["joints"], data["beam"],
                              data["gamma"])
    idx = _arm_snapshot_indices(joints, beam, count)
    cmap = colormaps[_TIME_CMAP]
    # Over the drawn times only: the arm rests before and after them, and
    # a scale over the whole horizon would give the stages of a short
    # motion nearly one colour.
    norm = Normalize(*_finite_range(t[idx]))
    fig = _new_figure("snapshots", 2, "arm")
    ax = fig.subplots()
    pts = np.concatenate([joints.reshape(-1, 2), beam[idx].reshape(-1, 2),
                          gamma[:, :2]])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    room = 0.1 * float(np.hypot(*np.ptp(pts, axis=0))) if pts.size else 0.1
    ax.plot(gamma[:, 0], gamma[:, 1], "k--", lw=1.2,
            label="prescribed tool path γ of P")
    ax.plot(joints[:, 2, 0], joints[:, 2, 1], ":", color="0.35", lw=1.4,
            label="path of C")
    _verification_path(ax, plan)
    for k in idx:
        c = cmap(norm(t[k]))
        ax.plot(joints[k, :, 0], joints[k, :, 1], color=c, lw=_LINK_WIDTH,
                solid_capstyle="round", alpha=0.85, zorder=2)
        ax.plot(beam[k, :, 0], beam[k, :, 1], color=c, lw=1.8, zorder=3)
        ax.plot(joints[k, 1:, 0], joints[k, 1:, 1], ls="none", marker="o",
                mfc="white", mec="k", ms=6, zorder=4)
        ax.plot(beam[k, -1, 0], beam[k, -1, 1], ls="none", marker="D",
                color=c, mec="k", ms=5, zorder=4)
        _time_label(ax, beam[k], t[k], room)
    ax.plot(joints[0, 0, 0], joints[0, 0, 1], ls="none", marker="^",
            color="k", ms=11, zorder=5)
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(xlabel="x [m]", ylabel="y [m]")
    ax.grid(True, alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    fig.legend(handles=handles + _arm_legend(), loc="outside lower center",
               ncol=3, fontsize="small", frameon=False)
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=[ax],
                 label="time t [s] (at rest before the first and after "
                       "the last)")
    fig.suptitle(_title(plan, f"{idx.size} configurations, spaced along "
                              "the motion"))
    # As for the beam: a first draw fixes the tick labels of the equal
    # aspect axes before the layout makes room for them.
    fig.draw_without_rendering()
    return fig


# -------------------------------------------------------------------- all

def _figure_builders(plan, snapshots):
    """Name and builder of every figure of a plan, in the order written.

    Parameters
    ----------
    plan : object
        Plan as described in the module docstring.
    snapshots : int
        Number of configurations in the snapshot figure.

    Returns
    -------
    list of (str, callable)
        File stem and a function of no arguments returning the figure.
        Figures are built one at a time when written, so only one is held
        in memory.

    Raises
    ------
    ValueError
        If the shapes of a transport's or an arm's arrays do not fit
        together; checked here, so a bad plan fails before any file is
        written rather than after the first figures.
    """
    kind = getattr(plan, "kind", None)
    if kind == "transport":
        _transport_arrays(plan)
        return [("actuation", lambda: transport_actuation_figure(plan)),
                ("contact", lambda: contact_figure(plan)),
                ("tensions", lambda: tensions_figure(plan)),
                ("stress", lambda: stress_figure(plan)),
                ("snapshots", lambda: transport_snapshots_figure(
                    plan, snapshots))]
    if kind == "arm":
        _arm_arrays(plan)
        # The beam's own figures, as for a beam alone: its s = 0 is the
        # clamp C, its actuation the force and torque of the hub on it.
        beam = [(f"beam_{name}", build)
                for name, build in _figure_builders(plan.beam, snapshots)]
        return [("torques", lambda: torques_figure(plan)),
                ("joint_angles", lambda: joint_angles_figure(plan)),
                ("arm_snapshots", lambda: arm_snapshots_figure(
                    plan, snapshots))] + beam
    return [("actuation", lambda: actuation_figure(plan)),
            ("snapshots", lambda: snapshots_figure(plan, snapshots)),
            ("stretch", lambda: stretch_figure(plan))]


def write_plots(plan, directory, snapshots=9):
    """Write the figures of a plan.

    Parameters
    ----------
    plan : object
        Plan as described in the module docstring.
    directory : str or os.PathLike
        Existing directory to write into.
    snapshots : int, optional
        Number of configurations in the snapshot figure.

    Returns
    -------
    list of pathlib.Path
        Paths of ``actuation.png``, ``snapshots.png`` and ``stretch.png``
        for a rope or beam; of ``actuation.png``, ``contact.png``,
        ``tensions.png``, ``stress.png`` and ``snapshots.png`` for a
        transport; of ``torques.png``, ``joint_angles.png``,
        ``arm_snapshots.png`` and the beam's ``beam_actuation.png``,
        ``beam_snapshots.png`` and ``beam_stretch.png`` for an arm.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together.
    """
    directory = pathlib.Path(directory)
    return [save_figure(build(), directory / f"{name}.png")
            for name, build in _figure_builders(plan, snapshots)]
