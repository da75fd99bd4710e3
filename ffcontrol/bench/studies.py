"""The bench's measurements of the plans' runs, one function per section: the target cases, the
work-precision and scaling studies, the forward comparison, the stability suite, the membrane, and the
machine they ran on."""

from __future__ import annotations

import datetime
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from ffcontrol import kinds

from ffcontrol.bench.cases import (
    BASELINE_MAX_ELEMENTS,
    BASELINES,
    CASE_COMPILE,
    CASES,
    DIRECT_MAX_UNKNOWNS,
    FORWARD_FACTORS,
    FORWARD_REFERENCE,
    MEMBRANE_TARGET,
    MEMORY_TARGET_MB,
    MEMORY_TARGETS_MB,
    METHODS,
    QUICK_SKIP,
    SCALING,
    STABILITY,
    STUDY,
    _load,
)
from ffcontrol.bench.tables import _short
from ffcontrol.bench.worker import _run_worker


def _median_time(call, repeat):
    """Median wall time of ``repeat`` calls (after the caller's untimed warm-up) and the last result."""
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = call()
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls), out


def run_targets(repeat, quick=False, workdir=None, log=print):
    """Each target case in fresh processes, reported as met or missed.

    Parameters
    ----------
    repeat : int
        Fresh processes per case; the medians are reported.
    quick : bool
        Leave out :data:`QUICK_SKIP`.
    workdir : str or pathlib.Path, optional
        Where the membrane target saves its traction for :func:`run_membrane`.
    log : callable

    Returns
    -------
    list of dict
        One row per case; ``met`` is true when both the wall time and the peak memory are below
        their targets.
    """
    rows = []
    for case, (stem, overrides, target, timed) in CASES.items():
        if quick and case in QUICK_SKIP:
            continue
        spec = {"stem": stem, "overrides": overrides, "timed": timed}
        if case in CASE_COMPILE:
            spec["compile"] = CASE_COMPILE[case]
        if workdir is not None and case == MEMBRANE_TARGET:  # the membrane study compares its traction
            spec["save"] = str(Path(workdir) / f"target_{case}.npz")
        r = _run_worker(spec, repeat)
        memory = MEMORY_TARGETS_MB.get(case, MEMORY_TARGET_MB)
        r.update(
            case=case,
            target_s=target,
            memory_target_mb=memory,
            save=spec.get("save"),
            met=bool(r["wall_s"] < target and r["peak_rss_mb"] < memory),
        )
        r.setdefault("tracking_error_m", None)
        r.setdefault("tracking_relative", None)
        rows.append(r)
        log(
            f"  {case:28s} {r['mesh']:>10s} {r['unknowns']:7d} unknowns, {r['wall_s']:.3f} s "
            f"(target < {target:g}), peak {r['peak_rss_mb']:.0f} MB (target < {memory}): "
            f"{'met' if r['met'] else 'missed'}"
        )
    return rows


def _actuation_error(t, u, t_ref, u_ref):
    """Max error of u against a reference at u's time nodes, relative to the reference's maximum."""
    ref = np.stack([np.interp(t, t_ref, u_ref[:, c]) for c in range(u.shape[1])], axis=1)
    return float(np.max(np.abs(u - ref)) / np.max(np.abs(u_ref)))


def _forward(scene, result, n, steps):
    """Exudyn forward simulation of a plan's actuation; returns (wall time, Verification)."""
    from ffcontrol.verify import verify

    t0 = time.perf_counter()
    v = verify(result, scene, elements=n, steps=steps)
    return time.perf_counter() - t0, v


def _nodes(mesh):
    ns, nt = (int(v) for v in mesh.split("x")[-2:])
    return (ns + 1) * (nt + 1)


