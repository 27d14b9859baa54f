"""The numeric suite (test_c_values.py: every function, band by band, against
the oracle; aliasing; NaN and infinity in every entry) once more, against a
build with -fsanitize=address,undefined,float-divide-by-zero
-fno-sanitize-recover=all, in a fresh Python with the sanitizer runtimes
preloaded.  Any report aborts that run, and fails this test."""
import os
import subprocess
import sys

import harness
from harness import ROOT


def _runtime(name):
    path = subprocess.run(["gcc", f"-print-file-name={name}"], capture_output=True,
                          text=True, check=True).stdout.strip()
    assert os.path.isabs(path), f"gcc has no {name}: install libasan/libubsan (gcc)"
    return path


def _sanitized(*args):
    env = dict(os.environ, RBM_SANITIZE="1", RBM_SAMPLES="3",
               LD_PRELOAD=f"{_runtime('libasan.so')}:{_runtime('libubsan.so')}",
               ASAN_OPTIONS="detect_leaks=0:abort_on_error=1",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")
    return subprocess.run([sys.executable, *args], cwd=ROOT / "tests", env=env,
                          capture_output=True, text=True, timeout=900)


def _sanitized_so3(tmp_path, source: str):
    """`source` (a copy of rbm_so3.c) built alone with the sanitizers: the path
    of its library (the whole library takes a quarter of a minute to build)."""
    (tmp_path / "rbm_so3.c").write_text(source)
    lib = tmp_path / "libso3.so"
    subprocess.run(["gcc", *harness.CFLAGS, *harness.SANITIZE, f"-I{harness.GENERATED_C}",
                    "-fPIC", "-shared", "-o", str(lib), str(tmp_path / "rbm_so3.c"), "-lm"],
                   check=True, capture_output=True, text=True)
    return lib


def _call(lib, name: str, argument: str) -> subprocess.CompletedProcess:
    """rbm_<name>(argument) from `lib`, in a sanitized Python."""
    return _sanitized("-c", f"""
import ctypes, numpy as np, harness
f = next(f for f in harness.functions() if f.name == {name!r})
f = harness.CFunction(ctypes.CDLL({str(lib)!r}), f, "double")
f({argument})""")


def test_sanitizers_are_live(tmp_path):
    """A read past the end of an input (exp of a 2-vector) is reported."""
    lib = _sanitized_so3(tmp_path, (ROOT / "generated" / "c" / "rbm_so3.c").read_text())
    r = _call(lib, "so3_exp", "np.zeros(2)")
    assert r.returncode != 0 and "heap-buffer-overflow" in r.stderr, r.stderr[-2000:]


def test_undefined_behaviour_is_reported(tmp_path):
    """UndefinedBehaviorSanitizer too: a float division by zero in a copy of
    the generated C stops the run."""
    source = (ROOT / "generated" / "c" / "rbm_so3.c").read_text()
    broken = source.replace("W[0] = 0.0;", "W[0] = w_0 / (w_0 - w_0);", 1)
    assert broken != source
    r = _call(_sanitized_so3(tmp_path, broken), "so3_hat", "np.ones(3)")
    assert r.returncode != 0 and "division by zero" in r.stderr, r.stderr[-2000:]


def test_numeric_suite_under_sanitizers():
    """Every test_c_*.py (the numeric suites of the modules), with 3 samples per
    band (RBM_SAMPLES) instead of 24."""
    suites = sorted(str(p) for p in (ROOT / "tests").glob("test_c_*.py"))
    r = _sanitized("-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *suites)
    report = r.stdout[-3000:] + r.stderr[-3000:]
    assert r.returncode == 0, report
    assert "runtime error" not in report and "AddressSanitizer" not in report, report
