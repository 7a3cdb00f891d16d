// The lock-step kernel compiled for avx512f (lib/CMakeLists.txt gives this file its flags).
#include "batch_kernel.hpp"

namespace tandemtune {

std::unique_ptr<BatchKernel> MakeBatchKernel_avx512() {
  return std::make_unique<batch_detail::Kernel<xsimd::avx512f>>();
}

}  // namespace tandemtune
