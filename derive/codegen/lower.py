"""Lowering: a Block becomes straight-line assignments, found by common-
subexpression elimination, inside a tree of branches.  Shared by the C and
the CasADi emitters, which only print what this produces.

- A block with branches first computes its lets, in order (they feed the
  conditions and the branches), then branches.
- A block with a result computes its lets in order, as written (aliases
  are substituted), then runs CSE over all its output entries at once.
- A Choose becomes a Select: its branches assign the chosen symbols, and
  what follows reads them.
- `guarded=True` (for CasADi, which evaluates every branch) keeps each let
  that has a `safe` value as an assignment `IfElse(taken, value, safe)`
  (or max(value, k/2) where taking the block implies value ≥ k > 0).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import count

import sympy as sp
from sympy.core.relational import Relational

from ..geometry.piecewise import Block, Choose, Let


class IfElse(sp.Function):
    """if_else(condition, then, otherwise): printed by the CasADi emitter only."""
    is_real = True


@dataclass(frozen=True)
class Assign:
    name: sp.Symbol
    expr: sp.Expr


@dataclass(frozen=True)
class Select:
    """`targets` = the outputs of the branched `body` (from a Choose)."""
    targets: tuple[sp.Symbol, ...]
    body: "Lowered"


@dataclass(frozen=True)
class Lowered:
    assigns: tuple[Assign | Select, ...]
    outputs: tuple[sp.Expr, ...] | None = None
    branches: tuple[tuple[sp.Basic, "Lowered", str], ...] | None = None

    def paths(self, labels=(), ops=0):
        """(labels, operation count) for every way through that can occur,
        prelude included: a way whose conditions on one symbol contradict
        each other (θ² < 1e-4 in one choice, θ² ≥ 10 in another) is left out."""
        for labels, ops, _ in self._paths(labels, ops, {}):
            yield labels, ops

    def _paths(self, labels, ops, bounds):
        for i, a in enumerate(self.assigns):
            if isinstance(a, Select):
                rest = Lowered(self.assigns[i + 1:], self.outputs, self.branches)
                for sub_labels, sub_ops, sub_bounds in a.body._paths(labels, ops, bounds):
                    yield from rest._paths(sub_labels, sub_ops, sub_bounds)
                return
            ops += _ops_of(a.expr)
        if self.outputs is not None:
            yield labels, ops + sum(_ops_of(e) for e in self.outputs), bounds
            return
        failed = bounds
        for cond, body, label in self.branches:       # a branch also pays for the
            ops += _ops_of(cond)                        # conditions that failed before it
            taken = _bounded(failed, cond, True)
            if taken is not None:
                yield from body._paths(labels + (label,), ops, taken)
            failed = _bounded(failed, cond, False)
            if failed is None:
                return

    def free_symbols(self) -> set:
        """Symbols read anywhere in this tree."""
        syms = set()
        for a in self.assigns:
            syms |= a.body.free_symbols() if isinstance(a, Select) else a.expr.free_symbols
        for e in self.outputs or ():
            syms |= e.free_symbols
        for cond, body, _ in self.branches or ():
            syms |= cond.free_symbols | body.free_symbols()
        return syms


def live(lowered: Lowered, keep=None) -> Lowered:
    """`lowered` without the assignments and chosen values that no output
    reads, directly or through others (`keep`: which outputs to keep; all if
    None)."""
    return _live(lowered, keep)[0]


def _live(low: Lowered, keep):
    if low.outputs is not None:
        outputs = tuple(e for i, e in enumerate(low.outputs) if keep is None or keep[i])
        used = set().union(*(e.free_symbols for e in outputs))
        branches = None
    else:
        outputs, used, branches = None, set(), []
        for cond, body, label in low.branches:
            body, u = _live(body, keep)
            branches.append((cond, body, label))
            used |= u | cond.free_symbols
        branches = tuple(branches)
    kept = []
    for a in reversed(low.assigns):
        if isinstance(a, Select):
            wanted = [t in used for t in a.targets]
            if not any(wanted):
                continue
            body, u = _live(a.body, wanted)
            kept.append(Select(tuple(t for t, w in zip(a.targets, wanted) if w), body))
            used |= u
        elif a.name in used:
            kept.append(a)
            used |= a.expr.free_symbols
    return Lowered(tuple(reversed(kept)), outputs, branches), used


def _bounded(bounds: dict, cond, holds: bool):
    """`bounds` (symbol -> (low, high), each (value, strict) or None) with
    `cond` holding (or failing) where it compares a symbol with a number;
    None where that is impossible."""
    if cond is sp.true:
        return bounds if holds else None
    if not (isinstance(cond, Relational) and cond.lhs.is_Symbol and cond.rhs.is_number):
        return bounds
    op = type(cond) if holds else type(sp.Not(cond))
    if op not in (sp.StrictLessThan, sp.LessThan, sp.StrictGreaterThan, sp.GreaterThan):
        return bounds
    x, k = cond.lhs, sp.Rational(cond.rhs)
    low, high = bounds.get(x, (None, None))
    strict = op in (sp.StrictLessThan, sp.StrictGreaterThan)
    if op in (sp.StrictLessThan, sp.LessThan):
        if high is None or k < high[0] or (k == high[0] and strict):
            high = (k, strict)
    elif low is None or k > low[0] or (k == low[0] and strict):
        low = (k, strict)
    if low is not None and high is not None and (
            low[0] > high[0] or (low[0] == high[0] and (low[1] or high[1]))):
        return None
    return {**bounds, x: (low, high)}


def lower(block: Block, guarded: bool = False) -> Lowered:
    return _lower(block, guarded, sp.true, count())


def _cse(exprs, counter):
    """CSE of `exprs`; then every power of a compound base gets its base named,
    so that the printed x*x never evaluates a sum or a call twice."""
    def temporaries():          # t0, t1, … unique within a function
        while True:
            yield sp.Symbol(f"t{next(counter)}", real=True)
    names = temporaries()
    replacements, reduced = sp.cse(list(exprs), symbols=names, order="canonical")
    while True:     # SymPy's cse can leave a repeated product once it took another one
        more, again = sp.cse(reduced, symbols=names, order="canonical")
        if not more:
            break
        replacements, reduced = replacements + more, again
    assigns = []

    def name_bases(e):
        def is_compound_power(z):
            return z.is_Pow and z.exp.is_Integer and not z.base.is_Atom
        for z in sorted(e.atoms(sp.Pow), key=lambda z: (sp.count_ops(z), sp.default_sort_key(z))):
            if is_compound_power(z) and z in e.atoms(sp.Pow):
                base = name_bases(z.base)
                t = next(names)
                assigns.append(Assign(t, base))
                e = e.xreplace({z: t ** z.exp})
        return e

    for s, e in replacements:
        e = name_bases(e)
        assigns.append(Assign(s, e))
    return assigns, [name_bases(e) for e in reduced]


def _shared_negation(outputs, counter):
    """Outputs that are sums of negated products, −x a − b − c (as in −Rᵀt),
    each cost a sign flip; where two or more share a factor x, flip x once
    instead: n = −x, then n a − b − c (exact: a sign flip rounds nothing)."""
    def negated_sum(e):
        return e.is_Add and all(t.is_Mul and t.args[0] == -1 for t in e.args)
    sums = [e for e in outputs if negated_sum(e)]
    factors = {}
    for e in sums:
        for x in set().union(*(t.free_symbols for t in e.args)):
            if any(x in t.args for t in e.args):
                factors[x] = factors.get(x, 0) + 1
    if not factors or max(factors.values()) < 2:
        return [], outputs
    x = min(factors, key=lambda s: (-factors[s], sp.default_sort_key(s)))
    n = sp.Symbol(f"t{next(counter)}", real=True)

    def flip(e):
        if not negated_sum(e):
            return e
        terms = list(e.args)
        for i, t in enumerate(terms):
            if x in t.args:
                terms[i] = t.xreplace({x: -n})
                break
        return sp.Add(*terms)
    return [Assign(n, -x)], [flip(e) for e in outputs]


def _lower(block: Block, guarded: bool, taken: sp.Basic, counter) -> Lowered:
    subs = {}
    kept = []
    for let in block.lets:
        if isinstance(let, Choose):
            body = _lower(_subs_block(let.block, subs), guarded, taken, counter)
            kept.append(Select(let.symbols, body))
            continue
        value = let.value.xreplace(subs)
        if guarded and let.safe is not None:
            kept.append(Assign(let.symbol, _guard(taken, value, let.safe)))
        elif value.is_Symbol:                  # an alias: substitute it
            subs[let.symbol] = value
        else:
            kept.append(Assign(let.symbol, value))
    if block.result is not None:
        assigns, outputs = _cse([r.xreplace(subs) for r in block.result], counter)
        negation, outputs = _shared_negation(outputs, counter)
        return Lowered(tuple(kept + assigns + negation), outputs=tuple(outputs))
    # Materialise the lets, in order, before the branches (a let may read an
    # earlier one, so each gets its own CSE).
    assigns = []
    for a in kept:
        if isinstance(a, Select):
            assigns.append(a)
            continue
        temps, (value,) = _cse([a.expr], counter)
        assigns += temps + [Assign(a.name, value)]
    branches, not_before = [], sp.true
    for b in block.branches:
        condition = sp.sympify(b.condition).xreplace(subs)
        here = sp.And(taken, not_before, condition)
        branches.append((condition, _lower(_subs_block(b.body, subs), guarded, here, counter),
                         b.label))
        not_before = sp.And(not_before, sp.Not(condition))
    return Lowered(tuple(assigns), branches=tuple(branches))


def _guard(taken, value, safe):
    """`value` where the block is taken, else a finite stand-in: max(v, k/2) when
    taking the block implies v ≥ k ≥ 2^-64 (one operation, and never a tie, where
    max would share its derivative between both arguments; a smaller k, such
    as the smallest normal number, would make 1/√v's second derivative
    overflow at k/2), else if_else(taken, v, safe)."""
    conjuncts = taken.args if isinstance(taken, sp.And) else (taken,)
    for c in conjuncts:
        if (isinstance(c, sp.GreaterThan) and c.lhs == value and c.rhs.is_positive
                and c.rhs >= sp.Rational(1, 2**64)):
            return sp.Max(value, c.rhs / 2)
    return IfElse(taken, value, safe)


def _subs_block(block: Block, subs: dict) -> Block:
    """`block` with the aliases `subs` of the enclosing block substituted."""
    if not subs:
        return block
    return block.after(Let(s, v) for s, v in subs.items())


_COUNTED: dict[int, tuple[sp.Basic, int]] = {}


def _ops_of(e) -> int:
    """count_ops(e), remembered by the object itself: paths() meets the same
    expressions once per way through, and comparing them as lru_cache keys
    (SymPy's structural ==) cost more than counting."""
    hit = _COUNTED.get(id(e))
    if hit is None or hit[0] is not e:
        hit = _COUNTED[id(e)] = (e, count_ops(e))
    return hit[1]


@lru_cache(maxsize=None)
def count_ops(e) -> int:
    """Floating-point operations as the C code performs them: + − × ÷, sqrt,
    comparisons and each libm call count 1; x**n is n−1 multiplications;
    constants and sign flips are free (a negation in a sum is a subtraction)."""
    if e.is_Atom:
        return 0
    if isinstance(e, sp.Add):
        return len(e.args) - 1 + sum(_count_term(a) for a in e.args)
    return _count_term(e)


def _count_term(e) -> int:
    if e.is_Atom:
        return 0
    if isinstance(e, sp.Mul):
        coeff, rest = e.as_coeff_Mul()
        factors = sp.Mul.make_args(rest)
        nums = [f for f in factors if not (f.is_Pow and f.exp.is_negative)]
        dens = [1 / f for f in factors if f.is_Pow and f.exp.is_negative]
        ops = max(len(nums) - 1, 0) + (1 if dens else 0) + max(len(dens) - 1, 0)
        ops += 1 if coeff not in (1, -1) else 0
        return ops + sum(count_ops(f) for f in nums + dens)
    if isinstance(e, sp.Pow):
        b, n = e.args
        if n == sp.Rational(1, 2):
            return 1 + count_ops(b)
        if n == -sp.Rational(1, 2):
            return 2 + count_ops(b)
        if n.is_Integer and n > 0:
            return int(n) - 1 + count_ops(b)
        if n.is_Integer and n < 0:
            return int(-n) + count_ops(b)
        if n.is_Rational and n.q == 2:           # (k - 1)/2 products and a sqrt (÷)
            return (abs(n.p) - 1) // 2 + 1 + int(bool(n < 0)) + count_ops(b)
        raise ValueError(f"cannot count the power {e}")
    if isinstance(e, Relational):                  # one comparison
        return 1 + sum(count_ops(a) for a in e.args)
    if isinstance(e, (sp.And, sp.Or)):
        return len(e.args) - 1 + sum(count_ops(a) for a in e.args)
    if isinstance(e, sp.Function):
        return 1 + sum(count_ops(a) for a in e.args)
    return sum(count_ops(a) for a in e.args)
