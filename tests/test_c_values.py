"""The generated C (double and float) against the mpmath oracle, band by band,
for every function of the catalogue (tests/cases.py).

The oracle evaluates the exact inputs the C function receives (the doubles or
floats after rounding).  Where the answer is not unique — log of a rotation
by π: ω and −ω — either passes.  Where rounding makes the input itself
ambiguous (the rounded matrix is within a few ulps of a rotation by π, so
its angle may lie on either side of π), ω and −ω also both pass, and the
round trip exp(log R) = R is checked instead.  Where the problem is
ill-conditioned (Euler angles next to gimbal lock, the Cayley vector next
to π), the result is also checked by the rotation it rebuilds.
"""
import math
import re
import subprocess

import numpy as np
import pytest

import firmware
import harness
import oracle
import cases
from cases import CASES, EPS, bound, error, floats, samples
from harness import BOUND, record
from derive.geometry.series import DOUBLE, FLOAT

BANDED = [(name, band) for name in sorted(CASES) for band in CASES[name].bands]


def test_every_function_has_a_case():
    assert sorted(CASES) == sorted(f.name for f in harness.functions())


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name, band", BANDED)
def test_against_oracle(clib, name, band, precision):
    f = clib[(name, precision)]
    worst = 0.0
    for inputs in samples(name, band, precision):
        worst = max(worst, error(name, precision, inputs, f(*inputs)))
    record(name, precision, band, worst)
    assert worst <= bound(name, precision), f"{name} {precision} {band}: worst error {worst:.3g}"


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("band", ["near_pi", "pi"])
def test_log_round_trip_near_pi(clib, band, precision):
    """exp(log R) = R, whichever of ±ω log chose."""
    log = clib[("so3_log", precision)]
    for (R,) in samples("so3_log", band, precision):
        back = oracle.so3_exp(oracle.to_mp(log(R)))
        err = float(max(abs(a - b) for a, b in zip(back, oracle.to_mp(R))))
        assert err <= 2 * BOUND[precision], (band, err)


@pytest.mark.parametrize("precision", ["double", "float"])
def test_log_norm_at_most_pi(clib, precision):
    log = clib[("so3_log", precision)]
    for band in CASES["so3_log"].bands:
        for (R,) in samples("so3_log", band, precision):
            assert float(np.linalg.norm(log(R).astype(float))) <= math.pi + 4 * EPS[precision]


def _some_samples(name, precision):
    """A few samples of each band, so that every branch is reached."""
    for band in CASES[name].bands:
        yield from list(samples(name, band, precision))[:3]


def _call_into(f, inputs, out_arg, buffer):
    """Call f with output `out_arg` written into `buffer` (other outputs fresh)."""
    ptrs = [x[0] if a.passing == "value" else x.ctypes.data_as(f.ptr)
            for a, x in zip(f.spec.inputs, inputs)]
    outs = [a for a in f.spec.outputs if a.passing != "return"]
    extra = [buffer if a is out_arg else np.full(a.size, np.nan, f.dtype) for a in outs]
    f.fn(*ptrs, *[e.ctypes.data_as(f.ptr) for e in extra])
    return extra


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", sorted(CASES))
def test_outputs_may_alias_inputs(clib, name, precision):
    """Every output written over every input at least as large, e.g.
    rbm_so3_compose(A, B, A): the result is as if not aliased."""
    f = clib[(name, precision)]
    for sample in _some_samples(name, precision):
        inputs = [np.ascontiguousarray(x, f.dtype).ravel() for x in sample]
        expected = f(*inputs)
        expected = expected if isinstance(expected, list) else [expected]
        for k, out_arg in enumerate(a for a in f.spec.outputs if a.passing == "array"):
            for i, a in enumerate(f.spec.inputs):
                if a.passing != "array" or a.size < out_arg.size:
                    continue
                aliased = [x.copy() for x in inputs]
                _call_into(f, aliased, out_arg, aliased[i])
                assert np.array_equal(aliased[i][:out_arg.size], expected[k]), (out_arg.name,
                                                                               a.name)


def _flat(out):
    """All outputs of a call as one array."""
    return np.concatenate([np.ravel(o) for o in (out if isinstance(out, list) else [out])])


