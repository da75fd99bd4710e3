"""ffcontrol: feedforward control of underactuated flexible systems.

The user-facing layer: trajectories, scene files, the planner, plots and
the ``ffcontrol`` command line.  The numerics live in :mod:`flexible`.

Typical use::

    from ffcontrol import load_scene, plan
    result = plan(load_scene("examples/ex4_24_string_line.toml"))
    result.u        # applied actuation at the time nodes, shape (n_t + 1, d)
"""

from ffcontrol import trajectories
from ffcontrol.api import plan, verify, write_results
from ffcontrol.errors import InputError, PlanError, SceneError
from ffcontrol.kinds import Kind, register
from ffcontrol.repeat import Planner
from ffcontrol.scene import load_scene, scene_from_dict

__all__ = [
    "InputError",
    "Kind",
    "PlanError",
    "Planner",
    "SceneError",
    "load_scene",
    "plan",
    "register",
    "scene_from_dict",
    "trajectories",
    "verify",
    "write_results",
]
__version__ = "0.1.0"
