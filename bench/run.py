"""make bench: for every generated C function (double and float) the median
ns per call over 15 runs, the instructions per call counted by callgrind
(loop and call overhead included, about 13), and the operation count after
CSE; Eigen side by side where it has the function; then the time `python -m
derive` takes from clean (verification included) and the time of a no-op
`make`.  Inputs: the fixed samples of tests/cases.py (40 per band), cycled
through 64 slots."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import platform

import jinja2
import numpy as np
import sympy as sp

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
from cases import samples  # noqa: E402
from derive.catalogue import functions  # noqa: E402
from derive.codegen.c import signature  # noqa: E402
from derive.codegen.lower import lower  # noqa: E402
from derive.codegen.printers import float_literal  # noqa: E402
from derive.geometry.series import DOUBLE, FLOAT  # noqa: E402

K = 64
CFLAGS = ["-O2", "-ffp-contract=off"] + (["-march=x86-64-v2"] if platform.machine() == "x86_64"
                                         else [])
PEERS = {name: "eigen" for name in ("so3_exp", "so3_log", "so3_compose", "quat_to_rot",
                                    "rot_to_quat", "quat_mul", "quat_slerp", "euler_zyx_to_rot")}
BANDS = {"so3_exp": ("random", "small", "near_pi"), "so3_log": ("random", "small", "near_pi"),
         "rot_to_quat": ("random", "near_pi")}
EIGEN = Path("/usr/include/eigen3")


def case(spec, precision, band, impl="rbm"):
    suffix = precision.suffix if impl == "rbm" else ""
    fname = f"{impl}_{spec.name}{suffix}"
    cid = f"{fname}_{band}"
    data = list(samples(spec.name, band, precision.name))
    data = (data * (K // len(data) + 1))[:K]
    inputs = [(a.name, precision.ctype, a.size,
               [[float_literal(sp.Rational(float(v)), precision) for v in np.ravel(d[i])]
                for d in data])
              for i, a in enumerate(spec.inputs)]
    outputs = [(a.name, precision.ctype, a.size) for a in spec.outputs if a.passing != "return"]
    args = ", ".join([f"{cid}_{a.name}[k]" + ("[0]" if a.passing == "value" else "")
                      for a in spec.inputs] + [o[0] for o in outputs])
    if spec.returns is not None:
        call, sink = f"const {precision.ctype} ret = {fname}({args})", "ret"
    else:
        call, sink = f"{fname}({args})", f"{outputs[0][0]}[0]"
    return dict(id=cid, impl=impl, name=spec.name, precision=precision.name, band=band,
                inputs=inputs, outputs=outputs, call=call, sink=sink)


def build(cases, work: Path, with_eigen: bool) -> Path:
    specs = {f.name: f for f in functions()}
    peers = sorted({signature(specs[c["name"]], c["impl"] + "_", DOUBLE)
                    for c in cases if c["impl"] != "rbm"})
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(ROOT / "templates"),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    headers = sorted(p.name for p in (ROOT / "generated" / "c").glob("*.h"))
    (work / "bench.c").write_text(env.get_template("bench.c.j2").render(
        headers=headers, peer_prototypes=peers, cases=cases, k=K, reps=15, calls=200000))
    objs = []
    module_sources = [p for p in sorted((ROOT / "generated" / "c").glob("*.c"))
                      if p.name != "rbm.c"]                 # not the amalgamation
    for src in module_sources + [work / "bench.c"]:
        obj = work / (src.stem + ".o")
        subprocess.run(["gcc", "-std=c99", *CFLAGS, "-I", str(ROOT / "generated" / "c"),
                        "-c", str(src), "-o", str(obj)], check=True)
        objs.append(str(obj))
    if with_eigen:
        subprocess.run(["g++", "-std=c++17", *CFLAGS, "-DNDEBUG", "-I", str(EIGEN), "-c",
                        str(ROOT / "bench" / "peers.cpp"), "-o", str(work / "peers.o")], check=True)
        objs.append(str(work / "peers.o"))
    exe = work / "bench"
    subprocess.run(["g++" if with_eigen else "gcc", *objs, "-lm", "-o", str(exe)], check=True)
    return exe


def instructions(exe: Path, work: Path, calls=2000) -> dict[str, float]:
    if not shutil.which("valgrind"):
        return {}
    out = work / "callgrind.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                    str(exe), "count", str(calls)], check=True, capture_output=True)
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out)],
                          check=True, capture_output=True, text=True).stdout
    counts = {}
    for line in text.splitlines():
        m = re.match(r"^\s*([\d,]+)\s.*\brun_(\w+)\b", line)
        if m:
            counts[m.group(2)] = int(m.group(1).replace(",", "")) / calls
    return counts


def textbook_casadi():
    """exp and log as textbooks write them, in CasADi: the baseline for graph size
    and for derivatives at θ = 0."""
    import casadi as ca
    w = ca.SX.sym("w", 3)
    W = ca.skew(w)
    t = ca.norm_2(w)
    exp = ca.if_else(t < 1e-8, ca.SX.eye(3) + W,
                     ca.SX.eye(3) + ca.sin(t) / t * W + (1 - ca.cos(t)) / t**2 * (W @ W))
    R = ca.SX.sym("R", 3, 3)
    c = (ca.trace(R) - 1) / 2
    th = ca.acos(ca.fmin(ca.fmax(c, -1), 1))
    v = ca.vertcat(R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1])
    log = ca.if_else(th < 1e-8, v / 2, th / (2 * ca.sin(th)) * v)
    return {"so3_exp": ca.Function("exp", [w], [exp]), "so3_log": ca.Function("log", [R], [log])}


def casadi_rows():
    """SX size, and the worst Hessian error of exp(u) and of log(exp(u)) (every
    output entry) at u = θ n against the oracle, θ = 0 and 1e-6, for the
    textbook formulas and for rbm_casadi."""
    import casadi as ca
    import oracle
    import rbm_casadi
    axis = np.array([2.0, -3.0, 6.0]) / 7.0
    reference = {"so3_exp": oracle.so3_exp,
                 "so3_log": lambda x: oracle.so3_log(oracle.so3_exp(x))}
    rows = []
    for impl, fns in (("textbook", textbook_casadi()),
                      ("rbm", {n: getattr(rbm_casadi, n) for n in ("so3_exp", "so3_log")})):
        u = ca.SX.sym("u", 3)
        probes = {"so3_exp": ca.vec(fns["so3_exp"](u).T),
                  "so3_log": fns["so3_log"](fns["so3_exp"](u))}
        for name in ("so3_exp", "so3_log"):
            y = probes[name]
            hess = ca.Function("h", [u], [ca.hessian(y[k], u)[0] for k in range(y.shape[0])])
            errors = []
            for theta in (0.0, 1e-6):
                x = theta * axis
                got = [np.array(h) for h in hess(x)]
                want = oracle.hessian(reference[name], oracle.to_mp(x))
                errors.append(max(float(np.max(np.abs(g - np.array(w, dtype=float))))
                                  for g, w in zip(got, want)))
            rows.append((name, impl, fns[name].n_instructions(), errors))
    return rows


def regeneration_seconds() -> tuple[float, float | None]:
    """`python -m derive` into a new folder; `make -q generate` (None if stale)."""
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "derive", "--out", tmp], cwd=ROOT, check=True,
                       capture_output=True, env=dict(os.environ, PYTHONHASHSEED="0"))
        clean = time.perf_counter() - t
    t = time.perf_counter()
    fresh = subprocess.run(["make", "-q", "generate"], cwd=ROOT, capture_output=True).returncode
    return clean, (time.perf_counter() - t) if fresh == 0 else None


def main():
    with_eigen = (EIGEN / "Eigen" / "Geometry").exists() and shutil.which("g++") is not None
    cases = []
    for spec in functions():
        for band in BANDS.get(spec.name, ("random",)):
            for precision in (DOUBLE, FLOAT):
                cases.append(case(spec, precision, band))
            if with_eigen and spec.name in PEERS:
                cases.append(case(spec, DOUBLE, band, PEERS[spec.name]))
    ops = {(f.name, p.name): [n for _, n in lower(f.block(p)).paths()]
           for f in functions() for p in (DOUBLE, FLOAT)}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        exe = build(cases, work, with_eigen)
        ns = dict(line.split() for line in subprocess.run(
            [str(exe)], check=True, capture_output=True, text=True).stdout.splitlines())
        ir = instructions(exe, work)
    print(f"{'function':<14} {'band':<8} {'impl':<6} {'ns/call':>8} {'instr/call':>11}  ops")
    for c in cases:
        impl = c["impl"] if c["impl"] != "rbm" else ("rbm" if c["precision"] == "double" else "rbm_f")
        o = ops.get((c["name"], c["precision"])) if c["impl"] == "rbm" else None
        ops_text = "" if o is None else "/".join(map(str, o))
        i = ir.get(c["id"])
        print(f"{c['name']:<14} {c['band']:<8} {impl:<6} {float(ns[c['id']]):>8.2f} "
              f"{(f'{i:.0f}' if i is not None else '-'):>11}  {ops_text}")
    if not with_eigen:
        print("(Eigen not found at /usr/include/eigen3: apt-get install libeigen3-dev for the peer rows)")
    print("ops: operations after CSE along each branch, in the order of the C code "
          "(see the header comments)")
    print(f"\n{'CasADi':<14} {'impl':<9} {'SX nodes':>9} {'Hessian error, theta = 0':>25} {'1e-6':>9}"
          "  (log: of log(exp(u)); the textbook log has no near-pi branch)")
    for name, impl, nodes, errors in casadi_rows():
        print(f"{name:<14} {impl:<9} {nodes:>9} {errors[0]:>25.2e} {errors[1]:>9.2e}")
    clean, noop = regeneration_seconds()
    noop_text = f"{noop:.2f} s" if noop is not None else "not measured (generated/ is stale)"
    print(f"\npython -m derive from clean (verify + emit): {clean:.1f} s;  no-op make: {noop_text}")


if __name__ == "__main__":
    main()
