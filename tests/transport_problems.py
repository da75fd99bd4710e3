"""The cooperative transport of Ex. 5.3 as a problem built in Python, for the tests of the cascade's numerics:
a change of an example file cannot change what they check (tests/test_cascade.py shows that this problem
equals the one of examples/ex5_3_cooperative.toml)."""

import numpy as np

from ffcontrol import trajectories as tr
from ffcontrol.problem import SolverOptions
from ffcontrol.transport_problem import ExecutorOptions, RopeData, StressOptions, TransportProblem
from multibody.cosserat import RigidBody

#: the corners of the 2 m cube the ropes hold (the allocation matrix of Ex. 5.3)
CORNERS = [[1.0, 1.0, -1.0], [-1.0, -1.0, 1.0], [1.0, -1.0, 1.0], [-1.0, 1.0, 1.0]]
#: the example's internal stress, Lambda_33 = M g / 2
HALF_WEIGHT = (0.0, 0.0, 4.905, 0.0, 0.0, 0.0)


def ex5_3_pose(t0=1.0, tf=9.0, displacement=(2.0, 2.0, 2.0)):
    """The pose of Ex. 5.3: from the origin by ``displacement`` and turned by pi about z on [t0, tf]."""
    return tr.pose(
        [0.0, 0.0, 0.0],
        list(displacement),
        axis=[0.0, 0.0, 1.0],
        angle=np.pi,
        profile="composite_step",
        translation_profile="double_composite_step",
        t0=t0,
        tf=tf,
    )


def ex5_3(rope_elements=5, time_elements=60, stress=None, pose=None, attachments=CORNERS, executor="serial", **solver):
    """Ex. 5.3 (a 1 kg cube of side 2 m on four unit ropes, EA = rhoA = L = 1) on a small mesh.

    ``stress`` is a :class:`StressOptions` (default the example's constant Lambda_33 = M g / 2), ``pose`` a
    12-component pose path (default the example's), ``solver`` the fields of the ropes' SolverOptions.
    """
    return TransportProblem(
        scene_name="python",
        body=RigidBody(1.0, attachments, box=[2.0, 2.0, 2.0]),
        pose=ex5_3_pose() if pose is None else pose,
        rope=RopeData(EA=1.0, rhoA=1.0, L=1.0, elements=rope_elements),
        gravity=(0.0, 0.0, -9.81),
        t_start=-1.0,
        t_end=11.0,
        time_elements=time_elements,
        stress=StressOptions(components=HALF_WEIGHT) if stress is None else stress,
        solver=SolverOptions(**solver),
        executor=ExecutorOptions(executor, workers=2),
    )
