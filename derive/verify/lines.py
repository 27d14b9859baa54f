"""Identities of Plücker lines and dual vectors (001 §1.4), checked on the
emitted blocks of derive/geometry/lines.py."""
from __future__ import annotations

import sympy as sp

from ..geometry import lines, se3
from ..geometry.series import DOUBLE, TARGETS
from . import identity, max_error, resolve, taken, unit_vector, unreached
from .se3 import rational_rotation

P, Q, C = (sp.Matrix(sp.symbols(f"{x}0:3", real=True)) for x in "pqc")
L1_SYM, L2_SYM = (sp.Matrix(sp.symbols(f"{x}0:6", real=True)) for x in ("A", "B"))
T_SYM = sp.Matrix(4, 4, sp.symbols("T0:16", real=True))
lam, a, m, k = sp.symbols("lambda a m k", real=True)
S1 = unit_vector(sp.Rational(1, 3), sp.Rational(-2, 7))
S2 = unit_vector(sp.Rational(-3, 5), sp.Rational(1, 4))
RIGID = [se3.homogeneous(rational_rotation(q), sp.Matrix(d)) for q, d in
         (((1, 2, -3, 4), (3, -7, sp.Rational(1, 2))), ((2, -1, 1, 3), (-1, 4, 2)))]


def regular(label: str) -> bool:
    return "status" not in label and label != "parallel"


def at(block, values: dict, pick=regular) -> sp.Matrix:
    return resolve(block, values, pick)


def line_of(c, s) -> sp.Matrix:
    """(s, c × s), eq. 1.25."""
    return sp.Matrix.vstack(sp.Matrix(s), sp.Matrix(c).cross(sp.Matrix(s)))


def _points_residual():
    """The line through p and q contains p, q and every point p + λ(q − p): its
    moment is x × s for each (001 eq. 1.35); closest_point gives the foot of the
    origin on it (eq. 1.32): on the line, across s.  Both branches: the moment
    formed from p and from q."""
    out = []
    for base in ("|p|", "|q|"):
        L = at(lines.from_points(P, Q, DOUBLE), {},
               lambda label: regular(label) and not label.startswith(("|p|", "|q|"))
               or label.startswith(base))[:6, 0]
        s, s0 = L[:3, 0], L[3:, 0]
        c = at(lines.closest_point(L1_SYM, DOUBLE), dict(zip(L1_SYM, L)))[:3, 0]
        out += [s0 - X.cross(s) for X in (P, Q, P + lam * (Q - P))] + [
            (c - P).cross(Q - P), c.dot(Q - P), (s.T * s)[0] - 1]
    return out


def _normalize_residual():
    """normalize(m s + ε (m s0 + m k s)) = (s, s0) and the screw's pitch is
    k, for a unit s and s0 = c × s, m > 0 (001 eq. 1.31)."""
    mp_ = sp.Symbol("m", positive=True)
    S = sp.Matrix.vstack(mp_ * S1, mp_ * (C.cross(S1) + k * S1))
    got = at(lines.normalize(L1_SYM, DOUBLE), dict(zip(L1_SYM, S)))[:6, 0]
    return [got - line_of(C, S1)]


def _two_lines():
    """L1 through c along S1 and L2 through c + a n along S2, n = S1 × S2/|S1 × S2|:
    their common normal is the line through c along n, at distance a."""
    x = S1.cross(S2)
    n = x / sp.sqrt((x.T * x)[0])
    return line_of(C, S1), line_of(C + a * n, S2), n


def _dual_products_residual():
    """L1·L2 = cos α − ε a sin α (001 eq. 1.29) and L1 × L2 = (sin α + ε a cos α) N
    (eq. 1.30) for lines at the angle α and the distance a of their common
    normal N, which common_normal finds with its feet."""
    L1, L2, n = _two_lines()
    cos_a, sin_a = S1.dot(S2), sp.sqrt((S1.cross(S2).T * S1.cross(S2))[0])
    N = line_of(C, n)
    env = dict(zip(L1_SYM, L1)) | dict(zip(L2_SYM, L2))
    dot = sp.Matrix(lines.dual_dot(L1, L2))
    cross = sp.Matrix(lines.dual_cross(L1, L2))
    normal = at(lines.common_normal(L1_SYM, L2_SYM, DOUBLE), env)
    return [dot - sp.Matrix([cos_a, -a * sin_a]),
            cross - sp.Matrix.vstack(sin_a * N[:3, 0], sin_a * N[3:, 0] + a * cos_a * n),
            normal[:6, 0] - N, normal[6:9, 0] - C, normal[9:12, 0] - (C + a * n)]


