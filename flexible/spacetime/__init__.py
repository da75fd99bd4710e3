"""Space-time finite elements (thesis Sec. 4.2): mesh, assembly, Newton, solvers."""

from flexible.spacetime.mesh import SpaceTimeMesh
from flexible.spacetime.assembly import SpaceTimeSystem
from flexible.spacetime.newton import newton, NewtonError
from flexible.spacetime.march import BlockForwardSubstitution, DirectSolver

__all__ = ["SpaceTimeMesh", "SpaceTimeSystem", "newton", "NewtonError", "BlockForwardSubstitution", "DirectSolver"]
