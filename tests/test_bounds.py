"""The rounding-error analysis (derive/bounds.py) and the operation tree it
reads (derive/codegen/program.py).

The tree must be C's: left to right, by C's precedence, or the analysis
bounds other code than the compiler's.  The bounds must hold: on small boxes
of the domain, the emitted C, run on float inputs in the box, stays within
the box's bound of the oracle (tests/oracle.py, at high precision, on the
same input).
"""
from __future__ import annotations

import dataclasses
import json
import math
import re
import shutil
import subprocess

import numpy as np
import pytest

import firmware
import oracle
from cases import DTYPE, reference
from harness import ROOT, functions
from derive import bounds, intervals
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


def _floats(n: int, rng) -> np.ndarray:
    """Floats of every size and sign: normal, subnormal, 0, ±inf, powers of 2."""
    x = rng.standard_normal(n) * 2.0 ** rng.integers(-1074, 1000, n)
    edges = [0.0, -0.0, np.inf, -np.inf, 5e-324, -5e-324, 2.0 ** -1022, -(2.0 ** -1022),
             1.0, -1.0, 2.0, 0.75, np.finfo(float).max, -np.finfo(float).max]
    return np.concatenate([x, edges])


def test_outward_rounding_is_outward():
    """intervals.up and down (x + |x| 2^-52 + a subnormal, not nextafter):
    never below (above) the next float, and at most two floats away (three
    near the subnormals, where the added subnormal is an ulp)."""
    x = _floats(200_000, np.random.default_rng(3))
    with np.errstate(all="ignore"):
        u, d = intervals.up(x), intervals.down(x)
        nxt, prv = np.nextafter(x, np.inf), np.nextafter(x, -np.inf)
    finite = np.isfinite(x)
    assert np.all((u >= nxt)[finite]) and np.all((d <= prv)[finite])
    two = np.nextafter(nxt, np.inf)
    assert np.all((u <= np.where(np.abs(x) < 2.0 ** -1000, np.nextafter(two, np.inf), two))[finite])
    assert u[x == np.inf].tolist() == [np.inf] and d[x == -np.inf].tolist() == [-np.inf]
    biggest = np.finfo(float).max               # an end that overflowed stays finite inwards
    assert u[x == -np.inf].tolist() == [-biggest] and d[x == np.inf].tolist() == [biggest]


def test_interval_products_and_sums_enclose_the_exact_ones():
    """I's * and + against exact rational arithmetic, on intervals with ends
    from 1e-150 up, products that overflow among them (an exact 0 stays 0);
    and 0 × inf, where the factor 0 is exact."""
    from fractions import Fraction
    rng = np.random.default_rng(5)
    ends = _floats(3000, rng)
    ends = ends[np.isfinite(ends) & (np.abs(ends) > 1e-150)]     # no product underflows
    ends = np.concatenate([ends, [0.0, 0.0, 1.0, -1.0, 1e200, -1e200]])
    a, b = rng.choice(ends, (2, 4000))
    c, d = rng.choice(ends, (2, 4000))
    x = intervals.I(np.minimum(a, b), np.maximum(a, b))
    y = intervals.I(np.minimum(c, d), np.maximum(c, d))
    with np.errstate(all="ignore"):
        p, s = x * y, x + y

    def below(end, exact):                        # end <= exact (ends may be infinite)
        return end == -np.inf or (end != np.inf and Fraction(float(end)) <= exact)

    def above(end, exact):
        return end == np.inf or (end != -np.inf and exact <= Fraction(float(end)))
    for i in range(len(a)):
        corners = [Fraction(float(u)) * Fraction(float(v)) for u in (a[i], b[i])
                   for v in (c[i], d[i])]
        assert below(p.lo[i], min(corners)) and above(p.hi[i], max(corners)), i
        assert below(s.lo[i], Fraction(float(x.lo[i])) + Fraction(float(y.lo[i]))), i
        assert above(s.hi[i], Fraction(float(x.hi[i])) + Fraction(float(y.hi[i]))), i
        if min(corners) == max(corners) == 0:
            assert p.lo[i] == p.hi[i] == 0            # an exact 0 stays 0
    inf = np.inf
    with np.errstate(all="ignore"):
        q = intervals.I([0.0, 0.0, -1.0], [0.0, 2.0, 0.0]) * intervals.I([1.0, 1.0, 1.0],
                                                                        [inf, inf, inf])
    assert q.lo.tolist() == [0.0, 0.0, -inf] and q.hi.tolist() == [0.0, inf, 0.0]