def scaling(rows, span=16.0):
    """Exponent of run time against space-time nodes per (case, method): a log-log least-squares fit
    over the finest levels that span at least ``span`` times the nodes (all levels if fewer).

    Parameters
    ----------
    rows : list of dict
        Measured rows with ``case``, ``method``, ``mesh``, ``nodes``, ``wall_s``, ``solve_s`` and
        ``peak_rss_mb``, as :func:`run_scaling` and :func:`run_study` give them.
    span : float
        The least ratio of the finest level's nodes to those of the coarsest level fitted.

    Returns
    -------
    list of dict
        One row per (case, method) with at least two levels: the first and last mesh fitted
        (``from``, ``to``), their ``node_ratio``, the exponents of the wall time and of the solve time
        (``exponent_wall``, ``exponent_solve``) and the peak memory of the finest level [MB].
    """
    out = []
    for case, method in sorted({(r["case"], r["method"]) for r in rows}):
        sel = sorted((r for r in rows if r["case"] == case and r["method"] == method), key=lambda r: r["nodes"])
        if len(sel) < 2:
            continue
        k = len(sel) - 2
        while k > 0 and sel[-1]["nodes"] / sel[k]["nodes"] < span:
            k -= 1
        use = sel[k:]
        x = np.log([r["nodes"] for r in use])
        fit = {key: float(np.polyfit(x, np.log([r[key] for r in use]), 1)[0]) for key in ("wall_s", "solve_s")}
        out.append(
            {
                "case": case,
                "method": method,
                "from": use[0]["mesh"],
                "to": use[-1]["mesh"],
                "node_ratio": use[-1]["nodes"] / use[0]["nodes"],
                "exponent_wall": fit["wall_s"],
                "exponent_solve": fit["solve_s"],
                "peak_rss_mb_finest": use[-1]["peak_rss_mb"],
            }
        )
    return out


def run_scaling(repeat, config=None, log=print):
    """Run time and peak memory of each method on growing meshes (no error measurement).

    Parameters
    ----------
    repeat : int
        Fresh processes per row; the medians are reported.
    config : dict, optional
        Case -> ``stem`` (the example), ``levels`` (the (n_s, n_t) meshes) and ``methods`` (keys of
        :data:`~ffcontrol.bench.cases.METHODS`); :data:`~ffcontrol.bench.cases.SCALING` by default.
    log : callable, optional
        Receives the progress lines; :func:`print` by default.

    Returns
    -------
    list of dict
        One row per case, mesh and method: the method's label, mesh, space-time nodes, unknowns, the
        medians of the wall time and of the solve time [s], the peak RSS and the RSS after the imports
        [MB].

    Raises
    ------
    RuntimeError
        A worker process fails.
    """
    rows = []
    for case, cfg in (config or SCALING).items():
        for ns, nt in cfg["levels"]:
            for method in cfg["methods"]:
                r = _run_worker(
                    {
                        "stem": cfg["stem"],
                        "overrides": [f"rope.elements={ns}", f"time.elements={nt}"],
                        "method": method,
                    },
                    repeat,
                )
                rows.append(
                    {
                        "case": case,
                        "method": METHODS[method][1],
                        "mesh": r["mesh"],
                        "nodes": _nodes(r["mesh"]),
                        "unknowns": r["unknowns"],
                        "wall_s": r["wall_s"],
                        "solve_s": r["solve_s"],
                        "peak_rss_mb": r["peak_rss_mb"],
                        "base_rss_mb": r["base_rss_mb"],
                    }
                )
                log(
                    f"  scaling {case} {rows[-1]['method']} {r['mesh']}: {r['wall_s']:.3f} s, {r['peak_rss_mb']:.0f} MB"
                )
    return rows


def run_stability(log=print):
    """Each case plans or is refused with a reason; noisy data report |du| / |d gamma| (Hadamard).

    The cases of :data:`~ffcontrol.bench.cases.STABILITY` are planned in this process; a
    :class:`~ffcontrol.planner.PlanError` makes a refused row, not an error.

    Parameters
    ----------
    log : callable, optional
        Receives the progress lines; :func:`print` by default.

    Returns
    -------
    list of dict
        One row per case: ``result`` (``"plans"`` or ``"refused"``), Newton iterations, wall time [s],
        whether the actuation is finite, the least stretch, ``ratio``, max |u - u_ref| / max |gamma -
        gamma_ref| against the noise-free plan (None without noise), and the refusal's reason, shortened.
    """
    from ffcontrol.planner import PlanError, plan

    rows = []
    for name, (stem, overrides, ref) in STABILITY.items():
        t0 = time.perf_counter()
        try:
            p = plan(_load(stem, overrides))
            row = {
                "case": name,
                "result": "plans",
                "newton": p.stats.newton.iterations,
                "wall_s": time.perf_counter() - t0,
                "finite": bool(np.all(np.isfinite(p.u))),
                "min_stretch": p.stats.min_stretch.value,
                "ratio": None,
                "reason": "",
            }
            if ref is not None:
                r = plan(_load(stem, ref))
                row["ratio"] = float(np.abs(p.u - r.u).max() / np.abs(p.gamma - r.gamma).max())
        except PlanError as exc:
            row = {
                "case": name,
                "result": "refused",
                "newton": None,
                "wall_s": time.perf_counter() - t0,
                "finite": True,
                "min_stretch": None,
                "ratio": None,
                "reason": _short(str(exc), 110),
            }
        rows.append(row)
        log(f"  stability {name}: {row['result']}")
    return rows


