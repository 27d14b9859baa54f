"""Branched definitions: a formula that is one closed form on one part of its
domain and a Taylor series (or another closed form) on another.

A `Block` is a list of named intermediate values followed either by the
result (a tuple of expressions, one per output scalar) or by a choice
between `Branch`es, each with its own `Block`.  The first branch whose
condition holds is taken; the last branch's condition is `true`.

An intermediate value is a `Let` (one expression) or a `Choose`: several
values computed by a branched block, e.g. the coefficients a, b of
Rodrigues' formula, from a Taylor series or from the closed form; the
formula that uses them is then written (and emitted) once.

The emitters turn branches into `if`/`else` in C and into `casadi.if_else`
in CasADi.  CasADi evaluates every branch, so a `Let` may name a `safe`
value: a point inside its branch's domain that replaces the let wherever the
branch is not taken, so that no branch produces NaN or Inf, in value or in
derivative, where it is not used ("safe where").
"""
from __future__ import annotations

from dataclasses import dataclass, field
from itertools import product
from typing import Callable, Iterator, Union

import sympy as sp


@dataclass(frozen=True)
class Let:
    """`symbol = value`; `safe` is used by CasADi where the block is not taken."""
    symbol: sp.Symbol
    value: sp.Expr
    safe: sp.Expr | None = None


@dataclass(frozen=True)
class Choose:
    """`symbols = block`: values from a branched block, for a shared formula.
    `call`: where the block is a catalogue function called from other math,
    (function, its arguments' entries, its outputs' entries), which the
    Jacobians read (jacobians.py)."""
    symbols: tuple[sp.Symbol, ...]
    block: "Block"
    call: tuple | None = field(default=None, compare=False, repr=False)


Binding = Union[Let, Choose]


@dataclass(frozen=True)
class Branch:
    """Take `body` when `condition` holds (and no earlier branch was taken)."""
    condition: sp.Basic
    body: "Block"
    label: str


