"""SE(3): rigid-body transformations as homogeneous matrices, their Lie
algebra (twists), the screw-motion exp and log, and their Jacobians.

Conventions (shared/conventions.md): T = [[R, t], [0, 1]], 4×4 and row-major;
a twist ξ = (v, ω), linear part first, both in the moving frame, and
exp(ξ) = exp([[ [ω]×, v ], [0, 0]]) (000 §3, eq. 5); right perturbations
T ⊕ ξ = T exp(ξ).  The SO(3) parts are those of so3.py.
References: 000 = 000_1a595a0a984e1869.txt, 001 = 001_691713b1cb1197fb.txt.
"""
from __future__ import annotations


import sympy as sp

from . import so3
from .piecewise import Block, Choose, Let, flat, leaf
from .series import Precision
from .so3 import A, B, B1, C, C1, E, K, THETA2, hat

I3 = sp.eye(3)
BOTTOM = sp.Matrix([[0, 0, 0, 1]])


def rotation(T) -> sp.Matrix:
    return T[:3, :3]


def translation(T) -> sp.Matrix:
    return T[:3, 3]


def homogeneous(R, t) -> sp.Matrix:
    """[[R, t], [0, 1]] (000 §2.1, 001 eq. 1.54)."""
    return sp.Matrix.vstack(sp.Matrix.hstack(R, t), BOTTOM)


def twist(xi) -> tuple[sp.Matrix, sp.Matrix]:
    """(v, ω) of ξ = (v, ω)."""
    return sp.Matrix(xi[:3]), sp.Matrix(xi[3:])


def from_rt(R, t) -> sp.Matrix:
    """T = [[R, t], [0, 1]]."""
    return homogeneous(R, t)


def to_rt(T) -> tuple:
    """(R, t) of T = [[R, t], [0, 1]]."""
    return flat(rotation(T)) + flat(translation(T))


def compose(A_, B_) -> sp.Matrix:
    """A B = [[R_A R_B, R_A t_B + t_A], [0, 1]]: first B, then A (001 eq. 1.19)."""
    RA, tA = rotation(A_), translation(A_)
    return homogeneous(RA * rotation(B_), RA * translation(B_) + tA)


def inverse(T) -> sp.Matrix:
    """T⁻¹ = [[Rᵀ, −Rᵀ t], [0, 1]] (001 eq. 1.20)."""
    Rt = rotation(T).T
    return homogeneous(Rt, -Rt * translation(T))


def relative(T2, T1) -> sp.Matrix:
    """T2 T1⁻¹ = [[R2 R1ᵀ, t2 − R2 R1ᵀ t1], [0, 1]]: the displacement that takes
    the pose T1 to T2, X2 = T2 T1⁻¹ X1 (001 eq. 1.21–1.22)."""
    R = rotation(T2) * rotation(T1).T
    return homogeneous(R, translation(T2) - R * translation(T1))


def act(T, p) -> sp.Matrix:
    """R p + t, the moved point (000 §2.1)."""
    return rotation(T) * p + translation(T)


def act_dir(T, d) -> sp.Matrix:
    """R d, the moved direction: the fourth homogeneous coordinate is 0
    (001 eq. 1.56)."""
    return rotation(T) * d


def se3_hat(xi) -> sp.Matrix:
    """ξ^ = [[ [ω]×, v ], [0, 0]], the 4×4 twist matrix (000 eq. 5)."""
    v, w = twist(xi)
    return sp.Matrix.vstack(sp.Matrix.hstack(hat(w), v), sp.zeros(1, 4))


def se3_vee(X) -> sp.Matrix:
    """ξ = (v, ω) of a 4×4 twist matrix: v its last column, ω = vee of its
    rotation block; the inverse of se3_hat."""
    return sp.Matrix.vstack(X[:3, 3], so3.vee(X[:3, :3]))


def adjoint(T) -> sp.Matrix:
    """Ad_T = [[R, [t]× R], [0, R]], so that T exp(ξ) T⁻¹ = exp(Ad_T ξ) for
    ξ = (v, ω) (verified)."""
    R, t = rotation(T), translation(T)
    return sp.Matrix(sp.BlockMatrix([[R, hat(t) * R], [sp.zeros(3), R]]))


