"""The bench's measurements of the methods, one function per section: the discrete examples' exact
inverses against the sequential routes, the linear solve of a Newton step, the bar's accuracy, the
reverse Courant condition and the other measured values."""

from __future__ import annotations

import time

import numpy as np

from ffcontrol import kinds

from ffcontrol.bench.cases import (
    EQUILIBRIA,
    PROFILES,
    REPEAT_TARGET,
    ROUTES,
    THESIS_BAR_MESH,
    THESIS_LENGTH,
    UNKNOWN_COUNTS,
    _load,
)
from ffcontrol.bench.studies import _median_time
from ffcontrol.bench.worker import _run_worker
from ffcontrol.bench.tables import _short


def run_discrete(steps, log=print):
    """The crane's and the carriage's exact inverses against the sequential BDF2 routes, and forward checks.

    Each discrete example (the crane of Ex. 3.17, the carriage of Ex. 3.15) is planned with each number of
    time steps in this process; the plan reports its sequential routes, and :func:`ffcontrol.verify.verify`
    drives a forward model in other coordinates with the planned actuation.

    Parameters
    ----------
    steps : sequence of int
        The numbers of time elements (``time.elements``), coarse to fine.
    log : callable, optional
        Receives the progress lines; :func:`print` by default.

    Returns
    -------
    routes : list of dict
        One row per example, route and number of steps: the route's name and index, its ``error`` (the max
        difference of the force from the exact inverse's, relative to its maximum; None when the route
        failed), ``error_order`` (against the previous number of steps of the route; None for the
        first), the largest condition number of a BDF2 step matrix and the failure message, if any.
    forward : list of dict
        One row per example and number of steps: the forward model and integrator, the tracking error
        [m] and its order ``tracking_error_m_order``.
    """
    from ffcontrol.verify import verify

    routes, forward = [], []
    for label, stem in (("crane (Ex. 3.17)", "ex3_17_crane"), ("carriage (Ex. 3.15)", "ex3_15_carriage")):
        for n in steps:
            scene = _load(stem, [f"time.elements={n}"])
            r = kinds.get(scene["scene.kind"]).plan(scene)
            v = verify(r, scene)
            forward.append(
                {
                    "example": label,
                    "steps": n,
                    "model": v.settings["model"],
                    "integrator": v.settings["integrator"],
                    "tracking_error_m": v.max_error,
                }
            )
            for route, info in r.stats.sequential.items():
                routes.append(
                    {
                        "example": label,
                        "route": ROUTES.get(route, route),
                        "index": info.index,
                        "steps": n,
                        "error": (info.max_relative_difference[0] if info.failed is None else None),
                        "step_condition": info.step_condition,
                        "failed": info.failed,
                    }
                )
            log(f"  discrete {stem} {n} steps: forward check {v.max_error:.2e} m")
    for rows, key, group in ((routes, "error", ("example", "route")), (forward, "tracking_error_m", ("example",))):
        _orders(rows, key, group, "steps")
    return routes, forward


def _orders(rows, key, group, by):
    """Add ``<key>_order``: log(e_prev / e) / log(by / by_prev) within each group of rows."""
    last = {}
    for r in rows:
        g = tuple(r[k] for k in group)
        r[f"{key}_order"] = None
        if g in last and r[key] and last[g][0]:
            e0, b0 = last[g]
            r[f"{key}_order"] = float(np.log(e0 / r[key]) / np.log(r[by] / b0))
        last[g] = (r[key], r[by])


def _first_newton_matrix(stem, ns, nt):
    """The Jacobian and residual of the first Newton step of the simultaneous solve, as the planner builds them."""
    from ffcontrol.planner import prepare
    from flexible.spacetime import SpaceTimeSystem

    scene = _load(stem, [f"rope.elements={ns}", f"time.elements={nt}", "solver.method='stfem'"])
    prep = prepare(scene)
    system = SpaceTimeSystem(
        prep["model"],
        prep["mesh"],
        prep["X0"],
        np.zeros_like(prep["X0"]),
        prep["f0"],
        prep["servo"].position,
        time_quadrature=scene["solver.time_quadrature"],
        servo_components=prep["servo_components"],
        actuated_components=prep["actuated_components"],
    )
    pose, rate, _ = prep["servo"].evaluate(prep["mesh"].t)
    J, R = system.jacobian(system.initial_guess(pose, rate))
    return system, J, R


