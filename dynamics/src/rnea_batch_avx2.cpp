// rneaBatch kernel for avx2 (compiler flags in dynamics/CMakeLists.txt; chosen at run time).
#include "rnea_batch_kernel.hpp"

namespace coplan::dynamics::detail {
void rneaBatchAvx2(const BatchArgs& a) { rneaBatchKernel<xsimd::batch<double, xsimd::fma3<xsimd::avx2>>>(a); }
}  // namespace coplan::dynamics::detail
