"""Expression printers: SymPy's C99 printer and a CasADi (Python) printer,
each with the few overrides this project needs."""
from __future__ import annotations

import numpy as np
import sympy as sp
from sympy.codegen.ast import float32, real
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE, precedence
from sympy.printing.str import StrPrinter

from ..geometry.series import Precision


def float_literal(value: sp.Rational, precision: Precision) -> str:
    """The shortest decimal that rounds to the nearest double (or float: F suffix)."""
    if precision.bits == 53:
        return repr(float(value))
    from mpmath.libmp import from_rational, to_float
    x = np.float32(to_float(from_rational(int(value.p), int(value.q), 24, "n")))
    return str(x) + "F"                      # correctly rounded to float, not via double


class CPrinter(C99CodePrinter):
    """C99 in double or float; never calls pow, never promotes float to double."""

    def __init__(self, precision: Precision):
        settings = {"type_aliases": {real: float32}} if precision.bits == 24 else {}
        super().__init__({**settings, "math_macros": {}})   # M_PI, M_PI_2 are POSIX, not C99
        self.precision = precision

    def _print_Rational(self, e):            # one correctly rounded literal, no division
        return float_literal(e, self.precision)

    def parenthesize(self, item, level, strict=False):   # a literal needs no parentheses
        if isinstance(item, sp.Rational) and item >= 0:
            return self._print(item)
        return super().parenthesize(item, level, strict)

    def _print_Integer(self, e):             # 2.0F, not 2: the type is explicit
        return float_literal(e, self.precision)

    def _print_Pow(self, e):                 # x*x instead of pow(x, 2)
        b, n = e.args
        base = self.parenthesize(b, sp.printing.precedence.PRECEDENCE["Mul"] + 1)
        one = float_literal(sp.Integer(1), self.precision)
        if n == sp.Rational(1, 2):
            return f"{self._print_Function_name('sqrt')}({self._print(b)})"
        if n == -sp.Rational(1, 2):
            return f"{one}/{self._print_Function_name('sqrt')}({self._print(b)})"
        if n.is_Integer and n > 0:               # parenthesised: it may be a divisor
            return "(" + "*".join([base] * int(n)) + ")" if n > 1 else base
        if n == -1:
            return f"{one}/{base}"
        if n.is_Integer and n < 0:
            return f"{one}/({'*'.join([base] * int(-n))})"
        if n.is_Rational and n.q == 2:           # x^(k/2) = x^((k-1)/2) sqrt(x) (derivatives)
            root = f"{self._print_Function_name('sqrt')}({self._print(b)})"
            text = "*".join([base] * ((abs(n.p) - 1) // 2) + [root])
            return f"({text})" if n > 0 else f"{one}/({text})"
        raise ValueError(f"no C form for the power {e}")

    def _print_Add(self, e, order=None):
        return self.sum(self.terms(e))

    def terms(self, e) -> list:
        """The terms of a sum in printing order: SymPy's, but led by a positive
        term where there is one (b - a, not -a + b: no sign flip to add).
        With three or more terms this regroups the sum (-a - b + c is
        evaluated as (c - a) - b), which may change its rounding."""
        terms = self._as_ordered_terms(e, order=None)
        first = next((t for t in terms if not t.could_extract_minus_sign()), None)
        if first is not None and terms[0].could_extract_minus_sign():
            terms.remove(first)
            terms.insert(0, first)
        return terms

    def sum(self, terms) -> str:
        """The terms (expressions, or printed text) as one sum, in this order."""
        out = []
        for term in terms:
            text = term if isinstance(term, str) else self._print(term)
            sign = "+"
            if text.startswith("-") and not getattr(term, "is_Add", False):
                sign, text = "-", text[1:]
            if not isinstance(term, str) and (precedence(term) < PRECEDENCE["Add"]
                                              or term.is_Add):
                text = f"({text})"
            out += [sign, text]
        return ("-" if out[0] == "-" else "") + " ".join(out[1:])

    def _print_Or(self, e):                  # (a && b) || c: no -Wparentheses warning
        return " || ".join(f"({self._print(a)})" if isinstance(a, sp.And) else self._print(a)
                           for a in e.args)

    def _print_Pi(self, e):                  # M_PI is POSIX, not C99
        return float_literal(sp.Rational(sp.N(sp.pi, 40)), self.precision)

    def _print_zero_if_finite(self, e):      # x - x: 0, or NaN for Inf and NaN
        x = self.parenthesize(e.args[0], precedence(sp.Add(1, 2, evaluate=False)) + 1)
        return f"({x} - {x})"

    def _print_Max(self, e):                 # (a > b ? a : b): one maxsd; fmax is a call
        a, b = (self.parenthesize(x, precedence(e) + 1) for x in e.args)
        return f"({a} > {b} ? {a} : {b})"

    def _print_Min(self, e):                 # (x > k ? k : x): one minsd; a NaN x passes
        x, k = sorted(e.args, key=lambda a: a.is_number)
        x, k = (self.parenthesize(a, precedence(e) + 1) for a in (x, k))
        return f"({x} > {k} ? {k} : {x})"

    def _print_plus_zero(self, e):           # -0 + 0 = +0 in round to nearest
        x = self.parenthesize(e.args[0], precedence(sp.Add(1, 2, evaluate=False)))
        return f"({x} + {float_literal(sp.Integer(0), self.precision)})"

    def _print_copysign(self, e):
        return f"{self._print_Function_name('copysign')}({', '.join(self._print(a) for a in e.args)})"

    def _print_Function_name(self, name: str) -> str:
        return name + ("f" if self.precision.bits == 24 else "")

    def _print_Piecewise(self, e):           # (c ? a : b): the derivative of a min or max
        *cases, (otherwise, _) = e.args
        text = self._print(otherwise)
        for value, cond in reversed(cases):
            text = f"({self._print(cond)} ? {self._print(value)} : {text})"
        return text


class CasadiPrinter(StrPrinter):
    """Python expressions over casadi.SX/MX: ca.sin, ca.if_else, float literals."""

    _functions = {"sin": "ca.sin", "cos": "ca.cos", "atan": "ca.atan", "atan2": "ca.atan2",
                  "copysign": "ca.copysign", "Abs": "ca.fabs",
                  "sqrt": "ca.sqrt", "IfElse": "ca.if_else", "Max": "ca.fmax"}

    def _print_Rational(self, e):
        return repr(float(e))

    def _print_Mul(self, e):                 # a rational factor as one literal: 0.5*x, not x/2
        c, rest = e.as_coeff_Mul()
        if c.is_Rational and not c.is_Integer:
            return f"{self._print(c)}*{self.parenthesize(rest, precedence(e))}"
        return super()._print_Mul(e)

    def _print_Integer(self, e):
        return str(int(e))

    def _print_Pi(self, e):
        return "ca.pi"

    def _print_zero_if_finite(self, e):      # CasADi graphs do not check their inputs
        return "0.0"

    def _print_plus_zero(self, e):           # the sign of a zero does not matter here
        return self._print(e.args[0])

    def _print_Function(self, e):
        name = self._functions.get(type(e).__name__)
        if name is None:
            raise ValueError(f"no CasADi form for {type(e).__name__}")
        return f"{name}({', '.join(self._print(a) for a in e.args)})"

    def _print_Max(self, e):
        return f"ca.fmax({', '.join(self._print(a) for a in e.args)})"

    def _print_Min(self, e):
        return f"ca.fmin({', '.join(self._print(a) for a in e.args)})"

    def _print_Piecewise(self, e):
        *cases, (otherwise, _) = e.args
        text = self._print(otherwise)
        for value, cond in reversed(cases):
            text = f"ca.if_else({self._print(cond)}, {self._print(value)}, {text})"
        return text

    def _print_Pow(self, e):
        b, n = e.args
        if n == sp.Rational(1, 2):
            return f"ca.sqrt({self._print(b)})"
        if n == -sp.Rational(1, 2):
            return f"(1.0/ca.sqrt({self._print(b)}))"
        if n.is_Rational and n.q == 2:
            base = self.parenthesize(b, precedence(e))
            text = "*".join([base] * ((abs(n.p) - 1) // 2) + [f"ca.sqrt({self._print(b)})"])
            return f"({text})" if n > 0 else f"(1.0/({text}))"
        return super()._print_Pow(e)

    def _print_And(self, e):
        args = [self._print(a) for a in e.args]
        out = args[0]
        for a in args[1:]:
            out = f"ca.logic_and({out}, {a})"
        return out

    def _print_Not(self, e):
        return f"ca.logic_not({self._print(e.args[0])})"

    def _print_BooleanTrue(self, e):
        return "1"

    def _print_Relational(self, e):
        return f"({self._print(e.lhs)} {e.rel_op} {self._print(e.rhs)})"
