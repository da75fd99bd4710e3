"""The oscillator on a carriage of Ex. 3.15: a spring inclined against the rail, a mass on it."""

from __future__ import annotations

import math

from ffcontrol.errors import SceneError
from ffcontrol.keys import Key
from ffcontrol.kinds import register
from ffcontrol.kinds.crane import Discrete, sequential_lines

KEYS = [
    Key(
        "carriage.angle",
        "float",
        None,
        "Inclination phi of the spring against the rail (Ex. 3.15): 0 horizontal, pi/2 vertical.",
        "rad",
        required=True,
        minimum=0.0,
        maximum=math.pi / 2,
    ),
    Key(
        "carriage.mass",
        "float",
        1.0,
        "Mass of the carriage (m_1), driven by the horizontal force F.",
        "kg",
        positive=True,
    ),
    Key(
        "carriage.oscillator_mass",
        "float",
        1.0,
        "Mass on the spring (m_2), whose horizontal position follows the trajectory.",
        "kg",
        positive=True,
    ),
    Key("carriage.stiffness", "float", 1.0, "Spring stiffness k.", "N/m", positive=True),
]


class Carriage(Discrete):
    """The oscillator on a carriage: a small discrete system planned by its exact inverse.

    Registered as ``scene.kind = "carriage"``; the methods are those of :class:`~ffcontrol.kinds.base.Kind`.
    """

    name = "carriage"
    summary = "the oscillator on a `carriage` of Ex. 3.15"
    what = "oscillator on a carriage"
    tables = ("carriage",)
    plan_modules = ("ffcontrol.discrete", "ffcontrol.discrete_problem", "control", "scipy.sparse.linalg")
    verify_modules = ()
    infer_rank = 40

    def keys(self):
        return KEYS

    def fields(self, flat):
        return 1  # the mass's position along the rail

    def validate(self, scene):
        super().validate(scene)
        if scene["trajectory.kind"] not in ("constant", "line"):
            raise SceneError(
                f"trajectory.kind: the carriage's mass moves along x only; use 'line' "
                f"(got {scene['trajectory.kind']!r})"
            )

    def plan(self, scene, workers=None, executor=None, **options):
        from ffcontrol.discrete import plan_carriage
        from ffcontrol.discrete_problem import CarriageProblem

        return plan_carriage(CarriageProblem.from_scene(scene, **options))

    def lines(self, plan):
        """What a carriage plan says about the realisation, the index and the sequential route.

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
        zeros = ", ".join(f"{re:.4g}{im:+.4g}j" for re, im in st.zeros) or "none"
        yield (
            f"  servo constraint: {r.class_} (H M^-1 B^T = {r.norm_P:.4g}), relative degree "
            f"{st.relative_degree}, index {st.index}; internal dynamics {st.internal_dynamics} "
            f"({st.internal_dynamics_size} states, zeros: {zeros}); peak force {st.peak_force_N:.4g} N"
        )
        yield from sequential_lines(
            st,
            (
                ("bdf2", "BDF2 on the servo-constrained DAE"),
                ("cg", "continuous Galerkin in time (Rem. 4.21) on the same DAE"),
                ("dg", "discontinuous Galerkin in time (Rem. 4.22), degree {degree}, on the same DAE"),
            ),
        )

    def verify(self, plan, options):
        from ffcontrol.discrete import verify_carriage

        return verify_carriage(plan, options)

    def write_figures(self, plan, directory, snapshots=9):
        from ffcontrol.viz.discrete import write_discrete_plots

        return write_discrete_plots(
            plan,
            directory,
            "normal-form inverse (AD)" if plan.stats.method == "exact" else f"solver.method = {plan.stats.method!r}",
            plan.stats.realisation.class_,
        )


KIND = register(Carriage())