@dataclass(frozen=True)
class Block:
    lets: tuple[Binding, ...] = ()
    result: tuple[sp.Expr, ...] | None = None
    branches: tuple[Branch, ...] | None = None

    def __post_init__(self):
        if (self.result is None) == (self.branches is None):
            raise ValueError("a Block has either a result or branches")
        if self.branches is not None and self.branches[-1].condition is not sp.true:
            raise ValueError("the last branch of a Block must have condition true")

    def map(self, f: Callable[[tuple], "tuple | Block"]) -> "Block":
        """The same branches, with each result r replaced by f(r) (a result or a block)."""
        if self.result is not None:
            new = f(self.result)
            if isinstance(new, Block):
                return Block(self.lets + new.lets, new.result, new.branches)
            return leaf(new, self.lets)
        return Block(self.lets, branches=tuple(
            Branch(b.condition, b.body.map(f), b.label) for b in self.branches))

    def after(self, lets) -> "Block":
        """This block preceded by `lets` (e.g. the definition of its inputs)."""
        return Block(tuple(lets) + self.lets, self.result, self.branches)

    def xreplace(self, mapping: dict, binders: bool = False) -> "Block":
        """The block with symbols replaced by `mapping` everywhere (values,
        safe values, results and conditions; with `binders`, the names it
        binds too)."""
        if not mapping:
            return self

        def bind(s):
            return mapping.get(s, s) if binders else s

        def entries(groups):
            return tuple(tuple(sp.sympify(e).xreplace(mapping) for e in g) for g in groups)

        def let_(let):
            if isinstance(let, Choose):
                call = let.call and (let.call[0], entries(let.call[1]), entries(let.call[2]))
                return Choose(tuple(bind(x) for x in let.symbols),
                              let.block.xreplace(mapping, binders), call)
            safe = None if let.safe is None else sp.sympify(let.safe).xreplace(mapping)
            return Let(bind(let.symbol), let.value.xreplace(mapping), safe)
        lets = tuple(let_(let) for let in self.lets)
        if self.result is not None:
            return Block(lets, tuple(sp.sympify(r).xreplace(mapping) for r in self.result))
        return Block(lets, branches=tuple(
            Branch(sp.sympify(b.condition).xreplace(mapping), b.body.xreplace(mapping, binders),
                   b.label) for b in self.branches))

    def results(self):
        """The result of every branch (its Chooses not expanded)."""
        if self.result is not None:
            yield self.result
        for b in self.branches or ():
            yield from b.body.results()

    def bound(self) -> set:
        """Every symbol the block binds, on every path (lets and chosen symbols)."""
        found = set()
        for let in self.lets:
            if isinstance(let, Choose):
                found |= set(let.symbols) | let.block.bound()
            else:
                found.add(let.symbol)
        for b in self.branches or ():
            found |= b.body.bound()
        return found

    def free_symbols(self) -> set:
        """Every symbol the block refers to: in lets, results and branch
        conditions, on every path (its inputs and its own lets)."""
        found = set()
        for let in self.lets:
            found |= let.block.free_symbols() if isinstance(let, Choose) else \
                let.value.free_symbols
        for r in self.result or ():
            found |= sp.sympify(r).free_symbols
        for b in self.branches or ():
            found |= sp.sympify(b.condition).free_symbols | b.body.free_symbols()
        return found

    def leaves(self, path=()) -> Iterator[tuple[tuple[str, ...], tuple[Let, ...], tuple]]:
        """(labels, plain lets in scope, result) for every way through the block;
        a Choose contributes the lets and values of the branch taken."""
        for labels, lets in _through(self.lets, path):
            if self.result is not None:
                yield labels, lets, self.result
                continue
            for b in self.branches:
                for sub_labels, sub_lets, result in b.body.leaves(labels + (b.label,)):
                    yield sub_labels, lets + sub_lets, result

    def evaluate(self, env: dict, n: int = 50) -> tuple:
        """The result at the point `env` (symbol -> number), to n digits."""
        return self.trace(env, n)[0]

    def trace(self, env: dict, n: int = 50) -> tuple[tuple, tuple[str, ...]]:
        """evaluate(env, n), and the labels of the branches taken (those of
        the Chooses included).  The values are SymPy Floats of n digits,
        computed with mpmath (numeric.py) at n + 10 digits."""
        import mpmath
        from .numeric import value
        with mpmath.workdps(n + 10):
            start = {k: value(sp.sympify(v), {}, {}) for k, v in env.items()}
            values, labels = self._trace(start)
        return tuple(sp.Float(v, n) for v in values), labels

    def evaluate_mp(self, env: dict) -> list:
        """The result at `env` (symbol -> mpmath number) as mpmath numbers, at
        mpmath's working precision (trace without the SymPy conversions)."""
        return list(self._trace(env)[0])

    def _trace(self, env: dict) -> tuple[tuple, tuple[str, ...]]:
        from .numeric import value
        env, labels, memo = dict(env), (), {}
        for let in self.lets:
            if isinstance(let, Choose):
                values, sub = let.block._trace(env)
                env.update(zip(let.symbols, values))
                labels += sub
                memo = {}
            else:
                new = value(let.value, env, memo)
                if let.symbol in env:            # a symbol bound again: forget what read it
                    memo = {}
                env[let.symbol] = new
        if self.result is not None:
            return tuple(value(sp.sympify(r), env, memo) for r in self.result), labels
        for b in self.branches:
            if b.condition is sp.true or value(b.condition, env, memo):
                values, sub = b.body._trace(env)
                return values, labels + (b.label,) + sub
        raise AssertionError("unreachable: the last branch is always taken")


def _through(lets, path):
    """(labels, plain lets) for every combination of branches of the Chooses."""
    options = []
    for let in lets:
        if isinstance(let, Choose):
            options.append([(labels, sub + tuple(Let(s, v) for s, v in zip(let.symbols, result)))
                            for labels, sub, result in let.block.leaves()])
        else:
            options.append([((), (let,))])
    for combo in product(*options):
        yield path + sum((c[0] for c in combo), ()), sum((c[1] for c in combo), ())


def leaf(result, lets=()) -> Block:
    """A block with a result; a let given twice (the same symbol and value) is bound once."""
    return Block(tuple(dict.fromkeys(lets)), tuple(sp.sympify(r) for r in result))


def select(*branches: tuple[sp.Basic, Block, str], lets=()) -> Block:
    """A block that chooses between (condition, block, label) triples."""
    return Block(tuple(lets), branches=tuple(Branch(c, b, l) for c, b, l in branches))


def flat(m: sp.Matrix) -> tuple:
    """Row-major entries of a matrix, the storage order of the C interface."""
    return tuple(m[i, j] for i in range(m.rows) for j in range(m.cols))