def _split(f, flat):
    """{output name (or "return"): its entries} of a flat list in the C wrapper's order."""
    parts = [(a.name, a.size) for a in f.outputs if a.passing != "return"]
    parts += [("return", 1)] if f.returns is not None else []
    out, k = {}, 0
    for name, size in parts:
        out[name], k = flat[k:k + size], k + size
    return out


def _errors(f, precision, clib, domain, points, up_to_sign=(), turns=()):
    """Per point of the domain's parameters: {output: the largest |C - oracle|
    of its entries} (for the outputs in up_to_sign, the smaller over ±; for
    those in turns, angles, modulo 2π)."""
    exact = domain.make(intervals.parameters(points, points))
    fn = clib[(f.name, precision)]
    found = []
    for j in range(len(points)):
        inputs = [np.array([(x.c.lo[j] + x.c.hi[j]) / 2 for x in exact[a.name]],
                           DTYPE[precision]) for a in f.inputs]
        out = fn(*inputs)
        out = np.concatenate([np.asarray(x, dtype=float).ravel() for x in
                              (out if isinstance(out, list) else [out])])
        got, want = _split(f, list(out)), _split(f, reference(f.name, inputs))
        turn = 2 * oracle.mp.pi
        found.append({k: min(max(min(float(abs(oracle.mp.mpf(float(o)) - s * w + t * turn))
                                     for t in ((-1, 0, 1) if k in turns else (0,)))
                                 for o, w in zip(got[k], want[k]))
                             for s in ((1, -1) if k in up_to_sign else (1,)))
                      for k in got})
    return found


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", ["quat_to_rot", "so3_compose", "so3_act", "quat_mul", "so3_exp"])
def test_bound_holds_on_small_boxes(name, precision, clib):
    """Boxes of width 0.02 in the domain's parameters (angles on the unit
    sphere of quaternions, entries of vectors): 20 float inputs in each of
    16 boxes stay within the box's bound."""
    f = SPECS[name]
    variant = next(v for v in c.view(f, "rbm_").variants
                   if v.ctype == ("double" if precision == "double" else "float"))
    domain = bounds.domain(f, precision)
    rng = np.random.default_rng(7)
    box = np.array(domain.box)
    lo = rng.uniform(box[:, 0], box[:, 1] - 0.02, size=(16, len(box)))
    hi = lo + 0.02
    got, _, _ = bounds.evaluate(variant.program, domain, precision, lo, hi)
    worst_ratio = 0.0
    for b in range(len(lo)):
        points = rng.uniform(lo[b], hi[b], size=(20, len(box)))
        for point, errors in zip(points, _errors(f, precision, clib, domain, points)):
            for k, err in errors.items():
                assert err <= got[k][b], (name, precision, point, k, err, got[k][b])
                worst_ratio = max(worst_ratio, err / got[k][b])
    print(name, precision, f"worst error / bound {worst_ratio:.3f}")
    assert worst_ratio > 0          # the comparison measured something


PROVED = json.loads((ROOT / bounds.OUT).read_text())
CLAIMED = sorted((name, p) for name, entry in PROVED.items() for p in ("double", "float")
                 if "unproved" not in entry[p])


def test_some_bounds_are_claimed():
    assert len(CLAIMED) >= 60, CLAIMED


@pytest.mark.parametrize("name, precision", CLAIMED)
def test_bound_holds_on_the_domain(name, precision, clib):
    """60 inputs drawn at random in the bound's domain: every output of the
    C is within its bound of the oracle."""
    f = SPECS[name]
    domain = bounds.domain(f, precision)
    claimed = PROVED[name][precision]
    assert all(v["domain"].startswith(domain.text) for v in claimed.values()), claimed
    rng = np.random.default_rng(11)
    box = np.array(domain.box)
    points = rng.uniform(box[:, 0], box[:, 1], size=(60, len(box)))
    signs = {k for k, v in claimed.items() if "up to the sign" in v["domain"]}
    turns = {k for k, v in claimed.items() if "modulo 2 pi" in v["domain"]}
    worst = {k: 0.0 for k in claimed}
    for point, errors in zip(points, _errors(f, precision, clib, domain, points, signs, turns)):
        for k, v in claimed.items():
            assert errors[k] <= v["bound"], (name, precision, k, point, errors[k], v["bound"])
            worst[k] = max(worst[k], errors[k])
    print(name, precision, {k: f"{worst[k]:.2g} / {v['bound']:.2g}" for k, v in claimed.items()})


