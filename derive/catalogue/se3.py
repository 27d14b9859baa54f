"""The SE(3) functions emitted to generated/c/rbm_se3.[ch] and rbm_casadi:
homogeneous transforms T (4x4, row-major), twists xi = (v, w)."""
from ..geometry import se3
from .so3 import INVERSE_POLES, OFF_SO3
from . import spec
from .spec import Arg, Function, matrix, returned, scalar, vector

MODULE = "se3"
TITLE = "SE(3): homogeneous transforms, twists, exp, log, Jacobians and interpolation"
PLAIN = "T need not be rigid: the rotation block is used as it is (the plain products)."
OFF_SE3 = ("the rotation block is read as by so3_log: if it " + OFF_SO3 + " The last row "
           "of T is not read.")
INVERSE_DOMAIN = "Any twist is valid. " + INVERSE_POLES


def transform(name):
    return spec.transform(name)


def tangent_matrix(name):
    return matrix(name, 6)


FUNCTIONS = (
    Function("se3_compose", MODULE, se3.compose, (transform("A"), transform("B")),
             (transform("C"),), degree=2,
             bad_input="A and B need not be rigid: the rotation blocks and translations are "
                       "multiplied as in the product of [[R, t], [0, 1]] matrices; the last "
                       "rows are not read and C's is (0, 0, 0, 1)."),
    Function("se3_inverse", MODULE, se3.inverse, (transform("T"),), (transform("Ti"),),
             degree=2, bad_input="T need not be rigid: Ti = [[R^T, -R^T t], [0, 1]] (the "
                                 "inverse only for a rotation R); the last row is not read."),
    Function("se3_relative", MODULE, se3.relative, (transform("T2"), transform("T1")),
             (transform("T12"),), degree=3,
             note="T12 = T2 T1^-1: the displacement that takes pose T1 to T2.",
             bad_input="As se3_inverse: T1's rotation block is transposed, not inverted."),
    Function("se3_act", MODULE, se3.act, (transform("T"), vector("p", 3)), (vector("q", 3),),
             degree=2, bad_input=PLAIN),
    Function("se3_act_dir", MODULE, se3.act_dir, (transform("T"), vector("d", 3)),
             (vector("e", 3),), degree=2, note="e = R d: a direction is not translated.",
             bad_input=PLAIN),
    Function("se3_from_rt", MODULE, se3.from_rt, (spec.rotation("R"), vector("t", 3)),
             (transform("T"),), bad_input="Any R and t: they are copied."),
    Function("se3_to_rt", MODULE, se3.to_rt, (transform("T"),),
             (spec.rotation("R"), vector("t", 3)), bad_input="Any T: the blocks are copied."),
    Function("se3_hat", MODULE, se3.se3_hat, (vector("xi", 6),), (matrix("X", 4),),
             note="X = [[ [w]x, v ], [0, 0]] for xi = (v, w).",
             bad_input="Any twist is valid."),
    Function("se3_vee", MODULE, se3.se3_vee, (matrix("X", 4),), (vector("xi", 6),),
             bad_input="X need not be a twist matrix: v is its last column, w the vee of "
                       "its rotation block (read as so3_vee); the last row is not read."),
    Function("se3_adjoint", MODULE, se3.adjoint, (transform("T"),), (tangent_matrix("Ad"),),
             degree=2, note="T exp(xi) T^-1 = exp(Ad xi).", bad_input=PLAIN),
    Function("se3_exp", MODULE, se3.exp, (vector("xi", 6),), (transform("T"),), degree=3,
             bad_input="Any twist is valid. The error grows like |w| times the unit "
                       "roundoff, as for so3_exp, relative to max(1, |v|)."),
    Function("se3_log", MODULE, se3.log, (transform("T"),), (vector("xi", 6),), degree=3,
             note="|w| <= pi; at a half turn exactly, the twist of w or of -w.",
             bad_input="T need not be rigid: " + OFF_SE3),
    Function("se3_plus", MODULE, se3.plus, (transform("T"), vector("xi", 6)),
             (transform("Tn"),), degree=4,
             bad_input="T need not be rigid: Tn = T exp(xi), the plain product."),
    Function("se3_minus", MODULE, se3.minus, (transform("T2"), transform("T1")),
             (vector("xi", 6),), degree=6, note="log(T1^-1 T2), |w| <= pi.",
             bad_input="T1 and T2 need not be rigid: T1^-1 T2 is formed as for rigid ones "
                       "(se3_inverse), then " + OFF_SE3),
    Function("se3_dist", MODULE, se3.dist, (transform("T1"), transform("T2")),
             (returned("d"),), degree=12, kink="T1 = T2 (d = 0, a cone point of the norm)",
             note="|log(T1^-1 T2)|, the Euclidean norm of the twist (v and w alike).",
             bad_input="As se3_minus."),
    Function("se3_product_dist", MODULE, se3.product_dist,
             (transform("T1"), transform("T2"), scalar("length")), (returned("d"),), degree=4,
             kink="T1 = T2 (d = 0, a cone point of the norm)",
             note="sqrt((length theta)^2 + |t2 - t1|^2), theta = so3_dist(R1, R2): a metric on "
                  "SE(3) (the triangle inequality holds; not for se3_dist), left-invariant.",
             bad_input="As so3_minus for R1, R2; a negative length acts as its magnitude, "
                       "length = 0 gives |t2 - t1|."),
    Function("se3_interp", MODULE, se3.interp, (transform("T1"), transform("T2"), scalar("s")),
             (transform("T"),), degree=20,
             note="T1 exp(s log(T1^-1 T2)): s = 0 gives T1, s = 1 gives T2, along the screw "
                  "motion between them.",
             bad_input="As se3_minus for T1 and T2; any real s (extrapolation)."),
    Function("se3_jac_left", MODULE, se3.jac_left, (vector("xi", 6),), (tangent_matrix("J"),),
             degree=4, note="exp(xi + d) = exp(J d) exp(xi) to first order in d.",
             bad_input="Any twist is valid."),
    Function("se3_jac_right", MODULE, se3.jac_right, (vector("xi", 6),),
             (tangent_matrix("J"),), degree=4,
             note="exp(xi + d) = exp(xi) exp(J d) to first order in d.",
             bad_input="Any twist is valid."),
    Function("se3_jac_left_inv", MODULE, se3.jac_left_inv, (vector("xi", 6),),
             (tangent_matrix("J"),), degree=4, note="The inverse of se3_jac_left.",
             bad_input=INVERSE_DOMAIN),
    Function("se3_jac_right_inv", MODULE, se3.jac_right_inv, (vector("xi", 6),),
             (tangent_matrix("J"),), degree=4, note="The inverse of se3_jac_right.",
             bad_input=INVERSE_DOMAIN),
    Function("se3_plus_jac", MODULE, se3.plus_jac, (transform("T"), vector("xi", 6)),
             (tangent_matrix("J_T"), tangent_matrix("J_xi")), degree=4,
             note="Jacobians of T (+) xi in tangent space: (T exp(e)) (+) xi = (T (+) xi) "
                  "exp(J_T e) and T (+) (xi + d) = (T (+) xi) exp(J_xi d) to first order.",
             bad_input="Any xi is valid; T is not read (J_T = Ad(exp(xi))^-1)."),
    Function("se3_minus_jac", MODULE, se3.minus_jac, (transform("T2"), transform("T1")),
             (tangent_matrix("J_T2"), tangent_matrix("J_T1")), degree=24,
             note="Jacobians of xi = T2 (-) T1 in tangent space: (T2 exp(e)) (-) T1 = xi + "
                  "J_T2 e and T2 (-) (T1 exp(e)) = xi + J_T1 e to first order.",
             bad_input="As se3_minus; at a half turn (|w| = pi) the Jacobians of the xi "
                       "chosen."),
    Function("se3_act_jac", MODULE, se3.act_jac, (transform("T"), vector("p", 3)),
             (Arg("J_T", 3, 6), matrix("J_p", 3)), degree=2,
             note="Jacobians of T p: (T exp(e)) p = T p + J_T e to first order, J_p = R.",
             bad_input=PLAIN),
)
