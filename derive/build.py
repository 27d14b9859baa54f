"""Regenerate generated/ from the catalogue: verify every identity, render the
C and CasADi files in memory, then replace the changed files at once.

    python -m derive [--out generated] [--prefix rbm_] [--check] [--skip-verify]

With the default --out and --prefix it also regenerates the sections of
README.md and docs/ that it writes (SECTIONS: the counts, the function table,
the bad-input contract, the accuracy table).  --check renders in memory and
fails with a unified diff if generated/ or those sections are stale; it
writes nothing.
"""
from __future__ import annotations

import argparse
import difflib
import hashlib
import json
import multiprocessing
import os
import re
import sys
import tempfile
import time
from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait
from pathlib import Path

import jinja2

from . import bounds, catalogue
from .catalogue import CatalogueError
from .codegen import c, casadi_, report, view
from .geometry.series import TARGETS
from . import verify

ROOT = Path(__file__).resolve().parent.parent
# templates/ of the checkout, or the copy that `pip install` puts in the package
TEMPLATES = next(p for p in (Path(__file__).resolve().parent / "templates", ROOT / "templates")
                 if p.is_dir())

CONVENTIONS = (
    "Conventions: active rotations (X = R x); matrices are row-major arrays",
    "(R[3*i + j] = R_ij); inputs are const and come first, outputs last, and",
    "outputs may alias inputs. Each function has a double version and a float",
    "version (suffix _f) that computes in float throughout. Only <math.h>.",
    "A NaN or infinity in an entry a function reads makes at least one output",
    "non-finite; no input makes it crash, trap or hang.",
)


def _env() -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES),
                              undefined=jinja2.StrictUndefined, trim_blocks=True,
                              lstrip_blocks=True, keep_trailing_newline=True)


def version() -> tuple[int, int, int]:
    """The project's version, from pyproject.toml: (major, minor, patch)."""
    if not (ROOT / "pyproject.toml").is_file():          # installed: its metadata
        from importlib.metadata import version as installed
        return tuple(int(x) for x in installed("rbm").split(".")[:3])
    text = (ROOT / "pyproject.toml").read_text()
    found = re.search(r'^version\s*=\s*"(\d+)\.(\d+)\.(\d+)"', text, re.M)
    if not found:
        raise CatalogueError('pyproject.toml: no version = "MAJOR.MINOR.PATCH"')
    return tuple(int(x) for x in found.groups())


def render(prefix: str = "rbm_", log=print, views=None) -> dict[str, str]:
    """{relative path: text} of every generated file: per module a header and
    a source, the version's, the amalgamation of them all (one header, one
    source), the CMake project with its package and pkg-config file, the
    CasADi module and its functions saved one per file (Function.save).  `views`: the functions' views (_views_of), if computed."""
    env = _env()
    library = prefix.rstrip("_") or "rbm"
    major, minor, patch = version()
    common = dict(prefix=prefix, conventions=CONVENTIONS, macro=prefix.upper(), user=False,
                  version=dict(major=major, minor=minor, patch=patch,
                               text=f"{major}.{minor}.{patch}"))
    files, casadi_views, every = {}, [], []

    def c_pair(stem, title, source, functions, version_function=False):
        parts = dict(common, title=title, source=source, functions=functions,
                     header=f"{stem}.h", version_function=version_function)
        files[f"c/{stem}.h"] = env.get_template("c_header.h.j2").render(
            file=f"{stem}.h", guard=f"{stem.upper()}_H", **parts)
        files[f"c/{stem}.c"] = env.get_template("c_source.c.j2").render(
            file=f"{stem}.c", **parts)

    views = views or _function_views(prefix)
    for module, declared in catalogue.MODULES.items():
        module_views = []
        for f in declared.FUNCTIONS:
            c_view, casadi_view, _, seconds = views[f.name]
            module_views.append(c_view)
            casadi_views.append(casadi_view)
            ops = "/".join(line.split()[0] for line in c_view.variants[0].ops)
            log(f"  emit {module}: {f.name:<14} {ops:<24} operations per branch"
                f"  ({seconds:.2f} s)")
        c_pair(f"{prefix}{module}", declared.TITLE, f"derive/catalogue/{module}.py",
               module_views)
        every += module_views
    c_pair(f"{prefix}version", "the version of the generated C", "pyproject.toml", [],
           version_function=True)
    sources = sorted(p[2:] for p in files if p.endswith(".c"))
    headers = sorted(p[2:] for p in files if p.endswith(".h")) + [f"{library}.h"]
    c_pair(library, "every module in one header and one source (the amalgamation)",
           "derive/catalogue/ (every module)", every, version_function=True)
    cmake = dict(common, library=library, sources=sources, headers=sorted(headers))
    files["c/CMakeLists.txt"] = env.get_template("cmake.txt.j2").render(
        file="CMakeLists.txt", **cmake)
    files[f"c/{library}.pc.in"] = env.get_template("pkgconfig.pc.j2").render(
        file=f"{library}.pc.in", **cmake)
    files[f"casadi/{prefix}casadi.py"] = env.get_template("casadi.py.j2").render(
        file=f"{prefix}casadi.py", functions=casadi_views, user=False)
    for name, text in casadi_.saved(files[f"casadi/{prefix}casadi.py"]).items():
        files[f"casadi/functions/{prefix}{name}.casadi"] = text
    measured = report.accuracy(ACCURACY)
    plots = sorted(p.name for p in (ROOT / "generated" / "report").glob("*.png"))
    proved = [dict(name=v.name, text=bounds.summary(f.name, v))
              for f in catalogue.functions() for v in views[f.name][0].variants if v.bound]
    data = report.view(catalogue.functions(), [views[f.name][2] for f in catalogue.functions()],
                       verify.identities(), measured, prefix, plots, proved, bounds.LIBM_TEXT)
    for name in ("REPORT.md", "REPORT.html"):
        files[name] = env.get_template(f"report.{name.split('.')[1]}.j2").render(
            file=name, **data)
    return files


