"""rbm_casadi beside the CasADi Lie-group libraries a user would pick instead
(cyecca 0.3, liecasadi 0.0.7) and beside the textbook formulas of
bench/run.py (textbook_casadi).  Run as `.venv/bin/python bench/casadi_peers.py`.

It prints, for each implementation that is installed:
  (a) the size of the SX graphs of so3_exp, so3_log, se3_exp and se3_log
      (n_instructions() / n_nodes() of an SX Function with one matrix or
      vector input and output, as in rbm);
  (b) value, gradient and Hessian errors (max abs entry) against the mpmath
      oracle (tests/oracle.py, tests/oracle_se3.py; derivatives by central
      differences at 60 digits) of exp(u) and of u -> log(exp(u)), at
      θ = 0, 1e-8, 1e-6, 1e-4, 1, π − 1e-6 along a fixed axis; for SE(3)
      u = (v, θ n) with a fixed v;
  (c) the error of log near π and at π: R (or T) = exp of a rotation vector
      of angle π − 1e-6 and exactly π, computed at 50 digits and rounded to
      double; at π either sign of the rotation is accepted.
"NaN" means some entry of the result is NaN.

Every peer is wrapped into rbm's conventions: rotation vector w (3), 3x3 R,
twist xi = (v, w) (linear part first), 4x4 T = [[R, t], [0, 0, 0, 1]];
errors are taken over the row-major entries.  How each peer's own storage
maps onto them is in CONVENTIONS below.  A peer that is not installed is
skipped with the reason; rbm and textbook always print.
"""
from __future__ import annotations

import functools
import math
import sys
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import casadi as ca
import numpy as np
from mpmath import mp, mpf

ROOT = Path(__file__).resolve().parent.parent
for _p in (ROOT, ROOT / "tests", ROOT / "bench"):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))
import oracle  # noqa: E402
import oracle_se3  # noqa: E402

FUNCTIONS = ("so3_exp", "so3_log", "se3_exp", "se3_log")
AXIS = np.array([2.0, -3.0, 6.0]) / 7.0          # the axis of bench/run.py's casadi_rows
AXIS_MP = [mpf(2) / 7, mpf(-3) / 7, mpf(6) / 7]    # the same axis, exactly unit
V_LIN = np.array([0.3, -0.5, 0.8])               # linear part of the SE(3) probes
THETAS = (0.0, 1e-8, 1e-6, 1e-4, 1.0, math.pi - 1e-6)
THETA_NAMES = ("0", "1e-8", "1e-6", "1e-4", "1", "pi - 1e-6")
KINDS = ("so3_exp", "so3_log(exp)", "se3_exp", "se3_log(exp)")
WHERE = ("pi - 1e-6", "pi")
PINS = {"cyecca": "0.3.0", "cyecca_quat": "0.3.0", "liecasadi": "0.0.7"}

CONVENTIONS = {
    "rbm": "rbm_casadi.NAME directly (3x3 R, 4x4 T, xi = (v, w)).",
    "textbook": "bench/run.py textbook_casadi(): Rodrigues' exp and the acos log, each "
                "with a θ < 1e-8 branch, no near-π branch; SO(3) only (no SE(3) there).",
    "cyecca": "matrix storage: SO3Dcm, whose parameter is R.reshape((9, 1)), i.e. R "
              "column-major, and SE3LieGroup(SO3=SO3Dcm), parameter (t, R column-major); its "
              "algebra se3 is (v, w), linear first, as rbm.  exp = G.exp(algebra.elem(u))"
              ".to_Matrix(); log = G.log(G.from_Matrix(R)).param for SO(3), and for SE(3) "
              "(whose from_Matrix is not implemented) G.elem(vertcat(t, SO3Dcm.from_Matrix(R)"
              ".param)).log().param.",
    "cyecca_quat": "as cyecca, with the quaternion groups it ships, SO3Quat and SE3Quat "
                   "(q = (w, x, y, z), scalar first); R <-> q by SO3Quat.to_Matrix / "
                   "from_Matrix.",
    "liecasadi": "quaternions stored (x, y, z, w); SO3Tangent(w).exp().as_matrix(), "
                 "SO3.from_matrix(R).log().vec; SE3 is (pos, xyzw) and SE3Tangent is (v, w), "
                 "linear first, as rbm: SE3Tangent(xi).exp().as_matrix(), "
                 "SE3.from_matrix(T).log().vec.",
}


