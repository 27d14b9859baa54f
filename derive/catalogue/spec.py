"""What an emitted function is: a name, typed inputs and outputs, and the math
that computes its outputs from its inputs.  Declared once, in the catalogue
module of its mathematical object; validated hard, with messages that say how
to fix the declaration.
"""
from __future__ import annotations

import inspect
from functools import lru_cache
import math
import keyword
import re
from dataclasses import dataclass
from typing import Callable

import sympy as sp

from ..geometry.piecewise import Block, Choose, leaf
from ..geometry.series import Precision


class CatalogueError(ValueError):
    pass


@dataclass(frozen=True)
class Arg:
    """A parameter: `rows`×`cols` reals, row-major.  `passing` says how C sees it:
    an input is an 'array' (const double w[3]) or a 'value' (double angle); an
    output is an 'array' (double R[9]), a 'pointer' (double *angle) or the
    'return' value.  `ctype` 'int' marks a returned status code."""
    name: str
    rows: int
    cols: int = 1
    passing: str = "array"
    ctype: str = "real"          # 'real' (double/float) or 'int' (a status code)
    manifold: str = ""           # 'so3', 'se3', 'quat': an element of the group, whose
                                 # Jacobians take the right perturbation (tangent.py)

    @property
    def size(self) -> int:
        return self.rows * self.cols

    @property
    def tangent_size(self) -> int:
        """Columns of a Jacobian with respect to this input: the dimension of
        the group's tangent space, or the number of entries."""
        return {"so3": 3, "se3": 6, "quat": 3}.get(self.manifold, self.size)

    def symbols(self) -> sp.Matrix:
        """The input as a matrix of real symbols named name_0 … name_{size-1},
        the indices zero-padded to one width (T_00 … T_15), so that sums are
        printed in the order of the entries."""
        return sp.Matrix(self.rows, self.cols, _symbols(self.name, self.size))


@lru_cache(maxsize=None)
def _symbols(name: str, size: int) -> tuple:
    width = len(str(size - 1))
    return tuple(sp.Symbol(f"{name}_{i:0{width}d}", real=True) for i in range(size))


def vector(name: str, n: int) -> Arg:
    return Arg(name, n, 1)


def matrix(name: str, n: int) -> Arg:
    return Arg(name, n, n)


def scalar(name: str) -> Arg:
    """A scalar input, passed by value."""
    return Arg(name, 1, 1, "value")


def returned(name: str, ctype: str = "real") -> Arg:
    """A scalar output that is the C return value."""
    return Arg(name, 1, 1, "return", ctype)


def rotation(name: str) -> Arg:
    """A rotation matrix, 3×3 on SO(3): Jacobians by R exp([δ]×)."""
    return Arg(name, 3, 3, manifold="so3")


def transform(name: str) -> Arg:
    """A homogeneous transform, 4×4 on SE(3): Jacobians by T exp(δ), δ = (v, ω)."""
    return Arg(name, 4, 4, manifold="se3")


def quaternion(name: str) -> Arg:
    """A quaternion (w, x, y, z) as its rotation: Jacobians by q ⊗ (1, δ/2), 3 columns."""
    return Arg(name, 4, 1, manifold="quat")


