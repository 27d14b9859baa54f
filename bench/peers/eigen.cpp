// Eigen behind the row-major C interface of the generated C, so that the
// conversions to and from its own storage are counted, as for a user.
// Eigen 3.4 (Debian's libeigen3-dev): AngleAxis for exp and log, Isometry3d
// for SE(3), JacobiSVD for the nearest rotation.
#include <Eigen/Geometry>
#include <Eigen/SVD>

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using RowMat4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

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

// Eigen's quaternions are (x, y, z, w) in memory; ours (w, x, y, z).
static Eigen::Quaterniond quat(const double q[4])
{
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

static void store(const Eigen::Quaterniond &q, double out[4])
{
    out[0] = q.w();
    out[1] = q.x();
    out[2] = q.y();
    out[3] = q.z();
}

// Eigen requires a unit q; the generated function accepts any q != 0.
extern "C" void eigen_quat_to_rot(const double q[4], double R[9])
{
    Eigen::Map<RowMat3> out(R);
    out = quat(q).toRotationMatrix();
}

// With w >= 0, as the interface promises.
extern "C" void eigen_rot_to_quat(const double R[9], double q[4])
{
    Eigen::Quaterniond e{RowMat3(Eigen::Map<const RowMat3>(R))};
    if (e.w() < 0.0)
        e.coeffs() = -e.coeffs();
    store(e, q);
}

extern "C" void eigen_quat_mul(const double p[4], const double q[4], double pq[4])
{
    store(quat(p) * quat(q), pq);
}

extern "C" void eigen_quat_slerp(const double p[4], const double q[4], double s, double r[4])
{
    store(quat(p).slerp(s, quat(q)), r);
}

// R = Z(a0) Y(a1) X(a2), as AngleAxis products.
extern "C" void eigen_euler_zyx_to_rot(const double a[3], double R[9])
{
    Eigen::Map<RowMat3> out(R);
    out = (Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitZ())
           * Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY())
           * Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitX())).toRotationMatrix();
}

static Eigen::Isometry3d isometry(const double T[16])
{
    Eigen::Isometry3d m;
    m.matrix() = Eigen::Map<const RowMat4>(T);
    return m;
}

extern "C" void eigen_se3_compose(const double A[16], const double B[16], double C[16])
{
    Eigen::Map<RowMat4> out(C);
    out = (isometry(A) * isometry(B)).matrix();
}

extern "C" void eigen_se3_inverse(const double T[16], double Ti[16])
{
    Eigen::Map<RowMat4> out(Ti);
    out = isometry(T).inverse().matrix();
}

// The nearest rotation U diag(1, 1, det(U V^T)) V^T and its distance.
extern "C" int eigen_rot_nearest(const double M[9], double R[9], double *dist)
{
    const Eigen::Matrix3d m = Eigen::Map<const RowMat3>(M);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Vector3d d(1.0, 1.0, (svd.matrixU() * svd.matrixV().transpose()).determinant());
    const Eigen::Matrix3d r = svd.matrixU() * d.asDiagonal() * svd.matrixV().transpose();
    Eigen::Map<RowMat3> out(R);
    out = r;
    *dist = (m - r).norm();
    return 0;
}