def _views_of(name: str, prefix: str):
    """(C view, CasADi view, report view, seconds) of one catalogue function."""
    t = time.perf_counter()
    f = next(f for f in catalogue.functions() if f.name == name)
    c_view = c.view(f, prefix)
    return c_view, casadi_.view(f, prefix), report.function_view(f, prefix, c_view), \
        time.perf_counter() - t


def _function_views(prefix: str) -> dict:
    """{name: _views_of(name)} for the whole catalogue, shared between two
    processes."""
    names = _costliest_first()
    warm()
    with _pool() as pool:
        done = dict(zip(names, pool.map(_views_of, names, [prefix] * len(names))))
    return {f.name: done[f.name] for f in catalogue.functions()}


_COST = {"se3": 2, "so3": 1}


def _costliest_first() -> list[str]:
    """The catalogue's names, the slowest to emit (SE(3), Jacobians) first."""
    names = [f.name for f in catalogue.functions()]
    return sorted(names, key=lambda n: -_COST.get(n.split("_")[0], 0) - ("jac" in n))


def _pool() -> ProcessPoolExecutor:
    """Two worker processes (CI has 2 cores), forked: they inherit the blocks
    that warm() built."""
    return ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("fork"))


def _check_one(i: int) -> str:
    """The progress line of identity i (VerificationError if it fails)."""
    return verify.check(verify.identities()[i])


def warm() -> None:
    """Every function's block at every target (and with them every series),
    built once in this process, before it forks the verifier and emitter
    processes, which inherit them."""
    for f in catalogue.functions():
        for precision in TARGETS:
            f.block(precision)


ACCURACY = ROOT / "generated" / "report" / "accuracy.json"


def _markers(what: str, source: str, end: str) -> tuple[str, str]:
    return (f"<!-- {what}, generated by `python -m derive` from {source} -->",
            f"<!-- End of the generated {end} -->")


# The generated sections of the README and the guides in docs/: file (from the
# checkout) -> {section: (first line, last line)}; `python -m derive` rewrites
# the lines between, and --check fails when they are stale.
SECTIONS = {
    "README.md": {
        "counts": _markers("The counts", "derive/catalogue/ and derive/verify/", "counts")},
    "docs/functions.md": {
        "functions": _markers("The function table", "derive/catalogue/", "function table"),
        "contract": _markers("The bad-input contract", "derive/catalogue/",
                             "bad-input contract")},
    "docs/accuracy-and-speed.md": {
        "accuracy": _markers("The accuracy table",
                             "generated/report/accuracy.json (make report)", "accuracy table")},
    "docs/how-it-works.md": {
        "identities": _markers("The count of identities", "derive/verify/",
                               "count of identities")},
}


def _sections(prefix: str) -> dict[str, list[str]]:
    """The lines of every generated section, by its name in SECTIONS."""
    declared = catalogue.functions()
    identities = verify.identities()
    per_file: dict[str, int] = {}
    for i in identities:
        name = Path(i.where.rsplit(":", 1)[0]).name
        per_file[name] = per_file.get(name, 0) + 1
    exact = sum(i.method == "exact" for i in identities)
    modules = ", ".join(catalogue.MODULES)
    return {
        "counts": [f"{len(declared)} functions in {len(catalogue.MODULES)} modules ({modules}), "
                   f"each in C (double and float) and in CasADi, and {len(identities)} "
                   f"identities, which `make` checks before it writes anything."],
        "identities": [f"`make` first checks every identity: {len(identities)} in all "
                       f"(derive/verify/: " + ", ".join(f"{n} in {f}" for f, n in per_file.items())
                       + f"), {exact} exactly and {len(identities) - exact} at exact rational "
                       f"points to 50 digits."],
        "functions": view.function_table(declared, prefix),
        "contract": [f"- `{prefix}{f.name}`: " + " ".join(view.contract(f)) for f in declared],
        "accuracy": view.accuracy_table(declared, report.accuracy(ACCURACY)),
    }


