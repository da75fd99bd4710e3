"""Exudyn forward model of the rotational arm: two rigid links, revolute joints and a flexible beam.

The arm of thesis Sec. 5.2 (Fig. 5.7) rebuilt independently of the planner:

* links 1 (A -> B) and 2 (B -> C) are ``ObjectRigidBody2D`` s on
  ``NodeRigidBody2D`` nodes at their centres of mass, with the chain's
  masses and inertias about those centres;
* ``ObjectJointRevolute2D`` s join the ground and link 1 at A, link 1 and
  link 2 at B, and link 2 and the beam's first node at C;
* the beam is the one of :func:`ffcontrol.verify.beam.add_beam`
  (``verify.elements`` geometrically exact elements with the axial law of
  (2.57), the tool ``beam.end.*`` at P sharing its last node); the hub
  (``arm.hub.*``) is an ``ObjectRigidBody2D`` sharing its first node, so
  it turns with the clamp, as in the plan's torque balance about C;
* gravity acts on links, hub, beam and tool;
* the motor torques ``(m_A, m_B, m_C)`` of the plan, interpolated linearly
  between its time nodes, act as action/reaction pairs: each on the distal
  body of its joint and its negative on the proximal one (ground, link 1,
  link 2), the convention of :mod:`ffcontrol.arm`.

Nothing else holds or steers the arm, so the tool follows its prescribed
pose (5.13) only if all three torques are right together.

The check is open loop, and an arm can be open-loop unstable: links and a
beam held *above* their joints against gravity are inverted pendulums under
the planned torques.  The thesis's upward motion (5.13) in a vertical plane
is such a case: a rigid-body linearisation gives growth rates of 3.7 1/s at
the start pose and 5.0 1/s at the end pose, so any difference between plan
and forward model grows like ``exp(lambda t)``, some e^26 over the example's
window.  The plan is not wrong there, but an open-loop simulation cannot
confirm it; ``examples/ex5_arm.toml`` therefore lowers the tool in the
vertical plane and ``examples/ex5_arm_horizontal.toml`` runs (5.13) in a
horizontal plane, where the tracking error falls with the order of the
discretisations.  When the tool has strayed by :data:`DIVERGENCE` times the
beam's length from its path, the simulation stops (``stopped_at_s``) rather
than following a tumbling arm with ever smaller steps; the errors are then
those up to that time.

The system starts at rest at ``t_start``: the links at the plan's joint
angles ``q(t_start)``, the beam in *its own* static equilibrium on the
verifier's mesh, clamped at the plan's clamp pose ``x(0, t_start)`` (the
plan's nodal values are not an equilibrium of another mesh).
"""

from __future__ import annotations

import time

import numpy as np

from ffcontrol.verify.beam import add_beam, add_pose_sensors, planar_path_length, stored_pose, torque_load
from ffcontrol.verify.integrate import integrate
from flexible.semidiscrete import static_equilibrium

#: tool deviation, as a fraction of the beam's length, at which the simulation is stopped as diverged
DIVERGENCE = 0.25


def _add_link(mbs, link, proximal, angle, gravity):
    """An ``ObjectRigidBody2D`` link whose proximal joint is at ``proximal``; returns body and node."""
    from exudyn.itemInterface import LoadMassProportional, MarkerBodyMass, NodeRigidBody2D, ObjectRigidBody2D

    com = np.asarray(proximal, float) + link.com * np.array([np.cos(angle), np.sin(angle)])
    node = mbs.AddNode(
        NodeRigidBody2D(
            referenceCoordinates=[float(com[0]), float(com[1]), float(angle)], initialCoordinates=[0.0, 0.0, 0.0]
        )
    )
    body = mbs.AddObject(ObjectRigidBody2D(mass=link.mass, inertia=link.inertia, nodeNumber=node))
    if np.any(gravity):
        mbs.AddLoad(
            LoadMassProportional(
                markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=body)),
                loadVector=[float(gravity[0]), float(gravity[1]), 0.0],
            )
        )
    return body, node


