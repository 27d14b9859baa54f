"""Identities of screws and of the screw axis of a displacement (Chasles,
001 §1.4–1.5, §1.6.2), checked on the emitted blocks of derive/geometry/screw.py."""
from __future__ import annotations

import sympy as sp

from ..geometry import lines, screw, se3
from ..geometry.series import DOUBLE, TARGETS
from . import h, identity, max_error, resolve, taken, unit_vector, unreached
from .lines import C, L1_SYM, at, k, line_of, m
from .se3 import T_SYM, XI, exp_at

S_SYM = sp.Matrix(sp.symbols("s0:3", real=True))
X = sp.Matrix(sp.symbols("x0:3", real=True))      # points
Y = sp.Matrix(sp.symbols("y0:3", real=True))
phi, t = sp.symbols("phi t", real=True)
AXES = [unit_vector(sp.Rational(2, 5), sp.Rational(-1, 3)),
        unit_vector(sp.Rational(-4, 9), sp.Rational(5, 7))]
E = sp.eye(3)


def _to_se3(s, c, angle, slide) -> sp.Matrix:
    block = screw.to_se3(S_SYM, C, phi, t)
    return sp.Matrix(4, 4, list(resolve(block, dict(zip(S_SYM, s)) | dict(zip(C, c))
                                        | {phi: angle, t: slide})))


def _screw_line_residual():
    """screw_from_line(screw_to_line(S)) = S, and the pitch of m s + ε(m s0 + m k s)
    is k (001 eq. 1.31)."""
    L = at(screw.to_line(L1_SYM, DOUBLE), {})
    back = sp.Matrix(screw.from_line(L[:6, 0], L[6], L[7]))
    S = sp.Matrix.vstack(m * AXES[0], m * (C.cross(AXES[0]) + k * AXES[0]))
    pitch = at(screw.pitch(L1_SYM, DOUBLE), dict(zip(L1_SYM, S)))
    return [back - L1_SYM, pitch[0] - k]


def _invariant_axis_residual():
    """For T = screw_to_se3(s, c, 2h, t): [T̂] S = S for the axis S = s + ε c × s
    (001 eq. 1.39), its points slide by t (the corrected eq. 1.43: [R] c + d =
    c + t s), exp(screw_to_twist) = T, and screw_x, _y, _z are the screws about
    the axes through the origin (eq. 1.58–1.59)."""
    out = []
    for s in AXES:
        T = _to_se3(s, C, 2 * h, t)
        S = line_of(C, s)
        moved = sp.Matrix(at(lines.transform(T_SYM, L1_SYM), dict(zip(T_SYM, T)) |
                             dict(zip(L1_SYM, S)))[:, 0])
        xi = sp.Matrix(screw.to_twist(s, C, 2 * h, t))
        out += [moved - S, se3.act(T, C) - (C + t * s), exp_at(list(xi)) - T]
    for i in range(3):
        out.append(sp.Matrix(screw.elementary(i)(2 * h, t)) - _to_se3(E[:, i], [0, 0, 0], 2 * h, t))
    return out


def _motions():
    """(s, c, φ, t) with c ⊥ s: generic, small and tiny φ, φ = 2.5 and near π
    (each diagonal entry the largest), and t = 0."""
    out = []
    p = sp.Matrix([sp.Rational(7, 3), -4, sp.Rational(1, 2)])
    near_pi = [(E[:, j] * sp.Rational(9, 10) + sp.Matrix([1, 1, 1]) / 10,
                sp.pi - sp.Rational(1, 10 ** (2 + j)), 1 - j) for j in range(3)]
    for s, angle, slide in [(AXES[0], sp.Rational(6, 5), sp.Rational(3, 2)),
                            (AXES[1], sp.Rational(1, 1000), -2),
                            (AXES[0], sp.Rational(1, 10**6), 5),
                            (AXES[1], sp.Rational(5, 2), 0)] + near_pi:
        s = s / sp.sqrt((s.T * s)[0])
        out.append((s, p - p.dot(s) * s, angle, slide))
    return out


