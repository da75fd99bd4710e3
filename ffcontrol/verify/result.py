"""The outcome of a forward verification, common to all subsystem kinds, and its verdict."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Verification:
    """Prescribed against simulated motion of the tracked point, and whether it is close enough.

    Attributes
    ----------
    t : ndarray (N,)
        Output times of the forward simulation [s].
    prescribed, simulated : ndarray (N, d)
        Prescribed path (exact trajectory) and simulated position of the
        tracked point [m].
    error : ndarray (N,)
        Tracking error ``|simulated - prescribed|`` [m].
    distance : float
        Distance the prescribed point travels (path length) [m].
    runtime_s : float
        Wall time of building and integrating the forward model [s].
    settings : dict
        Discretisation of the forward model (elements, steps, integrator).
        ``settings["stopped_at_s"]``, where a verifier sets it, is the time at
        which the open-loop motion diverged and the simulation was stopped.
    extra : dict
        Further time series for ``verification.npz`` (name -> array).
    size : float
        A length of the system itself [m] (a rope's or beam's length, an edge of
        the membrane); the tolerance is relative to it where the tracked point
        does not move (``distance == 0``).
    tolerance : float or None
        Largest admissible ``max_error / scale`` (see :meth:`judge`); None until judged.
    failure : str or None
        Why the forward simulation could not finish (then the arrays are empty).
    """

    t: np.ndarray
    prescribed: np.ndarray
    simulated: np.ndarray
    error: np.ndarray
    distance: float
    runtime_s: float
    settings: dict
    extra: dict = field(default_factory=dict)
    size: float = 0.0
    tolerance: float | None = None
    failure: str | None = None

    @classmethod
    def failed(cls, why, runtime_s=0.0):
        """A verification whose forward simulation could not run to the end (it does not pass).

        Parameters
        ----------
        why : str or Exception
            The reason, kept as :attr:`failure`.
        runtime_s : float, optional
            Wall time spent before the failure [s].

        Returns
        -------
        Verification
            With empty arrays.
        """
        empty = np.zeros(0)
        return cls(
            t=empty,
            prescribed=empty,
            simulated=empty,
            error=empty,
            distance=0.0,
            runtime_s=runtime_s,
            settings={},
            failure=str(why),
        )

    @property
    def max_error(self):
        """Largest tracking error [m] (NaN for a failed verification)."""
        return float(np.max(self.error)) if self.error.size else float("nan")

    @property
    def rms_error(self):
        """Root mean square of the tracking error over the output times [m] (NaN for a failed verification)."""
        return float(np.sqrt(np.mean(self.error**2))) if self.error.size else float("nan")

    @property
    def worst_time(self):
        """Time of the largest tracking error [s]."""
        return float(self.t[int(np.argmax(self.error))]) if self.error.size else None

    @property
    def scale(self):
        """The length the tolerance is relative to: the distance travelled, else the system's size [m]."""
        return self.distance if self.distance > 0 else self.size

    @property
    def relative_to(self):
        """What :attr:`scale` is, in words: the distance travelled or the size of the system."""
        return "distance travelled by the tracked point" if self.distance > 0 else "size of the system"

    @property
    def stopped_at(self):
        """Time at which a diverging open-loop motion was stopped, or None."""
        return self.settings.get("stopped_at_s")

    def judge(self, tolerance):
        """Set the tolerance (relative to :attr:`scale`) the verdict :attr:`passed` is taken against.

        Parameters
        ----------
        tolerance : float
            Largest admissible ``max_error / scale``, positive and finite.

        Returns
        -------
        Verification
            This verification.

        Raises
        ------
        ValueError
            A tolerance that is not positive and finite.
        """
        if not (tolerance > 0 and np.isfinite(tolerance)):
            raise ValueError(f"a verification tolerance must be positive and finite (got {tolerance!r})")
        self.tolerance = float(tolerance)
        return self

    @property
    def passed(self):
        """True when the forward simulation ran to the end and tracked within the tolerance."""
        if self.tolerance is None:
            return None
        if self.failure is not None or self.stopped_at is not None or not self.scale > 0:
            return False
        return bool(np.isfinite(self.max_error) and self.max_error <= self.tolerance * self.scale)

    def verdict(self):
        """One line saying why the verification failed (empty if it passed or was not judged)."""
        if self.passed is not False:
            return ""
        if self.failure is not None:
            return f"the forward simulation could not finish: {self.failure}"
        if self.stopped_at is not None:
            return (
                f"the open-loop forward simulation diverged and was stopped at t = {self.stopped_at:.4g} s "
                f"(tracking error {self.max_error:.3e} m by then)"
            )
        if not self.scale > 0:
            return "nothing moves and the system has no size to relate the tracking error to"
        return (
            f"tracking error {self.max_error:.3e} m = {self.max_error / self.scale:.3e} of the {self.scale:.4g} m "
            f"{self.relative_to} exceeds verify.tolerance = {self.tolerance:.3g}; worst at "
            f"t = {self.worst_time:.4g} s"
        )

    def summary(self):
        """The ``verification`` entry of ``summary.json``."""
        if self.failure is not None:
            return {
                "passed": False if self.tolerance is not None else None,
                "failure": self.failure,
                "tolerance": self.tolerance,
                "runtime_s": self.runtime_s,
            }
        rel = (lambda e: e / self.scale) if self.scale > 0 else (lambda e: None)
        return {
            "max_tracking_error": self.max_error,
            "rms_tracking_error": self.rms_error,
            "max_tracking_error_relative": rel(self.max_error),
            "rms_tracking_error_relative": rel(self.rms_error),
            "worst_time_s": self.worst_time,
            "distance_travelled": self.distance,
            "relative_to": self.relative_to,
            "scale_m": self.scale,
            "tolerance": self.tolerance,
            "tolerance_m": None if self.tolerance is None else self.tolerance * self.scale,
            "passed": self.passed,
            "runtime_s": self.runtime_s,
            "units": {"tracking_error": "m", "relative": f"tracking error / {self.relative_to}", "runtime_s": "s"},
            **self.settings,
        }

    def arrays(self):
        """Time series for ``verification.npz``."""
        return {
            "t": self.t,
            "prescribed": self.prescribed,
            "simulated": self.simulated,
            "error": self.error,
            **self.extra,
        }