def verify_arm(result, options=None, axial_law="hyperelastic"):
    """Simulate a planned arm forward in Exudyn, driven by the plan's three motor torques.

    Parameters
    ----------
    result : ffcontrol.arm.ArmPlan
        A plan of ``kind == "arm"``; its problem's chain, hub and beam are simulated.
    options : ffcontrol.verify.options.VerifyOptions, optional
        Beam elements (default twice the plan's), time steps (default four per time element) and
        the integrator's spectral radius.
    axial_law : {"hyperelastic", "linear"}
        The beam's axial law, as in :func:`ffcontrol.verify.beam.verify_beam`.

    Returns
    -------
    ffcontrol.verify.Verification
        ``prescribed``/``simulated``/``error`` are the position of the tool
        P [m].  ``settings`` adds the tool's angle error
        (``max_theta_error_rad``, ``rms_theta_error_rad``), the largest
        deviation of each relative joint angle from the plan's
        (``max_joint_angle_error_rad``, keyed ``q1``, ``q2``, ``q3``) and
        of joint C from its planned path (``clamp_deviation_max`` [m]);
        ``extra`` holds the time series (``theta_*``, ``q_simulated``,
        ``q_plan``, ``q_error``, ``joints_simulated`` of A, B, C).
        ``stopped_at_s`` is the time at which the tool left its path by
        more than ``divergence_limit_m`` and the simulation was stopped, or
        ``None``; the time series end there.

    Raises
    ------
    ValueError
        If ``result`` is not an arm plan.
    RuntimeError
        If the simulation does not finish or returns non-finite values.

    Notes
    -----
    The errors compare with the exact tool trajectory, so they contain the
    plan's error (beam mesh, time grid, and the central differences that
    give the links' accelerations), the verifier's own discretisation
    error and the difference between the two beam meshes' equilibria at
    ``t_start`` (``initial_offset``); all of them vanish as both are
    refined.  The relative angles are ``q1 = Theta_1``,
    ``q2 = Theta_2 - Theta_1`` and ``q3 = theta(0, t) - Theta_2`` with the
    absolute angles ``Theta_1, Theta_2`` of (5.15) and the clamp angle.
    """
    import exudyn as exu
    from exudyn.itemInterface import (
        LoadMassProportional,
        LoadTorqueVector,
        MarkerBodyMass,
        MarkerBodyPosition,
        MarkerBodyRigid,
        MarkerNodePosition,
        MarkerNodeRigid,
        ObjectGround,
        ObjectJointRevolute2D,
        ObjectRigidBody2D,
    )

    from ffcontrol.verify.options import VerifyOptions
    from ffcontrol.verify.result import Verification

    if result.kind != "arm":
        raise ValueError(f"verify_arm needs an arm plan (got kind {result.kind!r})")
    t_wall = time.perf_counter()
    options = options or VerifyOptions()
    problem = result.problem
    n = options.elements_or(2 * problem.beam_elements)
    n_steps = options.steps_or(4 * problem.time_elements)
    t_plan, u_plan = np.asarray(result.t, float), np.asarray(result.u, float)
    t0 = float(t_plan[0])  # Exudyn's clock runs from 0 (see integrate)
    chain = problem.chain
    gravity = chain.gravity
    clamp0 = np.asarray(result.beam.x[0, 0], float)
    model = result.beam.problem.model
    X0, _, _ = static_equilibrium(model, n, anchor=clamp0, t=t0, held=[0, 1, 2])
    q0 = np.asarray(result.q[0], float)
    theta0 = np.cumsum(q0)
    joints0 = chain.joints(q0[:2])

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    links, link_nodes = [], []
    for i, link in enumerate(chain.links):
        body, node = _add_link(mbs, link, joints0[i], theta0[i], gravity)
        links.append(body)
        link_nodes.append(node)
    nodes = add_beam(mbs, model, X0, axial_law)
    J_hub, m_hub = float(problem.hub_inertia), float(problem.hub_mass)
    if m_hub > 0 or J_hub > 0:
        # its reference point is the clamp node, so the inertia is about C as in the problem
        hub = mbs.AddObject(ObjectRigidBody2D(mass=m_hub, inertia=J_hub, nodeNumber=nodes[0]))
        if m_hub > 0 and np.any(gravity):
            mbs.AddLoad(
                LoadMassProportional(
                    markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=hub)),
                    loadVector=[float(gravity[0]), float(gravity[1]), 0.0],
                )
            )

    ground = mbs.AddObject(ObjectGround())

    def at(body, link, where):
        # the link's node is its centre of mass, on its axis at `com` from the proximal joint
        local = {"proximal": -link.com, "distal": link.length - link.com}[where]
        return mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[local, 0.0, 0.0]))

    l1, l2 = chain.links
    base = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[*map(float, chain.base), 0.0]))
    clamp = mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[0]))
    for pair in (
        (base, at(links[0], l1, "proximal")),
        (at(links[0], l1, "distal"), at(links[1], l2, "proximal")),
        (at(links[1], l2, "distal"), clamp),
    ):
        mbs.AddObject(ObjectJointRevolute2D(markerNumbers=list(pair)))

    # (body marker, torque column, sign): each motor turns its distal body, its reaction the proximal one;
    # the ground takes -m_A and needs no load
    rigid = [mbs.AddMarker(MarkerBodyRigid(bodyNumber=b)) for b in links]
    rigid.append(mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[0])))
    t_table = t_plan - t0
    for marker, column, sign in (
        (rigid[0], 0, 1.0),
        (rigid[1], 1, 1.0),
        (rigid[0], 1, -1.0),
        (rigid[2], 2, 1.0),
        (rigid[1], 2, -1.0),
    ):
        mbs.AddLoad(
            LoadTorqueVector(
                markerNumber=marker,
                loadVector=[0, 0, 0],
                loadVectorUserFunction=torque_load(t_table, sign * u_plan[:, column]),
            )
        )

    sensors = {
        "tool": add_pose_sensors(mbs, nodes[-1]),
        "clamp": add_pose_sensors(mbs, nodes[0]),
        "link1": add_pose_sensors(mbs, link_nodes[0]),
        "link2": add_pose_sensors(mbs, link_nodes[1]),
    }
    limit = DIVERGENCE * model.length
    path = result.trajectory.position(t_plan)[:, :2]
    stopped = []

    def watch(mbs, t):
        # past the limit the open-loop arm has left the path for good, and Exudyn would cut its step
        # ever smaller through the tumbling that follows instead of finishing
        p = mbs.GetNodeOutput(nodes[-1], exu.OutputVariableType.Position)[:2]
        if np.hypot(p[0] - np.interp(t, t_table, path[:, 0]), p[1] - np.interp(t, t_table, path[:, 1])) > limit:
            stopped.append(t + t0)
            return False
        return True

    mbs.SetPreStepUserFunction(watch)
    mbs.Assemble()

    integrate(mbs, t_plan[-1] - t0, n_steps, options.spectral_radius)
    runtime = time.perf_counter() - t_wall

    t, tool = stored_pose(mbs, sensors["tool"])
    t = t + t0
    clamp_pose, link1, link2 = (stored_pose(mbs, sensors[k])[1] for k in ("clamp", "link1", "link2"))
    if not all(np.all(np.isfinite(p)) for p in (tool, clamp_pose, link1, link2)):
        raise RuntimeError("the Exudyn forward simulation returned non-finite poses")
    target = result.trajectory.position(t)
    error = np.linalg.norm(tool[:, :2] - target[:, :2], axis=1)
    theta_error = tool[:, 2] - target[:, 2]
    q_sim = np.column_stack([link1[:, 2], link2[:, 2] - link1[:, 2], clamp_pose[:, 2] - link2[:, 2]])
    q_plan = np.stack([np.interp(t, t_plan, result.q[:, c]) for c in range(3)], axis=1)
    q_error = q_sim - q_plan
    B = link1[:, :2] + (l1.length - l1.com) * np.column_stack([np.cos(link1[:, 2]), np.sin(link1[:, 2])])
    joints_sim = np.stack([np.broadcast_to(chain.base, B.shape), B, clamp_pose[:, :2]], axis=1)
    C_plan = np.stack([np.interp(t, t_plan, result.joints[:, 2, c]) for c in range(2)], axis=1)
    return Verification(
        t=t,
        prescribed=target[:, :2],
        simulated=tool[:, :2],
        error=error,
        distance=planar_path_length(result.trajectory, t_plan[0], t_plan[-1]),
        runtime_s=runtime,
        size=float(l1.length + l2.length + model.length),
        settings={
            "model": "Exudyn ObjectRigidBody2D links, ObjectJointRevolute2D joints, "
            "ObjectBeamGeometricallyExact2D beam",
            "elements": n,
            "steps": n_steps,
            "time_step_s": (t_plan[-1] - t_plan[0]) / n_steps,
            "integrator": "generalized-alpha",
            "spectral_radius": float(options.spectral_radius),
            "initial_offset": float(error[0]),
            "stopped_at_s": stopped[0] if stopped else None,
            "divergence_limit_m": limit,
            "initial_joint_gap_m": float(np.linalg.norm(joints0[2] - clamp0[:2])),
            "max_theta_error_rad": float(np.max(np.abs(theta_error))),
            "rms_theta_error_rad": float(np.sqrt(np.mean(theta_error**2))),
            "max_joint_angle_error_rad": {f"q{c + 1}": float(np.max(np.abs(q_error[:, c]))) for c in range(3)},
            "clamp_deviation_max": float(np.max(np.linalg.norm(clamp_pose[:, :2] - C_plan, axis=1))),
            "axial_law": axial_law,
            "torques": "m_A, m_B, m_C on link 1, link 2, hub; reactions on ground, link 1, link 2",
        },
        extra={
            "theta_prescribed": target[:, 2],
            "theta_simulated": tool[:, 2],
            "theta_error": theta_error,
            "q_simulated": q_sim,
            "q_plan": q_plan,
            "q_error": q_error,
            "joints_simulated": joints_sim,
        },
    )
