"""Rigid body as a constrained Cosserat point (thesis Sec. 5.1).

The body's motion is its centre of mass ``x`` and three directors ``d_i``
(the columns of its rotation matrix), constrained to stay orthonormal.  Its
equations of motion (5.1) are

    M x''            = f_ext + G,
    E_ij d_j''       = f^i - Lambda_ij d_j,      f^i = sum_k X_i^k n^k  (5.2),

with the referential Euler tensor ``E_ij = int rho X_i X_j dV`` and the
symmetric Lagrange multipliers ``Lambda`` of the orthonormality constraints.
For a prescribed motion (servo constraints (5.5)) these are algebraic: the
external (director) forces follow from (5.6), and with four attachment points
``X^k`` that span a tetrahedron the contact forces ``n^k`` from the
allocation (5.3)/(5.8).  ``Lambda`` is the internal stress of the body: six
free functions that the user prescribes or optimises (Rem. 5.1).
"""

from __future__ import annotations

import numpy as np

# order of the six independent components of the symmetric internal stress
STRESS_COMPONENTS = ("11", "22", "33", "12", "13", "23")
_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


class DegenerateAttachmentError(ValueError):
    """The attachment points do not span a tetrahedron."""


def stress_matrix(lam):
    """Symmetric 3x3 ``Lambda`` from its six components.

    Parameters
    ----------
    lam : array_like, shape (..., 6)
        Components in the order of :data:`STRESS_COMPONENTS`.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    lam = np.asarray(lam, float)
    out = np.zeros(lam.shape[:-1] + (3, 3))
    for c, (i, j) in enumerate(_PAIRS):
        out[..., i, j] = lam[..., c]
        out[..., j, i] = lam[..., c]
    return out


class RigidBody:
    """A rigid body with four rope attachment points.

    Parameters
    ----------
    mass : float
        Total mass ``M`` [kg].
    attachments : array_like, shape (4, 3)
        Attachment points ``X^k`` in body coordinates, relative to the centre
        of mass [m].
    inertia : array_like, shape (3, 3) or (3,), optional
        Inertia tensor ``J`` about the centre of mass in body axes [kg m^2]
        (a vector is its diagonal).
    box : array_like, shape (3,), optional
        Side lengths of a homogeneous box (alternative to ``inertia``).

    Attributes
    ----------
    euler : ndarray (3, 3)
        Euler tensor ``E = 1/2 tr(J) I - J``; for a box ``M diag(a_i^2) / 12``.
    H : ndarray (12, 12)
        Allocation matrix (5.3): ``f_bar = H n`` with ``n`` the four contact
        forces stacked.
    """

    def __init__(self, mass, attachments, inertia=None, box=None):
        if not (np.isfinite(mass) and mass > 0):
            raise ValueError(f"body mass must be a positive number (got {mass!r})")
        self.mass = float(mass)
        X = np.asarray(attachments, float)
        if X.shape != (4, 3) or not np.all(np.isfinite(X)):
            raise ValueError(f"attachments must be four finite points in 3-D (got shape {X.shape})")
        self.attachments = X
        if (inertia is None) == (box is None):
            raise ValueError("give the body either an inertia tensor or box side lengths")
        if box is not None:
            box = np.asarray(box, float)
            if box.shape != (3,) or not np.all(box > 0):
                raise ValueError(f"box side lengths must be three positive numbers (got {box!r})")
            self.box = box
            self.euler = self.mass * np.diag(box**2) / 12
            self.inertia = np.trace(self.euler) * np.eye(3) - self.euler
        else:
            J = np.asarray(inertia, float)
            J = np.diag(J) if J.shape == (3,) else J
            if J.shape != (3, 3) or not np.allclose(J, J.T) or np.any(np.linalg.eigvalsh(J) <= 0):
                raise ValueError("the inertia tensor must be symmetric positive definite")
            self.box = None
            self.inertia = J
            self.euler = 0.5 * np.trace(J) * np.eye(3) - J
        # the four points span a tetrahedron iff the edge vectors from the first are independent
        edges = X[1:] - X[0]
        volume = abs(np.linalg.det(edges)) / 6
        scale = max(np.max(np.linalg.norm(edges, axis=1)), 1e-300)
        if volume < 1e-9 * scale**3:
            raise DegenerateAttachmentError(
                f"the attachment points span no tetrahedron (volume {volume:.3g} m^3): they lie in a plane, "
                "on a line or coincide, so the contact forces are not determined"
            )
        I3 = np.eye(3)
        self.H = np.block([[I3] * 4] + [[X[k, i] * I3 for k in range(4)] for i in range(3)])
        self.Q = np.linalg.inv(self.H)

    def director_forces(self, pose, acc, lam, gravity):
        """External (director) forces (5.6): ``f_bar = D gamma'' + F gamma - G_bar``.

        Parameters
        ----------
        pose, acc : ndarray, shape (N, 12)
            ``(x, d1, d2, d3)`` and their second time derivatives.
        lam : ndarray, shape (N, 6)
            Internal stress components (:data:`STRESS_COMPONENTS`).
        gravity : array_like, shape (3,)
            Gravitational acceleration [m/s^2].

        Returns
        -------
        ndarray, shape (N, 12)
            ``f_bar``: the force on the centre of mass and the three director forces, stacked [N].
        """
        pose, acc = np.asarray(pose, float), np.asarray(acc, float)
        D = acc[:, 3:].reshape(-1, 3, 3)  # rows: d1'', d2'', d3''
        d = pose[:, 3:].reshape(-1, 3, 3)
        L = stress_matrix(lam)
        f = np.empty_like(pose)
        f[:, :3] = self.mass * acc[:, :3] - self.mass * np.asarray(gravity, float)
        f[:, 3:] = (np.einsum("ij,njc->nic", self.euler, D) + np.einsum("nij,njc->nic", L, d)).reshape(-1, 9)
        return f

    def contact_forces(self, pose, acc, lam, gravity):
        """Forces ``n^k`` the ropes apply to the body at its attachment points (5.8).

        Parameters
        ----------
        pose, acc : ndarray, shape (N, 12)
            ``(x, d1, d2, d3)`` and their second time derivatives.
        lam : ndarray, shape (N, 6)
            Internal stress components (:data:`STRESS_COMPONENTS`).
        gravity : array_like, shape (3,)
            Gravitational acceleration [m/s^2].

        Returns
        -------
        ndarray, shape (N, 4, 3)
            One force per attachment point [N].
        """
        f = self.director_forces(pose, acc, lam, gravity)
        return (f @ self.Q.T).reshape(-1, 4, 3)

    def contact_forces_affine(self, pose, acc, gravity):
        """``n = n0 + sum_c lam_c dn_c``: the contact forces are affine in the internal stress.

        Parameters
        ----------
        pose, acc : ndarray, shape (N, 12)
            ``(x, d1, d2, d3)`` and their second time derivatives.
        gravity : array_like, shape (3,)
            Gravitational acceleration [m/s^2].

        Returns
        -------
        n0 : ndarray (N, 4, 3)
            Contact forces for zero internal stress.
        dn : ndarray (N, 6, 4, 3)
            Change of the contact forces per unit of each stress component
            (it depends on the orientation only).
        """
        N = len(pose)
        n0 = self.contact_forces(pose, acc, np.zeros((N, 6)), gravity)
        d = np.asarray(pose, float)[:, 3:].reshape(-1, 3, 3)
        dn = np.empty((N, 6, 4, 3))
        for c in range(6):
            f = np.zeros((N, 12))
            f[:, 3:] = np.einsum("ij,njc->nic", stress_matrix(np.eye(6)[c]), d).reshape(-1, 9)
            dn[:, c] = (f @ self.Q.T).reshape(-1, 4, 3)
        return n0, dn

    def attachment_points(self, pose):
        """World positions ``x + X_i^k d_i`` of the attachment points.

        Parameters
        ----------
        pose : ndarray, shape (N, 12)
            ``(x, d1, d2, d3)`` at N instants.

        Returns
        -------
        ndarray, shape (N, 4, 3)
            Positions [m].
        """
        pose = np.asarray(pose, float)
        d = pose[:, 3:].reshape(-1, 3, 3)
        return pose[:, None, :3] + np.einsum("ki,nic->nkc", self.attachments, d)
