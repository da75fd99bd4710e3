"""CasADi expressions rewritten, operation by operation, in another system of symbols.

A scalar CasADi function of one scalar is a sequence of instructions; replaying
them with the symbols of another system (Exudyn's ``exudyn.symbolic``, NumPy's
arrays, CasADi itself) gives the same expression there.  The tension of a
string law reaches Exudyn's symbolic user functions this way.
"""

from __future__ import annotations

import casadi as ca

# CasADi's operations that `rewrite` replays in another system of symbols, given the module F of its
# functions (CasADi's symbols take the built-in abs, Exudyn's do not)
_OPERATIONS = {
    ca.OP_ASSIGN: lambda F, a: a,
    ca.OP_ADD: lambda F, a, b: a + b,
    ca.OP_SUB: lambda F, a, b: a - b,
    ca.OP_MUL: lambda F, a, b: a * b,
    ca.OP_DIV: lambda F, a, b: a / b,
    ca.OP_POW: lambda F, a, b: a**b,
    ca.OP_CONSTPOW: lambda F, a, b: a**b,
    ca.OP_NEG: lambda F, a: -a,
    ca.OP_SQ: lambda F, a: a * a,
    ca.OP_TWICE: lambda F, a: a + a,
    ca.OP_INV: lambda F, a: 1 / a,
    ca.OP_FABS: lambda F, a: getattr(F, "abs", abs)(a),
    **{
        getattr(ca, f"OP_{name.upper()}"): (lambda name: lambda F, a: getattr(F, name)(a))(name)  # noqa: B023
        for name in ("sqrt", "exp", "log", "sin", "cos", "tan", "sinh", "cosh", "tanh")
    },
}


def rewrite(function, x, functions):
    """The output of a scalar CasADi function of one scalar, written in another system of symbols.

    Parameters
    ----------
    function : casadi.Function
        An ``SX`` function of one scalar input with one scalar output.
    x : object
        The input in that system (an ``exudyn.symbolic.Real``; with
        ``numpy``, an array; with ``casadi``, a symbol).
    functions : module
        Its ``sqrt``, ``exp``, ``log``, ``sin``, ``cos``, ``tan``, ``sinh``,
        ``cosh``, ``tanh`` and, if it has one, ``abs`` (``exudyn.symbolic``,
        ``numpy``, ``casadi``).

    Returns
    -------
    object or None
        None if the function holds an operation outside these (a condition,
        say) or one that the system cannot do (a number to a symbolic power).
    """
    work, out = {}, None
    for k in range(function.n_instructions()):
        op, args, res = function.instruction_id(k), function.instruction_input(k), function.instruction_output(k)
        if op == ca.OP_CONST:
            work[res[0]] = function.instruction_constant(k)
        elif op == ca.OP_INPUT:
            work[res[0]] = x
        elif op == ca.OP_OUTPUT:
            out = work[args[0]]
        elif op in _OPERATIONS:
            try:
                work[res[0]] = _OPERATIONS[op](functions, *(work[a] for a in args))
            except TypeError:
                return None
        else:
            return None
    return out
