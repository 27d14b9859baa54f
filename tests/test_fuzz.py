"""libFuzzer on each module (tests/programs.py, templates/fuzz.c.j2): no
crash, no hang, no AddressSanitizer or UndefinedBehaviorSanitizer report
(float division by zero included), and the bad-input contract of the header.

`make test` fuzzes for RBM_FUZZ_SECONDS in all (default 60, shared by the
modules); `make fuzz` for 10 minutes.  The executions per second and in
total are in the end-of-run report.
"""
import os
import re
import subprocess

import pytest

import firmware
import harness
import programs
from derive import catalogue, check

SECONDS = float(os.environ.get("RBM_FUZZ_SECONDS", "60"))
FLAGS = check.FUZZ_FLAGS                       # those of rbm-derive --fuzz


def _build(work, module, source, include=firmware.GENERATED_C, sources=None):
    clang = firmware.clang()
    reason = f"clang not installed: {firmware.INSTALL}" if clang is None else \
        firmware.fuzzer_missing(clang)
    if reason:
        firmware.unavailable(reason)
    path = work / f"fuzz_{module}.c"
    path.write_text(source)
    target = work / f"fuzz_{module}"
    firmware.run([clang, *FLAGS, f"-I{include}", path, *(sources or firmware.sources()),
                  "-lm", "-o", target])
    return target


def _fuzz(target, corpus, seconds):
    run = subprocess.run([str(target), f"-max_total_time={max(1, int(seconds))}", "-timeout=10",
                          "-rss_limit_mb=2048", "-print_final_stats=1",
                          f"-artifact_prefix={target.parent}/", str(corpus)],
                         capture_output=True, text=True, timeout=seconds + 120)
    return run.returncode, run.stderr


@pytest.mark.parametrize("module", sorted(catalogue.MODULES))
def test_fuzz(tmp_path, module):
    # the module's own source: each needs no other (and the whole library, built
    # with the fuzzer's instrumentation eleven times, took a minute of make test)
    target = _build(tmp_path, module, programs.fuzz_source(module),
                    sources=[firmware.GENERATED_C / f"rbm_{module}.c"])
    corpus = tmp_path / "corpus"
    seeds = programs.seed_corpus(module, corpus)
    rc, log = _fuzz(target, corpus, SECONDS / len(catalogue.MODULES))
    assert rc == 0, log[-4000:]
    stats = dict(re.findall(r"stat::(\w+):\s+(\d+)", log))
    seconds = re.search(r"Done \d+ runs in (\d+) second", log)
    edges = re.findall(r"cov: (\d+)", log)
    harness.SUMMARY["fuzzing"].append(
        f"{module}: {int(stats['number_of_executed_units']):,} executions in "
        f"{seconds.group(1) if seconds else '?'} s, {int(stats['average_exec_per_sec']):,}/s, "
        f"{seeds} seeds, {stats['new_units_added']} new inputs kept, "
        f"{edges[-1] if edges else '?'} edges covered, "
        f"peak RSS {stats['peak_rss_mb']} MB: no finding")


@pytest.mark.parametrize("claim", ["finite", "non-finite"])
def test_fuzzer_finds_a_false_claim(tmp_path, claim):
    """The target itself, given a false contract, must report it: that exp
    is finite for any finite input (it overflows beyond 1e152), or that vee
    reads all of W (a NaN in W[0] leaves its outputs finite)."""
    if claim == "finite":
        source = programs.fuzz_source("so3", claims={"so3_exp": float("inf")})
        report = r"rbm_so3_exp(_f)?: finite input within any magnitude gave a non-finite output"
    else:
        source = programs.fuzz_source("so3", read_all={"so3_vee"})
        report = r"rbm_so3_vee(_f)?: a NaN or infinite input gave finite outputs"
    target = _build(tmp_path, "so3", source)
    corpus = tmp_path / "corpus"
    programs.seed_corpus("so3", corpus)
    rc, log = _fuzz(target, corpus, 30)
    assert rc != 0 and re.search(report, log), log[-3000:]


def test_target_checks_status_codes(tmp_path, monkeypatch):
    """For a function that returns a status (none does in SO(3) yet): a code
    the catalogue does not list is reported.  The C is a stub that returns
    2 when v[0] > 1; the catalogue lists only 1."""
    import types
    import sympy as sp
    from derive.catalogue.spec import Function, returned, vector
    from derive.codegen.c import signature
    from derive.geometry.series import PRECISIONS
    f = Function("demo_unit", "demo", lambda v: (v[0], v[1], v[2], sp.Integer(0)),
                 (vector("v", 3),), (vector("u", 3), returned("status", "int")),
                 bad_input="any", codes=((1, "v is zero"),))
    monkeypatch.setattr(catalogue, "MODULES", {"demo": types.SimpleNamespace(FUNCTIONS=(f,))})
    (tmp_path / "rbm_demo.h").write_text("".join(signature(f, "rbm_", p) + ";\n"
                                                 for p in PRECISIONS))
    stub = tmp_path / "demo.c"
    stub.write_text('#include "rbm_demo.h"\n' + "".join(
        signature(f, "rbm_", p) + " { int k; for (k = 0; k < 3; ++k) u[k] = v[k];"
        " return v[0] > 1 ? 2 : 0; }\n" for p in PRECISIONS))
    target = _build(tmp_path, "demo", programs.fuzz_source("demo"), tmp_path, [stub])
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    rc, log = _fuzz(target, corpus, 30)
    assert rc != 0 and "returned 2, not a documented status" in log, log[-3000:]
