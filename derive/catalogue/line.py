"""Plücker lines and dual vectors, emitted to generated/c/rbm_line.[ch]: a line or
a dual vector is L[6] = (s, s0), direction first, moment second."""
from ..geometry import lines
from .se3 import transform
from .spec import Function, returned, vector

MODULE = "line"
TITLE = "Pluecker lines and dual vectors: construction, distances, angles, the common normal"
ZERO = "the direction is zero (|d|^2 below the smallest normal number): L = 0"
AXIS = ("L need not be a line: any dual vector (v, w) is read through its axis, the line "
        "through v x w / |v|^2 along v.")
LINES = ("L1 and L2 need not be lines: dual vectors are read through their axes, and "
         "any positive multiple of a line gives the same result (a negative one reverses "
         "its direction); a zero direction gives a finite result of no meaning, as does a "
         "direction shorter than 1e-60 (float: 1e-6).")


def line(name):
    return vector(name, 6)


FUNCTIONS = (
    Function("line_from_points", MODULE, lines.from_points, (vector("p", 3), vector("q", 3)),
             (line("L"), returned("status", "int")), degree=4,
             codes=((1, "the points coincide (|q - p|^2 below the smallest normal number): "
                        "L = 0"),),
             bad_input="Any points are valid."),
    Function("line_from_point_dir", MODULE, lines.from_point_dir,
             (vector("p", 3), vector("d", 3)), (line("L"), returned("status", "int")),
             degree=2, codes=((1, ZERO),),
             bad_input="Any point and direction are valid; d need not be unit."),
    Function("line_closest_point", MODULE, lines.closest_point, (line("L"),),
             (vector("c", 3), returned("status", "int")), degree=3,
             codes=((1, "the direction is zero: c = 0"),), bad_input=AXIS),
    Function("line_normalize", MODULE, lines.normalize, (line("L"),),
             (line("Ln"), returned("status", "int")), degree=3,
             codes=((1, "the direction is zero: Ln = 0"),), bad_input=AXIS),
    Function("line_point_distance", MODULE, lines.point_distance, (line("L"), vector("p", 3)),
             (returned("d"),), degree=lines.PAIR_DEGREE,
             bad_input=AXIS + " A zero direction gives 0, one shorter than 1e-60 (float: 1e-6) a "
                              "finite result of no meaning."),
    Function("line_distance", MODULE, lines.distance, (line("L1"), line("L2")),
             (returned("d"),), degree=lines.PAIR_DEGREE,
             note="Along the common normal; for lines parallel to working precision ("
                  + lines.PARALLEL_SIN + ", u the unit roundoff), the distance of parallel "
                  "lines. Ill-conditioned for nearly parallel lines: the error grows like "
                  "u |c2 - c1| / sin(alpha), never beyond |c2 - c1|.",
             bad_input=LINES),
    Function("line_angle", MODULE, lines.angle, (line("L1"), line("L2")),
             (returned("alpha"),), degree=4, note="alpha in [0, pi].", bad_input=LINES),
    Function("line_common_normal", MODULE, lines.common_normal, (line("L1"), line("L2")),
             (line("N"), vector("p1", 3), vector("p2", 3), returned("status", "int")),
             degree=lines.PAIR_DEGREE,
             note="N = (n, p1 x n) with n = s1 x s2 / |s1 x s2|; p1 on L1 and p2 on L2 are "
                  "its feet, and a = (p2 - p1).n is the signed distance: the dual part of "
                  "L1.L2 is -a sin(alpha). The lines are parallel when |s1 x s2|^2 <= "
                  "DBL_EPSILON |s1|^2 |s2|^2 (float: FLT_EPSILON).",
             codes=((1, "the lines are parallel: N is the normal through p1 = L1's point "
                        "closest to the origin"),
                    (2, "the lines coincide (parallel, and |p2 - p1|^2 <= DBL_EPSILON "
                        "(|c1|^2 + |c2|^2), c1, c2 their points closest to the origin; "
                        "float: FLT_EPSILON): N = 0, p1 = c1, p2 = p1's foot on L2")),
             bad_input=LINES),
    Function("line_transform", MODULE, lines.transform, (transform("T"), line("L")),
             (line("Lt"),), degree=3,
             bad_input="T need not be rigid and L need not be a line: Lt = (R s, R s0 + "
                       "d x R s), the plain products."),
    Function("dual_dot", MODULE, lines.dual_dot, (line("A"), line("B")), (vector("d", 2),),
             degree=2, note="d = (real, dual).", bad_input="Any dual vectors are valid."),
    Function("dual_cross", MODULE, lines.dual_cross, (line("A"), line("B")), (line("C"),),
             degree=2, bad_input="Any dual vectors are valid."),
)
