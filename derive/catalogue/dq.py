"""The unit dual quaternion functions emitted to generated/c/rbm_dq.[ch]."""
from ..geometry import dq
from .line import line
from .screw import MOTION, MOTION_IN, NO_ROTATION
from .spec import Function, returned, scalar, transform, vector

MODULE = "dq"
TITLE = ("Unit dual quaternions sigma = q_r + e q_d (q_r then q_d, each (w, x, y, z)): "
         "products, conjugates, SE(3), points, lines, exp, log, screws, ScLERP")
ANY = ("Q need not be unit: it is read as the motion of Q/|Q| (R(q_r) and "
       "t = 2 vec(q_d q_r*)/|q_r|^2, as quat_to_rot reads q_r); a q_r with |q_r|^2 below "
       "the smallest normal number (q_r = 0 included) gives t = 0 and quat_to_rot's R "
       "(the identity for q_r = 0).")


# t = 2 vec(q_d q_r*)/|q_r|^2 is of size |q_d|/|q_r|: where an output squares it or
# multiplies it by another input, a tiny q_r with a large q_d overflows
RATIO = (" Where |q_d|/|q_r| is large (t beyond about 1e100 in double, 1e12 in float), "
         "products with t may overflow to Inf or NaN.")


def sigma(name):
    return vector(name, 8)


FUNCTIONS = (
    Function("dq_mul", MODULE, dq.mul, (sigma("A"), sigma("B")), (sigma("AB"),), degree=2,
             note="The motion of AB is that of A after B: se3_compose(T(A), T(B)).",
             bad_input="A and B need not be unit: the plain product."),
    Function("dq_conj", MODULE, dq.conj, (sigma("Q"),), (sigma("Qc"),),
             note="The inverse of a unit Q: the inverse motion.", bad_input="Any Q is valid."),
    Function("dq_conj_dual", MODULE, dq.conj_dual, (sigma("Q"),), (sigma("Qc"),),
             bad_input="Any Q is valid."),
    Function("dq_conj_both", MODULE, dq.conj_both, (sigma("Q"),), (sigma("Qc"),),
             bad_input="Any Q is valid."),
    Function("se3_to_dq", MODULE, dq.from_se3, (transform("T"),), (sigma("Q"),), degree=2,
             note="q_r = rot_to_quat(R) (w >= 0), q_d = 1/2 (0, t) q_r.",
             bad_input="As rot_to_quat for R; any t is valid."),
    Function("dq_to_se3", MODULE, dq.to_se3, (sigma("Q"),), (transform("T"),), degree=3,
             note="Q and -Q give the same T.", bad_input=ANY),
    Function("dq_normalize", MODULE, dq.normalize, (sigma("Q"),),
             (sigma("Qn"), returned("status", "int")), degree=3,
             note="Qn = Q/|Q| for the dual-number norm: |q_r| = 1, q_r . q_d = 0, the same "
                  "motion.",
             codes=((1, "q_r is zero (|q_r|^2 below the smallest normal number): Qn = "
                        "(1, 0, 0, 0, 0, 0, 0, 0)"),),
             bad_input="Any Q is valid."),
    Function("dq_act", MODULE, dq.act, (sigma("Q"), vector("p", 3)), (vector("v", 3),),
             degree=3, note="v = R p + t, as se3_act(dq_to_se3(Q), p).", bad_input=ANY),
    Function("dq_act_line", MODULE, dq.act_line, (sigma("Q"), line("L")), (line("Ln"),),
             degree=3, note="As line_transform(dq_to_se3(Q), L).", bad_input=ANY + RATIO,
             divides=True),
    Function("dq_exp", MODULE, dq.exp, (vector("xi", 6),), (sigma("Q"),), degree=3,
             note="dq_to_se3(dq_exp(xi)) = se3_exp(xi); |w| > 2 pi gives w < 0 in q_r.",
             bad_input="Any twist is valid. The error grows like |w| times the unit "
                       "roundoff, as for se3_exp."),
    Function("dq_log", MODULE, dq.log, (sigma("Q"),), (vector("xi", 6),), degree=3,
             note="se3_log(dq_to_se3(Q)), |w| <= pi; Q and -Q give the same twist; at a "
                  "rotation by pi, w or -w as quat_log.",
             bad_input=ANY.replace("gives t = 0 and quat_to_rot's R (the identity for q_r = 0)",
                                   "gives v = 0 and quat_log's w = 0")),
    Function("dq_sclerp", MODULE, dq.sclerp, (sigma("A"), sigma("B"), scalar("s")),
             (sigma("Q"),), degree=6,
             note="A (A* B)^s: s = 0 gives A, s = 1 gives B or -B, along the screw motion "
                  "between them, as se3_interp; any real s extrapolates.",
             bad_input="A and B need not be unit: the path is that of A*B/|A*B| from A, "
                       "the result has the scale of A." + RATIO, divides=True),
    Function("screw_to_dq", MODULE, dq.from_screw, MOTION_IN, (sigma("Q"),), degree=3,
             note="As se3_to_dq(screw_to_se3(s, c, phi, t)) up to sign; c is any point of "
                  "the axis.",
             bad_input="s is taken as unit; any c, phi and t are valid."),
    Function("dq_to_screw", MODULE, dq.to_screw, (sigma("Q"),), MOTION, degree=4,
             note="As se3_to_screw(dq_to_se3(Q)): phi in [0, pi], c the axis' point "
                  "closest to the origin; at phi = pi, (s, t) or (-s, -t).",
             codes=NO_ROTATION,
             bad_input=ANY.replace("gives t = 0 and quat_to_rot's R (the identity for q_r = 0)",
                                   "gives the identity, status 2") + RATIO, divides=True),
)
