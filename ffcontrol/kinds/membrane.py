"""The plane-stress membrane of Ex. 4.31: one edge actuated, the opposite edge on a prescribed path."""

from __future__ import annotations

from ffcontrol.errors import SceneError
from ffcontrol.keys import PLANNED, SMALLEST, SPACE_TIME, TRAJECTORY, Key
from ffcontrol.kinds import register
from ffcontrol.kinds.base import Kind

KEYS = [
    Key(
        "membrane.E",
        "float",
        None,
        "Young's modulus of the plane-stress St. Venant-Kirchhoff law.",
        "Pa",
        required=True,
        positive=True,
    ),
    Key("membrane.nu", "float", None, "Poisson's ratio.", "", required=True, minimum=0.0, maximum=0.499),
    Key("membrane.rho", "float", None, "Mass density.", "kg/m^3", required=True, positive=True),
    Key(
        "membrane.thickness",
        "float",
        1.0,
        "Thickness: tractions are per unit reference edge length, masses per unit reference area.",
        "m",
        positive=True,
    ),
    Key(
        "membrane.size",
        "vector2",
        None,
        "Edge lengths (s_1, s_2) of the rectangular reference domain.",
        "m",
        required=True,
    ),
    Key(
        "membrane.origin",
        "vector2",
        [0.0, 0.0],
        "Reference position of the corner with the smallest s_1 and "
        "s_2; the edge s_1 = origin_1 is actuated, the edge s_1 = origin_1 + size_1 follows the trajectory, the "
        "other two are free.",
        "m",
    ),
    Key(
        "membrane.elements",
        "int2",
        None,
        "Space elements (n_1, n_2) along s_1 and s_2 (trilinear space-time hexahedra with time.elements along t).",
        required=True,
    ),
    Key(
        "membrane.traction_elements",
        "int",
        1,
        "Linear pieces along the actuated edge that interpolate the "
        "traction; the servo constraint is tested with the same functions.  1 (linear) keeps the edge straight "
        "in the weak sense and is well posed; up to membrane.elements[1] (the thesis's nodal traction) the "
        "discrete problem grows ill-conditioned exponentially with it (docs/membrane.md).",
        minimum=1,
    ),
]


