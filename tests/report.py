"""make report: the accuracy part of generated/REPORT.md.

Runs every generated C function, double and float, on the samples of each of
its bands (tests/cases.py), measures the error against the oracle as the
tests do, and writes generated/report/accuracy.json (the worst error per
band, two significant digits) and a plot per module: the error of each
sample against the distance of its input from the nearest singular point
(the angle from 0 or π, the distance from gimbal lock), log-scaled, beside
the bound.  Then `python -m derive` renders the report with them.

    python tests/report.py [--all] (make report; needs matplotlib: the
                                   'report' extra of pyproject.toml)

Only the modules with a function whose generated C (or whose test Case, or
the oracle) changed since the last run are measured again, and plotted
again: generated/report/fingerprints.json keeps a hash of each function's
C and of the test modules it was measured with.  --all measures every one.

The plots are not compared byte for byte (they depend on the version of
matplotlib and its fonts); the tests check that they exist, and that the
measured errors are within the bounds.
"""
from __future__ import annotations

import json
import math
import multiprocessing
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import harness  # noqa: E402
from cases import CASES, bound, error, near_first, samples  # noqa: E402
from harness import ROOT  # noqa: E402

OUT = ROOT / "generated" / "report"
SEQUENCE = re.compile(r"(?<=euler_)[xyz]{3}")


def distance(name: str, inputs) -> float:
    """How far the input is from the nearest singular point of the function
    (its Case says which angle: tests/cases.py)."""
    return (CASES[name].near or near_first)(inputs)


_CLIB = {}


def measure(name: str) -> dict:
    """{precision: {band: [(distance, error), ...]}} for one function."""
    if not _CLIB:                    # built once per process (before the fork, in main)
        _CLIB.update(harness.load(harness.build_library(Path(tempfile.mkdtemp()))))
    clib = _CLIB
    out = {}
    for precision in ("double", "float"):
        f = clib[(name, precision)]
        out[precision] = {band: [(distance(name, x), error(name, precision, x, f(*x)))
                                 for x in samples(name, band, precision)]
                          for band in CASES[name].bands}
    return out


def family(name: str) -> str:
    """euler_xyz_to_rot -> euler_SEQ_to_rot: the 12 sequences share a plot."""
    return SEQUENCE.sub("SEQ", name)


def plot(module: str, names: list[str], points: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    groups = {}
    for n in names:
        groups.setdefault(family(n), []).append(n)
    cols = 3
    rows = math.ceil(len(groups) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    for ax, (title, members) in zip(axes.ravel(), groups.items()):
        for precision, colour in (("double", "tab:blue"), ("float", "tab:orange")):
            xs, ys = [], []
            for n in members:
                for band_points in points[n][precision].values():
                    for x, y in band_points:
                        xs.append(max(x, 1e-17))
                        ys.append(max(y, 1e-22))
            ax.scatter(xs, ys, s=6, color=colour, alpha=0.6, label=precision)
            ax.axhline(bound(members[0], precision), color=colour, linestyle="--", linewidth=1)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(1e-22, 1e-4)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("distance from the singular point", fontsize=8)
        ax.set_ylabel("error", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[len(groups):]:
        ax.axis("off")
    axes[0, 0].legend(fontsize=7, loc="upper left")
    fig.suptitle(f"{module}: error against the oracle (dashed: the bound)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80, metadata={"Software": None})
    plt.close(fig)


def fingerprints() -> dict[str, str]:
    """{function: a hash of its generated C (both versions, in the
    amalgamation) and of the test modules that measure it}."""
    import hashlib
    from derive import catalogue
    tests = Path(__file__).resolve().parent
    common = b"".join((tests / name).read_bytes() for name in
                      ("cases.py", "harness.py", "oracle.py", "oracle_se3.py", "oracle_lines.py",
                       "report.py"))
    source = (ROOT / "generated" / "c" / "rbm.c").read_text()
    out = {}
    for f in catalogue.functions():
        code = re.findall(rf"/\* rbm_{f.name}(?:_f)?: [^\n]*\*/\n.*?\n}}\n", source, re.S)
        out[f.name] = hashlib.sha256(common + "".join(code).encode()).hexdigest()[:16]
    return out


def main(argv=None) -> int:
    from derive import catalogue
    every = "--all" in (sys.argv[1:] if argv is None else argv)
    prints = fingerprints()
    known = {} if every or not (OUT / "fingerprints.json").is_file() else \
        json.loads((OUT / "fingerprints.json").read_text())
    old = json.loads((OUT / "accuracy.json").read_text()) if (OUT / "accuracy.json").is_file() \
        else {}
    modules = [m for m, declared in catalogue.MODULES.items()
               if any(known.get(f.name) != prints[f.name] or f.name not in old
                      for f in declared.FUNCTIONS)]
    names = [f.name for m in modules for f in catalogue.MODULES[m].FUNCTIONS]
    if names:
        measure(names[0])                 # the library, built before the workers fork
    with multiprocessing.get_context("fork").Pool(2) as pool:
        points = dict(zip(names, pool.map(measure, names)))
    OUT.mkdir(parents=True, exist_ok=True)
    worst = {n: {p: {b: float(f"{max(e for _, e in pts):.2g}") for b, pts in bands.items()}
                 for p, bands in points[n].items()} for n in names}
    bounds = {n: {p: bound(n, p) for p in ("double", "float")} for n in names}
    kept = {f.name: old[f.name] for f in catalogue.functions() if f.name in old}
    kept.update({n: dict(worst[n], bound=bounds[n]) for n in names})
    (OUT / "accuracy.json").write_text(json.dumps(kept, indent=1, sort_keys=True) + "\n")
    (OUT / "fingerprints.json").write_text(json.dumps(prints, indent=1, sort_keys=True) + "\n")
    for module in modules:
        plot(module, [f.name for f in catalogue.MODULES[module].FUNCTIONS], points,
             OUT / f"accuracy_{module}.png")
    over = [(n, p, b, e) for n, ps in worst.items() for p, bs in ps.items()
            for b, e in bs.items() if e > bound(n, p)]
    print(f"measured {len(names)} functions (modules {', '.join(modules) or 'none'}: the "
          f"others are unchanged); written {OUT}")
    subprocess.run([sys.executable, "-m", "derive", "--skip-verify"], cwd=ROOT, check=True)
    if over:
        print("over the bound:", over, file=sys.stderr)
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
