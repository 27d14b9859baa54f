"""rbm-derive: your own functions, composed of the catalogue's, derived,
differentiated and emitted as the catalogue's C99 and CasADi.

    rbm-derive FILE.py [FILE.py ...] --out DIR [--check] [--fuzz SECONDS]

Each FILE.py defines FUNCTIONS, a sequence of rbm_derive.Function; the
output is DIR/c/STEM.h, DIR/c/STEM.c and DIR/casadi/STEM.py for FILE =
STEM.py.  A bad declaration stops with a message that names the function
and writes nothing.  --check compiles the C and measures it, values and
Jacobians in double and float, against the declaration at 50 digits
(check.py); --fuzz runs the fuzz harness on it for SECONDS (clang).
"""
from __future__ import annotations

import argparse
import dataclasses
import keyword
import runpy
import sys
import time
import traceback
from pathlib import Path

import sympy as sp

from . import build
from .catalogue import CatalogueError
from .catalogue.calls import CallError, Recorder
from .catalogue.spec import Arg, Function, _IDENT
from .codegen import c, casadi_
from .geometry.piecewise import Choose
from .geometry.series import DOUBLE, TARGETS

USAGE = "rbm-derive FILE.py [FILE.py ...] --out DIR [--check] [--fuzz SECONDS]"
CONVENTIONS = build.CONVENTIONS + (
    "A Jacobian d<out>_d<in> has the output's entries as rows and the input's",
    "tangent coordinates as columns (R exp([d]x), T exp(d) with d = (v, w), a",
    "quaternion as its rotation; plain entries otherwise), row-major; pass",
    "NULL for one you do not need: it is neither computed nor written.",
)


class DeclarationError(ValueError):
    pass


def _as_rbm_derive() -> None:
    """Make `import rbm_derive` in a user's file give this very package (in
    the checkout it is `derive`), so that its Functions are this generator's."""
    root = __name__.split(".")[0]
    if root == "rbm_derive":
        return
    for name, module in list(sys.modules.items()):
        if name == root or name.startswith(root + "."):
            sys.modules.setdefault("rbm_derive" + name[len(root):], module)


def load(path: Path) -> tuple[str, list[Function]]:
    """(stem, declared functions) of a user's file."""
    _as_rbm_derive()
    stem = path.stem
    if not path.is_file():
        raise DeclarationError(f"{path}: no such file")
    if not _IDENT.match(stem) or keyword.iskeyword(stem):
        raise DeclarationError(f"{path}: the file's name {stem!r} names the C and Python "
                               f"files it gives, so it must be an identifier; rename it")
    try:
        namespace = runpy.run_path(str(path), run_name=f"rbm_user_{stem}")
    except Exception as e:
        raise DeclarationError(f"{path}: importing it failed:\n"
                               + "".join(traceback.format_exception_only(type(e), e))) from e
    if "FUNCTIONS" not in namespace:
        raise DeclarationError(f"{path}: defines no FUNCTIONS; add FUNCTIONS = "
                               f"[rbm_derive.Function(name=..., math=..., inputs=(...), "
                               f"outputs=(...))]")
    declared = namespace["FUNCTIONS"]
    if isinstance(declared, Function):
        declared = [declared]
    if not isinstance(declared, (list, tuple)) or not declared:
        raise DeclarationError(f"{path}: FUNCTIONS must be a non-empty list of "
                               f"rbm_derive.Function, got {declared!r}")
    for i, f in enumerate(declared):
        if not isinstance(f, Function):
            raise DeclarationError(f"{path}: FUNCTIONS[{i}] is {type(f).__name__}, not an "
                                   f"rbm_derive.Function(...)")
    return stem, [dataclasses.replace(f, module=f"{stem}.py") for f in declared]


def _check_declaration(f: Function) -> None:
    where = f"function {f.name!r} ({f.module})"
    if not callable(f.math):
        raise DeclarationError(f"{where}: math must be a function of the inputs")
    if not f.outputs:
        raise DeclarationError(f"{where}: no outputs; declare them, e.g. "
                               f"outputs=(rbm_derive.vector('r', 6),)")
    for role, args in (("inputs", f.inputs), ("outputs", f.outputs)):
        for a in args:
            if not isinstance(a, Arg):
                raise DeclarationError(f"{where}: {role} holds {a!r}; use rbm_derive.vector, "
                                       f"matrix, scalar, returned, rotation, transform or "
                                       f"quaternion")


def prepare(functions: list[Function]) -> list[Function]:
    """The functions validated, with their growth degree and bad-input text
    where the declaration leaves them out, and their blocks built at every
    target (so that errors show here, before anything is written)."""
    ready = []
    for f in functions:
        _check_declaration(f)
        where = f"function {f.name!r} ({f.module})"
        try:
            with Recorder(DOUBLE) as calls:
                args = [a.symbols()[0] if a.passing == "value" else a.symbols() for a in f.inputs]
                out = f.math(*args)
            degree = _degree(calls, out, f)
            called = sorted({g.name for _, g in calls.called})
            bad = f.bad_input or (
                "Input outside the domains of the catalogue functions it calls ("
                + ", ".join(called) + ") gives what they document for their arguments."
                if called else "Any input is valid: the plain arithmetic of its math.")
            g = dataclasses.replace(f, degree=max(f.degree, degree), bad_input=bad,
                                    divides=_divides(calls, out))
            for p in TARGETS:
                g.block(p)
        except (CatalogueError, CallError) as e:
            msg = str(e)
            raise DeclarationError(msg if msg.startswith("function ") else f"{where}: {msg}") \
                from e
        except Exception as e:
            raise DeclarationError(f"{where}: its math failed: "
                                   + "".join(traceback.format_exception_only(type(e), e))
                                   + "".join(traceback.format_tb(e.__traceback__)[-2:])) from e
        ready.append(g)
    return ready