@dataclass
class Impl:
    """One implementation: its four functions on SX (or DM) in rbm's conventions."""
    name: str
    fns: dict
    version: str = ""


# ------------------------------------------------------------- the four implementations
def _rbm():
    import rbm_casadi
    try:
        version = metadata.version("rbm")
    except metadata.PackageNotFoundError:
        version = "(checkout)"
    return ({n: getattr(rbm_casadi, n) for n in FUNCTIONS},
            f"{version}, casadi {metadata.version('casadi')}")


def _textbook():
    import run
    return run.textbook_casadi(), ""      # so3_exp and so3_log only


def _cyecca():
    from cyecca import lie
    from cyecca.lie.group_se3 import SE3LieGroup
    so3, se3, SO3Dcm = lie.so3, lie.se3, lie.SO3Dcm
    SE3Dcm = SE3LieGroup(SO3=SO3Dcm)

    def se3_log(T):
        R = SO3Dcm.from_Matrix(T[0:3, 0:3]).param
        return SE3Dcm.elem(ca.vertcat(T[0:3, 3], R)).log().param

    return {"so3_exp": lambda w: SO3Dcm.exp(so3.elem(w)).to_Matrix(),
            "so3_log": lambda R: SO3Dcm.log(SO3Dcm.from_Matrix(R)).param,
            "se3_exp": lambda xi: SE3Dcm.exp(se3.elem(xi)).to_Matrix(),
            "se3_log": se3_log}, metadata.version("cyecca")


def _cyecca_quat():
    from cyecca import lie
    so3, se3, SO3Quat, SE3Quat = lie.so3, lie.se3, lie.SO3Quat, lie.SE3Quat

    def se3_log(T):
        q = SO3Quat.from_Matrix(T[0:3, 0:3]).param
        return SE3Quat.elem(ca.vertcat(T[0:3, 3], q)).log().param

    return {"so3_exp": lambda w: SO3Quat.exp(so3.elem(w)).to_Matrix(),
            "so3_log": lambda R: SO3Quat.log(SO3Quat.from_Matrix(R)).param,
            "se3_exp": lambda xi: SE3Quat.exp(se3.elem(xi)).to_Matrix(),
            "se3_log": se3_log}, metadata.version("cyecca")


def _liecasadi():
    import liecasadi as lc
    return {"so3_exp": lambda w: lc.SO3Tangent(w).exp().as_matrix(),
            "so3_log": lambda R: lc.SO3.from_matrix(R).log().vec,
            "se3_exp": lambda xi: lc.SE3Tangent(xi).exp().as_matrix(),
            "se3_log": lambda T: lc.SE3.from_matrix(T).log().vec}, metadata.version("liecasadi")


LOADERS = {"rbm": _rbm, "textbook": _textbook, "cyecca": _cyecca, "cyecca_quat": _cyecca_quat,
           "liecasadi": _liecasadi}


def missing_reason(name, exc=None):
    """Why NAME is not there, for a skip message."""
    package = "cyecca" if name.startswith("cyecca") else name
    reason = f"{package} not installed" + (f" ({exc})" if exc else "")
    if package == "cyecca" and sys.version_info < (3, 12):
        reason += (f"; cyecca 0.3.0 requires Python >= 3.12 (and numpy < 2), this is Python "
                   f"{sys.version.split()[0]}, so pip finds no matching distribution")
    else:
        reason += f"; pip install {package}=={PINS.get(name, '')}".rstrip("=")
    return reason


def load(name):
    """Impl for NAME; raises ImportError (with the reason) if it is not installed."""
    try:
        fns, version = LOADERS[name]()
    except ImportError as exc:
        raise ImportError(missing_reason(name, exc)) from exc
    return Impl(name, fns, version)


# ------------------------------------------------------------------------ (a) SX size
SHAPES = {"so3_exp": (3, 1), "so3_log": (3, 3), "se3_exp": (6, 1), "se3_log": (4, 4)}


