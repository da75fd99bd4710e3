"""Figures of a feedforward plan, by the plan's kind.

A rope or planar beam gets its actuation, snapshots and stretch
(:mod:`ffcontrol.viz.continuum_figures`), a cooperative transport five
figures of the body and its four ropes
(:mod:`ffcontrol.viz.transport_figures`), a rotational arm its torques,
joint angles and snapshots plus the figures of its beam
(:mod:`ffcontrol.viz.arm_figures`).  What each family reads from a plan
is described in its module; a plan without a ``kind`` is a rope.

:func:`write_plots` writes every figure of a plan as PNG;
:func:`actuation_figure` and :func:`snapshots_figure` build the actuation
and the configurations of a plan of any of these kinds (the torques and
the arm snapshots of an arm), and :func:`plot_actuation` and
:func:`plot_snapshots` write them.  All figures are built on an Agg
canvas (:mod:`ffcontrol.viz.figure_tools`), so nothing touches the global
state of ``pyplot``.
"""

import importlib
import pathlib
import types
from typing import NamedTuple
from collections.abc import Callable

from ffcontrol.viz.figure_tools import save_figure

__all__ = [
    "actuation_figure",
    "figure_builders",
    "figure_size",
    "plot_actuation",
    "plot_snapshots",
    "snapshots_figure",
    "write_plots",
]


class _Family(NamedTuple):
    """The figures of one family of plan kinds."""

    figures: Callable  # (plan, snapshots) -> [(file stem, builder)]
    actuation: Callable  # plan -> Figure
    snapshots: Callable  # (plan, count) -> Figure
    size: Callable  # (figure kind, dim, plan kind) -> (w, h) [in]


def _family(plan):
    """The figure family of a plan's kind (:attr:`ffcontrol.kinds.Kind.figure_family`); a rope's
    for a plan without a kind, or with one no kind is registered under (whose figures refuse it)."""
    from ffcontrol import kinds

    kind = kinds.of(plan, fallback="rope")
    module = importlib.import_module(kind.figure_family)
    return _Family(module.figures, module.actuation, module.snapshots, module.size)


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
        (width, height) in inches; times
        :data:`~ffcontrol.viz.figure_tools.DPI` gives the pixel size of the
        written PNG.

    Raises
    ------
    ValueError
        If `kind`, `dim` or `body` is unknown, a beam or an arm is not
        planar or a transport not spatial.
    """
    return _family(types.SimpleNamespace(kind=body)).size(kind, dim, body)


def actuation_figure(plan):
    """Figure of the actuation of a plan over time.

    Parameters
    ----------
    plan : object
        Plan as described in the module docstring.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas: the applied forces (and torque) of a
        rope or beam, the forces at the rope tops of a transport, the
        motor torques of an arm.

    Raises
    ------
    ValueError
        If the plan is of none of these kinds or the shapes of its arrays
        do not fit together.
    """
    return _family(plan).actuation(plan)


def snapshots_figure(plan, count=9):
    """Figure of the configurations of a plan at several times.

    Parameters
    ----------
    plan : object
        Plan as described in the module docstring.
    count : int, optional
        Number of configurations; the first and last time node are always
        included, and fewer are drawn if the plan has fewer time nodes (an
        arm's are spaced along its motion and may be fewer still).

    Returns
    -------
    matplotlib.figure.Figure
        The figure, on an Agg canvas: the rope or beam, the body and its
        ropes of a transport, the whole arm.

    Raises
    ------
    ValueError
        If the plan is of none of these kinds or the shapes of its arrays
        do not fit together.
    """
    return _family(plan).snapshots(plan, count)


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


def figure_builders(plan, snapshots):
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
    return _family(plan).figures(plan, snapshots)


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
    return [save_figure(build(), directory / f"{name}.png") for name, build in figure_builders(plan, snapshots)]
