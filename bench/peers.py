"""The peers of `make bench`: Eigen, Sophus, Pinocchio, SymForce and wrenfold,
each wrapped (bench/peers/NAME.cpp) behind the same row-major C functions as
the generated C, NAME_so3_exp and so on, so that what a peer pays to convert
to and from its own storage is measured too, as it is for a user.

Every peer is optional.  One whose headers or Python package are missing, or
whose wrapper does not compile, is skipped with the reason; one whose results
are wrong is not reported.  The SymForce and wrenfold sources are generated
into build/peers/ (about 2 s; again when the package or the generator script
changes), and the compiled wrappers are kept there too.

`python bench/peers.py` checks every wrapper, the SE(3) ones included, on
inputs of its own, and counts their instructions per call, without the
generated C."""
from __future__ import annotations

import hashlib
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BUILD = ROOT / "build" / "peers"
EIGEN = Path("/usr/include/eigen3")
CFLAGS = ["-O2", "-ffp-contract=off"] + (["-march=x86-64-v2"] if platform.machine() == "x86_64"
                                         else [])
CXXFLAGS = ["-std=c++17", *CFLAGS, "-DNDEBUG"]
PIP = (os.path.relpath(sys.executable, ROOT) if Path(sys.executable).is_relative_to(ROOT)
       else sys.executable) + " -m pip"
TOL = 1e-6          # a wrapper whose error is above this is wrong, not inaccurate

# The inputs and outputs of each op, as in the generated C: (name, size);
# size 0 is a double passed by value.
OPS = {
    "so3_exp": ((("w", 3),), (("R", 9),)),
    "so3_log": ((("R", 9),), (("w", 3),)),
    "so3_compose": ((("A", 9), ("B", 9)), (("C", 9),)),
    "quat_to_rot": ((("q", 4),), (("R", 9),)),
    "rot_to_quat": ((("R", 9),), (("q", 4),)),
    "quat_mul": ((("p", 4), ("q", 4)), (("pq", 4),)),
    "quat_slerp": ((("p", 4), ("q", 4), ("s", 0)), (("r", 4),)),
    "euler_zyx_to_rot": ((("a", 3),), (("R", 9),)),
    "se3_exp": ((("xi", 6),), (("T", 16),)),
    "se3_log": ((("T", 16),), (("xi", 6),)),
    "se3_compose": ((("A", 16), ("B", 16)), (("C", 16),)),
    "se3_inverse": ((("T", 16),), (("Ti", 16),)),
    "rot_nearest": ((("M", 9),), (("R", 9), ("dist", 1))),
}
# ops whose C returns a status (int), as the generated function
RETURNS_STATUS = ("rot_nearest",)
SE3 = ("se3_exp", "se3_log", "se3_compose", "se3_inverse")
LIE = ("so3_exp", "so3_log") + SE3


class Missing(Exception):
    """Why a peer is skipped."""


@dataclass
class Peer:
    name: str                    # the prefix of its C functions and bench/peers/NAME.cpp
    ops: tuple
    version: str = ""
    obj: Path | None = None      # the compiled wrapper, None if skipped
    reason: str = ""             # why it was skipped


def prototype(impl: str, op: str) -> str:
    ins, outs = OPS[op]
    args = ([f"double {n}" if size == 0 else f"const double {n}[{size}]" for n, size in ins]
            + [f"double {n}[{size}]" for n, size in outs])
    return f"{'int' if op in RETURNS_STATUS else 'void'} {impl}_{op}({', '.join(args)})"


def op_spec(op: str):
    """The op in the shape of a catalogue function, for bench/run.py's case()."""
    ins, outs = OPS[op]
    arg = lambda n, size: SimpleNamespace(name=n, size=max(size, 1),  # noqa: E731
                                          passing="value" if size == 0 else "array")
    return SimpleNamespace(name=op, inputs=[arg(*a) for a in ins],
                           outputs=[arg(*a) for a in outs], returns=None)


# ------------------------------------------------------------------ finding and building
def _digest(*parts) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else str(p).encode())
    return h.hexdigest()[:16]


