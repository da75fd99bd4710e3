"""The bench's report: the markdown of every section, the work-precision plot, the CSV files, and
the sections written between the ``<!-- bench:NAME -->`` markers of a document."""

from __future__ import annotations

import csv

import numpy as np

from ffcontrol.bench.cases import BASELINE_MAX_ELEMENTS, DIRECT_MAX_UNKNOWNS, FORWARD_FACTORS, FORWARD_REFERENCE


# ----------------------------------------------------------------------------- markdown


def _fmt(v, spec):
    return "—" if v is None else format(v, spec)


def _short(text, n):
    """``text`` cut at a word boundary to at most ``n`` characters (marked by an ellipsis)."""
    text = " ".join(text.split())
    return text if len(text) <= n else text[:n].rsplit(" ", 1)[0] + " …"


def _table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    # a cell holding "|" (a message, a norm) would split its column
    out += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
    return out


def md_machine(m):
    load = m["load_average_1min_at_start"]
    rows = [
        ("CPU", m["cpu"]),
        ("memory", _fmt(m["memory_gb"], ".1f") + " GB"),
        ("Python", m["python"]),
        ("libraries", m["libraries"]),
        ("command", f"`{m['command']}`"),
        ("date", m["date"]),
        ("load average (1 min) at the start", _fmt(load, ".2f")),
        ("run time of the whole bench", _fmt(None if m["run_s"] is None else m["run_s"] / 60, ".1f") + " min"),
    ]
    return _table(["", ""], rows)


def md_targets(targets, repeat):
    met = sum(r["met"] for r in targets)
    out = [
        f"Median of {repeat} runs, each a fresh process whose first call is timed, after the imports of "
        "the Python packages it needs. *wall* is `plan()` (static equilibrium, checks, assembly and Newton), "
        "`plan_transport()` for Ex. 5.3 (*Newton*: the rope solves), `plan_arm()` for the arm (the whole "
        "cascade; *Newton*: the beam's), the planners of the membrane and of the discrete examples, or, for "
        "the `_verify` cases, `verify()` at the scene's default settings after an untimed plan in the same "
        "process. *peak RSS* is the whole process (`VmHWM`); *RSS after imports* is the process before the "
        f"timed call. {met} of {len(targets)} targets met.",
        "",
    ]
    out += _table(
        [
            "case",
            "mesh",
            "unknowns",
            "Newton its",
            "wall [s]",
            "Newton [s]",
            "peak RSS [MB]",
            "RSS after imports [MB]",
            "tracking error [m]",
            "target [s]",
            "memory target [MB]",
            "met",
        ],
        [
            (
                r["case"],
                r["mesh"],
                r["unknowns"],
                r["iterations"],
                f"{r['wall_s']:.3f}",
                _fmt(r["solve_s"], ".3f"),
                f"{r['peak_rss_mb']:.0f}",
                f"{r['base_rss_mb']:.0f}",
                _fmt(r["tracking_error_m"], ".2e"),
                f"< {r['target_s']:g}",
                f"< {r['memory_target_mb']}",
                "met" if r["met"] else "missed",
            )
            for r in targets
        ],
    )
    return out


def md_study(rows, repeat, image, baselines):
    methods = "the sequential baselines join the bar" if baselines else "without the sequential baselines"
    out = [
        f"![error against run time]({image})",
        "",
        f"Median of {repeat} fresh processes per row ({methods}, up to {BASELINE_MAX_ELEMENTS} elements). "
        "*error*: relative max error of the applied actuation at the time nodes; *tracking error*: max "
        f"|x(L,t) - gamma(t)| of an Exudyn simulation with {FORWARD_REFERENCE[0]}x the plan's elements and "
        f"{FORWARD_REFERENCE[1]}x its steps. *stfem-direct* runs up to {DIRECT_MAX_UNKNOWNS} unknowns.",
        "",
    ]
    out += _table(
        [
            "case",
            "method",
            "mesh",
            "unknowns",
            "Newton its",
            "wall [s]",
            "peak RSS [MB]",
            "error",
            "error against",
            "tracking error [m]",
        ],
        [
            (
                r["case"],
                r["method"],
                r["mesh"],
                r["unknowns"],
                r["newton_iterations"],
                f"{r['wall_s']:.3f}",
                f"{r['peak_rss_mb']:.0f}",
                _fmt(r["error"], ".2e"),
                r["error_kind"],
                _fmt(r["tracking_error_m"], ".2e"),
            )
            for r in rows
        ],
    )
    return out


