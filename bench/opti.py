"""bench/opti.py: casadi.Opti with rbm_casadi on the problems of
examples/opti_problems.py, beside formulations a user would write by hand
(rotation-matrix unknowns with orthogonality constraints, Euler angles); the
pose graph against GTSAM (where installed: pip install -e '.[opti]'),
formulation by formulation (the levers: Function.map, a Gauss–Newton Hessian,
expand, jit); and the evaluation time of rbm_casadi functions against the
generated C (built with cc -O2, called through ctypes).

    .venv/bin/python bench/opti.py [--poses 1000] [--quick]

--quick leaves out the pose-graph formulations that take more than about ten
seconds at 1000 poses. "build" is formulating the problem and constructing
the solver (Opti.to_function), "solve" the IPOPT call; fast rows are the
median of three runs. Instructions are casadi's n_instructions() (and
n_nodes()) of one factor's SX function: its residual, and what IPOPT
evaluates per factor (the Gauss–Newton blocks, or the exact Hessian of ½|r|²).
"""
from __future__ import annotations

import argparse
import ctypes
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import ClassVar

import casadi as ca
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "examples"))
import opti_problems as op  # noqa: E402  (examples/ on the path)
from opti_problems import rbm  # noqa: E402

try:
    import gtsam
except ImportError:
    gtsam = None

TMP = Path(tempfile.mkdtemp(prefix="rbm-bench-opti-"))


def table(header, rows):
    print("| " + " | ".join(header) + " |")
    print("|" + " --- |" * len(header))
    for row in rows:
        print("| " + " | ".join(str(c) for c in row) + " |")
    print()


def g3(x):
    return f"{x:.3g}" if isinstance(x, float) else str(x)


def count(f):
    """'instructions / nodes' of an SX function."""
    return f"{f.n_instructions()} / {f.n_nodes()}"


def run(formulate, repeat=3):
    """formulate() → (opti, outputs): build (formulate, then Opti.to_function)
    and solve; the median times of `repeat` runs (one if it takes over 2 s),
    the outputs (numpy) and the IPOPT iterations."""
    builds, solves = [], []
    while len(builds) < repeat and sum(builds) + sum(solves) < 2.0:
        t = time.perf_counter()
        opti, outputs = formulate()
        F = opti.to_function("F", [], outputs)
        builds.append(time.perf_counter() - t)
        t = time.perf_counter()
        out = F.call([])
        solves.append(time.perf_counter() - t)
    return (statistics.median(builds), statistics.median(solves), [np.array(o) for o in out],
            F.stats()["iter_count"])


def hessian_of(residual):
    """The SX function of one factor: its exact Hessian of ½|r|² (upper triangle)."""
    args = residual.sx_in()
    H = ca.hessian(0.5 * ca.sumsqr(residual(*args)), args[0])[0]
    return ca.Function("exact_hessian", args, [ca.triu(H)])


# a. registration --------------------------------------------------------------

def euler_zyx(a):
    """R = Z(a0) Y(a1) X(a2), written out by hand."""
    c, s = ca.cos(a), ca.sin(a)
    Rz = ca.vertcat(ca.horzcat(c[0], -s[0], 0), ca.horzcat(s[0], c[0], 0), ca.horzcat(0, 0, 1))
    Ry = ca.vertcat(ca.horzcat(c[1], 0, s[1]), ca.horzcat(0, 1, 0), ca.horzcat(-s[1], 0, c[1]))
    Rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c[2], -s[2]), ca.horzcat(0, s[2], c[2]))
    return Rz @ Ry @ Rx


def orthogonality(R):
    """The upper triangle of RᵀR − I (6 entries)."""
    E = R.T @ R - ca.DM.eye(3)
    return ca.vertcat(*[E[a, b] for b in range(3) for a in range(b + 1)])


