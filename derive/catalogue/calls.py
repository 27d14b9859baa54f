"""Catalogue functions called from other math: `rbm_derive.se3.log(T)` inside
a user's function (or a catalogue one) binds the called function's branched
block to fresh symbols, which it returns shaped as its outputs.

While a function's math runs (spec._block), a Recorder collects the calls:
each call's arguments that are not plain symbols get a Let of their own, and
its block becomes a Choose of its outputs; the function's block is then its
result after those bindings, so the called code is emitted once, with its
branches, where the caller reads it.
"""
from __future__ import annotations

import threading
from collections import Counter

import sympy as sp

from ..geometry.piecewise import Choose, Let

_STATE = threading.local()


class CallError(ValueError):
    pass


class Recorder:
    """The calls made while one function's math runs, at one precision."""

    def __init__(self, precision):
        self.precision = precision
        self.lets: list = []
        self.count: Counter = Counter()
        self.called: list = []          # (Choose, catalogue function) per call, in order

    def __enter__(self):
        stack = getattr(_STATE, "stack", [])
        _STATE.stack = stack + [self]
        return self

    def __exit__(self, *exc):
        _STATE.stack = _STATE.stack[:-1]


def _current() -> Recorder:
    stack = getattr(_STATE, "stack", [])
    if not stack:
        raise CallError("catalogue functions such as rbm_derive.se3.log are called inside a "
                        "Function's math, which rbm-derive runs (they return symbols bound to "
                        "the called code); call them there")
    return stack[-1]


def _entries(f, a, value) -> list:
    """The row-major entries of the argument `value` for the input `a` of f."""
    where = f"rbm_derive call of {f.name}, argument {a.name!r}"
    if a.passing == "value":
        if isinstance(value, sp.MatrixBase):
            if value.shape != (1, 1):
                raise CallError(f"{where}: a scalar, got a {value.rows}x{value.cols} matrix")
            value = value[0, 0]
        try:
            e = sp.sympify(value)
        except (sp.SympifyError, TypeError) as exc:
            raise CallError(f"{where}: a scalar expression, got {value!r}") from exc
        if not isinstance(e, sp.Expr):
            raise CallError(f"{where}: a scalar expression, got {value!r}")
        return [e]
    if isinstance(value, (list, tuple)):
        value = sp.Matrix(value)
    if not isinstance(value, sp.MatrixBase):
        raise CallError(f"{where}: a {a.rows}x{a.cols} SymPy Matrix, got {type(value).__name__}")
    if value.shape != (a.rows, a.cols):
        raise CallError(f"{where}: a {a.rows}x{a.cols} matrix, got {value.rows}x{value.cols}")
    return [sp.sympify(value[i, j]) for i in range(a.rows) for j in range(a.cols)]


def call(f, *args):
    """f's outputs at `args` (SymPy expressions): fresh symbols bound to f's
    block with its inputs replaced by the arguments; one output as a scalar
    or a Matrix of its shape, several as a tuple."""
    rec = _current()
    if len(args) != len(f.inputs):
        names = ", ".join(a.name for a in f.inputs)
        raise CallError(f"rbm_derive call of {f.name}: {len(f.inputs)} arguments ({names}), "
                        f"got {len(args)}")
    rec.count[f.name] += 1
    tag = f"{f.name}{rec.count[f.name]}"
    mapping, arguments = {}, []
    for a, value in zip(f.inputs, args):
        for s, e in zip(a.symbols(), _entries(f, a, value)):
            if e.is_Symbol or e.is_Number:
                mapping[s] = e
            else:
                fresh = sp.Symbol(f"{tag}_{s}", real=True)
                arguments.append(Let(fresh, e))
                mapping[s] = fresh
    block = f.block(rec.precision)
    own = {s: sp.Symbol(f"{tag}_{s}", real=True) for s in block.bound()}   # one call's names
    body = block.xreplace({**mapping, **own}, binders=True)
    results, bound = list(body.results()), body.bound()
    outputs, kept, chosen_symbols, k = [], [], [], 0
    for o in f.outputs:
        entries = []
        for i in range(o.size):
            first = results[0][k]          # the same symbol or number in every branch: as is
            if (first.is_Symbol or first.is_Number) and first not in bound and \
                    all(r[k] == first for r in results[1:]):
                entries.append(first)
            else:
                entries.append(sp.Symbol(f"{tag}_{o.name}{i}" if o.size > 1 else
                                         f"{tag}_{o.name}", real=True))
                kept.append(k)
                chosen_symbols.append(entries[-1])
            k += 1
        outputs.append(entries)
    body = body.map(lambda r: tuple(r[i] for i in kept))
    arguments_entries = tuple(tuple(mapping.get(s, s) for s in a.symbols()) for a in f.inputs)
    chosen = Choose(tuple(chosen_symbols), body,
                    call=(f, arguments_entries, tuple(tuple(o) for o in outputs)))
    rec.lets += arguments + [chosen]
    rec.called.append((chosen, f))
    shaped = [o[0] if a.size == 1 else sp.Matrix(a.rows, a.cols, o)
              for a, o in zip(f.outputs, outputs)]
    return shaped[0] if len(shaped) == 1 else tuple(shaped)


class Module:
    """A catalogue module's functions as callables: so3.exp, quat.rot_to_quat."""

    def __init__(self, name: str, functions):
        self.__name__ = name
        self._functions = {}
        for f in functions:
            op = f.name[len(name) + 1:] if f.name.startswith(name + "_") else f.name
            self._functions[op] = f

    def __getattr__(self, op):
        try:
            f = self.__dict__["_functions"][op]
        except KeyError:
            raise AttributeError(f"rbm_derive.{self.__name__} has no function {op!r}; it has "
                                 f"{', '.join(sorted(self._functions))}") from None

        def called(*args):
            return call(f, *args)
        called.__name__ = op
        called.__doc__ = f"{f.name}({', '.join(a.name for a in f.inputs)}): {f.doc}"
        return called

    def __dir__(self):
        return sorted(self._functions)
