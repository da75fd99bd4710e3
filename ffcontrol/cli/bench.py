"""``ffcontrol bench``: the command that runs :mod:`ffcontrol.bench`, imported only when it runs."""

from __future__ import annotations


def bench_command(args):
    """``ffcontrol bench``: measure every table of ``docs/performance.md``.

    Parameters
    ----------
    args : argparse.Namespace
        ``repeat``, ``out``, ``targets_only``, ``quick``, ``methods`` and ``docs``.

    Returns
    -------
    int
        0, whether or not every target was met (see :func:`ffcontrol.bench.main`).
    """
    from ffcontrol.bench import main as bench_main

    return bench_main(args)
