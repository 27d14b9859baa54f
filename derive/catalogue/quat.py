"""The quaternion functions emitted to generated/c/rbm_quat.[ch] and rbm_casadi."""
import math

from ..geometry import quat
from ..geometry.series import DOUBLE, FLOAT
from .spec import Function, quaternion, returned, rotation, scalar, vector

MODULE = "quat"
TITLE = "Euler parameters (quaternions q = (w, x, y, z)): products, rotations, exp, log, slerp"
# |q| below which |q|^2 is below the smallest normal number
SMALL = {p.name: f"{math.sqrt(float(p.tiny)):.1e}" for p in (DOUBLE, FLOAT)}
ZERO = (f"q with |q|^2 below the smallest normal number (|q| < {SMALL['double']} in double, "
        f"{SMALL['float']} in float) is taken as zero")
TINY = (f"q = 0 gives R = I; a q with |q| < {SMALL['double']} (float: {SMALL['float']}), whose "
        f"|q|^2 is below the smallest normal number, a finite matrix of no meaning")
FUNCTIONS = (
    Function("quat_to_rot", MODULE, quat.to_rot, (quaternion("q"),), (rotation("R"),),
             degree=2, note="Any q != 0; R(q) = R(-q) = R(q/|q|).",
             bad_input=f"Any q is valid: R(q) = R(q/|q|); {TINY}."),
    Function("rot_to_quat", MODULE, quat.from_rot, (rotation("R"),), (quaternion("q"),),
             degree=2, note="Unit q with w >= 0 (at a rotation by pi, w = 0 and either sign).",
             bad_input="R need not be orthogonal: q is formed from sums of diagonal entries and "
                       "from sums and differences of opposite entries; if R is within e of a "
                       "rotation Q, q is within about e of the quaternion of Q (and not "
                       "normalised); any other matrix gives a finite result of no meaning."),
    Function("quat_mul", MODULE, quat.mul, (quaternion("p"), quaternion("q")),
             (quaternion("pq"),), degree=2,
             bad_input="p and q need not be unit: the plain Hamilton product."),
    Function("quat_conj", MODULE, quat.conj, (quaternion("q"),), (quaternion("qc"),),
             bad_input="Any q is valid."),
    Function("quat_act", MODULE, quat.act, (quaternion("q"), vector("p", 3)),
             (vector("v", 3),), degree=2,
             bad_input="Any q is valid: v = R(q/|q|) p; as quat_to_rot, q = 0 gives v = p "
                       "and a tinier q a finite vector of no meaning."),
    Function("quat_normalize", MODULE, quat.normalize, (quaternion("q"),),
             (vector("qn", 4), returned("status", "int")), degree=2,
             codes=((1, "q is zero (|q|^2 below the smallest normal number): "
                        "qn = (1, 0, 0, 0)"),),
             bad_input=f"Any q is valid; a {ZERO}."),
    Function("quat_exp", MODULE, quat.exp, (vector("w", 3),), (quaternion("q"),), degree=2,
             note="The rotation-vector map: R(quat_exp(w)) = so3_exp(w).",
             bad_input="Any vector is valid. The error grows like |w| times the unit "
                       "roundoff, as for so3_exp."),
    Function("quat_log", MODULE, quat.log, (quaternion("q"),), (vector("w", 3),), degree=2,
             note="The rotation vector of R(q): so3_log(quat_to_rot(q)), |w| <= pi; "
                  "at w = 0 (a rotation by pi), pi u/|u| with the sign of w (+0 or -0).",
             bad_input=f"Any q is valid: the log of q/|q|; a {ZERO}: w = 0."),
    Function("quat_slerp", MODULE, quat.slerp, (quaternion("p"), quaternion("q"), scalar("s")),
             (quaternion("r"),), degree=4,
             note="s = 0 gives p, s = 1 gives q or -q (the nearer); any real s extrapolates.",
             bad_input="p and q need not be unit: the path is that of q/|q| from p/|p|, the "
                       "result has the norm of p; a zero p*q gives r = p."),
)
