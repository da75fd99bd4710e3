"""Exudyn forward model of a planar beam: geometrically exact elements with the plan's laws.

The beam has its own mesh (``verify.elements`` two-node
``ObjectBeamGeometricallyExact2D`` elements on ``NodeRigidBody2D`` nodes,
consistent mass ``rhoA``/``rhoI``), the rigid end body at ``s = L`` is an
``ObjectRigidBody2D`` sharing the last node, gravity acts on every element
and on the end body, and the first node is driven by the plan's reported
force *and* torque ``u(t) = (fx, fy, m)``, interpolated linearly between the
plan's time nodes.  The beam starts at rest in *its own* static equilibrium,
held where the plan's beam is held, for the same reason as the rope's
chain: the plan's nodal values are not an equilibrium of another mesh.
:func:`add_beam` builds the beam; the arm's verifier
(:mod:`ffcontrol.verify.arm`) uses it too.

Exudyn's element evaluates its strains at the element midpoint (one Gauss
point, like the planner) and its bending ``EI kappa`` and shear ``GA gamma1``
laws are those of (2.57); its axial law however is linear,
``N3 = EA (gamma3 - 1)``, where (2.57) gives the hyperelastic
``N3 = EA/2 (gamma3 - 1/gamma3)``.  They agree to first order in the
strain and differ by ``-EA (gamma3 - 1)^2 / (2 gamma3)``: 8 % of the axial
force at 20 % stretch, 20 % at the 67 % that the examples (EA = 1) reach,
and 57 % at the compression to ``gamma3 = 0.47`` of Ex. 4.30.
The element has no material user function, so the difference is added as a
separate ``ObjectGenericODE2`` on the same nodes whose force and tangent
come from :func:`axial_correction`; with it the forward model has exactly
the plan's stored energy.  ``axial_law="linear"`` leaves it out and shows
the effect of the difference.
"""

from __future__ import annotations

import time

import numpy as np

from ffcontrol.verify.integrate import integrate
from flexible.semidiscrete import static_equilibrium

AXIAL_LAWS = ("hyperelastic", "linear")


def axial_correction(X, h, EA, with_tangent=False):
    """Nodal forces of the hyperelastic minus the linear axial law, per the midpoint rule.

    Parameters
    ----------
    X : ndarray, shape (n + 1, 3)
        Nodal ``(x, y, theta)`` (total, not displacements).
    h : float
        Element length ``L / n``.
    EA : float
        Axial stiffness [N].
    with_tangent : bool
        Also return the tangent.

    Returns
    -------
    F : ndarray, shape (n + 1, 3)
        Generalised internal force (left-hand side) of the energy difference
        ``h sum_e (W_hyper(gamma3) - W_linear(gamma3))`` at the element
        midpoints; adding it to the internal force of the linear law gives
        that of (2.57).
    K : ndarray, shape (3 (n + 1), 3 (n + 1)), if requested
        Its derivative with respect to the nodal coordinates (dense).

    Notes
    -----
    With ``r' = (x_{i+1} - x_i) / h`` and ``theta_m`` the mean nodal angle,
    ``gamma3 = r' . d3(theta_m)``; the force difference is
    ``dN(gamma3) = -EA (gamma3 - 1)^2 / (2 gamma3)``.
    """
    X = np.asarray(X, float)
    n = len(X) - 1
    slope = (X[1:, :2] - X[:-1, :2]) / h
    theta = 0.5 * (X[1:, 2] + X[:-1, 2])
    d3 = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    d1 = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    g3 = np.einsum("ec,ec->e", slope, d3)
    g1 = np.einsum("ec,ec->e", slope, d1)
    dN = -EA * (g3 - 1) ** 2 / (2 * g3)
    # d gamma3 / d (x_i, y_i, theta_i, x_{i+1}, y_{i+1}, theta_{i+1})
    grad = np.concatenate([-d3 / h, 0.5 * g1[:, None], d3 / h, 0.5 * g1[:, None]], axis=1)
    Fe = (h * dN)[:, None] * grad
    F = np.zeros((n + 1, 3))
    F[:-1] += Fe[:, :3]
    F[1:] += Fe[:, 3:]
    if not with_tangent:
        return F
    dN_dg = 0.5 * EA * (1 / g3**2 - 1)
    hess = np.zeros((n, 6, 6))
    for a, sign in ((0, -1.0), (3, 1.0)):
        for b in (2, 5):
            # mixed position/angle term: d d3 / d theta_m = d1, and theta_m is the mean angle
            hess[:, a : a + 2, b] = sign * d1 / (2 * h)
            hess[:, b, a : a + 2] = sign * d1 / (2 * h)
    for a in (2, 5):
        for b in (2, 5):
            hess[:, a, b] = -g3 / 4
    Ke = h * (dN_dg[:, None, None] * grad[:, :, None] * grad[:, None, :] + dN[:, None, None] * hess)
    K = np.zeros((3 * (n + 1), 3 * (n + 1)))
    for e in range(n):
        K[3 * e : 3 * e + 6, 3 * e : 3 * e + 6] += Ke[e]
    return F, K


