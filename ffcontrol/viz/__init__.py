"""Figures of feedforward plans (actuation, rope snapshots, stretch).

Figures are drawn on Agg canvases without ``pyplot``, so they can be
written on headless machines; see :mod:`ffcontrol.viz.plots`.
"""

from ffcontrol.viz.plots import write_plots

__all__ = ["write_plots"]
