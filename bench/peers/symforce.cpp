// SymForce behind the row-major C interface of the generated C.  The sym::
// functions are SymForce's generated C++ (gen_symforce.py, into the build
// folder); the conversions are those of its runtime classes: a rotation matrix
// to a Rot3 through Eigen's quaternion (as sym::Rot3::FromRotationMatrix), a
// Rot3 to a matrix by the generated to_rotation_matrix.  Storage is the
// quaternion (x, y, z, w) then the position; the SE(3) tangent is
// (omega, v), so the twist (v, omega) is swapped on the way in and out.
#include <limits>

#include <Eigen/Geometry>

#include "pose3_compose.h"
#include "pose3_inverse.h"
#include "pose3_se3_from_tangent.h"
#include "pose3_se3_to_tangent.h"
#include "rot3_from_tangent.h"
#include "rot3_to_rotation_matrix.h"
#include "rot3_to_tangent.h"

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using RowMat4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector7d = Eigen::Matrix<double, 7, 1>;

// sym::kDefaultEpsilon<double> of the runtime
static const double epsilon = 10 * std::numeric_limits<double>::epsilon();

static Eigen::Vector4d rot3(const Eigen::Matrix3d &R)
{
    return Eigen::Quaterniond(R).coeffs();
}

extern "C" void symforce_so3_exp(const double w[3], double R[9])
{
    Eigen::Map<RowMat3> out(R);
    out = sym::Rot3ToRotationMatrix<double>(
        sym::Rot3FromTangent<double>(Eigen::Map<const Eigen::Vector3d>(w), epsilon));
}

extern "C" void symforce_so3_log(const double R[9], double w[3])
{
    Eigen::Map<Eigen::Vector3d> out(w);
    out = sym::Rot3ToTangent<double>(rot3(Eigen::Map<const RowMat3>(R)), epsilon);
}

static Vector7d pose3(const double T[16])
{
    const Eigen::Map<const RowMat4> m(T);
    Vector7d p;
    p << rot3(m.topLeftCorner<3, 3>()), m.topRightCorner<3, 1>();
    return p;
}

static void store(const Vector7d &p, double T[16])
{
    Eigen::Map<RowMat4> out(T);
    out.topLeftCorner<3, 3>() = sym::Rot3ToRotationMatrix<double>(p.head<4>());
    out.topRightCorner<3, 1>() = p.tail<3>();
    out.row(3) << 0.0, 0.0, 0.0, 1.0;
}

extern "C" void symforce_se3_exp(const double xi[6], double T[16])
{
    Vector6d tangent;
    tangent << xi[3], xi[4], xi[5], xi[0], xi[1], xi[2];
    store(sym::Pose3Se3FromTangent<double>(tangent, epsilon), T);
}

extern "C" void symforce_se3_log(const double T[16], double xi[6])
{
    const Vector6d tangent = sym::Pose3Se3ToTangent<double>(pose3(T), epsilon);
    Eigen::Map<Vector6d> out(xi);
    out << tangent.tail<3>(), tangent.head<3>();
}

extern "C" void symforce_se3_compose(const double A[16], const double B[16], double C[16])
{
    store(sym::Pose3Compose<double>(pose3(A), pose3(B)), C);
}

extern "C" void symforce_se3_inverse(const double T[16], double Ti[16])
{
    store(sym::Pose3Inverse<double>(pose3(T)), Ti);
}
