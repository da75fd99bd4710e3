"""The ropes of the thesis examples (Ex. 4.23-4.26) as inverse problems built in Python, for the tests of
the numerics: a change of an example file cannot change what they check (tests/test_problem.py shows that
such a problem equals its scene's)."""

import numpy as np

from ffcontrol import trajectories as tr
from ffcontrol.problem import ContinuumProblem, GivenPath, SolverOptions
from flexible.models.base import EndCondition
from flexible.models.string import String


def string_problem(case, n_s, n_t, profile=None, **solver):
    """The rope of Ex. 4.23 (``bar``), 4.24 (``line``), 4.25 (``mass``) or 4.26 (``helix``) with the
    examples' data, written in Python; ``profile`` replaces the example's time profile."""
    mass = EndCondition("mass", 1.0)
    if case == "bar":
        model, t_end = String(1.0, 1.0, 1.0, [0.0], law="linear"), 4.0
        path = tr.line([0.0], [1.0], profile=profile or "smooth_step", t0=1.0, tf=3.0)
    elif case == "line":
        model, t_end = String(1.0, 1.0, 1.0, [0.0, -9.81]), 6.0
        path = tr.line([0.0, 0.0], [1.0, 1.0], profile=profile or "smooth_step", t0=2.0, tf=4.0)
    elif case == "mass":
        model, t_end = String(10.0, 1.0, 1.0, [0.0, -9.81], end=mass), 4.0
        path = tr.line([0.0, 0.0], [1.0, 1.0], profile=profile or "smooth_step", t0=1.0, tf=3.0)
    else:
        model, t_end = String(10.0, 1.0, 1.0, [0.0, 0.0, -9.81], end=mass), 10.0
        # the scene's helix winds about the axis against gravity
        path = tr.helix(
            [0.0, 0.0, 0.0], 1.0, 1.0, 5.0, axis=[0.0, 0.0, 9.81], profile=profile or "composite_step", t0=2.0, tf=8.0
        )
    fields = tuple(range(model.n_fields))
    return ContinuumProblem(
        kind="rope",
        name="bar" if case == "bar" else "rope",
        scene_name="python",
        model=model,
        elements=n_s,
        t_start=0.0,
        t_end=t_end,
        time_elements=n_t,
        path=GivenPath(path, relative=True),
        servo_components=fields,
        actuated_components=fields,
        equilibrium={"anchor": None, "direction": None},
        solver=SolverOptions(**solver),
    )


def beam_problem(case, n_s, n_t, **solver):
    """The planar beam of Ex. 4.29 (``circle``: its end on a quarter circle about the anchor) or Ex. 4.30
    (``line``: its end on a straight line) with the examples' data, position and angle prescribed and all of
    fx, fy, m actuated, written in Python."""
    from flexible.models.beam import PlanarBeam

    beam = PlanarBeam(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, gravity=(0.0, 0.0))
    if case == "circle":
        # the arc is absolute: it starts where the unloaded beam ends and turns about the anchor
        arc = tr.arc([1.0, 0.0, 0.0], [0.0, 0.0], np.pi / 2, profile="composite_step", t0=2.0, tf=4.0)
        path, start = GivenPath(arc), (1.0, 0.0, 0.0)
    else:
        path, start = (
            GivenPath(tr.line([0.0] * 3, [1.0, 1.0, 0.0], profile="composite_step", t0=2.0, tf=4.0), True),
            None,
        )
    return ContinuumProblem(
        kind="beam",
        name="beam",
        scene_name="python",
        model=beam,
        elements=n_s,
        t_start=0.0,
        t_end=6.0,
        time_elements=n_t,
        path=path,
        start=start,
        servo_components=(0, 1, 2),
        actuated_components=(0, 1, 2),
        equilibrium={"anchor": [0.0, 0.0, 0.0], "held": [0, 1, 2]},
        solver=SolverOptions(**solver),
    )
