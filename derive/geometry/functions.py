"""Functions SymPy lacks that the emitted code uses."""
import sympy as sp


class copysign(sp.Function):
    """|x| with the sign of y (C99 copysign, casadi.copysign); +0 counts as positive."""
    nargs = 2
    is_real = True

    @classmethod
    def eval(cls, x, y):
        if x.is_number and y.is_number and y.is_comparable:
            return sp.Abs(x) if y >= 0 else -sp.Abs(x)
        return None

    def fdiff(self, argindex=1):             # d/dx = sign(x) sign(y); d/dy = 0 (y != 0)
        x, y = self.args
        return copysign(1, x) * copysign(1, y) if argindex == 1 else sp.Integer(0)


class plus_zero(sp.Function):
    """x + 0: −0 becomes +0 (so that atan2(−0, −1) gives π, not −π).  C
    prints it as (x + 0.0); CasADi as x."""
    nargs = 1
    is_real = True

    @classmethod
    def eval(cls, x):
        if x.is_number:                      # SymPy has no −0
            return x
        return None

    def fdiff(self, argindex=1):
        return sp.Integer(1)


class zero_if_finite(sp.Function):
    """0 for finite x, NaN for ±Inf or NaN: added to a result that would
    otherwise hide a non-finite input.  C prints it as (x - x); CasADi as 0."""
    nargs = 1
    is_real = True

    @classmethod
    def eval(cls, x):
        if x.is_number and x.is_finite:
            return sp.Integer(0)
        return None

    def fdiff(self, argindex=1):
        return sp.Integer(0)