def planar_path_length(traj, t0, t1, position=(0, 1), samples=4001):
    """Distance the point ``(x, y)`` of a pose trajectory travels on ``[t0, t1]``.

    Parameters
    ----------
    traj : ffcontrol.trajectories.Trajectory
        Pose trajectory ``(x, y, theta)``.
    t0, t1 : float
        Time interval [s].
    position : sequence of int
        Position components that count (``x`` = 0, ``y`` = 1); the angle is
        never part of a distance.
    samples : int
        Points of the trapezoidal rule of ``|gamma'|``.

    Returns
    -------
    float
        Path length [m].
    """
    t = np.linspace(t0, t1, samples)
    return float(np.trapezoid(np.linalg.norm(traj.velocity(t)[:, list(position)], axis=1), t))


def add_beam(mbs, model, X0, axial_law="hyperelastic"):
    """Add a planar beam in the configuration ``X0`` to an Exudyn system, with its end body.

    The one construction of the flexible beam shared by the verifiers of the
    beam (:func:`verify_beam`) and of the rotational arm
    (:func:`ffcontrol.verify.arm.verify_arm`).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    model : flexible.models.beam.PlanarBeam
        Stiffnesses, inertia per length, length, gravity and the rigid end
        body (mass and rotary inertia about ``s = L``).
    X0 : ndarray, shape (n + 1, 3)
        Nodal ``(x, y, theta)`` at the start, ``n`` equal elements of length
        ``L / n`` (normally the static equilibrium on this mesh).
    axial_law : {"hyperelastic", "linear"}
        ``"hyperelastic"`` adds the :func:`axial_correction` so that the
        element has the axial law of (2.57); ``"linear"`` keeps Exudyn's.

    Returns
    -------
    list of int
        The ``NodeRigidBody2D`` node numbers from ``s = 0`` to ``s = L``.

    Notes
    -----
    ``n`` ``ObjectBeamGeometricallyExact2D`` elements with consistent mass
    ``rhoA``/``rhoI`` and ``includeReferenceRotations`` (strains from total
    coordinates), gravity on every element and on the end body, which is an
    ``ObjectRigidBody2D`` sharing the last node (so its inertia is taken
    about the beam's end, as in the scene).  The element's stress-free state
    is set by its length alone, so the nodes' reference configuration is the
    straight beam from ``X0[0]`` and the initial coordinates carry ``X0``.
    Nothing holds or drives the beam; the caller attaches its first node.
    """
    from exudyn.itemInterface import (
        LoadMassProportional,
        MarkerBodyMass,
        NodeRigidBody2D,
        ObjectBeamGeometricallyExact2D,
        ObjectGenericODE2,
        ObjectRigidBody2D,
    )

    if axial_law not in AXIAL_LAWS:
        raise ValueError(f"axial_law must be one of {AXIAL_LAWS} (got {axial_law!r})")
    X0 = np.asarray(X0, float)
    n = len(X0) - 1
    h = model.length / n
    s = np.linspace(0.0, model.length, n + 1)
    X_ref, _ = model.straight_configuration(s, X0[0])
    nodes = [
        mbs.AddNode(NodeRigidBody2D(referenceCoordinates=list(X_ref[i]), initialCoordinates=list(X0[i] - X_ref[i])))
        for i in range(n + 1)
    ]
    g3 = [float(model.gravity[0]), float(model.gravity[1]), 0.0]
    has_gravity = bool(np.any(model.gravity))
    for i in range(n):
        beam = mbs.AddObject(
            ObjectBeamGeometricallyExact2D(
                nodeNumbers=[nodes[i], nodes[i + 1]],
                length=h,
                massPerLength=model.rhoA,
                crossSectionInertia=model.rhoI,
                bendingStiffness=model.EI,
                axialStiffness=model.EA,
                shearStiffness=model.GA,
                includeReferenceRotations=True,
            )
        )
        if has_gravity:
            mbs.AddLoad(
                LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=beam)), loadVector=g3)
            )
    if model.end_mass > 0 or model.end_rot_inertia > 0:
        body = mbs.AddObject(
            ObjectRigidBody2D(mass=model.end_mass, inertia=model.end_rot_inertia, nodeNumber=nodes[-1])
        )
        if has_gravity and model.end_mass > 0:
            mbs.AddLoad(
                LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=body)), loadVector=g3)
            )

    if axial_law == "hyperelastic":
        EA, size = model.EA, 3 * (n + 1)

        def correction_force(mbs, t, item, q, q_t):
            # GenericODE2 passes displacements and wants a right-hand-side force
            return -axial_correction(X_ref + np.reshape(q, (n + 1, 3)), h, EA).ravel()

        def correction_jacobian(mbs, t, item, q, q_t, f_ode2, f_ode2_t):
            return f_ode2 * axial_correction(X_ref + np.reshape(q, (n + 1, 3)), h, EA, with_tangent=True)[1]

        # GenericODE2 insists on an n x n mass matrix; the beam elements already carry all the inertia
        mbs.AddObject(
            ObjectGenericODE2(
                nodeNumbers=nodes,
                massMatrix=np.zeros((size, size)),
                forceUserFunction=correction_force,
                jacobianUserFunction=correction_jacobian,
            )
        )
    return nodes