def readme(path: str, text: str, prefix: str = "rbm_", sections=None) -> str:
    """`text` (the README, or a guide: `path` as in SECTIONS) with its
    generated sections regenerated.  `sections`: _sections(prefix), if computed."""
    body = sections or _sections(prefix)
    for key, (begin, end) in SECTIONS[path].items():
        if begin not in text or end not in text:
            raise CatalogueError(f"{path} lacks the markers of a generated section:\n"
                                 f"{begin}\n{end}")
        head, rest = text.split(begin, 1)
        text = head + begin + "\n" + "\n".join(body[key]) + "\n" + end + rest.split(end, 1)[1]
    return text


def documents(prefix: str = "rbm_") -> dict[str, tuple[str, str]]:
    """{path: (text on disk, text regenerated)} of the README and the guides."""
    sections = _sections(prefix)
    out = {}
    for path in SECTIONS:
        if not (ROOT / path).is_file():
            raise CatalogueError(f"{path} is missing: it holds generated sections "
                                 f"({', '.join(SECTIONS[path])})")
        old = (ROOT / path).read_text()
        out[path] = (old, readme(path, old, prefix, sections))
    return out


def write_documents(docs: dict[str, tuple[str, str]]) -> list[str]:
    """Replace the README and the guides whose generated sections changed:
    all written to temporary files first, then moved into place."""
    changed = [p for p, (old, new) in docs.items() if old != new]
    for p in changed:
        (ROOT / p).with_name(f".{Path(p).name}.tmp").write_text(docs[p][1])
    for p in changed:
        os.replace((ROOT / p).with_name(f".{Path(p).name}.tmp"), ROOT / p)
    return [f"../{p}" for p in changed]


MARK = "Generated by `python -m derive`"


def _generated_on_disk(out: Path) -> set[str]:
    """Files under `out` that this generator wrote (they carry its mark)."""
    if not out.exists():
        return set()
    return {str(p.relative_to(out)) for p in out.rglob("*")
            if p.is_file() and not p.relative_to(out).parts[0].startswith(".")
            and (p.suffix == ".casadi" or MARK in p.read_text(errors="replace")[:400])}


def write(files: dict[str, str], out: Path, prune: bool = True) -> list[str]:
    """Write the changed files (all into a temporary folder first, then moved
    into place, so that a failure leaves `out` as it was) and, with `prune`,
    delete the generated files that the catalogue no longer produces."""
    for p in sorted(_generated_on_disk(out) - set(files) if prune else ()):
        (out / p).unlink()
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
    on_disk = _generated_on_disk(out)
    for p in sorted(set(files) | on_disk):
        old = (out / p).read_text().splitlines(True) if p in on_disk else []
        new = files.get(p, "").splitlines(True)
        diff += difflib.unified_diff(old, new, f"{out.name}/{p} (on disk)",
                                     f"{out.name}/{p} (regenerated)")
    return "".join(diff)


# What the last full run wrote, for a quick --check: a hash of its inputs
# (the generator's sources, the measured and proved results it reads, the
# versions of the packages it runs on) and of every file it wrote.  Kept in
# the environment (not committed): a fresh checkout checks in full.
RECORD = Path(sys.prefix) / ".rbm-generated.json"
INPUTS = ("derive/**/*.py", "templates/*.j2", "pyproject.toml", "generated/report/accuracy.json",
          "generated/report/bounds.json", "generated/report/bounds-code.json")


def _digest(paths) -> dict[str, str]:
    return {str(p): hashlib.sha256((ROOT / p).read_bytes()).hexdigest()
            for p in sorted(paths) if (ROOT / p).is_file()}


def _inputs() -> str:
    from importlib.metadata import version
    files = sorted(str(p.relative_to(ROOT)) for pattern in INPUTS for p in ROOT.glob(pattern))
    stamp = json.dumps([_digest(files), sys.version_info[:2],
                        [version(m) for m in ("sympy", "casadi", "jinja2", "numpy", "mpmath")]])
    return hashlib.sha256(stamp.encode()).hexdigest()


def _outputs(out: Path) -> dict[str, str]:
    """The hash of every generated file and of the documents with generated sections."""
    return _digest([str((out / p).relative_to(ROOT)) for p in _generated_on_disk(out)]
                   + list(SECTIONS))


