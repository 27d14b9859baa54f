"""Jacobians of a branched definition (a Block), derived symbolically through
every branch.

The derivative of a result along a direction k is the chain rule over the
block's bindings:
- a Let s = v(y…) has ds = Σ ∂v/∂y dy, kept as an expression (no binding),
  so that the CSE of each leaf sees the whole derivative;
- a Choose (values chosen by a branched block, such as a catalogue function
  that another one calls) is extended, in every branch, by derivatives of
  its values, chosen with them, in one of three ways, whichever costs fewer
  operations (_cost):
  - its local Jacobian by the symbols it reads from outside (those that
    vary), chained by the enclosing block, dt = Σ_w ∂t/∂w dw, in Lets placed
    after all its values;
  - its local Jacobian by the tangent coordinates of a group-element input
    whose tangent derivative is known (below): 6 columns for a transform
    instead of its 12 entries;
  - the derivatives along the directions themselves, where there are fewer
    directions than symbols read and their derivatives are known before it.
  Either way every derivative is computed after the values it needs, branch
  by branch, and the C emitter can skip it where no Jacobian is asked for
  (codegen/c.py).
- A group operation called on group elements (compose, inverse, … : RULES)
  also gives its output's tangent derivative, a_out = Σ J_in a_in for right
  perturbations X exp(a) (a Jacobian input's own is the unit vector), from
  which its entries' derivatives X [a]^ may be taken where that is cheaper.
  The rules hold for rigid arguments (rotations to rounding); the entries'
  path holds for any.
- Branch conditions are not differentiated: each branch is differentiated as
  it is taken, its Taylor polynomials as polynomials (their derivatives are
  accurate where the polynomials are: the switch rules of series.py bound the
  first omitted term), a clamp min(x, k) as x.

The directions of a function's Jacobians are the tangent coordinates of its
inputs (`seeds`): the right perturbations of conventions.md for rotations,
transforms and quaternions, the entries for plain vectors and matrices.
Derivatives that nothing reads are pruned (_prune).
"""
from __future__ import annotations

from collections import Counter

import sympy as sp

from ..codegen.lower import count_ops          # the emitted code's count (cached)
from .functions import copysign
from .piecewise import Block, Branch, Choose, Let
from . import quat, se3, so3


def seeds(arg) -> list[list[sp.Expr]]:
    """d(entry i)/d(tangent coordinate k) at δ = 0, as [i][k], in the input's
    own symbols (_columns); plain entries the identity."""
    if not arg.manifold:
        return [[sp.Integer(int(i == k)) for k in range(arg.size)] for i in range(arg.size)]
    columns = _columns(arg.symbols(), arg.manifold)
    return [list(row) for row in zip(*columns)]


def _columns(X: sp.Matrix, group: str) -> list[list]:
    """d X / d a_m at a = 0, entries row-major, for each tangent coordinate m:
    R exp([a]×) gives R [e_m]×; T exp(a) gives T ξ^(e_m) with ξ = (v, ω);
    q ⊗ (1, a/2) gives ½ q ⊗ (0, e_m)."""
    if group == "so3":
        columns = [X * so3.hat(sp.eye(3)[:, m]) for m in range(3)]
    elif group == "se3":
        columns = [X * se3.se3_hat(sp.eye(6)[:, m]) for m in range(6)]
    else:
        columns = [quat.mul(X, sp.Matrix([0] + list(sp.eye(3)[:, m]))) / 2 for m in range(3)]
    return [[c[i, j] for i in range(c.rows) for j in range(c.cols)] for c in columns]


