"""Screws and the screw axis of a displacement (001 §1.4, §1.5, §1.6.2).

A screw S = v + ε w = m s + ε (m s0 + m k s): magnitude m, pitch k, axis the
line (s, s0) (001 eq. 1.31).  By Chasles' theorem (001 §1.5) every displacement
X = R x + d is a screw motion: the rotation by φ ∈ [0, π] about the line
through c along the unit s, and the slide t along it,
    T x = R (x − c) + c + t s,   i.e.   d = (I − R) c + t s.
Its twist (conventions.md: ξ = (v, ω), exp(ξ) = T) is ω = φ s, v = φ c × s + t s:
φ times the screw (s, c × s) of pitch t/φ, with direction and moment swapped
into (ω, v).
"""
from __future__ import annotations

import sympy as sp

from . import se3, so3
from .lines import axis, unit_or_status, zeros
from .se3 import named
from .piecewise import Block, Choose, Let, flat, leaf, select
from .series import Precision

HALF = sp.Rational(1, 2)


def pitch(S, precision: Precision) -> Block:
    """The pitch k = v·w/(v·v) of the screw S = v + ε w (001 eq. 1.31).

    0 and status 1 where v = 0 (an infinite pitch)."""
    v, w = sp.Matrix(S[:3]), sp.Matrix(S[3:])
    return unit_or_status(v, lambda r, n2: leaf((v.dot(w) / n2,)), zeros(1, w), precision)


def from_line(L, m, k) -> tuple:
    """The screw S = m s + ε (m s0 + m k s) on the line L = (s, s0) (001 eq. 1.31).

    L is used as given."""
    s, s0 = sp.Matrix(L[:3]), sp.Matrix(L[3:])
    return flat(m * s) + flat(m * (s0 + k * s))


def to_line(S, precision: Precision) -> Block:
    """The line L, magnitude m and pitch k of the screw S (001 eq. 1.31).

    S = m s + ε (m s0 + m k s): m = |v|, k the pitch, L = (s, s0) the line of
    the axis (as line_normalize); 0 and status 1 where v = 0."""
    v, w = sp.Matrix(S[:3]), sp.Matrix(S[3:])
    return unit_or_status(v, axis(v, w, lambda s, s0, m, k: flat(s) + flat(s0) + (m, k)),
                          zeros(8, w), precision)


def _screw(w, d, theta2, point, slide, precision: Precision) -> Block:
    """(s, c, φ, t, status) from the rotation vector w = φ s, θ² = |w|² and the
    translation d.  Where |w|² ≥ tiny: φ = θ, s = w/θ, c = point(θ²) and
    t = slide(1/θ).  Else a pure translation (status 1: s = d/|d|, c = 0,
    φ = 0, t = |d|) or the identity (status 2: s = (0, 0, 1), c = 0, φ = 0,
    t = 0)."""
    theta2p, theta, inv = sp.symbols("theta2_pos theta inv_theta", real=True)
    rotation = leaf(flat(w * inv) + tuple(point(theta2p)) + (theta, slide(inv), 0), lets=[
        Let(theta2p, theta2, safe=sp.Integer(1)), Let(theta, sp.sqrt(theta2p)),
        Let(inv, 1 / theta)])
    translation = unit_or_status(
        d, lambda r, n2: leaf(flat(r * d) + (0, 0, 0, 0, n2 * r)),
        (0, 0, 1, 0, 0, 0, 0, 0), precision, name="d2",
        labels=("no translation either: the identity, status 2",
                "a pure translation, status 1")).map(
        lambda res: tuple(res[:-1]) + (res[-1] + 1,))
    return select(
        (theta2 < precision.tiny, translation, "no rotation: status 1 or 2"),
        (sp.true, rotation, "rotation"),
        lets=[Let(theta2, w.dot(w))])


