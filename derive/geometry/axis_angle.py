"""Axis and angle: the rotation by an angle about an axis, and back
(001 §1.3.2, §1.6.1), through so3.exp and so3.log."""
from __future__ import annotations

import sympy as sp

from . import so3
from .functions import zero_if_finite
from .piecewise import Block, Let, flat, leaf, select
from .series import Precision


def to_rot(axis, angle, precision: Precision) -> Block:
    """R = exp(angle · axis/|axis|), the rotation about any axis ≠ 0 (000 §1.2).

    so3_exp of the rotation vector; the axis need not be unit.

    Status 1 for a zero axis (|axis|² below the smallest normal number):
    R = I.
    """
    n2, n2p, k = sp.symbols("n2 n2_pos k", real=True)
    w = sp.Matrix(sp.symbols("w0:3", real=True))
    rotation = so3.exp(w, precision).after(
        [Let(n2p, n2, safe=sp.Integer(1)), Let(k, angle / sp.sqrt(n2p))]
        + [Let(w[i], k * axis[i]) for i in range(3)]).map(lambda R: tuple(R) + (0,))
    return select(
        (n2 < precision.tiny, leaf(tuple(e + zero_if_finite(angle) for e in flat(sp.eye(3)))
                                   + (1,)), "zero axis: R = I, status 1"),
        (sp.true, rotation, "exp(angle axis/|axis|)"),
        lets=[Let(n2, (sp.Matrix(axis).T * sp.Matrix(axis))[0])])


def from_rot(R, precision: Precision) -> Block:
    """The unit axis and the angle in [0, π] of a rotation matrix (000 §1.3).

    ω = log(R) (so3_log), angle = |ω|, axis = ω/|ω|.  At the identity (|ω|² below the smallest
    normal number) the axis is (1, 0, 0) and the angle 0; at π, either of
    ±axis."""
    d2, d2p = sp.symbols("d2 d2_pos", real=True)

    def split(w):
        return select(
            (d2 < precision.tiny, leaf((1, 0, 0, 0)), "identity: axis (1, 0, 0), angle 0"),
            (sp.true, leaf(tuple(e / sp.sqrt(d2p) for e in w) + (sp.sqrt(d2p),),
                           lets=[Let(d2p, d2, safe=sp.Integer(1))]), "axis w/|w|, angle |w|"),
            lets=[Let(d2, sum(e**2 for e in w))])
    return so3.log(R, precision).map(split)