def adjoint_inverse(T) -> sp.Matrix:
    """Ad_T⁻¹ = Ad(T⁻¹) = [[Rᵀ, −Rᵀ [t]×], [0, Rᵀ]] for a rotation R."""
    Rt, t = rotation(T).T, translation(T)
    return sp.Matrix(sp.BlockMatrix([[Rt, -Rt * hat(t)], [sp.zeros(3), Rt]]))


def exp(xi, precision: Precision) -> Block:
    """exp(ξ) = [[exp([ω]×), V v], [0, 1]] (000 §3): the power series of the 4×4
    twist matrix, whose blocks are exp([ω]×) and V = Σ [ω]×ⁿ/(n+1)! = Jl(ω),
    the left Jacobian of SO(3) (so3.left_jacobian_coefficients).

    V v = v + b ω × v + c ω × (ω × v) = a v + c (ω·v) ω + b ω × v, as
    1 − c θ² = a; a, b are exp's, c = (θ − sin θ)/θ³ a polynomial in θ² up
    to θ = 3.2.  In CasADi, c is a polynomial up to θ = 0.018 only, then (1 − a)/θ².
    """
    v, w = twist(xi)
    R = so3.rodrigues(w, A, B, THETA2)
    t = exp_translation(v, w)
    return leaf(flat(homogeneous(sp.Matrix(3, 3, R.result), t)),
                lets=so3.coefficients(w, precision, jacobian=True) + list(R.lets))


def exp_translation(v, w) -> sp.Matrix:
    """Jl(ω) v = a v + c (ω·v) ω + b ω × v, with exp's a, b and Jl's c in scope."""
    return A * v + C * w.dot(v) * w + B * w.cross(v)


def log(T, precision: Precision) -> Block:
    """ξ = log(T) = (Jl(ω)⁻¹ t, ω) with ω = log(R), |ω| ≤ π (000 §3): the twist
    of least norm whose exp is T.

    Jl⁻¹ t = t − ω × t / 2 + e ω × (ω × t) = k t + e (ω·t) ω − ω × t / 2, with
    k = (θ/2) cot(θ/2) = 1 − e θ² from the SO(3) log (log_with_cot), finite and
    accurate up to θ = π (0 there), and e = (1 − k)/θ², near 0 a Taylor series.
    """
    w = sp.Matrix(sp.symbols("w0:3", real=True))
    return leaf(flat(log_translation(translation(T), w)) + flat(w), lets=[
        Choose(tuple(w) + (K,), so3.log_with_cot(rotation(T), precision)),
        Let(THETA2, (w.T * w)[0]), Choose((E,), so3.inverse_coefficient(THETA2, K, precision))])


def log_translation(t, w) -> sp.Matrix:
    """Jl(ω)⁻¹ t = k t + e (ω·t) ω − ω × t / 2, with the log's k and e in scope."""
    return K * t + E * w.dot(t) * w - w.cross(t) / 2


def named(prefix: str, n: int = 3) -> sp.Matrix:
    """Real symbols prefix0 … prefix{n-1}, as a column."""
    return sp.Matrix(sp.symbols(f"{prefix}0:{n}", real=True))


def plus(T, xi, precision: Precision) -> Block:
    """T ⊕ ξ = T exp(ξ) (000 §5)."""
    return exp(xi, precision).map(lambda X: flat(compose(T, sp.Matrix(4, 4, X))))


def minus(T2, T1, precision: Precision) -> Block:
    """T2 ⊖ T1 = log(T1⁻¹ T2) (000 §5), with T1⁻¹ T2 = [[R1ᵀ R2, R1ᵀ (t2 − t1)],
    [0, 1]]: the difference of the translations first, so that nearby poses far
    from the origin lose no digits to cancellation."""
    M = sp.Matrix(4, 4, list(named("M", 12)) + [0, 0, 0, 1])
    R1t = rotation(T1).T
    D = homogeneous(R1t * rotation(T2), R1t * (translation(T2) - translation(T1)))
    return log(M, precision).after(Let(M[i], D[i]) for i in range(12))


def dist(T1, T2, precision: Precision) -> Block:
    """d(T1, T2) = |log(T1⁻¹ T2)|, the Euclidean norm of the twist (000 §4);
    0 (a subgradient) at T1 = T2 where the code is differentiated (so3.dist)."""
    return minus(T2, T1, precision).map(so3.norm(precision))


