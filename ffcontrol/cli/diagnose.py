"""``ffcontrol diagnose``: why the sequential route fails (thesis Ch. 3) — realisation class, index,
zeros and internal dynamics of the semi-discrete bar, of the overhead crane and of the oscillator on a
carriage."""

from __future__ import annotations


def diagnose_command(args):
    """``ffcontrol diagnose``: Tab. 3.1 class, index, zeros and internal dynamics of the semi-discrete bar
    (thesis Ch. 3), or of the crane (Ex. 3.17) or the carriage (Ex. 3.15) instead.

    Parameters
    ----------
    args : argparse.Namespace
        ``discretisation``, ``elements``, ``json``, ``crane``, ``carriage``.

    Returns
    -------
    int
        0.

    Raises
    ------
    ffcontrol.errors.InputError
        ``--json`` names a place that cannot take the file (checked before anything is computed).
    """
    import json
    from ffcontrol.output import check_file_destination, write_text_atomic
    from flexible.sequential.diagnostics import DISCRETISATIONS, diagnose_bar

    if args.json:
        check_file_destination(args.json, "--json")
    if args.carriage is not None:
        from flexible.sequential.diagnostics import diagnose
        from multibody.carriage import carriage_matrices

        d = diagnose(*carriage_matrices(args.carriage)).summary()
        zeros = ", ".join(f"{z.real:.4g}{z.imag:+.4g}j" for z in d["zeros"]) or "none"
        print(
            f"oscillator on a carriage (Ex. 3.15), spring inclined by {args.carriage:g} rad: |H M^-1 B^T| = "
            f"{d['norm_P']:.4g}, {d['realisation']}, index {d['index']}, internal dynamics "
            f"{d['internal_dynamics']} (zeros: {zeros})"
        )
        return 0
    if args.crane:
        from multibody.crane import flat_inverse, realisation

        order = flat_inverse()[1]
        for coords in ("redundant", "generalised"):
            rank, kind = realisation(coords)
            print(
                f"overhead crane (Ex. 3.17), {coords} coordinates: rank(H M^-1 B^T) = {rank} of 2, {kind}, "
                f"index {order + 1} (its flat inverse uses the load path's derivatives up to order {order})"
                + ("; 3 after the minimal extension of Ex. 3.22" if coords == "redundant" else "")
            )
        return 0
    kinds = DISCRETISATIONS if args.discretisation == "all" else (args.discretisation,)
    rows = []
    print("semi-discrete linear bar (EA = rhoA = L = 1), force at s = 0, displacement at s = L prescribed")
    print(
        f"{'discretisation':>14s} {'p':>3s} {'|H M^-1 B^T|':>13s} {'realisation':>11s} {'index':>5s} "
        f"{'internal dynamics':>17s}  largest real part of a zero"
    )
    for kind in kinds:
        for p in range(2 if kind == "trigonometric" else 1, args.elements + 1):
            d = diagnose_bar(p, kind).summary()
            rows.append(
                {
                    "discretisation": kind,
                    "p": p,
                    **{k: v for k, v in d.items() if k != "zeros"},
                    "zeros": [[z.real, z.imag] for z in d["zeros"]],
                }
            )
            mz = "-" if d["max_real_zero"] is None else f"{d['max_real_zero']:.4g}"
            print(
                f"{kind:>14s} {p:3d} {d['norm_P']:13.3e} {d['realisation']:>11s} {d['index']:5d} "
                f"{d['internal_dynamics']:>17s}  {mz}"
            )
    if args.json:
        write_text_atomic(args.json, json.dumps(rows, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0