def registration(n=1000):
    T_true, P, Q = op.registration_data(n=n, noise=0.01, seed=1)
    p, q = P.mean(axis=1), Q.mean(axis=1)                    # Kabsch, as in tests/test_opti.py
    U, _, Vt = np.linalg.svd((Q - q[:, None]) @ (P - p[:, None]).T)
    R_svd = U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt
    t_svd = q - R_svd @ p
    P_, Q_ = ca.DM(P), ca.DM(Q)
    ps, qs, m = ca.SX.sym("p", 3), ca.SX.sym("q", 3), ca.SX.sym("m", 12)
    ipopt = {**op.IPOPT, "tol": 1e-12}
    rows = []

    def add(name, unknowns, constraints, formulate, pose, point):
        build, solve, (Rv, tv), it = run(formulate)
        err = max(np.abs(Rv - R_svd).max(), np.abs(tv.ravel() - t_svd).max())
        rows.append([name, unknowns, constraints, it, f"{build:.3f}", f"{solve:.3f}",
                     count(pose) if pose else "-", count(point), f"{err:.1e}"])

    def rbm_xi(expand):
        def formulate():
            opti = ca.Opti()
            xi = opti.variable(6)
            T = rbm.se3_plus(ca.DM.eye(4), xi)                  # T = I ⊕ ξ, q ≈ T p
            opti.minimize(0.5 * ca.sumsqr(rbm.se3_act.map(n)(T, P_) - Q_))
            opti.solver("ipopt", {**op.QUIET, "expand": expand}, ipopt)
            return opti, [T[:3, :3], T[:3, 3]]
        return formulate

    def matrix():
        opti = ca.Opti()
        R, t = opti.variable(3, 3), opti.variable(3)
        opti.set_initial(R, np.eye(3))
        opti.minimize(0.5 * ca.sumsqr(R @ P_ + ca.repmat(t, 1, n) - Q_))
        opti.subject_to(orthogonality(R) == 0)
        opti.solver("ipopt", op.QUIET, ipopt)
        return opti, [R, t]

    def euler():
        opti = ca.Opti()
        a, t = opti.variable(3), opti.variable(3)
        R = euler_zyx(a)
        opti.minimize(0.5 * ca.sumsqr(R @ P_ + ca.repmat(t, 1, n) - Q_))
        opti.solver("ipopt", op.QUIET, ipopt)
        return opti, [R, t]

    T = ca.SX.sym("T", 4, 4)
    pose = ca.Function("pose", [m[:6]], [rbm.se3_plus(ca.DM.eye(4), m[:6])])
    point = ca.Function("point", [T, ps, qs], [rbm.se3_act(T, ps) - qs])
    add("rbm: ξ, se3_plus and se3_act", 6, 0, rbm_xi(False), pose, point)
    add("  the same, expand=True", 6, 0, rbm_xi(True), pose, point)
    add("by hand: R (9 entries) and t, RᵀR = I", 12, 6, matrix, None,
        ca.Function("point", [m, ps, qs], [ca.reshape(m[:9], 3, 3) @ ps + m[9:] - qs]))
    add("by hand: Euler angles zyx and t", 6, 0, euler,
        ca.Function("pose", [m[:3]], [euler_zyx(m[:3])]),
        ca.Function("point", [m, ps, qs], [ca.reshape(m[:9], 3, 3) @ ps + m[9:] - qs]))
    print(f"## a. Registration: {n} point pairs, noise 0.01, from T0 = I "
          f"(rotation by {np.linalg.norm(op.num(rbm.so3_log, T_true[:3, :3])):.2f} rad)\n")
    table(["formulation", "unknowns", "constraints", "IPOPT iterations", "build s", "solve s",
           "pose from the unknowns: instructions / nodes", "residual per point",
           "max |Δ| from the SVD solution"], rows)


# b. pose graph ------------------------------------------------------------------------

class GenericGaussNewton(op.LeastSquares):
    """The Gauss–Newton Hessian as casadi derives it from the whole residual
    vector: triu(JᵀJ) with J = jacobian(r, x) (MX)."""

    def hessian(self, exact=False, jit=None):
        J = ca.jacobian(self.residuals(), self.x)
        return ca.triu(J.T @ J)


class CompiledBlocks(op.LeastSquares):
    """The Gauss–Newton blocks compiled once ahead (cc -O1), as GTSAM's factors
    are: the build and solve then exclude the compiler."""
    cache: ClassVar[dict] = {}

    def hessian_blocks(self, residual, exact, options):
        key = residual.name() + "_hessian"
        if key not in self.cache:
            code = ca.CodeGenerator(f"{key}.c")
            code.add(super().hessian_blocks(residual, exact, {}))
            so = TMP / f"{key}.so"
            subprocess.run(["cc", "-O1", "-shared", "-fPIC", code.generate(f"{TMP}/"), "-o", so],
                           check=True)
            self.cache[key] = so
        return ca.external(key, str(self.cache[key]))


