"""Modified Rodrigues parameters σ = tan(φ/4) s of a rotation by φ about the
unit axis s: the stereographic projection of the unit quaternions from
(−1, 0, 0, 0), σ = v/(1 + w) for q = (w, v) (the spacecraft attitude
standard).  q and −q give σ and its shadow −σ/|σ|², one rotation; the
functions that choose take the set with |σ| ≤ 1 (w ≥ 0).

Conventions as quat.py: q = (w, x, y, z), R(q) of 001 eq. 1.53.
"""
from __future__ import annotations

import sympy as sp

from . import quat, so3
from .functions import copysign, zero_if_finite
from .piecewise import Block, Let, leaf
from .series import Precision

SIGMA = sp.Matrix(sp.symbols("sigma0:3", real=True))


def to_quat(sigma) -> Block:
    """q(σ) = (1 − |σ|², 2σ)/(1 + |σ|²), the unit quaternion of σ.

    Written w = k − 1, v = k σ with k = 2/(1 + |σ|²) (one division): w ≥ 0
    exactly where |σ| ≤ 1; a shadow σ gives the w < 0 quaternion of the
    same rotation, as the formula does.
    """
    ss, k = sp.symbols("ss k", real=True)
    s = sp.Matrix(sigma)
    return leaf((k - 1,) + tuple(k * e for e in s),
                lets=[Let(ss, (s.T * s)[0]), Let(k, 2 / (1 + ss))])


def to_rot(sigma) -> Block:
    """R(σ) = I + 4 (1 − |σ|²)/(1 + |σ|²)² [σ]× + 8/(1 + |σ|²)² [σ]×².

    R(q) = I + 2w [u]× + 2 [u]×² of the unit q = (w, u) = to_quat(σ)
    (so3.rodrigues, a = 2w, b = 2): u = k σ stays below 1 however large σ
    is, and w = k − 1."""
    ss, k, w, uu = sp.symbols("ss k w uu", real=True)
    s = sp.Matrix(sigma)
    u = sp.Matrix(sp.symbols("u0:3", real=True))
    return so3.rodrigues(u, 2 * w, 2, uu).after(
        [Let(ss, (s.T * s)[0]), Let(k, 2 / (1 + ss)), Let(w, k - 1)]
        + [Let(u[i], k * s[i]) for i in range(3)] + [Let(uu, (u.T * u)[0])])


def from_quat(q, precision: Precision) -> Block:
    """σ(q) = v/(|q| + w) for any q = (w, v) ≠ 0, in the set |σ| ≤ 1.

    For w < 0 the σ of −q (the same rotation): σ = k v, k = sign(w)/(|q| + |w|),
    a sum of non-negative terms below the line; the sign that of w (+0 or −0)
    at a half turn, where |σ| = 1.  |q| reads max(|q|², smallest normal
    number), as quat_to_rot: q = 0 gives σ = 0.  An infinite entry makes
    d infinite and σ NaN (zero_if_finite), not 0.
    """
    n2, d, k = sp.symbols("n2 d k", real=True)
    w = q[0]
    return leaf(tuple(k * e + zero_if_finite(d) for e in quat.vector_part(q)), lets=[
        Let(n2, sum(c**2 for c in q)), Let(d, sp.sqrt(sp.Max(n2, precision.tiny)) + sp.Abs(w)),
        Let(k, copysign(1, w) / d)])


def from_rot(R, precision: Precision) -> Block:
    """σ(R) = tan(φ/4) s, |σ| ≤ 1: σ = v/(1 + w) of q = rot_to_quat(R), w ≥ 0.

    1 + w ≥ 1: no cancellation, no branch beyond rot_to_quat's.  At a
    rotation by π, |σ| = 1 and either sign, as rot_to_quat's."""
    def sigma(q):
        d = sp.Symbol("d", real=True)
        return leaf(tuple(e / d + zero_if_finite(d) for e in q[1:]), lets=[Let(d, 1 + q[0])])
    return quat.from_rot(R, precision).map(sigma)
