"""The SO(3) functions emitted to generated/c/rbm_so3.[ch] and rbm_casadi."""
from ..geometry import so3
from .spec import Function, matrix, returned, vector

MODULE = "so3"
TITLE = "SO(3): rotation matrices, exp, log and the group operations"
FUNCTIONS = (
    Function("so3_hat", MODULE, so3.hat, (vector("w", 3),), (matrix("W", 3),)),
    Function("so3_vee", MODULE, so3.vee, (matrix("W", 3),), (vector("w", 3),),
             note="Reads W21, W02, W10 only; W need not be skew."),
    Function("so3_exp", MODULE, so3.exp, (vector("w", 3),), (matrix("R", 3),)),
    Function("so3_log", MODULE, so3.log, (matrix("R", 3),), (vector("w", 3),),
             note="|w| <= pi; at theta = pi exactly, w or -w."),
    Function("so3_compose", MODULE, so3.compose, (matrix("A", 3), matrix("B", 3)),
             (matrix("C", 3),)),
    Function("so3_inverse", MODULE, so3.inverse, (matrix("R", 3),), (matrix("Ri", 3),)),
    Function("so3_act", MODULE, so3.act, (matrix("R", 3), vector("p", 3)), (vector("q", 3),)),
    Function("so3_plus", MODULE, so3.plus, (matrix("R", 3), vector("w", 3)),
             (matrix("Rn", 3),)),
    Function("so3_minus", MODULE, so3.minus, (matrix("R2", 3), matrix("R1", 3)),
             (vector("w", 3),), note="log(R1^T R2), |w| <= pi."),
    Function("so3_dist", MODULE, so3.dist, (matrix("R1", 3), matrix("R2", 3)),
             (returned("d"),)),
)
