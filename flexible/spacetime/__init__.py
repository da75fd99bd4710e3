"""Space-time finite elements (thesis Sec. 4.2): mesh, assembly, Newton, solvers."""

from flexible.spacetime.mesh import SpaceTimeMesh
from flexible.spacetime.assembly import SpaceTimeSystem
from flexible.spacetime.newton import newton, NewtonError

__all__ = ["SpaceTimeMesh", "SpaceTimeSystem", "newton", "NewtonError", "BlockForwardSubstitution", "DirectSolver"]


def __getattr__(name):
    # the sparse solvers load SciPy's sparse LU; the space stepping of a rope needs neither
    if name in ("BlockForwardSubstitution", "DirectSolver"):
        from flexible.spacetime import march

        return getattr(march, name)
    raise AttributeError(f"module 'flexible.spacetime' has no attribute {name!r}")