def torque_load(t_table, values):
    """A ``loadVectorUserFunction`` for ``LoadTorqueVector``: a z torque interpolated linearly in time.

    Parameters
    ----------
    t_table : ndarray, shape (N,)
        Times on Exudyn's clock (already shifted by ``t_start``) [s].
    values : ndarray, shape (N,)
        Torque at those times [N m]; counter-clockwise positive.
    """
    t_table, values = np.ascontiguousarray(t_table, float), np.ascontiguousarray(values, float)

    def load(mbs, t, load_vector):
        return [0.0, 0.0, float(np.interp(t, t_table, values))]

    return load


def add_pose_sensors(mbs, node):
    """Position and rotation sensors (stored internally) of a ``NodeRigidBody2D``; see :func:`stored_pose`.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system, not yet assembled.
    node : int
        Index of the node.

    Returns
    -------
    tuple of 2 int
        The position and rotation sensors.
    """
    import exudyn as exu
    from exudyn.itemInterface import SensorNode

    return tuple(
        mbs.AddSensor(
            SensorNode(nodeNumber=node, storeInternal=True, outputVariableType=getattr(exu.OutputVariableType, what))
        )
        for what in ("Position", "Rotation")
    )


def stored_pose(mbs, sensors):
    """Times (Exudyn's clock) and planar poses ``(x, y, theta)`` recorded by :func:`add_pose_sensors`.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system after the integration.
    sensors : tuple of 2 int
        From :func:`add_pose_sensors`.

    Returns
    -------
    t : ndarray, shape (N,)
        Output times, from 0 [s].
    pose : ndarray, shape (N, 3)
        ``(x, y, theta)`` [m, m, rad]; the angle is not wrapped.
    """
    position, rotation = (mbs.GetSensorStoredData(s) for s in sensors)
    # Rotation of a NodeRigidBody2D is (0, 0, theta) with theta = reference + coordinate, not wrapped
    return position[:, 0], np.column_stack([position[:, 1:3], rotation[:, 3]])


