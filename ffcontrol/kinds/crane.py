"""The overhead crane of Ex. 3.11, 3.17 and 3.22: a trolley on a rail and a load on a rope wound on a pulley."""

from __future__ import annotations

from ffcontrol.errors import SceneError
from ffcontrol.keys import DISCRETE_METHODS, GRAVITY, PLANNED, TRAJECTORY, Key
from ffcontrol.kinds import register
from ffcontrol.kinds.base import Kind

DISCRETE_SOLVER = ("solver.method", "solver.degree")

KEYS = [
    Key("crane.trolley_mass", "float", 1.0, "Mass of the trolley on the rail (m_1 of Ex. 3.11).", "kg", positive=True),
    Key("crane.load_mass", "float", 1.0, "Mass of the load on the rope (m_2).", "kg", positive=True),
    Key(
        "crane.pulley_inertia",
        "float",
        1.0,
        "Moment of inertia J of the pulley that winds the rope.",
        "kg m^2",
        positive=True,
    ),
    Key(
        "crane.pulley_radius",
        "float",
        1.0,
        "Radius r of the pulley; the torque on it is M = r times the rope force it takes up.",
        "m",
        positive=True,
    ),
]


def sequential_lines(st, routes):
    """The lines about the sequential routes against the exact actuation, and where the plan's comes from.

    Parameters
    ----------
    st : ffcontrol.discrete_statistics.CraneStats or ffcontrol.discrete_statistics.CarriageStats
        The plan's statistics, with the record of each route in ``st.sequential``.
    routes : iterable of (str, str)
        The name of each route in ``st.sequential`` and what to call it (``{degree}`` stands for its
        degree); a route that did not run is left out.

    Yields
    ------
    str
        One line per route, without line end.
    """
    if st.method != "exact":
        yield f"  the plan's actuation: solver.method = {st.method!r} (the exact inverse is the reference below)"
    for key, what in routes:
        route = st.sequential.get(key)
        if route is None:  # a route of a method the scene did not choose
            continue
        if route.degree is not None:
            what = what.format(degree=route.degree)
        if route.failed is not None:
            yield f"  sequential route, {what}: failed: {route.failed}"
        else:
            diff = ", ".join(f"{d:.2e}" for d in route.max_relative_difference)
            cond = "" if route.step_condition is None else f", step-matrix condition {route.step_condition:.1e}"
            yield f"  sequential route, {what}: largest difference to the exact actuation {diff} (relative){cond}"


class Discrete(Kind):
    """What the small discrete systems of Ch. 3 share: a time grid, the exact inverse against the
    sequential BDF2 routes, and a forward check in other coordinates."""

    what = ""
    uses = PLANNED + TRAJECTORY + DISCRETE_SOLVER
    methods = DISCRETE_METHODS
    animated = False
    tolerance = 0.005

    def validate(self, scene):
        if scene["solver.degree"] is not None and scene["solver.method"] != "dg":
            raise SceneError(
                f"solver.degree: only solver.method = 'dg' has a degree (solver.method = {scene['solver.method']!r})"
            )

    def lines(self, plan):
        """What a plan says about the realisation, the index and the sequential routes (none by default).

        Parameters
        ----------
        plan : Plan
            The plan of a scene of this kind.

        Returns
        -------
        iterable of str
            The lines, without line ends.
        """
        return []

    def check(self, scene, estimate):
        from ffcontrol.memory import describe

        plan = self.plan(scene)
        yield (
            f"scene {scene['scene.name']}: valid ({self.name}, {plan.stats.time_steps} time steps; "
            f"nothing larger to check, it was planned in {plan.stats.runtime_s:.3f} s)"
        )
        yield from self.lines(plan)
        yield f"  {describe(estimate)}"

    def report(self, plan, scene):
        yield (f"{scene['scene.name']}: {self.what}, {plan.stats.time_steps} time steps, {plan.stats.runtime_s:.3f} s")
        yield from self.lines(plan)

    def verification_report(self, plan, verification):
        ver = verification
        return [
            f"  verification ({ver.settings['model']}, {ver.settings['integrator']}, {ver.runtime_s:.3f} s): "
            f"tracking error max {ver.max_error:.3e} m, RMS {ver.rms_error:.3e} m"
        ]

    def footprint(self, scene, sizes, parallel=None):
        from ffcontrol.footprint import estimate_discrete

        return estimate_discrete(sizes.get("time.elements", scene["time.elements"]))

    def bench_fields(self, plan, scene):
        return {"solve_s": None, "unknowns": plan.u.size, "iterations": 0, "mesh": f"{len(plan.t) - 1} steps"}