def per_edge(graph, expand):
    """The straightforward Opti: one rbm call per edge on MX, exact Hessian."""
    opti = ca.Opti()
    xi = opti.variable(6, len(graph.truth))
    sigma = ca.DM(graph.sigma)
    T = [rbm.se3_plus(ca.DM(T0), xi[:, i]) for i, T0 in enumerate(graph.start)]
    r = [rbm.se3_minus(T[j], rbm.se3_compose(T[i], ca.DM(Z))) / sigma
         for (i, j), Z in zip(graph.edges, graph.Z)]
    r.append(rbm.se3_minus(T[0], ca.DM(graph.truth[0])) / sigma)
    opti.minimize(0.5 * ca.sumsqr(ca.vertcat(*r)))
    opti.solver("ipopt", {**op.QUIET, "expand": expand}, {**op.IPOPT, "tol": 1e-7})
    return opti, [ca.vec(xi)]


def matrix_pose(m):
    """The 4×4 pose of 12 unknowns: R row by row, then t."""
    R = ca.reshape(m[:9], 3, 3).T
    return ca.vertcat(ca.horzcat(R, m[9:12]), ca.DM([[0, 0, 0, 1]]))


def matrix_entries(graph, chordal):
    """12 unknowns per pose, RᵀR = I per pose, from the odometry start; the
    residual rbm's se3_minus (the same cost) or, chordal, the entries of
    R_i Z_R − R_j (/ √2 σ_r) and R_i Z_t + t_i − t_j (/ σ_t)."""
    n, E = len(graph.truth), len(graph.edges)
    st, sr = graph.sigma[0], graph.sigma[3]
    mi, mj, Zs = ca.SX.sym("m_i", 12), ca.SX.sym("m_j", 12), ca.SX.sym("Z", 4, 4)
    Ti, Tj = matrix_pose(mi), matrix_pose(mj)
    if chordal:
        TiZ = Ti @ Zs
        r = ca.vertcat(ca.vec(TiZ[:3, :3] - Tj[:3, :3]) / (np.sqrt(2) * sr),
                       (TiZ[:3, 3] - Tj[:3, 3]) / st)
    else:
        r = rbm.se3_minus(Tj, rbm.se3_compose(Ti, Zs)) / ca.DM(graph.sigma)
    edge = ca.Function("edge", [mi, mj, Zs], [r])
    opti = ca.Opti()
    M = opti.variable(12, n)
    opti.set_initial(M, np.array([np.r_[T[:3, :3].ravel(), T[:3, 3]] for T in graph.start]).T)
    i, j = graph.edges.T.tolist()
    rs = edge.map(E)(M[:, i], M[:, j], op.stack(graph.Z))
    prior = edge(ca.DM(np.r_[graph.truth[0][:3, :3].ravel(), graph.truth[0][:3, 3]]), M[:, 0],
                 ca.DM.eye(4))
    opti.minimize(0.5 * (ca.sumsqr(rs) + ca.sumsqr(prior)))
    o = ca.Function("o", [mi], [orthogonality(ca.reshape(mi[:9], 3, 3))])
    opti.subject_to(ca.vec(o.map(n)(M)) == 0)
    opti.solver("ipopt", op.QUIET, {**op.IPOPT, "tol": 1e-7})
    return opti, [ca.vec(M)], edge


def matrix_poses(m):
    m = np.reshape(m, (-1, 12))
    T = np.tile(np.eye(4), (len(m), 1, 1))
    T[:, :3, :3] = m[:, :9].reshape(-1, 3, 3)
    T[:, :3, 3] = m[:, 9:]
    return T


def gtsam_time(graph, repeat):
    """Median times of building GTSAM's graph (in Python) and of its LM solve."""
    builds, solves = [], []
    for _ in range(repeat):
        t = time.perf_counter()
        factors, start = op.gtsam_graph(graph)
        builds.append(time.perf_counter() - t)
        t = time.perf_counter()
        result, optimizer = op.gtsam_solve(factors, start)
        solves.append(time.perf_counter() - t)
    T = np.array([result.atPose3(i).matrix() for i in range(len(graph.truth))])
    return statistics.median(builds), statistics.median(solves), T, factors, optimizer.iterations()


