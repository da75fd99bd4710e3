"""Time integration of an assembled Exudyn system, shared by all verifiers."""

from __future__ import annotations


def integrate(mbs, duration, steps, spectral_radius):
    """Integrate ``mbs`` (already assembled) over ``[0, duration]``.

    Exudyn's clock starts at 0 (it rejects negative start times, and plans
    may start before 0 for their pre-actuation), so verifiers shift time:
    their load functions see ``tau = t - t_start`` and their sensor times are
    ``t_start + tau``.  Generalised-alpha with the given spectral radius (1:
    no numerical damping), a fixed step, the sparse Eigen solver, sensors
    sampled at every step and no solution file.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The assembled system; its sensors store their data internally.
    duration : float
        Length of the interval [s].
    steps : int
        Fixed time steps.
    spectral_radius : float
        Of the generalised-alpha method, in [0, 1].

    Raises
    ------
    RuntimeError
        If Exudyn reports that the simulation did not finish.
    """
    import exudyn as exu

    ss = exu.SimulationSettings()
    ss.timeIntegration.startTime = 0.0
    ss.timeIntegration.endTime = float(duration)
    ss.timeIntegration.numberOfSteps = int(steps)
    ss.timeIntegration.generalizedAlpha.spectralRadius = float(spectral_radius)
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False  # Exudyn writes a solution file by default
    ss.solution.sensors.writePeriod = duration / steps
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    if mbs.SolveDynamic(ss) is False:
        raise RuntimeError("the Exudyn forward simulation did not finish")
