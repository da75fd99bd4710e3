"""Forward verification: every plan is proved by an independent simulation in Exudyn.

A verifier builds its own discretisation of the same physics, drives it with
the *reported* actuation interpolated in time, integrates it without
numerical damping and compares the simulated motion of the prescribed point
with the prescription.  Each subsystem kind has its module (``rope``, ``beam``,
``transport``, ``arm``) returning a :class:`Verification`.
Exudyn is imported only inside the verifiers.  The membrane has no fitting
Exudyn element; ``membrane`` drives an independent semi-discrete model
(:mod:`flexible.membrane_forward`) instead, and the crane and the carriage
of Ch. 3 are integrated in other coordinates (:func:`ffcontrol.discrete.verify_discrete`).
"""

from ffcontrol.verify.arm import verify_arm
from ffcontrol.verify.beam import verify_beam
from ffcontrol.verify.result import Verification
from ffcontrol.verify.rope import verify_rope
from ffcontrol.verify.transport import verify_transport


def verify(result, scene, elements=None, steps=None):
    """Verify a plan by forward simulation; dispatches on the plan's kind.

    Parameters
    ----------
    result : ffcontrol.planner.Plan, ffcontrol.cascade.TransportPlan, ffcontrol.arm.ArmPlan or
        ffcontrol.membrane.MembranePlan or ffcontrol.discrete.DiscretePlan
    scene : ffcontrol.scene.Scene
        Supplies the verification settings (``verify.*``).
    elements, steps : int, optional
        Override ``verify.elements`` and ``verify.steps``.

    Returns
    -------
    Verification
    """
    if result.kind == "beam":
        return verify_beam(result, scene, elements=elements, steps=steps)
    if result.kind == "transport":
        return verify_transport(result, scene, elements=elements, steps=steps)
    if result.kind == "arm":
        return verify_arm(result, scene, elements=elements, steps=steps)
    if result.kind == "membrane":
        from ffcontrol.verify.membrane import verify_membrane
        return verify_membrane(result, scene, steps=steps)
    if result.kind in ("crane", "carriage"):
        from ffcontrol.discrete import verify_discrete
        return verify_discrete(result, scene, steps=steps)
    return verify_rope(result, scene, elements=elements, steps=steps)


__all__ = ["Verification", "verify", "verify_arm", "verify_beam", "verify_rope", "verify_transport"]
