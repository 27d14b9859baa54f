"""The C library as projects consume it, each way tried from outside the
repository as a user would: `cmake --install` into a prefix and a consumer
with find_package (on the host, float-only, and for the Cortex-M4F with the
example firmware's toolchain file, run under QEMU), pkg-config with a plain
cc build, the one-file amalgamation against the module files, and the
version in the headers, the library, the package and the .pc file."""
import ctypes
import os
import re
import shutil
import subprocess

import pytest

import firmware
import harness
import programs
from firmware import ARM_GCC, GENERATED_C, M4F, QEMU

VERSION = re.search(r'^version\s*=\s*"([^"]+)"', (firmware.ROOT / "pyproject.toml").read_text(),
                    re.M).group(1)
MAJOR, MINOR, PATCH = (int(x) for x in VERSION.split("."))
# A consumer of the float functions (which every build has) and the version.
CONSUMER = r'''#include <stdio.h>
#include <string.h>
#include "rbm_so3.h"
#include "rbm_version.h"

int main(void)
{
    const float w[3] = {0.5f, 0.0f, 0.0f};
    float R[9];
    rbm_so3_exp_f(w, R);
    printf("%s %s %.6f\n", rbm_version(), RBM_VERSION, (double)R[4]);
    return strcmp(rbm_version(), RBM_VERSION) != 0 || R[4] > 0.88f || R[4] < 0.87f;
}
'''
DOUBLE_CONSUMER = CONSUMER.replace("float", "double").replace("0.5f", "0.5").replace(
    "0.0f", "0.0").replace("0.88f", "0.88").replace("0.87f", "0.87").replace(
    "rbm_so3_exp_f", "rbm_so3_exp")


def _need(*tools):
    reason = firmware.missing(*tools)
    if reason:
        firmware.unavailable(reason)


def install(work, *options):
    """cmake -S generated/c, build, and install with --prefix (as the README
    says) into work/staging, then moved to work/prefix: the package and the
    .pc file must not depend on where they were installed.  The prefix."""
    _need("cmake")
    staging, prefix, build = work / "staging", work / "prefix", work / "build-rbm"
    firmware.run(["cmake", "-S", GENERATED_C, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
                  "-DCMAKE_C_FLAGS=" + " ".join(firmware.STRICT), *options], timeout=300)
    firmware.run(["cmake", "--build", build], timeout=300)
    firmware.run(["cmake", "--install", build, "--prefix", staging], timeout=300)
    staging.rename(prefix)
    return prefix


@pytest.fixture(scope="module")
def host_prefix(tmp_path_factory):
    return install(tmp_path_factory.mktemp("host"))


@pytest.fixture(scope="module")
def float_prefix(tmp_path_factory):
    return install(tmp_path_factory.mktemp("float"), "-DRBM_FLOAT_ONLY=ON")


def consume(work, prefix, request, source=CONSUMER):
    """A CMake project that does find_package(rbm REQUEST CONFIG REQUIRED)
    and links rbm::rbm: (configure result, the program's output or None)."""
    app = work / "app"
    app.mkdir(exist_ok=True)
    (app / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.13)\nproject(app C)\n"
        f"find_package(rbm {request} CONFIG REQUIRED)\n"
        "add_executable(app main.c)\ntarget_link_libraries(app PRIVATE rbm::rbm)\n")
    (app / "main.c").write_text(source)
    build = work / "build-app"
    shutil.rmtree(build, ignore_errors=True)
    configured = subprocess.run(["cmake", "-S", app, "-B", build, f"-DCMAKE_PREFIX_PATH={prefix}",
                                 "-DCMAKE_C_FLAGS=" + " ".join(firmware.STRICT)],
                                capture_output=True, text=True, timeout=300)
    if configured.returncode != 0:
        return configured, None
    built = subprocess.run(["cmake", "--build", build], capture_output=True, text=True,
                           timeout=300)
    if built.returncode != 0:
        return built, None
    return built, firmware.run([build / "app"]).stdout


