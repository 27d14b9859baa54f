"""The catalogue: every emitted function, declared once, grouped by module.

To add a module, write derive/geometry/<name>.py (the math), declare its
functions in derive/catalogue/<name>.py and list it in MODULES below; `make`
then emits its C and CasADi code, and the tests pick it up.
"""
from . import so3
from .spec import Arg, CatalogueError, Function

MODULES = {m.MODULE: m.FUNCTIONS for m in (so3,)}


def functions():
    """All functions, module by module, in declaration order."""
    return [f for fs in MODULES.values() for f in fs]
