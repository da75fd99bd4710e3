"""Newton's method for the nodes of one new line of the method of characteristics.

The states and foot offsets of all time nodes of the line are solved at
once: the nodes do not couple, so each Newton step solves small dense
systems, vectorised over the nodes (see :mod:`flexible.characteristics`).
"""

from __future__ import annotations

import numpy as np

from flexible.moc_lines import _Material


class _LineSolver:
    """Newton iteration for the nodes of one new line, vectorised over the time nodes."""

    def __init__(self, model, h_s, t, families, tol, max_iterations, max_halvings=6):
        self.mat = _Material(model)
        self.d = model.n_fields
        self.rhoA = model.rhoA
        self.g = np.asarray(model.gravity, float)
        self.h_s, self.t = h_s, t
        self.sigma = np.array([f[0] for f in families], float)
        self.group = np.array([0 if f[1] == "long" else 1 for f in families])
        self.F = len(families)
        self.nu = 2 * self.d + self.F
        self.tol, self.max_iterations, self.max_halvings = tol, max_iterations, max_halvings

    def residual(self, y, line, scale):
        """Scaled residual and Jacobian at unknowns ``y`` (J, nu) of all nodes."""
        d, F, rhoA, h_s = self.d, self.F, self.rhoA, self.h_s
        J = len(y)
        vQ, nQ, tau = y[:, :d], y[:, d : 2 * d], y[:, 2 * d :]
        zP, dzP = line(self.t[:, None] - tau)  # (J, F, 2d)
        vP, nP, dvP, dnP = zP[..., :d], zP[..., d:], dzP[..., :d], dzP[..., d:]
        n_mean = 0.5 * (nQ[:, None, :] + nP)
        N, e, _, c_all, dc_all = self.mat(n_mean)
        pick = self.group[None, :, None]
        c = np.take_along_axis(c_all, pick, axis=-1)[..., 0]  # (J, F)
        dc = np.take_along_axis(dc_all, pick, axis=-1)[..., 0]
        dc_dn = dc[..., None] * e  # (J, F, d)
        sig = self.sigma[None, :]
        dv = vQ[:, None, :] - vP
        w = (nQ[:, None, :] - nP) + (sig * rhoA * c)[..., None] * dv - rhoA * h_s * self.g
        eye = np.eye(d)
        if d == 1:
            proj = np.ones((J, F, 1, 1))
            G = np.zeros((J, F, 1, 1))
        else:
            ee = e[..., :, None] * e[..., None, :]
            long = (self.group == 0)[None, :, None, None]
            proj = np.where(long, ee, eye - ee)
            # d(E w)/d n_mean from de/dn = (I - e e^T) / |n|; the transverse
            # projector I - e e^T changes with the opposite sign
            ew = np.einsum("jfa,jfa->jf", e, w)
            G = ((e[..., :, None] * w[..., None, :] + ew[..., None, None] * eye) @ (eye - ee)) / N[..., None, None]
            G = np.where(long, G, -G)
        R = np.zeros((J, self.nu))
        Jac = np.zeros((J, self.nu, self.nu))
        dw_dnQ = eye + 0.5 * (sig * rhoA)[..., None, None] * dv[..., :, None] * dc_dn[..., None, :]
        dw_dtau = (
            dnP
            + (sig * rhoA * c)[..., None] * dvP
            - 0.5 * (sig * rhoA)[..., None] * dv * np.einsum("jfa,jfa->jf", dc_dn, dnP)[..., None]
        )
        for f in range(F):
            rows = slice(0, d) if self.sigma[f] > 0 else slice(d, 2 * d)
            P = proj[:, f]
            R[:, rows] += np.einsum("jab,jb->ja", P, w[:, f])
            Jac[:, rows, :d] += P * (self.sigma[f] * rhoA * c[:, f])[:, None, None]
            Jac[:, rows, d : 2 * d] += P @ dw_dnQ[:, f] + 0.5 * G[:, f]
            Jac[:, rows, 2 * d + f] += np.einsum("jab,jb->ja", P, dw_dtau[:, f]) - 0.5 * np.einsum(
                "jab,jb->ja", G[:, f], dnP[:, f]
            )
            k = 2 * d + f
            R[:, k] = tau[:, f] - self.sigma[f] * h_s / c[:, f]
            q = 0.5 * self.sigma[f] * h_s / c[:, f] ** 2
            Jac[:, k, d : 2 * d] = q[:, None] * dc_dn[:, f]
            Jac[:, k, k] = 1.0 - q * np.einsum("ja,ja->j", dc_dn[:, f], dnP[:, f])
        R *= scale
        Jac *= scale[..., None]
        return R, Jac

    def solve(self, y0, line, scale):
        """Newton with per-node step halving; returns (y, iterations, max scaled residual).

        Steps are halved where they do not decrease the node's 2-norm of the
        scaled residual, for which the Newton direction is a descent
        direction (the max-norm is not).
        """

        def merit(R):
            m = np.sum(R * R, axis=1)
            return np.where(np.isfinite(m), m, np.inf)

        y = y0.copy()
        R, Jac = self.residual(y, line, scale)
        err, phi = np.max(np.abs(R), axis=1), merit(R)
        for it in range(self.max_iterations + 1):
            if np.max(err) < self.tol:
                return y, it, float(np.max(err))
            if it == self.max_iterations or not np.all(np.isfinite(phi)):
                break
            with np.errstate(all="ignore"):
                try:
                    step = np.linalg.solve(Jac, -R[..., None])[..., 0]
                except np.linalg.LinAlgError:
                    break
            active = err >= self.tol  # converged nodes keep their values
            lam = np.where(active, 1.0, 0.0)
            for _ in range(self.max_halvings + 1):
                y_try = y + lam[:, None] * step
                with np.errstate(all="ignore"):
                    R_try, J_try = self.residual(y_try, line, scale)
                phi_try = merit(R_try)
                worse = active & ~(phi_try < phi)
                if not worse.any():
                    break
                lam[worse] *= 0.5
            y, R, Jac, phi = y_try, R_try, J_try, phi_try
            err = np.max(np.abs(R), axis=1)
        j = int(np.argmax(np.where(np.isfinite(err), err, np.inf)))
        raise _NewtonFailure(j, float(err[j]), y, it)


class _NewtonFailure(Exception):
    def __init__(self, j, err, y, iterations):
        super().__init__()
        self.j, self.err, self.y, self.iterations = j, err, y, iterations
