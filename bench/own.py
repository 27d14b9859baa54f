"""make bench: the two examples of rbm-derive beside SymForce's generated C++
of the same functions, in one table:

(a) the between factor r = log(Z^-1 Ti^-1 Tj) of examples/between_factor.py,
    with dr_dTi and dr_dTj (6x6);
(b) the reprojection residual e = pi(K, T^-1 p) - uv of examples/reprojection.py,
    with de_dT (2x6) and de_dp (2x3).

SymForce's side is bench/peers/gen_symforce_own.py: Pose3_SE3, SymForce's SE(3),
whose tangent is (w, v) with the retraction T exp(d): our group and our right
perturbation with the halves swapped, so its residual and Jacobians are ours
after the permutation (v, w) <-> (w, v); its poses are its storage vectors
(quaternion x, y, z, w, then the position).  Rows:

  rbm            the generated C (double), 4x4 row-major poses; Jacobians
                 computed, then both Jacobian pointers NULL;
  SymForce       the generated C++ on its storage: the function with Jacobians
                 (then the same function with nullptr Jacobians: SymForce
                 computes its intermediate terms before it looks at the
                 pointers) and the function without Jacobians;
  SymForce, 4x4  the function with Jacobians behind our interface: 4x4 row-major
                 poses to quaternions by Eigen (as sym::Rot3::FromRotationMatrix),
                 the results permuted to (v, w), row-major;
  sf.Pose3       SymForce's usual pose (tangent SO(3) x R3, translation perturbed
                 in the world frame): for (a) Pose3.local_coordinates, another
                 residual (the SO(3) log and the translation difference, not
                 the SE(3) log), counted only; for (b) the same residual with
                 the translation columns in the world frame (ours = theirs . R).

Columns: instructions per call counted by callgrind (loop and call overhead
included, as in bench/run.py) on 64 inputs cycled, the relative rotation
Z^-1 Ti^-1 Tj (a) or the camera rotation (b) of angle uniform in [0, pi)
('random') or log-uniform in [1e-6, 1e-1] ('small'); ns per call (median of
15 runs); rbm's count over the row's (with both Jacobians; NULL against the rows
without), the target being 0.6 against SymForce's with both on its storage; the largest
relative error (max-norm of the error / max-norm of the reference) of the
value and of the Jacobians over 6 inputs at each angle, against central
differences (step 1e-20) of a 50-digit mpmath implementation written here from
the math (SE(3) log by the rotation log and V^-1), each implementation at its
own rounded inputs made rigid at 50 digits; and the generation time: the wall
seconds of `rbm-derive EXAMPLE.py` (Python start included) and SymForce's seconds
for that function (Codegen.function, the Jacobians, generate_function; imports
not included).  Same compilers and flags as bench/run.py: gcc for the C, g++
for SymForce (-DEIGEN_MAX_STATIC_ALIGN_BYTES=0 as well, so that the harness's
arrays may be passed as Eigen matrices: it changes no arithmetic).

SymForce missing (its package, Eigen or g++): its rows are skipped with the
reason.  `python bench/own.py` runs it alone (about 15 s)."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

import jinja2
import numpy as np
from mpmath import mp, mpf

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT / "bench"), str(ROOT), str(ROOT / "tests")]
import peers  # noqa: E402
import run  # noqa: E402

EXAMPLES = {"between_factor": ROOT / "examples" / "between_factor.py",
            "reprojection": ROOT / "examples" / "reprojection.py"}
GEN = ROOT / "bench" / "peers" / "gen_symforce_own.py"
K = 64
THETAS = (("1e-8", 1e-8), ("1e-4", 1e-4), ("pi-1e-6", None))     # None: pi - 1e-6, at 50 digits
ACCURACY_SAMPLES = 6
BANDS = {"between_factor": ("random", "small"), "reprojection": ("random", "small")}
P = (3, 4, 5, 0, 1, 2)           # (v, w) <-> (w, v)
mp.dps = 50
H = mpf("1e-20")                 # the central differences' step


# ------------------------------------------------------------------ doubles (inputs)
def hat(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def so3_exp(w):
    t = np.linalg.norm(w)
    W = hat(w)
    if t < 1e-6:
        return np.eye(3) + W + W @ W / 2
    return np.eye(3) + np.sin(t) / t * W + (1 - np.cos(t)) / t**2 * (W @ W)


def se3_exp(xi):
    """4x4 of the twist (v, w), in double (for the benchmark's inputs)."""
    v, w = np.asarray(xi[:3], float), np.asarray(xi[3:], float)
    t, W = np.linalg.norm(w), hat(w)
    if t < 1e-6:
        V = np.eye(3) + W / 2 + W @ W / 6
    else:
        V = np.eye(3) + (1 - np.cos(t)) / t**2 * W + (t - np.sin(t)) / t**3 * (W @ W)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = so3_exp(w), V @ v
    return T


def quat(R):
    """(x, y, z, w), w >= 0, of a rotation matrix (Shepperd), any number type."""
    tr = R[0][0] + R[1][1] + R[2][2]
    d = [R[0][0], R[1][1], R[2][2]]
    k = max(range(4), key=lambda i: tr if i == 3 else d[i])
    sqrt = mp.sqrt if isinstance(tr, mp.mpf) else np.sqrt
    if k == 3:
        s = sqrt(1 + tr) * 2
        q = [(R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s, s / 4]
    else:
        i, j, m = k, (k + 1) % 3, (k + 2) % 3
        s = sqrt(1 + R[i][i] - R[j][j] - R[m][m]) * 2
        q = [0, 0, 0, (R[m][j] - R[j][m]) / s]
        q[i], q[j], q[m] = s / 4, (R[j][i] + R[i][j]) / s, (R[m][i] + R[i][m]) / s
    return q if q[3] >= 0 else [-c for c in q]


def storage(T):
    """SymForce's storage of a 4x4 pose: quaternion (x, y, z, w), then t."""
    return np.array([*quat(T[:3, :3]), *T[:3, 3]])


def rotvec(rng, band):
    n = rng.normal(size=3)
    n /= np.linalg.norm(n)
    return n * {"random": rng.uniform(0, np.pi), "small": 10 ** rng.uniform(-6, -1)}[band]


def pose(rng, band="random"):
    return se3_exp(np.concatenate([rng.uniform(-2, 2, 3), rotvec(rng, band)]))


def between_inputs(rng, band):
    Z, Ti = pose(rng), pose(rng)
    Tj = Ti @ Z @ se3_exp(np.concatenate([rng.uniform(-1, 1, 3), rotvec(rng, band)]))
    return Z, Ti, Tj


def in_front(rng):
    return np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(2, 6)])


