"""The parts of the spatial beam's Exudyn forward model (:mod:`ffcontrol.verify.beam3d`): its data, the
rotations, the element's strains and stored energy, and the correction of its axial law."""

from __future__ import annotations

import dataclasses

import numpy as np


AXIAL_LAWS = ("hyperelastic", "linear")

# a relative rotation of an element below these (squared) sizes uses the Taylor series of the log map
_SMALL_HALF_SINE2 = 1e-6
_SMALL_ANGLE2 = 1e-4


@dataclasses.dataclass(frozen=True)
class SpatialBeamData:
    """Parameters of a homogeneous spatial beam, straight and stress-free in its reference state.

    Attributes
    ----------
    EA, GA2, GA3 : float
        Axial and shear stiffnesses (shear along ``d2``, ``d3``) [N].
    EI2, EI3, GJ : float
        Bending stiffnesses about ``d2``, ``d3`` and torsional stiffness [N m^2].
    rhoA : float
        Mass per reference length [kg/m].
    rhoI2, rhoI3, rhoJ : float
        Rotary inertia per reference length about ``d2``, ``d3``, ``d1`` [kg m].
    L : float
        Reference length [m].
    gravity : tuple of 3 float
        Gravitational acceleration [m/s^2].
    end_mass : float
        Mass of the rigid end body at ``s = L`` [kg] (0: a free end).
    end_inertia : tuple of 3 tuples of 3 float
        Its inertia about ``s = L`` in the end's material frame ``(d1, d2, d3)`` [kg m^2].
    """

    EA: float
    GA2: float
    GA3: float
    EI2: float
    EI3: float
    GJ: float
    rhoA: float
    rhoI2: float
    rhoI3: float
    rhoJ: float
    L: float
    gravity: tuple = (0.0, 0.0, 0.0)
    end_mass: float = 0.0
    end_inertia: tuple = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def __post_init__(self):
        """Refuse stiffnesses and inertias that are not positive and an end inertia that is no tensor."""
        for field in dataclasses.fields(self)[:11]:
            value = float(getattr(self, field.name))
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{field.name} must be a positive number (got {value!r})")
            object.__setattr__(self, field.name, value)
        gravity = np.asarray(self.gravity, float)
        if gravity.shape != (3,) or not np.all(np.isfinite(gravity)):
            raise ValueError(f"gravity must be 3 finite numbers (got {self.gravity!r})")
        inertia = np.asarray(self.end_inertia, float)
        if inertia.shape != (3, 3) or not np.allclose(inertia, inertia.T) or np.linalg.eigvalsh(inertia).min() < -1e-14:
            raise ValueError("end_inertia must be a symmetric positive semi-definite 3 x 3 matrix")
        if not (np.isfinite(self.end_mass) and self.end_mass >= 0):
            raise ValueError(f"end_mass must be a non-negative number (got {self.end_mass!r})")
        object.__setattr__(self, "gravity", tuple(float(g) for g in gravity))
        object.__setattr__(self, "end_inertia", tuple(tuple(float(v) for v in row) for row in inertia))
        object.__setattr__(self, "end_mass", float(self.end_mass))

    @classmethod
    def of(cls, beam):
        """The parameters of ``beam``: a :class:`SpatialBeamData` or any object with the same attributes.

        Parameters
        ----------
        beam : object
            Has ``EA``, ``GJ``, ``rhoA``, ``rhoJ``; ``GA2``/``GA3``, ``EI2``/``EI3``, ``rhoI2``/``rhoI3``
            or instead ``GA``, ``EI``, ``rhoI`` (a number for both axes or a pair); ``L`` or ``length``;
            optionally ``gravity``, ``end_mass`` and the 3 x 3 end inertia as ``end_inertia_matrix``,
            ``end_rot_inertia`` (the spatial model's name) or ``end_inertia`` (a method of that name is
            skipped, and refused if no tensor is found).

        Returns
        -------
        SpatialBeamData
        """
        if isinstance(beam, cls):
            return beam

        def pair(name):
            if hasattr(beam, name + "2") and hasattr(beam, name + "3"):
                return float(getattr(beam, name + "2")), float(getattr(beam, name + "3"))
            value = np.broadcast_to(np.asarray(getattr(beam, name), float), (2,))
            return float(value[0]), float(value[1])

        inertia = None
        for name in ("end_inertia_matrix", "end_rot_inertia", "end_inertia"):
            value = getattr(beam, name, None)
            if value is not None and not callable(value):
                inertia = np.asarray(value, float)
                break
        if inertia is None:
            # an end_inertia method with no tensor beside it is a naming this does not know: dropping the end
            # body's rotary inertia silently would change the tip's orientation
            if callable(getattr(beam, "end_inertia", None)):
                raise ValueError("the beam has an end_inertia() method but no 3 x 3 end_rot_inertia tensor")
            inertia = np.zeros((3, 3))
        GA2, GA3 = pair("GA")
        EI2, EI3 = pair("EI")
        rhoI2, rhoI3 = pair("rhoI")
        return cls(
            EA=beam.EA,
            GA2=GA2,
            GA3=GA3,
            EI2=EI2,
            EI3=EI3,
            GJ=beam.GJ,
            rhoA=beam.rhoA,
            rhoI2=rhoI2,
            rhoI3=rhoI3,
            rhoJ=beam.rhoJ,
            L=getattr(beam, "L", None) or beam.length,
            gravity=tuple(getattr(beam, "gravity", (0.0, 0.0, 0.0))),
            end_mass=float(getattr(beam, "end_mass", 0.0)),
            end_inertia=inertia,
        )

    @property
    def stiffness(self):
        """``(EA, GA2, GA3, GJ, EI2, EI3)``, the diagonal of the section stiffness in Exudyn's order."""
        return np.array([self.EA, self.GA2, self.GA3, self.GJ, self.EI2, self.EI3])

    @property
    def rotary_inertia(self):
        """``(rhoJ, rhoI2, rhoI3)``, the section's rotary inertia per length about ``d1, d2, d3``."""
        return np.array([self.rhoJ, self.rhoI2, self.rhoI3])

    def nodal_inertia(self, n):
        """Lumped masses and rotary inertias of an ``n``-element mesh, the end body included.

        Parameters
        ----------
        n : int
            Elements.

        Returns
        -------
        mass : ndarray, shape (n + 1,)
            [kg].
        inertia : ndarray, shape (n + 1, 3, 3)
            About each node in its material frame [kg m^2].
        """
        weight = np.full(n + 1, self.L / n)
        weight[[0, -1]] *= 0.5
        mass = self.rhoA * weight
        inertia = weight[:, None, None] * np.diag(self.rotary_inertia)
        mass[-1] += self.end_mass
        inertia[-1] += np.asarray(self.end_inertia)
        return mass, inertia