def test_install_lays_out_the_package(host_prefix):
    for path in ["include/rbm_so3.h", "include/rbm_euler.h", "include/rbm.h",
                 "include/rbm_version.h", "lib/librbm.a", "lib/cmake/rbm/rbmConfig.cmake",
                 "lib/cmake/rbm/rbmConfigVersion.cmake", "lib/cmake/rbm/rbmTargets.cmake",
                 "lib/pkgconfig/rbm.pc"]:
        assert (host_prefix / path).exists(), path


def test_find_package_on_the_host(host_prefix, tmp_path):
    result, out = consume(tmp_path, host_prefix, VERSION, DOUBLE_CONSUMER)
    assert out is not None, result.stdout + result.stderr
    assert out.split()[:2] == [VERSION, VERSION], out


@pytest.mark.parametrize("request_, found", [
    (VERSION, True), (f"{MAJOR}.{MINOR}", True),
    (f"{MAJOR}.{max(MINOR - 1, 0)}", True),           # an older compatible one
    (f"{MAJOR}.{MINOR + 1}", False),                     # newer than installed
    (f"{MAJOR + 1}.0", False)])                          # a newer major
def test_package_checks_the_version(host_prefix, tmp_path, request_, found):
    result, out = consume(tmp_path, host_prefix, request_)
    assert (out is not None) == found, result.stdout + result.stderr
    if not found:
        assert "rbm" in result.stderr and "version" in result.stderr.lower()


def test_float_only_package(float_prefix, tmp_path):
    """-DRBM_FLOAT_ONLY=ON: the library has no double function, the headers
    declare none (a call of one does not compile), the float ones work."""
    symbols = firmware.run(["nm", float_prefix / "lib" / "librbm.a"]).stdout
    defined = {line.split()[-1] for line in symbols.splitlines() if " T " in line}
    assert "rbm_so3_exp_f" in defined and "rbm_version" in defined
    assert not {s for s in defined if s.startswith("rbm_") and not s.endswith("_f")} - {
        "rbm_version"}, defined
    result, out = consume(tmp_path, float_prefix, VERSION)
    assert out is not None, result.stdout + result.stderr
    result, out = consume(tmp_path, float_prefix, VERSION, DOUBLE_CONSUMER)
    log = result.stdout + result.stderr
    assert out is None and "implicit declaration of function" in log \
        and "rbm_so3_exp" in log and "undefined reference" not in log, log


@pytest.mark.parametrize("options", [[], ["-DRBM_FLOAT_ONLY=ON"]], ids=["all", "float-only"])
def test_package_for_the_cortex_m4f(tmp_path, options):
    """Installed with the example firmware's toolchain file, then the example
    firmware built against the package (-DRBM_FROM_PACKAGE=ON) runs under QEMU."""
    _need(ARM_GCC, QEMU, "cmake")
    toolchain = f"-DCMAKE_TOOLCHAIN_FILE={firmware.EXAMPLE / 'arm-none-eabi.cmake'}"
    prefix, build = tmp_path / "prefix", tmp_path / "build-rbm"
    firmware.run(["cmake", "-S", GENERATED_C, "-B", build, toolchain, *options], timeout=300)
    firmware.run(["cmake", "--build", build], timeout=300)
    firmware.run(["cmake", "--install", build, "--prefix", prefix], timeout=300)
    app = tmp_path / "build-app"
    firmware.run(["cmake", "-S", firmware.EXAMPLE, "-B", app, toolchain, "-DRBM_FROM_PACKAGE=ON",
                  f"-DCMAKE_PREFIX_PATH={prefix}"], timeout=300)
    firmware.run(["cmake", "--build", app], timeout=300)
    assert not (app / "rbm").exists()                   # not built from generated/c
    assert "PASS" in firmware.qemu(M4F, app / "attitude.elf")


