"""Identities of the Euler parameters, quaternions q = (c0, c1, c2, c3) =
(w, x, y, z) (001 §1.6.1, eq. 1.52-1.53), checked on the expressions that are
emitted: the branches of derive/geometry/quat.py."""
from __future__ import annotations

import random

import sympy as sp

from ..geometry import quat
from ..geometry.so3 import hat as so3_hat
from ..geometry.series import PRECISIONS, TARGETS
from . import h, identity, max_error, resolve, taken, unit_vector, unreached
from .so3 import R_SYM, W_SYM, closed_form, exp_closed, rotation_vectors
from .so3 import n as AXIS

C = sp.Matrix(sp.symbols("c0:4", real=True))      # a quaternion, the c_i of eq. 1.52
P = sp.Matrix(sp.symbols("p0:4", real=True))      # another
Q_IN = sp.Matrix(sp.symbols("Q0:4", real=True))   # the input symbols of the functions
P_IN = sp.Matrix(sp.symbols("P0:4", real=True))
X = sp.Matrix(sp.symbols("x0:3", real=True))      # a point
TAU = sp.Symbol("tau", real=True)                 # the parameter of slerp
k = sp.Symbol("k", positive=True)
I3 = sp.eye(3)
E = [I3[:, j] for j in range(3)]


def eq_1_53(c) -> sp.Matrix:
    """The rotation matrix of the Euler parameters, typed from 001 eq. 1.53."""
    c0, c1, c2, c3 = c
    return sp.Matrix([
        [c0**2 + c1**2 - c2**2 - c3**2, 2 * (c1 * c2 - c0 * c3), 2 * (c1 * c3 + c0 * c2)],
        [2 * (c1 * c2 + c0 * c3), c0**2 - c1**2 + c2**2 - c3**2, 2 * (c2 * c3 - c0 * c1)],
        [2 * (c1 * c3 - c0 * c2), 2 * (c2 * c3 + c0 * c1), c0**2 - c1**2 - c2**2 + c3**2],
    ]) / (c0**2 + c1**2 + c2**2 + c3**2)


def nonzero(label: str) -> bool:
    """Pick the branches for q ≠ 0."""
    return not label.startswith("q = 0")


def normal(e):
    """e with max(|q|², smallest normal) read as |q|²: q of normal size."""
    return sp.sympify(e).replace(sp.Max, lambda *args: next(a for a in args if not a.is_number))


def rot(q, precision=PRECISIONS[0]) -> sp.Matrix:
    """The emitted quat_to_rot for q ≠ 0 of normal size, at q, as a 3×3 matrix."""
    return sp.Matrix(3, 3, [normal(e) for e in resolve(quat.to_rot(Q_IN, precision),
                                                       dict(zip(Q_IN, q)), pick=nonzero)])


def exp_closed_quat(axis, angle=2 * h) -> sp.Matrix:
    """The emitted closed-form branch of quat_exp at ω = angle · axis."""
    return resolve(quat.exp(W_SYM, PRECISIONS[0]), dict(zip(W_SYM, angle * axis)),
                   pick=closed_form)


def n2(q):
    return sum(e**2 for e in q)


# Rational points: of the quaternions, and of the sphere for rotation axes.
Q_AT = [sp.Matrix([3, -1, 2, 5]), sp.Matrix([sp.Rational(1, 2), 7, -3, 1])]
AXES_AT = [unit_vector(sp.Rational(3, 7), sp.Rational(-2, 5)),
           unit_vector(sp.Rational(-5, 11), sp.Rational(1, 3)),
           unit_vector(sp.Rational(2, 1), sp.Rational(9, 4))]


def _homomorphism_residual():
    """R(pq) = R(p) R(q) for symbolic p and q: with R(c) = M(c)/|c|² (M the
    polynomial numerator of the emitted quat_to_rot) and |pq|² = |p|² |q|²,
    it is M(pq) = M(p) M(q), a polynomial identity (the rational functions
    took 2 s to cancel)."""
    M = (rot(C) * n2(C)).applyfunc(sp.cancel)

    def numerator(x):
        return M.xreplace(dict(zip(C, x)))
    Q = sp.Matrix(sp.symbols("q0:4", real=True))
    return [sp.expand(n2(quat.mul(P, Q)) - n2(P) * n2(Q)),
            (numerator(quat.mul(P, Q)) - numerator(P) * numerator(Q)).applyfunc(sp.expand)]


