"""The result folder of a plan: ``result.npz``, ``summary.json``, the verification's evidence, the
figures and the animation page, written whole or not at all."""

from __future__ import annotations

import json

import numpy as np

from ffcontrol import kinds
from ffcontrol.errors import InputError, PlanError
from ffcontrol.output import atomic_directory


def _finite(what, arrays):
    """``arrays``, refused if any number in them is not finite: a result is never written with a NaN."""
    for key, value in arrays.items():
        value = np.asarray(value)
        if value.dtype.kind in "fc" and not np.all(np.isfinite(value)):
            raise PlanError(f"the plan's {key} holds values that are not finite; nothing written to {what}")
    return arrays


def write_results(result, directory, plots=False, snapshots=9, animate=False):
    """Write ``result.npz``, ``summary.json``, and optionally ``verification.npz``
    (if the result was verified), PNG plots and ``animation.html``.

    Everything is written into a folder beside ``directory`` and swapped in
    whole when complete (:func:`ffcontrol.output.atomic_directory`): a failure
    leaves no partial files, and no file of an earlier run survives beside the
    new ones.

    Parameters
    ----------
    result : Plan
        A plan of any kind (its ``arrays()``, ``summary()`` and ``verification``).
    directory : str or pathlib.Path
        The result folder.
    plots : bool, optional
        Also draw the kind's PNG figures.
    snapshots : int, optional
        Number of configurations in the snapshot figures.
    animate : bool, optional
        Also write ``animation.html``.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    ffcontrol.errors.PlanError
        ``result.npz``, ``verification.npz`` or ``summary.json`` would hold a number that is not
        finite.
    ffcontrol.errors.InputError
        ``animate`` for a kind that has no animation, or a destination that cannot be written.
    """
    arrays = _finite("result.npz", result.arrays())
    verified = result.verification is not None and result.verification.failure is None
    evidence = _finite("verification.npz", result.verification.arrays()) if verified else None
    try:
        summary = result.summary()
        for part in ("limits", "fastest", "perturbed"):  # what judged the plan, the search, the model error
            if getattr(result, part, None) is not None:
                summary[part] = getattr(result, part).summary()
        summary = json.dumps(summary, indent=2, allow_nan=False) + "\n"
    except ValueError:
        raise PlanError("the plan's summary holds a value that is not finite; nothing written") from None
    with atomic_directory(directory) as (tmp, written):
        np.savez(tmp / "result.npz", **arrays)
        (tmp / "summary.json").write_text(summary)
        if verified:
            np.savez(tmp / "verification.npz", **evidence)
        kind = kinds.of(result)
        if plots:
            kind.write_figures(result, tmp, snapshots=snapshots)
        if animate:
            if not kind.animated:
                raise InputError(f"--animate: there is no animation of a {kind.name} plan; --plots draws it")
            kind.write_page(result, tmp / "animation.html")
    return written