def product_dist(T1, T2, length, precision: Precision) -> Block:
    """d(T1, T2) = √((ℓ θ)² + |t2 − t1|²), θ = |log(R1ᵀ R2)|, a metric on SE(3).

    The product metric of SO(3) × R³, ℓ = length (a point ℓ from the axis
    moves ℓ θ).

    A metric, unlike se3_dist (000 §4 claims one; the triangle inequality
    fails there: README): the Euclidean norm of (ℓ log(R1ᵀ R2), t2 − t1), a
    norm of the product of two metric spaces.  Left-invariant, d(T T1, T T2)
    = d(T1, T2); 0 (a subgradient) at T1 = T2 where the code is
    differentiated (so3.dist)."""
    dt = translation(T2) - translation(T1)
    return so3.minus(rotation(T2), rotation(T1), precision).map(
        lambda w: so3.norm(precision)(tuple(length * e for e in w) + tuple(dt)))


def interp(T1, T2, s, precision: Precision) -> Block:
    """T1 exp(s log(T1⁻¹ T2)): s = 0 gives T1, s = 1 gives T2, along the screw
    motion between them."""
    xi = named("xi", 6)
    return plus(T1, s * xi, precision).after([Choose(tuple(xi), minus(T2, T1, precision))])


# ------------------------------------------------------------------ Jacobians
def q_matrix(v, w, J, tag: str = "") -> tuple[list, sp.Matrix]:
    """(lets, Q): Q(v, ω), the upper right block of the left Jacobian of SE(3),
    Jl(ξ) = [[Jl(ω), Q], [0, Jl(ω)]], given the entries J of Jl(ω) and the
    coefficients b, c, b1, c1 of so3.

    From the definition exp(ξ + δ) = exp(Jl δ) exp(ξ): with exp(ξ) = (R, t),
    t = Jl(ω) v, left-multiplying by exp(ε) moves t to t + ε_ω × t + ε_v, and
    ε_ω = Jl(ω) δ_ω; so t(ξ + δ) − t = Jl δ_v + ∂(Jl v)/∂ω δ_ω gives
    Q = ∂(Jl(ω) v)/∂ω + [Jl(ω) v]× Jl(ω), with Jl = I + b W + c W².  The
    derivatives of W v and W² v are SymPy's; those of b and c follow the
    chain rule, ∂b/∂ω = b1 ωᵀ and ∂c/∂ω = c1 ωᵀ.
    """
    vs, ws = named("v_", 3), named("w_", 3)        # differentiated as symbols
    W = hat(ws)
    dJv = (B * (W * vs).jacobian(ws) + C * (W * W * vs).jacobian(ws)).xreplace(
        dict(zip(list(vs) + list(ws), list(v) + list(w))))
    u, wv, wwv = (named(p + tag, 3) for p in ("u", "wv", "wwv"))
    dJv += (B1 * wv + C1 * wwv) * w.T
    lets = [Let(wv[i], e) for i, e in enumerate(w.cross(v))]
    lets += [Let(wwv[i], e) for i, e in enumerate(w.cross(wv))]
    lets += [Let(u[i], e) for i, e in enumerate(v + B * wv + C * wwv)]     # Jl v
    return lets, dJv + hat(u) * J


def _blocks(top_left, top_right, bottom_right) -> tuple:
    return flat(sp.Matrix(sp.BlockMatrix([[top_left, top_right],
                                          [sp.zeros(3), bottom_right]])))


def _jacobian_blocks(v, w, right: bool, inverse_: bool, tag: str = "") -> tuple[list, tuple]:
    """(lets, entries) of [[J, Q], [0, J]] with J = Jl(ω), Q = Q(v, ω) (left),
    or of Jl(−ξ) (right: Jr(ξ) = Jl(−ξ)); inverted blockwise:
    [[J⁻¹, −J⁻¹ Q J⁻¹], [0, J⁻¹]].  The coefficients (so3.coefficients)
    must be in scope; `tag` keeps the names of two such blocks apart."""
    sign = -1 if right else 1
    Js, Qs, Ps = (sp.Matrix(3, 3, list(named(p + tag, 9))) for p in ("J", "Q", "P"))
    products = "ww" + tag           # ω_i ω_j, shared by the Rodrigues forms below
    if inverse_:
        Jb = so3.rodrigues(sign * w, -sp.Rational(1, 2), E, THETA2, name=products)
    else:
        Jb = so3.rodrigues(sign * w, B, C, THETA2, name=products)
    lets = list(Jb.lets) + [Let(Js[i], e) for i, e in enumerate(Jb.result)]
    if inverse_:          # Q needs Jl(±ω) itself: its entries from b and c
        Jl = so3.rodrigues(sign * w, B, C, THETA2, name=products)
        Jf = sp.Matrix(3, 3, list(named("F" + tag, 9)))
        lets += list(Jl.lets) + [Let(Jf[i], e) for i, e in enumerate(Jl.result)]
    else:
        Jf = Js
    q_lets, Q = q_matrix(sign * v, sign * w, Jf, tag)
    lets += q_lets + [Let(Qs[i], e) for i, e in enumerate(flat(Q))]
    if not inverse_:
        return lets, _blocks(Js, Qs, Js)
    lets += [Let(Ps[i], e) for i, e in enumerate(flat(Js * Qs))]
    return lets, _blocks(Js, -Ps * Js, Js)