def md_scaling(fit_rows, scaling_rows, repeat):
    out = [
        "Log-log fit of run time against space-time nodes over the finest levels spanning at least 16x "
        "the nodes (*solve*: the Newton loop or the slab march alone):",
        "",
    ]
    out += _table(
        ["case", "method", "meshes", "node ratio", "exponent, wall", "exponent, solve", "peak RSS finest [MB]"],
        [
            (
                r["case"],
                r["method"],
                f"{r['from']} .. {r['to']}",
                f"{r['node_ratio']:.1f}",
                f"{r['exponent_wall']:.2f}",
                f"{r['exponent_solve']:.2f}",
                f"{r['peak_rss_mb_finest']:.0f}",
            )
            for r in fit_rows
        ],
    )
    if scaling_rows:
        out += [
            "",
            f"The rows of the fit (median of {repeat} fresh processes; *of it the plan*: peak RSS minus "
            "the RSS after imports):",
            "",
        ]
        out += _table(
            ["case", "method", "mesh", "unknowns", "wall [s]", "solve [s]", "peak RSS [MB]", "of it the plan [MB]"],
            [
                (
                    r["case"],
                    r["method"],
                    r["mesh"],
                    r["unknowns"],
                    f"{r['wall_s']:.3f}",
                    f"{r['solve_s']:.3f}",
                    f"{r['peak_rss_mb']:.0f}",
                    f"{r['peak_rss_mb'] - r['base_rss_mb']:.0f}",
                )
                for r in scaling_rows
            ],
        )
    return out


def md_stability(rows):
    out = [
        "Each case plans or is refused with a reason, in the bench's process; *ratio* is the change of the "
        "actuation per change of the path for noisy data, N/m (Hadamard stability at this mesh):",
        "",
    ]
    out += _table(
        ["case", "result", "Newton its per slab", "wall [s]", "least stretch", "ratio", "reason"],
        [
            (
                r["case"],
                r["result"],
                _fmt(r["newton"], "d"),
                f"{r['wall_s']:.3f}",
                _fmt(r["min_stretch"], ".5g"),
                _fmt(r["ratio"], ".3g"),
                r["reason"],
            )
            for r in rows
        ],
    )
    return out


def md_forward(rows, repeat):
    out = [
        "For each plan (the recursive solver), its tracking error is measured with an accurate forward "
        f"model ({FORWARD_REFERENCE[0]}x its elements, {FORWARD_REFERENCE[1]}x its steps); then Exudyn chains "
        f"with k = {', '.join(map(str, FORWARD_FACTORS))} times the plan's elements and steps, driven by the "
        "same actuation, are timed until one is at least as accurate. The plan and the forward "
        f"simulations are both timed warm in the bench's process, median of {repeat} calls after an "
        "untimed first one (so these plan times differ from the fresh-process times above). The "
        "interpolated columns estimate the forward cost at exactly the plan's error (log-log between the "
        "last two chains).",
        "",
    ]
    out += _table(
        [
            "case",
            "plan mesh",
            "plan wall [s]",
            "plan tracking error [m]",
            "forward elements x steps",
            "forward error [m]",
            "forward wall [s]",
            "ratio plan / forward",
            "forward wall at the plan's error, interpolated [s]",
            "ratio, interpolated",
        ],
        [
            (
                r["case"],
                r["plan_mesh"],
                f"{r['plan_wall_s']:.3f}",
                f"{r['tracking_error_m']:.2e}",
                f"{r['forward_elements']} x {r['forward_steps']}",
                f"{r['forward_error_m']:.2e}" + ("" if r["matched"] else " (not matched)"),
                f"{r['forward_wall_s']:.3f}",
                f"{r['ratio']:.2f}",
                f"{r['forward_wall_interpolated_s']:.3f}",
                f"{r['ratio_interpolated']:.2f}",
            )
            for r in rows
        ],
    )
    return out


