"""What the one-dimensional continua (rope, beam, and the beam of the arm) share: their console
report, their check, their memory estimate and their bench figures."""

from __future__ import annotations

from ffcontrol.keys import CONTINUUM_1D, GRAVITY, PLANNED, SPACE_TIME, TRAJECTORY
from ffcontrol.kinds.base import Kind


def report(plan, scene):
    """The lines ``ffcontrol plan`` prints about a rope or beam plan.

    Parameters
    ----------
    plan : Plan
        The plan, with the statistics of :func:`ffcontrol.planner.plan`.
    scene : Scene
        The scene it was planned from.

    Yields
    ------
    str
        The lines, without line ends.
    """
    st = plan.stats
    if st.method == "stfem-recursive":
        how = (
            f"space stepping over {len(st.newton.per_slab)} slabs of {st.iteration_matrix['slab']} "
            f"unknowns, at most {st.newton.iterations} Newton iterations per slab"
        )
    else:
        how = f"{st.method}, {st.newton.iterations} Newton iterations"
    yield (
        f"{scene['scene.name']}: {st.unknowns} unknowns, {how}, relative residual "
        f"{st.newton.residual:.1e}, {st.runtime_s:.3f} s"
    )
    yield (
        f"  equilibrium length {st.equilibrium.length:.4f} m, travel time {st.travel_time_s:.4g} s, "
        f"min {st.measure} {st.min_stretch.value:.4g}"
    )
    if st.extrapolation is not None:
        ex = st.extrapolation
        yield (
            f"  extrapolated (Richardson) with the plan on {ex.fine_mesh[0]} x {ex.fine_mesh[1]} elements "
            f"({ex.fine_unknowns} unknowns, {ex.fine_runtime_s:.3f} s): the two actuations differ by "
            f"{ex.difference:.2e} of the largest, the finer one's error estimate {ex.fine_error_estimate:.1e}"
        )
    if st.analytic_relative_error_max is not None:
        yield (f"  max relative error against the analytic bar solution (2.22): {st.analytic_relative_error_max:.3e}")


def exudyn_report(verification, unit):
    """The line about a forward check in Exudyn.

    Parameters
    ----------
    verification : ffcontrol.verify.Verification
        The result of the forward check.
    unit : str
        What the verifier's elements are (e.g. ``"segments"``).

    Returns
    -------
    list of str
        One line, without line end.
    """
    ver = verification
    s = ver.settings
    return [
        f"  verification (Exudyn, {s['elements']} {unit}, {s['steps']} steps, {ver.runtime_s:.3f} s): tracking "
        f"error max {ver.max_error:.3e} m, RMS {ver.rms_error:.3e} m"
        + (f"; angle max {s['max_theta_error_rad']:.3e} rad" if s.get("max_theta_error_rad") is not None else "")
        + (
            f"; orientation max {s['max_orientation_error_rad']:.3e} rad"
            if s.get("max_orientation_error_rad") is not None
            else ""
        )
        + (
            f"; the open-loop motion diverged and was stopped at t = {s['stopped_at_s']:.4g} s"
            if s.get("stopped_at_s") is not None
            else ""
        )
    ]


def check(problem, estimate, prep, model_line, extra=()):
    """The lines of ``ffcontrol check`` for a prepared continuum.

    Parameters
    ----------
    problem : ffcontrol.problem.ContinuumProblem
        The continuum's inverse problem (its scene's name and solver options).
    estimate : dict
        The memory estimate of its plan (see :mod:`ffcontrol.footprint`).
    prep : dict
        The prepared problem (:func:`ffcontrol.planner.prepare_problem`).
    model_line : str
        The line that describes the model.
    extra : iterable of str, optional
        Lines that follow the memory line.

    Yields
    ------
    str
        The lines, without line ends.
    """
    from ffcontrol.footprint import spacetime_counts
    from ffcontrol.memory import describe

    mesh, model = prep["mesh"], prep["model"]
    m = model.n_fields
    # the counts of the space-time system in closed form: nothing of its size is built here
    counts = spacetime_counts(mesh.n_s, mesh.n_t, m, len(prep["servo_components"]))
    complete = len(prep["servo_components"]) == m
    unknowns = counts["unknowns"]
    c = prep["wave_speeds"]
    yield f"scene {problem.scene_name}: valid"
    yield model_line
    yield (
        f"  wave speeds (material, ds/dt) along the initial configuration: slowest {c[:, 0].min():.4g} .. "
        f"{c[:, 0].max():.4g} m/s, fastest {c[:, -1].min():.4g} .. {c[:, -1].max():.4g} m/s"
    )
    w = prep["window"]
    yield (
        f"  travel time s = L -> s = 0: {prep['travel_time']:.4g} s; motion window "
        f"{'none' if w is None else f'[{w[0]:g}, {w[1]:g}] s'}; time window [{mesh.t_start:g}, {mesh.t_end:g}] s"
    )
    yield f"  mesh {mesh.n_s} x {mesh.n_t} elements, {unknowns} unknowns, {counts['nonzeros']} Jacobian nonzeros"
    method = problem.solver.method
    if method == "stfem-recursive" and not complete:
        method = "stfem"
    if method == "stfem-recursive":
        how = (
            f"recursive space stepping: {mesh.n_s + 1} slabs, iteration matrix {2 * mesh.n_t * m} unknowns per "
            f"slab (simultaneous: {unknowns})"
        )
    elif method == "stfem":
        how = "simultaneous Newton, " + (
            f"linear solver {problem.solver.linear_solver}"
            if complete
            else "direct sparse LU (partial servo: both ends couple)"
        )
    else:
        how = "method of characteristics"
    yield (
        f"  solver: {how}; march stability estimate {prep['amplification']:.3g} (limit 100; keep c h_t / h_s >= 1/2)"
    )
    if problem.solver.extrapolate:
        fine = spacetime_counts(2 * mesh.n_s, 2 * mesh.n_t, m, len(prep["servo_components"]))["unknowns"]
        yield (
            f"  extrapolated: a second plan on {2 * mesh.n_s} x {2 * mesh.n_t} elements ({fine} unknowns), "
            f"combined with this one by Richardson extrapolation (the memory below is the second plan's)"
        )
    yield f"  {describe(estimate)}"
    yield from extra


