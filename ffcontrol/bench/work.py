"""How far a plan is from the machine's limits: the work a space stepping does, counted from its
operations, against a matrix product's and a copy's speed measured on the same machine."""

from __future__ import annotations

import time

import numpy as np


def machine_peaks(size=1000, megabytes=128, repeat=3):
    """The speed of a dense matrix product and of a large copy in numpy, best of ``repeat``.

    Parameters
    ----------
    size : int, optional
        Order of the square matrices multiplied.
    megabytes : int, optional
        Size of the array copied.
    repeat : int, optional

    Returns
    -------
    dict
        ``gemm_gflops`` (``2 size^3`` operations per product) and ``copy_gbs`` (bytes read plus
        written per second).
    """
    rng = np.random.default_rng(0)
    a, b = rng.random((size, size)), rng.random((size, size))
    src = np.ones(megabytes * 2**20 // 8)
    dst = np.empty_like(src)
    a @ b, np.copyto(dst, src)  # first touch: page faults and thread start are not the machine's speed

    def best(call):
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            call()
            times.append(time.perf_counter() - t0)
        return min(times)

    return {
        "gemm_gflops": 2 * size**3 / best(lambda: a @ b) / 1e9,
        "copy_gbs": 2 * src.nbytes / best(lambda: np.copyto(dst, src)) / 1e9,
    }


def counted_work(plan):
    """The arithmetic and memory traffic of a space stepping's Newton steps, counted from its operations.

    Per Newton step of a slab: one evaluation of the slab kernel with its Jacobian and one without
    (CasADi instructions per time element times the elements), and the banded LU of the slab matrix
    (``2 n kl (kl + ku + 1)`` operations) with its solve; per slab one more kernel evaluation with the
    Jacobian, at its start.  Bytes are the kernel's inputs and outputs and the band storage, each
    written and read once.  It is an estimate of the dominant work: a CasADi instruction is not always an
    arithmetic operation, and what a slab does besides (its start, the contact forces, the checks) is
    not counted.

    Parameters
    ----------
    plan : Plan
        A plan of any kind; only a continuum planned by space stepping is counted.

    Returns
    -------
    dict
        ``work_flops`` and ``work_bytes``, or empty for any other plan.
    """
    stats = getattr(plan, "stats", None)
    if getattr(stats, "method", None) != "stfem-recursive":
        return {}
    from flexible.spacetime.slab_kernel import slab_kernel

    problem = plan.problem
    model = problem.model
    kernel = slab_kernel(model, model.space_quadrature, problem.solver.time_quadrature)
    nt, m = stats.mesh.n_t, model.n_fields
    steps = stats.newton.total_iterations
    tangents, residuals = stats.mesh.n_s + steps, steps
    n, kl = 2 * nt * m, 4 * m - 1
    lu = 2 * n * kl * (2 * kl + 1) + 2 * n * (3 * kl + 1)
    flops = nt * (
        tangents * kernel.tangent.function.n_instructions() + residuals * kernel.residual.function.n_instructions()
    )
    flops += steps * lu
    io_tangent = nt * (8 * m + 3 + 4 * m + 16 * m * m + 2 * m) * 8
    io_residual = nt * (8 * m + 3 + 4 * m + 2 * m) * 8
    band = (3 * kl + 1) * n * 8
    return {
        "work_flops": float(flops),
        "work_bytes": float(2 * (tangents * io_tangent + residuals * io_residual + steps * 3 * band)),
    }