def _euler_parameters_residual():
    """exp(φ s), φ = 2h: (c1, c2, c3) = cos(φ/2) b with b = tan(φ/2) s, and
    c0 = cos(φ/2) (eq. 1.52), for the symbolic axis s."""
    c = exp_closed_quat(AXIS)
    b = sp.sin(h) / sp.cos(h) * AXIS
    return [c[0] - sp.cos(h), quat.vector_part(c) - sp.cos(h) * b,
            quat.vector_part(c) - sp.sin(h) * AXIS]


def _products_residual():
    """4 q_i q_j from products() at R = R(q), which for |q| = 1 is 4 q_i q_j;
    for any q ≠ 0, R(q) = R(q/|q|) gives 4 q_i q_j / |q|²."""
    P4, Rsym = quat.products()
    env = dict(zip(Rsym, rot(C)))
    return [P4[i][j].xreplace(env) - 4 * C[i] * C[j] / n2(C) for i in range(4) for j in range(4)]


def _margin(relation, holds: bool):
    """m with m ≥ 0 wherever `relation` holds (or, holds=False, fails)."""
    if isinstance(relation, (sp.GreaterThan, sp.StrictGreaterThan)):
        m = relation.lhs - relation.rhs
    elif isinstance(relation, (sp.LessThan, sp.StrictLessThan)):
        m = relation.rhs - relation.lhs
    else:
        raise AssertionError(f"a branch condition other than a comparison: {relation}")
    return m if holds else -m


def _paths(block, margins=(), lets=()):
    """(margins, lets, result) on every way through the block: the margins of
    the conditions that hold there, those of the earlier branches negated."""
    lets = lets + block.lets
    if block.result is not None:
        yield margins, lets, block.result
        return
    failed = ()
    for b in block.branches:
        here = () if b.condition is sp.true else (_margin(b.condition, True),)
        yield from _paths(b.body, margins + failed + here, lets)
        failed += () if b.condition is sp.true else (_margin(b.condition, False),)


def _pivot_residual():
    """On the way to each branch of rot_to_quat, at R = R(q): t = 4 q_k²/|q|²
    for its pivot k, and t − 1 is the sum of the margins of the conditions on
    the way (each ≥ 0 there), so that |q_k| ≥ |q|/2."""
    R = rot(C)
    t, s = sp.symbols("t s", real=True)           # from_rot's: q_k = t s
    out, pivots = [], set()
    block = quat.from_rot(R_SYM, PRECISIONS[0])
    for margins, lets, result in _paths(block):
        env = dict(zip(R_SYM, R))
        for let in lets:
            env[let.symbol] = sp.sympify(let.value).xreplace(env)
        k = list(result).index(t * s)
        pivots.add(k)
        out.append(sp.cancel(env[t] - 4 * C[k]**2 / n2(C)))
        out.append(sp.cancel(env[t] - 1 - sum(m.xreplace(env) for m in margins)))
    if pivots != {0, 1, 2, 3}:
        return [sp.Symbol(f"pivots_{sorted(pivots)}_not_all_four")]
    return out


def unit_quaternion(v):
    """A rational unit quaternion, the inverse stereographic image of v ∈ Q³."""
    d = 1 + sum(e**2 for e in v)
    return sp.Matrix([1 - sum(e**2 for e in v)] + [2 * e for e in v]) / d


def _rot_to_quat_error():
    """rot_to_quat(quat_to_rot(q)) = ± q/|q| with w ≥ 0, q with each component
    the largest (and w < 0, and w = 0 where the sign is either), every branch."""
    rng = random.Random(3)
    qs = []
    for kk in range(4):
        for sign in (1, -1):
            q = [sp.Rational(rng.randint(-999, 999), 1000) for _ in range(4)]
            q[kk] = sign * (max(abs(e) for e in q) + sp.Rational(rng.randint(1, 999), 1000))
            if kk and sign < 0:
                q[0] = -abs(q[0])           # w < 0 with x, y or z the largest
            qs.append(sp.Matrix(q))
    qs += [sp.Matrix([0, 1, -2, 3]), sp.Matrix([1, 1, 1, 1]),   # w = 0; all four equal
           sp.Matrix([sp.Rational(-1, 10**6), 5, 1, 2])]
    worst = 0
    for precision in TARGETS:
        block, reached, pairs = quat.from_rot(R_SYM, precision), [], []
        for q in qs:
            R = quat.to_rot(Q_IN, precision).evaluate(dict(zip(Q_IN, q)))
            got, labels = taken(block, dict(zip(R_SYM, R)))
            reached.append(labels)
            want = q / sp.sqrt(n2(q)) * (1 if q[0] >= 0 else -1)
            if q[0] == 0:             # a rotation by π: either sign
                want = min(want, -want, key=lambda v: max_error([(got, v)]))
            pairs.append((got, list(want)))
        if unreached(block, reached):
            raise AssertionError(f"branches not reached: {unreached(block, reached)}")
        if any(g[0] < 0 for g, _ in pairs):
            raise AssertionError("rot_to_quat returned w < 0")
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


