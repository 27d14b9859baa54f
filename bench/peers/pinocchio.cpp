// Pinocchio behind the row-major C interface of the generated C: exp3, log3,
// exp6, log6 and SE3 products, conversions from and to its column-major
// storage included.  Its Motion is (linear, angular), as our twist (v, omega).
#include <pinocchio/spatial.hpp>

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using RowMat4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

extern "C" void pinocchio_so3_exp(const double w[3], double R[9])
{
    Eigen::Map<RowMat3> out(R);
    out = pinocchio::exp3(Eigen::Map<const Eigen::Vector3d>(w));
}

extern "C" void pinocchio_so3_log(const double R[9], double w[3])
{
    Eigen::Map<Eigen::Vector3d> out(w);
    out = pinocchio::log3(Eigen::Matrix3d(Eigen::Map<const RowMat3>(R)));
}

static pinocchio::SE3 pose(const double T[16])
{
    const Eigen::Map<const RowMat4> m(T);
    return pinocchio::SE3(Eigen::Matrix3d(m.topLeftCorner<3, 3>()),
                          Eigen::Vector3d(m.topRightCorner<3, 1>()));
}

static void store(const pinocchio::SE3 &g, double T[16])
{
    Eigen::Map<RowMat4> out(T);
    out.topLeftCorner<3, 3>() = g.rotation();
    out.topRightCorner<3, 1>() = g.translation();
    out.row(3) << 0.0, 0.0, 0.0, 1.0;
}

extern "C" void pinocchio_se3_exp(const double xi[6], double T[16])
{
    store(pinocchio::exp6(Vector6d(Eigen::Map<const Vector6d>(xi))), T);
}

extern "C" void pinocchio_se3_log(const double T[16], double xi[6])
{
    Eigen::Map<Vector6d> out(xi);
    out = pinocchio::log6(pose(T)).toVector();
}

extern "C" void pinocchio_se3_compose(const double A[16], const double B[16], double C[16])
{
    store(pose(A) * pose(B), C);
}

extern "C" void pinocchio_se3_inverse(const double T[16], double Ti[16])
{
    store(pose(T).inverse(), Ti);
}

// orthogonalProjection: JacobiSVD, the first two columns of U V^T and their
// cross product (the nearest rotation where det M > 0).
extern "C" int pinocchio_rot_nearest(const double M[9], double R[9], double *dist)
{
    const Eigen::Matrix3d m = Eigen::Map<const RowMat3>(M);
    const Eigen::Matrix3d r = pinocchio::orthogonalProjection(m);
    Eigen::Map<RowMat3> out(R);
    out = r;
    *dist = (m - r).norm();
    return 0;
}
