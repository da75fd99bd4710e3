"""Inverse kinematics of a planar two-link chain as least squares in CasADi, (5.15).

The tip of the chain (joint C of the arm) must follow a path ``gamma_C(t)``
that the beam's space-time solution gives.  (5.15) has two solutions per
point (elbow on either side of the line from A to C), so it is solved as the
least-squares problem ``|F(q) - gamma_C|^2 -> min`` by Gauss-Newton along the
path: each instant starts from the extrapolation of the two before it, which
keeps the branch continuous.  The kinematics ``F``, its Jacobian and the
convective acceleration ``(dJ/dt) qd`` are CasADi expressions (the PyPI
Pinocchio has no CasADi bindings), checked against Pinocchio in the tests.

A point out of reach leaves a residual (the chain stretches towards it);
a pose near a stretched or folded arm makes the Jacobian singular and the
joint rates unbounded.  Both are reported with the time at which they occur.
"""

from __future__ import annotations

import casadi as ca
import numpy as np


class KinematicsError(ValueError):
    """The path cannot be followed: out of reach, or through a singular pose."""


ELBOWS = ("up", "down")


class TwoLinkKinematics:
    """Closed-form kinematics of two links (lengths ``l1, l2``) from ``base`` as CasADi functions.

    Parameters
    ----------
    l1, l2 : float
        Link lengths [m].
    base : array_like, shape (2,)
        Position of the first joint.

    Notes
    -----
    ``q = (q1, q2)`` are relative angles: ``Theta_1 = q1``, ``Theta_2 = q1 + q2``
    of (5.15), which reads ``F(q) = A + l1 (cos Theta_1, sin Theta_1) + l2
    (cos Theta_2, sin Theta_2)`` (the thesis has ``l1 = l2 = 1``, ``A = 0``).
    Elbow ``up`` puts the elbow on the left of the directed line from A to C
    (above it when C lies to the right of A), which means ``q2 < 0``;
    ``down`` puts it on the right, ``q2 > 0``.
    """

    def __init__(self, l1, l2, base=(0.0, 0.0)):
        for key, val in (("l1", l1), ("l2", l2)):
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"link length {key} must be a positive number (got {val!r})")
        self.l1, self.l2 = float(l1), float(l2)
        self.base = np.asarray(base, float).reshape(2)
        q, qd, target = ca.SX.sym("q", 2), ca.SX.sym("qd", 2), ca.SX.sym("target", 2)
        th2 = q[0] + q[1]
        F = ca.vertcat(
            self.base[0] + self.l1 * ca.cos(q[0]) + self.l2 * ca.cos(th2),
            self.base[1] + self.l1 * ca.sin(q[0]) + self.l2 * ca.sin(th2),
        )
        J = ca.jacobian(F, q)
        r = F - target
        # one Gauss-Newton step of 1/2 |F - target|^2; a tiny Levenberg term keeps it defined at
        # singular poses, where the singularity test below takes over
        step = -ca.solve(J.T @ J + 1e-12 * ca.DM.eye(2), J.T @ r)
        self.forward = ca.Function("F", [q], [F])
        self.jacobian = ca.Function("J", [q], [J])
        self.gauss_newton = ca.Function("gn", [q, target], [q + step, ca.norm_2(r)])
        self.convective = ca.Function("Jdot_qd", [q, qd], [ca.jtimes(J @ qd, q, qd)])

    def reach(self):
        """Inner and outer radius of the workspace about the base."""
        return abs(self.l1 - self.l2), self.l1 + self.l2

    def _start(self, target, elbow):
        d = target - self.base
        phi = np.arctan2(d[1], d[0])
        # a guess on the requested branch; Gauss-Newton finds the exact point
        return np.array([phi + 0.6, -1.2]) if elbow == "up" else np.array([phi - 0.6, 1.2])

    def solve(self, times, targets, elbow="up", tol=1e-12, max_iterations=30, min_sin=0.05):
        """Joint angles along a path of the tip.

        Parameters
        ----------
        times : ndarray, shape (k,)
            Instants (for the messages) [s].
        targets : ndarray, shape (k, 2)
            Tip positions ``gamma_C`` [m].
        elbow : {"up", "down"}
        tol : float
            Residual tolerance relative to ``l1 + l2``.
        max_iterations : int
            Gauss-Newton iterations per instant.
        min_sin : float
            Least admissible ``|sin q2|``: below it the pose counts as singular
            (``l1 l2 |sin q2|`` is the determinant of the Jacobian).

        Returns
        -------
        q : ndarray, shape (k, 2)
        residual : ndarray, shape (k,)
            ``|F(q) - gamma_C|`` [m].

        Raises
        ------
        KinematicsError
            A target out of reach, or a pose on the wrong branch or too close
            to a singular one, with the time and position.
        """
        if elbow not in ELBOWS:
            raise ValueError(f"elbow must be one of {', '.join(ELBOWS)} (got {elbow!r})")
        targets = np.asarray(targets, float)
        if not np.all(np.isfinite(targets)):
            raise KinematicsError("inverse kinematics: the path of the tip is not finite")
        inner, outer = self.reach()
        dist = np.linalg.norm(targets - self.base, axis=1)
        bad = np.flatnonzero((dist > outer * (1 + 1e-12)) | (dist < inner * (1 - 1e-12)))
        if len(bad):
            j = bad[0]
            raise KinematicsError(
                f"inverse kinematics: joint C at ({targets[j, 0]:.4g}, {targets[j, 1]:.4g}) m at t = "
                f"{times[j]:.4g} s is out of reach: its distance {dist[j]:.4g} m from joint A is outside "
                f"[{inner:.4g}, {outer:.4g}] m (|l1 - l2|, l1 + l2)"
            )
        scale = self.l1 + self.l2
        k = len(targets)
        q = np.empty((k, 2))
        res = np.empty(k)
        for j in range(k):  # sequential on purpose: the warm start carries the branch
            if j == 0:
                guess = self._start(targets[0], elbow)
            elif j == 1:
                guess = q[0]
            else:
                guess = 2 * q[j - 1] - q[j - 2]
            qj = guess
            for _ in range(max_iterations):
                q_new, r = self.gauss_newton(qj, targets[j])
                q_new = np.asarray(q_new).ravel()
                converged = np.max(np.abs(q_new - qj)) < 1e-14 * (1 + np.max(np.abs(qj))) or float(r) < tol * scale
                qj = q_new
                if converged:
                    break
            q[j] = qj
            res[j] = float(self.gauss_newton(qj, targets[j])[1])
            s2 = np.sin(qj[1])
            if abs(s2) < min_sin or (s2 < 0) != (elbow == "up"):
                what = "stretched" if np.cos(qj[1]) > 0 else "folded"
                raise KinematicsError(
                    f"inverse kinematics: singular pose at t = {times[j]:.4g} s: joint C at "
                    f"({targets[j, 0]:.4g}, {targets[j, 1]:.4g}) m needs a nearly {what} arm "
                    f"(elbow angle q2 = {np.degrees(qj[1]):.2f} deg, |sin q2| = {abs(s2):.3g} < {min_sin:g}); "
                    "move the base, change the link lengths or the path"
                )
            if res[j] > 1e-8 * scale:
                raise KinematicsError(
                    f"inverse kinematics: no solution at t = {times[j]:.4g} s for joint C at "
                    f"({targets[j, 0]:.4g}, {targets[j, 1]:.4g}) m (residual {res[j]:.3g} m)"
                )
        return q, res

    def rates(self, q, velocity, acceleration):
        """Joint rates and accelerations that reproduce the tip's velocity and acceleration.

        ``qd = J^-1 v_C`` and ``qdd = J^-1 (a_C - (dJ/dt) qd)``, vectorised over instants.

        Parameters
        ----------
        q : ndarray, shape (k, 2)
            Joint angles [rad] at ``k`` instants (from :meth:`solve`).
        velocity, acceleration : array_like, shape (k, 2)
            Velocity [m/s] and acceleration [m/s^2] of the tip.

        Returns
        -------
        qd, qdd : ndarray, shape (k, 2)
            Joint rates [rad/s] and accelerations [rad/s^2].
        """
        k = len(q)
        J = np.asarray(self.jacobian.map(k)(q.T)).reshape(2, k, 2).transpose(1, 0, 2)
        qd = np.linalg.solve(J, np.asarray(velocity, float)[..., None])[..., 0]
        conv = np.asarray(self.convective.map(k)(q.T, qd.T)).T
        qdd = np.linalg.solve(J, (np.asarray(acceleration, float) - conv)[..., None])[..., 0]
        return qd, qdd