@dataclass(frozen=True)
class Function:
    """One emitted function.  `math(*inputs[, precision])` returns a sympy Matrix,
    a tuple of expressions or a Block whose results list the outputs' entries
    in order."""
    name: str
    module: str
    math: Callable
    inputs: tuple[Arg, ...]
    outputs: tuple[Arg, ...]
    note: str = ""               # shown after the docstring: domain, conventions
    bad_input: str = ""          # what inputs outside the domain give (required)
    degree: int = 1              # outputs stay finite while entries are below
                                 # HUGE ** (1 / degree) (see finite_bound); 1 only
                                 # where entries are just moved or negated.  Said
                                 # by hand in the catalogue (a count of products
                                 # cannot see that a Taylor branch runs only near 0),
                                 # checked by the fuzz tests; derived from the calls
                                 # for functions of your own (generate._degree)
    codes: tuple[tuple[int, str], ...] = ()   # a returned status: (code, when), 0 not
                                              # listed: e.g. ((1, "the axis is zero"),)
    jacobians: tuple[str, ...] = ()   # inputs to differentiate by: adds d<out>_d<in>
                                      # for every real output (jacobians.py)
    domain: Callable | None = None    # where it is well-conditioned, for the checks:
                                      # domain(*inputs as numpy arrays) -> bool
    divides: bool = False             # finite input may give Inf or NaN (a division by
                                      # zero of its own math): no finite_bound claimed
    kink: str = ""                    # where an output is not differentiable, e.g.
                                      # "R1 = R2 (d = 0)": the tests of derivatives read it

    @property
    def doc(self) -> str:
        return inspect.getdoc(self.math) or ""

    @property
    def jacobian_outputs(self) -> tuple[Arg, ...]:
        """d<out>_d<in> for every real output and each input named in
        `jacobians`: rows the output's entries, columns the input's tangent
        coordinates, row-major; after the outputs, in their order."""
        return tuple(j for j, _, _ in self.jacobian_pairs)

    @property
    def jacobian_pairs(self) -> tuple[tuple[Arg, Arg, Arg], ...]:
        """(Jacobian, output, input) for each of jacobian_outputs."""
        inputs = {a.name: a for a in self.inputs}
        return tuple((Arg(f"d{o.name}_d{i}", o.size, inputs[i].tangent_size), o, inputs[i])
                     for o in self.outputs if o.ctype == "real" for i in self.jacobians)

    @property
    def results(self) -> tuple[Arg, ...]:
        """What the C function writes: the outputs, then the Jacobians."""
        return self.outputs + self.jacobian_outputs

    @property
    def returns(self) -> Arg | None:
        ret = [a for a in self.outputs if a.passing == "return"]
        return ret[0] if ret else None

    def reads(self, precision: Precision) -> tuple[tuple[bool, ...], ...]:
        """Per input, per entry: does the math read it (in a value or a
        branch condition)?"""
        used = self.block(precision).free_symbols()
        return tuple(tuple(s in used for s in a.symbols()) for a in self.inputs)

    def finite_bound(self, precision: Precision) -> float:
        """Every output is finite when every input entry is finite and at most
        this in magnitude: (largest finite / 1e4) ** (1 / degree), rounded
        down to a power of ten (any finite input when degree is 1; 0, no
        claim, where the function divides).  The fuzz tests check it."""
        if self.divides:
            return 0.0
        if self.degree == 1:
            return math.inf
        return precision.entry_bound(self.degree)

    def block(self, precision: Precision) -> Block:
        """The math at `precision`, as a Block over the input symbols."""
        return _block(self, precision)


@lru_cache(maxsize=None)
def _block(f: Function, precision: Precision) -> Block:
    """Function.block, built and validated once per precision."""
    from .calls import Recorder
    args = [a.symbols()[0] if a.passing == "value" else a.symbols() for a in f.inputs]
    with Recorder(precision) as calls:
        if "precision" in inspect.signature(f.math).parameters:
            out = f.math(*args, precision=precision)
        else:
            out = f.math(*args)
    if not isinstance(out, Block):
        out = leaf(_entries(f, out))
    out = out.after(calls.lets)
    _validate(f, out, sum(a.size for a in f.outputs))
    if f.jacobians:
        from ..geometry.jacobians import with_jacobians
        out = with_jacobians(out, f)
        _validate(f, out, sum(a.size for a in f.results))
    return out


