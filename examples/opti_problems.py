"""Three estimation problems on rigid-body motion, written with rbm_casadi and
solved with casadi.Opti and IPOPT; shared by examples/opti_*.py,
tests/test_opti.py and bench/opti.py.

a. registration: the pose T with q_k ≈ T p_k, as T = T0 ⊕ ξ;
b. a pose graph: poses T_i = T0_i ⊕ ξ_i, edges Z_ij ≈ T_i⁻¹ T_j with
   residuals T_j ⊖ (T_i Z_ij) = log(Z_ij⁻¹ T_i⁻¹ T_j);
c. rotation averaging: R_i = R0_i ⊕ w_i, edges Z_ij ≈ R_iᵀ R_j with
   residuals R_j ⊖ (R_i Z_ij) = log(Z_ijᵀ R_iᵀ R_j).

Conventions as in rbm_casadi: poses are 4×4 and rotations 3×3 (numpy arrays
here), twists ξ = (v, ω) with the linear part first, ⊕ and ⊖ on the right
(T ⊕ ξ = T exp(ξ), T2 ⊖ T1 = log(T1⁻¹ T2)). Data come from
numpy.random.default_rng with a fixed seed.

Why ξ around a fixed start is enough: the gradient in ξ of f(T0 exp(ξ)) is
Jr(ξ)ᵀ times the gradient of f on SE(3) at T = T0 exp(ξ), and Jr(ξ) is
invertible for |ω| < 2π, so the stationary points in ξ are those of f on
SE(3): one Opti problem around the start ends where a manifold solver (GTSAM)
ends by re-linearising at every step; only the path differs. No outer
re-linearisation is needed while the corrections stay below π (the examples
print the largest). The alternative, 12 matrix entries per pose, needs six
constraints RᵀR = I per pose and their curvature in the Hessian (bench/opti.py
measures it).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

import rbm_casadi as rbm

QUIET = {"print_time": False}
IPOPT = {"print_level": 0, "sb": "yes"}


def num(f, *args):
    """Evaluate an rbm_casadi function on numpy arrays."""
    return np.array(f(*[ca.DM(np.asarray(a, float)) for a in args]))


def random_rotations(rng, n, scale=1.0):
    """n rotations exp(w), w normal with standard deviation scale per entry."""
    return np.array([num(rbm.so3_exp, rng.normal(size=3) * scale) for _ in range(n)])


def stack(matrices):
    """(K, a, b) → the a × bK matrix [M_0, M_1, ...], the layout Function.map takes."""
    return ca.DM(np.hstack(list(matrices)))


# a. registration -------------------------------------------------------------

def registration_data(n=30, noise=0.01, seed=1):
    """A pose T (rotation by about 2 rad), points p_k in [-1, 1]³ (3 × n) and
    their images q_k = T p_k + noise."""
    rng = np.random.default_rng(seed)
    w = rng.normal(size=3)
    T = num(rbm.se3_exp, np.r_[rng.uniform(-1, 1, 3), 2.0 * w / np.linalg.norm(w)])
    P = rng.uniform(-1, 1, (3, n))
    Q = T[:3, :3] @ P + T[:3, 3:] + noise * rng.normal(size=(3, n))
    return T, P, Q


def register(P, Q, T0=None):
    """The least-squares pose: min over ξ of ½ Σ |(T0 ⊕ ξ) p_k − q_k|², from ξ = 0
    (T0 = I unless given). Returns T and the IPOPT iterations."""
    T0 = np.eye(4) if T0 is None else T0
    opti = ca.Opti()
    xi = opti.variable(6)
    T = rbm.se3_plus(ca.DM(T0), xi)
    r = rbm.se3_act.map(P.shape[1])(T, ca.DM(P)) - ca.DM(Q)   # 3 × n, T broadcast
    opti.minimize(0.5 * ca.sumsqr(r))
    opti.solver("ipopt", QUIET, dict(IPOPT, tol=1e-12))
    sol = opti.solve()
    return np.array(sol.value(T)), sol.stats()["iter_count"]


# Least squares with the Gauss–Newton Hessian -----------------------------------

class LeastSquares:
    """½ Σ |r_k|² over groups of factors, each group one SX residual function
    r(x_local, data...) mapped over its instances (casadi Function.map), where
    x_local gathers the entries idx[k] of the decision vector x. IPOPT gets
    the Gauss–Newton Hessian Σ J_kᵀ J_k (J_k = dr_k/dx_local) through the
    hess_lag option, assembled from the factors' blocks (each factor's SX
    function and its derivatives evaluated once per factor, mapped)."""

    def __init__(self, n):
        self.opti = ca.Opti()
        self.x = self.opti.variable(n)
        self.n = n
        self.groups = []
        self.parallel = ("serial",)

    def add(self, residual, idx, *data):
        """Factors r(x[idx[k]], data[0][k], ...) for k < len(idx): residual is an
        SX casadi.Function, idx a (K, m) integer array, each data (K, a, b)."""
        idx = np.asarray(idx, int).reshape(len(idx), -1)
        self.groups.append((residual, idx, [stack(d) for d in data]))

    def _mapped(self, f, x):
        """f(residual) mapped over the factors of each group: one output per group."""
        out = []
        for residual, idx, data in self.groups:
            K, m = idx.shape
            local = ca.reshape(x[idx.ravel().tolist()], m, K)
            out.append(f(residual).map(K, *self.parallel)(local, *data))
        return out

    def residuals(self, x=None):
        """All residuals, one vector."""
        x = self.x if x is None else x
        return ca.vertcat(*[ca.vec(r) for r in self._mapped(lambda f: f, x)])

    def cost(self, x=None):
        return 0.5 * ca.sumsqr(self.residuals(x))

    def hessian_blocks(self, residual, exact, options):
        """The SX function x_local, data → the upper triangle (column by column)
        of one factor's JᵀJ, J = dr/dx_local, or with exact=True of its exact
        Hessian ∇²(½|r|²) = JᵀJ + Σ r_a ∇²r_a."""
        args = residual.sx_in()
        r, x = residual(*args), args[0]
        if exact:
            H = ca.hessian(0.5 * ca.sumsqr(r), x)[0]
        else:
            J = ca.jacobian(r, x)
            H = J.T @ J
        upper = ca.vertcat(*[H[a, b] for b in range(x.numel()) for a in range(b + 1)])
        return ca.Function(residual.name() + "_hessian", args, [upper], options)

    def hessian(self, exact=False, jit=None):
        """The upper triangle of the Hessian of the cost, Σ_k (the blocks of
        factor k), as a sparse MX of x: the blocks summed into place by one
        sparse 0/1 matrix. A sum because each factor's cost depends on its
        x_local alone."""
        keys = []
        for _, idx, _ in self.groups:
            a, b = np.array([(a, b) for b in range(idx.shape[1]) for a in range(b + 1)]).T
            row, col = np.minimum(idx[:, a], idx[:, b]), np.maximum(idx[:, a], idx[:, b])
            keys.append((col * self.n + row).ravel())         # column-major position
        keys = np.concatenate(keys)
        unique, where = np.unique(keys, return_inverse=True)
        add = ca.DM(ca.Sparsity.triplet(len(unique), len(keys), where.tolist(),
                                        list(range(len(keys)))), 1.0)
        options = {}
        if jit:
            options = {"jit": True, "compiler": "shell", "jit_options": {"flags": [jit]}}
        blocks = self._mapped(lambda residual: self.hessian_blocks(residual, exact, options),
                              self.x)
        pattern = ca.Sparsity.triplet(self.n, self.n, (unique % self.n).tolist(),
                                      (unique // self.n).tolist())
        return ca.MX(pattern, add @ ca.vertcat(*[ca.vec(h) for h in blocks]))

    def solver(self, hessian="gauss-newton", jit=None, threads=1, **ipopt):
        """Set the objective and IPOPT. tol 1e-7 unless given (on IPOPT's scaled
        gradient; on the pose graphs here it stops one iteration after a step
        below 1e-7, within 1e-9 of GTSAM's optimum; 1e-9 only adds iterations
        spent in rounding). hessian:
        "gauss-newton" (Σ J_kᵀ J_k), "exact" (the factors' exact Hessians,
        summed the same way), or "casadi" (casadi's own exact Hessian of the whole
        cost); jit: None, or the flags (such as "-O1") with which the system
        compiler compiles the blocks (casadi jit); threads: Function.map's."""
        self.parallel = ("thread", threads) if threads > 1 else ("serial",)
        opti = self.opti
        opti.minimize(self.cost())
        opts = dict(QUIET)
        if hessian != "casadi":
            sigma, lam_g = ca.MX.sym("sigma"), ca.MX.sym("lam_g", opti.ng)
            H = self.hessian(hessian == "exact", jit)
            opts["hess_lag"] = ca.Function("nlp_hess_l", [opti.x, opti.p, sigma, lam_g],
                                           [sigma * H])
        opti.solver("ipopt", opts, {**IPOPT, "tol": 1e-7, **ipopt})

    def solve(self):
        """Solve; returns x (numpy) and the IPOPT statistics."""
        sol = self.opti.solve()
        return np.array(sol.value(self.x)).ravel(), sol.stats()


