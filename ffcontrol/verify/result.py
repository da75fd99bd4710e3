"""The outcome of a forward verification, common to all subsystem kinds."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Verification:
    """Prescribed against simulated motion of the tracked point.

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
    extra : dict
        Further time series for ``verification.npz`` (name -> array).
    """

    t: np.ndarray
    prescribed: np.ndarray
    simulated: np.ndarray
    error: np.ndarray
    distance: float
    runtime_s: float
    settings: dict
    extra: dict = field(default_factory=dict)

    @property
    def max_error(self):
        return float(np.max(self.error))

    @property
    def rms_error(self):
        return float(np.sqrt(np.mean(self.error**2)))

    def summary(self):
        """The ``verification`` entry of ``summary.json``."""
        rel = (lambda e: e / self.distance) if self.distance > 0 else (lambda e: None)
        return {"max_tracking_error": self.max_error, "rms_tracking_error": self.rms_error,
                "max_tracking_error_relative": rel(self.max_error),
                "rms_tracking_error_relative": rel(self.rms_error),
                "distance_travelled": self.distance, "runtime_s": self.runtime_s,
                "units": {"tracking_error": "m", "relative": "tracking error / distance travelled",
                          "runtime_s": "s"},
                **self.settings}

    def arrays(self):
        """Time series for ``verification.npz``."""
        return {"t": self.t, "prescribed": self.prescribed, "simulated": self.simulated,
                "error": self.error, **self.extra}
