"""How much memory a plan needs, from its mesh sizes alone: the counts of its unknowns and
nonzeros and the bytes of every array each phase of its solve holds.

The counts follow the code of :mod:`flexible.spacetime` (assembly, march, recursive slabs) and of
the membrane's product assembly; :mod:`ffcontrol.memory` adds them up per kind and compares them
with what the machine has.  Functions here do arithmetic on Python integers only: they allocate
nothing of the size of the problem.
"""

from __future__ import annotations

F8, I8, I4 = 8, 8, 4  # bytes of a float64 value, an int64 index, an int32 index


def fmt(nbytes):
    """Bytes as a short human string (``'310 GB'``, ``'42.1 MB'``).

    Parameters
    ----------
    nbytes : int or float
        A size in bytes (decimal units: 1 kB = 1000 B).

    Returns
    -------
    str
        Three significant digits and the largest unit not above the size.
    """
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if nbytes >= size:
            v = nbytes / size
            return f"{v:.3g} {unit}"
    return f"{int(nbytes)} B"


# -- the machine -------------------------------------------------------------


def spacetime_counts(n_s, n_t, m, n_servo=None):
    """Unknowns and Jacobian nonzeros of :class:`flexible.spacetime.SpaceTimeSystem`.

    Parameters
    ----------
    n_s, n_t : int
        Elements along ``s`` and ``t``.
    m : int
        Fields per node.
    n_servo : int, optional
        Fields prescribed at ``s = L`` (and actuated at ``s = 0``); default all.

    Returns
    -------
    dict
        ``unknowns`` (``system.size``), ``nonzeros`` (of the whole pattern,
        ``system.nnz``), ``kept`` (of the Jacobian after dropping the free
        fields' rows and columns), ``constant`` and ``stencil`` (the two parts
        of the pattern), ``diagonal`` (entries inside the march's diagonal
        blocks) and ``bandwidth`` (half-bandwidth of the better of a
        line-major and a time-major ordering).

    Notes
    -----
    In time a first-derivative row ``C_t`` has ``2 n_t - 1`` entries, a mass
    row ``M_t`` and a bilinear stencil ``3 n_t - 2`` (the first test node has
    no left neighbour among the unknowns); along ``s`` a line couples to
    itself and its neighbours, ``3 n_s + 1`` pairs of lines.  The pattern is
    ``C_t Q`` and ``M_t V`` on every line (kinematics), ``(M_s x C_t) V`` on
    neighbouring lines, ``M_t f`` and ``M_t Q_N`` (actuation and servo), and
    the ``m x m`` element tangents on the ``3 x 3`` node stencil.
    """
    k = m if n_servo is None else n_servo
    ns, nt = n_s, n_t
    c_row, m_row, pairs = 2 * nt - 1, 3 * nt - 2, 3 * ns + 1
    constant = m * ((ns + 1) * c_row + pairs * c_row + (ns + 1) * m_row + 2 * m_row)
    stencil = m * m * pairs * m_row
    full = (ns + 1) * 2 * nt * m + nt * m
    diagonal = ns * m * m * m_row + ns * m * c_row + (ns + 1) * m * (c_row + m_row) + 2 * m * m_row
    # time-major: per time node f, then (Q, V) of every line (rows: momentum and kinematics of each line, then
    # the servo), a row reaching the next time node's neighbour line; line-major: the assembly's own blocks,
    # the momentum of a line reaching two lines back
    bandwidth = min(m * (2 * ns + 7), 4 * nt * m + 2 * m - 1)
    return {
        "unknowns": full - (m - k) * nt,
        "nonzeros": constant + stencil,
        "kept": constant + stencil - 2 * (m - k) * m_row,
        "constant": constant,
        "stencil": stencil,
        "diagonal": diagonal,
        "bandwidth": bandwidth,
    }