def with_jacobians(block: Block, f) -> Block:
    """`block` (the outputs of f) followed by the entries of f.jacobian_outputs:
    for each real output, for each input in f.jacobians, d out_i / d δ_k
    row-major (i the output's entry, k the tangent coordinate)."""
    inputs = {a.name: a for a in f.inputs}
    D, T, directions = {}, {}, []
    for name in f.jacobians:
        a = inputs[name]
        own = [(name, k) for k in range(a.tangent_size)]
        directions += own
        for s, row in zip(a.symbols(), seeds(a)):
            D.setdefault(s, {}).update({(name, k): e for k, e in enumerate(row) if e != 0})
        if a.manifold:
            T[tuple(a.symbols())] = (a.manifold, {d: _unit(k, a.tangent_size)
                                                  for k, d in enumerate(own)})
    derived = _prune(_differentiate(block, D, T, directions, ()))
    sizes = [a.size for a in f.outputs]
    real = [a.ctype == "real" for a in f.outputs]
    return derived.map(lambda r: _arranged(r, sizes, real, f, len(directions)))


def _unit(k, n) -> tuple:
    return tuple(sp.Integer(int(i == k)) for i in range(n))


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
    """A direction in a symbol's name: Ti_3 (a function's input), t1x4 (the
    tangent coordinate 4 of a called function's input 1), or the symbol read."""
    if isinstance(direction, tuple):
        return f"t{direction[1]}x{direction[2]}" if direction[0] == TANGENT else \
            f"{direction[0]}_{direction[1]}"
    return str(direction)


TANGENT = "tangent"


def _differentiate(block: Block, D: dict, T: dict, directions: list, pending: tuple) -> Block:
    """`block` with every result r followed by dr/dk for each direction k
    (entry by entry).  D: symbol -> {direction: derivative}; T: the entries
    of a group element (a tuple) -> (its group, {direction: its tangent
    derivative a, as in X exp(a)}); `pending`: Lets of derivatives from
    enclosing blocks, bound in each leaf after its values."""
    D, T = dict(D), dict(T)
    lets, chain = [], []
    for let in block.lets:
        if isinstance(let, Choose):
            later = {x.symbol for x in pending + tuple(chain)}
            if let.call is None and _directional(let, D, directions, later):
                lets.append(_carried(let, D, directions))
                continue
            options = [_chained(let, D, T, directions, tangents=False)]
            if let.call is not None and _tangent_inputs(let, T):
                options.append(_chained(let, D, T, directions, tangents=True))
            known = {x.symbol: x for x in pending + tuple(chain)}
            best = min(options, key=lambda o: _cost(o, known))
            ruled = _by_rule(let, D, T, directions) if let.call is not None else None
            if ruled is not None:         # a group operation: its output's tangent
                rule_lets, tangents, derivs = ruled
                T[tuple(let.call[2][0])] = (let.call[0].outputs[0].manifold, tangents)
                cost = sum(count_ops(e) for d in derivs.values() for e in d.values()) + \
                    sum(count_ops(x.value) for x in rule_lets)
                chain += rule_lets
                if _prefer_rule(cost, _cost(best, known)):   # its entries' derivatives too
                    lets.append(let)
                    D.update(derivs)
                    continue
            choose, lets_, derivs, _ = best
            lets.append(choose)
            chain += lets_
            D.update(derivs)
        else:
            lets.append(let)
            D[let.symbol] = total(let.value, D)
    pending = pending + tuple(chain)
    if block.result is not None:
        derivs = []
        for r in block.result:
            d = total(sp.sympify(r), D)
            derivs += [d.get(k, sp.Integer(0)) for k in directions]
        return Block(tuple(lets) + _read(pending, derivs), tuple(block.result) + tuple(derivs))
    return Block(tuple(lets), branches=tuple(
        Branch(b.condition, _differentiate(b.body, D, T, directions, pending), b.label)
        for b in block.branches))


def _read(lets, exprs) -> tuple:
    """The derivative `lets` that `exprs` read, directly or through each other."""
    needed = set().union(*(sp.sympify(e).free_symbols for e in exprs))
    kept = []
    for let in reversed(lets):
        if let.symbol in needed:
            kept.append(let)
            needed |= let.value.free_symbols
    return tuple(reversed(kept))


