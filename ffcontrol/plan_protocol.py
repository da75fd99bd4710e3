"""What every plan is, whatever its kind: the :class:`Plan` protocol.

A plan holds the actuation over the time nodes with a name per column, its arrays for
``result.npz``, its summary for ``summary.json`` and, once checked, its forward verification.
The plan classes of the kinds (:class:`ffcontrol.planner.ContinuumPlan`,
:class:`ffcontrol.cascade.TransportPlan`, :class:`ffcontrol.arm.ArmPlan`,
:class:`ffcontrol.membrane.MembranePlan`, :class:`ffcontrol.discrete.DiscretePlan`) add what their
system has and take :meth:`PlanMethods.verify` and :meth:`PlanMethods.write` from
:class:`PlanMethods`.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Plan(Protocol):
    """The members every plan has.

    Attributes
    ----------
    kind : str
        The kind that planned it (a name in :mod:`ffcontrol.kinds`).
    name, scene_name : str
        Its own name (in result keys) and the scene's.
    t : ndarray (n_t + 1,)
        Time nodes [s].
    u : ndarray (n_t + 1, k)
        Actuation at the time nodes, one column per actuator component (SI units).
    u_names : list of str
        Name of each column of ``u``.
    trajectory : ffcontrol.trajectories.Trajectory
        The prescribed motion of the tracked point.
    stats : object
        Solver statistics and checks, a typed record of the kind (``ffcontrol.statistics.ContinuumStats``,
        ``ffcontrol.transport_statistics.TransportStats``, ...); its ``to_dict()`` is the plan's part of
        ``summary.json``.
    verification : ffcontrol.verify.Verification or None
        Its forward check, once :meth:`verify` ran.
    """

    kind: str
    name: str
    scene_name: str
    t: np.ndarray
    trajectory: object
    stats: object
    verification: object

    @property
    def u(self) -> np.ndarray:
        """Actuation at the time nodes, ``(n_t + 1, k)``, one column per actuator component."""

    @property
    def u_names(self) -> list:
        """Name of each column of :attr:`u`."""

    def arrays(self) -> dict:
        """Arrays for ``result.npz``."""

    def summary(self) -> dict:
        """Content of ``summary.json``."""

    def verify(self, scene=None, elements=None, steps=None, options=None):
        """Prove the plan by its kind's forward simulation; sets and returns :attr:`verification`.

        Parameters
        ----------
        scene : ffcontrol.scene.Scene, optional
            The scene the plan was made from (its ``verify.*`` settings).
        elements, steps : int, optional
            Override the forward model's elements and steps.
        options : ffcontrol.verify.options.VerifyOptions, optional
            The settings in Python instead of a scene's.

        Returns
        -------
        ffcontrol.verify.Verification
        """

    def write(self, directory, plots=False, snapshots=9, animate=False):
        """Write the result folder.

        Parameters
        ----------
        directory : str or os.PathLike
            The result folder.
        plots : bool, optional
            Write the kind's PNG figures.
        snapshots : int, optional
            Configurations in the snapshot figure.
        animate : bool, optional
            Write ``animation.html``.

        Returns
        -------
        list of pathlib.Path
            The paths written.
        """


class PlanMethods:
    """What every plan class does the same way: verify itself and write its folder.

    Attributes
    ----------
    limits : ffcontrol.limits.LimitReport or None
        How the plan meets the scene's ``[limits]`` (None: the scene sets none, or the plan was not
        judged); ``summary.json`` holds it under ``"limits"``.
    fastest : ffcontrol.fastest.Fastest or None
        The search that found this plan's duration (``ffcontrol fastest``); ``summary.json`` holds
        it under ``"fastest"``.
    perturbed : ffcontrol.perturb.Perturbation or None
        Its forward check on a perturbed model (``--perturb``), under ``"perturbed"``.
    """

    limits = None
    fastest = None
    perturbed = None

    def verify(self, scene=None, elements=None, steps=None, options=None):
        """Prove the plan by its kind's forward simulation and judge it against its tolerance.

        Parameters
        ----------
        scene : ffcontrol.scene.Scene, optional
            The scene the plan was made from (its ``verify.*`` settings); without it and without
            ``options``, the defaults.
        elements, steps : int, optional
            Override the forward model's elements and steps.
        options : ffcontrol.verify.options.VerifyOptions, optional
            The settings in Python instead of a scene's.

        Returns
        -------
        ffcontrol.verify.Verification
            Also kept as :attr:`verification`, so :meth:`write` writes it.
        """
        from ffcontrol.verify import verify

        self.verification = verify(self, scene, elements=elements, steps=steps, options=options)
        return self.verification

    def write(self, directory, plots=False, snapshots=9, animate=False):
        """Write ``result.npz``, ``summary.json`` and, as asked, the verification, figures and page.

        Parameters
        ----------
        directory : str or os.PathLike
            The result folder; replaced whole (see :func:`ffcontrol.results.write_results`).
        plots : bool, optional
            Write the kind's PNG figures.
        snapshots : int, optional
            Configurations in the snapshot figure.
        animate : bool, optional
            Write ``animation.html``.

        Returns
        -------
        list of pathlib.Path
        """
        from ffcontrol.results import write_results

        return write_results(self, directory, plots=plots, snapshots=snapshots, animate=animate)
