"""Jacobians of a branched definition (a Block), derived symbolically through
every branch.

The derivative of a result along a direction k is the chain rule over the
block's bindings:
- a Let s = v(y…) has ds = Σ ∂v/∂y dy, kept as an expression (no binding),
  so that the CSE of each leaf sees the whole derivative;
- a Choose (values chosen by a branched block, such as a catalogue function
  that another one calls) gets its *local* Jacobian: the chosen block is
  extended, in every branch, by the partial derivatives of its values with
  respect to the symbols it reads from outside (only those that vary), and
  the enclosing block chains them, dt = Σ_w ∂t/∂w dw, in Lets placed after
  all its values.  So every derivative is computed after the values it needs,
  branch by branch, and the C emitter can skip it where no Jacobian is asked
  for (codegen/c.py).
- Branch conditions are not differentiated: each branch is differentiated as
  it is taken, its Taylor polynomials as polynomials (their derivatives are
  accurate where the polynomials are: the switch rules of series.py bound the
  first omitted term).

The directions of a function's Jacobians are the tangent coordinates of its
inputs (`seeds`): the right perturbations of conventions.md for rotations,
transforms and quaternions, the entries for plain vectors and matrices.
"""
from __future__ import annotations

import sympy as sp

from .functions import copysign
from .piecewise import Block, Branch, Choose, Let
from . import quat, se3, so3


def seeds(arg) -> list[list[sp.Expr]]:
    """d(entry i)/d(tangent coordinate k) at δ = 0, as [i][k], in the input's
    own symbols: R exp([δ]×) gives R [e_k]×; T exp(δ) gives T ξ^(e_k) with
    ξ = (v, ω); q ⊗ (1, δ/2) gives ½ q ⊗ (0, e_k); plain entries the identity."""
    X = arg.symbols()
    n = arg.tangent_size
    if arg.manifold == "so3":
        columns = [X * so3.hat(sp.eye(3)[:, k]) for k in range(3)]
    elif arg.manifold == "se3":
        columns = [X * se3.se3_hat(sp.eye(6)[:, k]) for k in range(6)]
    elif arg.manifold == "quat":
        columns = [quat.mul(X, sp.Matrix([0] + list(sp.eye(3)[:, k]))) / 2 for k in range(3)]
    else:
        return [[sp.Integer(int(i == k)) for k in range(n)] for i in range(arg.size)]
    flat = [[c[i, j] for i in range(c.rows) for j in range(c.cols)] for c in columns]
    return [[flat[k][i] for k in range(n)] for i in range(arg.size)]


def with_jacobians(block: Block, f) -> Block:
    """`block` (the outputs of f) followed by the entries of f.jacobian_outputs:
    for each real output, for each input in f.jacobians, d out_i / d δ_k
    row-major (i the output's entry, k the tangent coordinate)."""
    inputs = {a.name: a for a in f.inputs}
    D, directions = {}, []
    for name in f.jacobians:
        a = inputs[name]
        directions += [(name, k) for k in range(a.tangent_size)]
        for s, row in zip(a.symbols(), seeds(a)):
            D.setdefault(s, {}).update({(name, k): e for k, e in enumerate(row) if e != 0})
    derived = _differentiate(block, D, directions, ())
    sizes = [a.size for a in f.outputs]
    real = [a.ctype == "real" for a in f.outputs]
    return derived.map(lambda r: _arranged(r, sizes, real, f, len(directions)))


def _arranged(result, sizes, real, f, n_dir):
    """(values…, d values / d directions…) in the order of f.jacobian_outputs."""
    values, derivs = result[:sum(sizes)], result[sum(sizes):]
    out, start = list(values), 0
    tangent = {a.name: a.tangent_size for a in f.inputs}
    for size, is_real in zip(sizes, real):
        if is_real:
            col = 0
            for name in f.jacobians:
                for i in range(size):
                    row = derivs[(start + i) * n_dir:(start + i + 1) * n_dir]
                    out += row[col:col + tangent[name]]
                col += tangent[name]
        start += size
    return tuple(out)


def _name(direction) -> str:
    return f"{direction[0]}{direction[1]}" if isinstance(direction, tuple) else str(direction)


