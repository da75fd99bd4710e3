"""Exudyn forward model of a spatial (Simo-Reissner) beam driven at ``s = 0`` by a force and a moment.

The beam has its own mesh of ``n`` two-node ``ObjectBeamGeometricallyExact``
elements on ``NodeRigidBodyEP`` nodes (Euler parameters: no singularity at
any rotation).  The element's strains are those of the relative motion of
its two nodes on SE(3), ``eps = log(H_i^-1 H_i+1) / h`` (axial stretch,
shears, torsion, bendings in the material frame, local ``x`` = the beam
axis ``d1``), constant over the element, with the stored energy
``h/2 (eps - e1)^T diag(EA, GA2, GA3, GJ, EI2, EI3) (eps - e1)``
(:func:`element_strains` reproduces the element's internal forces to
1e-9).  A constant-strain (helicoidal) state is therefore exact on any mesh:
a tip moment gives the circular arc, a tip torque the twist ``T L / GJ``.

The element's axial law is linear, ``N = EA (Gamma1 - 1)``, where the plan's
energy ``EA/4 (Gamma1^2 - 2 ln Gamma1 - 1)`` gives ``EA/2 (Gamma1 - 1/Gamma1)``;
as in the planar verifier (:mod:`ffcontrol.verify.beam`) the difference is
added by an ``ObjectGenericODE2`` on the nodes whose force and tangent are
the gradient and Hessian (CasADi) of ``h sum_e (W_hyper - W_linear)`` of the
element's own ``Gamma1``, so that the forward model has the plan's energy.

The inertia is lumped at the nodes: an ``ObjectRigidBody`` on every node
with mass ``rhoA h_i`` and rotary inertia ``diag(rhoJ, rhoI2, rhoI3) h_i``
(``h_i = h``, half at both ends), the rigid end body's mass and inertia
(about ``s = L``, in the end's material frame) added to the last one.  This
is the kinetic energy ``1/2 rhoA |x_dot|^2 + 1/2 Omega^T J Omega`` by the
nodal (trapezoidal) rule, integrated by Exudyn's rigid-body equations.  The
element's own inertia is left out (mass and inertia zero): in Exudyn 1.13.6
it is a consistent mass whose form matches neither the element's
documentation nor its published source, which show lumped terms.  Gravity
acts on every nodal mass.

The first node is driven by the plan's force and moment (world frame)
interpolated linearly between the plan's time nodes; nothing else holds the
beam.  It starts at rest in *its own* static equilibrium held at the
plan's pose of ``s = 0`` (:func:`static_equilibrium`), for the reason the
planar verifier gives: another discretisation's nodal values are not an
equilibrium of this one.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ffcontrol.verify.beam3d_model import (
    AXIAL_LAWS,
    SpatialBeamData,
    add_axial_correction,
    euler_parameters,
    rotation_matrix,
    rotation_vector,
)
from ffcontrol.verify.integrate import integrate


@dataclasses.dataclass(frozen=True)
class SpatialBeamRun:
    """The motion of the ends of a simulated spatial beam (:func:`simulate_spatial_beam`).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Output times on the plan's clock [s].
    tip_position, base_position : ndarray, shape (N, 3)
        Positions of ``s = L`` and ``s = 0`` [m].
    tip_rotation, base_rotation : ndarray, shape (N, 3, 3)
        Their rotation matrices (world from material; the first column is the beam axis ``d1``).
    X_start : ndarray, shape (n + 1, 6)
        The nodal positions and rotation vectors the simulation started from.
    settings : dict
        Mesh, steps, integrator, axial law, the start's offset from the given ``X0`` and the mismatch of
        the initial actuation with the wrench that holds the start at rest, runtime.
    """

    t: np.ndarray
    tip_position: np.ndarray
    tip_rotation: np.ndarray
    base_position: np.ndarray
    base_rotation: np.ndarray
    X_start: np.ndarray
    settings: dict


# -- building and solving ------------------------------------------------------


def add_spatial_beam(mbs, beam, X, axial_law="hyperelastic"):
    """Add a spatial beam in the configuration ``X`` (at rest) to an Exudyn system, with its end body.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system, not yet assembled.
    beam : SpatialBeamData or object with its attributes
        Stiffnesses, inertia, length, gravity and the rigid end body.
    X : array_like, shape (n + 1, 6)
        Nodal positions and rotation vectors, ``n`` equal elements of length ``L / n``.
    axial_law : {"hyperelastic", "linear"}
        ``"hyperelastic"`` adds the correction that gives the element the plan's axial law;
        ``"linear"`` keeps Exudyn's ``EA (Gamma1 - 1)``.

    Returns
    -------
    list of int
        The ``NodeRigidBodyEP`` node numbers from ``s = 0`` to ``s = L``.

    Notes
    -----
    Exudyn's element takes the reference configuration of its nodes as stress-free, so the nodes'
    reference coordinates are the straight beam from the pose ``X[0]`` and their initial coordinates
    carry ``X``.  Nothing holds or drives the beam.
    """
    import exudyn as exu
    from exudyn.itemInterface import (
        LoadForceVector,
        MarkerNodePosition,
        NodeRigidBodyEP,
        ObjectBeamGeometricallyExact,
        ObjectRigidBody,
    )

    if axial_law not in AXIAL_LAWS:
        raise ValueError(f"axial_law must be one of {AXIAL_LAWS} (got {axial_law!r})")
    beam = SpatialBeamData.of(beam)
    X = np.asarray(X, float)
    n = len(X) - 1
    h = beam.L / n
    # Exudyn's element takes its nodes' reference configuration as stress-free: the straight beam from X[0]
    R0 = rotation_matrix(X[0, 3:])
    ep0 = euler_parameters(R0)[0]
    s = np.linspace(0.0, beam.L, n + 1)
    reference = np.concatenate([X[0, :3] + s[:, None] * R0[:, 0], np.tile(ep0, (n + 1, 1))], axis=1)
    ep = euler_parameters(rotation_matrix(X[:, 3:]))
    ep *= np.where(ep @ ep0 < 0, -1.0, 1.0)[:, None]
    start = np.concatenate([X[:, :3], ep], axis=1) - reference
    nodes = [
        mbs.AddNode(NodeRigidBodyEP(referenceCoordinates=list(reference[i]), initialCoordinates=list(start[i])))
        for i in range(n + 1)
    ]
    section = exu.BeamSection()
    # the element carries only the stiffness; the inertia sits in the nodal rigid bodies
    section.stiffnessMatrix = np.diag(beam.stiffness)
    for i in range(n):
        mbs.AddObject(ObjectBeamGeometricallyExact(nodeNumbers=[nodes[i], nodes[i + 1]], length=h, sectionData=section))
    mass, inertia = beam.nodal_inertia(n)
    gravity = np.asarray(beam.gravity)
    for i, node in enumerate(nodes):
        J = inertia[i]
        mbs.AddObject(
            ObjectRigidBody(
                mass=float(mass[i]),
                inertia=[J[0, 0], J[1, 1], J[2, 2], J[1, 2], J[0, 2], J[0, 1]],
                nodeNumber=node,
            )
        )
        if np.any(gravity):
            mbs.AddLoad(
                LoadForceVector(
                    markerNumber=mbs.AddMarker(MarkerNodePosition(nodeNumber=node)), loadVector=list(mass[i] * gravity)
                )
            )
    if axial_law == "hyperelastic":
        add_axial_correction(mbs, nodes, reference.ravel(), h, beam.EA)
    return nodes


def _node_poses(mbs, nodes):
    """Current positions and rotation matrices of rigid nodes."""
    import exudyn as exu

    positions = np.array([mbs.GetNodeOutput(k, exu.OutputVariableType.Position) for k in nodes])
    rotations = np.array(
        [np.reshape(mbs.GetNodeOutput(k, exu.OutputVariableType.RotationMatrix), (3, 3)) for k in nodes]
    )
    return positions, rotations


def hold_node(mbs, node, pose):
    """Clamp a rigid node at a pose: an ``ObjectJointGeneric`` to the ground locking all six motions.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system, not yet assembled.
    node : int
        The ``NodeRigidBodyEP`` to hold.
    pose : array_like, shape (6,)
        Position and rotation vector at which it is held (normally its reference pose).

    Returns
    -------
    int
        The joint's object number.
    """
    import exudyn as exu
    from exudyn.itemInterface import MarkerBodyRigid, MarkerNodeRigid, ObjectGround, ObjectJointGeneric

    pose = np.asarray(pose, float)
    ground = mbs.AddObject(ObjectGround(referencePosition=list(pose[:3])))
    # the ground marker's frame is the held orientation; the node's is its own material frame
    held = exu.HT(rotation=rotation_matrix(pose[3:]), translation=np.zeros(3))
    return mbs.AddObject(
        ObjectJointGeneric(
            markerNumbers=[
                mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localHT=held)),
                mbs.AddMarker(MarkerNodeRigid(nodeNumber=node)),
            ],
        )
    )


def static_equilibrium(beam, X, axial_law="hyperelastic", tip_force=None, tip_moment=None):
    """Static equilibrium of the beam clamped at the pose of its first node in ``X``, by Exudyn.

    Parameters
    ----------
    beam : SpatialBeamData or object with its attributes
        The beam (its gravity and end body load it).
    X : array_like, shape (n + 1, 6)
        Starting guess of the nodal positions and rotation vectors; ``X[0]`` is held.
    axial_law : {"hyperelastic", "linear"}
        See :func:`add_spatial_beam`.
    tip_force, tip_moment : array_like, shape (3,), optional
        Dead loads at ``s = L`` (world frame) [N, N m].

    Returns
    -------
    ndarray, shape (n + 1, 6)
        Nodal positions and rotation vectors (the branch nearest ``X``).

    Raises
    ------
    RuntimeError
        If Exudyn's static solver does not converge.
    """
    import exudyn as exu
    from exudyn.itemInterface import (
        LoadForceVector,
        LoadTorqueVector,
        MarkerNodeRigid,
    )

    X = np.asarray(X, float)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    nodes = add_spatial_beam(mbs, beam, X, axial_law)
    hold_node(mbs, nodes[0], X[0])
    tip = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[-1]))
    if tip_force is not None:
        mbs.AddLoad(LoadForceVector(markerNumber=tip, loadVector=list(np.asarray(tip_force, float))))
    if tip_moment is not None:
        mbs.AddLoad(LoadTorqueVector(markerNumber=tip, loadVector=list(np.asarray(tip_moment, float))))
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.staticSolver.verboseMode = 0
    ss.staticSolver.numberOfLoadSteps = 1
    ss.staticSolver.adaptiveStep = True
    ss.staticSolver.newton.relativeTolerance = 1e-10
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    if mbs.SolveStatic(ss) is False:
        raise RuntimeError("Exudyn's static solver did not find the spatial beam's equilibrium")
    positions, rotations = _node_poses(mbs, nodes)
    return np.concatenate([positions, rotation_vector(rotations, near=X[:, 3:])], axis=1)


def holding_wrench(beam, X):
    """The force and moment at ``s = 0`` that hold the beam at rest in ``X`` against gravity.

    Parameters
    ----------
    beam : SpatialBeamData or object with its attributes
        Masses (with the end body) and gravity.
    X : array_like, shape (n + 1, 6)
        Nodal positions and rotation vectors of the lumped mesh.

    Returns
    -------
    ndarray, shape (6,)
        Force and moment about ``x(0)`` (world frame) that the holder applies [N, N m]; equal to the
        actuation a plan starting at rest in ``X`` must report.
    """
    beam = SpatialBeamData.of(beam)
    X = np.asarray(X, float)
    mass, _ = beam.nodal_inertia(len(X) - 1)
    weights = mass[:, None] * np.asarray(beam.gravity)
    arms = X[:, :3] - X[0, :3]
    return -np.concatenate([weights.sum(axis=0), np.cross(arms, weights).sum(axis=0)])


def resample(X, n):
    """Nodal fields on ``n`` equal elements: positions linear in ``s``, rotations along geodesics.

    Parameters
    ----------
    X : array_like, shape (m + 1, 6)
        Positions and rotation vectors on ``m`` equal elements.
    n : int
        Elements of the new mesh.

    Returns
    -------
    ndarray, shape (n + 1, 6)
    """
    from scipy.spatial.transform import Rotation, Slerp

    X = np.asarray(X, float)
    m = len(X) - 1
    if n == m:
        return X.copy()
    s_old, s_new = np.linspace(0.0, 1.0, m + 1), np.linspace(0.0, 1.0, n + 1)
    positions = np.stack([np.interp(s_new, s_old, X[:, c]) for c in range(3)], axis=1)
    near = np.stack([np.interp(s_new, s_old, X[:, c]) for c in range(3, 6)], axis=1)
    R = Slerp(s_old, Rotation.from_rotvec(X[:, 3:]))(s_new).as_matrix()
    return np.concatenate([positions, rotation_vector(R, near=near)], axis=1)


def _add_rigid_pose_sensors(mbs, node):
    """Position and rotation-matrix sensors (stored internally) of a rigid node."""
    import exudyn as exu
    from exudyn.itemInterface import SensorNode

    return tuple(
        mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True, outputVariableType=what))
        for what in (exu.OutputVariableType.Position, exu.OutputVariableType.RotationMatrix)
    )


def _stored_rigid_pose(mbs, sensors):
    """Times, positions and rotation matrices recorded by :func:`_add_rigid_pose_sensors`."""
    position, rotation = (mbs.GetSensorStoredData(s) for s in sensors)
    return position[:, 0], position[:, 1:4], rotation[:, 1:10].reshape(-1, 3, 3)


def simulate_spatial_beam(
    beam,
    X0,
    t_plan,
    u_plan,
    steps,
    spectral_radius=1.0,
    elements=None,
    *,
    axial_law="hyperelastic",
    equilibrate=True,
):
    """Simulate a spatial beam in Exudyn, driven at ``s = 0`` by a force and a moment given in time.

    Parameters
    ----------
    beam : SpatialBeamData or object with its attributes
        The beam (see :meth:`SpatialBeamData.of`).
    X0 : array_like, shape (m + 1, 6)
        Nodal positions and rotation vectors at ``t_plan[0]``, at rest (in equilibrium under gravity
        with the initial actuation).
    t_plan : array_like, shape (N,)
        Times of the actuation [s]; may start before 0.
    u_plan : array_like, shape (N, 6)
        Force (3) and moment (3) the actuator applies to the beam at ``s = 0``, world frame [N, N m];
        linear between the times.
    steps : int
        Fixed time steps of the integration over ``[t_plan[0], t_plan[-1]]``.
    spectral_radius : float
        Of the generalised-alpha method (1: no numerical damping).
    elements : int, optional
        Elements of the forward mesh (default ``m``); ``X0`` is resampled by :func:`resample`.
    axial_law : {"hyperelastic", "linear"}
        See :func:`add_spatial_beam`.
    equilibrate : bool
        Start from this mesh's own equilibrium held at the pose ``X0[0]`` (:func:`static_equilibrium`)
        instead of ``X0`` itself.

    Returns
    -------
    SpatialBeamRun
        Time, poses of the tip and of the base at every step (``steps + 1`` samples), the start, and
        ``settings``: ``initial_offset_m``/``initial_offset_rad`` (start versus ``X0`` on the forward
        mesh), ``holding_wrench`` (:func:`holding_wrench` of the start) and ``initial_wrench_mismatch``
        (its largest difference from ``u_plan[0]``; a non-zero one sets the beam moving as a whole).

    Raises
    ------
    RuntimeError
        If the integration does not finish or returns non-finite poses.
    """
    import exudyn as exu
    from exudyn.itemInterface import LoadForceVector, LoadTorqueVector, MarkerNodeRigid

    t_wall = time.perf_counter()
    beam = SpatialBeamData.of(beam)
    X0 = np.asarray(X0, float)
    t_plan, u_plan = np.asarray(t_plan, float), np.asarray(u_plan, float)
    if X0.ndim != 2 or X0.shape[1] != 6 or len(X0) < 2:
        raise ValueError(f"X0 must have shape (n + 1, 6) with n >= 1 (got {X0.shape})")
    if u_plan.shape != (len(t_plan), 6):
        raise ValueError(f"u_plan must have shape ({len(t_plan)}, 6) (got {u_plan.shape})")
    n = int(elements or len(X0) - 1)
    X_mesh = resample(X0, n)
    X_start = static_equilibrium(beam, X_mesh, axial_law) if equilibrate else X_mesh
    offset_rotation = np.einsum("eji,ejk->eik", rotation_matrix(X_mesh[:, 3:]), rotation_matrix(X_start[:, 3:]))
    wrench = holding_wrench(beam, X_start)

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    nodes = add_spatial_beam(mbs, beam, X_start, axial_law)
    t0 = float(t_plan[0])  # Exudyn's clock runs from 0 (see integrate)
    columns = [np.ascontiguousarray(u_plan[:, c]) for c in range(6)]

    def force(mbs, t, load):
        return [float(np.interp(t + t0, t_plan, columns[c])) for c in range(3)]

    def moment(mbs, t, load):
        return [float(np.interp(t + t0, t_plan, columns[c])) for c in range(3, 6)]

    base = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[0]))
    mbs.AddLoad(LoadForceVector(markerNumber=base, loadVector=[0, 0, 0], loadVectorUserFunction=force))
    mbs.AddLoad(LoadTorqueVector(markerNumber=base, loadVector=[0, 0, 0], loadVectorUserFunction=moment))
    sensors = {"tip": _add_rigid_pose_sensors(mbs, nodes[-1]), "base": _add_rigid_pose_sensors(mbs, nodes[0])}
    mbs.Assemble()
    integrate(mbs, t_plan[-1] - t0, steps, spectral_radius)

    t, tip_x, tip_R = _stored_rigid_pose(mbs, sensors["tip"])
    _, base_x, base_R = _stored_rigid_pose(mbs, sensors["base"])
    if not (np.all(np.isfinite(tip_x)) and np.all(np.isfinite(tip_R))):
        raise RuntimeError("the Exudyn forward simulation returned non-finite poses")
    return SpatialBeamRun(
        t=t + t0,
        tip_position=tip_x,
        tip_rotation=tip_R,
        base_position=base_x,
        base_rotation=base_R,
        X_start=X_start,
        settings={
            "model": "Exudyn ObjectBeamGeometricallyExact (stiffness) + nodal ObjectRigidBody (lumped inertia)",
            "elements": n,
            "steps": int(steps),
            "time_step_s": (t_plan[-1] - t0) / steps,
            "integrator": "generalized-alpha",
            "spectral_radius": float(spectral_radius),
            "axial_law": axial_law,
            "equilibrated": bool(equilibrate),
            "initial_offset_m": float(np.max(np.linalg.norm(X_start[:, :3] - X_mesh[:, :3], axis=1))),
            "initial_offset_rad": float(np.max(np.linalg.norm(rotation_vector(offset_rotation), axis=1))),
            "holding_wrench": wrench,
            "initial_wrench_mismatch": float(np.max(np.abs(wrench - u_plan[0]))),
            "runtime_s": time.perf_counter() - t_wall,
        },
    )


def verify_beam3d(result, options=None):
    """Simulate the spatial beam of a plan forward in Exudyn, driven by the plan's force and moment.

    Parameters
    ----------
    result : ffcontrol.planner.ContinuumPlan
        A spatial beam's plan; its problem's model is simulated.
    options : ffcontrol.verify.options.VerifyOptions, optional
        Forward mesh (default twice the plan's elements), steps (default four per time element) and the
        integrator's spectral radius.

    Returns
    -------
    ffcontrol.verify.Verification
        ``prescribed``/``simulated`` are the tip's position [m]. ``error`` is the pose's error as a length,
        ``|dx| + L |dtheta|``: no point of the tip's frame within a beam length ``L`` of the tip is further
        off; ``distance`` is the tip's path plus ``L`` times the angle its frame turns through.
        ``extra["orientation_error"]`` is the angle [rad] from the prescribed to the simulated orientation,
        ``settings`` holds the largest position and orientation errors apart.

    Notes
    -----
    The forward model starts from its own mesh's equilibrium, held at the plan's pose of ``s = 0``; the
    tracking error contains the plan's error, the forward model's discretisation error and the difference
    of the two meshes' equilibria (``initial_offset``), all of which vanish as both meshes are refined.
    """
    from ffcontrol.verify.beam import planar_path_length
    from ffcontrol.verify.options import VerifyOptions
    from ffcontrol.verify.result import Verification

    options = options or VerifyOptions()
    problem = result.problem
    model = problem.model
    t_wall = time.perf_counter()
    n = options.elements_or(2 * problem.elements)
    steps = options.steps_or(4 * problem.time_elements)
    run = simulate_spatial_beam(model, result.x[0], result.t, result.u, steps, options.spectral_radius, elements=n)
    runtime = time.perf_counter() - t_wall
    target = result.trajectory.position(run.t)
    position_error = np.linalg.norm(run.tip_position - target[:, :3], axis=1)
    wanted = rotation_matrix(target[:, 3:])
    angle = np.linalg.norm(rotation_vector(np.einsum("nji,njk->nik", wanted, run.tip_rotation)), axis=1)
    # a pose is tracked as well as the points of the tip's frame within a beam length of the tip are:
    # none of them is further off than |dx| + L |dtheta|, and none travels further than the tip's path
    # plus L times the angle the frame turns through
    L = float(model.length)
    t_plan = result.t
    dense = result.trajectory.position(np.linspace(t_plan[0], t_plan[-1], 4001))
    R = rotation_matrix(dense[:, 3:])
    turned = np.linalg.norm(rotation_vector(np.einsum("nji,njk->nik", R[:-1], R[1:])), axis=1).sum()
    return Verification(
        t=run.t,
        prescribed=target[:, :3],
        simulated=run.tip_position,
        error=position_error + L * angle,
        distance=planar_path_length(result.trajectory, t_plan[0], t_plan[-1], position=(0, 1, 2)) + L * turned,
        runtime_s=runtime,
        size=float(model.length),
        settings={
            **{k: v for k, v in run.settings.items() if k not in ("holding_wrench", "runtime_s")},
            "initial_offset": float(position_error[0]),
            "max_position_error_m": float(position_error.max()),
            "max_orientation_error_rad": float(angle.max()),
            "rms_orientation_error_rad": float(np.sqrt(np.mean(angle**2))),
        },
        extra={"orientation_error": angle, "base_simulated": run.base_position},
    )
