"""The rotational arm of Sec. 5.2: two rigid links driven at A and B and a flexible beam clamped at C."""

from __future__ import annotations

from ffcontrol.errors import SceneError
from ffcontrol.keys import CONTINUUM_1D, GRAVITY, PLANNED, SPACE_TIME, TRAJECTORY, Key
from ffcontrol.kinds import beam, continuum, register
from ffcontrol.kinds.base import Kind

KEYS = [
    Key("arm.base", "vector2", [0.0, 0.0], "Position of joint A, the fixed end of link 1.", "m"),
    *[
        k
        for i in (1, 2)
        for k in (
            Key(
                f"arm.link{i}.length",
                "float",
                None,
                f"Distance from joint {'AB'[i - 1]} to joint {'BC'[i - 1]}.",
                "m",
                required=True,
                positive=True,
            ),
            Key(f"arm.link{i}.mass", "float", None, f"Mass of link {i}.", "kg", required=True, positive=True),
            Key(
                f"arm.link{i}.com",
                "float",
                None,
                f"Centre of mass of link {i} on its axis, from joint {'AB'[i - 1]}; default the middle.",
                "m",
            ),
            Key(
                f"arm.link{i}.inertia",
                "float",
                None,
                f"Moment of inertia of link {i} about its centre of mass; default a slender uniform rod, m l^2 / 12.",
                "kg m^2",
                nonnegative=True,
            ),
        )
    ],
    Key(
        "arm.hub.mass",
        "float",
        0.0,
        "Mass of the hub at C that clamps the beam (carried by link 2).",
        "kg",
        nonnegative=True,
    ),
    Key(
        "arm.hub.inertia",
        "float",
        0.0,
        "Moment of inertia of the hub about C (turns with the beam's clamp).",
        "kg m^2",
        nonnegative=True,
    ),
    Key(
        "arm.elbow",
        "choice",
        "up",
        "Branch of the inverse kinematics (5.15): `up` puts joint B on the left "
        "of the line from A to C (above it when C lies to the right of A), q2 < 0; `down` on the right.",
        choices=("up", "down"),
    ),
    Key(
        "arm.singular_margin",
        "float",
        0.05,
        "Least admissible |sin q2| along the path: closer to a "
        "stretched or folded arm the plan is refused as singular.",
        positive=True,
        maximum=1.0,
    ),
]


