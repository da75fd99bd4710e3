"""Rigid bodies in flexible multibody systems.

``multibody.cosserat``: a rigid body as a constrained Cosserat point (thesis Sec. 5.1) with the
allocation of rope forces at four attachment points.  ``multibody.chain``: planar serial chains of
rigid links in Pinocchio (kinematics, inverse dynamics with a tip wrench; the rotational arm of
Sec. 5.2).  ``multibody.inverse_kinematics``: the least-squares inverse kinematics (5.15) in CasADi.
``multibody.crane``: the overhead crane of Ex. 3.11/3.17 (flat inverse, realisation class, forward check).
``multibody.carriage``: the oscillator on a carriage of Ex. 3.15 (its linear model).
Pinocchio is imported only when a chain is built.
"""

from multibody.cosserat import RigidBody, DegenerateAttachmentError, stress_matrix

__all__ = ["RigidBody", "DegenerateAttachmentError", "stress_matrix"]