def pose_graph(rings, per_ring, quick):
    graph = op.sphere_graph(rings=rings, per_ring=per_ring)
    n = len(graph.truth)
    print(f"## b. Pose graph: {n} poses on a sphere, {len(graph.edges)} edges "
          f"(odometry and loop closures), from the odometry start\n")
    rows, t_gtsam, T_ref, cost = [], None, None, None
    if gtsam is not None:
        build, solve, T_ref, factors, it = gtsam_time(graph, 5)
        t_gtsam = build + solve
        cost_ref = factors.error(op.gtsam_values(T_ref))

        def cost(T):                                         # the same function as ours
            return factors.error(op.gtsam_values(T))
        rows.append(["GTSAM Levenberg–Marquardt (graph built in Python)", f"{build:.3f}",
                     f"{solve:.3f}", f"{t_gtsam:.3f}", "1", it, "0", "0"])

    def add(name, formulate, poses):
        build, solve, (xv,), iterations = run(formulate)
        T = poses(xv.ravel())
        total = build + solve
        rows.append([name, f"{build:.3f}", f"{solve:.3f}", f"{total:.3f}",
                     f"{total / t_gtsam:.1f}" if t_gtsam else "-", iterations,
                     f"{np.abs(T - T_ref).max():.1e}" if T_ref is not None else "-",
                     f"{abs(cost(T) - cost_ref) / cost_ref:.1e}" if cost else "-"])
        print(f"  ({name.strip(' *')}: {total:.2f} s)", file=sys.stderr, flush=True)

    def xi_poses(x):
        return op.poses(graph, x)

    def least_squares(cls=op.LeastSquares, **solver):
        def formulate():
            ls = op.pose_graph_problem(graph)
            ls.__class__ = cls
            ls.solver(**solver)
            return ls.opti, [ls.x]
        return formulate

    if not quick:
        add("per edge, exact Hessian (straightforward)", lambda: per_edge(graph, False), xi_poses)
        add("per edge, exact Hessian, expand=True", lambda: per_edge(graph, True), xi_poses)
        add("map, exact Hessian (casadi's, of the whole cost)", least_squares(hessian="casadi"),
            xi_poses)
    add("map, exact Hessian blocks (LeastSquares)", least_squares(hessian="exact"), xi_poses)
    add("map, Gauss–Newton from jacobian(r, x) (MX)", least_squares(GenericGaussNewton),
        xi_poses)
    add("**map, Gauss–Newton blocks (LeastSquares)**", least_squares(), xi_poses)
    add("  the same, IPOPT tol 1e-9 (not 1e-7)", least_squares(tol=1e-9), xi_poses)
    add("  the same, map over 2 threads", least_squares(threads=2), xi_poses)
    add("  the same, jit -O1 (compiler included)", least_squares(jit="-O1"), xi_poses)
    CompiledBlocks.cache.clear()
    least_squares(CompiledBlocks)()                          # compile once, untimed
    add("  the same, blocks compiled ahead (cc -O1)", least_squares(CompiledBlocks), xi_poses)
    if not quick:
        add("by hand: 12 entries per pose, RᵀR = I, se3_minus",
            lambda: matrix_entries(graph, False)[:2], matrix_poses)
    add("by hand: 12 entries per pose, RᵀR = I, chordal cost",
        lambda: matrix_entries(graph, True)[:2], matrix_poses)
    table(["formulation", "build s", "solve s", "build + solve s", "× GTSAM", "iterations",
           "max |ΔT| from GTSAM", "Δcost / cost"], rows)
    edge = op.edge_residual(graph.sigma)
    small = op.sphere_graph(1, 2)
    print(f"Per edge (instructions / nodes): rbm residual {count(edge)}, its Gauss–Newton "
          f"blocks {count(op.LeastSquares(1).hessian_blocks(edge, False, {}))}, its exact Hessian "
          f"{count(hessian_of(edge))}; by hand, 12 entries: se3_minus "
          f"{count(matrix_entries(small, False)[2])}, chordal "
          f"{count(matrix_entries(small, True)[2])}.\n")