def _package(dist: str) -> metadata.Distribution:
    try:
        return metadata.distribution(dist)
    except metadata.PackageNotFoundError:
        raise Missing(f"Python package {dist} not installed "
                      f"({PIP} install -e '.[bench]')") from None


def _eigen() -> Path:
    if not (EIGEN / "Eigen" / "Geometry").exists():
        raise Missing(f"Eigen not found at {EIGEN} (apt-get install libeigen3-dev)")
    return EIGEN


def _generate(name: str, version: str) -> Path:
    """Runs bench/peers/gen_NAME.py into build/peers/NAME unless done for this
    version of the package and of the script."""
    script = HERE / "peers" / f"gen_{name}.py"
    out, key = BUILD / name, _digest(version, script.read_bytes())
    stamp = out / "stamp"
    if stamp.exists() and stamp.read_text() == key:
        return out
    shutil.rmtree(out, ignore_errors=True)
    run = subprocess.run([sys.executable, str(script), str(out)], capture_output=True, text=True)
    if run.returncode != 0:
        lines = (run.stderr or run.stdout).strip().splitlines() or ["(no output)"]
        raise Missing(f"gen_{name}.py failed: {lines[-1]}")
    stamp.write_text(key)
    return out


def _setup(name: str) -> tuple[str, list[Path], list[str]]:
    """(version, include folders, defines) of a peer, or Missing."""
    if name == "eigen":
        macros = (_eigen() / "Eigen" / "src" / "Core" / "util" / "Macros.h").read_text()
        v = ".".join(macros.split(f"#define EIGEN_{k}_VERSION ")[1].split()[0]
                     for k in ("WORLD", "MAJOR", "MINOR"))
        return f"Eigen {v}", [EIGEN], []
    if name == "sophus":
        d = _package("sophuspy")
        inc = Path(d.locate_file("sophuspy/include/original"))
        if not (inc / "se3.hpp").exists():
            raise Missing(f"no Sophus headers in sophuspy {d.version} ({inc})")
        first = (inc / "common.hpp").read_text().split("\n", 1)[0]   # "// Sophus version: ..."
        commit = re.search(r"(\w{7}) committed on (.*)", first)
        sophus = f"Sophus {commit[1]} of {commit[2]}" if commit else "Sophus"
        return (f"{sophus} (sophuspy {d.version}), runtime checks off: -DSOPHUS_DISABLE_ENSURES",
                [_eigen(), inc], ["-DSOPHUS_DISABLE_ENSURES"])
    if name == "pinocchio":
        d = _package("pin")
        inc = Path(d.locate_file("cmeel.prefix/include"))
        if not (inc / "pinocchio" / "spatial.hpp").exists():
            raise Missing(f"no pinocchio/spatial.hpp in pin {d.version} ({inc})")
        return f"Pinocchio {d.version}", [_eigen(), inc], []
    if name == "symforce":
        d = _package("symforce")
        return f"SymForce {d.version}", [_eigen(), _generate(name, d.version)], []
    if name == "wrenfold":
        d = _package("wrenfold")
        span = [f for f in d.files or () if str(f).endswith("wrenfold/span.h")]
        if not span:
            raise Missing(f"no wrenfold/span.h in wrenfold {d.version}")
        inc = Path(d.locate_file(span[0])).resolve().parent.parent
        return f"wrenfold {d.version}", [inc, _generate(name, d.version)], []
    raise ValueError(name)


def _compile(name: str, includes: list[Path], defines: list[str], version: str) -> Path:
    src = HERE / "peers" / f"{name}.cpp"
    flags = [*CXXFLAGS, *defines, *(f"-I{i}" for i in includes)]
    generated = sorted(p for i in includes if str(i).startswith(str(BUILD)) for p in i.iterdir())
    key = _digest(flags, version, src.read_bytes(), *(p.read_bytes() for p in generated))
    obj = BUILD / "obj" / f"{name}-{key}.o"
    if obj.exists():
        return obj
    obj.parent.mkdir(parents=True, exist_ok=True)
    for old in obj.parent.glob(f"{name}-*.o"):
        old.unlink()
    run = subprocess.run(["g++", *flags, "-c", str(src), "-o", str(obj) + ".tmp"],
                         capture_output=True, text=True)
    if run.returncode != 0:
        errors = [line for line in run.stderr.splitlines() if "error" in line] or ["?"]
        raise Missing(f"{src.name} does not compile: {errors[0]}")
    Path(str(obj) + ".tmp").rename(obj)
    return obj