def _jacobian(xi, precision: Precision, right: bool, inverse_: bool) -> Block:
    v, w = twist(xi)
    lets, entries = _jacobian_blocks(v, w, right, inverse_)
    return leaf(entries, so3.coefficients(w, precision, derivatives=True, inverse=inverse_)
                + lets)


def jac_left(xi, precision: Precision) -> Block:
    """Jl(ξ) = [[Jl(ω), Q(v, ω)], [0, Jl(ω)]]: exp(ξ + δ) = exp(Jl δ) exp(ξ) + O(δ²)
    (q_matrix)."""
    return _jacobian(xi, precision, right=False, inverse_=False)


def jac_right(xi, precision: Precision) -> Block:
    """Jr(ξ) = Jl(−ξ): exp(ξ + δ) = exp(ξ) exp(Jr δ) + O(δ²)."""
    return _jacobian(xi, precision, right=True, inverse_=False)


def jac_left_inv(xi, precision: Precision) -> Block:
    """Jl(ξ)⁻¹ = [[Jl⁻¹, −Jl⁻¹ Q Jl⁻¹], [0, Jl⁻¹]] (Jl⁻¹ = Jl(ω)⁻¹), |ω| < 2π."""
    return _jacobian(xi, precision, right=False, inverse_=True)


def jac_right_inv(xi, precision: Precision) -> Block:
    """Jr(ξ)⁻¹ = Jl(−ξ)⁻¹, |ω| < 2π."""
    return _jacobian(xi, precision, right=True, inverse_=True)


def plus_jac(T, xi, precision: Precision) -> Block:
    """The Jacobians of T ⊕ ξ = T exp(ξ) in tangent space: J_T = Ad(exp(ξ))⁻¹ =
    [[Rᵀ, −Rᵀ [t]×], [0, Rᵀ]] for exp(ξ) = (R, t), and J_ξ = Jr(ξ)."""
    v, w = twist(xi)
    R = so3.rodrigues(w, A, B, THETA2)
    Rs, ts = sp.Matrix(3, 3, list(named("E", 9))), named("s", 3)
    lets, jr = _jacobian_blocks(v, w, right=True, inverse_=False)
    lets += list(R.lets) + [Let(Rs[i], e) for i, e in enumerate(R.result)]
    lets += [Let(ts[i], e) for i, e in enumerate(exp_translation(v, w))]
    return leaf(flat(adjoint_inverse(homogeneous(Rs, ts))) + jr,
                so3.coefficients(w, precision, derivatives=True) + lets)


def minus_jac(T2, T1, precision: Precision) -> Block:
    """The Jacobians of ξ = T2 ⊖ T1 = log(T1⁻¹ T2): J_T2 = Jr(ξ)⁻¹ and
    J_T1 = −Jl(ξ)⁻¹ (as so3.minus_jac), |ω| ≤ π."""
    xi = named("xi", 6)
    v, w = twist(xi)
    right, jr = _jacobian_blocks(v, w, right=True, inverse_=True, tag="r")
    left, jl = _jacobian_blocks(v, w, right=False, inverse_=True, tag="l")
    return leaf(jr + tuple(-e for e in jl), [Choose(tuple(xi), minus(T2, T1, precision))]
                + so3.coefficients(w, precision, derivatives=True, inverse=True) + right + left)


def act_jac(T, p) -> tuple:
    """The Jacobians of T p = R p + t: J_T = [R, −R [p]×] (3×6, from T exp(ε) p
    = T p + R ε_v + R (ε_ω × p)), J_p = R."""
    R = rotation(T)
    return flat(sp.Matrix.hstack(R, -R * hat(p))) + flat(R)
