"""Toolchains for the firmware tests: strict host builds (gcc, clang, C++17),
Cortex-M4F and Cortex-M0 cross-builds, QEMU runs, and what an object
imports, how large each function is and how much stack it uses.

    python tests/firmware.py size     code size and stack per function (make size)

Recipes: ../shared/firmware.md of the project notes; the startup code and the
linker script are those of the example firmware, examples/firmware/.
"""
from __future__ import annotations

import fcntl
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GENERATED_C = ROOT / "generated" / "c"
EXAMPLE = ROOT / "examples" / "firmware"

sys.path.insert(0, str(ROOT))
from derive.check import STRICT, WARNINGS  # noqa: E402  (the flags rbm-derive --check uses)
CXX_WARNINGS = [w for w in WARNINGS if w != "-Wstrict-prototypes"]    # C only


@dataclass(frozen=True)
class Target:
    """A Cortex-M core: compiler flags and the QEMU machine that runs it."""
    name: str
    flags: tuple[str, ...]
    qemu: tuple[str, ...]


M4F = Target("cortex-m4f", ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard",
                            "-mfpu=fpv4-sp-d16"), ("-M", "mps2-an386", "-cpu", "cortex-m4"))
M0 = Target("cortex-m0", ("-mcpu=cortex-m0", "-mthumb", "-mfloat-abi=soft"),
            ("-M", "lm3s6965evb", "-cpu", "cortex-m0"))
TARGETS = (M4F, M0)
CROSS = ["-Os", "-ffp-contract=off", "-ffunction-sections", "-fdata-sections"]

ARM_GCC = "arm-none-eabi-gcc"
QEMU = "qemu-system-arm"
INSTALL = ("run `apt-get install --no-install-recommends gcc-arm-none-eabi "
           "libnewlib-arm-none-eabi qemu-system-arm clang-14 libclang-rt-14-dev` "
           "(.ci/run does)")


def clang() -> str | None:
    for name in ("clang-14", "clang"):
        if shutil.which(name):
            return name
    return None


def unavailable(reason: str):
    """Skip a test whose toolchain is missing, with the reason; in CI
    (RBM_REQUIRE_TOOLCHAINS=1, set by .ci/run) fail instead."""
    import pytest
    if os.environ.get("RBM_REQUIRE_TOOLCHAINS") == "1":
        pytest.fail(f"RBM_REQUIRE_TOOLCHAINS=1: {reason}")
    pytest.skip(reason)


def fuzzer_missing(cc: str) -> str | None:
    """Why clang `cc` cannot link a libFuzzer target (None if it can)."""
    name = "libclang_rt.fuzzer-x86_64.a"
    path = subprocess.run([cc, f"-print-file-name={name}"], capture_output=True,
                          text=True).stdout.strip()
    return None if Path(path).is_absolute() and Path(path).exists() else \
        f"{cc} has no libFuzzer runtime ({name}): {INSTALL}"


def missing(*tools: str) -> str | None:
    """Why a test cannot run here (None if every tool is present)."""
    absent = [t for t in tools if shutil.which(t) is None]
    return f"{', '.join(absent)} not installed: {INSTALL}" if absent else None


def run(cmd, timeout=120, **kw) -> subprocess.CompletedProcess:
    """Run `cmd`; fail with its output if it fails."""
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True,
                       timeout=timeout, **kw)
    if r.returncode != 0:
        raise AssertionError(f"{' '.join(map(str, cmd))}\nexit {r.returncode}\n"
                             f"{r.stdout[-3000:]}{r.stderr[-3000:]}")
    return r


AMALGAMATION = GENERATED_C / "rbm.c"       # every module in one source


def sources() -> list[Path]:
    """The module sources and the version's, not the amalgamation: linking
    both would define every function twice."""
    return sorted(p for p in GENERATED_C.glob("*.c") if p != AMALGAMATION)


CACHE = Path(tempfile.gettempdir()) / f"rbm-cross-{os.getuid()}"


def _cached(target: Target, source: Path) -> Path:
    """Where the object of `source` for `target` is kept, by what it is
    built from: the compiler, the flags, the source and the headers (the
    generated ones and those beside it)."""
    compiler = shutil.which(ARM_GCC) or ARM_GCC
    stamp = os.stat(compiler).st_mtime_ns if os.path.exists(compiler) else 0
    key = hashlib.sha256(repr((compiler, stamp, target.flags, STRICT, CROSS)).encode()
                         + source.read_bytes()
                         + b"".join(h.read_bytes() for h in sorted(
                             set(GENERATED_C.glob("*.h")) | set(source.parent.glob("*.h")))))
    return CACHE / f"{source.stem}-{target.name}-{key.hexdigest()[:20]}.o"