def _matched_forward(scene, result, ns, nt, tracking, v_ref, repeat):
    """The cheapest forward chain (k x the plan's elements and steps) at least as accurate as the plan."""
    trials = []
    for m in FORWARD_FACTORS:
        wall, v = _median_time(lambda: _forward(scene, result, m * ns, m * nt)[1], repeat)
        ref_pos = np.stack(
            [np.interp(v.t, v_ref.t, v_ref.simulated[:, c]) for c in range(v.simulated.shape[1])], axis=1
        )
        own = float(np.max(np.linalg.norm(v.simulated - ref_pos, axis=1)))
        trials.append((m, wall, own))
        if own <= tracking:
            break
    m, wall_f, own = trials[-1]
    matched = own <= tracking
    # forward time at exactly the plan's error, interpolated log-log between the last trial above and
    # the first below it
    wall_i = wall_f
    if matched and len(trials) > 1:
        (_, w0, e0), (_, w1, e1) = trials[-2], trials[-1]
        a = np.log(tracking / e0) / np.log(e1 / e0)
        wall_i = float(np.exp(np.log(w0) + a * (np.log(w1) - np.log(w0))))
    return m, wall_f, own, matched, wall_i


def run_study(repeat, workdir, study=None, log=print, baselines=True, fresh=True):
    """Work-precision sweep (fresh processes) and the inverse-against-forward comparison (warm, in process).

    Parameters
    ----------
    repeat : int
        Fresh processes per row, and timed calls per plan and forward simulation.
    workdir : str or pathlib.Path
        Where the workers save their actuations.
    study : dict, optional
        :data:`STUDY` (default) or :data:`QUICK_STUDY`.
    log : callable
    baselines : bool
        The sequential routes (semi-discrete DAE, optimal control) join the bar on its levels up to
        :data:`BASELINE_MAX_ELEMENTS` elements.
    fresh : bool
        Each row in fresh processes; False measures them in this process (the quick bench).

    Returns
    -------
    rows, forward_rows : list of dict
    """
    from ffcontrol.planner import plan

    rows, forward_rows = [], []
    study = dict(study or STUDY)
    if baselines:
        study["bar"] = dict(study["bar"], methods=study["bar"]["methods"] + BASELINES)
    for case, cfg in study.items():
        # the study refines the example's own mesh keys: rope.elements or beam.elements, and time.elements
        ns_key = kinds.get(_load(cfg["stem"], [])["scene.kind"]).mesh_keys(None)[0]
        ref, error_kind = None, cfg["error"]
        extra = list(cfg.get("overrides", []))
        if cfg["reference"] is not None:
            ns, nt = cfg["reference"]
            log(f"  {case}: reference {ns}x{nt}")
            ref_sets = extra + list(cfg.get("reference_overrides", [])) + [f"{ns_key}={ns}", f"time.elements={nt}"]
            ref_result = plan(_load(cfg["stem"], ref_sets))
            ref = (ref_result.t, ref_result.u)
            error_kind = f"{cfg['error']} {ns}x{nt}"
        for ns, nt in cfg["levels"]:
            overrides = extra + [f"{ns_key}={ns}", f"time.elements={nt}"]
            scene = _load(cfg["stem"], overrides)
            for method in cfg["methods"]:
                unknowns = (ns + 1) * 2 * nt * scene.dim + nt * scene.dim
                if method == "direct" and unknowns > DIRECT_MAX_UNKNOWNS:
                    continue
                if method in BASELINES and ns > BASELINE_MAX_ELEMENTS:
                    continue
                save = str(Path(workdir) / f"{case}_{ns}x{nt}.npz")
                r = _run_worker(
                    {"stem": cfg["stem"], "overrides": overrides, "method": method, "save": save}, repeat, fresh
                )
                row = {
                    "case": case,
                    "method": METHODS[method][1],
                    "mesh": r["mesh"],
                    "unknowns": r["unknowns"],
                    "newton_iterations": r["iterations"],
                    "wall_s": r["wall_s"],
                    "solve_s": r["solve_s"],
                    "nodes": _nodes(r["mesh"]),
                    "peak_rss_mb": r["peak_rss_mb"],
                    "error_kind": error_kind,
                    "error": r.get("error"),
                    "tracking_error_m": None,
                }
                if ref is not None:
                    with np.load(save) as z:
                        row["error"] = _actuation_error(z["t"], z["u"], *ref)
                if ref is not None and method == "recursive" and cfg.get("forward", True):
                    # plan and forward simulations, both warm in this process: the first call of each is
                    # untimed (the plan's warm-up is the result; the forward's is the accurate reference)
                    scene_r = _load(cfg["stem"], overrides + METHODS["recursive"][0])
                    result = plan(scene_r)
                    plan_wall, _ = _median_time(lambda: plan(scene_r), repeat)
                    nf, sf = FORWARD_REFERENCE[0] * ns, FORWARD_REFERENCE[1] * nt
                    _, v_ref = _forward(scene_r, result, nf, sf)
                    row["tracking_error_m"] = v_ref.max_error
                    m, wall_f, own, matched, wall_i = _matched_forward(
                        scene_r, result, ns, nt, v_ref.max_error, v_ref, repeat
                    )
                    forward_rows.append(
                        {
                            "case": case,
                            "plan_mesh": r["mesh"],
                            "plan_wall_s": plan_wall,
                            "tracking_error_m": v_ref.max_error,
                            "forward_elements": m * ns,
                            "forward_steps": m * nt,
                            "forward_error_m": own,
                            "forward_wall_s": wall_f,
                            "ratio": plan_wall / wall_f,
                            "forward_wall_interpolated_s": wall_i,
                            "ratio_interpolated": plan_wall / wall_i,
                            "matched": matched,
                        }
                    )
                rows.append(row)
                log(f"  {case} {row['method']} {row['mesh']}: {row['wall_s']:.3f} s, error {row['error']:.3e}")
    return rows, forward_rows