def footprint(scene, sizes, n_s_key, m, fields, space_quadrature, n_servo):
    """The memory estimate of one continuum's plan.

    Parameters
    ----------
    scene : Scene
        The loaded scene.
    sizes : dict
        Mesh sizes by dotted key, in place of the scene's.
    n_s_key : str
        The key of the number of elements along s (e.g. ``"rope.elements"``).
    m : int
        Fields per node.
    fields : bool
        Whether the energy depends on the fields themselves, not only on their derivatives
        (see :func:`ffcontrol.footprint.estimate_1d`).
    space_quadrature : int
        Quadrature points per element along s.
    n_servo : int
        Number of servo-constrained fields.

    Returns
    -------
    dict
        The estimate, see :mod:`ffcontrol.footprint`.
    """
    from ffcontrol.footprint import estimate_1d

    get = lambda key: sizes.get(key, scene.get(key))  # noqa: E731
    return estimate_1d(
        n_s=get(n_s_key),
        n_t=get("time.elements"),
        m=m,
        R=space_quadrature * scene["solver.time_quadrature"],
        fields=fields,
        method=scene["solver.method"],
        linear_solver=scene["solver.linear_solver"],
        n_servo=n_servo,
    )


def bench_fields(stats):
    """Solver figures of a continuum plan's statistics for a row of ``ffcontrol bench``.

    Parameters
    ----------
    stats : ffcontrol.statistics.ContinuumStats
        The plan's statistics.

    Returns
    -------
    dict
        ``solve_s``, ``unknowns``, ``iterations``, ``mesh`` (``"n_s x n_t"``) and, for the bar with an
        analytic solution, ``error``.
    """
    out = {
        "solve_s": stats.solve_s,
        "unknowns": stats.unknowns,
        "iterations": stats.newton.iterations,
        "mesh": f"{stats.mesh.n_s}x{stats.mesh.n_t}",
    }
    if stats.analytic_relative_error_max is not None:
        out["error"] = stats.analytic_relative_error_max
    return out


class Continuum(Kind):
    """What the one-dimensional continuum kinds (rope, beam) share: the shared keys they take, the
    space-time planner, its console report and check, the memory's mesh keys, the Exudyn report.

    A subclass gives its model to the planner (``model``, ``components``, ``equilibrium_options``,
    ``component_stats``, ``actuation_names``, ``positions``, ``end_mass``), a ``model_line`` for the
    check, its ``footprint`` and its ``verify``; ``verify_unit`` names its verifier's elements.
    """

    uses = GRAVITY + PLANNED + SPACE_TIME + CONTINUUM_1D + TRAJECTORY
    verify_unit = "segments"
    # the simultaneous solvers (solver.method = "stfem") load SciPy's sparse LU and graph ordering when
    # they first run, an interpreted space stepping LAPACK; the bench imports them before the clock
    plan_modules = ("flexible.spacetime.march", "scipy.sparse.csgraph", "scipy.linalg.lapack")

    @property
    def table(self):
        """The scene table of the continuum's own keys (``<table>.elements``, ``<table>.name``): its name."""
        return self.name

    def servo_path(self, scene, model, trajectory=None):
        """The prescribed path of ``s = L`` and where it starts: the ``[trajectory]`` table by default.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        model : flexible.models.base.Continuum1D
            Its model.
        trajectory : Trajectory, optional
            A path given in Python instead.

        Returns
        -------
        path : callable
            ``path(start)`` is the trajectory of ``s = L`` when it starts at ``start``.
        start : tuple of float or None
            Its start for an absolute path; None: the equilibrium's end.
        """
        from ffcontrol.problem import table_path

        return table_path(scene, model, trajectory)

    def plan(self, scene, workers=None, executor=None, **options):
        from ffcontrol.planner import plan

        return plan(scene, **options)

    def perturbed(self, plan, scene):
        import dataclasses

        from ffcontrol import problem

        # the verifier simulates the plan's problem and tracks the plan's own (absolute) trajectory
        return dataclasses.replace(plan, problem=problem.from_scene(scene), verification=None)

    def report(self, plan, scene):
        return report(plan, scene)

    def model_line(self, prep):
        """The check's line about the model of a prepared continuum.

        Parameters
        ----------
        prep : dict
            The prepared problem (:func:`ffcontrol.planner.prepare_problem`).

        Returns
        -------
        str
        """
        raise NotImplementedError

    def check(self, scene, estimate):
        from ffcontrol import problem
        from ffcontrol.planner import prepare_problem

        prob = problem.from_scene(scene)
        prep = prepare_problem(prob)
        return check(prob, estimate, prep, self.model_line(prep))

    def mesh_keys(self, scene):
        return [f"{self.table}.elements", "time.elements"]

    def verification_report(self, plan, verification):
        return exudyn_report(verification, self.verify_unit)

    def bench_fields(self, plan, scene):
        return bench_fields(plan.stats)