def run_repeat(repeat, cases, log=print, fresh=True):
    """A second plan in the same process, with another path: its wall time against the first plan's.

    Each case runs in fresh processes: a :class:`~ffcontrol.repeat.Planner` plans the example, then the
    same model and mesh on the path the case's ``second`` overrides give.

    Parameters
    ----------
    repeat : int
        Fresh processes per case; the medians are reported.
    cases : dict
        Case label -> (example stem, overrides of both plans, overrides of the second path).
    log : callable, optional
        Receives the progress lines; :func:`print` by default.
    fresh : bool, optional
        False (the quick bench): in the bench's own process, where the first plan is not a first.

    Returns
    -------
    list of dict
        One row per case: ``first_s``, ``wall_s`` (the second plan), ``ratio``, ``met`` (against
        :data:`~ffcontrol.bench.cases.REPEAT_TARGET`), the mesh and unknowns.
    """
    rows = []
    for label, (stem, overrides, second) in cases.items():
        r = _run_worker({"stem": stem, "overrides": overrides, "timed": "repeat", "second": second}, repeat, fresh)
        ratio = r["wall_s"] / r["first_s"]
        rows.append({**r, "case": label, "change": ", ".join(second), "ratio": ratio, "met": ratio <= REPEAT_TARGET})
        log(f"  {label}: first {r['first_s']:.3f} s, second {r['wall_s']:.3f} s, ratio {ratio:.2f}")
    return rows


def run_march(repeat, cases, log=print):
    """One linear solve of a Newton step: the block march against a sparse LU of the whole Jacobian.

    The system is the Jacobian and residual of the first Newton step of the simultaneous solver.  Both
    solvers are timed warm in this process; the march's first factorisation, which builds the block
    orderings every later one reuses, is timed on its own.

    Parameters
    ----------
    repeat : int
        Timed solves per solver; the medians are reported.
    cases : dict
        Case label -> (example stem, n_s, n_t).
    log : callable, optional
        Receives the progress lines; :func:`print` by default.

    Returns
    -------
    list of dict
        One row per case: mesh, unknowns, Jacobian nonzeros, the march's median and first solve times
        [s], the LU's median time [s] and factor nonzeros, and ``difference``,
        max |x_march - x_LU| / max |x_LU|.
    """
    from flexible.spacetime import BlockForwardSubstitution, DirectSolver

    rows = []
    for label, (stem, ns, nt) in cases.items():
        system, J, R = _first_newton_matrix(stem, ns, nt)
        march = BlockForwardSubstitution(system.block_ranges())
        t0 = time.perf_counter()
        march.factor(J).solve(-R)  # the first step builds the block orderings, later steps reuse them
        first = time.perf_counter() - t0
        t_march, x_march = _median_time(lambda: march.factor(J).solve(-R), repeat)
        direct = DirectSolver()
        t_lu, x_lu = _median_time(lambda: direct.factor(J).solve(-R), repeat)
        rows.append(
            {
                "case": label,
                "mesh": f"{ns}x{nt}",
                "unknowns": system.size,
                "jacobian_nonzeros": int(J.nnz),
                "march_s": t_march,
                "march_first_s": first,
                "lu_s": t_lu,
                "lu_factor_nonzeros": direct.factor_nnz,
                "difference": float(np.abs(x_march - x_lu).max() / np.abs(x_lu).max()),
            }
        )
        log(f"  march {label} {ns}x{nt}: {t_march:.4f} s against LU {t_lu:.3f} s")
    return rows


