"""Screws and the screw axis of a displacement (Chasles), emitted to
generated/c/rbm_screw.[ch]: a screw S[6] = (v, w); a screw motion (s, c, phi, t)."""
from ..geometry import screw
from .line import line
from .se3 import OFF_SE3, transform
from .spec import Arg, Function, returned, scalar, vector

MODULE = "screw"
TITLE = "Screws, and the screw axis of a displacement (Chasles' theorem)"
NO_ROTATION = ((1, "no rotation (phi below 1.5e-154, float: 1.1e-19: phi^2 below the "
                   "smallest normal number), a pure translation: s = d/|d|, c = 0, phi = 0, "
                   "t = |d|"),
               (2, "the identity: s = (0, 0, 1), c = 0, phi = 0, t = 0"))
MOTION = (vector("s", 3), vector("c", 3), Arg("phi", 1, 1, "pointer"),
          Arg("t", 1, 1, "pointer"), returned("status", "int"))
MOTION_IN = (vector("s", 3), vector("c", 3), scalar("phi"), scalar("t"))


def elementary(i):
    return Function(f"screw_{'xyz'[i]}", MODULE, screw.elementary(i), (scalar("phi"), scalar("t")),
                    (transform("T"),), bad_input="Any angle and slide are valid.")


FUNCTIONS = (
    Function("screw_pitch", MODULE, screw.pitch, (line("S"),),
             (Arg("k", 1, 1, "pointer"), returned("status", "int")), degree=3,
             codes=((1, "the direction is zero (infinite pitch): k = 0"),),
             bad_input="Any dual vector is valid."),
    Function("screw_from_line", MODULE, screw.from_line, (line("L"), scalar("m"), scalar("k")),
             (line("S"),), degree=3,
             bad_input="L need not be a line: S = (m s, m (s0 + k s)), the plain products."),
    Function("screw_to_line", MODULE, screw.to_line, (line("S"),),
             (line("L"), Arg("m", 1, 1, "pointer"), Arg("k", 1, 1, "pointer"),
              returned("status", "int")), degree=3,
             note="S = screw_from_line(L, m, k); L is line_normalize(S).",
             codes=((1, "the direction is zero: L = 0, m = 0, k = 0"),),
             bad_input="Any dual vector is valid."),
    Function("se3_to_screw", MODULE, screw.from_se3, (transform("T"),), MOTION, degree=4,
             note="T x = R (x - c) + c + t s: the rotation by phi in [0, pi] about the line "
                  "through c along the unit s, and the slide t along it; c is the axis' "
                  "point closest to the origin. At phi = pi, (s, t) or (-s, -t). "
                  "Ill-conditioned as phi -> 0: c grows like |d|/phi (an R within rounding "
                  "of I, phi ~ 1e-16, gives status 0 and such a c).",
             codes=NO_ROTATION, bad_input="T need not be rigid: " + OFF_SE3),
    Function("screw_to_se3", MODULE, screw.to_se3, MOTION_IN, (transform("T"),), degree=3,
             note="c is any point of the axis.",
             bad_input="s is taken as unit: T = [[I + sin(phi) S + (1 - cos(phi)) S^2, "
                       "t s - sin(phi) s x c - (1 - cos(phi)) s x (s x c)], [0, 1]], S = [s]x; "
                       "any phi and t are valid."),
    *(elementary(i) for i in range(3)),
    Function("screw_to_twist", MODULE, screw.to_twist, MOTION_IN, (vector("xi", 6),), degree=3,
             note="se3_exp(xi) = screw_to_se3(s, c, phi, t); the pitch is t/phi.",
             bad_input="s is taken as unit; any c, phi and t are valid."),
    Function("twist_to_screw", MODULE, screw.from_twist, (vector("xi", 6),), MOTION, degree=3,
             note="phi = |w| may exceed pi; twist_to_screw(se3_log(T)) = se3_to_screw(T).",
             codes=tuple((code, when.replace("d/|d|", "v/|v|").replace("|d|", "|v|")
                          .replace("phi below", "|w| below").replace("phi^2", "|w|^2"))
                         for code, when in NO_ROTATION),
             bad_input="Any twist is valid."),
)