def _differentiate(block: Block, D: dict, directions: list, pending: tuple) -> Block:
    """`block` with every result r followed by dr/dk for each direction k
    (entry by entry).  D: symbol -> {direction: derivative}; `pending`: Lets
    of derivatives from enclosing blocks, bound in each leaf after its values."""
    D = dict(D)
    lets, chain = [], []
    for let in block.lets:
        if isinstance(let, Choose):
            reads = sorted((s for s in let.block.free_symbols() - let.block.bound()
                            if D.get(s)), key=sp.default_sort_key)
            inner = _differentiate(let.block, {w: {w: sp.Integer(1)} for w in reads}, reads, ())
            local, kept = _local_jacobian(let, inner, reads)
            n = len(let.symbols)
            inner = inner.map(lambda r: r[:n] + tuple(r[n + i] for i in kept))
            symbols = let.symbols + tuple(local[let.symbols[i // len(reads)], reads[i % len(reads)]]
                                          for i in kept)
            lets.append(Choose(symbols, inner))
            for t in let.symbols:
                D[t] = {}
                for k in directions:
                    e = sp.Add(*[local[t, w] * D[w][k] for w in reads
                                 if k in D[w] and (t, w) in local])
                    if e != 0:
                        d = sp.Symbol(f"{t}_d{_name(k)}", real=True)
                        chain.append(Let(d, e))
                        D[t][k] = d
        else:
            lets.append(let)
            D[let.symbol] = total(let.value, D)
    pending = pending + tuple(chain)
    if block.result is not None:
        derivs = []
        for r in block.result:
            d = total(sp.sympify(r), D)
            derivs += [d.get(k, sp.Integer(0)) for k in directions]
        return Block(tuple(lets) + pending, tuple(block.result) + tuple(derivs))
    return Block(tuple(lets), branches=tuple(
        Branch(b.condition, _differentiate(b.body, D, directions, pending), b.label)
        for b in block.branches))


def _local_jacobian(let: Choose, inner: Block, reads: list) -> tuple[dict, list]:
    """({(t, w): ∂t/∂w}, indices of the derivatives the Choose must bind): an
    entry that every branch gives as the same expression of outer symbols
    (0, ±1, an entry of the other factor of a product) is used as it is;
    the others become symbols d<t>_d<w> chosen with the values."""
    n, bound = len(let.symbols), inner.bound()
    results = list(_results(inner))
    local, kept = {}, []
    for i in range(n * len(reads)):
        t, w = let.symbols[i // len(reads)], reads[i % len(reads)]
        first = results[0][n + i]
        if all(r[n + i] == first for r in results[1:]) and not (first.free_symbols & bound):
            if first != 0:
                local[t, w] = first
            continue
        local[t, w] = sp.Symbol(f"d{t}_d{w}", real=True)
        kept.append(i)
    return local, kept


def _results(block: Block):
    """The result of every branch (not expanding the Chooses)."""
    if block.result is not None:
        yield block.result
    for b in block.branches or ():
        yield from _results(b.body)


def total(e: sp.Expr, D: dict) -> dict:
    """{direction: Σ_y ∂e/∂y dy} over the symbols y of e that vary."""
    varying = [y for y in e.free_symbols if D.get(y)]
    if not varying:
        return {}
    out = {}
    for y in sorted(varying, key=sp.default_sort_key):
        p = partial(e, y)
        if p == 0:
            continue
        for k, dy in D[y].items():
            out[k] = out.get(k, sp.Integer(0)) + p * dy
    return {k: v for k, v in out.items() if v != 0}


def partial(e: sp.Expr, y: sp.Symbol) -> sp.Expr:
    """∂e/∂y, with min and max as the argument they take (a Piecewise on the
    comparison of the arguments), |x| as copysign(1, x) x'."""
    if e.has(sp.Min, sp.Max):
        e = e.replace(sp.Min, lambda *a: _binary(_Min, a)).replace(
            sp.Max, lambda *a: _binary(_Max, a))
    d = sp.diff(e, y)
    if d.has(_Min, _Max):
        d = d.replace(_Min, sp.Min).replace(_Max, sp.Max)
    if d.has(sp.sign):
        d = d.replace(sp.sign, lambda x: copysign(sp.Integer(1), x))
    if d.has(sp.Derivative, sp.Subs, sp.Heaviside, sp.DiracDelta):
        raise ValueError(f"cannot differentiate {e} by {y}: {d}")
    return d


def _binary(f, args):
    out = args[0]
    for a in args[1:]:
        out = f(out, a)
    return out


class _Min(sp.Function):
    """min(a, b) while differentiating: the derivative of the argument taken;
    min(x, k) with a constant k is a clamp against rounding (x ≤ k but for
    it, as in so3.angle_over_sine), whose derivative is x's."""
    is_real = True

    def fdiff(self, argindex=1):
        return _taken(self.args, argindex, lambda a, b: a <= b)


class _Max(sp.Function):
    is_real = True

    def fdiff(self, argindex=1):
        return _taken(self.args, argindex, lambda a, b: a >= b)


def _taken(args, argindex, first_taken):
    a, b = args
    if a.is_number or b.is_number:                  # a clamp: the variable's derivative
        return sp.Integer(0 if args[argindex - 1].is_number else 1)
    taken = sp.Piecewise((1, first_taken(a, b)), (0, True))
    return taken if argindex == 1 else 1 - taken
