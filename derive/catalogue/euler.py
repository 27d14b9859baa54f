"""The Euler-angle functions of the 12 sequences, emitted to
generated/c/rbm_euler.[ch]: euler_SEQ_to_rot, euler_SEQ_to_quat, rot_to_euler_SEQ."""
import inspect

from ..geometry import euler
from .spec import Function, matrix, returned, rotation, vector

MODULE = "euler"
TITLE = ("Euler angles, the 12 intrinsic sequences: to and from rotation matrices, and the "
         "angle rates of the body angular velocity")


def _for(sequence: str, math):
    """math(sequence, ...) as a function of the remaining arguments, its
    docstring naming the sequence's axes."""
    doc = inspect.getdoc(math)
    for role, axis in zip("ijk", sequence):
        doc = (doc.replace(f"E_{role}", axis.upper()).replace(f"q_{role}", f"q_{axis}")
               .replace(f"row {role}", f"row {'xyz'.index(axis)}")
               .replace(f"column {role}", f"column {'xyz'.index(axis)}")
               .replace(f"e_{role}", f"e_{axis}"))

    def f(*args, **kwargs):
        return math(sequence, *args, **kwargs)
    f.__doc__ = doc
    params = list(inspect.signature(math).parameters.values())[1:]
    f.__signature__ = inspect.Signature(params)
    f.__wrapped__ = math                  # the math common to every sequence
    return f


def _functions(seq: str):
    proper = seq[0] == seq[2]
    middle = "[0, pi]" if proper else "[-pi/2, pi/2]"
    return (
        Function(f"euler_{seq}_to_rot", MODULE, _for(seq, euler.to_rot), (vector("a", 3),),
                 (rotation("R"),), bad_input="Any angles are valid."),
        Function(f"euler_{seq}_to_quat", MODULE, _for(seq, euler.to_quat), (vector("a", 3),),
                 (vector("q", 4),), bad_input="Any angles are valid."),
        Function(f"rot_to_euler_{seq}", MODULE, _for(seq, euler.from_rot), (rotation("R"),),
                 (vector("a", 3), returned("status", "int")), degree=2,
                 note=f"a0, a2 in (-pi, pi], a1 in {middle}.",
                 codes=((1, "gimbal lock, |cos a1| (|sin a1| where the first axis is "
                            "repeated) at most u, the unit roundoff: a2 = 0 and a0 carries "
                            "the rotation about the locked axes"),),
                 bad_input="R need not be orthogonal: the angles are atan2 of pairs of "
                           "entries; any matrix gives finite angles, of no meaning if it is "
                           "far from SO(3)."),
        Function(f"euler_{seq}_rates", MODULE, _for(seq, euler.rates), (vector("a", 3),),
                 (matrix("E", 3),), note="w = E a_dot, w in the moving frame (R^T R_dot = [w]x).",
                 bad_input="Any angles are valid."),
        Function(f"euler_{seq}_rates_inv", MODULE, _for(seq, euler.rates_inv), (vector("a", 3),),
                 (matrix("Ei", 3), returned("status", "int")),
                 note=f"a_dot = Ei w, w in the moving frame; det E = {'-sin a1' if proper else 'cos a1 or -cos a1'}.",
                 codes=((1, "gimbal lock, |det E| at most u, the unit roundoff: Ei is det E "
                            "times the inverse (the adjugate), finite"),),
                 bad_input="Any angles are valid."),
    )


FUNCTIONS = tuple(f for seq in euler.SEQUENCES for f in _functions(seq))
