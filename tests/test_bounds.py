"""The rounding-error analysis (derive/bounds.py) and the operation tree it
reads (derive/codegen/program.py).

The tree must be C's: left to right, by C's precedence, or the analysis
bounds other code than the compiler's.  The bounds must hold: on small boxes
of the domain, the emitted C, run on float inputs in the box, stays within
the box's bound of the oracle (tests/oracle.py, at high precision, on the
same input).
"""
from __future__ import annotations

import numpy as np
import pytest

import oracle
from cases import DTYPE, reference
from harness import functions
from derive import bounds
from derive.codegen import c
from derive.codegen.program import parse_expression

SPECS = {f.name: f for f in functions()}


def _show(n) -> str:
    """The tree with every operation in parentheses."""
    if n.op in ("num", "var"):
        return n.text
    if n.op in ("neg", "not"):
        return f"{'-' if n.op == 'neg' else '!'}({_show(n.args[0])})"
    if n.op == "call":
        return f"{n.text}({', '.join(_show(a) for a in n.args)})"
    if n.op == "?:":
        return f"({_show(n.args[0])} ? {_show(n.args[1])} : {_show(n.args[2])})"
    return f"({_show(n.args[0])} {n.op} {_show(n.args[1])})"


@pytest.mark.parametrize("text, tree", [
    ("a - b - c", "((a - b) - c)"),
    ("a - (b - c)", "(a - (b - c))"),
    ("a*b/c", "((a * b) / c)"),
    ("a/b*c", "((a / b) * c)"),
    ("-a*b", "(-(a) * b)"),
    ("a + b*c - d", "((a + (b * c)) - d)"),
    ("(k > x ? k : x) + 1.0", "(((k > x) ? k : x) + 1.0)"),
    ("1.0F/sqrtf(x*x + y)", "(1.0F / sqrtf(((x * x) + y)))"),
    ("a > b && c < d || !e", "(((a > b) && (c < d)) || !(e))"),
])
def test_the_tree_is_c_evaluation_order(text, tree):
    node = parse_expression(text)
    assert _show(node) == tree
    assert str(node) == text                  # and it prints back


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", ["quat_to_rot", "so3_compose", "so3_act"])
def test_bound_holds_on_small_boxes(name, precision, clib):
    """Boxes of width 0.05 in the domain's parameters (angles on the unit
    sphere of quaternions, entries of vectors): 40 float inputs in each stay
    within the box's bound."""
    f = SPECS[name]
    variant = next(v for v in c.view(f, "rbm_").variants
                   if v.ctype == ("double" if precision == "double" else "float"))
    program = variant.program
    domain = bounds.domain(f, precision)
    rng = np.random.default_rng(7)
    fn = clib[(name, precision)]
    worst_ratio = 0.0
    for _ in range(4):
        centre = [rng.uniform(lo, hi - 0.05) for lo, hi in domain.box]
        box = tuple((x, x + 0.05) for x in centre)
        got = bounds.bound(program, bounds.Domain(domain.text, box, domain.make), precision,
                           splits=0)
        limit = max(got.values())
        for _ in range(40):
            params = [rng.uniform(lo, hi) for lo, hi in box]
            exact = domain.make([bounds.D.const(p) for p in params])
            inputs = [np.array([float(x.x.mid()) for x in exact[a.name]], DTYPE[precision])
                      for a in f.inputs]
            out = np.asarray(fn(*inputs), dtype=float).ravel()
            want = reference(name, inputs)
            err = max(float(abs(oracle.mp.mpf(float(o)) - w)) for o, w in zip(out, want))
            assert err <= limit, (name, precision, params, err, limit)
            worst_ratio = max(worst_ratio, err / limit)
    print(name, precision, f"worst error / bound {worst_ratio:.3f}")
    assert worst_ratio > 0          # the comparison measured something
