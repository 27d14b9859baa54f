// Peers behind the row-major C interface of conventions.md, so that the
// conversions to and from their own storage are counted, as for a user.
// Eigen 3.4 (Debian's libeigen3-dev): AngleAxis for exp and log.
#include <Eigen/Geometry>

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

extern "C" void eigen_so3_exp(const double w[3], double R[9])
{
    const Eigen::Map<const Eigen::Vector3d> v(w);
    const double theta = v.norm();
    Eigen::Map<RowMat3> out(R);
    if (theta > 0.0)
        out = Eigen::AngleAxisd(theta, v / theta).toRotationMatrix();
    else
        out.setIdentity();
}

extern "C" void eigen_so3_log(const double R[9], double w[3])
{
    const Eigen::AngleAxisd aa{RowMat3(Eigen::Map<const RowMat3>(R))};
    Eigen::Map<Eigen::Vector3d> out(w);
    out = aa.angle() * aa.axis();
}

extern "C" void eigen_so3_compose(const double A[9], const double B[9], double C[9])
{
    Eigen::Map<RowMat3> out(C);
    out = Eigen::Map<const RowMat3>(A) * Eigen::Map<const RowMat3>(B);
}