def test_a_rotation_vectors_squared_length_is_its_parameters_square():
    """theta2 = |w|² of exp is narrowed in each box to the square of the
    box's length parameter (so that the switch points of its series are
    decided where they are not in the box)."""
    for name, index in (("so3_exp", 0), ("se3_exp", 3)):
        f, precision = SPECS[name], "double"
        program = next(v for v in c.view(f, "rbm_").variants if v.ctype == precision).program
        assert bounds.facts(program, bounds.domain(f, precision).invariants) == \
            {"theta2": ("square", index)}


TURNS = sorted((name, p) for name, p in CLAIMED
               if any("turn" in v for v in PROVED[name][p].values()))


def test_exp_states_its_bound_within_one_turn():
    assert {n for n, _ in TURNS} >= {"so3_exp", "se3_exp"}, TURNS


@pytest.mark.parametrize("name, precision", TURNS)
def test_bound_holds_within_one_turn(name, precision, clib):
    """exp's bound within one turn (|w| <= pi, where the accuracy budget is
    stated), at most the whole domain's, holds at 60 random inputs there."""
    f = SPECS[name]
    domain = bounds.domain(f, precision, angle=math.pi)
    claimed = PROVED[name][precision]
    for v in claimed.values():
        assert v["turn"]["domain"] == domain.text and v["turn"]["bound"] <= v["bound"], v
    rng = np.random.default_rng(13)
    box = np.array(domain.box)
    points = rng.uniform(box[:, 0], box[:, 1], size=(60, len(box)))
    for point, errors in zip(points, _errors(f, precision, clib, domain, points)):
        for k, v in claimed.items():
            assert errors[k] <= v["turn"]["bound"], (name, precision, k, point, errors[k], v)


@pytest.mark.parametrize("precision", ["double", "float"])
def test_euler_angles_at_their_cut(precision, clib):
    """rot_to_euler_zyx at angles next to ±π, where atan2 may return π for
    -π: within its bound modulo 2π (the bound's domain says so), and the
    gimbal-lock margin's edge."""
    f = SPECS["rot_to_euler_zyx"]
    claimed = PROVED[f.name][precision]["a"]
    assert "modulo 2 pi" in claimed["domain"]
    domain = bounds.domain(f, precision)
    near = math.pi - 1e-7
    middle = domain.box[1][1]
    points = np.array([[near, 0.3, -near], [-near, -0.3, near], [near, middle, near],
                       [-near, -middle, -near], [math.pi, 0.0, -math.pi]])
    for errors in _errors(f, precision, clib, domain, points, turns={"a"}):
        assert errors["a"] <= claimed["bound"], (precision, errors, claimed["bound"])


# --------------------------------------------------- cross-check with Gappa
def _gappa_expr(n, prefix: str) -> str:
    """The tree in Gappa's syntax; names prefixed (M for the exact values)."""
    if n.op == "num":
        return repr(n.value)
    if n.op == "var":
        return prefix + n.text
    if n.op == "neg":
        return f"-({_gappa_expr(n.args[0], prefix)})"
    if n.op in ("+", "-", "*", "/"):
        return f"({_gappa_expr(n.args[0], prefix)} {n.op} {_gappa_expr(n.args[1], prefix)})"
    if n.op == "call" and n.text.rstrip("f") == "sqrt":
        return f"sqrt({_gappa_expr(n.args[0], prefix)})"
    raise ValueError(f"no Gappa form for {n}")


