"""rbm: symbolic derivation and C99 / CasADi code generation for rigid-body
motion.  Installed as the package `rbm_derive`; in the checkout, `derive`.

Your own functions (docs/your-functions.md), in a file that rbm-derive reads:

    import rbm_derive as rbm

    def between(Z, Ti, Tj):
        "r = log(Z^-1 Ti^-1 Tj), the error of a relative-pose measurement Z."
        return rbm.se3.log(rbm.se3.compose(rbm.se3.inverse(Z), rbm.se3.relative(Tj, Ti)))

    FUNCTIONS = [rbm.Function(name="between", math=between,
                              inputs=(rbm.transform("Z"), rbm.transform("Ti"), rbm.transform("Tj")),
                              outputs=(rbm.vector("r", 6),), jacobians=("Ti", "Tj"))]

Every catalogue function MODULE_OP is rbm.MODULE.OP (rbm.se3.log, rbm.quat.to_rot);
one whose name does not start with its module's by its full name
(rbm.quat.rot_to_quat, rbm.line.dual_dot).
"""
from .catalogue import MODULES as _MODULES
from .catalogue.calls import CallError, Module as _Module
from .catalogue.spec import (Arg, CatalogueError, matrix, quaternion, returned, rotation,
                             scalar, transform, vector)
from .catalogue.spec import Function as _Function

__all__ = ["Function", "Arg", "CatalogueError", "CallError", "vector", "matrix", "scalar",
           "returned", "rotation", "transform", "quaternion", *_MODULES]


def Function(name, math, inputs, outputs, jacobians=(), note="", bad_input="",
             domain=None, codes=()) -> _Function:
    """A function of your own: `math(*inputs)` returns its outputs (a SymPy
    expression for one scalar, a Matrix of the output's shape, or a tuple of
    them), calling catalogue functions as rbm.MODULE.OP(...); `jacobians`
    names the inputs to differentiate by (d<out>_d<in> for every real output).
    `bad_input` says what input outside the domain gives (by default, what
    the functions called say).  `domain(*inputs)`, given numpy arrays of the
    inputs' shapes (floats for scalars), says where the function is
    well-conditioned: rbm-derive --check measures it there only.  A returned
    int status lists its non-zero codes: codes=((1, "when ..."),)."""
    return _Function(name=name, module="", math=math, inputs=tuple(inputs),
                     outputs=tuple(outputs), note=note, bad_input=bad_input,
                     jacobians=tuple(jacobians) if not isinstance(jacobians, str) else jacobians,
                     domain=domain, codes=tuple(codes))


for _name, _module in _MODULES.items():
    globals()[_name] = _Module(_name, _module.FUNCTIONS)
