// wrenfold behind the row-major C interface of the generated C: the gen::
// functions are wrenfold's generated C++ (gen_wrenfold.py, into the build
// folder), called on spans over our arrays (row stride = columns), so there
// is nothing to convert.
#include "wrenfold_gen.h"

template <std::size_t Rows, std::size_t Cols, typename T>
static auto rows(T *data)
{
    return wf::make_span(data, wf::make_constant_value_pack<Rows, Cols>(),
                         wf::make_constant_value_pack<Cols, 1>());
}

extern "C" void wrenfold_so3_exp(const double w[3], double R[9])
{
    gen::so3_exp<double>(rows<3, 1>(w), rows<3, 3>(R));
}

extern "C" void wrenfold_so3_log(const double R[9], double w[3])
{
    gen::so3_log<double>(rows<3, 3>(R), rows<3, 1>(w));
}

extern "C" void wrenfold_se3_exp(const double xi[6], double T[16])
{
    gen::se3_exp<double>(rows<6, 1>(xi), rows<4, 4>(T));
}

extern "C" void wrenfold_se3_log(const double T[16], double xi[6])
{
    gen::se3_log<double>(rows<4, 4>(T), rows<6, 1>(xi));
}

extern "C" void wrenfold_se3_compose(const double A[16], const double B[16], double C[16])
{
    gen::se3_compose<double>(rows<4, 4>(A), rows<4, 4>(B), rows<4, 4>(C));
}

extern "C" void wrenfold_se3_inverse(const double T[16], double Ti[16])
{
    gen::se3_inverse<double>(rows<4, 4>(T), rows<4, 4>(Ti));
}
