"""The oscillator on a carriage of Ex. 3.15: a discrete underactuated system, linear in ``q = (x_1, s)``.

A carriage (mass ``m1``, position ``x_1``) runs on a horizontal rail; on it
a spring (stiffness ``k``, stretch ``s``), inclined by ``phi`` against the
rail, carries a second mass ``m2``.  A horizontal force on the carriage is
the actuation; the servo constraint prescribes the horizontal position
``x_2 = x_1 + s cos(phi)`` of the mass on the spring.  There is no gravity.
The thesis takes all parameters equal to 1.

The model is (3.55)-(3.57) in the form ``M q'' + K q = B^T f``,
``H q = gamma`` that :func:`flexible.sequential.diagnostics.diagnose` and
:func:`flexible.sequential.normal_form.linear_inverse` take.
"""

from __future__ import annotations

import numpy as np


def carriage_matrices(phi, m1=1.0, m2=1.0, k=1.0):
    """Mass, stiffness, actuation and servo matrices of the oscillator on a carriage, (3.55)-(3.57).

    Parameters
    ----------
    phi : float
        Inclination of the spring against the rail [rad]: 0 horizontal,
        ``pi / 2`` vertical.
    m1 : float
        Mass of the carriage, driven by the horizontal force.
    m2 : float
        Mass on the spring, whose horizontal position is prescribed.
    k : float
        Spring stiffness.

    Returns
    -------
    M, K : ndarray (2, 2)
        Mass and stiffness matrices in ``q = (x_1, s)``.
    B : ndarray (1, 2)
        ``B_f``: the force acts on ``x_1``.
    H : ndarray (1, 2)
        The servo constraint's row: ``x_2 = x_1 + s cos(phi)``.
    """
    c = np.cos(phi)
    M = np.array([[m1 + m2, m2 * c], [m2 * c, m2]])
    K = np.array([[0.0, 0.0], [0.0, k]])
    return M, K, np.array([[1.0, 0.0]]), np.array([[1.0, c]])