def gappa_bounds(program, ranges: dict, precision: str) -> dict:
    """{output entry: Gappa's bound of |computed - exact|}, for straight-line
    code whose loaded entries lie in `ranges` ({entry: (lo, hi)})."""
    fmt = "ieee_64" if precision == "double" else "ieee_32"
    lines = [f"@rnd = float<{fmt}, ne>;"]
    outputs = []
    for st in program:
        if st.kind == "load":
            lines.append(f"M{st.target} = {st.target};")
        elif st.kind in ("let", "set"):
            name = st.target.replace("[", "_").replace("]", "").lstrip("*")
            lines.append(f"{name} rnd= {_gappa_expr(st.expr, '')};")
            lines.append(f"M{name} = {_gappa_expr(st.expr, 'M')};")
            if st.kind == "set":
                outputs.append(name)
        elif st.kind not in ("declare", "comment"):
            raise ValueError(f"not straight-line: {st}")
    hyp = " /\\ ".join(f"{k} in [{lo!r}, {hi!r}]" for k, (lo, hi) in ranges.items())
    goal = " /\\ ".join(f"|{o} - M{o}| in ?" for o in outputs)
    script = "\n".join(lines) + f"\n{{ {hyp} -> {goal} }}\n"
    r = subprocess.run(["gappa"], input=script, capture_output=True, text=True, timeout=120)
    found = dict(re.findall(r"\|(\w+) - M\w+\| in \[[^,]+, ([^ \]{]+)", r.stderr + r.stdout))
    assert set(found) == set(outputs), (r.stdout, r.stderr[-2000:])
    return {k: _gappa_number(v) for k, v in found.items()}


def _gappa_number(text: str) -> float:
    """Gappa's numbers: 9b-54 is 9 * 2^-54; decimals as they are."""
    m = re.fullmatch(r"(-?\d+)b(-?\d+)", text)
    return int(m[1]) * 2.0 ** int(m[2]) if m else float(text)


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", ["so3_act", "quat_mul", "so3_compose", "dual_dot"])
def test_gappa_agrees(name, precision):
    """Gappa (an independent prover) and derive/bounds.py, on the same
    straight-line code with its entries in [-1, 1]: within a factor of 2."""
    if shutil.which("gappa") is None:
        firmware.unavailable("gappa not installed: apt-get install gappa (.ci/run does)")
    f = SPECS[name]
    variant = next(v for v in c.view(f, "rbm_").variants
                   if v.ctype == ("double" if precision == "double" else "float"))
    program = variant.program
    loads = [st for st in program if st.kind == "load"]
    ranges = {st.target: (-1.0, 1.0) for st in loads}
    theirs = gappa_bounds(program, ranges, precision)
    index = {st.target: k for k, st in enumerate(loads)}

    def make(params):
        out = {a.name: [] for a in f.inputs}
        for st in loads:
            array = st.source.split("[")[0]
            out[array].append(params[index[st.target]])
        return out
    domain = bounds.Domain("entries in [-1, 1]", ((-1.0, 1.0),) * len(loads), make)
    lo, hi = np.array([[-1.0] * len(loads)]), np.array([[1.0] * len(loads)])
    ours, _, _ = bounds.evaluate(program, domain, precision, lo, hi)
    per_output = {}
    for k, e in theirs.items():
        out = k.rsplit("_", 1)[0]
        per_output[out] = max(per_output.get(out, 0.0), e)
    for out, e in per_output.items():
        mine = float(ours[out][0])
        print(name, precision, out, f"ours {mine:.3g}, Gappa {e:.3g}")
        assert e / 2 <= mine <= 2 * e, (name, precision, out, mine, e)


# ------------------------------------------------------------- mutations
def _mutated(program, old: str, new: str):
    """The program with the one line `old` (stripped) replaced by `new`."""
    from derive.codegen.program import parse
    hits = [i for i, st in enumerate(program) if st.text.strip() == old]
    assert len(hits) == 1, (old, [st.text for st in program])
    i = hits[0]
    line = program[i].text[:len(program[i].text) - len(program[i].text.lstrip())] + new
    return program[:i] + parse([line]) + program[i + 1:]


@pytest.mark.parametrize("old, new", [
    # a constant's last digit: the code no longer computes the math
    ("const double s = 2.0/(2.2250738585072014e-308 > (n2) ? 2.2250738585072014e-308 : (n2));",
     "const double s = 2.0000000000000004/(2.2250738585072014e-308 > (n2) ? "
     "2.2250738585072014e-308 : (n2));"),
    # a sum's order: the same exact value, other roundings
    ("R[0] = s*ww00 + t0;", "R[0] = s*ww00 + 1.0 - s*uu;"),
])
def test_a_changed_operation_changes_the_bound(old, new):
    """quat_to_rot in double, with one operation of its code changed: the
    bound against the declared math is another one."""
    f = SPECS["quat_to_rot"]
    program = next(v for v in c.view(f, "rbm_").variants if v.ctype == "double").program
    domain = bounds.domain(f, "double")
    before = bounds.bound(program, domain, "double", start=256, budget=2000, f=f)["R"]
    after = bounds.bound(_mutated(program, old, new), domain, "double", start=256,
                         budget=2000, f=f)["R"]
    print(old, "->", new, before, after)
    assert after != before and after > 0


