"""Time integration of an assembled Exudyn system, shared by all verifiers."""

from __future__ import annotations


def integrate(mbs, t_start, t_end, steps, spectral_radius):
    """Integrate ``mbs`` (already assembled) over ``[t_start, t_end]``.

    Generalised-alpha with the given spectral radius (1: no numerical
    damping), a fixed step, the sparse Eigen solver, sensors sampled at every
    step and no solution file.

    Raises
    ------
    RuntimeError
        If Exudyn reports that the simulation did not finish.
    """
    import exudyn as exu
    ss = exu.SimulationSettings()
    ss.timeIntegration.startTime = float(t_start)
    ss.timeIntegration.endTime = float(t_end)
    ss.timeIntegration.numberOfSteps = int(steps)
    ss.timeIntegration.generalizedAlpha.spectralRadius = float(spectral_radius)
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False          # Exudyn writes a solution file by default
    ss.solution.sensors.writePeriod = (t_end - t_start) / steps
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    if mbs.SolveDynamic(ss) is False:
        raise RuntimeError("the Exudyn forward simulation did not finish")
