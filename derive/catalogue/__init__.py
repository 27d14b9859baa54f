"""The catalogue: every emitted function, declared once, grouped by module.

To add a module, write derive/geometry/<name>.py (the math), declare its
functions in derive/catalogue/<name>.py (MODULE, TITLE, FUNCTIONS) and list
it in MODULES below; `make` then emits its C and CasADi code.
"""
from . import axis_angle, cayley, dq, euler, line, mrp, quat, screw, se3, so3
from .spec import Arg, CatalogueError, Function

__all__ = ["Arg", "CatalogueError", "Function", "MODULES", "functions"]

MODULES = {m.MODULE: m for m in (so3, quat, cayley, mrp, axis_angle, euler, se3, line, screw, dq)}


def functions():
    """All functions, module by module, in declaration order."""
    return [f for m in MODULES.values() for f in m.FUNCTIONS]
