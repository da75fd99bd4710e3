"""Figures of a rotational arm plan: two rigid links and a flexible beam.

A rotational arm (thesis Sec. 5.2) gets the motor torques m_A, m_B, m_C
over time (Fig. 5.8), the joint angles and rates, and the whole arm in the
x-y plane at several stages of its motion; its beam, a beam plan of its
own, adds the three figures of a beam
(:mod:`ffcontrol.viz.continuum_figures`), with file names prefixed
``beam_``.  A motor torque is the one the motor applies to the distal
body, counter-clockwise positive, as the torque figure's title says.

An arm plan is read through ``name``, ``scene_name``, ``t``, ``u``
(nt+1, 3: m_A, m_B, m_C), ``u_names``, ``q`` and ``qd`` (nt+1, 3),
``joints`` (nt+1, 3, 2: A, B, C), ``gamma`` (nt+1, 3: the tool pose),
``beam`` (a beam plan on the arm's time grid, whose motion window and
travel time mark the torque figures) and ``verification`` (None, or with
``simulated`` tool positions and their ``error`` [m], drawn into the arm
snapshots).

Each figure has a builder returning the :class:`~matplotlib.figure.Figure`
(:func:`torques_figure`, :func:`joint_angles_figure` and
:func:`arm_snapshots_figure`); :func:`arm_figures` lists them, and the
beam's, in the order written.
"""

import numpy as np
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.lines import Line2D

from ffcontrol.viz.continuum_figures import continuum_arrays, continuum_figures
from ffcontrol.viz.figure_tools import (
    TIME_CMAP,
    component_label,
    finite_range,
    new_figure,
    phases,
    progress_indices,
    shade_phases,
    title,
    zero_line,
)

__all__ = [
    "FIGURE_SIZES",
    "arm_figures",
    "arm_snapshots_figure",
    "figure_size",
    "joint_angles_figure",
    "torques_figure",
]

#: Size (width, height) [in] of each figure of an arm: one panel of
#: torques; angles and rates; the arm with the tool path fills a square
#: about as wide as high, plus the legend below it.
FIGURE_SIZES = {"torques": (8.0, 5.0), "joint_angles": (8.0, 6.5), "snapshots": (7.5, 8.0)}

# The joints with the body each motor drives (the distal one), what each
# relative joint angle measures, one colour per joint in every figure, and
# the line width of a drawn rigid link [points].
_ARM_JOINTS = (("A", "link 1"), ("B", "link 2"), ("C", "the hub with the beam"))
_ARM_ANGLES = ("link 1 against the x axis", "link 2 against link 1", "beam clamp against link 2")
_ARM_COLOURS = ("tab:blue", "tab:orange", "tab:green")
_LINK_WIDTH = 5.0
# Fraction of the arm's whole motion below which it counts as at rest.
_ARM_CREEP = 1e-4


def figure_size(kind, dim):
    """Size of a figure of an arm in inches.

    Parameters
    ----------
    kind : {"torques", "joint_angles", "snapshots"}
        Which figure.
    dim : int
        Spatial dimension d of the plan; an arm is planar (2).

    Returns
    -------
    tuple of float
        (width, height) in inches; times
        :data:`~ffcontrol.viz.figure_tools.DPI` gives the pixel size of the
        written PNG.

    Raises
    ------
    ValueError
        If `kind` is unknown or `dim` is not 2.
    """
    if dim not in (1, 2, 3):
        raise ValueError(f"dimension must be 1, 2 or 3, got {dim!r}")
    if dim != 2:
        # Worded as for every planar kind of plan, "a <kind> plan".
        raise ValueError(f"a arm plan is planar (d = 2), got {dim!r}")
    if kind not in FIGURE_SIZES:
        raise ValueError(f"unknown figure kind {kind!r} for an arm plan")
    return FIGURE_SIZES[kind]


# ----------------------------------------------------------------- figures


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
    for label, shape in (("u", (3,)), ("q", (3,)), ("qd", (3,)), ("joints", (3, 2)), ("gamma", (3,))):
        arr = np.asarray(getattr(plan, label), dtype=float)
        if arr.shape != (nt1,) + shape:
            raise ValueError(f"plan.{label} must have shape {(nt1,) + shape}, got {arr.shape}")
        out[label] = arr
    beam = continuum_arrays(plan.beam)
    if not beam["angle"]:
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
    shade_phases(ax, phases(beam, t), legend)
    window = getattr(beam, "motion_window", None)
    inside = [tw for tw in (window if window is not None else ()) if t[0] <= tw <= t[-1]]
    for j, tw in enumerate(inside):
        ax.axvline(tw, color="0.3", ls="--", lw=0.9, label="motion window of P" if legend and j == 0 else None)


