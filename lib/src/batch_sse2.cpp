// The lock-step kernel compiled for sse2 (lib/CMakeLists.txt gives this file its flags).
#include "batch_kernel.hpp"

namespace tandemtune {

std::unique_ptr<BatchKernel> MakeBatchKernel_sse2() {
  return std::make_unique<batch_detail::Kernel<xsimd::sse2>>();
}

}  // namespace tandemtune
