"""The Rodrigues (Cayley) vector b = tan(φ/2) s of a rotation by φ about the
unit axis s: Cayley's formula R = (I − B)⁻¹(I + B) and its inverse
B = (R − I)(R + I)⁻¹, B = [b]× (001 eq. 1.14–1.16, 1.51).
"""
from __future__ import annotations


import sympy as sp

from . import so3
from .functions import copysign, zero_if_finite
from .cache import derived
from .piecewise import Block, Let, leaf, select
from .series import Precision

I3 = sp.eye(3)
B_SYM = sp.Matrix(sp.symbols("b0:3", real=True))


def cayley(b) -> sp.Matrix:
    """(I − B)⁻¹(I + B), B = [b]×, by SymPy's matrix algebra (001 eq. 1.16)."""
    B = so3.hat(b)
    return ((I3 - B).inv() * (I3 + B)).applyfunc(sp.factor)


@derived
def coefficients() -> tuple[sp.Expr, sp.Expr]:
    """α, β with (I − B)⁻¹(I + B) = I + α B + β B², read off the antisymmetric
    and the symmetric part of cayley(b) (both are 2/(1 + b·b); an identity
    checks the whole matrix)."""
    M = cayley(B_SYM)
    b0, b1, b2 = B_SYM
    alpha = sp.factor(((M - M.T) / 2)[1, 0] / b2)
    beta = sp.factor(((M + M.T) / 2)[0, 1] / (b0 * b1))
    return alpha, beta


def to_rot(b) -> Block:
    """R = (I − B)⁻¹(I + B), Cayley's formula (001 eq. 1.16, 1.51).

    R = I + k (B + B²), k = 2/(1 + b·b).

    Rodrigues' form (so3.rodrigues) with a = b = k, the α = β of
    coefficients() (an identity checks the emitted matrix against cayley(b)
    and eq. 1.51): one division, and 1 + b·b ≥ 1.
    """
    bb, k = sp.symbols("bb k", real=True)
    alpha, _ = coefficients()
    return so3.rodrigues(b, k, k, bb).after(
        [Let(bb, (sp.Matrix(b).T * sp.Matrix(b))[0]),
         Let(k, alpha.subs(B_SYM[0]**2, bb - B_SYM[1]**2 - B_SYM[2]**2))])


def from_rot(R, precision: Precision) -> Block:
    """b = tan(φ/2) s with [b]× = (R − I)(R + I)⁻¹, the Cayley vector (001 eq. 1.14).

    By branch:

    - φ ≤ 2π/3 (tr R ≥ 0, 1 + tr R ≥ 1): b = vee(R − Rᵀ)/(1 + tr R), as
      vee(R − Rᵀ) = 2 sin φ s and 1 + tr R = 2 (1 + cos φ) (verified);
    - φ > 2π/3: s from the symmetric part of R, as in so3_log (so3.symmetric_axis),
      and tan(φ/2) = (1 − cos φ)/sin φ with 2 sin φ = vee(R − Rᵀ)·s (signed):
      b = 2 (1 − cos φ) s / (vee(R − Rᵀ)·s).  Near π the axis keeps its
      accuracy and |b| = tan(φ/2) its relative accuracy u/(π − φ), which is
      all that the rounding of R leaves of it.

    Status 1 where |b| would exceed 1/u (u the unit roundoff), φ within about
    2u of π (R + I singular to working precision): then b is the unit axis s
    (b itself is infinite along s), its sign that of vee(R − Rᵀ)·s.
    """
    c1, c1p, c, omc, sv, svp = sp.symbols("one_plus_trace one_plus_trace_pos cos_theta "
                                          "one_minus_cos twice_sin twice_sin_pos", real=True)
    v2 = so3.vee(R - R.T)
    n_lets, r, rho = so3.symmetric_axis(R, c, omc)
    n = r * rho
    regular = leaf(tuple(e / c1p + zero_if_finite(c1) for e in v2) + (0,),
                   lets=[Let(c1p, c1, safe=sp.Integer(1))])
    tangent = leaf(tuple(2 * omc / svp * e + zero_if_finite(sv) for e in n) + (0,),
                   lets=[Let(svp, sv, safe=sp.Integer(1))])
    axis = leaf(tuple(copysign(1, sv) * e + zero_if_finite(sv) for e in n) + (1,))
    beyond = select(
        (sp.Abs(sv) > 2 * precision.unit_roundoff * omc, tangent,
         "b = 2 (1 - cos phi) s / (vee(R - R^T) . s)"),
        (sp.true, axis, "|b| >= 1/u: the unit axis, status 1"),
        lets=[Let(c, so3.half(c1) - 1), Let(omc, 1 - c, safe=sp.Integer(2))] + n_lets
        + [Let(sv, sp.Mul(rho, (v2.T * r)[0], evaluate=False))])
    return select(
        (c1 >= 1, regular, "phi <= 2pi/3: b = vee(R - R^T)/(1 + tr R)"),
        (sp.true, beyond, "phi > 2pi/3: the axis from the symmetric part"),
        lets=[Let(c1, 1 + R.trace())])


def to_quat(b) -> Block:
    """q = (1, b)/√(1 + b·b), the unit quaternion of b, w > 0 (001 eq. 1.52).

    b = v/w and |q| = 1 (verified)."""
    bb, r = sp.symbols("bb r", real=True)
    b = sp.Matrix(b)
    return leaf((r,) + tuple(r * e for e in b),
                lets=[Let(bb, (b.T * b)[0]), Let(r, 1 / sp.sqrt(1 + bb))])


def from_quat(q, precision: Precision) -> Block:
    """b = v/w, the Cayley vector of any q = (w, v) with w ≠ 0 (001 eq. 1.52).

    Taken where |w| > u (|x| + |y| + |z|), u the unit roundoff, which keeps
    |b| < 1/u, and |w| is a normal number (1/w finite); otherwise (a half
    turn to working precision, or a q below normal size) status 1 and b
    the unit axis v/|v| with the sign of w, |v| read as √max(v·v, smallest
    normal number): q = 0 gives b = 0.
    """
    w, vv, wp = sp.symbols("w vv w_pos", real=True)
    v = sp.Matrix(q[1:])
    regular = leaf(tuple(e / wp + zero_if_finite(w) for e in v) + (0,),
                   lets=[Let(wp, w, safe=sp.Integer(1))])
    axis = leaf(tuple(copysign(1, w) * e / sp.sqrt(sp.Max(vv, precision.tiny))
                      + zero_if_finite(w) for e in v) + (1,),
                lets=[Let(vv, (v.T * v)[0])])
    return select(
        (sp.Abs(w) > sp.Max(precision.unit_roundoff * sum(sp.Abs(e) for e in v), precision.tiny),
         regular, "b = v/w"),
        (sp.true, axis, "|b| >= 1/u: the unit axis, status 1"),
        lets=[Let(w, q[0])])
