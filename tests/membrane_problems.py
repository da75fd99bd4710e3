"""The membrane of Ex. 4.31 as an inverse problem built in Python, for the tests of its numerics: a change
of the example file cannot change what they check (tests/test_membrane.py shows that this problem gives
the plan of its scene)."""

from dataclasses import replace

from ffcontrol import trajectories as tr
from ffcontrol.membrane_problem import SOLVER, MembraneProblem
from flexible.models.membrane import Membrane


def membrane_problem(n=4, n_t=40, traction_elements=1, displacement=(1.0, 1.0), **solver):
    """Ex. 4.31 (E = 100, nu = 0.3, rho = 1, thickness 1 on [0.5, 1] x [0, 0.5]; the right edge translated
    by ``displacement`` on a composite step from t = 2 to 4 s, window [0, 6] s) on ``n x n x n_t`` elements;
    ``solver`` replaces fields of the solver options (``check_mesh=False``, ``linear_solver="direct"``)."""
    return MembraneProblem(
        scene_name="python",
        model=Membrane(100.0, 0.3, 1.0, 1.0),
        origin=(0.5, 0.0),
        size=(0.5, 0.5),
        elements=(n, n),
        traction_elements=traction_elements,
        t_start=0.0,
        t_end=6.0,
        time_elements=n_t,
        trajectory=tr.line([0.0, 0.0], list(displacement), profile="composite_step", t0=2.0, tf=4.0),
        solver=replace(SOLVER, **solver),
    )
