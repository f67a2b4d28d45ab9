// rneaBatch kernel for sse2 (compiler flags in dynamics/CMakeLists.txt; chosen at run time).
#include "rnea_batch_kernel.hpp"

namespace coplan::dynamics::detail {
void rneaBatchSse2(const BatchArgs& a) { rneaBatchKernel<xsimd::batch<double, xsimd::sse2>>(a); }
}  // namespace coplan::dynamics::detail