def run_membrane(repeat, levels, targets, workdir, log=print):
    """The membrane planned on refined meshes (fresh processes), with the thesis's mesh from the targets.

    Parameters
    ----------
    repeat : int
        Fresh processes per mesh; the medians are reported.
    levels : sequence of tuple of int
        (n, n_t): meshes of n x n elements and n_t time elements, coarse to fine, planned without the
        mesh check.
    targets : list of dict
        The rows of :func:`run_targets`: the row of the membrane's target case (the thesis's mesh) is
        the study's last row, and the row of ``ex4_31_verify`` is its forward check, where present.
    workdir : str or pathlib.Path
        Where the plans save their tractions; the target case's row names its own file (see the
        ``workdir`` of :func:`run_targets`).
    log : callable, optional
        Receives the progress lines; :func:`print` by default.

    Returns
    -------
    rows : list of dict
        The measured row of each plan with ``source``, ``traction_change_N_per_m`` (the largest change of
        the traction from the previous row, at that row's time nodes) and ``edge_deviation_order`` (the
        order of the edge deviation in n; None for the first row and where space and time were not
        refined together).
    forward : dict
        The forward check: the row of the ``ex4_31_verify`` target, or else a run of ``verify()`` on the
        finest refinement; its ``source`` tells which.

    Raises
    ------
    RuntimeError
        A worker process fails.
    """
    by_case = {r["case"]: r for r in targets}
    rows = []
    for n, nt in levels:
        save = str(Path(workdir) / f"membrane_{n}x{n}x{nt}.npz")
        r = _run_worker(
            {
                "stem": "ex4_31_membrane",
                "overrides": [f"membrane.elements=[{n}, {n}]", f"time.elements={nt}", "checks.mesh=false"],
                "timed": "plan",
                "save": save,
            },
            repeat,
        )
        rows.append({**r, "save": save, "source": "refinement"})
        log(f"  membrane {r['mesh']}: {r['wall_s']:.3f} s")
    if MEMBRANE_TARGET in by_case:
        rows.append({**by_case[MEMBRANE_TARGET], "source": f"target {MEMBRANE_TARGET}"})
    previous = None
    for row in rows:
        with np.load(row["save"]) as z:
            t, F = z["t"], z["traction"]
        n, nt = int(row["mesh"].split("x")[0]), int(row["mesh"].split("x")[-1])
        row["traction_change_N_per_m"] = row["edge_deviation_order"] = None
        if previous is not None:
            t0, F0, n0, nt0, dev0 = previous
            # the change of the traction at the coarser mesh's time nodes
            Fi = np.stack([np.interp(t0, t, F[:, k, c]) for k in range(F.shape[1]) for c in range(F.shape[2])], axis=1)
            row["traction_change_N_per_m"] = float(np.abs(Fi - F0.reshape(len(t0), -1)).max())
            if n * nt0 == nt * n0:  # an order only where space and time were refined together
                row["edge_deviation_order"] = float(np.log(dev0 / row["edge_deviation_m"]) / np.log(n / n0))
        previous = (t, F, n, nt, row["edge_deviation_m"])
    if "ex4_31_verify" in by_case:
        forward = dict(by_case["ex4_31_verify"], source="target ex4_31_verify")
    else:
        n, nt = levels[-1]
        forward = _run_worker(
            {
                "stem": "ex4_31_membrane",
                "overrides": [f"membrane.elements=[{n}, {n}]", f"time.elements={nt}", "checks.mesh=false"],
                "timed": "verify",
            },
            repeat,
        )
        forward["source"] = "finest refinement"
    return rows, forward