PEERS = {
    "eigen": ("so3_exp", "so3_log", "so3_compose", "quat_to_rot", "rot_to_quat", "quat_mul",
              "quat_slerp", "euler_zyx_to_rot", "se3_compose", "se3_inverse", "rot_nearest"),
    "sophus": LIE + ("rot_nearest",),
    "pinocchio": LIE + ("rot_nearest",),
    "symforce": LIE,
    "wrenfold": LIE,
}


def find() -> list[Peer]:
    """Every peer, built where it can be, with the reason where not."""
    peers = []
    for name, ops in PEERS.items():
        peer = Peer(name, ops)
        try:
            if shutil.which("g++") is None:
                raise Missing("no g++")
            peer.version, includes, defines = _setup(name)
            peer.obj = _compile(name, includes, defines, peer.version)
        except Missing as e:
            peer.reason = str(e)
        peers.append(peer)
    return peers


# ------------------------------------------------------------------ checking
def _call(peer: Peer, requests: list[tuple[str, list]]) -> list[np.ndarray] | str:
    """The outputs of peer's functions for each (op, inputs), through a small
    driver that reads the inputs on stdin; or why it failed."""
    ops = sorted({op for op, _ in requests})
    lines = ["#include <stdio.h>", "#include <string.h>"]
    lines += [prototype(peer.name, op) + ";" for op in ops]
    lines += ["int main(void)", "{", "    char op[64];", "    double x[64], y[64];", "    int n;",
              '    while (scanf("%63s %d", op, &n) == 2) {',
              "        int m = 0;",
              '        for (int i = 0; i < n; i++) scanf("%lf", &x[i]);']
    for op in ops:
        ins, outs = OPS[op]
        args, at = [], 0
        for _, size in ins:
            args.append(f"x[{at}]" if size == 0 else f"x + {at}")
            at += max(size, 1)
        at = 0
        for _, size in outs:
            args.append(f"y + {at}")
            at += size
        lines.append(f'        if (!strcmp(op, "{op}")) {{ {peer.name}_{op}({", ".join(args)}); '
                     f"m = {at}; }}")
    lines += ['        for (int i = 0; i < m; i++) printf("%.17g ", y[i]);',
              '        printf("\\n");',
              "    }", "    return 0;", "}"]
    text = "".join(f"{op} {sum(np.size(x) for x in xs)} "
                   + " ".join(repr(float(v)) for x in xs for v in np.ravel(x)) + "\n"
                   for op, xs in requests)
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "check.c").write_text("\n".join(lines) + "\n")
        exe = Path(tmp) / "check"
        subprocess.run(["gcc", "-std=c99", "-O0", "-c", str(Path(tmp) / "check.c"), "-o",
                        str(exe) + ".o"], check=True)
        subprocess.run(["g++", str(exe) + ".o", str(peer.obj), "-lm", "-o", str(exe)], check=True)
        run = subprocess.run([str(exe)], input=text, capture_output=True, text=True)
    if run.returncode != 0:
        return f"the check driver failed (exit code {run.returncode})"
    return [np.array([float(v) for v in line.split()]) for line in run.stdout.splitlines()]