def one_second(rings_per_ring):
    """Build + solve time against the number of poses, and where it crosses 1 s."""
    sizes, t_ls, t_g = [], [], []
    for rings, per_ring in rings_per_ring:
        graph = op.sphere_graph(rings=rings, per_ring=per_ring)
        sizes.append(len(graph.truth))

        def formulate(graph=graph):
            ls = op.pose_graph_problem(graph)
            ls.solver()
            return ls.opti, [ls.x]
        build, solve, _, _ = run(formulate)
        t_ls.append(build + solve)
        t_g.append(sum(gtsam_time(graph, 3)[:2]) if gtsam else float("nan"))
        print(f"  ({sizes[-1]} poses: {t_ls[-1]:.2f} s, GTSAM {t_g[-1]:.3f} s)", file=sys.stderr,
              flush=True)

    def crossing(t):
        logn, logt = np.log(sizes), np.log(t)
        for k in range(len(t) - 1):
            if logt[k] <= 0 <= logt[k + 1]:
                return f"{np.exp(np.interp(0, logt[k:k + 2], logn[k:k + 2])):.0f}"
        if t[-1] < 1:                             # extrapolate the last two, log-log
            slope = (logt[-1] - logt[-2]) / (logn[-1] - logn[-2])
            return f"≈ {np.exp(logn[-1] - logt[-1] / slope):.0f} (extrapolated)"
        return f"< {sizes[0]}"

    print("Build + solve against the size (map, Gauss–Newton blocks; GTSAM LM):\n")
    table(["poses"] + [str(s) for s in sizes] + ["1 s at"],
          [["Opti + IPOPT s"] + [f"{t:.3f}" for t in t_ls] + [crossing(t_ls)],
           ["GTSAM s"] + [f"{t:.3f}" for t in t_g] + [crossing(t_g) if gtsam else "-"],
           ["ratio"] + [f"{a / b:.1f}" for a, b in zip(t_ls, t_g)] + [""]])


# c. rotation averaging ------------------------------------------------------------------