def _record(out: Path, bounds_stale: list[str]) -> None:
    RECORD.write_text(json.dumps({"inputs": _inputs(), "outputs": _outputs(out),
                                  "bounds_stale": bounds_stale}))


def _recorded_fresh(out: Path) -> bool:
    """Whether the last full run wrote exactly what is on disk from the
    inputs that are there now, with its bounds computed for its code."""
    try:
        record = json.loads(RECORD.read_text())
    except (OSError, ValueError):
        return False
    return (record.get("inputs") == _inputs() and record.get("outputs") == _outputs(out)
            and record.get("bounds_stale") == [])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m derive", description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "generated")
    ap.add_argument("--prefix", default="rbm_")
    ap.add_argument("--check", action="store_true", help="fail if --out is stale")
    ap.add_argument("--skip-verify", action="store_true", help="emit without verifying")
    ap.add_argument("--full", action="store_true",
                    help="with --check: regenerate and compare, whatever the last run recorded")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    # The generated sections of the README and docs/ go with the default output only.
    with_readme = (args.out.resolve() == (ROOT / "generated").resolve()
                   and args.prefix == "rbm_")
    if args.check and with_readme and not args.full and _recorded_fresh(args.out):
        print(f"{args.out} is up to date: as the last `make` wrote it, from these sources "
              f"({time.perf_counter() - start:.1f} s)")
        return 0
    if args.check:
        views = _function_views(args.prefix)
        files = render(args.prefix, log=lambda *a: None, views=views)
        diff = stale(files, args.out)
        names = [str(args.out)] if diff else []
        if with_readme:
            changed = bounds.stale(views[f.name][0] for f in catalogue.functions())
            if changed:
                names.append(bounds.OUT)
                diff += (f"{bounds.OUT}: computed for other code of {len(changed)} "
                         f"functions ({', '.join(changed[:4])}{', ...' if len(changed) > 4 else ''}); "
                         f"run `make bounds`\n")
            try:
                docs = documents(args.prefix)
            except CatalogueError as e:
                print(f"\n{e}", file=sys.stderr)
                return 1
            for path, (old, new) in docs.items():
                if old != new:
                    names.append(path)
                    diff += "".join(difflib.unified_diff(
                        old.splitlines(True), new.splitlines(True),
                        f"{path} (on disk)", f"{path} (regenerated)"))
        if diff:
            sys.stdout.write(diff)
            run = [cmd for cmd, needed in (("`make`", names != [bounds.OUT]),
                                           ("`make bounds`", bounds.OUT in names)) if needed]
            print(f"\n{', '.join(names)}: stale; run {' and '.join(run)} to regenerate.",
                  file=sys.stderr)
            return 1
        if with_readme:
            _record(args.out, [])
        print(f"{args.out} is up to date ({time.perf_counter() - start:.1f} s)")
        return 0
    # One queue of work for two processes: every identity and every
    # function's views, taken in turn (the costliest functions first).
    try:
        warm()
    except CatalogueError as e:
        print(f"\nthe catalogue failed; {args.out} left untouched.\n{e}", file=sys.stderr)
        return 1
    names = _costliest_first()
    order = [] if args.skip_verify else list(range(len(verify.identities())))
    pool = _pool()
    try:
        checks, pending = [], {}
        for k in range(max(len(order), len(names))):
            if k < len(order):
                checks.append(pool.submit(_check_one, order[k]))
            if k < len(names):
                pending[names[k]] = pool.submit(_views_of, names[k], args.prefix)
        lines = []
        try:
            wait(checks, return_when=FIRST_EXCEPTION)    # a failure stops the build at once
            failed = [job for job in checks if job.done() and job.exception()]
            if failed:
                raise failed[0].exception()
            checked = [job.result() for job in checks]
            views = {n: job.result() for n, job in pending.items()}
            files = render(args.prefix, log=lines.append, views=views)
            docs = documents(args.prefix) if with_readme else {}
        except (verify.VerificationError, CatalogueError) as e:
            kind = "verification" if isinstance(e, verify.VerificationError) else "the catalogue"
            print(f"\n{kind} failed; {args.out} left untouched.\n{e}", file=sys.stderr)
            return 1
    finally:                          # on failure, drop the work not yet started
        pool.shutdown(wait=True, cancel_futures=True)
    if checks:
        print("\n".join(checked) + f"\n  {len(checked)} identities verified")
    print("\n".join(lines))
    changed = write(files, args.out)
    changed += write_documents(docs)
    if with_readme:
        _record(args.out, bounds.stale(views[f.name][0] for f in catalogue.functions()))
    total = len(files) + len(docs)
    print(f"{len(changed)} of {total} files changed in {args.out} "
          f"({time.perf_counter() - start:.1f} s)")
    return 0
