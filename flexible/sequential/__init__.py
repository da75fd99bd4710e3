"""The sequential route of thesis Ch. 3: discretise in space first, then solve the inverse problem in time.

This is the semi-discrete route that the space-time method of :mod:`flexible.spacetime` is compared with.
Semi-discretisation turns the servo-constrained continuum into a DAE whose index or unstable internal
dynamics grow as the mesh is refined; these modules build that DAE, diagnose it and solve it the ways
one would try instead:

``diagnostics``
    The semi-discrete linear bar (lumped, consistent, trigonometric), its first-order form, and the
    diagnosis of a servo-constraint problem: realisation class, relative degree, index, transmission
    zeros and flat output.
``dae``
    The sequential inverse of the semi-discrete bar and string: the servo constraint substituted and
    the remaining internal dynamics integrated forward in time.
``normal_form``
    The inverse of a linear single-input system through its Byrnes–Isidori normal form.
``bdf``
    Fixed-step BDF2 for servo-constrained DAEs of second order.
``optimal_control``
    The optimal-control baseline: the servo constraint relaxed to a tracking cost and solved by IPOPT.
"""