def rotation_averaging(n=200, extra=800):
    graph = op.rotation_graph(n=n, extra=extra, sigma=0.05, seed=2)
    E = len(graph.edges)
    i, j = graph.edges.T.tolist()
    rows = []

    def gradient(R):                                    # as in examples/opti_rotation_averaging.py
        g = np.zeros((n, 3))
        for (i, j), Z in zip(graph.edges, graph.Z):
            r = op.num(rbm.so3_log, Z.T @ R[i].T @ R[j]).ravel()
            g[j] += r
            g[i] -= R[i].T @ R[j] @ r
        return np.abs(g).max()

    # rbm: w, so3_plus and so3_minus (the example's formulation)
    x, P = ca.SX.sym("x", 6), ca.SX.sym("P", 3, 3)
    R0i, R0j, Zs = (ca.SX.sym(s, 3, 3) for s in ("R0_i", "R0_j", "Z"))
    edge = ca.Function("edge", [x, R0i, R0j, Zs], [rbm.so3_minus(
        rbm.so3_plus(R0j, x[3:]), rbm.so3_compose(rbm.so3_plus(R0i, x[:3]), Zs))])
    prior = ca.Function("prior", [x[:3], R0i, P], [rbm.so3_minus(rbm.so3_plus(R0i, x[:3]), P)])

    def rbm_w():
        opti = ca.Opti()
        w = opti.variable(3, n)
        r = edge.map(E)(ca.vertcat(w[:, i], w[:, j]), op.stack(graph.start[i]),
                        op.stack(graph.start[j]), op.stack(graph.Z))
        r0 = prior(w[:, 0], ca.DM(graph.start[0]), ca.DM(graph.truth[0]))
        opti.minimize(0.5 * (ca.sumsqr(r) + ca.sumsqr(r0)))
        opti.solver("ipopt", op.QUIET, {**op.IPOPT, "tol": 1e-10})
        return opti, [ca.vec(w)]

    def rbm_gauss_newton():
        ls = op.LeastSquares(3 * n)
        three = np.arange(3)
        ls.add(edge, np.hstack([3 * graph.edges[:, :1] + three, 3 * graph.edges[:, 1:] + three]),
               graph.start[i], graph.start[j], graph.Z)
        ls.add(prior, three[None, :], graph.start[:1], graph.truth[:1])
        ls.solver(tol=1e-10)
        return ls.opti, [ls.x]

    def rotations(wv):
        return np.array([op.num(rbm.so3_plus, R0, v)
                         for R0, v in zip(graph.start, wv.reshape(-1, 3))])

    build, solve, (wv,), it = run(rbm_w)
    R_ref = rotations(wv)
    rows.append(["rbm: w, so3_plus and so3_minus", 3 * n, 0, it, f"{build:.3f}", f"{solve:.3f}",
                 count(edge), count(hessian_of(edge)), "0", f"{gradient(R_ref):.1e}"])
    build, solve, (wv,), it = run(rbm_gauss_newton)
    R = rotations(wv)
    rows.append(["  the same, Gauss–Newton blocks (LeastSquares)", 3 * n, 0, it, f"{build:.3f}",
                 f"{solve:.3f}", count(edge),
                 count(op.LeastSquares(1).hessian_blocks(edge, False, {})),
                 f"{np.abs(R - R_ref).max():.1e}", f"{gradient(R):.1e}"])
    # nine entries per rotation, RᵀR = I
    for chordal in (False, True):
        mi, mj, Zs = ca.SX.sym("m_i", 9), ca.SX.sym("m_j", 9), ca.SX.sym("Z", 3, 3)
        Ri, Rj = ca.reshape(mi, 3, 3).T, ca.reshape(mj, 3, 3).T
        res = (ca.vec(Ri @ Zs - Rj) / np.sqrt(2) if chordal
               else rbm.so3_minus(Rj, rbm.so3_compose(Ri, Zs)))
        edge_m = ca.Function("edge", [ca.vertcat(mi, mj), Zs], [res])

        def matrices(edge_m=edge_m, mi=mi):
            opti = ca.Opti()
            M = opti.variable(9, n)
            opti.set_initial(M, np.array([R.ravel() for R in graph.start]).T)
            r = edge_m.map(E)(ca.vertcat(M[:, i], M[:, j]), op.stack(graph.Z))
            r0 = edge_m(ca.vertcat(ca.DM(graph.truth[0].ravel()), M[:, 0]), ca.DM.eye(3))
            opti.minimize(0.5 * (ca.sumsqr(r) + ca.sumsqr(r0)))
            o = ca.Function("o", [mi], [orthogonality(ca.reshape(mi, 3, 3))])
            opti.subject_to(ca.vec(o.map(n)(M)) == 0)
            opti.solver("ipopt", op.QUIET, {**op.IPOPT, "tol": 1e-10})
            return opti, [M]

        build, solve, (Mv,), it = run(matrices)
        R = Mv.T.reshape(-1, 3, 3)
        rows.append([f"by hand: 9 entries, RᵀR = I, {'chordal' if chordal else 'so3_minus'}",
                     9 * n, 6 * n, it, f"{build:.3f}", f"{solve:.3f}", count(edge_m),
                     count(hessian_of(edge_m)), f"{np.abs(R - R_ref).max():.1e}",
                     f"{gradient(R):.1e}"])
    print(f"## c. Rotation averaging: {n} rotations, {E} relative measurements, noise 0.05 rad,"
          f" from the chained start\n")
    table(["formulation", "unknowns", "constraints", "IPOPT iterations", "build s", "solve s",
           "residual per edge", "Hessian per edge (exact, or the Gauss–Newton blocks)",
           "max |ΔR| from rbm's", "largest gradient entry (geodesic cost)"], rows)


# rbm_casadi against the generated C ------------------------------------------------------

FUNCTIONS = ["so3_exp", "so3_log", "so3_plus", "so3_minus", "so3_minus_jac", "se3_exp",
             "se3_log", "se3_compose", "se3_inverse", "se3_act", "se3_plus", "se3_minus",
             "se3_plus_jac", "se3_minus_jac"]


def c_library():
    """generated/c/rbm.c (the amalgamation: every module) and a loop per function,
    built with cc -O2 into a shared library."""
    loops = ['#include "rbm.h"']
    for name in FUNCTIONS:
        f = getattr(rbm, name)
        ins = [f.numel_in(i) for i in range(f.n_in())]
        outs = [f.numel_out(i) for i in range(f.n_out())]
        params = [f"const double *i{k}" for k in range(len(ins))] + [f"double *o{k}"
                                                                      for k in range(len(outs))]
        args = [f"i{k} + {s} * n" for k, s in enumerate(ins)] + [f"o{k} + {s} * n"
                                                                  for k, s in enumerate(outs)]
        loops.append(f"void loop_{name}(long count, {', '.join(params)}) {{\n"
                     f"    for (long n = 0; n < count; n++) rbm_{name}({', '.join(args)});\n}}")
    (TMP / "loops.c").write_text("\n".join(loops) + "\n")
    so = TMP / "librbm_loops.so"
    subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-I", ROOT / "generated" / "c",
                    ROOT / "generated" / "c" / "rbm.c", TMP / "loops.c", "-lm", "-o", so],
                   check=True)
    return ctypes.CDLL(str(so))


