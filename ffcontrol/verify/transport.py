"""Exudyn forward model of the cooperative transport: a rigid body carried by four rope chains.

Each rope is the chain of point masses of :mod:`ffcontrol.verify.rope`
(``verify.elements`` segments, lumped masses ``rhoA h``, half at the ends,
the plan's tension law), the body is an Exudyn rigid body (Euler
parameters) with the plan's mass and inertia tensor about its centre of
mass, and the last mass of every chain is held at its attachment point by
an ``ObjectJointSpherical``.  Gravity acts on the body and on every mass;
the top of every chain is driven by the force its rope plan reports,
interpolated linearly between the plan's time nodes.  Nothing else holds
the system: the contact forces between ropes and body are whatever the
simulation makes of them, so the body follows its prescribed pose only if
the four actuations are right together.

The whole system starts at rest at ``t_start``, as the plan does.  Each
chain starts in *its own* static equilibrium under the end force the body
exerts on it then (the reaction of the planned contact force), moved so
that its last mass sits on its attachment point; the body is then in
equilibrium as well, because the planned contact forces balance its weight
and carry no torque at rest.  Integration is generalised-alpha with
spectral radius 1, i.e. without numerical damping.
"""

from __future__ import annotations

import time

import numpy as np

from ffcontrol.verify.integrate import integrate
from ffcontrol.verify.rope import add_chain, lumped_masses
from flexible.semidiscrete import static_equilibrium


def rotation_angle(R, R_ref):
    """Angle of the rotation that takes ``R_ref`` to ``R``, for stacks of rotation matrices.

    Parameters
    ----------
    R, R_ref : ndarray, shape (N, 3, 3)

    Returns
    -------
    ndarray, shape (N,)
        ``arccos((tr(R^T R_ref) - 1) / 2)`` in [0, pi] [rad].

    Notes
    -----
    It is evaluated as ``2 arcsin(|R - R_ref|_F / sqrt(8))``, the same angle
    for rotation matrices: the arccos form loses half the digits near zero
    (an angle of 1e-8 rad changes its argument by 5e-17), and small angles
    are what a verification measures.
    """
    diff = np.linalg.norm(np.asarray(R) - np.asarray(R_ref), axis=(1, 2))
    return 2 * np.arcsin(np.clip(diff / np.sqrt(8), 0.0, 1.0))


def _interpolated(t_table, values):
    """A ``loadVectorUserFunction``: ``values`` (N, 3) interpolated linearly in time."""
    t_table, values = np.asarray(t_table, float), np.asarray(values, float)

    def load(mbs, t, load_vector):
        return [float(np.interp(t, t_table, values[:, c])) for c in range(3)]

    return load


def _directors(pose):
    """Rotation matrices of poses ``(x, d1, d2, d3)``: the directors are their columns."""
    return np.asarray(pose)[:, 3:12].reshape(-1, 3, 3).transpose(0, 2, 1)


