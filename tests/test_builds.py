"""The generated C builds cleanly wherever firmware builds it: gcc and clang
with strict warnings, its headers as C++17, arm-none-eabi-gcc for Cortex-M4F
and Cortex-M0; the float functions import only float functions; and the
two ways of embedding it (CMake add_subdirectory, the example firmware)
build and run.  The module sources and the amalgamation (rbm.c) alike."""
import re
import shutil

import pytest

import firmware
from firmware import ARM_GCC, GENERATED_C, M0, M4F, QEMU, TARGETS

FLOAT_LIBM = {"sinf", "cosf", "tanf", "atanf", "atan2f", "asinf", "acosf", "sqrtf", "hypotf",
              "copysignf", "fabsf", "fmaxf", "fminf", "floorf", "sincosf"}
DOUBLE_LIBM = {name[:-1] for name in FLOAT_LIBM}


def soft(kind: str) -> set[str]:
    """libgcc's software arithmetic for kind 'd' (double) or 'f' (float)."""
    ops = ("add", "sub", "rsub", "mul", "div", "cmpeq", "cmplt", "cmple", "cmpge", "cmpgt", "cmpun")
    return {f"__aeabi_{kind}{op}" for op in ops} | {f"__aeabi_i2{kind}", f"__aeabi_{kind}2iz"}


# What each function may call, per core: never a conversion between float and
# double.  The M4F's FPU is single precision, so double is soft there too.
ALLOWED = {M4F.name: (FLOAT_LIBM, DOUBLE_LIBM | soft("d")),
           M0.name: (FLOAT_LIBM | soft("f"), DOUBLE_LIBM | soft("d"))}
EVERY_SOURCE = firmware.sources() + [firmware.AMALGAMATION]


def _cross():
    reason = firmware.missing(ARM_GCC)
    if reason:
        firmware.unavailable(reason)


@pytest.mark.parametrize("compiler", ["gcc", "clang"])
def test_strict_c99(tmp_path, compiler):
    cc = "gcc" if compiler == "gcc" else firmware.clang()
    if cc is None:
        firmware.unavailable(f"clang not installed: {firmware.INSTALL}")
    for source in EVERY_SOURCE:
        for extra in ([], ["-DRBM_FLOAT_ONLY"]):
            firmware.run([cc, *firmware.STRICT, *extra, "-O2", "-c", source, "-o",
                          tmp_path / "x.o"])


def _includes(path):
    return [line.strip() for line in path.read_text().splitlines()
            if re.match(r"\s*#\s*include", line)]


def test_sources_include_only_math_h():
    """Each source includes <math.h> (if it computes) and its own header; a
    header includes nothing."""
    for source in EVERY_SOURCE:
        own = f'#include "{source.stem}.h"'
        assert _includes(source) in (["#include <math.h>", own], [own]), source.name
    headers = sorted(GENERATED_C.glob("*.h"))
    assert headers and all(_includes(h) == [] for h in headers)


@pytest.mark.parametrize("compiler", ["g++", "clang++"])
def test_headers_compile_as_cpp17_and_link(tmp_path, compiler):
    """Every header in a C++17 translation unit (extern "C"), calling one
    function of each module, linked against the C objects."""
    cxx = compiler if compiler == "g++" else ("clang++-14" if shutil.which("clang++-14")
                                               else shutil.which("clang++"))
    if cxx is None or shutil.which(cxx) is None:
        firmware.unavailable(f"{compiler} not installed: {firmware.INSTALL}")
    headers = sorted(GENERATED_C.glob("*.h"))
    main = tmp_path / "main.cpp"
    main.write_text("".join(f'#include "{h.name}"\n' for h in headers) + (
        "int main() {\n  double w[3] = {0.1, 0.2, 0.3}, R[9], v[3];\n"
        "  rbm_so3_exp(w, R);\n  rbm_so3_log(R, v);\n"
        "  return (v[0] - w[0]) * (v[0] - w[0]) < 1e-20 ? 0 : 1;\n}\n"))
    objects = []
    for source in firmware.sources():
        objects.append(tmp_path / f"{source.stem}.o")
        firmware.run(["gcc", *firmware.STRICT, "-c", source, "-o", objects[-1]])
    firmware.run([cxx, "-std=c++17", *firmware.CXX_WARNINGS, f"-I{GENERATED_C}", main,
                  *objects, "-lm", "-o", tmp_path / "main"])
    firmware.run([tmp_path / "main"])


@pytest.fixture(scope="module")
def cross_objects(tmp_path_factory):
    """(target, source) -> object built with the strict flags at -Os."""
    _cross()
    work = tmp_path_factory.mktemp("cross")
    pairs = [(t, s) for t in TARGETS for s in EVERY_SOURCE]
    objects = firmware.cross_objects([(t, s, work / f"{s.stem}-{t.name}.o") for t, s in pairs])
    return {(t.name, s.stem): obj for (t, s), obj in zip(pairs, objects)}


@pytest.mark.parametrize("target", [t.name for t in TARGETS])
def test_cross_builds_with_static_stack(cross_objects, target):
    for (name, _), obj in cross_objects.items():
        if name == target:
            sizes, frames = firmware.sizes(obj), firmware.stack(obj)
            assert sizes and sizes.keys() == frames.keys()


