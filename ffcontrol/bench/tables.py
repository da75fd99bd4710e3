"""The markdown of the bench's sections about the plans' runs: the machine, the targets, the
work-precision and scaling studies, the stability suite, the forward comparison and the membrane; and
the cells and tables every section is written with."""

from __future__ import annotations

import numpy as np

from ffcontrol.bench.cases import BASELINE_MAX_ELEMENTS, DIRECT_MAX_UNKNOWNS, FORWARD_FACTORS, FORWARD_REFERENCE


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
    """The section of the machine and the run: a two-column table.

    Parameters
    ----------
    m : dict
        What :func:`~ffcontrol.bench.studies.machine` returns, with ``run_s`` set.

    Returns
    -------
    list of str
        The lines of the section's markdown: the table.
    """
    load = m["load_average_1min_at_start"]
    rows = [
        ("CPU", m["cpu"]),
        ("memory", _fmt(m["memory_gb"], ".1f") + " GB"),
        ("Python", m["python"]),
        ("libraries", m["libraries"]),
        ("command", f"`{m['command']}`"),
        ("models' CasADi functions", m.get("compile", "interpreted")),
        ("date", m["date"]),
        ("load average (1 min) at the start", _fmt(load, ".2f")),
        ("run time of the whole bench", _fmt(None if m["run_s"] is None else m["run_s"] / 60, ".1f") + " min"),
    ]
    return _table(["", ""], rows)


def md_targets(targets, repeat):
    """The section of the targets: each case's run time and peak memory against its targets.

    Parameters
    ----------
    targets : list of dict
        The rows of :func:`~ffcontrol.bench.studies.run_targets`; the caption counts the targets met.
    repeat : int
        Fresh processes per case, as the caption tells.

    Returns
    -------
    list of str
        The lines of the section's markdown: the caption and the table.
    """
    met = sum(r["met"] for r in targets)
    out = [
        f"Median of {repeat} runs, each a fresh process whose first call is timed, after the imports of "
        "the Python packages it needs. *wall* is `plan()` (static equilibrium, checks, assembly and Newton), "
        "`plan_transport()` for Ex. 5.3 (*Newton*: the rope solves), `plan_arm()` for the arm (the whole "
        "cascade; *Newton*: the beam's), the planners of the membrane and of the discrete examples, or, for "
        "the `_verify` cases, `verify()` at the scene's default settings after an untimed plan in the same "
        "process. A `_command` case times the whole `python -m ffcontrol plan` process from its start to its "
        "exit (the interpreter, every import, the scene, the plan and its files), as a user waits for it; its "
        "*Newton* is the solve inside it and its *peak RSS* the child's own. `moc_fixed_cost` is a plan of the "
        "method of characteristics on a 4 x 8 mesh, the import of the method's modules included: what such a plan "
        "costs beyond its nodes. *peak RSS* is the whole process (`VmHWM`); *RSS after imports* is the process "
        f"before the timed call. {met} of {len(targets)} targets met.",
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
                _fmt(r["base_rss_mb"], ".0f"),
                _fmt(r["tracking_error_m"], ".2e"),
                f"< {r['target_s']:g}",
                f"< {r['memory_target_mb']}",
                "met" if r["met"] else "missed",
            )
            for r in targets
        ],
    )
    return out


def md_hardware(targets, machine):
    """The section of the distance to the hardware: each space stepping's counted work against the peaks.

    Parameters
    ----------
    targets : list of dict
        The rows of :func:`~ffcontrol.bench.studies.run_targets`; those with counted work are shown.
    machine : dict
        What :func:`~ffcontrol.bench.studies.machine` returns (its ``peaks``).

    Returns
    -------
    list of str
        The lines of the section's markdown: the caption and the table.
    """
    peaks = machine["peaks"]
    out = [
        f"This machine's numpy reaches {peaks['gemm_gflops']:.1f} GFLOP/s in a 1000 x 1000 matrix product and "
        f"{peaks['copy_gbs']:.1f} GB/s (read plus write) in a 128 MB copy (best of 3). The space stepping's work "
        "is counted from its operations (`ffcontrol.bench.work.counted_work`): per Newton step the slab kernel "
        "with and without its Jacobian (CasADi instructions per time element times the elements), the banded "
        "LU and its solve; per slab one more kernel evaluation. It is an estimate of the dominant work: a CasADi "
        "instruction is not always an arithmetic operation, and what a slab does besides (its start, the contact "
        "forces, the checks) is not counted. *wall* is the target's median above.",
        "",
    ]
    rows = [r for r in targets if r.get("work_flops")]
    out += _table(
        [
            "case",
            "mesh",
            "wall [s]",
            "counted work [Mflop]",
            "GFLOP/s",
            "of the product",
            "traffic [MB]",
            "GB/s",
            "of the copy",
        ],
        [
            (
                r["case"],
                r["mesh"],
                f"{r['wall_s']:.3f}",
                f"{r['work_flops'] / 1e6:.1f}",
                f"{r['work_flops'] / r['wall_s'] / 1e9:.3f}",
                f"{100 * r['work_flops'] / r['wall_s'] / 1e9 / peaks['gemm_gflops']:.2f} %",
                f"{r['work_bytes'] / 1e6:.0f}",
                f"{r['work_bytes'] / r['wall_s'] / 1e9:.2f}",
                f"{100 * r['work_bytes'] / r['wall_s'] / 1e9 / peaks['copy_gbs']:.1f} %",
            )
            for r in rows
        ],
    )
    return out


