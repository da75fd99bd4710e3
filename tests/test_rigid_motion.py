"""The rest-to-rest motion of a frame: its rotation-vector form describes the same orientations as its
directors, reduces to the planar arc of a beam's end, has exact rates, and is refused near a full turn."""

import casadi as ca
import numpy as np
import pytest

from ffcontrol import trajectories as tr
from ffcontrol.rigid_motion import frame_motion, quaternion, rotation


def _matrix(psi):
    """exp(psi x) by Rodrigues' formula, independently of the module under test."""
    angle = np.linalg.norm(psi)
    if angle == 0:
        return np.eye(3)
    k = psi / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


@pytest.mark.parametrize("seed", range(4))
def test_the_rotation_vector_describes_the_directors_orientation(seed):
    rng = np.random.default_rng(seed)
    R0 = np.eye(3) if seed == 0 else np.array(ca.DM(rotation(rng.standard_normal(3), rng.uniform(0, 3))))
    args = dict(axis=rng.standard_normal(3), angle=rng.uniform(-3, 3), orientation=R0, t0=1.0, tf=3.0)
    center = None if seed % 2 else rng.standard_normal(3)
    directors = frame_motion([1.0, 2.0, 3.0], [0.5, 0.0, 1.0], center=center, **args)
    vector = frame_motion([1.0, 2.0, 3.0], [0.5, 0.0, 1.0], center=center, form="rotation_vector", **args)
    t = np.linspace(0.0, 4.0, 41)
    P, D = vector.position(t), directors.position(t)
    np.testing.assert_allclose(P[:, :3], D[:, :3], atol=1e-14)
    for k in range(len(t)):
        np.testing.assert_allclose(_matrix(P[k, 3:]), D[k, 3:].reshape(3, 3).T, atol=1e-14)
    # rates by AD agree with central differences, and vanish at rest
    h = 1e-5
    fd = (vector.position(t[5:36] + h) - vector.position(t[5:36] - h)) / (2 * h)
    np.testing.assert_allclose(vector.velocity(t[5:36]), fd, atol=1e-8)
    assert np.abs(vector.velocity(t[[0, -1]])).max() == 0.0


def test_a_turn_about_z_through_a_centre_is_the_planar_arc_of_a_beams_end():
    t = np.linspace(0.0, 6.0, 61)
    spatial = frame_motion(
        [1.0, 0.0, 0.0], axis=[0, 0, 1], angle=np.pi / 2, center=[0, 0, 0], t0=2.0, tf=4.0, form="rotation_vector"
    )
    planar = tr.arc([1.0, 0.0, 0.0], [0.0, 0.0], np.pi / 2, profile="composite_step", t0=2.0, tf=4.0)
    for a, b in ((spatial.position, planar.position), (spatial.acceleration, planar.acceleration)):
        np.testing.assert_allclose(a(t)[:, [0, 1, 5]], b(t), atol=1e-14)
        assert np.abs(a(t)[:, 2:5]).max() == 0.0


def test_the_pose_of_a_body_is_the_frame_motion():
    args = dict(axis=[0.3, -1.0, 0.2], angle=1.2, profile="composite_step", t0=1.0, tf=2.0)
    pose = tr.pose([0.0, 1.0, 2.0], [1.0, 0.0, 0.5], translation_profile="double_composite_step", **args)
    frame = frame_motion([0.0, 1.0, 2.0], [1.0, 0.0, 0.5], translation_profile="double_composite_step", **args)
    t = np.linspace(0.0, 3.0, 31)
    assert np.array_equal(pose.acceleration(t), frame.acceleration(t)) and pose.name == "pose/composite_step"


def test_quaternions_of_half_turns_and_a_turn_near_a_full_one_is_refused():
    for axis in np.eye(3):
        R = np.array(ca.DM(rotation(axis, np.pi)))
        q = quaternion(R)
        assert abs(q[0]) < 1e-15 and np.allclose(np.abs(q[1:]), axis)
    with pytest.raises(ValueError, match="^angle: the orientation turns 355 deg"):
        frame_motion([0.0, 0.0, 0.0], angle=6.2, form="rotation_vector")
    frame_motion([0.0, 0.0, 0.0], angle=6.2)  # the directors have no such limit