def _reads(name, precision):
    """Per input, per entry: read by the function (the header's contract)."""
    spec = next(f for f in harness.functions() if f.name == name)
    return spec.reads(DOUBLE if precision == "double" else FLOAT)


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_gives_non_finite_output(clib, name, precision, bad):
    """Any entry it reads NaN or ±Inf: some output is not finite, and
    nothing crashes; an entry it does not read changes nothing."""
    f = clib[(name, precision)]
    reads = _reads(name, precision)
    for sample in _some_samples(name, precision):
        inputs = [np.ascontiguousarray(x, f.dtype).ravel() for x in sample]
        for i, x in enumerate(inputs):
            for j in range(x.size):
                spoilt = [y.copy() for y in inputs]
                spoilt[i][j] = bad
                out = _flat(f(*spoilt))
                if reads[i][j]:
                    assert not np.all(np.isfinite(out)), (i, j, out)
                else:
                    assert np.array_equal(out, _flat(f(*inputs))), (i, j, "unread entry")


def test_vee_reads_only_three_entries(clib):
    W = np.arange(1.0, 10.0)                  # not skew
    assert list(clib[("so3_vee", "double")](W)) == [W[7], W[2], W[3]]


DOUBLE_INSTRUCTIONS = {"addsd", "subsd", "mulsd", "divsd", "sqrtsd", "cvtss2sd", "cvtsd2ss",
                       "comisd", "ucomisd", "maxsd", "minsd", "movsd", "andpd", "xorpd",
                       "orpd", "movapd", "unpcklpd"}


@pytest.mark.parametrize("source", [p.name for p in harness.sources() + [firmware.AMALGAMATION]
                                    if p.name != "rbm_version.c"])      # no float code there
def test_float_variants_never_touch_double(tmp_path, source):
    """In the x86-64 object of each module, the _f functions use no double
    instruction and call only float libm functions (sinf, not sin)."""
    obj = tmp_path / "module.o"
    subprocess.run(["gcc", *harness.CFLAGS, "-c", str(harness.GENERATED_C / source),
                    "-o", str(obj)], check=True)
    listing = subprocess.run(["objdump", "-dr", "--no-show-raw-insn", str(obj)],
                             capture_output=True, text=True, check=True).stdout
    function, bad = None, []
    for line in listing.splitlines():
        header = re.match(r"^[0-9a-f]+ <(\w+)>:$", line)
        if header:
            function = header.group(1)
            continue
        if not (function or "").endswith("_f"):
            continue
        call = re.search(r"R_X86_64_PLT32\s+(\w+)", line)
        if call and not call.group(1).endswith("f"):
            bad.append((function, call.group(1)))
        fields = line.split()
        if len(fields) >= 2 and fields[1] in DOUBLE_INSTRUCTIONS:
            bad.append((function, fields[1]))
    assert function is not None and not bad, bad


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("band", ["random", "small", "near_pi", "pi"])
def test_log_of_a_matrix_off_so3(clib, band, precision):
    """The header's contract: a matrix at distance ε from SO(3) gives the log
    of a nearby rotation, within a few ε: exp(log(R + εE)) is within 4 ε of
    R (E with entries in [-1, 1]; the round trip, as near π either of ±ω
    is right; measured: at most 2 ε)."""
    log = clib[("so3_log", precision)]
    rng = np.random.default_rng(7)
    for eps in ([1e-9, 1e-6, 1e-3] if precision == "double" else [1e-5, 1e-3]):
        for (R,) in samples("so3_log", band, precision):
            off = (R.astype(float) + eps * rng.uniform(-1, 1, size=9)).astype(R.dtype)
            back = oracle.so3_exp(oracle.to_mp(log(off)))
            err = float(max(abs(a - b) for a, b in zip(back, oracle.to_mp(R))))
            assert err <= 4 * eps + 2 * BOUND[precision], (eps, err)


EULER = sorted(n for n in CASES if n.startswith("rot_to_euler_"))


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name", EULER)
def test_euler_angles_rebuild_the_rotation(clib, name, precision):
    """In every band, gimbal lock included, the angles give back R to
    rounding: a2 completes a0 even where each alone is ill-conditioned."""
    seq = name[len("rot_to_euler_"):]
    f = clib[(name, precision)]
    worst = 0.0
    for band in CASES[name].bands:
        for (R,) in samples(name, band, precision):
            a, status = f(R)
            assert np.all(np.isfinite(a)), (band, a)
            back = getattr(oracle, f"euler_{seq}_to_rot")(oracle.to_mp(a))
            worst = max(worst, float(max(abs(x - y) for x, y in zip(back, oracle.to_mp(R)))))
    record(name + " rebuilt", precision, "all", worst)
    assert worst <= 2 * BOUND[precision], worst


