"""The modified Rodrigues parameter functions emitted to generated/c/rbm_mrp.[ch]."""
from ..geometry import mrp
from .quat import SMALL
from .spec import Function, quaternion, rotation, vector

MODULE = "mrp"
TITLE = "Modified Rodrigues parameters sigma = tan(phi/4) s: to and from quaternions and matrices"
SHADOW = "|sigma| <= 1: of q and -q the one with w >= 0"
FUNCTIONS = (
    Function("mrp_to_quat", MODULE, mrp.to_quat, (vector("sigma", 3),), (quaternion("q"),),
             degree=2, note="Unit q; w < 0 exactly where |sigma| > 1 (the shadow set).",
             bad_input="Any vector is valid."),
    Function("quat_to_mrp", MODULE, mrp.from_quat, (quaternion("q"),), (vector("sigma", 3),),
             degree=2, note=f"Any q != 0, {SHADOW}; at w = 0 (a half turn) |sigma| = 1 "
                            "with the sign of w (+0 or -0).",
             bad_input=f"Any q is valid: sigma(q) = sigma(q/|q|); q = 0 gives sigma = 0, a q with "
                       f"|q| < {SMALL['double']} (float: {SMALL['float']}), whose |q|^2 is below "
                       "the smallest normal number, a vector with |sigma| <= 1 of no meaning."),
    Function("mrp_to_rot", MODULE, mrp.to_rot, (vector("sigma", 3),), (rotation("R"),),
             degree=2, note="sigma and its shadow -sigma/|sigma|^2 give the same R.",
             bad_input="Any vector is valid."),
    Function("rot_to_mrp", MODULE, mrp.from_rot, (rotation("R"),), (vector("sigma", 3),),
             degree=2, note=f"{SHADOW}; at a rotation by pi, |sigma| = 1 and either sign.",
             bad_input="R need not be orthogonal: sigma = v/(1 + w) of rot_to_quat(R), whose "
                       "contract it shares; any matrix gives a finite result."),
)
