"""The SO(3) functions emitted to generated/c/rbm_so3.[ch] and rbm_casadi.

Each declaration says what bad input gives (`bad_input`) and how fast the
intermediates grow with the inputs (`degree`: 2 where entries are squared or
multiplied together); the header's contract is generated from both."""
from ..geometry import nearest, so3
from .spec import Arg, Function, matrix, returned, rotation, scalar, vector

MODULE = "so3"
TITLE = "SO(3): rotation matrices, exp, log and the group operations"
OFF_SO3 = ("is within e of a rotation Q (each entry; rounding, drift), exp of the result is "
           "within about 2 e of Q; any other matrix gives a finite result of no meaning. "
           "No division by zero can occur.")
FUNCTIONS = (
    Function("so3_hat", MODULE, so3.hat, (vector("w", 3),), (matrix("W", 3),),
             bad_input="Any vector is valid."),
    Function("so3_vee", MODULE, so3.vee, (matrix("W", 3),), (vector("w", 3),),
             bad_input="W need not be skew."),
    Function("so3_exp", MODULE, so3.exp, (vector("w", 3),), (rotation("R"),), degree=2,
             bad_input="Any vector is valid. The error grows like |w| times the unit "
                       "roundoff: about 1e-14 at |w| = 100 (double), 2e-6 at 25 (float)."),
    Function("so3_log", MODULE, so3.log, (rotation("R"),), (vector("w", 3),), degree=2,
             note="|w| <= pi; at theta = pi exactly, w or -w.",
             bad_input="R need not be orthogonal: log reads the trace and the antisymmetric "
                       "and symmetric parts of R; if R " + OFF_SO3),
    Function("so3_compose", MODULE, so3.compose, (rotation("A"), rotation("B")),
             (rotation("C"),), degree=2,
             bad_input="A and B need not be rotations: C = A B, the plain product."),
    Function("so3_inverse", MODULE, so3.inverse, (rotation("R"),), (rotation("Ri"),),
             bad_input="R need not be orthogonal: Ri = R^T, the transpose (the inverse "
                       "only for a rotation)."),
    Function("so3_act", MODULE, so3.act, (rotation("R"), vector("p", 3)), (vector("q", 3),),
             degree=2, bad_input="R need not be orthogonal: q = R p, the plain product."),
    Function("so3_plus", MODULE, so3.plus, (rotation("R"), vector("w", 3)),
             (rotation("Rn"),), degree=2,
             bad_input="R need not be orthogonal: Rn = R exp(w), the plain product."),
    Function("so3_minus", MODULE, so3.minus, (rotation("R2"), rotation("R1")),
             (vector("w", 3),), note="log(R1^T R2), |w| <= pi.", degree=4,
             bad_input="R1 and R2 need not be orthogonal: if M = R1^T R2 " + OFF_SO3),
    Function("so3_dist", MODULE, so3.dist, (rotation("R1"), rotation("R2")),
             (returned("d"),), degree=4, kink="R1 = R2 (d = 0, a cone point of the norm)",
             bad_input="As so3_minus. d underflows to 0 when the angle is below about "
                       "1e-162 (double) or 1e-22 (float)."),
)

INVERSE_POLES = ("The inverse does not exist at |w| = 2 pi k (k >= 1), where the entries "
                 "grow like 1/(2 pi k - |w|) (the Q block of SE(3)'s like its square).")
INVERSE_DOMAIN = "Any vector is valid. " + INVERSE_POLES
FUNCTIONS += (
    Function("so3_interp", MODULE, so3.interp, (rotation("R1"), rotation("R2"), scalar("s")),
             (rotation("R"),), degree=5,
             note="R1 exp(s log(R1^T R2)): s = 0 gives R1, s = 1 gives R2; at a half turn "
                  "between them, one of the two geodesics.",
             bad_input="As so3_minus for R1 and R2; any real s (extrapolation beyond [0, 1])."),
    Function("so3_jac_left", MODULE, so3.jac_left, (vector("w", 3),), (matrix("J", 3),),
             degree=2, note="exp(w + d) = exp(J d) exp(w) to first order in d.",
             bad_input="Any vector is valid."),
    Function("so3_jac_right", MODULE, so3.jac_right, (vector("w", 3),), (matrix("J", 3),),
             degree=2, note="exp(w + d) = exp(w) exp(J d) to first order in d.",
             bad_input="Any vector is valid."),
    Function("so3_jac_left_inv", MODULE, so3.jac_left_inv, (vector("w", 3),),
             (matrix("J", 3),), degree=2, note="The inverse of so3_jac_left.",
             bad_input=INVERSE_DOMAIN),
    Function("so3_jac_right_inv", MODULE, so3.jac_right_inv, (vector("w", 3),),
             (matrix("J", 3),), degree=2, note="The inverse of so3_jac_right.",
             bad_input=INVERSE_DOMAIN),
    Function("so3_plus_jac", MODULE, so3.plus_jac, (rotation("R"), vector("w", 3)),
             (matrix("J_R", 3), matrix("J_w", 3)), degree=2,
             note="Jacobians of R (+) w in tangent space: (R exp(e)) (+) w = (R (+) w) "
                  "exp(J_R e) and R (+) (w + d) = (R (+) w) exp(J_w d) to first order.",
             bad_input="Any w is valid; R is not read (J_R = exp(w)^T)."),
    Function("so3_minus_jac", MODULE, so3.minus_jac, (rotation("R2"), rotation("R1")),
             (matrix("J_R2", 3), matrix("J_R1", 3)), degree=4,
             note="Jacobians of w = R2 (-) R1 in tangent space: (R2 exp(e)) (-) R1 = w + "
                  "J_R2 e and R2 (-) (R1 exp(e)) = w + J_R1 e to first order.",
             bad_input="As so3_minus; at a half turn (|w| = pi) the Jacobians of the w "
                       "chosen."),
    Function("so3_act_jac", MODULE, so3.act_jac, (rotation("R"), vector("p", 3)),
             (matrix("J_R", 3), matrix("J_p", 3)), degree=2,
             note="Jacobians of R p: (R exp(e)) p = R p + J_R e to first order, J_p = R.",
             bad_input="R need not be orthogonal: the plain products."),
)
FUNCTIONS += (
    Function("rot_nearest", MODULE, nearest.nearest, (matrix("M", 3),),
             (rotation("R"), Arg("dist", 1, 1, "pointer"), returned("status", "int")),
             degree=2, kink="M a rotation (dist = 0, a cone point of the norm)",
             note="R = U diag(1, 1, d) V^T for M = U S V^T (singular values s1 >= s2 >= s3), "
                  "d = det(U V^T): for det M > 0 the polar factor M (M^T M)^(-1/2); "
                  "dist = |M - R|_F. Unique where s2 + d s3 > 0; R is accurate to about "
                  "u s1/(s2 + d s3), dist to u |M|.",
             codes=((1, "the nearest rotation is not unique, or nearly so: s2 + d s3 below "
                        "about 3e-5 s1 (float: 3e-3 s1), e.g. rank M <= 1, or det M < 0 with "
                        "s2 = s3; also M = 0: R = I"),),
             bad_input="Any matrix is valid; an infinite or NaN entry gives NaN."),
)
