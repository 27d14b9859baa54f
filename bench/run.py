"""make bench: for every generated C function (double and float) the median
ns per call over 15 runs, the instructions per call counted by callgrind
(loop and call overhead included, about 13), and the operation count after
CSE; beside them, in double, every peer of bench/peers.py that has the
function and is installed (Eigen, Sophus, Pinocchio, SymForce, wrenfold),
once its results have been checked, and the ratio of rbm to the best peer;
then the time `python -m derive` takes from clean (verification included)
and the time of a no-op `make`.  Inputs: the fixed samples of tests/cases.py
(24 per band), cycled through 64 slots."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import jinja2
import numpy as np
import sympy as sp

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
import peers  # noqa: E402
from cases import CASES, samples  # noqa: E402
from derive.catalogue import functions  # noqa: E402
from derive.codegen.lower import lower  # noqa: E402
from derive.codegen.printers import float_literal  # noqa: E402
from derive.geometry.series import DOUBLE, FLOAT  # noqa: E402

K = 64
CFLAGS = peers.CFLAGS
# The route a user would take without se3_to_screw: the twist, then its screw.
ROUTE = {"se3_to_screw": (
    "int route_se3_to_screw(const double T[16], double s[3], double c[3], double *phi, "
    "double *t)",
    "{\n    double xi[6];\n    rbm_se3_log(T, xi);\n"
    "    return rbm_twist_to_screw(xi, s, c, phi, t);\n}\n"),
    # the dual quaternion operations by way of SE(3): to matrices, the SE(3)
    # operation, and back
    "dq_mul": (
        "void route_dq_mul(const double A[8], const double B[8], double AB[8])",
        "{\n    double TA[16], TB[16], T[16];\n    rbm_dq_to_se3(A, TA);\n"
        "    rbm_dq_to_se3(B, TB);\n    rbm_se3_compose(TA, TB, T);\n    rbm_se3_to_dq(T, AB);\n}\n"),
    "dq_sclerp": (
        "void route_dq_sclerp(const double A[8], const double B[8], double s, double Q[8])",
        "{\n    double TA[16], TB[16], T[16];\n    rbm_dq_to_se3(A, TA);\n"
        "    rbm_dq_to_se3(B, TB);\n    rbm_se3_interp(TA, TB, s, T);\n    rbm_se3_to_dq(T, Q);\n}\n"),
    "dq_act": (
        "void route_dq_act(const double Q[8], const double p[3], double v[3])",
        "{\n    double T[16];\n    rbm_dq_to_se3(Q, T);\n    rbm_se3_act(T, p, v);\n}\n")}
BANDS = {name: ("random", "small", "near_pi") for name in ("so3_exp", "so3_log", "se3_exp",
                                                           "se3_log")}
BANDS["rot_to_quat"] = ("random", "near_pi")
BANDS["se3_to_screw"] = ("random", "small", "near_pi")


def case(spec, precision, band, impl="rbm", data=None):
    """One benchmark case: spec's function (rbm's, or a peer's), on data or on
    the samples of tests/cases.py for the band."""
    suffix = precision.suffix if impl == "rbm" else ""
    fname = f"{impl}_{spec.name}{suffix}"
    cid = f"{fname}_{band}"
    if data is None:
        data = list(samples(spec.name, band, precision.name))
    data = (data * (K // len(data) + 1))[:K]
    inputs = [(a.name, precision.ctype, a.size,
               [[float_literal(sp.Rational(float(v)), precision) for v in np.ravel(d[i])]
                for d in data])
              for i, a in enumerate(spec.inputs)]
    outputs = [(a.name, precision.ctype, a.size) for a in spec.outputs if a.passing != "return"]
    args = ", ".join([f"{cid}_{a.name}[_k]" + ("[0]" if a.passing == "value" else "")
                      for a in spec.inputs] + [o[0] for o in outputs])
    if spec.returns is not None:
        call, sink = f"const {precision.ctype} ret = {fname}({args})", "ret"
    else:
        call, sink = f"{fname}({args})", f"{outputs[0][0]}[0]"
    return dict(id=cid, impl=impl, name=spec.name, precision=precision.name, band=band,
                inputs=inputs, outputs=outputs, call=call, sink=sink)


def build(cases, work: Path, peer_objects) -> Path:
    """The harness of templates/bench.c.j2 for the cases, linked with the
    generated C (if a case needs it) and the peers' objects."""
    prototypes = sorted({ROUTE[c["name"]][0] if c["impl"] == "route" else
                         peers.prototype(c["impl"], c["name"])
                         for c in cases if c["impl"] != "rbm"})
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(ROOT / "templates"),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    headers = sorted(p.name for p in (ROOT / "generated" / "c").glob("*.h"))
    (work / "bench.c").write_text(env.get_template("bench.c.j2").render(
        headers=headers, peer_prototypes=prototypes, cases=cases, k=K, reps=15, calls=200000))
    objs = []
    module_sources = [p for p in sorted((ROOT / "generated" / "c").glob("*.c"))
                      if p.name != "rbm.c"]                 # not the amalgamation
    if not any(c["impl"] == "rbm" for c in cases):
        module_sources = []
    for src in module_sources + [work / "bench.c"]:
        obj = work / (src.stem + ".o")
        subprocess.run(["gcc", "-std=c99", *CFLAGS, "-I", str(ROOT / "generated" / "c"),
                        "-c", str(src), "-o", str(obj)], check=True)
        objs.append(str(obj))
    objs += [str(o) for o in peer_objects]
    routes = [ROUTE[name] for name in sorted({c["name"] for c in cases if c["impl"] == "route"})]
    if routes:
        (work / "route.c").write_text('#include "rbm.h"\n\n' + "\n".join(
            f"{head};\n{head}\n{body}" for head, body in routes))
        subprocess.run(["gcc", "-std=c99", *CFLAGS, "-I", str(ROOT / "generated" / "c"), "-c",
                        str(work / "route.c"), "-o", str(work / "route.o")], check=True)
        objs.append(str(work / "route.o"))
    exe = work / "bench"
    subprocess.run(["g++" if peer_objects else "gcc", *objs, "-lm", "-o", str(exe)], check=True)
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