def md_study(rows, repeat, image, baselines):
    """The work-precision section: the plot, and every method's run time and error on every mesh.

    Parameters
    ----------
    rows : list of dict
        The study's rows, the first list of :func:`~ffcontrol.bench.studies.run_study`.
    repeat : int
        Fresh processes per row, as the caption tells.
    image : str
        The plot's path as the markdown links to it.
    baselines : bool
        Whether the sequential baselines were run, as the caption tells.

    Returns
    -------
    list of str
        The lines of the section's markdown: the plot, the caption and the table.
    """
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
    out += [
        "",
        f"Wall time of the default plan and of the extrapolated one to reach a relative error of "
        f"{TARGET_ERROR:.0e}, log-log interpolated between the rows around it (— where no two rows bracket "
        "it; the smallest error reached is given):",
        "",
    ]
    shown = ("stfem-recursive", "stfem-extrapolated")
    best = {}
    for r in rows:
        if r["method"] in shown and r["error"] is not None and np.isfinite(r["error"]):
            key = (r["case"], r["method"])
            best[key] = min(best.get(key, np.inf), r["error"])
    out += _table(
        ["case", "method", f"wall at {TARGET_ERROR:.0e} [s]", "faster than stfem-recursive", "smallest error"],
        [
            (
                case,
                method,
                _fmt(wall, ".3f"),
                "—" if wall is None or base is None else f"{base / wall:.1f}x",
                _fmt(best.get((case, method)), ".2e"),
            )
            for case, method, wall, base in time_to_error(rows, TARGET_ERROR)
            if method in shown
        ],
    )
    return out


#: the error at which the work-precision section compares the methods' run times
TARGET_ERROR = 1e-4


def time_to_error(rows, target):
    """Each case's and method's wall time to reach a relative actuation error, from its rows.

    Parameters
    ----------
    rows : list of dict
        The work-precision rows (``case``, ``method``, ``wall_s``, ``error``).
    target : float

    Returns
    -------
    list of (str, str, float or None, float or None)
        Case, method, the interpolated wall time, and the default method's (``stfem-recursive``).
    """
    import math

    def at(sel):
        sel = sorted(
            (r for r in sel if r["error"] is not None and math.isfinite(r["error"])), key=lambda r: r["wall_s"]
        )
        for a, b in zip(sel[:-1], sel[1:]):
            if (a["error"] - target) * (b["error"] - target) <= 0 and a["error"] != b["error"]:
                w = math.log(a["error"] / target) / math.log(a["error"] / b["error"])
                return math.exp((1 - w) * math.log(a["wall_s"]) + w * math.log(b["wall_s"]))
        return None

    out = []
    for case in dict.fromkeys(r["case"] for r in rows):
        methods = dict.fromkeys(r["method"] for r in rows if r["case"] == case)
        times = {m: at([r for r in rows if r["case"] == case and r["method"] == m]) for m in methods}
        out += [(case, m, times[m], times.get("stfem-recursive")) for m in methods]
    return out


def md_scaling(fit_rows, scaling_rows, repeat):
    """The section of the growth of run time and memory with the mesh.

    Parameters
    ----------
    fit_rows : list of dict
        The fits of :func:`~ffcontrol.bench.studies.scaling`.
    scaling_rows : list of dict
        The rows of :func:`~ffcontrol.bench.studies.run_scaling`, tabulated below the fits unless empty.
    repeat : int
        Fresh processes per row, as the caption tells.

    Returns
    -------
    list of str
        The lines of the section's markdown: the caption and the table of the fits, then those of the rows.
    """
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
    """The section of the stability suite: each case's plan or refusal.

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`~ffcontrol.bench.studies.run_stability`.

    Returns
    -------
    list of str
        The lines of the section's markdown: the caption and the table.
    """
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
    """The section of the inverse plans against the forward simulations as accurate as they are.

    Parameters
    ----------
    rows : list of dict
        The forward comparison, the second list of :func:`~ffcontrol.bench.studies.run_study`.
    repeat : int
        Timed calls per plan and forward simulation, as the caption tells.

    Returns
    -------
    list of str
        The lines of the section's markdown: the caption and the table.
    """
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
    """The membrane's section: its plans on refined meshes, and the forward check.

    Parameters
    ----------
    rows : list of dict
        The plans, the first result of :func:`~ffcontrol.bench.studies.run_membrane`.
    forward : dict
        The forward check, its second result.
    repeat : int
        Fresh processes per mesh, as the caption tells.

    Returns
    -------
    list of str
        The lines of the section's markdown: a caption and a table for the plans, and for the forward check.
    """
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