def _roundtrip_error():
    """se3_to_screw(screw_to_se3(s, c, φ, t)) = (s, c, φ, t), screw_to_se3 of
    it gives T back, and twist_to_screw(screw_to_twist(...)) = (s, c, φ, t), every branch (a pure translation and
    the identity too); in units of u times max(1, |c|, |t|)."""
    worst = 0
    for precision in TARGETS:
        blocks = (screw.from_se3(T_SYM, precision), screw.from_twist(XI, precision))
        reached = {0: [], 1: []}
        pairs = []
        cases = [(s, c, angle, slide, 0) for s, c, angle, slide in _motions()]
        cases += [(E[:, 2] * 0 + sp.Matrix([3, -4, 12]) / 13, sp.zeros(3, 1), 0, 13, 1),
                  (E[:, 2], sp.zeros(3, 1), 0, 0, 2)]
        for s, c, angle, slide, status in cases:
            T = _to_se3(s, c, angle, slide).evalf(60)
            xi = sp.Matrix(screw.to_twist(s, c, angle, slide)).evalf(60)
            want = list(s) + list(c) + [angle, slide, status]
            scale = max(1, max(abs(x) for x in list(c) + [slide]))
            for j, env in enumerate((dict(zip(T_SYM, T)), dict(zip(XI, xi)))):
                got, labels = taken(blocks[j], env)
                reached[j].append(labels)
                pairs.append(([x / scale for x in got], [x / scale for x in want]))
                if j == 0:                   # and back: screw_to_se3(se3_to_screw(T)) = T
                    back = _to_se3(got[:3], got[3:6], got[6], got[7]).evalf(60)
                    pairs.append(([x / scale for x in back], [x / scale for x in T]))
        for j, block in enumerate(blocks):
            if unreached(block, reached[j]):
                raise AssertionError(f"branches not reached: {unreached(block, reached[j])}")
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


def _translation_residual():
    """A translation g(x) = x + t (001 eq. 1.1, se3_act of [[I, t], [0, 1]]) is
    not linear: g(x + y) = g(x) + g(y) − t (eq. 1.2); it keeps distances (eq.
    1.3); and g(x) − x = t, so it fixes no point unless t = 0."""
    d = sp.Matrix(sp.symbols("d0:3", real=True))
    T = se3.homogeneous(E, d)
    gx, gy = se3.act(T, X), se3.act(T, Y)
    return [se3.act(T, X + Y) - (gx + gy - d), _square(gx - gy) - _square(X - Y), gx - X - d]


def _fixed_point_residual():
    """Every displacement is a screw motion T = screw_to_se3(s, c, φ, t)
    (Chasles; se3_to_screw inverts it): for φ = 2h, s·(T x − x) = t for every
    x, so where the translation has a component t along the axis no point is
    fixed ([R − I] x = −d has no solution, 001 eq. 1.23), and with t = 0 each
    point c + λ s of the axis is fixed: a fixed line.  Every displacement is
    an isometry, |T x − T y| = |x − y| (001 §1.2)."""
    lam = sp.Symbol("lambda", real=True)
    out = []
    for s in AXES:
        T = _to_se3(s, C, 2 * h, t)
        Tx = se3.act(T, X)
        out += [s.dot(Tx - X) - t, _square(Tx - se3.act(T, Y)) - _square(X - Y)]
        on_axis = C + lam * s
        out.append(se3.act(_to_se3(s, C, 2 * h, 0), on_axis) - on_axis)
    return out


def _square(v) -> sp.Expr:
    return (v.T * v)[0]


IDENTITIES = (
    identity("screw_line_pitch", "screw_from_line(screw_to_line(S)) = S; the pitch of "
             "m s + ε(m c × s + m k s) is k", "001 eq. 1.31", "exact", _screw_line_residual),
    identity("screw_axis_invariant", "[T̂] S = S, T c = c + t s, exp(screw_to_twist) = "
             "screw_to_se3, screw_x/y/z", "001 eq. 1.39, 1.43, 1.58-1.59", "exact",
             _invariant_axis_residual),
    identity("screw_of_displacement", "se3_to_screw and screw_to_se3 are inverses, "
             "twist_to_screw inverts screw_to_twist, every branch, within 64u", "001 eq. 1.43-1.48",
             "numeric", _roundtrip_error, tol=64),
    identity("translations_eq_1_1_to_1_3", "g(x) = x + t: g(x + y) ≠ g(x) + g(y), "
             "|g(x) − g(y)| = |x − y|, g(x) = x only for t = 0", "001 eq. 1.1-1.3", "exact",
             _translation_residual),
    identity("displacement_fixed_points", "s·(T x − x) = t: no fixed point where the "
             "translation has a part along the axis, a fixed line where not; |T x − T y| = "
             "|x − y|", "001 eq. 1.23, §1.2", "exact", _fixed_point_residual),
)
