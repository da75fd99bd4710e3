"""What a cooperative transport's plan reports about its run and its body, as a typed record.

:class:`TransportStats` is the ``stats`` of a :class:`ffcontrol.cascade.TransportPlan`; without its
``runtime_s``, :meth:`TransportStats.to_dict` is the ``body`` part of ``summary.json``.  The ropes'
own records are :class:`ffcontrol.statistics.ContinuumStats`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass
class TransportStats:
    """The run of a transport plan and the data of its body.

    Parameters
    ----------
    runtime_s : float
        Wall time of the whole plan [s].
    body_s : float
        Wall time before the rope solves: the executor, the body's pose, internal stress and
        contact forces, and the rope problems [s].
    ropes_s : float
        Wall time of the four rope solves [s].
    executor : str
        How the ropes were solved: ``serial``, ``process pool (N workers)``, ``dask (ADDRESS)``, or the
        class name of an executor given as is.
    stress_kind : str
        ``stress.kind`` of the scene (``prescribed`` or ``optimal``).
    min_pull_N : float
        The least pull of a rope on the body along ``up`` over the time nodes [N].
    mass : float
        Mass of the body [kg].
    euler_tensor : list of list of float
        Euler tensor of the body in body axes, 3 x 3 [kg m^2].
    """

    runtime_s: float
    body_s: float
    ropes_s: float
    executor: str
    stress_kind: str
    min_pull_N: float
    mass: float
    euler_tensor: list

    def to_dict(self):
        """The record as a dict in the order of its fields (``summary.json`` holds it without ``runtime_s``).

        Returns
        -------
        dict
        """
        return asdict(self)
