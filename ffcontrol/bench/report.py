"""The bench's report besides its tables: the work-precision plot, the CSV files, and the sections
written between the ``<!-- bench:NAME -->`` markers of a document."""

from __future__ import annotations

import csv

import numpy as np


# ----------------------------------------------------------------------------- plot


def _plot(rows, path):
    """One panel per case: every method's actuation error against the plan's wall time, and the
    Exudyn tracking error of the default method (dotted)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullFormatter

    cases = sorted({r["case"] for r in rows})
    cols = 2
    nrows = -(-len(cases) // cols)
    fig = Figure(figsize=(11, 4.2 * nrows))
    FigureCanvasAgg(fig)
    colours = {
        "stfem-recursive": "tab:blue",
        "stfem-march": "tab:orange",
        "stfem-direct": "tab:green",
        "moc": "tab:red",
        "sequential-dae": "tab:purple",
        "optimal-control": "tab:brown",
        "stfem-extrapolated": "tab:cyan",
    }
    marks = {
        "stfem-recursive": "o-",
        "stfem-march": "s--",
        "stfem-direct": "d:",
        "moc": "v-.",
        "sequential-dae": "x--",
        "optimal-control": "P:",
        "stfem-extrapolated": "*-",
    }
    for k, case in enumerate(cases):
        ax = fig.add_subplot(nrows, cols, k + 1)
        sel_case = [r for r in rows if r["case"] == case]
        for method in [m for m in colours if any(r["method"] == m for r in sel_case)]:
            sel = [r for r in sel_case if r["method"] == method]
            sel = [r for r in sel if np.isfinite(r["error"])]  # a run-away baseline has no error to draw
            if sel:
                ax.loglog(
                    [r["wall_s"] for r in sel],
                    [max(r["error"], 1e-16) for r in sel],
                    marks[method],
                    color=colours[method],
                    label=method,
                )
        tracked = [r for r in sel_case if r["tracking_error_m"] is not None]
        if tracked:
            ax.loglog(
                [r["wall_s"] for r in tracked],
                [r["tracking_error_m"] for r in tracked],
                "^:",
                color="0.4",
                label=f"{tracked[0]['method']}: tracking error [m] (Exudyn)",
            )
        ax.set_title(f"{case} (error against the {sel_case[0]['error_kind']})", fontsize=10)
        ax.set_xlabel("wall time of the plan [s]")
        ax.set_ylabel("relative max error of u")
        ax.grid(True, which="both", alpha=0.3)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.legend(fontsize=7)
    fig.suptitle("ffcontrol work-precision: error against run time (median wall time, fresh processes)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


# ----------------------------------------------------------------------------- docs


def _markers(name):
    return f"<!-- bench:{name} -->", f"<!-- /bench:{name} -->"


def marker_problems(text, names):
    """Why ``text`` cannot take the sections ``names`` (one message per section), or an empty list.

    Parameters
    ----------
    text : str
        The document that is to receive the sections.
    names : iterable of str
        Section names; each needs exactly one ``<!-- bench:NAME -->`` ... ``<!-- /bench:NAME -->`` pair,
        the opening marker first.

    Returns
    -------
    list of str
        One message for each section whose markers are missing, repeated or in the wrong order, to
        follow the document's name; empty when every section can be written.
    """
    problems = []
    for name in names:
        start, end = _markers(name)
        if text.count(start) != 1 or text.count(end) != 1:
            problems.append(f"needs exactly one {start} ... {end} pair")
        elif text.index(start) > text.index(end):
            problems.append(f"has {end} before {start}")
    return problems


def replace_blocks(text, blocks):
    """Replace the text between each section's markers by its block; the rest of ``text`` is kept.

    Parameters
    ----------
    text : str
        A document with one ``<!-- bench:NAME -->`` ... ``<!-- /bench:NAME -->`` pair per block.
    blocks : dict of str to str
        Section name -> markdown.

    Returns
    -------
    str
    """
    for name, body in blocks.items():
        start, end = _markers(name)
        i, j = text.index(start) + len(start), text.index(end)
        text = text[:i] + "\n" + body.strip("\n") + "\n" + text[j:]
    return text


# ----------------------------------------------------------------------------- csv


def _write_csv(path, rows):
    if rows:
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]), extrasaction="ignore")
            w.writeheader()
            w.writerows(rows)