def _log_exp_error():
    """log(exp ω) = ω, and log(k exp ω) = ω for k = 3, 1/1000 and −2."""
    rng = random.Random(4)
    worst = 0
    for precision in TARGETS:
        block, reached, pairs = quat.log(Q_IN, precision), [], []
        for w in rotation_vectors(rng):
            q = quat.exp(W_SYM, precision).evaluate(dict(zip(W_SYM, w)))
            for scale in (1, 3, sp.Rational(1, 1000), -2):
                got, labels = taken(block, dict(zip(Q_IN, [scale * e for e in q])))
                reached.append(labels)
                pairs.append((got, list(w)))
        missing = {label for label in unreached(block, reached) if nonzero(label)}
        if missing:
            raise AssertionError(f"branches not reached: {missing}")
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


def _slerp_error():
    """slerp(p, q, 0) = p, slerp(p, q, 1) = q (−q if p·q < 0), slerp(p, p, s) = p,
    slerp(p, q, s) = (sin((1 − s)Ω) p + sin(sΩ) q)/sin Ω, cos Ω = p·q > 0, and
    slerp(kp, k'q, 1) = k q (k, k' > 0: the norm of p)."""
    pts = [(unit_quaternion([sp.Rational(1, 3), sp.Rational(-1, 2), sp.Rational(1, 5)]),
            unit_quaternion([sp.Rational(2, 7), sp.Rational(1, 9), sp.Rational(-3, 4)])),
           (unit_quaternion([sp.Rational(3, 2), sp.Rational(1, 2), 1]),       # p·q < 0
            unit_quaternion([sp.Rational(-1, 5), 0, sp.Rational(1, 3)])),
           (unit_quaternion([sp.Rational(1, 4), 0, 0]),                      # nearly equal
            unit_quaternion([sp.Rational(1, 4) + sp.Rational(1, 10**6), 0, sp.Rational(1, 10**6)]))]
    worst = 0
    for precision in TARGETS:
        pairs = []

        def slerp(p, q, s):
            return quat.slerp(P_IN, Q_IN, TAU, precision).evaluate(
                dict(zip(P_IN, p)) | dict(zip(Q_IN, q)) | {TAU: s})
        for p, q in pts:
            dot = (p.T * q)[0]
            near = q if dot >= 0 else -q
            pairs += [(slerp(p, q, 0), list(p)), (slerp(p, q, 1), list(near)),
                      (slerp(p, p, sp.Rational(2, 5)), list(p)),
                      (slerp(3 * p, q / 7, 1), list(3 * near))]
            omega = sp.acos(sp.N(abs(dot), 60))   # numbers: evalf of the symbolic form
            s = sp.Rational(1, 3)                 # can lose all digits as Ω → 0
            pairs.append((slerp(p, q, s), list((sp.sin((1 - s) * omega) * p
                                                + sp.sin(s * omega) * near) / sp.sin(omega))))
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


def _normalize_error():
    """normalize(q) = (q/|q|, 0) with |q/|q|| = 1; a zero q gives (1, 0, 0, 0), 1."""
    pairs = []
    for precision in TARGETS:
        block = quat.normalize(Q_IN, precision)
        for q in Q_AT + [sp.Matrix([0, 0, sp.Rational(-1, 10**9), 0])]:
            got = block.evaluate(dict(zip(Q_IN, q)))
            pairs += [(got, list(q / sp.sqrt(n2(q))) + [0]), ([n2(got[:4])], [1])]
        pairs.append((block.evaluate(dict(zip(Q_IN, [0] * 4))), [1, 0, 0, 0, 1]))
    return max_error(pairs)


def _path_residual():
    """000 eq. 2–3: along any differentiable path of rotations R(t), Ṙ Rᵀ is
    skew-symmetric, Ṙ Rᵀ = [ω]×, with ω = 2 vec(q̇ q*)/|q|² for the path
    R(t) = R(q(t)) (every smooth path of rotations lifts to one of
    quaternions; q(t) any functions, not unit)."""
    dq = sp.Matrix(sp.symbols("dq0:4", real=True))      # q̇; Ṙ by the chain rule
    n = n2(C)
    M = (rot(C) * n).applyfunc(sp.cancel)                # R = M/n, M polynomial
    dM = sum((sp.diff(M, c) * d for c, d in zip(C, dq)), sp.zeros(3, 3))
    dn = sum(sp.diff(n, c) * d for c, d in zip(C, dq))
    S = ((dM * n - M * dn) * M.T).applyfunc(sp.expand)   # Ṙ Rᵀ times n³
    omega = 2 * quat.vector_part(quat.mul(dq, quat.conj(C)))   # ω times n
    return [S + S.T, (S - so3_hat(omega) * n**2).applyfunc(sp.expand)]


