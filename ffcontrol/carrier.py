"""The carrier that moves a rope's top: a crane trolley, a winch carriage, a drone.

A rope plan gives the force ``u`` the actuator applies to the rope at ``s = 0`` and, as part of the
solution, the path of that point.  A real rope hangs from a carrier of its own mass ``m`` that moves
the top along that path.  What its drive must do follows from the carrier's balance
``m a = f + m g - u`` (the rope pulls the carrier with ``-u``):

* a **position-controlled** drive takes the path: ``<rope>.carrier.x``, ``.v``, ``.a``;
* a **force-controlled** drive takes ``<rope>.carrier.f = m (a - g) + u``, the force it must
  exert on the carrier (for ``m = 0`` the applied force itself).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Carrier:
    """The carrier of one rope's top, from the rope's plan.

    Attributes
    ----------
    mass : float
        [kg].
    t : ndarray (n_t + 1,)
        Time nodes [s].
    x, v, a : ndarray (n_t + 1, d)
        Its position [m], velocity [m/s] and acceleration [m/s^2]: those of the rope's top ``s = 0``.
    f : ndarray (n_t + 1, d)
        The force its drive exerts on it [N]: ``m (a - g) + u``.
    """

    mass: float
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    f: np.ndarray

    @classmethod
    def of(cls, rope, mass, gravity):
        """The carrier of a rope plan.

        Parameters
        ----------
        rope : ffcontrol.planner.ContinuumPlan
            Its ``x`` and ``v`` at ``s = 0`` are the carrier's path; ``u`` the force on the rope.
        mass : float
            [kg].
        gravity : array_like (d,)
            [m/s^2].

        Returns
        -------
        Carrier
        """
        x, v = rope.x[:, 0].copy(), rope.v[:, 0].copy()
        # the acceleration of the nodal velocities, second order also at the window's ends
        a = np.gradient(v, rope.t, axis=0, edge_order=2)
        g = np.asarray(gravity, dtype=float)[: x.shape[1]]
        return cls(float(mass), rope.t, x, v, a, mass * (a - g) + rope.u)

    def arrays(self, name):
        """Its arrays for ``result.npz``.

        Parameters
        ----------
        name : str
            The rope's name.

        Returns
        -------
        dict
            ``<name>.carrier.x``, ``.v``, ``.a``, ``.f``.
        """
        return {f"{name}.carrier.{k}": getattr(self, k) for k in ("x", "v", "a", "f")}

    def summary(self):
        """Its part of ``summary.json``: the mass and the peaks of speed, acceleration and drive force."""
        return {
            "mass_kg": self.mass,
            "peak_speed_m_s": float(np.linalg.norm(self.v, axis=1).max()),
            "peak_acceleration_m_s2": float(np.linalg.norm(self.a, axis=1).max()),
            "peak_force_N": float(np.linalg.norm(self.f, axis=1).max()),
        }
