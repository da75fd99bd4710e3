"""The cooperative transport of a rigid body by four ropes (thesis Sec. 5.1, Ex. 5.3)."""

from __future__ import annotations

from ffcontrol.errors import SceneError
from ffcontrol.executors import check_executor
from ffcontrol.keys import CARRIER_LIMITS, CONTINUUM_1D, GRAVITY, PLANNED, POSE, ROPE_LIMITS, SMALLEST, SPACE_TIME, Key
from ffcontrol.kinds import register, rope
from ffcontrol.kinds.base import Kind

KEYS = [
    Key("body.mass", "float", None, "Mass of the rigid body.", "kg", required=True, positive=True),
    Key("body.box", "vector", None, "Side lengths of a homogeneous box (gives the inertia).", "m"),
    Key(
        "body.inertia",
        "vector",
        None,
        "Principal moments of inertia about the centre of mass, body axes (instead of body.box).",
        "kg m^2",
    ),
    Key(
        "body.attachments",
        "points",
        None,
        "Four rope attachment points in body coordinates, relative to "
        "the centre of mass; they must span a tetrahedron.",
        "m",
        required=True,
    ),
    Key("body.start", "vector", [0.0, 0.0, 0.0], "Centre of mass at time.start.", "m"),
    Key(
        "stress.kind",
        "choice",
        "prescribed",
        "Internal stress Lambda of the body (Rem. 5.1): `prescribed` "
        "constant components, or `optimal`: chosen on the time grid to keep every rope taut with small "
        "forces and a smooth Lambda(t).",
        choices=("prescribed", "optimal"),
    ),
    Key(
        "stress.lambda",
        "vector6",
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        "Components (11, 22, 33, 12, 13, 23) of the prescribed Lambda; Ex. 5.3 (5.12) uses (0, 0, M g, 0, 0, 0).",
        "N m",
    ),
    Key(
        "stress.margin",
        "float",
        0.5,
        "Least pull of every rope on the body along 'up' (optimal stress).",
        "N",
        nonnegative=True,
    ),
    Key(
        "stress.cone",
        "float",
        None,
        "Half angle of a cone about 'up' that every rope force must stay in (optimal stress; none if not given).",
        "deg",
        positive=True,
    ),
    Key(
        "stress.smoothing",
        "float",
        1.0,
        "Weight of the smoothness of Lambda(t) against small contact forces (optimal stress).",
        nonnegative=True,
    ),
    Key("solver.workers", "int", 2, "Parallel rope solves (transport); 1 solves them in this process.", minimum=1),
    Key(
        "solver.executor",
        "str",
        "process",
        "`process` (a process pool of solver.workers), `serial`, or a "
        "dask.distributed scheduler: `dask://HOST:PORT` (a host name or IP address, an IPv6 one in brackets, "
        "and a port 1..65535) or the path of an existing scheduler file (JSON with the scheduler's `address`, "
        "relative to the working directory); anything else is refused when the scene is read.",
        check=check_executor,
    ),
    Key(
        "solver.executor_timeout",
        "float",
        10.0,
        "Seconds to wait for the dask scheduler of solver.executor "
        "to answer; a scheduler that does not is refused (exit code 2).",
        "s",
        positive=True,
        maximum=3600.0,
    ),
]
#: the body's keys the pendulum takes for its body
SHARED_BODY = ("body.mass", "body.box", "body.inertia")


def check_body(scene):
    """The checks of a rigid body's box or inertia (transport and pendulum).

    Parameters
    ----------
    scene : Scene
        A scene with the ``body`` keys.

    Raises
    ------
    SceneError
        If ``body.box`` or ``body.inertia`` has a component below the smallest size allowed.
    """
    for k in ("body.box", "body.inertia"):
        if scene[k] is not None and not min(scene[k]) >= SMALLEST:
            raise SceneError(f"{k}: must be three positive numbers, at least {SMALLEST:g} (got {scene[k]!r})")
    J = scene["body.inertia"]
    if J is not None and any(J[i] > J[(i + 1) % 3] + J[(i + 2) % 3] for i in range(3)):
        raise SceneError(
            f"body.inertia: the principal moments of a body satisfy J1 <= J2 + J3 (and so on cyclically) (got {J!r})"
        )


