"""The markdown of the bench's sections about the methods: the discrete examples' routes, the
linear solve of a Newton step, the bar's accuracy, the reverse Courant condition and the reference
values."""

from __future__ import annotations

from ffcontrol.bench.tables import _fmt, _short, _table


def md_discrete(routes, forward):
    """The discrete examples' section: the sequential routes against the exact inverses, and the forward checks.

    Parameters
    ----------
    routes, forward : list of dict
        The rows of :func:`~ffcontrol.bench.method_studies.run_discrete`.

    Returns
    -------
    list of str
        The lines of the section's markdown: a caption and a table for the routes, and for the forward checks.
    """
    out = [
        "The sequential BDF2 route on the servo-constrained DAE against the exact inverse (flat inverse of "
        "the crane, normal-form inverse of the carriage); *error*: max difference of the force F, relative "
        "to its maximum; *step condition*: the largest condition number of a BDF2 step matrix:",
        "",
    ]
    out += _table(
        ["example", "route", "index", "steps", "error", "order", "step condition"],
        [
            (
                r["example"],
                r["route"],
                _fmt(r["index"], "d"),
                r["steps"],
                _fmt(r["error"], ".2e") if not r["failed"] else f"failed: {_short(r['failed'], 60)}",
                _fmt(r["error_order"], ".2f"),
                _fmt(r["step_condition"], ".1e"),
            )
            for r in routes
        ],
    )
    out += [
        "",
        "Forward check of the exact inverse in other coordinates, driven by the planned actuation "
        "(linear between the time nodes):",
        "",
    ]
    out += _table(
        ["example", "steps", "model", "integrator", "tracking error [m]", "order"],
        [
            (
                r["example"],
                r["steps"],
                r["model"],
                r["integrator"],
                f"{r['tracking_error_m']:.2e}",
                _fmt(r["tracking_error_m_order"], ".2f"),
            )
            for r in forward
        ],
    )
    return out


def md_repeat(rows, repeat):
    """The section of repeat plans: a second plan of the same model and mesh with another path.

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`~ffcontrol.bench.method_studies.run_repeat`.
    repeat : int
        Fresh processes per case, as the caption tells.

    Returns
    -------
    list of str
        The lines of the section's markdown: the caption and the table.
    """
    from ffcontrol.bench.cases import REPEAT_TARGET

    met = sum(r["met"] for r in rows)
    out = [
        "A `ffcontrol.Planner` plans the example in a fresh process (*first*, imports excluded), then the "
        "same model and mesh on another path (*second*, the change in the table): the model's functions, "
        "its static equilibrium and the mesh checks are reused. Median of "
        f"{repeat} fresh processes; target: second at most {REPEAT_TARGET:g} x first ({met} of {len(rows)} met).",
        "",
    ]
    out += _table(
        ["case", "mesh", "second path", "first [s]", "second [s]", "second / first", "met"],
        [
            (
                r["case"],
                r["mesh"],
                f"`{r['change']}`",
                f"{r['first_s']:.3f}",
                f"{r['wall_s']:.3f}",
                f"{r['ratio']:.2f}",
                "met" if r["met"] else "missed",
            )
            for r in rows
        ],
    )
    return out


def md_march(rows, repeat):
    """The section of one linear solve of a Newton step: the block march against the sparse LU.

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`~ffcontrol.bench.method_studies.run_march`.
    repeat : int
        Timed solves per solver, as the caption tells.

    Returns
    -------
    list of str
        The lines of the section's markdown: the caption and the table.
    """
    out = [
        "One linear solve of the first Newton step of the simultaneous solver (the Jacobian at the start), "
        f"median of {repeat} in the bench's process. The march reuses the block orderings it builds at its "
        "first factorisation, as every later Newton step does (*march, first*: that first solve); the sparse "
        "LU is SuperLU with COLAMD. *difference*: max |x_march - x_LU| / max |x_LU|.",
        "",
    ]
    out += _table(
        [
            "case",
            "mesh",
            "unknowns",
            "Jacobian nonzeros",
            "march [s]",
            "march, first [s]",
            "sparse LU [s]",
            "LU factor nonzeros",
            "difference",
        ],
        [
            (
                r["case"],
                r["mesh"],
                r["unknowns"],
                r["jacobian_nonzeros"],
                f"{r['march_s']:.4f}",
                f"{r['march_first_s']:.4f}",
                f"{r['lu_s']:.3f}",
                f"{r['lu_factor_nonzeros'] / 1e6:.1f} M",
                f"{r['difference']:.1e}",
            )
            for r in rows
        ],
    )
    return out