class Crane(Discrete):
    """The overhead crane: a small discrete system planned by its exact inverse.

    Registered as ``scene.kind = "crane"``; the methods are those of :class:`~ffcontrol.kinds.base.Kind`.
    """

    name = "crane"
    summary = "the overhead `crane` of Ex. 3.11, 3.17 and 3.22"
    what = "overhead crane"
    uses = GRAVITY + PLANNED + TRAJECTORY + DISCRETE_SOLVER
    tables = ("crane",)
    plan_modules = ("ffcontrol.discrete", "ffcontrol.discrete_problem", "multibody.crane", "scipy.sparse.linalg")
    verify_modules = ()
    infer_rank = 20

    def keys(self):
        return KEYS

    def claims(self, data, flat):
        return "crane" in data or super().claims(data, flat)

    def validate(self, scene):
        super().validate(scene)
        g = scene["gravity"]
        if len(g) != 2 or g[0] != 0 or not g[1] < 0:
            raise SceneError(
                f"gravity: a crane scene is planar with the rail along x and gravity along -y, [0, -g] (got {g!r})"
            )
        if scene["trajectory.origin"] != "absolute":
            raise SceneError(
                "trajectory.origin: a crane scene gives the load's path in world coordinates; set "
                "'absolute' and trajectory.start = [x, y] of the load, below the rail (y < 0)"
            )
        if scene["trajectory.kind"] == "helix":
            raise SceneError("trajectory.kind: a helix needs a 3-D rope scene")

    def plan(self, scene, workers=None, executor=None, **options):
        from ffcontrol.discrete import plan_crane
        from ffcontrol.discrete_problem import CraneProblem

        return plan_crane(CraneProblem.from_scene(scene, **options))

    def lines(self, plan):
        """What a crane plan says about the realisation, the index and the sequential route.

        Parameters
        ----------
        plan : Plan
            The plan of a scene of this kind.

        Returns
        -------
        iterable of str
            The lines, without line ends.
        """
        st = plan.stats
        r = st.realisation
        yield (
            f"  servo constraint: {r.redundant.class_} in redundant coordinates (rank(H M^-1 B^T) = "
            f"{r.redundant.rank} of 2), {r.generalised.class_} in generalised ones (rank "
            f"{r.generalised.rank}); index {st.index} (the actuation needs the path's derivatives up to "
            f"order {st.derivatives_of_path}), {st.reduced_index} after the minimal extension (Ex. 3.22)"
        )
        yield (
            f"  least rope tension {st.rope_tension_min_N.value:.4g} N at t = "
            f"{st.rope_tension_min_N.t:.4g} s; peak force {st.peak_force_N:.4g} N, peak torque "
            f"{st.peak_torque_Nm:.4g} N m"
        )
        yield from sequential_lines(
            st,
            (
                ("minimal_extension", "BDF2 on the minimal extension (index 3)"),
                ("index5", "BDF2 on (3.64) as it stands (index 5)"),
                ("cg_index5", "continuous Galerkin in time (Rem. 4.21) on (3.64), index 5"),
                (
                    "dg_minimal_extension",
                    "discontinuous Galerkin in time (Rem. 4.22), degree {degree}, on the minimal extension",
                ),
            ),
        )

    def verify(self, plan, options):
        from ffcontrol.discrete import verify_crane

        return verify_crane(plan, options)

    def write_figures(self, plan, directory, snapshots=9):
        from ffcontrol.viz.discrete import crane_snapshots_figure, write_discrete_plots

        return write_discrete_plots(
            plan,
            directory,
            "flat inverse (AD)" if plan.stats.method == "exact" else f"solver.method = {plan.stats.method!r}",
            plan.stats.realisation.redundant.class_,
            extra=[("crane_snapshots", crane_snapshots_figure)],
        )


KIND = register(Crane())
