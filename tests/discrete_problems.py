"""The discrete examples of Ch. 3 (the crane of Ex. 3.17, the carriage of Ex. 3.15) as problems built in
Python, for the tests of the numerics: a change of an example file cannot change what they check
(tests/test_discrete.py shows that such a problem equals its scene's)."""

import numpy as np

from ffcontrol import trajectories as tr
from ffcontrol.discrete_problem import CarriageParameters, CarriageProblem, CraneProblem
from multibody.crane import CraneParameters


def crane_problem(time_elements=400, parameters=None, displacement=(1.0, 0.2)):
    """Ex. 3.17 with the example's data (all parameters and g equal to 1, the load 1 below the rail,
    moved by ``displacement`` on a C5 polynomial between 1 and 4 s of a 5 s window), written in Python;
    ``parameters`` (a :class:`~multibody.crane.CraneParameters`) replaces the thesis's."""
    path = tr.line([0.0, -1.0], list(displacement), profile="polynomial", t0=1.0, tf=4.0, smoothness=5)
    return CraneProblem(
        parameters=parameters or CraneParameters(1.0, 1.0, 1.0, 1.0, 1.0),
        trajectory=path,
        t_start=0.0,
        t_end=5.0,
        time_elements=time_elements,
    )


def carriage_problem(angle=np.pi / 4, time_elements=400):
    """Ex. 3.15 with the example's data (unit masses and stiffness, the mass moved 1 m on a C5 polynomial
    between 1 and 4 s of an 8 s window), its spring inclined by ``angle``, written in Python."""
    path = tr.line([0.0], [1.0], profile="polynomial", t0=1.0, tf=4.0, smoothness=5)
    return CarriageProblem(
        parameters=CarriageParameters(angle),
        trajectory=path,
        t_start=0.0,
        t_end=8.0,
        time_elements=time_elements,
    )
