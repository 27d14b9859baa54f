"""Regenerate generated/ from the catalogue: verify every identity, render the
C and CasADi files in memory, then replace the changed files at once.

    python -m derive [--out generated] [--prefix rbm_] [--check] [--skip-verify]

--check renders in memory and fails with a unified diff if generated/ is
stale; it writes nothing.
"""
from __future__ import annotations

import argparse
import multiprocessing
import difflib
import os
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import jinja2

from . import catalogue
from .codegen import c, casadi_
from .verify import VerificationError, run_all

ROOT = Path(__file__).resolve().parent.parent
TEMPLATES = ROOT / "templates"

TITLES = {"so3": "SO(3): rotation matrices, exp, log and the group operations"}
CONVENTIONS = (
    "Conventions: active rotations (X = R x); matrices are row-major arrays",
    "(R[3*i + j] = R_ij); inputs are const and come first, outputs last, and",
    "outputs may alias inputs. Each function has a double version and a float",
    "version (suffix _f) that computes in float throughout. Only <math.h>.",
    "Non-finite inputs give non-finite outputs, never a crash or a hang.",
)


def _env() -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES),
                              undefined=jinja2.StrictUndefined, trim_blocks=True,
                              lstrip_blocks=True, keep_trailing_newline=True)


def render(prefix: str = "rbm_", log=print) -> dict[str, str]:
    """{relative path: text} of every generated file."""
    env = _env()
    files = {}
    casadi_views = []
    for module, functions in catalogue.MODULES.items():
        views = []
        for f in functions:
            t = time.perf_counter()
            views.append(c.view(f, prefix))
            casadi_views.append(casadi_.view(f, prefix))
            log(f"  emit {module}: {f.name:<16} {views[-1].variants[0].ops[-1]}"
                f"  ({time.perf_counter() - t:.2f} s)")
        stem = f"{prefix}{module}"
        common = dict(module=module, title=TITLES[module], prefix=prefix, functions=views,
                      conventions=CONVENTIONS, header=f"{stem}.h")
        files[f"c/{stem}.h"] = env.get_template("c_header.h.j2").render(
            file=f"{stem}.h", guard=f"{stem.upper()}_H", **common)
        files[f"c/{stem}.c"] = env.get_template("c_source.c.j2").render(
            file=f"{stem}.c", **common)
    files[f"casadi/{prefix}casadi.py"] = env.get_template("casadi.py.j2").render(
        file=f"{prefix}casadi.py", functions=casadi_views)
    return files


def write(files: dict[str, str], out: Path) -> list[str]:
    """Write the changed files: all into a temporary folder first, then moved
    into place, so that a failure leaves `out` as it was."""
    changed = [p for p, text in files.items()
               if not (out / p).exists() or (out / p).read_text() != text]
    if not changed:
        return []
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out, prefix=".tmp-") as tmp:
        for p in changed:
            (Path(tmp) / p).parent.mkdir(parents=True, exist_ok=True)
            (Path(tmp) / p).write_text(files[p])
        for p in changed:
            (out / p).parent.mkdir(parents=True, exist_ok=True)
            os.replace(Path(tmp) / p, out / p)
    return changed


def stale(files: dict[str, str], out: Path) -> str:
    """A unified diff between `files` and `out` ('' when up to date)."""
    diff = []
    on_disk = {str(p.relative_to(out)) for p in out.rglob("*")
               if p.is_file() and p.suffix in (".h", ".c", ".py")} if out.exists() else set()
    for p in sorted(set(files) | on_disk):
        old = (out / p).read_text().splitlines(True) if p in on_disk else []
        new = files.get(p, "").splitlines(True)
        diff += difflib.unified_diff(old, new, f"{out.name}/{p} (on disk)",
                                     f"{out.name}/{p} (regenerated)")
    return "".join(diff)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m derive", description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "generated")
    ap.add_argument("--prefix", default="rbm_")
    ap.add_argument("--check", action="store_true", help="fail if --out is stale")
    ap.add_argument("--skip-verify", action="store_true", help="emit without verifying")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    if args.check:
        files = render(args.prefix, log=lambda *a: None)
        diff = stale(files, args.out)
        if diff:
            sys.stdout.write(diff)
            print(f"\n{args.out} is stale: run `make` to regenerate.", file=sys.stderr)
            return 1
        print(f"{args.out} is up to date ({time.perf_counter() - start:.1f} s)")
        return 0
    # Verify in two more processes while this one renders.
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("fork")) as pool:
        jobs = [] if args.skip_verify else [
            pool.submit(run_all, None, part, 2) for part in range(2)]
        lines = []
        files = render(args.prefix, log=lines.append)
        try:
            checked = [line for job in jobs for line in job.result()]
        except VerificationError as e:
            print(f"\nverification failed; {args.out} left untouched.\n{e}", file=sys.stderr)
            return 1
    if jobs:
        print("\n".join(checked) + f"\n  {len(checked)} identities verified")
    print("\n".join(lines))
    changed = write(files, args.out)
    print(f"{len(changed)} of {len(files)} files changed in {args.out} "
          f"({time.perf_counter() - start:.1f} s)")
    return 0