def verify_transport(result, options=None):
    """Simulate a planned transport forward in Exudyn, driven by the four ropes' actuation.

    Parameters
    ----------
    result : ffcontrol.cascade.TransportPlan
        The plan; its ``problem`` gives the ropes' data and gravity.
    options : ffcontrol.verify.options.VerifyOptions, optional
        Segments per rope (default twice the plan's rope elements), time steps (default four per
        time element of the plan) and the integrator's spectral radius.

    Returns
    -------
    ffcontrol.verify.Verification
        The tracked point is the body's centre of mass; ``extra`` holds the
        orientation error ``orientation_error`` [rad], the simulated and
        prescribed rotation matrices and the simulated and planned rope tops.

    Raises
    ------
    RuntimeError
        If the simulation does not finish or returns non-finite values.

    Notes
    -----
    The errors compare with the exact pose trajectory, so they contain the
    plan's error (rope meshes and time grid), the verifier's own
    discretisation error and the small difference between the two meshes'
    equilibria at ``t_start``; all of them vanish as both are refined.
    The system has no stiffness against a rigid drift (the tops are driven
    by forces, not held), so an error in the actuation shows as a drift of
    the body that grows in time.
    """
    import exudyn as exu
    from exudyn.itemInterface import LoadForceVector, MarkerBodyPosition, ObjectJointSpherical, SensorBody, SensorNode
    from exudyn.utilities import RigidBodyInertia

    from ffcontrol.verify.options import VerifyOptions
    from flexible.models.base import EndCondition

    t_wall = time.perf_counter()
    options = VerifyOptions() if options is None else options
    problem = result.problem
    rope_data = problem.rope
    n = options.elements_or(2 * rope_data.elements)
    n_steps = options.steps_or(4 * problem.time_elements)
    t_plan, body = result.t, result.body
    # Exudyn refuses negative start times, and a transport's window opens early to pre-actuate the
    # ropes (Ex. 5.3: at -1 s), so Exudyn's clock runs from 0 at t_start
    t_start = float(t_plan[0])
    gravity = np.asarray(problem.gravity, float)
    x0, R0 = result.pose[0, :3], _directors(result.pose[:1])[0]
    attached0 = x0 + body.attachments @ R0.T
    h, mass = lumped_masses(rope_data.rhoA, rope_data.L, n)

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    rigid = mbs.CreateRigidBody(
        referencePosition=list(x0),
        referenceRotationMatrix=R0,
        inertia=RigidBodyInertia(body.mass, np.asarray(body.inertia, float), inertiaTensorAtCOM=True),
        gravity=list(gravity),
    )
    tension, tops = None, []
    for k, rope in enumerate(result.ropes):
        # the body pulls the rope's end with the reaction of the planned contact force
        eta = -np.asarray(result.contact[0, k], float)
        end = EndCondition("force", force=lambda times, eta=eta: np.tile(eta, (len(times), 1)))
        model = rope_data.model(gravity, end)
        X0, _, _ = static_equilibrium(model, n, direction=rope.x[0, -1] - rope.x[0, 0], t=t_start)
        # gravity and the end force do not depend on position, so a translate is an equilibrium too
        X0 = X0 + (attached0[k] - X0[-1])
        nodes, markers, tension = add_chain(mbs, X0, mass, h, model.constitutive_law, gravity, tension)
        at_body = mbs.AddMarker(MarkerBodyPosition(bodyNumber=rigid, localPosition=list(body.attachments[k])))
        mbs.AddObject(ObjectJointSpherical(markerNumbers=[at_body, markers[-1]]))
        mbs.AddLoad(
            LoadForceVector(
                markerNumber=markers[0],
                loadVector=[0, 0, 0],
                loadVectorUserFunction=_interpolated(t_plan - t_start, rope.u),
            )
        )
        tops.append(
            mbs.AddSensor(
                SensorNode(nodeNumber=nodes[0], storeInternal=True, outputVariableType=exu.OutputVariableType.Position)
            )
        )
    s_pos = mbs.AddSensor(
        SensorBody(bodyNumber=rigid, storeInternal=True, outputVariableType=exu.OutputVariableType.Position)
    )
    s_rot = mbs.AddSensor(
        SensorBody(bodyNumber=rigid, storeInternal=True, outputVariableType=exu.OutputVariableType.RotationMatrix)
    )
    mbs.Assemble()

    integrate(mbs, t_plan[-1] - t_start, n_steps, options.spectral_radius)
    runtime = time.perf_counter() - t_wall
    pos = mbs.GetSensorStoredData(s_pos)
    t = pos[:, 0] + t_start
    simulated = pos[:, 1:4]
    # Exudyn stores the rotation matrix row by row
    R = mbs.GetSensorStoredData(s_rot)[:, 1:10].reshape(-1, 3, 3)
    top = np.stack([mbs.GetSensorStoredData(s)[:, 1:4] for s in tops], axis=1)
    del tension
    if not (np.all(np.isfinite(simulated)) and np.all(np.isfinite(R))):
        raise RuntimeError("the Exudyn forward simulation returned a non-finite pose")
    pose = result.trajectory.position(t)
    prescribed, R_prescribed = pose[:, :3], _directors(pose)
    error = np.linalg.norm(simulated - prescribed, axis=1)
    angle = rotation_angle(R, R_prescribed)
    top_plan = np.stack(
        [np.stack([np.interp(t, t_plan, r.x[:, 0, c]) for c in range(3)], axis=1) for r in result.ropes], axis=1
    )
    # the path length of the centre only: the directors' rates are no distance
    t_fine = np.linspace(t_plan[0], t_plan[-1], 4001)
    distance = float(np.trapezoid(np.linalg.norm(result.trajectory.velocity(t_fine)[:, :3], axis=1), t_fine))
    from ffcontrol.verify.result import Verification

    return Verification(
        t=t,
        prescribed=prescribed,
        simulated=simulated,
        error=error,
        distance=distance,
        runtime_s=runtime,
        size=float(rope_data.L),
        settings={
            "model": "Exudyn rigid body on four point-mass rope chains",
            "elements": n,
            "ropes": len(tops),
            "steps": n_steps,
            "time_step_s": (t_plan[-1] - t_plan[0]) / n_steps,
            "integrator": "generalized-alpha",
            "spectral_radius": float(options.spectral_radius),
            "joint": "ObjectJointSpherical at each attachment point",
            "rotation_parameters": "Euler parameters",
            "max_orientation_error_rad": float(np.max(angle)),
            "rms_orientation_error_rad": float(np.sqrt(np.mean(angle**2))),
            "initial_offset": float(error[0]),
            "initial_orientation_offset_rad": float(angle[0]),
            "top_deviation_max": float(np.max(np.linalg.norm(top - top_plan, axis=2))),
        },
        extra={
            "orientation_error": angle,
            "rotation_simulated": R,
            "rotation_prescribed": R_prescribed,
            "top_simulated": top,
            "top_plan": top_plan,
        },
    )