def run_accuracy(levels, log=print):
    """The bar's actuation against (2.22) for three trajectories, meshes n_s x 4 n_s, and the thesis's mesh.

    Parameters
    ----------
    levels : sequence of int
        The spatial elements n_s of the meshes n_s x 4 n_s, coarse to fine.
    log : callable, optional
        Receives the progress lines; :func:`print` by default.

    Returns
    -------
    list of dict
        One row per trajectory, plan (``bilinear``, or ``extrapolated`` with ``solver.extrapolate``) and
        mesh (the smooth step on the thesis's mesh is a trajectory of its own): unknowns, Newton iterations, the max and RMS errors of the actuation against (2.22) at the
        time nodes, relative to its maximum, and their orders in n_s, ``max_error_order`` and
        ``rms_error_order`` (None for a trajectory's first mesh).
    """
    from ffcontrol.planner import plan

    rows = []
    groups = [(name, overrides, [(ns, 4 * ns) for ns in levels]) for name, overrides in PROFILES.items()]
    groups.append(
        ("smooth step (4.101), C1, the thesis's mesh", PROFILES["smooth step (4.101), C1"], [THESIS_BAR_MESH])
    )
    for name, overrides, meshes in groups:
        for extrapolate in ("false", "true"):
            for ns, nt in meshes:
                sets = overrides + [f"rope.elements={ns}", f"time.elements={nt}", f"solver.extrapolate={extrapolate}"]
                p = plan(_load("ex4_23_bar", sets))
                scale = np.abs(p.u_analytic).max()
                rows.append(
                    {
                        "trajectory": name,
                        "plan": "extrapolated" if extrapolate == "true" else "bilinear",
                        "mesh": f"{ns}x{nt}",
                        "n_s": ns,
                        "unknowns": p.stats.unknowns,
                        "newton_iterations": p.stats.newton.iterations,
                        "max_error": float(np.abs(p.u - p.u_analytic).max() / scale),
                        "rms_error": float(np.sqrt(np.mean((p.u - p.u_analytic) ** 2)) / scale),
                    }
                )
        log(f"  accuracy {name}: {len(meshes)} meshes")
    _orders(rows, "max_error", ("trajectory", "plan"), "n_s")
    _orders(rows, "rms_error", ("trajectory", "plan"), "n_s")
    return rows


