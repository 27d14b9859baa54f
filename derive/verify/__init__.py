"""Named identities, each with the equation it comes from, checked before
anything is emitted.  `make` runs them all; the first failure stops it with
the identity's name and the file and line that define it.

Two ways to check:
- `exact`: the expressions are identically zero.  Angles are written as 2h;
  sin and cos of multiples of h become rational functions of z = e^{ih};
  the result must cancel to 0.  Unit vectors use the rational parametrisation
  of the sphere, so sqrt(ωᵀω) = θ exactly.
- `numeric` (the declared fallback where atan or branches defeat the exact
  check): exact rational inputs, evaluated to 50 digits, within `tol`.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import sympy as sp

from ..geometry.piecewise import Choose

_ROOT = Path(__file__).resolve().parents[2]
h = sp.Symbol("h", positive=True)          # half angle of the exact checks
_z = sp.Symbol("z")


class VerificationError(Exception):
    pass


@dataclass(frozen=True)
class Identity:
    name: str
    equation: str        # the claim, in words and symbols
    source: str          # where it comes from in the seeds
    method: str          # 'exact' or 'numeric'
    residual: Callable   # exact: () -> exprs that must vanish; numeric: () -> max |error|
    tol: float = 1e-40
    where: str = field(default="", compare=False)

    def check(self) -> None:
        if self.method == "exact":
            bad = [e for e in _flatten(self.residual()) if not is_zero(e)]
            if bad:
                raise VerificationError(self._fail("residual does not vanish: "
                                                   + _shortened(bad[0])))
        else:
            err = self.residual()
            if not err <= self.tol:
                raise VerificationError(self._fail(f"error {sp.N(err, 3)} > tolerance {self.tol}"))

    def _fail(self, why: str) -> str:
        return (f"identity {self.name!r} failed ({self.where}):\n  {self.equation}  "
                f"[{self.source}, {self.method}]\n  {why}")


def _shortened(e, width: int = 160) -> str:
    """A residual for a message: its start, and its value at a point where it
    does not vanish (its symbols at 1/2, 1/3, 2/7, ...)."""
    text = str(e)
    text = text if len(text) <= width else text[:width] + f" ... ({len(text)} characters)"
    symbols = sorted(sp.sympify(e).free_symbols, key=str)
    if not symbols:
        return text
    point = {s: sp.Rational(k + 1, 2 * k + 3) for k, s in enumerate(symbols)}
    try:
        value = sp.N(sp.sympify(e).xreplace(point), 6)
    except (TypeError, ValueError):
        return text
    where = ", ".join(f"{s} = {v}" for s, v in list(point.items())[:8])
    more = ", ..." if len(point) > 8 else ""
    return f"{text}\n  at {where}{more}: {value}"


def identity(name, equation, source, method, residual, tol=1e-40) -> Identity:
    """An Identity that remembers the file and line declaring it."""
    caller = sys._getframe(1)                 # inspect.stack() reads every source file
    path = Path(caller.f_code.co_filename).resolve()
    if path.is_relative_to(_ROOT):
        path = path.relative_to(_ROOT)
    return Identity(name, equation, source, method, residual, tol, f"{path}:{caller.f_lineno}")


def _flatten(x):
    if isinstance(x, sp.MatrixBase):
        return list(x)
    if isinstance(x, (list, tuple)):
        return [e for item in x for e in _flatten(item)]
    return [sp.sympify(x)]


def is_zero(e) -> bool:
    """e ≡ 0, with trigonometric functions of multiples of h as functions of e^{ih}."""
    e = sp.sympify(e)
    if e == 0:
        return True

    def zk(arg):                              # e^{i·arg} as a power of z = e^{ih}
        k = sp.cancel(arg / h)
        if not k.is_Integer:
            raise VerificationError(f"exact check: {arg} is not a multiple of h")
        return _z ** k
    e = e.replace(sp.cot, lambda a: sp.cos(a) / sp.sin(a))
    e = e.replace(sp.tan, lambda a: sp.sin(a) / sp.cos(a))
    e = e.replace(sp.sin, lambda a: (zk(a) - 1 / zk(a)) / (2 * sp.I))
    e = e.replace(sp.cos, lambda a: (zk(a) + 1 / zk(a)) / 2)
    return sp.cancel(sp.together(sp.expand(e))) == 0


def unit_vector(p, q) -> sp.Matrix:
    """A rational point of the unit sphere (inverse stereographic projection)."""
    d = 1 + p**2 + q**2
    return sp.Matrix([1 - p**2 - q**2, 2 * p, 2 * q]) / d


def resolve(block, subs: dict, pick: Callable[[str], bool] = lambda label: True):
    """The result of `block` at `subs`, through the first branch whose label
    `pick` accepts; lets that become rational functions are cancelled, so
    that sqrt(θ²) simplifies to θ."""
    env = dict(subs)
    for let in block.lets:
        if isinstance(let, Choose):
            env.update(zip(let.symbols, resolve(let.block, env, pick)))
            continue
        value = let.value.xreplace(env)
        if not value.atoms(sp.Function):
            value = sp.factor(sp.cancel(value))
        env[let.symbol] = value
    if block.result is not None:
        return sp.Matrix([r.xreplace(env) for r in block.result])
    return resolve(next(b.body for b in block.branches if pick(b.label)), env, pick)


def taken(block, env: dict, n: int = 50) -> tuple[tuple, tuple[str, ...]]:
    """Block.trace: the values and the labels of the branches taken, to show
    that a numeric check reaches every branch."""
    return block.trace(env, n)


def branch_labels(block) -> set[str]:
    """The labels of every branch of `block`, Chooses included."""
    return {label for labels, _, _ in block.leaves() for label in labels}


def unreached(block, reached) -> set[str]:
    """The labels of `block` not among `reached` (an iterable of label tuples)."""
    return branch_labels(block) - {label for labels in reached for label in labels}


def max_error(pairs) -> sp.Float:
    """max |a − b| over pairs of equal-length sequences."""
    return max(abs(sp.N(a - b, 50)) for x, y in pairs for a, b in zip(x, y))


def identities():
    from . import axis_angle, cayley, dq, euler, lines, mrp, nearest, quat, screw, se3, so3
    return [i for m in (so3, nearest, quat, cayley, mrp, axis_angle, euler, se3, lines, screw, dq)
            for i in m.IDENTITIES]


def check(ident: Identity) -> str:
    """Check one identity; its progress line, or VerificationError."""
    t = time.perf_counter()
    try:
        ident.check()
    except VerificationError:
        raise
    except Exception as e:                    # a crash is a failure that names the identity
        raise VerificationError(ident._fail(f"the check raised {type(e).__name__}: {e}")) from e
    return (f"  verify {ident.name:<31} {ident.method:<7} ok  ({time.perf_counter() - t:.2f} s)"
            f"  [{ident.source}]")