def torques_figure(plan):
    """Figure of the three motor torques of an arm over time.

    The torques m_A, m_B and m_C at the joints A, B and C in one panel, as
    in thesis Fig. 5.8, each the torque its motor applies to the distal
    body (link 1, link 2, the hub clamping the beam), counter-clockwise
    positive; the reaction acts on the proximal body.  The motion window
    of the tool is dashed, the beam's pre- and post-actuation phases are
    shaded as in the actuation figure of a beam
    (:func:`~ffcontrol.viz.continuum_figures.actuation_figure`).

    Parameters
    ----------
    plan : object
        Arm plan with ``t``, ``u``, ``u_names``, ``q``, ``qd``,
        ``joints``, ``gamma``, ``name``, ``scene_name`` and ``beam``, the
        beam's plan on the same time grid.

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
    fig = new_figure(FIGURE_SIZES["torques"])
    ax = fig.subplots()
    for k, (joint, body) in enumerate(_ARM_JOINTS):
        peak = float(np.nanmax(np.abs(u[:, k])))
        ax.plot(
            t,
            u[:, k],
            color=_ARM_COLOURS[k],
            lw=1.6,
            label=f"{component_label(plan, k)}: m$_{joint}$ at {joint} on {body} (peak |m$_{joint}$| = {peak:.3g} N m)",
        )
    # After the curves, so the legend names the torques first.
    _mark_motion(ax, plan.beam, t, True)
    zero_line(ax, u)
    ax.set(xlabel="time t [s]", ylabel="motor torque m [N m]", xlim=(t[0], t[-1]))
    ax.grid(True, alpha=0.3)
    # Below the panel: the three curves and the shading fill it.
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize="small", frameon=False)
    fig.suptitle(
        title(plan, "motor torques at the joints A, B, C") + "\ntorque each motor applies to the distal body, "
        "counter-clockwise positive"
    )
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
    fig = new_figure(FIGURE_SIZES["joint_angles"])
    ax_q, ax_w = fig.subplots(2, 1, sharex=True)
    for ax, values in ((ax_q, data["q"]), (ax_w, data["qd"])):
        for k, what in enumerate(_ARM_ANGLES):
            ax.plot(t, values[:, k], color=_ARM_COLOURS[k], lw=1.6, label=f"q$_{k + 1}$ at {_ARM_JOINTS[k][0]}: {what}")
        _mark_motion(ax, plan.beam, t, ax is ax_q)
        zero_line(ax, values)
        ax.grid(True, alpha=0.3)
    ax_q.set_ylabel("joint angle q [rad]")
    ax_q.secondary_yaxis("right", functions=(np.degrees, np.radians)).set_ylabel("[deg]")
    ax_w.set_ylabel("joint rate dq/dt [rad/s]")
    ax_w.set(xlabel="time t [s]", xlim=(t[0], t[-1]))
    fig.legend(*ax_q.get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize="small", frameon=False)
    fig.suptitle(title(plan, "relative joint angles and rates"))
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
    ax.plot(simulated[:, 0], simulated[:, 1], color="tab:red", lw=1.0, zorder=5, label=label + ")")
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
    step = np.nan_to_num(np.linalg.norm(np.diff(moving, axis=0), axis=-1).sum(axis=1))
    idx = progress_indices(step, min(int(count), joints.shape[0]), tol=_ARM_CREEP)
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
    ax.annotate(
        f"{time:.3g} s",
        xy=centre_line[-1],
        xytext=tuple(7.0 * d),
        textcoords="offset points",
        ha=ha,
        va=va,
        fontsize="x-small",
        color="0.2",
    )


def _arm_legend():
    return [
        Line2D([], [], color="0.4", lw=_LINK_WIDTH, solid_capstyle="round", label="rigid links A–B, B–C"),
        Line2D([], [], color="0.4", lw=1.8, label="flexible beam C–P (centre line)"),
        Line2D([], [], ls="none", marker="^", color="k", ms=9, label="joint A (fixed)"),
        Line2D([], [], ls="none", marker="o", mfc="white", mec="k", ms=6, label="joints B, C"),
        Line2D([], [], ls="none", marker="D", color="0.4", mec="k", ms=5, label="tool P"),
    ]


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
    t, joints, beam, gamma = (data["t"], data["joints"], data["beam"], data["gamma"])
    idx = _arm_snapshot_indices(joints, beam, count)
    cmap = colormaps[TIME_CMAP]
    # Over the drawn times only: the arm rests before and after them, and
    # a scale over the whole horizon would give the stages of a short
    # motion nearly one colour.
    norm = Normalize(*finite_range(t[idx]))
    fig = new_figure(FIGURE_SIZES["snapshots"])
    ax = fig.subplots()
    pts = np.concatenate([joints.reshape(-1, 2), beam[idx].reshape(-1, 2), gamma[:, :2]])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    room = 0.1 * float(np.hypot(*np.ptp(pts, axis=0))) if pts.size else 0.1
    ax.plot(gamma[:, 0], gamma[:, 1], "k--", lw=1.2, label="prescribed tool path γ of P")
    ax.plot(joints[:, 2, 0], joints[:, 2, 1], ":", color="0.35", lw=1.4, label="path of C")
    _verification_path(ax, plan)
    for k in idx:
        c = cmap(norm(t[k]))
        ax.plot(joints[k, :, 0], joints[k, :, 1], color=c, lw=_LINK_WIDTH, solid_capstyle="round", alpha=0.85, zorder=2)
        ax.plot(beam[k, :, 0], beam[k, :, 1], color=c, lw=1.8, zorder=3)
        ax.plot(joints[k, 1:, 0], joints[k, 1:, 1], ls="none", marker="o", mfc="white", mec="k", ms=6, zorder=4)
        ax.plot(beam[k, -1, 0], beam[k, -1, 1], ls="none", marker="D", color=c, mec="k", ms=5, zorder=4)
        _time_label(ax, beam[k], t[k], room)
    ax.plot(joints[0, 0, 0], joints[0, 0, 1], ls="none", marker="^", color="k", ms=11, zorder=5)
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(xlabel="x [m]", ylabel="y [m]")
    ax.grid(True, alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    fig.legend(handles=handles + _arm_legend(), loc="outside lower center", ncol=3, fontsize="small", frameon=False)
    fig.colorbar(
        ScalarMappable(norm=norm, cmap=cmap), ax=[ax], label="time t [s] (at rest before the first and after the last)"
    )
    fig.suptitle(title(plan, f"{idx.size} configurations, spaced along the motion"))
    # As for the beam: a first draw fixes the tick labels of the equal
    # aspect axes before the layout makes room for them.
    fig.draw_without_rendering()
    return fig


def arm_figures(plan, snapshots):
    """Name and builder of every figure of an arm, in the order written.

    Parameters
    ----------
    plan : object
        Arm plan as described in the module docstring.
    snapshots : int
        Number of configurations in the snapshot figures.

    Returns
    -------
    list of (str, callable)
        File stem and a function of no arguments returning the figure:
        ``torques``, ``joint_angles``, ``arm_snapshots`` and the beam's
        figures prefixed ``beam_``.

    Raises
    ------
    ValueError
        If the shapes of the plan's arrays do not fit together; checked
        here, so a bad plan fails before any file is written rather than
        after the first figures.
    """
    _arm_arrays(plan)
    # The beam's own figures, as for a beam alone: its s = 0 is the
    # clamp C, its actuation the force and torque of the hub on it.
    beam = [(f"beam_{name}", build) for name, build in continuum_figures(plan.beam, snapshots)]
    return [
        ("torques", lambda: torques_figure(plan)),
        ("joint_angles", lambda: joint_angles_figure(plan)),
        ("arm_snapshots", lambda: arm_snapshots_figure(plan, snapshots)),
    ] + beam


# the family's interface (see :func:`ffcontrol.viz.plots.figure_builders`)
figures, actuation, snapshots = arm_figures, torques_figure, arm_snapshots_figure


def size(kind, dim, body=None):
    """Figure size (w, h) [in] of a figure ``kind`` for an arm (``dim`` must be 2).

    The size every figure family offers by this name; it is :func:`figure_size`.

    Parameters
    ----------
    kind : {"torques", "joint_angles", "snapshots"}
        Which figure.
    dim : int
        Spatial dimension d of the plan; an arm is planar (2).
    body : str, optional
        Not used: every plan of this family has the same sizes.

    Returns
    -------
    tuple of float
        (width, height) in inches.

    Raises
    ------
    ValueError
        If ``kind`` is unknown or ``dim`` is not 2.
    """
    return figure_size(kind, dim)