def run_courant(cases, log=print):
    """Meshes too fine in time: the estimate, the planner's check, and what the solve gives without the check.

    Each case is planned by the simultaneous solver (``solver.method = 'stfem'``) with the mesh check; a
    case the check refuses is planned again with ``checks.mesh = false``.

    Parameters
    ----------
    cases : sequence of tuple
        (label, example stem, n_s, n_t, overrides) per case.
    log : callable, optional
        Receives the progress lines; :func:`print` by default.

    Returns
    -------
    list of dict
        One row per case: the least c h_t / h_s and the number of elements below 1/2, the estimated
        amplification and its limit, ``check`` (``"passes"``, ``"refused"`` or ``"fails: ..."``) and,
        where a plan was obtained, its peak force [N] with either ``error`` against (2.22) or
        ``difference_N``, the largest difference [N] from the plan on the example's own mesh at that
        mesh's time nodes; ``result`` tells the outcome in words.
    """
    from ffcontrol.planner import MAX_AMPLIFICATION, PlanError, plan, prepare

    rows, references = [], {}
    for label, stem, ns, nt, extra in cases:
        # the simultaneous Newton solves the discrete problem as posed (the recursive one may stall first)
        overrides = extra + [f"rope.elements={ns}", f"time.elements={nt}", "solver.method='stfem'"]
        prep = prepare(_load(stem, overrides + ["checks.mesh=false"]))
        mesh = prep["mesh"]
        courant = prep["wave_speeds"][:, 0] * mesh.h_t / mesh.h_s
        row = {
            "case": label,
            "mesh": f"{ns}x{nt}",
            "min_courant": float(courant.min()),
            "below_half": int(np.sum(courant < 0.5)),
            "elements": int(len(courant)),
            "amplification": prep["amplification"],
            "limit": MAX_AMPLIFICATION,
        }
        try:
            p = plan(_load(stem, overrides))
            row["check"] = "passes"
        except PlanError as exc:
            row["check"] = "refused" if "too fine in time" in str(exc) else f"fails: {_short(str(exc), 80)}"
            p = None
        if p is None and row["check"] == "refused":
            try:
                p = plan(_load(stem, overrides + ["checks.mesh=false"]))
            except PlanError as exc:
                row["result"] = f"fails: {_short(str(exc), 90)}"
        if p is not None:
            peak = float(np.abs(p.u).max())
            row["peak_force_N"] = peak
            if p.u_analytic is not None:
                row["error"] = float(np.abs(p.u - p.u_analytic).max() / np.abs(p.u_analytic).max())
                row["result"] = f"max error {row['error']:.2e} against (2.22)"
            else:
                if stem not in references:
                    scene = _load(stem, extra)
                    references[stem] = (f"{scene['rope.elements']}x{scene['time.elements']}", plan(scene))
                mesh_ref, ref = references[stem]
                u = np.stack([np.interp(ref.t, p.t, p.u[:, c]) for c in range(p.u.shape[1])], axis=1)
                row["difference_N"] = float(np.abs(u - ref.u).max())
                row["result"] = (
                    f"peak force {peak:.4g} N; off the example's mesh ({mesh_ref}, peak "
                    f"{np.abs(ref.u).max():.4g} N) by at most {row['difference_N']:.2g} N at its "
                    "time nodes"
                )
        row.setdefault("result", row["check"])
        rows.append(row)
        log(f"  courant {label} {ns}x{nt}: amplification {row['amplification']:.2g}, {row['check']}")
    return rows


def _continuum_length(model):
    """Length of the hanging string in equilibrium, int_0^L v(N(s)) ds, by Gauss-Legendre quadrature."""
    x, w = np.polynomial.legendre.leggauss(64)
    s = 0.5 * model.length * (x + 1)
    g = float(np.linalg.norm(model.gravity))
    tension = g * (model.rhoA * (model.length - s) + model.end.mass)
    return float(0.5 * model.length * np.sum(w * model.stretch_for_tension(tension)))


def run_values(log=print):
    """Static equilibrium lengths and wave travel times of the string examples, and the unknown counts.

    Parameters
    ----------
    log : callable, optional
        Receives the progress lines; :func:`print` by default.

    Returns
    -------
    equilibria : list of dict
        One row per example: the equilibrium length l(0) [m] of the discrete model, of the continuum
        (Gauss-Legendre quadrature) and as published (None where the thesis gives none), and the travel
        time from s = L to s = 0 [s] on the example's mesh and with 16 times its elements.
    counts : list of dict
        One row per example and mesh: the unknowns of the space-time system, the thesis's count and the
        convention it counts by.
    """
    from ffcontrol.planner import plan, prepare

    equilibria = []
    for label, stem, n in EQUILIBRIA:
        prep = prepare(_load(stem, [f"rope.elements={n}"]))
        fine = prepare(_load(stem, [f"rope.elements={16 * n}"]))
        equilibria.append(
            {
                "example": label,
                "elements": n,
                "length_m": prep["length0"],
                "continuum_length_m": _continuum_length(prep["model"]),
                "thesis_length_m": THESIS_LENGTH.get(stem),
                "travel_time_s": prep["travel_time"],
                "travel_time_fine_s": fine["travel_time"],
            }
        )
    counts = []
    for label, stem, ns, nt, thesis, convention in UNKNOWN_COUNTS:
        p = plan(_load(stem, [f"rope.elements={ns}", f"time.elements={nt}"]))
        counts.append(
            {
                "example": label,
                "mesh": f"{ns}x{nt}",
                "unknowns": p.stats.unknowns,
                "thesis": thesis,
                "convention": convention,
            }
        )
    log("  static equilibria, travel times and unknown counts")
    return equilibria, counts


