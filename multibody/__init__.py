"""Rigid bodies in flexible multibody systems.

``multibody.cosserat``: a rigid body as a constrained Cosserat point (thesis Sec. 5.1) with the
allocation of rope forces at four attachment points.  Pinocchio chains (the rotational arm) come later.
"""

from multibody.cosserat import RigidBody, DegenerateAttachmentError, stress_matrix

__all__ = ["RigidBody", "DegenerateAttachmentError", "stress_matrix"]
