// Sophus behind the row-major C interface of the generated C, conversions to
// and from its storage (a unit quaternion and a translation) included.  The
// headers are those the sophuspy wheel ships (Sophus of April 2018, commit
// 13fb328); built with -DSOPHUS_DISABLE_ENSURES, its switch for the runtime
// checks.  Its SE(3) tangent is (upsilon, omega), linear first, as ours.
#include "se3.hpp"
#include "rotation_matrix.hpp"

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using RowMat4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

extern "C" void sophus_so3_exp(const double w[3], double R[9])
{
    Eigen::Map<RowMat3> out(R);
    out = Sophus::SO3d::exp(Eigen::Map<const Eigen::Vector3d>(w)).matrix();
}

extern "C" void sophus_so3_log(const double R[9], double w[3])
{
    const Eigen::Matrix3d m = Eigen::Map<const RowMat3>(R);
    Eigen::Map<Eigen::Vector3d> out(w);
    out = Sophus::SO3d(m).log();
}

static Sophus::SE3d pose(const double T[16])
{
    const Eigen::Map<const RowMat4> m(T);
    return Sophus::SE3d(Eigen::Matrix3d(m.topLeftCorner<3, 3>()),
                        Eigen::Vector3d(m.topRightCorner<3, 1>()));
}

static void store(const Sophus::SE3d &g, double T[16])
{
    Eigen::Map<RowMat4> out(T);
    out = g.matrix();
}

extern "C" void sophus_se3_exp(const double xi[6], double T[16])
{
    store(Sophus::SE3d::exp(Eigen::Map<const Sophus::Vector6d>(xi)), T);
}

extern "C" void sophus_se3_log(const double T[16], double xi[6])
{
    Eigen::Map<Sophus::Vector6d> out(xi);
    out = pose(T).log();
}

extern "C" void sophus_se3_compose(const double A[16], const double B[16], double C[16])
{
    store(pose(A) * pose(B), C);
}

extern "C" void sophus_se3_inverse(const double T[16], double Ti[16])
{
    store(pose(T).inverse(), Ti);
}

// makeRotationMatrix: JacobiSVD, U diag(1, 1, det(U V^T)) V^T (SO3::fitToSO3).
extern "C" int sophus_rot_nearest(const double M[9], double R[9], double *dist)
{
    const Eigen::Matrix3d m = Eigen::Map<const RowMat3>(M);
    const Eigen::Matrix3d r = Sophus::makeRotationMatrix(m);
    Eigen::Map<RowMat3> out(R);
    out = r;
    *dist = (m - r).norm();
    return 0;
}
