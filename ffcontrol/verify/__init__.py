"""Forward verification: every plan is proved by an independent simulation in Exudyn.

A verifier builds its own discretisation of the same physics, drives it with
the *reported* actuation interpolated in time, integrates it without
numerical damping and compares the simulated motion of the prescribed point
with the prescription.  Each subsystem kind has its module (``rope`` now;
beams, bodies and arms later) returning a :class:`Verification`.
Exudyn is imported only inside the verifiers.
"""

from ffcontrol.verify.result import Verification
from ffcontrol.verify.rope import verify_rope


def verify(result, scene):
    """Verify a plan by forward simulation; dispatches on the plan's kind.

    Parameters
    ----------
    result : ffcontrol.planner.Plan
    scene : ffcontrol.scene.Scene
        Supplies the verification settings (``verify.*``).

    Returns
    -------
    Verification
    """
    return verify_rope(result, scene)


__all__ = ["Verification", "verify", "verify_rope"]