def _entries(f: Function, out) -> tuple:
    """The row-major entries of what `math` returned: a Matrix, a scalar, or a
    tuple of them (one per output) or of entries."""
    parts = out if isinstance(out, (tuple, list)) else (out,)
    entries = []
    for part in parts:
        if isinstance(part, sp.MatrixBase):
            entries += [part[i, j] for i in range(part.rows) for j in range(part.cols)]
        else:
            entries.append(part)
    if all(isinstance(p, sp.MatrixBase) for p in parts) and len(parts) == len(f.outputs):
        for p, a in zip(parts, f.outputs):       # one matrix per output: of its shape
            if p.shape != (a.rows, a.cols):
                raise CatalogueError(f"function {f.name!r}: output {a.name!r} is "
                                     f"{a.rows}x{a.cols}, math returned a {p.rows}x{p.cols} "
                                     f"matrix for it")
    for e in entries:
        if not isinstance(sp.sympify(e), (sp.Expr, sp.logic.boolalg.BooleanAtom)):
            raise CatalogueError(f"function {f.name!r}: math returned {e!r}, which is not a "
                                 f"SymPy expression")
    return tuple(entries)


_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# Names a function or parameter cannot have: C and C++ keywords, the <math.h>
# names the code calls, `ca` (the casadi module), CSE temporaries and names
# with a leading underscore (the emitters' own).
_TAKEN = set("""auto break case char const continue default do double else enum extern float
for goto if inline int long register restrict return short signed sizeof static struct switch
typedef union unsigned void volatile while bool true false class new delete this template
typename namespace operator private public protected virtual friend explicit mutable using try
catch throw NULL INFINITY NAN HUGE_VAL HUGE_VALF ca""".split()) | {
    n + s for n in ("sin", "cos", "tan", "atan", "atan2", "sqrt", "fabs", "copysign", "fmax",
                    "fmin", "exp", "log", "asin", "acos", "pow", "hypot", "floor", "ceil")
    for s in ("", "f")}
_RESERVED = re.compile(r"^(t\d+|_.*|ca)$")    # CSE temporaries, emitter names, the casadi module
_PASSING = {"input": ("array", "value"), "output": ("array", "pointer", "return")}


def _validate(f: Function, block: Block, size: int) -> None:
    where = (f"function {f.name!r} ({f.module})" if f.module.endswith(".py")
             else f"catalogue function {f.name!r} ({f.module})")
    _validate_jacobians(f, where)
    names = [a.name for a in f.inputs + f.results]
    for n in [f.name] + names:
        if not _IDENT.match(n) or keyword.iskeyword(n):
            raise CatalogueError(f"{where}: {n!r} is not a valid C and Python identifier")
        if n in _TAKEN or _RESERVED.match(n):
            raise CatalogueError(f"{where}: the name {n!r} is taken (a C or C++ keyword, a "
                                 f"<math.h> function, `ca`, t<digits> or a leading _); "
                                 f"rename it")
    entry_names = {s.name: a.name for a in f.inputs for s in a.symbols()}
    for n in names:
        if n in entry_names and entry_names[n] != n:
            raise CatalogueError(f"{where}: the name {n!r} is that of an entry of "
                                 f"{entry_names[n]!r} in the code ({entry_names[n]}_0, ...); "
                                 f"rename one")
    if len(set(names)) != len(names):
        raise CatalogueError(f"{where}: parameter names {names} repeat; give each its own")
    if not f.bad_input:
        raise CatalogueError(f"{where}: say what bad input gives (bad_input=...): inputs "
                             f"off the domain, such as a matrix that is not orthogonal")
    if not (isinstance(f.degree, int) and f.degree >= 1):
        raise CatalogueError(f"{where}: degree must be an integer >= 1 (the growth of the "
                             f"largest intermediate, e.g. 2 for squares of the inputs)")
    status = f.returns is not None and f.returns.ctype == "int"
    if status != bool(f.codes) or any(code == 0 for code, _ in f.codes):
        raise CatalogueError(f"{where}: a function returns an int status exactly when it "
                             f"lists its non-zero codes: codes=((1, 'when ...'), ...)")
    if sum(1 for a in f.outputs if a.passing == "return") > 1:
        raise CatalogueError(f"{where}: at most one output can be the return value")
    for role, args in (("input", f.inputs), ("output", f.outputs)):
        for a in args:
            if a.passing not in _PASSING[role] or (a.passing != "array" and a.size != 1):
                raise CatalogueError(f"{where}: {role} {a.name!r} cannot be passed as "
                                     f"{a.passing!r}; use one of {_PASSING[role]} (scalars only "
                                     f"for all but 'array')")
    inputs = set().union(*(a.symbols().free_symbols for a in f.inputs))
    _validate_block(block, inputs, set(inputs), size, names, where, ())