@pytest.mark.parametrize("which", ["all", "float-only"])
def test_pkg_config(host_prefix, float_prefix, tmp_path, which):
    """pkg-config --cflags --libs rbm and a plain cc build of the consumer."""
    _need("pkg-config")
    prefix = host_prefix if which == "all" else float_prefix
    env = dict(os.environ, PKG_CONFIG_PATH=str(prefix / "lib" / "pkgconfig"))

    def pkg(*args):
        return subprocess.run(["pkg-config", *args, "rbm"], env=env, capture_output=True,
                              text=True, check=True).stdout.split()
    assert pkg("--modversion") == [VERSION]
    flags = pkg("--cflags", "--libs")
    assert ("-DRBM_FLOAT_ONLY" in flags) == (which == "float-only")
    (tmp_path / "main.c").write_text(CONSUMER)
    firmware.run(["cc", *firmware.STRICT, tmp_path / "main.c", *flags, "-o", tmp_path / "app"])
    assert firmware.run([tmp_path / "app"]).stdout.split()[:2] == [VERSION, VERSION]


def test_amalgamation_gives_the_results_of_the_module_files(tmp_path):
    """The test-vector program (every function, double and float) linked
    against rbm.c with rbm.h, and against the module files: the same bits."""
    outputs = []
    for name, headers, sources in (("modules", None, firmware.sources()),
                                   ("amalgamation", ["rbm.h"], [firmware.AMALGAMATION])):
        source = tmp_path / f"{name}.c"
        source.write_text(programs.vectors_source(headers=headers))
        firmware.run(["gcc", *firmware.STRICT, "-O2", f"-I{GENERATED_C}", source, *sources,
                      "-lm", "-o", tmp_path / name])
        outputs.append(firmware.run([tmp_path / name]).stdout)
    assert outputs[0] == outputs[1] and len(outputs[0].splitlines()) > 1000


def test_amalgamation_holds_every_module():
    text = (GENERATED_C / "rbm.h").read_text()
    for header in sorted(GENERATED_C.glob("rbm_*.h")):
        declared = re.findall(r"^\w[\w ]*\*?\s*(rbm_\w+)\(", header.read_text(), re.M)
        assert declared and all(f" {name}(" in text or f"*{name}(" in text
                                for name in declared), header.name


def test_version_everywhere(tmp_path):
    """RBM_VERSION_MAJOR/MINOR/PATCH and RBM_VERSION in every header, and
    rbm_version(), equal the version in pyproject.toml."""
    for header in sorted(GENERATED_C.glob("*.h")):
        text = header.read_text()
        for macro, value in (("MAJOR", MAJOR), ("MINOR", MINOR), ("PATCH", PATCH)):
            assert f"#define RBM_VERSION_{macro} {value}\n" in text, header.name
        assert f'#define RBM_VERSION "{VERSION}"\n' in text, header.name
    lib = ctypes.CDLL(str(harness.build_library(tmp_path)))
    lib.rbm_version.restype = ctypes.c_char_p
    assert lib.rbm_version().decode() == VERSION


def test_add_subdirectory_installs_nothing(tmp_path):
    """Under add_subdirectory, rbm's install rules stay out of the parent's
    `cmake --install` (RBM_INSTALL defaults to on only at the top level)."""
    _need("cmake")
    app = tmp_path / "app"
    app.mkdir()
    (app / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.13)\nproject(app C)\n"
        f"add_subdirectory({GENERATED_C} rbm)\n"
        "add_executable(app main.c)\ntarget_link_libraries(app PRIVATE rbm::rbm)\n")
    (app / "main.c").write_text(DOUBLE_CONSUMER)
    firmware.run(["cmake", "-S", app, "-B", tmp_path / "build"], timeout=300)
    firmware.run(["cmake", "--build", tmp_path / "build"], timeout=300)
    firmware.run(["cmake", "--install", tmp_path / "build", "--prefix", tmp_path / "p"],
                 timeout=300)
    assert not (tmp_path / "p").exists() or not any((tmp_path / "p").rglob("*rbm*"))