def degree_bar_errors(degree, elements, steps, t_end=6.0):
    """The analytic bar (c = L = 1) moved by a polynomial step of smoothness 5 from 1 s to 3 s, planned
    with space-time elements of ``degree`` (:class:`flexible.spacetime.lagrange.LagrangeSystem`).

    Parameters
    ----------
    degree : (int, int)
        Degrees in space and time.
    elements, steps : int
        Elements along s and t.
    t_end : float, optional
        End of the window [s].

    Returns
    -------
    dict
        ``unknowns``, ``solve_s``, ``failed`` (why Newton failed, or None) and, when it ran, the
        actuation's relative errors against d'Alembert's solution: ``determined_error`` on the window
        without its last travel time (where the data determine the solution) and ``whole_error``.
    """
    import casadi as ca

    from ffcontrol.time_profiles import polynomial_step
    from flexible.models.string import String
    from flexible.spacetime.lagrange import LagrangeSystem
    from flexible.spacetime.march import DirectSolver
    from flexible.spacetime.newton import NewtonError, newton

    T = ca.SX.sym("t")
    G = polynomial_step(T, 1.0, 3.0, 5)
    g = ca.Function("g", [T], [G, ca.gradient(G, T)])

    def step(t, k=0):
        return np.asarray(g(np.atleast_1d(t)[None, :])[k]).ravel()

    model = String(1.0, 1.0, 1.0, [0.0], law="linear")
    t0 = time.perf_counter()
    system = LagrangeSystem(
        model,
        elements,
        steps,
        0.0,
        t_end,
        degree,
        np.linspace(0.0, 1.0, degree[0] * elements + 1)[:, None],
        np.zeros(1),
        lambda t: (1 + step(t))[:, None],
    )
    t = system.t
    guess = system.initial_guess((1 + step(t))[:, None], step(t, 1)[:, None])
    try:
        z, _ = newton(system.jacobian, system.residual, guess, DirectSolver(), atol=1e-13, max_iterations=4)
    except NewtonError as exc:
        return {"unknowns": system.size, "solve_s": time.perf_counter() - t0, "failed": str(exc)}
    solve_s = time.perf_counter() - t0
    _, _, F = system.unpack(z)
    exact = 0.5 * (step(t - 1, 1) - step(t + 1, 1))  # EA u_s(0, t) of d'Alembert's solution
    error = np.abs(F[:, 0] - exact) / np.abs(exact).max()
    return {
        "unknowns": system.size,
        "solve_s": solve_s,
        "determined_error": float(error[t <= t_end - 1.0 + 1e-9].max()),
        "whole_error": float(error.max()),
        "failed": None,
    }


def run_degree(degrees, levels, log=print):
    """Space-time elements of higher degree with the thesis's Galerkin weights on the analytic bar.

    Parameters
    ----------
    degrees : sequence of (int, int)
        Degrees in space and time.
    levels : sequence of int
        Space elements ``n`` of the meshes ``n x 3 n`` on [0, 6] s.
    log : callable, optional

    Returns
    -------
    list of dict
        One row per degree and mesh: unknowns, the solve's wall time, the actuation's errors on the
        determined window and on the whole, their orders, the periodic march amplification per
        element at the mesh's Courant number, and why a solve failed (None when it ran).
    """
    from flexible.spacetime.lagrange import march_amplification_of_degree

    rows = []
    for degree in degrees:
        for n in levels:
            r = degree_bar_errors(degree, n, 3 * n)
            r.update(
                degree=f"{degree[0]} x {degree[1]}",
                mesh=f"{n}x{3 * n}",
                n_s=n,
                amplification=march_amplification_of_degree(degree[0], degree[1], 2.0),
            )
            rows.append(r)
        log(f"  degree {degree}: {len(levels)} meshes")
    for key in ("determined_error", "whole_error"):
        for r in rows:
            r.setdefault(key, None)
        _orders(rows, key, ("degree",), "n_s")
    return rows