IDENTITIES = (
    identity("rotation_path_velocity_is_skew", "Ṙ Rᵀ + (Ṙ Rᵀ)ᵀ = 0, Ṙ Rᵀ = [ω]×, ω = "
             "2 vec(q̇ q*)/|q|² for R(t) = R(q(t))", "000 eq. 2-3", "exact", _path_residual),
    identity("quat_to_rot_is_eq_1_53", "R(q) = eq. 1.53 (any q ≠ 0)", "001 eq. 1.53", "exact",
             lambda: rot(C) - eq_1_53(C)),
    identity("quat_to_rot_is_the_sandwich", "R(q) e_j = vec(q (0, e_j) q*)/|q|²",
             "001 §1.6.1", "exact",
             lambda: [rot(C)[:, j] - quat.sandwich(C, E[j]) for j in range(3)]),
    identity("quat_to_rot_sign_and_scale", "R(q) = R(−q) = R(k q), k > 0", "001 eq. 1.53",
             "exact", lambda: [rot(C) - rot(-C), rot(C) - rot(k * C)]),
    identity("quat_to_rot_orthogonal", "R(q) R(q)ᵀ = I", "001 Prop. 1.3.1", "exact",
             lambda: rot(C) * rot(C).T - I3),
    identity("quat_to_rot_det_one", "det R(q) = 1", "001 Prop. 1.3.1", "exact",
             lambda: rot(C).det() - 1),
    identity("quat_mul_is_a_homomorphism", "R(pq) = R(p) R(q), |pq| = |p| |q|",
             "001 §1.6.1", "exact", _homomorphism_residual),
    identity("quat_mul_associative", "(pq)r = p(qr)", "001 §1.6.1", "exact",
             lambda: sp.expand(quat.mul(quat.mul(P, C), Q_IN) - quat.mul(P, quat.mul(C, Q_IN)))),
    identity("quat_act_is_the_sandwich", "act(q, x) = R(q) x = vec(q (0, x) q*)/|q|²",
             "001 §1.6.1", "exact",
             lambda: resolve(quat.act(Q_IN, X, PRECISIONS[0]), dict(zip(Q_IN, C)),
                             pick=nonzero).applyfunc(normal) - quat.sandwich(C, X)),
    identity("euler_parameters_eq_1_52", "exp(φ s) = (cos φ/2, cos φ/2 b), b = tan φ/2 s",
             "001 eq. 1.52", "exact", _euler_parameters_residual),
    identity("quat_exp_agrees_with_so3_exp", "R(quat_exp(ω)) = so3_exp(ω), rational axes",
             "001 eq. 1.52-1.53", "exact",
             lambda: [rot(exp_closed_quat(s)) - exp_closed(s) for s in AXES_AT]),
    identity("rot_to_quat_products", "products() at R(q) = 4 q_i q_j / |q|²", "001 eq. 1.53",
             "exact", _products_residual),
    identity("rot_to_quat_pivot", "t = 4 q_k² and t − 1 = the sum of the margins of the "
             "conditions on the way to branch k: |q_k| ≥ ½ wherever it is taken",
             "001 eq. 1.53", "exact", _pivot_residual),
    identity("rot_to_quat_inverts_to_rot", "rot_to_quat(R(q)) = ±q/|q|, w ≥ 0, every branch, "
             "within 4u", "001 eq. 1.53", "numeric", _rot_to_quat_error, tol=4),
    identity("quat_log_inverts_quat_exp", "log(k exp ω) = ω, |ω| < π, every branch, within 4u",
             "001 eq. 1.52", "numeric", _log_exp_error, tol=4),
    identity("quat_slerp", "slerp(p, q, 0) = p, slerp(p, q, 1) = ±q, slerp(p, p, s) = p, "
             "the sine formula, within 4u", "001 §1.6.1", "numeric", _slerp_error, tol=4),
    identity("quat_normalize", "normalize(q) = q/|q|, unit; normalize(0) = 1, status 1",
             "001 eq. 1.52", "numeric", _normalize_error),
)