# b. pose graph ------------------------------------------------------------------

@dataclass
class PoseGraph:
    """Poses T_i (truth), edges (i, j) with measurements Z_ij ≈ T_i⁻¹ T_j,
    the standard deviations of the measurement noise (v, ω) and the odometry
    start: T_0 followed by the edges (k, k + 1) composed."""
    truth: np.ndarray      # (N, 4, 4)
    edges: np.ndarray      # (E, 2)
    Z: np.ndarray          # (E, 4, 4)
    sigma: np.ndarray      # (6,)
    start: np.ndarray      # (N, 4, 4)


def sphere_graph(rings=10, per_ring=10, sigma_t=0.05, sigma_r=0.01, radius=10.0, seed=0,
                 noise=True):
    """Poses on rings of a sphere (x along the ring, z outward), visited ring by
    ring: odometry edges (k, k + 1) and loop closures to the pose of the ring
    before at the same longitude. Z_ij = T_i⁻¹ T_j exp(n), n normal with the
    standard deviations (σ_t, σ_t, σ_t, σ_r, σ_r, σ_r); noise=False gives n = 0."""
    rng = np.random.default_rng(seed)
    truth = []
    for k in range(rings):
        theta = np.pi * (k + 1) / (rings + 1)
        for phi in 2 * np.pi * np.arange(per_ring) / per_ring:
            z = np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
            x = np.array([-np.sin(phi), np.cos(phi), 0.0])
            T = np.eye(4)
            T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
            T[:3, 3] = radius * z
            truth.append(T)
    truth = np.array(truth)
    n = len(truth)
    edges = np.array([(k, k + 1) for k in range(n - 1)]
                     + [(k - per_ring, k) for k in range(per_ring, n)])
    sigma = np.array([sigma_t] * 3 + [sigma_r] * 3)
    Z = np.array([np.linalg.inv(truth[i]) @ truth[j]
                  @ num(rbm.se3_exp, rng.normal(size=6) * sigma * noise) for i, j in edges])
    start = [truth[0]]
    for k in range(n - 1):                    # the first n - 1 edges are the odometry
        start.append(start[-1] @ Z[k])
    return PoseGraph(truth, edges, Z, sigma, np.array(start))


