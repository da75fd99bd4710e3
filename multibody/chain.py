"""Planar serial chain of rigid links in Pinocchio: kinematics and inverse dynamics.

The rigid part of the rotational arm (thesis Sec. 5.2, Fig. 5.7): links
turning about revolute joints whose axes are normal to the x-y plane.  Joint
``i`` sits at the proximal end of link ``i``; joint coordinates are
*relative* angles ``q_i`` (link ``i`` against link ``i - 1``), so the absolute
angle of link ``i`` is ``Theta_i = q_1 + ... + q_i`` (the ``Theta_1, Theta_2``
of (5.15)).  The distal end of the last link is the frame ``tip`` (joint C of
the arm).

Pinocchio is imported when a chain is built, so scenes without an arm never
load it.  Its ``rnea`` is the inverse dynamics; a wrench that something
outside the chain applies at the tip (the flexible beam and its hub) enters as
an external force on the last joint, transformed from world coordinates into
that joint's frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Link:
    """A rigid link of a planar chain.

    Parameters
    ----------
    length : float
        Distance between its proximal and distal joints [m] (> 0).
    mass : float
        Mass [kg] (> 0).
    com : float, optional
        Centre of mass on the link's axis, measured from the proximal joint
        [m]; default the middle.
    inertia : float, optional
        Moment of inertia about the centre of mass, axis normal to the plane
        [kg m^2]; default that of a slender uniform rod, ``m l^2 / 12``.
    """

    length: float
    mass: float
    com: float | None = None
    inertia: float | None = None

    def __post_init__(self):
        """Check the values and fill in the default centre of mass and inertia."""
        for key in ("length", "mass"):
            val = getattr(self, key)
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"link {key} must be a positive number (got {val!r})")
        if self.com is None:
            object.__setattr__(self, "com", 0.5 * self.length)
        if self.inertia is None:
            object.__setattr__(self, "inertia", self.mass * self.length**2 / 12.0)
        if not np.isfinite(self.com):
            raise ValueError(f"link com must be a finite number (got {self.com!r})")
        if not (np.isfinite(self.inertia) and self.inertia >= 0):
            raise ValueError(f"link inertia must be a non-negative number (got {self.inertia!r})")


class PlanarChain:
    """Serial chain of :class:`Link` s with revolute joints, base at ``base``.

    Parameters
    ----------
    links : sequence of Link
        From the base to the tip, at least one.
    base : array_like, shape (2,)
        Position of the first joint [m].
    gravity : array_like, shape (2,)
        Gravitational acceleration in the plane [m/s^2].
    tip_mass : float
        Point mass at the tip frame [kg] carried by the last link (a hub that
        turns about the tip joint adds its mass here; its rotary inertia
        belongs to whatever it turns with).

    Attributes
    ----------
    model, data : pinocchio.Model, pinocchio.Data
        The chain as a Pinocchio model (revolute joints about z) and its workspace.
    tip : int
        Pinocchio frame id of the tip.
    """

    def __init__(self, links, base=(0.0, 0.0), gravity=(0.0, -9.81), tip_mass=0.0):
        import pinocchio as pin

        self.links = tuple(links)
        if not self.links:
            raise ValueError("a chain needs at least one link")
        self.base = np.asarray(base, float).reshape(2)
        self.gravity = np.asarray(gravity, float).reshape(2)
        if not (np.isfinite(tip_mass) and tip_mass >= 0):
            raise ValueError(f"tip mass must be a non-negative number (got {tip_mass!r})")
        self.tip_mass = float(tip_mass)
        model = pin.Model()
        parent, offset = 0, np.array([*self.base, 0.0])
        for i, link in enumerate(self.links):
            placement = pin.SE3(np.eye(3), offset)
            joint = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
            # only the z moment matters in the plane; the others are set to keep the inertia valid
            izz = link.inertia
            inertia = pin.Inertia(link.mass, np.array([link.com, 0.0, 0.0]), np.diag([izz, izz, izz]))
            model.appendBodyToJoint(joint, inertia, pin.SE3.Identity())
            parent, offset = joint, np.array([link.length, 0.0, 0.0])
        if self.tip_mass > 0:
            model.appendBodyToJoint(parent, pin.Inertia(self.tip_mass, offset, np.zeros((3, 3))), pin.SE3.Identity())
        self.tip = model.addFrame(pin.Frame("tip", parent, pin.SE3(np.eye(3), offset), pin.FrameType.OP_FRAME))
        model.gravity = pin.Motion(np.array([*self.gravity, 0.0, 0.0, 0.0, 0.0]))
        self.model, self.data = model, model.createData()
        self._pin = pin

    @property
    def n(self):
        """Number of joints."""
        return len(self.links)

    @property
    def lengths(self):
        """Link lengths, base to tip [m]."""
        return np.array([link.length for link in self.links])

    def joints(self, q):
        """Positions of the joints and of the tip for joint angles ``q``.

        Parameters
        ----------
        q : ndarray, shape (k, n) or (n,)
            Relative joint angles [rad].

        Returns
        -------
        ndarray, shape (k, n + 1, 2) (or (n + 1, 2))
            Base joint, the following joints, tip (closed form, vectorised).
        """
        q = np.asarray(q, float)
        theta = np.cumsum(q, axis=-1)
        steps = self.lengths[:, None] * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
        pts = np.concatenate([np.zeros(q.shape[:-1] + (1, 2)), np.cumsum(steps, axis=-2)], axis=-2)
        return pts + self.base

    def tip_placement(self, q):
        """Tip position ``(x, y)`` and absolute angle of the last link by Pinocchio's kinematics.

        Parameters
        ----------
        q : array_like, shape (n,)
            Relative joint angles [rad].

        Returns
        -------
        position : ndarray, shape (2,)
            Tip position [m].
        angle : float
            Absolute angle of the last link [rad], in ``(-pi, pi]``.
        """
        pin = self._pin
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, float))
        M = self.data.oMf[self.tip]
        return M.translation[:2].copy(), float(np.arctan2(M.rotation[1, 0], M.rotation[0, 0]))

    def inverse_dynamics(self, q, qd, qdd, tip_force=None, tip_torque=None):
        """Joint torques that produce the motion ``q(t)`` under gravity and a tip wrench.

        Parameters
        ----------
        q, qd, qdd : ndarray, shape (k, n)
            Joint angles [rad], rates and accelerations at ``k`` instants.
        tip_force : ndarray, shape (k, 2), optional
            Force that the outside applies to the last link at the tip [N],
            world components.
        tip_torque : ndarray, shape (k,), optional
            Torque that the outside applies to the last link [N m].

        Returns
        -------
        ndarray, shape (k, n)
            ``tau_i``: the torque the motor of joint ``i`` applies to link
            ``i`` (its reaction acts on link ``i - 1`` or the ground) [N m].
        """
        pin = self._pin
        q, qd, qdd = (np.atleast_2d(np.asarray(a, float)) for a in (q, qd, qdd))
        k = len(q)
        F = np.zeros((k, 2)) if tip_force is None else np.atleast_2d(np.asarray(tip_force, float))
        N = np.zeros(k) if tip_torque is None else np.atleast_1d(np.asarray(tip_torque, float))
        last = self.model.frames[self.tip].parentJoint
        tau = np.empty((k, self.n))
        fext = pin.StdVec_Force()
        for _ in range(self.model.njoints):
            fext.append(pin.Force.Zero())
        for j in range(k):  # one rnea per instant; each is a few microseconds
            pin.framesForwardKinematics(self.model, self.data, q[j])
            p = np.array([*self.data.oMf[self.tip].translation[:2], 0.0])
            f = np.array([F[j, 0], F[j, 1], 0.0])
            # world wrench about the world origin, then into the joint's frame
            world = pin.Force(f, np.array([0.0, 0.0, N[j]]) + np.cross(p, f))
            fext[last] = self.data.oMi[last].actInv(world)
            tau[j] = pin.rnea(self.model, self.data, q[j], qd[j], qdd[j], fext)
        return tau

    def tip_jacobian(self, q):
        """World Jacobian of the tip position by Pinocchio.

        Parameters
        ----------
        q : array_like, shape (n,)
            Relative joint angles [rad].

        Returns
        -------
        ndarray, shape (2, n)
            ``d(x, y)/dq`` [m/rad].
        """
        pin = self._pin
        q = np.asarray(q, float)
        J = pin.computeFrameJacobian(self.model, self.data, q, self.tip, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return J[:2].copy()