def md_membrane(rows, forward, repeat):
    out = [
        f"Plans of `ex4_31_membrane` on n x n x n_t meshes (fresh processes, median of {repeat}; the "
        "refinements without the mesh check; the thesis's mesh is the target case). *LU "
        "factorisations*: the chord Newton keeps one sparse LU while convergence is fast enough; "
        "*traction change*: largest change of the traction from the previous row, at that row's time "
        "nodes; *edge deviation*: largest distance of the prescribed edge from its target (the edge's "
        "shape is prescribed only in two moments); *order*: its rate against n where space and time are "
        "refined together.",
        "",
    ]
    out += _table(
        [
            "mesh",
            "unknowns",
            "Newton its",
            "LU factorisations",
            "Jacobian nonzeros",
            "wall [s]",
            "Newton [s]",
            "peak RSS [MB]",
            "peak traction [N/m]",
            "max Green strain",
            "traction change [N/m]",
            "edge deviation [m]",
            "order",
        ],
        [
            (
                r["mesh"],
                r["unknowns"],
                r["iterations"],
                r["factorisations"],
                r["jacobian_nonzeros"],
                f"{r['wall_s']:.3f}",
                _fmt(r["solve_s"], ".3f"),
                f"{r['peak_rss_mb']:.0f}",
                f"{r['peak_traction_N_per_m']:.3g}",
                f"{r['max_green_strain']:.3g}",
                _fmt(r["traction_change_N_per_m"], ".3g"),
                f"{r['edge_deviation_m']:.2e}",
                _fmt(r["edge_deviation_order"], ".2f"),
            )
            for r in rows
        ],
    )
    out += [
        "",
        f"Forward check of the {forward['mesh']} plan ({forward['source']}; `verify()` timed as in the targets):",
        "",
    ]
    out += _table(
        [
            "plan mesh",
            "forward model",
            "steps",
            "max edge tracking error [m]",
            "during the motion [m]",
            "relative to the path",
            "wall [s]",
        ],
        [
            (
                forward["mesh"],
                forward["forward_model"],
                forward["forward_steps"],
                f"{forward['tracking_error_m']:.2e}",
                _fmt(forward.get("tracking_during_motion_m"), ".2e"),
                f"{forward['tracking_relative']:.2e}",
                f"{forward['wall_s']:.3f}",
            )
        ],
    )
    return out


def md_discrete(routes, forward):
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


def md_march(rows, repeat):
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
    out = [
        "Error of the applied force against the analytic solution (2.22), relative to its maximum, at the "
        "time nodes; meshes n_s x 4 n_s on [0, 4] s (c h_t / h_s = 1) and the thesis's mesh; *order*: "
        "log2 of the ratio of successive errors.",
        "",
    ]
    out += _table(
        ["trajectory", "mesh", "unknowns", "Newton its", "max error", "order", "RMS error", "RMS order"],
        [
            (
                r["trajectory"],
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
    }
    marks = {
        "stfem-recursive": "o-",
        "stfem-march": "s--",
        "stfem-direct": "d:",
        "moc": "v-.",
        "sequential-dae": "x--",
        "optimal-control": "P:",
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
    """Why ``text`` cannot take the sections ``names`` (one message per section), or an empty list."""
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