def ratios(cases, ns, ir):
    """rbm (double) against the best peer of each function and band, by
    instructions and by ns."""
    rows = {}
    for c in cases:
        if c["precision"] == "double":
            rows.setdefault((c["name"], c["band"]), {})[c["impl"]] = c["id"]
    rows = {k: v for k, v in rows.items() if len(v) > 1}
    if not rows:
        return
    print(f"\n{'rbm / best peer':<26} {'instructions per call':<32} ns per call")
    print(f"{'function':<17} {'band':<8} {'rbm':>5}  {'best peer':<18} {'ratio':>5}"
          f"   {'rbm':>5}  {'best peer':<18} {'ratio':>5}")
    for (name, band), ids in rows.items():
        line = f"{name:<17} {band:<8}"
        for measure, fmt in ((ir, ".0f"), (ns, ".1f")):
            if not all(i in measure for i in ids.values()):
                line += f" {'-':>5}  {'':<18} {'':>5}  "
                continue
            best = min((p for p in ids if p != "rbm"), key=lambda p: measure[ids[p]])
            rbm, peer = measure[ids["rbm"]], measure[ids[best]]
            line += f" {rbm:>5{fmt}}  {best + ' ' + format(peer, fmt):<18} {rbm / peer:>5.2f}  "
        print(line.rstrip())


def main():
    specs = [f for f in functions() if f.name in CASES]
    unsampled = [f.name for f in functions() if f.name not in CASES]
    found = peers.find()
    for p in found:
        print(f"peer {p.name:<10} {p.version if p.obj else 'skipped: ' + p.reason}")
    bands = {f.name: [b for b in BANDS.get(f.name, ("random",)) if b in CASES[f.name].bands]
             for f in specs}
    wanted = [f.name for f in specs if any(f.name in p.ops for p in found)]
    extra = {name: [tuple(x) for b in bands[name] for x in samples(name, b, "double")]
             for name in wanted}
    right = peers.check(found, wanted, extra)   # the peers' results, checked once
    for name in wanted:
        errors = [f"{p} {e:.1e}" for (p, op), e in right.items() if op == name]
        if errors:
            print(f"{name} checked against numpy/scipy, largest error: {', '.join(errors)}")
    cases = []
    for spec in specs:
        for band in bands[spec.name]:
            for precision in (DOUBLE, FLOAT):
                cases.append(case(spec, precision, band))
            cases += [case(spec, DOUBLE, band, p.name)
                      for p in found if (p.name, spec.name) in right]
            if spec.name in ROUTE:
                cases.append(case(spec, DOUBLE, band, "route"))
    used = {c["impl"] for c in cases}
    ops = {(f.name, p.name): [n for _, n in lower(f.block(p)).paths()]
           for f in specs for p in (DOUBLE, FLOAT)}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        exe = build(cases, work, [p.obj for p in found if p.name in used])
        ns = dict(line.split() for line in subprocess.run(
            [str(exe)], check=True, capture_output=True, text=True).stdout.splitlines())
        ns = {k: float(v) for k, v in ns.items()}
        ir = instructions(exe, work)
    print(f"\n{'function':<17} {'band':<8} {'impl':<9} {'ns/call':>8} {'instr/call':>11}  ops")
    for c in cases:
        impl = c["impl"] if c["impl"] != "rbm" else ("rbm" if c["precision"] == "double" else "rbm_f")
        o = ops.get((c["name"], c["precision"])) if c["impl"] == "rbm" else None
        ops_text = "" if o is None else "/".join(map(str, o))
        i = ir.get(c["id"])
        print(f"{c['name']:<17} {c['band']:<8} {impl:<9} {ns[c['id']]:>8.2f} "
              f"{(f'{i:.0f}' if i is not None else '-'):>11}  {ops_text}")
    print("ops: operations after CSE along each branch, in the order of the C code "
          "(see the header comments)")
    print("peers: in double, behind the same C interface, conversions to and from their own "
          "storage included (bench/peers/)" if right else
          f"(no peers: apt-get install libeigen3-dev; {peers.PIP} install -e '.[bench]')")
    if unsampled:
        print(f"(not measured, no samples in tests/cases.py yet: {', '.join(unsampled)})")
    ratios(cases, ns, ir)
    print(f"\n{'CasADi':<14} {'impl':<9} {'SX nodes':>9} {'Hessian error, theta = 0':>25} {'1e-6':>9}"
          "  (log: of log(exp(u)); the textbook log has no near-pi branch)")
    for name, impl, nodes, errors in casadi_rows():
        print(f"{name:<14} {impl:<9} {nodes:>9} {errors[0]:>25.2e} {errors[1]:>9.2e}")
    clean, noop = regeneration_seconds()
    noop_text = f"{noop:.2f} s" if noop is not None else "not measured (generated/ is stale)"
    print(f"\npython -m derive from clean (verify + emit): {clean:.1f} s;  no-op make: {noop_text}")


if __name__ == "__main__":
    main()
