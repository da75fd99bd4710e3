"""The arms of the examples (Sec. 5.2, ``examples/ex5_arm.toml`` and ``ex5_arm_horizontal.toml``) as
inverse problems built in Python, for the tests of the numerics: a change of an example file cannot change
what they check (tests/test_arm.py shows that such a problem plans as its scene does)."""

import numpy as np

from ffcontrol import trajectories as tr
from ffcontrol.arm_problem import ArmProblem
from ffcontrol.problem import GivenPath, SolverOptions
from flexible.models.beam import PlanarBeam
from multibody.chain import Link, PlanarChain

#: the tool's start pose (x, y, theta) of P in both examples [m, m, rad]
START = (2.0, 0.0, 0.0)


def tool_arc(case):
    """The tool's quarter circle of radius 2 about the origin on [2, 4] s: lowered (``vertical``) or raised
    (``horizontal``, (5.13) as printed), turning with it."""
    sweep = -np.pi / 2 if case == "vertical" else np.pi / 2
    return tr.arc(START, [0.0, 0.0], sweep, profile="composite_step", t0=2.0, tf=4.0)


def arm_problem(case="vertical", n_s=20, n_t=120, trajectory=None, t_end=6.0, stiffness=50.0, **solver):
    """The arm of ``ex5_arm`` (``vertical``: gravity in the plane, A at (0.3, -0.3), elbow down) or of
    ``ex5_arm_horizontal`` (``horizontal``: no gravity in the plane, A at (0.3, 0.3), elbow up), written in
    Python.

    ``trajectory`` replaces the tool's arc (it must start at :data:`START`); ``stiffness`` is the beam's
    EA = GA = EI [N, N, N m^2]; ``solver`` are fields of :class:`~ffcontrol.problem.SolverOptions`.
    """
    vertical = case == "vertical"
    gravity = (0.0, -9.81) if vertical else (0.0, 0.0)
    base = (0.3, -0.3) if vertical else (0.3, 0.3)
    # uniform rods of 0.6 m (2 kg and 1 kg), the hub's 0.3 kg at C
    chain = PlanarChain([Link(0.6, 2.0), Link(0.6, 1.0)], base=base, gravity=gravity, tip_mass=0.3)
    beam = PlanarBeam(stiffness, stiffness, stiffness, 1.0, 1.0, 1.0, gravity=gravity, end_mass=0.2, end_inertia=0.01)
    return ArmProblem(
        scene_name="python",
        chain=chain,
        hub_inertia=0.005,
        elbow="down" if vertical else "up",
        singular_margin=0.05,
        beam=beam,
        beam_elements=n_s,
        beam_name="beam",
        path=GivenPath(trajectory or tool_arc(case)),
        start=START,
        t_start=0.0,
        t_end=t_end,
        time_elements=n_t,
        solver=SolverOptions(**solver),
    )