def sx_function(impl, name):
    """NAME of IMPL as an SX Function of one input."""
    x = ca.SX.sym("x", *SHAPES[name])
    return ca.Function(f"{impl.name}_{name}", [x], [impl.fns[name](x)])


def sx_size(impl, name):
    """(n_instructions, n_nodes) of NAME's SX graph."""
    f = sx_function(impl, name)
    return f.n_instructions(), f.n_nodes()


# ---------------------------------------------------------------- (b) derivatives
def _entries(m):
    """Row-major entries of an SX matrix, as a column."""
    return ca.vec(m.T)


def provides(impl, kind):
    """Whether IMPL has the functions KIND needs (the textbook formulas: SO(3) only)."""
    return f"{kind[:3]}_exp" in impl.fns and f"{kind[:3]}_log" in impl.fns


def _expr(impl, kind, u):
    group = kind[:3]
    exp, log = impl.fns[f"{group}_exp"], impl.fns[f"{group}_log"]
    return _entries(exp(u)) if kind.endswith("exp") else _entries(log(exp(u)))


_DERIVATIVES = {}


def _derivative_function(impl, kind):
    """u -> (value, Jacobian, Hessian of each entry) of KIND for IMPL, built once."""
    key = (impl.name, kind)
    if key not in _DERIVATIVES:
        u = ca.SX.sym("u", 3 if kind.startswith("so3") else 6)
        y = _expr(impl, kind, u)
        hess = [ca.hessian(y[k], u)[0] for k in range(y.shape[0])]
        _DERIVATIVES[key] = ca.Function("d", [u], [y, ca.jacobian(y, u)] + hess)
    return _DERIVATIVES[key]


def probe_point(kind, theta):
    """The double input u of KIND at angle THETA."""
    w = theta * AXIS
    return w if kind.startswith("so3") else np.concatenate([V_LIN, w])


def reference_function(kind):
    """The oracle's function of KIND (flat lists of mpf, row-major)."""
    return {"so3_exp": oracle.so3_exp,
            "so3_log(exp)": lambda u: oracle.so3_log(oracle.so3_exp(u)),
            "se3_exp": oracle_se3.se3_exp,
            "se3_log(exp)": lambda u: oracle_se3.se3_log(oracle_se3.se3_exp(u))}[kind]


def _floats(rows):
    return np.array([[float(v) for v in r] for r in rows])


@functools.cache
def reference_value(kind, theta):
    """The oracle's value at probe_point(kind, theta), rounded to double."""
    x = oracle.to_mp(probe_point(kind, theta))
    return np.array([float(v) for v in reference_function(kind)(x)])


@functools.cache
def reference(kind, theta):
    """(value, Jacobian, list of Hessians) of the oracle at probe_point(kind, theta)."""
    f = reference_function(kind)
    x = oracle.to_mp(probe_point(kind, theta))
    return (reference_value(kind, theta), _floats(oracle.jacobian(f, x)),
            [_floats(H) for H in oracle.hessian(f, x)])


def derivatives(impl, kind, theta):
    """(value, Jacobian, list of Hessians) of IMPL at probe_point(kind, theta)."""
    fun = _derivative_function(impl, kind)
    out = fun(ca.DM(probe_point(kind, theta)))
    return np.array(out[0]).ravel(), np.array(out[1]), [np.array(h) for h in out[2:]]


def _err(got, want):
    got, want = np.asarray(got, float), np.asarray(want, float)
    return math.nan if np.isnan(got).any() else float(np.max(np.abs(got - want)))


def derivative_errors(impl, kind, theta):
    """(value, gradient, Hessian) errors of IMPL against the oracle (max abs entry;
    NaN if any entry is NaN)."""
    got, want = derivatives(impl, kind, theta), reference(kind, theta)
    hess = [_err(g, w) for g, w in zip(got[2], want[2])]
    return (_err(got[0], want[0]), _err(got[1], want[1]),
            math.nan if any(math.isnan(h) for h in hess) else max(hess))


# ------------------------------------------------------------------ (c) log near π
def _rotation_vector(where):
    angle = mp.pi - mpf("1e-6") if where == "pi - 1e-6" else +mp.pi
    return [angle * a for a in AXIS_MP]


