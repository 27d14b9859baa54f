"""The Rodrigues (Cayley) vector functions emitted to generated/c/rbm_cayley.[ch]."""
from ..geometry import cayley
from .spec import Function, returned, rotation, vector

MODULE = "cayley"
TITLE = "The Rodrigues (Cayley) vector b = tan(phi/2) s: Cayley's formula and back"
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
)
