"""Axis-angle functions emitted to generated/c/rbm_axis_angle.[ch]."""
from ..geometry import axis_angle
from .so3 import OFF_SO3
from .spec import Arg, Function, returned, rotation, scalar, vector

MODULE = "axis_angle"
TITLE = "Axis and angle: the rotation by an angle about an axis, and back"
FUNCTIONS = (
    Function("axis_angle_to_rot", MODULE, axis_angle.to_rot, (vector("axis", 3), scalar("angle")),
             (rotation("R"), returned("status", "int")), degree=2,
             codes=((1, "the axis is zero (|axis|^2 below the smallest normal number): R = I"),),
             bad_input="The axis need not be unit; any angle is valid (the error grows like "
                       "|angle| times the unit roundoff, as for so3_exp)."),
    Function("rot_to_axis_angle", MODULE, axis_angle.from_rot, (rotation("R"),),
             (vector("axis", 3), Arg("angle", 1, 1, "pointer")), degree=2,
             note="Unit axis, angle in [0, pi]; the identity gives axis (1, 0, 0), angle 0.",
             bad_input="As so3_log: R need not be orthogonal; if R " + OFF_SO3),
)
