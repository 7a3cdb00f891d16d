// The lock-step kernel compiled for avx2 (lib/CMakeLists.txt gives this file its flags).
#include "batch_kernel.hpp"

namespace tandemtune {

std::unique_ptr<BatchKernel> MakeBatchKernel_avx2() {
  return std::make_unique<batch_detail::Kernel<xsimd::avx2>>();
}

}  // namespace tandemtune
