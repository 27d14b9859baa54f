"""Test helpers: build and load the generated C, sample inputs per band, and
keep the worst error per band for the end-of-run report.

Bands (the same for every function whose inputs are rotations or rotation
vectors): 'random' (uniform axis, angle uniform in [0, π)), 'small' (angle
log-uniform in [1e-12, 1e-1]), 'near_pi' (π − δ, δ log-uniform in [1e-12,
1e-2]), 'zero' (exactly 0), 'pi' (exactly π: the axis times the double
nearest π) and 'large' (angle uniform in [π, 20], beyond the range of log).
"""
from __future__ import annotations

import ctypes
import json
import math
import os
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))            # the catalogue: names and signatures only
from derive.catalogue import functions  # noqa: E402

import oracle  # noqa: E402
from firmware import STRICT, sources  # noqa: E402

GENERATED_C = ROOT / "generated" / "c"
CFLAGS = [*STRICT, "-O2"]               # firmware.STRICT: the warnings the README promises
BANDS = ("random", "small", "near_pi", "zero", "pi", "large")
# and the bands of some functions (tests/cases.py); 'all': a check over every band
ALL_BANDS = BANDS + ("non_unit", "gimbal", "lock", "parallel", "tiny", "close", "all")
BOUND = {"double": 1e-14, "float": 2e-6}
DTYPE = {"double": np.float64, "float": np.float32}
WORST = defaultdict(float)               # (function, precision, band) -> worst error
DERIVATIVES = {}                         # (what, theta) -> (value, Jacobian, Hessian) errors
SUMMARY = defaultdict(list)              # section -> lines for the end-of-run report


# RBM_SANITIZE=1 (set by tests/test_sanitizers.py): the library is built with
# AddressSanitizer and UndefinedBehaviorSanitizer, any report fatal.
SANITIZE = ["-fsanitize=address,undefined,float-divide-by-zero", "-fno-sanitize-recover=all",
            "-fno-omit-frame-pointer"]


def build_library(out_dir: Path) -> Path:
    """Compile the generated C (the module sources) into a shared library
    with the strict flags."""
    lib = out_dir / "librbm.so"
    extra = SANITIZE if os.environ.get("RBM_SANITIZE") == "1" else []
    subprocess.run(["gcc", *CFLAGS, *extra, "-fPIC", "-shared", "-o", str(lib),
                    *map(str, sources()), "-lm"], check=True, capture_output=True, text=True)
    return lib


class CFunction:
    """A generated C function, called with numpy arrays, returning numpy arrays."""

    def __init__(self, lib, spec, precision: str):
        self.spec = spec
        self.dtype = DTYPE[precision]
        suffix = "" if precision == "double" else "_f"
        self.fn = getattr(lib, f"rbm_{spec.name}{suffix}")
        scalar = ctypes.c_double if precision == "double" else ctypes.c_float
        ptr = ctypes.POINTER(scalar)
        args = [scalar if a.passing == "value" else ptr for a in spec.inputs]
        args += [ptr for a in spec.outputs if a.passing != "return"]
        self.fn.argtypes = args
        ret = spec.returns
        self.fn.restype = None if ret is None else (ctypes.c_int if ret.ctype == "int" else scalar)
        self.ptr = ptr

    def __call__(self, *inputs):
        ins = [np.ascontiguousarray(x, dtype=self.dtype).ravel() for x in inputs]
        # NaN-filled, so that an entry the function forgets to write shows.
        outs = [np.full(a.size, np.nan, dtype=self.dtype) for a in self.spec.outputs
                if a.passing != "return"]
        args = [x[0] if a.passing == "value" else x.ctypes.data_as(self.ptr)
                for a, x in zip(self.spec.inputs, ins)] + [x.ctypes.data_as(self.ptr) for x in outs]
        r = self.fn(*args)
        results = outs if self.spec.returns is None else outs + [np.array([r], self.dtype)]
        return results[0] if len(results) == 1 else results


def load(lib_path: Path):
    lib = ctypes.CDLL(str(lib_path))
    return {(f.name, p): CFunction(lib, f, p) for f in functions() for p in ("double", "float")}


# ------------------------------------------------------------------ sampling
def _unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def angle(rng, band: str) -> float:
    if band == "random":
        return rng.uniform(0, math.pi)
    if band == "small":
        return 10 ** rng.uniform(-12, -1)
    if band == "near_pi":
        return math.pi - 10 ** rng.uniform(-12, -2)
    if band == "large":
        return rng.uniform(math.pi, 20.0)
    return {"zero": 0.0, "pi": math.pi}[band]


def rotation_vector(rng, band: str) -> np.ndarray:
    """A rotation vector of the band, in double."""
    return angle(rng, band) * _unit(rng)


def rotation(w, dtype) -> np.ndarray:
    """exp(w) from the oracle, rounded to dtype: the matrix a C function receives."""
    return np.array([float(x) for x in oracle.so3_exp(oracle.to_mp(w))], dtype=dtype)


def record(name: str, precision: str, band: str, err: float) -> None:
    key = (name, precision, band)
    WORST[key] = max(WORST[key], err)


def record_derivatives(key, errs) -> None:
    """The worst (value, Jacobian, Hessian) errors of a CasADi check."""
    before = DERIVATIVES.get(key, (0.0, 0.0, 0.0))
    DERIVATIVES[key] = tuple(max(a, b) for a, b in zip(before, errs))


def state() -> str:
    """What this process recorded, as JSON (an xdist worker's, for the controller)."""
    return json.dumps({"worst": [[list(k), v] for k, v in WORST.items()],
                       "derivatives": [[list(k), list(v)] for k, v in DERIVATIVES.items()],
                       "summary": dict(SUMMARY)})


def merge(text: str) -> None:
    """Add another process's state() to this one's."""
    data = json.loads(text)
    for k, v in data["worst"]:
        record(*k, v)
    for k, v in data["derivatives"]:
        record_derivatives(tuple(k), v)
    for section, lines in data["summary"].items():
        SUMMARY[section] += lines


def report() -> list[str]:
    bands = [b for b in ALL_BANDS if any(k[2] == b for k in WORST)]
    lines = ["worst error per entry, against the mpmath oracle (tests/cases.py: the "
             "measure of each function)",
             f"{'function':<26} {'prec':<7}" + "".join(f"{b:>11}" for b in bands)]
    order = [f.name for f in functions()]
    names = sorted({k[0] for k in WORST}, key=lambda n: (order.index(n.split()[0]), n))
    for n in names:
        for p in ("double", "float", "casadi"):
            cells = [WORST.get((n, p, b)) for b in bands]
            if any(c is not None for c in cells):
                lines.append(f"{n:<26} {p:<7}" + "".join(
                    f"{c:>11.2e}" if c is not None else f"{'-':>11}" for c in cells))
    if DERIVATIVES:
        lines += ["", "CasADi derivatives against 60-digit central differences (max abs error)",
                  f"{'what':<24} {'theta':>22} {'value':>10} {'Jacobian':>10} {'Hessian':>10}"]
        for (what, theta), errs in sorted(DERIVATIVES.items()):
            lines.append(f"{what:<24} {theta:>22.12g}" + "".join(f"{e:>11.2e}" for e in errs))
    return lines