def intrinsics(rng):
    return np.array([rng.uniform(400, 600), rng.uniform(400, 600), rng.uniform(300, 340),
                     rng.uniform(220, 260)])


def reprojection_inputs(rng, band):
    T = pose(rng, band)
    x, Kc = in_front(rng), intrinsics(rng)
    p = T[:3, :3] @ x + T[:3, 3]
    uv = np.array([Kc[0] * x[0] / x[2] + Kc[2], Kc[1] * x[1] / x[2] + Kc[3]]) + rng.normal(0, 2, 2)
    return T, p, Kc, uv


# ------------------------------------------------------------------ the 50-digit reference
# Poses are (R, t): R a 3x3 list of mpf rows, t a list of 3 mpf.
def m_mul(A, B):
    return [[mp.fsum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def m_vec(A, x):
    return [mp.fsum(A[i][k] * x[k] for k in range(3)) for i in range(3)]


def m_t(A):
    return [[A[j][i] for j in range(3)] for i in range(3)]


def m_add(*terms):               # terms: (coefficient, matrix)
    return [[mp.fsum(c * M[i][j] for c, M in terms) for j in range(3)] for i in range(3)]


EYE = [[mpf(int(i == j)) for j in range(3)] for i in range(3)]


def mp_hat(w):
    z = mpf(0)
    return [[z, -w[2], w[1]], [w[2], z, -w[0]], [-w[1], w[0], z]]


def compose(A, B):
    return m_mul(A[0], B[0]), [a + b for a, b in zip(m_vec(A[0], B[1]), A[1])]


def inverse(A):
    Rt = m_t(A[0])
    return Rt, [-c for c in m_vec(Rt, A[1])]


def mp_exp(xi):
    """SE(3) exp of the twist (v, w) at 50 digits; series when |w| < 1e-6
    (for the differences' steps: terms to w^3, their error below 1e-60)."""
    v, w = list(xi[:3]), list(xi[3:])
    t2 = mp.fsum(c * c for c in w)
    W = mp_hat(w)
    W2 = m_mul(W, W)
    if t2 < mpf("1e-12"):
        W3 = m_mul(W2, W)
        R = m_add((1, EYE), (1, W), (mpf(1) / 2, W2), (mpf(1) / 6, W3))
        V = m_add((1, EYE), (mpf(1) / 2, W), (mpf(1) / 6, W2), (mpf(1) / 24, W3))
    else:
        t = mp.sqrt(t2)
        R = m_add((1, EYE), (mp.sin(t) / t, W), ((1 - mp.cos(t)) / t2, W2))
        V = m_add((1, EYE), ((1 - mp.cos(t)) / t2, W), ((t - mp.sin(t)) / (t2 * t), W2))
    return R, m_vec(V, v)


def mp_log(A):
    """SE(3) log (v, w), |w| <= pi: the rotation log, then v = V^-1 t."""
    R, t = A
    c = (R[0][0] + R[1][1] + R[2][2] - 1) / 2
    s = [(R[2][1] - R[1][2]) / 2, (R[0][2] - R[2][0]) / 2, (R[1][0] - R[0][1]) / 2]
    sn = mp.sqrt(mp.fsum(x * x for x in s))
    theta = mp.atan2(sn, c)
    w = [theta / sn * x for x in s]
    W = mp_hat(w)
    half = theta / 2
    Vinv = m_add((1, EYE), (mpf(-1) / 2, W), ((1 - half * mp.cot(half)) / theta**2, m_mul(W, W)))
    return m_vec(Vinv, t) + w


def rigid(R):
    """The nearest rotation (Newton's iteration of the polar factor): for a
    matrix of rounded entries."""
    for _ in range(3):
        R = m_add((mpf(3) / 2, R), (mpf(-1) / 2, m_mul(m_mul(R, m_t(R)), R)))
    return R


def from_matrix(T):
    """A 4x4 of doubles as a rigid pose at 50 digits."""
    return rigid([[mpf(float(T[i][j])) for j in range(3)] for i in range(3)]), \
        [mpf(float(T[i][3])) for i in range(3)]


def from_storage(s):
    """SymForce's storage (doubles) as a rigid pose at 50 digits: the quaternion normalized."""
    q = [mpf(float(c)) for c in s[:4]]
    n = mp.sqrt(mp.fsum(c * c for c in q))
    x, y, z, w = (c / n for c in q)
    R = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return R, [mpf(float(c)) for c in s[4:]]


def to_matrix(A):
    return np.array([[float(A[0][i][j]) for j in range(3)] + [float(A[1][i])] for i in range(3)]
                    + [[0.0, 0.0, 0.0, 1.0]])


def perturbed(A, k, h):
    d = [mpf(0)] * 6
    d[k] = h
    return compose(A, mp_exp(d))


def jacobian(f, args, which):
    """Central differences of f (a list of mpf) in the arguments which: a pose
    (index, 'pose') along T exp(d), d = (v, w), or a vector (index, 'vector')."""
    blocks = []
    for i, kind in which:
        cols = []
        for k in range(6 if kind == "pose" else len(args[i])):
            plus, minus = list(args), list(args)
            if kind == "pose":
                plus[i], minus[i] = perturbed(args[i], k, H), perturbed(args[i], k, -H)
            else:
                plus[i] = [c + (H if m == k else 0) for m, c in enumerate(args[i])]
                minus[i] = [c - (H if m == k else 0) for m, c in enumerate(args[i])]
            cols.append([(a - b) / (2 * H) for a, b in zip(f(*plus), f(*minus))])
        blocks.append(np.array([[float(c[r]) for c in cols] for r in range(len(cols[0]))]))
    return blocks


def ref_between(Z, Ti, Tj):
    return mp_log(compose(inverse(Z), compose(inverse(Ti), Tj)))


def ref_reprojection(T, p, Kc, uv):
    x = m_vec(m_t(T[0]), [a - b for a, b in zip(p, T[1])])
    return [Kc[0] * x[0] / x[2] + Kc[2] - uv[0], Kc[1] * x[1] / x[2] + Kc[3] - uv[1]]


def reference(name, args):
    """(value, Jacobians) at 50 digits, as doubles, in our conventions."""
    if name == "between_factor":
        f, which = ref_between, ((1, "pose"), (2, "pose"))
    else:
        f, which = ref_reprojection, ((0, "pose"), (1, "vector"))
    return np.array([float(c) for c in f(*args)]), jacobian(f, args, which)


def mp_pose(rng, theta):
    """A pose at 50 digits of rotation angle theta (None: pi - 1e-6)."""
    n = rng.normal(size=3)
    n = [mpf(float(c)) for c in n / np.linalg.norm(n)]
    nn = mp.sqrt(mp.fsum(c * c for c in n))
    angle = mp.pi - mpf("1e-6") if theta is None else mpf(theta)
    return mp_exp([mpf(float(c)) for c in rng.uniform(-1, 1, 3)] + [angle * c / nn for c in n])


def accuracy_cases(name, rng, theta):
    """Inputs at 50 digits: the relative pose (a) or the camera pose (b) of
    rotation angle theta; returned as (rbm's inputs, SymForce's inputs, extra
    vectors), doubles."""
    rand = lambda: mp_exp([mpf(float(c)) for c in  # noqa: E731
                           np.concatenate([rng.uniform(-2, 2, 3), rotvec(rng, "random")])])
    if name == "between_factor":
        Z, Ti = rand(), rand()
        Tj = compose(compose(Ti, Z), mp_pose(rng, theta))
        poses = [to_matrix(A) for A in (Z, Ti, Tj)]
        return poses, [storage_mp(A) for A in (Z, Ti, Tj)], []
    T = mp_pose(rng, theta)
    T = (T[0], [mpf(float(c)) for c in rng.uniform(-2, 2, 3)])
    x = [mpf(float(c)) for c in in_front(rng)]
    p = [a + b for a, b in zip(m_vec(T[0], x), T[1])]
    Kc = intrinsics(rng)
    e = ref_reprojection(T, p, [mpf(float(c)) for c in Kc], [mpf(0), mpf(0)])
    uv = np.array([float(c) for c in e]) + rng.normal(0, 2, 2)
    return [to_matrix(T)], [storage_mp(T)], [np.array([float(c) for c in p]), Kc, uv]


def storage_mp(A):
    return np.array([float(c) for c in quat(A[0])] + [float(c) for c in A[1]])


# ------------------------------------------------------------------ SymForce
WRAPPER = r"""// bench/own.py: SymForce's generated C++ (bench/peers/gen_symforce_own.py) behind
// C functions.  sf_*: on SymForce's storage, the outputs its own Eigen types
// (the Jacobians column-major, tangent (w, v)); sfw_*: behind rbm's interface.
#include <limits>

#include <Eigen/Geometry>

#include "between_factor.h"
#include "between_factor_pose3.h"
#include "between_factor_pose3_with_jacobians.h"
#include "between_factor_with_jacobians.h"
#include "reprojection.h"
#include "reprojection_pose3.h"
#include "reprojection_pose3_with_jacobians.h"
#include "reprojection_with_jacobians.h"

template <int R, int C = 1>
using M = Eigen::Matrix<double, R, C>;
using RowMat4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
static const double epsilon = 10 * std::numeric_limits<double>::epsilon();  // sym::kDefaultEpsilon

template <class T>
static const T &in(const double *p) { return *reinterpret_cast<const T *>(p); }
template <class T>
static T *out(double *p) { return reinterpret_cast<T *>(p); }     // NULL stays nullptr

extern "C" {
void sf_between_factor(const double Z[7], const double Ti[7], const double Tj[7], double r[6])
{
    sym::BetweenFactor<double>(in<M<7>>(Z), in<M<7>>(Ti), in<M<7>>(Tj), epsilon, out<M<6>>(r));
}

void sf_between_factor_jac(const double Z[7], const double Ti[7], const double Tj[7], double r[6],
                           double r_D_Ti[36], double r_D_Tj[36])
{
    sym::BetweenFactorWithJacobians<double>(in<M<7>>(Z), in<M<7>>(Ti), in<M<7>>(Tj), epsilon,
                                            out<M<6>>(r), out<M<6, 6>>(r_D_Ti),
                                            out<M<6, 6>>(r_D_Tj));
}

void sf3_between_factor(const double Z[7], const double Ti[7], const double Tj[7], double r[6])
{
    sym::BetweenFactorPose3<double>(in<M<7>>(Z), in<M<7>>(Ti), in<M<7>>(Tj), epsilon,
                                    out<M<6>>(r));
}

void sf3_between_factor_jac(const double Z[7], const double Ti[7], const double Tj[7],
                            double r[6], double r_D_Ti[36], double r_D_Tj[36])
{
    sym::BetweenFactorPose3WithJacobians<double>(in<M<7>>(Z), in<M<7>>(Ti), in<M<7>>(Tj), epsilon,
                                                 out<M<6>>(r), out<M<6, 6>>(r_D_Ti),
                                                 out<M<6, 6>>(r_D_Tj));
}

void sf_reprojection(const double T[7], const double p[3], const double K[4], const double uv[2],
                     double e[2])
{
    sym::Reprojection<double>(in<M<7>>(T), in<M<3>>(p), in<M<4>>(K), in<M<2>>(uv), out<M<2>>(e));
}

void sf_reprojection_jac(const double T[7], const double p[3], const double K[4],
                         const double uv[2], double e[2], double e_D_T[12], double e_D_p[6])
{
    sym::ReprojectionWithJacobians<double>(in<M<7>>(T), in<M<3>>(p), in<M<4>>(K), in<M<2>>(uv),
                                           out<M<2>>(e), out<M<2, 6>>(e_D_T), out<M<2, 3>>(e_D_p));
}

void sf3_reprojection(const double T[7], const double p[3], const double K[4], const double uv[2],
                      double e[2])
{
    sym::ReprojectionPose3<double>(in<M<7>>(T), in<M<3>>(p), in<M<4>>(K), in<M<2>>(uv),
                                   out<M<2>>(e));
}

void sf3_reprojection_jac(const double T[7], const double p[3], const double K[4],
                          const double uv[2], double e[2], double e_D_T[12], double e_D_p[6])
{
    sym::ReprojectionPose3WithJacobians<double>(in<M<7>>(T), in<M<3>>(p), in<M<4>>(K),
                                                in<M<2>>(uv), out<M<2>>(e), out<M<2, 6>>(e_D_T),
                                                out<M<2, 3>>(e_D_p));
}
}

// behind rbm's interface: 4x4 row-major in, (v, w) and row-major out
static M<7> pose(const double T[16])
{
    const Eigen::Map<const RowMat4> m(T);
    M<7> s;
    s << Eigen::Quaterniond(Eigen::Matrix3d(m.topLeftCorner<3, 3>())).coeffs(),
        m.topRightCorner<3, 1>();
    return s;
}

static const int P[6] = {3, 4, 5, 0, 1, 2};

extern "C" {
void sfw_between_factor(const double Z[16], const double Ti[16], const double Tj[16], double r[6],
                        double dr_dTi[36], double dr_dTj[36])
{
    M<6> rs;
    M<6, 6> a, b;
    sym::BetweenFactorWithJacobians<double>(pose(Z), pose(Ti), pose(Tj), epsilon, &rs,
                                            dr_dTi ? &a : nullptr, dr_dTj ? &b : nullptr);
    for (int i = 0; i < 6; i++) r[i] = rs(P[i]);
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            if (dr_dTi) dr_dTi[6 * i + j] = a(P[i], P[j]);
            if (dr_dTj) dr_dTj[6 * i + j] = b(P[i], P[j]);
        }
}

void sfw_reprojection(const double T[16], const double p[3], const double K[4], const double uv[2],
                      double e[2], double de_dT[12], double de_dp[6])
{
    M<2> es;
    M<2, 6> a;
    M<2, 3> b;
    sym::ReprojectionWithJacobians<double>(pose(T), in<M<3>>(p), in<M<4>>(K), in<M<2>>(uv), &es,
                                           de_dT ? &a : nullptr, de_dp ? &b : nullptr);
    e[0] = es(0);
    e[1] = es(1);
    for (int i = 0; i < 2; i++) {
        for (int j = 0; j < 6; j++)
            if (de_dT) de_dT[6 * i + j] = a(i, P[j]);
        for (int j = 0; j < 3; j++)
            if (de_dp) de_dp[3 * i + j] = b(i, j);
    }
}
}
"""

# (prefix, name) -> (input sizes, output sizes); SymForce's poses are 7-vectors
SIGNATURES = {
    "between_factor": ((("Z", 16), ("Ti", 16), ("Tj", 16)), (("r", 6), ("dr_dTi", 36), ("dr_dTj", 36))),
    "reprojection": ((("T", 16), ("p", 3), ("K", 4), ("uv", 2)), (("e", 2), ("de_dT", 12), ("de_dp", 6))),
}


def prototype(fname, ins, outs):
    return (f"void {fname}(" + ", ".join([f"const double {n}[{s}]" for n, s in ins]
                                         + [f"double {n}[{s}]" for n, s in outs]) + ")")


def symforce_missing() -> str | None:
    try:
        metadata.distribution("symforce")
    except metadata.PackageNotFoundError:
        return f"Python package symforce not installed ({peers.PIP} install -e '.[bench]')"
    if not (peers.EIGEN / "Eigen" / "Geometry").exists():
        return f"Eigen not found at {peers.EIGEN} (apt-get install libeigen3-dev)"
    if shutil.which("g++") is None:
        return "no g++"
    return None


def symforce_build(work: Path):
    """Generates SymForce's C++ (timed) and compiles the wrappers: (object,
    seconds per function, wall seconds of the generator, version, ops per function)."""
    out = work / "symforce"
    t = time.perf_counter()
    gen = subprocess.run([sys.executable, str(GEN), str(out)], capture_output=True, text=True)
    wall = time.perf_counter() - t
    if gen.returncode != 0:
        lines = (gen.stderr or gen.stdout).strip().splitlines() or ["(no output)"]
        raise RuntimeError(f"gen_symforce_own.py failed: {lines[-1]}")
    seconds = json.loads((out / "codegen_seconds.json").read_text())
    ops = {p.stem: int(m[1]) for p in out.glob("*.h")
           if (m := re.search(r"// Total ops: (\d+)", p.read_text()))}
    (work / "sf_own.cpp").write_text(WRAPPER)
    obj = work / "sf_own.o"
    subprocess.run(["g++", *peers.CXXFLAGS, "-DEIGEN_MAX_STATIC_ALIGN_BYTES=0",
                    f"-I{peers.EIGEN}", f"-I{out}", "-c", str(work / "sf_own.cpp"), "-o", str(obj)],
                   check=True)
    return obj, seconds, wall, metadata.version("symforce"), ops


# ------------------------------------------------------------------ rbm-derive
def rbm_derive_command():
    exe = Path(sys.executable).with_name("rbm-derive")
    if exe.exists():
        return [str(exe)]
    if shutil.which("rbm-derive"):
        return ["rbm-derive"]
    return [sys.executable, "-c", "import sys; from rbm_derive.generate import main; "
                                  "sys.exit(main())"]


def rbm_build(work: Path):
    """rbm-derive of each example into its own folder (timed), the C compiled:
    (include folders, objects, seconds per example, ops per example)."""
    includes, objs, seconds, ops = [], [], {}, {}
    for name, path in EXAMPLES.items():
        out = work / f"rbm_{name}"
        t = time.perf_counter()
        subprocess.run([*rbm_derive_command(), str(path), "--out", str(out)], check=True,
                       capture_output=True)
        seconds[name] = time.perf_counter() - t
        c = out / "c"
        header = (c / f"{name}.h").read_text().split(f"{name}_f (float)")[0]
        counts = [int(n) for n in re.findall(r"(\d+) operations after CSE", header)]
        ops[name] = f"{min(counts)}-{max(counts)}" if len(set(counts)) > 1 else str(counts[0])
        obj = work / f"rbm_{name}.o"
        subprocess.run(["gcc", "-std=c99", *run.CFLAGS, "-I", str(c), "-c", str(c / f"{name}.c"),
                        "-o", str(obj)], check=True)
        includes.append(c)
        objs.append(obj)
    return includes, objs, seconds, ops


# ------------------------------------------------------------------ the harness
def literal(x):
    return repr(float(x))


def bench_data():
    """64 inputs per function and band: rbm's (4x4) and SymForce's (storage)."""
    data = {}
    for name in EXAMPLES:
        for band in BANDS[name]:
            rng = np.random.default_rng([list(EXAMPLES).index(name), BANDS[name].index(band)])
            make = between_inputs if name == "between_factor" else reprojection_inputs
            rows = [make(rng, band) for _ in range(K)]
            data[name, band, "rbm"] = [[np.ravel(x) for x in row] for row in rows]
            data[name, band, "sf"] = [[storage(x) if np.shape(x) == (4, 4) else np.ravel(x)
                                       for x in row] for row in rows]
    return data


# (id suffix, impl, function, Jacobians) of each row
VARIANTS = [
    ("rbm", "rbm", "{name}", "both"),
    ("rbm_null", "rbm", "{name}", "NULL"),
    ("sf", "sf", "sf_{name}_jac", "both"),
    ("sf_null", "sf", "sf_{name}_jac", "nullptr"),
    ("sf_value", "sf", "sf_{name}", "none"),
    ("sfw", "sfw", "sfw_{name}", "both"),
    ("sf3", "sf3", "sf3_{name}_jac", "both"),
    ("sf3_value", "sf3", "sf3_{name}", "none"),
]


def harness_cases(data, with_symforce):
    cases, prototypes = [], set()
    for suffix, impl, fn, jac in VARIANTS:
        if impl != "rbm" and not with_symforce:
            continue
        for name in EXAMPLES:
            ins, outs = SIGNATURES[name]
            if impl in ("sf", "sf3"):
                ins = tuple((n, 7 if s == 16 else s) for n, s in ins)
            if jac == "none":
                outs = outs[:1]
            fname = fn.format(name=name)
            if impl != "rbm":
                prototypes.add(prototype(fname, ins, outs))
            for band in BANDS[name]:
                cid = f"{suffix}_{name}_{band}"
                rows = data[name, band, "rbm" if impl in ("rbm", "sfw") else "sf"]
                inputs = [(n, "double", s, [[literal(v) for v in row[i]] for row in rows])
                          for i, (n, s) in enumerate(ins)]
                args = [f"{cid}_{n}[_k]" for n, _ in ins] + [n for n, _ in outs[:1]]
                args += ["NULL" if jac in ("NULL", "nullptr") else n for n, _ in outs[1:]]
                cases.append(dict(id=cid, name=name, band=band, inputs=inputs,
                                  outputs=[(n, "double", s) for n, s in outs],
                                  call=f"{fname}({', '.join(args)})", sink=f"{outs[0][0]}[0]"))
    return cases, sorted(prototypes)


def build_harness(cases, prototypes, includes, objs, work: Path) -> Path:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(ROOT / "templates"),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    (work / "bench.c").write_text(env.get_template("bench.c.j2").render(
        headers=[f"{n}.h" for n in EXAMPLES], peer_prototypes=prototypes, cases=cases, k=K,
        reps=15, calls=10000))
    inc = [a for c in includes for a in ("-I", str(c))]
    subprocess.run(["gcc", "-std=c99", *run.CFLAGS, *inc, "-c", str(work / "bench.c"), "-o",
                    str(work / "bench.o")], check=True)
    exe = work / "bench"
    subprocess.run(["g++", str(work / "bench.o"), *map(str, objs), "-lm", "-o", str(exe)],
                   check=True)
    return exe


# ------------------------------------------------------------------ accuracy
DRIVER_OPS = {                   # op -> (function, input sizes, output sizes)
    "rbm_between_factor": ("between_factor", (16, 16, 16), (6, 36, 36)),
    "sf_between_factor": ("sf_between_factor_jac", (7, 7, 7), (6, 36, 36)),
    "sfw_between_factor": ("sfw_between_factor", (16, 16, 16), (6, 36, 36)),
    "rbm_reprojection": ("reprojection", (16, 3, 4, 2), (2, 12, 6)),
    "sf_reprojection": ("sf_reprojection_jac", (7, 3, 4, 2), (2, 12, 6)),
    "sfw_reprojection": ("sfw_reprojection", (16, 3, 4, 2), (2, 12, 6)),
    "sf3_reprojection": ("sf3_reprojection_jac", (7, 3, 4, 2), (2, 12, 6)),
}


def driver(ops, includes, objs, work: Path) -> Path:
    lines = ["#include <stdio.h>", "#include <string.h>"]
    lines += [f'#include "{n}.h"' for n in EXAMPLES]
    for op in ops:
        fn, ins, outs = DRIVER_OPS[op]
        if not op.startswith("rbm"):
            lines.append(prototype(fn, [(f"x{i}", s) for i, s in enumerate(ins)],
                                   [(f"y{i}", s) for i, s in enumerate(outs)]) + ";")
    lines += ["static double x[128] __attribute__((aligned(16)));",
              "static double y[128] __attribute__((aligned(16)));",
              "int main(void)", "{", "    char op[64];", "    int n;",
              '    while (scanf("%63s %d", op, &n) == 2) {', "        int m = 0;",
              '        for (int i = 0; i < n; i++) scanf("%lf", &x[i]);']
    for op in ops:
        fn, ins, outs = DRIVER_OPS[op]
        at, args = 0, []
        for s in ins:
            args.append(f"x + {at}")
            at += s
        at = 0
        for s in outs:
            args.append(f"y + {at}")
            at += s
        lines.append(f'        if (!strcmp(op, "{op}")) {{ {fn}({", ".join(args)}); m = {at}; }}')
    lines += ['        for (int i = 0; i < m; i++) printf("%.17g ", y[i]);', '        printf("\\n");',
              "    }", "    return 0;", "}"]
    (work / "driver.c").write_text("\n".join(lines) + "\n")
    inc = [a for c in includes for a in ("-I", str(c))]
    subprocess.run(["gcc", "-std=c99", "-O0", *inc, "-c", str(work / "driver.c"), "-o",
                    str(work / "driver.o")], check=True)
    exe = work / "driver"
    subprocess.run(["g++", str(work / "driver.o"), *map(str, objs), "-lm", "-o", str(exe)],
                   check=True)
    return exe


def ours(op, y, inputs):
    """A driver's outputs as (value, [Jacobians]) in rbm's conventions: (v, w),
    row-major; SymForce's converted from (w, v), column-major."""
    name = op.split("_", 1)[1]
    sizes = DRIVER_OPS[op][2]
    parts = np.split(np.asarray(y), np.cumsum(sizes)[:-1])
    if op.startswith(("rbm", "sfw")):
        if name == "between_factor":
            return parts[0], [parts[1].reshape(6, 6), parts[2].reshape(6, 6)]
        return parts[0], [parts[1].reshape(2, 6), parts[2].reshape(2, 3)]
    if name == "between_factor":
        return (parts[0][list(P)],
                [parts[k].reshape(6, 6, order="F")[np.ix_(P, P)] for k in (1, 2)])
    dT = parts[1].reshape(2, 6, order="F")
    if op.startswith("sf3"):     # columns (w, t in the world frame): d/dv = d/dt R
        x = [float(c) for c in inputs[0][:4]]
        R = to_matrix(from_storage(np.array(x + [0, 0, 0])))[:3, :3]
        dT = np.hstack([dT[:, 3:] @ R, dT[:, :3]])
    else:
        dT = dT[:, list(P)]
    return parts[0], [dT, parts[2].reshape(2, 3, order="F")]


def relative(got, want):
    return float(np.max(np.abs(np.ravel(got) - np.ravel(want))) / np.max(np.abs(np.ravel(want))))


def accuracy(ops, exe):
    """{(op, theta label): (value error, Jacobian error)}, the largest over the samples."""
    requests, refs = [], []
    for name in EXAMPLES:
        for label, theta in THETAS:
            rng = np.random.default_rng([7, list(EXAMPLES).index(name), THETAS.index((label, theta))])
            for _ in range(ACCURACY_SAMPLES):
                mats, stor, extra = accuracy_cases(name, rng, theta)
                mp_extra = [[mpf(float(c)) for c in v] for v in extra]
                for op in ops:
                    if op.split("_", 1)[1] != name:
                        continue
                    poses = mats if op.startswith(("rbm", "sfw")) else stor
                    inputs = [np.ravel(p) for p in poses] + extra
                    refs_key = ("m" if op.startswith(("rbm", "sfw")) else "s")
                    requests.append((op, label, inputs))
                    refs.append((name, refs_key, poses, mp_extra))
    # one reference per distinct rounded input (rbm and sfw share theirs)
    cache, want = {}, []
    for name, key, poses, extra in refs:
        k = (name, key, tuple(float(v) for p in poses for v in np.ravel(p)))
        if k not in cache:
            args = [from_matrix(p) if key == "m" else from_storage(p) for p in poses] + extra
            cache[k] = reference(name, args)
        want.append(cache[k])
    text = "".join(f"{op} {sum(len(x) for x in xs)} " + " ".join(literal(v) for x in xs for v in x)
                   + "\n" for op, _, xs in requests)
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True)
    errors = {}
    for (op, label, xs), line, (v, J) in zip(requests, out.stdout.splitlines(), want):
        gv, gJ = ours(op, [float(c) for c in line.split()], xs)
        e = (relative(gv, v), max(relative(a, b) for a, b in zip(gJ, J)))
        old = errors.get((op, label), (0.0, 0.0))
        errors[op, label] = (max(old[0], e[0]), max(old[1], e[1]))
    return errors


# ------------------------------------------------------------------ the table
LABELS = {
    "rbm": "rbm-derive, 4x4 in", "rbm_null": "rbm-derive, 4x4 in",
    "sf": "SymForce Pose3_SE3, storage", "sf_null": "SymForce Pose3_SE3, storage",
    "sf_value": "SymForce Pose3_SE3, storage", "sfw": "SymForce Pose3_SE3, 4x4 in",
    "sf3": "SymForce sf.Pose3, storage", "sf3_value": "SymForce sf.Pose3, storage",
}
JACOBIANS = {"rbm": "both", "rbm_null": "NULL", "sf": "both", "sf_null": "nullptr",
             "sf_value": "none (value fn)", "sfw": "both", "sf3": "both",
             "sf3_value": "none (value fn)"}


# the row whose count is rbm's numerator: (row, function) or row
RATIO = {"sf": "rbm", "sfw": "rbm", ("sf3", "reprojection"): "rbm", "sf_null": "rbm_null",
         "sf_value": "rbm_null", ("sf3_value", "reprojection"): "rbm_null"}
GEN_KEYS = {"sf": "{name}_with_jacobians", "sf_value": "{name}",
            "sf3": "{name}_pose3_with_jacobians", "sf3_value": "{name}_pose3"}


def main():
    reason = symforce_missing()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        includes, objs, rbm_seconds, rbm_ops = rbm_build(work)
        sf = None
        if reason is None:
            try:
                sf = symforce_build(work)
            except (RuntimeError, subprocess.CalledProcessError) as e:
                reason = str(e)
        print(f"SymForce: {sf[3] if sf else 'skipped: ' + reason}")
        cases, prototypes = harness_cases(bench_data(), sf is not None)
        exe = build_harness(cases, prototypes, includes, objs + ([sf[0]] if sf else []), work)
        ns = {k: float(v) for k, v in (line.split() for line in subprocess.run(
            [str(exe)], check=True, capture_output=True, text=True).stdout.splitlines())}
        ir = run.instructions(exe, work)
        ops = [op for op in DRIVER_OPS if op.startswith("rbm") or sf]
        errors = accuracy(ops, driver(ops, includes, objs + ([sf[0]] if sf else []), work))

    def count(cid):
        return f"{ir[cid]:.0f}" if cid in ir else "-"

    head = (f"{'':<33} {'Jacobians':<15} {'instr/call':>17} {'ns/call':>8} {'rbm / row':>11}"
            f"   {'error: value / Jacobians, rotation angle':^53} {'gen s':>6}")
    sub = (f"{'':<33} {'':<15} {'random':>8} {'small':>8} {'random':>8} {'rnd   sml':>11}"
           + "".join(f"   {label:^15}" for label, _ in THETAS) + f" {'':>6}")
    titles = {"between_factor": "(a) between factor r = log(Z^-1 Ti^-1 Tj), Jacobians dr_dTi, "
                                "dr_dTj 6x6",
              "reprojection": "(b) reprojection e = pi(K, T^-1 p) - uv, Jacobians de_dT 2x6, "
                              "de_dp 2x3"}
    for name in EXAMPLES:
        print(f"\n{titles[name]}\n{head}\n{sub}")
        for suffix, impl, fn, jac in VARIANTS:
            if impl != "rbm" and sf is None:
                continue
            ids = [f"{suffix}_{name}_{b}" for b in BANDS[name]]
            line = f"{LABELS[suffix]:<33} {JACOBIANS[suffix]:<15}"
            line += "".join(f" {count(i):>8}" for i in ids)
            line += f" {ns[ids[0]]:>8.1f}"
            base = RATIO.get((suffix, name), RATIO.get(suffix))
            if base:
                r = [ir[f"{base}_{name}_{b}"] / ir[i] if i in ir and f"{base}_{name}_{b}" in ir
                     else None for i, b in zip(ids, BANDS[name])]
                line += " " + "".join(f"{x:>5.2f} " if x else "   - " for x in r).rjust(11)
            else:
                line += f" {'':>11}"
            op = {"rbm": "rbm", "sf": "sf", "sfw": "sfw", "sf3": "sf3"}.get(suffix)
            for label, _ in THETAS:
                e = errors.get((f"{op}_{name}", label)) if op else None
                line += f"   {e[0]:>6.0e} /{e[1]:>7.0e}" if e else f"   {'-':^15}"
            key = GEN_KEYS.get(suffix)
            gen = (rbm_seconds[name] if suffix == "rbm" else
                   sf[1].get(key.format(name=name)) if sf and key else None)
            line += f" {gen:>6.2f}" if gen is not None else f" {'':>6}"
            print(line.rstrip())
        if name == "between_factor" and sf:
            print("  sf.Pose3's between factor is Pose3.local_coordinates (SO(3) log and the "
                  "translation difference): another function, counted only")
    print("\ninstr/call: callgrind, loop and call overhead included; 'random' rotation angle "
          "uniform in [0, pi), 'small' log-uniform in [1e-6, 1e-1]")
    print("   of the relative pose Z^-1 Ti^-1 Tj (a) or of the camera (b); ns/call: median of "
          "15 runs, 'random'")
    print("rbm / row: rbm's count with both Jacobians (NULL on the rows without) over the row's; "
          "the target is <= 0.6 against")
    print("   'SymForce Pose3_SE3, storage, both' (for (a) sf.Pose3's is another function: no "
          "ratio)")
    print(f"error: max-norm relative error, the largest over {ACCURACY_SAMPLES} inputs per "
          "angle, against mpmath (50 digits, central differences of step 1e-20)")
    print("   of the relative rotation (a), of the camera rotation (b); SymForce's (w, v) mapped "
          "to (v, w); sf.Pose3's translation columns times R")
    print("   (b)'s value error is the cancellation in e = pi - uv (2 px of noise on pixel "
          "coordinates of ~300), 1e-16 |uv| / |e|, for all")
    ops_text = ", ".join(f"{n} {rbm_ops[n]}" for n in EXAMPLES)
    print(f"operations after CSE: rbm (double, by branch) {ops_text}", end="")
    if sf:
        print("; SymForce 'Total ops' " + ", ".join(
            f"{n} {sf[4].get(n + '_with_jacobians', '?')} ({sf[4].get(n, '?')} value only)"
            for n in EXAMPLES))
    else:
        print()
    gen_text = ", ".join(f"{n} {s:.1f} s" for n, s in rbm_seconds.items())
    print(f"gen s: rbm-derive EXAMPLE.py --out DIR, wall ({gen_text}); ", end="")
    print(f"SymForce per function, in process (gen_symforce_own.py, all 8 functions: "
          f"{sf[2]:.1f} s wall with imports)" if sf else
          f"SymForce skipped: {reason}")


if __name__ == "__main__":
    main()