def machine_peaks():
    """The numpy matrix product's and copy's speed on this machine (:func:`ffcontrol.bench.work.machine_peaks`)."""
    from ffcontrol.bench.work import machine_peaks as measure

    return measure()


def _compile_setting():
    """How the workers evaluate the models' CasADi functions, in words."""
    from flexible.models import native

    chosen = os.environ.get("FFCONTROL_COMPILE", "auto")
    cc = native.compiler()
    if chosen == "never" or cc is None:
        return "interpreted (FFCONTROL_COMPILE=never)" if cc else "interpreted (no C compiler)"
    flags = " ".join(native.FLAGS)
    return f"compiled C ({Path(cc).name} {flags}), from the cache: one untimed run per model compiles first"


def machine(args, run_s=None):
    """Where and how this run was measured.

    Parameters
    ----------
    args : argparse.Namespace
        The options of ``ffcontrol bench``; ``repeat``, ``methods``, ``quick`` and ``targets_only`` make
        up the command line reported.
    run_s : float, optional
        The run time of the whole bench [s]; :func:`~ffcontrol.bench.main` sets it at the end of the run.

    Returns
    -------
    dict
        ``cpu`` (cores and model), ``memory_gb`` (None where it cannot be read), the 1-minute load
        average at the start (None where there is none), the ``python`` version, the versions of the
        installed ``libraries``, the ``command``, how the models' functions are evaluated (``compile``),
        the speed of a matrix product and of a copy (``peaks``),
        the ``date`` and ``run_s``.
    """
    from importlib.metadata import PackageNotFoundError, version

    cpu = platform.processor() or platform.machine()
    try:
        names = [
            ln.split(":", 1)[1].strip()
            for ln in Path("/proc/cpuinfo").read_text().splitlines()
            if ln.startswith("model name")
        ]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    memory = None
    try:
        for ln in Path("/proc/meminfo").read_text().splitlines():
            if ln.startswith("MemTotal:"):
                memory = int(ln.split()[1]) / 1024**2
    except OSError:
        pass
    versions = []
    for name, dist in (
        ("numpy", "numpy"),
        ("SciPy", "scipy"),
        ("CasADi", "casadi"),
        ("Exudyn", "exudyn"),
        ("Pinocchio", "pin"),
        ("python-control", "control"),
    ):
        try:
            versions.append(f"{name} {version(dist)}")
        except PackageNotFoundError:
            pass
    options = [f"--repeat {args.repeat}", f"--methods {args.methods}"]
    options += [o for o, on in (("--quick", args.quick), ("--targets-only", args.targets_only)) if on]
    return {
        "cpu": f"{os.cpu_count()} x {cpu}",
        "memory_gb": memory,
        "load_average_1min_at_start": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        "python": platform.python_version(),
        "libraries": ", ".join(versions),
        "command": "ffcontrol bench " + " ".join(options),
        "compile": _compile_setting(),
        "peaks": machine_peaks(),
        "date": datetime.date.today().isoformat(),
        "run_s": run_s,
    }