@pytest.mark.parametrize("precision", ["double", "float"])
def test_cayley_vector_rebuilds_the_rotation(clib, precision):
    """Up to π (status 0), cayley_to_rot of the result gives back R; at π
    (status 1) the unit axis does, as a rotation by π."""
    f = clib[("rot_to_cayley", precision)]
    for band in CASES["rot_to_cayley"].bands:
        for (R,) in samples("rot_to_cayley", band, precision):
            b, status = f(R)
            assert np.all(np.isfinite(b)), (band, b)
            if status[0] == 0:
                back = oracle.cayley_to_rot(oracle.to_mp(b))
            else:
                back = oracle.axis_angle_to_rot(oracle.to_mp(b), oracle.mp.pi)
            err = float(max(abs(x - y) for x, y in zip(back, oracle.to_mp(R))))
            assert err <= 4 * BOUND[precision], (band, err, status)


def test_se3_dist_breaks_the_triangle_inequality(clib):
    """000 §4 calls d(M1, M2) = |log(M1⁻¹ M2)| a distance. On SO(3) it is one;
    on SE(3) the triangle inequality fails (docs/functions.md, "Where the seed
    text is wrong"): with X a translation by 10 along x and Y a rotation by
    3 rad about z, d(I, X) = 10 and d(X, XY) = 3, but d(I, XY) = 15.33."""
    dist = clib[("se3_dist", "double")]
    mp = oracle.mp
    theta = mp.mpf(3)
    c, s = float(mp.cos(theta)), float(mp.sin(theta))
    identity = np.eye(4).ravel()
    X = np.array([1, 0, 0, 10, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], float)
    XY = np.array([c, -s, 0, 10, s, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], float)
    # log(XY) = (v, ω): ω = (0, 0, 3), v = V⁻¹ t, V = I + (1 - cos θ)/θ² W + (θ - sin θ)/θ³ W²
    W = mp.matrix([[0, -theta, 0], [theta, 0, 0], [0, 0, 0]])
    V = mp.eye(3) + (1 - mp.cos(theta)) / theta ** 2 * W + (theta - mp.sin(theta)) / theta ** 3 * W * W
    v = mp.lu_solve(V, mp.matrix([10, 0, 0]))
    exact = float(mp.sqrt(theta ** 2 + sum(x ** 2 for x in v)))

    def d(a, b):
        return float(np.asarray(dist(a, b), float).ravel()[0])
    assert abs(d(identity, X) - 10) <= 1e-13 and abs(d(X, XY) - 3) <= 1e-13
    assert abs(d(identity, XY) - exact) <= 1e-13 and abs(exact - 15.33) < 0.005
    assert d(identity, XY) > d(identity, X) + d(X, XY)               # not a metric


@pytest.mark.parametrize("precision", ["double", "float"])
def test_se3_product_dist_is_a_metric(clib, precision):
    """se3_product_dist keeps the triangle inequality where se3_dist breaks
    it (000 §4's example above: sqrt(9 l^2 + 100) <= 10 + 3 l) and on random
    triples of transforms with lengths from 1e-2 to 1e2, within rounding; it
    is symmetric and left-invariant, and 0 at T1 = T2."""
    f = clib[("se3_product_dist", precision)]
    dtype, slack = f.dtype, 4 * cases.EPS[precision]
    rng = np.random.default_rng(5)

    def d(a, b, length):
        return float(np.asarray(f(a, b, np.array([length])), float).ravel()[0])
    c, s = math.cos(3.0), math.sin(3.0)
    X = np.array([1, 0, 0, 10, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], dtype)
    XY = np.array([c, -s, 0, 10, s, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], dtype)
    identity = np.eye(4, dtype=dtype).ravel()
    for length in (0.1, 1.0, 2.0, 10.0):
        assert abs(d(identity, XY, length) - math.hypot(3 * length, 10)) <= 1e3 * slack
        assert d(identity, XY, length) <= d(identity, X, length) + d(X, XY, length)
    for _ in range(200):
        A, B, C, T = (cases.transform(rng, "random", dtype) for _ in range(4))
        length = 10 ** rng.uniform(-2, 2)
        ab, bc, ac = d(A, B, length), d(B, C, length), d(A, C, length)
        assert ac <= (ab + bc) * (1 + slack)
        assert abs(ab - d(B, A, length)) <= slack * ab
        TA, TB = (np.asarray(cases.floats(cases.se3.se3_compose(cases.oracle.to_mp(T),
                                                                 cases.oracle.to_mp(M)), dtype))
                  for M in (A, B))
        assert abs(d(TA, TB, length) - ab) <= 64 * slack * max(1, ab)
        assert d(A, A, length) == 0