def _build(target: Target, source: Path, cached: Path, wait: bool) -> bool:
    """Compile into the cache unless it is there or (not `wait`) another
    test process is compiling it: whether it is there now."""
    CACHE.mkdir(exist_ok=True)
    with open(cached.with_suffix(".lock"), "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except BlockingIOError:
            return False
        if not cached.exists():
            part = cached.with_name(f"{cached.stem}.{os.getpid()}.o")
            run([ARM_GCC, *target.flags, *STRICT, *CROSS, "-fstack-usage", "-c", source,
                 "-o", part])
            part.with_suffix(".su").replace(cached.with_suffix(".su"))
            part.replace(cached)
    return True


def cross_objects(pairs) -> list[Path]:
    """[(target, source, out)]: each source compiled for its target with the
    strict flags, -Os and -fstack-usage (the .su file lands beside the
    object).  The objects are shared between the test processes (a cache by
    content): what another process is compiling is taken once it is done."""
    todo = [(t, s, out, _cached(t, s)) for t, s, out in pairs]
    later = [x for x in todo if not x[3].exists() and not _build(x[0], x[1], x[3], wait=False)]
    for t, s, _, cached in later:
        _build(t, s, cached, wait=True)
    for _, _, out, cached in todo:
        shutil.copyfile(cached, out)
        shutil.copyfile(cached.with_suffix(".su"), out.with_suffix(".su"))
    return [out for _, _, out, _ in todo]


def cross_object(target: Target, source: Path, out: Path) -> Path:
    """One of cross_objects."""
    return cross_objects([(target, source, out)])[0]


def elf(target: Target, programs, out: Path, library=None) -> Path:
    """A semihosting test program for `target`: the example's startup code and
    linker script, `programs` (C sources) and the generated C (its sources, or
    `library`, their objects from library_objects)."""
    run([ARM_GCC, *target.flags, *STRICT, *CROSS, f"-I{GENERATED_C}",
         "--specs=rdimon.specs", "-T", EXAMPLE / "link.ld", "-Wl,--gc-sections",
         EXAMPLE / "startup.c", *programs, *(library or sources()), "-lm", "-o", out])
    return out


def library_objects(target: Target | None, work: Path) -> list[Path]:
    """The generated C compiled once for `target` (cross_object; None: the
    host, -O2), for the several programs of run_vectors()."""
    if target is not None:
        return cross_objects([(target, src, work / f"{src.stem}-{target.name}.o")
                              for src in sources()])
    objects = [work / f"{src.stem}-host.o" for src in sources()]
    for src, obj in zip(sources(), objects):
        run(["gcc", *STRICT, "-O2", f"-I{GENERATED_C}", "-c", src, "-o", obj])
    return objects


def qemu(target: Target, program: Path, timeout=120) -> str:
    """Run `program` under QEMU with semihosting; its stdout (exit code 0 required)."""
    return run([QEMU, *target.qemu, "-nographic", "-monitor", "none", "-serial", "none",
                "-semihosting-config", "enable=on,target=native", "-kernel", program],
               timeout=timeout, stdin=subprocess.DEVNULL).stdout


def imports(obj: Path) -> dict[str, set[str]]:
    """function -> the symbols its code refers to (from -ffunction-sections
    relocations: .rel.text.<function>), defined or not."""
    listing = run(["arm-none-eabi-readelf", "-rW", obj]).stdout
    found: dict[str, set[str]] = {}
    function = None
    for line in listing.splitlines():
        head = re.match(r"^Relocation section '\.rel\.text\.(\w+)'", line)
        if head:
            function = head.group(1)
            found.setdefault(function, set())
        elif line.startswith("Relocation section"):
            function = None
        elif function and "R_ARM_" in line and len(line.split()) >= 5:
            found[function].add(line.split()[4])
    return found


def undefined(obj: Path) -> set[str]:
    """`arm-none-eabi-nm -u`: the symbols the object imports."""
    return {line.split()[-1] for line in run(["arm-none-eabi-nm", "-u", obj]).stdout.splitlines()
            if line.strip()}


def float_only(obj: Path, out: Path) -> Path:
    """`obj` without its double functions (the sections of functions not
    ending in _f, and the symbols only they needed)."""
    listing = run(["arm-none-eabi-readelf", "-SW", obj]).stdout
    double = sorted(set(re.findall(r"(\.(?:rel\.)?text\.\w+)", listing)))
    double = [name for name in double if not name.endswith("_f")]
    run(["arm-none-eabi-objcopy", *[a for name in double for a in ("-R", name)],
         "--strip-unneeded", obj, out])
    return out


def sizes(obj: Path) -> dict[str, int]:
    """function -> bytes of code (its .text.<function> section, literals included)."""
    out = {}
    for line in run(["arm-none-eabi-size", "-A", obj]).stdout.splitlines():
        m = re.match(r"^\.text\.(\w+)\s+(\d+)", line)
        if m:
            out[m.group(1)] = int(m.group(2))
    return out


def stack(obj: Path) -> dict[str, int]:
    """function -> bytes of stack (-fstack-usage; 'static' frames only)."""
    out = {}
    for line in obj.with_suffix(".su").read_text().splitlines():
        where, used, kind = line.split("\t")
        if kind != "static":
            raise AssertionError(f"{where}: stack use is {kind}, not static")
        out[where.split(":")[-1]] = int(used)
    return out


def run_vectors(target: Target | None, work: Path) -> str:
    """The output of the test vectors programs (tests/programs.py), one per
    module so that each fits the flash of the emulated boards, on `target`
    under QEMU, or on the host (None)."""
    import programs
    from derive import catalogue
    out, library = [], library_objects(target, work)
    for module in catalogue.MODULES:
        source = work / f"vectors_{module}.c"
        if not source.exists():
            source.write_text(programs.vectors_source(module=module))
        if target is None:
            host = work / f"vectors_{module}"
            run(["gcc", *STRICT, "-O2", f"-I{GENERATED_C}", source, *library, "-lm", "-o", host])
            out.append(run([host]).stdout)
        else:
            out.append(qemu(target, elf(target, [source],
                                        work / f"vectors_{module}-{target.name}.elf", library)))
    return "".join(out)


def size_report(work: Path, measure: bool) -> list[str]:
    """Per function and target: bytes of code (-Os), of its own stack frame
    (-fstack-usage) and, if `measure`, of stack used under QEMU."""
    import programs
    rows: dict[str, list] = {}
    totals, libm = [], []
    for target in TARGETS:
        total = 0
        used = programs.parse_stack(run_vectors(target, work)) if measure else {}
        for src in sources():
            obj = cross_object(target, src, work / f"{src.stem}-{target.name}.o")
            code, frames = sizes(obj), stack(obj)
            total += sum(code.values())
            for name in code:
                rows.setdefault(name, []).append((code[name], frames.get(name, 0),
                                                  used.get(name, "-")))
        totals.append(total)
        libm.append(", ".join(f"{k} {v}" for k, v in used.items() if not k.startswith("rbm")))
    heads = "".join(f"{t.name + ' code':>17}{'frame':>7}{'used':>6}" for t in TARGETS)
    lines = ["arm-none-eabi-gcc -Os -ffp-contract=off, bytes per function: code, own stack",
             "frame (-fstack-usage), stack used on the test vectors under QEMU (libm included)",
             f"{'function':<22}{heads}"]
    for name, cells in rows.items():
        lines.append(f"{name:<22}" + "".join(f"{c:>17}{f:>7}{u:>6}" for c, f, u in cells))
    lines.append(f"{'total .text':<22}" + "".join(f"{t:>17}{'':>13}" for t in totals))
    if measure:
        lines += [f"libm on its slowest path (huge argument), stack on {t.name}: {m}"
                  for t, m in zip(TARGETS, libm)]
    return lines


def main(argv) -> int:
    if argv[1:] != ["size"]:
        print(__doc__)
        return 2
    reason = missing(ARM_GCC)
    if reason:
        print(reason, file=sys.stderr)
        return 1
    measure = missing(QEMU) is None
    if not measure:
        print(f"(no stack measurement: {missing(QEMU)})")
    import tempfile
    sys.path.insert(0, str(ROOT / "tests"))
    with tempfile.TemporaryDirectory() as tmp:
        print("\n".join(size_report(Path(tmp), measure)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