def _tangent_input(a, entries, T):
    """The tangent derivatives of a called function's input `a` whose
    argument has `entries`, if they are a group element of a's group."""
    known = T.get(tuple(entries))
    return known[1] if a.manifold and known and known[0] == a.manifold else None


def _prefer_rule(rule_cost: int, other_cost: int) -> bool:
    """Take a group operation's entries' derivatives from its tangent rule?"""
    return rule_cost < other_cost


def _reads(let: Choose, D: dict) -> list:
    """The symbols that `let` reads from outside and that vary, in order."""
    return sorted((s for s in let.block.free_symbols() - let.block.bound() if D.get(s)),
                  key=sp.default_sort_key)


def _directional(let: Choose, D: dict, directions: list, later: set) -> bool:
    """Should `let` carry the derivatives along the directions themselves
    (fewer directions than symbols it reads, and their derivatives known
    before it: no chain Let of this leaf among them)?"""
    reads = _reads(let, D)
    if len(directions) >= len(reads):
        return False
    return not any(e.free_symbols & later for s in reads for e in D[s].values())


def _carried(let: Choose, D: dict, directions: list) -> Choose:
    """`let` with the derivatives of its values along `directions` chosen with
    them (the block differentiated with the enclosing derivatives)."""
    reads = _reads(let, D)
    inner = _differentiate(let.block, {s: D[s] for s in reads}, {}, directions, ())
    local, kept = _local_jacobian(let, inner, directions)
    n, m = len(let.symbols), len(directions)
    inner = inner.map(lambda r: r[:n] + tuple(r[n + i] for i in kept))
    for t in let.symbols:
        D[t] = {k: local[t, k] for k in directions if (t, k) in local}
    return Choose(let.symbols + tuple(local[let.symbols[i // m], directions[i % m]]
                                      for i in kept), inner)


def _tangent_inputs(let: Choose, T: dict) -> list:
    """(index, input, entries, tangent derivatives) of each input of the
    called function that is a group element whose tangent derivative is
    known, and whose entries appear nowhere else in the call."""
    f, args, _ = let.call
    counts = Counter(e for entries in args for e in entries if e.is_Symbol)
    found = []
    for idx, (a, entries) in enumerate(zip(f.inputs, args)):
        tangent = _tangent_input(a, entries, T)
        if tangent is not None and all(counts[e] == 1 for e in entries if e.is_Symbol):
            found.append((idx, a, entries, tangent))
    return found


def _chained(let: Choose, D: dict, T: dict, directions: list, tangents: bool):
    """(`let` with the local Jacobian of its values chosen with them, the
    Lets of the chain rule, {value: its derivatives}).  The local Jacobian is
    by the symbols the block reads; with `tangents`, by the tangent
    coordinates of the group-element inputs whose tangent derivative is
    known (6 columns for a transform instead of 12 entries)."""
    reads = _reads(let, D)
    inner_D, inner_dirs, via, covered = {}, [], [], set()
    for idx, a, entries, tangent in (_tangent_inputs(let, T) if tangents else ()):
        X = sp.Matrix(a.rows, a.cols, entries)
        own = [(TANGENT, idx, m) for m in range(a.tangent_size)]
        for m, column in enumerate(_columns(X, a.manifold)):
            for e, de in zip(entries, column):
                if e.is_Symbol and de != 0:
                    inner_D.setdefault(e, {})[own[m]] = de
        inner_dirs += own
        via.append((own, tangent))
        covered |= {e for e in entries if e.is_Symbol}
    plain = [w for w in reads if w not in covered]
    for w in plain:
        inner_D[w] = {w: sp.Integer(1)}
    inner_dirs += plain
    inner = _differentiate(let.block, inner_D, {}, inner_dirs, ())
    local, kept = _local_jacobian(let, inner, inner_dirs)
    n, m = len(let.symbols), len(inner_dirs)
    inner = inner.map(lambda r: r[:n] + tuple(r[n + i] for i in kept))
    symbols = let.symbols + tuple(local[let.symbols[i // m], inner_dirs[i % m]] for i in kept)
    chain, derivs = [], {}
    for t in let.symbols:
        derivs[t] = {}
        for k in directions:
            terms = [local[t, w] * D[w][k] for w in plain if k in D[w] and (t, w) in local]
            for own, tangent in via:
                if k in tangent:
                    terms += [local[t, d] * x for d, x in zip(own, tangent[k])
                              if (t, d) in local and x != 0]
            e = sp.Add(*terms)
            if e != 0:
                d = _made(sp.Symbol(f"{t}_d{_name(k)}", real=True))
                chain.append(Let(d, e))
                derivs[t][k] = d
    return Choose(symbols, inner, let.call), chain, derivs, n


def _cost(option, known: dict) -> int:
    """Operations of a way to differentiate a Choose: its local Jacobian (the
    costliest branch), its chain rule, and the Lets of derivatives that the
    chain reads and that nothing needed before (tangent derivatives)."""
    choose, chain, _, n = option
    local = max((sum(count_ops(e) for e in r[n:]) for r in choose.block.results()),
                default=0)
    reads = set().union(*(x.value.free_symbols for x in chain)) if chain else set()
    extra = sum(count_ops(known[s].value) for s in reads if s in known)
    return local + sum(count_ops(x.value) for x in chain) + extra


def _by_rule(let: Choose, D: dict, T: dict, directions: list):
    """For a called group operation with a rule (RULES): (Lets, the tangent
    derivatives of its output a = Σ J_in a_in, the derivatives of its chosen
    entries X [a]^ from them), where every varying input's is known; else None."""
    f, args, outs = let.call
    rule = RULES.get(f.name)
    if rule is None or len(f.outputs) != 1 or not f.outputs[0].manifold:
        return None
    incoming = []
    for a, entries in zip(f.inputs, args):
        if not any(D.get(e) for e in entries if e.is_Symbol):
            incoming.append(None)
        elif a.manifold:
            tangent = _tangent_input(a, entries, T)
            if tangent is None:
                return None
            incoming.append(tangent)
        else:
            incoming.append({k: tuple(D.get(e, {}).get(k, sp.Integer(0)) if e.is_Symbol else 0
                                      for e in entries) for k in directions})
    J = rule(*[sp.Matrix(a.rows, a.cols, entries) for a, entries in zip(f.inputs, args)])
    o = f.outputs[0]
    base = str(let.symbols[0]) if let.symbols else f.name
    lets, tangents = [], {}
    for k in directions:
        a_k = sp.zeros(o.tangent_size, 1)
        for Jin, tangent in zip(J, incoming):
            if tangent is not None and k in tangent:
                a_k += Jin * sp.Matrix(tangent[k])
        if any(x != 0 for x in a_k):
            names = []
            for m, x in enumerate(a_k):
                if x == 0 or x.is_Symbol or x.is_Number:
                    names.append(x)
                    continue
                s = _made(sp.Symbol(f"{base}_t{m}_d{_name(k)}", real=True))
                lets.append(Let(s, x))
                names.append(s)
            tangents[k] = tuple(names)
    X = sp.Matrix(o.rows, o.cols, outs[0])
    columns = _columns(X, o.manifold)
    derivs = {t: {} for t in let.symbols}
    for k, a_k in tangents.items():
        for i, e in enumerate(outs[0]):
            if e in derivs:
                de = sp.Add(*[columns[m][i] * a_k[m] for m in range(len(a_k))])
                if de != 0:
                    derivs[e][k] = de
    return lets, tangents, derivs


_MADE: set = set()           # the symbols of derivatives (Lets, chosen), for _prune


def _made(symbol: sp.Symbol) -> sp.Symbol:
    _MADE.add(symbol)
    return symbol


def _prune(block: Block, keep=None) -> Block:
    """`block` without the derivatives that nothing reads (keep: which of
    its results to keep; all if None)."""
    if block.result is not None:
        result = tuple(r for i, r in enumerate(block.result) if keep is None or keep[i])
        needed = set().union(*(sp.sympify(r).free_symbols for r in result))
        return Block(_prune_lets(block.lets, needed), result)
    branches = tuple(Branch(b.condition, _prune(b.body, keep), b.label) for b in block.branches)
    needed = set()
    for b in branches:
        needed |= sp.sympify(b.condition).free_symbols | b.body.free_symbols()
    return Block(_prune_lets(block.lets, needed), branches=branches)


def _prune_lets(lets, needed: set) -> tuple:
    out = []
    for let in reversed(lets):
        if isinstance(let, Choose):
            keep = [s in needed or s not in _MADE for s in let.symbols]
            if not any(keep):
                continue
            body = _prune(let.block, keep)
            out.append(Choose(tuple(s for s, k in zip(let.symbols, keep) if k), body, let.call))
            needed |= body.free_symbols() - body.bound()
        elif let.symbol in _MADE and let.symbol not in needed:
            continue
        else:
            out.append(let)
            needed |= let.value.free_symbols
    return tuple(reversed(out))


def _quat_rotation(q: sp.Matrix) -> sp.Matrix:
    """R(q/|q|), column by column the rotation of e_k by q (quat.sandwich)."""
    return sp.Matrix.hstack(*[quat.sandwich(q, sp.eye(3)[:, k]) for k in range(3)])


# The tangent Jacobians of the group operations, J_in with a_out = Σ J_in a_in
# for right perturbations X exp(a) (for a plain input, its entries' derivatives):
# from A exp(a) B = A B exp(Ad_B⁻¹ a), (T exp(a))⁻¹ = T⁻¹ exp(−Ad_T a), and so on;
# exact for rigid arguments (rotations to rounding), and checked against the
# derivatives of the entries (tests/test_own_functions.py).
RULES = {
    "se3_compose": lambda A, B: (se3.adjoint_inverse(B), sp.eye(6)),
    "se3_inverse": lambda T: (-se3.adjoint(T),),
    "se3_relative": lambda T2, T1: (se3.adjoint(T1), -se3.adjoint(T1)),
    "se3_from_rt": lambda R, t: (sp.Matrix.vstack(sp.zeros(3), sp.eye(3)),
                                 sp.Matrix.vstack(R.T, sp.zeros(3))),
    "so3_compose": lambda A, B: (B.T, sp.eye(3)),
    "so3_inverse": lambda R: (-R,),
    "quat_to_rot": lambda q: (sp.eye(3),),
    "rot_to_quat": lambda R: (sp.eye(3),),
    "quat_mul": lambda p, q: (_quat_rotation(q).T, sp.eye(3)),
    "quat_conj": lambda q: (-_quat_rotation(q),),
}


def _local_jacobian(let: Choose, inner: Block, reads: list) -> tuple[dict, list]:
    """({(t, w): ∂t/∂w}, indices of the derivatives the Choose must bind): an
    entry that every branch gives as the same expression of outer symbols
    (0, ±1, an entry of the other factor of a product) is used as it is;
    the others become symbols d<t>_d<w> chosen with the values."""
    n, bound = len(let.symbols), inner.bound()
    results = list(inner.results())
    local, kept = {}, []
    for i in range(n * len(reads)):
        t, w = let.symbols[i // len(reads)], reads[i % len(reads)]
        first = results[0][n + i]
        if all(r[n + i] == first for r in results[1:]) and not (first.free_symbols & bound):
            if first != 0:
                local[t, w] = first
            continue
        local[t, w] = _made(sp.Symbol(f"d{t}_d{_name(w)}", real=True))
        kept.append(i)
    return local, kept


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