def _transform_residual():
    """line_transform is the dual orthogonal matrix [R] + ε [D][R] (001 eq.
    1.36–1.38); for rigid T it maps the line through p, q to that through
    T p, T q, and transforming by B then A is transforming by A B."""
    got = sp.Matrix(at(lines.transform(T_SYM, L1_SYM), {})[:, 0])
    R, RD = lines.dual_matrix(T_SYM)
    s, s0 = lines.parts(L1_SYM)
    out = [got - sp.Matrix.vstack(R * s, R * s0 + RD * s)]
    A, B = RIGID
    line = line_of(P, S1)

    def moved(T, L):
        return sp.Matrix(at(lines.transform(T_SYM, L1_SYM), dict(zip(T_SYM, T)) |
                            dict(zip(L1_SYM, L)))[:, 0])
    ends = [se3.act(A, X) for X in (P, P + S1)]
    out += [moved(A, line) - line_of(ends[0], ends[1] - ends[0]),
            moved(A, moved(B, line)) - moved(A * B, line)]
    return out


def _numeric_error():
    """line_distance and line_angle against |a| and α for _two_lines at a
    rational point, and the parallel and coincident cases of the distance
    and the common normal (every branch), in units of u."""
    worst = 0
    L1, L2, n = _two_lines()
    alpha = sp.acos(S1.dot(S2))
    for precision in TARGETS:
        reached = []
        u = precision.unit_roundoff
        dist, ang = lines.distance(L1_SYM, L2_SYM, precision), lines.angle(L1_SYM, L2_SYM, precision)
        normal = lines.common_normal(L1_SYM, L2_SYM, precision)
        c0 = sp.Matrix([2, -1, sp.Rational(1, 2)])
        sub = {C[0]: c0[0], C[1]: c0[1], C[2]: c0[2], a: sp.Rational(-3, 2)}
        A, B = L1.subs(sub), L2.subs(sub)
        offset = sp.Matrix([0, 0, 3]).cross(S1)         # across S1, length 3 |e_z × S1|
        cases = [(A, B, abs(sub[a]), alpha),
                 (A, line_of(c0 + offset, -2 * S1), sp.sqrt((offset.T * offset)[0]), sp.pi),
                 (A, A, 0, 0)]
        pairs = []
        for X, Y, d_want, a_want in cases:
            env = dict(zip(L1_SYM, X)) | dict(zip(L2_SYM, Y))
            d, labels = taken(dist, env)
            reached.append(labels)
            normal_value, normal_labels = taken(normal, env)
            reached.append(normal_labels)
            feet = sp.Matrix(normal_value[6:9]) - sp.Matrix(normal_value[9:12])
            pairs += [(d, [d_want]), (ang.evaluate(env), [a_want]),
                      ([sp.sqrt((feet.T * feet)[0])], [d_want])]
        for block in (dist, normal):
            if unreached(block, reached):
                raise AssertionError(f"branches not reached: {unreached(block, reached)}")
        worst = max(worst, max_error(pairs) / (16 * u))
    return worst


IDENTITIES = (
    identity("line_through_points", "p × s = q × s = (p + λ(q − p)) × s = s0; c = v × w/v·v "
             "is the foot of the origin", "001 eq. 1.25, 1.32, 1.35", "exact", _points_residual),
    identity("line_normalize_drops_pitch", "normalize(m s + ε(m c × s + m k s)) = s + ε c × s",
             "001 eq. 1.31", "exact", _normalize_residual),
    identity("line_dual_products", "L1·L2 = cos α − ε a sin α, L1 × L2 = (sin α + ε a cos α) N, "
             "N and its feet from common_normal", "001 eq. 1.29-1.30", "exact",
             _dual_products_residual),
    identity("line_transform_dual_matrix", "([R] + ε[D][R]) L moves lines as T moves points, "
             "and composes like T", "001 eq. 1.36-1.38", "exact", _transform_residual),
    identity("line_distance_angle", "distance |a| and angle α of two lines, parallel and "
             "coincident lines too, within 16u", "001 eq. 1.29", "numeric", _numeric_error, tol=1),
)