def _validate_jacobians(f: Function, where: str) -> None:
    inputs = {a.name: a for a in f.inputs}
    outputs = {a.name: a for a in f.outputs}
    if isinstance(f.jacobians, str):
        raise CatalogueError(f"{where}: jacobians={f.jacobians!r} is a string; give a tuple of "
                             f"input names, e.g. jacobians=({f.jacobians!r},)")
    for n in f.jacobians:
        if n in outputs:
            kind = "a status" if outputs[n].ctype == "int" else "an output"
            raise CatalogueError(f"{where}: jacobians names inputs to differentiate by; {n!r} is "
                                 f"{kind}{' and has no Jacobian' if kind == 'a status' else ''}"
                                 f" (the inputs: {sorted(inputs)})")
        if n not in inputs:
            raise CatalogueError(f"{where}: jacobians names {n!r}, which is not an input; "
                                 f"use one of {sorted(inputs)}")
    if len(set(f.jacobians)) != len(f.jacobians):
        raise CatalogueError(f"{where}: jacobians {f.jacobians} repeats an input; name each once")
    if f.jacobians and not f.jacobian_outputs:
        raise CatalogueError(f"{where}: jacobians asked for, but every output is a status; "
                             f"a status has no Jacobian")


def _validate_block(block, inputs, known, size, names, where, labels):
    """Every let and result of `block` reads only inputs and earlier lets (a
    walk of the tree, each binding once); every result has `size` values."""
    known = set(known)
    branch = " / ".join(labels) or "result"
    for let in block.lets:
        if isinstance(let, Choose):
            _validate_block(let.block, inputs, known, len(let.symbols), names, where, labels)
            symbols = let.symbols
        else:
            _check_free(let.value, known, where, branch, f"let {let.symbol}")
            symbols = (let.symbol,)
        for symbol in symbols:
            if symbol in known and symbol not in inputs:
                raise CatalogueError(f"{where}: {symbol} is bound twice (here and in an "
                                     f"enclosing block, which it would shadow); rename one")
            if symbol in inputs or str(symbol) in names:
                raise CatalogueError(f"{where}: let {symbol} shadows a parameter; rename it")
            name = str(symbol)
            if not _IDENT.match(name) or keyword.iskeyword(name) or _RESERVED.match(name):
                raise CatalogueError(f"{where}: let name {name!r} is not an identifier or is "
                                     f"reserved (t<digits>, a leading _, ca); rename it")
        known.update(symbols)
    if block.result is not None:
        if len(block.result) != size:
            raise CatalogueError(f"{where}, branch {branch!r}: {len(block.result)} values for "
                                 f"outputs of total size {size}; check the outputs' shapes")
        for i, r in enumerate(block.result):
            _check_free(r, known, where, branch, f"output entry {i}")
    for b in block.branches or ():
        _check_free(sp.sympify(b.condition), known, where, branch, "a branch condition")
        _validate_block(b.body, inputs, known, size, names, where, labels + (b.label,))


def _check_free(expr, known, where, branch, what):
    unknown = sorted(map(str, expr.free_symbols - known))
    if unknown:
        raise CatalogueError(f"{where}, branch {branch!r}, {what}: symbols {unknown} are "
                             f"neither inputs nor earlier lets; add them as inputs or Lets")
