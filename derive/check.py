"""`rbm-derive --check`: compile the emitted C with the host compiler and
measure it, values and Jacobians, double and float, against the declaration
evaluated at 50 digits.

- The reference is the function's block at the REFERENCE target (closed
  forms, Taylor series only within about 1e-7 of their 0/0 points), evaluated
  with mpmath at 60 digits on the very inputs the C receives (rounded to
  double or float); its Jacobians are differences of h = 1e-30 along the
  perturbations of conventions.md (R exp(h e_k), T exp(h e_k), q ⊗ (1, h e_k/2),
  x + h e_k), on both sides where a column is large (a branch cut).
- The samples reach every branch that the inputs can: rotations of every band
  of angles (0, tiny, the switch points of the Taylor branches, π/2, near π)
  drawn independently and as products of near-identity or near-π factors (so
  that compositions such as T1⁻¹ T2 are small or near π too), and, between
  any two samples that take different branches, the switch found by
  bisection, with a sample on each side.
- The error of an output is its largest entry error divided by max(1, its
  largest entry); the budgets are 1e-14 (double) and 2e-6 (float) for
  values, 1e-12 and 1e-5 for Jacobians.  Half turns are sampled within 1e-9
  of π, not at π, where log's sign is a choice.
"""
from __future__ import annotations

import ctypes
import dataclasses
import math
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import mpmath
import numpy as np
import sympy as sp

from .catalogue.spec import Function
from .geometry.series import DOUBLE, REFERENCE

WARNINGS = ["-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wconversion", "-Wdouble-promotion",
            "-Wshadow", "-Wcast-qual", "-Wstrict-prototypes"]
STRICT = ["-std=c99", *WARNINGS, "-ffp-contract=off"]
BUDGET = {"double": (1e-14, 1e-12), "float": (2e-6, 1e-5)}     # (values, Jacobians)
DTYPE = {"double": np.float64, "float": np.float32}
ANGLES = (0.0, 1e-9, 1e-6, 1e-4, 0.01, 0.0116, 0.1, 0.17, 0.5, 1.0, 1.5, 2.0, 2.5, 2.8, 3.0,
          math.pi - 1e-3, math.pi - 1e-6, math.pi - 1e-9)
STEP = mpmath.mpf("1e-30")       # one-sided differences at 60 digits: error about 1e-30


def compiler() -> str:
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc") or "cc"


def compile_library(source: Path, out: Path, flags=()) -> Path:
    """`source` compiled strict (-O2) into a shared library."""
    lib = out / (source.stem + ".so")
    r = subprocess.run([compiler(), *STRICT, "-O2", *flags, "-fPIC", "-shared", "-o", str(lib),
                        str(source), "-lm"], capture_output=True, text=True)
    if r.returncode:
        raise RuntimeError(f"{source} does not compile strict:\n{r.stderr[-3000:]}")
    return lib


class CFunction:
    """A generated function called with numpy arrays: (outputs, Jacobians)."""

    def __init__(self, lib, f: Function, precision: str):
        self.f, self.dtype = f, DTYPE[precision]
        self.fn = getattr(lib, f.name + ("" if precision == "double" else "_f"))
        scalar = ctypes.c_double if precision == "double" else ctypes.c_float
        self.ptr = ctypes.POINTER(scalar)
        self.fn.argtypes = [scalar if a.passing == "value" else self.ptr for a in f.inputs] + \
            [self.ptr for a in f.results if a.passing != "return"]
        ret = f.returns
        self.fn.restype = None if ret is None else (ctypes.c_int if ret.ctype == "int" else scalar)

    def __call__(self, inputs, jacobians=True):
        ins = [np.ascontiguousarray(x, dtype=self.dtype).ravel() for x in inputs]
        outs = {a.name: np.full(a.size, np.nan, self.dtype) for a in self.f.results
                if a.passing != "return" and (jacobians or a not in self.f.jacobian_outputs)}
        args = [x[0] if a.passing == "value" else x.ctypes.data_as(self.ptr)
                for a, x in zip(self.f.inputs, ins)]
        args += [outs[a.name].ctypes.data_as(self.ptr) if a.name in outs else None
                 for a in self.f.results if a.passing != "return"]
        r = self.fn(*args)
        if self.f.returns is not None:
            outs[self.f.returns.name] = np.array([r], self.dtype)
        return outs