def edge_residual(sigma):
    """r(ξ_i, ξ_j; T0_i, T0_j, Z) = ((T0_j ⊕ ξ_j) ⊖ ((T0_i ⊕ ξ_i) Z)) / σ, an SX
    function of x_local = (ξ_i, ξ_j): log(Z⁻¹ T_i⁻¹ T_j), whitened."""
    x = ca.SX.sym("x", 12)
    T0i, T0j, Z = ca.SX.sym("T0_i", 4, 4), ca.SX.sym("T0_j", 4, 4), ca.SX.sym("Z", 4, 4)
    Ti, Tj = rbm.se3_plus(T0i, x[:6]), rbm.se3_plus(T0j, x[6:])
    r = rbm.se3_minus(Tj, rbm.se3_compose(Ti, Z)) / ca.DM(sigma)
    return ca.Function("edge", [x, T0i, T0j, Z], [r], ["x", "T0_i", "T0_j", "Z"], ["r"])


def prior_residual(sigma):
    """r(ξ; T0, P) = (T0 ⊕ ξ) ⊖ P / σ = log(P⁻¹ T) / σ."""
    x = ca.SX.sym("x", 6)
    T0, P = ca.SX.sym("T0", 4, 4), ca.SX.sym("P", 4, 4)
    r = rbm.se3_minus(rbm.se3_plus(T0, x), P) / ca.DM(sigma)
    return ca.Function("prior", [x, T0, P], [r], ["x", "T0", "P"], ["r"])