def _divides(calls: Recorder, out) -> bool:
    """Can the function's own math (not the catalogue functions it calls)
    give Inf or NaN for finite input: a division, a root or a function
    other than sin, cos, atan, |x|, min and max?"""
    exprs = [let.value for let in calls.lets if not isinstance(let, Choose)]
    for e in out if isinstance(out, (tuple, list)) else (out,):
        exprs += list(e) if isinstance(e, sp.MatrixBase) else [sp.sympify(e)]
    safe = (sp.sin, sp.cos, sp.atan, sp.Abs, sp.Min, sp.Max)
    for e in exprs:
        for p in sp.sympify(e).atoms(sp.Pow):
            if p.base.free_symbols and not (p.exp.is_Integer and p.exp > 0):
                return True
        if any(not isinstance(g, safe) for g in sp.sympify(e).atoms(sp.Function)):
            return True
    return False


def _degree(calls: Recorder, out, f: Function) -> int:
    """How fast the largest intermediate grows with the inputs: a call of a
    function of degree d on arguments of degree k has degree d k; sums take the
    largest degree, products the sum (see Function.finite_bound)."""
    deg = {s: 1 for a in f.inputs for s in a.symbols()}

    def of(e):
        e = sp.sympify(e)
        if e.is_Symbol:
            return deg.get(e, 1)
        if e.is_Number or not e.free_symbols:
            return 0
        if isinstance(e, sp.Add):
            return max(of(a) for a in e.args)
        if isinstance(e, sp.Mul):
            return sum(of(a) for a in e.args)
        if isinstance(e, sp.Pow):
            return of(e.base) * (abs(int(e.exp)) if e.exp.is_Integer else 1)
        return max(of(a) for a in e.args)
    largest = 1
    function_of = {id(chosen): g for chosen, g in calls.called}
    for let in calls.lets:
        if isinstance(let, Choose):
            reads = let.block.free_symbols() - let.block.bound()
            k = max([deg.get(s, 1) for s in reads] or [1])
            called = function_of[id(let)]
            for s in let.symbols:
                deg[s] = called.degree * k
            largest = max(largest, called.degree * k)
        else:
            deg[let.symbol] = of(let.value)
            largest = max(largest, deg[let.symbol])
    entries = out if isinstance(out, (tuple, list)) else (out,)
    for e in entries:
        for x in (e if isinstance(e, sp.MatrixBase) else [e]):
            largest = max(largest, of(x))
    return largest


def render(stem: str, functions: list[Function], source: str) -> dict[str, str]:
    """{relative path: text}: c/STEM.h, c/STEM.c and casadi/STEM.py."""
    env = build._env()
    major, minor, patch = build.version()
    version = dict(major=major, minor=minor, patch=patch, text=f"{major}.{minor}.{patch}")
    title = "functions of your own, with their Jacobians, generated by rbm-derive"
    macro = stem.upper() + "_"
    views = [c.view(f, "", macro) for f in functions]
    parts = dict(prefix="", conventions=CONVENTIONS, macro=macro, user=True, version=version,
                 title=title, source=source, functions=views, header=f"{stem}.h",
                 version_function=False)
    files = {
        f"c/{stem}.h": env.get_template("c_header.h.j2").render(
            file=f"{stem}.h", guard=f"{macro}H", **parts),
        f"c/{stem}.c": env.get_template("c_source.c.j2").render(file=f"{stem}.c", **parts),
        f"casadi/{stem}.py": env.get_template("casadi.py.j2").render(
            file=f"{stem}.py", functions=[casadi_.view(f, "") for f in functions], user=True,
            source=source, version=version["text"],
            title="functions of your own as casadi.Functions, with their Jacobians."),
    }
    return files


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="rbm-derive", usage=USAGE,
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+", type=Path, metavar="FILE.py")
    ap.add_argument("--out", type=Path, required=True, metavar="DIR")
    ap.add_argument("--check", action="store_true",
                    help="compile the C and measure it against the declaration at 50 digits")
    ap.add_argument("--fuzz", type=float, metavar="SECONDS", default=0,
                    help="fuzz the C for SECONDS per file (needs clang with libFuzzer)")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    try:
        loaded, names = [], {}
        for path in args.files:
            stem, declared = load(path)
            if any(s == stem for s, _, _ in loaded):
                raise DeclarationError(f"{path}: two files named {stem}.py give the same "
                                       f"output files; rename one")
            for f in declared:
                if f.name in names:
                    raise DeclarationError(f"function {f.name!r} is declared twice ({f.module} "
                                           f"and {names[f.name]}); C names must be unique")
                names[f.name] = f.module
            loaded.append((stem, prepare(declared), path))
        files = {}
        for stem, functions, path in loaded:
            files.update(render(stem, functions, path.name))
    except DeclarationError as e:
        print(f"rbm-derive: {e}\nnothing written to {args.out}", file=sys.stderr)
        return 2
    changed = build.write(files, args.out, prune=False)     # other files in DIR stay
    for stem, functions, _ in loaded:
        print(f"{stem}: {', '.join(f.name for f in functions)} -> {args.out}/c/{stem}.[ch], "
              f"{args.out}/casadi/{stem}.py")
    print(f"{len(changed)} of {len(files)} files changed ({time.perf_counter() - start:.1f} s)")
    status = 0
    if args.check:
        from . import check
        for stem, functions, _ in loaded:
            status |= check.run(args.out, stem, functions)
    if args.fuzz:
        from . import check
        for stem, functions, _ in loaded:
            status |= check.fuzz(args.out, stem, functions, args.fuzz)
    return status


if __name__ == "__main__":
    sys.exit(main())