def md_accuracy(rows):
    """The section of the bar's accuracy: the errors against (2.22) and their orders.

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`~ffcontrol.bench.method_studies.run_accuracy`.

    Returns
    -------
    list of str
        The lines of the section's markdown: the caption and the table.
    """
    out = [
        "Error of the applied force against the analytic solution (2.22), relative to its maximum, at the "
        "time nodes; meshes n_s x 4 n_s on [0, 4] s (c h_t / h_s = 1) and the thesis's mesh; *order*: "
        "log2 of the ratio of successive errors; *extrapolated*: `solver.extrapolate = true`, the plan and "
        "the plan on the mesh refined twice combined by Richardson extrapolation (its unknowns are the "
        "scene's mesh's; the refined plan has four times as many).",
        "",
    ]
    out += _table(
        ["trajectory", "plan", "mesh", "unknowns", "Newton its", "max error", "order", "RMS error", "RMS order"],
        [
            (
                r["trajectory"],
                r["plan"],
                r["mesh"],
                r["unknowns"],
                r["newton_iterations"],
                f"{r['max_error']:.2e}",
                _fmt(r["max_error_order"], ".2f"),
                f"{r['rms_error']:.2e}",
                _fmt(r["rms_error_order"], ".2f"),
            )
            for r in rows
        ],
    )
    return out


def md_courant(rows):
    """The section of the reverse Courant condition: the estimate, the mesh check and the result.

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`~ffcontrol.bench.method_studies.run_courant`; the caption takes the limit of
        the amplification from the first.

    Returns
    -------
    list of str
        The lines of the section's markdown: the caption and the table.
    """
    limit = rows[0]["limit"] if rows else None
    out = [
        "The planner's estimate of the amplification of the fastest temporal modes from s = L to s = 0, "
        f"its mesh check (refuses above {_fmt(limit, 'g')}), and what the simultaneous solver "
        "(`solver.method = 'stfem'`) gives when the check is switched off (`checks.mesh = false`).",
        "",
    ]
    out += _table(
        ["case", "mesh", "min c h_t / h_s", "elements below 1/2", "estimated amplification", "mesh check", "result"],
        [
            (
                r["case"],
                r["mesh"],
                f"{r['min_courant']:.2f}",
                f"{r['below_half']} of {r['elements']}",
                f"{r['amplification']:.2g}",
                r["check"],
                r["result"],
            )
            for r in rows
        ],
    )
    return out


def md_values(equilibria, counts):
    """The section of the other measured values: static equilibria, travel times and unknown counts.

    Parameters
    ----------
    equilibria, counts : list of dict
        The two lists of rows of :func:`~ffcontrol.bench.method_studies.run_values`.

    Returns
    -------
    list of str
        The lines of the section's markdown: a caption and a table for the equilibria, and for the unknown counts.
    """
    out = [
        "Static equilibrium (the initial state) and the wave travel time from s = L to s = 0 along it; "
        "*continuum*: the equilibrium length int v(N(s)) ds by Gauss-Legendre quadrature; *thesis*: the "
        "published value.",
        "",
    ]
    out += _table(
        [
            "example",
            "elements",
            "l(0) [m]",
            "l(0), continuum [m]",
            "l(0), thesis [m]",
            "travel time [s]",
            "travel time, 16x the elements [s]",
        ],
        [
            (
                r["example"],
                r["elements"],
                f"{r['length_m']:.5f}",
                f"{r['continuum_length_m']:.5f}",
                _fmt(r["thesis_length_m"], "g"),
                f"{r['travel_time_s']:.4f}",
                f"{r['travel_time_fine_s']:.4f}",
            )
            for r in equilibria
        ],
    )
    out += [
        "",
        "Unknowns of the space-time system (positions and velocities at every node after the first time "
        "line, and the actuation) against the counts the thesis gives:",
        "",
    ]
    out += _table(
        ["example", "mesh", "unknowns", "thesis", "the thesis's count"],
        [(r["example"], r["mesh"], r["unknowns"], r["thesis"], r["convention"]) for r in counts],
    )
    return out


def md_degree(rows):
    """The section of the space-time elements of higher degree: errors, orders and the march.

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`~ffcontrol.bench.method_studies.run_degree`.

    Returns
    -------
    list of str
        The lines of the section's markdown: the caption and the table.
    """
    out = [
        "The analytic bar (c = L = 1) moved by a polynomial step of smoothness 5 from 1 s to 3 s, window "
        "[0, 6] s, meshes n x 3 n (c h_t / h_s = 2 with the element sizes), tensor-product Lagrange "
        "elements of the degrees given (space x time) with the thesis's Galerkin weights, solved by the "
        "simultaneous Newton (`flexible/spacetime/lagrange.py`). *determined*: the actuation's error on "
        "[0, 5] s, where the data determine the solution; *whole*: on [0, 6] s; *march*: growth per element "
        "of the fastest-growing temporal mode marching along s (periodic analysis) at this Courant number.",
        "",
    ]
    out += _table(
        ["degree", "mesh", "unknowns", "solve [s]", "determined error", "order", "whole error", "order", "march"],
        [
            (
                r["degree"],
                r["mesh"],
                r["unknowns"],
                f"{r['solve_s']:.3f}",
                "failed" if r["failed"] else _fmt(r["determined_error"], ".2e"),
                _fmt(r["determined_error_order"], ".2f"),
                "failed" if r["failed"] else _fmt(r["whole_error"], ".2e"),
                _fmt(r["whole_error_order"], ".2f"),
                f"{r['amplification']:.3f}",
            )
            for r in rows
        ],
    )
    return out