def pose_graph_problem(graph):
    """The pose graph as LeastSquares over ξ (6N, ξ_i = x[6i:6i + 6]): every edge,
    and a prior T_0 ≈ truth_0 with the edges' σ. The edge costs do not change
    when every pose is multiplied on the left by one G, so at the optimum the
    prior holds exactly: it fixes the gauge and adds nothing to the cost."""
    n = len(graph.truth)
    ls = LeastSquares(6 * n)
    six = np.arange(6)
    i, j = graph.edges.T
    ls.add(edge_residual(graph.sigma), np.hstack([6 * i[:, None] + six, 6 * j[:, None] + six]),
           graph.start[i], graph.start[j], graph.Z)
    ls.add(prior_residual(graph.sigma), six[None, :], graph.start[:1], graph.truth[:1])
    return ls


def poses(graph, x):
    """T_i = T0_i ⊕ ξ_i for the solution x."""
    xi = np.reshape(x, (-1, 6))
    return np.array([num(rbm.se3_plus, T0, v) for T0, v in zip(graph.start, xi)])


def solve_pose_graph(graph, **solver):
    """The optimum from the odometry start: poses (N, 4, 4), ξ (N, 6), cost and
    IPOPT statistics."""
    ls = pose_graph_problem(graph)
    ls.solver(**solver)
    x, stats = ls.solve()
    cost = float(ca.Function("f", [ls.x], [ls.cost()])(x))
    return poses(graph, x), np.reshape(x, (-1, 6)), cost, stats


def gtsam_pose_graph(graph, relative_tol=1e-12):
    """The same graph in GTSAM, solved by Levenberg–Marquardt from the odometry
    start (gtsam_graph, gtsam_solve): the factors, the result (gtsam.Values)
    and the optimizer."""
    factors, start = gtsam_graph(graph)
    return (factors, *gtsam_solve(factors, start, relative_tol))


def gtsam_graph(graph):
    """The factors and the start. BetweenFactorPose3(i, j, Z_ij) has the error
    Pose3.Logmap(Z_ij⁻¹ T_i⁻¹ T_j) where GTSAM's Pose3 chart is its exponential
    map (gtsam_charts_are_expmap): our residual with the halves swapped, GTSAM's
    tangent being (ω, v); so the noise is Diagonal.Sigmas((σ_ω, σ_v)).
    PriorFactorPose3(0, truth_0) has the error Logmap(truth_0⁻¹ T_0). GTSAM's
    error() is ½ Σ |whitened error|²: our cost, the same function."""
    import gtsam
    noise = gtsam.noiseModel.Diagonal.Sigmas(np.r_[graph.sigma[3:], graph.sigma[:3]])
    factors = gtsam.NonlinearFactorGraph()
    factors.add(gtsam.PriorFactorPose3(0, gtsam.Pose3(graph.truth[0]), noise))
    for (i, j), Z in zip(graph.edges, graph.Z):
        factors.add(gtsam.BetweenFactorPose3(int(i), int(j), gtsam.Pose3(Z), noise))
    return factors, gtsam_values(graph.start)


def gtsam_solve(factors, start, relative_tol=1e-12):
    """Levenberg–Marquardt until the cost changes by less than relative_tol."""
    import gtsam
    params = gtsam.LevenbergMarquardtParams()
    params.setRelativeErrorTol(relative_tol)
    params.setAbsoluteErrorTol(0.0)
    params.setMaxIterations(100)
    optimizer = gtsam.LevenbergMarquardtOptimizer(factors, start, params)
    return optimizer.optimize(), optimizer