def best_of(f, *args, calls=1, repeat=5):
    """The shortest time of f(*args) over `repeat` runs of `calls` calls, per call."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(calls):
            f(*args)
        times.append(time.perf_counter() - t)
    return min(times) / calls


def evaluation(K=10000):
    lib = c_library()
    rng = np.random.default_rng(11)
    twists = rng.normal(size=(K, 6)) * [1, 1, 1, 0.8, 0.8, 0.8]
    samples = {"w": twists[:, 3:], "xi": twists, "p": rng.normal(size=(K, 3)),
               "R": np.array([op.num(rbm.so3_exp, w) for w in twists[:, 3:]]),
               "T": np.array([op.num(rbm.se3_exp, x) for x in twists])}
    samples.update(R1=samples["R"], A=samples["T"], T1=samples["T"],
                   R2=np.roll(samples["R"], 1, axis=0), B=np.roll(samples["T"], 1, axis=0),
                   T2=np.roll(samples["T"], 1, axis=0))
    pd = ctypes.POINTER(ctypes.c_double)
    rows = []
    for name in FUNCTIONS:
        f = getattr(rbm, name)
        data = [samples[a] for a in f.name_in()]
        # C: row-major arrays, one after the other
        c_in = [np.ascontiguousarray(d.reshape(K, -1)) for d in data]
        c_out = [np.zeros((K, f.numel_out(i))) for i in range(f.n_out())]
        c_args = [a.ctypes.data_as(pd) for a in c_in + c_out]
        loop = getattr(lib, f"loop_{name}")
        t_c = best_of(loop, ctypes.c_long(K), *c_args) / K
        t_c1 = best_of(getattr(lib, f"rbm_{name}"), *c_args, calls=1000)   # the first sample
        # casadi: the map over K (SX virtual machine), and one call from Python
        fm = f.map(K)
        dm_in = [ca.DM(np.hstack(list(d)) if d.ndim == 3 else d.T) for d in data]
        out = fm(*dm_in)
        t_map = best_of(fm, *dm_in) / K
        t_call = best_of(f, *[ca.DM(d[0]) for d in data], calls=1000)
        # the same values (casadi's outputs are column-major blocks)
        out = out if isinstance(out, tuple) else (out,)
        worst = 0.0
        for i, o in enumerate(out):
            rows_, cols = f.size_out(i)
            ours = np.array(o).reshape(rows_, K, cols).transpose(1, 0, 2).reshape(K, -1)
            worst = max(worst, np.abs(ours - c_out[i]).max() / max(1, np.abs(c_out[i]).max()))
        rows.append([name, count(f), f"{t_map * 1e9:.0f}", f"{t_c * 1e9:.1f}",
                     f"{t_map / t_c:.0f}", f"{t_call * 1e6:.1f}", f"{t_c1 * 1e6:.2f}",
                     f"{worst:.0e}"])
    print(f"## rbm_casadi against the generated C ({K} random inputs)\n")
    table(["function", "SX instructions / nodes", "casadi map ns/eval", "C -O2 ns/eval",
           "casadi / C", "casadi call from Python µs", "C through ctypes µs",
           "max relative difference"], rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--poses", type=int, default=1000, help="pose-graph size (50 per ring)")
    parser.add_argument("--quick", action="store_true",
                        help="leave out the slow pose-graph formulations")
    args = parser.parse_args()
    if shutil.which("cc") is None:
        sys.exit("bench/opti.py needs a C compiler (cc)")
    print(f"casadi {ca.__version__}, GTSAM {'installed' if gtsam else 'not installed'}, "
          f"numpy {np.__version__}\n")
    try:
        registration()
        pose_graph(max(1, args.poses // 50), 50, args.quick)
        one_second([(10, 50), (20, 50), (40, 50), (40, 100), (80, 100)][: 3 if args.quick else 5])
        rotation_averaging()
        evaluation()
    finally:
        shutil.rmtree(TMP, ignore_errors=True)


if __name__ == "__main__":
    main()
