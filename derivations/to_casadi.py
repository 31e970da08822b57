"""Translate sympy matrices into CasADi SX expressions (the bridge from derivation to code)."""

from __future__ import annotations

import casadi as ca
import sympy as sp

_CASADI_MODULE = {
    "sin": ca.sin,
    "cos": ca.cos,
    "tan": ca.tan,
    "sqrt": ca.sqrt,
    "Abs": ca.fabs,
    "atan2": ca.atan2,
    "exp": ca.exp,
    "log": ca.log,
}


def sympy_to_casadi(expr: sp.Matrix, symbols: sp.Matrix, x: ca.SX) -> ca.SX:
    """Evaluate the sympy matrix ``expr`` (in ``symbols``) at the CasADi vector ``x``.

    Args:
        expr: sympy matrix, shape (r, c).
        symbols: sympy column of the free symbols, shape (n, 1).
        x: CasADi SX column vector, shape (n, 1).

    Returns:
        CasADi SX matrix of shape (r, c), with common subexpressions shared.
    """
    if x.shape != (symbols.shape[0], 1):
        raise ValueError(f"x must be ({symbols.shape[0]}, 1), got {x.shape}")
    fn = sp.lambdify([list(symbols)], list(expr), modules=[_CASADI_MODULE], cse=True)
    flat = fn([x[i] for i in range(x.shape[0])])
    rows, cols = expr.shape
    out = ca.SX(rows, cols)
    for k, value in enumerate(flat):
        out[k // cols, k % cols] = value
    return out
