"""C test programs rendered from the catalogue, so that a function added to it
is run on the host and under QEMU, and fuzzed, with nothing written for it:

- templates/vectors.c.j2: every function, double and float, on the fixed
  inputs of tests/cases.py; prints the bits of every output entry;
- templates/fuzz.c.j2: a libFuzzer target per module that checks the
  bad-input contract of the header (Function.finite_bound, Function.reads).
"""
from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import jinja2
import numpy as np

from harness import ROOT, functions
from cases import CASES, samples

from derive import catalogue  # noqa: E402  (harness puts the checkout on sys.path)
from derive.codegen import fuzz  # noqa: E402
from derive.geometry.series import PRECISIONS  # noqa: E402

PER_BAND = 3                                  # vectors per band and function


def _env() -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.FileSystemLoader(ROOT / "templates"),
                              undefined=jinja2.StrictUndefined, trim_blocks=True,
                              lstrip_blocks=True, keep_trailing_newline=True)


@dataclass
class Param:
    name: str
    size: int
    ctype: str = ""                   # double, float, or int (a returned status)
    rows: list | None = None          # vectors: C literals, one list per sample
    read: list | None = None          # fuzz: 1 where the function reads the entry


def outputs(f, precision) -> list[Param]:
    return [Param(a.name, a.size, "int" if a.ctype == "int" else precision.ctype)
            for a in f.outputs]


def literal(x: float, ctype: str) -> str:
    """x (finite) exactly, as a C hexadecimal literal."""
    return float(x).hex() + ("f" if ctype == "float" else "")


def inputs_of(name: str, precision: str) -> list[list[np.ndarray]]:
    """The fixed vectors: the first PER_BAND samples of each band."""
    return [s for band in CASES[name].bands for s in list(samples(name, band, precision))[:PER_BAND]]


def vectors_source(prefix: str = "rbm_", headers=None, module=None) -> str:
    """The test-vector program of every function (or of those of `module`),
    including the module headers (or `headers`)."""
    variants = []
    for f in functions():
        if module is not None and f.module != module:
            continue
        for p in PRECISIONS:
            data = inputs_of(f.name, p.name)
            ins = [Param(a.name, a.size, rows=[[literal(v, p.ctype) for v in np.ravel(d[i])]
                                               for d in data])
                   for i, a in enumerate(f.inputs)]
            variants.append(dict(id=f.name + p.suffix, name=prefix + f.name + p.suffix,
                                 ctype=p.ctype, count=len(data), inputs=ins,
                                 outputs=outputs(f, p),
                                 call=fuzz.call(f, prefix, p, f.name + p.suffix + "_{}[i]")))
    headers = headers or [f"{prefix}{m}.h" for m in catalogue.MODULES]
    statuses = any(o.ctype == "int" for v in variants for o in v["outputs"])
    return _env().get_template("vectors.c.j2").render(headers=headers, variants=variants,
                                                      statuses=statuses, libm=LIBM)


LIBM = ("sinf", "cosf", "atanf", "sqrtf", "sin", "cos", "atan", "sqrt")   # for scale


def parse_vectors(stdout: str) -> dict[tuple[str, int], list[int]]:
    """(C function, sample) -> the output bits."""
    out = {}
    for line in stdout.splitlines():
        if not line.startswith("#"):
            name, i, *words = line.split()
            out[(name, int(i))] = [int(w, 16) for w in words]
    return out


def parse_stack(stdout: str) -> dict[str, int]:
    """function -> the most bytes of stack a call used (Arm only)."""
    return {line.split()[1]: int(line.split()[2]) for line in stdout.splitlines()
            if line.startswith("#stack ")}


def from_bits(bits: int, ctype: str) -> float:
    if ctype == "double":
        return struct.unpack("<d", struct.pack("<Q", bits))[0]
    if ctype == "int":
        return float(struct.unpack("<i", struct.pack("<I", bits))[0])
    return struct.unpack("<f", struct.pack("<I", bits))[0]


def entry_types(f, precision) -> list[str]:
    """The C type of each printed output entry, in order."""
    return [o.ctype for o in outputs(f, precision) for _ in range(o.size)]


def fuzz_source(module: str, prefix: str = "rbm_", claims=None, read_all=()) -> str:
    """The fuzz target of `module` (derive/codegen/fuzz.py)."""
    return fuzz.source(_env(), catalogue.MODULES[module].FUNCTIONS, f"{prefix}{module}.h", prefix,
                       claims, read_all)


def seed_corpus(module: str, folder: Path) -> int:
    """Every vector of the module as a fuzz input (raw bits), to start from."""
    folder.mkdir(parents=True, exist_ok=True)
    count = 0
    index = 0
    for f in catalogue.MODULES[module].FUNCTIONS:
        for p in PRECISIONS:
            fmt = "<d" if p.ctype == "double" else "<f"
            for sample in inputs_of(f.name, p.name):
                data = bytes([index])
                for x in np.concatenate([np.ravel(v) for v in sample]):
                    raw = struct.pack(fmt, float(x))
                    data += b"\x00" + raw[::-1]          # kind 0: bits, most significant first
                (folder / f"{f.name}{p.suffix}-{count}").write_bytes(data)
                count += 1
            index += 1
    return count