# ------------------------------------------------------------------ samples
def _rotation(w) -> list:
    """exp([w]x) at the working precision, row-major."""
    w = [mpmath.mpf(x) for x in w]
    th = mpmath.sqrt(sum(x * x for x in w))
    a = mpmath.sin(th) / th if th else mpmath.mpf(1)
    b = (1 - mpmath.cos(th)) / th**2 if th else mpmath.mpf(1) / 2
    W = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
    W2 = [[sum(W[i][k] * W[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return [int(i == j) + a * W[i][j] + b * W2[i][j] for i in range(3) for j in range(3)]


def _input(a, params) -> list:
    """The entries of input `a` from its parameters (a rotation vector, and a
    translation; or the entries)."""
    if a.manifold == "so3":
        return _rotation(params[:3])
    if a.manifold == "se3":
        R = _rotation(params[:3])
        t = [mpmath.mpf(x) for x in params[3:]]
        return R[0:3] + [t[0]] + R[3:6] + [t[1]] + R[6:9] + [t[2]] + [0, 0, 0, 1]
    if a.manifold == "quat":
        w = [mpmath.mpf(x) for x in params[:3]]
        th = mpmath.sqrt(sum(x * x for x in w))
        s = mpmath.sin(th / 2) / th if th else mpmath.mpf(1) / 2
        return [mpmath.cos(th / 2) * params[3]] + [s * x * params[3] for x in w]
    return [mpmath.mpf(x) for x in params]


def _unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _params(a, rng, angle=None, small=False):
    """Random parameters of input `a`: a rotation by `angle` (random if None)
    about a random axis; translations and plain entries of size about 1."""
    if a.manifold:
        theta = rng.uniform(0, math.pi) if angle is None else angle
        w = list(theta * _unit(rng))
        if a.manifold == "se3":
            return w + list(rng.normal(size=3) * (1e-3 if small else 1.0))
        if a.manifold == "quat":
            return w + [float(rng.choice([-1.0, 1.0]))]
        return w
    return list(rng.normal(size=a.size))


def candidates(f: Function, rng, n_random: int = 12) -> list[dict]:
    """Parameter sets (input name -> parameters) in f's domain: random ones,
    every input at every band of angles, and products of near-identity
    factors with one of every band (identity, tiny, switch points, near π).
    Each is drawn again, up to 200 times, until it is in the domain."""
    manifold = [a for a in f.inputs if a.manifold]

    def every(angle):
        return lambda: {a.name: _params(a, rng, angle) for a in f.inputs}

    def one(b, angle):                 # b at `angle`, the other rotations near the identity
        return lambda: {a.name: _params(a, rng, angle if a is b else 0.0, small=a is not b)
                        if a.manifold else _params(a, rng) for a in f.inputs}

    def tiny(angle):
        return lambda: {a.name: _params(a, rng, angle if a is manifold[0] else
                                        float(rng.choice([0.0, 1e-8])), small=True)
                        if a.manifold else _params(a, rng) for a in f.inputs}
    makers = [every(None)] * n_random
    for angle in ANGLES:
        makers.append(every(angle))
        makers += [one(b, angle) for b in manifold]
        if manifold:
            makers.append(tiny(angle))
    out = []
    for make in makers:
        for _ in range(200):
            p = make()
            if _inside(f, _entries(f, p, np.float64)):
                out.append(p)
                break
    return out


def _entries(f, params, dtype) -> list[np.ndarray]:
    """The inputs that the C receives: the parameters' entries, rounded."""
    with mpmath.workdps(40):
        return [np.array([float(x) for x in _input(a, params[a.name])], dtype=dtype)
                for a in f.inputs]


def _labels(block, f, inputs) -> tuple:
    env = {s: sp.Float(float(x), 30) for a, x in zip(f.inputs, inputs)
           for s, x in zip(a.symbols(), x)}
    return block.trace(env, 20)[1]


def samples(f: Function, dtype, rng) -> list[list[np.ndarray]]:
    """Inputs (rounded to dtype) that reach every branch the candidates
    reach, with both sides of every switch between two of them."""
    block = dataclasses.replace(f, jacobians=()).block(DOUBLE)
    cands = candidates(f, rng)
    traced = [(p, _labels(block, f, _entries(f, p, dtype))) for p in cands]
    out = [_entries(f, p, dtype) for p, _ in traced]
    first = {}
    for p, labels in traced:
        first.setdefault(labels, p)
    paths = list(first.items())
    for (la, pa), (lb, pb) in zip(paths, paths[1:]):
        lo, hi = 0.0, 1.0                       # bisect between the two on the
        for _ in range(36):                     # straight line of the parameters
            mid = (lo + hi) / 2
            pm = _between(f, pa, pb, mid)
            if _labels(block, f, _entries(f, pm, dtype)) == la:
                lo = mid
            else:
                hi = mid
        for s in (lo, hi):
            x = _entries(f, _between(f, pa, pb, s), dtype)
            if _inside(f, x):
                out.append(x)
    return out


def _between(f: Function, pa: dict, pb: dict, s: float) -> dict:
    """The parameters a fraction s of the way from pa to pb (a quaternion's
    sign kept: the way does not pass through q = 0)."""
    out = {k: [x + s * (y - x) for x, y in zip(pa[k], pb[k])] for k in pa}
    for a in f.inputs:
        if a.manifold == "quat":
            out[a.name][3] = pa[a.name][3]
    return out


def _inside(f: Function, inputs) -> bool:
    """Are the inputs in f's declared domain (anywhere, if it declares none)?"""
    if f.domain is None:
        return True
    shaped = [float(x[0]) if a.passing == "value" else np.asarray(x, np.float64).reshape(
        (a.rows, a.cols) if a.cols > 1 else (a.rows,)) for a, x in zip(f.inputs, inputs)]
    return bool(f.domain(*shaped))


# ------------------------------------------------------------------ reference
def _perturbed(a, x: list, k: int, h) -> list:
    """The entries of input a moved by h along its tangent coordinate k."""
    if a.manifold in ("so3", "se3"):
        n = 3 if a.manifold == "so3" else 4
        G = [[mpmath.mpf(0)] * n for _ in range(n)]
        if a.manifold == "so3" or k >= 3:
            j = k if a.manifold == "so3" else k - 3
            w = [mpmath.mpf(int(i == j)) for i in range(3)]
            G[0][1], G[0][2], G[1][2] = -w[2], w[1], -w[0]
            G[1][0], G[2][0], G[2][1] = w[2], -w[1], w[0]
        else:
            G[k][3] = mpmath.mpf(1)
        G2 = [[sum(G[i][m] * G[m][j] for m in range(n)) for j in range(n)] for i in range(n)]
        E = [[int(i == j) + h * G[i][j] + h * h / 2 * G2[i][j] for j in range(n)] for i in range(n)]
        X = [x[i * n:(i + 1) * n] for i in range(n)]
        return [sum(X[i][m] * E[m][j] for m in range(n)) for i in range(n) for j in range(n)]
    if a.manifold == "quat":
        d = [mpmath.mpf(0)] * 3
        d[k] = h / 2
        r = [1 - h * h / 8] + d
        w, v = x[0], x[1:]
        return [w * r[0] - sum(vi * ri for vi, ri in zip(v, r[1:]))] + [
            w * r[1 + i] + r[0] * v[i] + (v[(i + 1) % 3] * r[1 + (i + 2) % 3]
                                          - v[(i + 2) % 3] * r[1 + (i + 1) % 3])
            for i in range(3)]
    y = list(x)
    y[k] += h
    return y


def reference(f: Function, inputs) -> tuple[list, dict]:
    """(values, {Jacobian name: (entries, entries)}) of f at the rounded
    `inputs`, exact to about 1e-30: the REFERENCE block at 60 digits, one-sided
    differences; where a function is not continuous (a branch cut) the right
    and the left ones, either of which the code may take."""
    block = dataclasses.replace(f, jacobians=()).block(REFERENCE)
    with mpmath.workdps(60):
        xs = [[mpmath.mpf(float(v)) for v in x] for x in inputs]

        symbols = [a.symbols() for a in f.inputs]

        def at(values):
            env = {s: v for syms, x in zip(symbols, values) for s, v in zip(syms, x)}
            return block.evaluate_mp(env)
        values = at(xs)
        jac = {}
        by = {a.name: i for i, a in enumerate(f.inputs)}
        columns = {}
        for name in f.jacobians:
            i = by[name]
            a = f.inputs[i]
            sides = ([], [])              # right and left differences, where they differ
            for k in range(a.tangent_size):
                fp = at([x if j != i else _perturbed(a, x, k, STEP) for j, x in enumerate(xs)])
                right = [(p - v) / STEP for p, v in zip(fp, values)]
                left = right
                if max(abs(r) for r in right) > 1e6:      # a branch cut (log at a half turn)?
                    fm = at([x if j != i else _perturbed(a, x, k, -STEP)
                             for j, x in enumerate(xs)])
                    left = [(v - m) / STEP for v, m in zip(values, fm)]
                sides[0].append(right)                   # either side, where they differ
                sides[1].append(left)
            columns[name] = sides
        start = 0
        for o in f.outputs:
            if o.ctype == "real":
                for name in f.jacobians:
                    jac[f"d{o.name}_d{name}"] = [
                        [float(cols[k][start + e]) for e in range(o.size) for k in range(len(cols))]
                        for cols in columns[name]]
            start += o.size
        return [float(v) for v in values], jac


def _error(c, ref) -> float:
    c, ref = np.asarray(c, dtype=np.float64), np.asarray(ref, dtype=np.float64)
    if not np.all(np.isfinite(c)):
        return math.inf
    return float(np.max(np.abs(c - ref)) / max(1.0, float(np.max(np.abs(ref)))))


def _nearest(c, candidates, f: Function, name: str) -> np.ndarray:
    """Column by column, the reference (right or left difference) nearer to c."""
    cols = next(j.cols for j in f.jacobian_outputs if j.name == name)
    c = np.asarray(c, dtype=np.float64).reshape(-1, cols)
    refs = [np.asarray(r).reshape(-1, cols) for r in candidates]
    best = refs[0].copy()
    for k in range(cols):
        best[:, k] = min((r[:, k] for r in refs), key=lambda r: np.max(np.abs(c[:, k] - r)))
    return best.ravel()


def measure(lib_path: Path, f: Function, seed: int = 0) -> dict:
    """{(precision, output): (worst error, budget)} and the sample counts."""
    lib = ctypes.CDLL(str(lib_path))
    worst, counts = {}, {}
    for precision in ("double", "float"):
        fn = CFunction(lib, f, precision)
        rng = np.random.default_rng(seed)
        batch = samples(f, DTYPE[precision], rng)
        counts[precision] = len(batch)
        budget_v, budget_j = BUDGET[precision]
        for inputs in batch:
            got = fn(inputs)
            plain = fn(inputs, jacobians=False)
            values, jac = reference(f, inputs)
            start = 0
            for o in f.outputs:
                key = (precision, o.name)
                ref = values[start:start + o.size]
                start += o.size
                if o.ctype == "int":
                    err = 0.0 if np.array_equal(got[o.name], np.array(ref)) else math.inf
                else:
                    err = _error(got[o.name], ref)
                if not np.array_equal(got[o.name], plain[o.name], equal_nan=True):
                    err = math.inf          # NULL Jacobians must not change the values
                worst[key] = (max(worst.get(key, (0.0,))[0], err), budget_v)
            for name, ref in jac.items():
                key = (precision, name)
                err = _error(got[name], _nearest(got[name], ref, f, name))
                worst[key] = (max(worst.get(key, (0.0,))[0], err), budget_j)
    return {"worst": worst, "samples": counts}


def run(out: Path, stem: str, functions: list[Function]) -> int:
    """Compile out/c/STEM.c, measure every function, print the worst error
    per output; 1 if any is beyond its budget."""
    status = 0
    with tempfile.TemporaryDirectory() as tmp:
        try:
            lib = compile_library(out / "c" / f"{stem}.c", Path(tmp))
        except RuntimeError as e:
            print(f"check {stem}: {e}")
            return 1
        try:                        # the CasADi module imports, with each function
            namespace = {}
            path = out / "casadi" / f"{stem}.py"
            exec(compile(path.read_text(), str(path), "exec"), namespace)
            missing = [f.name for f in functions if f.name not in namespace]
            if missing:
                raise RuntimeError(f"no function {missing}")
        except Exception as e:
            print(f"check {stem}: the CasADi module {path} does not import: {e}")
            return 1
        for f in functions:
            m = measure(lib, f)
            print(f"check {f.name}: {m['samples']['double']} samples in double, "
                  f"{m['samples']['float']} in float; worst error per output (budget):")
            for (precision, name), (err, budget) in sorted(m["worst"].items()):
                ok = err <= budget
                status |= not ok
                print(f"  {name:<16} {precision:<7} {err:10.2e}  ({budget:.0e}) "
                      f"{'ok' if ok else 'FAILED'}")
    return status


FUZZ_FLAGS = ["-std=c99", "-g", "-O1", "-Wall", "-Wextra", "-Werror",
              "-fsanitize=fuzzer,address,undefined,float-divide-by-zero",
              "-fno-sanitize-recover=all"]


def fuzz(out: Path, stem: str, functions: list[Function], seconds: float) -> int:
    """libFuzzer on out/c/STEM.c for `seconds` (derive/codegen/fuzz.py): no
    crash, hang or sanitizer report (a float division by zero included,
    unless a function's own math divides, which its header documents), and
    the header's bad-input contract; started from the --check samples.  1 on
    a finding."""
    import re
    import struct

    from . import build
    from .codegen import fuzz as target_source
    clang = shutil.which("clang-14") or shutil.which("clang")
    if clang is None:
        print(f"fuzz {stem}: needs clang with libFuzzer (e.g. apt-get install clang-14 "
              f"libclang-rt-14-dev)")
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        program = work / f"fuzz_{stem}.c"
        program.write_text(target_source.source(build._env(), functions, f"{stem}.h", ""))
        target = work / f"fuzz_{stem}"
        flags = FUZZ_FLAGS
        if any(f.divides for f in functions):      # IEEE division by zero: documented
            flags = [x.replace(",float-divide-by-zero", "") for x in flags]
        r = subprocess.run([clang, *flags, f"-I{out / 'c'}", str(program),
                            str(out / "c" / f"{stem}.c"), "-lm", "-o", str(target)],
                           capture_output=True, text=True)
        if r.returncode:
            print(f"fuzz {stem}: the target does not build:\n{r.stderr[-3000:]}")
            return 1
        corpus = work / "corpus"
        corpus.mkdir()
        rng = np.random.default_rng(0)
        index = 0
        for f in functions:
            for precision, fmt in (("double", "<d"), ("float", "<f")):
                for n, p in enumerate(candidates(f, rng, n_random=4)[::4]):
                    data = bytes([index % 256])
                    for x in np.concatenate([np.ravel(v) for v in
                                             _entries(f, p, DTYPE[precision])]):
                        data += b"\x00" + struct.pack(fmt, float(x))[::-1]
                    (corpus / f"{f.name}-{precision}-{n}").write_bytes(data)
                index += 1
        run = subprocess.run([str(target), f"-max_total_time={max(1, int(seconds))}",
                              "-timeout=10", "-rss_limit_mb=2048", "-print_final_stats=1",
                              f"-artifact_prefix={work}/", str(corpus)],
                             capture_output=True, text=True, timeout=seconds + 120)
        stats = dict(re.findall(r"stat::(\w+):\s+(\d+)", run.stderr))
        if run.returncode:
            print(f"fuzz {stem}: FINDING\n{run.stderr[-4000:]}")
            return 1
        print(f"fuzz {stem}: {int(stats.get('number_of_executed_units', 0)):,} executions in "
              f"{seconds:g} s, no finding")
    return 0