def gtsam_values(T):
    """gtsam.Values with Pose3 key i = T[i]."""
    import gtsam
    values = gtsam.Values()
    for i, Ti in enumerate(T):
        values.insert(i, gtsam.Pose3(Ti))
    return values


def gtsam_charts_are_expmap():
    """True where this GTSAM build's Pose3 localCoordinates is Logmap(A⁻¹ B)
    (GTSAM_POSE3_EXPMAP; otherwise a Cayley chart, a different cost)."""
    import gtsam
    rng = np.random.default_rng(0)
    A, B = (gtsam.Pose3.Expmap(rng.normal(size=6)) for _ in range(2))
    return np.allclose(A.localCoordinates(B), gtsam.Pose3.Logmap(A.between(B)), atol=1e-12)


# c. rotation averaging ------------------------------------------------------------

@dataclass
class RotationGraph:
    """Rotations R_i (truth), edges (i, j) with Z_ij ≈ R_iᵀ R_j, and the start:
    R_0 followed by the chain edges (k, k + 1) composed."""
    truth: np.ndarray      # (N, 3, 3)
    edges: np.ndarray      # (E, 2)
    Z: np.ndarray          # (E, 3, 3)
    start: np.ndarray      # (N, 3, 3)


def rotation_graph(n=20, extra=40, sigma=0.05, seed=2):
    """n random rotations, the chain (k, k + 1) and `extra` other random pairs;
    Z_ij = R_iᵀ R_j exp(n), n normal with σ per entry (σ = 0: exact)."""
    rng = np.random.default_rng(seed)
    truth = random_rotations(rng, n)
    pairs = set()
    while len(pairs) < extra:
        i, j = sorted(rng.choice(n, 2, replace=False))
        if j > i + 1:
            pairs.add((int(i), int(j)))
    chain = [(k, k + 1) for k in range(n - 1)]
    edges = np.array(chain + sorted(pairs - set(chain)))
    Z = np.array([truth[i].T @ truth[j] @ num(rbm.so3_exp, rng.normal(size=3) * sigma)
                  for i, j in edges])
    start = [truth[0]]
    for k in range(n - 1):
        start.append(start[-1] @ Z[k])
    return RotationGraph(truth, edges, Z, np.array(start))


def average_rotations(graph):
    """min over w (3 × N) of ½ Σ |R_j ⊖ (R_i Z_ij)|² + ½ |R_0 ⊖ truth_0|², with
    R_i = R0_i ⊕ w_i from the chained start (exact Hessian: the problem is
    small). The prior on R_0 fixes the gauge and holds exactly at the optimum.
    Returns the rotations (N, 3, 3), the cost and the IPOPT iterations."""
    n, E = len(graph.truth), len(graph.edges)
    opti = ca.Opti()
    w = opti.variable(3, n)
    # one edge as an SX function, mapped over the edges (w gathered by index)
    wi, wj = ca.SX.sym("w_i", 3), ca.SX.sym("w_j", 3)
    R0i, R0j, Z = (ca.SX.sym(s, 3, 3) for s in ("R0_i", "R0_j", "Z"))
    edge = ca.Function("edge", [wi, wj, R0i, R0j, Z], [rbm.so3_minus(
        rbm.so3_plus(R0j, wj), rbm.so3_compose(rbm.so3_plus(R0i, wi), Z))])
    i, j = graph.edges.T.tolist()
    r = edge.map(E)(w[:, i], w[:, j], stack(graph.start[i]), stack(graph.start[j]),
                    stack(graph.Z))
    R = [rbm.so3_plus(ca.DM(graph.start[k]), w[:, k]) for k in range(n)]
    r0 = rbm.so3_minus(R[0], ca.DM(graph.truth[0]))
    opti.minimize(0.5 * (ca.sumsqr(r) + ca.sumsqr(r0)))
    opti.solver("ipopt", QUIET, dict(IPOPT, tol=1e-12))
    sol = opti.solve()
    return (np.array([sol.value(Rk) for Rk in R]), float(sol.value(opti.f)),
            sol.stats()["iter_count"])