def _degenerate():
    """Inputs with no regular result and what the header documents for them."""
    I = [1.0, 0, 0, 0, 1, 0, 0, 0, 1]
    p = [0.25, -0.5, 2.0]
    half_turn = [float(x) for x in oracle.so3_exp([0.0, 0.0, math.pi])]
    cases = [("quat_to_rot", ([0.0] * 4,), I), ("quat_to_rot", ([1e-160, 0, 0, 0],), I),
             ("quat_act", ([0.0] * 4, p), p), ("quat_log", ([0.0] * 4,), [0, 0, 0]),
             ("quat_normalize", ([0.0] * 4,), [1, 0, 0, 0, 1]),
             ("quat_slerp", ([0.5, 0.5, -0.5, 0.5], [0.0] * 4, [0.3]), [0.5, 0.5, -0.5, 0.5]),
             ("axis_angle_to_rot", ([0.0] * 3, [1.2]), I + [1]),
             ("rot_to_axis_angle", (I,), [1, 0, 0, 0]),
             ("rot_to_cayley", (half_turn,), [0, 0, 1, 1])]
    for seq in oracle.EULER_SEQUENCES:
        proper = seq[0] == seq[2]
        a = [0.7, 0.0 if proper else math.pi / 2, 0.0]
        R = floats(getattr(oracle, f"euler_{seq}_to_rot")(a))
        cases.append((f"rot_to_euler_{seq}", (R,), a + [1]))
    return cases


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("name, inputs, want", _degenerate(),
                         ids=[f"{c[0]}-{i}" for i, c in enumerate(_degenerate())])
def test_documented_results_of_degenerate_input(clib, name, inputs, want, precision):
    """A zero quaternion or axis, the identity for the axis-angle, a rotation
    by π for the Cayley vector, gimbal lock: the documented result and status."""
    f = clib[(name, precision)]
    got = f(*[np.asarray(x, dtype=f.dtype) for x in inputs])
    got = _flat(got).astype(float)
    tol = 8 * EPS[precision]
    assert np.allclose(got, want, rtol=0, atol=tol), (got, want)


@pytest.mark.parametrize("precision", ["double", "float"])
def test_screw_of_the_identity(clib, precision):
    """se3_to_screw(I) and twist_to_screw(0): status 2 and the documented
    outputs of the oracle (the band samples meet status 0 and 1 only)."""
    import oracle_lines
    import rbm_casadi
    inputs = {"se3_to_screw": np.eye(4).ravel(), "twist_to_screw": np.zeros(6)}
    for name, x in inputs.items():
        want = [float(v) for v in getattr(oracle_lines, name)(oracle.to_mp(x))]
        got = np.concatenate([np.ravel(g) for g in clib[(name, precision)](x)])
        assert list(got) == want, (name, precision)
        out = getattr(rbm_casadi, name)(x.reshape(4, 4) if x.size == 16 else x)
        assert [float(v) for o in out for v in np.ravel(np.array(o))] == want, name


@pytest.mark.parametrize("precision", ["double", "float"])
def test_lines_through_points_of_one_line_coincide(clib, precision):
    """Two lines built by line_from_points from points of one line on either
    side of its point c closest to the origin, up to 100 |c| from it (|c|
    from 1e-3 to 1e3), are coincident for line_common_normal (status 2), not
    parallel: their rounding (about u times the points' distance) is inside
    its tolerance."""
    rng = np.random.default_rng(11)
    through, normal = clib[("line_from_points", precision)], clib[("line_common_normal", precision)]
    dtype = through.dtype
    for _ in range(300):
        s = rng.normal(size=3)
        s /= np.linalg.norm(s)
        c = rng.normal(size=3)
        c -= c.dot(s) * s
        c *= 10 ** rng.uniform(-3, 3) / np.linalg.norm(c)
        spread = 10 ** rng.uniform(0, 2) * np.linalg.norm(c)
        points = [(c + side * spread * rng.uniform(0.5, 1) * s).astype(dtype)
                  for side in [*rng.permutation([-1, 1]), *rng.permutation([-1, 1])]]
        L1, status1 = through(*points[:2])
        L2, status2 = through(*points[2:])
        assert status1[0] == status2[0] == 0
        assert normal(L1, L2)[-1][0] == 2, (c, s, points)
