"""The generator itself: generated/ is fresh and reproducible, a failing
identity or a bad declaration stops it with a clear message and writes
nothing, and the C prints exactly the expressions it was derived from."""
import os
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from cases import CASES, bound, samples
from harness import BOUND, ROOT, functions

sys.path.insert(0, str(ROOT))
from derive import build, verify  # noqa: E402
from derive.catalogue.spec import (CatalogueError, Function, matrix, returned,  # noqa: E402
                                   vector)
from derive.geometry.series import DOUBLE, FLOAT  # noqa: E402


def run_derive(*args, seed="0"):
    env = dict(os.environ, PYTHONHASHSEED=seed)
    return subprocess.run([sys.executable, "-m", "derive", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True)


def test_generated_is_fresh():
    """`generated/` is what the catalogue gives now (run `make` if this fails)."""
    r = run_derive("--check", "--full", seed="random")
    assert r.returncode == 0, f"generated/ is stale; run make.\n{r.stdout[-4000:]}{r.stderr}"


def test_regeneration_is_byte_identical(tmp_path):
    """A run into an empty folder with another hash seed writes the bytes of
    generated/ (written by make with PYTHONHASHSEED=0), file for file."""
    r = run_derive("--skip-verify", "--out", str(tmp_path), seed="12345")
    assert r.returncode == 0, r.stderr
    new = {p.relative_to(tmp_path): p.read_bytes() for p in tmp_path.rglob("*.*")}
    old = {p: (ROOT / "generated" / p).read_bytes() for p in new
           if (ROOT / "generated" / p).is_file()}
    assert len(new) > 100 and new == old


def test_failing_identity_stops_and_writes_nothing(tmp_path, monkeypatch, capsys):
    out = tmp_path / "generated"
    (out / "c").mkdir(parents=True)
    sentinel = out / "c" / "rbm_so3.c"
    sentinel.write_text("old\n")
    broken = verify.identity("deliberately_broken", "x = 0", "test", "exact",
                             lambda: sp.Symbol("x"))
    monkeypatch.setattr(verify, "identities", lambda: [broken])
    assert build.main(["--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "deliberately_broken" in err and "tests/test_generator.py" in err
    assert sentinel.read_text() == "old\n"
    assert sorted(p.name for p in out.rglob("*")) == ["c", "rbm_so3.c"]


def test_bad_declaration_stops_and_writes_nothing(tmp_path, monkeypatch, capsys):
    import types
    from derive import catalogue
    bad = Function("so3_bad", "so3", lambda w: sp.Matrix([w[0] * sp.Symbol("stray"), 0, 0]),
                   (vector("w", 3),), (vector("v", 3),), bad_input="any")
    module = types.SimpleNamespace(MODULE="so3", TITLE="t", FUNCTIONS=(bad,))
    monkeypatch.setattr(catalogue, "MODULES", {"so3": module})
    assert build.main(["--out", str(tmp_path), "--skip-verify"]) == 1
    assert "stray" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_bad_declaration_is_explained():
    x = sp.Symbol("stray", real=True)
    f = Function("bad", "so3", lambda w: sp.Matrix([w[0] * x, 0, 0]),
                 (vector("w", 3),), (vector("v", 3),), bad_input="any")
    with pytest.raises(CatalogueError, match="stray.*neither inputs nor earlier lets"):
        f.block(DOUBLE)
    g = Function("bad", "so3", lambda w: w, (vector("w", 3),), (matrix("R", 3),),
                 bad_input="any")
    with pytest.raises(CatalogueError, match="output 'R' is 3x3, math returned a 3x1 matrix"):
        g.block(DOUBLE)
    g2 = Function("bad", "so3", lambda w: tuple(w), (vector("w", 3),), (matrix("R", 3),),
                  bad_input="any")
    with pytest.raises(CatalogueError, match="3 values for outputs of total size 9"):
        g2.block(DOUBLE)
    h = Function("bad", "so3", lambda w: w, (vector("w", 3),), (vector("v", 3),))
    with pytest.raises(CatalogueError, match="say what bad input gives"):
        h.block(DOUBLE)
    k = Function("bad", "so3", lambda w: (w[0], 0), (vector("w", 3),),
                 (vector("v", 1), returned("status", "int")), bad_input="any")
    with pytest.raises(CatalogueError, match="lists its non-zero codes"):
        k.block(DOUBLE)


# Rounding of some 40 operations in the precision of the C code, and the bands:
# in float, near π the sign of log is decided by rounding (see test_c_values.py).
FIDELITY = {"double": (DOUBLE, 4e-15, ()), "float": (FLOAT, 1e-6, ("near_pi", "pi"))}


@pytest.mark.parametrize("precision", sorted(FIDELITY))
@pytest.mark.parametrize("name", sorted(CASES))
def test_c_prints_its_expressions(clib, name, precision):
    """The C equals its own SymPy block evaluated at 30 digits (printing
    fidelity: a printer bug shows here even where the math is right)."""
    target, tol, left_out = FIDELITY[precision]
    spec = next(f for f in functions() if f.name == name)
    block = spec.block(target)
    symbols = [s for a in spec.inputs for s in a.symbols()]
    case = CASES[name]
    for band in (b for b in case.bands if b not in case.ill_conditioned + left_out):
        for inputs in list(samples(name, band, precision))[:5]:
            values = np.concatenate([np.ravel(x) for x in inputs])
            env = {s: sp.Float(float(v), 30) for s, v in zip(symbols, values)}
            want = np.array([float(v) for v in block.evaluate(env, 30)])
            got = clib[(name, precision)](*inputs)
            got = np.concatenate([np.ravel(g) for g in (got if isinstance(got, list) else [got])])
            scale = max(1.0, float(np.max(np.abs(want))))   # quaternions of norm up to 1e3
            scale *= case.growth(inputs) if case.growth else 1.0
            scale *= bound(name, precision) / BOUND[precision]      # the Jacobians' looser bound
            assert np.allclose(got.astype(float), want, rtol=0, atol=tol * scale), (band, got,
                                                                                   want)


@pytest.mark.parametrize("ident", verify.identities(), ids=lambda i: i.name)
def test_identity_holds(ident):
    """Every identity that `make` checks, also in the test suite."""
    ident.check()


def test_generated_c_is_ascii():
    """Some embedded compilers reject multibyte characters, even in comments."""
    for path in sorted((ROOT / "generated" / "c").glob("*.[ch]")):
        text = path.read_bytes()
        assert all(b < 128 for b in text), f"{path.name} has non-ASCII bytes"


def test_prefix_can_be_changed(tmp_path):
    """`python -m derive --prefix abc_`: every name carries the new prefix."""
    r = run_derive("--skip-verify", "--prefix", "abc_", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    source = tmp_path / "c" / "abc_so3.c"
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-c",
                    str(source), "-o", str(tmp_path / "abc.o")], check=True)
    symbols = subprocess.run(["nm", str(tmp_path / "abc.o")], capture_output=True,
                             text=True, check=True).stdout
    defined = [line.split()[-1] for line in symbols.splitlines() if " T " in line]
    assert defined and all(name.startswith("abc_") for name in defined)
    for path in tmp_path.rglob("abc_*"):
        assert "rbm" not in path.read_text(), path


def test_reads_includes_branch_conditions():
    """An input used only to choose a branch is read (the header's list of
    entries not read, and the fuzz target, depend on it)."""
    from derive.geometry.piecewise import leaf, select
    f = Function("demo", "so3", lambda x: select((x[1] > 0, leaf((x[0],)), "x1 > 0"),
                                                 (sp.true, leaf((-x[0],)), "else")),
                 (vector("x", 3),), (vector("y", 1),), bad_input="any")
    assert f.reads(DOUBLE) == ((True, True, False),)


def test_simd_pairs_and_one_sign_flip():
    """The C emitter's rewrites for the compiler (derive/codegen): in double,
    A B pads the entry beside each translation with + 0.0, in float the three
    entries of its row of four;
    −Rᵀt negates one shared factor instead of three sums; both keep values."""
    from itertools import count
    from derive.codegen import c, lower
    compose, inverse = (next(f for f in functions() if f.name == n)
                        for n in ("se3_compose", "se3_inverse"))
    double, single = (c.variant(compose, "rbm_", p).body for p in (DOUBLE, FLOAT))
    padded = {int(line.split("[")[1].split("]")[0]) for line in double
              if line.strip().startswith("C[") and "0.0" in line.split("=")[1]
              and "+" in line}
    translation = {4 * i + 3 for i in range(3)}             # C[3], C[7], C[11]: R_A t_B + t_A
    assert padded == {k - 1 for k in translation}           # their pair partners, 2m
    padded = {int(line.split("[")[1].split("]")[0]) for line in single
              if line.strip().startswith("C[") and "+ 0.0F" in line}
    assert padded == {k - j for k in translation for j in (1, 2, 3)}
    body = c.variant(inverse, "rbm_", DOUBLE).body
    assert sum(" = -" in line for line in body) == 1          # n = −t_x, once
    assert not any("= -" in line for line in body if "Ti[" in line)
    T = sp.symbols("T0:12", real=True)
    sums = [-T[0] * T[3] - T[4] * T[7] - T[8] * T[11], -T[1] * T[3] - T[5] * T[7] - T[9] * T[11]]
    (flip,), out = lower._shared_negation(sums, count())
    at = {s: sp.Rational(k + 2, 7) for k, s in enumerate(T)}
    at[flip.name] = flip.expr.xreplace(at)
    assert [e.xreplace(at) for e in out] == [e.xreplace(at) for e in sums]


def test_failing_identity_message_is_short():
    """A residual that does not vanish is printed shortened, with its value at
    a point where it does not vanish."""
    x, y = sp.symbols("x y")
    broken = verify.identity("long_residual", "sum = 0", "test", "exact",
                             lambda: sum(x**k * y for k in range(1, 200)))
    with pytest.raises(verify.VerificationError) as failed:
        broken.check()
    message = str(failed.value)
    assert len(message) < 500 and "characters)" in message, message
    assert "at x = 1/3, y = 2/5: 0.2" in message, message