def from_se3(T, precision: Precision) -> Block:
    """The screw axis (s, c), angle φ and slide t of T, by Chasles' theorem (001 §1.5).

    s is unit, c the point of the axis closest to the origin, φ ∈ [0, π].
    (φ, s) from ω = log(R) (as so3_log, with k = (φ/2) cot(φ/2)),
    t = s·d, and c from [R] c + d = c + t s (the corrected eq. 1.43), the
    corrected eq. 1.47 with b = tan(φ/2) s:
        c = ½ (cot(φ/2) s × d + d − (s·d) s) = (k ω × d + ½ (θ² d − (ω·d) ω))/θ²,
    finite up to φ = π (k = 0 there: c = ½ d across s).  At φ = π exactly,
    (s, t) or (−s, −t), as the log's ω or −ω.
    """
    return from_log(so3.log_with_cot(se3.rotation(T), precision), se3.translation(T), precision)


def from_log(log_with_cot: Block, d, precision: Precision) -> Block:
    """(s, c, φ, t, status) of the motion with translation d whose rotation's
    (ω, k = (φ/2) cot(φ/2)) the block log_with_cot gives (from_se3)."""
    w, k = named("w"), sp.Symbol("half_cot", real=True)
    theta2, wd = sp.symbols("theta2 wd", real=True)
    return _screw(w, d, theta2, lambda th2: (k * w.cross(d) + HALF * (th2 * d - wd * w)) / th2,
                  lambda inv: wd * inv, precision).after(
        [Choose(tuple(w) + (k,), log_with_cot), Let(wd, w.dot(d))])


def from_twist(xi, precision: Precision) -> Block:
    """The screw motion (s, c, φ, t) of the twist ξ = (v, ω) (001 eq. 1.32).

    φ = |ω|, s = ω/φ, t = v·s and c = ω × v/|ω|² (eq. 1.32 for the screw
    ω + ε v); φ may exceed π.  With
    ξ = se3_log(T) it is the screw axis of T (se3_to_screw)."""
    v, w = se3.twist(xi)
    theta2, wv = sp.symbols("theta2 wv", real=True)
    return _screw(w, v, theta2, lambda th2: w.cross(v) / th2, lambda inv: wv * inv,
                  precision).after([Let(wv, w.dot(v))])


def to_twist(s, c, phi, t) -> tuple:
    """The twist ξ = (φ c × s + t s, φ s) of the screw motion (000 §3).

    se3_exp(ξ) = screw_to_se3(s, c, φ, t) (verified); its pitch is t/φ."""
    s, c = sp.Matrix(s), sp.Matrix(c)
    return flat(phi * c.cross(s) + t * s) + flat(phi * s)


def to_se3(s, c, phi, t) -> Block:
    """The screw motion by φ about the axis through c along s, and the slide t (001 §1.5).

    T x = R (x − c) + c + t s:
    R = I + sin φ [s]× + (1 − cos φ) [s]×² (s taken as unit), and
    d = (I − R) c + t s = t s − sin φ u − (1 − cos φ) s × u with u = s × c
    (no cancellation for small φ); 1 − cos φ = 2 sin²(φ/2)."""
    s, c = sp.Matrix(s), sp.Matrix(c)
    a, b, sh, ss = sp.symbols("sin_phi one_minus_cos sin_half ss", real=True)
    u = named("u")
    R = so3.rodrigues(s, a, b, ss, name="s_s")
    d = t * s - a * u - b * s.cross(u)
    lets = [Let(sh, sp.sin(phi / 2)), Let(a, 2 * sh * sp.cos(phi / 2)), Let(b, 2 * sh**2),
            Let(ss, s.dot(s))] + [Let(u[i], e) for i, e in enumerate(s.cross(c))]
    return leaf(flat(se3.homogeneous(sp.Matrix(3, 3, R.result), d)), lets=lets + list(R.lets))


def elementary(axis_index: int):
    """The screw displacement about the x, y or z axis through the origin by
    φ with the slide t along it (001 eq. 1.58–1.59)."""
    def screw(phi, t) -> sp.Matrix:
        c, s = sp.cos(phi), sp.sin(phi)
        R = [sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
             sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
             sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])][axis_index]
        d = sp.zeros(3, 1)
        d[axis_index] = t
        return se3.homogeneous(R, d)
    screw.__doc__ = (f"[{'XYZ'[axis_index]}(φ, t)], the rotation by φ about the "
                     f"{'xyz'[axis_index]} axis and the slide t along it (001 eq. 1.58–1.59).")
    return screw
