"""The between factor of pose-graph SLAM, with its Jacobians.

    rbm-derive between_factor.py --out generated

gives generated/c/between_factor.[ch] and generated/casadi/between_factor.py.
r = log(Z^-1 Ti^-1 Tj) is the error of a measured relative pose Z between the
poses Ti and Tj (GTSAM's BetweenFactorPose3, with the twist (v, w) where GTSAM
puts w first); its Jacobians take the right perturbations Ti exp(d), Tj exp(d).
"""
import rbm_derive as rbm


def between(Z, Ti, Tj):
    """r = log(Z^-1 Ti^-1 Tj): zero when Tj = Ti Z."""
    return rbm.se3.log(rbm.se3.compose(rbm.se3.inverse(Z), rbm.se3.compose(rbm.se3.inverse(Ti), Tj)))


FUNCTIONS = [
    rbm.Function(name="between_factor", math=between,
                 inputs=(rbm.transform("Z"), rbm.transform("Ti"), rbm.transform("Tj")),
                 outputs=(rbm.vector("r", 6),), jacobians=("Ti", "Tj"),
                 note="r = (v, w) with |w| <= pi; at a half turn, the twist of w or of -w."),
]