def verify_beam(result, options=None, axial_law="hyperelastic"):
    """Simulate the beam of a plan forward in Exudyn, driven by the plan's force and torque.

    Parameters
    ----------
    result : ffcontrol.planner.ContinuumPlan
        A plan of ``kind == "beam"``.
    options : ffcontrol.verify.options.VerifyOptions, optional
        Forward mesh (default twice the plan's elements), steps (default four per time element) and
        the integrator's spectral radius.
    axial_law : {"hyperelastic", "linear"}
        ``"hyperelastic"`` gives Exudyn the plan's axial law (2.57) through
        :func:`axial_correction`; ``"linear"`` uses the element's own
        ``EA (gamma3 - 1)``, to measure what the difference does.

    Returns
    -------
    ffcontrol.verify.Verification
        ``prescribed``/``simulated``/``error`` are the servo-constrained
        position components of ``s = L`` (``x`` and ``y`` unless
        ``beam.servo`` leaves one out) [m], so the tracking error stays in
        metres; ``extra`` adds the angle (``theta_prescribed``,
        ``theta_simulated``, ``theta_error`` [rad]) and the pose of
        ``s = 0`` (``top_simulated``, ``top_plan``).  The angle error is a
        tracking error, and ``max_theta_error_rad`` is set, only if
        ``theta`` is servo-constrained (else it is ``None``).

    Notes
    -----
    The tracking error compares with the exact trajectory, so it contains
    the plan's error, the verifier's own discretisation error and the
    difference between the two meshes' equilibria (``initial_offset``); all
    of them vanish as both meshes are refined.  The beam itself is built by
    :func:`add_beam`.
    """
    import exudyn as exu
    from exudyn.itemInterface import LoadForceVector, LoadTorqueVector, MarkerNodeRigid

    from ffcontrol.verify.options import VerifyOptions
    from ffcontrol.verify.result import Verification

    if result.kind != "beam":
        raise ValueError(f"verify_beam needs a beam plan (got kind {result.kind!r})")
    t_wall = time.perf_counter()
    options = options or VerifyOptions()
    problem = result.problem
    model = problem.model
    n = options.elements_or(2 * problem.elements)
    n_steps = options.steps_or(4 * problem.time_elements)
    t_plan, u_plan = np.asarray(result.t, float), np.asarray(result.u, float)
    t0 = float(t_plan[0])  # Exudyn's clock runs from 0 (see integrate)
    servo, actuated = problem.servo_components, problem.actuated_components
    tracked = [c for c in servo if c < 2]
    X0, _, _ = static_equilibrium(model, n, anchor=result.x[0, 0], t=t_plan[0], held=actuated)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    nodes = add_beam(mbs, model, X0, axial_law)

    u_cols = [np.ascontiguousarray(u_plan[:, c]) for c in range(3)]

    def force(mbs, t, load):
        return [float(np.interp(t + t0, t_plan, u_cols[0])), float(np.interp(t + t0, t_plan, u_cols[1])), 0.0]

    m_top = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[0]))
    mbs.AddLoad(LoadForceVector(markerNumber=m_top, loadVector=[0, 0, 0], loadVectorUserFunction=force))
    mbs.AddLoad(
        LoadTorqueVector(
            markerNumber=m_top, loadVector=[0, 0, 0], loadVectorUserFunction=torque_load(t_plan - t0, u_cols[2])
        )
    )
    sensors = {"end": add_pose_sensors(mbs, nodes[-1]), "top": add_pose_sensors(mbs, nodes[0])}
    mbs.Assemble()

    integrate(mbs, t_plan[-1] - t0, n_steps, options.spectral_radius)
    runtime = time.perf_counter() - t_wall

    t, end = stored_pose(mbs, sensors["end"])
    t = t + t0
    top = stored_pose(mbs, sensors["top"])[1]
    if not np.all(np.isfinite(end)):
        raise RuntimeError("the Exudyn forward simulation returned non-finite poses")
    target = result.trajectory.position(t)
    error = np.linalg.norm(end[:, tracked] - target[:, tracked], axis=1)
    theta_error = end[:, 2] - target[:, 2]
    theta_tracked = 2 in servo
    top_plan = np.stack([np.interp(t, t_plan, result.x[:, 0, c]) for c in range(3)], axis=1)
    spectral_radius = options.spectral_radius
    return Verification(
        t=t,
        prescribed=target[:, tracked],
        simulated=end[:, tracked],
        error=error,
        distance=planar_path_length(result.trajectory, t_plan[0], t_plan[-1], tracked),
        runtime_s=runtime,
        size=float(model.length),
        settings={
            "model": "Exudyn ObjectBeamGeometricallyExact2D",
            "elements": n,
            "steps": n_steps,
            "time_step_s": (t_plan[-1] - t_plan[0]) / n_steps,
            "integrator": "generalized-alpha",
            "spectral_radius": spectral_radius,
            "initial_offset": float(error[0]),
            "servo": [("x", "y", "theta")[c] for c in servo],
            "max_theta_error_rad": float(np.max(np.abs(theta_error))) if theta_tracked else None,
            "rms_theta_error_rad": float(np.sqrt(np.mean(theta_error**2))) if theta_tracked else None,
            "top_deviation_max": float(np.max(np.linalg.norm(top[:, :2] - top_plan[:, :2], axis=1))),
            "axial_law": axial_law,
            "axial_law_note": (
                "plan: hyperelastic N3 = EA/2 (gamma3 - 1/gamma3) (2.57); Exudyn's element: linear "
                "EA (gamma3 - 1); "
                + (
                    "the difference is added by an ObjectGenericODE2 on the beam's nodes, so both use (2.57)"
                    if axial_law == "hyperelastic"
                    else "left as it is (linear law), for comparison"
                )
            ),
        },
        extra={
            "theta_prescribed": target[:, 2],
            "theta_simulated": end[:, 2],
            "theta_error": theta_error,
            "top_simulated": top,
            "top_plan": top_plan,
        },
    )