class Arm(Kind):
    """The rotational arm: two rigid links driven at joints A and B and a flexible beam clamped at C.

    Registered as ``scene.kind = "arm"``; the methods are those of :class:`~ffcontrol.kinds.base.Kind`.
    """

    name = "arm"
    summary = "the rotational `arm` of Sec. 5.2 (two rigid links and a beam)"
    # not solver.extrapolate: the joint torques come from the clamp's motion differentiated twice, and
    # the extrapolated torques drive the open-loop arm off its path in the forward check (measured)
    uses = tuple(k for k in GRAVITY + PLANNED + SPACE_TIME + CONTINUUM_1D if k != "solver.extrapolate")
    uses += TRAJECTORY + beam.SHARED + ("limits.torque_max", "limits.joint_speed_max")
    # the lengths fix the planned joint angles' geometry, so only masses, inertias and the beam's
    # stiffnesses and densities are perturbed
    perturbable = (
        "arm.link1.mass",
        "arm.link2.mass",
        "arm.link1.inertia",
        "arm.link2.inertia",
        "arm.hub.mass",
        "arm.hub.inertia",
        "beam.EA",
        "beam.GA",
        "beam.EI",
        "beam.rhoA",
        "beam.rhoI",
        "beam.end.mass",
    )

    def perturbed(self, plan, scene):
        import dataclasses

        from ffcontrol.arm_problem import from_scene

        problem = from_scene(scene)
        beam = dataclasses.replace(plan.beam, problem=dataclasses.replace(plan.beam.problem, model=problem.beam))
        return dataclasses.replace(plan, problem=problem, beam=beam, verification=None)

    def limit_measures(self, plan):
        import numpy as np

        from ffcontrol.limits import Measure

        out = []
        for j, joint in enumerate("ABC"):
            torque, speed = np.abs(plan.u[:, j]), np.abs(plan.qd[:, j])
            out.append(Measure("limits.torque_max", f"the torque at joint {joint}", "N m", plan.t, torque, component=j))
            out.append(
                Measure("limits.joint_speed_max", f"the speed of joint {joint}", "rad/s", plan.t, speed, component=j)
            )
        return out

    tables = ("arm",)
    plan_modules = ("ffcontrol.arm", "ffcontrol.arm_problem", "pinocchio")
    figure_family = "ffcontrol.viz.arm_figures"
    page_family = "ffcontrol.viz.arm_page"
    infer_rank = 10
    tolerance = 0.02

    def keys(self):
        return KEYS

    def claims(self, data, flat):
        return "arm" in data or super().claims(data, flat)

    def fields(self, flat):
        return 3  # the tool pose x, y, theta

    def validate(self, scene):
        for i in (1, 2):
            com, length = scene[f"arm.link{i}.com"], scene[f"arm.link{i}.length"]
            if com is not None and not 0 <= com <= length:
                raise SceneError(
                    f"arm.link{i}.com: must lie on the link, in [0, arm.link{i}.length = {length:g}] m (got {com!r})"
                )
        if len(scene["gravity"]) != 2:
            raise SceneError(f"gravity: an arm scene is planar, 2 components (got {len(scene['gravity'])})")
        if scene["trajectory.origin"] != "absolute":
            raise SceneError(
                "trajectory.origin: an arm scene gives the tool path in world coordinates; set "
                "'absolute' and trajectory.start = [x, y, theta] of P"
            )
        if scene["trajectory.kind"] == "helix":
            raise SceneError("trajectory.kind: a helix needs a 3-D rope scene")

    def plan(self, scene, workers=None, executor=None, **options):
        from ffcontrol.arm import plan_arm
        from ffcontrol.arm_problem import from_scene

        return plan_arm(from_scene(scene, **options))

    def report(self, plan, scene):
        st, bs = plan.stats, plan.beam.stats
        yield (
            f"{scene['scene.name']}: beam {bs.unknowns} unknowns, {bs.newton.iterations} Newton "
            f"iterations, relative residual {bs.newton.residual:.1e}; arm {st.runtime_s:.3f} s in all"
        )
        ms = st.min_abs_sin_q2
        yield (
            f"  clamp angle at rest {st.clamp_angle_at_rest_rad:.4g} rad; elbow {st.elbow}, least "
            f"|sin q2| {ms.value:.3g} at t = {ms.t:.4g} s; IK residual {st.ik_residual_max_m:.1e} m"
        )
        yield "  peak torques " + ", ".join(f"{k} {v:.4g} N m" for k, v in st.peak_torque_Nm.items())

    def check(self, scene, estimate):
        from ffcontrol.arm import check_arm
        from ffcontrol.arm_problem import from_scene

        prep, sub, lines = check_arm(from_scene(scene))
        return continuum.check(sub, estimate, prep, beam.KIND.model_line(prep), extra=lines)

    def mesh_keys(self, scene):
        from ffcontrol.arm_problem import MESH_KEYS

        return list(MESH_KEYS)

    def footprint(self, scene, sizes, parallel=None):
        from ffcontrol.arm_problem import MESH_KEYS, footprint
        from ffcontrol.problem import SolverOptions

        return footprint(SolverOptions.from_scene(scene), {k: sizes.get(k, scene[k]) for k in MESH_KEYS})

    def verify(self, plan, options):
        from ffcontrol.verify.arm import verify_arm

        return verify_arm(plan, options)

    def verification_report(self, plan, verification):
        return continuum.exudyn_report(verification, "beam elements")

    def bench_fields(self, plan, scene):
        return continuum.bench_fields(plan.beam.stats)  # the solver figures are the beam's


KIND = register(Arm())
