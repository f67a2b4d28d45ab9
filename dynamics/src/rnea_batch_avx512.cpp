// rneaBatch kernel for avx512 (compiler flags in dynamics/CMakeLists.txt; chosen at run time).
#include "rnea_batch_kernel.hpp"

namespace coplan::dynamics::detail {
void rneaBatchAvx512(const BatchArgs& a) { rneaBatchKernel<xsimd::batch<double, xsimd::avx512f>>(a); }
}  // namespace coplan::dynamics::detail