@pytest.mark.parametrize("target", [t.name for t in TARGETS])
def test_float_functions_import_only_float_functions(cross_objects, target):
    """Every double operation on these cores is a libgcc call (__aeabi_d*) and
    every double libm function keeps its name, so the relocations of each
    _f function show any double that -Wdouble-promotion misses (sin(x) with
    a float x); on the M0 float arithmetic is libgcc's __aeabi_f* too."""
    single, double = ALLOWED[target]
    bad = {}
    for (name, _), obj in cross_objects.items():
        if name != target:
            continue
        for function, symbols in firmware.imports(obj).items():
            allowed = single if function.endswith("_f") else double
            extra = {s for s in symbols if s not in allowed and not s.startswith("rbm_")
                     and not s.startswith(".")}
            if extra:
                bad[function] = sorted(extra)
    assert not bad, bad


def test_m4f_object_imports_against_allowlist(cross_objects, tmp_path):
    """`arm-none-eabi-nm -u` of each M4F object: libm names and libgcc's soft
    double only, no float <-> double conversion; and of the same object with
    only its float functions: float libm names only."""
    for (target, stem), obj in cross_objects.items():
        if target == M4F.name:
            imported = firmware.undefined(obj)
            assert imported <= FLOAT_LIBM | DOUBLE_LIBM | soft("d"), \
                imported - FLOAT_LIBM - DOUBLE_LIBM - soft("d")
            assert not imported & {"__aeabi_f2d", "__aeabi_d2f"}
            single = firmware.float_only(obj, tmp_path / f"{stem}-float.o")
            assert firmware.undefined(single) <= FLOAT_LIBM, firmware.undefined(single)


def test_cmake_static_library(tmp_path):
    """generated/c/CMakeLists.txt builds the static library on the host, and
    a project that does add_subdirectory() links against it."""
    if shutil.which("cmake") is None:
        firmware.unavailable("cmake not installed")
    app = tmp_path / "app"
    app.mkdir()
    (app / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.13)\nproject(app C)\n"
        f"add_subdirectory({GENERATED_C} rbm)\n"
        "add_executable(app main.c)\ntarget_link_libraries(app PRIVATE rbm)\n")
    (app / "main.c").write_text(
        '#include "rbm_so3.h"\nint main(void)\n{\n    const double w[3] = {0.5, 0.0, 0.0};\n'
        "    double R[9];\n    rbm_so3_exp(w, R);\n    return R[4] < 1.0 ? 0 : 1;\n}\n")
    firmware.run(["cmake", "-S", app, "-B", tmp_path / "build", "-DCMAKE_BUILD_TYPE=Release",
                  "-DCMAKE_C_FLAGS=" + " ".join(firmware.STRICT)], timeout=300)
    firmware.run(["cmake", "--build", tmp_path / "build"], timeout=300)
    assert (tmp_path / "build" / "rbm" / "librbm.a").exists()
    firmware.run([tmp_path / "build" / "app"])


@pytest.mark.parametrize("target", [t.name for t in TARGETS])
def test_example_firmware_builds_and_runs(tmp_path, target):
    """examples/firmware with its CMake toolchain file, run under QEMU."""
    reason = firmware.missing(ARM_GCC, QEMU, "cmake")
    if reason:
        firmware.unavailable(reason)
    build = tmp_path / "build"
    firmware.run(["cmake", "-S", firmware.EXAMPLE, "-B", build,
                  f"-DCMAKE_TOOLCHAIN_FILE={firmware.EXAMPLE / 'arm-none-eabi.cmake'}",
                  f"-DRBM_CPU={target}"], timeout=300)
    firmware.run(["cmake", "--build", build], timeout=300)
    out = firmware.qemu(next(t for t in TARGETS if t.name == target), build / "attitude.elf")
    assert "PASS" in out, out


def test_import_check_sees_a_hidden_double(tmp_path):
    """The check above, on code that -Wdouble-promotion lets through."""
    _cross()
    source = tmp_path / "bad.c"
    source.write_text("#include <math.h>\nfloat bad_f(float x);\n"
                      "float bad_f(float x) { return (float)sin(x); }\n")
    obj = firmware.cross_object(M4F, source, tmp_path / "bad.o")
    assert {"sin", "__aeabi_f2d"} <= firmware.imports(obj)["bad_f"]
    assert {"sin", "__aeabi_f2d"} <= firmware.undefined(firmware.float_only(obj, tmp_path / "f.o"))


@pytest.mark.parametrize("target", [t.name for t in TARGETS])
def test_example_firmware_from_the_two_files(tmp_path, target):
    """The route without CMake: the example's sources and the generated C on
    one arm-none-eabi-gcc command line (examples/firmware/README.md)."""
    reason = firmware.missing(ARM_GCC, QEMU)
    if reason:
        firmware.unavailable(reason)
    core = next(t for t in TARGETS if t.name == target)
    elf = firmware.elf(core, [firmware.EXAMPLE / "main.c"], tmp_path / "attitude.elf")
    assert "PASS" in firmware.qemu(core, elf)
