"""The generated test program (tests/programs.py: every function, double and
float, on the first vectors of each band) on the host, on an emulated
Cortex-M4F (hard float) and on an emulated Cortex-M0 (soft float), both
built with arm-none-eabi-gcc -Os -ffp-contract=off and run under QEMU with
semihosting.

Budget: each output entry within ULP_BUDGET units in the last place of
max(|a|, |b|, 1) of the host's (the embedded newlib's sin, cos and atan may
differ from glibc's by an ulp, and a cancellation can turn that into many
ulps of a small entry, but not into more than a few of 1); and every entry
within the bound of the oracle tests (1e-14 double, 2e-6 float).
"""
import numpy as np
import pytest

import firmware
import harness
import programs
from cases import CASES, bound, error

from derive.geometry.series import PRECISIONS

ULP_BUDGET = 4          # 16 for the Jacobians, whose closed forms beyond |w| = 3.2 cancel more
PLATFORMS = ("host",) + tuple(t.name for t in firmware.TARGETS)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """platform -> stdout of the vectors program (None where it cannot run)."""
    work = tmp_path_factory.mktemp("vectors")
    found = {"host": firmware.run_vectors(None, work)}
    for target in firmware.TARGETS:
        absent = firmware.missing(firmware.ARM_GCC, firmware.QEMU)
        found[target.name] = None if absent else firmware.run_vectors(target, work)
    return found


@pytest.fixture(scope="module")
def outputs(runs):
    """platform -> (C function, sample) -> output bits (None where it cannot run)."""
    return {k: None if v is None else programs.parse_vectors(v) for k, v in runs.items()}


@pytest.mark.parametrize("platform", PLATFORMS[1:])
def test_stack_is_measured(outputs, runs, platform):
    """The painted stack shows every function (and libm) on the target."""
    _get(outputs, platform)
    used = programs.parse_stack(runs[platform])
    assert {n for _, _, n, _ in _variants()} <= used.keys() and used["rbm_so3_exp"] > 0
    worst = max((n for n in used if n.startswith("rbm_")), key=used.get)
    harness.SUMMARY["stack used under QEMU (bytes, libm included)"].append(
        f"{platform}: worst {worst} {used[worst]}; exp {used['rbm_so3_exp']}, exp_f "
        f"{used['rbm_so3_exp_f']}; sinf on a huge argument {used['sinf']}")


def _get(outputs, platform):
    if outputs[platform] is None:
        firmware.unavailable(firmware.missing(firmware.ARM_GCC, firmware.QEMU))
    return outputs[platform]


def _variants():
    for f in harness.functions():
        for p in PRECISIONS:
            yield f, p.name, "rbm_" + f.name + p.suffix, programs.entry_types(f, p)


@pytest.mark.parametrize("platform", PLATFORMS[1:])
def test_same_results_as_the_host(outputs, platform):
    got, host = _get(outputs, platform), outputs["host"]
    assert got.keys() == host.keys()
    identical, worst, total = 0, {}, 0
    for f, precision, name, ctypes in _variants():
        i = 0
        while (name, i) in host:
            assert len(host[(name, i)]) == len(got[(name, i)]) == len(ctypes), (name, i)
            # outputs that scale with the inputs: ulps of their largest entry, as
            # their accuracy is measured (tests/cases.py, `relative`)
            largest = max([abs(programs.from_bits(a, c)) for a, c in zip(host[(name, i)], ctypes)
                           if c != "int"] + [1.0]) if CASES[f.name].relative else 1.0
            for a, b, ctype in zip(host[(name, i)], got[(name, i)], ctypes):
                assert ctype != "int" or a == b, (name, i, "status differs")
                x, y = programs.from_bits(a, ctype), programs.from_bits(b, ctype)
                unit = 1.0 if ctype == "int" else float(np.spacing(np.array(
                    max(abs(x), abs(y), largest), dtype=harness.DTYPE[ctype])))
                ulps = 0.0 if a == b else abs(x - y) / unit
                identical += a == b
                total += 1
                worst[precision] = max(worst.get(precision, 0.0), ulps)
                budget = ULP_BUDGET * (4 if CASES[f.name].bound else 1)     # Jacobians
                assert ulps <= budget, (name, i, x, y, ulps)
            i += 1
    harness.SUMMARY["QEMU against the host"].append(
        f"{platform}: {identical} of {total} output entries bit-identical; worst "
        + ", ".join(f"{p} {u:.2g} ulp" for p, u in sorted(worst.items())))


@pytest.mark.parametrize("platform", PLATFORMS[1:])
def test_against_oracle(outputs, platform):
    got = _get(outputs, platform)
    for f, precision, name, ctypes in _variants():
        for i, inputs in enumerate(programs.inputs_of(f.name, precision)):
            assert len(got[(name, i)]) == len(ctypes), (name, i)
            values = [programs.from_bits(b, c) for b, c in zip(got[(name, i)], ctypes)]
            err = error(f.name, precision, inputs, np.array(values))
            assert err <= bound(f.name, precision), (name, i, err)