class Transport(Kind):
    """The cooperative transport of a rigid body by four ropes, planned in space-time.

    Registered as ``scene.kind = "transport"``; the methods are those of :class:`~ffcontrol.kinds.base.Kind`.
    """

    name = "transport"
    summary = "the cooperative `transport` of a rigid body by four ropes (Sec. 5.1)"
    uses = GRAVITY + PLANNED + SPACE_TIME + CONTINUUM_1D + POSE + rope.SHARED + ROPE_LIMITS + CARRIER_LIMITS
    uses += ("limits.pull_min",)
    motion_keys = ("pose.t0", "pose.tf")
    perturbable = ("rope.EA", "rope.rhoA", "rope.L", "body.mass")

    def perturbed(self, plan, scene):
        import dataclasses

        from ffcontrol.transport_problem import from_scene

        # the verifier builds the body and the ropes from these; the body starts at its planned pose,
        # on ropes in equilibrium with the planned contact forces
        problem = from_scene(scene, workers=1, executor="serial")
        return dataclasses.replace(plan, problem=problem, body=problem.body, verification=None)

    def limit_measures(self, plan):
        import numpy as np

        from ffcontrol.limits import Measure, rope_measures

        out = []
        for k, r in enumerate(plan.ropes):
            out += rope_measures(r)
            pull = np.linalg.norm(plan.contact[:, k], axis=1)  # the force rope k applies to the body
            out.append(Measure("limits.pull_min", f"the pull of {r.name} on the body", "N", plan.t, pull, lower=True))
        return out

    tables = ("body",)
    plan_modules = ("ffcontrol.cascade",)
    figure_family = "ffcontrol.viz.transport_figures"
    page_family = "ffcontrol.viz.transport_page"
    infer_rank = 70
    tolerance = 0.01

    def keys(self):
        return KEYS

    def fields(self, flat):
        return 3

    def validate(self, scene):
        if len(scene["gravity"]) != 3:
            raise SceneError(f"gravity: a transport scene is 3-D (got {len(scene['gravity'])} components)")
        if (scene["body.box"] is None) == (scene["body.inertia"] is None):
            raise SceneError("body.box: give either body.box or body.inertia")
        if not scene["pose.tf"] > scene["pose.t0"]:
            raise SceneError(f"pose.tf: must be greater than pose.t0 (got {scene['pose.tf']!r})")
        if scene["stress.kind"] == "optimal" and scene["time.elements"] < 3:
            raise SceneError(
                f"time.elements: an optimal stress is a cubic spline through at least 4 time nodes, "
                f"so at least 3 time elements (got {scene['time.elements']})"
            )
        if not sum(g * g for g in scene["gravity"]) > 0:
            raise SceneError(
                "gravity: a transport scene needs gravity: the ropes pull the body 'up', against it "
                f"(got {scene['gravity']!r})"
            )
        check_body(scene)
        rope.check_law(scene)

    def plan(self, scene, workers=None, executor=None, **options):
        from ffcontrol.cascade import plan_transport
        from ffcontrol.transport_problem import from_scene

        result = plan_transport(from_scene(scene, workers=workers, executor=executor, **options))
        for r in result.ropes:
            rope.attach_carrier(r, scene)
        return result

    def report(self, plan, scene):
        st, sm = plan.stats, plan.summary()
        yield (
            f"{scene['scene.name']}: body and {len(plan.ropes)} ropes, {sm['unknowns']} unknowns, at most "
            f"{sm['newton_iterations']} Newton iterations, {st.runtime_s:.3f} s ({st.executor})"
        )
        yield f"  internal stress {st.stress_kind}; least pull of a rope on the body {st.min_pull_N:.4g} N"
        for r in plan.ropes:
            yield (
                f"  {r.name}: travel time {r.stats.travel_time_s:.4g} s, min stretch "
                f"{r.stats.min_stretch.value:.4g}, peak force {abs(r.u).max():.4g} N"
            )

    def check(self, scene, estimate):
        import numpy as np
        from ffcontrol.cascade import prepare_transport
        from ffcontrol.footprint import spacetime_counts
        from ffcontrol.memory import describe
        from ffcontrol.planner import prepare_problem
        from ffcontrol.transport_problem import from_scene

        problem = from_scene(scene)
        tp = prepare_transport(problem)
        body, pull = tp["body"], tp["contact"] @ tp["up"]
        yield f"scene {problem.scene_name}: valid"
        yield (
            f"  body: mass {body.mass:g} kg, Euler tensor diag {np.round(np.diag(body.euler), 4).tolist()}, "
            f"attachments span a tetrahedron; internal stress {problem.stress.kind}"
        )
        yield (
            f"  contact forces: least pull along 'up' {pull.min():.4g} N (rope "
            f"{int(np.argmin(pull.min(axis=0))) + 1}), largest force {np.linalg.norm(tp['contact'], axis=2).max():.4g} N"
        )
        for k, rope_problem in enumerate(tp["jobs"]):
            prep = prepare_problem(rope_problem)
            mesh, m = prep["mesh"], prep["model"].n_fields
            unknowns = spacetime_counts(mesh.n_s, mesh.n_t, m)["unknowns"]
            yield (
                f"  rope{k + 1}: equilibrium length {prep['length0']:.4f} m, stretch {prep['stretch0'].min():.4g} "
                f".. {prep['stretch0'].max():.4g}, travel time {prep['travel_time']:.4g} s, {unknowns} unknowns, "
                f"march stability estimate {prep['amplification']:.3g}"
            )
        yield f"  solver: {estimate.how}"
        yield f"  {describe(estimate)}"

    def mesh_keys(self, scene):
        return ["rope.elements", "time.elements"]

    def parallel(self, scene, workers=None, executor=None):
        from ffcontrol.transport_problem import ExecutorOptions

        return ExecutorOptions.from_scene(scene, workers, executor).parallel

    def footprint(self, scene, sizes, parallel=None):
        from ffcontrol.transport_problem import footprint, from_scene, resized

        return footprint(resized(from_scene(scene), sizes), parallel)

    def verify(self, plan, options):
        from ffcontrol.verify.transport import verify_transport

        return verify_transport(plan, options)

    def verification_report(self, plan, verification):
        from ffcontrol.kinds import continuum

        return continuum.exudyn_report(verification, "segments per rope")

    def bench_fields(self, plan, scene):
        sm = plan.summary()
        return {
            "solve_s": plan.stats.ropes_s,
            "unknowns": sm["unknowns"],
            "iterations": sm["newton_iterations"],
            "mesh": f"4x{plan.problem.rope.elements}x{plan.problem.time_elements}",
        }


KIND = register(Transport())