@functools.cache
def log_input(group, where):
    """(input rounded to double, list of accepted logs as float arrays)."""
    w = _rotation_vector(where)
    if group == "so3":
        X = oracle.so3_exp(w)
        Xd = np.reshape([float(v) for v in X], (3, 3))
        want = np.array([float(v) for v in oracle.so3_log(Xd)])
        return Xd, [want, -want] if where == "pi" else [want]
    X = oracle_se3.se3_exp(oracle.to_mp(V_LIN) + w)
    Xd = np.reshape([float(v) for v in X], (4, 4))
    xi = oracle_se3.se3_log(Xd)
    want = [np.array([float(v) for v in xi])]
    if where == "pi":                       # the other log: (V(-w)^-1 t, -w)
        w2 = [-x for x in xi[3:]]
        with mp.workdps(mp.dps + 10):
            V = oracle._M(oracle_se3.so3_jac_left_series(w2))
            v2 = mp.lu_solve(V, mp.matrix(oracle.to_mp(Xd[0:3, 3])))
            want.append(np.array([float(x) for x in list(v2) + w2]))
    return Xd, want


def log_error(impl, group, where):
    """Max abs entry error of IMPL's GROUP_log at the input of log_input (the best
    of the accepted logs at π); NaN if the result has a NaN."""
    X, wants = log_input(group, where)
    got = np.array(sx_function(impl, f"{group}_log")(ca.DM(X))).ravel()  # cyecca: SX only
    return min(_err(got, w) for w in wants)


# -------------------------------------------------------------------------- printing
def _fmt(x):
    if math.isnan(x):
        return "NaN"
    return "0" if x == 0 else f"{x:.1e}"


def main():
    impls, skipped = [], {}
    for name in LOADERS:
        try:
            impls.append(load(name))
        except ImportError as exc:
            skipped[name] = str(exc)
    print("CasADi Lie-group implementations in rbm's conventions (w, R, xi = (v, w), T):")
    for impl in impls:
        pin = PINS.get(impl.name)
        note = f" (pinned {pin})" if pin and impl.version != pin else ""
        version = f" {impl.version}" if impl.version else ""
        print(f"  {impl.name}{version}{note}: {CONVENTIONS[impl.name]}")
    for name, reason in skipped.items():
        print(f"  {name}: skipped: {reason}")

    names = [i.name for i in impls]
    print("\n(a) SX graph size, n_instructions / n_nodes ('-': not provided)")
    print(f"{'function':<10}" + "".join(f"{n:>14}" for n in names))
    for fn in FUNCTIONS:
        cells = ["{} / {}".format(*sx_size(i, fn)) if fn in i.fns else "-" for i in impls]
        print(f"{fn:<10}" + "".join(f"{c:>14}" for c in cells))

    n = "({}, {}, {})/7".format(*(round(7 * a) for a in AXIS))
    print(f"\n(b) value / gradient / Hessian error against the oracle (max abs entry), "
          f"u = θ n, n = {n}; SE(3): u = (v, θ n), v = {tuple(float(x) for x in V_LIN)}")
    width = 26
    for kind in KINDS:
        print(f"\n{kind:<12}" + "".join(f"{n:>{width}}" for n in names))
        for theta, tname in zip(THETAS, THETA_NAMES):
            cells = [" ".join(_fmt(e) for e in derivative_errors(i, kind, theta))
                     if provides(i, kind) else "-" for i in impls]
            print(f"  θ={tname:<9}" + "".join(f"{c:>{width}}" for c in cells))

    print("\n(c) error of log (max abs entry) at exp(θ n) rounded to double (SE(3): "
          "exp(v, θ n)); at θ = π either sign is accepted")
    print(f"{'function':<10}{'θ':>11}" + "".join(f"{n:>12}" for n in names))
    for group in ("so3", "se3"):
        for where in WHERE:
            cells = [_fmt(log_error(i, group, where)) if provides(i, group) else "-"
                     for i in impls]
            print(f"{group + '_log':<10}{where:>11}" + "".join(f"{c:>12}" for c in cells))


if __name__ == "__main__":
    main()