def _hat(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _twist(xi):
    X = np.zeros((4, 4))
    X[:3, :3], X[:3, 3] = _hat(xi[3:]), xi[:3]
    return X


def _rot(w):
    return Rotation.from_rotvec(w).as_matrix()


def _quat(q):                    # (w, x, y, z) -> scipy's (x, y, z, w)
    return Rotation.from_quat([q[1], q[2], q[3], q[0]])


def _wxyz(r):
    x, y, z, w = r.as_quat()
    return np.array([w, x, y, z])


def _qmul(p, q):
    return np.array([p[0] * q[0] - p[1:] @ q[1:],
                     *(p[0] * q[1:] + q[0] * p[1:] + np.cross(p[1:], q[1:]))])


def _slerp(p, q, s):
    th = np.arccos(np.clip(p @ q / np.linalg.norm(p) / np.linalg.norm(q), -1, 1))
    if th < 1e-9:
        return p
    return (np.sin((1 - s) * th) * p + np.sin(s * th) * q) / np.sin(th)


def _dev(a, b):
    return float(np.max(np.abs(np.ravel(a) - np.ravel(b))))


def _beyond_pi(w):
    return max(0.0, float(np.linalg.norm(w)) - np.pi * (1 + 1e-12))


# The error of one result against numpy and scipy.  Logarithms are measured
# through the exponential (well conditioned near pi, where the log is not),
# and must be the one of angle at most pi.
ERRORS = {
    "so3_exp": lambda x, y: _dev(y, _rot(x[0])),
    "so3_log": lambda x, y: max(_dev(_rot(y), x[0]), _beyond_pi(y)),
    "so3_compose": lambda x, y: _dev(y, x[0].reshape(3, 3) @ x[1].reshape(3, 3)),
    "quat_to_rot": lambda x, y: _dev(y, _quat(x[0]).as_matrix()),
    "rot_to_quat": lambda x, y: min(_dev(y, s * _wxyz(Rotation.from_matrix(x[0].reshape(3, 3))))
                                    for s in (1, -1)) + max(0.0, -y[0]),
    "quat_mul": lambda x, y: _dev(y, _qmul(x[0], x[1])) / max(1, np.max(np.abs(_qmul(x[0], x[1])))),
    "quat_slerp": lambda x, y: min(_dev(y, _slerp(x[0], s * x[1], x[2].item())) for s in (1, -1)),
    "euler_zyx_to_rot": lambda x, y: _dev(y, Rotation.from_euler("ZYX", x[0]).as_matrix()),
    "se3_exp": lambda x, y: _dev(y, expm(_twist(x[0]))),
    "se3_log": lambda x, y: max(_dev(expm(_twist(y)), x[0]), _beyond_pi(y[3:])),
    "se3_compose": lambda x, y: _dev(y, x[0].reshape(4, 4) @ x[1].reshape(4, 4)),
    "se3_inverse": lambda x, y: _dev(y, np.linalg.inv(x[0].reshape(4, 4))),
    "rot_nearest": lambda x, y: _dev(y, _nearest(x[0])),
}


def _nearest(M):
    """The nearest rotation by numpy's SVD, and its distance: (R, dist) flat."""
    U, _, Vt = np.linalg.svd(M.reshape(3, 3))
    R = U @ np.diag([1, 1, np.linalg.det(U @ Vt)]) @ Vt
    return np.concatenate([R.ravel(), [np.linalg.norm(M.reshape(3, 3) - R)]])


def _rotvec(rng, band):
    n = rng.normal(size=3)
    n /= np.linalg.norm(n)
    theta = {"random": rng.uniform(0, np.pi), "small": 10 ** rng.uniform(-12, -1),
             "near_pi": np.pi - 10 ** rng.uniform(-12, -2), "zero": 0.0}[band]
    return theta * n


def _pose(rng, band="random"):
    return expm(_twist(np.concatenate([rng.uniform(-2, 2, 3), _rotvec(rng, band)]))).ravel()


def inputs(op: str, count=16) -> dict[str, list[tuple]]:
    """Inputs of op by band, of the peers' own making (bench/run.py adds the
    benchmark's samples)."""
    rng = np.random.default_rng(sorted(OPS).index(op))
    lie = ("so3_exp", "so3_log", "se3_exp", "se3_log")
    bands = ("random", "small", "near_pi", "zero") if op in lie else ("random",)
    make = {
        "so3_exp": lambda b: (_rotvec(rng, b),),
        "so3_log": lambda b: (_rot(_rotvec(rng, b)).ravel(),),
        "so3_compose": lambda b: (_rot(_rotvec(rng, b)).ravel(), _rot(_rotvec(rng, b)).ravel()),
        "quat_to_rot": lambda b: (_wxyz(Rotation.from_rotvec(_rotvec(rng, b))),),
        "rot_to_quat": lambda b: (_rot(_rotvec(rng, b)).ravel(),),
        "quat_mul": lambda b: tuple(_wxyz(Rotation.from_rotvec(_rotvec(rng, b))) for _ in "pq"),
        "quat_slerp": lambda b: (*(_wxyz(Rotation.from_rotvec(_rotvec(rng, b))) for _ in "pq"),
                                 np.array([rng.uniform()])),
        "euler_zyx_to_rot": lambda b: (rng.uniform(-np.pi, np.pi, 3),),
        "se3_exp": lambda b: (np.concatenate([rng.uniform(-2, 2, 3), _rotvec(rng, b)]),),
        "se3_log": lambda b: (_pose(rng, b),),
        "se3_compose": lambda b: (_pose(rng), _pose(rng)),
        "se3_inverse": lambda b: (_pose(rng),),
        "rot_nearest": lambda b: ((_rot(_rotvec(rng, b)) + rng.normal(size=(3, 3))
                                   * 10 ** rng.uniform(-12, -2)).ravel(),),
    }[op]
    return {b: [make(b) for _ in range(1 if b == "zero" else count)] for b in bands}


def check(peers: list[Peer], ops, extra=None) -> dict[tuple[str, str], float]:
    """Runs each built peer's functions for the given ops on inputs() and on
    extra[op] (a list of input tuples) and returns the largest error of each
    (peer, op) that is right; prints why each wrong one is not reported."""
    extra = extra or {}
    right = {}
    for peer in peers:
        mine = [op for op in ops if op in peer.ops]
        if peer.obj is None or not mine:
            continue
        requests = [(op, list(x)) for op in mine
                    for x in [x for xs in inputs(op).values() for x in xs] + extra.get(op, [])]
        got = _call(peer, requests)
        for op in mine:
            if isinstance(got, str):
                print(f"{peer.name} {op}: not reported, {got}")
                continue
            errors = [ERRORS[op]([np.asarray(v, dtype=float) for v in x], y)
                      for (o, x), y in zip(requests, got) if o == op]
            worst = max(errors, key=lambda e: (np.isnan(e), e))
            if np.isnan(worst) or worst > TOL:
                print(f"{peer.name} {op}: WRONG, not reported (error {worst:.2g} against "
                      f"numpy/scipy, above {TOL:g})")
            else:
                right[peer.name, op] = worst
    return right


def main():
    """Check every wrapper and count its instructions per call (callgrind)."""
    import run                                           # bench/run.py: the harness
    from derive.geometry.series import DOUBLE

    peers = find()
    for p in peers:
        print(f"{p.name:<10} {p.version if p.obj else 'skipped: ' + p.reason}")
    right = check(peers, list(OPS))
    cases = [run.case(op_spec(op), DOUBLE, band, p.name, data=data)
             for op in OPS for band, data in inputs(op, 64).items() if band != "zero"
             for p in peers if (p.name, op) in right]
    with tempfile.TemporaryDirectory() as tmp:
        exe = run.build(cases, Path(tmp), [p.obj for p in peers if p.obj])
        ns = dict(line.split() for line in subprocess.run(
            [str(exe)], check=True, capture_output=True, text=True).stdout.splitlines())
        ir = run.instructions(exe, Path(tmp))
    print(f"\n{'op':<17} {'band':<8} {'peer':<10} {'ns/call':>8} {'instr/call':>11}  max error")
    for c in cases:
        i = ir.get(c["id"])
        print(f"{c['name']:<17} {c['band']:<8} {c['impl']:<10} {float(ns[c['id']]):>8.2f} "
              f"{(f'{i:.0f}' if i is not None else '-'):>11}  {right[c['impl'], c['name']]:.1e}")


if __name__ == "__main__":
    main()
