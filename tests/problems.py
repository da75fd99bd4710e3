"""The ropes of the thesis examples (Ex. 4.23-4.26) as inverse problems built in Python, for the tests of
the numerics: a change of an example file cannot change what they check (tests/test_problem.py shows that
such a problem equals its scene's)."""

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