# -- rotations ---------------------------------------------------------------


def rotation_matrix(psi):
    """Rotation matrices ``exp(psi x)`` of rotation vectors.

    Parameters
    ----------
    psi : array_like, shape (..., 3)
        Rotation vectors [rad].

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    from scipy.spatial.transform import Rotation

    psi = np.asarray(psi, float)
    return Rotation.from_rotvec(psi.reshape(-1, 3)).as_matrix().reshape(psi.shape + (3,))


def rotation_vector(R, near=None):
    """Rotation vectors of rotation matrices, the one nearest ``near`` among ``psi + 2 pi k psi/|psi|``.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.
    near : array_like, shape (..., 3), optional
        Rotation vectors to stay close to (a plan's fields may exceed ``pi``); default the principal ones.

    Returns
    -------
    ndarray, shape (..., 3)
        ``|psi| <= pi`` without ``near``.
    """
    from scipy.spatial.transform import Rotation

    R = np.asarray(R, float)
    psi = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_rotvec()
    if near is not None:
        near = np.asarray(near, float).reshape(-1, 3)
        angle = np.linalg.norm(psi, axis=1)
        axis = np.divide(psi, angle[:, None], out=np.zeros_like(psi), where=angle[:, None] > 0)
        # with a zero angle, the branch 2 pi k lies along the direction of near
        near_axis = near / np.maximum(np.linalg.norm(near, axis=1), 1e-300)[:, None]
        axis = np.where(angle[:, None] > 0, axis, near_axis)
        k = np.round((np.einsum("ij,ij->i", near, axis) - angle) / (2 * np.pi))
        psi = psi + (2 * np.pi * k)[:, None] * axis
    return psi.reshape(R.shape[:-2] + (3,))


def euler_parameters(R):
    """Euler parameters ``(e0, e1, e2, e3)`` of rotation matrices (scalar first, as Exudyn).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    ndarray, shape (..., 4)
    """
    from scipy.spatial.transform import Rotation

    quat = Rotation.from_matrix(np.asarray(R, float).reshape(-1, 3, 3)).as_quat()
    return np.concatenate([quat[:, 3:], quat[:, :3]], axis=1)


def _skew(v):
    """Skew matrices of vectors ``(..., 3)``."""
    v = np.asarray(v, float)
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def element_strains(positions, rotations, h):
    """Strains of Exudyn's element: the SE(3) logarithm of each element's relative node pose over ``h``.

    Parameters
    ----------
    positions : array_like, shape (n + 1, 3)
        Nodal positions [m].
    rotations : array_like, shape (n + 1, 3, 3)
        Nodal rotation matrices (world from material).
    h : float
        Element length [m].

    Returns
    -------
    ndarray, shape (n, 6)
        ``(Gamma1, Gamma2, Gamma3, K1, K2, K3)`` per element, in its first node's material frame
        (``Gamma1 = 1`` at the reference).

    Notes
    -----
    With ``theta = log(R_i^T R_i+1)`` and ``d = R_i^T (x_i+1 - x_i)``, ``K = theta / h`` and
    ``Gamma = J_l(theta)^-1 d / h``, ``J_l^-1 = I - theta x / 2 + c theta x^2``,
    ``c = (1 - (phi/2) cot(phi/2)) / phi^2``: the constant strains of the helix through both poses.
    """
    x, R = np.asarray(positions, float), np.asarray(rotations, float)
    R0 = R[:-1]
    theta = rotation_vector(np.einsum("eji,ejk->eik", R0, R[1:]))
    d = np.einsum("eji,ej->ei", R0, x[1:] - x[:-1])
    phi2 = np.einsum("ei,ei->e", theta, theta)
    small = phi2 < _SMALL_ANGLE2
    phi = np.sqrt(np.where(small, 1.0, phi2))
    c = np.where(
        small,
        1 / 12 + phi2 / 720 + phi2**2 / 30240 + phi2**3 / 1209600,
        (1 - 0.5 * phi / np.tan(0.5 * phi)) / phi**2,
    )
    S = _skew(theta)
    Jinv = np.eye(3) - 0.5 * S + c[:, None, None] * S @ S
    return np.concatenate([np.einsum("eij,ej->ei", Jinv, d), theta], axis=1) / h


def stored_energy(beam, positions, rotations, axial_law="hyperelastic"):
    """Stored energy of the forward model's mesh in a configuration.

    Parameters
    ----------
    beam : SpatialBeamData or object with its attributes
        Stiffnesses and length.
    positions : array_like, shape (n + 1, 3)
        Nodal positions [m].
    rotations : array_like, shape (n + 1, 3, 3)
        Nodal rotation matrices.
    axial_law : {"hyperelastic", "linear"}
        The plan's law or Exudyn's element alone.

    Returns
    -------
    float
        ``h sum_e W(eps_e)`` [J].
    """
    beam = SpatialBeamData.of(beam)
    n = len(positions) - 1
    h = beam.L / n
    eps = element_strains(positions, rotations, h)
    eps[:, 0] -= 1.0
    k = beam.stiffness
    if axial_law == "hyperelastic":
        g1 = eps[:, 0] + 1.0
        axial = beam.EA / 4 * (g1**2 - 2 * np.log(g1) - 1)
    else:
        axial = 0.5 * k[0] * eps[:, 0] ** 2
    return float(h * np.sum(axial + 0.5 * np.sum(k[1:] * eps[:, 1:] ** 2, axis=1)))


# -- the axial law's correction ------------------------------------------------


def _axial_correction_functions(n, h, EA):
    """CasADi functions (mapped over ``n`` elements) of the gradient, and of gradient and Hessian, of the
    energy difference ``h (W_hyper(Gamma1) - W_linear(Gamma1))`` with respect to the element's 14
    coordinates ``(x_i, e_i, x_i+1, e_i+1)`` (positions and Euler parameters)."""
    import casadi as ca

    z = ca.SX.sym("z", 14)
    x0, x1 = z[0:3], z[7:10]
    e0, e1 = z[3:7] / ca.norm_2(z[3:7]), z[10:14] / ca.norm_2(z[10:14])
    w0, v0, w1, v1 = e0[0], e0[1:4], e1[0], e1[1:4]
    # relative rotation R0^T R1 as the quaternion conj(e0) e1, on the half with a non-negative scalar
    w = w0 * w1 + ca.dot(v0, v1)
    v = w0 * v1 - w1 * v0 - ca.cross(v0, v1)
    sign = ca.if_else(w < 0, -1, 1)
    w, v = sign * w, sign * v
    s2 = ca.dot(v, v)
    s = ca.sqrt(ca.if_else(s2 < _SMALL_HALF_SINE2, 1, s2))
    # theta = 2 (alpha / sin alpha) v with the half angle alpha = atan2(|v|, w)
    f = ca.if_else(s2 < _SMALL_HALF_SINE2, 1 + s2 / 6 + 3 * s2**2 / 40 + 5 * s2**3 / 112, ca.atan2(s, w) / s)
    theta = 2 * f * v
    phi2 = ca.dot(theta, theta)
    phi2_safe = ca.if_else(phi2 < _SMALL_ANGLE2, 1, phi2)
    # (phi/2) cot(phi/2) = f w
    c = ca.if_else(
        phi2 < _SMALL_ANGLE2,
        1 / 12 + phi2 / 720 + phi2**2 / 30240 + phi2**3 / 1209600,
        (1 - f * w) / phi2_safe,
    )
    R0 = ca.vertcat(
        ca.horzcat(
            1 - 2 * (v0[1] ** 2 + v0[2] ** 2), 2 * (v0[0] * v0[1] - w0 * v0[2]), 2 * (v0[0] * v0[2] + w0 * v0[1])
        ),
        ca.horzcat(
            2 * (v0[0] * v0[1] + w0 * v0[2]), 1 - 2 * (v0[0] ** 2 + v0[2] ** 2), 2 * (v0[1] * v0[2] - w0 * v0[0])
        ),
        ca.horzcat(
            2 * (v0[0] * v0[2] - w0 * v0[1]), 2 * (v0[1] * v0[2] + w0 * v0[0]), 1 - 2 * (v0[0] ** 2 + v0[1] ** 2)
        ),
    )
    d = R0.T @ (x1 - x0)
    u1 = d[0] - 0.5 * (theta[1] * d[2] - theta[2] * d[1]) + c * (theta[0] * ca.dot(theta, d) - phi2 * d[0])
    g1 = u1 / h
    dW = h * EA * ((g1**2 - 2 * ca.log(g1) - 1) / 4 - (g1 - 1) ** 2 / 2)
    grad = ca.gradient(dW, z)
    hess = ca.jacobian(grad, z)
    return (
        ca.Function("axial_correction_force", [z], [grad]).map(n),
        ca.Function("axial_correction_tangent", [z], [grad, hess]).map(n),
    )


def add_axial_correction(mbs, nodes, reference, h, EA):
    """An ``ObjectGenericODE2`` on ``nodes`` adding the hyperelastic minus the linear axial energy.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system.
    nodes : list of int
        The beam's nodes, from ``s = 0``.
    reference : ndarray, shape (n + 1, 6)
        The nodes' reference fields.
    h : float
        Element length [m].
    EA : float
        Axial stiffness [N].

    Notes
    -----
    The object is added to ``mbs``; nothing is returned.
    """
    from exudyn.itemInterface import ObjectGenericODE2

    n = len(nodes) - 1
    force_map, tangent_map = _axial_correction_functions(n, h, EA)
    size = 7 * (n + 1)
    blocks = np.arange(n)

    def element_coordinates(q):
        Q = (reference + np.asarray(q)).reshape(n + 1, 7)
        return np.concatenate([Q[:-1], Q[1:]], axis=1).T

    def assemble_force(g):
        F = np.zeros((n + 1, 7))
        F[:-1] += g[:7].T
        F[1:] += g[7:].T
        return F.ravel()

    def correction_force(mbs, t, item, q, q_t):
        # GenericODE2 passes coordinates relative to the nodes' reference and wants a right-hand-side force
        return -assemble_force(np.asarray(force_map(element_coordinates(q))))

    def correction_jacobian(mbs, t, item, q, q_t, f_ode2, f_ode2_t):
        _, H = tangent_map(element_coordinates(q))
        H = np.asarray(H).reshape(14, n, 14)
        K = np.zeros((size, size))
        for e in blocks:
            K[7 * e : 7 * e + 14, 7 * e : 7 * e + 14] += H[:, e, :]
        return f_ode2 * K

    # GenericODE2 insists on an n x n mass matrix; the nodal rigid bodies carry all the inertia
    mbs.AddObject(
        ObjectGenericODE2(
            nodeNumbers=nodes,
            massMatrix=np.zeros((size, size)),
            forceUserFunction=correction_force,
            jacobianUserFunction=correction_jacobian,
        )
    )