def traction_nonzeros(n_2, p):
    """Nonzeros of the membrane's edge matrix ``M_f`` (edge mass times hat functions, ``n_2 + 1`` x ``p + 1``).

    Hat ``k`` is nonzero at the edge nodes ``a`` with ``(k - 1) n_2 < a p < (k + 1) n_2``; the
    tridiagonal edge mass spreads that range by one node to each side.

    Parameters
    ----------
    n_2 : int
        Elements along the loaded edge (``s_2``).
    p : int
        Linear pieces of the traction.

    Returns
    -------
    int
    """
    total = 0
    for k in range(p + 1):
        lo = max(0, ((k - 1) * n_2) // p + 1)
        hi = min(n_2, -(-((k + 1) * n_2) // p) - 1)
        if lo <= hi:
            total += min(hi + 1, n_2) - max(lo - 1, 0) + 1
    return total


def product_counts(n_1, n_2, n_t, p, m=2):
    """Unknowns and Jacobian nonzeros of the membrane's :class:`flexible.spacetime.product.ProductSystem`.

    Parameters
    ----------
    n_1, n_2 : int
        Quadrilaterals along ``s_1`` and ``s_2``.
    n_t : int
        Time elements.
    p : int
        Linear pieces of the traction (``membrane.traction_elements``).
    m : int, optional
        Fields per node (the membrane's two displacement components).

    Returns
    -------
    dict
        ``unknowns``, ``nonzeros``, ``constant`` (entries of the constant
        part, explicit zeros included), ``tangent`` (element-tangent entries
        before they are summed), ``bandwidth`` (time-major, positions and
        velocities of each node interleaved) and ``nodes``.

    Notes
    -----
    Nodes sharing a quadrilateral: ``(3 n_1 + 1)(3 n_2 + 1)`` pairs.  Per row
    of the time stencil (``3 n_t - 2``) the Jacobian holds the ``m x m``
    tangents on those pairs, the consistent mass on them in dense ``m x m``
    blocks (``scipy.sparse.kron`` with a small identity stores full blocks),
    the kinematics' ``C_t`` and ``M_t`` on every node component, and the
    traction and servo couplings ``M_f`` in dense ``m x m`` blocks.
    """
    n_n = (n_1 + 1) * (n_2 + 1)
    pairs = (3 * n_1 + 1) * (3 * n_2 + 1)
    rows_t = 3 * n_t - 2
    nz_f = traction_nonzeros(n_2, p)
    n_modes = p + 1
    constant = rows_t * (m * m * pairs + 2 * m * n_n + 2 * m * m * nz_f)
    k = 4  # nodes of a quadrilateral
    E = n_1 * n_2
    tangent = E * ((2 * k * m) ** 2 * (n_t - 1) + (k * m) ** 2)
    return {
        "unknowns": 2 * n_t * n_n * m + n_t * n_modes * m,
        "nonzeros": constant + rows_t * m * m * pairs,
        "constant": constant,
        "tangent": tangent,
        "bandwidth": 2 * m * (2 * n_n + n_modes) - 1,
        "nodes": n_n,
    }


def _march_membrane(N, nnz, n_2, n_t, m, phases, system, vectors, acoustic):
    """The membrane's phases when Newton's steps march line by line (:class:`flexible.spacetime.lines.LineMarch`)."""
    n_b = 2 * m * n_t * (n_2 + 1)  # unknowns of a line: its nodes' positions and velocities at every time node
    band = 4 * m * (n_2 + 1) + 4  # half-bandwidth of a line block after reverse Cuthill-McKee (measured)
    maps = {
        f"line order: the permuted pattern of {nnz:.2g} entries (gather map, columns)": (I8 + I4) * nnz + I8 * 3 * N,
        "block forward substitution: index maps of the line blocks": (3 * I8 + I4) * nnz,
    }
    J = {f"Jacobian of {nnz:.2g} nonzeros (CSR values) and its permuted copy": 2 * F8 * nnz}
    phases["Newton: line order (first step)"] = {
        **system,
        **vectors,
        **J,
        "permutation of the pattern (row numbers, columns, masks)": (4 * I8 + 1) * nnz + I8 * 3 * N,
    }
    banded = {f"banded LU of one line block ({n_b} unknowns, half-bandwidth {band})": F8 * (3 * band + 1) * n_b}
    phases["Newton: space march"] = {**system, **vectors, **J, **maps, **banded}
    phases["checks on the solution (the march's maps are still held)"] = {**system, **maps, **acoustic}
    how = (
        f"simultaneous Newton on {N} unknowns, each step marched line by line from the prescribed edge: "
        f"{n_2 + 1} nodes x {n_t} time nodes a line, banded LU of {n_b} unknowns (half-bandwidth {band})"
    )
    return dict(
        solver="membrane: simultaneous Newton, space march",
        how=how,
        unknowns=N,
        nonzeros=nnz,
        **_bounds(phases),
    )


# -- phases ------------------------------------------------------------------------
def _largest(phases):
    """The phase with the largest sum: (its name, its items)."""
    name, items = max(phases.items(), key=lambda kv: sum(kv[1].values()))
    return name, {k: int(v) for k, v in sorted(items.items(), key=lambda kv: -kv[1]) if v > 0}


def _bounds(phases, lu=None):
    """Total and items of the largest phase; with a sparse LU of unknown fill ``lu = (lower, upper)`` bytes,
    the items named "sparse LU..." hold the upper bound, and ``lower`` is the largest phase with one LU of
    the lower bound instead."""
    name, items = _largest(phases)
    total = sum(items.values())
    lower, lower_items = total, items
    if lu is not None:
        least = "sparse LU (at least the Jacobian's own entries)"
        low = {
            k: {
                (least if n.startswith("sparse LU") else n): (lu[0] if n.startswith("sparse LU") else v)
                for n, v in it.items()
            }
            for k, it in phases.items()
        }
        lower_items = _largest(low)[1]
        lower = sum(lower_items.values())
    return {
        "total": total,
        "items": items,
        "phase": name,
        "lower": lower,
        "lower_items": lower_items,
        "notes": [] if lu is None else [f"sparse LU: {fmt(lu[0])} .. {fmt(lu[1])}"],
    }


def _post_check(n_s, n_t, m, held):
    """The planner's checks on a 1-D solution: stretch and wave speeds of every element at every time node."""
    P = (n_t + 1) * n_s
    return {
        **held,
        "strain and wave speeds of the solution (element midpoints, tangents, eigenvalues)": F8
        * P
        * (2 + 5 * m + 7 * m * m),
    }


def _equilibrium(n_s, m):
    """The semi-discrete static equilibrium (Newton with a sparse LU of a block-tridiagonal matrix)."""
    nnz = m * m * (3 * n_s + 1)
    n = (n_s + 1) * m
    return {
        "equilibrium: element tangents and their sparse matrix": F8 * 4 * m * m * n_s * 4
        + I8 * 8 * m * m * n_s
        + 12 * 4 * m * m * n_s,
        "equilibrium: stiffness copies and LU (band bound)": 4 * 12 * nnz + 12 * n * (6 * m - 2),
    }


def _residual(n_s, n_t, m, R, fields):
    """What one evaluation of the whole space-time residual allocates (unpacking, quadrature values, forces)."""
    Nn, E = (n_s + 1) * (n_t + 1), n_s * n_t
    return {
        "space-time residual: nodal fields": F8 * 3 * Nn * m,
        f"space-time residual: corners and forces of {E:.2g} elements": F8 * E * m * (8 + (4 if fields else 0)),
        # p, x, the stresses n, m and the constitutive law's temporaries
        f"space-time residual: values at {E * R:.2g} quadrature points": F8 * 5 * E * R * m,
    }


def _jacobian_phase(n_s, n_t, m, R, fields, counts, complete):
    """One Jacobian assembly (``SpaceTimeSystem.jacobian``) at its peak, beyond what persists."""
    Nn, E = (n_s + 1) * (n_t + 1), n_s * n_t
    nnz = counts["nonzeros"]
    Q = E * R * m
    ke = F8 * 16 * E * m * m  # element tangents (E, 4, 4, m, m)
    common = {"Jacobian assembly: nodal fields and internal force": F8 * 3 * Nn * m}
    subs = [
        # corners, quadrature values, the model's stresses and four tangent blocks, element forces, tangents
        {
            **common,
            f"Jacobian assembly: quadrature-point and element tangents of {E:.2g} elements": F8
            * (4 * E * m + 4 * Q + 5 * Q * m + 4 * E * m * (2 if fields else 1))
            + ke * (2 if fields else 1),
        },
        # element tangents summed into the 3 x 3 node stencil, flattened and masked
        {
            **common,
            f"Jacobian assembly: element tangents of {E:.2g} elements and the node stencil": ke
            + F8 * (9 * m * m * Nn + 9 * m * m * (n_s + 1) * n_t + counts["stencil"]),
        },
        # the gathered values, their CSR order (and the slices of a partial servo), the residual
        {
            **common,
            f"Jacobian assembly: element tangents of {E:.2g} elements": ke,
            f"Jacobian assembly: values of {nnz:.2g} nonzeros and their CSR copy": F8 * 2 * nnz
            + (0 if complete else 2 * 12 * nnz),
            "Jacobian assembly: residual at the iterate": F8 * (6 * Nn * m + counts["unknowns"]),
        },
    ]
    return max(subs, key=lambda d: sum(d.values()))


def estimate_1d(n_s, n_t, m, R, fields, method, linear_solver, n_servo):
    """Phases of a 1-D plan (rope or beam) and their items.

    Parameters
    ----------
    n_s, n_t : int
        Elements along ``s`` and ``t``.
    m : int
        Fields per node.
    R : int
        Quadrature points per space-time element.
    fields : bool
        Whether the energy depends on the fields themselves, not only on their derivative
        along ``s`` (a beam): the assembly then also holds ``dW/dx`` and its tangents.
    method : {"stfem", "stfem-recursive", "moc"}
        ``solver.method``.
    linear_solver : {"march", "direct"}
        ``solver.linear_solver`` (of ``"stfem"``; a partial servo constraint solves directly).
    n_servo : int
        Fields prescribed at ``s = L``.

    Returns
    -------
    dict
        ``solver`` and ``how`` (what is estimated), ``unknowns`` and ``nonzeros`` (None where no
        matrix of the whole system is built), and from the largest phase ``total``, ``items``,
        ``phase``, ``lower``, ``lower_items`` and ``notes`` [bytes].
    """
    complete = n_servo == m
    counts = spacetime_counts(n_s, n_t, m, n_servo)
    size, nnz = counts["unknowns"], counts["nonzeros"]
    Nn, E = (n_s + 1) * (n_t + 1), n_s * n_t
    field_b = F8 * Nn * m
    f_ext = F8 * (n_s + 1) * n_t * m
    S9 = 9 * m * m * (n_s + 1) * n_t
    phases = {"static equilibrium": _equilibrium(n_s, m)}
    if method == "stfem-recursive" and not complete:
        method = "stfem"
    if method == "stfem" and not complete:
        linear_solver = "direct"
    held_result = {
        "solution fields x, v" + (" and contact forces" if complete else ""): field_b * (3 if complete else 2)
    }
    lu = None
    if method == "moc":
        d = m
        F = 2 if d == 1 else 4
        J = n_t + 1
        nu = 2 * d + F
        line = F8 * J * (2 * nu * nu + 3 * nu + 4 * F * 2 * d + 8 * F * d * d) + F8 * 8 * (J + 6) * 2 * d
        net = F8 * n_s * J * F
        states = F8 * 2 * Nn * d
        phases["characteristics: marching the lines"] = {
            f"states v, n of {Nn:.2g} nodes": states,
            f"characteristic net ({F} feet per node)": net,
            "one line's Newton (dense node systems, spline of the known line)": line,
        }
        phases["characteristics: positions and speeds of the solution"] = {
            f"states v, n of {Nn:.2g} nodes": states,
            f"characteristic net ({F} feet per node)": net,
            f"material law and positions at {Nn:.2g} nodes": F8 * Nn * (d + 16),
        }
        if d == 1:  # the Riemann invariants (4.47): the law integrated by 8 Gauss points at every node
            phases["characteristics: Riemann invariants"] = {
                f"states v, n of {Nn:.2g} nodes": states,
                f"characteristic net ({F} feet per node)": net,
                "solution fields x, v, n": 3 * field_b,
                f"material law at 8 points of each of {Nn:.2g} nodes": F8 * 8 * Nn * (d + 16),
            }
        phases["checks on the solution"] = _post_check(
            n_s, n_t, m, {"solution fields x, v, n": 3 * field_b, f"characteristic net ({F} feet per node)": net}
        )
        solver = "moc"
        how = (
            f"method of characteristics: {n_s} lines of {J} nodes, {nu} unknowns per node; the net and the "
            f"states of all {Nn:.3g} nodes are kept"
        )
        unknowns, nonzeros = n_s * J * nu, None
    elif method == "stfem-recursive":
        slab = 2 * n_t * m
        band = F8 * (3 * (4 * m - 1) + 1) * slab + F8 * 12 * n_t * m * m * 3
        phases["slab march"] = {
            "right-hand side f_ext": f_ext,
            "lines X, V": 2 * field_b,
            f"one slab's band matrix ({slab} unknowns) and blocks": band,
        }
        phases["residual of the whole system (tolerance and final check)"] = {
            "right-hand side f_ext": f_ext,
            "lines X, V": 2 * field_b,
            "unknown vector": F8 * size,
            **_residual(n_s, n_t, m, R, fields),
        }
        phases["initial guess"] = {
            "right-hand side f_ext": f_ext,
            "lines X, V": 2 * field_b,
            "unknown vector and its packing": F8 * 3 * size,
        }
        phases["checks on the solution"] = _post_check(n_s, n_t, m, held_result)
        solver = "stfem-recursive"
        how = (
            f"recursive space stepping over {n_s + 1} slabs of {slab} unknowns; the peak is an evaluation of "
            f"the whole space-time residual ({E:.3g} elements), never a matrix of the whole system"
        )
        unknowns, nonzeros = size, None
    else:
        st = counts["stencil"]
        c = counts["constant"]
        phases["Jacobian pattern set-up"] = {
            "right-hand side f_ext": f_ext,
            "unknown vector": F8 * size,
            f"pattern of {nnz:.2g} nonzeros: row and column indices, sort order, CSR indices": I8 * 4 * nnz
            + I4 * nnz
            + I8 * 2 * (size + 1)
            + I8 * (st + S9),
            "pattern: constant values and masks": F8 * 2 * c + S9,
        }
        pattern = {
            f"Jacobian pattern of {nnz:.2g} nonzeros (gather order, CSR indices, mask, constants)": I8 * nnz
            + I4 * nnz
            + I8 * (size + 1)
            + F8 * c
            + S9
        }
        vectors = {"right-hand side f_ext": f_ext, "Newton vectors (iterate, step, residuals)": F8 * 5 * size}
        jac = _jacobian_phase(n_s, n_t, m, R, fields, counts, complete)
        kept_b = F8 * counts["kept"] + (0 if complete else I4 * counts["kept"] + I4 * (size + 1))
        if linear_solver == "march":
            off = nnz - counts["diagonal"]
            march = {
                "space march: index maps of every block": I8 * nnz
                + (I8 + I4) * off
                + 3 * I8 * (2 * n_t * m + counts["diagonal"] // max(n_s, 1))
            }
            phases["Newton step"] = {
                **pattern,
                **vectors,
                **march,
                f"the previous Jacobian's {nnz:.2g} values": F8 * nnz,
                **jac,
            }
            solver = "stfem (march)"
            how = (
                f"simultaneous Newton on {size} unknowns, Jacobian of {nnz:.3g} nonzeros solved by block "
                f"forward substitution; the peak is assembling a Jacobian while the last one is held"
            )
        else:
            b = counts["bandwidth"]
            lu_hi, lu_lo = 12 * size * (3 * b + 1), 12 * counts["kept"]
            csc = 12 * counts["kept"] + I4 * (size + 1)
            base = {**pattern, **vectors, f"Jacobian of {counts['kept']:.2g} nonzeros (CSR)": kept_b}
            phases["Newton step: factorisation"] = {
                **base,
                "its CSC copy for SuperLU": csc,
                f"sparse LU of {size} unknowns, new and previous factors (band bound, half-bandwidth {b})": 2 * lu_hi,
            }
            phases["Newton step: assembly"] = {
                **base,
                f"sparse LU of {size} unknowns (band bound, half-bandwidth {b})": lu_hi,
                **jac,
            }
            lu = (lu_lo, lu_hi)
            solver = "stfem (direct sparse LU)"
            how = (
                f"simultaneous Newton on {size} unknowns with a sparse LU of the Jacobian ({counts['kept']:.3g} "
                f"nonzeros): its factors hold between {fmt(lu_lo)} (the Jacobian's own entries) and "
                f"{fmt(lu_hi)} (band LU of half-bandwidth {b}); a refactorisation holds the old factors "
                f"until the new ones are done"
            )
        phases["checks on the solution"] = _post_check(n_s, n_t, m, held_result)
        unknowns, nonzeros = size, nnz
    return dict(solver=solver, how=how, unknowns=unknowns, nonzeros=nonzeros, **_bounds(phases, lu))


def estimate_membrane(n_1, n_2, n_t, p, linear_solver="chord"):
    """Phases of a membrane plan (simultaneous Newton, marched line by line or with one sparse LU) and their items.

    Parameters
    ----------
    n_1, n_2 : int
        Quadrilaterals along ``s_1`` and ``s_2``.
    n_t : int
        Time elements.
    p : int
        Linear pieces of the traction.
    linear_solver : {"march", "chord", "direct"}, optional
        ``solver.linear_solver``; ``"march"`` marches only with ``p = n_2`` (else the chord method runs).

    Returns
    -------
    dict
        As :func:`estimate_1d`; the sparse LU gets a lower and an upper bound.
    """
    m, dim, k, P, Qt = 2, 2, 4, 4, 2  # fields, reference dimension, nodes, Gauss points in space, in time
    c = product_counts(n_1, n_2, n_t, p, m)
    N, nnz, n_n = c["unknowns"], c["nonzeros"], c["nodes"]
    E, T = n_1 * n_2, c["tangent"] + c["constant"]
    te = n_t * E
    pts = te * P * Qt
    loc = 2 * k * m
    system = {
        f"system: slots of {T:.2g} tangent and constant entries, mask, CSR indices": I8 * T
        + loc * loc * te
        + I4 * nnz
        + I8 * (N + 1)
        + (F8 + 12) * c["constant"]
        + I4 * (N + 1),
        "system: loads and element data": F8 * (n_t * n_n * m * 2 + E * P * (k * dim + 2) * 2),
    }
    vectors = {"Newton vectors (iterate, step, residuals)": F8 * 6 * N}
    phases = {
        "system set-up (pattern of the tangents)": {
            "system: loads and element data": system["system: loads and element data"],
            "keys of the tangent entries, before and after the mask": I8 * c["tangent"]
            + I8 * loc * loc * te
            + loc * loc * te,
            f"keys of {T:.2g} entries and their sort (np.unique)": I8 * 3 * T + 49 * T + I4 * c["constant"],
        }
    }
    fields = F8 * 2 * (n_t + 1) * n_n * m
    grads = F8 * pts * m * dim
    ke = F8 * te * loc * loc
    jac = {
        "Jacobian assembly: fields and deformation gradients": fields
        + F8 * (n_t + 1) * E * k * m
        + F8 * 2 * te * P * m * dim
        + 3 * grads,
        "Jacobian assembly: stress tangents and element tangents": 2 * F8 * pts * (m * dim) ** 2
        + 2 * ke
        + F8 * E * P * Qt * 2 * k * dim
        + F8 * te * 2 * k * m,
        "Jacobian assembly: values": F8 * T + F8 * c["tangent"] + F8 * nnz,
    }
    lu_hi = 12 * N * (3 * c["bandwidth"] + 1)
    lu_lo = 12 * nnz
    J = {f"Jacobian of {nnz:.2g} nonzeros (CSR values)": F8 * nnz, "its CSC copy for SuperLU": 12 * nnz + I4 * (N + 1)}
    lu_name = f"sparse LU of {N} unknowns (band bound, half-bandwidth {c['bandwidth']})"
    phases["Newton: assembly"] = {**system, **vectors, **jac}
    chunk = min(pts, 8192)  # points at a time in flexible.models.membrane.Membrane.acoustic_check
    acoustic = {
        f"hyperbolicity check: acoustic tensors at {pts:.2g} quadrature points in 36 directions": F8
        * chunk
        * (2 * (m * dim) ** 2 + 300)  # the tangents, and Q and its eigenvalues in every direction (measured)
        + F8 * pts * (2 * m * dim + 1)
        + fields
    }
    if linear_solver == "march" and p == n_2:
        return _march_membrane(N, nnz, n_2, n_t, m, phases, system, vectors, acoustic)
    phases["Newton: factorisation"] = {**system, **vectors, **J, lu_name: lu_hi}
    phases["checks on the solution (the LU is still held)"] = {**system, **acoustic, lu_name: lu_hi}
    how = (
        f"simultaneous Newton on {N} unknowns, one sparse LU (SuperLU, COLAMD) of the Jacobian's {nnz:.3g} "
        f"nonzeros: its factors hold between {fmt(lu_lo)} (the Jacobian's own entries) and {fmt(lu_hi)} (band LU "
        f"of half-bandwidth {c['bandwidth']})"
    )
    return dict(
        solver="membrane: simultaneous Newton, one sparse LU",
        how=how,
        unknowns=N,
        nonzeros=nnz,
        **_bounds(phases, (lu_lo, lu_hi)),
    )


def estimate_discrete(n_t):
    """The memory of a crane or carriage plan: a few dozen numbers per time node.

    Parameters
    ----------
    n_t : int
        Time steps.

    Returns
    -------
    dict
        As :func:`estimate_1d`.
    """
    # the path and its derivatives up to order 4, the flat inverse, coordinates, actuation,
    # and two BDF2 routes with their states and multipliers: about 75 numbers per time node
    b = F8 * (n_t + 1) * 75
    return dict(
        solver="discrete",
        how=f"{n_t} time steps of a system with a handful of coordinates",
        unknowns=None,
        nonzeros=None,
        **_bounds({"plan": {"time-node arrays (path, inverse, BDF2 routes)": b}}),
    )