class Membrane(Kind):
    """The plane-stress membrane: a two-dimensional continuum planned in space-time.

    Registered as ``scene.kind = "membrane"``; the methods are those of :class:`~ffcontrol.kinds.base.Kind`.
    """

    name = "membrane"
    summary = "the plane-stress `membrane` of Ex. 4.31"
    uses = PLANNED + SPACE_TIME + TRAJECTORY + ("solver.linear_solver",)
    linear_solvers = ("march", "chord", "direct")
    tables = ("membrane",)
    plan_modules = ("ffcontrol.membrane", "ffcontrol.membrane_problem", "flexible.spacetime.product")
    verify_modules = ("ffcontrol.verify.membrane",)
    infer_rank = 30
    tolerance = 0.01
    actuation_field = "traction"

    def keys(self):
        return KEYS

    def fields(self, flat):
        return 2  # it moves in its own plane

    def validate(self, scene):
        if scene["trajectory.kind"] not in ("constant", "line"):
            raise SceneError(
                f"trajectory.kind: the membrane's edge translates; use 'line' (got {scene['trajectory.kind']!r})"
            )
        if scene["trajectory.origin"] != "equilibrium":
            raise SceneError(
                "trajectory.origin: the membrane's trajectory is the displacement of its prescribed "
                "edge from the reference configuration; leave it 'equilibrium'"
            )
        n = scene["membrane.elements"]
        if scene["membrane.traction_elements"] > n[1]:
            raise SceneError(
                f"membrane.traction_elements: at most membrane.elements[1] = {n[1]} (got "
                f"{scene['membrane.traction_elements']})"
            )
        if not min(scene["membrane.size"]) >= SMALLEST:
            raise SceneError(
                f"membrane.size: must be two positive lengths, at least {SMALLEST:g} m (got {scene['membrane.size']!r})"
            )

    def plan(self, scene, workers=None, executor=None, **options):
        from ffcontrol.membrane import plan_membrane
        from ffcontrol.membrane_problem import from_scene
        from ffcontrol.memory import require_fits

        # from the mesh sizes, before the spatial mesh or the system is built
        require_fits(scene, linear_solver=options.get("linear_solver"))
        return plan_membrane(from_scene(scene, **options))

    def report(self, plan, scene):
        st = plan.stats
        nw = st.newton
        yield (
            f"{scene['scene.name']}: membrane {st.mesh.n1} x {st.mesh.n2} x {st.mesh.n_t} "
            f"space-time elements, {st.unknowns} unknowns, {nw.iterations} Newton iterations "
            f"({st.linear_solver}, {nw.factorisations} factorisation{'s' if nw.factorisations != 1 else ''}), "
            f"relative residual "
            f"{nw.residual:.1e}, {st.runtime_s:.3f} s"
        )
        cL, cT = st.wave_speeds.plane_stress
        yield (
            f"  wave speeds (plane stress) c_L {cL:.4g} m/s, c_T {cT:.4g} m/s; travel time across "
            f"{st.travel_time_s:.4g} s; largest Green strain {st.max_green_strain:.3g}; peak traction "
            f"{st.peak_traction_N_per_m:.4g} N/m"
        )
        yield (
            f"  prescribed edge: largest deviation from its target {st.edge_deviation_max_m:.3e} m "
            f"({st.traction_elements} linear piece(s) of traction along the actuated edge)"
        )

    def verification_report(self, plan, verification):
        ver = verification
        return [
            f"  verification ({ver.settings['model']}, {ver.runtime_s:.3f} s): tracking error of the prescribed "
            f"edge max {ver.max_error:.3e} m (at t = {ver.worst_time:.4g} s), RMS {ver.rms_error:.3e} m"
            + (
                ""
                if plan.trajectory.tf is None
                else f"; max {ver.settings['max_tracking_error_during_motion_m']:.3e} m until the end of the motion at "
                f"t = {plan.trajectory.tf:.4g} s"
            )
        ]

    def check(self, scene, estimate):
        from ffcontrol.footprint import product_counts
        from ffcontrol.membrane import prepare_membrane
        from ffcontrol.membrane_problem import from_scene
        from ffcontrol.memory import describe

        problem = from_scene(scene)
        prep = prepare_membrane(problem)
        n1, n2 = prep["mesh"].shape
        nt = len(prep["t"]) - 1
        p = problem.traction_elements
        counts = product_counts(n1, n2, nt, p)
        cL, cT = prep["wave_speeds"]["plane_stress"]
        pl, _ = prep["wave_speeds"]["plane_strain"]
        yield f"scene {problem.scene_name}: valid (membrane)"
        yield (
            f"  wave speeds of the linearised law (Ex. 4.7): plane stress c_L {cL:.4g}, c_T {cT:.4g} m/s; plane "
            f"strain c_L {pl:.4g} m/s; the slowest wave crosses the membrane in {prep['travel_time']:.4g} s"
        )
        yield (
            f"  mesh {n1} x {n2} x {nt} hexahedra, {counts['unknowns']} unknowns, {counts['nonzeros']} Jacobian "
            f"nonzeros; traction in {p} linear piece(s) along the actuated edge"
        )
        yield f"  solver: {estimate.how}"
        yield f"  {describe(estimate)}"

    def mesh_keys(self, scene):
        return ["membrane.elements", "time.elements"]

    def footprint(self, scene, sizes, parallel=None):
        from ffcontrol.footprint import estimate_membrane

        n1, n2 = sizes.get("membrane.elements", scene["membrane.elements"])
        return estimate_membrane(
            n1,
            n2,
            sizes.get("time.elements", scene["time.elements"]),
            scene["membrane.traction_elements"],
            scene["solver.linear_solver"],
        )

    def verify(self, plan, options):
        from ffcontrol.verify.membrane import verify_membrane

        return verify_membrane(plan, options)

    def write_figures(self, plan, directory, snapshots=9):
        from ffcontrol.viz.membrane import write_membrane_plots

        return write_membrane_plots(plan, directory, snapshots=snapshots)

    def write_page(self, plan, path):
        from ffcontrol.viz.membrane_animation import write_membrane_animation

        return write_membrane_animation(plan, path)

    def bench_fields(self, plan, scene):
        st = plan.stats
        return {
            "solve_s": st.newton.time_s,
            "unknowns": st.unknowns,
            "iterations": st.newton.iterations,
            "mesh": f"{st.mesh.n1}x{st.mesh.n2}x{st.mesh.n_t}",
            "factorisations": int(st.newton.factorisations),
            "linear_solver": st.linear_solver,
            "jacobian_nonzeros": int(st.jacobian_nonzeros),
            "peak_traction_N_per_m": float(st.peak_traction_N_per_m),
            "max_green_strain": float(st.max_green_strain),
            "edge_deviation_m": float(st.edge_deviation_max_m),
        }


KIND = register(Membrane())
