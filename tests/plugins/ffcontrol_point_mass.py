"""A kind of system registered from outside ffcontrol: a point mass driven by a force.

It exists for the tests of the registry: a package adds it through the entry-point group
``ffcontrol.kinds`` and no file of ffcontrol names it.  Its inverse dynamics is exact,
``u = m (gamma'' - g)``, and its forward check integrates ``m x'' = u + m g``.
"""

from dataclasses import dataclass, field

import numpy as np

from ffcontrol.keys import GRAVITY, PLANNED, TRAJECTORY, Key
from ffcontrol.kinds import Kind
from ffcontrol.plan_protocol import PlanMethods


@dataclass
class PointMassPlan(PlanMethods):
    scene_name: str
    t: np.ndarray
    u: np.ndarray
    u_names: list
    trajectory: object
    mass: float = 1.0
    gravity: tuple = (0.0, 0.0, 0.0)
    stats: dict = field(default_factory=dict)
    verification: object = None
    kind: str = "point_mass"
    name: str = "mass"

    def arrays(self):
        return {"t": self.t, "u": self.u, "u_names": np.array(self.u_names)}

    def summary(self):
        out = {"scene": self.scene_name, **self.stats}
        if self.verification is not None:
            out["verification"] = self.verification.summary()
        return out


class PointMass(Kind):
    name = "point_mass"
    summary = "a `point_mass` driven by a force (a test plugin)"
    uses = GRAVITY + PLANNED + TRAJECTORY
    tables = ("mass",)
    infer_rank = 5
    tolerance = 1e-3
    animated = False

    def keys(self):
        return [Key("mass.m", "float", None, "Mass.", "kg", required=True, positive=True)]

    def plan(self, scene, workers=None, executor=None, **options):
        from ffcontrol.problem import build_trajectory

        t = np.linspace(scene["time.start"], scene["time.end"], scene["time.elements"] + 1)
        traj = build_trajectory(scene, "trajectory", scene["trajectory.start"], scene["gravity"])
        _, _, acc = traj.evaluate(t)
        u = scene["mass.m"] * (acc - np.asarray(scene["gravity"]))
        d = u.shape[1]
        return PointMassPlan(
            scene["scene.name"],
            t,
            u,
            [f"mass.f{c}" for c in "xyz"[:d]],
            traj,
            mass=scene["mass.m"],
            gravity=tuple(scene["gravity"]),
            stats={"runtime_s": 0.0},
        )

    def report(self, plan, scene):
        return [f"{scene['scene.name']}: point mass, peak force {np.abs(plan.u).max():.4g} N"]

    def footprint(self, scene, sizes, parallel=None):
        n = 8 * 10 * (sizes.get("time.elements", scene["time.elements"]) + 1)
        return dict(
            total=n,
            items={"time-node arrays": n},
            solver="closed form",
            how="closed form",
            lower=n,
            lower_items={"time-node arrays": n},
            unknowns=None,
            nonzeros=None,
            notes=[],
        )

    def verify(self, plan, options):
        from ffcontrol.verify.result import Verification

        m, g = plan.mass, np.asarray(plan.gravity)
        t, u = plan.t, plan.u
        pos, vel, _ = plan.trajectory.evaluate(t[:1])
        x, v = pos[0].copy(), vel[0].copy()
        sim = [x.copy()]
        for j in range(len(t) - 1):  # velocity Verlet with the force linear in between
            h = t[j + 1] - t[j]
            a0, a1 = u[j] / m + g, u[j + 1] / m + g
            x = x + h * v + h * h / 6 * (2 * a0 + a1)
            v = v + h / 2 * (a0 + a1)
            sim.append(x.copy())
        sim = np.array(sim)
        want = plan.trajectory.position(t)
        err = np.linalg.norm(sim - want, axis=1)
        dist = float(np.sum(np.linalg.norm(np.diff(want, axis=0), axis=1)))
        return Verification(
            t=t,
            prescribed=want,
            simulated=sim,
            error=err,
            distance=dist,
            runtime_s=0.0,
            size=1.0,
            settings={"model": "exact integration of m x'' = u + m g", "steps": len(t) - 1, "elements": 0},
        )


KIND = PointMass()