# ------------------------------------------- polynomials against closed forms
def _polynomials(name: str, precision: str):
    """The code's polynomials that stand for closed forms: [(Approximation, variable, squared)]."""
    f = SPECS[name]
    program = next(v for v in c.view(f, "rbm_").variants
                   if v.ctype == ("double" if precision == "double" else "float")).program
    return list(bounds.approximations(program).values())


CLOSED = {  # the closed forms, written here from the math: x -> g
    "sin(y)/y": lambda y: oracle.mp.sin(y) / y if y else oracle.mp.mpf(1),
    "cos(y)": oracle.mp.cos,
    "atan(y)/y": lambda y: oracle.mp.atan(y) / y if y else oracle.mp.mpf(1),
    "(theta - sin(theta))/theta**3":
        lambda y: (y - oracle.mp.sin(y)) / y**3 if y else oracle.mp.mpf(1) / 6,
}


@pytest.mark.parametrize("name, precision, count", [
    ("so3_exp", "double", 4), ("so3_exp", "float", 4), ("so3_log", "double", 2),
    ("se3_exp", "double", 6)])
def test_a_polynomial_is_within_its_proved_truncation(name, precision, count):
    """|p(X) - λ g(y)|, y² = scale X, sampled at 400 points of the
    polynomial's range at 50 digits, stays below the proved bound, which is
    at most 3 times the sampled worst (the literals' binary values as
    printed; the most, 2.8, for atan's near-minimax polynomial, whose error
    is steepest at the end of its range, where a piece's mean-value form
    is loosest)."""
    found = _polynomials(name, precision)
    assert len(found) == count
    with oracle.mp.workdps(50):
        for ap, _, _ in found:
            g = CLOSED[str(ap.g)]
            top = ap.top                                # the range it is meant for
            worst = 0.0
            for X in np.linspace(0.0, top, 400):
                X = oracle.mp.mpf(float(X))
                p = sum(oracle.mp.mpf(d.p) / d.q * X**k for k, d in enumerate(ap.d))
                y = oracle.mp.sqrt(oracle.mp.mpf(ap.scale.p) / ap.scale.q * X)
                worst = max(worst, float(abs(p - oracle.mp.mpf(ap.lam.p) / ap.lam.q * g(y))))
            proved = float(ap.error(np.array([top]))[0])
            print(name, precision, ap.g, f"sampled {worst:.3g}, proved {proved:.3g}")
            assert worst <= proved <= 3 * worst + 1e-30, (ap.g, worst, proved)


def test_a_changed_coefficient_changes_the_truncation():
    """so3_exp's polynomial of sin h / h with the float of its coefficient of
    θ² moved by two units in the last place: the proved truncation bound grows."""
    from derive.truncation import Approximation
    import sympy as sp
    ap = next(a for a, _, _ in _polynomials("so3_exp", "double")
              if str(a.g) == "sin(y)/y" and len(a.d) > 3)
    d = list(ap.d)
    d[1] = sp.Rational(float(np.nextafter(np.nextafter(float(d[1]), 1.0), 1.0)))
    changed = Approximation(tuple(d), ap.g, ap.y, ap.scale, ap.lam, ap.top)
    top = np.array([ap.top])
    assert changed.error(top)[0] > 1.5 * ap.error(top)[0]


def test_a_moved_switch_point_changes_the_bound():
    """so3_exp in double, |w| <= 0.1, with its Taylor branch taken ten times
    as far (θ² < 0.0013456): the truncation there, and the bound, grow."""
    f = SPECS["so3_exp"]
    program = next(v for v in c.view(f, "rbm_").variants if v.ctype == "double").program
    domain = bounds.domain(f, "double")
    domain = dataclasses.replace(domain, box=((0.0, 0.1),) + domain.box[1:])   # |w| <= 0.1
    moved = _mutated(program, "if (theta2 < 0.00013456) {", "if (theta2 < 0.0013456) {")
    before, after = (bounds.bound(p, domain, "double", start=256, budget=2000, f=f)["R"]
                     for p in (program, moved))
    print(before, after)
    assert after > 2 * before
