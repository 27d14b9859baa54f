"""The Rodrigues (Cayley) vector functions emitted to generated/c/rbm_cayley.[ch]."""
from ..geometry import cayley
from .quat import SMALL
from .spec import Function, quaternion, returned, rotation, vector

MODULE = "cayley"
TITLE = ("The Rodrigues (Cayley) vector b = tan(phi/2) s: Cayley's formula and back, and to "
         "and from quaternions")
FUNCTIONS = (
    Function("cayley_to_rot", MODULE, cayley.to_rot, (vector("b", 3),), (rotation("R"),),
             degree=2, bad_input="Any vector is valid."),
    Function("rot_to_cayley", MODULE, cayley.from_rot, (rotation("R"),),
             (vector("b", 3), returned("status", "int")), degree=2,
             codes=((1, "|b| would exceed 1/u, u the unit roundoff (a rotation by pi to "
                        "working precision): b is the unit axis"),),
             bad_input="R need not be orthogonal: b is formed from the trace and the "
                       "antisymmetric part of R (and, where tr R < 0, from its symmetric "
                       "part); any matrix gives a finite result."),
    Function("cayley_to_quat", MODULE, cayley.to_quat, (vector("b", 3),), (quaternion("q"),),
             degree=2, note="Unit q with w > 0.", bad_input="Any vector is valid."),
    Function("quat_to_cayley", MODULE, cayley.from_quat, (quaternion("q"),),
             (vector("b", 3), returned("status", "int")), degree=2,
             codes=((1, "|w| <= u (|x| + |y| + |z|), u the unit roundoff (a half turn to "
                        "working precision): b is the unit axis (x, y, z)/|(x, y, z)| with the "
                        "sign of w; also where |w| is below the smallest normal number; "
                        "q = 0 gives b = 0"),),
             bad_input="q need not be unit: b = v/w is the same for every multiple of q; a "
                       f"half turn with |(x, y, z)| < {SMALL['double']} (float: "
                       f"{SMALL['float']}), whose square is below the smallest normal number, "
                       "gives a b shorter than 1."),
)
