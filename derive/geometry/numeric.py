"""Fast high-precision evaluation of the expressions of a Block with mpmath:
what Block.trace does for the numeric identities, without building SymPy
expressions of numbers (which SymPy simplifies as it builds them)."""
from __future__ import annotations

import mpmath
import sympy as sp
from sympy.core.relational import Relational

from .functions import copysign, plus_zero, zero_if_finite

_RELATIONS = {sp.StrictLessThan: lambda a, b: a < b, sp.LessThan: lambda a, b: a <= b,
              sp.StrictGreaterThan: lambda a, b: a > b, sp.GreaterThan: lambda a, b: a >= b,
              sp.Equality: lambda a, b: a == b, sp.Unequality: lambda a, b: a != b}
_FUNCTIONS = {sp.sin: mpmath.sin, sp.cos: mpmath.cos, sp.tan: mpmath.tan,
              sp.atan: mpmath.atan, sp.asin: mpmath.asin, sp.acos: mpmath.acos,
              sp.exp: mpmath.exp, sp.log: mpmath.log, sp.cot: mpmath.cot,
              sp.atan2: mpmath.atan2, sp.Abs: abs,
              copysign: lambda x, y: abs(x) if y >= 0 else -abs(x),
              zero_if_finite: lambda x: mpmath.mpf(0) if mpmath.isfinite(x) else x - x,
              plus_zero: lambda x: x + 0,
              sp.Max: lambda *a: max(a), sp.Min: lambda *a: min(a)}


def value(e, env: dict, memo: dict):
    """e at env (symbol -> mpf), an mpf (or a bool for a condition)."""
    key = e
    if key in memo:
        return memo[key]
    if e.is_Symbol:
        out = env[e]
    elif e.is_Number or e is sp.pi or e is sp.E:
        out = mpmath.mpf(sp.Rational(e).p) / sp.Rational(e).q if e.is_Rational \
            else mpmath.mpf(sp.N(e, mpmath.mp.dps + 5))
    elif e is sp.true or e is sp.false:
        out = bool(e)
    elif isinstance(e, sp.Add):
        out = mpmath.fsum(value(a, env, memo) for a in e.args)
    elif isinstance(e, sp.Mul):
        out = mpmath.fprod(value(a, env, memo) for a in e.args)
    elif isinstance(e, sp.Pow):
        base, n = value(e.base, env, memo), e.exp
        if n == sp.Rational(1, 2):
            out = mpmath.sqrt(base)
        elif n == -sp.Rational(1, 2):
            out = 1 / mpmath.sqrt(base)
        elif n.is_Integer:
            out = base ** int(n)
        else:
            out = base ** value(n, env, memo)
    elif isinstance(e, Relational):
        out = _RELATIONS[type(e)](value(e.lhs, env, memo), value(e.rhs, env, memo))
    elif isinstance(e, sp.And):
        out = all(value(a, env, memo) for a in e.args)
    elif isinstance(e, sp.Or):
        out = any(value(a, env, memo) for a in e.args)
    elif isinstance(e, sp.Not):
        out = not value(e.args[0], env, memo)
    elif type(e) in _FUNCTIONS:
        out = _FUNCTIONS[type(e)](*(value(a, env, memo) for a in e.args))
    else:
        raise TypeError(f"numeric.value: cannot evaluate {type(e).__name__}: {e}")
    memo[key] = out
    return out
