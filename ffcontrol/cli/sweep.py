"""``ffcontrol sweep``: a grid of plans of one scene, in parallel, into ``sweep.csv`` and ``sweep.png``."""

from __future__ import annotations

from pathlib import Path


def sweep_command(args):
    """``ffcontrol sweep``: plan every point of the grid, write the table and the figure.

    Parameters
    ----------
    args : argparse.Namespace
        ``scene``, ``vary``, ``perturb``, ``set``, ``verify``, ``executor``, ``workers``, ``out``.

    Returns
    -------
    int
        0, whatever the points' status (each row says it); input errors raise before any plan.
    """
    import os

    from ffcontrol.executors import check_executor, open_pool
    from ffcontrol.transport_problem import ExecutorOptions
    from ffcontrol.output import atomic_directory, check_destination
    from ffcontrol import sweep

    grid = sweep.Grid(
        vary=[sweep.split_values(v) for v in args.vary],
        perturb=[sweep.split_values(p) for p in args.perturb],
    )
    for key, values in grid.perturb:
        from ffcontrol.perturb import parse_factor

        for v in values:
            parse_factor(f"{key}={v}")
    first = sweep.validate(args.scene, args.set, grid, args.verify)
    out = Path(args.out) if args.out else Path("results") / f"{first['scene.name']}_sweep"
    check_destination(out, "--out" if args.out else "results folder")
    spec = check_executor(args.executor or "process", "--executor")

    workers = args.workers or os.cpu_count() or 1
    pool, how, close = open_pool(ExecutorOptions(spec, workers, key="--executor"), jobs=grid.size())
    print(f"{first['scene.name']}: sweep of {grid.size()} points over {', '.join(grid.columns)} ({how})")
    try:
        rows = sweep.run(grid, args.scene, args.set, verify=args.verify, pool=pool, progress=sweep.ProgressBar())
    finally:
        close()
    with atomic_directory(out) as (tmp, written):
        sweep.write_csv(rows, grid.columns, tmp / "sweep.csv")
        if any(r["status"] == "ok" for r in rows):
            sweep.plot(rows, grid, tmp / "sweep.png")
    ok = sum(r["status"] == "ok" for r in rows)
    print(f"  {ok} of {len(rows)} points planned; {len(rows) - ok} refused or failed (their reasons are in the table)")
    for f in written:
        print(f"  wrote {f}")
    return 0
